"""Magic Formula tyre (Pacejka) from a .tir property file: MF 5.2 (PAC2002), MF 6.1, MF 6.2.

Signs and frames: vehicle.conventions (ISO-W). Equations: docs/magic_formula.md, checked
against Pacejka, *Tire and Vehicle Dynamics* (3rd ed., 2012, App. 3) and Besselink, Schmeitz
and Pacejka, "An improved Magic Formula/Swift tyre model that can handle inflation pressure
changes" (VSD 48, 2010, App.). Where the two differ, the 2010 paper (the MF 6.1 reference)
is followed; Chrono's PAC02 code is *not* used as a reference (it differs from the book).

What is computed (steady state, per wheel, by :func:`mf_forces`)
----------------------------------------------------------------
* Pure slip Fx0(kappa), Fy0(alpha), with load (dfz), camber and (6.x) inflation pressure
  dependence; every scaling factor of the file (LFZO, LCX, LMUX, LEX, LKX, LHX, LVX, LGAX,
  LCY, LMUY, LEY, LKY, LHY, LVY, LGAY, LTR, LRES, LGAZ, LXAL, LYKA, LVYKA, LS, LKYC, LKZC,
  LMY, LMUV, LSGKP, LSGAL); absent scaling factors are 1 (LMUV: 0). All E factors <= 1.
* Combined slip by the cosine weighting functions Gxa, Gyk and the kappa-induced side force
  SVyk; aligning moment Mz = -t Fy' + Mzr + s Fx with the equivalent slips alpha_t,eq,
  alpha_r,eq (5.2: Fy' = Fy - SVyk; 6.x: Fy' = Gyk Fy0(gamma = 0), book 4.E71-E74).
* Rolling resistance My (ISO: negative for forward rolling): 5.2 -R0 Fz LMY (QSY1 + QSY2
  Fx/Fz0 + QSY3 |Vx/V0| + QSY4 (Vx/V0)^4); 6.x -R0 Fz0 LMY (... + (QSY5 + QSY6 Fz/Fz0) gamma^2)
  (Fz/Fz0)^QSY7 (p/p0)^QSY8 (paper eq. A48). The sign is that of vx, smoothed over
  |vx| < 0.1 m/s with :func:`vehicle.tyres.base.smooth_sign` (as the Fiala tyre).
* Mx (overturning moment) is **not** computed (the interface has no slot for it); QSX* and
  LMX/LVMX are read and kept but unused. Turn slip (phi), LMP, LGYR: not modelled.
* 5.2 versus 6.x: 6.x uses gamma* = sin(gamma) and alpha* = tan(alpha); the cornering
  stiffness Kya = PKY1 Fz0' (1 + PPY1 dpi)(1 - PKY3 |g*|) sin(PKY4 atan((Fz/Fz0')/((PKY2 +
  PKY5 g*^2)(1 + PPY2 dpi)))) LKY, camber stiffness Kyg0 = Fz (PKY6 + PKY7 dfz)(1 + PPY5 dpi)
  LKYC in SHy; pressure dpi = (INFLPRES - NOMPRES)/NOMPRES in mux, muy, Kxk, Kya, Kyg0,
  Dt (PPZ1), Dr (PPZ2), My (QSY8). MF 6.2 has the same steady-state force equations as 6.1.
  5.2 uses camber scalings gamma_x,y,z = gamma LGAX/LGAY/LGAZ and Kya = PKY1 Fz0'
  sin(2 atan(Fz/(PKY2 Fz0')))(1 - PKY3 |gamma_y|) LKY.
* Road friction ``mu`` multiplies LMUX and LMUY everywhere they appear (peak factors, SVx,
  SVy, SVyg, Bt, Br, Dr), so a wet road shrinks the peaks and lets the trail collapse at
  proportionally smaller slip.

Slip definitions and reverse driving: the project's kappa = (omega Re - Vx)/|Vx| and
alpha = atan(Vy/|Vx|) are already normalised by |Vx| (vehicle.conventions), so the MF's
sgn(Vcx) factors (in alpha*, Fx0 and Dt, Dr) are not applied: the same curve serves both
directions of travel. cos(alpha') = Vcx/Vc is taken as cos(alpha).

Signs (ISO): .tir files are written in ISO (PKY1 < 0: positive alpha gives negative Fy);
the project uses ISO-W, so :data:`ISO_TO_ISO_W` is the identity. It is applied in one
place, :func:`_to_iso_w`, at the end of the kernel.

Low speed: the contact pipeline regularises kappa/alpha near standstill with relaxation
states, so the kernel does not reduce the slips itself. It applies the MF-Tyre low-speed
rule where the MF defines it: below VXLOW (from the file) the shifts SHx, SVx, SHy, SVy,
SVyk and the moment terms t and Mzr are multiplied by w = (1 - cos(pi |vx|/VXLOW))/2 (0 at
rest, 1 at VXLOW), so a tyre at rest with zero slip gives no force; at vx = 0 all outputs are
finite (My -> 0 through the smoothed sign).

Input limits (``use_limits=True``): kappa, alpha, gamma are clipped into [KPUMIN, KPUMAX],
[ALPMIN, ALPMAX], [CAMMIN, CAMMAX] (applied in the file's own side frame, so asymmetric limits
mirror correctly), Fz into [FZMIN, FZMAX]; below FZMIN the forces are those at FZMIN scaled by
Fz/FZMIN so that they still vanish continuously at lift-off. A range missing from the file
means no limit. INFLPRES is clipped into [PRESMIN, PRESMAX]. :meth:`MagicFormulaTyre.
limits_report` tells which inputs were clipped.

TYRESIDE (LEFT, the MF-Tyre default when absent, or RIGHT): a file measured on one side used on
the other is mirrored: the kernel evaluates the file at (-alpha, -gamma) and negates Fy and Mz
(flag :data:`I_MIRROR` in the parameter row, set by :meth:`MagicFormulaTyre.params_for`).

Relaxation lengths (:func:`mf_relaxation`, zero camber, nominal friction), per direction:
* PTX1..3 / PTY1..2 when the file has them: sigma_kappa = Fz (PTX1 + PTX2 dfz) exp(-PTX3 dfz)
  (R0/Fz0) LSGKP, sigma_alpha = PTY1 sin(2 atan(Fz/(PTY2 Fz0'))) R0 LFZO LSGAL (MF 5.2);
* else (6.x files) from the carcass stiffnesses: sigma_kappa = Kxk/Cx, sigma_alpha = |Kya|/Cy,
  Cx = LONGITUDINAL_STIFFNESS (1 + PCFX1 dfz + PCFX2 dfz^2)(1 + PCFX3 dpi), Cy likewise (PCFY*);
* else :data:`DEFAULT_RELAXATION` (a warning is issued and describe() says so).
Lengths are floored at :data:`SIGMA_MIN`; Fz is clipped into the load range as above.
"""
from __future__ import annotations

import functools
import math
import os
import time
import types
import warnings
from pathlib import Path

import numpy as np

from vehicle import _jit
from vehicle._jit import jit
from vehicle.tyres.base import Tyre, smooth_sign
from vehicle.tyres.checks import check_tyre
from vehicle.tyres.tir import TirError, TirFile, read_tir

__all__ = [
    "MagicFormulaTyre", "mf_forces", "mf_relaxation", "mf_coefficients", "benchmark_kernel",
    "PARAM_NAMES", "N_PARAMS", "REQUIRED", "OPTIONAL_ZERO", "SCALING_DEFAULTS",
    "ISO_TO_ISO_W", "DEFAULT_VERTICAL_DAMPING", "DEFAULT_RELAXATION", "python_kernels",
    "check_tir_file",
]

# ---------------------------------------------------------------------------------------
# Which coefficients the model needs
# ---------------------------------------------------------------------------------------
_REQUIRED_COMMON = (
    "FNOMIN", "UNLOADED_RADIUS", "WIDTH", "VERTICAL_STIFFNESS", "LONGVL", "VXLOW",
    # longitudinal: nominal-load values and their load dependence, combined slip
    "PCX1", "PDX1", "PDX2", "PEX1", "PEX2", "PKX1", "PKX2", "PKX3", "PHX1", "PHX2",
    "PVX1", "PVX2", "RBX1", "RBX2", "RCX1", "REX1", "REX2", "RHX1",
    # lateral
    "PCY1", "PDY1", "PDY2", "PEY1", "PEY2", "PKY1", "PKY2", "PHY1", "PHY2", "PVY1", "PVY2",
    "RBY1", "RBY2", "RBY3", "RCY1", "REY1", "REY2", "RHY1",
    # rolling resistance and aligning moment
    "QSY1",
    "QBZ1", "QBZ2", "QBZ3", "QBZ9", "QCZ1", "QDZ1", "QDZ2", "QDZ6", "QDZ7", "QEZ1", "QEZ2",
    "QEZ4", "QHZ1", "QHZ2", "SSZ1", "SSZ2",
)
#: Coefficients that must be in the file, per version (a missing one is a TirError).
REQUIRED: dict[str, tuple[str, ...]] = {
    "5.2": _REQUIRED_COMMON,
    "6.1": _REQUIRED_COMMON + ("PKY4", "QSY7", "NOMPRES"),
    "6.2": _REQUIRED_COMMON + ("PKY4", "QSY7", "NOMPRES"),
}
_OPTIONAL_COMMON = (
    # camber terms, second-order load terms, kappa-induced side force, rolling-resistance
    # speed/force terms: files that do not fit them leave them out, and 0 switches them off.
    "PDX3", "PEX3", "PEX4", "PDY3", "PEY3", "PEY4", "PKY3", "PVY3", "PVY4", "RHY2",
    "RVY1", "RVY2", "RVY3", "RVY4", "RVY5", "RVY6", "QSY2", "QSY3", "QSY4",
    "QBZ4", "QBZ5", "QBZ10", "QDZ3", "QDZ4", "QDZ8", "QDZ9", "QEZ3", "QEZ5", "QHZ3", "QHZ4",
    "SSZ3", "SSZ4",
)
_OPTIONAL_6X = _OPTIONAL_COMMON + (
    # camber (6.x forms), pressure dependence, extra camber/rolling terms
    "PEY5", "PKY5", "PKY6", "PKY7", "RBX3", "RBY4", "QDZ10", "QDZ11", "QSY5", "QSY6", "QSY8",
    "PPX1", "PPX2", "PPX3", "PPX4", "PPY1", "PPY2", "PPY3", "PPY4", "PPY5", "PPZ1", "PPZ2",
)
#: Coefficients allowed to be absent, read as 0 (their standard "effect off" value).
OPTIONAL_ZERO: dict[str, tuple[str, ...]] = {
    "5.2": _OPTIONAL_COMMON + ("PHY3",), "6.1": _OPTIONAL_6X, "6.2": _OPTIONAL_6X,
}
#: Scaling factors: absent ones take these values (1, except LMUV = 0), as in MF-Tyre.
SCALING_DEFAULTS: dict[str, float] = {
    **{k: 1.0 for k in ("LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LGAX", "LCY",
                        "LMUY", "LEY", "LKY", "LHY", "LVY", "LGAY", "LTR", "LRES", "LGAZ",
                        "LXAL", "LYKA", "LVYKA", "LS", "LKYC", "LKZC", "LMY", "LSGKP",
                        "LSGAL")},
    "LMUV": 0.0,
}
#: Other documented defaults: TYRESIDE 'LEFT'; INFLPRES = NOMPRES (6.x);
#: VERTICAL_DAMPING -> DEFAULT_VERTICAL_DAMPING; missing ranges -> no limit.
DEFAULT_VERTICAL_DAMPING = 200.0  # N s/m, the Tyre base-class value (used only if absent)
DEFAULT_RELAXATION = (0.3, 0.5)   # m (sigma_kappa, sigma_alpha), the Tyre base-class values
SIGMA_MIN = 0.01                  # m, floor of the relaxation lengths (numerical guard)
V_SIGN_EPS = 0.1                  # m/s, speed over which the sign of My is smoothed
EPS = 1e-6                        # book eq. 4.E6a: guards the B-factor denominators
#: ISO (.tir files) -> ISO-W (project) sign factors for (Fx, Fy, Mz, My): the identity.
ISO_TO_ISO_W = (1.0, 1.0, 1.0, 1.0)
_RELAX_DEFAULT, _RELAX_PT, _RELAX_CARCASS = 0.0, 1.0, 2.0

# ---------------------------------------------------------------------------------------
# Parameter row layout. Index constants I_<NAME> are created below (module globals, which
# numba reads as compile-time constants).
# ---------------------------------------------------------------------------------------
PARAM_NAMES: tuple[str, ...] = (
    # flags and derived values
    "V6", "MIRROR", "USE_LIMITS", "DPI", "MY_PRESS", "RELAX_K", "RELAX_A",
    "FNOMIN", "UNLOADED_RADIUS", "LONGVL", "VXLOW",
    "FZMIN", "FZMAX", "KPUMIN", "KPUMAX", "ALPMIN", "ALPMAX", "CAMMIN", "CAMMAX",
    # scaling
    "LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LGAX", "LCY", "LMUY", "LEY", "LKY",
    "LHY", "LVY", "LGAY", "LTR", "LRES", "LGAZ", "LXAL", "LYKA", "LVYKA", "LS", "LKYC",
    "LKZC", "LMY", "LMUV", "LSGKP", "LSGAL",
    # longitudinal
    "PCX1", "PDX1", "PDX2", "PDX3", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2", "PKX3",
    "PHX1", "PHX2", "PVX1", "PVX2", "PPX1", "PPX2", "PPX3", "PPX4",
    "RBX1", "RBX2", "RBX3", "RCX1", "REX1", "REX2", "RHX1",
    # lateral
    "PCY1", "PDY1", "PDY2", "PDY3", "PEY1", "PEY2", "PEY3", "PEY4", "PEY5",
    "PKY1", "PKY2", "PKY3", "PKY4", "PKY5", "PKY6", "PKY7", "PHY1", "PHY2", "PHY3",
    "PVY1", "PVY2", "PVY3", "PVY4", "PPY1", "PPY2", "PPY3", "PPY4", "PPY5",
    "RBY1", "RBY2", "RBY3", "RBY4", "RCY1", "REY1", "REY2", "RHY1", "RHY2",
    "RVY1", "RVY2", "RVY3", "RVY4", "RVY5", "RVY6",
    # rolling resistance
    "QSY1", "QSY2", "QSY3", "QSY4", "QSY5", "QSY6", "QSY7",
    # aligning moment
    "QBZ1", "QBZ2", "QBZ3", "QBZ4", "QBZ5", "QBZ9", "QBZ10", "QCZ1",
    "QDZ1", "QDZ2", "QDZ3", "QDZ4", "QDZ6", "QDZ7", "QDZ8", "QDZ9", "QDZ10", "QDZ11",
    "QEZ1", "QEZ2", "QEZ3", "QEZ4", "QEZ5", "QHZ1", "QHZ2", "QHZ3", "QHZ4",
    "SSZ1", "SSZ2", "SSZ3", "SSZ4", "PPZ1", "PPZ2",
    # relaxation
    "PTX1", "PTX2", "PTX3", "PTY1", "PTY2", "CX0", "CY0",
    "PCFX1", "PCFX2", "PCFX3", "PCFY1", "PCFY2", "PCFY3", "SIGK_DEFAULT", "SIGA_DEFAULT",
)
N_PARAMS = len(PARAM_NAMES)
PARAM_INDEX: dict[str, int] = {n: i for i, n in enumerate(PARAM_NAMES)}
# I_PKY1 = PARAM_INDEX["PKY1"] etc., one constant per name (the kernels index p with them).
globals().update({"I_" + n: i for n, i in PARAM_INDEX.items()})


# ---------------------------------------------------------------------------------------
# Kernels (plain Python + math; compiled by numba when available)
# ---------------------------------------------------------------------------------------
@jit
def _mf_sin(b, c, d, e, x):
    """The Magic Formula D sin(C atan(B x - E (B x - atan(B x))))."""
    bx = b * x
    return d * math.sin(c * math.atan(bx - e * (bx - math.atan(bx))))


@jit
def _mf_cos(b, c, e, x):
    """The cosine version cos(C atan(B x - E (B x - atan(B x)))) (weighting, trail)."""
    bx = b * x
    return math.cos(c * math.atan(bx - e * (bx - math.atan(bx))))


@jit
def _cos_atan(x):
    """cos(atan(x)) = 1 / sqrt(1 + x^2), without the two transcendental calls."""
    return 1.0 / math.sqrt(1.0 + x * x)


@jit
def _sgn(x):
    """sign with sgn(0) = +1 (the E-factor switches; the curves are continuous anyway)."""
    return 1.0 if x >= 0.0 else -1.0


@jit
def _guard(x):
    """x moved away from zero by EPS (book eq. 4.E6a), keeping its sign."""
    return x + EPS if x >= 0.0 else x - EPS


@jit
def _clip(x, lo, hi):
    if x < lo:
        return lo
    if x > hi:
        return hi
    return x


@jit
def _low_speed_weight(vx, vxlow):
    """MF-Tyre low-speed weight: 0 at rest, 1 from VXLOW up, a half cosine in between."""
    a = abs(vx)
    if a >= vxlow:
        return 1.0
    return 0.5 * (1.0 - math.cos(math.pi * a / vxlow))


@jit
def _to_iso_w(fx, fy, mz, my):
    """ISO (.tir) -> ISO-W (project): the identity, see :data:`ISO_TO_ISO_W`."""
    return fx * 1.0, fy * 1.0, mz * 1.0, my * 1.0


@jit
def _kya(p, fz, fz0, dfz, dpi, gs, v6):
    """Cornering stiffness Kya [N/rad] (ISO sign, negative) at camber gs (gamma* / gamma_y)."""
    if v6:
        return (p[I_PKY1] * fz0 * (1.0 + p[I_PPY1] * dpi) * (1.0 - p[I_PKY3] * abs(gs))
                * math.sin(p[I_PKY4] * math.atan((fz / fz0) / ((p[I_PKY2] + p[I_PKY5] * gs * gs)
                                                               * (1.0 + p[I_PPY2] * dpi))))
                * p[I_LKY])
    return (p[I_PKY1] * fz0 * math.sin(2.0 * math.atan(fz / (p[I_PKY2] * fz0)))
            * (1.0 - p[I_PKY3] * abs(gs)) * p[I_LKY])


@jit
def _kxk(p, fz, dfz, dpi):
    """Longitudinal slip stiffness Kxk [N per unit slip]."""
    return (fz * (p[I_PKX1] + p[I_PKX2] * dfz) * math.exp(p[I_PKX3] * dfz)
            * (1.0 + p[I_PPX1] * dpi + p[I_PPX2] * dpi * dpi) * p[I_LKX])


@jit
def _mf_eval(p, fz, kappa, alpha, gamma, vx, mu):
    """Everything the model computes for one wheel.

    Returns (fx, fy, mz, my, Kxk, Kya, Bx, Cx, Dx, Ex, By, Cy, Dy, Ey, SHx, SVx, SHy, SVy)
    with forces in ISO-W (mirrored for the wheel's side) and the pure-slip factors in the
    file's own side frame, evaluated at the (clipped) inputs.
    """
    if not fz > 0.0:
        return (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                0.0, 0.0, 0.0, 0.0)
    mirror = p[I_MIRROR]
    alpha = mirror * alpha
    gamma = mirror * gamma
    load_scale = 1.0
    if p[I_USE_LIMITS] > 0.5:
        if fz > p[I_FZMAX]:
            fz = p[I_FZMAX]
        if fz < p[I_FZMIN]:
            load_scale = fz / p[I_FZMIN]
            fz = p[I_FZMIN]
        kappa = _clip(kappa, p[I_KPUMIN], p[I_KPUMAX])
        alpha = _clip(alpha, p[I_ALPMIN], p[I_ALPMAX])
        gamma = _clip(gamma, p[I_CAMMIN], p[I_CAMMAX])
    v6 = p[I_V6] > 0.5
    fnomin = p[I_FNOMIN]
    r0 = p[I_UNLOADED_RADIUS]
    fz0 = fnomin * p[I_LFZO]
    dfz = (fz - fz0) / fz0
    dpi = p[I_DPI]
    wlow = _low_speed_weight(vx, p[I_VXLOW])
    ta = math.tan(alpha) if (v6 or p[I_LMUV] != 0.0) else 0.0
    if v6:
        astar = ta               # alpha* = tan(alpha)
        gs = math.sin(gamma)     # gamma* = sin(gamma)
        gx = gamma               # Fx camber term uses gamma (book 4.E13)
        gy = gs
        gz = gs
    else:
        astar = alpha
        gs = gamma
        gx = gamma * p[I_LGAX]
        gy = gamma * p[I_LGAY]
        gz = gamma * p[I_LGAZ]
    # friction scaling: road mu, optional slip-speed decay LMUV (book 4.E7)
    decay = 1.0
    if p[I_LMUV] != 0.0:
        vs = abs(vx) * math.sqrt(kappa * kappa + ta * ta)   # slip speed
        decay = 1.0 + p[I_LMUV] * vs / p[I_LONGVL]
    lmux = mu * p[I_LMUX] / decay
    lmuy = mu * p[I_LMUY] / decay
    lmuy_div = lmuy if lmuy > EPS else EPS

    # ---- pure longitudinal Fx0 ---------------------------------------------------------
    cx = p[I_PCX1] * p[I_LCX]
    mux = ((p[I_PDX1] + p[I_PDX2] * dfz) * (1.0 + p[I_PPX3] * dpi + p[I_PPX4] * dpi * dpi)
           * (1.0 - p[I_PDX3] * gx * gx) * lmux)
    dx = mux * fz
    kxk = _kxk(p, fz, dfz, dpi)
    bx = kxk / _guard(cx * dx)
    shx = (p[I_PHX1] + p[I_PHX2] * dfz) * p[I_LHX] * wlow
    svx = fz * (p[I_PVX1] + p[I_PVX2] * dfz) * p[I_LVX] * lmux * wlow
    kx = kappa + shx
    ex = ((p[I_PEX1] + p[I_PEX2] * dfz + p[I_PEX3] * dfz * dfz)
          * (1.0 - p[I_PEX4] * _sgn(kx)) * p[I_LEX])
    if ex > 1.0:
        ex = 1.0
    fx0 = _mf_sin(bx, cx, dx, ex, kx) + svx

    # ---- pure lateral Fy0 --------------------------------------------------------------
    kya = _kya(p, fz, fz0, dfz, dpi, gy, v6)
    kya_g = _guard(kya)
    cy = p[I_PCY1] * p[I_LCY]
    if v6:
        svyg = fz * (p[I_PVY3] + p[I_PVY4] * dfz) * gs * p[I_LKYC] * lmuy
        kyg0 = fz * (p[I_PKY6] + p[I_PKY7] * dfz) * (1.0 + p[I_PPY5] * dpi) * p[I_LKYC]
        shy = ((p[I_PHY1] + p[I_PHY2] * dfz) * p[I_LHY] + (kyg0 * gs - svyg) / kya_g) * wlow
        svy = (fz * (p[I_PVY1] + p[I_PVY2] * dfz) * p[I_LVY] * lmuy + svyg) * wlow
        mu_p = (p[I_PDY1] + p[I_PDY2] * dfz) * (1.0 + p[I_PPY3] * dpi + p[I_PPY4] * dpi * dpi)
        muy = mu_p * (1.0 - p[I_PDY3] * gs * gs) * lmuy
        ay = astar + shy
        ey = ((p[I_PEY1] + p[I_PEY2] * dfz)
              * (1.0 + p[I_PEY5] * gs * gs - (p[I_PEY3] + p[I_PEY4] * gs) * _sgn(ay)) * p[I_LEY])
    else:
        shy = ((p[I_PHY1] + p[I_PHY2] * dfz) * p[I_LHY] + p[I_PHY3] * gy) * wlow
        svy = (fz * ((p[I_PVY1] + p[I_PVY2] * dfz) * p[I_LVY] + (p[I_PVY3] + p[I_PVY4] * dfz) * gy)
               * lmuy * wlow)
        mu_p = p[I_PDY1] + p[I_PDY2] * dfz
        muy = mu_p * (1.0 - p[I_PDY3] * gy * gy) * lmuy
        ay = astar + shy
        ey = ((p[I_PEY1] + p[I_PEY2] * dfz) * (1.0 - (p[I_PEY3] + p[I_PEY4] * gy) * _sgn(ay))
              * p[I_LEY])
    if ey > 1.0:
        ey = 1.0
    dy = muy * fz
    by = kya / _guard(cy * dy)
    fy0 = _mf_sin(by, cy, dy, ey, ay) + svy

    # ---- combined slip: Fx ---------------------------------------------------------------
    exa = p[I_REX1] + p[I_REX2] * dfz
    if exa > 1.0:
        exa = 1.0
    shxa = p[I_RHX1]
    bxa = (p[I_RBX1] + p[I_RBX3] * gs * gs) * _cos_atan(p[I_RBX2] * kappa) * p[I_LXAL]
    gxa = _mf_cos(bxa, p[I_RCX1], exa, astar + shxa)
    if shxa != 0.0:
        gxa = gxa / _mf_cos(bxa, p[I_RCX1], exa, shxa)
    fx = gxa * fx0

    # ---- combined slip: Fy ---------------------------------------------------------------
    dvyk = muy * fz * (p[I_RVY1] + p[I_RVY2] * dfz + p[I_RVY3] * gy) * _cos_atan(p[I_RVY4] * astar)
    svyk = 0.0
    if dvyk != 0.0:
        svyk = dvyk * math.sin(p[I_RVY5] * math.atan(p[I_RVY6] * kappa)) * p[I_LVYKA] * wlow
    shyk = p[I_RHY1] + p[I_RHY2] * dfz
    eyk = p[I_REY1] + p[I_REY2] * dfz
    if eyk > 1.0:
        eyk = 1.0
    byk = (p[I_RBY1] + p[I_RBY4] * gs * gs) * _cos_atan(p[I_RBY2] * (astar - p[I_RBY3])) * p[I_LYKA]
    gyk = _mf_cos(byk, p[I_RCY1], eyk, kappa + shyk)
    if shyk != 0.0:
        gyk = gyk / _mf_cos(byk, p[I_RCY1], eyk, shyk)
    fy = gyk * fy0 + svyk

    # ---- aligning moment -----------------------------------------------------------------
    sht = p[I_QHZ1] + p[I_QHZ2] * dfz + (p[I_QHZ3] + p[I_QHZ4] * dfz) * gz
    ar = astar + shy + svy / kya_g
    at = astar + sht
    bt = ((p[I_QBZ1] + p[I_QBZ2] * dfz + p[I_QBZ3] * dfz * dfz)
          * (1.0 + p[I_QBZ4] * gz + p[I_QBZ5] * abs(gz)) * p[I_LKY] / lmuy_div)
    ct = p[I_QCZ1]
    dt = (fz * (r0 / fz0) * (p[I_QDZ1] + p[I_QDZ2] * dfz) * (1.0 - p[I_PPZ1] * dpi)
          * (1.0 + p[I_QDZ3] * gz + p[I_QDZ4] * gz * gz) * p[I_LTR])
    et = ((p[I_QEZ1] + p[I_QEZ2] * dfz + p[I_QEZ3] * dfz * dfz)
          * (1.0 + (p[I_QEZ4] + p[I_QEZ5] * gz) * (2.0 / math.pi) * math.atan(bt * ct * at)))
    if et > 1.0:
        et = 1.0
    br = p[I_QBZ9] * p[I_LKY] / lmuy_div + p[I_QBZ10] * by * cy
    if v6:
        dr = (fz * r0 * ((p[I_QDZ6] + p[I_QDZ7] * dfz) * p[I_LRES]
                         + ((p[I_QDZ8] + p[I_QDZ9] * dfz) * (1.0 + p[I_PPZ2] * dpi)
                            + (p[I_QDZ10] + p[I_QDZ11] * dfz) * abs(gs)) * gs * p[I_LKZC])
              * lmuy)
    else:
        dr = fz * r0 * ((p[I_QDZ6] + p[I_QDZ7] * dfz) * p[I_LRES]
                        + (p[I_QDZ8] + p[I_QDZ9] * dfz) * gz) * lmuy
    rk = kxk / kya_g * kappa
    if v6:   # alpha* is already a tangent (book 4.E77-E78)
        at_eq = math.sqrt(at * at + rk * rk) * _sgn(at)
        ar_eq = math.sqrt(ar * ar + rk * rk) * _sgn(ar)
    else:    # MF 5.2 (PAC2002)
        tt = math.tan(at)
        tr = math.tan(ar)
        at_eq = math.atan(math.sqrt(tt * tt + rk * rk)) * _sgn(at)
        ar_eq = math.atan(math.sqrt(tr * tr + rk * rk)) * _sgn(ar)
    if v6 and abs(alpha) < 0.5 * math.pi:
        ca = 1.0 / math.sqrt(1.0 + ta * ta)    # cos(alpha) from the tangent we have
    else:
        ca = math.cos(alpha)
    t = dt * _mf_cos(bt, ct, et, at_eq) * ca * wlow
    mzr = dr * _cos_atan(br * ar_eq) * ca * wlow
    s = r0 * (p[I_SSZ1] + p[I_SSZ2] * (fy / fz0) + (p[I_SSZ3] + p[I_SSZ4] * dfz) * gz) * p[I_LS]
    if v6 and gs == 0.0:
        fy_p = gyk * fy0   # Fy0 at zero camber is Fy0 itself
    elif v6:
        # Fy' = Gyk Fy0 at zero camber (book 4.E74)
        kya_n = _kya(p, fz, fz0, dfz, dpi, 0.0, v6)
        shy_n = (p[I_PHY1] + p[I_PHY2] * dfz) * p[I_LHY] * wlow
        svy_n = fz * (p[I_PVY1] + p[I_PVY2] * dfz) * p[I_LVY] * lmuy * wlow
        ay_n = astar + shy_n
        ey_n = (p[I_PEY1] + p[I_PEY2] * dfz) * (1.0 - p[I_PEY3] * _sgn(ay_n)) * p[I_LEY]
        if ey_n > 1.0:
            ey_n = 1.0
        dy_n = mu_p * lmuy * fz
        fy_p = gyk * (_mf_sin(kya_n / _guard(cy * dy_n), cy, dy_n, ey_n, ay_n) + svy_n)
    else:
        fy_p = fy - svyk
    mz = -t * fy_p + mzr + s * fx

    # ---- rolling resistance --------------------------------------------------------------
    vr = vx / p[I_LONGVL]
    vr4 = (vr * vr) * (vr * vr)
    if v6:
        fzr = fz / fnomin
        my = (-r0 * fnomin * p[I_LMY]
              * (p[I_QSY1] + p[I_QSY2] * fx / fnomin + p[I_QSY3] * abs(vr) + p[I_QSY4] * vr4
                 + (p[I_QSY5] + p[I_QSY6] * fzr) * gamma * gamma)
              * fzr ** p[I_QSY7] * p[I_MY_PRESS])
    else:
        my = (-r0 * fz * p[I_LMY]
              * (p[I_QSY1] + p[I_QSY2] * fx / fnomin + p[I_QSY3] * abs(vr) + p[I_QSY4] * vr4))
    my = my * smooth_sign(vx, V_SIGN_EPS)

    # ---- side, load fade, sign convention ------------------------------------------------
    fx, fy, mz, my = _to_iso_w(fx * load_scale, mirror * fy * load_scale,
                               mirror * mz * load_scale, my * load_scale)
    return (fx, fy, mz, my, kxk, kya, bx, cx, dx, ex, by, cy, dy, ey, shx, svx, shy, svy)


@jit
def mf_forces(p, fz, kappa, alpha, gamma, vx, mu):
    """Magic Formula forces for one wheel (see the module docstring): (fx, fy, mz, my)."""
    r = _mf_eval(p, fz, kappa, alpha, gamma, vx, mu)
    return r[0], r[1], r[2], r[3]


@jit
def mf_coefficients(p, fz, kappa, alpha, gamma, vx, mu):
    """The pure-slip factors at these inputs, in the file's side frame:
    (Kxk, Kya, Bx, Cx, Dx, Ex, By, Cy, Dy, Ey, SHx, SVx, SHy, SVy)."""
    r = _mf_eval(p, fz, kappa, alpha, gamma, vx, mu)
    return (r[4], r[5], r[6], r[7], r[8], r[9], r[10], r[11], r[12], r[13], r[14], r[15],
            r[16], r[17])


@jit
def mf_relaxation(p, fz):
    """Relaxation lengths (sigma_kappa, sigma_alpha) [m] at load fz (module docstring)."""
    if p[I_USE_LIMITS] > 0.5:
        fz = _clip(fz, p[I_FZMIN], p[I_FZMAX])
    if fz < 0.0:
        fz = 0.0
    fnomin = p[I_FNOMIN]
    fz0 = fnomin * p[I_LFZO]
    dfz = (fz - fz0) / fz0
    dpi = p[I_DPI]
    r0 = p[I_UNLOADED_RADIUS]
    mode_k = p[I_RELAX_K]
    mode_a = p[I_RELAX_A]
    if mode_k == _RELAX_PT:
        sk = (fz * (p[I_PTX1] + p[I_PTX2] * dfz) * math.exp(-p[I_PTX3] * dfz) * (r0 / fnomin)
              * p[I_LSGKP])
    elif mode_k == _RELAX_CARCASS:
        cxs = (p[I_CX0] * (1.0 + p[I_PCFX1] * dfz + p[I_PCFX2] * dfz * dfz)
               * (1.0 + p[I_PCFX3] * dpi))
        sk = abs(_kxk(p, fz, dfz, dpi) / cxs)
    else:
        sk = p[I_SIGK_DEFAULT]
    if mode_a == _RELAX_PT:
        sa = (p[I_PTY1] * math.sin(2.0 * math.atan(fz / (p[I_PTY2] * fz0))) * r0 * p[I_LFZO]
              * p[I_LSGAL])
    elif mode_a == _RELAX_CARCASS:
        cys = (p[I_CY0] * (1.0 + p[I_PCFY1] * dfz + p[I_PCFY2] * dfz * dfz)
               * (1.0 + p[I_PCFY3] * dpi))
        sa = abs(_kya(p, fz, fz0, dfz, dpi, 0.0, p[I_V6] > 0.5) / cys)
    else:
        sa = p[I_SIGA_DEFAULT]
    if not sk > SIGMA_MIN:
        sk = SIGMA_MIN
    if not sa > SIGMA_MIN:
        sa = SIGMA_MIN
    return sk, sa


@jit
def _bench_loop(p, n):
    acc = 0.0
    for i in range(n):
        x = (i % 256) / 256.0 - 0.5
        fz = p[I_FNOMIN] * (1.0 + 0.5 * x)
        r = mf_forces(p, fz, 0.3 * x, 0.2 * x, 0.05 * x, 20.0 + x, 1.0)
        acc += r[0] + r[1] + r[2] + r[3]
    return acc


# ---------------------------------------------------------------------------------------
# Plain-Python copies of the kernels (for checks when numba is enabled)
# ---------------------------------------------------------------------------------------
def python_kernels() -> dict[str, types.FunctionType]:
    """The kernels as plain Python even when numba is enabled: every jitted function of this
    module (and smooth_sign) is rebuilt from its ``py_func`` with globals in which the jitted
    helpers are replaced by their plain versions. Keys: 'mf_forces', 'mf_relaxation',
    'mf_coefficients', '_bench_loop'."""
    plain_globals = dict(globals())
    for name, obj in list(plain_globals.items()):
        fn = getattr(obj, "py_func", None)
        if isinstance(fn, types.FunctionType):
            plain_globals[name] = types.FunctionType(fn.__code__, plain_globals, fn.__name__,
                                                     fn.__defaults__, fn.__closure__)
    return {k: plain_globals[k] for k in ("mf_forces", "mf_relaxation", "mf_coefficients",
                                          "_bench_loop")}


def benchmark_kernel(tyre: "MagicFormulaTyre | None" = None, n: int = 100_000,
                     n_python: int = 2_000) -> dict:
    """Time per wheel evaluation of :func:`mf_forces`: a compiled loop of ``n`` calls (after
    a warm-up call that compiles it) and a plain-Python loop of ``n_python`` calls.

    Returns ``{'compiled_s', 'python_s', 'jit_enabled', 'version'}`` (seconds per call).
    """
    if tyre is None:
        from vehicle.presets import __file__ as presets_init

        tyre = MagicFormulaTyre(Path(presets_init).with_name("sedan.tir"))
    p = tyre.params_for(1)
    _bench_loop(p, 10)
    t0 = time.perf_counter()
    _bench_loop(p, n)
    compiled = (time.perf_counter() - t0) / n
    plain = python_kernels()["_bench_loop"]
    t0 = time.perf_counter()
    plain(p, n_python)
    python = (time.perf_counter() - t0) / n_python
    return {"compiled_s": compiled if _jit.ENABLED else float("nan"), "python_s": python,
            "jit_enabled": _jit.ENABLED, "version": tyre.version}


# ---------------------------------------------------------------------------------------
# The tyre
# ---------------------------------------------------------------------------------------
def _range(tir: TirFile, lo_key: str, hi_key: str) -> tuple[float, float]:
    lo = tir.number(lo_key, default=-math.inf)
    hi = tir.number(hi_key, default=math.inf)
    if not lo <= hi:
        raise TirError(f"{tir.where(lo_key)}: {lo_key} = {lo} exceeds {hi_key} = {hi}")
    return lo, hi


class MagicFormulaTyre(Tyre):
    """Magic Formula 5.2 / 6.1 / 6.2 tyre read from a .tir file.

    Parameters
    ----------
    tir : TirFile or path
        The property file (read with :func:`vehicle.tyres.tir.read_tir` when a path).
    use_limits : bool
        Clip the inputs into the file's ranges (module docstring).
    inflation_pressure : float, optional
        Pa; overrides INFLPRES (6.x only; 5.2 has no pressure dependence).
    """

    name = "magic_formula"
    force_kernel = staticmethod(mf_forces)
    relaxation_kernel = staticmethod(mf_relaxation)

    def __init__(self, tir, *, use_limits: bool = True, inflation_pressure: float | None = None):
        if not isinstance(tir, TirFile):
            tir = read_tir(tir)
        self.tir = tir
        self.version = tir.version
        self.use_limits = bool(use_limits)
        v6 = self.version != "5.2"
        src = tir.source
        purpose = f"MF {self.version}"

        def num(key: str) -> float:
            return tir.number(key, purpose=purpose)

        p = np.zeros(N_PARAMS)
        for key in REQUIRED[self.version]:
            val = num(key)
            if key in PARAM_INDEX:
                p[PARAM_INDEX[key]] = val
        for key in OPTIONAL_ZERO[self.version]:
            val = tir.number(key, default=0.0)
            if key in PARAM_INDEX:          # QSY8 enters through MY_PRESS below
                p[PARAM_INDEX[key]] = val
        for key, default in SCALING_DEFAULTS.items():
            p[PARAM_INDEX[key]] = tir.number(key, default=default)
        if not v6:
            p[PARAM_INDEX["PKY4"]] = 2.0   # the 5.2 form, for the shared relaxation code
        for key in ("FNOMIN", "UNLOADED_RADIUS", "LONGVL", "VXLOW", "LFZO", "WIDTH",
                    "VERTICAL_STIFFNESS"):
            if not tir.number(key, default=SCALING_DEFAULTS.get(key, 0.0)) > 0.0:
                raise TirError(f"{tir.where(key)}: {key} = {tir.get(key)!r} must be > 0")
        if p[PARAM_INDEX["PKY2"]] == 0.0:
            raise TirError(f"{tir.where('PKY2')}: PKY2 = 0 (division by zero in Kya)")

        # side
        side = str(tir.get("TYRESIDE", "LEFT")).strip().upper()
        if side not in ("LEFT", "RIGHT"):
            raise TirError(f"{tir.where('TYRESIDE')}: TYRESIDE = '{tir.get('TYRESIDE')}'; "
                           f"valid: 'LEFT', 'RIGHT'")
        self.tyre_side = side

        # limits
        self.limits = {
            "fz": _range(tir, "FZMIN", "FZMAX"), "kappa": _range(tir, "KPUMIN", "KPUMAX"),
            "alpha": _range(tir, "ALPMIN", "ALPMAX"), "gamma": _range(tir, "CAMMIN", "CAMMAX"),
        }
        fzmin = max(self.limits["fz"][0], 0.0)
        self.limits["fz"] = (fzmin, self.limits["fz"][1])
        for (lo, hi), (klo, khi) in zip(self.limits.values(),
                                        (("FZMIN", "FZMAX"), ("KPUMIN", "KPUMAX"),
                                         ("ALPMIN", "ALPMAX"), ("CAMMIN", "CAMMAX"))):
            p[PARAM_INDEX[klo]] = lo
            p[PARAM_INDEX[khi]] = hi
        p[PARAM_INDEX["USE_LIMITS"]] = 1.0 if self.use_limits else 0.0

        # pressure
        if v6:
            nompres = num("NOMPRES")
            if not nompres > 0.0:
                raise TirError(f"{tir.where('NOMPRES')}: NOMPRES = {nompres} must be > 0")
            pres = tir.number("INFLPRES", default=nompres)
            if inflation_pressure is not None:
                pres = float(inflation_pressure)
            if self.use_limits:
                pres = min(max(pres, tir.number("PRESMIN", default=-math.inf)),
                           tir.number("PRESMAX", default=math.inf))
            if not pres > 0.0:
                raise TirError(f"{src}: inflation pressure {pres} Pa must be > 0")
            self.inflation_pressure = pres
            p[PARAM_INDEX["DPI"]] = (pres - nompres) / nompres
            p[PARAM_INDEX["MY_PRESS"]] = (pres / nompres) ** tir.number("QSY8", default=0.0)
        else:
            if inflation_pressure is not None:
                raise TirError(f"{src}: MF 5.2 has no pressure dependence; "
                               f"inflation_pressure cannot be set")
            self.inflation_pressure = tir.get("INFLPRES")
            p[PARAM_INDEX["MY_PRESS"]] = 1.0
        p[PARAM_INDEX["V6"]] = 1.0 if v6 else 0.0
        p[PARAM_INDEX["MIRROR"]] = 1.0

        # relaxation
        self.relaxation_source = self._relaxation_params(tir, p, v6)

        # tyre attributes
        self.unloaded_radius = float(p[PARAM_INDEX["UNLOADED_RADIUS"]])
        self.width = tir.number("WIDTH")
        self.vertical_stiffness = tir.number("VERTICAL_STIFFNESS")
        if "VERTICAL_DAMPING" in tir:
            self.vertical_damping = tir.number("VERTICAL_DAMPING")
            self.vertical_damping_source = "file"
        else:
            self.vertical_damping = DEFAULT_VERTICAL_DAMPING
            self.vertical_damping_source = "default (VERTICAL_DAMPING absent)"
        self.fnomin = float(p[PARAM_INDEX["FNOMIN"]])
        self._p = p
        check_tyre(self, python_kernels()["mf_forces"])  # no NaN, no degenerate curve

    @staticmethod
    def _relaxation_params(tir: TirFile, p: np.ndarray, v6: bool) -> dict:
        """Fill the relaxation part of ``p``; return the source used per direction."""
        src = {}
        pt_k = [k for k in ("PTX1", "PTX2", "PTX3") if k in tir]
        pt_a = [k for k in ("PTY1", "PTY2") if k in tir]
        for group, keys in ((("PTX1", "PTX2", "PTX3"), pt_k), (("PTY1", "PTY2"), pt_a)):
            if keys and len(keys) < len(group):
                missing = [k for k in group if k not in keys]
                tir.number(missing[0], purpose=f"the relaxation length (with {keys[0]})")
        if pt_k:
            for k in ("PTX1", "PTX2", "PTX3"):
                p[PARAM_INDEX[k]] = tir.number(k)
            p[PARAM_INDEX["RELAX_K"]] = _RELAX_PT
            src["kappa"] = "PTX1..PTX3"
        elif "LONGITUDINAL_STIFFNESS" in tir:
            p[PARAM_INDEX["CX0"]] = tir.number("LONGITUDINAL_STIFFNESS")
            for k in ("PCFX1", "PCFX2", "PCFX3"):
                p[PARAM_INDEX[k]] = tir.number(k, default=0.0)
            p[PARAM_INDEX["RELAX_K"]] = _RELAX_CARCASS
            src["kappa"] = "Kxk / LONGITUDINAL_STIFFNESS"
        else:
            p[PARAM_INDEX["RELAX_K"]] = _RELAX_DEFAULT
            src["kappa"] = f"default {DEFAULT_RELAXATION[0]} m"
        if pt_a:
            for k in ("PTY1", "PTY2"):
                p[PARAM_INDEX[k]] = tir.number(k)
            if p[PARAM_INDEX["PTY2"]] == 0.0:
                raise TirError(f"{tir.where('PTY2')}: PTY2 = 0 (division by zero)")
            p[PARAM_INDEX["RELAX_A"]] = _RELAX_PT
            src["alpha"] = "PTY1..PTY2"
        elif "LATERAL_STIFFNESS" in tir:
            p[PARAM_INDEX["CY0"]] = tir.number("LATERAL_STIFFNESS")
            for k in ("PCFY1", "PCFY2", "PCFY3"):
                p[PARAM_INDEX[k]] = tir.number(k, default=0.0)
            p[PARAM_INDEX["RELAX_A"]] = _RELAX_CARCASS
            src["alpha"] = "|Kya| / LATERAL_STIFFNESS"
        else:
            p[PARAM_INDEX["RELAX_A"]] = _RELAX_DEFAULT
            src["alpha"] = f"default {DEFAULT_RELAXATION[1]} m"
        p[PARAM_INDEX["SIGK_DEFAULT"]], p[PARAM_INDEX["SIGA_DEFAULT"]] = DEFAULT_RELAXATION
        if src["kappa"].startswith("default") or src["alpha"].startswith("default"):
            warnings.warn(f"{tir.source}: no relaxation data (PTX*/PTY* or "
                          f"LONGITUDINAL_/LATERAL_STIFFNESS): relaxation lengths "
                          f"{src['kappa']} / {src['alpha']}", stacklevel=3)
        return src

    @classmethod
    def from_file(cls, path, **kwargs) -> "MagicFormulaTyre":
        """Read ``path`` and build the tyre (keyword arguments as the constructor)."""
        return cls(read_tir(path), **kwargs)

    # -- compiled path ------------------------------------------------------------------
    def params_for(self, side: int) -> np.ndarray:
        """Parameter row for a wheel on ``side`` (+1 left, -1 right); mirrored when the side
        differs from the file's TYRESIDE."""
        if side not in (1, -1):
            raise ValueError(f"side = {side!r}: must be +1 (left) or -1 (right)")
        p = self._p.copy()
        same = (side == 1) == (self.tyre_side == "LEFT")
        p[I_MIRROR] = 1.0 if same else -1.0
        return p

    # -- reports ------------------------------------------------------------------------
    def coefficients(self, fz: float, kappa: float = 0.0, alpha: float = 0.0,
                     gamma: float = 0.0, vx: float = 20.0, mu: float = 1.0,
                     side: int = 1) -> dict:
        """The Magic Formula factors the kernel uses at these inputs (file side frame)."""
        names = ("Kxk", "Kya", "Bx", "Cx", "Dx", "Ex", "By", "Cy", "Dy", "Ey",
                 "SHx", "SVx", "SHy", "SVy")
        vals = mf_coefficients(self.params_for(side), float(fz), float(kappa), float(alpha),
                               float(gamma), float(vx), float(mu))
        return dict(zip(names, (float(v) for v in vals)))

    def limits_report(self, fz: float, kappa: float, alpha: float, gamma: float,
                      side: int = 1) -> dict:
        """Which inputs the kernel clips (``use_limits``): per input the value given, the
        value used, the range and ``clipped``; plus ``'clipped'``, the list of clipped names.
        alpha and gamma are reported in the wheel's frame (mirrored back when needed)."""
        p = self.params_for(side)
        m = p[I_MIRROR]
        given = {"fz": float(fz), "kappa": float(kappa), "alpha": float(alpha),
                 "gamma": float(gamma)}
        out: dict = {}
        clipped = []
        for key, val in given.items():
            lo, hi = self.limits[key]
            if key in ("alpha", "gamma"):      # limits apply in the file's side frame
                lo, hi = (lo, hi) if m > 0 else (-hi, -lo)
            used = min(max(val, lo), hi) if self.use_limits else val
            if key == "fz" and val <= 0.0:
                used = val
            hit = used != val
            if hit:
                clipped.append(key)
            out[key] = {"value": val, "used": used, "min": lo, "max": hi, "clipped": hit}
        if self.use_limits and 0.0 < fz < self.limits["fz"][0]:
            out["fz"]["note"] = (f"forces evaluated at FZMIN = {self.limits['fz'][0]} N and "
                                 f"scaled by Fz/FZMIN")
        out["clipped"] = clipped
        return out

    def describe(self) -> dict:
        """Key numbers at FNOMIN, zero camber, mu = 1: version, FNOMIN, Kxk, Kya (ISO sign),
        peak friction mux = Dx/Fz and muy = Dy/Fz (the MF peak factors), relaxation lengths
        and where they and the vertical damping came from."""
        d = super().describe()
        c = self.coefficients(self.fnomin)
        d.update(
            version=f"MF {self.version}", file=self.tir.source, tyre_side=self.tyre_side,
            fnomin_N=self.fnomin, width_m=self.width,
            kxk_N=c["Kxk"], kya_N_per_rad=c["Kya"],
            mux_peak=c["Dx"] / self.fnomin, muy_peak=c["Dy"] / self.fnomin,
            relaxation_lengths_m=tuple(float(v) for v in mf_relaxation(self._p, self.fnomin)),
            relaxation_source=self.relaxation_source,
            vertical_damping_source=self.vertical_damping_source,
            use_limits=self.use_limits, inflation_pressure_Pa=self.inflation_pressure,
            omitted="Mx (overturning moment), turn slip, parking torque",
        )
        return d


# ---------------------------------------------------------------------------------------
# A .tir file read and checked as a Magic Formula tyre (vehicle.params, at load)
# ---------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=64)
def _checked(path: str, mtime_ns: int, size: int) -> None:
    MagicFormulaTyre(read_tir(path))


def check_tir_file(path) -> None:
    """Read ``path`` as a Magic Formula tyre and check it (cached per file version); raises
    TirError (an InputError) naming the file and the key."""
    path = Path(path)
    try:
        st = os.stat(path)
    except OSError as exc:
        raise TirError(f"{path}: cannot read tyre property file ({exc.strerror})") from None
    _checked(str(path), st.st_mtime_ns, st.st_size)
