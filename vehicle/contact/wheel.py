"""One wheel per call: its kinematics, load, slips and damping as slip (``_wheel_kinematics``,
vehicle.contact items 2-6) and its force and moments on the wheel body (``_apply``); the
damping constants' formulas (``carcass_damping``, ``low_speed_damping_for``).
"""
from __future__ import annotations

import math

from vehicle._jit import jit
from vehicle.formulas import effective_rolling_radius
from vehicle.contact.layout import *  # noqa: F401,F403  (the table layout's names)
from vehicle.contact.road_lookup import enveloping_contact, road_height
from vehicle.tyres.dispatch import _relaxation, _tyre


@jit
def _wheel_kinematics(w, dbuf, iw, fw):
    """Steps 1-5 of the module docstring for wheel ``w``; results go to its output row."""
    row = HEADER + w * NWI
    wp = iw[H_WP] + w * NWP
    o = iw[H_OUT] + w * iw[H_NOUT]
    b = iw[row + WI_UPRIGHT]
    xp = iw[H_XPOS] + 3 * b
    xm = iw[H_XMAT] + 9 * b
    cx = dbuf[xp]
    cy = dbuf[xp + 1]
    cz = dbuf[xp + 2]
    # spin axis: the upright's y axis in world coordinates (column 1 of xmat)
    ax = dbuf[xm + 1]
    ay = dbuf[xm + 4]
    az = dbuf[xm + 7]
    # the wheel's actual steer: the spin axis in the car body's frame (R^T a), its heading
    # about the body's z axis (positive left, vehicle.conventions)
    xr = iw[H_XMAT] + 9 * iw[row + WI_ROOT]
    fw[o + O_STEER_ACTUAL] = math.atan2(
        -(dbuf[xr] * ax + dbuf[xr + 3] * ay + dbuf[xr + 6] * az),
        dbuf[xr + 1] * ax + dbuf[xr + 4] * ay + dbuf[xr + 7] * az)
    h, nx, ny, nz = road_height(fw, iw[H_ROAD], cx, cy)
    an = ax * nx + ay * ny + az * nz
    ux = nx - an * ax
    uy = ny - an * ay
    uz = nz - an * az
    ul = math.sqrt(ux * ux + uy * uy + uz * uz)
    ux /= ul
    uy /= ul
    uz /= ul
    dist = (cz - h) * nz
    r0 = fw[wp + WP_R0]
    defl = r0 * ul - dist
    s = dist / ul
    px = cx - s * ux
    py = cy - s * uy
    pz = cz - s * uz
    npts = int(fw[wp + WP_NPTS])
    if npts > 1:  # enveloping: the road under the whole lower arc, not one point
        defl, nx, ny, nz, px, py, pz = enveloping_contact(
            fw, iw[H_ROAD], cx, cy, cz, ax, ay, az, r0, npts, fw[wp + WP_THMAX],
            fw[wp + WP_KR], fw[wp + WP_KZ])
    # ISO-W axes
    xwx = ay * nz - az * ny
    xwy = az * nx - ax * nz
    xwz = ax * ny - ay * nx
    xl = math.sqrt(xwx * xwx + xwy * xwy + xwz * xwz)
    xwx /= xl
    xwy /= xl
    xwz /= xl
    ywx = ny * xwz - nz * xwy
    ywy = nz * xwx - nx * xwz
    ywz = nx * xwy - ny * xwx
    # velocities: cvel = [omega, v at subtree_com of the root]
    cv = iw[H_CVEL] + 6 * b
    sc = iw[H_SCOM] + 3 * iw[row + WI_ROOT]
    wx = dbuf[cv]
    wy = dbuf[cv + 1]
    wz = dbuf[cv + 2]
    rx = px - dbuf[sc]
    ry = py - dbuf[sc + 1]
    rz = pz - dbuf[sc + 2]
    vpx = dbuf[cv + 3] + wy * rz - wz * ry
    vpy = dbuf[cv + 4] + wz * rx - wx * rz
    vpz = dbuf[cv + 5] + wx * ry - wy * rx
    rx = cx - dbuf[sc]
    ry = cy - dbuf[sc + 1]
    rz = cz - dbuf[sc + 2]
    vcx = dbuf[cv + 3] + wy * rz - wz * ry
    vcy = dbuf[cv + 4] + wz * rx - wx * rz
    vcz = dbuf[cv + 5] + wx * ry - wy * rx
    vx = vpx * xwx + vpy * xwy + vpz * xwz
    vy = vpx * ywx + vpy * ywy + vpz * ywz
    omega = dbuf[iw[H_QVEL] + iw[row + WI_SPIN_DOF]] + wx * ax + wy * ay + wz * az
    # normal load
    fz = 0.0
    if defl > 0.0:
        ddefl = -(vcx * nx + vcy * ny + vcz * nz)
        fz = fw[wp + WP_KZ] * defl + fw[wp + WP_CZ] * ddefl
        if fz < 0.0:
            fz = 0.0
    re = effective_rolling_radius(r0, defl)
    vsx = vx - omega * re
    vlow = fw[wp + WP_VLOW]
    avx = abs(vx)
    model = iw[row + WI_MODEL]
    if fw[wp + WP_TRANSIENT] > 0.5:
        tp = iw[H_TP] + w * iw[H_NTP]
        sk, sa = _relaxation(model, fw[tp:tp + iw[H_NTP]], fz, fw[wp + WP_SIGK],
                             fw[wp + WP_SIGA])
        act = iw[H_ACT] + iw[row + WI_ACT]
        u_x = dbuf[act]
        u_y = dbuf[act + 1]
        kappa = u_x / sk
        ta = u_y / sa
        dux = -vsx - avx * kappa
        duy = vy - avx * ta
        # bounds on the deflections: wide at speed; at standstill no more than the carcass
        # deflection at which the linear spring reaches the friction force (a sliding patch
        # cannot store more), blended over the low-speed range
        wgt = avx / vlow if avx < vlow else 1.0
        bk = fw[wp + WP_KLIN] * fz
        bk = bk + (SLIP_BOUND - bk) * wgt
        ba = fw[wp + WP_ALIN] * fz
        ba = ba + (SLIP_BOUND - ba) * wgt
        if kappa > bk:
            dux = (bk - kappa) * sk / CLIP_TIME if dux > 0.0 or kappa > bk * 1.0001 else dux
        elif kappa < -bk:
            dux = (-bk - kappa) * sk / CLIP_TIME if dux < 0.0 or kappa < -bk * 1.0001 else dux
        if ta > ba:
            duy = (ba - ta) * sa / CLIP_TIME if duy > 0.0 or ta > ba * 1.0001 else duy
        elif ta < -ba:
            duy = (-ba - ta) * sa / CLIP_TIME if duy < 0.0 or ta < -ba * 1.0001 else duy
        dbuf[iw[H_CTRL] + iw[row + WI_CTRL_X]] = dux
        dbuf[iw[H_CTRL] + iw[row + WI_CTRL_Y]] = duy
        fw[o + O_DUX] = dux
        fw[o + O_DUY] = duy
        # carcass damping (Kelvin-Voigt) of the deflection springs, each with its spring's
        # sign: Fx grows with u_x, Fy falls with u_y (ISO-W)
        dfx = fw[wp + WP_CX] * dux
        dfy = -fw[wp + WP_CY] * duy
    else:
        fw[o + O_DUX] = 0.0
        fw[o + O_DUY] = 0.0
        den = avx if avx > vlow else vlow
        kappa = -vsx / den
        ta = vy / den
        dfx = 0.0
        dfy = 0.0
    if avx < vlow:  # the standstill damping on the slip velocities fades in
        c = fw[wp + WP_CLOW] * 0.5 * (1.0 + math.cos(math.pi * avx / vlow))
        dfx -= c * vsx
        dfy -= c * vy
    # the damping forces enter as slip through the linear stiffnesses at the static load,
    # so the tyre model gives the transmitted force and its own friction bound holds for
    # the sum (module docstring, "Friction bound")
    kappa += dfx / fw[wp + WP_CKAPPA]
    alpha = math.atan(ta - dfy / fw[wp + WP_CALPHA])
    gamma = math.asin(max(-1.0, min(1.0, ax * nx + ay * ny + az * nz)))
    fw[o + O_FZ] = fz
    fw[o + O_KAPPA] = kappa
    fw[o + O_ALPHA] = alpha
    fw[o + O_GAMMA] = gamma
    fw[o + O_VX] = vx
    fw[o + O_VY] = vy
    fw[o + O_OMEGA] = omega
    fw[o + O_PX] = px
    fw[o + O_PY] = py
    fw[o + O_PZ] = pz
    fw[o + O_DEFL] = defl
    fw[o + O_NX] = nx
    fw[o + O_NY] = ny
    fw[o + O_NZ] = nz
    # keep the ISO-W x axis (for _apply) in the world-force slots until they are overwritten
    fw[o + O_FWX] = xwx
    fw[o + O_FWY] = xwy
    fw[o + O_FWZ] = xwz


@jit
def _apply(w, dbuf, iw, fw):
    """Step 6: force and moments on the wheel body at P."""
    row = HEADER + w * NWI
    o = iw[H_OUT] + w * iw[H_NOUT]
    fz = fw[o + O_FZ]
    fx = fw[o + O_FX]
    fy = fw[o + O_FY]
    mz = fw[o + O_MZ]
    my = fw[o + O_MY]
    nx = fw[o + O_NX]
    ny = fw[o + O_NY]
    nz = fw[o + O_NZ]
    xwx = fw[o + O_FWX]
    xwy = fw[o + O_FWY]
    xwz = fw[o + O_FWZ]
    ywx = ny * xwz - nz * xwy
    ywy = nz * xwx - nx * xwz
    ywz = nx * xwy - ny * xwx
    fwx = fx * xwx + fy * ywx + fz * nx
    fwy = fx * xwy + fy * ywy + fz * ny
    fwz = fx * xwz + fy * ywz + fz * nz
    fw[o + O_FWX] = fwx
    fw[o + O_FWY] = fwy
    fw[o + O_FWZ] = fwz
    wb = iw[row + WI_WHEEL]
    ip = iw[H_XIPOS] + 3 * wb
    rx = fw[o + O_PX] - dbuf[ip]
    ry = fw[o + O_PY] - dbuf[ip + 1]
    rz = fw[o + O_PZ] - dbuf[ip + 2]
    f = iw[H_XFRC] + 6 * wb
    dbuf[f] = fwx
    dbuf[f + 1] = fwy
    dbuf[f + 2] = fwz
    dbuf[f + 3] = ry * fwz - rz * fwy + mz * nx + my * ywx
    dbuf[f + 4] = rz * fwx - rx * fwz + mz * ny + my * ywy
    dbuf[f + 5] = rx * fwy - ry * fwx + mz * nz + my * ywz


def low_speed_damping_for(c_low: float, spin_inertia: float, radius: float,
                          timestep: float) -> float:
    """The low-speed damping [N s/m] used at ``timestep``: it acts on a free wheel's spin
    explicitly, so its rate R^2 c / I is kept below 0.8 / dt (stable at that timestep)."""
    return min(c_low, 0.8 * spin_inertia / (radius ** 2 * timestep))


def carcass_damping(slip_stiffness: float, relaxation_length: float, mass: float,
                    zeta: float) -> float:
    """Damping [N s/m] of a slip-deflection spring C / sigma for damping ratio ``zeta``
    against ``mass`` [kg] (the wheel's I/R^2 longitudinally, the corner's share of the car
    laterally); see the module docstring."""
    return 2.0 * zeta * math.sqrt(slip_stiffness / relaxation_length * mass)
