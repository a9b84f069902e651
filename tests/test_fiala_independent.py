"""The Fiala and linear tyres (vehicle/tyres/fiala.py) against values computed here, not by
the module.

Two independent references:

* the published Fiala equations of the MSC.ADAMS / Chrono form (docs/fiala.md: friction
  interpolated by the comprehensive slip, critical slip and critical slip angle, the width as
  the lever of the aligning moment), written out below in NumPy in their published shape
  (critical slip angle alpha_c = atan(3 mu Fz / CALPHA) instead of the sign of H);
* a second model: the brush model with a parabolic pressure distribution, integrated
  numerically over the contact patch, of which the Fiala lateral force and aligning moment
  are the closed form (Pacejka, *Tire and Vehicle Dynamics*, 3rd ed., sec. 3.2.2: with
  theta = C / (3 mu Fz) and H = 1 - theta |tan alpha|, Fy = mu Fz (1 - H^3) and
  Mz = mu Fz a (1 - H) H^3 for a patch of half-length a; the ADAMS form takes a = W).

Each tolerance says why it is what it is. The tyres are built from explicit numbers here (and
once through the sedan's vehicle file, for the ``tyre.model`` registry).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from vehicle.params import load_preset
from vehicle.tyres import FialaTyre, LinearTyre, make_tyre
from vehicle.tyres.fiala import constant_relaxation, fiala_forces, linear_forces

# a parameter set unlike the sedan's, so that no number coincides with a preset value
P = dict(unloaded_radius=0.31, width=0.19, vertical_stiffness=2.1e5, vertical_damping=120.0,
         cslip=61000.0, calpha=43000.0, umin=0.7, umax=1.05, rolling_resistance=0.015,
         relaxation_length_kappa=0.21, relaxation_length_alpha=0.37)
V = 15.0   # m/s: far above the 0.1 m/s over which the rolling-resistance sign is smoothed


def published_fiala(p, fz, kappa, alpha, mu=1.0, vx=V):
    """The ADAMS Fiala equations for arrays of inputs; returns (fx, fy, mz, my), ISO-W.

    SSa = min(1, sqrt(kappa^2 + tan^2 alpha)); U = mu (UMAX - SSa (UMAX - UMIN));
    S_crit = U Fz / (2 CSLIP): Fx = CSLIP kappa below, sgn(kappa)(U Fz - (U Fz)^2 /
    (4 |kappa| CSLIP)) above; alpha_crit = atan(3 U Fz / CALPHA): below it
    H = 1 - CALPHA |tan alpha| / (3 U Fz), Fy = -U Fz (1 - H^3) sgn(alpha),
    Mz = U Fz W (1 - H) H^3 sgn(alpha); above it Fy = -U Fz sgn(alpha), Mz = 0.
    Then (Fx, Fy) is scaled into the circle of radius U Fz; My = -Cr Fz R0 sgn(vx) with the
    sign made linear over |vx| < 0.1 m/s.
    """
    fz, kappa, alpha, mu, vx = np.broadcast_arrays(*(np.asarray(x, dtype=float)
                                                     for x in (fz, kappa, alpha, mu, vx)))
    t = np.tan(alpha)
    ssa = np.minimum(1.0, np.hypot(kappa, t))
    u = mu * (p["umax"] - ssa * (p["umax"] - p["umin"]))
    f_max = u * fz
    s_crit = f_max / (2.0 * p["cslip"])
    with np.errstate(divide="ignore", invalid="ignore"):
        sliding_x = np.sign(kappa) * (f_max - f_max ** 2 / (4.0 * np.abs(kappa) * p["cslip"]))
    fx = np.where(np.abs(kappa) < s_crit, p["cslip"] * kappa, sliding_x)
    alpha_crit = np.arctan(3.0 * f_max / p["calpha"])
    h = 1.0 - p["calpha"] * np.abs(t) / (3.0 * f_max)
    adhesion = np.abs(alpha) < alpha_crit
    fy = np.where(adhesion, -f_max * (1.0 - h ** 3), -f_max) * np.sign(alpha)
    mz = np.where(adhesion, f_max * p["width"] * (1.0 - h) * h ** 3, 0.0) * np.sign(alpha)
    res = np.hypot(fx, fy)
    scale = np.where(res > f_max, f_max / np.where(res > 0, res, 1.0), 1.0)
    sign_v = np.clip(vx / 0.1, -1.0, 1.0)
    my = -p.get("rolling_resistance", 0.0) * fz * p["unloaded_radius"] * sign_v
    return fx * scale, fy * scale, mz, my


def brush_side_force(fz, alpha, c_alpha, mu, half_length, n=40001):
    """Pure side slip of a brush model with parabolic pressure q(x) = 3 Fz / (4 a)
    (1 - (x/a)^2) on -a <= x <= a (leading edge x = a), bristle stiffness per length
    c_p = C_alpha / (2 a^2) (so that dFy/dalpha = -C_alpha at zero slip): the bristle at x
    is deflected (a - x) tan(alpha) while it adheres and carries mu q(x) once it slides.
    Returns (Fy, Mz about the patch centre), ISO-W, by the trapezoidal rule."""
    a = half_length
    x = np.linspace(-a, a, n)
    q = 0.75 * fz / a * (1.0 - (x / a) ** 2)
    c_p = c_alpha / (2.0 * a * a)
    line = np.minimum(c_p * (a - x) * abs(math.tan(alpha)), mu * q)   # N/m, opposing slip
    s = math.copysign(1.0, alpha)
    return -s * np.trapezoid(line, x), -s * np.trapezoid(x * line, x)


def kernel(p, fz, kappa, alpha, mu=1.0, vx=V, gamma=0.0):
    row = FialaTyre(**p).params_for(1)
    return np.array([fiala_forces(row, float(f), float(k), float(a), gamma, float(v), float(m))
                     for f, k, a, v, m in zip(*np.broadcast_arrays(*map(np.atleast_1d,
                                                                 (fz, kappa, alpha, vx, mu))))])


# -- the published equations ------------------------------------------------------------------
def test_pure_and_combined_slip_match_the_published_equations():
    """A grid over load, slip, slip angle and road friction, crossing both critical slips and
    the friction circle: every output equals the published form within 1e-9 relative to
    mu Fz (the same arithmetic in another order: rounding only)."""
    fz = np.array([0.5, 800.0, 3500.0, 7000.0])     # 0.5 N: a wheel just touching
    kap = np.array([-1.0, -0.3, -0.02, -0.004, 0.0, 0.003, 0.01, 0.05, 0.4, 1.5])
    alp = np.array([-0.6, -0.15, -0.05, -0.01, 0.0, 0.002, 0.02, 0.08, 0.3, 1.2])
    mu = np.array([1.0, 0.35])
    F, K, A, M = (g.ravel() for g in np.meshgrid(fz, kap, alp, mu, indexing="ij"))
    got = kernel(P, F, K, A, M)
    want = np.column_stack(published_fiala(P, F, K, A, M))
    scale = (P["umax"] * M * F)[:, None]
    np.testing.assert_allclose(got / scale, want / scale, rtol=0, atol=1e-9)
    # the grid does cross the regimes it is meant to
    s_crit = P["umax"] * M * F / (2 * P["cslip"])
    assert np.any(np.abs(K) < s_crit) and np.any(np.abs(K) > s_crit)
    assert np.any(np.hypot(*want[:, :2].T) >= 0.999 * (P["umin"] * M * F))


def test_side_force_and_aligning_moment_are_the_brush_model():
    """The numerically integrated brush model (half-length a = W) gives Fiala's Fy and Mz
    at every slip angle up to beyond full sliding; 2e-5 of mu Fz: the trapezoidal error of
    the kink where adhesion ends (40001 points)."""
    fz = 4200.0
    for mu in (1.0, 0.5):
        for alpha in (-0.2, -0.03, 0.001, 0.01, 0.04, 0.09, 0.25):
            got = kernel(P, fz, 0.0, alpha, mu)[0]
            u = mu * (P["umax"] - (P["umax"] - P["umin"]) * abs(math.tan(alpha)))
            fy, mz = brush_side_force(fz, alpha, P["calpha"], u, P["width"])
            assert got[1] == pytest.approx(fy, abs=2e-5 * u * fz), (mu, alpha)
            assert got[2] == pytest.approx(mz, abs=2e-5 * u * fz * P["width"]), (mu, alpha)


def test_closed_form_properties():
    """Slopes CSLIP and -CALPHA at the origin; trail W/3 at small slip; Mz peaks at
    (27/256) mu Fz W where H = 3/4; Fx is continuous with its slope at the critical slip
    (Fx = mu Fz / 2 there) and tends to mu Fz; Fy reaches mu Fz exactly at alpha_c."""
    fz, h = 5000.0, 1e-7
    f = kernel(P, fz, [h, -h, 0.0, 0.0], [0.0, 0.0, h, -h])
    assert (f[0, 0] - f[1, 0]) / (2 * h) == pytest.approx(P["cslip"], rel=1e-9)
    assert (f[2, 1] - f[3, 1]) / (2 * h) == pytest.approx(-P["calpha"], rel=1e-6)
    assert f[2, 2] / -f[2, 1] == pytest.approx(P["width"] / 3, rel=1e-5)
    # Mz maximum: H = 3/4 <=> tan(alpha) = 3 U Fz / (4 CALPHA), U at that slip (iterate)
    t = 0.0
    for _ in range(60):
        u = P["umax"] - (P["umax"] - P["umin"]) * t
        t = 0.75 * u * fz / P["calpha"]
    mz = kernel(P, fz, 0.0, math.atan(t))[0, 2]
    assert mz == pytest.approx(27 / 256 * u * fz * P["width"], rel=1e-9)
    # critical slip, from the zero-camber, zero-alpha friction U(kappa) = UMAX - dU kappa
    du = P["umax"] - P["umin"]
    kc = P["umax"] * fz / (2 * P["cslip"] + du * fz)        # kappa = U(kappa) Fz / (2 CSLIP)
    uc = P["umax"] - du * kc
    fx = kernel(P, fz, [kc * (1 - 1e-9), kc * (1 + 1e-9), 50.0], 0.0)[:, 0]
    assert fx[0] == pytest.approx(uc * fz / 2, rel=1e-7)
    assert fx[1] == pytest.approx(uc * fz / 2, rel=1e-7)
    assert fx[2] == pytest.approx(P["umin"] * fz * (1 - P["umin"] * fz / (200 * P["cslip"])),
                                  rel=1e-12)
    tc = 3 * P["umax"] * fz / P["calpha"]          # below SSa = 1 only if tc < 1
    tc = 3 * (P["umax"] - du * tc) * fz / P["calpha"]
    for _ in range(60):
        tc = 3 * (P["umax"] - du * tc) * fz / P["calpha"]
    fy = kernel(P, fz, 0.0, math.atan(tc) * (1 + 1e-9))[0, 1]
    assert fy == pytest.approx(-(P["umax"] - du * tc) * fz, rel=1e-7)


def test_friction_interpolates_from_umax_to_umin():
    """At zero slip the friction is UMAX (a locked wheel, SSa = 1, slides at UMIN): the
    sliding Fx at kappa = -1 is -(UMIN Fz - (UMIN Fz)^2 / (4 CSLIP)); beyond SSa = 1 it stays
    UMIN; in between it is linear in SSa (rel 1e-12: the same formula)."""
    fz = 3000.0
    locked = kernel(P, fz, [-1.0, -3.0], 0.0)[:, 0]
    u = P["umin"] * fz
    assert locked[0] == pytest.approx(-(u - u * u / (4 * P["cslip"])), rel=1e-12)
    assert locked[1] == pytest.approx(-(u - u * u / (12 * P["cslip"])), rel=1e-12)
    # full sliding in alpha (H <= 0) at SSa = 0.5 and SSa >= 1: |Fy| = U Fz
    for t, ssa in ((0.5, 0.5), (2.0, 1.0)):
        fy = kernel(P, fz, 0.0, math.atan(t))[0, 1]
        assert fy == pytest.approx(-(P["umax"] - (P["umax"] - P["umin"]) * ssa) * fz, rel=1e-12)


def test_friction_circle_keeps_the_direction():
    """Combined slip beyond the circle: |F| = U Fz exactly and the direction is that of the
    unscaled pure-slip pair (rel 1e-12)."""
    fz = 4000.0
    for kap, alp in ((0.2, 0.1), (-0.5, -0.3), (0.05, -0.2), (-0.02, 0.4)):
        f = kernel(P, fz, kap, alp)[0]
        t = math.tan(alp)
        u = P["umax"] - (P["umax"] - P["umin"]) * min(1.0, math.hypot(kap, t))
        assert math.hypot(f[0], f[1]) == pytest.approx(u * fz, rel=1e-12)
        if abs(kap) < u * fz / (2 * P["cslip"]):
            fx0 = P["cslip"] * kap
        else:
            fx0 = math.copysign(u * fz - (u * fz) ** 2 / (4 * abs(kap) * P["cslip"]), kap)
        hh = 1 - P["calpha"] * abs(t) / (3 * u * fz)
        fy0 = -u * fz * (1 - max(hh, 0.0) ** 3) * math.copysign(1.0, alp)
        assert math.atan2(f[1], f[0]) == pytest.approx(math.atan2(fy0, fx0), rel=1e-12)
    # inside the circle nothing is scaled: each force is its pure-slip formula at the
    # friction of the combined slip
    kap, alp = 0.004, 0.006
    f = kernel(P, fz, kap, alp)[0]
    u = P["umax"] - (P["umax"] - P["umin"]) * math.hypot(kap, math.tan(alp))
    hh = 1 - P["calpha"] * math.tan(alp) / (3 * u * fz)
    assert f[0] == pytest.approx(P["cslip"] * kap, rel=1e-12)
    assert f[1] == pytest.approx(-u * fz * (1 - hh ** 3), rel=1e-12)
    assert f[2] == pytest.approx(u * fz * P["width"] * (1 - hh) * hh ** 3, rel=1e-12)


def test_mirrored_slips_give_mirrored_forces():
    """alpha -> -alpha negates Fy and Mz and keeps Fx; kappa -> -kappa negates Fx (below
    the friction circle) and keeps Fy; exactly (the formulas are odd)."""
    fz = np.full(6, 3800.0)
    kap = np.array([0.0, 0.01, 0.1, 0.0, 0.02, 0.3])
    alp = np.array([0.01, 0.0, 0.0, 0.2, 0.05, 0.1])
    a, b = kernel(P, fz, kap, alp), kernel(P, fz, -kap, -alp)
    np.testing.assert_array_equal(b[:, :3], -a[:, :3])
    c = kernel(P, fz, kap, -alp)
    np.testing.assert_array_equal(c[:, 0], a[:, 0])
    np.testing.assert_array_equal(c[:, 1:3], -a[:, 1:3])
    assert np.all(a[1:3, 0] > 0) and np.all(a[[0, 3], 1] < 0) and np.all(a[[0, 3], 2] > 0)


def test_camber_has_no_effect():
    """The Fiala tyre has no camber thrust: gamma changes nothing (exact)."""
    a = kernel(P, 3000.0, 0.05, 0.03)
    b = kernel(P, 3000.0, 0.05, 0.03, gamma=0.1)
    np.testing.assert_array_equal(a, b)


def test_rolling_resistance_and_its_smoothed_sign():
    """My = -Cr Fz R0 sgn(vx), linear in vx over |vx| < 0.1 m/s (half at 0.05 m/s, 0 at
    rest), for both tyres; the forces do not depend on vx (rel 1e-12)."""
    fz, vx = 3000.0, np.array([-2.0, -0.1, -0.05, 0.0, 0.05, 0.1, 2.0])
    full = P["rolling_resistance"] * fz * P["unloaded_radius"]
    want = -full * np.array([-1.0, -1.0, -0.5, 0.0, 0.5, 1.0, 1.0])
    f = kernel(P, fz, 0.02, 0.01, vx=vx)
    np.testing.assert_allclose(f[:, 3], want, rtol=1e-12, atol=0)
    assert np.all(f[:, :3] == f[0, :3])
    lin = LinearTyre(**{k: v for k, v in P.items() if k not in ("umin", "umax")}, trail=0.02)
    np.testing.assert_allclose(lin.forces(fz, 0.02, 0.01, 0.0, vx)[:, 3], want, rtol=1e-12)


@pytest.mark.parametrize("fz", [0.0, -250.0])
def test_no_load_no_force(fz):
    """Lifted off (Fz <= 0): all four outputs are exactly 0, whatever the slips."""
    for cls, p in ((FialaTyre, P), (LinearTyre, {k: v for k, v in P.items()
                                                 if k not in ("umin", "umax")})):
        row = cls(**p).params_for(1)
        out = cls.force_kernel(row, fz, 0.2, -0.1, 0.0, 10.0, 1.0)
        assert tuple(out) == (0.0, 0.0, 0.0, 0.0)


# -- the linear tyre --------------------------------------------------------------------------
def test_linear_tyre_is_linear_at_any_slip():
    """Fx = CSLIP kappa, Fy = -CALPHA alpha, Mz = trail CALPHA alpha, no friction limit and
    no load dependence (rel 1e-12), as the bicycle model's closed forms assume."""
    p = {k: v for k, v in P.items() if k not in ("umin", "umax")}
    lin = LinearTyre(**p, trail=0.027)
    kap = np.array([0.001, -0.4, 2.0, 0.0])
    alp = np.array([0.0, 0.3, -0.7, 0.05])
    f = lin.forces(np.array([500.0, 3000.0, 9000.0, 100.0]), kap, alp, 0.1, V)
    np.testing.assert_allclose(f[:, 0], P["cslip"] * kap, rtol=1e-12)
    np.testing.assert_allclose(f[:, 1], -P["calpha"] * alp, rtol=1e-12)
    np.testing.assert_allclose(f[:, 2], 0.027 * P["calpha"] * alp, rtol=1e-12)
    assert lin.cornering_stiffness(2000.0) == pytest.approx(P["calpha"], rel=1e-9)
    assert lin.pneumatic_trail(2000.0) == pytest.approx(0.027, rel=1e-9)
    assert lin.slip_stiffness(2000.0) == pytest.approx(P["cslip"], rel=1e-9)
    row = lin.params_for(-1)
    assert linear_forces(row, 100.0, 0.0, 0.0, 0.0, V, 1.0)[:3] == (0.0, -0.0, 0.0)
    # a wheel just touching (0.5 N) has the full linear forces
    f = linear_forces(row, 0.5, 0.01, 0.02, 0.0, V, 1.0)
    assert f[0] == pytest.approx(P["cslip"] * 0.01, rel=1e-12)
    assert f[1] == pytest.approx(-P["calpha"] * 0.02, rel=1e-12)


# -- construction, defaults, relaxation, registry ---------------------------------------------
def test_defaults_and_relaxation_lengths():
    """Without the optional keys: umin = umax = 1 (so Fmax = Fz), no rolling resistance,
    relaxation lengths 0.3 / 0.5 m at any load, trail 0; given keys are used as given."""
    req = {k: P[k] for k in ("unloaded_radius", "width", "vertical_stiffness",
                             "vertical_damping", "cslip", "calpha")}
    t = FialaTyre(**req)
    f = t.forces(2000.0, 0.0, 1.5, 0.0, V)
    assert f[1] == pytest.approx(-2000.0, rel=1e-12) and f[3] == 0.0
    # full sliding at SSa = 0.5 and at zero slip's side: (UMAX + UMIN) / 2 = 1
    assert t.forces(2000.0, 0.0, math.atan(0.5), 0.0, V)[1] == pytest.approx(-2000.0, rel=1e-12)
    np.testing.assert_array_equal(t.relaxation_lengths([0.0, 1e3, 1e4]),
                                  [[0.3, 0.5]] * 3)
    assert LinearTyre(**req).forces(2000.0, 0.0, 0.1, 0.0, V)[2] == 0.0
    t = FialaTyre(**P)
    np.testing.assert_array_equal(t.relaxation_lengths([10.0, 5e3]), [[0.21, 0.37]] * 2)
    assert constant_relaxation(t.params_for(1), 123.0) == (0.21, 0.37)
    assert (t.unloaded_radius, t.width, t.vertical_stiffness, t.vertical_damping) == (
        0.31, 0.19, 2.1e5, 120.0)
    d = t.describe()
    assert d["model"] == "fiala" and d["cslip_N"] == 61000.0
    assert d["calpha_N_per_rad"] == 43000.0 and (d["umin"], d["umax"]) == (0.7, 1.05)
    assert d["unloaded_radius_m"] == 0.31 and d["vertical_stiffness_N_per_m"] == 2.1e5
    assert d["vertical_damping_Ns_per_m"] == 120.0
    assert LinearTyre.name == "linear"
    # each side gets its own copy of the (symmetric) row
    r1 = t.params_for(1)
    r1[:] = 0.0
    np.testing.assert_array_equal(t.params_for(-1), t.params_for(1))
    assert t.params_for(1)[2] == 61000.0


@pytest.mark.parametrize("key,value,why", [
    ("unloaded_radius", 0.0, "must be > 0"), ("width", -0.1, "must be > 0"),
    ("vertical_stiffness", 0.0, "must be > 0"), ("cslip", 0.0, "must be > 0"),
    ("calpha", -1.0, "must be > 0"), ("relaxation_length_kappa", 0.0, "must be > 0"),
    ("relaxation_length_alpha", 0.0, "must be > 0"), ("vertical_damping", -1.0, "must be >= 0"),
    ("umin", -0.1, "must be >= 0"), ("umax", -0.1, "must be >= 0"),
    ("rolling_resistance", -0.01, "must be >= 0"), ("trail", -0.01, "must be >= 0"),
])
def test_bad_parameters_are_named(key, value, why):
    p = dict(P, **{key: value})
    with pytest.raises(ValueError) as exc:
        FialaTyre(**p)
    assert str(exc.value).startswith(f"tyre.{key} = {value!r}: {why}")


def test_zero_is_allowed_where_the_rule_is_nonnegative_and_umin_above_umax_is_refused():
    p = dict(P, vertical_damping=0.0, rolling_resistance=0.0, umin=0.0, trail=0.0)
    assert FialaTyre(**p).vertical_damping == 0.0
    assert FialaTyre(**dict(P, umin=0.8, umax=0.8)).forces(1000.0, 0.0, 2.0, 0.0, V)[1] \
        == pytest.approx(-800.0, rel=1e-12)
    with pytest.raises(ValueError) as exc:
        FialaTyre(**dict(P, umin=1.1, umax=1.0))
    assert str(exc.value) == "tyre.umin = 1.1 exceeds tyre.umax = 1.0: need umin <= umax"


def test_vehicle_file_tyre_models():
    """tyre.model = "fiala" and "linear" build the tyre from their sections: the sedan's
    [tyre.fiala] numbers reach the kernel (at tan(alpha) = 0.5, past full sliding, Fy =
    -(UMAX + UMIN)/2 Fz; rel 1e-12), and [tyre.linear] with a trail gives Fy = -CALPHA alpha,
    Mz = trail CALPHA alpha and its relaxation lengths."""
    p = load_preset("sedan")
    t = make_tyre(p)
    sec = p.raw["tyre"]["fiala"]
    assert isinstance(t, FialaTyre)
    fy = t.forces(3000.0, 0.0, math.atan(0.5), 0.0, V)[1]
    assert fy == pytest.approx(-(sec["umax"] + sec["umin"]) / 2 * 3000.0, rel=1e-12)
    ov = {"tyre.model": "linear", "tyre.linear.unloaded_radius": 0.33, "tyre.linear.width": 0.2,
          "tyre.linear.vertical_stiffness": 1.9e5, "tyre.linear.vertical_damping": 90.0,
          "tyre.linear.cslip": 70000.0, "tyre.linear.calpha": 52000.0, "tyre.linear.trail": 0.031,
          "tyre.linear.relaxation_length_alpha": 0.41}
    lt = make_tyre(load_preset("sedan", ov))
    assert isinstance(lt, LinearTyre) and lt.unloaded_radius == 0.33
    f = lt.forces(3000.0, 0.02, 0.3, 0.0, V)
    assert f[0] == pytest.approx(70000.0 * 0.02, rel=1e-12)
    assert f[1] == pytest.approx(-52000.0 * 0.3, rel=1e-12)
    assert f[2] == pytest.approx(0.031 * 52000.0 * 0.3, rel=1e-12)
    np.testing.assert_array_equal(lt.relaxation_lengths([3000.0]), [[0.3, 0.41]])


def test_every_tyre_fiala_key_of_a_vehicle_file_reaches_the_tyre():
    """Each [tyre.fiala] key set to its own number through the vehicle-file overrides shows
    in the tyre's numbers: radius, stiffness and damping as attributes, the width through
    the zero-slip trail W/3, CSLIP and CALPHA as the slopes, UMAX at small slip and UMIN at
    full sliding, Cr through My = -Cr Fz R0, the two relaxation lengths."""
    keys = dict(unloaded_radius=0.327, width=0.231, vertical_stiffness=171000.0,
                vertical_damping=95.0, cslip=67000.0, calpha=47000.0, umin=0.83, umax=1.07,
                rolling_resistance=0.0135, relaxation_length_kappa=0.26,
                relaxation_length_alpha=0.41)
    t = make_tyre(load_preset("sedan", {f"tyre.fiala.{k}": v for k, v in keys.items()}))
    assert (t.unloaded_radius, t.vertical_stiffness, t.vertical_damping) == (0.327, 171000.0, 95.0)
    ref = published_fiala(keys, 3000.0, 0.0, np.array([1e-4, -1e-4]))
    assert t.pneumatic_trail(3000.0) == pytest.approx(-(ref[2][0] - ref[2][1])
                                                      / (ref[1][0] - ref[1][1]), rel=1e-9)
    assert t.pneumatic_trail(3000.0) == pytest.approx(0.231 / 3, rel=2e-3)   # W/3 as h -> 0
    assert t.slip_stiffness(3000.0) == pytest.approx(67000.0, rel=1e-6)
    assert t.cornering_stiffness(3000.0) == pytest.approx(-(ref[1][0] - ref[1][1]) / 2e-4,
                                                          rel=1e-9)
    assert t.cornering_stiffness(3000.0) == pytest.approx(47000.0, rel=1e-3)  # CALPHA, h -> 0
    assert t.forces(3000.0, 0.0, 2.0, 0.0, V)[1] == pytest.approx(-0.83 * 3000.0, rel=1e-12)
    tiny = math.atan(1e-6)
    u = 1.07 - (1.07 - 0.83) * 1e-6
    h = 1 - 47000.0 * 1e-6 / (3 * u * 3000.0)
    assert t.forces(3000.0, 0.0, tiny, 0.0, V)[1] == pytest.approx(-u * 3000.0 * (1 - h ** 3),
                                                                    rel=1e-9)
    assert t.forces(3000.0, 0.0, 0.0, 0.0, V)[3] == pytest.approx(-0.0135 * 3000.0 * 0.327,
                                                                   rel=1e-12)
    np.testing.assert_array_equal(t.relaxation_lengths([3000.0]), [[0.26, 0.41]])
