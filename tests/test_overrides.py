"""One override language (vehicle.overrides) for the command line, sweep files and Python,
for vehicle and scenario keys alike, with the same errors everywhere; and the small API
fixes that go with it (the CSV steer table, simulate(make_car(...)))."""
from __future__ import annotations

import json
import pathlib
import re

import numpy as np
import pytest

from vehicle import overrides as ovl
from vehicle.cli import main
from vehicle.params import ParameterError, load_preset
from vehicle.scenario import ScenarioError, load_scenario
from vehicle.sweep import SweepError, case_scenario, from_dict
from vehicle.userio import InputError


# -------------------------------------------------------------------------------- grammar --
@pytest.mark.parametrize("text, path, value", [
    ("suspension.front.spring_rate=30000", "suspension.front.spring_rate", 30000),
    ("a.b = 1.5e4", "a.b", 15000.0),
    ("tyre.transient=false", "tyre.transient", False),
    ('suspension.front.type="double_wishbone"', "suspension.front.type", "double_wishbone"),
    ("suspension.front.type=double_wishbone", "suspension.front.type", "double_wishbone"),
    ("road.features.0.height=0.05", "road.features.0.height", 0.05),
    ("driver.steer.values=[0.0, 0.01]", "driver.steer.values", [0.0, 0.01]),
    ('driver.steer={type="step", value=0.02}', "driver.steer", {"type": "step",
                                                                "value": 0.02}),
    ("meta.description=a car with = in it", "meta.description", "a car with = in it"),
])
def test_grammar(text, path, value):
    ov = ovl.parse_item(text)
    assert (ov.path, ov.value) == (path, value)


@pytest.mark.parametrize("text", ["spring_rate", "a..b=1", "=3", ".a=1", "a.=1", "a b=1",
                                  "a.-1=2"])
def test_malformed_overrides(text):
    with pytest.raises(ovl.OverrideError) as exc:
        ovl.parse_item(text)
    assert text.split("=")[0].strip() in str(exc.value) or "PATH=VALUE" in str(exc.value)


# ------------------------------------------------------------ one key, three contexts --
def _sweep(axis: str, values: list) -> dict:
    return {"sweep": {"name": "t", "scenario": "hump_split_20kmh",
                      "axes": [{"path": axis, "values": values}]}}


def _case(axis: str, value):
    sw = from_dict(_sweep(axis, [value]))
    return case_scenario(sw.base_raw, sw.base_path, sw.overrides(0))


@pytest.mark.parametrize("key, value, check", [
    ("suspension.front.anti_roll_bar_rate", 0.0,
     lambda sc: sc.vehicle()["suspension.front.anti_roll_bar_rate"] == 0.0),
    ("vehicle.suspension.front.anti_roll_bar_rate", 0.0,
     lambda sc: sc.vehicle()["suspension.front.anti_roll_bar_rate"] == 0.0),
    ("initial.speed_kmh", 36.0, lambda sc: sc.initial_speed == pytest.approx(10.0)),
    ("speed_kmh", 36.0, lambda sc: sc.initial_speed == pytest.approx(10.0)
     and sc.raw["driver"]["speed_kmh"] == 36.0),
    ("road.features.0.height", 0.05, lambda sc: sc.road.features[0].height == 0.05),
    ("road.friction", 0.7, lambda sc: sc.road.friction == 0.7),
    ("driver.steer", {"type": "step", "value": 0.02, "t0": 1.0},
     lambda sc: sc.driver().steering.road_wheel_angle(2.0) == pytest.approx(0.02)),
    ("scenario.duration", 2.0, lambda sc: sc.duration == 2.0),
])
def test_a_key_means_the_same_in_python_sweeps_and_on_the_command_line(key, value, check,
                                                                        tmp_path):
    """Python (Scenario.with_overrides / run overrides), a sweep axis and --set (as the CLI
    parses it) reach the same key with the same effect."""
    sc = load_scenario("hump_split_20kmh")
    via_python = sc.with_overrides({key: value})
    via_sweep = _case(key, value)
    text = json.dumps(value) if not isinstance(value, dict) else \
        "{" + ", ".join(f"{k} = {json.dumps(v)}" for k, v in value.items()) + "}"
    via_cli = load_scenario("hump_split_20kmh", ovl.parse([f"{key}={text}"], "command line"))
    for s in (via_python, via_sweep, via_cli):
        assert check(s), (key, s.raw)
    assert via_python.raw == via_sweep.raw == via_cli.raw


def test_the_command_line_reaches_scenario_and_vehicle_keys(tmp_path):
    """``vehicle run --set`` takes scenario keys (refused before) and vehicle keys with or
    without ``vehicle.`` (which --set refused before); the run records both."""
    out = tmp_path / "r"
    assert main(["run", "hump_split_20kmh", "--out", str(out), "--set", "scenario.duration=0.2",
                 "--set", "initial.speed_kmh=30", "--set", "driver.speed_kmh=30",
                 "--set", "vehicle.suspension.front.anti_roll_bar_rate=0",
                 "--set", "suspension.rear.anti_roll_bar_rate=0"]) == 0
    meta = json.loads((out / "meta.json").read_text())
    assert meta["vehicle"]["suspension"]["front"]["anti_roll_bar_rate"] == 0.0
    assert meta["vehicle"]["suspension"]["rear"]["anti_roll_bar_rate"] == 0.0
    raw = meta["scenario"]["raw"]
    assert raw["initial"]["speed_kmh"] == 30 and raw["scenario"]["duration"] == 0.2
    assert meta["duration"] == pytest.approx(0.2)
    from vehicle.results import Result

    vx = Result.read_csv(out / "channels.csv")["vx"][0]
    assert vx == pytest.approx(30 / 3.6, rel=0.01)  # the initial speed was applied


def _what(message: str) -> str:
    """A message without its origin: the text after the override's location."""
    for marker in ("(command line): ", "override 'initial.sped_kmh': ",
                   "= 40: ", "= 40.0: "):
        if marker in message:
            return message.split(marker, 1)[1]
    raise AssertionError(message)


def test_the_same_error_everywhere(tmp_path, capsys):
    """A misspelt key gives the same message after its origin from Python, a sweep axis and
    --set; only the origin differs, and each names where the key came from."""
    with pytest.raises(ScenarioError) as py:
        load_scenario("hump_split_20kmh").with_overrides({"initial.sped_kmh": 40})
    with pytest.raises(SweepError) as sw:
        from_dict(_sweep("initial.sped_kmh", [40]))
    assert main(["run", "hump_split_20kmh", "--out", str(tmp_path / "o"), "--set",
                 "initial.sped_kmh=40"]) == 2
    cli = capsys.readouterr().err.strip()
    assert "--set initial.sped_kmh=40 (command line)" in cli
    assert "Python override 'initial.sped_kmh'" in str(py.value)
    assert "axis 'initial.sped_kmh' = 40" in str(sw.value)
    texts = {_what(str(py.value)), _what(str(sw.value)), _what(cli)}
    assert len(texts) == 1, texts
    assert "did you mean 'speed_kmh'" in texts.pop()


@pytest.mark.parametrize("overrides, needle", [
    ({"initial.speed": 5.0}, "initial.speed would have no effect"),
    ({"road.features.3.height": 0.1}, "index 3 is out of range"),
    ({"road.features.x.height": 0.1}, "index it with a number"),
    ({"driver.speed_kmh.type": "step"}, "driver.speed_kmh is 20.0, not a table"),
    ({"mass.sprung_mass": 1000.0, "vehicle.mass.sprung_mass": 1100.0}, "again"),
    ({"tyre.linear.trail": 0.01}, "no effect"),
])
def test_overrides_that_would_do_nothing_or_clash_are_errors(overrides, needle):
    with pytest.raises(InputError) as exc:
        load_scenario("hump_split_20kmh").with_overrides(overrides)
    assert needle in str(exc.value)


def test_an_override_of_the_winning_unit_replaces_the_files_other_unit(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text("[scenario]\nname='t'\n[initial]\nspeed = 5.0\n[driver]\nspeed = 5.0\n")
    sc = load_scenario(p).with_overrides({"initial.speed_kmh": 36.0})
    assert sc.initial_speed == pytest.approx(10.0) and "speed" not in sc.raw["initial"]
    both = load_scenario(p).with_overrides({"speed_kmh": 72.0})
    assert both.initial_speed == pytest.approx(20.0)
    assert both.raw["driver"] == {"speed_kmh": 72.0}


def test_vehicle_only_commands_refuse_scenario_keys():
    with pytest.raises(ParameterError, match="scenario keys"):
        load_preset("sedan", {"initial.speed_kmh": 40})
    p = load_preset("sedan", ["vehicle.steering.ratio=18"])
    assert p["steering.ratio"] == 18.0 and load_preset("sedan", ["steering.ratio=18"]).raw \
        == p.raw


# ------------------------------------------------------------- the drivers.Path fix --
def test_the_documented_csv_steer_table_works(tmp_path):
    """``driver.steer = { type = "table", csv = "steer.csv" }`` reads the file beside the
    scenario (drivers.Path no longer hides pathlib.Path) and steers through its points,
    linearly between them and held after the last."""
    from vehicle import drivers

    from vehicle.drivers import profiles

    assert profiles.Path is pathlib.Path and issubclass(drivers.Polyline, drivers.ReferencePath)
    assert "Path" not in drivers.__all__
    (tmp_path / "steer.csv").write_text("time,value\n0.0,0.0\n1.0,0.02\n2.0,-0.01\n")
    p = tmp_path / "s.toml"
    p.write_text("[scenario]\nname='t'\nduration=3.0\n[initial]\nspeed_kmh=40\n[driver]\n"
                 "speed_kmh=40\nsteer = { type = 'table', csv = 'steer.csv' }\n")
    drv = load_scenario(p).driver()
    got = [drv.steering.road_wheel_angle(t) for t in (0.0, 0.5, 1.0, 1.5, 2.5)]
    assert got == pytest.approx([0.0, 0.01, 0.02, 0.005, -0.01], abs=1e-12)
    deg = tmp_path / "d.toml"
    deg.write_text(p.read_text().replace("csv = 'steer.csv'", "csv = 'steer.csv', units = 'deg'"))
    assert load_scenario(deg).driver().steering.road_wheel_angle(1.0) == pytest.approx(
        np.radians(0.02))


def test_simulate_takes_a_car_from_make_car():
    """simulate(make_car(...)) runs (it raised AttributeError) and gives the same numbers as
    simulate("sedan") with the same overrides."""
    from vehicle.simulate import make_car, simulate

    a = simulate(make_car("sedan", {"suspension.front.anti_roll_bar_rate": 0.0}),
                 duration=0.3, speed=10.0)
    b = simulate("sedan", duration=0.3, speed=10.0,
                 overrides={"suspension.front.anti_roll_bar_rate": 0.0})
    assert np.array_equal(a["vx"], b["vx"]) and np.array_equal(a["travel_fl"], b["travel_fl"])
    assert a.meta["vehicle"]["suspension"]["front"]["anti_roll_bar_rate"] == 0.0


def test_the_override_language_is_documented_once():
    """The grammar lives in vehicle.overrides' docstring; the README points to it."""
    doc = ovl.__doc__
    for word in ("path", "segment", "index", "value", "speed_kmh", "vehicle.", "no effect"):
        assert word in doc
    readme = (pathlib.Path(__file__).resolve().parents[1] / "README.md").read_text()
    assert "vehicle.overrides" in readme and re.search(r"--set", readme)
