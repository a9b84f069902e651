"""Sweep and fleet throughput, each figure a ratio to the reference floor car (bench/floor.py)
measured in the same run.

* sweeps: vehicle.sweep.run_sweep of N cases of the 5 s seed lane change, serial, in
  processes and as a fleet, building and files included: simulated car-seconds per wall
  second, against the floor's single-core rate (1 / the floor's cost per simulated second);
* fleet stepping: the same N cases as N cars in one model (vehicle.fleet's layout), model
  built once: cost per car and simulated second against the floor;
* building: a fleet model of 8 / 32 / 128 cars (``Simulation`` of that many CarSpecs, each
  with its own parameters), in seconds and per car.

Each figure is measured between two floor measurements (their mean is its floor); the fleet
stepping and building figures are medians over interleaved rounds.
"""
from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

from floor import Rounds, floor_step_seconds, header
from vehicle.simulate import Simulation, make_car
from vehicle.sweep import from_dict, run_sweep

DT = 0.001
DURATION = 5.0


def sweep_def(n_cases: int) -> dict:
    return {"sweep": {"name": "bench", "scenario": "lane_change_seed_80kmh",
                      "axes": [{"path": "vehicle.suspension.front.anti_roll_bar_rate",
                                "linspace": [0.0, 40000.0, n_cases]}]},
            "outputs": {"metrics": ["peak_abs_yaw_rate_rad_per_s"]}}


def _cars(n: int, offset: float = 0.0):
    return [make_car("sedan", {"suspension.front.anti_roll_bar_rate": 1000.0 * k + offset},
                     name=f"car{k}") for k in range(n)]


def sweeps(cases: int, fleet_cases: int, steps: int) -> list[tuple]:
    rows = []
    tmp = Path(tempfile.mkdtemp())
    try:
        for mode, n in (("serial", cases), ("processes", cases), ("fleet", fleet_cases)):
            f0 = floor_step_seconds(steps)
            sw = from_dict(sweep_def(n))
            t0 = time.perf_counter()
            res = run_sweep(sw, tmp / mode, mode=mode, quiet=True, fleet_size=n)
            wall = time.perf_counter() - t0
            floor = 0.5 * (f0 + floor_step_seconds(steps))
            assert res["finished"] == n, res
            rate = DURATION * n / wall                       # car-seconds per second
            rows.append((f"sweep {mode}", n, wall, rate, rate * floor / DT))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return rows


def fleet_rounds(n: int, sizes: list[int], rounds: int, steps: int) -> Rounds:
    from vehicle.scenario import load_scenario

    sc = load_scenario("lane_change_seed_80kmh")
    Simulation(_cars(2))            # compiled kernels loaded before timing
    r = Rounds(rounds)
    for k in r:
        r.add("floor", floor_step_seconds(steps))
        for size in sizes:
            t0 = time.perf_counter()
            Simulation(_cars(size, offset=0.5 + k), sc.road, lateral_spacing=0.0)
            r.add(f"build{size}", time.perf_counter() - t0)
        cars = _cars(n, offset=0.25 + k)
        sim = Simulation(cars, sc.road, lateral_spacing=0.0)
        sim.reset(speeds=[sc.initial_speed] * n)
        t0 = time.perf_counter()
        sim.run(DURATION, [sc.driver(c.params) for c in cars])
        r.add("fleet_run", (time.perf_counter() - t0) / (DURATION / DT * n))
        r.add("floor", floor_step_seconds(steps))
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=16, help="serial and process sweeps")
    ap.add_argument("--fleet-cases", type=int, default=64)
    ap.add_argument("--sizes", default="8,32,128", help="fleet sizes to build")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--steps", type=int, default=5000, help="floor steps per measurement")
    ap.add_argument("--no-sweeps", action="store_true")
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",") if s]
    rows = [] if args.no_sweeps else sweeps(args.cases, args.fleet_cases, args.steps)
    r = fleet_rounds(args.fleet_cases, sizes, args.rounds, args.steps)
    print(header(r))
    floor_rate = DT / r.seconds("floor")
    print(f"floor single-core rate: {floor_rate:.0f} car-seconds per second")
    if rows:
        print(f"{'sweep (CLI path, files included)':<36}{'cases':>6}{'wall s':>9}"
              f"{'car-s per s':>13}{'x floor rate':>14}")
        for label, n, wall, rate, ratio in rows:
            print(f"{label:<36}{n:>6}{wall:9.1f}{rate:13.1f}{ratio:14.3f}")
    n = args.fleet_cases
    s = r.seconds("fleet_run")
    print(f"fleet stepping, {n} cars: {s * 1e6:.2f} us per car-step, "
          f"{r.ratio('fleet_run'):.2f} x floor per car")
    print(f"{'building a fleet model':<36}{'s':>9}{'ms per car':>12}")
    for size in sizes:
        b = r.seconds(f"build{size}")
        print(f"{f'{size} cars':<36}{b:9.3f}{b / size * 1e3:12.1f}")


if __name__ == "__main__":
    main()
