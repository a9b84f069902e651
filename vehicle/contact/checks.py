"""The plausibility checks (vehicle.contact, "Plausibility"): the first implausible value goes
into the diagnostic block (``DG_*``), which vehicle.simulate turns into SimulationDiverged.
"""
from __future__ import annotations

import math

from vehicle._jit import jit
from vehicle.contact.layout import *  # noqa: F401,F403  (the table layout's names)


@jit
def _flag(t, iw, fw, quantity, index, value, limit):
    """Record the first implausible value (time, quantity, wheel or joint index, value)."""
    g = iw[H_DIAG]
    if fw[g + DG_FLAG] == 0.0:
        fw[g + DG_FLAG] = 1.0
        fw[g + DG_TIME] = t
        fw[g + DG_QUANTITY] = quantity
        fw[g + DG_INDEX] = index
        fw[g + DG_VALUE] = value
        fw[g + DG_LIMIT] = limit


@jit
def _check_joints(t, dbuf, iw, fw):
    """Every joint's rate against QVEL_LIMIT (NaN fails every comparison: caught too)."""
    qv = iw[H_QVEL]
    lim = iw[H_DOFLIM]
    for i in range(iw[H_NV]):
        v = dbuf[qv + i]
        if not abs(v) <= fw[lim + i]:
            _flag(t, iw, fw, Q_JOINT_RATE, i, v, fw[lim + i])


@jit
def _check_wheel(t, w, dbuf, iw, fw):
    """The plausibility bounds of one wheel and its car body (module docstring)."""
    row = HEADER + w * NWI
    wp = iw[H_WP] + w * NWP
    o = iw[H_OUT] + w * iw[H_NOUT]
    r0 = fw[wp + WP_R0]
    defl = fw[o + O_DEFL]
    if not defl < r0:
        _flag(t, iw, fw, Q_DEFLECTION, w, defl, r0)
    qa = iw[row + WI_TRAVEL_QPOS]
    if qa >= 0:
        travel = dbuf[qa] * fw[wp + WP_TRAVEL_SCALE]
        if not travel <= fw[wp + WP_TRAVEL_HI]:
            _flag(t, iw, fw, Q_TRAVEL, w, travel, fw[wp + WP_TRAVEL_HI])
        elif not travel >= fw[wp + WP_TRAVEL_LO]:
            _flag(t, iw, fw, Q_TRAVEL, w, travel, fw[wp + WP_TRAVEL_LO])
    # a wheel's spin energy comes from the car's motion (at most SPEED_LIMIT at the tread)
    # and from the drive (at most max_power for the time since the start)
    spin = abs(fw[o + O_OMEGA])
    inertia = fw[wp + WP_SPIN_INERTIA]
    if inertia > 0.0:
        pmax = fw[iw[H_CAR] + iw[row + WI_CAR] * NCP + CP_MAX_POWER]
        bound = math.sqrt((SPEED_LIMIT / r0) ** 2 + 2.0 * pmax * (t if t > 0.0 else 0.0)
                          / inertia)
        if not spin <= bound:
            _flag(t, iw, fw, Q_WHEEL_SPIN, w, spin, bound)
    cv = iw[H_CVEL] + 6 * iw[row + WI_ROOT]
    rate = math.sqrt(dbuf[cv] ** 2 + dbuf[cv + 1] ** 2 + dbuf[cv + 2] ** 2)
    if not rate <= BODY_RATE_LIMIT:
        _flag(t, iw, fw, Q_BODY_RATE, w, rate, BODY_RATE_LIMIT)
    speed = math.sqrt(dbuf[cv + 3] ** 2 + dbuf[cv + 4] ** 2 + dbuf[cv + 5] ** 2)
    if not speed <= SPEED_LIMIT:
        _flag(t, iw, fw, Q_BODY_SPEED, w, speed, SPEED_LIMIT)


@jit
def _check_forces(t, w, iw, fw):
    o = iw[H_OUT] + w * iw[H_NOUT]
    f = abs(fw[o + O_FX]) + abs(fw[o + O_FY]) + abs(fw[o + O_MZ]) + abs(fw[o + O_MY])
    if not f < 1e300:
        _flag(t, iw, fw, Q_TYRE_FORCE, w, f, 1e300)
