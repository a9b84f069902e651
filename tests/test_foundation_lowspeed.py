"""Foundation: low speed and standstill (the regime of the tyres' transient slip states).

* drive off from rest: the speed rises at the rate of the closed form
  a = (T / r - C_rr m g) / (m + sum I_w / r^2);
* held on a 10 % slope by the brakes: no creep (vehicle.contact: "a braked car holds on a
  slope without creeping");
* braking to a stop from 10 m/s: the car stops and stays stopped.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from vehicle.conventions import CORNERS, GRAVITY
from vehicle.drivers import Constant, Driver, OpenLoopTorque
from vehicle.road import Road

GRADE = 0.10


@pytest.fixture(scope="module")
def flat(make_sim):
    return make_sim()


@pytest.fixture(scope="module")
def slope(make_sim):
    return make_sim(Road(grade=GRADE))


def _mass(p):
    return p.sprung_mass + 2 * p.front.unsprung_mass + 2 * p.rear.unsprung_mass


def test_drive_off_from_rest(flat):
    p = flat.cars[0].params
    T = 800.0
    flat.reset(speeds=0.0)
    r = flat.run(5.0, Driver(longitudinal=OpenLoopTorque(drive=Constant(T))), output_dt=0.005)
    table = np.column_stack([r[n] for n in r.names()])
    assert np.isfinite(table).all()
    assert r.meta["mujoco_warnings"] == {}
    t, vx = r["time"], r["vx"]
    assert vx[-1] > 5.0
    # the speed rises monotonically after the first 0.2 s (1 mm/s slack per sample)
    assert np.all(np.diff(vx[t > 0.2]) > -1e-3)
    # closed form with the loaded radius r = R0 - Fz / kz of the rear (driven) wheels
    m = _mass(p)
    kz, r0 = p["tyre.fiala.vertical_stiffness"], p["tyre.fiala.unloaded_radius"]
    rad = r0 - (p.sprung_mass * GRAVITY * p.a / p.wheelbase / 2
                + p.rear.unsprung_mass * GRAVITY) / kz
    inertia = 2 * p.front.wheel_spin_inertia + 2 * p.rear.wheel_spin_inertia
    a_ref = (T / rad - p["tyre.fiala.rolling_resistance"] * m * GRAVITY) / (m + inertia / rad**2)
    sel = t > 1.0
    a = np.polyfit(t[sel], vx[sel], 1)[0]
    # 5 %: the radius is between R0 - delta (lever arm) and R0 - delta/3 (rolling radius),
    # 1.3 % apart, and the slip ratio grows the wheel speed by ~1.5 %
    assert a == pytest.approx(a_ref, rel=0.05)


def _place_on_grade(sim, grade):
    """Car at rest, pitched to the road and at design height above it (exact geometry:
    every wheel centre at its design height along the road normal)."""
    sim.reset(speeds=0.0)
    ci = sim.car_index[0]
    phi = math.atan(grade)
    h = ci.params.cg_height
    q = sim.data.qpos
    q[ci.free_qpos + 2] = h / math.cos(phi)
    # rotation about +y by -phi: nose up on an uphill road (positive pitch is nose down)
    q[ci.free_qpos + 3:ci.free_qpos + 7] = [math.cos(-phi / 2), 0.0, math.sin(-phi / 2), 0.0]
    mujoco.mj_forward(sim.model, sim.data)


def test_braked_car_holds_on_slope(slope):
    _place_on_grade(slope, GRADE)
    p = slope.cars[0].params
    brake = 5000.0
    r = slope.run(5.0, Driver(longitudinal=OpenLoopTorque(brake=Constant(brake))),
                  output_dt=0.005)
    t, x = r["time"], r["x"]
    # the brakes are far stronger than needed: slope torque m g sin(phi) r ~ 370 N m
    need = _mass(p) * GRAVITY * math.sin(math.atan(GRADE)) * p["tyre.fiala.unloaded_radius"]
    assert brake > 5 * need
    # the tyres carry the slope force (Newton along the road): 3 %
    fx = sum(r[f"fx_{c}"][-1] for c in CORNERS)
    assert fx == pytest.approx(_mass(p) * GRAVITY * math.sin(math.atan(GRADE)), rel=0.03)
    # creep averaged over the last 2 s: at most 1 mm/s (3.6 m per hour: a car standing still
    # for the length of any run). The brake is MuJoCo's dry joint friction, a soft constraint
    # that yields slowly under a steady torque: measured 0.17 mm/s, the wheels turning with
    # the car (the tyres' standstill springs do not slip)
    sel = t >= t[-1] - 2.0
    creep = (x[sel][-1] - x[sel][0]) / (t[sel][-1] - t[sel][0])
    assert abs(creep) <= 1e-3, (f"car creeps at {creep * 1000:.1f} mm/s on a {GRADE:.0%} "
                                f"slope with {brake:.0f} N m of brake")


def test_braking_to_standstill_stops_and_stays(flat):
    flat.reset(speeds=10.0)
    r = flat.run(6.0, Driver(longitudinal=OpenLoopTorque(brake=Constant(4000.0))),
                 output_dt=0.005)
    t, vx, x = r["time"], r["vx"], r["x"]
    assert np.isfinite(vx).all()
    assert abs(vx[-1]) < 0.01
    stop = int(np.argmax(vx < 0.01))
    assert 0.5 < t[stop] < 3.0  # it did brake to a stop (about 1 s at ~1 g)
    after = vx[stop:]
    ta = t[stop:]
    # What may move the car once it has stopped is physical and damped: the tyre carcass
    # springs (deflected up to the friction limit mu Fz while braking, stiffness C/sigma)
    # give back their energy, and the body's brake dive (about 0.05 rad) rebounds at the
    # pitch frequency with the dampers' zeta ~ 0.37 (the braked wheels turn with the
    # uprights, i.e. with the body's pitch, in the equivalent suspension).
    p = flat.cars[0].params
    fiala = p.raw["tyre"]["fiala"]
    k_carcass = fiala["cslip"] / fiala["relaxation_length_kappa"]
    e_tyres = 4 * (fiala["umax"] * _mass(p) * GRAVITY / 4) ** 2 / (2 * k_carcass)
    dive = 0.055  # rad: peak pitch under the 1 g stop (measured ~0.053)
    e_pitch = 0.5 * p["mass.pitch_inertia"] * (dive * 2 * math.pi * 1.44) ** 2
    v_bound = math.sqrt(2 * (e_tyres + e_pitch) / _mass(p))
    extremes = []
    sign_idx = np.flatnonzero(np.diff(np.sign(after)) != 0)
    for a, b in zip(np.r_[0, sign_idx], np.r_[sign_idx, len(after) - 1]):
        seg = after[a:b + 1]
        if len(seg):
            extremes.append(float(np.max(np.abs(seg))))
    big = [e for e in extremes if e > 0.01]
    rollback = x[stop] - x[stop:].min()
    detail = (f"after stopping at t = {t[stop]:.2f} s: half-cycle extremes {np.round(big, 3)}, "
              f"rolled back {rollback:.3f} m, energy bound {v_bound:.2f} m/s")
    # no faster than the stored energy allows (10 % margin for the rolled CG)
    assert -after.min() <= 1.1 * v_bound, detail
    # damped: each half cycle at most 0.6 of the one before (zeta 0.37 gives 0.29)
    for e0, e1 in zip(big[1:], big[2:]):
        assert e1 <= 0.6 * e0, detail
    # the unwinding travel: tyre deflection (~16 mm) plus the pitch rebound kinematics
    # (R0 + h') x 0.075 rad ~ 46 mm, with the overshoot: 0.12 m
    assert rollback < 0.12, detail
    # at rest over the last second (4 s after stopping): below 1 mm/s, and no chatter of the
    # slip states at standstill
    rest = ta > t[-1] - 1.0
    assert np.max(np.abs(after[rest])) < 1e-3, detail
    # the front and rear tyres keep a small internal preload (front pulling, rear pushing)
    # that relaxes slowly through the brake's creep; chatter would show as reversals
    fx = r["fx_fl"][stop:][rest]
    reversals = int(np.count_nonzero(np.diff(np.sign(np.diff(fx))) != 0))
    assert reversals <= 2, f"{detail}; fx_fl reverses {reversals} times in the last second"
