"""Linkage-car stepping cost, each figure a ratio to the reference floor car (bench/floor.py)
measured in the same run.

For each suspension layout (vehicle file overrides ``suspension.<axle>.type``), per 1 ms step:

* bare: ``mj_step`` with the tyre callback removed and its forces frozen (same model, same
  constraint set);
* callback: ``mj_step`` with the compiled tyre callback installed;
* run loop: ``Simulation.run`` (callback, driver and 200 Hz recording);

as microseconds, as a ratio to the floor and as a real-time factor. Each round visits the
floor and every layout in turn; figures are medians over the rounds of the per-round ratio.
"""
from __future__ import annotations

import argparse
import time

import mujoco

from floor import Rounds, floor_step_seconds, header
from vehicle import callbacks
from vehicle.drivers import cruise
from vehicle.simulate import Simulation, make_car

LAYOUTS = {
    "equivalent": {},
    "double wishbone front": {"suspension.front.type": "double_wishbone"},
    "MacPherson front": {"suspension.front.type": "mcpherson"},
    "double wishbone rear": {"suspension.rear.type": "double_wishbone"},
    "double wishbone front + rear": {"suspension.front.type": "double_wishbone",
                                     "suspension.rear.type": "double_wishbone"},
}
SPEED = 20.0


def _per_step(m, d, n: int) -> float:
    t0 = time.perf_counter()
    mujoco.mj_step(m, d, nstep=n)
    return (time.perf_counter() - t0) / n


def _round(sim: Simulation, n: int) -> dict:
    m, d = sim.model, sim.data
    out = {}
    sim.reset(speeds=SPEED)
    with callbacks.installed(d, sim.pipeline):
        mujoco.mj_step(m, d, nstep=200)
        out["callback"] = _per_step(m, d, n)
    out["bare"] = _per_step(m, d, min(n, 2000))
    sim.reset(speeds=SPEED)
    t0 = time.perf_counter()
    sim.run(n * m.opt.timestep, cruise(SPEED), output_dt=0.005)
    out["run"] = (time.perf_counter() - t0) / n
    return out


def measure(layouts: dict, n: int, rounds: int, timestep: float = 0.001):
    sims = {name: Simulation(make_car("sedan", ov), timestep=timestep)
            for name, ov in layouts.items()}
    for sim in sims.values():                    # compile the kernels before timing
        _round(sim, 200)
    r = Rounds(rounds)
    for _ in r:
        r.add("floor", floor_step_seconds(n))
        for name, sim in sims.items():
            for k, v in _round(sim, n).items():
                r.add(f"{name}|{k}", v)
        r.add("floor", floor_step_seconds(n))
    shape = {name: (s.model.nv, s.model.neq, s.model.nu) for name, s in sims.items()}
    return r, shape


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=10000)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--timestep", type=float, default=0.001, help="s (default 1 ms)")
    args = ap.parse_args()
    dt = args.timestep
    r, shape = measure(LAYOUTS, args.steps, args.rounds, dt)
    print(f"timestep {dt * 1000:g} ms; " + header(r))
    print(f"{'layout':<30}{'nv':>4}{'neq':>5}{'nu':>4}{'bare us':>9}{'x floor':>8}"
          f"{'callback us':>13}{'x floor':>8}{'x RT':>7}{'run x floor':>12}{'run x RT':>10}")
    for name, (nv, neq, nu) in shape.items():
        b, c, u = (f"{name}|{k}" for k in ("bare", "callback", "run"))
        print(f"{name:<30}{nv:4d}{neq:5d}{nu:4d}{r.seconds(b) * 1e6:9.2f}{r.ratio(b):8.2f}"
              f"{r.seconds(c) * 1e6:13.2f}{r.ratio(c):8.2f}{dt / r.seconds(c):7.1f}"
              f"{r.ratio(u):12.2f}{dt / r.seconds(u):10.1f}")


if __name__ == "__main__":
    main()
