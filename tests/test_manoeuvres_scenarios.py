"""Invariants over every scenario file in scenarios/ (the dm_control habit), and the
validation of the keys the manoeuvre library adds ([metrics], [course], driver.path, ...).

Every scenario loads, runs a short variant without MuJoCo warnings, gives the same bits
twice (run, reset, run again on one model: building a model with a fine heightfield costs
more than the run) and finite channels, and its summary (with the manoeuvre metrics it
names) is computed without an exception.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from vehicle import metrics, paths
from vehicle.scenario import ScenarioError, list_scenarios, load_scenario
from conftest import assert_scenario_error, write_text

SHORT = 0.4  # s of each scenario in the invariant tests
ALL = [p.stem for p in sorted(paths.scenarios_dir().glob("*.toml"))]


@pytest.mark.parametrize("name", ALL)
def test_scenario_short_run_is_clean_deterministic_and_finite(name):
    sc = load_scenario(name).with_changes(duration=SHORT)
    sim = sc.simulation()
    a = sc.run(simulation=sim)
    b = sc.run(simulation=sim)
    assert a.meta["mujoco_warnings"] == {}, a.meta["mujoco_warnings"]
    assert a.time[-1] == pytest.approx(SHORT)
    for ch, v in a.channels.items():
        assert np.all(np.isfinite(v)), f"{name}: channel {ch} not finite"
        assert np.array_equal(v, b.channels[ch]), f"{name}: channel {ch} differs between runs"
    summ = metrics.summary(a)           # manoeuvre metrics may report an error on 0.4 s,
    json.dumps(summ, default=str)       # but must not raise, and must be JSON-able
    for key in load_scenario(name).metrics_spec:
        assert any(k.startswith(key + ".") for k in summ), key


def test_every_manoeuvre_metric_is_used_by_a_shipped_scenario():
    from vehicle.manoeuvres import METRICS

    used = set()
    for name in ALL:
        used |= set(load_scenario(name).metrics_spec)
    assert used == set(METRICS)


def test_the_listing_shows_the_new_scenarios():
    names = {n for n, _, _ in list_scenarios()}
    for needed in ("iso3888_1_80kmh", "iso3888_2_60kmh", "iso4138_r40_left", "iso4138_r40_right",
                   "iso4138_r100_left", "iso4138_r100_right", "iso7401_step_steer_80kmh",
                   "fmvss126_sis_80kmh", "fmvss126_swd_80kmh", "braking_threshold_100kmh",
                   "braking_ideal_split_100kmh", "hump_sinusoidal_20kmh", "hump_flat_top_40kmh",
                   "hump_split_30kmh"):
        assert needed in names


def test_cones_of_a_course_for_the_renderer():
    sc = load_scenario("iso3888_1_80kmh")
    cones = sc.cones()
    assert len(cones) > 40 and all(len(c) == 2 for c in cones)
    assert min(x for x, _ in cones) == pytest.approx(30.0)      # track from x = 30 m
    assert load_scenario("step_steer_80kmh").cones() == []
    r = sc.with_changes(duration=0.1).run()
    assert r.meta["cones"] == [list(c) for c in cones]


def test_with_changes_sets_and_removes_keys():
    sc = load_scenario("iso3888_1_80kmh")
    fast = sc.with_changes(**{"initial.speed_kmh": 90.0, "driver.speed_kmh": 90.0})
    assert fast.initial_speed == pytest.approx(25.0)
    assert sc.initial_speed == pytest.approx(80 / 3.6)          # the original is unchanged
    gone = sc.with_changes(**{"metrics.iso3888": None})
    assert gone.metrics_spec == {}
    with pytest.raises(ScenarioError, match="initial.speed_kmh"):
        sc.with_changes(**{"initial.speed_kmh": "fast"})


def test_a_reused_simulation_gives_the_same_bits():
    sc = load_scenario("iso7401_step_steer_80kmh").with_changes(duration=1.5)
    sim = sc.simulation()
    a = sc.run(simulation=sim)
    sc.with_changes(duration=0.5, **{"driver.steer.value": -40.0}).run(simulation=sim)
    b = sc.run(simulation=sim)
    assert all(np.array_equal(a[n], b[n]) for n in a.names())




@pytest.mark.parametrize("text, needle", [
    ("[scenario]\nname='x'\n[metrics]\niso7041_step=true\n", "did you mean 'iso7401_step'"),
    ("[scenario]\nname='x'\n[metrics]\niso4138={ay_mx=3}\n", "unknown option 'ay_mx'"),
    ("[scenario]\nname='x'\n[metrics]\niso4138='yes'\n", "true, false or a table"),
    ("[scenario]\nname='x'\n[course]\ntype='iso3888_3'\n", "valid: iso3888_1, iso3888_2"),
    ("[scenario]\nname='x'\n[course]\ntype='circle'\n", "needs radius"),
    ("[scenario]\nname='x'\n[course]\ntype='circle'\nradius=40\ndirection='up'\n",
     "'left' or 'right'"),
    ("[scenario]\nname='x'\n[course]\ntype='circle'\nradius=40\noffset=3\n",
     "does not apply to a circle"),
    ("[scenario]\nname='x'\n[driver.path]\nline='course'\n", "needs a [course]"),
    ("[scenario]\nname='x'\n[course]\ntype='circle'\nradius=40\n[driver]\nsteer=0.1\n"
     "[driver.path]\nline='course'\n", "not both"),
    ("[scenario]\nname='x'\n[driver.path]\nline='circle'\nradius=40\nmethod='carrot'\n",
     "pure_pursuit"),
    ("[scenario]\nname='x'\n[driver.path]\nline='circle'\nradius=40\npreview=1\n",
     "unknown key 'preview'"),
    ("[scenario]\nname='x'\n[driver]\nbrake={type='constant', value=0.5, units='g'}\n",
     "'fraction'"),
    ("[scenario]\nname='x'\n[driver]\nspeed={type='ramp', rate=1, units='deg'}\n",
     "no units key"),
    ("[scenario]\nname='x'\n[driver]\nrelease_x='entry'\n", "must be a number"),
])
def test_new_keys_are_validated_with_file_and_line(tmp_path, text, needle):
    assert_scenario_error(tmp_path, text, needle)


def test_error_names_the_line_of_a_bad_metric_option(tmp_path):
    p = write_text(tmp_path, "[scenario]\nname = 'x'\n\n[metrics]\nbraking = true\n"
               "iso4138 = { ay_min = 1, ay_mx = 3 }\n")
    with pytest.raises(ScenarioError, match=r"s\.toml:6: unknown option 'ay_mx'"):
        load_scenario(p)


def test_speed_profiles_fraction_torques_and_release(tmp_path):
    p = write_text(tmp_path, "[scenario]\nname='x'\n[driver]\n"
               "speed_kmh={type='ramp', rate=3.6, offset=36.0}\nrelease_time=2.0\n")
    s = load_scenario(p)
    drv = s.driver(s.vehicle())
    drv.reset(1000.0, 0.3)
    target = drv.longitudinal.inner.target
    assert target(0.0) == pytest.approx(10.0) and target(5.0) == pytest.approx(15.0)
    obs = {"t": 2.5, "x": 0.0, "y": 0.0, "yaw": 0.0, "vx": 1.0, "vy": 0.0, "yaw_rate": 0.0}
    assert drv.command(2.5, obs)[1:] == (0.0, 0.0)
    p = write_text(tmp_path, "[scenario]\nname='x'\n[driver]\n"
               "brake={type='constant', value=0.25, units='fraction'}\n")
    s = load_scenario(p)
    params = s.vehicle()
    drv = s.driver(params)
    assert drv.longitudinal.brake(1.0) == pytest.approx(0.25 * params["brakes.max_torque"])


def test_summary_json_of_a_run_holds_the_manoeuvre_metrics(tmp_path):
    from vehicle.cli import main

    out = tmp_path / "run"
    assert main(["run", "iso7401_step_steer_80kmh", "--out", str(out)]) == 0
    summ = json.loads((out / "summary.json").read_text())
    rt = summ["iso7401_step.yaw_rate_response_time_s"]
    assert 0.05 < rt < 1.0 and math.isfinite(rt)
    assert "iso7401_step.lateral_acceleration_overshoot" in summ
