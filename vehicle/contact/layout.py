"""The kernel's table layout: every index and size of the int table ``iw``, the float table
``fw``, the MjData view ``dbuf`` and the command rows, the output columns, and the plausibility
bounds. Everything here is a plain int or float constant (numba freezes them into the kernels).
"""
from __future__ import annotations

from vehicle.conventions import CORNERS

# (the tyre model ids the kernel dispatches on: vehicle.tyres.dispatch)

# ---- int table header (iw[0:32]) -----------------------------------------------------------
H_NW, H_NCAR, H_NPATCH = 0, 1, 2
H_XPOS, H_XMAT, H_XIPOS, H_CVEL, H_SCOM, H_QVEL, H_ACT, H_CTRL, H_XFRC = range(3, 12)
H_QFRC = 12           # MjData.qfrc_applied in dbuf
# MjData.subtree_linvel and xquat in dbuf (what the compiled drivers observe: vehicle.contact.run)
H_SLINVEL, H_XQUAT = 13, 14
# H_CMD: the command rows' offset in dbuf (MjData.userdata), the other tables in fw
H_WP, H_TP, H_NTP, H_CAR, H_CMD, H_ROAD, H_OUT, H_NOUT = range(15, 23)
H_QPOS, H_DIAG, H_NV, H_DOFLIM, H_COUT = 23, 24, 25, 26, 27
HEADER = 32            # the per-wheel int rows start here
#: the header slots of the MjData arrays in dbuf, in TyrePipeline._data_view's order
DATA_HEADERS = (H_XPOS, H_XMAT, H_XIPOS, H_CVEL, H_SCOM, H_QVEL, H_ACT, H_CTRL, H_XFRC,
                 H_CMD, H_QFRC, H_QPOS, H_SLINVEL, H_XQUAT)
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

# ---- the run buffer ``mbuf`` (vehicle.contact.run): sampling and the compiled drivers ---------
# header: active flag (0: the kernel records nothing), the run's start time [s], the sample
# interval [s], the number of samples, the next sample's index, the time from which it is due
# (its time minus RB_TOL), the tolerance [s], the offsets of the per-car section and of the
# record area, a record row's length, and nq, na of the model.
(RB_ACTIVE, RB_T_START, RB_OUT_DT, RB_N, RB_NEXT, RB_DUE, RB_TOL, RB_CARS, RB_REC, RB_ROW,
 RB_NQ, RB_NA) = range(12)
NRB = 12
# per car: chassis body id, subtree root body id, mass [kg], unloaded tyre radius [m], and the
# offset and length of its driver table and the offset of its driver state (vehicle.driver_kernel)
RC_CHASSIS, RC_ROOT, RC_MASS, RC_RADIUS, RC_TAB, RC_TAB_N, RC_STATE = range(7)
NRC = 7
# a record row: time, per car (command steer, drive, brake; CG position; CG velocity), the
# wheels' output rows (nw x NOUT), qpos, qvel, act
REC_CAR = 9
