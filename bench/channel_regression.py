"""Every shipped scenario's channels against a stored run of the same scenarios.

A physics-preserving change (a leaner model, a faster kernel, a restructuring) must leave the
channels of every shipped scenario where they were. This tool runs them all and compares
each channel with a reference run, as NRMSE normalised by the reference channel's range:

    python bench/channel_regression.py run OUT_DIR [--only NAME ...]
    python bench/channel_regression.py compare REF_DIR NEW_DIR [--limit 0.005] [--show 5]

``compare`` prints, per scenario, the largest channel NRMSE and the channels above the limit
(exit status 1 when any is). Channels whose reference range is below a floor (a quantity that
stays at zero, say) are compared by their absolute RMS difference instead and reported in
their unit. Both runs must have the same output interval; time bases are matched by time.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

#: below this reference range a channel is compared in absolute terms
RANGE_FLOOR = {"rad": 1e-4, "rad/s": 1e-3, "m": 1e-4, "m/s": 1e-3, "m/s^2": 1e-2, "N": 1.0,
               "N m": 0.1, "1": 1e-4}


def run_all(out: Path, only: list[str] | None = None) -> None:
    from vehicle.scenario_run import run_scenario
    from vehicle.scenario import list_scenarios

    out.mkdir(parents=True, exist_ok=True)
    for name, _desc, path in list_scenarios():
        if only and name not in only:
            continue
        run_scenario(str(path), out / name, quiet=False)


def _load(folder: Path) -> tuple[dict, dict]:
    from vehicle.results import UNITS

    with np.load(folder / "result.npz", allow_pickle=False) as z:
        ch = {k[len("ch_"):]: z[k] for k in z.files if k.startswith("ch_")}
    return ch, UNITS


def compare(ref: Path, new: Path, limit: float, show: int) -> int:
    worst_all = 0.0
    failed = 0
    for folder in sorted(p for p in ref.iterdir() if (p / "result.npz").exists()):
        other = new / folder.name
        if not (other / "result.npz").exists():
            print(f"{folder.name:<34} missing in {new}")
            failed += 1
            continue
        a, units = _load(folder)
        b, _ = _load(other)
        n = min(len(a["time"]), len(b["time"]))
        if not np.allclose(a["time"][:n], b["time"][:n]):
            print(f"{folder.name:<34} time bases differ")
            failed += 1
            continue
        rows = []
        for k, va in a.items():
            if k == "time" or k not in b or va.shape != a["time"].shape:
                continue
            va, vb = va[:n], b[k][:n]
            rng = float(np.ptp(va))
            rms = float(np.sqrt(np.mean((va - vb) ** 2)))
            floor = RANGE_FLOOR.get(units.get(k, ""), 1e-6)
            if rng < floor:
                rows.append((rms / floor, k, f"{rms:.3g} {units.get(k, '')} (flat)"))
            else:
                rows.append((rms / rng, k, f"{100 * rms / rng:.3f} %"))
        rows.sort(reverse=True)
        worst = rows[0][0] if rows else 0.0
        worst_all = max(worst_all, worst)
        bad = [r for r in rows if r[0] > limit]
        failed += bool(bad)
        listed = ", ".join(f"{k} {txt}" for _, k, txt in (bad or rows)[:show])
        print(f"{folder.name:<34} worst {100 * worst:7.3f} %  {'FAIL ' if bad else ''}{listed}")
    print(f"largest channel NRMSE over all scenarios: {100 * worst_all:.3f} % "
          f"(limit {100 * limit:.2f} %); {failed} scenario(s) above it")
    return 1 if failed else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("out")
    r.add_argument("--only", nargs="*")
    c = sub.add_parser("compare")
    c.add_argument("ref")
    c.add_argument("new")
    c.add_argument("--limit", type=float, default=0.005)
    c.add_argument("--show", type=int, default=5)
    a = ap.parse_args(argv)
    if a.cmd == "run":
        run_all(Path(a.out), a.only)
        return 0
    return compare(Path(a.ref), Path(a.new), a.limit, a.show)


if __name__ == "__main__":
    sys.exit(main())
