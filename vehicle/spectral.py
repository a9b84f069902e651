"""Spectral estimates for ride work: Welch PSDs, octave-band averages, the H1 frequency-
response estimator with its coherence, and their expected random errors.

Conventions: one-sided spectral densities (a signal's variance is the integral of its PSD
over f >= 0); ``csd(x, y)`` is E[conj(X) Y] (scipy's), so H1 = G_xy / G_xx is the response
of y to x. Frequencies in Hz, or cycles/m for road profiles (then ``fs`` is samples per
metre). Welch estimates use Hann windows with 50 % overlap.

Random errors (Bendat & Piersol, Random Data, 4th ed., 2010, Tables 9.1 and 9.6), for
``n_d`` averages of independent segments:

* PSD: normalised standard deviation 1 / sqrt(n_d) per frequency line; a band of ``B_e``
  statistically independent lines (Hann: a line spacing of 1.5 / T_seg per independent
  value), 1 / sqrt(n_d B_e);
* |H1|: sqrt(1 - gamma^2) / (|gamma| sqrt(2 n_d)); its phase [rad] the same figure.

With 50 % overlapped Hann segments the averages are not independent: ``n_d`` counts them as
K / 1.2 (the variance reduction Welch overlap gives with a Hann window, Bendat & Piersol
sec. 11.5.2, is 1/K x 1.19 at 50 %).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

HANN_OVERLAP_VARIANCE = 1.19   # Welch, Hann window, 50 % overlap: variance x 1.19 / K
HANN_LINES_PER_VALUE = 1.5     # Hann: about 1.5 lines per statistically independent value


def segments(n: int, nperseg: int) -> int:
    """Number of 50 %-overlapped segments of ``nperseg`` in ``n`` samples."""
    return max(0, (n - nperseg) // (nperseg // 2) + 1)


def effective_averages(n: int, nperseg: int) -> float:
    """Equivalent number of independent averages of a 50 %-overlapped Hann Welch estimate."""
    return segments(n, nperseg) / HANN_OVERLAP_VARIANCE


def psd(x, fs: float, nperseg: int) -> tuple[np.ndarray, np.ndarray]:
    """(f, G_xx) one-sided Welch PSD (Hann, 50 % overlap, mean removed per segment)."""
    return signal.welch(np.asarray(x, dtype=float), fs, window="hann", nperseg=nperseg,
                        noverlap=nperseg // 2, detrend="constant")


def octave_bands(lo: float, hi: float) -> list[tuple[float, float]]:
    """Consecutive octave bands [lo 2^k, lo 2^(k+1)] up to ``hi`` (the last one cut at hi)."""
    out = []
    a = lo
    while a < hi * (1 - 1e-12):
        out.append((a, min(2 * a, hi)))
        a *= 2
    return out


def band_mean(f: np.ndarray, g: np.ndarray, band: tuple[float, float]) -> float:
    """Mean of the lines of ``g`` with band[0] <= f < band[1]."""
    sel = (f >= band[0]) & (f < band[1])
    if not sel.any():
        raise ValueError(f"no spectral line in the band {band}")
    return float(np.mean(np.asarray(g)[sel]))


def band_psd_scatter(n: int, nperseg: int, fs: float, band: tuple[float, float]) -> float:
    """Expected normalised standard deviation of a band-averaged Welch PSD (module
    docstring): 1 / sqrt(n_d B_e), B_e the band's independent values."""
    df = fs / nperseg
    lines = max(1.0, (band[1] - band[0]) / df / HANN_LINES_PER_VALUE)
    return 1.0 / math.sqrt(effective_averages(n, nperseg) * lines)


@dataclass
class FRF:
    """An H1 estimate: ``f`` [Hz], complex ``h`` (output per input), ``coherence`` (the
    magnitude-squared gamma^2), ``g_xx``, ``g_yy`` (PSDs), ``n_d`` (effective averages)."""

    f: np.ndarray
    h: np.ndarray
    coherence: np.ndarray
    g_xx: np.ndarray
    g_yy: np.ndarray
    n_d: float

    def magnitude_error(self) -> np.ndarray:
        """Expected normalised random error of |H1| per line (module docstring)."""
        g = np.sqrt(np.clip(self.coherence, 1e-12, 1.0))
        return np.sqrt(np.clip(1 - self.coherence, 0.0, 1.0)) / (g * math.sqrt(2 * self.n_d))


def h1(x, y, fs: float, nperseg: int) -> FRF:
    """H1 = G_xy / G_xx of output ``y`` to input ``x`` and the coherence
    |G_xy|^2 / (G_xx G_yy) (Welch, Hann, 50 % overlap, segment means removed)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    kw = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2,
              detrend="constant")
    f, gxy = signal.csd(x, y, **kw)
    _, gxx = signal.welch(x, **kw)
    _, gyy = signal.welch(y, **kw)
    with np.errstate(invalid="ignore", divide="ignore"):
        h = gxy / gxx
        coh = np.abs(gxy) ** 2 / (gxx * gyy)
    return FRF(f, h, np.nan_to_num(coh), gxx, gyy, effective_averages(x.size, nperseg))


def coherence_function(x, y, fs: float, nperseg: int) -> tuple[np.ndarray, np.ndarray,
                                                                np.ndarray]:
    """(f, Re G_xy / sqrt(G_xx G_yy), |G_xy|^2 / (G_xx G_yy)): the real coherence function
    (for processes whose cross-spectrum is real, as on an isotropic road) and the
    magnitude-squared coherence."""
    kw = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2,
              detrend="constant")
    f, gxy = signal.csd(x, y, **kw)
    _, gxx = signal.welch(x, **kw)
    _, gyy = signal.welch(y, **kw)
    with np.errstate(invalid="ignore", divide="ignore"):
        return f, np.real(gxy) / np.sqrt(gxx * gyy), np.abs(gxy) ** 2 / (gxx * gyy)


__all__ = ["psd", "h1", "FRF", "octave_bands", "band_mean", "band_psd_scatter",
           "coherence_function", "segments", "effective_averages"]
