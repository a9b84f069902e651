"""The tyre contact pipeline: one compiled call per MuJoCo step for every wheel of every car.

Signs and frames: vehicle.conventions (ISO-W per wheel; kappa > 0 driving; Fy ~ -C alpha).

What happens per wheel and step (``_wheel_kinematics`` and ``_apply``):

1. Road: height and normal under the wheel centre from the road's heightfield patches (the
   heights are read from the compiled MjModel's ``hfield_data``), bilinear between nodes, on
   top of the base plane (grade).
2. Geometry: spin axis ``a`` (upright y axis), ``u`` the projection of the road normal ``n``
   on the wheel plane; centre-to-road distance ``dist``; radial deflection
   ``delta = R0 |u| - dist``; contact point ``P = c - (dist/|u|) u_hat`` (ISO-W origin);
   camber ``gamma = asin(a . n)``; ``x_W = a x n / |a x n|``, ``y_W = n x x_W``.
   With ``tyre.contact_points = N > 1`` the enveloping contact (``enveloping_contact``: N
   radial springs on the lower arc, each shortened to where its ray first meets the road)
   gives the deflection, the force direction n and P instead. Where each contact model is
   valid (obstacle height and length against R and the patch): vehicle.enveloping.
3. Normal load: ``Fz = kz delta + cz d(delta)/dt`` for delta > 0, clipped at 0 (never pulls;
   the wheel may leave the road).
4. Velocities from the upright's spatial velocity (MuJoCo ``cvel``): ``V_x, V_y`` of the
   contact point in ISO-W, the wheel's absolute spin ``Omega`` (joint rate + upright rate
   about ``a``), slip velocity ``V_sx = V_x - Omega R_e`` with ``R_e = R0 - delta / 3``.
5. Slips. Transient (default, and the low-speed formulation): two deflection states per
   wheel, ``u_x, u_y`` [m], kept as MuJoCo actuator activations (integrator dynamics whose
   ctrl this kernel writes, so they are part of the MuJoCo state):
       du_x/dt = -V_sx - |V_x| u_x / sigma_kappa,   kappa' = u_x / sigma_kappa
       du_y/dt =  V_y  - |V_x| u_y / sigma_alpha,   alpha' = atan(u_y / sigma_alpha)
   (Pacejka, Tire and Vehicle Dynamics, sec. 7.2). At speed they converge to the steady
   slips with time constant sigma/|V_x|; at standstill they become springs of stiffness
   C/sigma, so a braked car holds on a slope without creeping. |kappa'| and |tan alpha'| are
   bounded by 1.5 at speed; towards standstill the bound shrinks (linearly in |V_x| below
   ``low_speed``) to the deflection at which the linear carcass spring reaches the peak
   friction force, mu_peak Fz / C (a sliding patch cannot store more), so a wheel that
   locked while braking does not push the stopped car back with a stored slip of -1; a
   state outside its bound is pulled back with a 10 ms time constant. The carcass is damped
   (Kelvin-Voigt): damping forces ``c_x u_x'`` on Fx and ``-c_y u_y'`` on Fy (each with its
   spring's sign), with c set for a damping ratio ``tyre.carcass_damping_ratio`` of the
   deflection spring C/sigma against the wheel's spin inertia (longitudinal) and the
   corner's share of the car mass (lateral). Without it the wheel-spin / deflection mode
   (about 20 Hz) is undamped by anything but |V_x|/sigma, and MuJoCo's explicit update of
   the states makes it grow below |V_x| = R^2 C dt / I (5.5 m/s for the sedan at 1 ms); a
   ratio of 0.3 keeps it damped at any speed for timesteps up to about 4 ms. Below
   ``low_speed`` a damping force ``-c_low w(|V_x|) V_s`` with
   w = (1 + cos(pi |V_x| / low_speed)) / 2 is added so that the standstill springs do not
   ring. Steady (``transient = false``): kappa = -V_sx / max(|V_x|, low_speed),
   tan alpha = V_y / max(|V_x|, low_speed) (plus the low-speed damping); usable at speed only.
6. The damping forces enter the tyre as slip (next section): the tyre model, evaluated at
   the effective slips, gives Fx, Fy, Mz, My in ISO-W -- the transmitted force; F and the
   moments are applied to the wheel body at P through ``xfrc_applied`` (which this pipeline
   owns for wheel bodies). The recorded ``kappa`` and ``alpha`` are the effective slips, so
   a wheel's recorded forces are exactly its tyre model's steady forces at its recorded
   load, slips and camber.

Friction bound
--------------
A patch cannot transmit more than friction allows, damping included. Each damping force D
(carcass and low-speed) is turned into slip through the linear stiffnesses C_kappa, C_alpha
of the tyre at the corner's static load: kappa_e = kappa' + D_x / C_kappa,
tan alpha_e = tan alpha' - D_y / C_alpha, and the tyre model gives the force at
(Fz, kappa_e, alpha_e, gamma, mu). In the linear range this is exactly F' + D (the
Kelvin-Voigt carcass); towards the limit the damping's share shrinks with the slope of the
force curve and vanishes where the patch slides, so |F| never leaves the model's own
friction envelope B(Fz, gamma, mu) = max over (kappa, alpha) of |F|. A sliding patch stores
no more deflection: at speed the state is a slip memory (|kappa'|, |tan alpha'| <= 1.5), and
below ``low_speed`` its bound shrinks to the friction deflection mu_peak Fz / C (item 5).
Per tyre model:
* linear: none. The linear tyre has no friction limit and ignores the road's mu (it is the
  linear range's closed-form tyre); its damping stays linear, F = C kappa' + D.
* Fiala: the friction circle of radius mu mu_s Fz, mu_s = UMAX - (UMAX - UMIN) SSa, so
  B = mu UMAX Fz (free rolling) and mu UMIN Fz in a full slide (kappa = -1: a locked wheel
  slides at Fx = mu UMIN Fz - (mu UMIN Fz)^2 / (4 CSLIP)); camber does not enter.
* Magic Formula: the model's own combined-slip envelope at that load, camber and mu (with
  LMUX, LMUY, the camber and pressure terms and the slip-speed decay). It is not the ellipse
  of the pure-slip peaks Dx, Dy: the combined-slip weighting functions of sedan.tir reach
  1.09 times that ellipse at mu = 1 and 1.3 times at mu = 0.3 (their slip scales are not
  scaled by mu), and the pipeline keeps what the data give.
* a user's Python tyre: its own ``forces()`` at the effective slips, hence its own envelope;
  C_kappa, C_alpha are its slip and cornering stiffness at the static load
  (``Tyre.slip_stiffness``, ``Tyre.cornering_stiffness``).

Plausibility
------------
Every step the kernel checks the state against bounds no car reaches (``_check_wheel``,
``_check_joints``): a tyre deflection beyond the unloaded radius (the wheel centre at the
road), a suspension travel beyond its stops by more than a stop yields under the largest load
a tyre can carry (kz R0, ``Simulation._install_travel_limits``), a body speed above
``SPEED_LIMIT`` (540 km/h), a body rotation above ``BODY_RATE_LIMIT``, a wheel spinning
faster than energy allows (1/2 I Omega^2 at most what the car's motion at SPEED_LIMIT and the
drive's max_power since t = 0 can have given it: a lifted driven wheel may spin up, a
diverging one outruns that), any other joint's rate above ``QVEL_LIMIT``, a non-finite tyre
force (NaN fails every comparison, so a NaN anywhere is caught). The first violation is
recorded in the diagnostic block (time, quantity, wheel or joint, value, limit:
``TyrePipeline.diag``); vehicle.simulate raises SimulationDiverged with it before MuJoCo's
own reset (at 1e10).

Per car, from its command row in MjData.userdata (linear in time between two samples set by
the driver; ``_car_commands``, ``_actuate``): road-wheel steer (Ackermann split onto the two
front wheels, each through its corner's polynomial steer map into its steer actuator's
ctrl: an equivalent corner's steer-hinge servo, a linkage corner's tie-rod actuator;
WheelBinding), drive torque (split by the drive layout, limited by max torque and power) on
the wheel motors, brake torque on each wheel's brake damper (dry friction above a hold
speed, a stiff viscous hold below, so a braked wheel holds still). Every command reaches
MuJoCo through MjData (ctrl, userdata); the kernel writes nothing into the MjModel, so one
MjModel serves any number of MjData (threads, ``mujoco.rollout``; TyrePipeline.for_data).

Speed: every array is packed into five arguments (views on MjData memory, one int table,
one float table, an unused placeholder) because each array argument costs numba ~0.2 us to
unbox.
"""
from __future__ import annotations

import ctypes
import math

import mujoco
import numpy as np

from vehicle._jit import jit
from vehicle.conventions import CORNERS, GRAVITY
from vehicle.tyres.fiala import constant_relaxation, fiala_forces, linear_forces
from vehicle.tyres.magic_formula import mf_forces, mf_relaxation

# ---- tyre model ids dispatched inside the compiled kernel ----------------------------------
TYRE_PYTHON, TYRE_LINEAR, TYRE_FIALA, TYRE_MF = -1, 0, 1, 2

# ---- int table header (iw[0:32]) -----------------------------------------------------------
H_NW, H_NCAR, H_NPATCH = 0, 1, 2
H_XPOS, H_XMAT, H_XIPOS, H_CVEL, H_SCOM, H_QVEL, H_ACT, H_CTRL, H_XFRC = range(3, 12)
H_QFRC = 12           # MjData.qfrc_applied in dbuf (13-14 free)
# H_CMD: the command rows' offset in dbuf (MjData.userdata), the other tables in fw
H_WP, H_TP, H_NTP, H_CAR, H_CMD, H_ROAD, H_OUT, H_NOUT = range(15, 23)
H_QPOS, H_DIAG, H_NV, H_DOFLIM, H_COUT = 23, 24, 25, 26, 27
HEADER = 32            # the per-wheel int rows start here
#: the header slots of the MjData arrays in dbuf, in TyrePipeline._data_view's order
_DATA_HEADERS = (H_XPOS, H_XMAT, H_XIPOS, H_CVEL, H_SCOM, H_QVEL, H_ACT, H_CTRL, H_XFRC,
                 H_CMD, H_QFRC, H_QPOS)
# per-wheel int row
# (WI_CTRL_*, WI_STEER, WI_BRAKE: actuator ids, i.e. indices into MjData.ctrl; WI_STEER,
# WI_BRAKE -1 for none. The drive torque goes to qfrc_applied at WI_SPIN_DOF.)
WI_UPRIGHT, WI_WHEEL, WI_ROOT, WI_SPIN_DOF, WI_ACT, WI_CTRL_X, WI_CTRL_Y, \
    WI_STEER, WI_CAR, WI_SIDE, WI_MODEL, WI_BRAKE, WI_TRAVEL_QPOS = range(13)
NWI = 13
# per-wheel float row
(WP_R0, WP_KZ, WP_CZ, WP_DRIVE_SPLIT, WP_BRAKE_SPLIT, WP_CLOW, WP_VLOW, WP_TRANSIENT,
 WP_SIGK, WP_SIGA, WP_KLIN, WP_ALIN, WP_CX, WP_CY, WP_NPTS, WP_THMAX, WP_KR,
 WP_STEER_C1, WP_STEER_C2, WP_STEER_C3, WP_STEER_C4, WP_STEER_C5,
 WP_CKAPPA, WP_CALPHA, WP_TRAVEL_SCALE, WP_TRAVEL_LO, WP_TRAVEL_HI, WP_SPIN_INERTIA,
 WP_H_OVER_I) = range(29)
NWP = 29
#: steer map of an equivalent corner: its servo's target is delta (the steer hinge's angle)
STEER_MAP_IDENTITY = (1.0, 0.0, 0.0, 0.0, 0.0)
#: rad/s of wheel spin (against the upright) below which the brake is a viscous hold
#: T_brake / BRAKE_HOLD_SPEED instead of dry friction T_brake (see _brakes): a held car
#: creeps at about (slope torque / brake torque) x BRAKE_HOLD_SPEED x R (0.07 mm/s with
#: 5 kN m on a 10 % grade, tests/test_foundation_lowspeed.py; 1 mm of wheel surface per s)
BRAKE_HOLD_SPEED = 0.003
# per-car float row
CP_WHEELBASE, CP_TRACK_F, CP_ACKERMANN, CP_MAX_TORQUE, CP_MAX_POWER, CP_MAX_STEER = range(6)
NCP = 6
# per-car command row (linear in time between t0 and t1)
CM_T0, CM_T1, CM_STEER0, CM_STEER1, CM_DRIVE0, CM_DRIVE1, CM_BRAKE0, CM_BRAKE1 = range(8)
NCM = 8
# per-car outputs: the sum of the wheels' rolling-resistance moments My [N m] and their mean
# deflection [m] (the drivers' road load, vehicle.simulate)
CO_MY, CO_DEFL = 0, 1
NCOUT = 2
WHEELS_PER_CAR = len(CORNERS)
# per-wheel outputs
# ("steer_command": the road-wheel angle commanded by the steer split; "steer": the angle
# the wheel has, the spin axis's heading in the car body's frame, about the body's z axis)
OUT_COLUMNS = ("fz", "fx", "fy", "mz", "my", "kappa", "alpha", "gamma", "vx", "vy", "omega",
               "steer_command", "px", "py", "pz", "deflection", "nx", "ny", "nz", "fwx",
               "fwy", "fwz", "drive_torque", "brake_torque", "steer")
(O_FZ, O_FX, O_FY, O_MZ, O_MY, O_KAPPA, O_ALPHA, O_GAMMA, O_VX, O_VY, O_OMEGA, O_STEER,
 O_PX, O_PY, O_PZ, O_DEFL, O_NX, O_NY, O_NZ, O_FWX, O_FWY, O_FWZ, O_DRIVE,
 O_BRAKE, O_STEER_ACTUAL, O_DUX, O_DUY) = range(len(OUT_COLUMNS) + 2)
NOUT = len(OUT_COLUMNS) + 2  # two internal columns: the deflection rates
# road table: grade, friction, npatch, then per patch (x0, y0, dx, dy, nx, ny, offset), then
# the rough-road tile block (ntile, x0, tile length, index of the first tile patch): the
# last ntile patches are uniform tiles along x, found from x directly (vehicle.roughness)
RD_GRADE, RD_FRICTION, RD_NPATCH = 0, 1, 2
NRP = 7
RT_N, RT_X0, RT_LENGTH, RT_FIRST = range(4)
NRT = 4
SLIP_BOUND = 1.5
ENVELOPING_BISECTIONS = 14   # along a spring's ray: R / 2^14, 0.02 mm for the sedan
# ---- plausibility bounds (module docstring, "Plausibility"); the diagnostic block -------
SPEED_LIMIT = 150.0       # m/s, the body's speed (540 km/h)
BODY_RATE_LIMIT = 50.0    # rad/s, the body's rotation (8 revolutions per second)
QVEL_LIMIT = 1000.0       # m/s or rad/s, any joint's rate but a wheel's spin
(Q_NONE, Q_DEFLECTION, Q_TRAVEL, Q_BODY_SPEED, Q_BODY_RATE, Q_WHEEL_SPIN, Q_JOINT_RATE,
 Q_TYRE_FORCE) = range(8)
QUANTITIES = ("", "tyre deflection [m]", "suspension travel [m]", "body speed [m/s]",
              "body rotation rate [rad/s]", "wheel spin [rad/s]",
              "joint rate [m/s or rad/s]", "tyre force [N] (non-finite)")
DG_FLAG, DG_TIME, DG_QUANTITY, DG_INDEX, DG_VALUE, DG_LIMIT = range(6)
NDIAG = 6
CLIP_TIME = 0.01   # s, time constant pulling a deflection state back inside its bound

MODE_FULL, MODE_KINEMATICS, MODE_APPLY = 0, 1, 2


@jit
def _patch_height(fw, b, x, y):
    """Bilinear height and gradient of the patch whose row starts at fw[b], at (x, y):
    (inside, h, dh/dx, dh/dy)."""
    nx = int(fw[b + 4])
    ny = int(fw[b + 5])
    fx = (x - fw[b]) / fw[b + 2]
    fy = (y - fw[b + 1]) / fw[b + 3]
    if not (fx >= 0.0 and fy >= 0.0 and fx < nx - 1 and fy < ny - 1):
        return False, 0.0, 0.0, 0.0
    i = int(fx)
    j = int(fy)
    tx = fx - i
    ty = fy - j
    off = int(fw[b + 6]) + j * nx + i
    h00 = fw[off]
    h01 = fw[off + 1]
    h10 = fw[off + nx]
    h11 = fw[off + nx + 1]
    h = h00 * (1 - tx) * (1 - ty) + h01 * tx * (1 - ty) + h10 * (1 - tx) * ty + h11 * tx * ty
    gx = ((h01 - h00) * (1 - ty) + (h11 - h10) * ty) / fw[b + 2]
    gy = ((h10 - h00) * (1 - tx) + (h11 - h01) * tx) / fw[b + 3]
    return True, h, gx, gy


@jit
def road_height(fw, ro, x, y):
    """Road height and unit normal at (x, y): returns (h, nx, ny, nz). The plane, plus the
    first feature patch holding (x, y), plus the rough-road tile under x."""
    h = fw[ro + RD_GRADE] * x
    gx = fw[ro + RD_GRADE]
    gy = 0.0
    npatch = int(fw[ro + RD_NPATCH])
    rt = ro + 3 + npatch * NRP
    ntile = int(fw[rt + RT_N])
    for k in range(npatch - ntile):
        inside, dh, dgx, dgy = _patch_height(fw, ro + 3 + k * NRP, x, y)
        if inside:
            h += dh
            gx += dgx
            gy += dgy
            break
    if ntile > 0:
        u = (x - fw[rt + RT_X0]) / fw[rt + RT_LENGTH]
        if u >= 0.0 and u < ntile:
            inside, dh, dgx, dgy = _patch_height(
                fw, ro + 3 + (int(fw[rt + RT_FIRST]) + int(u)) * NRP, x, y)
            if inside:
                h += dh
                gx += dgx
                gy += dgy
    inv = 1.0 / math.sqrt(gx * gx + gy * gy + 1.0)
    return h, -gx * inv, -gy * inv, inv


@jit
def _ray_gap(fw, ro, cx, cy, cz, rx, ry, rz, s):
    """Height of the point c + s r above the road (negative: inside the road)."""
    px = cx + s * rx
    py = cy + s * ry
    h, _nx, _ny, _nz = road_height(fw, ro, px, py)
    return cz + s * rz - h


@jit
def enveloping_contact(fw, ro, cx, cy, cz, ax, ay, az, r0, npts, thmax, kr, kz):
    """Multi-point (radial-spring) contact: ``npts`` radial springs of stiffness ``kr`` on
    the lower arc of the wheel (angles -thmax..thmax about the downward radius, in the wheel
    plane), each compressed by the road where its ray from the wheel centre first meets it
    (the first crossing of the road surface, found by bisection along the ray: a spring
    against a step's face is shortened to the face, not to the step's top). Each pushes the
    centre back along its ray, so the resultant of the springs on a step's edge points along
    the line from the edge to the wheel centre. Returns the equivalent deflection |F| / kz,
    the force direction F / |F| (the effective road normal) and the contact point (the
    springs' deformed tips weighted by their forces): (defl, nx, ny, nz, px, py, pz);
    defl < 0 when no spring touches.
    """
    # forward f = a x z (normalised), wheel-plane up = f x a
    fx = ay
    fy = -ax
    fl = math.sqrt(fx * fx + fy * fy)
    fx /= fl
    fy /= fl
    fz = 0.0
    upx = fy * az - fz * ay
    upy = fz * ax - fx * az
    upz = fx * ay - fy * ax
    sx = 0.0
    sy = 0.0
    sz = 0.0
    wsum = 0.0
    qx = 0.0
    qy = 0.0
    qz = 0.0
    for j in range(npts):
        th = -thmax + 2.0 * thmax * j / (npts - 1)
        st = math.sin(th)
        ct = math.cos(th)
        rx = st * fx - ct * upx
        ry = st * fy - ct * upy
        rz = st * fz - ct * upz
        if _ray_gap(fw, ro, cx, cy, cz, rx, ry, rz, r0) >= 0.0:
            continue                      # the spring's tip is clear of the road
        lo = 0.0
        hi = r0
        if _ray_gap(fw, ro, cx, cy, cz, rx, ry, rz, 0.0) > 0.0:
            for _ in range(ENVELOPING_BISECTIONS):
                mid = 0.5 * (lo + hi)
                if _ray_gap(fw, ro, cx, cy, cz, rx, ry, rz, mid) > 0.0:
                    lo = mid
                else:
                    hi = mid
        else:
            hi = 0.0                      # the centre itself below the road: fully pressed
        d = r0 - hi
        f = kr * d
        sx -= f * rx
        sy -= f * ry
        sz -= f * rz
        wsum += f
        qx += f * (cx + hi * rx)
        qy += f * (cy + hi * ry)
        qz += f * (cz + hi * rz)
    if wsum <= 0.0:
        return -1.0, 0.0, 0.0, 1.0, cx - r0 * upx, cy - r0 * upy, cz - r0 * upz
    fm = math.sqrt(sx * sx + sy * sy + sz * sz)
    return fm / kz, sx / fm, sy / fm, sz / fm, qx / wsum, qy / wsum, qz / wsum


def radial_spring_rate(r0: float, kz: float, deflection: float, npts: int,
                       thmax: float) -> float:
    """Per-spring stiffness so that on a flat road the springs carry kz * deflection at the
    static deflection (a secant match of the single-point tyre's radial stiffness): spring
    j at angle theta_j is compressed by r0 - (r0 - deflection) / cos(theta_j) and pushes
    up with cos(theta_j) of its force."""
    th = np.linspace(-thmax, thmax, npts)
    d = np.maximum(0.0, r0 - (r0 - deflection) / np.cos(th))
    up = float(np.sum(d * np.cos(th)))
    if up <= 0.0:
        raise ValueError(f"{npts} contact points over +-{thmax} rad: none touches the road at "
                         f"the static deflection {deflection * 1000:.1f} mm; use more points")
    return kz * deflection / up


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
    ts = math.tan(steer)
    for w in range(nw):
        row = HEADER + w * NWI
        if iw[row + WI_CAR] != c:
            continue
        act = iw[row + WI_STEER]
        delta = 0.0
        if act >= 0:
            side = iw[row + WI_SIDE]
            ideal = math.atan(L * ts / (L - side * half_t * ts))
            delta = steer + ack * (ideal - steer)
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
    re = r0 - defl / 3.0 if defl > 0.0 else r0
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


# ---------------------------------------------------------------------------------------------
# Python side: packing the tables
# ---------------------------------------------------------------------------------------------
def _span_view(arrays: list[np.ndarray], keepalive) -> tuple[np.ndarray, list[int]]:
    """A float64 view spanning the memory of ``arrays`` and each one's offset in it.

    MjData (MjModel) keeps its fixed-size arrays in one buffer, so one view covers them all.
    An empty array (no equality constraints, say) is given offset 0: it is never indexed.
    """
    for a in arrays:
        if a.dtype != np.float64 or not a.flags.c_contiguous:
            raise TypeError("span_view needs C-contiguous float64 arrays")
    full = [a for a in arrays if a.size]
    addrs = [a.ctypes.data for a in full]
    lo = min(addrs)
    hi = max(ad + a.nbytes for ad, a in zip(addrs, full))
    if (hi - lo) > 2 ** 31 or any((ad - lo) % 8 for ad in addrs):
        raise RuntimeError("MuJoCo arrays are not in one aligned buffer")
    n = (hi - lo) // 8
    view = np.ctypeslib.as_array((ctypes.c_double * n).from_address(lo))
    offsets = [(a.ctypes.data - lo) // 8 if a.size else 0 for a in arrays]
    return view, offsets


class WheelBinding:
    """Indices of one wheel in the compiled model (built by vehicle.simulate)."""

    __slots__ = ("car", "corner", "side", "axle", "upright", "wheel", "root", "spin_dof",
                 "act_adr", "ctrl_x", "ctrl_y", "brake", "steer", "steer_map")

    def __init__(self, **kw):
        """``brake``, ``steer``: the wheel's actuator ids (-1: none; vehicle.build);
        the steer actuator's ctrl is the ``steer_map`` polynomial of the wheel's road-wheel
        angle (the identity for a steer hinge's servo)."""
        self.steer_map = STEER_MAP_IDENTITY
        self.brake = self.steer = -1
        for k, v in kw.items():
            setattr(self, k, v)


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


class TyrePipeline:
    """Packs the model, the road and the tyres into the kernel's tables, and is the callback.

    One pipeline serves one MjData (its views and outputs); :meth:`for_data` makes the
    pipeline of another MjData of the same model (threads, ``mujoco.rollout``): the kernel
    writes only MjData and the pipeline's own outputs, never the shared MjModel.

    Attributes
    ----------
    out : ndarray, (n_wheels, NOUT)
        Per-wheel outputs of the last evaluation, columns OUT_COLUMNS (SI, ISO-W / world).
    cmd : ndarray, (n_cars, NCM)
        The command rows (t0, t1, steer0, steer1, drive0, drive1, brake0, brake1) per car:
        a view of MjData.userdata (car k's row at userdata[NCM k : NCM (k + 1)]), so the
        commands are part of the MjData like every other input.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, wheels: list[WheelBinding],
                 cars: list[dict], tyres: list, road, road_patch_geoms: list[int]):
        self.model, self.data = model, data
        self.wheels = wheels
        self.tyres = tyres  # one per wheel (shared objects allowed)
        nw, ncar = len(wheels), len(cars)
        if model.nuserdata < ncar * NCM:
            raise ValueError(f"the model holds {model.nuserdata} userdata numbers; the tyre "
                             f"pipeline keeps {NCM} command numbers per car there: "
                             f"nuserdata >= {ncar * NCM} needed (vehicle.build sets it)")
        self._dbuf, doff = self._data_view(data)
        # the kernel writes no model array; a placeholder for its (unused) model argument
        self._mbuf = np.zeros(1)
        models = [tyre_model_id(t) for t in tyres]
        self.python_tyres = any(mid == TYRE_PYTHON for mid in models)
        rows = [np.asarray(t.params_for(wb.side), dtype=float) if t.force_kernel is not None
                else np.zeros(1) for t, wb in zip(tyres, wheels)]
        ntp = max(len(r) for r in rows)
        road_tab = self._road_table(model, road, road_patch_geoms)
        sizes = [nw * NWP, nw * ntp, ncar * NCP, len(road_tab), nw * NOUT, NDIAG, model.nv,
                 ncar * NCOUT]
        starts = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        fw = np.zeros(int(starts[-1]))
        iw = np.zeros(HEADER + nw * NWI, dtype=np.int64)
        iw[H_NW], iw[H_NCAR] = nw, ncar
        iw[H_NPATCH] = len(road_patch_geoms)
        for h, off in zip(_DATA_HEADERS, doff):
            iw[h] = off
        iw[H_WP], iw[H_TP], iw[H_CAR], iw[H_ROAD], iw[H_OUT] = starts[:5]
        iw[H_DIAG], iw[H_NV], iw[H_DOFLIM], iw[H_COUT] = starts[5], model.nv, starts[6], \
            starts[7]
        fw[starts[6]:starts[7]] = QVEL_LIMIT
        iw[H_NTP] = ntp
        iw[H_NOUT] = NOUT
        wp = fw[starts[0]:starts[1]].reshape(nw, NWP)
        tp = fw[starts[1]:starts[2]].reshape(nw, ntp)
        for w, (wb, t, r, mid) in enumerate(zip(wheels, tyres, rows, models)):
            car = cars[wb.car]
            i = HEADER + w * NWI
            iw[i + WI_UPRIGHT], iw[i + WI_WHEEL], iw[i + WI_ROOT] = wb.upright, wb.wheel, wb.root
            iw[i + WI_SPIN_DOF], iw[i + WI_ACT] = wb.spin_dof, wb.act_adr
            iw[i + WI_CTRL_X], iw[i + WI_CTRL_Y] = wb.ctrl_x, wb.ctrl_y
            iw[i + WI_STEER], iw[i + WI_BRAKE] = wb.steer, wb.brake
            iw[i + WI_CAR], iw[i + WI_SIDE] = wb.car, wb.side
            iw[i + WI_TRAVEL_QPOS] = -1     # no travel check until set_travel_limits
            iw[i + WI_MODEL] = mid
            wp[w, WP_R0] = t.unloaded_radius
            wp[w, WP_KZ] = t.vertical_stiffness
            wp[w, WP_CZ] = t.vertical_damping
            wp[w, WP_DRIVE_SPLIT] = car["drive_split"][wb.axle] / 2.0
            wp[w, WP_STEER_C1:WP_STEER_C5 + 1] = wb.steer_map
            wp[w, WP_BRAKE_SPLIT] = car["brake_split"][wb.axle] / 2.0
            wp[w, WP_CLOW] = low_speed_damping_for(
                car["low_speed_damping"], car.get("spin_inertia", (np.inf, np.inf))[wb.axle],
                t.unloaded_radius, model.opt.timestep)
            wp[w, WP_VLOW] = car["low_speed"]
            wp[w, WP_TRANSIENT] = 1.0 if car["transient"] else 0.0
            fz0 = car["static_corner_load"][wb.axle]
            npts = int(car.get("contact_points", 1))
            wp[w, WP_NPTS] = npts
            if npts > 1:
                wp[w, WP_THMAX] = car.get("contact_half_angle", 0.6)
                wp[w, WP_KR] = radial_spring_rate(t.unloaded_radius, t.vertical_stiffness,
                                                  fz0 / t.vertical_stiffness, npts,
                                                  wp[w, WP_THMAX])
            sig, (mux, muy), c_kappa, c_alpha = tyre_constants(t, fz0, wb.side)
            wp[w, WP_SIGK], wp[w, WP_SIGA] = sig
            # slip (and tan slip angle) per newton of load at which the linear spring reaches
            # the peak friction force, at the static load (the low-speed deflection bound)
            wp[w, WP_KLIN] = mux / c_kappa
            wp[w, WP_ALIN] = muy / c_alpha
            wp[w, WP_CKAPPA], wp[w, WP_CALPHA] = c_kappa, c_alpha
            wp[w, WP_SPIN_INERTIA] = car.get("spin_inertia", (0.0, 0.0))[wb.axle]
            # the brake's step prediction (_brakes): h / I of the wheel's spin
            wp[w, WP_H_OVER_I] = model.opt.timestep / wp[w, WP_SPIN_INERTIA] \
                if wp[w, WP_SPIN_INERTIA] > 0.0 else 0.0
            # carcass damping: damping ratio zeta of the deflection spring C/sigma against the
            # wheel's spin inertia (longitudinal) and the corner's share of the car (lateral)
            zeta = car.get("carcass_damping_ratio", 0.0)
            i_spin = car.get("spin_inertia", (0.0, 0.0))[wb.axle]
            wp[w, WP_CX] = carcass_damping(c_kappa, wp[w, WP_SIGK],
                                           i_spin / t.unloaded_radius ** 2, zeta)
            wp[w, WP_CY] = carcass_damping(c_alpha, wp[w, WP_SIGA], fz0 / GRAVITY, zeta)
            tp[w, :len(r)] = r
        cp = fw[starts[2]:starts[3]].reshape(ncar, NCP)
        for c, car in enumerate(cars):
            cp[c] = (car["wheelbase"], car["track_front"], car["ackermann"], car["max_torque"],
                     car["max_power"], car["max_steer"])
        fw[starts[3]:starts[4]] = road_tab
        # road heights are addressed relative to fw: shift the patch offsets
        for k in range(len(road_patch_geoms)):
            fw[starts[3] + 3 + k * NRP + 6] += starts[3]
        self.iw, self.fw = iw, fw
        self._slices = {"out": slice(int(starts[4]), int(starts[5])),
                        "diag": slice(int(starts[5]), int(starts[6])),
                        "car_out": slice(int(starts[7]), int(starts[8]))}
        self._tp = tp
        self._bind_outputs()

    def set_travel_limits(self, qpos_adr, scale, lo, hi) -> None:
        """The plausible travel of each wheel [m]: the suspension joint at ``qpos_adr``
        times ``scale`` must stay within [lo, hi] (arrays of shape (n_wheels,))."""
        for w, wb in enumerate(self.wheels):
            self.iw[HEADER + w * NWI + WI_TRAVEL_QPOS] = self.iw[H_QPOS] + int(qpos_adr[w])
            row = self.iw[H_WP] + w * NWP
            self.fw[row + WP_TRAVEL_SCALE] = scale[w]
            self.fw[row + WP_TRAVEL_LO] = lo[w]
            self.fw[row + WP_TRAVEL_HI] = hi[w]
            # a wheel's spin has its own, energy, bound (_check_wheel)
            self.fw[self.iw[H_DOFLIM] + wb.spin_dof] = np.inf

    @staticmethod
    def _data_view(data: mujoco.MjData):
        """One float64 view over the MjData arrays the kernel reads and writes, and the
        offset of each (_DATA_HEADERS order) in it: the same offsets for every MjData of
        one model (MuJoCo lays them out in one buffer by the model's sizes)."""
        return _span_view([data.xpos, data.xmat, data.xipos, data.cvel, data.subtree_com,
                           data.qvel, data.act, data.ctrl, data.xfrc_applied, data.userdata,
                           data.qfrc_applied, data.qpos], data)

    def _bind_outputs(self) -> None:
        ncar = int(self.iw[H_NCAR])
        self.cmd = self.data.userdata[:ncar * NCM].reshape(ncar, NCM)
        self.out = self.fw[self._slices["out"]].reshape(len(self.wheels), NOUT)
        self.diag = self.fw[self._slices["diag"]]
        self.car_out = self.fw[self._slices["car_out"]].reshape(ncar, NCOUT)

    def for_data(self, data: mujoco.MjData) -> "TyrePipeline":
        """The pipeline of another MjData of the same model: copies of the tables as they
        are now (its own outputs and diagnostics), views on ``data``."""
        if data.model.nq != self.model.nq or data.model.nu != self.model.nu:
            raise ValueError("for_data: the MjData belongs to another model")
        dbuf, doff = self._data_view(data)
        if [int(self.iw[h]) for h in _DATA_HEADERS] != list(doff):
            raise ValueError("for_data: the MjData's memory layout differs from this model's")
        other = object.__new__(TyrePipeline)
        other.__dict__.update(self.__dict__)
        other.data, other._dbuf, other._mbuf = data, dbuf, np.zeros(1)
        other.iw, other.fw = self.iw.copy(), self.fw.copy()
        other._bind_outputs()
        return other

    @staticmethod
    def _road_table(model, road, patch_geoms) -> np.ndarray:
        """Road table; the heights come from the compiled model's heightfields."""
        head = [road.grade, road.friction, len(patch_geoms)]
        ntile, tile_x0, tile_length = road.tile_index()
        tiles = [ntile, tile_x0, tile_length, len(patch_geoms) - ntile]
        rows, heights = [], []
        offset = 3 + NRP * len(patch_geoms) + NRT
        for g in patch_geoms:
            hf = model.geom_dataid[g]
            nrow, ncol = int(model.hfield_nrow[hf]), int(model.hfield_ncol[hf])
            rx, ry, zr, _ = model.hfield_size[hf]
            adr = model.hfield_adr[hf]
            data = model.hfield_data[adr:adr + nrow * ncol].astype(np.float64)
            pos = model.geom_pos[g]
            z = pos[2] + zr * data
            rows += [pos[0] - rx, pos[1] - ry, 2 * rx / (ncol - 1), 2 * ry / (nrow - 1), ncol,
                     nrow, offset]
            heights.append(z)
            offset += z.size
        return np.concatenate([np.asarray(head + rows + tiles, dtype=float)] + heights)

    # -- the callback --------------------------------------------------------------------------
    def __call__(self, m, d):
        if self.python_tyres:
            self._python_path(d)
        else:
            step_kernel(d.time, self._dbuf, self._mbuf, self.iw, self.fw, MODE_FULL)

    def _python_path(self, d):
        step_kernel(d.time, self._dbuf, self._mbuf, self.iw, self.fw, MODE_KINEMATICS)
        out = self.out
        mu = self.fw[self.iw[H_ROAD] + RD_FRICTION]
        groups: dict[int, list[int]] = {}
        for w, t in enumerate(self.tyres):
            groups.setdefault(id(t), []).append(w)
        for ws in groups.values():
            t = self.tyres[ws[0]]
            idx = np.asarray(ws)
            sides = np.array([self.wheels[w].side for w in ws])
            f = t.forces(out[idx, O_FZ], out[idx, O_KAPPA], out[idx, O_ALPHA],
                         out[idx, O_GAMMA], out[idx, O_VX], mu, sides)
            f = np.asarray(f, dtype=float)
            out[idx, O_FX], out[idx, O_FY] = f[:, 0], f[:, 1]
            out[idx, O_MZ], out[idx, O_MY] = f[:, 2], f[:, 3]
        step_kernel(d.time, self._dbuf, self._mbuf, self.iw, self.fw, MODE_APPLY)

    def set_command(self, t0: float, t1: float, steer0, steer1, drive0, drive1, brake0, brake1):
        """Commands for all cars, linear from t0 to t1 (arrays of shape (n_cars,))."""
        c = self.cmd
        c[:, CM_T0], c[:, CM_T1] = t0, t1
        c[:, CM_STEER0], c[:, CM_STEER1] = steer0, steer1
        c[:, CM_DRIVE0], c[:, CM_DRIVE1] = drive0, drive1
        c[:, CM_BRAKE0], c[:, CM_BRAKE1] = brake0, brake1


# ---------------------------------------------------------------------------------------------
# The C-callable callback: no Python at all in the per-step path
# ---------------------------------------------------------------------------------------------
# MuJoCo accepts a C function pointer as mjcb_control. A numba ``cfunc`` receives (m, d)
# pointers; it finds its tables in a process-wide registry of slots, one per simulation
# inside vehicle.callbacks.installed, keyed by the MjData address. The registry's address is
# baked into the cfunc when it is compiled (once per process, about a second), so new
# simulations only fill a slot.
REG_SLOTS = 64
(RG_DATA, RG_TIME, RG_DBUF, RG_DBUF_N, RG_MBUF, RG_MBUF_N, RG_IW, RG_IW_N, RG_FW,
 RG_FW_N) = range(10)
NRG = 10
REGISTRY = np.zeros((REG_SLOTS, NRG), dtype=np.int64)
_cfunc = None
_time_offset = None


def mjdata_time_offset() -> int:
    """Byte offset of ``time`` inside the mjData struct, found once by probing.

    The struct is read page by page from its start and the scan stops at the first page that
    holds the probe value, so no memory beyond the struct's own ``time`` field is touched.
    """
    global _time_offset
    if _time_offset is None:
        m = mujoco.MjModel.from_xml_string("<mujoco/>")
        d = mujoco.MjData(m)
        probe, check = 123456.78125, -9876.5078125
        d.time = probe
        page = 512  # doubles
        for k in range(4096):
            raw = np.ctypeslib.as_array(
                (ctypes.c_double * page).from_address(d._address + 8 * page * k))
            hits = np.flatnonzero(raw == probe)
            if hits.size:
                d.time = check
                good = [int(h) for h in hits if raw[h] == check]
                if len(good) == 1:
                    _time_offset = 8 * (page * k + good[0])
                    break
                d.time = probe
        if _time_offset is None:
            raise RuntimeError("could not locate mjData.time")
    return _time_offset


def compiled_callback():
    """The process-wide C callback (compiled on first use); None when numba is off."""
    global _cfunc
    from vehicle._jit import ENABLED

    if not ENABLED:
        return None
    if _cfunc is None:
        import numba
        from numba import carray, types
        from numba.extending import intrinsic

        def _pointer_from_int(dtype):
            """An intrinsic turning an integer address into a typed pointer."""

            @intrinsic
            def cast(typingctx, addr):
                sig = types.CPointer(dtype)(types.intp)

                def codegen(context, builder, signature, args):
                    return builder.inttoptr(args[0],
                                            context.get_value_type(types.CPointer(dtype)))

                return sig, codegen

            return cast

        _f64 = _pointer_from_int(types.float64)
        _i64 = _pointer_from_int(types.int64)

        @intrinsic
        def _addr(typingctx, p):
            sig = types.intp(types.voidptr)

            def codegen(context, builder, signature, args):
                return builder.ptrtoint(args[0], context.get_value_type(types.intp))

            return sig, codegen

        reg_addr = REGISTRY.ctypes.data
        kern = step_kernel

        @numba.cfunc(types.void(types.voidptr, types.voidptr))
        def _callback(mp, dp):
            reg = carray(_i64(reg_addr), (REG_SLOTS * NRG,))
            key = _addr(dp)
            for s in range(REG_SLOTS):
                b = s * NRG
                if reg[b + RG_DATA] == key:
                    t = carray(_f64(reg[b + RG_TIME]), (1,))[0]
                    kern(t, carray(_f64(reg[b + RG_DBUF]), (reg[b + RG_DBUF_N],)),
                         carray(_f64(reg[b + RG_MBUF]), (reg[b + RG_MBUF_N],)),
                         carray(_i64(reg[b + RG_IW]), (reg[b + RG_IW_N],)),
                         carray(_f64(reg[b + RG_FW]), (reg[b + RG_FW_N],)), MODE_FULL)
                    return

        _cfunc = _callback
    return _cfunc


def registry_row(pipeline: "TyrePipeline") -> np.ndarray:
    """The registry entry of a pipeline (its MjData address and its tables)."""
    d = pipeline.data
    row = np.zeros(NRG, dtype=np.int64)
    row[RG_DATA] = d._address
    row[RG_TIME] = d._address + mjdata_time_offset()
    for (a, n), arr in zip(((RG_DBUF, RG_DBUF_N), (RG_MBUF, RG_MBUF_N), (RG_IW, RG_IW_N),
                            (RG_FW, RG_FW_N)),
                           (pipeline._dbuf, pipeline._mbuf, pipeline.iw, pipeline.fw)):
        row[a] = arr.ctypes.data
        row[n] = arr.size
    return row
