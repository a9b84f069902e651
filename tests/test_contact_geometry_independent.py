"""The contact kernel's enveloping geometry and its helpers against a second implementation
written here (vehicle.contact: enveloping_contact, radial_spring_rate, low_speed_damping_for,
carcass_damping).

The radial-spring tyre, as its docstring defines it: ``npts`` springs on the lower arc of
the wheel plane at angles -thmax..thmax from the downward radius (forward f = a x z / |a x z|,
up = f x a for the spin axis a), each compressed to the first point where its ray from the
centre meets the road, pushing the centre back along the ray; the force's size over kz is
the equivalent deflection and the springs' tips weighted by their forces the contact point.
Here the rays are intersected with the road in closed form (a plane) or by a root finder
on the analytic road (vehicle.road), and the sums are numpy's. Tolerances: the kernel's
bisection, R / 2^14 (0.02 mm), on the plane; the heightfield's 1 mm on a feature.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import vehicle.contact as vc
from vehicle.road import Feature, Road
from vehicle.roughness import Roughness
from vehicle.simulate import Simulation, make_car

R0, KR, KZ, N, THMAX = 0.344, 2.0e4, 2.0e5, 15, 0.6
BISECT = R0 / 2 ** vc.ENVELOPING_BISECTIONS


def _axis(yaw: float, camber: float) -> np.ndarray:
    """Spin axis of a wheel heading ``yaw``, its top leaning right by ``camber`` (ISO)."""
    a = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
    return a * math.cos(camber) + np.array([0.0, 0.0, math.sin(camber)])


def _reference(c, a, ray_hit):
    """The radial-spring model written out; ``ray_hit(c, r)`` -> distance along the unit
    ray r from c to the road (0 if c is below it, inf if the ray does not reach it)."""
    f = np.cross(a, [0.0, 0.0, 1.0])
    f /= np.linalg.norm(f)
    up = np.cross(f, a)
    force, tips, w = np.zeros(3), np.zeros(3), 0.0
    for th in np.linspace(-THMAX, THMAX, N):
        r = math.sin(th) * f - math.cos(th) * up
        s = ray_hit(c, r)
        if s >= R0:
            continue
        k = KR * (R0 - s)
        force -= k * r
        tips += k * (c + s * r)
        w += k
    if w == 0.0:
        return -1.0, np.array([0.0, 0.0, 1.0]), c - R0 * up
    return np.linalg.norm(force) / KZ, force / np.linalg.norm(force), tips / w


def _kernel(sim, c, a):
    fw, ro = sim.pipeline.fw, int(sim.pipeline.iw[vc.H_ROAD])
    out = vc.enveloping_contact(fw, ro, *c, *a, R0, N, THMAX, KR, KZ)
    return out[0], np.array(out[1:4]), np.array(out[4:7])


@pytest.fixture(scope="module")
def graded():
    g = 0.06
    return g, Simulation(make_car("sedan"), Road(grade=g))


@pytest.mark.parametrize("yaw, camber, height", [
    (0.0, 0.0, 0.33), (0.5, 0.0, 0.32), (-0.8, 0.08, 0.325), (2.6, -0.05, 0.31)])
def test_enveloping_on_a_graded_plane(graded, yaw, camber, height):
    """A yawed and cambered wheel pressed into the plane z = g x: the kernel's deflection,
    force direction and contact point are the model's, rays intersected exactly."""
    g, sim = graded
    c = np.array([3.0, 0.4, 3.0 * g + height])

    def hit(c, r):
        gap0 = c[2] - g * c[0]
        if gap0 <= 0.0:
            return 0.0
        den = g * r[0] - r[2]
        return gap0 / den if den > 0 else math.inf

    a = _axis(yaw, camber)
    defl, n, p = _kernel(sim, c, a)
    defl_ref, n_ref, p_ref = _reference(c, a, hit)
    assert defl_ref > 0.005
    assert defl == pytest.approx(defl_ref, abs=N * KR * BISECT / KZ)
    assert n == pytest.approx(n_ref, abs=1e-4)
    assert p == pytest.approx(p_ref, abs=2 * BISECT)


def test_enveloping_clear_of_the_road_and_centre_below_it(graded):
    g, sim = graded
    a = _axis(0.3, 0.0)
    c = np.array([0.0, 0.0, R0 + 0.01])                     # every tip clear of the road
    defl, n, p = _kernel(sim, c, a)
    f = np.cross(a, [0, 0, 1.0])
    up = np.cross(f / np.linalg.norm(f), a)
    assert defl == -1.0 and n == pytest.approx([0.0, 0.0, 1.0], abs=0.0)
    assert p == pytest.approx(c - R0 * up, abs=1e-12)
    c = np.array([0.0, 0.0, -0.01])                         # the centre under the road
    defl, n, p = _kernel(sim, c, a)
    ref = _reference(c, a, lambda c, r: 0.0)                # every spring fully pressed
    assert defl == pytest.approx(ref[0], rel=1e-9)
    assert n == pytest.approx(ref[1], abs=1e-9) and p == pytest.approx(ref[2], abs=1e-9)


@pytest.fixture(scope="module")
def banked():
    """A flat-topped block whose side falls off linearly in y: a road that varies across."""
    f = Feature("flat_top", 0.0, 20.0, 0.1, ramp_length=2.0, y_min=0.0, edge_ramp=1.0)
    road = Road(features=(f,))
    return road, Simulation(make_car("sedan"), road)


@pytest.mark.parametrize("yaw, y", [(0.9, -0.5), (-0.4, -0.3), (1.5707963, -0.6)])
def test_enveloping_on_a_road_that_varies_across(banked, yaw, y):
    """A wheel turned across the block's side ramp (height 0.1 (y + 1) on -1 < y < 0): rays
    with a lateral part meet a road that changes along y; the model's rays are found with a
    root finder on the analytic road (1 mm: the heightfield's tolerance)."""
    road, sim = banked
    c = np.array([10.0, y, 0.1 * (y + 1.0) + R0 - 0.02])

    def hit(c, r):
        gap = lambda s: c[2] + s * r[2] - float(road.height(c[0] + s * r[0], c[1] + s * r[1]))
        if gap(0.0) <= 0.0:
            return 0.0
        if gap(R0) > 0.0:
            return math.inf
        return brentq(gap, 0.0, R0, xtol=1e-9)

    a = _axis(yaw, 0.0)
    defl, n, p = _kernel(sim, c, a)
    defl_ref, n_ref, p_ref = _reference(c, a, hit)
    assert defl_ref > 0.005
    assert defl == pytest.approx(defl_ref, abs=N * KR * 1.5e-3 / KZ)
    assert n == pytest.approx(n_ref, abs=0.02)
    assert p == pytest.approx(p_ref, abs=3e-3)
    assert n[1] < -0.01 * abs(math.sin(yaw))      # pushed off the ramp's slope, to -y


# ----------------------------------------------------------------- the spring rate --
@pytest.mark.parametrize("npts, thmax", [(7, 0.6), (21, 1.0), (4, 0.5)])
def test_radial_spring_rate_carries_the_static_load(npts, thmax):
    """At the static deflection on a flat road the springs of radial_spring_rate carry
    kz * deflection: the kernel's equivalent deflection is the deflection itself."""
    flat = Simulation(make_car("sedan"))
    fw, ro = flat.pipeline.fw, int(flat.pipeline.iw[vc.H_ROAD])
    delta = 0.015
    kr = vc.radial_spring_rate(R0, KZ, delta, npts, thmax)
    out = vc.enveloping_contact(fw, ro, 0.0, 0.0, R0 - delta, 0.0, 1.0, 0.0, R0, npts, thmax,
                                kr, KZ)
    assert out[0] == pytest.approx(delta, abs=npts * kr * BISECT / KZ)
    assert out[3] == pytest.approx(1.0, abs=1e-12)
    # by hand for 7 points over +-0.6 rad: kr sum(d_j cos th_j) = kz delta
    th = np.linspace(-thmax, thmax, npts)
    d = np.clip(R0 - (R0 - delta) / np.cos(th), 0.0, None)
    assert kr * float(np.sum(d * np.cos(th))) == pytest.approx(KZ * delta, rel=1e-12)


def test_radial_spring_rate_refuses_springs_that_miss_the_road():
    """Four springs at +-0.5 and +-0.17 rad miss a 1 mm deflection (the central springs need
    r0 (1 - cos 0.17) = 4.9 mm): an error naming the points, the arc and the deflection."""
    with pytest.raises(ValueError, match=r"4 contact points over \+-0\.5 rad: none touches "
                                         r"the road at the static deflection 1\.0 mm"):
        vc.radial_spring_rate(R0, KZ, 0.001, 4, 0.5)
    # 4.949 mm against springs at +-0.2 rad (6.9 mm): the message rounds it to 4.9 mm
    with pytest.raises(ValueError, match=r"deflection 4\.9 mm; use more points"):
        vc.radial_spring_rate(R0, KZ, 0.004949, 4, 0.6)


def test_enveloping_with_the_spin_axis_along_x(graded):
    """A wheel turned exactly across the road (spin axis -x): the same model, no special
    case (its forward direction is -y)."""
    g, sim = graded
    a = np.array([-1.0, 0.0, 0.0])
    c = np.array([2.0, -0.3, 2.0 * g + 0.325])

    def hit(c, r):
        gap0 = c[2] - g * c[0]
        den = g * r[0] - r[2]
        return gap0 / den if den > 0 else math.inf

    defl, n, p = _kernel(sim, c, a)
    defl_ref, n_ref, p_ref = _reference(c, a, hit)
    assert defl_ref > 0.005
    assert defl == pytest.approx(defl_ref, abs=N * KR * BISECT / KZ)
    assert n == pytest.approx(n_ref, abs=1e-4) and p == pytest.approx(p_ref, abs=2 * BISECT)


# ----------------------------------------------------------------- damping helpers --
@pytest.mark.parametrize("c_low, dt", [(8000.0, 1e-3), (8000.0, 1e-2), (100.0, 1e-3)])
def test_low_speed_damping_keeps_the_spin_mode_stable(c_low, dt):
    """The damping c acts on a free wheel's spin as the rate R^2 c / I; explicit Euler is
    stable for rate dt < 2, and the kernel keeps R^2 c / I <= 0.8 / dt, else uses c_low."""
    inertia, radius = 1.7, 0.344
    c = vc.low_speed_damping_for(c_low, inertia, radius, dt)
    rate = radius ** 2 * c / inertia
    assert rate * dt <= 0.8 * (1 + 1e-12)
    if c_low * radius ** 2 / inertia * dt <= 0.8:
        assert c == c_low
    else:
        assert rate * dt == pytest.approx(0.8, rel=1e-12)


@pytest.mark.parametrize("zeta", [0.1, 0.3, 0.9])
def test_carcass_damping_gives_its_damping_ratio(zeta):
    """The slip-deflection spring C / sigma with the damping c on mass m: the damping ratio
    of m x'' + c x' + (C / sigma) x = 0, from its eigenvalues, is zeta."""
    C, sigma, m = 1.2e5, 0.4, 35.0
    c = vc.carcass_damping(C, sigma, m, zeta)
    lam = np.linalg.eigvals(np.array([[0.0, 1.0], [-(C / sigma) / m, -c / m]]))
    assert -lam[0].real / abs(lam[0]) == pytest.approx(zeta, rel=1e-9)


# ----------------------------------------------------------------- the road look-up --
@pytest.fixture(scope="module")
def full_road():
    """A graded road with a split hump (varying across its band's edge), a dip and a rough
    section (its heightfield tiles): every part of the kernel's look-up."""
    feats = (Feature("round_top", 10.0, 3.7, 0.075, y_min=0.0, edge_ramp=0.4),
             Feature("sinusoidal", 20.0, 1.2, -0.03))
    rough = Roughness(road_class="C", seed=5, x_start=30.0, length=40.0, tile_length=10.0)
    road = Road(features=feats, grade=0.03, roughness=rough)
    return road, Simulation(make_car("sedan"), road)


@pytest.mark.parametrize("x_lo, x_hi", [(9.5, 14.2), (19.6, 21.2), (29.0, 71.0)])
def test_kernel_road_is_the_analytic_road_everywhere(full_road, x_lo, x_hi):
    """The kernel's height at random points over the hump (and its band's edge), the dip
    and the rough section's tiles is Road.height within the heightfield
    tolerance, and its normal is (-dz/dx, -dz/dy, 1) / norm of the analytic road's slopes
    (0.05 of slope: the bilinear slope's error, |z''| dx / 2 on cells of up to 0.1 m)."""
    road, sim = full_road
    fw, ro = sim.pipeline.fw, int(sim.pipeline.iw[vc.H_ROAD])
    rng = np.random.default_rng(int(x_lo))
    x = rng.uniform(x_lo, x_hi, 150)
    y = rng.uniform(-1.0, 1.0, 150)
    e = 1e-4
    slope_tol = 0.05       # bilinear slope error <= |z''| dx / 2 on the coarsest cells
    for xi, yi in zip(x, y):
        h, nx, ny, nz = vc.road_height(fw, ro, xi, yi)
        assert h == pytest.approx(float(road.height(xi, yi)), abs=road.tolerance + 1e-6)
        assert nx * nx + ny * ny + nz * nz == pytest.approx(1.0, rel=1e-12)
        kinks_x = (10.0, 13.7, 20.0, 21.2)
        if min(abs(xi - k) for k in kinks_x) < 0.03 or min(abs(yi), abs(yi + 0.4)) < 0.03:
            continue                             # the slope jumps at a feature's kinks
        dzdx = float(road.height(xi + e, yi) - road.height(xi - e, yi)) / (2 * e)
        dzdy = float(road.height(xi, yi + e) - road.height(xi, yi - e)) / (2 * e)
        assert -nx / nz == pytest.approx(dzdx, abs=slope_tol)
        assert -ny / nz == pytest.approx(dzdy, abs=slope_tol)


def test_enveloping_barely_touching_and_clear_with_a_tilted_wheel(graded):
    """A spring just touching (a few hundredths of a millimetre, force well under 1 N) is a
    contact; a cambered wheel clear of the road reports its lowest point c - R0 up, up
    tilted with the wheel."""
    g, sim = graded
    a = _axis(0.4, 0.1)
    f = np.cross(a, [0, 0, 1.0])
    up = np.cross(f / np.linalg.norm(f), a)
    low = -up                                  # the downward radius
    c = np.array([1.0, 0.2, 0.0])
    # the centre height at which the downward radius's tip meets the plane, plus 4e-5 m in
    c[2] = g * (c[0] + R0 * low[0]) - R0 * low[2] - 4e-5
    defl, n, p = _kernel(sim, c, a)
    assert defl > 0.0
    c_clear = c + np.array([0.0, 0.0, 0.1])
    defl, n, p = _kernel(sim, c_clear, a)
    assert defl == -1.0
    assert p == pytest.approx(c_clear - R0 * up, abs=1e-12)
    assert abs(up[0]) > 0.01 and abs(up[1]) > 0.01
