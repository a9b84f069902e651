"""The planar four-wheel model's equations (vehicle.analytic.planar builds the tables
and runs them; docs/planar_model.md derives them): the table layouts, the tyre
interface, one stage function per job and the RK4 driver.

Frame and signs (vehicle.conventions, ISO 8855)
-----------------------------------------------
Yaw-plane axes at G, the ground point below the *static total* CG: x forward, y left; yaw
psi and yaw rate r positive to the left; road-wheel steer positive left; roll phi positive
right side down (so phi > 0 in a left turn); wheel i at (x_i, y_i) from G with x = +a front,
-b rear (total-CG distances of vehicle.derived), y = +t/2 left, -t/2 right. Tyre quantities
in ISO-W: alpha = atan(V_y / |V_x|) of the contact point, so Fy ~ -C alpha; kappa =
(omega R_e - V_x) / |V_x|; camber gamma = phi (the wheels lean with the body). ``vx, vy``
are G's velocity, ``side_slip`` = atan2(vy, vx) of G, ``ay`` and ``ax`` the total CG's
acceleration (the tyre forces over the mass), ``x, y`` G's path.

One source, two runtimes
------------------------
The equations are written once, as plain-Python stage functions (``_kinematics``,
``_loads``, ``_transient_slips``, ``_assemble``, ``_derivatives``, ...) that loop over the
cases of a run in lockstep, and one driver, :func:`_integrate` (fixed-step RK4). numba
compiles them (vehicle._jit); with ``VEHICLE_NO_JIT=1`` they run as plain Python. The tyre is
reached through two small interface functions, :func:`tyre_forces` and
:func:`tyre_relaxation`, called once per loop iteration for every wheel of every case: for a
shipped tyre (linear, Fiala, Magic Formula) the compiled driver inlines the tyre module's
own scalar kernel; for any other tyre the same driver source runs uncompiled
(``_integrate.py_func``) around the compiled stage functions and calls ``tyre.forces`` on
the arrays of all wheels of the cases still iterating (``backend="numpy"`` forces this
path). Cases are independent: a vectorised run gives the numbers of the single runs.

Tables (shapes): per-case constants ``cst`` (n, NK), per-wheel constants ``wcs``
(n, 4, NWC), tyre parameter rows ``tps`` (n, 2, p) (left, right), per-wheel work ``wk``
(n, NR, 4), per-case work ``cw`` (n, NCW), states ``s`` (n, NS); corner order fl, fr, rl,
rr (vehicle.conventions).
"""
from __future__ import annotations

import math

import numpy as np

from vehicle._jit import ENABLED as _JIT_ENABLED
from vehicle._jit import jit
from vehicle.conventions import GRAVITY
from vehicle.formulas import effective_rolling_radius, road_wheel_angle
from vehicle.tyres.base import smooth_sign
from vehicle.tyres.fiala import constant_relaxation, fiala_forces, linear_forces
from vehicle.tyres.magic_formula import mf_forces, mf_relaxation
from vehicle.tyres.dispatch import TYRE_FIALA, TYRE_LINEAR, TYRE_MF

# ---- constants --------------------------------------------------------------------------
MODE_IMPLIED, MODE_DISTRIBUTED, MODE_FREE = 0, 1, 2
# the tyre kernels' ids: vehicle.tyres.dispatch's (one numbering for both models)
TY_LINEAR, TY_FIALA, TY_MF = TYRE_LINEAR, TYRE_FIALA, TYRE_MF
OMEGA_EPS = 1.0  # rad/s, brake-torque sign smoothing

# per-case scalars: car, commands, options; the roll model per axle (0 front, 1 rear):
# roll stiffness K_s, roll damping C, tyre roll stiffness K_t, direct transfer coefficient d
# [N m per m/s^2], the axle's roll model (ROLL_RIGID, ROLL_SERIES_STATE, ROLL_SERIES_STATIC)
# and the shares d'' (on the tyres) and d' (on the body) of d
(K_M, K_IZ, K_WB, K_HTF, K_ACK, K_SMAX, K_TMAX, K_PMAX, K_VLOW, K_MU, K_COMP, K_RELAX,
 K_ROLL, K_E, K_J, K_DP, K_KS, K_KS1, K_C, K_C1, K_KT, K_KT1, K_D, K_D1, K_RM, K_RM1,
 K_DT, K_DT1, K_TR, K_TR1, K_NS, NK) = range(32)
ROLL_RIGID, ROLL_SERIES_STATE, ROLL_SERIES_STATIC = 0, 1, 2
# per-wheel constants
(W_X, W_Y, W_FZ0, W_CAY, W_CAX, W_R0, W_KZ, W_IW, W_DSPLIT, W_BSPLIT, W_SIDX, W_KFY, W_KMZ,
 W_SIGK, W_SIGA, W_CX, W_CY, W_CKAPPA, W_CALPHA, W_AXLE, NWC) = range(21)
# per-wheel work rows; the first ten are the recorded WHEEL_QUANTITIES, in that order
(R_STEER, R_ALPHA, R_KAPPA, R_FZ, R_FX, R_FY, R_MZ, R_OMEGA, R_TD, R_TB, R_VXW, R_VYW, R_DEN,
 R_RE, R_MY, R_COS, R_SIN, R_KIN, R_GAMMA, R_SIGK, R_SIGA, R_DUX, R_DUY, R_DYN, NR) = range(25)
# per-case work scalars
(C_AXG, C_AYG, C_AXN, C_AYN, C_DXP, C_DYP, C_IT, C_RES, C_ACT, C_FC, C_FXS, C_FYS, C_MZS,
 C_VX, C_AXFIX, C_ST, C_LAST, C_A0X, C_A0Y, C_A1X, C_A1Y, C_A3X, C_A3Y, C_NEVAL, C_NCALL,
 C_MAXIT, C_MAXRES, C_AY, C_TSUM, C_GYX, C_GYZ, NCW) = range(32)
# state: vx, vy, r, X, Y, psi, wheel spins omega x4, tyre deflections u_x x4, u_y x4,
# body roll phi, roll rate, front and rear axle roll on the tyres
S_VX, S_VY, S_R, S_X, S_Y, S_PSI, S_OM, S_UX, S_UY, S_PHI, S_PHID, S_PHIA = (
    0, 1, 2, 3, 4, 5, 6, 10, 14, 18, 19, 20)
NS = 22
# recorded scalar channels, then per-wheel blocks
SCALARS = ("x", "y", "yaw", "vx", "vy", "ax", "ay", "yaw_rate", "side_slip", "steer",
           "fx_required", "loop_evaluations", "loop_residual", "roll", "roll_rate",
           "side_slip_cg")
WHEEL_QUANTITIES = ("steer", "alpha", "kappa", "fz", "fx", "fy", "mz", "omega",
                    "drive_torque", "brake_torque")
NSC = len(SCALARS)
NCH = NSC + 4 * len(WHEEL_QUANTITIES)


# ---- the tyre interface -----------------------------------------------------------------
def _inlined(kernel):
    """The tyre module's own kernel source compiled again to be inlined here (a call to a
    separately compiled kernel costs ~30 ns, as much as the linear tyre itself). Not
    cached on its own (it lives inside the cached caller); plain Python without numba."""
    if not _JIT_ENABLED:
        return kernel
    import numba

    return numba.njit(inline="always", cache=False, nogil=True)(kernel.py_func)


_fiala_inl = _inlined(fiala_forces)
_linear_inl = _inlined(linear_forces)


@jit(inline="always")
def _tyre(model, p, fz, kappa, alpha, gamma, vx, mu):
    if model == TY_FIALA:
        return _fiala_inl(p, fz, kappa, alpha, gamma, vx, mu)
    if model == TY_MF:
        return mf_forces(p, fz, kappa, alpha, gamma, vx, mu)
    return _linear_inl(p, fz, kappa, alpha, gamma, vx, mu)


@jit(inline="always")
def _kernel_forces(model, tps, wcs, cst, cw, wk):
    for i in range(cw.shape[0]):
        if cw[i, C_ACT] == 0.0:
            continue
        mu = cst[i, K_MU]
        for w in range(4):
            fx, fy, mz, my = _tyre(model, tps[i, int(wcs[i, w, W_SIDX])], wk[i, R_FZ, w],
                                   wk[i, R_KAPPA, w], wk[i, R_ALPHA, w], wk[i, R_GAMMA, w],
                                   wk[i, R_VXW, w], mu)
            wk[i, R_FX, w] = fx
            wk[i, R_FY, w] = fy
            wk[i, R_MZ, w] = mz
            wk[i, R_MY, w] = my


@jit(inline="always")
def _kernel_relaxation(model, tps, wcs, cst, cw, wk):
    for i in range(cw.shape[0]):
        if cw[i, C_ACT] == 0.0 or cst[i, K_RELAX] == 0.0:
            continue
        for w in range(4):
            p = tps[i, int(wcs[i, w, W_SIDX])]
            if model == TY_MF:
                sk, sa = mf_relaxation(p, wk[i, R_FZ, w])
            else:
                sk, sa = constant_relaxation(p, wk[i, R_FZ, w])
            wk[i, R_SIGK, w] = sk
            wk[i, R_SIGA, w] = sa


def _active_wheels(cw, cst=None):
    rows = cw[:, C_ACT] != 0.0
    if cst is not None:
        rows &= cst[:, K_RELAX] != 0.0
    return np.nonzero(rows)[0]


def tyre_forces(tyre, tps, wcs, cst, cw, wk):
    """Tyre forces of every wheel of the cases still iterating, into ``wk`` rows R_FX, R_FY,
    R_MZ, R_MY from R_FZ, R_KAPPA, R_ALPHA, R_GAMMA, R_VXW (ISO-W; shapes (n, NR, 4)).

    ``tyre`` is a shipped tyre's kernel id (the compiled kernel, inlined by numba) or a
    :class:`vehicle.tyres.base.Tyre`, whose ``forces`` is called once with the arrays of
    all those wheels (side +1 left, -1 right)."""
    if isinstance(tyre, (int, np.integer)):
        _kernel_forces(tyre, tps, wcs, cst, cw, wk)
        return
    act = _active_wheels(cw)
    n = act.size
    if n == 0:
        return
    sel = slice(None) if n == cw.shape[0] else act   # views while every case iterates
    sub = wk[sel, R_ALPHA:R_VXW + 1]
    f = np.asarray(tyre.forces(sub[:, R_FZ - R_ALPHA].ravel(), sub[:, R_KAPPA - R_ALPHA].ravel(),
                               sub[:, 0].ravel(), wk[sel, R_GAMMA].ravel(),
                               sub[:, R_VXW - R_ALPHA].ravel(), np.repeat(cst[sel, K_MU], 4),
                               1.0 - 2.0 * wcs[sel, :, W_SIDX].ravel()), dtype=float)
    if f.shape != (4 * n, 4):
        raise ValueError(f"{type(tyre).__name__}.forces returned shape {f.shape} for "
                         f"{4 * n} wheels: it must return ({4 * n}, 4) (fx, fy, mz, my)")
    wk[sel, R_FX:R_MZ + 1] = f.reshape(n, 4, 4)[..., :3].transpose(0, 2, 1)
    wk[sel, R_MY] = f[:, 3].reshape(n, 4)


def tyre_relaxation(tyre, tps, wcs, cst, cw, wk):
    """Relaxation lengths (rows R_SIGK, R_SIGA) at the loads R_FZ of the wheels of the cases
    that iterate and model relaxation: the shipped kernels' load-dependent values; a tyre
    with a ``relaxation_kernel`` through ``relaxation_lengths``; any other tyre keeps its
    values at the static load (as vehicle.contact does for a plain-Python tyre)."""
    if isinstance(tyre, (int, np.integer)):
        _kernel_relaxation(tyre, tps, wcs, cst, cw, wk)
        return
    if getattr(tyre, "relaxation_kernel", None) is None:
        return
    act = _active_wheels(cw, cst)
    for w in range(4):
        side = 1 if w % 2 == 0 else -1
        if act.size:
            sig = np.asarray(tyre.relaxation_lengths(wk[act, R_FZ, w], side), dtype=float)
            if sig.shape != (act.size, 2) or not np.all(sig > 0.0):
                raise ValueError(f"{type(tyre).__name__}.relaxation_lengths returned "
                                 f"{sig.shape} for {act.size} loads: it must return positive "
                                 f"(sigma_kappa, sigma_alpha) rows, shape ({act.size}, 2)")
            wk[act, R_SIGK, w] = sig[:, 0]
            wk[act, R_SIGA, w] = sig[:, 1]


if _JIT_ENABLED:
    import numba
    from numba.extending import overload

    @overload(tyre_forces, inline="always")
    def _tyre_forces_compiled(tyre, tps, wcs, cst, cw, wk):
        if isinstance(tyre, numba.types.Integer):
            def impl(tyre, tps, wcs, cst, cw, wk):
                _kernel_forces(tyre, tps, wcs, cst, cw, wk)
            return impl
        return None

    @overload(tyre_relaxation, inline="always")
    def _tyre_relaxation_compiled(tyre, tps, wcs, cst, cw, wk):
        if isinstance(tyre, numba.types.Integer):
            def impl(tyre, tps, wcs, cst, cw, wk):
                _kernel_relaxation(tyre, tps, wcs, cst, cw, wk)
            return impl
        return None


# ---- the equations, one stage function per job (loops over the cases) -------------------
@jit(inline="always")
def _steer_terms(i, cmd, cst, wk):
    """Per-wheel road-wheel angles (Ackermann) of case i into R_STEER, R_COS, R_SIN."""
    smax = cst[i, K_SMAX]
    st = cmd
    if st > smax:
        st = smax
    elif st < -smax:
        st = -smax
    ack = cst[i, K_ACK]
    if ack != 0.0 and st != 0.0:
        dl = road_wheel_angle(st, cst[i, K_WB], cst[i, K_HTF], 1, ack)
        dr = road_wheel_angle(st, cst[i, K_WB], cst[i, K_HTF], -1, ack)
    else:
        dl = st
        dr = st
    wk[i, R_STEER, 0] = dl
    wk[i, R_STEER, 1] = dr
    wk[i, R_STEER, 2] = 0.0
    wk[i, R_STEER, 3] = 0.0
    wk[i, R_COS, 0] = math.cos(dl)
    wk[i, R_SIN, 0] = math.sin(dl)
    wk[i, R_COS, 1] = math.cos(dr)
    wk[i, R_SIN, 1] = math.sin(dr)
    wk[i, R_COS, 2] = 1.0
    wk[i, R_SIN, 2] = 0.0
    wk[i, R_COS, 3] = 1.0
    wk[i, R_SIN, 3] = 0.0
    return st


@jit(inline="always")
def _aitken(d, d_prev):
    """Aitken correction of a fixed-point step d after step d_prev: q / (1 - q) d with the
    ratio q = d / d_prev, used only for 0 < q < 0.5 (a clean linear contraction)."""
    if d_prev == 0.0:
        return 0.0
    q = d / d_prev
    if 0.0 < q < 0.5:
        return q / (1.0 - q) * d
    return 0.0


@jit(inline="always")
def _stage_state(stage, k, dt, s, cst, kk, tmp, cw):
    """The RK4 stage's state into ``tmp`` and the warm start of the algebraic loop; returns
    the half-grid index of the stage's time."""
    half = 0.5 * dt
    for i in range(s.shape[0]):
        for q in range(int(cst[i, K_NS])):
            if stage == 0:
                tmp[i, q] = s[i, q]
            elif stage == 1:
                tmp[i, q] = s[i, q] + half * kk[i, 0, q]
            elif stage == 2:
                tmp[i, q] = s[i, q] + half * kk[i, 1, q]
            else:
                tmp[i, q] = s[i, q] + dt * kk[i, 2, q]
        if stage == 1:    # linear in time from the last two steps' first stages
            cw[i, C_AXG] = cw[i, C_A1X] + 0.5 * (cw[i, C_A1X] - cw[i, C_A0X])
            cw[i, C_AYG] = cw[i, C_A1Y] + 0.5 * (cw[i, C_A1Y] - cw[i, C_A0Y])
        elif stage == 3:
            cw[i, C_AXG] = 2.0 * cw[i, C_A3X] - cw[i, C_A1X]
            cw[i, C_AYG] = 2.0 * cw[i, C_A3Y] - cw[i, C_A1Y]
    if stage == 0:
        return 2 * k
    if stage == 3:
        return 2 * k + 2
    return 2 * k + 1


@jit(inline="always")
def _steer_stage(j, steer, cst, wcs, wk, cw):
    """Road-wheel angles at half-grid index j: Ackermann from the command (recomputed only
    when the command changes), plus compliance steer k_fy Fy + k_mz Mz of each wheel's forces
    at the previous evaluation."""
    for i in range(cw.shape[0]):
        cmd = steer[i if steer.shape[0] > 1 else 0, j]
        if cmd != cw[i, C_LAST]:
            cw[i, C_ST] = _steer_terms(i, cmd, cst, wk)
            cw[i, C_LAST] = cmd
            for w in range(4):
                wk[i, R_KIN, w] = wk[i, R_STEER, w]
        if cst[i, K_COMP] != 0.0:
            for w in range(4):
                dw = (wk[i, R_KIN, w] + wcs[i, w, W_KFY] * wk[i, R_FY, w]
                      + wcs[i, w, W_KMZ] * wk[i, R_MZ, w])
                wk[i, R_STEER, w] = dw
                wk[i, R_COS, w] = math.cos(dw)
                wk[i, R_SIN, w] = math.sin(dw)


@jit(inline="always")
def _kinematics(j, s, cst, wcs, u1, u2, mode, wk, cw):
    """Contact-point velocities and steady slip angles, wheel torques (free mode) or the
    prescribed ax, the roll model's state-driven transfer, camber; starts the loop."""
    free = mode == MODE_FREE
    for i in range(s.shape[0]):
        vy = s[i, S_VY]
        r = s[i, S_R]
        vx = s[i, S_VX] if free else u1[i if u1.shape[0] > 1 else 0, j]
        cw[i, C_VX] = vx
        vlow = cst[i, K_VLOW]
        for w in range(4):
            ui = vx - wcs[i, w, W_Y] * r
            wi = vy + wcs[i, w, W_X] * r
            vxw = wk[i, R_COS, w] * ui + wk[i, R_SIN, w] * wi
            vyw = wk[i, R_COS, w] * wi - wk[i, R_SIN, w] * ui
            den = abs(vxw)
            if den < vlow:
                den = vlow
            wk[i, R_VXW, w] = vxw
            wk[i, R_VYW, w] = vyw
            wk[i, R_DEN, w] = den
            wk[i, R_ALPHA, w] = math.atan(vyw / den)
        if free:
            drive = u1[i if u1.shape[0] > 1 else 0, j]
            brake = u2[i if u2.shape[0] > 1 else 0, j]
            tmax = cst[i, K_TMAX]
            if drive > tmax:
                drive = tmax
            elif drive < -tmax:
                drive = -tmax
            # drive-split mean wheel speed, summed in left/right pairs (exact mirror symmetry)
            om = ((wcs[i, 0, W_DSPLIT] * s[i, S_OM] + wcs[i, 1, W_DSPLIT] * s[i, S_OM + 1])
                  + (wcs[i, 2, W_DSPLIT] * s[i, S_OM + 2]
                     + wcs[i, 3, W_DSPLIT] * s[i, S_OM + 3]))
            if abs(drive * om) > cst[i, K_PMAX]:
                drive = math.copysign(cst[i, K_PMAX] / abs(om), drive)
            if brake < 0.0:
                brake = 0.0
            for w in range(4):
                wk[i, R_TD, w] = drive * wcs[i, w, W_DSPLIT]
                wk[i, R_TB, w] = brake * wcs[i, w, W_BSPLIT]
        else:
            ax_fix = u2[i if u2.shape[0] > 1 else 0, j] - vy * r
            cw[i, C_AXFIX] = ax_fix
            cw[i, C_AXG] = ax_fix
            for w in range(4):
                wk[i, R_TD, w] = 0.0
                wk[i, R_TB, w] = 0.0
        if cst[i, K_ROLL] != 0.0:
            _roll_transfer(i, s, cst, wcs, mode, wk, cw)
        cw[i, C_IT] = 0.0
        cw[i, C_DXP] = 0.0
        cw[i, C_DYP] = 0.0
        cw[i, C_ACT] = 1.0
        cw[i, C_FC] = 0.0


@jit(inline="always")
def _roll_transfer(i, s, cst, wcs, mode, wk, cw):
    """Roll degree of freedom, from the state alone: per axle the moment T on the tyres
    (K_s phi + C phi' rigid tyres; K_t phi_axle tyres in series; K_series phi in series
    without damping), the per-wheel load change -side T / t in R_DYN, the sum of T and the
    wheels' gyroscopic moments (roll: sum I_w omega r; yaw: -sum I_w omega phi')."""
    phi = s[i, S_PHI]
    phid = s[i, S_PHID]
    tsum = 0.0
    for ax in range(2):
        rm = cst[i, K_RM + ax]
        if rm == ROLL_RIGID:
            t_ax = cst[i, K_KS + ax] * phi + cst[i, K_C + ax] * phid
        elif rm == ROLL_SERIES_STATE:
            t_ax = cst[i, K_KT + ax] * s[i, S_PHIA + ax]
        else:
            kser = (cst[i, K_KS + ax] * cst[i, K_KT + ax]
                    / (cst[i, K_KS + ax] + cst[i, K_KT + ax]))
            t_ax = kser * phi
        tsum += t_ax
        for w in range(2 * ax, 2 * ax + 2):
            side = 1.0 if w % 2 == 0 else -1.0
            wk[i, R_DYN, w] = -side * t_ax / cst[i, K_TR + ax]
    cw[i, C_TSUM] = tsum
    spin = 0.0
    for ax in range(2):   # summed in left/right pairs (exact mirror symmetry)
        pair = 0.0
        for w in range(2 * ax, 2 * ax + 2):
            if mode == MODE_FREE:
                om = s[i, S_OM + w]
            else:   # free rolling at the static radius
                om = wk[i, R_VXW, w] / effective_rolling_radius(
                    wcs[i, w, W_R0], wcs[i, w, W_FZ0] / wcs[i, w, W_KZ])
            wk[i, R_GAMMA, w] = phi
            pair += wcs[i, w, W_IW] * om
        spin += pair
    cw[i, C_GYX] = spin * s[i, S_R]
    cw[i, C_GYZ] = -spin * phid


@jit(inline="always")
def _loads(s, cst, wcs, mode, wk, cw):
    """Loads at the loop's current (ax, ay) guess (quasi-static law plus the roll model's
    part), effective radii; steady longitudinal slips."""
    free = mode == MODE_FREE
    for i in range(s.shape[0]):
        if cw[i, C_ACT] == 0.0:
            continue
        axg = cw[i, C_AXG]
        ayg = cw[i, C_AYG]
        for w in range(4):
            fz = wcs[i, w, W_FZ0] + wcs[i, w, W_CAY] * ayg + wcs[i, w, W_CAX] * axg
            fz += wk[i, R_DYN, w]
            if fz < 0.0:
                fz = 0.0
            re = effective_rolling_radius(wcs[i, w, W_R0], fz / wcs[i, w, W_KZ])
            if free:
                kap = (s[i, S_OM + w] * re - wk[i, R_VXW, w]) / wk[i, R_DEN, w]
            else:
                kap = 0.0
            wk[i, R_FZ, w] = fz
            wk[i, R_RE, w] = re
            wk[i, R_KAPPA, w] = kap


@jit(inline="always")
def _transient_slips(s, cst, wcs, mode, wk, cw):
    """Tyre relaxation (as vehicle.contact): the tyre's deflections over its relaxation
    lengths, kappa' = u_x / sigma_k, tan alpha' = u_y / sigma_a, with u_x' = -(V_x - omega R_e)
    - |V_x| kappa' and u_y' = V_y - |V_x| tan alpha'; the carcass damping forces c_x u_x' and
    -c_y u_y' enter as slip through the tyre's slip and cornering stiffness at the static
    load, kappa_e = kappa' + c_x u_x' / C_kappa, tan alpha_e = tan alpha' + c_y u_y' / C_alpha,
    so the tyre evaluated at the effective slips bounds the transmitted force."""
    free = mode == MODE_FREE
    for i in range(s.shape[0]):
        if cw[i, C_ACT] == 0.0 or cst[i, K_RELAX] == 0.0:
            continue
        for w in range(4):
            vxw = wk[i, R_VXW, w]
            avx = abs(vxw)
            ta = s[i, S_UY + w] / wk[i, R_SIGA, w]
            duy = wk[i, R_VYW, w] - avx * ta
            wk[i, R_DUY, w] = duy
            wk[i, R_ALPHA, w] = math.atan(ta + wcs[i, w, W_CY] * duy / wcs[i, w, W_CALPHA])
            if free:
                kap = s[i, S_UX + w] / wk[i, R_SIGK, w]
                dux = -(vxw - s[i, S_OM + w] * wk[i, R_RE, w]) - avx * kap
                wk[i, R_DUX, w] = dux
                wk[i, R_KAPPA, w] = kap + wcs[i, w, W_CX] * dux / wcs[i, w, W_CKAPPA]
            else:
                wk[i, R_DUX, w] = 0.0


@jit(inline="always")
def _assemble(s, cst, wcs, mode, tol, maxit, wk, cw):
    """The distributed longitudinal force, the body-axis force and moment
    sums (6.28-6.31), the new (ax, ay) iterate, the loop's convergence test and its next
    (Aitken-extrapolated) guess. Returns the number of cases still iterating."""
    free = mode == MODE_FREE
    n_active = 0
    for i in range(cw.shape[0]):
        if cw[i, C_ACT] == 0.0:
            continue
        m = cst[i, K_M]
        cw[i, C_IT] += 1.0
        if mode == MODE_DISTRIBUTED:
            num = m * cw[i, C_AXFIX] + ((wk[i, R_FY, 0] * wk[i, R_SIN, 0]
                                         + wk[i, R_FY, 1] * wk[i, R_SIN, 1])
                                        + (wk[i, R_FY, 2] * wk[i, R_SIN, 2]
                                           + wk[i, R_FY, 3] * wk[i, R_SIN, 3]))
            col = W_DSPLIT if num >= 0.0 else W_BSPLIT
            dsum = ((wcs[i, 0, col] * wk[i, R_COS, 0] + wcs[i, 1, col] * wk[i, R_COS, 1])
                    + (wcs[i, 2, col] * wk[i, R_COS, 2] + wcs[i, 3, col] * wk[i, R_COS, 3]))
            f_tot = num / dsum
            for w in range(4):
                wk[i, R_FX, w] = wcs[i, w, col] * f_tot
            cw[i, C_FC] = f_tot
        fxs = 0.0
        fys = 0.0
        mzs = 0.0
        for ax_i in range(2):
            wl = 2 * ax_i
            wr = wl + 1
            fxl = wk[i, R_FX, wl] * wk[i, R_COS, wl] - wk[i, R_FY, wl] * wk[i, R_SIN, wl]
            fxr = wk[i, R_FX, wr] * wk[i, R_COS, wr] - wk[i, R_FY, wr] * wk[i, R_SIN, wr]
            fyl = wk[i, R_FX, wl] * wk[i, R_SIN, wl] + wk[i, R_FY, wl] * wk[i, R_COS, wl]
            fyr = wk[i, R_FX, wr] * wk[i, R_SIN, wr] + wk[i, R_FY, wr] * wk[i, R_COS, wr]
            fy_ax = fyl + fyr
            fxs += fxl + fxr
            fys += fy_ax
            mzs += (wcs[i, wl, W_X] * fy_ax
                    - (wcs[i, wl, W_Y] * fxl + wcs[i, wr, W_Y] * fxr)
                    + (wk[i, R_MZ, wl] + wk[i, R_MZ, wr]))
        if free:
            axn = fxs / m
        else:
            axn = cw[i, C_AXFIX]
            if mode == MODE_IMPLIED:
                cw[i, C_FC] = m * cw[i, C_AXFIX] - fxs
        if cst[i, K_ROLL] != 0.0:
            # the lateral acceleration a_G of G from m a_G - e phi'' = sum Fy and the roll
            # equation J phi'' = (e + D') a_G + e g phi + gyro - sum T (docs/planar_model.md)
            e = cst[i, K_E]
            jr = cst[i, K_J]
            p_roll = e * GRAVITY * s[i, S_PHI] + cw[i, C_GYX] - cw[i, C_TSUM]
            ayn = (fys + e * p_roll / jr) / (m - e * (e + cst[i, K_DP]) / jr)
        else:
            ayn = fys / m
        cw[i, C_AXN] = axn
        cw[i, C_AYN] = ayn
        cw[i, C_FXS] = fxs
        cw[i, C_FYS] = fys
        cw[i, C_MZS] = mzs
        dx = axn - cw[i, C_AXG]
        dy = ayn - cw[i, C_AYG]
        res = max(abs(dx), abs(dy))
        cw[i, C_RES] = res
        if res <= tol or cw[i, C_IT] >= maxit:
            cw[i, C_ACT] = 0.0
            continue
        n_active += 1
        # next guess: the new iterate, Aitken-extrapolated per component once the step
        # ratio (the contraction factor) can be estimated
        cw[i, C_AXG] = axn + _aitken(dx, cw[i, C_DXP])
        cw[i, C_AYG] = ayn + _aitken(dy, cw[i, C_DYP])
        cw[i, C_DXP] = dx
        cw[i, C_DYP] = dy
    return n_active


@jit(inline="always")
def _derivatives(stage, s, cst, wcs, mode, kk, wk, cw):
    """State derivatives of the stage (6.28-6.31 in G's axes, the path, wheel spins, tyre
    deflections, roll) into kk[:, stage]; loop statistics; the next stage's warm start."""
    free = mode == MODE_FREE
    for i in range(s.shape[0]):
        ds = kk[i, stage]
        vx = cw[i, C_VX]
        vy = s[i, S_VY]
        r = s[i, S_R]
        psi = s[i, S_PSI]
        axn = cw[i, C_AXN]
        ayn = cw[i, C_AYN]
        ds[S_VX] = axn + vy * r if free else 0.0
        ds[S_VY] = ayn - vx * r
        ds[S_R] = (cw[i, C_MZS] + cw[i, C_GYZ]) / cst[i, K_IZ]
        cp = math.cos(psi)
        sp = math.sin(psi)
        ds[S_X] = vx * cp - vy * sp
        ds[S_Y] = vx * sp + vy * cp
        ds[S_PSI] = r
        relax = cst[i, K_RELAX] != 0.0
        for w in range(4):
            if free:
                om = s[i, S_OM + w]
                wk[i, R_OMEGA, w] = om
                ds[S_OM + w] = (wk[i, R_TD, w] - wk[i, R_TB, w] * smooth_sign(om, OMEGA_EPS)
                                - wk[i, R_RE, w] * wk[i, R_FX, w]
                                + wk[i, R_MY, w]) / wcs[i, w, W_IW]
            else:
                wk[i, R_OMEGA, w] = wk[i, R_VXW, w] / wk[i, R_RE, w]
                ds[S_OM + w] = 0.0
            ds[S_UX + w] = wk[i, R_DUX, w] if relax else 0.0
            ds[S_UY + w] = wk[i, R_DUY, w] if relax else 0.0
        if cst[i, K_ROLL] != 0.0:
            e = cst[i, K_E]
            phi = s[i, S_PHI]
            phid = s[i, S_PHID]
            ds[S_PHI] = phid
            ds[S_PHID] = ((e + cst[i, K_DP]) * ayn + e * GRAVITY * phi + cw[i, C_GYX]
                          - cw[i, C_TSUM]) / cst[i, K_J]
            for ax in range(2):
                if cst[i, K_RM + ax] == ROLL_SERIES_STATE:
                    pa = s[i, S_PHIA + ax]
                    ds[S_PHIA + ax] = (cst[i, K_KS + ax] * (phi - pa) + cst[i, K_C + ax] * phid
                                       + cst[i, K_D + ax] * ayn
                                       - cst[i, K_KT + ax] * pa) / cst[i, K_C + ax]
                else:
                    ds[S_PHIA + ax] = 0.0
            cw[i, C_AY] = cw[i, C_FYS] / cst[i, K_M]
        else:
            cw[i, C_AY] = ayn
        it = cw[i, C_IT]
        cw[i, C_NEVAL] += it
        cw[i, C_NCALL] += 1.0
        if it > cw[i, C_MAXIT]:
            cw[i, C_MAXIT] = it
        if cw[i, C_RES] > cw[i, C_MAXRES]:
            cw[i, C_MAXRES] = cw[i, C_RES]
        cw[i, C_AXG] = axn
        cw[i, C_AYG] = ayn


@jit(inline="always")
def _stage_done(stage, k, every, s, cst, out, wk, cw):
    """After stage 1 of step k: the warm-start history and the recorded sample (state at
    the step time, stage-1 forces); after stage 3: its iterate for stage 4's warm start."""
    for i in range(s.shape[0]):
        if stage == 0:
            cw[i, C_A0X] = cw[i, C_A1X] if k > 0 else cw[i, C_AXN]
            cw[i, C_A0Y] = cw[i, C_A1Y] if k > 0 else cw[i, C_AYN]
            cw[i, C_A1X] = cw[i, C_AXN]
            cw[i, C_A1Y] = cw[i, C_AYN]
            if k % every == 0:
                o = out[i, k // every]
                o[0] = s[i, S_X]
                o[1] = s[i, S_Y]
                o[2] = s[i, S_PSI]
                o[3] = cw[i, C_VX]
                o[4] = s[i, S_VY]
                o[5] = cw[i, C_AXN]
                o[6] = cw[i, C_AY]
                o[7] = s[i, S_R]
                o[8] = math.atan2(s[i, S_VY], cw[i, C_VX])
                o[9] = cw[i, C_ST]
                o[10] = cw[i, C_FC]
                o[11] = cw[i, C_IT]
                o[12] = cw[i, C_RES]
                o[13] = s[i, S_PHI]
                o[14] = s[i, S_PHID]
                # the total CG sits -(e / m) phi to the side of G (0 without roll)
                off = cst[i, K_E] / cst[i, K_M] if cst[i, K_ROLL] != 0.0 else 0.0
                o[15] = math.atan2(s[i, S_VY] - off * s[i, S_PHID],
                                   cw[i, C_VX] + off * s[i, S_R] * s[i, S_PHI])
                c = NSC
                for q in range(10):  # WHEEL_QUANTITIES are rows R_STEER..R_TB in order
                    for w in range(4):
                        o[c] = wk[i, q, w]
                        c += 1
        elif stage == 2:
            cw[i, C_A3X] = cw[i, C_AXN]
            cw[i, C_A3Y] = cw[i, C_AYN]


@jit(inline="always")
def _advance(k, dt, s, cst, kk, u1, mode):
    """The RK4 update of step k (the states the case's options use); the prescribed speed is
    imposed, not integrated."""
    for i in range(s.shape[0]):
        for q in range(int(cst[i, K_NS])):
            s[i, q] = s[i, q] + dt / 6.0 * (kk[i, 0, q] + 2.0 * kk[i, 1, q] + 2.0 * kk[i, 2, q]
                                            + kk[i, 3, q])
        if mode != MODE_FREE:
            s[i, S_VX] = u1[i if u1.shape[0] > 1 else 0, 2 * k + 2]


@jit
def _integrate(tyre, cst, wcs, tps, steer, u1, u2, mode, s0, dt, n_steps, every, tol, maxit,
               out, stats):
    """Fixed-step RK4 of all cases in lockstep; every stage solves the (ax, ay) algebraic
    loop of the loads by fixed-point iteration (docs/planar_model.md). ``tyre``: a shipped
    kernel id (compiled) or a Tyre object (``_integrate.py_func``). Shapes: cst (n, NK),
    wcs (n, 4, NWC), tps (n, 2, p), steer/u1/u2 (1 or n, 2 n_steps + 1), s0 (n, NS),
    out (n, n_out, NCH), stats (n, 4)."""
    n = s0.shape[0]
    s = s0.copy()
    tmp = s0.copy()
    kk = np.zeros((n, 4, NS))
    wk = np.zeros((n, NR, 4))
    cw = np.zeros((n, NCW))
    relax = False
    for i in range(n):
        cw[i, C_LAST] = math.nan
        if cst[i, K_RELAX] != 0.0:
            relax = True
        for w in range(4):
            wk[i, R_COS, w] = 1.0
            wk[i, R_SIGK, w] = wcs[i, w, W_SIGK]
            wk[i, R_SIGA, w] = wcs[i, w, W_SIGA]
    for k in range(n_steps + 1):
        for stage in range(4):
            j = _stage_state(stage, k, dt, s, cst, kk, tmp, cw)
            _steer_stage(j, steer, cst, wcs, wk, cw)
            _kinematics(j, tmp, cst, wcs, u1, u2, mode, wk, cw)
            while True:
                _loads(tmp, cst, wcs, mode, wk, cw)
                if relax:
                    tyre_relaxation(tyre, tps, wcs, cst, cw, wk)
                    _transient_slips(tmp, cst, wcs, mode, wk, cw)
                tyre_forces(tyre, tps, wcs, cst, cw, wk)
                if _assemble(tmp, cst, wcs, mode, tol, maxit, wk, cw) == 0:
                    break
            _derivatives(stage, tmp, cst, wcs, mode, kk, wk, cw)
            _stage_done(stage, k, every, s, cst, out, wk, cw)
            if stage == 0 and k == n_steps:
                break
        if k == n_steps:
            break
        _advance(k, dt, s, cst, kk, u1, mode)
    for i in range(n):
        stats[i, 0] = cw[i, C_NEVAL]
        stats[i, 1] = cw[i, C_NCALL]
        stats[i, 2] = cw[i, C_MAXIT]
        stats[i, 3] = cw[i, C_MAXRES]


_integrate_python = getattr(_integrate, "py_func", _integrate)
