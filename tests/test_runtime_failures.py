"""Failures while a command runs end in one line and a non-zero exit, leaving nothing
half-written: a diverging simulation (exit 3), a closed output pipe (141), Ctrl-C (130).
(The bad inputs found before anything runs: tests/test_bad_inputs.py; sweeps' faults:
tests/test_sweep_faults.py.)"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

from vehicle import paths
from vehicle.cli import main

STEP = """[scenario]
name = "step"
duration = 3.0
[road]
features = [{ type = "step", x_start = 8.0, length = 1.0, height = 0.45 }]
[initial]
speed_kmh = 30.0
[driver]
speed_kmh = 30.0
"""


def test_a_diverging_run_is_one_line_and_its_record_is_complete(tmp_path, capsys):
    """A 0.45 m step at 30 km/h: the tyre would deflect past its radius, the kernel stops
    the run (vehicle.simulate): exit 3 and one line naming it; the output folder holds the
    run up to the last plausible sample and diverged.json, moved into place complete (no
    temporary folder left)."""
    (tmp_path / "s.toml").write_text(STEP)
    out = tmp_path / "out"
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(out)]) == 3
    err = [ln for ln in capsys.readouterr().err.strip().splitlines() if "warning" not in ln]
    assert len(err) == 1 and "Traceback" not in err[0], err
    assert err[0].startswith("vehicle run: error: the simulation diverged") and "t = " in err[0]
    assert (out / "diverged.json").exists() and (out / "result.npz").exists()
    assert not list(tmp_path.glob(".out*"))


def test_a_closed_output_pipe_is_one_line(tmp_path):
    """``vehicle tyre ... --json | head``: the reader is gone before the command prints; exit
    141 and one line on stderr, no BrokenPipeError traceback (also none at exit)."""
    tir = paths.presets_dir() / "sedan.tir"
    proc = subprocess.Popen([sys.executable, "-m", "vehicle.cli", "tyre", str(tir), "--fz",
                             "4000", "--alpha", "0.05", "--json"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    proc.stdout.close()  # as `head` does once it has read enough
    err = proc.stderr.read()
    assert proc.wait(timeout=120) == 141, err
    assert "Traceback" not in err and "Exception ignored" not in err, err
    assert err.strip() == "vehicle tyre: output closed early (broken pipe)"


def test_ctrl_c_during_a_run_is_one_line_and_leaves_nothing(tmp_path):
    """Ctrl-C while a scenario runs: exit 130, one line, and no output folder (the results
    are written only when complete)."""
    out = tmp_path / "out"
    # the plain-Python kernels (VEHICLE_NO_JIT=1) step about a hundred times slower, so the
    # run is still stepping when the signal comes, however fast the compiled path gets
    env = dict(os.environ, VEHICLE_NO_JIT="1")
    proc = subprocess.Popen([sys.executable, "-m", "vehicle.cli", "run", "iso4138_r40_left",
                             "--out", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    # imported, the scenario loaded, the model built, stepping: 30 s leaves room for a loaded
    # machine (a signal during the imports is not the CLI's to handle) and is far from the
    # run's end (minutes with the plain-Python kernels)
    time.sleep(30.0)
    proc.send_signal(signal.SIGINT)
    code = proc.wait(timeout=60)
    err = proc.stderr.read().strip()
    assert code == 130, err
    assert err == "vehicle run: interrupted; nothing half-written was kept"
    assert not out.exists() and not list(tmp_path.glob(".out*"))
