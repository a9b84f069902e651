"""What each part of the car costs MuJoCo's step: variants of the sedan's physics model,
each figure a ratio to the reference floor car (bench/floor.py) measured in the same round.

Every variant is the physics model of vehicle.build with one change, stepped bare (no tyre
callback: the tyre forces of a 20 m/s cruise frozen on the wheels, the commands' ctrl
frozen too), so the figure is MuJoCo's own cost of the elements:

* lean: the model as built (brake dampers, tyre-state integrators, steer servos,
  anti-roll-bar tendons; the drive torque on qfrc_applied);
* no tyre states: the 8 integrator actuators removed (the floor of any other home of the
  slip states);
* tyre states as 4 actuators with ``actdim = 2``: MuJoCo allows ``actdim`` > 1 only for
  ``dyntype="user"``, whose state rate it zeroes unless a second process-wide callback,
  ``mjcb_act_dyn``, writes it: timed with a compiled no-op one installed;
* drive motors (old): 4 motor actuators on the spin joints for the drive torque;
* steer equalities: the steer servos replaced by stiff joint equalities (the old model);
* no steer joint: the steer hinges and servos removed (kinematic steer's floor);
* no actuators, no anti-roll bars, no joint limits: what those cost;
* visual: the drawn variant (geoms, sites, camera, floor);
* rollover guard: with ``body.rollover_guard = true`` (a chassis box and the floor plane).
"""
from __future__ import annotations

import argparse
import time

import mujoco

from floor import Rounds, floor_step_seconds, header
from vehicle import callbacks, names
from vehicle.build import build_scene
from vehicle.conventions import CORNERS
from vehicle.road import Road
from vehicle.simulate import Simulation, make_car

SPEED = 20.0
ACTDIM = "tyre states: 4 x actdim 2 (user)"


def _act_dyn_callback():
    """A compiled mjcb_act_dyn that leaves act_dot as MuJoCo zeroed it: the cost of the
    call per actuator and step (a real one would copy the kernel's state rates)."""
    import numba
    from numba import types

    @numba.cfunc(types.float64(types.voidptr, types.voidptr, types.int32))
    def act_dyn(m, d, i):
        return 0.0

    return act_dyn


def _delete_actuators(spec, fmt: str, corners=CORNERS, **kw) -> None:
    for c in corners:
        a = spec.actuator(names.full("car", fmt.format(corner=c, **kw)))
        if a is not None:
            spec.delete(a)


def variants() -> dict:
    car = make_car("sedan")

    def base(**kw):
        return build_scene([kw.pop("car", car)], Road(), **kw)[0]

    out = {"lean": base()}
    s = base()
    for ax in ("x", "y"):
        _delete_actuators(s, names.RELAX_ACTUATOR, axis=ax)
    out["no tyre states"] = s
    s = base()
    for ax in ("x", "y"):
        _delete_actuators(s, names.RELAX_ACTUATOR, axis=ax)
    for c in CORNERS:
        s.add_actuator(name=f"car/relax_{c}", target=names.full("car", c, names.SPIN_JOINT),
                       trntype=mujoco.mjtTrn.mjTRN_JOINT, dyntype=mujoco.mjtDyn.mjDYN_USER,
                       actdim=2, gainprm=[0.0] * 10, biasprm=[0.0] * 10)
    out[ACTDIM] = s
    s = base()
    for c in CORNERS:
        s.add_actuator(name=f"car/drive_motor_{c}", target=names.full("car", c, names.SPIN_JOINT),
                       trntype=mujoco.mjtTrn.mjTRN_JOINT, gainprm=[1.0] + [0.0] * 9)
    out["drive motors (old)"] = s
    s = base()
    _delete_actuators(s, names.STEER_ACTUATOR, corners=("fl", "fr"))
    for c in ("fl", "fr"):
        s.add_equality(name=f"car/steer_eq_{c}", type=mujoco.mjtEq.mjEQ_JOINT,
                       name1=names.full("car", c, names.STEER_JOINT), data=[0.0] * 12,
                       solref=[0.004, 1.0])
    out["steer equalities (old)"] = s
    s = base()
    _delete_actuators(s, names.STEER_ACTUATOR, corners=("fl", "fr"))
    for c in ("fl", "fr"):
        s.delete(s.joint(names.full("car", c, names.STEER_JOINT)))
    out["no steer joint"] = s
    s = base()
    for a in list(s.actuators):
        s.delete(a)
    out["no actuators"] = s
    s = base()
    for t in list(s.tendons):
        s.delete(t)
    out["no anti-roll bars"] = s
    s = base()
    for j in s.joints:
        j.limited = mujoco.mjtLimited.mjLIMITED_FALSE
    out["no joint limits"] = s
    out["visual"] = base(visual=True)
    out["rollover guard"] = base(car=make_car("sedan", {"body.rollover_guard": True}))
    return out


def frozen_state(sim: Simulation):
    """The cruise state after 0.3 s with the kernel's forces and ctrl, to copy into each
    variant (by joint name: the variants' layouts differ)."""
    sim.reset(speeds=SPEED)
    with callbacks.installed(sim.data, sim.pipeline):
        mujoco.mj_step(sim.model, sim.data, nstep=300)
    return sim.model, sim.data


def _copy_state(src_m, src_d, m, d) -> None:
    for j in range(m.njnt):
        name = m.joint(j).name
        k = mujoco.mj_name2id(src_m, mujoco.mjtObj.mjOBJ_JOINT, name)
        n = {0: 7, 1: 4}.get(int(m.jnt_type[j]), 1)
        nv = {0: 6, 1: 3}.get(int(m.jnt_type[j]), 1)
        d.qpos[m.jnt_qposadr[j]:m.jnt_qposadr[j] + n] = \
            src_d.qpos[src_m.jnt_qposadr[k]:src_m.jnt_qposadr[k] + n]
        d.qvel[m.jnt_dofadr[j]:m.jnt_dofadr[j] + nv] = \
            src_d.qvel[src_m.jnt_dofadr[k]:src_m.jnt_dofadr[k] + nv]
    for b in range(m.nbody):
        k = mujoco.mj_name2id(src_m, mujoco.mjtObj.mjOBJ_BODY, m.body(b).name)
        d.xfrc_applied[b] = src_d.xfrc_applied[k]
    for a in range(m.nu):
        k = mujoco.mj_name2id(src_m, mujoco.mjtObj.mjOBJ_ACTUATOR, m.actuator(a).name)
        d.ctrl[a] = src_d.ctrl[k]
    mujoco.mj_forward(m, d)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    src_m, src_d = frozen_state(Simulation(make_car("sedan")))
    models = {k: s.compile() for k, s in variants().items()}
    datas = {k: mujoco.MjData(m) for k, m in models.items()}
    act_dyn = _act_dyn_callback()
    r = Rounds(args.rounds)
    for _ in r:
        r.add("floor", floor_step_seconds(args.steps))
        for k, m in models.items():
            d = datas[k]
            _copy_state(src_m, src_d, m, d)
            if k == ACTDIM:
                mujoco.set_mjcb_act_dyn(act_dyn.ctypes)
            try:
                t0 = time.perf_counter()
                mujoco.mj_step(m, d, nstep=args.steps)
                r.add(k, (time.perf_counter() - t0) / args.steps)
            finally:
                mujoco.set_mjcb_act_dyn(None)
        r.add("floor", floor_step_seconds(args.steps))
    print(header(r))
    print(f"{'variant (bare mj_step, forces frozen)':<40}{'nu':>4}{'neq':>5}{'ngeom':>6}"
          f"{'us/step':>9}{'x floor':>9}{'x lean':>8}")
    for k, m in models.items():
        print(f"{k:<40}{m.nu:4d}{m.neq:5d}{m.ngeom:6d}{r.seconds(k) * 1e6:9.2f}"
              f"{r.ratio(k):9.2f}{r.ratio(k, 'lean'):8.2f}")


if __name__ == "__main__":
    main()
