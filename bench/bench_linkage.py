"""Linkage-car stepping speed against the equivalent car, measured in the same run.

For each suspension layout (vehicle file overrides ``suspension.<axle>.type``) prints the
cost per 1 ms step of

* bare: ``mj_step`` with the tyre callback removed and its forces frozen (same model, same
  constraint set);
* callback: ``mj_step`` with the compiled tyre callback installed (what the issue's
  "steps at least 30x real time" means);
* run loop: ``Simulation.run`` (callback, driver and 200 Hz recording);

as microseconds, as a ratio to the baseline (the equivalent car's bare step in this run),
and as a real-time factor. Each figure is the best of ``--repeats`` rounds, each round
visiting every layout in turn (the machine's other load only ever slows a run down, and a
drift of its speed touches all layouts alike).
"""
from __future__ import annotations

import argparse
import time

import mujoco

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
    """One measurement of each path on ``sim``."""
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


def measure(layouts: dict, n: int, repeats: int, timestep: float = 0.001) -> dict:
    """Best of ``repeats`` rounds per layout; the rounds visit the layouts in turn, so a
    change of the machine's speed during the run touches every layout alike."""
    sims = {name: Simulation(make_car("sedan", ov), timestep=timestep)
            for name, ov in layouts.items()}
    for sim in sims.values():                    # compile the kernels before timing
        _round(sim, 200)
    best: dict[str, dict] = {name: {} for name in sims}
    for _ in range(repeats):
        for name, sim in sims.items():
            for k, v in _round(sim, n).items():
                best[name][k] = min(v, best[name].get(k, v))
    for name, sim in sims.items():
        best[name]["nv"], best[name]["neq"] = sim.model.nv, sim.model.neq
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=10000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--timestep", type=float, default=0.001, help="s (default 1 ms)")
    args = ap.parse_args()
    dt = args.timestep
    rows = measure(LAYOUTS, args.steps, args.repeats, dt)
    base = rows["equivalent"]["bare"]
    print(f"timestep {dt * 1000:g} ms; baseline: the equivalent car's bare mj_step, "
          f"{base * 1e6:.2f} us")
    print(f"{'layout':<30}{'nv':>4}{'neq':>5}{'bare us':>9}{'x base':>8}{'callback us':>13}"
          f"{'x base':>8}{'x RT':>7}{'run x base':>12}{'run x RT':>10}")
    for name, r in rows.items():
        print(f"{name:<30}{r['nv']:4d}{r['neq']:5d}{r['bare'] * 1e6:9.2f}{r['bare'] / base:8.2f}"
              f"{r['callback'] * 1e6:13.2f}{r['callback'] / base:8.2f}{dt / r['callback']:7.1f}"
              f"{r['run'] / base:12.2f}{dt / r['run']:10.1f}")


if __name__ == "__main__":
    main()
