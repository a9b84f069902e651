"""Parameter sweeps: a sweep file, its cases, and the runners that survive faults.

A sweep file (TOML; the same structure as a dict from Python):

    [sweep]
    name = "front_bar_split_hump"
    scenario = "hump_split_20kmh"       # base scenario (shipped name or path)
    design = "grid"                      # grid | zip | lhs | random
    samples = 20                         # lhs / random
    seed = 1
    [[sweep.axes]]
    path = "vehicle.suspension.front.anti_roll_bar_rate"   # any key of the override language
    linspace = [0.0, 40000.0, 5]         # or values = [...], or range = [lo, hi] (lhs/random)
    [[sweep.axes]]
    path = "initial.speed_kmh"           # scenario keys alike (vehicle.overrides)
    values = [15.0, 20.0, 30.0]
    [outputs]
    metrics = ["peak_abs_roll_rate_rad_per_s", "max_bump_travel_fl_m"]
    time_histories = false

An axis ``path`` is a key of the override language (vehicle.overrides), the same as ``--set``
takes: a vehicle key with or without ``vehicle.`` (``suspension.front.spring_rate``), a
scenario key (``initial.speed_kmh``, ``driver.steer.amplitude``, ``road.features.0.height``)
or ``speed_kmh`` (initial and target speed together). ``grid`` is the full product of the
axes, ``zip`` pairs them element by element, ``lhs`` is a Latin hypercube over the ranges
(scipy.stats.qmc), ``random`` uniform samples, both seeded.

Checked when the file is loaded, before anything runs: every key and type of the file; the
number of cases (at most vehicle.limits.MAX_CASES, counted before the grid is built); each
axis path and each of its values applied to the base scenario and validated as a file would
be (every case in full when there are at most :data:`FULL_CHECK_CASES`; an error names the
sweep file, the axis and the value); an axis the base scenario would override (its alias
given in the base) or that repeats another; the metric names (the general metrics of
vehicle.metrics.summary, or ``name.key`` of a metric the scenario's [metrics] names).

The sweep folder: ``manifest.json`` (the sweep definition, a digest of its cases, package
versions, git revision), ``cases/case_NNNNN.json`` (one per finished case: parameters,
metrics), ``cases/case_NNNNN.npz`` (time histories, if asked; written before the JSON),
``failed/case_NNNNN.json`` (error text of a diverging or invalid case), ``summary.csv`` (one
row per case with its ``status``: ok, failed or not run, and the first line of the error),
``.lock``. ``--resume`` runs only the cases without a valid file in ``cases/``.

Faults, and what happens:

* every file is written atomically (temporary file, fsync, rename, fsync of the folder), with
  the umask's mode; a case file that is empty, truncated or not of this sweep (its parameters
  differ) is set aside into ``cases/invalid/`` and its case runs again;
* a second sweep into the same folder is refused while the first runs (a POSIX lock on
  ``.lock``, released by the kernel even when the holder is killed);
* ``--resume`` into a folder of another sweep (other cases) is refused;
* the worker processes (processes and fleet modes) run one task at a time each, so a worker
  that dies is charged to the task it held: a case is retried, and fails ("worker process
  died 3 times") only after killing its worker three times; a fleet batch is split in halves
  and retried, until a single case is to blame;
* the workers ignore Ctrl-C and die with the parent (a watchdog thread and, on Linux,
  PR_SET_PDEATHSIG): a kill -9 of the parent leaves no process behind, and loses only the
  tasks in flight (the finished ones are on disk; ``--resume`` runs the rest);
* Ctrl-C once: no new task starts; the running cases finish and are recorded (serial and
  processes modes), while fleet batches in flight, which may take minutes, are abandoned at
  once. Ctrl-C twice: everything in flight is abandoned at once. Either way the finished
  cases are on disk, summary.csv is written, and :class:`Interrupted` says how to resume.

Already true and kept: reruns give byte-identical summaries; serial, processes, fleet and
Dask modes give the same numbers.
"""
from __future__ import annotations

import collections
import contextlib
import csv
import dataclasses
import hashlib
import io
import itertools
import json
import math
import os
import platform
import signal
import subprocess
import sys
import threading
import time
import zipfile
from pathlib import Path

import numpy as np

from vehicle import limits
from vehicle import overrides as ovl
from vehicle.fleet import error_text as format_error
from vehicle.fleet import fleet_key, run_batch
from vehicle.results import write_json
from vehicle.userio import InputError, atomic_write, check_output_dir, read_toml, token


class SweepError(InputError):
    """A sweep file (or the sweep's folder) is invalid; the message names the key and what
    would be valid."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C stopped the sweep; every finished case is on disk."""


DESIGNS = ("grid", "zip", "lhs", "random")
#: sweeps with at most this many cases have every case validated when loaded (larger ones:
#: each axis value alone; a bad combination then fails its case when it runs)
FULL_CHECK_CASES = 64
#: times a case may kill its worker process before it is recorded as failed
MAX_WORKER_DEATHS = 3
SWEEP_KEYS = {"name", "scenario", "design", "samples", "seed", "axes", "description"}


@dataclasses.dataclass
class Sweep:
    name: str
    scenario: str
    cases: list[dict]
    metrics: list[str]
    time_histories: bool
    raw: dict
    base_dir: Path | None = None
    where: str = "<sweep>"
    base_path: Path | None = None
    base_raw: dict | None = None

    def case_id(self, i: int) -> str:
        return f"case_{i:05d}"

    def overrides(self, i: int) -> list[ovl.Override]:
        """Case ``i`` as overrides, each naming its axis and value for messages."""
        return [ovl.Override(path, value, f"{self.where}: axis {path!r} = {token(value)}")
                for path, value in self.cases[i].items()]

    def digest(self) -> str:
        """A digest of the case definitions (to recognise the sweep of a folder)."""
        text = json.dumps(self.cases, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()


def load_sweep(path: str | Path) -> Sweep:
    """Read and validate a sweep file (a path, or a shipped sweep's name)."""
    path = Path(path)
    if not path.exists() and path.suffix in ("", ".toml") and "/" not in str(path):
        from vehicle import paths

        shipped = paths.scenarios_dir() / "sweeps" / f"{path.stem}.toml"
        if shipped.exists():
            path = shipped
    if not path.exists():
        raise SweepError(f"{path}: no such sweep file")
    raw, _ = read_toml(path, "sweep file", SweepError)
    return from_dict(raw, where=str(path), base_dir=path.parent)


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _axis_values(ax, design: str, where: str, k: int) -> list | tuple:
    name = f"sweep.axes[{k}]"
    if not isinstance(ax, dict):
        raise SweepError(f"{where}: {name} = {token(ax)} must be a table with a path and "
                         "values, linspace or range")
    keys = {"path", "values", "linspace", "range"}
    bad = set(ax) - keys
    if bad:
        raise SweepError(f"{where}: unknown key(s) {sorted(bad)} in {name}; valid: "
                         f"{', '.join(sorted(keys))}")
    if "path" not in ax:
        raise SweepError(f"{where}: {name} needs a path (e.g. "
                         "'suspension.front.anti_roll_bar_rate' or 'initial.speed_kmh')")
    path = ovl.check_path(ax["path"], f"{where}: {name}.path")
    given = [key for key in ("values", "linspace", "range") if key in ax]
    if len(given) != 1:
        raise SweepError(f"{where}: axis {path!r} needs exactly one of values, linspace, "
                         "range")
    kind = given[0]
    if design in ("lhs", "random"):
        r = ax.get("range")
        if kind != "range" or not isinstance(r, list) or len(r) != 2:
            raise SweepError(f"{where}: a {design} design needs range = [lo, hi] on axis "
                             f"{path!r}")
        if not all(_finite(v) for v in r) or not r[0] < r[1]:
            raise SweepError(f"{where}: axis {path!r}: range = {token(r)} must be two finite "
                             "numbers lo < hi")
        return tuple(float(v) for v in r)
    if kind == "range":
        raise SweepError(f"{where}: range is for lhs/random designs; use values or linspace "
                         f"on axis {path!r}")
    if kind == "linspace":
        ls = ax["linspace"]
        if not (isinstance(ls, list) and len(ls) == 3 and all(_finite(v) for v in ls)):
            raise SweepError(f"{where}: axis {path!r}: linspace = {token(ls)} must be [lo, hi, "
                             "n] with finite numbers")
        lo, hi, n = ls
        if not float(n).is_integer() or not 1 <= n <= limits.MAX_CASES:
            raise SweepError(f"{where}: axis {path!r}: linspace points n = {token(n)} must be a "
                             f"whole number from 1 to {limits.MAX_CASES}")
        return [float(v) for v in np.linspace(lo, hi, int(n))]
    vals = ax["values"]
    if not isinstance(vals, list):
        raise SweepError(f"{where}: axis {path!r}: values = {token(vals)} must be a list")
    if not vals:
        raise SweepError(f"{where}: axis {path!r} has no values")
    if len(vals) > limits.MAX_CASES:
        raise SweepError(f"{where}: axis {path!r} has {len(vals)} values, over the cap of "
                         f"{limits.MAX_CASES}")
    return list(vals)


def from_dict(raw: dict, where: str = "<sweep>", base_dir: Path | None = None) -> Sweep:
    """Validate a sweep definition (module docstring) and return the Sweep with its cases."""
    if not isinstance(raw, dict):
        raise SweepError(f"{where}: a sweep must be a table with [sweep] and [outputs]")
    for sec in raw:
        if sec not in ("sweep", "outputs"):
            raise SweepError(f"{where}: unknown section [{sec}]; valid: [sweep], [outputs]")
        if not isinstance(raw[sec], dict):
            raise SweepError(f"{where}: [{sec}] must be a table")
    sw = raw.get("sweep", {})
    for key in sw:
        if key not in SWEEP_KEYS:
            import difflib

            near = difflib.get_close_matches(key, SWEEP_KEYS, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise SweepError(f"{where}: unknown key {key!r} in [sweep]{hint}; valid: "
                             f"{', '.join(sorted(SWEEP_KEYS))}")
    for key in ("name", "scenario"):
        if key not in sw:
            raise SweepError(f"{where}: [sweep] needs {key!r}")
        if not isinstance(sw[key], str) or not sw[key]:
            raise SweepError(f"{where}: sweep.{key} = {token(sw[key])} must be a non-empty "
                             "string")
    if "description" in sw and not isinstance(sw["description"], str):
        raise SweepError(f"{where}: sweep.description must be a string")
    design = sw.get("design", "grid")
    if design not in DESIGNS:
        raise SweepError(f"{where}: sweep.design = {token(design)}: valid designs are "
                         f"{', '.join(DESIGNS)}")
    axes = sw.get("axes", [])
    if not isinstance(axes, list) or not axes:
        raise SweepError(f"{where}: a sweep needs at least one [[sweep.axes]]")
    vals = [_axis_values(a, design, where, k) for k, a in enumerate(axes)]
    ends = [v if design in ("lhs", "random") or "linspace" not in a else [v[0], v[-1]]
            for a, v in zip(axes, vals)]  # what the load-time check tries per axis
    paths_ = [a["path"] for a in axes]
    expanded = [p for ax in ovl.expand_aliases([ovl.Override(p, None, "") for p in paths_])
                for p in [ax.path]]
    dup = next((p for p in expanded if expanded.count(p) > 1), None)
    if dup:
        raise SweepError(f"{where}: two axes set {dup!r}"
                         + (" (speed_kmh sets initial.speed_kmh and driver.speed_kmh)"
                            if ovl.SPEED_ALIAS in paths_ else ""))
    for key in ("samples", "seed"):
        v = sw.get(key, 1 if key == "samples" else 0)
        if not (_finite(v) and float(v).is_integer()) or v < (1 if key == "samples" else 0):
            raise SweepError(f"{where}: sweep.{key} = {token(v)} must be a whole number "
                             f"{'>= 1' if key == 'samples' else '>= 0'}")
    if design == "grid":
        n = math.prod(len(v) for v in vals)
    elif design == "zip":
        lengths = {len(v) for v in vals}
        if len(lengths) != 1:
            raise SweepError(f"{where}: a zip design needs axes of equal length, got "
                             f"{[len(v) for v in vals]}")
        n = lengths.pop()
    else:
        if "samples" not in sw:
            raise SweepError(f"{where}: a {design} design needs samples >= 1")
        n = int(sw["samples"])
    if n > limits.MAX_CASES:
        raise SweepError(f"{where}: the {design} design gives {n:.4g} cases, over the cap of "
                         f"{limits.MAX_CASES}: fewer values per axis or fewer axes")
    if design == "grid":
        combos = list(itertools.product(*vals))
    elif design == "zip":
        combos = list(zip(*vals))
    else:
        u = unit_samples(design, n, len(vals), int(sw.get("seed", 0)))
        lo = np.array([v[0] for v in vals])
        hi = np.array([v[1] for v in vals])
        combos = [tuple(float(x) for x in row) for row in lo + u * (hi - lo)]
    cases = [dict(zip(paths_, c)) for c in combos]
    out = raw.get("outputs", {})
    for key in out:
        if key not in ("metrics", "time_histories"):
            raise SweepError(f"{where}: unknown key {key!r} in [outputs]; valid: metrics, "
                             "time_histories")
    metrics = out.get("metrics", [])
    if not isinstance(metrics, list) or not all(isinstance(m, str) for m in metrics):
        raise SweepError(f"{where}: outputs.metrics = {token(metrics)} must be a list of "
                         "metric names")
    th = out.get("time_histories", False)
    if not isinstance(th, bool):
        raise SweepError(f"{where}: outputs.time_histories = {token(th)} must be true or false")
    sweep = Sweep(name=sw["name"], scenario=sw["scenario"], cases=cases, metrics=list(metrics),
                  time_histories=th, raw=raw, base_dir=base_dir, where=where)
    _check_against_scenario(sweep, paths_, ends)
    return sweep


# ---------------------------------------------------------------------- load-time checks --
def _base_scenario(sweep: Sweep):
    """The base scenario (its raw table and path), looked up beside the sweep file first."""
    from vehicle.scenario import ScenarioError, find_scenario

    name = sweep.scenario
    if sweep.base_dir is not None and not Path(name).is_absolute() \
            and (sweep.base_dir / name).is_file():
        name = str(sweep.base_dir / name)
    try:
        p = find_scenario(name)
        raw, _ = read_toml(p, "scenario file", ScenarioError)
    except InputError as exc:
        raise SweepError(f"{sweep.where}: sweep.scenario = {token(sweep.scenario)}: "
                         f"{exc}") from None
    return raw, p


def unit_samples(design: str, n: int, d: int, seed: int = 0) -> np.ndarray:
    """``n`` points in the unit cube of ``d`` axes, shape (n, d): a Latin hypercube
    (``lhs``: scipy.stats.qmc.LatinHypercube, each axis cut into n equal strata with one
    point in each, randomly placed within it) or independent uniform draws (``random``),
    both from numpy's default generator seeded with ``seed``: the same seed, the same
    cases."""
    rng = np.random.default_rng(seed)
    if design == "lhs":
        from scipy.stats import qmc

        return qmc.LatinHypercube(d=d, rng=rng).random(n)
    return rng.random((n, d))


def _check_against_scenario(sweep: Sweep, paths_: list[str], vals: list) -> None:
    """Each axis value (``vals``: per axis, the values to try; a linspace's or a range's
    ends) on the base scenario, or every case of a small sweep."""
    from vehicle.scenario import from_dict as scenario_from_dict

    raw, path = _base_scenario(sweep)
    sweep.base_raw, sweep.base_path = raw, path
    try:
        base = scenario_from_dict(raw, path)
    except InputError as exc:
        raise SweepError(f"{sweep.where}: the base scenario is invalid: {exc}") from None
    _check_metrics(sweep, base, paths_)
    if len(sweep.cases) <= FULL_CHECK_CASES:
        checks = [sweep.overrides(i) for i in range(len(sweep.cases))]
    else:  # each axis value alone on the base scenario
        checks = []
        for path_, values in zip(paths_, vals):
            for v in values:
                checks.append([ovl.Override(path_, v, f"{sweep.where}: axis {path_!r} = "
                                                      f"{token(v)}")])
    seen = set()
    for ovs in checks:
        key = json.dumps([(o.path, o.value) for o in ovs], default=str)
        if key in seen:
            continue
        seen.add(key)
        try:
            base.with_overrides(ovs)
        except InputError as exc:
            raise SweepError(str(exc)) from None


def general_metric_names() -> list[str]:
    """The names :func:`vehicle.metrics.summary` gives every run (from a synthetic run)."""
    from vehicle import metrics as metrics_mod
    from vehicle.results import UNITS, Result

    z = np.zeros(3)
    channels = collections.defaultdict(lambda: z, {k: z for k in UNITS})
    return list(metrics_mod.summary(Result(channels=channels, meta={})))


def _check_metrics(sweep: Sweep, base, paths_: list[str]) -> None:
    import difflib

    general = general_metric_names()
    named = set(base.metrics_spec) | {p.split(".")[1] for p in paths_
                                      if p.startswith("metrics.")}
    for m in sweep.metrics:
        if m in general:
            continue
        head = m.split(".", 1)[0]
        if "." in m and head in named:
            continue  # its keys are known only once the metric has run
        near = difflib.get_close_matches(m, general + [f"{n}." for n in named], n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        extra = (f"; or NAME.KEY of a metric the scenario's [metrics] names "
                 f"({', '.join(sorted(named))})" if named else
                 "; manoeuvre metrics (NAME.KEY) need the scenario's [metrics] to name them")
        raise SweepError(f"{sweep.where}: outputs.metrics: unknown metric {m!r}{hint}; "
                         f"general metrics: {', '.join(general)}{extra}")


# ------------------------------------------------------------------------------- one case --
def case_scenario(sweep_or_base, base_path, overrides):
    """The scenario of a case: the base scenario with the case's overrides, validated."""
    from vehicle.scenario import from_dict

    return from_dict(sweep_or_base, Path(base_path) if base_path else None,
                     overrides=overrides)


def run_case(base_raw: dict, scenario_path: str | None, case, metrics: list[str],
             time_histories: bool) -> dict:
    """Run one case in this process; returns a JSON-able record (raises on failure).
    ``case`` is a dict {path: value} or a list of overrides."""
    from vehicle import metrics as metrics_mod

    case_dict = case if isinstance(case, dict) else {o.path: o.value for o in case}
    sc = case_scenario(base_raw, scenario_path, case)
    t0 = time.perf_counter()
    result = sc.run()
    summ = metrics_mod.summary(result)
    missing = [k for k in metrics if k not in summ]
    if missing:
        raise KeyError(f"unknown metric(s) {missing}; this run gives: {', '.join(summ)}")
    chosen = {k: summ[k] for k in metrics} if metrics else summ
    rec = {"case": case_dict, "metrics": chosen, "wall_s": time.perf_counter() - t0,
           "simulated_s": result.meta["duration"]}
    if time_histories:
        rec["_channels"] = result.channels
    return rec


def run_task(task: list, context: tuple) -> list:
    """One task of a runner: ``task`` a list of (index, case dict); ``context`` (base_raw,
    base_path, metrics, time_histories, mode, where). Returns [(index, record, error)];
    never raises for a case's own failure. A task of several cases in fleet mode runs as
    one fleet (vehicle.fleet)."""
    base_raw, base_path, metrics, th, mode, where = context
    ovs = {i: [ovl.Override(p, v, f"{where}: axis {p!r} = {token(v)}") for p, v in c.items()]
           for i, c in task}
    if mode == "fleet":
        return run_batch(base_raw, base_path, [(i, task_case, ovs[i]) for i, task_case in task],
                         metrics, th)
    out = []
    for i, c in task:
        try:
            rec = run_case(base_raw, base_path, ovs[i], metrics, th)
            rec["case"] = c
            out.append((i, rec, None))
        except Exception as exc:  # a failing case is recorded, the others go on
            out.append((i, None, format_error(exc)))
    return out


# ------------------------------------------------------------------------------ the folder --
def manifest(sweep: Sweep) -> dict:
    import importlib.metadata as md

    versions = {}
    for pkg in ("mujoco", "dm-control", "numpy", "numba", "vehicle-mujoco"):
        try:
            versions[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            versions[pkg] = None
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                             cwd=Path(__file__).resolve().parent, timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        rev = ""
    return {"sweep": sweep.raw, "n_cases": len(sweep.cases), "cases_sha256": sweep.digest(),
            "versions": versions, "python": sys.version.split()[0],
            "platform": platform.platform(), "git_revision": rev or None}


def _write_case(out: Path, cid: str, rec: dict) -> None:
    ch = rec.pop("_channels", None)
    if ch is not None:  # first the time histories, then the JSON that marks the case done
        atomic_write(out / "cases" / f"{cid}.npz",
                     lambda f: np.savez_compressed(f, **ch), binary=True)
    write_json(out / "cases" / f"{cid}.json", rec)


def _write_failure(out: Path, cid: str, case: dict, err: str) -> None:
    write_json(out / "failed" / f"{cid}.json", {"case": case, "error": err})


def _jsonable_case(case: dict):
    return json.loads(json.dumps(case, default=str))


def _valid_case_file(p: Path, expected: dict | None, need_npz: bool) -> bool:
    try:
        rec = json.loads(p.read_text())
    except (OSError, ValueError):
        return False
    if not (isinstance(rec, dict) and isinstance(rec.get("metrics"), dict)
            and isinstance(rec.get("case"), dict)):
        return False
    if expected is not None and rec["case"] != _jsonable_case(expected):
        return False
    if need_npz:
        try:
            with zipfile.ZipFile(p.with_suffix(".npz")) as z:
                if not z.namelist():
                    return False
        except (OSError, zipfile.BadZipFile):
            return False
    return True


def done_cases(out: Path, sweep: Sweep | None = None, set_aside: bool = False) -> set[str]:
    """Ids of the finished cases in ``out``: those with a readable case file (of ``sweep``'s
    case, with its time histories if the sweep keeps them). ``set_aside`` moves the others
    into ``cases/invalid/`` (they run again)."""
    d = out / "cases"
    if not d.is_dir():
        return set()
    ids = {sweep.case_id(i): c for i, c in enumerate(sweep.cases)} if sweep else None
    done = set()
    for p in sorted(d.glob("case_*.json")):
        expected = ids.get(p.stem) if ids is not None else None
        ok = (ids is None or p.stem in ids) and _valid_case_file(
            p, expected, bool(sweep and sweep.time_histories))
        if ok:
            done.add(p.stem)
        elif set_aside:
            bad = d / "invalid"
            bad.mkdir(exist_ok=True)
            for q in (p, p.with_suffix(".npz")):
                if q.exists():
                    os.replace(q, bad / f"{q.name}.{int(time.time())}")
    return done


def write_summary(sweep: Sweep, out: Path) -> Path:
    """summary.csv: one row per case of the sweep, sorted: case id, status (ok, failed, not
    run), the axis values, the metrics, the first line of the error."""
    done = done_cases(out, sweep)
    rows = []
    for i, case in enumerate(sweep.cases):
        cid = sweep.case_id(i)
        row = {"case": cid, "status": "not run", **case}
        if cid in done:
            rec = json.loads((out / "cases" / f"{cid}.json").read_text())
            row.update(status="ok", **rec["metrics"])
        elif (out / "failed" / f"{cid}.json").exists():
            try:
                err = json.loads((out / "failed" / f"{cid}.json").read_text())["error"]
            except (OSError, ValueError, KeyError, TypeError):
                err = "(unreadable failure record)"
            row.update(status="failed", error=str(err).strip().splitlines()[0] if err else "")
        rows.append(row)
    cols = ["case", "status", *sweep.cases[0]] if sweep.cases else ["case", "status"]
    for r in rows:
        cols += [c for c in r if c not in cols and c != "error"]
    cols.append("error")
    path = out / "summary.csv"

    def cell(v):
        return json.dumps(v) if isinstance(v, (dict, list)) else v

    def write(f):
        w = csv.DictWriter(f, fieldnames=cols, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: cell(v) for k, v in r.items()})

    atomic_write(path, write)
    import pyarrow as pa   # locked (requirements.lock): the Parquet copy is always written
    import pyarrow.parquet as pq

    from vehicle.figure_units import unit_of

    def numeric(c):
        vals = [r.get(c) for r in rows if r.get(c) is not None]
        return bool(vals) and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                  for v in vals)

    kinds = {c: numeric(c) for c in cols}
    fields = [pa.field(c, pa.float64() if kinds[c] else pa.string(),
                       metadata={"unit": unit_of(c) or ""}) for c in cols]
    table = pa.Table.from_pylist(
        [{c: (None if r.get(c) is None else float(r[c]) if kinds[c] else str(cell(r[c])))
          for c in cols} for r in rows], schema=pa.schema(fields))
    buf = io.BytesIO()
    pq.write_table(table, buf)
    atomic_write(out / "summary.parquet", lambda f: f.write(buf.getvalue()), binary=True)
    return path


_held: set[str] = set()  # folders locked by this process (POSIX locks do not exclude it)
_held_lock = threading.Lock()


@contextlib.contextmanager
def folder_lock(out: Path):
    """Hold ``out/.lock``: a POSIX record lock (one holder per folder, released by the kernel
    when the holder exits, even by kill -9; child processes do not inherit it), plus a
    registry for the threads of this process."""
    import fcntl

    key = os.path.realpath(out)
    with _held_lock:
        if key in _held:
            raise SweepError(f"{out} is in use by another sweep of this process (pid "
                             f"{os.getpid()}); wait for it or give another --out")
        _held.add(key)
    try:
        fd = os.open(out / ".lock", os.O_RDWR | os.O_CREAT, 0o666)
        try:
            try:
                fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
                raise SweepError(f"{out} is in use by another sweep (pid {holder}); wait for "
                                 "it or give another --out") from None
            os.ftruncate(fd, 0)
            os.pwrite(fd, str(os.getpid()).encode(), 0)
            yield fd
        finally:
            os.close(fd)  # releases the lock
    finally:
        with _held_lock:
            _held.discard(key)


class _Progress:
    """The sweep's progress (vehicle.progress: tqdm on a terminal, whole logged lines in a log
    file): done/total cases and failures."""

    def __init__(self, total: int, done: int = 0, quiet: bool = False):
        from vehicle.progress import _Plain, progress

        self.failed = 0
        self.bar = _Plain(total, "sweep", "case", done, silent=True) if quiet else \
            progress(total, "sweep", "case", initial=done)

    def tick(self, failed: bool = False):
        self.failed += failed
        try:
            self.bar.set_postfix_str(f"{self.failed} failed", refresh=False)
            self.bar.update(1)
        except (OSError, ValueError):  # a closed terminal must not stop the sweep
            pass

    def close(self) -> None:
        """End the progress display (before a message that follows it)."""
        try:
            self.bar.close()
        except (OSError, ValueError):
            pass


class _StopFlag:
    """Ctrl-C (and SIGTERM) set ``set``; a second sets ``hard`` (and, in serial mode, raises
    KeyboardInterrupt into the running case). The runners check them between waits."""

    def __init__(self, raise_on_second: bool):
        self.set = False
        self.hard = False
        self.raise_on_second = raise_on_second
        self._old = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._old[sig] = signal.signal(sig, self._handler)
        return self

    def _handler(self, signum, frame):
        if self.set:
            self.hard = True
            if self.raise_on_second:
                raise KeyboardInterrupt
            return
        self.set = True

    def __exit__(self, *exc):
        for sig, old in self._old.items():
            signal.signal(sig, old)
        return False


# ----------------------------------------------------------------------------------- runners --
def run_sweep(sweep: Sweep | str | Path, out: str | Path, mode: str = "processes",
              workers: int | None = None, resume: bool = False, scheduler: str | None = None,
              fleet_size: int = 64, quiet: bool = False, scheduler_timeout: float = 10.0
              ) -> dict:
    """Run every missing case into folder ``out``; returns counts and timing."""
    sweep = load_sweep(sweep) if not isinstance(sweep, Sweep) else sweep
    if mode not in ("serial", "processes", "dask", "fleet"):
        raise SweepError(f"run mode {mode!r}: use serial, processes, dask or fleet")
    if mode == "dask" and not scheduler:
        raise SweepError("dask mode needs --scheduler ADDRESS (tcp://host:port)")
    for name, v in (("workers", workers), ("fleet_size", fleet_size)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < 1):
            raise SweepError(f"--{name.replace('_', '-')} {v!r}: must be a whole number >= 1")
    out = check_output_dir(out)
    if sweep.base_raw is None:
        sweep.base_raw, sweep.base_path = _base_scenario(sweep)
    # a scheduler is reached before anything is written
    client = _dask_client(scheduler, scheduler_timeout) if mode == "dask" else None
    try:
        out.mkdir(parents=True, exist_ok=True)
        with folder_lock(out):
            return _run_locked(sweep, out, mode, workers, resume, client, fleet_size, quiet)
    finally:
        if client is not None:
            client.close()


def _run_locked(sweep, out, mode, workers, resume, client, fleet_size, quiet) -> dict:
    old = out / "manifest.json"
    if resume and old.exists():
        try:
            stored = json.loads(old.read_text()).get("cases_sha256")
        except (OSError, ValueError, AttributeError):
            stored = None
        if stored and stored != sweep.digest():
            raise SweepError(f"{out} holds another sweep (its cases differ from "
                             f"{sweep.where}'s): --resume needs the same sweep, or give a new "
                             "--out")
    if not resume and done_cases(out, sweep):
        raise SweepError(f"{out} already holds finished cases: use --resume to continue, or a "
                         "new folder")
    (out / "cases").mkdir(exist_ok=True)
    (out / "failed").mkdir(exist_ok=True)
    if mode != "dask":
        # the C tyre callback compiled here, before the sweep starts: a Ctrl-C never lands
        # inside numba's compiler, and forked workers inherit it instead of each compiling it
        from vehicle.contact import compiled_callback

        compiled_callback()
    write_json(out / "manifest.json", manifest(sweep))
    done = done_cases(out, sweep, set_aside=True)
    todo = [(i, c) for i, c in enumerate(sweep.cases) if sweep.case_id(i) not in done]
    for i, _ in todo:  # a failure is retried on resume
        f = out / "failed" / f"{sweep.case_id(i)}.json"
        if f.exists():
            f.unlink()
    import pyarrow.parquet  # noqa: F401  (summary.parquet; imported before a Ctrl-C can come)

    prog = _Progress(len(sweep.cases), len(done), quiet)
    t0 = time.perf_counter()
    context = (sweep.base_raw, str(sweep.base_path), sweep.metrics, sweep.time_histories,
               mode, sweep.where)

    def record(i, rec, err):
        cid = sweep.case_id(i)
        if err is None:
            _write_case(out, cid, rec)
        else:
            _write_failure(out, cid, sweep.cases[i], err)
        prog.tick(failed=err is not None)

    abandoned = 0
    with _StopFlag(raise_on_second=mode == "serial") as stop:
        try:
            if mode == "serial":
                for i, c in todo:
                    if stop.set:
                        break
                    for j, rec, err in run_task([(i, c)], context):
                        record(j, rec, err)
            elif mode == "dask":
                _run_dask(todo, context, record, stop, client)
            else:
                n = workers or os.cpu_count() or 1
                if mode == "fleet":
                    size = max(1, min(fleet_size, math.ceil(len(todo) / n))) if todo else 1
                    tasks = _fleet_batches(todo, size)
                else:
                    tasks = [[ic] for ic in todo]
                abandoned = _Pool(n, context).run(tasks, record, sweep, stop,
                                                  abandon_on_first=mode == "fleet")
        except KeyboardInterrupt:
            stop.set = stop.hard = True
        finally:
            stop.raise_on_second = False   # winding down: a late Ctrl-C must not cut it short
            prog.close()
        write_summary(sweep, out)
    finished = len(done_cases(out, sweep))
    if stop.set:
        how = "at once" if stop.hard or abandoned else "after the running cases"
        raise Interrupted(f"interrupted {how}: {finished} of {len(sweep.cases)} cases finished "
                          f"in {out}; run again with --resume to finish")
    return {"cases": len(sweep.cases), "finished": finished,
            "failed": len(list((out / "failed").glob("case_*.json"))),
            "wall_s": time.perf_counter() - t0, "ran": len(todo)}


def _fleet_batches(todo: list, size: int) -> list[list]:
    """Cases that can share a model (vehicle.fleet.fleet_key), in batches of ``size``."""
    groups: dict[str, list] = collections.OrderedDict()
    for i, case in todo:
        groups.setdefault(fleet_key(case), []).append((i, case))
    return [items[k:k + size] for items in groups.values() for k in range(0, len(items), size)]


def _die_with_parent(parent: int) -> None:
    """In a worker: exit as soon as the parent process is gone."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass

    def watch():
        while True:
            if os.getppid() != parent:
                os._exit(1)
            time.sleep(0.25)

    threading.Thread(target=watch, daemon=True, name="parent-watchdog").start()
    if os.getppid() != parent:  # the parent died before the death signal was armed
        os._exit(1)


def _worker_main(conn, parent: int, context: tuple, close_fds: tuple) -> None:
    """A worker process: run the tasks sent through ``conn`` one at a time."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides about Ctrl-C
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    for fd in close_fds:
        with contextlib.suppress(OSError):
            os.close(fd)
    _die_with_parent(parent)
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        try:
            result = run_task(task, context)
        except BaseException as exc:  # never leave the parent waiting
            result = [(i, None, format_error(exc)) for i, _ in task]
        conn.send(result)


class _Pool:
    """Worker processes that each hold one task at a time, so that a worker's death is
    charged to the task it held (module docstring)."""

    def __init__(self, n: int, context: tuple):
        import multiprocessing as mp

        self.n = n
        self.context = context
        self.ctx = mp.get_context("fork" if sys.platform.startswith("linux") else "spawn")
        self.workers: list[dict] = []

    def _spawn(self) -> dict:
        parent_end, child_end = self.ctx.Pipe()
        proc = self.ctx.Process(target=_worker_main, daemon=True,
                                args=(child_end, os.getpid(), self.context, ()))
        proc.start()
        child_end.close()
        w = {"proc": proc, "conn": parent_end, "task": None}
        self.workers.append(w)
        return w

    def _kill(self, w: dict) -> None:
        with contextlib.suppress(OSError, AttributeError):
            w["proc"].kill()
        w["proc"].join(timeout=5)
        w["conn"].close()
        self.workers.remove(w)

    def run(self, tasks: list, record, sweep: Sweep, stop: _StopFlag,
            abandon_on_first: bool) -> int:
        """Run ``tasks`` (lists of (index, case)); ``record(i, rec, err)`` for each case.
        Returns the number of cases abandoned in flight by Ctrl-C."""
        from multiprocessing.connection import wait

        queue = collections.deque(tasks)
        deaths: dict[int, int] = collections.defaultdict(int)
        try:
            while True:
                abandon = stop.hard or (stop.set and abandon_on_first)
                if abandon:
                    lost = sum(len(w["task"]) for w in self.workers if w["task"])
                    for w in list(self.workers):
                        self._kill(w)
                    return lost
                if not stop.set:
                    while queue and (len(self.workers) < self.n or any(
                            w["task"] is None for w in self.workers)):
                        w = next((w for w in self.workers if w["task"] is None), None) \
                            or self._spawn()
                        w["task"] = queue.popleft()
                        w["conn"].send(w["task"])
                busy = [w for w in self.workers if w["task"] is not None]
                if not busy:
                    return 0
                ready = wait([w["conn"] for w in busy] + [w["proc"].sentinel for w in busy],
                             timeout=0.2)
                for w in busy:
                    if w["conn"] in ready or w["proc"].sentinel in ready:
                        self._collect(w, queue, deaths, record)
        finally:
            for w in list(self.workers):
                with contextlib.suppress(OSError, ValueError):
                    w["conn"].send(None)
                w["proc"].join(timeout=1)
                if w["proc"].is_alive():
                    w["proc"].kill()
                    w["proc"].join(timeout=5)
                w["conn"].close()
            self.workers.clear()

    def _collect(self, w: dict, queue, deaths, record) -> None:
        task = w["task"]
        try:
            if w["conn"].poll():
                results = w["conn"].recv()
                w["task"] = None
                for i, rec, err in results:
                    record(i, rec, err)
                return
        except (EOFError, OSError):
            pass
        if w["proc"].is_alive():
            return
        code = w["proc"].exitcode
        how = f"signal {-code}" if code is not None and code < 0 else f"exit code {code}"
        self._kill(w)
        if len(task) > 1:  # a fleet batch: halve it until one case is to blame
            half = len(task) // 2
            queue.appendleft(task[half:])
            queue.appendleft(task[:half])
            return
        i, case = task[0]
        deaths[i] += 1
        if deaths[i] >= MAX_WORKER_DEATHS:
            record(i, None, f"worker process died {deaths[i]} times while running this case "
                            f"(last: {how})")
        else:
            queue.appendleft(task)


def _dask_client(scheduler: str, timeout: float):
    """A connected Dask client, or a SweepError within ``timeout`` seconds."""
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - a pinned dependency
        raise SweepError("dask mode needs the 'distributed' package") from None
    try:
        return Client(scheduler, timeout=f"{timeout}s")
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise SweepError(f"--scheduler {scheduler}: cannot reach a Dask scheduler within "
                         f"{timeout:g} s ({type(exc).__name__}: "
                         f"{' '.join(str(exc).split())[:80]})") from None


def _run_dask(todo, context, record, stop, client) -> None:
    from distributed import as_completed

    futs = {client.submit(run_task, [(i, c)], context, pure=False, retries=2): i
            for i, c in todo}
    cases = dict(todo)
    for fut in as_completed(futs):
        i = futs[fut]
        try:
            results = fut.result()
        except Exception as exc:  # the worker died more often than retries allow
            results = [(i, None, f"worker died: {format_error(exc)}")]
        for j, rec, err in results:
            if rec is not None:
                rec["case"] = cases[j]
            record(j, rec, err)
        if stop.set:
            client.cancel(list(futs))
            return


__all__ = ["Sweep", "SweepError", "Interrupted", "load_sweep", "from_dict", "run_sweep",
           "run_case", "run_task", "write_summary", "done_cases", "general_metric_names",
           "format_error", "folder_lock"]
