"""Step cost of the sedan on an ISO 8608 rough road against the same car on a flat road,
both as ratios to the bare ``mj_step`` of the flat-road model measured in this run.

Cases (each: the car cruising at 20 m/s, a 1 ms step; interleaved repeats, the minimum
kept, so that other load on the machine inflates no ratio):

* bare flat: ``mj_step`` of the flat-road model, the callback removed and the tyre forces
  frozen (the floor);
* bare rough: the same for the model holding the rough road's heightfields (what the tiles
  cost MuJoCo itself: geoms and memory, no collision);
* kernel flat / kernel rough: ``mj_step`` with the compiled tyre callback (the road look-up
  per wheel and step: the tile index on the rough road);
* run flat / run rough: ``Simulation.run`` with recording at 200 Hz and a cruise driver.

Also printed: the number of heightfield tiles, the model's heightfield memory and the time
to build each model. ``--length`` sets the rough section's length (default 2000 m).
"""
from __future__ import annotations

import argparse
import time

import mujoco

from vehicle import callbacks
from vehicle.drivers import cruise
from vehicle.road import Road
from vehicle.roughness import Roughness
from vehicle.simulate import Simulation, make_car

SPEED = 20.0


def _time_steps(m, d, n):
    t0 = time.perf_counter()
    mujoco.mj_step(m, d, nstep=n)
    return (time.perf_counter() - t0) / n


def measure(length: float = 2000.0, road_class: str = "C", n: int = 20000,
            repeats: int = 3) -> dict:
    car = make_car("sedan")
    rough = Roughness(road_class, length=length, x_start=5.0, track=car.params.front.track)
    sims, build = {}, {}
    for name, road in (("flat", Road()), ("rough", Road(roughness=rough,
                                                         length=length + 50.0))):
        t0 = time.perf_counter()
        sims[name] = Simulation(car, road)
        build[name] = time.perf_counter() - t0
    res = {f"{k} {s}": [] for k in ("bare", "kernel", "run") for s in sims}
    for _ in range(repeats):
        for name, sim in sims.items():
            m, d = sim.model, sim.data
            # start 20 m into the rough section: every wheel on a tile
            sim.reset(speeds=SPEED, x0=25.0)
            with callbacks.installed(d, sim.pipeline):
                mujoco.mj_step(m, d, nstep=200)
                res[f"kernel {name}"].append(_time_steps(m, d, n))
            res[f"bare {name}"].append(_time_steps(m, d, min(n, 2000)))
            sim.reset(speeds=SPEED, x0=25.0)
            t0 = time.perf_counter()
            sim.run(n * m.opt.timestep, cruise(SPEED), output_dt=0.005)
            res[f"run {name}"].append((time.perf_counter() - t0) / n)
    best = {k: min(v) for k, v in res.items()}
    m = sims["rough"].model
    return {"us": {k: 1e6 * v for k, v in best.items()},
            "ratio": {k: v / best["bare flat"] for k, v in best.items()},
            "tiles": rough.tile_index()[0], "spacing_m": rough.spacing,
            "hfield_mb": m.nhfielddata * 4 / 1e6, "build_s": build, "length_m": length}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--length", type=float, default=2000.0)
    ap.add_argument("--road-class", default="C")
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args(argv)
    r = measure(a.length, a.road_class, a.steps, a.repeats)
    print(f"rough road: class {a.road_class}, {r['length_m']:.0f} m, {r['tiles']} tiles, node "
          f"spacing {r['spacing_m'] * 1000:.1f} mm, heightfields {r['hfield_mb']:.1f} MB; "
          f"build flat {r['build_s']['flat']:.1f} s, rough {r['build_s']['rough']:.1f} s")
    for k in r["us"]:
        print(f"  {k:<13} {r['us'][k]:7.2f} us/step  {r['ratio'][k]:5.2f}x bare flat")
    print(f"  rough / flat: kernel {r['us']['kernel rough'] / r['us']['kernel flat']:.3f}x, "
          f"run {r['us']['run rough'] / r['us']['run flat']:.3f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
