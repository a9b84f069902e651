"""ISO 8608 random road roughness: two correlated wheel tracks, the analytic surface they
span, and the heightfield tiles that carry it into MuJoCo (hooked into vehicle.road; read
by the tyres through vehicle.contact).

Frame: earth axes of vehicle.conventions (x along the road, y left, z up); SI units;
spatial frequency ``n`` in cycles/m (wavelength 1/n).

Displacement PSD (ISO 8608:2016, clause 5 and Table 1)
------------------------------------------------------
One-sided displacement power spectral density of a track profile

    Gd(n) = Gd(n0) (n / n0)^-w,     n0 = 0.1 cycles/m,  w = 2 (the standard's fit; any
                                     w > 0 may be given)  [m^3 = m^2 / (cycles/m)]

with Gd(n0) the geometric mean of the class limits (Table 1, in 1e-6 m^3): A 16, B 64,
C 256, D 1024, E 4096, F 16384, G 65536, H 262144 (class k = 0..7 spans
[8, 32] 4^k 1e-6 m^3; A starts at 0). ``gd0`` may be given instead of a class.

Generation: the harmonic method (sum of sines with random phases)
------------------------------------------------------------------
Each track is a finite Fourier series of period ``P`` (``period``, default ``length``):

    z_L(x) = sum_k A_k cos(2 pi n_k u + phi_k),     u = x - x_start,  n_k = k / P,
    A_k = sqrt(2 integral of Gd over [n_k - dn/2, n_k + dn/2] within [n_min, n_max]),
    dn = 1 / P,

the phases phi_k uniform in [0, 2 pi) from ``numpy.random.default_rng(seed)`` (the same
seed gives the same road). The amplitudes are deterministic, as in the harmonic formula
used with ISO 8608 spectra, A_k = sqrt(2 Gd(n_k) dn) (written out, e.g., in Agostinacchio,
Ciampa & Olita, Eur. Transp. Res. Rev. 6 (2014) 267-275), with Gd dn replaced by its
integral over the line's bin so that the power in any band, and the variance (the
integral of Gd over [n_min, n_max]), are exact even where few lines fall (with Gd(n_k) dn
the variance of a 500 m period from n_min = 0.01 comes out 11 % high, from its first
lines). One full period therefore has exactly the class's PSD: only an estimator that sees
less than a period (or windows it) has scatter, see the tests.

Left-right coherence
--------------------
``coherence = "isotropic"``: the isotropic-surface model (Kamash & Robson, J. Sound Vib.
57 (1978) 89-100; Robson, Int. J. Vehicle Design 1 (1979) 25-35): a surface whose 2-D
spectrum depends on |wavenumber| only. For Gd ~ n^-w its 2-D spectrum goes as
|kappa|^-(w+1), and the cross-spectrum of two parallel lines a distance B apart, divided by
Gd, is the real coherence function

    gamma(n) = G_LR(n) / Gd(n) = 2^(1 - nu) / Gamma(nu) x^nu K_nu(x),   x = 2 pi n B,
                                  nu = w / 2     (w = 2: gamma = x K_1(x))

(K_nu the modified Bessel function of the second kind): 1 at long wavelengths, 0.5 at
x = 1.26, 0.1 at x = 3.2 (w = 2). The magnitude-squared coherence is gamma^2.

The right track takes the left one's amplitudes and the phases phi_k + s_k theta_k with
cos theta_k = gamma(n_k) and s_k = +1, -1 alternately from one harmonic to the next: then
E[Z_L Z_R*] / Gd = cos theta = gamma, the quadrature part cancels over any band of more
than two lines (the isotropic cross-spectrum is real), both tracks keep the exact PSD, and
the in-phase ((z_L + z_R) / 2) and anti-phase ((z_L - z_R) / 2) components have the
deterministic powers Gd (1 + gamma) / 2 and Gd (1 - gamma) / 2. Other models:
``in_phase`` (z_R = z_L, gamma = 1), ``anti_phase`` (z_R = -z_L, gamma = -1),
``independent`` (own random phases, gamma = 0). ``right_class`` gives the right track
another class ("none": a smooth right track, the split-track case); its amplitudes scale
by sqrt(Gd_right / Gd_left), the coherence is unchanged.

The surface
-----------
The tracks run along y = +B/2 (left, z_L) and y = -B/2 (right, z_R), B = ``track``. Across
the road the surface is the straight line through them (a ruled surface: each cross-section
is a straight crossfall), from y = -y1 to y1, y1 = B/2 + ``margin``; from |y| = y1 it falls
linearly to zero at |y| = 3 y1, and beyond that the road is the plane. Along x the whole is
multiplied by a raised-cosine fade over ``fade`` metres at both ends of
[x_start, x_start + length] and is zero outside it, so the rough section joins the plane
continuously:

    z(x, y) = f(x) [ (1/2 + y/B) z_L(x) + (1/2 - y/B) z_R(x) ]          |y| <= y1
    z(x, y) = z(x, +-y1) (3 y1 - |y|) / (2 y1)                     y1 < |y| <= 3 y1

Every cross-section is piecewise linear in y with its kinks at y = -3 y1, -y1, y1, 3 y1,
equally spaced, so a heightfield with those four rows is exact across the road; along x the
node spacing is refined (by 1.5 each time) until linear interpolation is within 0.9
``tolerance`` of the analytic profile everywhere, checked against the exact series on a
grid eight times finer (the project's 1 mm rule, vehicle.road), and at most 1 / (8 n_max):
linear interpolation filters the profile by sinc^2(n dx) (the triangle kernel), so the
heightfield keeps 95 % of the amplitude at n_max and 98.7 % at n_max / 2 (a spectral bound:
on a smooth road the 1 mm rule alone would allow nodes so far apart that short waves lose
several per cent, a bias in any frequency response). A wheel that leaves the tracks by dy
reads the crossfall: dy (z_L - z_R) / B more or less.

Evaluation: on the node grids by inverse FFT (exact up to rounding); at arbitrary points by
4-point Lagrange interpolation of a grid with 32 points per shortest wavelength (error
below 1e-6 m for class H at n_max = 10 cycles/m, tested against the direct sum,
:meth:`Roughness.track_heights_exact`).

Tiles: the section is cut into ``ntile`` heightfields of equal length along x (the last
one may be shorter); the road table of the tyre kernel (vehicle.contact) indexes them
directly from x (tile = floor((x - x_start) / tile_length)), so the look-up costs the
same for any length of road, and the model holds the nodes once.
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy import fft as sfft
from scipy import special

from vehicle.heightfield import HeightfieldPatch

N0 = 0.1  # cycles/m, ISO 8608 reference spatial frequency
#: ISO 8608 Table 1: Gd(n0) per class, geometric mean of the class limits [m^3]
ISO8608_GD0: dict[str, float] = {c: 16e-6 * 4.0 ** k for k, c in enumerate("ABCDEFGH")}
COHERENCE_MODELS = ("isotropic", "in_phase", "anti_phase", "independent")
SMOOTH = "none"  # right_class for a smooth right track
HEIGHTFIELD_TOLERANCE = 1e-3  # m, the project's 1 mm rule (vehicle.road uses it too)
SPECTRAL_SPACING = 1.0 / 8.0  # node spacing at most this / n_max (module docstring)


def class_gd0(road_class: str) -> float:
    """Gd(n0) [m^3] of an ISO 8608 class ``"A"`` .. ``"H"``."""
    key = str(road_class).upper()
    if key not in ISO8608_GD0:
        raise ValueError(f"ISO 8608 class {road_class!r}: valid are {', '.join(ISO8608_GD0)}")
    return ISO8608_GD0[key]


def displacement_psd(n, gd0: float, waviness: float = 2.0) -> np.ndarray:
    """Gd(n) = gd0 (n / n0)^-w [m^3], one-sided, ``n`` in cycles/m (> 0)."""
    n = np.asarray(n, dtype=float)
    return gd0 * (n / N0) ** (-waviness)


def psd_integral(n_lo, n_hi, gd0: float, waviness: float = 2.0) -> np.ndarray:
    """The integral of Gd(n) from ``n_lo`` to ``n_hi`` [m^2] (the variance in the band)."""
    a = np.asarray(n_lo, dtype=float) / N0
    b = np.asarray(n_hi, dtype=float) / N0
    if abs(waviness - 1.0) < 1e-12:
        return gd0 * N0 * np.log(b / a)
    return gd0 * N0 * (b ** (1 - waviness) - a ** (1 - waviness)) / (1 - waviness)


def isotropic_coherence(n, separation: float, waviness: float = 2.0) -> np.ndarray:
    """Coherence function gamma(n) = G_LR / Gd of two parallel lines ``separation`` m apart
    on an isotropic surface with Gd ~ n^-w (module docstring); real, in (0, 1]."""
    if not waviness > 0:
        raise ValueError(f"isotropic coherence needs waviness w > 0, got {waviness}")
    nu = 0.5 * waviness
    x = 2 * math.pi * np.abs(np.asarray(n, dtype=float)) * separation
    with np.errstate(invalid="ignore", over="ignore", under="ignore"):
        g = 2.0 ** (1 - nu) / special.gamma(nu) * x ** nu * special.kv(nu, x)
    return np.where(x < 1e-12, 1.0, np.nan_to_num(g, nan=0.0, posinf=0.0))


@dataclass(frozen=True)
class Roughness:
    """An ISO 8608 rough section of road (module docstring). Lengths in m, frequencies in
    cycles/m."""

    road_class: str | None = "C"      # ISO 8608 class A-H (ignored when gd0 is given)
    gd0: float | None = None          # m^3, Gd(n0) of the left track
    waviness: float = 2.0             # w
    seed: int = 0
    x_start: float = 0.0
    length: float = 1000.0            # m of rough road (fades included)
    period: float | None = None       # m, period of the series (default: length)
    track: float = 1.4                # m between the two track lines (y = +-track/2)
    coherence: str = "isotropic"
    right_class: str | None = None    # None: as the left track; "none": smooth
    n_min: float = 0.01               # cycles/m (wavelength 100 m)
    n_max: float = 10.0               # cycles/m (wavelength 0.1 m)
    fade: float = 5.0                 # m, raised-cosine fade-in and -out
    margin: float = 0.5               # m of ruled surface beyond each track line
    tile_length: float = 100.0        # m, heightfield tile length along x
    tolerance: float = HEIGHTFIELD_TOLERANCE  # m (a Road sets its own tolerance here)
    max_nodes: int = 20_000_000       # refuse heightfields larger than this

    def __post_init__(self):
        def fail(key, msg):
            raise ValueError(f"roughness.{key} = {getattr(self, key)!r}: {msg}")

        def positive(key):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or not v > 0:
                fail(key, "must be a number > 0")

        if self.gd0 is None:
            if self.road_class is None or str(self.road_class).upper() not in ISO8608_GD0:
                fail("road_class", f"an ISO 8608 class, one of {', '.join(ISO8608_GD0)} (or "
                     "give gd0 [m^3])")
        else:
            positive("gd0")
        if self.right_class is not None and str(self.right_class).lower() != SMOOTH and \
                str(self.right_class).upper() not in ISO8608_GD0:
            fail("right_class", f"one of {', '.join(ISO8608_GD0)} or {SMOOTH!r} (a smooth "
                 "right track)")
        for key in ("length", "track", "n_min", "n_max", "fade", "tile_length", "tolerance"):
            positive(key)
        if self.period is not None:
            positive("period")
        w = self.waviness
        if isinstance(w, bool) or not isinstance(w, (int, float)) or not 0 < w <= 4:
            fail("waviness", "must lie in (0, 4] (ISO 8608: 2)")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            fail("seed", "must be an integer >= 0")
        if isinstance(self.x_start, bool) or not isinstance(self.x_start, (int, float)) or \
                not math.isfinite(self.x_start):
            fail("x_start", "must be a number")
        if isinstance(self.margin, bool) or not isinstance(self.margin, (int, float)) or \
                not self.margin >= 0:
            fail("margin", "must be a number >= 0")
        if self.coherence not in COHERENCE_MODELS:
            near = difflib.get_close_matches(str(self.coherence), COHERENCE_MODELS, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            fail("coherence", f"one of {', '.join(COHERENCE_MODELS)}{hint}")
        if not self.n_min < self.n_max:
            raise ValueError(f"roughness: n_min = {self.n_min} must be < n_max = {self.n_max} "
                             "cycles/m")
        if self.n_max * self.effective_period < 1:
            raise ValueError(f"roughness: no harmonic below n_max = {self.n_max} cycles/m "
                             f"for a period of {self.effective_period} m")
        if not 2 * self.fade < self.length:
            raise ValueError(f"roughness: 2 fade ({2 * self.fade} m) must be < length "
                             f"({self.length} m)")

    # -------------------------------------------------------------------- the spectrum --
    @property
    def effective_period(self) -> float:
        return float(self.period if self.period is not None else self.length)

    @property
    def x_end(self) -> float:
        return self.x_start + self.length

    @property
    def gd0_left(self) -> float:
        return float(self.gd0) if self.gd0 is not None else class_gd0(self.road_class)

    @property
    def right_scale(self) -> float:
        """Amplitude of the right track relative to the left one."""
        if self.right_class is None:
            return 1.0
        if str(self.right_class).lower() == SMOOTH:
            return 0.0
        return math.sqrt(class_gd0(self.right_class) / self.gd0_left)

    def psd(self, n) -> np.ndarray:
        """The left track's target PSD Gd(n) [m^3] (0 outside [n_min, n_max])."""
        n = np.asarray(n, dtype=float)
        inside = (n >= self.n_min) & (n <= self.n_max)
        return np.where(inside, displacement_psd(np.where(inside, n, 1.0), self.gd0_left,
                                                 self.waviness), 0.0)

    def coherence_function(self, n) -> np.ndarray:
        """The model's gamma(n) = G_LR / sqrt(G_LL G_RR) (real) at the track spacing."""
        n = np.asarray(n, dtype=float)
        if self.coherence == "isotropic":
            return isotropic_coherence(n, self.track, self.waviness)
        value = {"in_phase": 1.0, "anti_phase": -1.0, "independent": 0.0}[self.coherence]
        return np.full_like(n, value)

    def track_spectra(self, n) -> np.ndarray:
        """The tracks' spectral matrix (len(n), 2, 2) [m^3], order (left, right):
        [[G, s gamma G], [s gamma G, s^2 G]], s = right_scale."""
        g = self.psd(n)
        s = self.right_scale
        c = s * self.coherence_function(n) * g
        out = np.empty(g.shape + (2, 2))
        out[..., 0, 0] = g
        out[..., 0, 1] = out[..., 1, 0] = c
        out[..., 1, 1] = s * s * g
        return out

    @cached_property
    def harmonics(self) -> dict:
        """The series: ``k`` (n_k = k / P), ``n``, amplitude ``a`` [m] and the phases
        ``phi_left``, ``phi_right`` [rad] (right amplitudes: a * right_scale)."""
        P = self.effective_period
        k = np.arange(max(1, int(round(self.n_min * P))), int(round(self.n_max * P)) + 1)
        n = k / P
        lo = np.maximum(n - 0.5 / P, self.n_min)
        hi = np.minimum(n + 0.5 / P, self.n_max)
        keep = hi > lo
        k, n, lo, hi = k[keep], n[keep], lo[keep], hi[keep]
        a = np.sqrt(2.0 * psd_integral(lo, hi, self.gd0_left, self.waviness))
        rng = np.random.default_rng(self.seed)
        phi = rng.uniform(0.0, 2 * math.pi, k.size)
        if self.coherence == "isotropic":
            theta = np.arccos(np.clip(self.coherence_function(n), -1.0, 1.0))
            sign = np.where(k % 2 == 0, 1.0, -1.0)
            phi_r = phi + sign * theta
        elif self.coherence == "in_phase":
            phi_r = phi.copy()
        elif self.coherence == "anti_phase":
            phi_r = phi + math.pi
        else:
            phi_r = rng.uniform(0.0, 2 * math.pi, k.size)
        return {"k": k, "n": n, "a": a, "phi_left": phi, "phi_right": phi_r}

    def _grid(self, nodes: int) -> np.ndarray:
        """Both tracks' series (2, nodes) at u = j P / nodes, j = 0..nodes-1 (no fade), by
        inverse FFT (exact up to rounding; needs nodes > 2 k_max)."""
        h = self.harmonics
        if not nodes > 2 * h["k"][-1]:
            raise ValueError("grid too coarse for the series")
        spec = np.zeros((2, nodes // 2 + 1), dtype=complex)
        spec[0, h["k"]] = 0.5 * nodes * h["a"] * np.exp(1j * h["phi_left"])
        spec[1, h["k"]] = 0.5 * nodes * self.right_scale * h["a"] * np.exp(1j * h["phi_right"])
        return sfft.irfft(spec, nodes, axis=1)

    @cached_property
    def _fine(self) -> tuple[float, np.ndarray]:
        """(spacing, (2, N) series) with 32 points per shortest wavelength, for evaluation
        at arbitrary x (module docstring)."""
        P = self.effective_period
        nodes = sfft.next_fast_len(max(32 * int(self.harmonics["k"][-1]), 64), real=True)
        return P / nodes, self._grid(nodes)

    # ---------------------------------------------------------------- the profiles --
    def fade_window(self, x) -> np.ndarray:
        """f(x): 0 outside [x_start, x_end], raised-cosine ramps of ``fade`` m, else 1."""
        u = np.asarray(x, dtype=float) - self.x_start
        f = self.fade
        up = np.clip(u / f, 0.0, 1.0)
        down = np.clip((self.length - u) / f, 0.0, 1.0)
        return 0.5 * (1 - np.cos(math.pi * up)) * 0.5 * (1 - np.cos(math.pi * down))

    def track_heights(self, x) -> tuple[np.ndarray, np.ndarray]:
        """The series of the (left, right) tracks at ``x`` [m], without the fade, by
        interpolation of the fine grid (module docstring)."""
        h, zf = self._fine
        nodes = zf.shape[1]
        u = (np.asarray(x, dtype=float) - self.x_start) / h
        i = np.floor(u)
        t = u - i
        i = i.astype(np.int64)
        w = (-t * (t - 1) * (t - 2) / 6, (t + 1) * (t - 1) * (t - 2) / 2,
             -(t + 1) * t * (t - 2) / 2, (t + 1) * t * (t - 1) / 6)
        out = []
        for z in zf:
            acc = np.zeros(np.shape(u))
            for j, wj in zip(range(-1, 3), w):
                acc = acc + wj * z[np.mod(i + j, nodes)]
            out.append(acc)
        return out[0], out[1]

    def track_heights_exact(self, x) -> tuple[np.ndarray, np.ndarray]:
        """The series of both tracks summed term by term (slow: for checks)."""
        h = self.harmonics
        u = np.atleast_1d(np.asarray(x, dtype=float) - self.x_start).ravel()
        out = np.zeros((2, u.size))
        w = 2 * math.pi * h["n"]
        for s in range(0, u.size, 2000):
            arg = np.outer(u[s:s + 2000], w)
            out[0, s:s + 2000] = np.cos(arg + h["phi_left"]) @ h["a"]
            out[1, s:s + 2000] = np.cos(arg + h["phi_right"]) @ h["a"]
        out[1] *= self.right_scale
        shape = np.shape(x)
        return out[0].reshape(shape), out[1].reshape(shape)

    # ------------------------------------------------------------------ the surface --
    @property
    def y_ruled(self) -> float:
        """y1: the ruled surface spans |y| <= y1 (module docstring)."""
        return self.track / 2 + self.margin

    @property
    def rows(self) -> np.ndarray:
        """The heightfield rows' y [m]: -3 y1, -y1, y1, 3 y1."""
        return self.y_ruled * np.array([-3.0, -1.0, 1.0, 3.0])

    def lateral_weights(self, y) -> tuple[np.ndarray, np.ndarray]:
        """Weights (w_L, w_R) with z(x, y) = f(x) (w_L z_L(x) + w_R z_R(x))."""
        y = np.asarray(y, dtype=float)
        y1 = self.y_ruled
        yc = np.clip(y, -y1, y1)
        taper = np.clip((3 * y1 - np.abs(y)) / (2 * y1), 0.0, 1.0)
        return taper * (0.5 + yc / self.track), taper * (0.5 - yc / self.track)

    def height(self, x, y) -> np.ndarray:
        """The analytic surface z(x, y) [m] (module docstring); arrays broadcast."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        zl, zr = self.track_heights(x)
        wl, wr = self.lateral_weights(y)
        return self.fade_window(x) * (wl * zl + wr * zr)

    def height_exact(self, x, y) -> np.ndarray:
        """:meth:`height` with the series summed term by term (slow: for checks)."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        zl, zr = self.track_heights_exact(x)
        wl, wr = self.lateral_weights(y)
        return self.fade_window(x) * (wl * zl + wr * zr)

    # -------------------------------------------------------------- the heightfield --
    def _nodes(self, nodes_per_period: int, refine: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """x of the heightfield nodes over the section (spacing P / nodes_per_period / refine)
        and the two tracks' faded profiles there (2, n), exact."""
        m = nodes_per_period * refine
        dx = self.effective_period / m
        count = int(math.ceil(self.length / dx - 1e-9)) + 1
        if count * len(self.rows) > self.max_nodes * refine:
            raise ValueError(f"roughness: a {self.tolerance * 1000:g} mm heightfield of "
                             f"{self.length} m needs more than {self.max_nodes} nodes "
                             f"(spacing {dx * refine * 1000:.1f} mm); lower n_max or the class")
        base = self._grid(m)
        j = np.arange(count)
        x = self.x_start + j * dx
        z = base[:, j % m] * self.fade_window(x)
        return x, z

    @cached_property
    def spacing(self) -> float:
        """The node spacing along x [m] that meets the tolerance (module docstring)."""
        P = self.effective_period
        kmax = int(self.harmonics["k"][-1])
        dx = min(0.1, SPECTRAL_SPACING / self.n_max)
        target = 0.9 * self.tolerance
        wl, wr = self.lateral_weights(np.array([-self.y_ruled, self.y_ruled]))
        for _ in range(60):
            m = max(int(math.ceil(P / dx)), 2 * kmax + 2)
            _, zf = self._nodes(m, 8)
            err = 0.0
            for w in (0, 1):  # the two outer ruled rows: the error is affine in y between
                row = wl[w] * zf[0] + wr[w] * zf[1]
                coarse = row[::8]
                n_seg = coarse.size - 1
                lin = np.empty(8 * n_seg + 1)
                t = np.arange(8) / 8.0
                lin[:-1] = (coarse[:-1, None] * (1 - t) + coarse[1:, None] * t).ravel()
                lin[-1] = coarse[-1]
                err = max(err, float(np.max(np.abs(lin - row[:lin.size]))))
            if err <= target:
                return P / m
            dx = P / m / 1.5
        raise ValueError("roughness: the heightfield did not converge")

    @cached_property
    def _tiling(self) -> tuple[int, int, int]:
        """(node intervals per period, node intervals per tile, number of tiles)."""
        m = int(round(self.effective_period / self.spacing))
        intervals = int(math.ceil(self.length / self.spacing - 1e-9))
        per = int(math.ceil(intervals / math.ceil(self.length / self.tile_length - 1e-9)))
        return m, per, int(math.ceil(intervals / per))

    def tile_index(self) -> tuple[int, float, float]:
        """(number of tiles, x where the first tile starts, tile length [m]) for the tyre
        kernel's direct look-up (vehicle.contact)."""
        _, per, n = self._tiling
        return n, float(self.x_start), per * self.spacing

    def patches(self) -> list:
        """The heightfield tiles (vehicle.heightfield.HeightfieldPatch), in x order; tile k
        spans [x_start + k L, x_start + (k + 1) L] (the last one may be shorter) and shares
        its end nodes with its neighbours."""
        m, per, n = self._tiling
        x, z = self._nodes(m)
        wl, wr = self.lateral_weights(self.rows)
        rows = wl[:, None] * z[0][None, :] + wr[:, None] * z[1][None, :]
        y0 = float(self.rows[0])
        ry = float(self.rows[-1] - self.rows[0]) / 2
        out = []
        for k in range(n):
            lo, hi = k * per, min((k + 1) * per, x.size - 1)
            out.append(HeightfieldPatch(x0=float(x[lo]), y0=y0, rx=float(x[hi] - x[lo]) / 2,
                                        ry=ry, heights=rows[:, lo:hi + 1].copy()))
        return out


KEYS = {"class": "road_class", "gd0": "gd0", "waviness": "waviness", "seed": "seed",
        "x_start": "x_start", "length": "length", "period": "period", "track": "track",
        "coherence": "coherence", "right_class": "right_class", "n_min": "n_min",
        "n_max": "n_max", "fade": "fade", "margin": "margin", "tile_length": "tile_length"}


def from_dict(d: dict, where: str = "road.roughness") -> Roughness:
    """A Roughness from a scenario's ``[road.roughness]`` table (keys: :data:`KEYS`; the
    class is ``class``). Errors name ``where`` and the key."""
    if not isinstance(d, dict):
        raise ValueError(f"{where}: must be a table of {', '.join(KEYS)}")
    kw = {}
    for key, value in d.items():
        if key not in KEYS:
            near = difflib.get_close_matches(key, KEYS, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise ValueError(f"{where}: unknown key {key!r}{hint}; valid: "
                             f"{', '.join(sorted(KEYS))}")
        kw[KEYS[key]] = value
    if "road_class" not in kw and "gd0" not in kw:
        raise ValueError(f"{where}: give class (ISO 8608, {', '.join(ISO8608_GD0)}) or gd0 "
                         "[m^3]")
    if "gd0" in kw and "road_class" in kw:
        raise ValueError(f"{where}: give either class or gd0, not both")
    if "gd0" in kw:
        kw["road_class"] = None
    for key in ("road_class", "right_class"):
        if key in kw and kw[key] is not None and not isinstance(kw[key], str):
            name = "class" if key == "road_class" else key
            raise ValueError(f"{where}.{name} = {kw[key]!r}: give a class letter as a string")
    try:
        return Roughness(**kw)
    except ValueError as exc:
        msg = str(exc).replace("roughness.road_class", "class").replace("roughness.", "")
        msg = msg.replace("roughness: ", "")
        raise ValueError(f"{where}: {msg}") from None


def to_dict(r: Roughness) -> dict:
    """The ``[road.roughness]`` table of ``r`` (defaults left out)."""
    out = {}
    default = Roughness()
    for key, attr in KEYS.items():
        v = getattr(r, attr)
        if v != getattr(default, attr) or key == "class":
            if v is not None:
                out[key] = v
    return out


__all__ = ["Roughness", "ISO8608_GD0", "N0", "COHERENCE_MODELS", "class_gd0",
           "displacement_psd", "psd_integral", "isotropic_coherence", "from_dict", "to_dict"]
