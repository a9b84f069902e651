"""The compiled drivers (vehicle.driver_kernel) against the Python driver objects they encode.

The Python objects of vehicle.drivers are the reference implementation: for every shipped
scenario's driver and for drivers built from every profile, path and controller kind, the
encoded driver fed the same observations must give the same commands, including the
controller states (PI integral, rate limits, path hint, release latch) carried from call to
call. Both evaluate the same IEEE operations in the same order, so profiles and controllers
agree bit for bit; the path followers agree to 1e-12 (relative), because CPython's
``math.hypot`` is correctly rounded while the compiled code calls the C library's ``hypot``
(one ulp apart at times), and such ulps then travel through the follower's integrator.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from vehicle import drivers as D
from vehicle import driver_kernel as K
from vehicle.params import load_preset
from vehicle.scenario import list_scenarios, load_scenario

MASS, RADIUS = 1500.0, 0.31


def observations(n=600, dt=0.005, speed=22.0, seed=0):
    """A car weaving along x with speed changes: (t, x, y, yaw, vx, vy, yaw_rate,
    road_load_torque) rows."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    yaw = 0.15 * np.sin(1.3 * t) + 0.02 * rng.standard_normal(n)
    vx = speed + 3.0 * np.sin(0.7 * t) + 0.1 * rng.standard_normal(n)
    x = np.cumsum(vx * np.cos(yaw)) * dt
    y = np.cumsum(vx * np.sin(yaw)) * dt + 0.05 * rng.standard_normal(n)
    vy = 0.3 * np.sin(2.1 * t)
    r = np.gradient(yaw, dt)
    load = 40.0 + 5.0 * rng.standard_normal(n)
    return np.column_stack([t, x, y, yaw, vx, vy, r, load])


def _compare(driver, obs, dt=0.005):
    driver.reset(MASS, RADIUS)
    enc = K.encode(driver, MASS, RADIUS)
    assert enc is not None, "the shipped driver pieces must all be encodable"
    tab, st = enc
    for row in obs:
        t_obs = float(row[0])
        o = {"t": t_obs, "x": row[1], "y": row[2], "yaw": row[3], "vx": row[4], "vy": row[5],
             "yaw_rate": row[6], "road_load_torque": row[7]}
        want = driver.command(t_obs + dt, o)
        got = K.driver_command(tab, st, t_obs + dt, *[float(v) for v in row])
        if type(driver.steering) is D.PathFollower:
            np.testing.assert_allclose(got, [float(v) for v in want], rtol=1e-12, atol=1e-12)
        else:
            assert tuple(got) == tuple(float(v) for v in want), (t_obs, got, want)


SCENARIOS = [name for name, _, _ in list_scenarios()]


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_shipped_scenario_driver(name):
    sc = load_scenario(name)
    params = sc.vehicle()
    speed = max(sc.initial_speed, 1.0)
    _compare(sc.driver(params), observations(speed=speed))


PROFILES = [
    D.Constant(0.03),
    D.Step(0.05, t0=0.5), D.Step(-0.05, t0=0.5, rate=0.2),
    D.Ramp(0.1, t0=0.3), D.Ramp(-0.1, t0=0.3, limit=0.05),
    D.Sine(0.04, 0.5, t0=0.2, cycles=1.5),
    D.SineWithDwell(0.08, 0.7, dwell=0.5, t0=0.4),
    D.Table([0.0, 0.5, 1.2, 2.0], [0.0, 0.02, -0.03, 0.01]),
    D.Scaled(D.Sine(1.0, 0.8), 0.03, 0.001),
    D.Scaled(D.Scaled(D.Ramp(1.0, 0.1), 0.5, 0.01), 2.0, -0.002),
]


@pytest.mark.parametrize("k", range(len(PROFILES)))
def test_profiles_through_steering_and_torque(k):
    prof = PROFILES[k]
    obs = observations()
    _compare(D.Driver(D.Steering(prof), D.OpenLoopTorque(prof, prof)), obs)
    _compare(D.Driver(D.Steering(prof, at="steering_wheel", ratio=15.3, rate_limit=0.4),
                      D.SpeedPI(D.Scaled(prof, 100.0, 20.0), kp=1.7, ki=0.4, brake_gain=1.3)),
             obs)


def test_release_by_time_and_by_distance():
    obs = observations()
    for rel in (D.Release(D.SpeedPI(D.Constant(25.0)), time=1.2),
                D.Release(D.OpenLoopTorque(D.Constant(200.0), D.Constant(50.0)), x=30.0)):
        _compare(D.Driver(D.Steering(D.Constant(0.01)), rel), obs)


@pytest.mark.parametrize("method", ["pure_pursuit", "stanley"])
def test_path_followers_on_polylines_and_circles(method):
    obs = observations(n=900)
    line = D.Polyline.from_function(lambda x: 1.5 * math.tanh((x - 40.0) / 8.0), -5.0, 140.0,
                                    ds=0.5)
    params = load_preset("sedan")
    for path in (line, D.Circle.through(0.0, 0.0, 0.0, 60.0, 1),
                 D.Circle.through(0.0, 0.0, 0.0, 40.0, -1)):
        f = D.PathFollower.for_vehicle(params, path, method=method, integral_gain=0.05,
                                       rate_limit=0.8)
        _compare(D.Driver(f, D.SpeedPI(D.Constant(20.0))), obs)


def test_user_classes_are_left_to_python():
    class MyProfile(D.Profile):
        def __call__(self, t):
            return 0.01 * t

    class MySteering(D.Steering):
        pass

    assert K.encode(D.Driver(D.Steering(MyProfile())), MASS, RADIUS) is None
    assert K.encode(D.Driver(MySteering(D.Constant(0.0))), MASS, RADIUS) is None
    assert K.encode(D.Driver(D.Steering(D.Scaled(MyProfile(), 2.0, 0.0))), MASS,
                    RADIUS) is None
