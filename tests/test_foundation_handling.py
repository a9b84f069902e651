"""Foundation: straight running, left/right symmetry, determinism, and the sign
conventions of vehicle.conventions checked on the running car.

Independent values: symmetry of the car (a mirrored input must give a mirrored output),
determinism (same state + same input = same bits), and the signs stated in
vehicle.conventions (ISO 8855 / ISO-W).
"""
from __future__ import annotations

import numpy as np
import pytest

from vehicle.conventions import CORNERS
from vehicle.drivers import Driver, OpenLoopTorque, Steering, Step, cruise

V = 20.0        # m/s
DELTA = 0.02    # rad road-wheel step steer


@pytest.fixture(scope="module")
def sim(make_sim):
    return make_sim()


@pytest.fixture(scope="module")
def left_step(make_sim):
    # a fresh Simulation: the result must not depend on what ran before (see the rerun test)
    s = make_sim()
    s.reset(speeds=V)
    return s.run(3.0, cruise(V, Step(DELTA, t0=0.5)), output_dt=0.005)


@pytest.fixture(scope="module")
def right_step(make_sim):
    s = make_sim()
    s.reset(speeds=V)
    return s.run(3.0, cruise(V, Step(-DELTA, t0=0.5)), output_dt=0.005)


def test_straight_run_does_not_drift(sim):
    sim.reset(speeds=V)
    r = sim.run(5.0, cruise(V), output_dt=0.01)
    assert r["x"][-1] - r["x"][0] == pytest.approx(100.0, rel=0.02)  # 100 m covered
    # a symmetric car with zero steer has no reason to turn at all (measured 4e-14 m); 5 cm
    # over 100 m bounds any effective steer asymmetry to 2.6e-5 rad (y = s^2 / (2 R), R = L / d)
    assert np.max(np.abs(r["y"])) < 0.05
    assert np.max(np.abs(r["yaw"])) < 1e-3


@pytest.mark.parametrize("channel", ["yaw_rate", "ay", "roll", "vy", "y", "side_slip"])
def test_left_right_step_steers_mirror(left_step, right_step, channel):
    a, b = left_step[channel], right_step[channel]
    peak = np.max(np.abs(a))
    assert peak > 0
    # 1e-6 of the peak: a mirrored car is exactly symmetric; only rounding may differ
    assert np.max(np.abs(a + b)) <= 1e-6 * peak


@pytest.mark.parametrize("q", ["fz", "fy", "alpha", "travel"])
def test_left_right_corners_mirror(left_step, right_step, q):
    # fl of the left turn is fr of the right turn; lateral quantities change sign
    sign = -1.0 if q in ("fy", "alpha") else 1.0
    for lc, rc in (("fl", "fr"), ("rl", "rr")):
        a, b = left_step[f"{q}_{lc}"], right_step[f"{q}_{rc}"]
        ref = a if q != "fz" else a - a[0]  # Fz: compare the load transfer, not the static load
        peak = np.max(np.abs(ref))
        assert np.max(np.abs(a - sign * b)) <= 1e-6 * peak, (q, lc)


def test_rerun_is_bit_identical(make_sim):
    """reset() + run() twice with the same input gives the same bits.

    A steered and braked manoeuvre, so that the previous run leaves steer and brake in
    the model; reset() must restore everything that affects the next run.
    """
    s = make_sim()
    def drv():
        return Driver(Steering(Step(DELTA, t0=0.2)), OpenLoopTorque(brake=Step(1500.0, t0=0.3)))

    s.reset(speeds=V)
    r1 = s.run(1.0, drv(), output_dt=0.005)
    s.reset(speeds=V)
    r2 = s.run(1.0, drv(), output_dt=0.005)
    differing = [n for n in r1.names() if not np.array_equal(r1[n], r2[n])]
    assert differing == [], (f"{len(differing)} channels differ, e.g. yaw_rate by "
                             f"{np.max(np.abs(r1['yaw_rate'] - r2['yaw_rate'])):.3g} rad/s")
    assert np.array_equal(r1.states["qpos"], r2.states["qpos"])


def test_fresh_simulations_are_bit_identical(left_step, make_sim):
    # the same run on another freshly built model: same bits (no hidden global state)
    s = make_sim()
    s.reset(speeds=V)
    r = s.run(3.0, cruise(V, Step(DELTA, t0=0.5)), output_dt=0.005)
    for n in ("yaw_rate", "ay", "roll", "fy_fl", "x"):
        assert np.array_equal(r[n], left_step[n]), n


# ------------------------------------------------------------------------------- signs --
def test_left_step_steer_signs(left_step):
    r = left_step
    i = np.searchsorted(r["time"], 2.5)   # 2 s after the step: near steady state
    assert r["steer_command"][i] == pytest.approx(DELTA)
    # the wheels' actual angle is the command in steady state (the steer hinge's equality
    # yields to the aligning moments by ~1e-5 rad)
    assert r["steer"][i] == pytest.approx(DELTA, abs=1e-4)
    assert r["steer_fl"][i] > 0 and r["steer_fr"][i] > 0      # road wheels turned left
    assert r["yaw_rate"][i] > 0        # positive yaw turns the nose left
    assert r["ay"][i] > 0              # centripetal acceleration points left (+y)
    assert r["roll"][i] > 0            # body rolls to the right: right side down
    for c in ("fl", "fr"):
        assert r[f"alpha_{c}"][i] < 0  # left-turning front wheel: negative slip angle
        assert r[f"fy_{c}"][i] > 0     # ... and leftward lateral force
    # load moves to the outer (right) wheels
    assert r["fz_fr"][i] > r["fz_fl"][i]
    assert r["fz_rr"][i] > r["fz_rl"][i]
    # Fy ~ -C alpha with C > 0 (conventions): the ratio has the sign of -1
    assert r["fy_fl"][i] / r["alpha_fl"][i] < 0


def test_steady_yaw_rate_consistent_with_ay(left_step):
    # independent kinematics: in a steady turn ay = V r (small side-slip rate)
    r = left_step
    sel = r["time"] > 2.5
    ay, vr = r["ay"][sel].mean(), (r["vx"][sel] * r["yaw_rate"][sel]).mean()
    # 2 %: residual transient (dvy/dt) at 2.5-3 s
    assert ay == pytest.approx(vr, rel=0.02)


def test_braking_signs(sim):
    sim.reset(speeds=V)
    r = sim.run(1.5, Driver(longitudinal=OpenLoopTorque(brake=Step(3000.0, t0=0.5))),
                output_dt=0.005)
    i = np.searchsorted(r["time"], 1.2)
    for c in CORNERS:
        assert r[f"kappa_{c}"][i] < 0      # braking: negative slip ratio
        assert r[f"fx_{c}"][i] < 0         # rearward force
        assert r[f"brake_torque_{c}"][i] > 0
    assert r["ax"][i] < 0
    assert r["pitch"][i] > 0               # nose down is positive pitch
    assert r["fz_fl"][i] > r["fz_fl"][0]   # load moves forward
    # ax (sum of tyre forces / m) against the slope of the recorded CG speed, an
    # independent route through MuJoCo's integration; 3 %: finite differences of 5 ms
    # samples during a steady deceleration
    sel = (r["time"] > 0.9) & (r["time"] < 1.4)
    dvdt = np.gradient(r["vx"], r["time"])[sel].mean()
    assert r["ax"][sel].mean() == pytest.approx(dvdt, rel=0.03)


def test_driving_signs(sim):
    sim.reset(speeds=V)
    r = sim.run(1.5, Driver(longitudinal=OpenLoopTorque(drive=Step(1500.0, t0=0.5))),
                output_dt=0.005)
    i = np.searchsorted(r["time"], 1.2)
    # the sedan is rear driven: rear wheels get the torque and run with positive slip
    for c in ("fl", "fr"):
        assert r[f"drive_torque_{c}"][i] == 0.0
    for c in ("rl", "rr"):
        assert r[f"drive_torque_{c}"][i] == pytest.approx(750.0)  # half of 1500 each
        assert r[f"kappa_{c}"][i] > 0
        assert r[f"fx_{c}"][i] > 0
    assert r["ax"][i] > 0
    assert r["pitch"][i] < 0               # squat: nose up
