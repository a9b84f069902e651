"""Sweeps survive every fault with nothing lost and nothing double-counted (vehicle.sweep's
module docstring lists the faults): real processes and signals where it matters, cases of a
fraction of a second so that the whole module stays within about a minute."""
from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

import vehicle.sweep as sweep_mod
from vehicle.sweep import SweepError, folder_lock, run_sweep

BASE = """
[scenario]
name = "faults"
description = "short straight run for the fault tests"
duration = {duration}
output_interval = {output_interval}
[initial]
speed_kmh = 30.0
[driver]
speed_kmh = 30.0
"""


def _files(tmp_path, n: int, duration: float = 0.3, name: str = "s.toml",
           output_interval: float = 0.005) -> Path:
    (tmp_path / "base.toml").write_text(BASE.format(duration=duration,
                                                    output_interval=output_interval))
    values = [1000.0 * k for k in range(n)]
    p = tmp_path / name
    p.write_text(f"""
[sweep]
name = "faults"
scenario = "base.toml"
[[sweep.axes]]
path = "suspension.front.anti_roll_bar_rate"
values = {values}
[outputs]
metrics = ["distance_m"]
""")
    return p


def _cases(out: Path) -> set[str]:
    d = out / "cases"
    return {p.stem for p in d.glob("case_*.json")} if d.exists() else set()


def _rows(out: Path) -> list[dict]:
    return list(csv.DictReader((out / "summary.csv").open()))


def _cli(f, out, *extra) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "vehicle.cli", "sweep", str(f), "--out",
                             str(out), *extra], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def _wait(cond, timeout: float = 120.0, what: str = "") -> None:
    deadline = time.time() + timeout
    while time.time() < deadline:
        if cond():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def _workers(proc) -> list[psutil.Process]:
    try:
        return [c for c in psutil.Process(proc.pid).children(recursive=True)
                if "python" in c.name().lower()]
    except psutil.NoSuchProcess:
        return []


# ------------------------------------------------------------------------ files on disk --
def test_truncated_empty_and_foreign_case_files_run_again(tmp_path):
    """A truncated, an empty and another sweep's case file are not counted as done: --resume
    sets them aside (cases/invalid/) and runs those cases again; the finished one stays.
    (And, as before, serial and process runs write byte-identical summaries.)"""
    f = _files(tmp_path, 4, duration=0.1)
    out = tmp_path / "o"
    run_sweep(f, out, mode="serial", quiet=True)
    # kept: a rerun, in another mode, gives a byte-identical summary
    run_sweep(f, tmp_path / "again", mode="processes", workers=2, quiet=True)
    assert (tmp_path / "again" / "summary.csv").read_bytes() == \
        (out / "summary.csv").read_bytes()
    cases = out / "cases"
    good = (cases / "case_00003.json").read_text()
    text = (cases / "case_00000.json").read_text()
    (cases / "case_00000.json").write_text(text[: len(text) // 2])   # truncated
    (cases / "case_00001.json").write_text("")                       # empty
    foreign = json.loads((cases / "case_00002.json").read_text())
    foreign["case"] = {"suspension.front.anti_roll_bar_rate": 123.0}  # not this sweep's case
    (cases / "case_00002.json").write_text(json.dumps(foreign))
    res = run_sweep(f, out, mode="serial", resume=True, quiet=True)
    assert res["ran"] == 3 and res["finished"] == 4 and res["failed"] == 0
    assert len(list((cases / "invalid").iterdir())) == 3
    assert (cases / "case_00003.json").read_text() == good
    for p in cases.glob("case_*.json"):
        json.loads(p.read_text())
    assert [r["status"] for r in _rows(out)] == ["ok"] * 4


def test_atomic_writes_fsync_and_files_follow_the_umask(tmp_path, monkeypatch):
    """Every result file is fsynced (file and folder) before it counts, and its mode is
    0666 & ~umask, as files made by open() (with umask 027: 0640)."""
    from vehicle import userio

    synced = []
    real = os.fsync
    monkeypatch.setattr(userio.os, "fsync", lambda fd: (synced.append(fd), real(fd))[1])
    f = _files(tmp_path, 1)
    old = os.umask(0o027)
    try:
        run_sweep(f, tmp_path / "o", mode="serial", quiet=True)
        from vehicle.scenario_run import run_scenario

        run_scenario(tmp_path / "base.toml", tmp_path / "run", quiet=True)
    finally:
        os.umask(old)
    for p in [tmp_path / "o" / "cases" / "case_00000.json", tmp_path / "o" / "summary.csv",
              tmp_path / "o" / "manifest.json", tmp_path / "run" / "channels.csv",
              tmp_path / "run" / "result.npz", tmp_path / "run" / "summary.json"]:
        assert p.stat().st_mode & 0o777 == 0o640, (p, oct(p.stat().st_mode))
    assert (tmp_path / "run").stat().st_mode & 0o777 == 0o750
    assert len(synced) >= 2 * 7  # each file and its folder


def test_a_second_sweep_into_the_same_folder_is_refused(tmp_path, capsys):
    """While a sweep holds its folder, another sweep there (another process, or another
    thread of this one) is refused with the holder's pid and writes nothing; the kernel
    releases the lock when the holder is killed, so the folder can be resumed at once."""
    f = _files(tmp_path, 2, duration=60.0)  # longer than the check takes, on any machine
    out = tmp_path / "o"
    out.mkdir()
    with folder_lock(out):
        with pytest.raises(SweepError, match=r"in use by another sweep"):
            run_sweep(f, out, mode="serial", quiet=True)
    proc = _cli(f, out, "--mode", "serial")
    try:
        _wait(lambda: (out / ".lock").exists() and (out / ".lock").read_text().strip()
              == str(proc.pid) and (out / "manifest.json").exists(),
              what="the first sweep's lock")
        manifest = (out / "manifest.json").read_text()
        from vehicle.cli import main

        assert main(["sweep", str(f), "--out", str(out), "--resume"]) == 2
        err = capsys.readouterr().err
        assert f"in use by another sweep (pid {proc.pid})" in err and len(
            err.strip().splitlines()) == 1
        assert proc.poll() is None, "the first sweep ended before the check"
        assert (out / "manifest.json").read_text() == manifest
    finally:
        proc.kill()
        proc.wait(timeout=30)
    with folder_lock(out):  # free at once
        pass


def test_resume_into_a_folder_of_another_sweep_is_refused(tmp_path):
    f = _files(tmp_path, 2)
    run_sweep(f, tmp_path / "o", mode="serial", quiet=True)
    g = _files(tmp_path, 3, name="other.toml")
    with pytest.raises(SweepError, match="holds another sweep"):
        run_sweep(g, tmp_path / "o", mode="serial", resume=True, quiet=True)


# --------------------------------------------------------------------- worker processes --
def test_a_worker_death_is_charged_to_its_own_case_only(tmp_path, monkeypatch):
    """A case that kills its worker every time fails after three deaths ("worker process
    died 3 times"); every other case, pending or running while the pool lost a worker,
    finishes normally (before, each break charged every pending case a death)."""
    poison = 2000.0
    real = sweep_mod.run_case

    def run_case(base_raw, path, case, metrics, th):
        if any(o.value == poison for o in case):
            os._exit(9)  # the worker dies (the forked workers see this patch)
        return real(base_raw, path, case, metrics, th)

    monkeypatch.setattr(sweep_mod, "run_case", run_case)
    f = _files(tmp_path, 6)
    res = run_sweep(f, tmp_path / "o", mode="processes", workers=2, quiet=True)
    assert res["finished"] == 5 and res["failed"] == 1
    err = json.loads((tmp_path / "o" / "failed" / "case_00002.json").read_text())["error"]
    assert "worker process died 3 times" in err and "exit code 9" in err
    assert [r["status"] for r in _rows(tmp_path / "o")] == ["ok", "ok", "failed", "ok", "ok",
                                                             "ok"]


@pytest.mark.slow
def test_kill9_of_the_parent_leaves_no_worker_and_loses_only_cases_in_flight(tmp_path):
    """A worker killed mid-case: its case runs again in a new worker. Then kill -9 of the
    sweep process: its two workers exit within a second or two (they watch their parent);
    the finished cases are on disk; --resume runs only the rest."""
    f = _files(tmp_path, 5, duration=30.0)   # still running when the workers are checked
    out = tmp_path / "o"
    proc = _cli(f, out, "--mode", "processes", "--workers", "2")
    _wait(lambda: len(_workers(proc)) == 2, what="two workers")
    first = _workers(proc)[0]
    first.send_signal(signal.SIGKILL)
    _wait(lambda: len(_cases(out)) >= 2, what="two finished cases")
    workers = _workers(proc)
    assert len(workers) == 2 and first not in workers
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    gone, alive = psutil.wait_procs(workers, timeout=5)
    assert not alive, f"orphaned workers: {alive}"
    done = _cases(out)
    res = run_sweep(f, out, mode="processes", workers=2, resume=True, quiet=True)
    assert res["ran"] == 5 - len(done) and res["finished"] == 5
    assert [r["status"] for r in _rows(out)] == ["ok"] * 5


@pytest.mark.slow
def test_fleet_batches_survive_a_killed_worker_and_a_killed_parent(tmp_path):
    """Fleet mode, one worker, batches of two cars. The worker killed mid-batch: the batch is
    split and run again car by car, nothing fails. Then the parent killed with kill -9
    during the next batch: the worker goes too, the finished cases are on disk, only the
    batch in flight is lost, and --resume runs just that."""
    # long enough that a batch is still running a second after the worker starts (a 2-car
    # batch steps 60 s in about 1.5 s; the compiled callback comes with the fork)
    f = _files(tmp_path, 4, duration=60.0)
    out = tmp_path / "o"
    proc = _cli(f, out, "--mode", "fleet", "--workers", "1", "--fleet-size", "2")
    try:
        _wait(lambda: len(_workers(proc)) == 1, what="the fleet worker")
        time.sleep(1.0)
        first = _workers(proc)[0]
        first.send_signal(signal.SIGKILL)
        _wait(lambda: len(_cases(out)) >= 2, what="the split batch")
        workers = _workers(proc)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    _, alive = psutil.wait_procs(workers, timeout=5)
    assert not alive and first not in workers
    done = _cases(out)
    assert {"case_00000", "case_00001"} <= done and not list((out / "failed").iterdir())
    res = run_sweep(f, out, mode="fleet", workers=1, fleet_size=2, resume=True, quiet=True)
    assert res["ran"] == 4 - len(done) and res["finished"] == 4 and res["failed"] == 0


@pytest.mark.slow
def test_ctrl_c_stops_a_fleet_batch_at_once(tmp_path):
    """Ctrl-C during a long fleet batch does not wait for the batch: the sweep stops within
    a few seconds (the batch would take much longer), exits 130 with one line, writes
    summary.csv (the cases "not run"), and --resume finishes them."""
    f = _files(tmp_path, 4, duration=60.0)
    out = tmp_path / "o"
    proc = _cli(f, out, "--mode", "fleet", "--workers", "1")
    _wait(lambda: len(_workers(proc)) == 1 and (out / "manifest.json").exists(),
          what="the fleet worker")
    time.sleep(1.0)
    t0 = time.time()
    proc.send_signal(signal.SIGINT)
    code = proc.wait(timeout=60)
    stopped_in = time.time() - t0
    err = proc.stderr.read()
    assert code == 130 and stopped_in < 8.0, (code, stopped_in, err)
    assert "Traceback" not in err and "--resume" in err.strip().splitlines()[-1]
    assert [r["status"] for r in _rows(out)] == ["not run"] * 4
    assert not _workers(proc)


@pytest.mark.slow
def test_second_ctrl_c_stops_at_once_without_a_traceback(tmp_path):
    """Serial mode: the first Ctrl-C lets the running case finish, a second abandons it at
    once; exit 130, one line, no traceback; nothing of the abandoned case is on disk and
    --resume would run it (the summary says "not run")."""
    # a case far longer than the test waits (1200 s take about 16 s compiled; sampled at
    # 10 Hz to keep the record small)
    f = _files(tmp_path, 2, duration=1200.0, output_interval=0.1)
    out = tmp_path / "o"
    proc = _cli(f, out, "--mode", "serial")
    _wait(lambda: (out / "manifest.json").exists(), what="the sweep to start")
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    time.sleep(1.5)
    # two signals that arrive while Python waits in C code (building the model) count as one,
    # so keep pressing until the sweep is gone (late presses are ignored while it exits)
    deadline = time.time() + 30
    while proc.poll() is None and time.time() < deadline:
        proc.send_signal(signal.SIGINT)
        time.sleep(0.5)
    code = proc.wait(timeout=60)
    err = proc.stderr.read()
    assert code == 130, err
    last = err.strip().splitlines()[-1]
    assert "Traceback" not in err and last.startswith("vehicle sweep: interrupted at once"), err
    assert not _cases(out) and [r["status"] for r in _rows(out)] == ["not run"] * 2
