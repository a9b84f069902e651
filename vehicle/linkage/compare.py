"""The linkage-front car against its equivalent car: same vehicle file, same tyre callback,
``suspension.front.type`` = "equivalent" vs a linkage.

    vehicle linkage-compare [PRESET] --out DIR [--suspension double_wishbone|mcpherson|all]

Manoeuvres: the seed lane change (scenario lane_change_seed_80kmh) and a steady turn raised
towards the limit: open-loop road-wheel step steers of increasing amplitude at 80 km/h
(the step_steer_80kmh shape: t0 = 0.5 s, 0.4 rad/s, 4 s). Metrics: vehicle.correlation.
compare on ay, yaw_rate, roll (reference: the equivalent car), plus the steady-state values
(mean of the last second). The explanation column comes from the K&C rig: the roll curves
(vehicle.linkage.kc.roll_curves) of the installed linkage give the kinematic roll-centre
height and its lateral migration at the roll angle each run reached; the equivalent car's
vertical slides put its front roll centre on the ground (and fixed), so the linkage's
higher roll centre carries part of the front lateral load transfer through the links
(jacking, less roll moment), and its migration with roll changes that share as the
lateral acceleration rises.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from vehicle.correlation import compare

CHANNELS = ("ay", "yaw_rate", "roll")
STEP_AMPLITUDES = (0.02, 0.04, 0.06, 0.08)     # rad road-wheel, at 80 km/h
STEP_SPEED = 80.0 / 3.6
STEP_DURATION = 4.0
LANE_CHANGE = "lane_change_seed_80kmh"


def _step_run(sim, amplitude: float):
    from vehicle.drivers import Step, cruise

    sim.reset(speeds=STEP_SPEED)
    return sim.run(STEP_DURATION, cruise(STEP_SPEED, Step(amplitude, t0=0.5, rate=0.4)), 0.005)


def run_pair(preset: str = "sedan", suspension: str = "double_wishbone",
             amplitudes=STEP_AMPLITUDES, overrides=None) -> dict:
    """Both cars through the lane change and the step steers; metrics per run."""
    from vehicle.scenario import find_scenario, load_scenario
    from vehicle.simulate import Simulation, make_car

    sc = load_scenario(find_scenario(LANE_CHANGE))
    base = dict(overrides or {})
    cars = {"equivalent": {**base, "suspension.front.type": "equivalent"},
            suspension: {**base, "suspension.front.type": suspension}}
    sims = {k: Simulation(make_car(preset, ov), sc.road, sc.timestep) for k, ov in cars.items()}
    runs = {}
    for k, sim in sims.items():
        sim.reset(speeds=sc.initial_speed, x0=sc.initial_x)
        lc = sim.run(sc.duration, sc.driver(sim.cars[0].params), sc.output_interval)
        runs[k] = {"lane_change": lc}
        for a in amplitudes:
            runs[k][f"step_{a:g}"] = _step_run(sim, a)
    out = {"preset": preset, "suspension": suspension, "runs": {}}
    for case in runs["equivalent"]:
        ref, test = runs["equivalent"][case], runs[suspension][case]
        m = compare(ref.channels, test.channels, CHANNELS)
        steady = {}
        for k, r in (("equivalent", ref), (suspension, test)):
            t = r["time"]
            sel = t >= t[-1] - 1.0
            steady[k] = {c: float(np.mean(r[c][sel])) for c in CHANNELS}
            steady[k]["travel_fl"] = float(np.mean(r["travel_fl"][sel]))
            steady[k]["travel_fr"] = float(np.mean(r["travel_fr"][sel]))
            steady[k]["realtime_factor"] = float(r.meta["realtime_factor"])
            steady[k]["warnings"] = r.meta["mujoco_warnings"]
        out["runs"][case] = {"metrics": {c: m[c].as_dict() for c in CHANNELS},
                             "steady": steady}
    out["roll_centre"] = roll_centre_migration(sims[suspension].cars[0].params,
                                               sims[suspension].cars[0].tyre)
    # the equivalent (planar) model fitted from the rig: the linkage's design roll-centre
    # height in front (the rear axle is the equivalent one, roll centre on the ground),
    # against the same model with both roll centres on the ground; both driven by the
    # linkage car's own steer and speed, compared with the linkage car
    from vehicle.correlation import planar_counterpart

    lcar = sims[suspension].cars[0]
    z_rc = out["roll_centre"]["design_height"]
    for case, r in runs[suspension].items():
        fits = {}
        for label, rcs in (("planar_ground_rc", (0.0, 0.0)), ("planar_rig_rc", (z_rc, 0.0))):
            pl = planar_counterpart(r, lcar.params, lcar.tyre, roll_centres=rcs)
            fits[label] = {ch: mm.as_dict() for ch, mm in
                           compare(r.channels, pl, ["ay", "yaw_rate"]).items()}
        out["runs"][case]["planar"] = fits
    return out


def roll_centre_migration(params, tyre, max_deg: float = 4.0, points: int = 17) -> dict:
    """Kinematic roll centre of the installed linkage against body roll (K&C rig)."""
    from vehicle.linkage import kc
    from vehicle.linkage.car import axle_setup

    s = axle_setup(params, tyre)
    rig = kc.KCRig(s.hp, params, tyre, s.spring)
    c = kc.roll_curves(rig, math.radians(max_deg), points)
    return {"roll": c["roll"].tolist(), "height": c["roll_centre_height"].tolist(),
            "lateral": c["roll_centre_lateral"].tolist(),
            "camber_left": c["camber_left"].tolist(), "camber_right": c["camber_right"].tolist(),
            "design_height": float(s.design["roll_centre_height"]),
            "arm_rate": s.arm_rate, "steer_per_tie_rod": s.steer_per_tie_rod,
            "steer_map_error": s.steer_map_error,
            "coil_rate": s.spring.coil_rate, "upright_mass": s.hp.masses["upright"]}


def _rc_at(rc: dict, roll: float) -> tuple[float, float]:
    return (float(np.interp(abs(roll), rc["roll"], rc["height"])),
            float(np.interp(abs(roll), rc["roll"], rc["lateral"])))


def _planar_table(result: dict) -> list[str]:
    rows = ["", "The equivalent planar model against the linkage car (NRMSE; roll centres on "
            "the ground, and the front one at the rig's design height "
            f"{1000 * result['roll_centre']['design_height']:.1f} mm):", "",
            "| case | ay, ground RC | ay, rig RC | yaw rate, ground RC | yaw rate, rig RC |",
            "|---|---|---|---|---|"]
    for case, run in result["runs"].items():
        pl = run.get("planar")
        if not pl:
            continue
        g, f = pl["planar_ground_rc"], pl["planar_rig_rc"]
        rows.append(f"| {case} | {100 * g['ay']['nrmse']:.2f} % | {100 * f['ay']['nrmse']:.2f} % "
                    f"| {100 * g['yaw_rate']['nrmse']:.2f} % | "
                    f"{100 * f['yaw_rate']['nrmse']:.2f} % |")
    return rows


def report_markdown(result: dict) -> str:
    """The comparison as Markdown (tables of NRMSE, steady values, roll centre)."""
    sus = result["suspension"]
    rc = result["roll_centre"]
    dg, mm = 180 / math.pi, 1000.0
    lines = [f"# {result['preset']}: {sus} front vs equivalent front", "",
             "Reference: the equivalent car (vertical slides, front roll centre on the ground). "
             "Same vehicle file, tyre and callback; the linkage corners carry the same total "
             "mass, wheel rate, damping, bar and static loads (vehicle.linkage.car).", "",
             f"Linkage at design: kinematic roll centre {rc['design_height'] * mm:.1f} mm, "
             f"coil {rc['coil_rate'] / 1000:.1f} N/mm, arm rate {rc['arm_rate']:.3f} rad/m, "
             f"steering {rc['steer_per_tie_rod'] / mm:.2f} rad per mm of tie rod (map error "
             f"{rc['steer_map_error']:.1e} rad).", "",
             "## NRMSE (normalised by the equivalent car's peak) and steady values", "",
             "| run | NRMSE ay | NRMSE yaw rate | NRMSE roll | ay eq / lk [m/s2] | "
             "yaw rate eq / lk [rad/s] | roll eq / lk [deg] | RC height / lateral at that "
             "roll [mm] |",
             "|---|---|---|---|---|---|---|---|"]
    for case, r in result["runs"].items():
        m, st = r["metrics"], r["steady"]
        eq, lk = st["equivalent"], st[sus]
        if case == "lane_change":
            roll_pk = m["roll"]["peak_test"]
            vals = (m["ay"]["peak_ref"], m["ay"]["peak_test"], m["yaw_rate"]["peak_ref"],
                    m["yaw_rate"]["peak_test"], m["roll"]["peak_ref"] * dg, roll_pk * dg)
            label = "lane change (peaks)"
        else:
            roll_pk = lk["roll"]
            vals = (eq["ay"], lk["ay"], eq["yaw_rate"], lk["yaw_rate"], eq["roll"] * dg,
                    lk["roll"] * dg)
            label = f"step {case[5:]} rad (steady)"
        h, y = _rc_at(rc, roll_pk)
        lines.append(f"| {label} | {m['ay']['nrmse']:.3f} | {m['yaw_rate']['nrmse']:.3f} | "
                     f"{m['roll']['nrmse']:.3f} | {vals[0]:.2f} / {vals[1]:.2f} | "
                     f"{vals[2]:.4f} / {vals[3]:.4f} | {vals[4]:.2f} / {vals[5]:.2f} | "
                     f"{h * mm:.0f} / {y * mm:+.0f} |")
    lines += ["", "## Roll-centre migration (K&C rig, body roll, right side down +)", "",
              "| roll [deg] | RC height [mm] | RC lateral [mm] | camber L / R [deg] |",
              "|---|---|---|---|"]
    for i in range(0, len(rc["roll"]), 2):
        if rc["roll"][i] < -1e-9:
            continue
        lines.append(f"| {rc['roll'][i] * dg:.1f} | {rc['height'][i] * mm:.1f} | "
                     f"{rc['lateral'][i] * mm:+.1f} | {rc['camber_left'][i] * dg:+.2f} / "
                     f"{rc['camber_right'][i] * dg:+.2f} |")
    lines += _planar_table(result)
    lines += ["", "## Where they part", "",
              _diagnosis(result), ""]
    return "\n".join(lines)


def _diagnosis(result: dict) -> str:
    sus = result["suspension"]
    rc = result["roll_centre"]
    mm = 1000.0
    lc = result["runs"]["lane_change"]["metrics"]
    steps = [(k, r) for k, r in result["runs"].items() if k.startswith("step_")]
    rows = []
    for k, r in steps:
        eq, lk = r["steady"]["equivalent"], r["steady"][sus]
        h, _ = _rc_at(rc, lk["roll"])
        rows.append((eq["ay"], 1 - lk["roll"] / eq["roll"], h, lk["yaw_rate"] / eq["yaw_rate"] - 1))
    trend = " -> ".join(f"{100 * d:.1f} % at {ay:.1f} m/s2 (RC {h * mm:.0f} mm)"
                        for ay, d, h, _ in rows)
    yaw = " -> ".join(f"{100 * y:+.1f} %" for *_, y in rows)
    return (f"Lateral acceleration and yaw rate agree closely in the lane change (NRMSE ay "
            f"{lc['ay']['nrmse']:.3f}, yaw rate {lc['yaw_rate']['nrmse']:.3f}): same tyres, "
            "steer map, wheel rates and bar. Roll is where they part: the equivalent car's "
            f"front roll centre is on the ground, the {sus}'s is "
            f"{rc['design_height'] * mm:.0f} mm high at design, so part of the front lateral "
            "load transfer goes through the links (geometric, no roll) instead of the springs. "
            f"Roll deficit of the linkage car in the step steers: {trend}: it follows the "
            "kinematic roll-centre height, which migrates down and sideways with roll "
            "(table above), so the deficit shrinks where the roll centre falls. Towards the "
            f"limit the yaw-rate gap ({yaw}) opens as well: the front's larger geometric "
            "load transfer and its camber change in roll (the slides have none) cost front "
            "grip, i.e. the linkage car understeers slightly more.")


def _plots(res: dict, out: Path) -> list[Path]:
    """Steady-state ay, yaw rate and roll against steer for both cars; the roll-centre
    migration of the linkage against body roll."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sus = res["suspension"]
    steps = sorted((float(k[5:]), v) for k, v in res["runs"].items() if k.startswith("step_"))
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), dpi=100)
    for ax, ch, scale, unit in zip(axes, ("ay", "yaw_rate", "roll"), (1.0, 180 / math.pi,
                                                                       180 / math.pi),
                                   ("m/s^2", "deg/s", "deg")):
        for car, style in (("equivalent", "ko-"), (sus, "rs--")):
            ax.plot([a for a, _ in steps], [scale * v["steady"][car][ch] for _, v in steps],
                    style, label=car)
        ax.set_xlabel("road-wheel steer [rad]")
        ax.set_ylabel(f"steady {ch} [{unit}]")
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    fig.suptitle(f"step steers at {STEP_SPEED * 3.6:.0f} km/h: equivalent car vs {sus}")
    fig.tight_layout()
    p1 = out / f"steady_{sus}.png"
    fig.savefig(p1)
    plt.close(fig)
    rc = res["roll_centre"]
    fig, ax = plt.subplots(figsize=(5, 3.6), dpi=100)
    ax.plot(np.degrees(rc["roll"]), 1000 * np.asarray(rc["height"]), "b-", label="height")
    ax.plot(np.degrees(rc["roll"]), 1000 * np.asarray(rc["lateral"]), "g--", label="lateral")
    ax.set_xlabel("body roll [deg]")
    ax.set_ylabel("roll centre [mm]")
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title(f"{sus}: kinematic roll centre (K&C rig)")
    fig.tight_layout()
    p2 = out / f"roll_centre_{sus}.png"
    fig.savefig(p2)
    plt.close(fig)
    return [p1, p2]


def write_report(out: str | Path, preset: str = "sedan", suspensions=("double_wishbone",),
                 amplitudes=STEP_AMPLITUDES) -> Path:
    """Run the comparison(s) and write ``linkage_compare.md`` (and ``.json``) in ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    texts, data = [], {}
    for sus in suspensions:
        res = run_pair(preset, sus, amplitudes)
        data[sus] = res
        texts.append(report_markdown(res))
        pngs = _plots(res, out)
        texts.append("\n".join(f"![{p.stem}]({p.name})" for p in pngs))
    path = out / "linkage_compare.md"
    path.write_text("\n\n".join(texts))
    (out / "linkage_compare.json").write_text(json.dumps(data, indent=1, default=str))
    return path


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("preset", nargs="?", default="sedan")
    p.add_argument("--out", default="out/linkage_compare")
    p.add_argument("--suspension", default="double_wishbone",
                   choices=("double_wishbone", "mcpherson", "all"))


def main(args=None) -> int:
    """CLI entry: ``args`` an argparse Namespace or a list of words."""
    if args is None or isinstance(args, (list, tuple)):
        ap = argparse.ArgumentParser(prog="vehicle linkage-compare",
                                     description=__doc__.split("\n\n")[0])
        add_arguments(ap)
        args = ap.parse_args(args)
    sus = ("double_wishbone", "mcpherson") if args.suspension == "all" else (args.suspension,)
    path = write_report(args.out, args.preset, sus)
    print(path.read_text())
    print(f"  {path}")
    return 0


__all__ = ["run_pair", "roll_centre_migration", "report_markdown", "write_report", "main",
           "add_arguments"]

if __name__ == "__main__":  # python -m vehicle.linkage.compare sedan --out DIR
    raise SystemExit(main())
