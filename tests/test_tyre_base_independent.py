"""The tyre interface (vehicle/tyres/base.py): the helpers every tyre model inherits, on
tyres made here whose curves are known in closed form, so that each helper's number is
checked against algebra rather than against another helper.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from vehicle.tyres.base import Tyre, smooth_sign


class Cubic(Tyre):
    """Fx = Kx kappa - Kx3 kappa^3, Fy = -(C alpha - C3 alpha^3) sgn-preserving,
    Mz = t C alpha (small-slip trail t), My = -0.01 Fz sgn(vx); closed-form peaks at
    kappa* = sqrt(Kx / (3 Kx3)), alpha* = sqrt(C / (3 C3)); side-dependent Fy offset."""

    name = "cubic"
    unloaded_radius = 0.31

    def __init__(self, kx=8e4, kx3=2e5, c=6e4, c3=2.4e5, trail=0.03, offset=120.0):
        self.kx, self.kx3, self.c, self.c3, self.trail, self.offset = kx, kx3, c, c3, trail, offset

    def forces(self, fz, kappa, alpha, gamma, vx, mu=1.0, side=1):
        fz, kappa, alpha, vx, side = np.broadcast_arrays(
            *(np.asarray(x, dtype=float) for x in (fz, kappa, alpha, vx, side)))
        s = fz / 4000.0
        fx = s * (self.kx * kappa - self.kx3 * kappa ** 3)
        fy = -s * (self.c * alpha - self.c3 * alpha ** 3) + side * self.offset
        mz = self.trail * s * self.c * alpha
        return np.stack([fx, fy, mz, -0.01 * fz * np.sign(vx)], -1)


def test_stiffness_helpers_are_the_slopes_at_zero_slip():
    """Central differences about zero slip of the cubic curves: the cubic term cancels, so
    they are exactly Kx and C (scaled by Fz / 4000) up to rounding; the trail is t; a side
    offset in Fy does not change the slope."""
    t = Cubic()
    for fz in (2000.0, 4000.0, 6500.0):
        s = fz / 4000.0      # default steps 1e-5 in kappa and 1e-4 in alpha
        assert t.slip_stiffness(fz) == pytest.approx(s * (8e4 - 2e5 * 1e-10), rel=1e-9)
        assert t.cornering_stiffness(fz) == pytest.approx(s * (6e4 - 2.4e5 * 1e-8), rel=1e-9)
        assert t.cornering_stiffness(fz, side=-1) == pytest.approx(s * (6e4 - 2.4e5 * 1e-8),
                                                                   rel=1e-9)
        assert t.pneumatic_trail(fz) == pytest.approx(0.03 * 6e4 / (6e4 - 2.4e5 * 1e-8),
                                                      rel=1e-9)
    # the step sizes are used: a coarse step sees the cubic term, -C3 h^2 relative
    h = 0.05
    assert t.cornering_stiffness(4000.0, d_alpha=h) == pytest.approx(6e4 - 2.4e5 * h * h,
                                                                     rel=1e-12)
    assert t.slip_stiffness(4000.0, d_kappa=h) == pytest.approx(8e4 - 2e5 * h * h, rel=1e-12)
    assert t.pneumatic_trail(4000.0, d_alpha=h) == pytest.approx(
        0.03 * 6e4 / (6e4 - 2.4e5 * h * h), rel=1e-12)
    # no side force at all: the trail is reported as 0, not a division by zero
    flat = Cubic(c=0.0, c3=0.0)
    assert flat.pneumatic_trail(4000.0) == 0.0


class Sine(Tyre):
    """Fx = Dx sin(Cx atan(Bx kappa)), Fy = -Dy sin(Cy atan(By alpha)), D = mu Fz: peaks
    mu_x, mu_y at kappa* = tan(pi / (2 Cx)) / Bx (alpha* likewise), inside the sweeps when
    B is large and beyond their ends (1, 0.5) when it is small."""

    def __init__(self, mux, muy, bx, by, c=1.6):
        self.mux, self.muy, self.bx, self.by, self.c = mux, muy, bx, by, c

    def forces(self, fz, kappa, alpha, gamma, vx, mu=1.0, side=1):
        fz, kappa, alpha = np.broadcast_arrays(*(np.asarray(x, dtype=float)
                                                 for x in (fz, kappa, alpha)))
        fx = self.mux * fz * np.sin(self.c * np.arctan(self.bx * kappa))
        fy = -self.muy * fz * np.sin(self.c * np.arctan(self.by * alpha))
        return np.stack([fx, fy, 0 * fz, 0 * fz], -1)


def test_peak_friction_of_the_sweeps():
    """Peaks of |Fx|/Fz over kappa in [-1, 1] (801 points) and |Fy|/Fz over alpha in
    [-0.5, 0.5]: mu_x and mu_y within the grid's (step)^2 error when the peaks lie inside;
    the end values of the sweeps when they lie beyond."""
    t = Sine(1.15, 0.95, 12.0, 9.0)
    got = t.peak_friction(3500.0)
    assert got[0] == pytest.approx(1.15, rel=1e-3) and got[0] <= 1.15
    assert got[1] == pytest.approx(0.95, rel=1e-3) and got[1] <= 0.95
    slow = Sine(1.15, 0.95, 0.3, 0.5)
    want = (1.15 * math.sin(1.6 * math.atan(0.3)), 0.95 * math.sin(1.6 * math.atan(0.25)))
    assert slow.peak_friction(3500.0) == pytest.approx(want, rel=1e-12)
    asym = Sine(1.15, 0.95, 0.3, 0.5)
    asym.forces = lambda fz, k, a, g, v, mu=1.0, side=1: np.stack(   # noqa: E731
        [np.where(np.asarray(k) < 0, 2.0, 1.0) * np.asarray(k) * fz,
         -np.where(np.asarray(a) < 0, 3.0, 1.0) * np.asarray(a) * fz, 0 * fz, 0 * fz], -1)
    assert asym.peak_friction(100.0) == pytest.approx((2.0, 1.5), rel=1e-12)


def probe(fz, kappa, alpha, gamma, vx, mu, side):
    """An MF-like tyre that uses every input: a low-speed fade below 5 m/s and a mild speed
    dependence above, road friction in the peaks only (the zero-slip stiffness is the same
    on any surface, as in the Magic Formula), shifts so that the slope at zero slip does
    see the peak, a side-dependent stiffness and peak, combined-slip reduction, camber
    thrust and camber moment. Returns (..., 4)."""
    fz, kappa, alpha, gamma, vx, mu, side = np.broadcast_arrays(
        *(np.asarray(x, dtype=float) for x in (fz, kappa, alpha, gamma, vx, mu, side)))
    fade = np.minimum(1.0, np.abs(vx) / 5.0)
    sv = 1.0 / (1.0 + 0.004 * np.abs(vx))
    q = 1.0 + 0.1 * side
    dy, dx = fz * sv, (1.1 + 0.05 * side) * fz * sv
    by = 5.0e4 * q * sv / (mu * dy * 1.4)
    bx = 7.0e4 * q * sv / (mu * dx * 1.6)
    fy0 = -mu * dy * np.sin(1.4 * np.arctan(by * (alpha + 0.01)))
    fy = fy0 / (1.0 + 4.0 * kappa ** 2) - 900.0 * gamma * fade
    fx = (mu * dx * np.sin(1.6 * np.arctan(bx * (kappa + 0.004))) / (1.0 + 3.0 * np.tan(alpha) ** 2)
          + 700.0 * gamma ** 2 * fz / 4000.0)
    mz = -(0.03 * q * sv) * fy0 * fade + 40.0 * gamma
    return np.stack([fx, fy, mz, -0.01 * fz * np.sign(vx)], -1)


class Probe(Tyre):
    def forces(self, fz, kappa, alpha, gamma, vx, mu=1.0, side=1):
        return probe(fz, kappa, alpha, gamma, vx, mu, side)


@pytest.mark.parametrize("side", [1, -1])
def test_helpers_evaluate_the_documented_conditions(side):
    """Each helper on a tyre that reacts to every input: its number is the central
    difference (or the sweep maximum) of that tyre at the conditions the helpers document
    (this side, vx = 20 m/s, mu = 1, zero camber, zero slip in the other direction),
    evaluated here from the curve itself; rel 1e-12 (the same arithmetic)."""
    t = Probe()
    fz = 3700.0

    def at(k, a):
        return probe(fz, k, a, 0.0, 20.0, 1.0, side)

    h = 1e-4
    c = -(at(0.0, h)[1] - at(0.0, -h)[1]) / (2 * h)
    assert t.cornering_stiffness(fz, side) == pytest.approx(c, rel=1e-12)
    assert 2e4 < c < 6e4           # and it is the curve's stiffness, near 5e4 q s_v
    trail = -(at(0.0, h)[2] - at(0.0, -h)[2]) / (at(0.0, h)[1] - at(0.0, -h)[1])
    assert t.pneumatic_trail(fz, side) == pytest.approx(trail, rel=1e-12)
    hk = 1e-5
    kx = (at(hk, 0.0)[0] - at(-hk, 0.0)[0]) / (2 * hk)
    assert t.slip_stiffness(fz, side) == pytest.approx(kx, rel=1e-12)
    kap = np.linspace(-1.0, 1.0, 801)
    alp = np.linspace(-0.5, 0.5, 801)
    mux = np.abs(probe(fz, kap, 0.0, 0.0, 20.0, 1.0, side)[:, 0]).max() / fz
    muy = np.abs(probe(fz, 0.0, alp, 0.0, 20.0, 1.0, side)[:, 1]).max() / fz
    assert t.peak_friction(fz, side) == pytest.approx((mux, muy), rel=1e-12)
    assert mux == pytest.approx((1.1 + 0.05 * side) / 1.08, rel=1e-3)   # D / Fz at 20 m/s
    if side == 1:   # the defaults are the left wheel's
        assert t.cornering_stiffness(fz) == t.cornering_stiffness(fz, 1)
        assert t.pneumatic_trail(fz) == t.pneumatic_trail(fz, 1)
        assert t.slip_stiffness(fz) == t.slip_stiffness(fz, 1)
        assert t.peak_friction(fz) == t.peak_friction(fz, 1)


def test_default_forces_loop_over_the_kernel_with_each_sides_row():
    """A compiled-style tyre (force_kernel + params_for): forces() broadcasts scalars and
    arrays, picks each wheel's row by its side and returns (n, 4)."""

    class Kernel(Tyre):
        name = "kernel"

        @staticmethod
        def force_kernel(p, fz, kappa, alpha, gamma, vx, mu):
            return p[0] * fz, kappa + alpha, gamma * vx, mu

        def params_for(self, side):
            return np.array([10.0 if side == 1 else -3.0])

    t = Kernel()
    f = t.forces([100.0, 200.0, 300.0], 0.1, [0.0, 0.2, 0.4], 0.5, 2.0, [1.0, 0.5, 0.25],
                 [1, -1, 1])
    np.testing.assert_allclose(f, [[1000.0, 0.1, 1.0, 1.0], [-600.0, 0.3, 1.0, 0.5],
                                   [3000.0, 0.5, 1.0, 0.25]], rtol=1e-15)
    one = t.forces(50.0, 0.0, 0.0, 0.0, 0.0)
    assert one.shape == (4,) and one[0] == 500.0 and one[3] == 1.0
    grid = t.forces(np.ones((2, 3)), 0.0, 0.0, 0.0, 0.0, 1.0, -1)
    assert grid.shape == (2, 3, 4) and np.all(grid[..., 0] == -3.0)


def test_base_defaults_and_errors():
    t = Tyre()
    with pytest.raises(NotImplementedError, match=r"Tyre must override forces\(\) or provide "
                                                  r"force_kernel"):
        t.forces(1000.0, 0.0, 0.0, 0.0, 10.0)
    np.testing.assert_array_equal(t.params_for(1), [0.0])
    np.testing.assert_array_equal(t.relaxation_lengths([10.0, 3000.0]), [[0.3, 0.5]] * 2)
    np.testing.assert_array_equal(t.relaxation_lengths(1.0), [[0.3, 0.5]])
    assert t.describe() == {"model": "tyre", "unloaded_radius_m": 0.3,
                            "vertical_stiffness_N_per_m": 2.0e5,
                            "vertical_damping_Ns_per_m": 200.0}
    assert (t.name, t.width, t.force_kernel, t.relaxation_kernel) == ("tyre", 0.205, None, None)

    class Relax(Tyre):
        @staticmethod
        def relaxation_kernel(p, fz):
            return p[0] * fz, 2.0 * p[0]

        def params_for(self, side):
            return np.array([0.001 * side])

    np.testing.assert_allclose(Relax().relaxation_lengths([100.0, 400.0]),
                               [[0.1, 0.002], [0.4, 0.002]], rtol=1e-15)
    np.testing.assert_allclose(Relax().relaxation_lengths([100.0], side=-1), [[-0.1, -0.002]],
                               rtol=1e-15)


def test_smooth_sign():
    xs = [-1.0, -0.1, -0.05, 0.0, 0.02, 0.1, 0.1000001, 3.0]
    assert [smooth_sign(x, 0.1) for x in xs] == pytest.approx(
        [-1.0, -1.0, -0.5, 0.0, 0.2, 1.0, 1.0, 1.0], rel=1e-12)
    assert smooth_sign(0.3, 0.0) == 1.0 and smooth_sign(-0.3, 0.0) == -1.0
    assert smooth_sign(0.0, 0.0) == 0.0


def test_kernel_tyres_take_arrays_of_any_shape_and_mixed_sides():
    """forces() of a kernel tyre (Fiala, through the compiled batch) on (2, 3) arrays with
    left and right wheels mixed: each element is the force of that one wheel alone (the
    one-wheel results are checked against the published equations in
    tests/test_fiala_independent.py)."""
    from vehicle.params import load_preset
    from vehicle.tyres import make_tyre

    tyre = make_tyre(load_preset("sedan"))
    rng = np.random.default_rng(4)
    shape = (2, 3)
    fz = rng.uniform(1500.0, 6000.0, shape)
    kappa = rng.uniform(-0.2, 0.2, shape)
    alpha = rng.uniform(-0.2, 0.2, shape)
    gamma = rng.uniform(-0.05, 0.05, shape)
    vx = rng.uniform(5.0, 30.0, shape)
    side = np.array([[1, -1, 1], [-1, -1, 1]])
    out = tyre.forces(fz, kappa, alpha, gamma, vx, 1.0, side)
    assert out.shape == shape + (4,)
    for idx in np.ndindex(shape):
        one = tyre.forces(fz[idx], kappa[idx], alpha[idx], gamma[idx], vx[idx], 1.0,
                          int(side[idx]))
        assert out[idx] == pytest.approx(np.asarray(one).reshape(4), rel=1e-12, abs=1e-9)
