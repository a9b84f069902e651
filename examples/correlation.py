"""Correlation: the MuJoCo car against the planar four-wheel model in the seed study's lane
change (Blundell & Harty, Fig. 6.63), channel by channel.

    .venv/bin/python examples/correlation.py [--out out/examples/correlation] [--speed-kmh 80]

``vehicle.correlation.cross_check`` runs the scenario in MuJoCo, drives the planar model
(vehicle/analytic/planar.py, docs/planar_model.md) with the MuJoCo car's actual road-wheel
angle and CG speed, and compares lateral acceleration, yaw rate and side slip: NRMSE (r.m.s.
error over the reference's range), correlation r, peak-time difference. The same from the
command line: ``vehicle correlate lane_change_seed_80kmh --out DIR``. The guide:
docs/correlation.md; what the figures mean and where they come from: docs/validation.md.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from vehicle.correlation import REPORTED_CONFIGURATIONS, TARGETS, cross_check, headline


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path("out/examples/correlation"))
    ap.add_argument("--scenario", default="lane_change_seed_80kmh")
    ap.add_argument("--speed-kmh", type=float, default=None,
                    help="change the scenario's speed (start and target)")
    args = ap.parse_args(argv)

    changes = None
    if args.speed_kmh is not None:
        changes = {"initial.speed_kmh": args.speed_kmh, "driver.speed_kmh": args.speed_kmh}
    report = cross_check(args.scenario, out=args.out, changes=changes)
    for line in headline(report):
        print(line)
    print("all planar configurations (NRMSE %):")
    for name in REPORTED_CONFIGURATIONS:
        m = report["configurations"][name]
        print(f"  {name:<15}" + "  ".join(f"{ch} {100 * m[ch]['nrmse']:5.2f}"
                                         for ch in TARGETS))
    print(f"report, figure and the MuJoCo run: {args.out} (correlation.md, "
          "fig_6_63_overlay.png)")
    return report


if __name__ == "__main__":
    main()
