"""The command line and scenario files: end to end as a user runs them, and their errors."""
from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vehicle import paths
from vehicle.cli import main
from vehicle.scenario import ScenarioError, list_scenarios, load_scenario
from conftest import assert_scenario_error, write_text

ROOT = Path(__file__).resolve().parents[1]


def test_info_json_matches_derived(capsys):
    from vehicle.derived import derive
    from vehicle.params import load_preset

    assert main(["info", "sedan", "--json", "--set", "suspension.front.spring_rate=30000"]) == 0
    printed = json.loads(capsys.readouterr().out)
    d = derive(load_preset("sedan", ["suspension.front.spring_rate=30000"]))
    assert printed["front"]["ride_frequency_hz"] == pytest.approx(d.front.ride_frequency_hz)
    # the override really changed the car: sqrt(30000/24453) higher spring -> higher ride freq
    base = derive(load_preset("sedan"))
    assert printed["front"]["ride_frequency_hz"] > base.front.ride_frequency_hz * 1.05


def test_bad_override_is_a_clear_error(capsys):
    assert main(["info", "sedan", "--set", "suspension.front.spring_rat=1"]) == 2
    err = capsys.readouterr().err
    assert "spring_rat" in err and "spring_rate" in err


def test_every_shipped_scenario_parses_and_lists():
    rows = list_scenarios()
    assert len(rows) == len(list(paths.scenarios_dir().glob("*.toml")))
    for name, desc, path in rows:
        assert desc, f"{path} has no description"
        assert name == path.stem, f"{path}: scenario name {name!r} differs from the file name"




@pytest.mark.parametrize("text, needle", [
    ("[scenario]\nname='x'\nduraton=1\n", "did you mean 'duration'"),
    ("[scenario]\nname='x'\n[raod]\n", "unknown section [raod]"),
    ("[scenario]\nname='x'\nduration=-1\n", "must be > 0"),
    ("[scenario]\nname='x'\ntimestep=0.05\n", "too coarse"),
    ("[scenario]\nname='x'\n[driver]\nsteer={type='sinus', amplitude=1}\n", "did you mean 'sine'"),
    ("[scenario]\nname='x'\n[vehicle.set]\n'suspension.front.sprng_rate'=1\n", "spring_rate"),
    ("[scenario]\nname='x'\n[road]\nfeatures=[{type='round_top', x_start=1, length=3.7}]\n",
     "missing ['height']"),
])
def test_scenario_errors_name_file_line_and_key(tmp_path, text, needle):
    assert_scenario_error(tmp_path, text, needle)


def test_unknown_key_error_gives_the_line(tmp_path):
    p = write_text(tmp_path, "[scenario]\nname = 'x'\n\n[initial]\nspeed = 1\nsped = 2\n")
    with pytest.raises(ScenarioError, match=r"s\.toml:6: unknown key 'sped'"):
        load_scenario(p)


def test_run_writes_results_and_summary(tmp_path):
    """`vehicle run` as a user types it: a subprocess, the console script's module."""
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "vehicle.cli", "run", "straight_72kmh", "--out",
                           str(out), "--set", "suspension.rear.anti_roll_bar_rate=0"],
                          capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    # 5 s at 20 m/s with a speed controller holding 20 m/s: 100 m within 1 %
    assert summary["distance_m"] == pytest.approx(100.0, rel=0.01)
    assert abs(summary["lateral_offset_m"]) < 0.05
    header = (out / "channels.csv").read_text().splitlines()[0]
    assert header.startswith("time [s],x [m]")
    meta = json.loads((out / "meta.json").read_text())
    assert meta["vehicle"]["suspension"]["rear"]["anti_roll_bar_rate"] == 0.0


def test_scenario_degrees_at_the_edge(tmp_path):
    """units='deg' converts once at the edge: 1.146 deg is 0.02 rad at the road wheels."""
    p = write_text(tmp_path, "[scenario]\nname='d'\nduration=0.5\n[initial]\nspeed=10\n[driver]\n"
               "speed=10\nsteer={type='step', value=1.1459156, units='deg', t0=0.1}\n")
    s = load_scenario(p)
    drv = s.driver(s.vehicle())
    assert drv.steering.road_wheel_angle(0.2) == pytest.approx(0.02, rel=1e-6)
    assert drv.steering.road_wheel_angle(0.05) == 0.0


def test_steering_wheel_input_uses_the_ratio(tmp_path):
    p = write_text(tmp_path, "[scenario]\nname='d'\n[driver]\n"
               "steer={type='constant', value=0.32, at='steering_wheel'}\n")
    s = load_scenario(p)
    params = s.vehicle()
    drv = s.driver(params)
    assert drv.steering.road_wheel_angle(1.0) == pytest.approx(0.32 / params["steering.ratio"])
