"""The suite's environment step against a bare ``mj_step`` of the same model.

Per task (vehicle.suite): ``env.step`` with a constant action (the task's Python:
commands, observations, reward, termination; the tyre callback installed and removed
around the control step's ``nstep`` substeps, vehicle.suite.physics), ``physics.step``
alone (the same substeps, no task), and for the same MjModel a bare ``mj_step`` (the tyre
callback removed, its forces frozen at their last values: MuJoCo's own cost for this car)
and ``mj_step`` with the compiled tyre callback installed once; the last two rows repeat
the physics and environment steps inside ``physics.callback_held()`` (installed once for
the block, the fast path for training). Each figure is printed
per physics step, as a ratio to the bare step measured in the same round, and as
environment steps per second; the header gives bench/floor.py's floor car for reference.

    .venv/bin/python bench/bench_suite.py [--steps 200] [--rounds 5]
"""
from __future__ import annotations

import argparse
import time

import mujoco

from floor import Rounds, floor_step_seconds, header
from vehicle import callbacks, suite


def _env_step(env, action, n: int) -> float:
    t0 = time.perf_counter()
    for _ in range(n):
        ts = env.step(action)
        if ts.last():
            env.reset()
    return (time.perf_counter() - t0) / n


def _physics_step(physics, nsub: int, n: int) -> float:
    t0 = time.perf_counter()
    for _ in range(n):
        physics.step(nsub)
    return (time.perf_counter() - t0) / n


def measure(task: str, n: int, rounds: int) -> tuple[Rounds, int]:
    env = suite.load(task, random=0)
    physics = env.physics
    nsub = int(round(env.control_timestep() / physics.timestep()))
    m, d = physics.model.ptr, physics.data.ptr
    action = [0.0, 0.05, 0.0]
    r = Rounds(rounds)
    for _ in r:
        r.add("floor", floor_step_seconds(2000))
        env.reset()
        r.add("env", _env_step(env, action, n) / nsub)
        env.reset()
        r.add("physics", _physics_step(physics, nsub, n) / nsub)
        with physics.callback_held():
            env.reset()
            r.add("env_held", _env_step(env, action, n) / nsub)
            env.reset()
            r.add("physics_held", _physics_step(physics, nsub, n) / nsub)
        env.reset()
        with callbacks.installed(d, physics.simulation.pipeline):
            t0 = time.perf_counter()
            mujoco.mj_step(m, d, nstep=n * nsub)
            r.add("kernel", (time.perf_counter() - t0) / (n * nsub))
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, nstep=n * nsub)      # callback gone, forces frozen
        r.add("bare", (time.perf_counter() - t0) / (n * nsub))
    return r, nsub


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200, help="control steps per figure")
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    first = True
    for task in ("path_following", "hump_speed"):
        r, nsub = measure(task, args.steps, args.rounds)
        if first:
            print(header(r))
            first = False
        dt = nsub * 1e-3
        print(f"\n{task}: control step {dt * 1e3:.0f} ms = {nsub} physics steps of 1 ms")
        print(f"{'per 1 ms physics step':<40}{'us':>8}{'x bare':>8}{'env steps/s':>13}")
        for key, label in (("bare", "bare mj_step, same model"),
                           ("kernel", "mj_step + tyre callback"),
                           ("physics", "VehiclePhysics.step (install per call)"),
                           ("env", "env.step (task Python included)"),
                           ("physics_held", "VehiclePhysics.step, callback held"),
                           ("env_held", "env.step, callback held")):
            s = r.seconds(key)
            print(f"{label:<40}{s * 1e6:8.2f}{r.ratio(key, 'bare'):8.2f}"
                  f"{1.0 / (s * nsub):13.0f}")


if __name__ == "__main__":
    main()
