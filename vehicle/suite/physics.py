"""dm_control ``Physics`` of one car on a road, with the project's tyre pipeline.

:class:`VehiclePhysics` is a :class:`dm_control.mujoco.Physics` on the MjModel and MjData
of a :class:`vehicle.simulate.Simulation` (the MjSpec-built physics variant of the car,
vehicle.build), so everything the library builds -- bodies, joints, the tyre pipeline's
tables, the design start state -- is the one a scenario run uses.

The tyre callback
-----------------
The tyre forces come from MuJoCo's process-wide ``mjcb_control`` (vehicle.callbacks). This
physics installs it around each call that evaluates the dynamics, in try/finally
(``callbacks.installed``): :meth:`step` (all ``nstep`` substeps of one control step inside
one installation), :meth:`forward`, :meth:`reset_to`. Between calls nothing of this
environment is installed, so an environment that lives across calls never leaks the
callback, never needs ``close()`` to restore it, and coexists with simulations run in
between (each call routes by MjData address). Cost: one install and removal per control
step, measured at about 10 physics steps' worth (bench/bench_suite.py). Where that matters
(training, tuning: many episodes in a row), :meth:`callback_held` keeps it installed for a
block -- ``with env.physics.callback_held(): ...`` -- still removed in ``finally``; the
calls inside it do not install again.

Commands
--------
:meth:`set_command` writes the car's command row in ``MjData.userdata`` (the tyre
pipeline's ``cmd``, vehicle.contact ``CM_*``): the bicycle-equivalent road-wheel angle
[rad], the drive torque [N m] and the brake torque [N m], ramped linearly from the
previous command to the new one over ``ramp`` seconds (as ``Simulation.run`` ramps
between a driver's samples), then held. The kernel applies the car's own limits (steer
angle, torque, power) and splits (Ackermann, drive layout, brake balance).

Named accessors
---------------
SI units and the signs of vehicle.conventions (ISO 8855): :meth:`speed`,
:meth:`forward_velocity`, :meth:`lateral_velocity` (CG velocity in the intermediate frame),
:meth:`yaw_rate`, :meth:`side_slip`, :meth:`roll`, :meth:`pitch`, :meth:`yaw`,
:meth:`position` (the sprung CG), per corner in ``vehicle.conventions.CORNERS`` order
:meth:`suspension_travel` (bump positive) and :meth:`tyre_loads` (Fz >= 0), and
:meth:`seat_velocity` (the driver's seat point, vehicle.comfort.SeatPoint). The values are
those of the state after the last step (dm_control's legacy step, the Environment's
default, ends with ``mj_step1``, which also evaluates the tyres at that state; with
``legacy_step=False`` the velocities and tyre loads lag the positions by one physics
step).

Drawing
-------
The physics variant has no geoms (vehicle.build). :meth:`render` draws the visual variant
of the same car and road (render.scene.build_render_model: same bodies and joints in the
same order, plus the shell, wheels, lanes and any cones) posed at this state; camera -1
is a chase camera behind the car.
"""
from __future__ import annotations

import contextlib
import math
import types

import mujoco
import numpy as np
from dm_control.mujoco import engine
from dm_control.mujoco import wrapper
from dm_control.rl import control

from vehicle import callbacks
from vehicle.comfort import SeatPoint
from vehicle.contact import (CM_BRAKE0, CM_BRAKE1, CM_DRIVE0, CM_DRIVE1, CM_STEER0,
                             CM_STEER1, CM_T0, CM_T1, DG_FLAG, DG_LIMIT, DG_QUANTITY,
                             DG_TIME, DG_VALUE, O_FZ, QUANTITIES)
from vehicle.road import Road
from vehicle.simulate import Simulation, make_car

CHASE_CAMERA = "suite_chase"
#: chase camera offset from the car's CG in its trackcom frame (world-aligned) [m]
CHASE_OFFSET = (-9.0, -3.0, 3.5)


class VehiclePhysics(engine.Physics):
    """One car on a road; build with :meth:`build` (see the module docstring)."""

    @classmethod
    def build(cls, vehicle="sedan", road: Road | None = None, timestep: float = 0.001,
              overrides=None, cones=()) -> "VehiclePhysics":
        """The physics of ``vehicle`` (a preset name, VehicleParams or CarSpec, with
        ``overrides``) on ``road`` at ``timestep`` [s]; ``cones`` [(x, y)] are drawn."""
        sim = Simulation(make_car(vehicle, overrides), road, timestep)
        # the kernel's plausible-travel bounds (a run installs them)
        sim.install_travel_limits()
        obj = cls.__new__(cls)
        obj._attach(sim, tuple(tuple(map(float, c)) for c in cones))
        engine.Physics.__init__(obj, wrapper.MjData(sim.data))
        return obj

    def _attach(self, sim: Simulation, cones) -> None:
        self.simulation = sim
        self._raw = sim.data
        self._pipe = sim.pipeline
        self._cones = cones
        ci = sim.car_index[0]
        self._ci = ci
        self.car = sim.cars[0]
        self.params = ci.params
        self._q = ci.free_qpos
        self._v = ci.free_dof
        self._chassis = ci.chassis
        self._root = ci.root
        self._susp_qpos = np.asarray(ci.susp_qpos, dtype=int)
        self._susp_scale = np.asarray(ci.susp_scale, dtype=float)
        self._seat = tuple(SeatPoint().body_offset(ci.params).tolist())
        self._render = None
        self._held = None     # the ExitStack of a callback_held block
        #: why the tyre kernel stopped the run (its plausibility flag), None while plausible
        self.implausible = None
        #: raise PhysicsError on the flag (dm_control's way); the suite's tasks end the
        #: episode instead (discount 0)
        self.raise_on_implausible = True

    @contextlib.contextmanager
    def callback_held(self):
        """Keep the tyre callback installed for the block (module docstring)."""
        if self._held is not None:          # nested: the outer block holds it
            yield self
            return
        self._held = contextlib.ExitStack()
        try:
            self._held.enter_context(callbacks.installed(self._raw, self._pipe))
            yield self
        finally:
            stack, self._held = self._held, None
            stack.close()

    @contextlib.contextmanager
    def _hold_suspended(self):
        """Inside a held block, remove the installation for the block (Simulation's reset
        installs its own) and install it again after, still closed by the block's
        ``finally``."""
        if self._held is None:
            yield
            return
        self._held.close()
        try:
            yield
        finally:
            self._held = contextlib.ExitStack()
            self._held.enter_context(callbacks.installed(self._raw, self._pipe))

    # ------------------------------------------------------------------ dynamics calls --
    def step(self, nstep: int = 1) -> None:
        """``nstep`` physics steps with the tyre callback installed (module docstring);
        raises dm_control's PhysicsError on a MuJoCo warning, on the tyre kernel's
        plausibility flag (vehicle.contact, "Plausibility") or on a rollover (the body's z
        axis below the horizon)."""
        if self.implausible is not None:
            raise control.PhysicsError(f"{self.implausible}: reset first")
        if self._held is not None:          # a held block: no context to enter
            super().step(nstep)
        else:
            with self.callback_held():
                super().step(nstep)
        mujoco.mj_subtreeVel(self._raw.model, self._raw)
        diag = self._pipe.diag
        if diag[DG_FLAG] != 0.0:
            self.implausible = (
                f"the tyre kernel flagged {QUANTITIES[int(diag[DG_QUANTITY])]} "
                f"{diag[DG_VALUE]:.4g} beyond its plausible limit {diag[DG_LIMIT]:.4g} at "
                f"t = {diag[DG_TIME]:.4f} s (vehicle.contact, Plausibility)")
            if self.raise_on_implausible:
                raise control.PhysicsError(self.implausible)
        elif self._raw.xmat[self._chassis, 8] < 0.0:
            # the body's z axis below the horizon: rolled (or pitched) over; the lean physics
            # model has no body collision, so the kernel alone need not see it
            tilt = math.degrees(math.acos(max(-1.0, min(1.0, self._raw.xmat[self._chassis, 8]))))
            self.implausible = (f"the car rolled over (body tilted {tilt:.0f} deg, beyond 90) "
                                f"at t = {self._raw.time:.4f} s")
            if self.raise_on_implausible:
                raise control.PhysicsError(self.implausible)

    def forward(self) -> None:
        with self.callback_held():
            super().forward()
        mujoco.mj_subtreeVel(self._raw.model, self._raw)

    def after_reset(self) -> None:
        # dm_control disables actuation here; the car's actuators are its brakes, steer
        # servos and tyre states, which must act even at the first instant
        self.forward()

    def reset(self, keyframe_id=None) -> None:
        """Back to the design state at rest (keyframes: the model has none)."""
        if keyframe_id is not None:
            raise ValueError("the car's model has no keyframes: use reset_to")
        self.reset_to(0.0)

    def reset_to(self, speed: float, x: float = 0.0, y: float = 0.0, yaw: float = 0.0,
                 command=(0.0, None, 0.0)) -> None:
        """The design state rolling at ``speed`` [m/s] from (x, y) [m] heading ``yaw``
        [rad] (on a level road), the tyres' slips settled for ``command`` = (steer [rad],
        drive [N m] or None for the torque that holds the speed, brake [N m]), which
        becomes the command the next ramp starts from."""
        with self._hold_suspended():
            self._reset_to(speed, x, y, yaw, command)
        self.implausible = None

    def _reset_to(self, speed, x, y, yaw, command) -> None:
        sim = self.simulation
        sim.reset(speeds=speed, x0=x)
        d = self._raw
        if y or yaw:
            if sim.road.grade:
                raise ValueError("reset_to: a lateral offset or yaw on a graded road is not "
                                 "supported")
            q, v = self._q, self._v
            d.qpos[q + 1] += y
            d.qpos[q + 3:q + 7] = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
            vx = d.qvel[v]
            d.qvel[v:v + 2] = (vx * math.cos(yaw), vx * math.sin(yaw))
            sim.forward()
        steer, drive, brake = command
        if drive is None:
            drive = sim.observations()[0]["road_load_torque"]
        # the slips at their steady values for the first command (Simulation's own rule)
        sim.settle_slips(np.array([[steer, drive, brake]], dtype=float))
        self._pipe.diag[:] = 0.0
        self.set_command(steer, drive, brake, 0.0)

    # ----------------------------------------------------------------------- commands --
    def set_command(self, steer: float, drive: float, brake: float, ramp: float) -> None:
        """Road-wheel angle [rad], drive and brake torque [N m], ramped from the present
        command over ``ramp`` [s] (0: at once), then held."""
        row = self._pipe.cmd[0]
        t = self._raw.time
        row[CM_STEER0], row[CM_DRIVE0], row[CM_BRAKE0] = \
            (row[CM_STEER1], row[CM_DRIVE1], row[CM_BRAKE1]) if ramp > 0 else \
            (steer, drive, brake)
        row[CM_STEER1], row[CM_DRIVE1], row[CM_BRAKE1] = steer, drive, brake
        row[CM_T0], row[CM_T1] = t, t + ramp

    def set_control(self, control_) -> None:
        """dm_control's interface: ``(steer [rad], drive [N m], brake [N m])`` at once."""
        steer, drive, brake = (float(v) for v in control_)
        self.set_command(steer, drive, brake, 0.0)

    def command(self) -> tuple[float, float, float]:
        """The command being ramped to: (steer [rad], drive [N m], brake [N m])."""
        row = self._pipe.cmd[0]
        return float(row[CM_STEER1]), float(row[CM_DRIVE1]), float(row[CM_BRAKE1])

    # ---------------------------------------------------------------------- accessors --
    def time(self) -> float:
        return float(self._raw.time)

    def position(self) -> np.ndarray:
        """(x, y, z) of the sprung CG [m], earth axes."""
        q = self._q
        return self._raw.qpos[q:q + 3].copy()

    def _quat(self):
        q = self._q
        return self._raw.qpos[q + 3:q + 7]

    def yaw(self) -> float:
        w, x, y, z = self._quat()
        return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))

    def pitch(self) -> float:
        """Pitch angle [rad], positive nose down (ISO 8855)."""
        w, x, y, z = self._quat()
        return math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))

    def roll(self) -> float:
        """Roll angle [rad], positive right side down (ISO 8855)."""
        w, x, y, z = self._quat()
        return math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))

    def euler(self) -> tuple[float, float, float]:
        """(roll, pitch, yaw) [rad] at once (ISO 8855 signs, as the single accessors)."""
        w, x, y, z = self._quat().tolist()
        return (math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
                math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x)))),
                math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))

    def _planar_velocity(self, psi: float | None = None) -> tuple[float, float]:
        vx, vy, _ = self._raw.subtree_linvel[self._root].tolist()
        psi = self.yaw() if psi is None else psi
        c, s = math.cos(psi), math.sin(psi)
        return c * vx + s * vy, -s * vx + c * vy

    def forward_velocity(self) -> float:
        """v_x of the car's CG in the intermediate frame [m/s]."""
        return self._planar_velocity()[0]

    def lateral_velocity(self) -> float:
        """v_y of the car's CG in the intermediate frame [m/s], positive to the left."""
        return self._planar_velocity()[1]

    def speed(self) -> float:
        """Horizontal speed of the car's CG [m/s]."""
        v = self._raw.subtree_linvel[self._root]
        return math.hypot(v[0], v[1])

    def yaw_rate(self) -> float:
        """Angular velocity about the earth z axis [rad/s], positive turning left."""
        return float(self._raw.cvel[self._chassis][2])

    def side_slip(self) -> float:
        """Body side-slip angle atan2(v_y, v_x) of the CG [rad]."""
        vx, vy = self._planar_velocity()
        return math.atan2(vy, max(vx, 1e-9))

    def suspension_travel(self) -> np.ndarray:
        """(4,) wheel travel per corner (fl, fr, rl, rr) [m], bump positive."""
        return self._raw.qpos[self._susp_qpos] * self._susp_scale

    def tyre_loads(self) -> np.ndarray:
        """(4,) tyre normal loads Fz per corner (fl, fr, rl, rr) [N]."""
        return self._pipe.out[:, O_FZ].copy()

    def seat_velocity(self) -> np.ndarray:
        """(3,) velocity of the driver's seat point (vehicle.comfort.SeatPoint), earth
        axes [m/s]: v_cg + omega x (R r)."""
        return np.array(self._seat_velocity())

    def _seat_velocity(self) -> tuple[float, float, float]:
        """seat_velocity in scalar arithmetic (the per-step path)."""
        d, v = self._raw, self._v
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = d.xmat[self._chassis].tolist()
        vx, vy, vz, p, q, r = d.qvel[v:v + 6].tolist()
        sx, sy, sz = self._seat
        ax = r00 * sx + r01 * sy + r02 * sz      # the arm R r, earth axes
        ay = r10 * sx + r11 * sy + r12 * sz
        az = r20 * sx + r21 * sy + r22 * sz
        wx = r00 * p + r01 * q + r02 * r         # omega, earth axes
        wy = r10 * p + r11 * q + r12 * r
        wz = r20 * p + r21 * q + r22 * r
        return (vx + wy * az - wz * ay, vy + wz * ax - wx * az, vz + wx * ay - wy * ax)

    def body_rotation(self) -> np.ndarray:
        """(3, 3) rotation of the car body, body to earth axes."""
        return self._raw.xmat[self._chassis].reshape(3, 3).copy()

    def driver_observation(self) -> dict:
        """What a vehicle.drivers.Driver observes (Simulation's observation of the car)."""
        return self.simulation.observations()[0]

    # -------------------------------------------------------------------------- copies --
    def copy(self, share_model: bool = False) -> "VehiclePhysics":
        """A new physics of the same car and road (its own model, data and tyre pipeline)
        in this state."""
        sim = self.simulation
        other = VehiclePhysics.build(self.car, sim.road, sim.model.opt.timestep,
                                     cones=self._cones)
        d = other._raw
        for name in ("qpos", "qvel", "act", "userdata"):
            getattr(d, name)[:] = getattr(self._raw, name)
        d.time = self._raw.time
        other.forward()
        return other

    # ------------------------------------------------------------------------- drawing --
    def _render_physics(self, height: int = 0, width: int = 0) -> engine.Physics:
        """The drawn model's physics, its offscreen buffer at least ``height`` x ``width``
        (rebuilt larger when a bigger picture is asked for: the buffer is cleared whole
        every frame, so it is kept no bigger than needed)."""
        if self._render is not None and (width > self._render_size[0] or
                                         height > self._render_size[1]):
            self._render.free()
            self._render = None
        if self._render is None:
            from vehicle.render.scene import build_render_model
            from vehicle.simulate import road_meta

            sim = self.simulation
            shim = types.SimpleNamespace(meta={
                "vehicle": self.params.raw, "road": road_meta(sim.road),
                "car_name": self.car.name, "timestep": sim.model.opt.timestep})
            size = (max(width, 320), max(height, 240))
            def add_chase_camera(spec):
                spec.body(f"{self.car.name}/chassis").add_camera(
                    name=CHASE_CAMERA, pos=list(CHASE_OFFSET),
                    mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
                    xyaxes=_look_axes(CHASE_OFFSET))

            rm = build_render_model(shim, cones=list(self._cones), max_width=size[0],
                                    max_height=size[1], edit=add_chase_camera)
            model = rm.model
            if model.nq != self._raw.model.nq or model.na != self._raw.model.na:
                raise RuntimeError("the drawn model's state layout differs from the physics "
                                   "model's (vehicle.build variants out of step)")
            self._render = engine.Physics(wrapper.MjData(mujoco.MjData(model)))
            self._render_size = size
        return self._render

    def render(self, height=240, width=320, camera_id=-1, **kw):
        """An RGB (or depth / segmentation) image of the car at this state, drawn from the
        visual variant of its model (module docstring); ``camera_id`` -1 is the chase
        camera, otherwise a camera of the drawn model (e.g. ``"car/driver"``)."""
        rp = self._render_physics(height, width)
        d, src = rp.data.ptr, self._raw
        d.qpos[:] = src.qpos
        d.qvel[:] = src.qvel
        d.time = src.time
        mujoco.mj_kinematics(rp.model.ptr, d)
        mujoco.mj_comPos(rp.model.ptr, d)
        mujoco.mj_camlight(rp.model.ptr, d)
        cam = CHASE_CAMERA if camera_id == -1 else camera_id
        return rp.render(height=height, width=width, camera_id=cam, **kw)

    def free(self) -> None:
        if self._render is not None:
            self._render.free()
            self._render = None
        super().free()


def _look_axes(offset) -> list[float]:
    """Camera xyaxes looking from ``offset`` towards the origin (z up in the picture)."""
    fwd = -np.asarray(offset, dtype=float)
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    return list(right) + list(up)
