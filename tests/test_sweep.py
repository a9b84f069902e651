"""Parameter sweeps: definitions, the four run modes, faults, resume, and a physics trend."""
from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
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
    ax = [{"path": "vehicle.suspension.front.spring_rate", "values": [1.0, 2.0, 3.0]},
          {"path": "initial.speed_kmh", "values": [10.0, 20.0, 30.0]}]
    grid = from_dict({"sweep": {"name": "g", "scenario": "x", "axes": ax}})
    assert len(grid.cases) == 9
    z = from_dict({"sweep": {"name": "z", "scenario": "x", "design": "zip", "axes": ax}})
    assert [tuple(c.values()) for c in z.cases] == [(1.0, 10.0), (2.0, 20.0), (3.0, 30.0)]
    rax = [{"path": "vehicle.suspension.front.spring_rate", "range": [0.0, 1.0]},
           {"path": "road.friction", "range": [0.5, 1.0]}]
    lhs = from_dict({"sweep": {"name": "l", "scenario": "x", "design": "lhs", "samples": 10,
                               "seed": 3, "axes": rax}})
    u = np.array([[c["vehicle.suspension.front.spring_rate"], (c["road.friction"] - 0.5) / 0.5]
                  for c in lhs.cases])
    # a Latin hypercube puts exactly one sample in each of the 10 strata of every axis
    for d in range(2):
        assert sorted(np.floor(u[:, d] * 10).astype(int)) == list(range(10))
    r1 = from_dict({"sweep": {"name": "r", "scenario": "x", "design": "random", "samples": 5,
                              "seed": 7, "axes": rax}})
    r2 = from_dict({"sweep": {"name": "r", "scenario": "x", "design": "random", "samples": 5,
                              "seed": 7, "axes": rax}})
    assert r1.cases == r2.cases


@pytest.mark.parametrize("raw, needle", [
    ({"sweep": {"name": "a", "scenario": "x", "axes": [{"path": "vehicle.suspension.front.sprng",
                                                        "values": [1]}]}}, "no vehicle parameter"),
    ({"sweep": {"name": "a", "scenario": "x", "design": "zip", "axes": [
        {"path": "road.friction", "values": [1, 2]},
        {"path": "initial.speed", "values": [1]}]}}, "equal length"),
    ({"sweep": {"name": "a", "scenario": "x", "desing": "grid", "axes": []}}, "did you mean"),
    ({"sweep": {"name": "a", "scenario": "x", "design": "lhs", "samples": 4,
                "axes": [{"path": "road.friction", "values": [1]}]}}, "needs range"),
])
def test_definition_errors(raw, needle):
    with pytest.raises(SweepError, match=needle):
        from_dict(raw)


def test_shipped_sweeps_parse():
    for name in ("front_bar_split_hump", "roll_split_understeer", "friction_lane_change"):
        sw = load_sweep(name)
        assert sw.cases and sw.metrics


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
def test_diverging_and_invalid_cases_are_recorded(tmp_path):
    """A spring of 1e9 N/m at a 1 ms step would diverge (wheel-hop period 0.1 ms: the run
    is refused with the car's largest stable timestep); a negative rate is invalid; both are
    recorded with their error text, the others finish."""
    (tmp_path / "base.toml").write_text(BASE)
    f = tmp_path / "s.toml"
    f.write_text("""
[sweep]
name = "f"
scenario = "base.toml"
[[sweep.axes]]
path = "vehicle.suspension.front.spring_rate"
values = [24453.0, 1.0e9, -5.0]
[outputs]
metrics = ["peak_abs_roll_rate_rad_per_s"]
""")
    res = run_sweep(f, tmp_path / "o", mode="serial", quiet=True)
    assert res["finished"] == 1 and res["failed"] == 2
    div = json.loads((tmp_path / "o" / "failed" / "case_00001.json").read_text())
    bad = json.loads((tmp_path / "o" / "failed" / "case_00002.json").read_text())
    assert "UnstableTimestep" in div["error"] and "largest stable timestep" in div["error"]
    assert "spring_rate" in bad["error"] and "must be > 0" in bad["error"]


def _children(pid):
    import psutil

    return psutil.Process(pid).children(recursive=True)


@pytest.mark.slow
def test_killed_worker_and_interrupt_lose_nothing(tmp_path):
    """A worker process killed mid-sweep: every case still finishes. Ctrl-C: the finished
    cases stay on disk and --resume runs only the rest."""
    f = _sweep_file(tmp_path, "[0.0, 5000.0, 10000.0, 15000.0, 20000.0, 25000.0]")
    out = tmp_path / "k"
    cmd = [sys.executable, "-m", "vehicle.cli", "sweep", str(f), "--out", str(out),
           "--mode", "processes", "--workers", "2"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.time() + 120
        killed = False
        while time.time() < deadline and proc.poll() is None:
            kids = [k for k in _children(proc.pid) if "python" in k.name().lower()]
            if kids and list((out / "cases").glob("case_*.json")) if (out / "cases").exists() \
                    else False:
                kids[-1].send_signal(signal.SIGKILL)
                killed = True
                break
            time.sleep(0.2)
        assert killed, "no worker to kill"
        proc.wait(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert len(list((out / "cases").glob("case_*.json"))) == 6, proc.stderr.read()
    assert (out / "summary.csv").exists()
    # interrupt a second sweep after its first case, then resume
    out2 = tmp_path / "i"
    proc = subprocess.Popen(cmd[:6] + [str(out2), "--mode", "serial"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        if (out2 / "cases").exists() and list((out2 / "cases").glob("case_*.json")):
            proc.send_signal(signal.SIGINT)
            break
        time.sleep(0.1)
    proc.wait(timeout=60)
    first = {p.name for p in (out2 / "cases").glob("case_*.json")}
    assert 1 <= len(first) < 6
    with pytest.raises(SweepError, match="--resume"):
        run_sweep(f, out2, mode="serial", quiet=True)
    res = run_sweep(f, out2, mode="serial", resume=True, quiet=True)
    assert res["ran"] == 6 - len(first) and res["finished"] == 6
    assert first <= {p.name for p in (out2 / "cases").glob("case_*.json")}
