"""The K&C report of a linkage axle (vehicle.linkage.kc): design figures as JSON, bump and
roll curves as CSV and PNG, a summary in text; the ``vehicle kc`` command.

    vehicle kc PRESET --out DIR [--suspension double_wishbone|mcpherson|all]
                                [--hardpoints FILE.toml] [--set PATH=VALUE ...]

Files, in DIR, per hardpoint file NAME (e.g. sedan_dw_front): ``NAME_design.json``
(:func:`vehicle.linkage.kc.design_point`), ``NAME_bump.csv/.png``, ``NAME_roll.csv/.png``.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

import numpy as np

from vehicle.conventions import GRAVITY
from vehicle.linkage.hardpoints import SHIPPED, TYPES
from vehicle.linkage.kc import KCRig, bump_curves, design_point, make_rig, roll_curves
from vehicle.params import load_preset


#: units of the K&C curve columns (a ``_left`` / ``_right`` column has its quantity's unit)
CURVE_UNITS = {
    "travel": "m", "camber": "rad", "gamma": "rad", "gamma_ground": "rad", "toe": "rad",
    "steer": "rad", "caster": "rad", "kpi": "rad", "scrub": "m", "trail": "m",
    "half_track": "m", "spring_length": "m", "wheel_load": "N", "track": "m",
    "track_change": "m", "roll_centre_height": "m", "roll_centre_lateral": "m",
    "motion_ratio": "1", "wheel_rate": "N/m", "roll": "rad", "roll_moment": "N m",
}


def curve_unit(column: str) -> str:
    """The unit of a K&C curve column (:data:`CURVE_UNITS`); KeyError for an unknown one."""
    for tag in ("_left", "_right"):
        if column.endswith(tag):
            column = column[: -len(tag)]
    return CURVE_UNITS[column]


def _write_csv(path: Path, curves: dict[str, np.ndarray]) -> None:
    """The curves as CSV, each header cell ``name [unit]`` (as a result's channels.csv:
    vehicle.results.Result.read_csv reads both), SI units."""
    cols = list(curves)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([f"{c} [{curve_unit(c)}]" for c in cols])
        for i in range(len(curves[cols[0]])):
            w.writerow([f"{curves[c][i]:.9g}" for c in cols])


def _plot(path: Path, x, xlabel, panels, title) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ncol = 3
    nrow = math.ceil(len(panels) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(12, 3.0 * nrow), squeeze=False)
    for ax, (label, series) in zip(axes.flat, panels):
        for name, y in series:
            ax.plot(x, y, label=name)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        if len(series) > 1:
            ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


#: units of the design-point figures (:func:`design_point`; ``_design.json`` carries them)
DESIGN_UNITS = {
    **{k: "rad" for k in ("camber", "gamma", "toe", "caster", "kpi")},
    **{k: "m" for k in ("scrub", "trail", "track", "wheel_centre_height", "roll_centre_height",
                        "roll_centre_lateral", "roll_centre_height_own",
                        "roll_centre_height_force", "spring_free_length", "spring_length",
                        "pneumatic_trail")},
    **{k: "rad/m" for k in ("camber_gain", "bump_steer", "caster_gain", "travel_joint_rate",
                            "steer_per_tie_rod")},
    **{k: "N/m" for k in ("coil_rate", "wheel_rate", "wheel_rate_closed_form",
                          "wheel_rate_preload_term", "wheel_rate_target")},
    **{k: "rad/N" for k in ("compliance_toe_per_fy", "compliance_camber_per_fy",
                            "compliance_toe_per_fx", "compliance_toe_per_fy_tyre",
                            "compliance_steer_per_fy")},
    "half_track_gain": "1", "motion_ratio": "1", "motion_ratio_slope": "1/m",
    "anti_braking_pct_kinematic": "%", "anti_braking_pct_force": "%",
    "spring_force": "N", "wheel_load": "N", "sprung_corner_load": "N",
    "roll_stiffness": "N m/rad", "roll_stiffness_closed_form": "N m/rad",
    "tie_rod_force_per_fy": "1", "lateral_compliance": "m/N",
    "longitudinal_compliance": "m/N", "compliance_understeer": "rad/(m/s^2)",
    "compliance_steer_per_mz": "rad/(N m)", "compliance": "N/m per link (damping_time: s)",
}


def write_report(rig: KCRig, out: Path) -> list[Path]:
    """``<name>_design.json``, ``<name>_bump.csv/.png``, ``<name>_roll.csv/.png`` in ``out``
    (``<name>`` the hardpoint file's name, e.g. sedan_dw_front)."""
    tag = rig.hp.name
    dp = design_point(rig)              # everything computed before anything is written
    bump = bump_curves(rig)
    roll = roll_curves(rig)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    files = [out / f"{tag}_design.json", out / f"{tag}_bump.csv", out / f"{tag}_roll.csv",
             out / f"{tag}_bump.png", out / f"{tag}_roll.png"]
    files[0].write_text(json.dumps({**dp, "units": {k: DESIGN_UNITS[k] for k in dp
                                                    if k in DESIGN_UNITS}}, indent=2))
    _write_csv(files[1], bump)
    _write_csv(files[2], roll)
    dg, mm = 180 / math.pi, 1000.0
    s = bump["travel"] * mm
    _plot(files[3], s, "wheel travel [mm] (+ bump)", [
        ("camber [deg] (+ top out)", [("", bump["camber"] * dg)]),
        ("toe [deg] (+ in)", [("", bump["toe"] * dg)]),
        ("track change [mm]", [("", bump["track_change"] * mm)]),
        ("caster [deg]", [("", bump["caster"] * dg)]),
        ("kingpin inclination [deg]", [("", bump["kpi"] * dg)]),
        ("scrub radius [mm]", [("", bump["scrub"] * mm)]),
        ("wheel rate [N/mm]", [("", bump["wheel_rate"] / mm)]),
        ("motion ratio [1]", [("", bump["motion_ratio"])]),
        ("roll-centre height [mm]", [("", bump["roll_centre_height"] * mm)]),
    ], f"{rig.hp.name}: parallel bump / rebound (left wheel)")
    r = roll["roll"] * dg
    _plot(files[4], r, "body roll [deg] (+ right side down)", [
        ("camber to body [deg] (+ top out)", [("left", roll["camber_left"] * dg),
                                              ("right", roll["camber_right"] * dg)]),
        ("inclination to road, ISO [deg]", [("left", roll["gamma_ground_left"] * dg),
                                            ("right", roll["gamma_ground_right"] * dg)]),
        ("toe [deg] (+ in)", [("left", roll["toe_left"] * dg), ("right", roll["toe_right"] * dg)]),
        ("roll-centre height [mm]", [("", roll["roll_centre_height"] * mm)]),
        ("roll-centre lateral [mm] (+ left)", [("", roll["roll_centre_lateral"] * mm)]),
        ("roll moment [N m]", [("", roll["roll_moment"])]),
    ], f"{rig.hp.name}: roll (body fixed, pads opposite)")
    return files


def summary_lines(dp: dict) -> list[str]:
    dg, mm = 180 / math.pi, 1000.0
    return [
        f"{dp['hardpoints']} ({dp['suspension']}, {dp['axle']} axle) at design position:",
        f"  camber {dp['camber'] * dg:+.2f} deg, toe {dp['toe'] * dg:+.2f} deg, caster "
        f"{dp['caster'] * dg:.2f} deg, KPI {dp['kpi'] * dg:.2f} deg, scrub "
        f"{dp['scrub'] * mm:.1f} mm, trail {dp['trail'] * mm:.1f} mm, track {dp['track']:.4f} m",
        f"  camber gain {dp['camber_gain'] * dg / mm:+.4f} deg/mm, bump steer "
        f"{dp['bump_steer'] * dg / mm:+.5f} deg/mm, half-track gain {dp['half_track_gain']:+.3f}",
        f"  roll centre {dp['roll_centre_height'] * mm:.1f} mm (force method "
        f"{dp['roll_centre_height_force'] * mm:.1f} mm), "
        f"{'anti-dive' if dp['axle'] == 'front' else 'anti-lift'} "
        f"{dp['anti_braking_pct_kinematic']:.1f} %",
        f"  motion ratio {dp['motion_ratio']:.4f} (slope {dp['motion_ratio_slope']:+.3f} /m), "
        f"coil {dp['coil_rate'] / 1000:.2f} N/mm; wheel rate {dp['wheel_rate']:.0f} N/m vs "
        f"k MR^2 {dp['wheel_rate_closed_form']:.0f} N/m (preload term "
        f"{dp['wheel_rate_preload_term']:+.0f} N/m)",
        f"  link compliance ({_compliance_text(dp['compliance'])}): per kN towards the "
        f"centreline toe {dp['compliance_toe_per_fy'] * 1000 * dg:+.4f} deg, camber "
        f"{dp['compliance_camber_per_fy'] * 1000 * dg:+.4f} deg, patch "
        f"{dp['lateral_compliance'] * 1e6:.3f} mm; per kN of braking toe "
        f"{dp['compliance_toe_per_fx'] * 1000 * dg:+.4f} deg",
        f"  with the tyre's aligning moment (pneumatic trail {dp['pneumatic_trail'] * mm:.0f} "
        f"mm): toe {dp['compliance_toe_per_fy_tyre'] * 1000 * dg:+.4f} deg/kN, compliance "
        f"understeer {dp['compliance_understeer'] * GRAVITY * dg:+.3f} deg/g",
        f"  roll stiffness {dp['roll_stiffness'] / 1000:.2f} kN m/rad vs k_w t^2/2 "
        f"{dp['roll_stiffness_closed_form'] / 1000:.2f}; wheel load {dp['wheel_load']:.0f} N "
        f"(sprung corner load {dp['sprung_corner_load']:.0f} N)",
    ]


def _compliance_text(comp: dict) -> str:
    if not comp:
        return "all links rigid"
    return ", ".join(f"{k} {v / 1e6:g} kN/mm" for k, v in comp.items() if k != "damping_time")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("preset", nargs="?", default="sedan", help="vehicle preset or file")
    p.add_argument("--out", default="out/kc", help="report folder")
    p.add_argument("--suspension", default="all",
                   choices=("all",) + TYPES + tuple(SHIPPED.values()),
                   help="a shipped hardpoint file by name, a type (its front file), or all "
                   "(default: every shipped file, front and rear)")
    p.add_argument("--hardpoints", default=None, help="a hardpoint file instead (TOML)")
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")


def main(args=None) -> int:
    """``vehicle kc PRESET --out DIR``: ``args`` an argparse Namespace or a list of words."""
    if args is None or isinstance(args, (list, tuple)):
        ap = argparse.ArgumentParser(prog="vehicle kc", description=__doc__.split("\n\n")[0])
        add_arguments(ap)
        args = ap.parse_args(args)

    params = load_preset(args.preset, getattr(args, "set", None))
    if getattr(args, "hardpoints", None):
        sources = [args.hardpoints]
    elif args.suspension == "all":
        sources = list(SHIPPED.values())
    else:
        sources = [args.suspension]
    for src in sources:
        rig = make_rig(src, params)
        files = write_report(rig, Path(args.out))
        print("\n".join(summary_lines(json.loads(files[0].read_text()))))
        for f in files:
            print(f"  {f}")
    return 0


__all__ = ["write_report", "summary_lines", "add_arguments", "main", "CURVE_UNITS",
           "DESIGN_UNITS", "curve_unit"]


if __name__ == "__main__":  # python -m vehicle.studies.kc_report sedan --out DIR
    raise SystemExit(main())
