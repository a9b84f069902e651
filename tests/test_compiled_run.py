"""The compiled run (vehicle.contact.run): the shipped drivers and the 200 Hz sampling inside
the step kernel give the numbers of the Python loop (Simulation.run with
``compiled_drivers=False``): the same operations in the same order at the same point of the
step. Profiles and controllers agree to the last bit; path followers to 1e-9 of each channel's
range, because their distances and angles go through the C library in compiled code and through
CPython's own ``math.hypot`` in Python (an ulp apart at times, tests/test_driver_kernel.py).
The reference is the Python loop with the Driver objects of vehicle.drivers (a second
implementation of every driver: vehicle.driver_kernel is the first)."""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from vehicle import callbacks
from vehicle import drivers as D
from vehicle.contact import NCM
from vehicle.contact.layout import CM_STEER0, CM_STEER1, CM_T0, CM_T1, O_STEER
from vehicle.params import load_preset
from vehicle.scenario import find_scenario, load_scenario
from vehicle.simulate import Simulation, make_car


def _same(a, b, exact=True):
    """Every channel and state of two results equal: bit for bit, or (``exact`` False) to
    1e-9 of the channel's range."""
    assert set(a.channels) == set(b.channels)
    pairs = [(k, np.asarray(a.channels[k]), np.asarray(b.channels[k])) for k in a.channels]
    pairs += [(k, a.states[k], b.states[k]) for k in ("qpos", "qvel", "act")]
    for k, x, y in pairs:
        if exact:
            np.testing.assert_array_equal(x, y, err_msg=k)
        else:
            span = float(np.ptp(y)) if y.size else 0.0
            np.testing.assert_allclose(x, y, rtol=0, atol=1e-9 * max(span, 1e-6), err_msg=k)


def _both(sim_factory, duration, drivers_factory, **kw):
    out = []
    for compiled in (False, True):
        sim = sim_factory()
        out.append(sim.run(duration, drivers_factory(), compiled_drivers=compiled, **kw))
    return out


@pytest.mark.parametrize("name, exact", [("iso3888_1_80kmh", False),
                                         ("braking_threshold_100kmh", True),
                                         ("iso4138_r40_right", False),
                                         ("fmvss126_swd_80kmh", True),
                                         ("hump_split_20kmh", True)])
def test_shipped_scenarios_compiled_equals_python(name, exact):
    """Path followers (Polyline, Circle), speed PI with release, open-loop torque and
    steering-wheel profiles: the compiled run reproduces the Python loop exactly (1 s each)."""
    sc = load_scenario(find_scenario(name)).with_changes(duration=1.0)
    params = sc.vehicle()
    res = []
    for compiled in (False, True):
        sim = sc.simulation()
        sim.reset(speeds=sc.initial_speed, x0=sc.initial_x)
        res.append(sim.run(sc.duration, sc.driver(params), sc.output_interval,
                           compiled_drivers=compiled))
    _same(*res, exact=exact)
    assert res[1].channels["time"].size == int(round(1.0 / sc.output_interval)) + 1


def test_fleet_of_different_drivers_compiled_equals_python():
    """Three cars in one model, each with its own kind of driver, two output intervals."""
    params = load_preset("sedan")
    circle = D.Circle.through(0.0, 0.0, 0.0, 50.0, 1)

    def drivers():
        return [D.Driver(D.Steering(D.Sine(0.03, 0.7, t0=0.2)), D.SpeedPI(D.Constant(20.0))),
                D.Driver(D.PathFollower.for_vehicle(params, circle, method="stanley"),
                         D.SpeedPI(D.Constant(18.0))),
                D.Driver(D.Steering(D.Constant(0.0)),
                         D.OpenLoopTorque(D.Constant(0.0), D.Step(1500.0, t0=0.4)))]

    def sim():
        s = Simulation([make_car("sedan", name=f"car{k}") for k in range(3)],
                       lateral_spacing=6.0)
        s.reset(speeds=[20.0, 18.0, 25.0])
        return s

    for out_dt in (0.005, 0.001):
        a, b = _both(sim, 0.8, drivers, output_dt=out_dt)
        for ra, rb in zip(a, b):
            _same(ra, rb, exact=False)


def test_a_user_driver_runs_in_python():
    """A Driver subclass is not encodable: the run falls back to the Python loop and calls
    it at every sample (its commands are what the car got)."""
    calls = []

    class Mine(D.Driver):
        def command(self, t, obs):
            calls.append(t)
            return [0.01 * math.sin(t), 0.0, 0.0]

    sim = Simulation(make_car("sedan"))
    sim.reset(speeds=15.0)
    r = sim.run(0.5, Mine(D.Steering(D.Constant(0.0)), D.SpeedPI(D.Constant(15.0))))
    assert len(calls) == r.channels["time"].size        # t_start and every later sample
    np.testing.assert_allclose(r.channels["steer_command"], 0.01 * np.sin(r.channels["time"]),
                               rtol=0, atol=1e-15)


def test_the_callback_reads_mjdata_time_through_the_api():
    """The compiled callback's time is MjData's own (mj_getState): a command row from
    t0 = 100 s to t1 = 101 s evaluated at d.time = 100.25 s gives a quarter of the way."""
    sim = Simulation(make_car("sedan"))
    sim.reset(speeds=10.0)
    m, d, pipe = sim.model, sim.data, sim.pipeline
    row = d.userdata[:NCM]
    row[CM_T0], row[CM_T1], row[CM_STEER0], row[CM_STEER1] = 100.0, 101.0, 0.0, 0.04
    for t in (100.25, 100.75):
        d.time = t
        with callbacks.installed(d, pipe):
            assert callbacks.compiled_active() or not _jit_enabled()
            mujoco.mj_forward(m, d)
        steered = [pipe.out[w, O_STEER] for w, wb in enumerate(sim.wheels) if wb.steer >= 0]
        # the bicycle angle's Ackermann split: the mean of the two wheels is within 1e-4 of it
        assert np.mean(steered) == pytest.approx(0.04 * (t - 100.0), rel=2e-3)


def _jit_enabled():
    from vehicle._jit import ENABLED
    return ENABLED
