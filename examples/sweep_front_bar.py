"""A parameter sweep from Python: the front anti-roll bar rate over the split speed hump,
the event of Azman, King & Rahnejat (2007) where a stiffer bar makes the ride worse.

    .venv/bin/python examples/sweep_front_bar.py [--out out/examples/sweep] [--mode fleet]

A sweep is a base scenario and axes; each axis ``path`` is a key of the override language
(the same as ``--set``), ``design`` says how the axes combine. The same sweep as a file is
``scenarios/sweeps/front_bar_split_hump.toml`` (``vehicle sweep FILE --out DIR``); every key
is in docs/reference/sweep_file.md, the guide in docs/sweeps.md.
"""
from __future__ import annotations

import argparse
import csv
from pathlib import Path

from vehicle.derived import derive
from vehicle.params import load_preset
from vehicle.sweep import from_dict, run_sweep

BAR_RATES = [0.0, 20000.0, 40000.0]   # N/m per metre of relative wheel travel


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path("out/examples/sweep"))
    ap.add_argument("--mode", default="serial", choices=("serial", "processes", "fleet"),
                    help="serial (one process), processes (one per core) or fleet (all "
                         "cases as cars of one MuJoCo model)")
    args = ap.parse_args(argv)

    sweep = from_dict({
        "sweep": {"name": "front_bar_split_hump_example", "scenario": "hump_split_20kmh",
                  "design": "grid",
                  "axes": [{"path": "suspension.front.anti_roll_bar_rate",
                            "values": BAR_RATES}]},
        "outputs": {"metrics": ["peak_abs_roll_rate_rad_per_s", "max_bump_travel_fl_m",
                                "hump.peak_roll_rate_deg_per_s"]},
    })
    counts = run_sweep(sweep, args.out, mode=args.mode, quiet=True)
    with (args.out / "summary.csv").open() as f:
        rows = list(csv.DictReader(f))
    base = load_preset("sedan")
    print(f"{len(rows)} cases in {args.out} ({counts})")
    print(" front bar [N/m]  front roll stiffness [N m/deg]  peak roll rate [deg/s]  status")
    for row in rows:
        rate = float(row["suspension.front.anti_roll_bar_rate"])
        car = base.with_overrides({"suspension.front.anti_roll_bar_rate": rate})
        k_front = derive(car).front.roll_stiffness   # springs + bar, N m/rad
        row["front_roll_stiffness_Nm_per_rad"] = k_front
        print(f"{rate:16.0f}  {k_front * 3.14159265 / 180:30.1f}  "
              f"{float(row['hump.peak_roll_rate_deg_per_s']):22.2f}  {row['status']}")
    return rows


if __name__ == "__main__":
    main()
