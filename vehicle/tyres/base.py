"""The tyre interface: what the contact pipeline asks of a tyre model.

Signs and frames: vehicle.conventions (ISO-W; Fy ~= -C_alpha * alpha; kappa > 0 driving).

A tyre model is steady-state: given the vertical load and the slips of each wheel it returns
forces and moments. Everything dynamic (vertical deflection, relaxation of the slips, the
low-speed formulation) is done once, for every tyre, by the contact pipeline
(vehicle.contact), so a new tyre model only has to describe its force curves.

Two ways to implement a tyre
----------------------------
1. Plain Python (any user): subclass :class:`Tyre` and override :meth:`Tyre.forces` with a
   vectorised NumPy implementation. The simulation then calls it once per step for all
   wheels of all cars (one call, arrays of shape ``(n,)``). Convenient, and slower.
2. Compiled (the shipped models): provide a scalar kernel
   ``force_kernel(p, fz, kappa, alpha, gamma, vx, mu) -> (fx, fy, mz, my)`` written in
   plain Python with ``math`` and decorated with :func:`vehicle._jit.jit`, plus
   ``relaxation_kernel(p, fz) -> (sigma_kappa, sigma_alpha)``. ``p`` is a 1-D float64
   parameter vector (one row per wheel, see :meth:`Tyre.params_for`). The pipeline fuses
   the kernel into its own compiled loop, so no Python runs per wheel per step.

Inputs (all float64, shape ``(n,)`` or scalars in the kernel)
    fz     vertical load [N], >= 0
    kappa  longitudinal slip ratio [1]
    alpha  slip angle [rad]
    gamma  inclination (camber) angle [rad]
    vx     longitudinal speed of the contact point [m/s] (for low-speed terms)
    mu     road friction scale [1]: 1 is the surface the tyre data describe
Outputs, in ISO-W: fx [N], fy [N], mz [N m], my [N m] (rolling resistance moment).
"""
from __future__ import annotations

import numpy as np

from vehicle._jit import jit


class Tyre:
    """Base class of tyre models. Subclasses set the attributes below.

    Attributes
    ----------
    name : str
        Model name used in reports ("fiala", "linear", "magic_formula", ...).
    unloaded_radius : float
        Free radius R0 [m].
    vertical_stiffness : float
        Radial stiffness [N/m] used by the contact pipeline for Fz.
    vertical_damping : float
        Radial damping [N s/m].
    width : float
        Tread width [m] (visuals, Fiala's Mz).
    force_kernel, relaxation_kernel : callable or None
        The compiled scalar kernels described in the module docstring; ``None`` for a
        plain-Python tyre (then :meth:`forces` is called instead).
    """

    name = "tyre"
    unloaded_radius = 0.3
    vertical_stiffness = 2.0e5
    vertical_damping = 200.0
    width = 0.205      # m (a 205 section): drawn, and the linkage wheel's, when a tyre gives none
    force_kernel = None
    relaxation_kernel = None

    # -- parameters for the compiled path --------------------------------------------------
    def params_for(self, side: int) -> np.ndarray:
        """Parameter row for a wheel on ``side`` (+1 left, -1 right); 1-D float64."""
        return np.zeros(1)

    # -- the Python path --------------------------------------------------------------------
    def forces(self, fz, kappa, alpha, gamma, vx, mu=1.0, side=1):
        """Forces for ``n`` wheels at once.

        Parameters are arrays of shape ``(n,)`` (or broadcastable scalars); ``side`` is a
        scalar or an ``(n,)`` array of +1/-1. Returns an ``(n, 4)`` array with columns
        ``fx, fy, mz, my`` in ISO-W. The default loops over :attr:`force_kernel`.
        """
        if self.force_kernel is None:
            raise NotImplementedError(
                f"{type(self).__name__} must override forces() or provide force_kernel"
            )
        fz, kappa, alpha, gamma, vx, mu, side = np.broadcast_arrays(
            *(np.asarray(v, dtype=float) for v in (fz, kappa, alpha, gamma, vx, mu, side))
        )
        out = np.empty(fz.shape + (4,))
        rows = {s: self.params_for(int(s)) for s in np.unique(side)}
        from vehicle.tyres.dispatch import TYRE_PYTHON, tyre_forces_batch, tyre_model_id

        model = tyre_model_id(self)
        if model != TYRE_PYTHON:      # one of the kernel's own: one compiled call per side
            flat = out.reshape(-1, 4)
            args = [np.ascontiguousarray(v.reshape(-1)) for v in (fz, kappa, alpha, gamma, vx,
                                                                  mu)]
            for s_val, p in rows.items():
                sel = np.flatnonzero(side.reshape(-1) == s_val)
                res = np.empty((sel.size, 4))
                tyre_forces_batch(model, np.asarray(p, float), *(a[sel] for a in args), res)
                flat[sel] = res
            return out
        for idx in np.ndindex(fz.shape):
            p = rows[float(side[idx])]
            out[idx] = self.force_kernel(
                p, float(fz[idx]), float(kappa[idx]), float(alpha[idx]), float(gamma[idx]),
                float(vx[idx]), float(mu[idx]),
            )
        return out

    def relaxation_lengths(self, fz, side=1):
        """Relaxation lengths ``(sigma_kappa, sigma_alpha)`` [m] at load ``fz``; ``(n, 2)``."""
        fz = np.atleast_1d(np.asarray(fz, dtype=float))
        if self.relaxation_kernel is None:
            return np.column_stack([np.full(fz.shape, 0.3), np.full(fz.shape, 0.5)])
        p = self.params_for(side)
        return np.array([self.relaxation_kernel(p, float(f)) for f in fz])

    # -- helpers ----------------------------------------------------------------------------
    # All four evaluate the tyre of the wheel on ``side`` rolling at vx = 20 m/s (above
    # every model's low-speed range) on the surface its data describe (mu = 1), at zero
    # camber and zero slip in the other direction.
    def cornering_stiffness(self, fz: float, side: int = 1, d_alpha: float = 1e-4) -> float:
        """-dFy/dalpha at zero slip and camber [N/rad], positive (central difference)."""
        f = self.forces([fz, fz], [0.0, 0.0], [d_alpha, -d_alpha], [0.0, 0.0], [20.0, 20.0],
                        1.0, side)
        return float(-(f[0, 1] - f[1, 1]) / (2.0 * d_alpha))

    def pneumatic_trail(self, fz: float, side: int = 1, d_alpha: float = 1e-4) -> float:
        """Aligning stiffness over cornering stiffness at zero slip [m] (Mz = t * Fy * -1):
        the distance behind the contact point at which the lateral force acts."""
        f = self.forces([fz, fz], [0.0, 0.0], [d_alpha, -d_alpha], [0.0, 0.0], [20.0, 20.0],
                        1.0, side)
        dfy = f[0, 1] - f[1, 1]
        return float(-(f[0, 2] - f[1, 2]) / dfy) if dfy != 0 else 0.0

    def slip_stiffness(self, fz: float, side: int = 1, d_kappa: float = 1e-5) -> float:
        """dFx/dkappa at zero slip and camber [N per unit slip] (central difference)."""
        f = self.forces([fz, fz], [d_kappa, -d_kappa], [0.0, 0.0], [0.0, 0.0], [20.0, 20.0],
                        1.0, side)
        return float((f[0, 0] - f[1, 0]) / (2.0 * d_kappa))

    def peak_friction(self, fz: float, side: int = 1) -> tuple[float, float]:
        """Peak |Fx|/Fz and |Fy|/Fz over pure slip sweeps (for braking and limit checks)."""
        kap = np.linspace(-1.0, 1.0, 801)
        alp = np.linspace(-0.5, 0.5, 801)
        n = kap.size
        fx = self.forces(np.full(n, fz), kap, np.zeros(n), np.zeros(n), np.full(n, 20.0),
                         1.0, side)[:, 0]
        fy = self.forces(np.full(n, fz), np.zeros(n), alp, np.zeros(n), np.full(n, 20.0),
                         1.0, side)[:, 1]
        return float(np.max(np.abs(fx)) / fz), float(np.max(np.abs(fy)) / fz)

    def describe(self) -> dict:
        """Key numbers for reports and `vehicle info`."""
        return {
            "model": self.name,
            "unloaded_radius_m": self.unloaded_radius,
            "vertical_stiffness_N_per_m": self.vertical_stiffness,
            "vertical_damping_Ns_per_m": self.vertical_damping,
        }


@jit
def smooth_sign(x: float, eps: float) -> float:
    """A sign function made continuous over |x| < eps (for rolling resistance at rest)."""
    if x > eps:
        return 1.0
    if x < -eps:
        return -1.0
    return x / eps if eps > 0.0 else 0.0

