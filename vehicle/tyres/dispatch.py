"""The one place where a tyre model id meets its compiled force kernel (the contact kernel,
vehicle.contact, and Tyre.forces' default both dispatch through it): ``tyre_model_id`` gives
a tyre its id, ``_tyre`` and ``_relaxation`` dispatch on it inside the step, ``tyre_forces_batch``
evaluates a whole slip sweep in one call, ``tyre_constants`` caches a tyre's linear constants.
"""
from __future__ import annotations

import numpy as np

from vehicle._jit import jit
from vehicle.tyres.fiala import constant_relaxation, fiala_forces, linear_forces
from vehicle.tyres.magic_formula import mf_forces, mf_relaxation

#: the compiled tyre kernels' ids (TYRE_PYTHON: a tyre evaluated through its Python forces())
TYRE_PYTHON, TYRE_LINEAR, TYRE_FIALA, TYRE_MF = -1, 0, 1, 2


@jit
def _tyre(model, p, fz, kappa, alpha, gamma, vx, mu):
    if model == TYRE_FIALA:
        return fiala_forces(p, fz, kappa, alpha, gamma, vx, mu)
    if model == TYRE_MF:
        return mf_forces(p, fz, kappa, alpha, gamma, vx, mu)
    return linear_forces(p, fz, kappa, alpha, gamma, vx, mu)


@jit
def _relaxation(model, p, fz, sk, sa):
    """Relaxation lengths; a Python tyre uses its values at the static load (sk, sa)."""
    if model == TYRE_PYTHON:
        return sk, sa
    if model == TYRE_MF:
        return mf_relaxation(p, fz)
    return constant_relaxation(p, fz)


def tyre_model_id(tyre) -> int:
    """The kernel's id of ``tyre``'s compiled force kernel (TYRE_PYTHON: none of ours)."""
    k = tyre.force_kernel
    if k is None:
        return TYRE_PYTHON
    if k is fiala_forces:
        return TYRE_FIALA
    if k is linear_forces:
        return TYRE_LINEAR
    if k is mf_forces:
        return TYRE_MF
    return TYRE_PYTHON  # a user's own kernel: evaluated through tyre.forces()


@jit
def tyre_forces_batch(model, p, fz, kappa, alpha, gamma, vx, mu, out):
    """``out[i] = (fx, fy, mz, my)`` of tyre kernel ``model`` (parameter row ``p``) at
    point i of the 1-D input arrays: one compiled call for a whole slip sweep."""
    for i in range(fz.size):
        fx, fy, mz, my = _tyre(model, p, fz[i], kappa[i], alpha[i], gamma[i], vx[i], mu[i])
        out[i, 0] = fx
        out[i, 1] = fy
        out[i, 2] = mz
        out[i, 3] = my


_TYRE_CONSTANTS: dict[tuple, tuple] = {}


def tyre_constants(tyre, fz: float, side: int) -> tuple:
    """(relaxation lengths (sigma_kappa, sigma_alpha), peak friction (mu_x, mu_y), slip
    stiffness, cornering stiffness) of ``tyre`` at load ``fz`` on ``side``, through the
    tyre's own methods, computed once per tyre parameter set: a compiled tyre is keyed by
    its kernel and parameter row (so the cars of a sweep share it), any other by identity."""
    mid = tyre_model_id(tyre)
    key = (mid, np.asarray(tyre.params_for(side), float).tobytes(), float(fz)) \
        if mid != TYRE_PYTHON else (id(tyre), float(fz), side)
    hit = _TYRE_CONSTANTS.get(key)
    if hit is None:
        if len(_TYRE_CONSTANTS) > 4096:
            _TYRE_CONSTANTS.clear()
        sig = np.asarray(tyre.relaxation_lengths(fz, side), float).reshape(-1)[:2]
        # the tyre is kept with its entry, so an identity key is never reused while it lives
        hit = (tuple(float(v) for v in sig), tyre.peak_friction(fz, side),
               tyre.slip_stiffness(fz, side), tyre.cornering_stiffness(fz, side), tyre)
        _TYRE_CONSTANTS[key] = hit
    return hit[:4]
