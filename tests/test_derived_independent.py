"""The closed-form figures of vehicle/derived.py against references computed here:

* quarter car and half car frequencies from the eigenvalues of their mass and stiffness
  matrices (numpy), not from the module's closed-form roots;
* static loads, ride rates, damping ratios, deflections, total mass and CG from the vehicle
  file by moment balance, written out here;
* mass, CG position and yaw inertia of the whole car from MuJoCo's own model of it (the body
  masses and inertias vehicle/build.py gives the car), a second model of the same car;
* axle cornering stiffness, pneumatic trail, understeer gradient and characteristic speed
  with a tyre made here whose stiffness and trail depend on the load in a known way, so the
  front and rear static loads must each reach the right axle.

Checked on the sedan and on a variant with different front and rear numbers (so that a
front/rear swap shows). The roll stiffness and roll gradient figures are left to phase 2 of
issue 20 (another stream is changing them).
"""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from vehicle.conventions import GRAVITY
from vehicle.derived import derive, drive_split, half_car_frequencies, quarter_car_frequencies
from vehicle.params import load_preset
from vehicle.tyres.base import Tyre

VARIANT = {"suspension.front.spring_rate": 31000.0, "suspension.rear.spring_rate": 17500.0,
           "suspension.front.damping": 2100.0, "suspension.rear.damping": 1300.0,
           "suspension.front.unsprung_mass": 38.0, "suspension.rear.unsprung_mass": 27.0,
           "suspension.front.wheel_spin_inertia": 1.9, "suspension.rear.wheel_spin_inertia": 1.2,
           "mass.cg_to_front_axle": 1.05, "mass.cg_height": 0.55}


@pytest.fixture(scope="module", params=["sedan", "variant"])
def car(request):
    return load_preset("sedan", VARIANT if request.param == "variant" else None)


def modal_frequencies(M, K):
    """Undamped natural frequencies [Hz] of M x'' + K x = 0, ascending."""
    w2 = np.linalg.eigvals(np.linalg.solve(M, K)).real
    return np.sort(np.sqrt(w2)) / (2 * math.pi)


@pytest.mark.parametrize("ks,kt,ms,mu", [(24000.0, 158000.0, 240.0, 32.0),
                                         (60000.0, 250000.0, 500.0, 70.0),
                                         (15000.0, 300000.0, 180.0, 20.0)])
def test_quarter_car_is_the_two_mass_eigenproblem(ks, kt, ms, mu):
    want = modal_frequencies(np.diag([ms, mu]), np.array([[ks, -ks], [-ks, ks + kt]]))
    got = quarter_car_frequencies(ks, kt, ms, mu)
    assert got == pytest.approx(tuple(want), rel=1e-10)


@pytest.mark.parametrize("kf,kr,m,iy,a,b", [(45000.0, 38000.0, 965.0, 1565.0, 1.15, 1.42),
                                            (30000.0, 52000.0, 1400.0, 2500.0, 1.5, 1.2),
                                            (40000.0, 40000.0, 1000.0, 1200.0, 1.3, 1.3)])
def test_half_car_is_the_bounce_pitch_eigenproblem(kf, kr, m, iy, a, b):
    """Heave z (up) and pitch theta (nose down): springs at x = +a and -b; potential
    kf (z - a theta)^2 / 2 + kr (z + b theta)^2 / 2 gives the stiffness matrix below."""
    K = np.array([[kf + kr, kr * b - kf * a], [kr * b - kf * a, kf * a * a + kr * b * b]])
    want = modal_frequencies(np.diag([m, iy]), K)
    assert half_car_frequencies(kf, kr, m, iy, a, b) == pytest.approx(tuple(want), rel=1e-10)


def test_drive_split_per_layout():
    p = load_preset("sedan")
    assert drive_split(p.with_overrides({"driveline.layout": "rwd"})) == (0.0, 1.0)
    assert drive_split(p.with_overrides({"driveline.layout": "fwd"})) == (1.0, 0.0)
    awd = p.with_overrides({"driveline.layout": "awd", "driveline.front_torque_fraction": 0.35})
    assert drive_split(awd) == pytest.approx((0.35, 0.65), rel=1e-15)


def test_static_loads_rates_and_frequencies(car):
    """Moment balance of the sprung mass about the axles; corner ride rate = springs and
    tyre in series; damping ratio c / (2 sqrt(k m)) of the sprung corner; half car on the
    axle ride rates."""
    d = derive(car)
    kt = car["tyre.fiala.vertical_stiffness"]
    r0 = car["tyre.fiala.unloaded_radius"]
    ms, L, a, b = car.sprung_mass, car.wheelbase, car.a, car.b
    assert a + b == pytest.approx(L, rel=1e-15)
    loads = {}
    for name, ax, share in (("front", car.front, b / L), ("rear", car.rear, a / L)):
        got = getattr(d, name)
        sprung = ms * GRAVITY * share / 2
        corner = sprung + ax.unsprung_mass * GRAVITY
        loads[name] = corner
        assert got.sprung_corner_load == pytest.approx(sprung, rel=1e-12)
        assert got.sprung_corner_mass == pytest.approx(sprung / GRAVITY, rel=1e-12)
        assert got.static_corner_load == pytest.approx(corner, rel=1e-12)
        assert got.static_axle_load == pytest.approx(2 * corner, rel=1e-12)
        assert got.static_tyre_deflection == pytest.approx(corner / kt, rel=1e-12)
        assert got.wheel_centre_height == pytest.approx(r0 - corner / kt, rel=1e-12)
        ks = ax.spring_rate
        assert got.ride_rate == pytest.approx(1 / (1 / ks + 1 / kt), rel=1e-12)
        assert got.damping_ratio == pytest.approx(
            ax.damping / (2 * math.sqrt(ks * sprung / GRAVITY)), rel=1e-12)
        want = modal_frequencies(np.diag([sprung / GRAVITY, ax.unsprung_mass]),
                                 np.array([[ks, -ks], [-ks, ks + kt]]))
        assert (got.ride_frequency_hz, got.wheel_hop_frequency_hz) == pytest.approx(
            tuple(want), rel=1e-10)
    total = 2 * (loads["front"] + loads["rear"])
    m = ms + 2 * (car.front.unsprung_mass + car.rear.unsprung_mass)
    assert total == pytest.approx(m * GRAVITY, rel=1e-12)
    assert d.front_weight_fraction == pytest.approx(2 * loads["front"] / total, rel=1e-12)
    kf, kr = 2 * d.front.ride_rate, 2 * d.rear.ride_rate
    K = np.array([[kf + kr, kr * b - kf * a], [kr * b - kf * a, kf * a * a + kr * b * b]])
    want = modal_frequencies(np.diag([ms, car["mass.pitch_inertia"]]), K)
    assert (d.bounce_frequency_hz, d.pitch_frequency_hz) == pytest.approx(tuple(want), rel=1e-10)


def test_total_mass_cg_and_yaw_inertia_from_the_mujoco_model(car):
    """The car as vehicle/build.py builds it: sum of the body masses, their CG (x from the
    front axle), and the yaw inertia of all bodies about the total CG (parallel axes on
    MuJoCo's body inertias). The CG height is checked against the design: sprung CG at
    cg_height, unsprung masses at the wheel-centre height of the static car."""
    from vehicle.simulate import Simulation, make_car

    d = derive(car)
    sim = Simulation(make_car(car))
    m, data = sim.model, sim.data
    mujoco.mj_forward(m, data)
    chassis = max(range(1, m.nbody), key=lambda j: m.body_mass[j])   # the sprung body
    bodies = [i for i in range(1, m.nbody) if m.body_rootid[i] == m.body_rootid[chassis]]
    mass = m.body_mass[bodies]
    pos = data.xipos[bodies]
    total = mass.sum()
    com = (mass[:, None] * pos).sum(0) / total
    assert d.total_mass == pytest.approx(total, rel=1e-9)
    assert d.unsprung_mass == pytest.approx(2 * (car.front.unsprung_mass
                                                 + car.rear.unsprung_mass), rel=1e-12)
    # chassis frame: x forward; the front axle lies a ahead of the sprung CG (body origin)
    R = data.xmat[chassis].reshape(3, 3)
    front_axle = data.xpos[chassis] + R @ np.array([car.a, 0.0, 0.0])
    x_cg = float(R[:, 0] @ (front_axle - com))
    assert d.cg_to_front_axle == pytest.approx(x_cg, abs=1e-9)
    assert d.cg_to_rear_axle == pytest.approx(car.wheelbase - x_cg, abs=1e-9)
    izz = 0.0
    zb = R[:, 2]
    for i in bodies:
        Ri = data.ximat[i].reshape(3, 3)
        Ii = Ri @ np.diag(m.body_inertia[i]) @ Ri.T
        r = data.xipos[i] - com
        izz += zb @ Ii @ zb + m.body_mass[i] * (r @ r - (r @ zb) ** 2)
    assert d.total_yaw_inertia == pytest.approx(izz, rel=1e-9)
    h = (car.sprung_mass * car.cg_height + 2 * car.front.unsprung_mass
         * d.front.wheel_centre_height + 2 * car.rear.unsprung_mass
         * d.rear.wheel_centre_height) / total
    assert d.cg_height == pytest.approx(h, rel=1e-12)


class LoadTyre(Tyre):
    """A tyre made for the test: Fy = -(c0 + c1 Fz) alpha, Mz = (t0 + t1 Fz) (c0 + c1 Fz)
    alpha, so its cornering stiffness and trail are known functions of the load."""

    name = "load_dependent"
    unloaded_radius = 0.33
    vertical_stiffness = 2.0e5

    def __init__(self, c0, c1, t0, t1):
        self.c0, self.c1, self.t0, self.t1 = c0, c1, t0, t1

    def forces(self, fz, kappa, alpha, gamma, vx, mu=1.0, side=1):
        fz, kappa, alpha = np.broadcast_arrays(*(np.asarray(x, dtype=float)
                                                 for x in (fz, kappa, alpha)))
        c = self.c0 + self.c1 * fz
        fy = -c * alpha
        return np.stack([1e4 * kappa, fy, -(self.t0 + self.t1 * fz) * fy, 0 * fz], -1)


@pytest.mark.parametrize("c1,t1", [(9.0, 4e-6), (-4.0, -2e-6), (16.0, 0.0)])
def test_cornering_stiffness_trail_and_understeer_at_the_static_loads(car, c1, t1):
    tyre = LoadTyre(30000.0, c1, 0.025, t1)
    d = derive(car, tyre)
    ff, fr = d.front.static_corner_load, d.rear.static_corner_load
    assert ff != pytest.approx(fr, rel=1e-3)      # the axles do carry different loads
    kt = tyre.vertical_stiffness
    ms, L = car.sprung_mass, car.wheelbase
    ff_want = ms * GRAVITY * car.b / L / 2 + car.front.unsprung_mass * GRAVITY
    fr_want = ms * GRAVITY * car.a / L / 2 + car.rear.unsprung_mass * GRAVITY
    assert (ff, fr) == pytest.approx((ff_want, fr_want), rel=1e-12)
    assert d.front.static_tyre_deflection == pytest.approx(ff_want / kt, rel=1e-12)
    cf, cr = 2 * (30000.0 + c1 * ff), 2 * (30000.0 + c1 * fr)
    tf, tr = 0.025 + t1 * ff, 0.025 + t1 * fr
    assert d.cornering_stiffness_front == pytest.approx(cf, rel=1e-9)
    assert d.cornering_stiffness_rear == pytest.approx(cr, rel=1e-9)
    assert d.pneumatic_trail_front == pytest.approx(tf, rel=1e-9)
    assert d.pneumatic_trail_rear == pytest.approx(tr, rel=1e-9)
    m = ms + 2 * (car.front.unsprung_mass + car.rear.unsprung_mass)
    a = (ms * car.a + 2 * car.rear.unsprung_mass * L) / m
    b = L - a
    k = m / (a - tf + b + tr) * ((b + tr) / cf - (a - tf) / cr)
    assert d.understeer_gradient == pytest.approx(k, rel=1e-8)
    if k > 0:
        assert d.characteristic_speed == pytest.approx(math.sqrt(L / k), rel=1e-8)
    else:
        assert math.isnan(d.characteristic_speed)


def test_neutral_steer_has_an_infinite_characteristic_speed():
    """A tyre whose trail makes (b + tr) / Cf = (a - tf) / Cr exactly: K = 0, v_char = inf.
    With equal stiffness front and rear this needs b + tr = a - tf: tf = 0, tr = a - b on
    the (more heavily loaded) rear axle of a tail-heavy sedan."""
    car = load_preset("sedan", {"mass.cg_to_front_axle": 1.6})
    d0 = derive(car, LoadTyre(40000.0, 0.0, 0.0, 0.0))
    a, b = d0.cg_to_front_axle, d0.cg_to_rear_axle
    f_front, f_rear = d0.front.static_corner_load, d0.rear.static_corner_load
    assert f_rear > f_front and a > b

    class Neutral(LoadTyre):
        def forces(self, fz, kappa, alpha, gamma, vx, mu=1.0, side=1):
            out = super().forces(fz, kappa, alpha, gamma, vx, mu, side)
            trail = np.where(np.asarray(fz) > 0.5 * (f_front + f_rear), a - b, 0.0)
            out[..., 2] = -trail * out[..., 1]
            return out

    d = derive(car, Neutral(40000.0, 0.0, 0.0, 0.0))
    # without the trails the tail-heavy car oversteers, (m / L)(b - a) / C < 0: no v_char
    assert d0.understeer_gradient == pytest.approx(d0.total_mass / car.wheelbase * (b - a)
                                                   / 80000.0, rel=1e-9)
    assert d0.understeer_gradient < 0 and math.isnan(d0.characteristic_speed)
    assert d.pneumatic_trail_front == 0.0
    assert d.pneumatic_trail_rear == pytest.approx(a - b, rel=1e-9)
    assert abs(d.understeer_gradient) < 1e-12
    if d.understeer_gradient == 0.0:
        assert d.characteristic_speed == math.inf
    else:
        assert d.characteristic_speed > 1e4 or math.isnan(d.characteristic_speed)


def test_roll_stiffness_parts_and_the_gravity_term_by_hand():
    """Per axle the springs' roll stiffness k_w t^2 / 2 and the bar's k_bar t^2 (vehicle.
    conventions), their sum over both axles, and the full gradient's gravity term g (ms h +
    the unsprung moment arm), from the file's numbers."""
    from vehicle.conventions import GRAVITY
    from vehicle.derived import derive
    from vehicle.params import load_preset

    p = load_preset("sedan")
    d = derive(p)
    total = 0.0
    for ax, ad in ((p.front, d.front), (p.rear, d.rear)):
        springs = ax.spring_rate * ax.track ** 2 / 2
        bar = ax.anti_roll_bar_rate * ax.track ** 2
        assert ad.roll_stiffness_springs == pytest.approx(springs, rel=1e-12)
        assert ad.roll_stiffness_bar == pytest.approx(bar, rel=1e-12)
        total += springs + bar
    assert d.roll_stiffness_total == pytest.approx(total, rel=1e-12)
    assert d.roll_stiffness_front_fraction == pytest.approx(
        d.front.roll_stiffness / total, rel=1e-12)
    t = d.roll_gradient_terms
    assert t.gravity_term == pytest.approx(
        GRAVITY * (p.sprung_mass * p.cg_height + t.unsprung_moment_arm), rel=1e-12)
