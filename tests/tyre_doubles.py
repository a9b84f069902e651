"""Tyres the tests build by hand: plain-Python (vectorised NumPy) tyres with no compiled
kernel, so that a model takes its Python-tyre path."""
from __future__ import annotations

import numpy as np

from vehicle.tyres.base import Tyre


class NumpyLinear(Tyre):
    """A linear tyre evaluated in NumPy (Fx = C_kappa kappa, Fy = -C_alpha alpha, no moments;
    nothing without load), with the base class's relaxation lengths."""

    name = "numpy_linear"

    def __init__(self, calpha, cslip, r0, kz):
        self.calpha, self.cslip = calpha, cslip
        self.unloaded_radius, self.vertical_stiffness = r0, kz

    def forces(self, fz, kappa, alpha, gamma, vx, mu=1.0, side=1):
        fz, kappa, alpha = (np.asarray(v, dtype=float) for v in (fz, kappa, alpha))
        on = fz > 0
        out = np.zeros(fz.shape + (4,))
        out[..., 0] = np.where(on, self.cslip * kappa, 0.0)
        out[..., 1] = np.where(on, -self.calpha * alpha, 0.0)
        return out


class NumpyLinearRelaxed(NumpyLinear):
    """NumpyLinear with relaxation lengths of 0.3 m (longitudinal) and 0.45 m (lateral)."""

    def relaxation_lengths(self, fz, side=1):
        fz = np.atleast_1d(np.asarray(fz, dtype=float))
        return np.column_stack([np.full(fz.shape, 0.3), np.full(fz.shape, 0.45)])
