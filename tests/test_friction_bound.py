"""A contact patch never transmits more than friction allows (vehicle.contact, "Friction
bound"): the force at every wheel, damping included, stays inside the tyre model's own
friction envelope at that load, camber and road mu, at any speed.

References, independent of the pipeline:
* the Fiala envelope mu UMAX Fz and its sliding force at kappa = -1 (the tyre's closed form,
  vehicle.tyres.fiala), giving the locked-wheel stop distance v0^2 / (2 mu_slide g);
* the Magic Formula's envelope: max |F| over a grid of combined slips of the tyre's own
  ``forces()`` at the wheel's load and camber;
* a steady-slip run of the same manoeuvre (no deflection states, no carcass damping).

The brief's allowance is 2 % of Fz over the envelope; the pipeline evaluates the tyre at the
effective slips, so the measured excess is zero to rounding.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from vehicle.conventions import CORNERS, GRAVITY
from vehicle.drivers import Constant, Driver, OpenLoopTorque, Steering, Step, cruise
from vehicle.manoeuvres import braking
from vehicle.road import Road
from vehicle.simulate import Simulation, make_car

ALLOWANCE = 0.02   # of Fz, the brief's


def _mass(p):
    return p.sprung_mass + 2 * p.front.unsprung_mass + 2 * p.rear.unsprung_mass


def _forces(r):
    fz = np.array([r[f"fz_{c}"] for c in CORNERS])
    f = np.hypot([r[f"fx_{c}"] for c in CORNERS], [r[f"fy_{c}"] for c in CORNERS])
    return fz, f


def fiala_excess(r, params, mu):
    """max over time and wheels of (|F| - mu UMAX Fz) / Fz (<= 0: inside the envelope)."""
    fz, f = _forces(r)
    bound = mu * params["tyre.fiala.umax"] * fz
    loaded = fz > 50.0
    return float(np.max((f - bound)[loaded] / fz[loaded]))


def mf_envelope(tyre, fz, gamma, mu, side=1):
    """max |F| over combined slips |kappa| <= 1.5, |alpha| <= 0.8 rad of the MF itself."""
    k, a = np.meshgrid(np.linspace(-1.5, 1.5, 121), np.linspace(-0.8, 0.8, 81))
    k, a = k.ravel(), a.ravel()
    f = tyre.forces(np.full(k.size, fz), k, a, np.full(k.size, gamma), np.full(k.size, 20.0),
                    mu, side)
    return float(np.max(np.hypot(f[:, 0], f[:, 1])))


def locked_stop(transient, mu=1.0, v0=100 / 3.6, duration=8.0):
    car = make_car("sedan", overrides={"tyre.transient": transient})
    p = car.params
    lim = braking.friction_limit(p, car.tyre)
    threshold = braking.torque_for(p, lim["rear_lock_deceleration"])
    sim = Simulation(car, Road(friction=mu))
    sim.reset(speeds=v0)
    r = sim.run(duration, Driver(longitudinal=OpenLoopTorque(brake=Step(3 * threshold, 0.2))),
                output_dt=0.005)
    return car, r


def _stop_distance(r, t_on):
    t, vx, x = r["time"], r["vx"], r["x"]
    on = int(np.argmax(t >= t_on))
    stop = int(np.argmax(vx < 0.01))
    assert vx[stop] < 0.01, "the car did not stop"
    return float(x[stop] - x[on]), float(vx[on])


def _mu_slide(car):
    """Fiala's sliding force over load at kappa = -1 at the static corner loads, weighted by
    the static axle loads (the load dependence is below 0.1 %)."""
    from vehicle.derived import derive

    d = derive(car.params, car.tyre)
    out = []
    for fz in (d.front.static_corner_load, d.rear.static_corner_load):
        fx = car.tyre.forces([fz], [-1.0], [0.0], [0.0], [20.0], 1.0)[0, 0]
        out.append(-fx / fz)
    psi = d.front_weight_fraction
    return psi * out[0] + (1 - psi) * out[1]


@pytest.fixture(scope="module")
def stops():
    return {tr: locked_stop(tr) for tr in (True, False)}


def test_locked_wheel_stop_against_closed_form(stops):
    car, r = stops[True]
    mu_s = _mu_slide(car)
    dist, v0 = _stop_distance(r, 0.2)
    ref = v0 ** 2 / (2 * mu_s * GRAVITY)
    # 1.5 %: the closed form has every wheel sliding from the first instant; the wheels
    # lock within ~0.1 s, passing the peak (1.0 against 0.89: -0.7 %), and below 2 m/s the
    # low-speed formulation takes over (0.2 m of the 44 m)
    assert dist == pytest.approx(ref, rel=0.015), (dist, ref)
    # every wheel locked and sliding: the deceleration while fully developed is mu_slide g
    # (1 %: the Fiala sliding force's load dependence and the pitch motion)
    t, vx = r["time"], r["vx"]
    sel = (vx < 20.0) & (vx > 5.0)
    assert np.all(r["kappa_rl"][sel] < -0.98) and np.all(r["kappa_fl"][sel] < -0.98)
    decel = -np.polyfit(t[sel], vx[sel], 1)[0]
    assert decel == pytest.approx(mu_s * GRAVITY, rel=0.01)
    assert fiala_excess(r, car.params, 1.0) <= ALLOWANCE


def test_locked_wheel_stop_transient_equals_steady(stops):
    d_tr, _ = _stop_distance(stops[True][1], 0.2)
    d_st, _ = _stop_distance(stops[False][1], 0.2)
    # 3 % (the brief's): at speed the deflection states are fast (sigma / v ~ 10 ms) and the
    # damping cannot add force to a sliding patch, so both formulations slide alike
    assert d_tr == pytest.approx(d_st, rel=0.03)
    assert fiala_excess(stops[False][1], stops[False][0].params, 1.0) <= ALLOWANCE


@pytest.mark.parametrize("mu", [0.3, 0.05])
def test_low_friction_road_lock_and_launch(mu):
    """A locked stop on a slippery road decelerates at mu_road mu_slide g, and a full-torque
    launch (rear wheels spinning) pulls no harder than the driven axle's mu_road UMAX share."""
    v0 = 50 / 3.6 if mu > 0.1 else 30 / 3.6
    car, r = locked_stop(True, mu, v0, duration=0.2 + v0 / (0.85 * mu * GRAVITY))
    p = car.params
    mu_s = _mu_slide(car)  # the Fiala's mu scales the whole curve (vehicle.tyres.fiala)
    dist, v_on = _stop_distance(r, 0.2)
    # 2 %: as above, and the lock-up takes longer on ice, nearer the peak
    assert dist == pytest.approx(v_on ** 2 / (2 * mu * mu_s * GRAVITY), rel=0.02)
    assert fiala_excess(r, p, mu) <= ALLOWANCE
    sim = Simulation(make_car("sedan"), Road(friction=mu))
    sim.reset(speeds=0.0)
    r = sim.run(3.0, Driver(longitudinal=OpenLoopTorque(drive=Constant(3500.0))),
                output_dt=0.005)
    assert r["omega_rl"][-1] * 0.33 > 3 * r["vx"][-1]  # spinning
    assert fiala_excess(r, p, mu) <= ALLOWANCE
    # Newton for the car: its pull is the rear tyres' force, at most mu UMAX of their load
    t = r["time"]
    sel = t > 0.5
    pull = np.max(r["ax"][sel])
    rear_load = (r["fz_rl"] + r["fz_rr"])[sel]
    assert pull <= mu * p["tyre.fiala.umax"] * np.max(rear_load) / _mass(p) * 1.02


def step_steer(tyre=None, vehicle="sedan", duration=2.5):
    car = make_car(vehicle, tyre=tyre)
    sim = Simulation(car)
    v = 100 / 3.6
    sim.reset(speeds=v)
    r = sim.run(duration, cruise(v, Step(0.6, 0.3)), output_dt=0.002)
    return car, r


def test_limit_step_steer_within_friction():
    car, r = step_steer()
    assert np.max(np.abs(r["alpha_fl"])) > 0.3  # far beyond the peak
    assert fiala_excess(r, car.params, 1.0) <= ALLOWANCE


def _recorded_equals_tyre(car, r, every=5):
    """The recorded forces are the tyre model's own steady forces at the recorded inputs."""
    for i, c in enumerate(CORNERS):
        side = 1 if c[1] == "l" else -1
        s = slice(None, None, every)
        f = car.tyre.forces(r[f"fz_{c}"][s], r[f"kappa_{c}"][s], r[f"alpha_{c}"][s],
                            r[f"gamma_{c}"][s], r[f"vx_{c}"][s], 1.0, side)
        scale = np.max(r[f"fz_{c}"])
        assert np.max(np.abs(f[:, 0] - r[f"fx_{c}"][s])) < 1e-6 * scale
        assert np.max(np.abs(f[:, 1] - r[f"fy_{c}"][s])) < 1e-6 * scale


def test_magic_formula_step_steer_within_its_envelope():
    from vehicle.params import load_preset
    from vehicle.tyres import make_tyre

    p = load_preset("sedan", {"tyre.model": "magic_formula"})
    car, r = step_steer(vehicle=p, duration=2.0)
    _recorded_equals_tyre(car, r)
    fz, f = _forces(r)
    gam = np.array([r[f"gamma_{c}"] for c in CORNERS])
    # the worst samples against the MF's own envelope at their load and camber
    ratio = np.where(fz > 50, f / np.maximum(fz, 1.0), 0.0)
    for w, k in zip(*np.unravel_index(np.argsort(ratio, axis=None)[-3:], ratio.shape)):
        side = 1 if CORNERS[w][1] == "l" else -1
        env = mf_envelope(make_tyre(p), fz[w, k], gam[w, k], 1.0, side)
        assert f[w, k] <= env + ALLOWANCE * fz[w, k], (CORNERS[w], r["time"][k])


def test_python_tyre_keeps_its_own_envelope():
    """A user's plain-NumPy tyre (the Python path): its own forces at the recorded slips."""
    from vehicle.params import load_preset
    from vehicle.tyres import make_tyre
    from vehicle.tyres.base import Tyre

    inner = make_tyre(load_preset("sedan"))

    class UserFiala(Tyre):
        name = "user_fiala"
        unloaded_radius = inner.unloaded_radius
        vertical_stiffness = inner.vertical_stiffness
        vertical_damping = inner.vertical_damping
        width = inner.width

        def forces(self, fz, kappa, alpha, gamma, vx, mu=1.0, side=1):
            return inner.forces(fz, kappa, alpha, gamma, vx, mu, side)

    car, r = step_steer(tyre=UserFiala(), duration=1.5)
    assert car.tyre.force_kernel is None
    _recorded_equals_tyre(car, r, every=10)
    assert fiala_excess(r, car.params, 1.0) <= ALLOWANCE


@pytest.mark.slow
def test_every_shipped_scenario_within_friction():
    from vehicle.scenario import list_scenarios, load_scenario
    from vehicle.tyres import make_tyre

    worst = {}
    for name, _d, path in list_scenarios():
        sc = load_scenario(path)
        params = sc.vehicle()
        r = sc.run()
        mu = sc.road.friction
        if params.tyre_model == "fiala":
            worst[name] = fiala_excess(r, params, mu)
        else:
            tyre = make_tyre(params)
            fz, f = _forces(r)
            k = np.unravel_index(np.argmax(np.where(fz > 50, f / np.maximum(fz, 1), 0)), fz.shape)
            env = mf_envelope(tyre, fz[k], r[f"gamma_{CORNERS[k[0]]}"][k[1]], mu)
            worst[name] = (f[k] - env) / fz[k]
    bad = {k: round(v, 4) for k, v in worst.items() if v > ALLOWANCE}
    assert not bad, bad
    assert len(worst) >= 20
