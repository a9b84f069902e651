"""A first run from Python: the sedan over a split speed hump, with and without its front
anti-roll bar, checked against a closed form before anything else.

    .venv/bin/python examples/first_run.py [--out out/examples/first_run]

What it shows: ``simulate`` with a preset, a road and a driver; overrides of a vehicle key;
the channels (NumPy arrays, SI units, ISO 8855 signs, docs/reference/channels.md); saving a
run that ``vehicle render`` can turn into a video. The guide: docs/getting_started.md.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from vehicle.conventions import GRAVITY, deg
from vehicle.derived import derive
from vehicle.drivers import cruise
from vehicle.params import load_preset
from vehicle.road import Feature, Road
from vehicle.simulate import simulate


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path("out/examples/first_run"))
    args = ap.parse_args(argv)

    car = load_preset("sedan")
    d = derive(car)
    # a 75 mm round-top hump 3.7 m long under the left wheels only (y > 0.25 m), at x = 12 m
    road = Road(features=(Feature("round_top", 12.0, 3.7, 0.075, y_min=0.25),))
    speed = 20 / 3.6
    # first the car at rest: it stands on the closed-form static loads (vehicle.derived:
    # the front axle carries the total weight times b / L), held by MuJoCo's springs
    rest = simulate("sedan", duration=0.5)
    figures = {"front_axle_load_N": float(rest["fz_fl"][-1] + rest["fz_fr"][-1]),
               "front_axle_load_closed_form_N": 2 * d.front.static_corner_load,
               "total_load_N": float(sum(rest[f"fz_{c}"][-1] for c in ("fl", "fr", "rl", "rr"))),
               "total_weight_N": d.total_mass * GRAVITY}
    for label, bar in (("with_bar", None), ("no_front_bar", 0.0)):
        overrides = {} if bar is None else {"suspension.front.anti_roll_bar_rate": bar}
        r = simulate("sedan", road=road, driver=cruise(speed), speed=speed, duration=6.0,
                     overrides=overrides)
        r.save(args.out / label)   # channels.csv, result.npz, meta.json
        figures[label] = {
            "peak_roll_rate_deg_s": deg(float(np.max(np.abs(r["roll_rate"])))),
            "peak_travel_fl_mm": 1000 * float(np.max(r["travel_fl"])),
            "peak_travel_fr_mm": 1000 * float(np.max(r["travel_fr"])),
        }
    for label in ("with_bar", "no_front_bar"):
        f = figures[label]
        print(f"{label:>13}: peak roll rate {f['peak_roll_rate_deg_s']:.2f} deg/s, peak "
              f"travel fl {f['peak_travel_fl_mm']:.1f} mm, fr {f['peak_travel_fr_mm']:.1f} mm")
    print(f"at rest: front axle load {figures['front_axle_load_N']:.1f} N (closed form "
          f"{figures['front_axle_load_closed_form_N']:.1f} N), all four "
          f"{figures['total_load_N']:.1f} N (weight {figures['total_weight_N']:.1f} N)")
    print(f"saved under {args.out}; a video: vehicle render {args.out / 'with_bar'} "
          f"-o {args.out / 'with_bar.mp4'}")
    (args.out / "figures.json").write_text(json.dumps(figures, indent=2))
    return figures


if __name__ == "__main__":
    main()
