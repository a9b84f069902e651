"""Building cost of one car and of fleets, by builder, each figure also as a ratio to the
reference floor car's step (bench/floor.py: "floor steps", the number of floor-car steps
the same wall time buys) measured in the same round.

For N = 1, 8, 32, 128 cars (each with its own parameters, as a sweep's cases have):

* Simulation: ``make_car`` + ``Simulation`` (vehicle.build with mujoco.MjSpec, compiled,
  bound to the tyre kernel);
* MjSpec: vehicle.build.build_scene + compile alone;
* PyMJCF (lower bound): the same model's MJCF text parsed by dm_control's PyMJCF and
  compiled through its Physics (``mjcf.from_xml_string`` + ``Physics.from_mjcf_model``) --
  less than PyMJCF building the car element by element would cost, since it skips the
  element creation (names are flattened, PyMJCF reserves "/" for its namespaces).

Each figure is the median over interleaved rounds.
"""
from __future__ import annotations

import argparse
import time

from floor import Rounds, floor_step_seconds, header
from vehicle.build import build_scene, compile_scene
from vehicle.road import Road
from vehicle.simulate import Simulation, make_car


def _cars(n: int, tag: float):
    return [make_car("sedan", {"suspension.front.anti_roll_bar_rate": 15000.0 + 10.0 * k + tag},
                     name=f"car{k}") for k in range(n)]


def _pymjcf(xml: str) -> None:
    import re

    from dm_control import mjcf

    flat = re.sub(r'="([^"]*)"', lambda g: '="' + g.group(1).replace("/", "_") + '"', xml)
    mjcf.Physics.from_mjcf_model(mjcf.from_xml_string(flat))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1,8,32,128")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--pymjcf-max", type=int, default=32, help="largest N built with PyMJCF")
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    Simulation(_cars(1, -1.0))                       # kernels compiled and loaded
    r = Rounds(args.rounds)
    for k in r:
        r.add("floor", floor_step_seconds(5000))
        for n in sizes:
            t0 = time.perf_counter()
            Simulation(_cars(n, 0.1 + k))
            r.add(f"sim{n}", time.perf_counter() - t0)
            cars = _cars(n, 0.2 + k)
            t0 = time.perf_counter()
            spec, _ = build_scene(cars, Road())
            compile_scene(spec)
            r.add(f"spec{n}", time.perf_counter() - t0)
            if n <= args.pymjcf_max:
                xml = spec.to_xml()
                t0 = time.perf_counter()
                _pymjcf(xml)
                r.add(f"pymjcf{n}", time.perf_counter() - t0)
        r.add("floor", floor_step_seconds(5000))
    print(header(r))
    print(f"{'cars':>5}{'Simulation s':>14}{'ms/car':>8}{'MjSpec s':>10}{'ms/car':>8}"
          f"{'PyMJCF >= s':>13}{'ms/car':>8}{'Sim. floor steps':>18}")
    for n in sizes:
        sim, spec = r.seconds(f"sim{n}"), r.seconds(f"spec{n}")
        py = f"{r.seconds(f'pymjcf{n}'):13.3f}{r.seconds(f'pymjcf{n}') / n * 1e3:8.1f}" \
            if f"pymjcf{n}" in r.values else f"{'-':>13}{'-':>8}"
        print(f"{n:5d}{sim:14.3f}{sim / n * 1e3:8.1f}{spec:10.3f}{spec / n * 1e3:8.1f}{py}"
              f"{r.ratio(f'sim{n}'):18.0f}")


if __name__ == "__main__":
    main()
