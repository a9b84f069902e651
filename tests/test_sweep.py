"""Parameter sweeps: definitions, the four run modes, faults, resume, and a physics trend."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from vehicle.sweep import SweepError, from_dict, load_sweep, run_sweep

BASE = """
[scenario]
name = "split_short"
description = "short split hump for sweep tests"
duration = 2.5
[road]
features = [{ type = "round_top", x_start = 6.0, length = 3.7, height = 0.075, y_min = 0.25 }]
[initial]
speed_kmh = 20.0
[driver]
speed_kmh = 20.0
"""
METRICS = ["peak_abs_roll_rate_rad_per_s", "max_bump_travel_fl_m"]


def _sweep_file(tmp_path, values, extra="", name="s.toml"):
    (tmp_path / "base.toml").write_text(BASE)
    text = f"""
[sweep]
name = "t"
scenario = "base.toml"
[[sweep.axes]]
path = "vehicle.suspension.front.anti_roll_bar_rate"
values = {values}
{extra}
[outputs]
metrics = {METRICS}
"""
    p = tmp_path / name
    p.write_text(text)
    return p


def _summary(out):
    rows = list(csv.DictReader((Path(out) / "summary.csv").open()))
    return {r["case"]: np.array([float(r[m]) for m in METRICS]) for r in rows}


# ------------------------------------------------------------------------------ definitions
def test_designs_grid_zip_lhs_random():
    ax = [{"path": "vehicle.suspension.front.spring_rate", "values": [2e4, 2.5e4, 3e4]},
          {"path": "initial.speed_kmh", "values": [10.0, 20.0, 30.0]}]
    base = "hump_split_20kmh"
    grid = from_dict({"sweep": {"name": "g", "scenario": base, "axes": ax}})
    assert len(grid.cases) == 9
    z = from_dict({"sweep": {"name": "z", "scenario": base, "design": "zip", "axes": ax}})
    assert [tuple(c.values()) for c in z.cases] == [(2e4, 10.0), (2.5e4, 20.0), (3e4, 30.0)]
    rax = [{"path": "vehicle.suspension.front.spring_rate", "range": [2e4, 3e4]},
           {"path": "road.friction", "range": [0.5, 1.0]}]
    lhs = from_dict({"sweep": {"name": "l", "scenario": base, "design": "lhs", "samples": 10,
                               "seed": 3, "axes": rax}})
    u = np.array([[(c["vehicle.suspension.front.spring_rate"] - 2e4) / 1e4,
                   (c["road.friction"] - 0.5) / 0.5] for c in lhs.cases])
    # a Latin hypercube puts exactly one sample in each of the 10 strata of every axis
    for d in range(2):
        assert sorted(np.floor(u[:, d] * 10).astype(int)) == list(range(10))
    r1 = from_dict({"sweep": {"name": "r", "scenario": base, "design": "random", "samples": 5,
                              "seed": 7, "axes": rax}})
    r2 = from_dict({"sweep": {"name": "r", "scenario": base, "design": "random", "samples": 5,
                              "seed": 7, "axes": rax}})
    assert r1.cases == r2.cases


@pytest.mark.parametrize("raw, needle", [
    ({"sweep": {"name": "a", "scenario": "hump_split_20kmh", "axes": [
        {"path": "vehicle.suspension.front.sprng", "values": [1]}]}},
     "unknown key 'sprng' in [suspension.front]"),
    ({"sweep": {"name": "a", "scenario": "hump_split_20kmh", "design": "zip", "axes": [
        {"path": "road.friction", "values": [1, 2]},
        {"path": "initial.speed", "values": [1]}]}}, "equal length"),
    ({"sweep": {"name": "a", "scenario": "hump_split_20kmh", "desing": "grid", "axes": []}},
     "did you mean"),
    ({"sweep": {"name": "a", "scenario": "hump_split_20kmh", "design": "lhs", "samples": 4,
                "axes": [{"path": "road.friction", "values": [1]}]}}, "needs range"),
])
def test_definition_errors(raw, needle):
    with pytest.raises(SweepError) as exc:
        from_dict(raw)
    assert needle in str(exc.value)


def test_shipped_sweeps_parse():
    """Every shipped sweep file passes the load-time checks (its cases against its base
    scenario, its metric names)."""
    from vehicle import paths

    files = sorted((paths.scenarios_dir() / "sweeps").glob("*.toml"))
    assert len(files) >= 3
    for f in files:
        sw = load_sweep(f)
        assert sw.cases and sw.metrics, f


# -------------------------------------------------------------------------------- run modes
@pytest.mark.slow
def test_serial_process_fleet_dask_give_the_same_numbers(tmp_path):
    """Identical metrics (1e-9 relative) from all four run modes; Dask on a real
    LocalCluster on loopback."""
    from distributed import LocalCluster

    f = _sweep_file(tmp_path, "[0.0, 20000.0, 40000.0]")
    res = {}
    for mode in ("serial", "processes", "fleet"):
        run_sweep(f, tmp_path / mode, mode=mode, workers=2, quiet=True)
        res[mode] = _summary(tmp_path / mode)
    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                      dashboard_address=None, processes=True) as cluster:
        run_sweep(f, tmp_path / "dask", mode="dask", scheduler=cluster.scheduler_address,
                  quiet=True)
    res["dask"] = _summary(tmp_path / "dask")
    ref = res["serial"]
    assert len(ref) == 3
    for mode, got in res.items():
        assert got.keys() == ref.keys(), mode
        for k in ref:
            np.testing.assert_allclose(got[k], ref[k], rtol=1e-9, err_msg=mode)
    manifest = json.loads((tmp_path / "serial" / "manifest.json").read_text())
    assert manifest["versions"]["mujoco"] and manifest["n_cases"] == 3


@pytest.mark.slow
def test_peak_roll_rate_rises_with_front_bar(tmp_path):
    """The seed's finding, as a sweep: on the split hump a stiffer front bar raises the
    peak roll rate and lowers the hump-side front suspension travel."""
    f = _sweep_file(tmp_path, "[0.0, 15000.0, 30000.0, 45000.0]")
    run_sweep(f, tmp_path / "o", mode="fleet", quiet=True)
    rows = _summary(tmp_path / "o")
    rr = [rows[f"case_{i:05d}"][0] for i in range(4)]
    travel = [rows[f"case_{i:05d}"][1] for i in range(4)]
    assert all(b > a for a, b in zip(rr, rr[1:])), rr
    assert all(b < a for a, b in zip(travel, travel[1:])), travel


# ------------------------------------------------------------------------------- faults
@pytest.mark.slow
def test_diverging_and_invalid_cases_are_recorded(tmp_path, monkeypatch):
    """A 1e7 N/m front spring at a 4 ms step would diverge (the wheel hop at 96 Hz: 2.4 rad
    per step, beyond the explicit limit of 2; the sedan's own limit is 4.8 ms): the run is
    refused with the car's largest stable timestep (vehicle.stability); a case whose axis values are each valid but whose
    combination is not (the CG behind the rear axle) fails when it runs, in a sweep too large
    to check every case at load. Both are recorded with their error text, the others finish,
    and summary.csv lists all cases with their status."""
    import vehicle.sweep as sweep_mod

    (tmp_path / "base.toml").write_text(BASE.replace('duration = 2.5', 'duration = 0.5\n'
                                                     'timestep = 0.004\n'
                                                     'output_interval = 0.004'))
    f = tmp_path / "s.toml"
    f.write_text("""
[sweep]
name = "f"
scenario = "base.toml"
design = "zip"
[[sweep.axes]]
path = "suspension.front.spring_rate"
values = [24453.0, 1.0e7, 24453.0]
[[sweep.axes]]
path = "mass.cg_to_front_axle"
values = [1.2, 1.2, 2.0]
[[sweep.axes]]
path = "geometry.wheelbase"
values = [2.6, 2.6, 1.9]
[outputs]
metrics = ["peak_abs_roll_rate_rad_per_s"]
""")
    monkeypatch.setattr(sweep_mod, "FULL_CHECK_CASES", 0)  # per-axis checks only
    res = run_sweep(f, tmp_path / "o", mode="serial", quiet=True)
    assert res["finished"] == 1 and res["failed"] == 2
    div = json.loads((tmp_path / "o" / "failed" / "case_00001.json").read_text())
    bad = json.loads((tmp_path / "o" / "failed" / "case_00002.json").read_text())
    assert "UnstableTimestep" in div["error"] and "largest stable timestep" in div["error"]
    assert "cg_to_front_axle" in bad["error"] and "wheelbase" in bad["error"]
    rows = list(csv.DictReader((tmp_path / "o" / "summary.csv").open()))
    assert [r["status"] for r in rows] == ["ok", "failed", "failed"]
    assert "UnstableTimestep" in rows[1]["error"] and not rows[0]["error"]


# The faults of a running sweep (killed workers and parents, Ctrl-C, locks, damaged case
# files) are tested in tests/test_sweep_faults.py.
