"""What the contact kernel hands the tyre, against MuJoCo's own state and closed forms
(issue 20: the camber and the rolling radius had no check of their own).

* camber: the inclination of each wheel's plane (vehicle.conventions: positive when the
  wheel's top leans to the right, -y), computed here from MuJoCo's frame of the wheel body
  (its spin axis, the body's y axis, is unchanged by the spin) against the road normal;
* rolling radius: a free-rolling wheel spins at omega = V (1 + kappa) / R_e with the
  effective radius R_e = R0 - delta / 3 (vehicle.contact; Pacejka, Tire and Vehicle Dynamics,
  sec. 7.2: between R0 - delta / 3 and the loaded radius), delta the static deflection
  Fz / k_z from vehicle.derived's loads.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from vehicle import names
from vehicle.derived import derive
from vehicle.drivers import Constant, Driver, Steering
from vehicle.simulate import Simulation, make_car

CORNERS = ("fl", "fr", "rl", "rr")


def _wheel_axes(sim) -> dict:
    """World direction of each wheel's spin axis (the wheel body's y axis)."""
    m, d = sim.model, sim.data
    out = {}
    for c in CORNERS:
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, names.full("car", f"{c}/" +
                                                                      names.WHEEL))
        assert b >= 0, c
        out[c] = d.xmat[b].reshape(3, 3)[:, 1].copy()
    return out


@pytest.mark.parametrize("steer", [0.03, -0.03])
def test_camber_is_the_wheel_planes_inclination(steer):
    """A steady turn at 20 m/s: the camber the kernel used at the last step is asin(a . n)
    of MuJoCo's wheel axis a and the flat road's normal n = z (1e-5 rad: the state of the
    last step against the frame after it); the wheels roll with the body (equivalent
    suspension), so in a left turn (body rolled positive, right side down) every wheel's top
    leans right: gamma > 0, and the mirrored turn mirrors it."""
    sim = Simulation(make_car("sedan"))
    sim.reset(speeds=20.0)
    r = sim.run(2.5, Driver(Steering(Constant(steer))), 0.005)
    axes = _wheel_axes(sim)
    roll = r["roll"][-1]
    assert math.copysign(1.0, roll) == math.copysign(1.0, steer)
    assert abs(roll) > math.radians(1.0)
    for c in CORNERS:
        gamma = r[f"gamma_{c}"][-1]
        assert gamma == pytest.approx(math.asin(axes[c][2]), abs=1e-5), c
        assert math.copysign(1.0, gamma) == math.copysign(1.0, steer), c
        assert gamma == pytest.approx(roll, abs=0.1 * abs(roll)), c


def test_free_rolling_wheels_spin_at_v_over_the_effective_radius():
    """Coasting straight at 20 m/s: omega R_e = V (1 + kappa) at every wheel with R_e = R0 -
    delta / 3, delta = the static corner load over the tyre's vertical stiffness (0.3 %:
    the deflection changes with the small load transfer of the coast-down; R0 - delta / 2
    would be 1.4 % off). kappa is the free-rolling slip the rolling resistance asks for
    (under 1e-3)."""
    car = make_car("sedan")
    sim = Simulation(car)
    sim.reset(speeds=20.0)
    r = sim.run(1.0, Driver(), 0.01)
    d = derive(car.params)
    r0 = car.tyre.unloaded_radius
    kz = car.tyre.vertical_stiffness
    v = r["vx"][-1]
    for c, ax in zip(CORNERS, (d.front, d.front, d.rear, d.rear)):
        delta = ax.static_corner_load / kz
        kappa = r[f"kappa_{c}"][-1]
        assert abs(kappa) < 1e-3, c
        spin = r[f"omega_{c}"][-1]
        assert spin * (r0 - delta / 3.0) == pytest.approx(v * (1.0 + kappa), rel=3e-3), c
        assert abs(spin * (r0 - delta / 2.0) / v - 1.0) > 5e-3, c   # the test can tell
