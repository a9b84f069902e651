"""The state at t = 0 is complete (vehicle.simulate: reset, run).

After ``reset(speeds=v)`` the drivers' first observation, the tyre outputs and every channel
are those of the car at that instant: the CG velocity (MuJoCo's subtree velocities, which
mj_forward alone leaves at zero) is v, the tyre kernel has run, and a car cruising at its
start speed starts in equilibrium. References: the speed given to reset; Newton for a car
at constant speed (ax = 0); each channel's own continuation from its next samples.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from vehicle.drivers import cruise
from vehicle.results import UNITS
from vehicle.road import Road

#: below this, in the channel's unit, a first-sample jump is rounding (cf. the regression
#: tool's floors): 1e-9 of a typical magnitude
FLOOR = 1e-9


@pytest.fixture(scope="module")
def flat(make_sim):
    return make_sim()


@pytest.mark.parametrize("speed", [20 / 3.6, 72 / 3.6, 130 / 3.6])
def test_first_observation_has_the_reset_speed(flat, speed):
    flat.reset(speeds=speed)
    obs = flat.observations()[0]
    assert obs["vx"] == pytest.approx(speed, rel=1e-9)
    assert obs["vy"] == pytest.approx(0.0, abs=1e-9)
    # the tyre kernel ran at reset: loads carry the car (Newton, vertical; 1 %: the unsprung
    # parts' share of the static deflections is exact, the rest is the settling at t = 0)
    fz = flat.pipeline.out[:, 0].sum()
    assert fz == pytest.approx(flat.car_index[0].mass * 9.80665, rel=0.01)


@pytest.mark.parametrize("speed,grade", [(72 / 3.6, 0.0), (20 / 3.6, 0.0), (15.0, 0.05)])
def test_cruise_starts_in_equilibrium(make_sim, speed, grade):
    sim = make_sim(Road(grade=grade))
    sim.reset(speeds=speed)
    r = sim.run(2.0, cruise(speed * math.cos(math.atan(grade))), output_dt=0.005)
    ax = r["ax"]
    # the brief's 0.05 m/s^2 from t = 0 (before: a 3.07 m/s^2 spike from an observed vx = 0
    # and 0.14 m/s^2 of unopposed rolling resistance while the speed controller wound up)
    assert np.max(np.abs(ax)) <= 0.05, (np.argmax(np.abs(ax)), np.max(np.abs(ax)))
    # the controller's first torque holds the speed: the rolling-resistance moments (and the
    # slope) at the loaded radius; on the flat Cr m g r within 3 % (the radius between the
    # loaded and the rolling one, 1.3 % apart, and the load shift under drive)
    p = sim.cars[0].params
    if grade == 0.0:
        m = sim.car_index[0].mass
        hold = p["tyre.fiala.rolling_resistance"] * m * 9.80665 * p["tyre.fiala.unloaded_radius"]
        assert r["drive_command"][0] == pytest.approx(hold, rel=0.03)


def test_every_channel_starts_continuously(flat):
    flat.reset(speeds=20.0)
    r = flat.run(0.5, cruise(20.0), output_dt=0.005)
    jumps = {}
    for name in r.names():
        c = r[name]
        first = abs(c[0] - (2 * c[1] - c[2]))          # the second difference at sample 1
        later = float(np.max(np.abs(np.diff(c[1:60], 2))))
        scale = max(float(np.max(np.abs(c))), 1.0)
        # a first sample off its continuation shows as a second difference well above the
        # ones that follow (a smooth start has them alike: factor 3)
        if first > 3 * later + FLOOR * scale:
            jumps[name] = (float(c[0]), float(c[1]), float(c[2]), UNITS.get(name, ""))
    assert not jumps, jumps


def test_summary_peak_ax_of_the_straight_run(tmp_path):
    from vehicle.scenario_run import run_scenario

    _result, summ = run_scenario("straight_72kmh", tmp_path / "s", quiet=True)
    assert summ["peak_abs_ax_m_per_s2"] <= 0.05
