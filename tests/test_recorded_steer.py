"""The recorded steer is what the wheels did (vehicle.results: steer channels).

``steer_c`` is each wheel's actual angle (its spin axis's heading in the body frame),
``steer`` their front mean, ``steer_command`` / ``steer_command_fl, _fr`` /
``steering_wheel_angle`` what was asked. References:

* the steer mechanism's own dynamics: an equivalent corner's steer hinge follows its target
  through the steering servo (vehicle.build: force kp (target - delta) - kv d(delta)/dt,
  kp = ``steering.stiffness``, kv = ``steering.damping``), so a steer ramp of rate r is
  followed with the error (kv / kp) r - Mz / kp (Mz the tyre's aligning moment about the
  hinge), a step without overshoot (the servo is overdamped), and a held angle with the
  yield -Mz / kp;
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


@pytest.fixture(scope="module")
def ramp():
    sim = Simulation(make_car("sedan"))
    sim.reset(speeds=V)
    r = sim.run(3.0, cruise(V, Ramp(RATE, T0, HOLD)), output_dt=0.001)
    return sim, r


def _servo(sim, w: int) -> tuple[float, float]:
    """(kp, kv) of wheel ``w``'s steer servo, from the compiled model."""
    a = sim.wheels[w].steer
    return float(sim.model.actuator_gainprm[a, 0]), float(-sim.model.actuator_biasprm[a, 2])


def test_actual_lags_the_command_as_the_steer_servo_says(ramp):
    sim, r = ramp
    t = r["time"]
    sel = (t > T0 + 0.05) & (t < T0 + HOLD / RATE - 0.01)   # the ramp, its start settled
    for w, c in enumerate(("fl", "fr")):
        kp, kv = _servo(sim, w)
        rate_c = np.gradient(r[f"steer_command_{c}"], t)[sel]
        measured = (r[f"steer_command_{c}"] - r[f"steer_{c}"])[sel] / rate_c
        expected = kv / kp - r[f"mz_{c}"][sel] / (kp * rate_c)
        # 0.2 ms: the wheel's gyroscopic moment, the steer joint's inertia (kp's force also
        # accelerates it) and the Ackermann split's own curvature
        assert np.mean(measured - expected) == pytest.approx(0.0, abs=2e-4), c
        assert np.ptp(measured) < 2e-4, c                        # a steady lag
    # the car-level channels: the mean of the wheels against the command
    kp, kv = _servo(sim, 0)
    assert np.mean((r["steer_command"] - r["steer"])[sel]) / RATE == pytest.approx(
        kv / kp, abs=4e-4)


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


def test_step_is_followed_and_held_as_the_servo_says(ramp):
    """A steer step: the overdamped servo reaches the target within 10 time constants
    kv / kp without overshoot, and then holds it but for its yield under the aligning
    moment, -Mz / kp -- the actual angle is the command in steady state to that compliance
    (6e-5 rad at 40 N m)."""
    sim, _ = ramp
    step = 0.02
    sim.reset(speeds=V)
    r = sim.run(1.0, cruise(V, Step(step, 0.3)), output_dt=0.001)
    t = r["time"]
    for w, c in enumerate(("fl", "fr")):
        kp, kv = _servo(sim, w)
        err = r[f"steer_command_{c}"] - r[f"steer_{c}"]
        assert np.max(np.abs(err[t > 0.3 + 10 * kv / kp])) < 0.01 * step, c
        assert np.min(err[t > 0.3]) > -1e-6, c                # no overshoot
        yield_ = -r[f"mz_{c}"][-1] / kp
        assert abs(yield_) > 1e-5                              # a real aligning moment
        # 2 %: the wheel's gyroscopic moment and the lateral force's lever about the hinge
        assert err[-1] == pytest.approx(yield_, rel=0.02), c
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
