"""The recorded steer is what the wheels did (vehicle.results: steer channels).

``steer_c`` is each wheel's actual angle (its spin axis's heading in the body frame),
``steer`` their front mean, ``steer_command`` / ``steer_command_fl, _fr`` /
``steering_wheel_angle`` what was asked. References:

* the steer mechanism's own dynamics: an equivalent corner's steer hinge follows its target
  through a soft joint equality (MuJoCo: a = (1 - d) a0 + d (-b v - k d r), b = 2 / (dmax
  tc), k = 1 / (dmax^2 tc^2 zeta^2) from solref (tc, zeta) and solimp; MuJoCo sees the
  joint's velocity, not the target's), so a steer ramp is followed with the lag
  b / (k d) = 2 dmax tc zeta^2 / d, plus one timestep (the kernel writes the target during
  a step, the constraint uses it in the next);
* the Ackermann split's closed form and the steering ratio;
* for a linkage corner, the upright's heading computed here from MuJoCo's body frames.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from vehicle.drivers import Constant, Driver, Ramp, Steering, Step, cruise
from vehicle.simulate import Simulation, make_car

V = 80 / 3.6
RATE, HOLD, T0 = 0.5, 0.05, 0.5      # rad/s, rad, s: the ramp


def impedance(r, solimp):
    """MuJoCo's constraint impedance d(r) (solimp = d0, dmax, width, midpoint, power)."""
    d0, dmax, width, mid, power = solimp
    x = min(abs(r) / width, 1.0)
    if x >= 1.0:
        return dmax
    y = x ** power / mid ** (power - 1) if x <= mid else \
        1 - (1 - x) ** power / (1 - mid) ** (power - 1)
    return d0 + y * (dmax - d0)


@pytest.fixture(scope="module")
def ramp():
    sim = Simulation(make_car("sedan"))
    sim.reset(speeds=V)
    r = sim.run(3.0, cruise(V, Ramp(RATE, T0, HOLD)), output_dt=0.001)
    return sim, r


def test_actual_lags_the_command_as_the_steer_equality_says(ramp):
    sim, r = ramp
    m = sim.model
    eq = sim.wheels[0].steer_eq
    tc, zeta = m.eq_solref[eq]
    dmax = m.eq_solimp[eq][1]
    # the lag at the ramp's own violation (fixed point: d depends on the error)
    lag = 0.008
    for _ in range(20):
        lag = 2 * dmax * tc * zeta ** 2 / impedance(lag * RATE, m.eq_solimp[eq])
    lag += m.opt.timestep
    t = r["time"]
    sel = (t > T0 + 0.05) & (t < T0 + HOLD / RATE - 0.01)   # the ramp, its start settled
    for c in ("fl", "fr"):
        rate_c = np.gradient(r[f"steer_command_{c}"], t)[sel]
        measured = (r[f"steer_command_{c}"] - r[f"steer_{c}"])[sel] / rate_c
        # 0.4 ms: the aligning moment and the wheel's gyroscopic moment (the (1 - d) a0
        # term) and the Ackermann split's own curvature
        assert np.mean(measured) == pytest.approx(lag, abs=4e-4), c
        assert np.ptp(measured) < 2e-4, c                        # a steady lag
    # the car-level channels: the mean of the wheels against the command
    assert np.mean((r["steer_command"] - r["steer"])[sel]) / RATE == pytest.approx(lag, abs=4e-4)


def test_rear_wheels_are_not_steered(ramp):
    _sim, r = ramp
    assert np.max(np.abs(r["steer_rl"])) < 1e-9 and np.max(np.abs(r["steer_rr"])) < 1e-9


def test_command_channels_closed_forms(ramp):
    sim, r = ramp
    p = sim.cars[0].params
    delta = r["steer_command"]
    assert np.allclose(r["steering_wheel_angle"], delta * p["steering.ratio"], rtol=1e-12)
    L, half, ack = p.wheelbase, p.front.track / 2, p["steering.ackermann"]
    for c, side in (("fl", 1), ("fr", -1)):
        ideal = np.arctan(L * np.tan(delta) / (L - side * half * np.tan(delta)))
        # 1e-6 rad: the kernel's command is interpolated within the output step
        assert np.allclose(r[f"steer_command_{c}"], delta + ack * (ideal - delta), atol=1e-6)
    assert np.allclose(r["steer"], 0.5 * (r["steer_fl"] + r["steer_fr"]), atol=1e-15)
    assert "steer_command_rl" not in r.channels


def test_step_is_followed_and_held_as_the_equality_says(ramp):
    """A steer step: the critically damped equality (zeta = 1) reaches the target within
    10 time constants without overshoot, and then holds it but for its yield under the
    aligning moment, r = (1 - d) a0 / (k d^2) with a0 the steer joint's unconstrained
    acceleration (MuJoCo's qacc_smooth) -- the actual angle is the command in steady state
    to that compliance (7e-5 rad at 40 N m)."""
    sim, _ = ramp
    step = 0.02
    sim.reset(speeds=V)
    r = sim.run(1.0, cruise(V, Step(step, 0.3)), output_dt=0.001)
    t = r["time"]
    m, d = sim.model, sim.data
    sim._forward()                      # the last sample's state, accelerations included
    for w, c in enumerate(("fl", "fr")):
        err = r[f"steer_command_{c}"] - r[f"steer_{c}"]
        eq = sim.wheels[w].steer_eq
        tc, zeta = m.eq_solref[eq]
        assert np.max(np.abs(err[t > 0.3 + 10 * tc])) < 0.01 * step, c
        assert np.min(err[t > 0.3]) > -1e-6, c                # no overshoot
        a0 = d.qacc_smooth[m.jnt_dofadr[m.eq_obj1id[eq]]]
        imp = impedance(err[-1], m.eq_solimp[eq])
        k = 1.0 / (m.eq_solimp[eq][1] ** 2 * tc ** 2 * zeta ** 2)
        yield_ = -(1 - imp) * a0 / (k * imp ** 2)
        assert abs(yield_) > 1e-5                              # a real aligning moment
        # 5 %: the constraint's inertia A is the steer joint's alone only approximately
        assert err[-1] == pytest.approx(yield_, rel=0.05), c
        assert abs(err[-1]) < 0.01 * step, c


def test_linkage_wheel_steer_is_the_upright_heading():
    sim = Simulation(make_car("sedan", {"suspension.front.type": "double_wishbone"}))
    sim.reset()
    r = sim.run(1.0, Driver(Steering(Constant(0.05))))
    m, d = sim.model, sim.data
    ch = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "car/chassis")
    for c in ("fl", "fr", "rl", "rr"):
        u = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"car/{c}/upright")
        a = (d.xmat[ch].reshape(3, 3).T @ d.xmat[u].reshape(3, 3))[:, 1]
        # the last sample is recorded at mj_step1 of the final step: the same body poses
        assert r[f"steer_{c}"][-1] == pytest.approx(math.atan2(-a[0], a[1]), abs=1e-9), c
    # at rest the tie rods reach the commanded angle (the map's fit error < 1e-4 rad, the
    # compliant tie rods' yield under the static tyre moments: 1 %)
    for c in ("fl", "fr"):
        assert r[f"steer_{c}"][-1] == pytest.approx(r[f"steer_command_{c}"][-1], rel=0.01,
                                                    abs=2e-4)
