"""Steer, drive and brake: each car's command row (MjData.userdata) into its actuators' ctrl
and the spin joints' qfrc_applied (Ackermann split, torque and power limits, brake balance,
the brake dampers' dry friction and hold). Signs: vehicle.conventions.
"""
from __future__ import annotations

import math

from vehicle._jit import jit
from vehicle.formulas import road_wheel_angle
from vehicle.contact.layout import *  # noqa: F401,F403  (the table layout's names)


@jit
def _car_commands(t, dbuf, mbuf, iw, fw):
    """Steer, drive and brake of every car from its command row in MjData.userdata.

    A row (``CM_*``, NCM numbers per car) holds the driver's bicycle-equivalent road-wheel
    angle [rad], drive torque [N m] and brake torque [N m] at t0 and t1; the command at
    ``t`` is linear between them (held outside). ``mbuf`` is unused: the kernel writes no
    model array (the argument keeps step_kernel's call unchanged)."""
    ncar = iw[H_NCAR]
    cmd = iw[H_CMD]
    for c in range(ncar):
        cb = cmd + c * NCM
        t0 = dbuf[cb + CM_T0]
        t1 = dbuf[cb + CM_T1]
        s = 0.0
        if t1 > t0:
            s = (t - t0) / (t1 - t0)
            s = 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)
        steer = dbuf[cb + CM_STEER0] + s * (dbuf[cb + CM_STEER1] - dbuf[cb + CM_STEER0])
        drive = dbuf[cb + CM_DRIVE0] + s * (dbuf[cb + CM_DRIVE1] - dbuf[cb + CM_DRIVE0])
        brake = dbuf[cb + CM_BRAKE0] + s * (dbuf[cb + CM_BRAKE1] - dbuf[cb + CM_BRAKE0])
        _actuate(c, steer, drive, brake, dbuf, iw, fw)


@jit
def _actuate(c, steer, drive, brake, dbuf, iw, fw):
    """Car ``c``'s commands into its actuators' MjData.ctrl (the one way a command reaches
    MuJoCo; a compiled driver computing (steer, drive, brake) calls this too).

    steer: the bicycle-equivalent road-wheel angle [rad], clipped to the car's maximum and
    split onto the front wheels (Ackermann), each wheel's angle through its corner's steer
    map into its steer actuator's ctrl (vehicle.build: the steer hinge's servo target, a
    linkage tie rod's length change). drive: torque [N m], limited by max torque and by
    max power at the mean driven-wheel speed, split by the drive layout onto the wheels'
    spin joints (MjData.qfrc_applied: a torque between wheel and upright).
    brake: torque [N m] >= 0, split by the brake balance onto the wheels (the output
    column O_BRAKE; :func:`_brakes` turns it into the brake dampers' ctrl once the tyre
    forces are known)."""
    nw = iw[H_NW]
    cp = iw[H_CAR]
    wp = iw[H_WP]
    out = iw[H_OUT]
    nout = iw[H_NOUT]
    qvel = iw[H_QVEL]
    ctrl = iw[H_CTRL]
    kb = cp + c * NCP
    smax = fw[kb + CP_MAX_STEER]
    steer = smax if steer > smax else (-smax if steer < -smax else steer)
    tmax = fw[kb + CP_MAX_TORQUE]
    drive = tmax if drive > tmax else (-tmax if drive < -tmax else drive)
    if brake < 0.0:
        brake = 0.0
    # power limit on the mean driven-wheel speed
    omega = 0.0
    for w in range(nw):
        if iw[HEADER + w * NWI + WI_CAR] == c:
            omega += fw[wp + w * NWP + WP_DRIVE_SPLIT] * dbuf[qvel + iw[HEADER + w * NWI + WI_SPIN_DOF]]
    if abs(drive * omega) > fw[kb + CP_MAX_POWER]:
        drive = math.copysign(fw[kb + CP_MAX_POWER] / abs(omega), drive)
    # Ackermann split of the bicycle-equivalent angle
    L = fw[kb + CP_WHEELBASE]
    half_t = 0.5 * fw[kb + CP_TRACK_F]
    ack = fw[kb + CP_ACKERMANN]
    for w in range(nw):
        row = HEADER + w * NWI
        if iw[row + WI_CAR] != c:
            continue
        act = iw[row + WI_STEER]
        delta = 0.0
        if act >= 0:
            delta = road_wheel_angle(steer, L, half_t, iw[row + WI_SIDE], ack)
            # the steer actuator's target: c1 delta + ... + c5 delta^5 (the hinge's angle;
            # a linkage tie rod's length change)
            pw = wp + w * NWP + WP_STEER_C1
            dbuf[ctrl + act] = delta * (fw[pw] + delta * (fw[pw + 1] + delta * (
                fw[pw + 2] + delta * (fw[pw + 3] + delta * fw[pw + 4]))))
        tq = drive * fw[wp + w * NWP + WP_DRIVE_SPLIT]
        # the drive torque between wheel and upright: the spin joint's generalized force
        dbuf[iw[H_QFRC] + iw[row + WI_SPIN_DOF]] = tq
        tb = brake * fw[wp + w * NWP + WP_BRAKE_SPLIT]
        o = out + w * nout
        fw[o + O_STEER] = delta
        fw[o + O_DRIVE] = tq
        fw[o + O_BRAKE] = tb


@jit
def _brakes(dbuf, iw, fw):
    """Each wheel's brake: its damper's ctrl (force -ctrl * omega, omega the wheel's spin
    against the upright, velocity-implicit in MuJoCo's implicitfast) from its brake torque T
    (O_BRAKE), once the tyre's torque on the wheel is known.

    Over the coming step the wheel would spin, without the brake, at omega_0 = omega +
    (h / I) (tau_tyre + tau_drive) (I its spin inertia, tau_tyre the applied tyre wrench
    about the spin axis), and with dry friction T at |omega_1| = |omega_0| - (h / I) T. While
    that stays above BRAKE_HOLD_SPEED the damper gets ctrl = T / |omega_1|: the torque at the
    step's end velocity is T, dry friction, also while the wheel decelerates fast (a
    lock-up); when friction would stop the wheel within the step, ctrl = T /
    BRAKE_HOLD_SPEED: a stiff viscous hold, which stops it without chatter at any gain."""
    qvel = iw[H_QVEL]
    ctrl = iw[H_CTRL]
    for w in range(iw[H_NW]):
        row = HEADER + w * NWI
        act = iw[row + WI_BRAKE]
        if act < 0:
            continue
        o = iw[H_OUT] + w * iw[H_NOUT]
        tb = fw[o + O_BRAKE]
        if tb <= 0.0:
            dbuf[ctrl + act] = 0.0
            continue
        xm = iw[H_XMAT] + 9 * iw[row + WI_UPRIGHT]
        f = iw[H_XFRC] + 6 * iw[row + WI_WHEEL]
        torque = (dbuf[f + 3] * dbuf[xm + 1] + dbuf[f + 4] * dbuf[xm + 4]
                  + dbuf[f + 5] * dbuf[xm + 7] + fw[o + O_DRIVE])
        h_i = fw[iw[H_WP] + w * NWP + WP_H_OVER_I]
        left = abs(dbuf[qvel + iw[row + WI_SPIN_DOF]] + h_i * torque) - h_i * tb
        dbuf[ctrl + act] = tb / (left if left > BRAKE_HOLD_SPEED else BRAKE_HOLD_SPEED)
