"""Running cars: build the MuJoCo model, install the tyre callback, step, record.

Signs and channels: vehicle.conventions, vehicle.results.

    result = simulate("sedan", road=Road(...), driver=cruise(mps(20.0)), duration=5.0)
    # (vehicle.conventions.mps: km/h to m/s)

A :class:`Simulation` holds one MjModel with one car or a fleet of cars (each with its own
driver), all wheels evaluated by one compiled kernel call per step (vehicle.contact).
Stepping: ``mj_step(nstep=k - 1)`` between output samples, then ``mj_step1`` (positions,
velocities and the tyre callback at the sample instant), recording, the drivers' next
commands, ``mj_step2``.

The state at the start of a run is complete: reset and run evaluate it with mj_forward, the
tyre kernel and mj_subtreeVel, so the drivers' first observation (with ``road_load_torque``,
the wheel torque that holds the present speed), the tyre outputs and every channel's first
sample are those of the car at that instant; after a reset, the wheels' longitudinal slips
start at their steady values for the first command (``settle_slips``).

A run checks its timestep against the car's largest stable one (vehicle.stability; refused
above it) and its road against the contact model's validity (vehicle.enveloping; warned).
Divergence -- the kernel's plausibility flag (vehicle.contact, "Plausibility"), MuJoCo's
silent reset on a bad state, or any non-finite value -- raises :class:`SimulationDiverged`
naming what, where and when, with the run up to the last plausible sample.
"""
from __future__ import annotations

import json
import math
import sys
import time as _time
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from vehicle import callbacks, driver_kernel, names
from vehicle.build import BUMP_STOP_DAMPING, CarSpec, build_scene, compile_scene, set_bump_stop
from vehicle.contact import (CO_DEFL, CO_MY, DG_FLAG, DG_INDEX, DG_LIMIT, DG_QUANTITY,
                             DG_TIME, DG_VALUE,
                             H_WP, NOUT, NWP, O_DEFL, O_DRIVE, O_FZ, O_MY, O_OMEGA, O_VX,
                             OUT_COLUMNS, Q_BODY_RATE, Q_BODY_SPEED, Q_JOINT_RATE, QUANTITIES,
                             STEER_MAP_IDENTITY, WP_CKAPPA, WP_KLIN, TyrePipeline,
                             WheelBinding)
from vehicle.contact import run
from vehicle.contact.layout import NRB
from vehicle.conventions import CORNER_AXLE, CORNER_SIDE, CORNERS, GRAVITY
from vehicle.derived import derive
from vehicle.driver_kernel import driver_command
from vehicle.drivers import Driver
from vehicle.limits import check_run
from vehicle.params import VehicleParams, load_preset
from vehicle.post_channels import CornerRates, camber, corner_rates, suspension_forces
from vehicle.results import CORNER_QUANTITIES, Result
from vehicle.road import Road
from vehicle.tyres import make_tyre
from vehicle.formulas import effective_rolling_radius
from vehicle.contact.car_constants import CarConstants

FRONT = [i for i, axle in enumerate(CORNER_AXLE) if axle == 0]   # the steered corners
#: the observation's fields in vehicle.driver_kernel.driver_command's argument order
_OBS = ("t", "x", "y", "yaw", "vx", "vy", "yaw_rate", "road_load_torque")
_STABILITY: dict = {}   # stability analyses by car, timestep and grade (Simulation.stability)
_BAD_WARNINGS = (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQPOS,
                 mujoco.mjtWarning.mjWARN_BADQVEL)


class SimulationDiverged(RuntimeError):
    """The state became invalid or left its plausible range.

    ``time`` is when; ``quantity``, ``where`` (corner, joint or car), ``value`` and ``limit``
    say what (None when MuJoCo's own reset or a non-finite state was the sign); ``state`` is
    the last plausible sample (time, qpos, qvel, act) and ``results`` the run up to it (a
    Result per car, or None when not even the first sample was plausible)."""

    def __init__(self, message: str, time: float, state: dict, quantity=None, where=None,
                 value=None, limit=None, results=None):
        super().__init__(message)
        self.time = time
        self.state = state
        self.quantity, self.where, self.value, self.limit = quantity, where, value, limit
        self.results = results

    def save(self, directory) -> Path:
        """Write the run up to the last plausible sample (the result files, when there are
        any), ``diverged.json`` (what, where, when) and ``last_plausible_state.npz`` into
        ``directory``."""
        from vehicle.results import write_json

        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        if self.results:
            self.results[0].save(out) if len(self.results) == 1 else [
                r.save(out / f"car{k}") for k, r in enumerate(self.results)]
        write_json(out / "diverged.json", {
            "message": str(self), "time": self.time, "quantity": self.quantity,
            "where": self.where, "value": self.value, "limit": self.limit,
            "last_plausible_time": self.state.get("time") if self.state else None})
        if self.state:
            np.savez_compressed(out / "last_plausible_state.npz",
                                **{k: np.asarray(v) for k, v in self.state.items()})
        return out


@dataclass
class CarIndex:
    """Where one car of a Simulation lives in the compiled model (``Simulation.car_index``):
    body ids (its subtree root and chassis), the free joint's qpos and dof addresses, its
    wheels' slice of ``Simulation.wheels``, the suspension joints' qpos addresses and their
    scale to wheel travel [m per joint unit], its mass [kg], parameters and tyre."""

    root: int
    chassis: int
    free_qpos: int
    free_dof: int
    wheel_slice: slice
    susp_qpos: np.ndarray
    susp_scale: np.ndarray
    mass: float
    params: VehicleParams
    tyre: object
    twist_qpos: int = -1


class Simulation:
    """One MuJoCo model holding ``cars`` on ``road``; see the module docstring."""

    def __init__(self, cars: CarSpec | list[CarSpec], road: Road | None = None,
                 timestep: float = 0.001, lateral_spacing: float = 6.0):
        cars = [cars] if isinstance(cars, CarSpec) else list(cars)
        if len({c.name for c in cars}) != len(cars):
            raise ValueError("every car of a simulation needs its own name")
        if not 0 < timestep <= 0.01:
            raise ValueError(f"timestep = {timestep}: must lie in (0, 0.01] s")
        self.road = road or Road()
        self.cars = cars
        self.spec, self.patches = build_scene(cars, self.road, lateral_spacing,
                                              timestep=timestep)
        self.model: mujoco.MjModel = compile_scene(self.spec)
        self.data: mujoco.MjData = mujoco.MjData(self.model)
        self._physics = None
        self.car_index: list[CarIndex] = []
        wheels, car_rows, tyres = [], [], []
        m = self.model

        def find(kind, n, required=True):
            i = mujoco.mj_name2id(m, kind, n)
            if i < 0 and required:
                raise KeyError(f"no {kind.name[6:].lower()} {n!r} in the compiled model")
            return i

        O = mujoco.mjtObj
        for k, spec in enumerate(cars):
            p = spec.name
            chassis = find(O.mjOBJ_BODY, names.full(p, names.CHASSIS))
            root = int(m.body_rootid[chassis])
            free = int(m.body_jntadr[root])
            d = derive(spec.params, spec.tyre)
            susp, susp_scale = [], []
            first = len(wheels)
            for i, corner in enumerate(CORNERS):
                jsusp = find(O.mjOBJ_JOINT, names.full(p, corner, names.SUSPENSION_JOINT))
                jspin = find(O.mjOBJ_JOINT, names.full(p, corner, names.SPIN_JOINT))
                susp.append(m.jnt_qposadr[jsusp])
                # a linkage corner's "suspension" joint is its lower-arm hinge [rad]
                susp_scale.append(_travel_scale(spec.params, spec.tyre, CORNER_AXLE[i]))

                def act(fmt, **kw):
                    return find(O.mjOBJ_ACTUATOR, names.full(p, fmt.format(corner=corner, **kw)))

                ax, ay = act(names.RELAX_ACTUATOR, axis="x"), act(names.RELAX_ACTUATOR, axis="y")
                if m.actuator_actadr[ay] != m.actuator_actadr[ax] + 1:
                    raise RuntimeError("tyre state activations are not adjacent")
                steer = {}
                if CORNER_AXLE[i] == 0:
                    steer = _steer_binding(m, spec, p, corner, CORNER_SIDE[i])
                wheels.append(WheelBinding(
                    car=k, corner=corner, side=CORNER_SIDE[i], axle=CORNER_AXLE[i],
                    upright=find(O.mjOBJ_BODY, names.full(p, corner, names.UPRIGHT)),
                    wheel=find(O.mjOBJ_BODY, names.full(p, corner, names.WHEEL)), root=root,
                    spin_dof=int(m.jnt_dofadr[jspin]), act_adr=int(m.actuator_actadr[ax]),
                    ctrl_x=ax, ctrl_y=ay, brake=act(names.BRAKE_ACTUATOR), **steer))
                tyres.append(spec.tyre)
            prm = spec.params
            car_rows.append(CarConstants.of(prm, d))
            jt = find(O.mjOBJ_JOINT, names.full(p, names.TWIST_JOINT), required=False)
            self.car_index.append(CarIndex(
                root=root, chassis=chassis, free_qpos=int(m.jnt_qposadr[free]),
                free_dof=int(m.jnt_dofadr[free]), wheel_slice=slice(first, len(wheels)),
                susp_qpos=np.array(susp), susp_scale=np.array(susp_scale),
                mass=float(m.body_subtreemass[root]), params=prm,
                tyre=spec.tyre, twist_qpos=int(m.jnt_qposadr[jt]) if jt >= 0 else -1))
        patch_geoms = [find(O.mjOBJ_GEOM, names.ROAD_PATCH.format(index=k))
                       for k in range(len(self.patches))]
        # the travel stops at the file's rate in N/m (vehicle.build.set_bump_stop)
        for ci in self.car_index:
            for i, q in enumerate(ci.susp_qpos):
                axle = ci.params.axles[CORNER_AXLE[i]]
                set_bump_stop(m, int(np.flatnonzero(m.jnt_qposadr == q)[0]),
                              axle.bump_stop_rate, BUMP_STOP_DAMPING, float(ci.susp_scale[i]))
        self.wheels = wheels
        self.pipeline = TyrePipeline(m, self.data, wheels, car_rows, tyres, self.road,
                                     patch_geoms)
        if not self.pipeline.python_tyres:
            # the process-wide C callback is compiled once per process (~1 s); doing it
            # here keeps it out of the first run's wall time and real-time factor
            from vehicle.contact import compiled_callback

            compiled_callback()
        self.reset()

    @property
    def physics(self):
        """dm_control's Physics on this simulation's own MjModel and MjData (named access,
        ``physics.named.data.qpos['car/fl/suspension']``), created on first use."""
        if self._physics is None:
            from dm_control.mujoco import Physics
            from dm_control.mujoco.wrapper import MjData as _WrappedData

            self._physics = Physics(_WrappedData(self.data))
        return self._physics

    def pipeline_for(self, data: mujoco.MjData) -> TyrePipeline:
        """The tyre pipeline of another MjData of this model (threads, ``mujoco.rollout``):
        install it with ``vehicle.callbacks.installed(data, pipeline)``; its commands are
        its own ``pipeline.cmd`` rows (``data.userdata``). It has the kernel's tables as they
        are now, travel limits included."""
        if not getattr(self, "_limits_set", False):
            self.install_travel_limits()
        return self.pipeline.for_data(data)

    # -------------------------------------------------------------------------------------
    @property
    def n_cars(self) -> int:
        return len(self.cars)

    def reset(self, speeds=0.0, x0=0.0) -> None:
        """Back to the design position, rolling freely at ``speeds`` [m/s] (per car or one).

        On a graded road the car is placed on the slope: its design (flat-road) pose rotated
        by the slope angle about the ground point below the CG, moving along the slope.
        Commands are cleared (they live in MjData: vehicle.contact).
        """
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        speeds = np.broadcast_to(np.asarray(speeds, dtype=float), (self.n_cars,))
        x0 = np.broadcast_to(np.asarray(x0, dtype=float), (self.n_cars,))
        theta = math.atan(self.road.grade)
        for k, ci in enumerate(self.car_index):
            h = ci.params.cg_height
            q = ci.free_qpos
            d.qpos[q] = x0[k] - h * math.sin(theta)
            d.qpos[q + 2] = self.road.grade * x0[k] + h * math.cos(theta)
            d.qpos[q + 3:q + 7] = (math.cos(-theta / 2), 0.0, math.sin(-theta / 2), 0.0)
            d.qvel[ci.free_dof] = speeds[k] * math.cos(theta)
            d.qvel[ci.free_dof + 2] = speeds[k] * math.sin(theta)
            dd = derive(ci.params, ci.tyre)
            for w in range(ci.wheel_slice.start, ci.wheel_slice.stop):
                wb = self.wheels[w]
                ad = (dd.front, dd.rear)[wb.axle]
                r_e = effective_rolling_radius(ci.tyre.unloaded_radius,
                                               ad.static_tyre_deflection)
                d.qvel[wb.spin_dof] = speeds[k] / r_e
        self.pipeline.set_command(0.0, 0.0, 0, 0, 0, 0, 0, 0)
        self.pipeline.out[:] = 0.0
        self.forward()
        self._fresh = True

    def settle_slips(self, cmd: np.ndarray) -> None:
        """After :meth:`reset`: every wheel's longitudinal slip at its steady value for the
        first command, so that a car driven at its start speed starts in equilibrium (a
        rolling wheel's torques balance, T + My = Fx r with r the loaded radius, in the
        linear range of the tyre). The deflection state u_x = sigma_kappa kappa and the spin
        Omega = V_x (1 + kappa) / R_e agree, so the states do not move. Cars that brake at
        the start, or are slower than the low-speed range, keep their free-rolling state."""
        m, d = self.model, self.data
        out = self.pipeline.out
        self.pipeline.set_command(d.time, d.time, *np.repeat(cmd.T, 2, axis=0))
        self.forward()
        for w, wb in enumerate(self.wheels):
            ci = self.car_index[wb.car]
            vx = out[w, O_VX]
            if cmd[wb.car, 2] > 0.0 or abs(vx) < ci.params["tyre.low_speed"] \
                    or out[w, O_FZ] <= 0.0:
                continue
            r0 = ci.tyre.unloaded_radius
            fx = (out[w, O_DRIVE] + out[w, O_MY]) / (r0 - out[w, O_DEFL])
            row = self.pipeline.fw[self.pipeline.iw[H_WP] + w * NWP:]
            lim = row[WP_KLIN] * out[w, O_FZ]   # the slip of the peak force, linearly
            kappa = max(-lim, min(lim, fx / row[WP_CKAPPA]))
            sigma = float(np.asarray(ci.tyre.relaxation_lengths(out[w, O_FZ], wb.side))
                          .reshape(-1)[0])
            d.act[wb.act_adr] = sigma * kappa
            omega_body = out[w, O_OMEGA] - d.qvel[wb.spin_dof]
            d.qvel[wb.spin_dof] = (abs(vx) * kappa + vx) / effective_rolling_radius(r0, out[w, O_DEFL]) \
                - omega_body
        self.forward()

    def forward(self) -> None:
        """Everything derived from the state, as the run's first sample and the drivers'
        first observation read it: mj_forward with the tyre kernel (positions, velocities,
        tyre forces, accelerations) and the subtree velocities (``subtree_linvel``, the CG
        velocity), which mj_forward leaves uncomputed."""
        with callbacks.installed(self.data, self.pipeline):
            mujoco.mj_forward(self.model, self.data)
        mujoco.mj_subtreeVel(self.model, self.data)

    def _diverged(self, reason: str, t_bad: float, rec, g: int, **what):
        """The exception for a run that went bad at ``t_bad``; ``g`` the last plausible
        sample (-1: none), ``rec`` the recorded buffers."""
        state, results = {}, None
        if g >= 0:
            state = {"time": float(rec["t"][g]), "qpos": rec["qpos"][g].copy(),
                     "qvel": rec["qvel"][g].copy(), "act": rec["act"][g].copy()}
            results = self._results(rec, g + 1, wall=math.nan, warnings={})
            for r in results:
                r.meta["diverged"] = reason
        last = (f"the last plausible sample is t = {state['time']:.4f} s (max |qvel| "
                f"{np.max(np.abs(state['qvel'])):.3g})" if state else
                "no sample before it was plausible")
        return SimulationDiverged(f"simulation diverged at t = {t_bad:.4f} s: {reason}; {last}",
                                  t_bad, state, results=results, **what)

    def _implausible(self, rec, s: int) -> SimulationDiverged:
        """The exception for the kernel's plausibility flag (vehicle.contact)."""
        diag = self.pipeline.diag
        q = int(diag[DG_QUANTITY])
        index = int(diag[DG_INDEX])
        if q == Q_JOINT_RATE:
            where = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_JOINT,
                                      int(self.model.dof_jntid[index])) or f"dof {index}"
        else:
            wb = self.wheels[index]
            where = (f"{self.cars[wb.car].name} {wb.corner}" if q != Q_BODY_SPEED and
                     q != Q_BODY_RATE else self.cars[wb.car].name)
        t_bad, value, limit = float(diag[DG_TIME]), float(diag[DG_VALUE]), float(diag[DG_LIMIT])
        reason = (f"{QUANTITIES[q]} {value:.4g} at {where} beyond its plausible limit "
                  f"{limit:.4g}")
        g = s - 1
        while g >= 0 and rec["t"][g] >= t_bad:
            g -= 1
        return self._diverged(reason, t_bad, rec, g, quantity=QUANTITIES[q], where=where,
                              value=value, limit=limit)

    def observations(self) -> list[dict]:
        """Every car's observation (drivers: vehicle.drivers); ``road_load_torque`` is the
        wheel torque that holds the present speed: the tyres' rolling-resistance moments and
        the weight's component along the body's x axis at the loaded radius."""
        d = self.data
        car_out = self.pipeline.car_out.tolist()
        obs = []
        for k, ci in enumerate(self.car_index):
            q = d.xquat[ci.chassis]
            yaw = math.atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] ** 2 + q[3] ** 2))
            v = d.subtree_linvel[ci.root]
            c, s = math.cos(yaw), math.sin(yaw)
            pos = d.xpos[ci.chassis]
            my, defl = car_out[k][CO_MY], car_out[k][CO_DEFL]
            road_load = -my + ci.mass * GRAVITY * float(d.xmat[ci.chassis, 6]) * (
                ci.tyre.unloaded_radius - defl)
            obs.append({"t": d.time, "x": pos[0], "y": pos[1], "yaw": yaw,
                        "vx": c * v[0] + s * v[1], "vy": -s * v[0] + c * v[1],
                        "yaw_rate": d.cvel[ci.chassis][2], "road_load_torque": road_load})
        return obs

    def stability(self):
        """The stability analysis of this car (vehicle.stability: highest natural frequency,
        largest stable timestep), computed once per car and timestep in a process."""
        from vehicle import stability

        key = (tuple((json.dumps(c.params.raw, sort_keys=True, default=str),
                      type(c.tyre).__name__, json.dumps(c.tyre.describe(), sort_keys=True,
                                                        default=str)) for c in self.cars),
               self.model.opt.timestep, self.road.grade)
        if key not in _STABILITY:
            _STABILITY[key] = stability.analyse(self)
        return _STABILITY[key]

    def _check_timestep(self) -> dict:
        """Refuse a timestep above the largest stable one (vehicle.stability); a car that no
        timestep integrates stably is only warned about. Returns the analysis for the
        result's metadata."""
        from vehicle.stability import UnstableTimestep

        st = self.stability()
        dt, limit = self.model.opt.timestep, st.timestep_limit
        info = {"largest_stable_timestep_s": None if math.isinf(limit) else limit,
                "highest_natural_frequency_hz": st.highest.frequency_hz,
                "limiting_mode": st.limiting.label}
        if limit <= 0.0:
            info["warning"] = st.describe()
            print(f"vehicle: warning: {st.describe()}", file=sys.stderr)
        elif dt > limit:
            raise UnstableTimestep(
                f"timestep {dt * 1000:.4g} ms is above the largest stable timestep "
                f"{limit * 1000:.4g} ms of this car ({st.limiting.kind} mode "
                f"'{st.limiting.label}', {st.limiting.frequency_hz:.1f} Hz; highest natural "
                f"frequency {st.highest.frequency_hz:.1f} Hz): use a timestep of at most "
                f"{limit * 1000:.4g} ms (vehicle.stability)")
        return info

    def install_travel_limits(self) -> None:
        """The kernel's plausible travel of each wheel: its stops (the suspension joint's
        range) widened by what a stop yields under the largest load a tyre can carry, its
        stiffness times its radius (the tyre's own deflection limit)."""
        m = self.model
        qadr, scale, lo, hi = [], [], [], []
        for ci in self.car_index:
            for i, w in enumerate(range(ci.wheel_slice.start, ci.wheel_slice.stop)):
                q = int(ci.susp_qpos[i])
                j = int(np.flatnonzero(m.jnt_qposadr == q)[0])
                sc = float(ci.susp_scale[i])
                qadr.append(q)
                scale.append(sc)
                axle = ci.params.axles[CORNER_AXLE[i]]
                if m.jnt_limited[j]:
                    r = np.sort(m.jnt_range[j] * sc)
                    give = ci.tyre.vertical_stiffness * ci.tyre.unloaded_radius / \
                        axle.bump_stop_rate
                    lo.append(r[0] - give)
                    hi.append(r[1] + give)
                else:
                    lo.append(-math.inf)
                    hi.append(math.inf)
        self.pipeline.set_travel_limits(qadr, scale, lo, hi)
        self._limits_set = True

    def run(self, duration: float, drivers: Driver | list[Driver], output_dt: float = 0.005,
            record_states: bool = True, allow_unstable_timestep: bool = False,
            compiled_drivers: bool = True) -> Result | list[Result]:
        """Simulate ``duration`` seconds from the current state; one Result per car.

        A timestep above the car's largest stable one is refused (vehicle.stability
        .UnstableTimestep) unless ``allow_unstable_timestep``. Every step the kernel checks
        the state's plausibility (vehicle.contact, "Plausibility"); a run that leaves it, or
        that MuJoCo resets, raises :class:`SimulationDiverged` naming what, where and when,
        with the run up to the last plausible sample.

        Drivers made of the shipped pieces run inside the compiled step together with the
        sampling (vehicle.contact.run; the same numbers as the Python loop, to the last bit);
        any other driver, or ``compiled_drivers=False``, runs in a Python loop that samples
        every ``output_dt``."""
        m, d = self.model, self.data
        drivers = [drivers] if isinstance(drivers, Driver) else list(drivers)
        if len(drivers) != self.n_cars:
            raise ValueError(f"{len(drivers)} drivers for {self.n_cars} cars")
        if len({id(drv) for drv in drivers}) != len(drivers):
            raise ValueError("the same Driver object is given for two cars: a driver keeps "
                             "controller state (integrators, rate limits); pass one per car")
        stability_info = {} if allow_unstable_timestep else self._check_timestep()
        if not getattr(self, "_limits_set", False):
            self.install_travel_limits()
        validity = self.contact_validity()
        dt = m.opt.timestep
        k_steps = max(1, int(round(output_dt / dt)))
        out_dt = k_steps * dt
        n = int(round(duration / out_dt)) + 1
        nw = len(self.wheels)
        for k, drv in enumerate(drivers):
            drv.reset(self.car_index[k].mass, self.car_index[k].tyre.unloaded_radius)
        encoded = self._encoded(drivers) if compiled_drivers else None
        pipe = self.pipeline
        t_start = d.time
        # the state may have been set by hand since reset (a pose on a slope, say)
        self.forward()
        obs = self.observations()
        if encoded is None:
            cmd_prev = np.array([drv.command(t_start, o) for drv, o in zip(drivers, obs)],
                                float)
        else:
            cmd_prev = np.array([driver_command(tab, st, t_start, *(o[f] for f in _OBS))
                                 for (tab, st), o in zip(encoded, obs)], float)
        if getattr(self, "_fresh", False):
            self.settle_slips(cmd_prev)
        self._fresh = False
        pipe.set_command(t_start, t_start + out_dt, *np.repeat(cmd_prev.T, 2, axis=0))
        pipe.diag[:] = 0.0
        wall0 = _time.perf_counter()
        meta = {"record_states": record_states, "out_dt": out_dt, "t_start": t_start}
        if encoded is None:
            rec = self._run_python(drivers, n, k_steps, out_dt, t_start, cmd_prev, meta)
        else:
            rec = self._run_compiled(encoded, n, k_steps, out_dt, t_start, meta)
        rec_t, rec_out, rec_qvel = rec["t"], rec["out"], rec["qvel"]
        wall = _time.perf_counter() - wall0
        finite = np.isfinite(rec_qvel).all(axis=1) & np.isfinite(rec_out).all(axis=(1, 2))
        if not finite.all():
            bad = int(np.argmax(~finite))
            raise self._diverged("non-finite state or tyre force", float(rec_t[bad]), rec,
                                 bad - 1)
        warnings = {mujoco.mjtWarning(i).name: int(d.warning[i].number)
                    for i in range(len(d.warning)) if d.warning[i].number}
        results = self._results(rec, n, wall, warnings)
        for r, v in zip(results, validity):
            r.meta["stability"] = stability_info
            r.meta["contact_validity"] = v
        return results[0] if self.n_cars == 1 else results

    def _encoded(self, drivers) -> list | None:
        """Each car's driver as compiled tables (vehicle.driver_kernel.encode), or None when
        one of them is Python only (a user's own class), the integrator evaluates the callback
        more than once per step (RK4)."""
        if self.model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4:
            return None
        encoded = [driver_kernel.encode(drv, ci.mass, ci.tyre.unloaded_radius)
                   for drv, ci in zip(drivers, self.car_index)]
        return None if any(e is None for e in encoded) else encoded

    def _check_clock(self, expected: float, tol: float) -> bool:
        """False when MuJoCo has reset the data (its time is not where the steps put it)."""
        return abs(self.data.time - expected) <= tol

    def _reset_reason(self) -> str:
        bad = {mujoco.mjtWarning(w).name: int(self.data.warning[w].number)
               for w in _BAD_WARNINGS}
        return f"MuJoCo reset the data ({bad})"

    def _run_compiled(self, encoded, n, k_steps, out_dt, t_start, meta) -> dict:
        """The run with the drivers and the sampling inside the step kernel
        (vehicle.contact.run): ``mj_step`` in chunks of about 0.25 s, then the last sample's
        ``mj_step1``, as the Python loop ends."""
        m, d, pipe = self.model, self.data, self.pipeline
        dt = m.opt.timestep
        tol = 0.25 * dt
        cars = [{"chassis": ci.chassis, "root": ci.root, "mass": ci.mass,
                 "radius": ci.tyre.unloaded_radius} for ci in self.car_index]
        nw = len(self.wheels)
        pipe._mbuf = run.run_buffer(cars, encoded, n, t_start, out_dt, tol, nw, m.nq, m.nv,
                                    m.na)
        total = (n - 1) * k_steps
        chunk = max(1, int(round(0.25 / out_dt))) * k_steps
        done, failure = 0, None
        try:
            with callbacks.installed(d, pipe):
                while done < total and failure is None:
                    step = min(chunk, total - done)
                    mujoco.mj_step(m, d, nstep=step)
                    done += step
                    if pipe.diag[DG_FLAG] != 0.0:
                        failure = "flag"
                    elif not self._check_clock(t_start + done * dt, tol):
                        failure = "reset"
                if failure is None:
                    mujoco.mj_step1(m, d)
                    if pipe.diag[DG_FLAG] != 0.0:
                        failure = "flag"
            mbuf = pipe._mbuf
        finally:
            pipe._mbuf = np.zeros(NRB)
        rec = run.records(mbuf, self.n_cars, nw, m.nq, m.nv, m.na)
        rec.update(meta)
        s = run.samples_taken(mbuf)
        if failure == "flag":
            raise self._implausible(rec, s)
        if failure == "reset" or s != n:
            raise self._diverged(self._reset_reason(), t_start + s * out_dt, rec, s - 1)
        return rec

    def _run_python(self, drivers, n, k_steps, out_dt, t_start, cmd_prev, meta) -> dict:
        """The run with Python drivers: the state sampled and the drivers called every
        ``out_dt`` between ``mj_step1`` and ``mj_step2``."""
        m, d, pipe = self.model, self.data, self.pipeline
        nw = len(self.wheels)
        rec = {"t": np.empty(n), "out": np.empty((n, nw, NOUT)), "qpos": np.empty((n, m.nq)),
               "qvel": np.empty((n, m.nv)), "act": np.empty((n, m.na)),
               "cg": np.empty((n, self.n_cars, 3)), "cgvel": np.empty((n, self.n_cars, 3)),
               "cmd": np.empty((n, self.n_cars, 3)), **meta}
        rec_t, rec_out, rec_qpos, rec_qvel = rec["t"], rec["out"], rec["qpos"], rec["qvel"]
        rec_act, rec_cg, rec_cgvel, rec_cmd = rec["act"], rec["cg"], rec["cgvel"], rec["cmd"]
        roots = np.array([ci.root for ci in self.car_index])
        cmd_tab = pipe.cmd
        diag = pipe.diag
        # MuJoCo resets the data (time back to 0) when the state goes bad, so a sample whose
        # time is not where the clock says it must be is the sign of divergence.
        tol = 0.25 * m.opt.timestep
        with callbacks.installed(d, pipe):
            for s in range(n):
                if s > 0 and k_steps > 1:
                    mujoco.mj_step(m, d, nstep=k_steps - 1)
                mujoco.mj_step1(m, d)
                if diag[DG_FLAG] != 0.0:
                    raise self._implausible(rec, s)
                if not self._check_clock(t_start + s * out_dt, tol):
                    raise self._diverged(self._reset_reason(), t_start + s * out_dt, rec,
                                         s - 1)
                mujoco.mj_subtreeVel(m, d)
                rec_t[s] = d.time
                rec_out[s] = pipe.out
                rec_qpos[s] = d.qpos
                rec_qvel[s] = d.qvel
                rec_act[s] = d.act
                rec_cg[s] = d.subtree_com[roots]
                rec_cgvel[s] = d.subtree_linvel[roots]
                rec_cmd[s] = cmd_prev
                if s == n - 1:
                    break
                t_next = d.time + out_dt
                obs = self.observations()
                cmd_next = np.array([drv.command(t_next, o) for drv, o in zip(drivers, obs)],
                                    float)
                cmd_tab[:, 0] = d.time
                cmd_tab[:, 1] = t_next
                cmd_tab[:, 2::2] = cmd_prev
                cmd_tab[:, 3::2] = cmd_next
                cmd_prev = cmd_next
                mujoco.mj_step2(m, d)
        return rec

    def contact_validity(self) -> list[dict]:
        """Per car, where its contact model is valid on this road (vehicle.enveloping
        .contact_validity); the first call warns on the console about a road beyond it."""
        if getattr(self, "_validity", None) is None:
            from vehicle.enveloping import contact_validity

            self._validity = [contact_validity(self.road, c.params, c.tyre) for c in self.cars]
            for c, v in zip(self.cars, self._validity):
                if not v["valid"]:
                    print(f"vehicle: warning: {c.name}: {v['message']}", file=sys.stderr)
        return self._validity

    def _results(self, rec: dict, n: int, wall: float, warnings: dict) -> list[Result]:
        """One Result per car from the first ``n`` recorded samples."""
        t = rec["t"][:n]
        t_start, out_dt = rec["t_start"], rec["out_dt"]
        qpos, qvel, out = rec["qpos"][:n], rec["qvel"][:n], rec["out"][:n]
        states = {"time": t, "qpos": qpos, "qvel": qvel, "act": rec["act"][:n]} \
            if rec["record_states"] else {}
        results = []
        for k, ci in enumerate(self.car_index):
            q0, v0 = ci.free_qpos, ci.free_dof
            joints = [int(np.flatnonzero(self.model.jnt_qposadr == q)[0]) for q in ci.susp_qpos]
            susp_dof = self.model.jnt_dofadr[joints]   # the travel rates (post_channels)
            ch = _channels(t, out[:, ci.wheel_slice], qpos[:, q0:q0 + 3],
                           qpos[:, q0 + 3:q0 + 7], qvel[:, v0 + 3:v0 + 6], rec["cg"][:n, k],
                           rec["cgvel"][:n, k], qpos[:, ci.susp_qpos] * ci.susp_scale,
                           rec["cmd"][:n, k], ci.mass, ci.params.cg_height,
                           ci.params["steering.ratio"], qvel[:, susp_dof] * ci.susp_scale,
                           corner_rates(ci.params, ci.tyre))
            if ci.twist_qpos >= 0:
                ch["body_twist"] = qpos[:, ci.twist_qpos].copy()
            meta = {"vehicle": ci.params.raw, "car_name": self.cars[k].name, "car_index": k,
                    "tyre": ci.tyre.describe(), "road": road_meta(self.road),
                    "timestep": self.model.opt.timestep, "output_dt": out_dt,
                    "duration": float(t[-1] - t_start), "wall_time_s": wall,
                    "realtime_factor": (t[-1] - t_start) / wall if wall > 0 else math.inf,
                    "mujoco_warnings": warnings, "n_cars_in_model": self.n_cars}
            results.append(Result(channels=ch, meta=meta, states=states))
        return results


def _travel_scale(params: VehicleParams, tyre, axle: int) -> float:
    """Wheel travel [m] per unit of the corner's suspension joint: 1 for the equivalent
    slide, 1 / travel_rate for a linkage corner's travel joint (vehicle.linkage.car)."""
    if params.axles[axle].type not in names.LINKAGE_TYPES:
        return 1.0
    from vehicle.linkage.car import travel_scale

    return travel_scale(params, tyre, axle)


def _steer_binding(m, spec: CarSpec, prefix: str, corner: str, side: int) -> dict:
    """How the kernel steers a front corner (vehicle.contact.WheelBinding's steer fields):
    its steer actuator (vehicle.build) with the identity map (an equivalent corner's hinge
    servo) or, on a linkage corner, the road-wheel-angle -> tie-rod-length quintic."""
    act = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR,
                            names.full(prefix, names.STEER_ACTUATOR.format(corner=corner)))
    if act < 0:
        raise KeyError(f"no steer actuator for {prefix}/{corner} in the compiled model")
    if spec.params.front.type not in names.LINKAGE_TYPES:
        return {"steer": act, "steer_map": STEER_MAP_IDENTITY}
    from vehicle.linkage.car import axle_setup

    setup = axle_setup(spec.params, spec.tyre, 0)
    return {"steer": act, "steer_map": setup.steer_map[0 if side > 0 else 1]}


def road_meta(road: Road) -> dict:
    from vehicle.roughness import to_dict

    meta = {"grade": road.grade, "friction": road.friction, "width": road.width,
            "tolerance": road.tolerance, "length": road.length,
            "features": [{k: (None if isinstance(v, float) and math.isinf(v) else v)
                          for k, v in f.__dict__.items()} for f in road.features]}
    if road.roughness is not None:
        meta["roughness"] = to_dict(road.roughness)
    return meta


def _channels(t, out, pos, quat, angvel, cg, cgvel, susp, cmd, mass, cg_height,
              steering_ratio, susp_rate, rates: CornerRates) -> dict:
    """Channel arrays from the recorded buffers (vehicle.results defines each; those
    computed from the others after the run: vehicle.post_channels)."""
    w, x, y, z = quat.T
    yaw = np.unwrap(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1, 1))
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    c, s = np.cos(yaw), np.sin(yaw)
    vx = c * cgvel[:, 0] + s * cgvel[:, 1]
    vy = -s * cgvel[:, 0] + c * cgvel[:, 1]
    col = {n: i for i, n in enumerate(OUT_COLUMNS)}
    force = out[:, :, [col["fwx"], col["fwy"], col["fwz"]]].sum(axis=1)
    acc = force / mass + np.array([0.0, 0.0, -GRAVITY])
    ax = c * acc[:, 0] + s * acc[:, 1]
    ay = -s * acc[:, 0] + c * acc[:, 1]
    # body angular velocity -> earth z component (yaw rate)
    R = _quat_to_mat(quat)
    omega_world = np.einsum("nij,nj->ni", R, angvel)
    # the body point on the ground below the total CG (on the roll axis of the equivalent
    # suspension): its velocity has no part from the CG's swing in roll and pitch
    arm = -(cg[:, 2:3] - pos[:, 2:3] + cg_height) * R[:, :, 2]
    vg = cgvel + np.cross(omega_world, arm)
    vgx = c * vg[:, 0] + s * vg[:, 1]
    vgy = -s * vg[:, 0] + c * vg[:, 1]
    ch = {
        "time": t.copy(), "x": pos[:, 0].copy(), "y": pos[:, 1].copy(), "z": pos[:, 2].copy(),
        "heave": pos[:, 2] - cg_height, "yaw": yaw, "pitch": pitch, "roll": roll,
        "vx": vx, "vy": vy, "speed": np.hypot(vx, vy), "ax": ax, "ay": ay,
        "yaw_rate": omega_world[:, 2], "roll_rate": angvel[:, 0].copy(),
        "pitch_rate": angvel[:, 1].copy(), "side_slip": np.arctan2(vy, np.maximum(vx, 1e-9)),
        "side_slip_ground": np.arctan2(vgy, np.maximum(vgx, 1e-9)),
        "steer": out[:, FRONT, col["steer"]].mean(axis=1), "steer_command": cmd[:, 0].copy(),
        "steering_wheel_angle": cmd[:, 0] * steering_ratio,
        "drive_command": cmd[:, 1].copy(), "brake_command": cmd[:, 2].copy(),
    }
    for i, corner in enumerate(CORNERS):
        ch[f"travel_{corner}"] = susp[:, i].copy()
        for q in CORNER_QUANTITIES[1:]:   # after "travel"
            ch[f"{q}_{corner}"] = out[:, i, col[q]].copy()
        if CORNER_AXLE[i] == 0:
            ch[f"steer_command_{corner}"] = out[:, i, col["steer_command"]].copy()
    ch["az"] = acc[:, 2].copy()
    ch.update(suspension_forces(rates, susp, susp_rate))
    ch.update(camber(R, out[:, :, [col["nx"], col["ny"], col["nz"]]], out[:, :, col["gamma"]],
                     out[:, :, col["steer"]]))
    return ch


def _quat_to_mat(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def make_car(vehicle: "str | VehicleParams | CarSpec" = "sedan", overrides=None, tyre=None,
             name: str | None = None) -> CarSpec:
    """A CarSpec from a preset name, parameters or another CarSpec (kept, with its tyre,
    unless ``overrides``, ``tyre`` or ``name`` change it)."""
    if isinstance(vehicle, CarSpec):
        if not overrides and tyre is None and name is None:
            return vehicle
        params = vehicle.params.with_overrides(overrides) if overrides else vehicle.params
        return CarSpec(params=params, tyre=tyre if tyre is not None else (
            vehicle.tyre if not overrides else make_tyre(params)), name=name or vehicle.name)
    params = load_preset(vehicle, overrides) if isinstance(vehicle, str) else (
        vehicle.with_overrides(overrides) if overrides else vehicle)
    return CarSpec(params=params, tyre=tyre if tyre is not None else make_tyre(params),
                   name=name or "car")


def simulate(vehicle: "str | VehicleParams | CarSpec" = "sedan", *, road: Road | None = None,
             driver: Driver | None = None, duration: float = 5.0, speed: float = 0.0,
             timestep: float = 0.001, output_dt: float = 0.005, overrides=None, tyre=None,
             x0: float = 0.0) -> Result:
    """Simulate one car (a preset name, VehicleParams or a CarSpec from :func:`make_car`);
    see :class:`Simulation` for fleets and repeated runs. The run's size is checked first
    (vehicle.limits)."""
    car = make_car(vehicle, overrides, tyre)
    check_run(duration, timestep, output_dt, 1, car.params, car.tyre)
    sim = Simulation(car, road, timestep)
    sim.reset(speeds=speed, x0=x0)
    return sim.run(duration, driver or Driver(), output_dt)
