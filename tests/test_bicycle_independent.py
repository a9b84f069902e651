"""The linear bicycle model (vehicle/analytic/bicycle.py) with pneumatic trails, against its
equations of motion written here as forces and moments and solved numerically:

    m (vy' + V r) = Fyf + Fyr,      Iz r' = (a - tf) Fyf - (b + tr) Fyr,
    Fyf = -Cf ((vy + a r) / V - delta),     Fyr = -Cr (vy - b r) / V

(each axle's force acts its trail behind the axle; the slip kinematics are those of the
axle). State and output matrices come from these by exact differences (the system is
linear), steady states from solving A x = -B delta, eigenvalues from numpy, the frequency
response from (jw I - A)^-1 B, the time response from scipy's solve_ivp. tests/test_bicycle.py checks the closed forms without
trails.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vehicle.analytic import BicycleModel, total_yaw_inertia
from vehicle.derived import derive
from vehicle.params import load_preset
from vehicle.tyres.fiala import LinearTyre

CAR = dict(mass=1420.0, yaw_inertia=2350.0, a=1.05, b=1.62, cf=82000.0, cr=101000.0,
           tf=0.031, tr=0.024)


def forces(car, vy, r, delta, v):
    fyf = -car["cf"] * ((vy + car["a"] * r) / v - delta)
    fyr = -car["cr"] * (vy - car["b"] * r) / v
    return fyf, fyr


def derivative(car, x, delta, v):
    """x = (vy, r): (vy', r') and ay = vy' + V r."""
    fyf, fyr = forces(car, x[0], x[1], delta, v)
    vy_dot = (fyf + fyr) / car["mass"] - v * x[1]
    r_dot = ((car["a"] - car["tf"]) * fyf - (car["b"] + car["tr"]) * fyr) / car["yaw_inertia"]
    return np.array([vy_dot, r_dot]), (fyf + fyr) / car["mass"]


def matrices(car, v):
    """A, B and the ay row (C, D) by unit differences of the linear equations."""
    f0, ay0 = derivative(car, (0.0, 0.0), 0.0, v)
    A = np.column_stack([derivative(car, e, 0.0, v)[0] - f0 for e in np.eye(2)])
    B = derivative(car, (0.0, 0.0), 1.0, v)[0] - f0
    C = np.array([derivative(car, e, 0.0, v)[1] - ay0 for e in np.eye(2)])
    D = derivative(car, (0.0, 0.0), 1.0, v)[1] - ay0
    return A, B, C, D


def steady(car, v):
    A, B, C, D = matrices(car, v)
    x = np.linalg.solve(A, -B)          # per rad of steer
    return {"vy": x[0], "yaw_rate": x[1], "ay": C @ x + D, "curvature": x[1] / v,
            "side_slip": x[0] / v}


@pytest.mark.parametrize("v", [6.0, 18.0, 33.0])
def test_matrices_and_steady_state_with_trails(v):
    car = BicycleModel(**CAR)
    A, B, C, D = matrices(CAR, v)
    A_, B_ = car.state_matrix(v)
    np.testing.assert_allclose(A_, A, rtol=1e-12)
    np.testing.assert_allclose(B_, B, rtol=1e-12)
    out = car.output_matrices(v)
    np.testing.assert_allclose(out["ay"][0], C, rtol=1e-12)
    assert out["ay"][1] == pytest.approx(D, rel=1e-12)
    np.testing.assert_array_equal(out["yaw_rate"][0], [0.0, 1.0])
    np.testing.assert_array_equal(out["vy"][0], [1.0, 0.0])
    assert out["side_slip"][0] == pytest.approx([1.0 / v, 0.0], rel=1e-15)
    assert all(out[k][1] == 0.0 for k in ("yaw_rate", "vy", "side_slip"))
    ss = steady(CAR, v)
    got = car.steady_state(v)
    for key in ("yaw_rate", "ay", "curvature", "side_slip"):
        assert got[key] == pytest.approx(ss[key], rel=1e-10), key
    assert car.yaw_rate_gain(v) == pytest.approx(ss["yaw_rate"], rel=1e-10)
    assert car.lateral_acceleration_gain(v) == pytest.approx(ss["ay"], rel=1e-10)
    assert car.curvature_gain(v) == pytest.approx(ss["curvature"], rel=1e-10)
    assert car.side_slip_gain(v) == pytest.approx(ss["side_slip"], rel=1e-10)
    # the understeer gradient is what the steady state says: delta = L / R + K ay
    K = (1.0 - (CAR["a"] + CAR["b"]) * ss["curvature"]) / ss["ay"]
    assert car.understeer_gradient == pytest.approx(K, rel=1e-9)
    assert car.wheelbase == CAR["a"] + CAR["b"]


def test_trails_move_the_understeer_gradient():
    """With trails K = (m / L*)((b + tr) / Cf - (a - tf) / Cr); zero trails give the
    textbook (m / L)(b / Cf - a / Cr) (checked through the steady state above as well)."""
    m, a, b, cf, cr, tf, tr = (CAR[k] for k in ("mass", "a", "b", "cf", "cr", "tf", "tr"))
    ls = a - tf + b + tr
    assert BicycleModel(**CAR).understeer_gradient == pytest.approx(
        m / ls * ((b + tr) / cf - (a - tf) / cr), rel=1e-14)
    plain = dict(CAR, tf=0.0, tr=0.0)
    assert BicycleModel(**plain).understeer_gradient == pytest.approx(
        m / (a + b) * (b / cf - a / cr), rel=1e-14)
    assert BicycleModel(**{k: v for k, v in plain.items() if k not in ("tf", "tr")}) == \
        BicycleModel(**plain)


def test_characteristic_and_critical_speeds():
    """Understeer: the steady yaw gain (solved) peaks at sqrt(L / K); neutral: infinite;
    oversteer: det A = 0 at sqrt(-L / K), stable below and not above."""
    car = BicycleModel(**CAR)
    vc = car.characteristic_speed
    assert vc == pytest.approx(math.sqrt(car.wheelbase / car.understeer_gradient), rel=1e-14)
    g = [steady(CAR, v)["yaw_rate"] for v in (vc * 0.999, vc, vc * 1.001)]
    assert g[1] > g[0] and g[1] > g[2]
    assert math.isnan(car.critical_speed)
    # neutral steer, exactly: a = b, no trails, Cf = Cr gives K = 0.0 in floating point
    nc = BicycleModel(mass=1400.0, yaw_inertia=2000.0, a=1.3, b=1.3, cf=9e4, cr=9e4)
    assert nc.understeer_gradient == 0.0
    assert nc.characteristic_speed == math.inf and math.isnan(nc.critical_speed)
    over = dict(CAR, a=1.6, b=1.07, cf=105000.0, cr=70000.0)
    oc = BicycleModel(**over)
    assert oc.understeer_gradient < 0 and math.isnan(oc.characteristic_speed)
    vcrit = oc.critical_speed
    assert vcrit == pytest.approx(math.sqrt(-oc.wheelbase / oc.understeer_gradient), rel=1e-14)
    assert np.linalg.det(matrices(over, vcrit)[0]) == pytest.approx(0.0, abs=1e-9)
    assert np.linalg.det(matrices(over, 0.95 * vcrit)[0]) > 0
    assert oc.natural_frequency(0.95 * vcrit) > 0 and oc.damping_ratio(0.95 * vcrit) > 0
    assert math.isnan(oc.natural_frequency(1.05 * vcrit))
    assert math.isnan(oc.damping_ratio(1.05 * vcrit))
    # just below the critical speed det A is small but positive: a slow, finite mode
    v = 0.9995 * vcrit
    det = np.linalg.det(matrices(over, v)[0])
    assert 0 < det < 1
    assert oc.natural_frequency(v) == pytest.approx(math.sqrt(det), rel=1e-6)
    # at the critical speed hit exactly (dyadic numbers: K = -1/2, L = 2, V = 2), det A is
    # 0.0 and the mode is neither a frequency nor stable: nan
    exact = BicycleModel(mass=1.0, yaw_inertia=1.0, a=1.0, b=1.0, cf=1.0, cr=0.5)
    assert exact.understeer_gradient == -0.5 and exact.critical_speed == 2.0
    A2, _ = exact.state_matrix(2.0)
    assert A2[0, 0] * A2[1, 1] - A2[0, 1] * A2[1, 0] == 0.0
    assert math.isnan(exact.natural_frequency(2.0)) and math.isnan(exact.damping_ratio(2.0))


@pytest.mark.parametrize("v", [7.0, 25.0])
def test_eigenvalues_natural_frequency_and_damping(v):
    car = BicycleModel(**CAR)
    A = matrices(CAR, v)[0]
    ev = np.linalg.eigvals(A).astype(complex)
    got = car.eigenvalues(v)
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(ev), rtol=1e-10)
    assert got[0].imag <= got[1].imag
    wn = math.sqrt(abs(np.prod(ev)))
    assert car.natural_frequency(v) == pytest.approx(wn, rel=1e-10)
    assert car.damping_ratio(v) == pytest.approx(-np.sum(ev).real / (2 * wn), rel=1e-10)
    # an overdamped case (real roots) is ordered too
    heavy = BicycleModel(**dict(CAR, yaw_inertia=300.0))
    e2 = heavy.eigenvalues(v)
    np.testing.assert_allclose(np.sort(e2.real), np.sort(np.linalg.eigvals(
        matrices(dict(CAR, yaw_inertia=300.0), v)[0]).real), rtol=1e-10)


def test_frequency_response_with_trails():
    car = BicycleModel(**CAR)
    v = 22.0
    A, B, C, D = matrices(CAR, v)
    w = np.array([0.0, 0.7, 3.0, 11.0, 60.0])
    h = car.frequency_response(v, w)
    for k, wk in enumerate(w):
        x = np.linalg.solve(1j * wk * np.eye(2) - A, B)
        assert h["vy"][k] == pytest.approx(x[0], rel=1e-10)
        assert h["yaw_rate"][k] == pytest.approx(x[1], rel=1e-10)
        assert h["side_slip"][k] == pytest.approx(x[0] / v, rel=1e-10)
        assert h["ay"][k] == pytest.approx(C @ x + D, rel=1e-10)
    assert car.frequency_response(v, 2.0)["yaw_rate"].shape == (1,)


def test_time_response_against_solve_ivp():
    """A ramp-and-hold steer from a nonzero initial state; solve_ivp (rtol 1e-11) of the
    equations above, with the steer linear between samples as the first-order hold assumes."""
    car = BicycleModel(**CAR)
    v = 17.0
    t = np.linspace(0.0, 2.5, 501)
    steer = np.clip((t - 0.3) / 0.4, 0.0, 1.0) * 0.03 - 0.01 * (t > 1.5)
    x0 = (0.2, -0.05)
    got = car.time_response(v, t, steer, x0=x0)

    def rhs(tt, x):
        return derivative(CAR, x, np.interp(tt, t, steer), v)[0]

    sol = solve_ivp(rhs, (0.0, t[-1]), x0, t_eval=t, rtol=1e-11, atol=1e-13, max_step=0.005)
    np.testing.assert_allclose(got["vy"], sol.y[0], atol=1e-8)
    np.testing.assert_allclose(got["yaw_rate"], sol.y[1], atol=1e-8)
    ay = np.array([derivative(CAR, x, u, v)[1] for x, u in zip(sol.y.T, steer)])
    np.testing.assert_allclose(got["ay"], ay, atol=1e-6)
    np.testing.assert_allclose(got["side_slip"], sol.y[0] / v, atol=1e-9)
    np.testing.assert_array_equal(got["steer"], steer)
    np.testing.assert_array_equal(got["time"], t)
    # a scalar steer is held for the whole record
    held = car.time_response(v, t, 0.01)
    assert held["steer"].shape == t.shape and np.all(held["steer"] == 0.01)
    two = r"^time_response: t must be a 1-D array of at least two samples$"
    with pytest.raises(ValueError, match=two):
        car.time_response(v, t[:1], 0.01)
    with pytest.raises(ValueError, match=two):
        car.time_response(v, np.zeros((3, 2)), 0.01)
    uniform = r"^time_response: t must be uniformly spaced$"
    with pytest.raises(ValueError, match=uniform):
        car.time_response(v, np.r_[t, 2.6], 0.01)
    # a jitter of 1 ns on 5 ms steps is already too much (the check is rtol 1e-9, atol 1e-12)
    jitter = t.copy()
    jitter[7] += 1e-9
    with pytest.raises(ValueError, match=uniform):
        car.time_response(v, jitter, 0.01)


def test_time_response_record_start_length_and_integer_times():
    """A record starting at t = 4 s gives the same response as one starting at 0 (only the
    spacing matters); two samples are enough (one exact step); integer sample times are
    taken as seconds and the channels are floats."""
    car = BicycleModel(**CAR)
    v = 17.0
    t = np.linspace(0.0, 1.0, 201)
    steer = 0.02 * np.sin(3.0 * t)
    a = car.time_response(v, t, steer, x0=(0.1, 0.02))
    b = car.time_response(v, t + 4.0, steer, x0=(0.1, 0.02))
    for key in ("vy", "yaw_rate", "ay", "side_slip"):
        np.testing.assert_allclose(b[key], a[key], rtol=1e-9, atol=1e-12)   # dt rounds
    c = car.time_response(v, t[:2], steer[:2], x0=(0.1, 0.02))
    np.testing.assert_allclose(c["yaw_rate"], a["yaw_rate"][:2], rtol=1e-12)
    ti = np.arange(5)
    d = car.time_response(v, ti, 0.01)
    f = car.time_response(v, ti.astype(float), 0.01)
    assert d["time"].dtype == np.float64 and d["steer"].dtype == np.float64
    np.testing.assert_array_equal(d["yaw_rate"], f["yaw_rate"])
    np.testing.assert_array_equal(d["time"], f["time"])


def test_from_params_with_a_linear_tyre():
    """The sedan with a linear tyre of known CALPHA and trail: axle stiffness 2 CALPHA, the
    trail itself, the total mass and CG computed here from the vehicle file, the total yaw
    inertia of vehicle.derived (tests/test_derived_independent.py checks that)."""
    p = load_preset("sedan")
    sec = {k: v for k, v in p.raw["tyre"]["fiala"].items() if k not in ("umin", "umax")}
    tyre = LinearTyre(**dict(sec, calpha=61000.0), trail=0.028)
    car = BicycleModel.from_params(p, tyre)
    fr, rr = p.front, p.rear
    m = p.sprung_mass + 2 * (fr.unsprung_mass + rr.unsprung_mass)
    a = (p.sprung_mass * p.a + 2 * rr.unsprung_mass * p.wheelbase) / m
    assert car.mass == pytest.approx(m, rel=1e-14)
    assert car.a == pytest.approx(a, rel=1e-14) and car.b == pytest.approx(p.wheelbase - a,
                                                                            rel=1e-14)
    assert car.cf == pytest.approx(2 * 61000.0, rel=1e-9)
    assert car.cr == pytest.approx(2 * 61000.0, rel=1e-9)
    assert car.tf == pytest.approx(0.028, rel=1e-9) and car.tr == pytest.approx(0.028, rel=1e-9)
    d = derive(p, tyre)
    assert car.yaw_inertia == d.total_yaw_inertia == total_yaw_inertia(p, d)
    assert total_yaw_inertia(p) == derive(p).total_yaw_inertia
    assert BicycleModel.from_params(p, tyre, derived=d) == car
    # a Derived given is used as given, not recomputed (here: another car's)
    other = load_preset("sedan", {"mass.sprung_mass": 1300.0,
                                  "suspension.rear.unsprung_mass": 45.0})
    d2 = derive(other)
    b2 = BicycleModel.from_params(p, derived=d2)
    assert b2.mass == d2.total_mass and b2.yaw_inertia == d2.total_yaw_inertia
    assert b2.cf == d2.cornering_stiffness_front and b2.a == d2.cg_to_front_axle
    assert total_yaw_inertia(p, d2) == d2.total_yaw_inertia != total_yaw_inertia(p)
