"""The tyre's deflection states in the MuJoCo step: no spurious wheel-spin oscillation.

The slip-deflection spring C/sigma against the wheel's spin inertia is a ~20 Hz mode that
the explicit update of MuJoCo's activations would make grow below |V_x| = R^2 C dt / I
(5.5 m/s for the sedan at 1 ms) without the carcass damping of vehicle/contact/__init__.py. Cruising
at constant speed, the rear tyre force must then be steady: its mean is the rolling
resistance the driven axle overcomes, and its fluctuation a small fraction of that.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from vehicle.drivers import cruise
from vehicle.simulate import Simulation, make_car


@pytest.fixture(scope="module")
def sim():
    return Simulation(make_car("sedan"))


@pytest.mark.parametrize("speed", [1.0, 2.0, 4.0, 5.56, 10.0])
def test_cruise_has_no_wheel_spin_oscillation(sim, speed):
    sim.reset(speeds=speed)
    r = sim.run(3.0, cruise(speed), output_dt=0.001)
    sel = r["time"] > 1.5
    fx = r["fx_rl"][sel] + r["fx_rr"][sel]
    p = sim.cars[0].params
    # the undriven front wheel rolls against its rolling-resistance moment Cr Fz R0 alone,
    # so its tyre pulls back by Cr Fz R0 / (R0 - deflection), within 2 %
    cr, r0 = p["tyre.fiala.rolling_resistance"], p["tyre.fiala.unloaded_radius"]
    fz_f, defl = r["fz_fl"][sel].mean(), r["deflection_fl"][sel].mean()
    assert r["fx_fl"][sel].mean() == pytest.approx(-cr * fz_f * r0 / (r0 - defl), rel=0.02)
    # fluctuations below 1 % of the axle's friction force mu Fz (they were 1.9 kN peak
    # before the carcass damping, i.e. ~40 %)
    mu_fz = p["tyre.fiala.umax"] * (r["fz_rl"][sel].mean() + r["fz_rr"][sel].mean())
    assert fx.std() < 0.01 * mu_fz
    om = r["omega_rl"][sel]
    assert om.std() < 0.005 * om.mean()
