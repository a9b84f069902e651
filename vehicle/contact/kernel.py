"""The step kernel: commands, every wheel, brakes and the per-car outputs in one compiled call;
at a due sample of a compiled run, the record row and the drivers' next commands
(:func:`record_sample`, vehicle.contact.run).
"""
from __future__ import annotations

import math

from vehicle._jit import jit
from vehicle.conventions import GRAVITY
from vehicle.driver_kernel import NSTATE as NSTATE_DRIVER, driver_command
from vehicle.contact.layout import *  # noqa: F401,F403  (the table layout's names)
from vehicle.contact.checks import _check_forces, _check_joints, _check_wheel
from vehicle.contact.commands import _brakes, _car_commands
from vehicle.tyres.dispatch import _tyre
from vehicle.contact.wheel import _apply, _wheel_kinematics


@jit
def step_kernel(t, dbuf, mbuf, iw, fw, mode):
    """One evaluation for all wheels; ``mode`` MODE_FULL, MODE_KINEMATICS or MODE_APPLY."""
    nw = iw[H_NW]
    ntp = iw[H_NTP]
    mu = fw[iw[H_ROAD] + RD_FRICTION]
    if mode != MODE_APPLY:
        _car_commands(t, dbuf, mbuf, iw, fw)
        _check_joints(t, dbuf, iw, fw)
    for w in range(nw):
        o = iw[H_OUT] + w * iw[H_NOUT]
        if mode == MODE_APPLY:
            _check_forces(t, w, iw, fw)
            _apply(w, dbuf, iw, fw)
            continue
        _wheel_kinematics(w, dbuf, iw, fw)
        _check_wheel(t, w, dbuf, iw, fw)
        if mode == MODE_KINEMATICS:
            continue
        tp = iw[H_TP] + w * ntp
        fx, fy, mz, my = _tyre(iw[HEADER + w * NWI + WI_MODEL], fw[tp:tp + ntp], fw[o + O_FZ],
                               fw[o + O_KAPPA], fw[o + O_ALPHA], fw[o + O_GAMMA],
                               fw[o + O_VX], mu)
        fw[o + O_FX] = fx
        fw[o + O_FY] = fy
        fw[o + O_MZ] = mz
        fw[o + O_MY] = my
        _check_forces(t, w, iw, fw)
        _apply(w, dbuf, iw, fw)
    if mode != MODE_KINEMATICS:
        _brakes(dbuf, iw, fw)
        _car_outputs(iw, fw)
        if mbuf[RB_ACTIVE] != 0.0 and t >= mbuf[RB_DUE]:
            record_sample(t, dbuf, mbuf, iw, fw)


@jit
def _car_outputs(iw, fw):
    """Per car: the wheels' summed My and mean deflection (the CO_ columns)."""
    co = iw[H_COUT]
    for c in range(iw[H_NCAR]):
        fw[co + c * NCOUT + CO_MY] = 0.0
        fw[co + c * NCOUT + CO_DEFL] = 0.0
    for w in range(iw[H_NW]):
        o = iw[H_OUT] + w * iw[H_NOUT]
        c = iw[HEADER + w * NWI + WI_CAR]
        fw[co + c * NCOUT + CO_MY] += fw[o + O_MY]
        fw[co + c * NCOUT + CO_DEFL] += fw[o + O_DEFL] / WHEELS_PER_CAR


@jit
def record_sample(t, dbuf, mbuf, iw, fw):
    """The due sample of a compiled run (vehicle.contact.run), at the end of the step's kernel
    call, exactly where Simulation.run's Python loop records after ``mj_step1``: the record row
    (time; per car the command in force, CG position and velocity; the wheels' outputs; qpos,
    qvel, act), then each car's observation (as Simulation.observations computes it) and its
    driver's command for the next sample (vehicle.driver_kernel.driver_command), written into
    the car's command row as the Python loop writes it. ``subtree_linvel`` must be current
    (the callback calls ``mj_subtreeVel`` before a due sample). A flagged implausible state
    stops the recording (vehicle.simulate raises)."""
    if fw[iw[H_DIAG] + DG_FLAG] != 0.0:
        mbuf[RB_ACTIVE] = 0.0
        return
    s = int(mbuf[RB_NEXT])
    n = int(mbuf[RB_N])
    ncar = iw[H_NCAR]
    nw = iw[H_NW]
    nq = int(mbuf[RB_NQ])
    nv = iw[H_NV]
    na = int(mbuf[RB_NA])
    out_dt = mbuf[RB_OUT_DT]
    r = int(mbuf[RB_REC]) + s * int(mbuf[RB_ROW])
    mbuf[r] = t
    cmd = iw[H_CMD]
    scom = iw[H_SCOM]
    slv = iw[H_SLINVEL]
    k = r + 1
    for c in range(ncar):
        cb = cmd + c * NCM
        root = int(mbuf[int(mbuf[RB_CARS]) + c * NRC + RC_ROOT])
        mbuf[k] = dbuf[cb + CM_STEER1]
        mbuf[k + 1] = dbuf[cb + CM_DRIVE1]
        mbuf[k + 2] = dbuf[cb + CM_BRAKE1]
        for j in range(3):
            mbuf[k + 3 + j] = dbuf[scom + 3 * root + j]
            mbuf[k + 6 + j] = dbuf[slv + 3 * root + j]
        k += REC_CAR
    o = iw[H_OUT]
    for j in range(nw * iw[H_NOUT]):
        mbuf[k + j] = fw[o + j]
    k += nw * iw[H_NOUT]
    qp = iw[H_QPOS]
    for j in range(nq):
        mbuf[k + j] = dbuf[qp + j]
    k += nq
    qv = iw[H_QVEL]
    for j in range(nv):
        mbuf[k + j] = dbuf[qv + j]
    k += nv
    ac = iw[H_ACT]
    for j in range(na):
        mbuf[k + j] = dbuf[ac + j]
    if s + 1 >= n:
        mbuf[RB_NEXT] = n
        mbuf[RB_ACTIVE] = 0.0
        return
    t_next = t + out_dt
    co = iw[H_COUT]
    for c in range(ncar):
        rc = int(mbuf[RB_CARS]) + c * NRC
        ch = int(mbuf[rc + RC_CHASSIS])
        root = int(mbuf[rc + RC_ROOT])
        q = iw[H_XQUAT] + 4 * ch
        q0 = dbuf[q]
        q1 = dbuf[q + 1]
        q2 = dbuf[q + 2]
        q3 = dbuf[q + 3]
        yaw = math.atan2(2 * (q0 * q3 + q1 * q2), 1 - 2 * (q2 ** 2 + q3 ** 2))
        v0 = dbuf[slv + 3 * root]
        v1 = dbuf[slv + 3 * root + 1]
        cy = math.cos(yaw)
        sy = math.sin(yaw)
        px = dbuf[iw[H_XPOS] + 3 * ch]
        py = dbuf[iw[H_XPOS] + 3 * ch + 1]
        my = fw[co + c * NCOUT + CO_MY]
        defl = fw[co + c * NCOUT + CO_DEFL]
        load = -my + mbuf[rc + RC_MASS] * GRAVITY * dbuf[iw[H_XMAT] + 9 * ch + 6] * (
            mbuf[rc + RC_RADIUS] - defl)
        tb = int(mbuf[rc + RC_TAB])
        sb = int(mbuf[rc + RC_STATE])
        steer, drive, brake = driver_command(
            mbuf[tb:tb + int(mbuf[rc + RC_TAB_N])], mbuf[sb:sb + NSTATE_DRIVER], t_next, t, px,
            py, yaw, cy * v0 + sy * v1, -sy * v0 + cy * v1, dbuf[iw[H_CVEL] + 6 * ch + 2], load)
        cb = cmd + c * NCM
        dbuf[cb + CM_T0] = t
        dbuf[cb + CM_T1] = t_next
        dbuf[cb + CM_STEER0] = dbuf[cb + CM_STEER1]
        dbuf[cb + CM_DRIVE0] = dbuf[cb + CM_DRIVE1]
        dbuf[cb + CM_BRAKE0] = dbuf[cb + CM_BRAKE1]
        dbuf[cb + CM_STEER1] = steer
        dbuf[cb + CM_DRIVE1] = drive
        dbuf[cb + CM_BRAKE1] = brake
    mbuf[RB_NEXT] = s + 1
    mbuf[RB_DUE] = mbuf[RB_T_START] + (s + 1) * out_dt - mbuf[RB_TOL]
