"""The linkage car against its equivalent car: same vehicle file, same tyre callback,
``suspension.<axle>.type`` = "equivalent" vs a linkage on one or both axles.

    vehicle linkage-compare [PRESET] --out DIR [--front double_wishbone|mcpherson|equivalent]
                            [--rear double_wishbone|equivalent] [--no-steady-turn]

Manoeuvres:
* the seed lane change (scenario lane_change_seed_80kmh);
* open-loop road-wheel step steers of increasing amplitude at 80 km/h (the
  step_steer_80kmh shape: t0 = 0.5 s, 0.4 rad/s, 4 s), steady values the mean of the last
  second;
* a steady turn raised towards the limit: ISO 4138 constant radius 40 m to the left
  (scenario iso4138_r40_left: the speed ramped at 0.2 m/s^2 until the car leaves the
  circle), evaluated by vehicle.manoeuvres.iso4138: understeer, roll and side-slip
  gradients, the steer and roll against lateral acceleration in 0.5 m/s^2 bins, and the
  highest lateral acceleration held on the circle.

Metrics: vehicle.correlation.compare on ay, yaw_rate, roll (reference: the equivalent car).
The explanation comes from the K&C rig: the roll curves (vehicle.linkage.kc.roll_curves) of
each installed linkage axle give its kinematic roll-centre height and lateral migration at
the roll angle a run reached; the equivalent car's vertical slides put its roll centres on
the ground (and fixed), so a linkage axle's higher roll centre carries part of its lateral
load transfer through the links (geometric, no roll moment), and its migration with roll
changes that share as the lateral acceleration rises.

The equivalent planar model fitted from the rig (vehicle.analytic.planar with the rig's
design roll-centre heights of the linkage axles; an equivalent axle's stays on the ground)
is driven by the linkage car's own steer and speed in every run and compared with it, next
to the same model with both roll centres on the ground: where it holds and where it parts.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from vehicle.conventions import GRAVITY, kmh, mps
from vehicle.correlation import compare, planar_counterpart
from vehicle.drivers import Step, cruise
from vehicle.linkage import kc
from vehicle.linkage.car import axle_setup
from vehicle.manoeuvres import iso4138
from vehicle.progress import progress
from vehicle.scenario import find_scenario, load_scenario
from vehicle.simulate import Simulation, make_car

CHANNELS = ("ay", "yaw_rate", "roll")
STEP_AMPLITUDES = (0.02, 0.04, 0.06, 0.08)     # rad road-wheel, at 80 km/h
STEP_SPEED = mps(80.0)
STEP_DURATION = 4.0
LANE_CHANGE = "lane_change_seed_80kmh"
STEADY_TURN = "iso4138_r40_left"
AXLES = ("front", "rear")
EQUIVALENT = "equivalent"
LINKAGE = "linkage"
#: the steady turn: the two cars "part" where the linkage car's steer (or roll) at the
#: same lateral acceleration differs from the equivalent car's by more than this fraction
PART_THRESHOLD = 0.05


def layout_overrides(front: str, rear: str) -> dict:
    return {"suspension.front.type": front, "suspension.rear.type": rear}


def layout_label(front: str, rear: str) -> str:
    return f"{front} front, {rear} rear"


def _step_run(sim, amplitude: float):
    sim.reset(speeds=STEP_SPEED)
    return sim.run(STEP_DURATION, cruise(STEP_SPEED, Step(amplitude, t0=0.5, rate=0.4)), 0.005)


def run_pair(preset: str = "sedan", front: str = "double_wishbone", rear: str = EQUIVALENT,
             amplitudes=STEP_AMPLITUDES, overrides=None, steady_turn: bool = True,
             tick=None) -> dict:
    """Both cars through the lane change, the step steers and (``steady_turn``) the ISO 4138
    r40 steady turn; metrics per run. ``tick()`` is called after each run (progress)."""
    tick = tick or (lambda: None)
    if front == EQUIVALENT and rear == EQUIVALENT:
        raise ValueError("linkage-compare needs a linkage on at least one axle")
    sc = load_scenario(find_scenario(LANE_CHANGE))
    base = dict(overrides or {})
    cars = {EQUIVALENT: {**base, **layout_overrides(EQUIVALENT, EQUIVALENT)},
            LINKAGE: {**base, **layout_overrides(front, rear)}}
    sims = {k: Simulation(make_car(preset, ov), sc.road, sc.timestep) for k, ov in cars.items()}
    runs = {}
    for k, sim in sims.items():
        sim.reset(speeds=sc.initial_speed, x0=sc.initial_x)
        lc = sim.run(sc.duration, sc.driver(sim.cars[0].params), sc.output_interval)
        runs[k] = {"lane_change": lc}
        tick()
        for a in amplitudes:
            runs[k][f"step_{a:g}"] = _step_run(sim, a)
            tick()
    lcar = sims[LINKAGE].cars[0]
    out = {"preset": preset, "front": front, "rear": rear, "label": layout_label(front, rear),
           "runs": {}, "roll_centre": {}}
    for case in runs[EQUIVALENT]:
        ref, test = runs[EQUIVALENT][case], runs[LINKAGE][case]
        m = compare(ref.channels, test.channels, CHANNELS)
        steady = {}
        for k, r in ((EQUIVALENT, ref), (LINKAGE, test)):
            t = r["time"]
            sel = t >= t[-1] - 1.0
            steady[k] = {c: float(np.mean(r[c][sel])) for c in CHANNELS}
            for corner in ("fl", "fr", "rl", "rr"):
                steady[k][f"travel_{corner}"] = float(np.mean(r[f"travel_{corner}"][sel]))
            steady[k]["realtime_factor"] = float(r.meta["realtime_factor"])
            steady[k]["warnings"] = r.meta["mujoco_warnings"]
        out["runs"][case] = {"metrics": {c: m[c].as_dict() for c in CHANNELS},
                             "steady": steady}
    for i, axle in enumerate(AXLES):
        if (front, rear)[i] != EQUIVALENT:
            out["roll_centre"][axle] = roll_centre_migration(lcar.params, lcar.tyre, i)
    rc = out["roll_centre"]
    rcs = tuple(rc[a]["design_height"] if a in rc else 0.0 for a in AXLES)
    comp = tuple((rc[a]["compliance_steer_per_fy"], rc[a]["compliance_steer_per_mz"])
                 if a in rc else (0.0, 0.0) for a in AXLES)
    out["planar_roll_centres"] = list(rcs)
    out["planar_compliance_steer"] = [list(c) for c in comp]
    variants = planar_variants(rcs, comp)
    for case, r in runs[LINKAGE].items():
        out["runs"][case]["planar"] = _planar_fits(r, lcar, variants)
    if steady_turn:
        out["steady_turn"] = steady_turn_pair(preset, cars, lcar, variants, tick)
    return out


def planar_variants(rcs, comp) -> dict:
    """The planar models compared with the linkage car: the seed's equivalent model (roll
    centres on the ground, rigid steering), with the rig's roll-centre heights, and with
    those and the rig's link compliance steer (vehicle.analytic.planar.PlanarModel)."""
    return {"planar_ground_rc": {"roll_centres": (0.0, 0.0)},
            "planar_rig_rc": {"roll_centres": rcs},
            "planar_rig_rc_compliance": {"roll_centres": rcs, "compliance_steer": comp}}


def _planar_fits(result, car, variants) -> dict:
    """NRMSE of each planar variant driven by ``result``'s steer and speed, against
    ``result``."""
    fits = {}
    for label, kw in variants.items():
        pl = planar_counterpart(result, car.params, car.tyre, **kw)
        fits[label] = {ch: mm.as_dict() for ch, mm in
                       compare(result.channels, pl, ["ay", "yaw_rate"]).items()}
    return fits


def steady_turn_pair(preset: str, cars: dict, lcar, variants: dict, tick=None) -> dict:
    """ISO 4138 r40 (left) for both cars; the planar models driven by the linkage car's
    steer and speed, binned by its lateral acceleration."""
    sc = load_scenario(STEADY_TURN)
    out, results = {}, {}
    for k, ov in cars.items():
        sim = Simulation(make_car(preset, ov), sc.road, sc.timestep)
        sim.reset(speeds=sc.initial_speed, x0=sc.initial_x)
        results[k] = sim.run(sc.duration, sc.driver(sim.cars[0].params), sc.output_interval)
        if tick:
            tick()
        ev = iso4138.evaluate(results[k], scenario=sc)
        ev["realtime_factor"] = float(results[k].meta["realtime_factor"])
        out[k] = ev
    lk = results[LINKAGE]
    ay = lk["ay"]
    t = lk["time"]
    ok = t >= 3.0
    edges = np.arange(0.0, float(np.max(ay[ok])) + 1.0, 1.0)
    planar = {}
    for label, kw in variants.items():
        pl = planar_counterpart(lk, lcar.params, lcar.tyre, **kw)
        p_ay = np.interp(t, pl["time"], pl["ay"])
        p_r = np.interp(t, pl["time"], pl["yaw_rate"])
        rows = []
        for lo, hi in zip(edges[:-1], edges[1:]):
            sel = ok & (ay >= lo) & (ay < hi)
            if sel.sum() < 10:
                continue
            rows.append({"ay": float(np.mean(ay[sel])),
                         "ay_error": float(np.mean(p_ay[sel]) / np.mean(ay[sel]) - 1),
                         "yaw_rate_error": float(np.mean(p_r[sel]) / np.mean(lk["yaw_rate"][sel])
                                                 - 1)})
        planar[label] = rows
    out["planar"] = planar
    out["parting"] = _parting(out[EQUIVALENT]["curve"], out[LINKAGE]["curve"])
    return out


def _parting(eq_curve: list[dict], lk_curve: list[dict]) -> dict:
    """Steer and roll of both cars at the same lateral acceleration (the linkage car's bins,
    the equivalent car's curve interpolated); per quantity the first lateral acceleration
    where their relative difference exceeds PART_THRESHOLD (None: nowhere), the largest
    difference and the difference in the last bin (nearest the limit)."""
    ay_eq = np.array([c["ay"] for c in eq_curve])
    rows = []
    for c in lk_curve:
        if c["ay"] < 0.5 or c["ay"] > ay_eq.max():
            continue
        st = float(np.interp(c["ay"], ay_eq, [e["steer_deg"] for e in eq_curve]))
        ro = float(np.interp(c["ay"], ay_eq, [e["roll_deg"] for e in eq_curve]))
        rows.append({"ay": c["ay"], "steer_eq_deg": st, "steer_lk_deg": c["steer_deg"],
                     "roll_eq_deg": ro, "roll_lk_deg": c["roll_deg"],
                     "steer_diff": c["steer_deg"] / st - 1, "roll_diff": c["roll_deg"] / ro - 1})
    out = {"rows": rows}
    for key in ("steer", "roll"):
        diffs = [r[f"{key}_diff"] for r in rows]
        above = [r["ay"] for r, v in zip(rows, diffs) if abs(v) > PART_THRESHOLD]
        i_max = int(np.argmax(np.abs(diffs))) if diffs else 0
        out[key] = {"first_ay_above": above[0] if above else None,
                    "max_diff": diffs[i_max] if diffs else 0.0,
                    "max_diff_ay": rows[i_max]["ay"] if rows else 0.0,
                    "limit_diff": diffs[-1] if diffs else 0.0,
                    "limit_ay": rows[-1]["ay"] if rows else 0.0}
    return out


def roll_centre_migration(params, tyre, axle: int = 0, max_deg: float = 4.0,
                          points: int = 17) -> dict:
    """Kinematic roll centre of the installed linkage of ``axle`` against body roll (K&C
    rig)."""
    s = axle_setup(params, tyre, axle)
    rig = kc.KCRig(s.hp, params, tyre, s.spring)
    design = kc.design_point(rig)
    c = kc.roll_curves(rig, math.radians(max_deg), points)
    return {"roll": c["roll"].tolist(), "height": c["roll_centre_height"].tolist(),
            "lateral": c["roll_centre_lateral"].tolist(),
            "camber_left": c["camber_left"].tolist(), "camber_right": c["camber_right"].tolist(),
            "design_height": float(design["roll_centre_height"]), "hardpoints": s.hp.name,
            "travel_rate": s.travel_rate,
            "travel_unit": "rad/m" if s.hp.type == "double_wishbone" else "m/m",
            "steer_per_tie_rod": s.steer_per_tie_rod,
            "steer_map_error": s.steer_map_error,
            "coil_rate": s.spring.coil_rate, "upright_mass": s.hp.masses["upright"],
            "compliance": s.hp.compliance,
            "compliance_toe_per_fy_tyre": float(design["compliance_toe_per_fy_tyre"]),
            "compliance_understeer": float(design["compliance_understeer"]),
            "compliance_steer_per_fy": float(design["compliance_steer_per_fy"]),
            "compliance_steer_per_mz": float(design["compliance_steer_per_mz"]),
            "pneumatic_trail": float(design["pneumatic_trail"])}


def _rc_at(rc: dict, roll: float) -> tuple[float, float]:
    return (float(np.interp(abs(roll), rc["roll"], rc["height"])),
            float(np.interp(abs(roll), rc["roll"], rc["lateral"])))


def _pct(x) -> str:
    return f"{100 * x:.2f} %"


PLANAR_LABELS = {"planar_ground_rc": "ground RC", "planar_rig_rc": "rig RC",
                 "planar_rig_rc_compliance": "rig RC + compliance"}


def _planar_table(result: dict) -> list[str]:
    z = result["planar_roll_centres"]
    rows = ["", "## The equivalent planar model against the linkage car", "",
            "NRMSE of ay / yaw rate; the seed's model (roll centres on the ground, rigid "
            f"steering), with the rig's roll centres (front {1000 * z[0]:.1f} mm, rear "
            f"{1000 * z[1]:.1f} mm), and with those and the rig's link compliance steer:", "",
            "| case | " + " | ".join(PLANAR_LABELS.values()) + " |",
            "|---|" + "---|" * len(PLANAR_LABELS)]
    for case, run in result["runs"].items():
        cells = [f"{_pct(run['planar'][k]['ay']['nrmse'])} / "
                 f"{_pct(run['planar'][k]['yaw_rate']['nrmse'])}" for k in PLANAR_LABELS]
        rows.append(f"| {case} | " + " | ".join(cells) + " |")
    return rows


def _steady_turn_table(st: dict) -> list[str]:
    eq, lk = st[EQUIVALENT], st[LINKAGE]
    lines = ["", "## Steady turn towards the limit (ISO 4138, R = 40 m, left)", "",
             "| | equivalent car | linkage car |", "|---|---|---|"]
    for key, label, fmt in (("understeer_gradient_deg_per_g", "understeer gradient, 1-4 m/s2 "
                             "[deg/g]", "{:.2f}"),
                            ("understeer_gradient_at_6_deg_per_g", "local understeer gradient "
                             "at 6 m/s2 [deg/g]", "{:.2f}"),
                            ("roll_gradient_deg_per_g", "roll gradient [deg/g]", "{:.2f}"),
                            ("side_slip_gradient_deg_per_g", "side-slip gradient [deg/g]",
                             "{:.2f}"),
                            ("max_ay", "highest lateral acceleration on the circle [m/s2]",
                             "{:.2f}"),
                            ("realtime_factor", "real-time factor of the run", "{:.0f}")):
        lines.append(f"| {label} | {fmt.format(eq[key])} | {fmt.format(lk[key])} |")
    lines += ["", "Steer and roll at the same lateral acceleration (linkage car's bins):", "",
              "| ay [m/s2] | steer eq / lk [deg] | difference | roll eq / lk [deg] | "
              "difference |", "|---|---|---|---|---|"]
    for r in st["parting"]["rows"]:
        lines.append(f"| {r['ay']:.2f} | {r['steer_eq_deg']:.3f} / {r['steer_lk_deg']:.3f} | "
                     f"{100 * r['steer_diff']:+.1f} % | {r['roll_eq_deg']:.2f} / "
                     f"{r['roll_lk_deg']:.2f} | {100 * r['roll_diff']:+.1f} % |")
    lines += ["", "The planar models driven by the linkage car's steer and speed on the circle "
              "(relative error of their mean ay in 1 m/s2 bins of the linkage car's ay):", "",
              "| ay [m/s2] | " + " | ".join(PLANAR_LABELS.values()) + " |",
              "|---|" + "---|" * len(PLANAR_LABELS)]
    for i, g in enumerate(st["planar"]["planar_ground_rc"]):
        cells = [f"{100 * st['planar'][k][i]['ay_error']:+.2f} %" for k in PLANAR_LABELS]
        lines.append(f"| {g['ay']:.2f} | " + " | ".join(cells) + " |")
    return lines


def report_markdown(result: dict) -> str:
    """The comparison as Markdown (tables of NRMSE, steady values, roll centres)."""
    rcs = result["roll_centre"]
    dg, mm = 180 / math.pi, 1000.0
    lines = [f"# {result['preset']}: {result['label']} vs the equivalent car", "",
             "Reference: the equivalent car (vertical slides, roll centres on the ground). "
             "Same vehicle file, tyre and callback; the linkage corners carry the same total "
             "mass, wheel rate, damping, bar and static loads (vehicle.linkage.car).", ""]
    for axle, rc in rcs.items():
        steer = (f", steering {abs(rc['steer_per_tie_rod']) * dg / mm:.3f} deg of road-wheel "
                 f"angle per mm of tie rod (map error {rc['steer_map_error']:.1e} rad)"
                 if axle == "front" else "")
        links = ", ".join(f"{k} {v / 1e6:g} kN/mm" for k, v in rc["compliance"].items()
                          if k != "damping_time") or "rigid links"
        lines.append(f"* {axle} linkage {rc['hardpoints']} at design: kinematic roll centre "
                     f"{rc['design_height'] * mm:.1f} mm, coil {rc['coil_rate'] / 1000:.1f} "
                     f"N/mm, travel-joint rate {rc['travel_rate']:.3f} "
                     f"{rc['travel_unit']}{steer}; link "
                     "compliance "
                     f"({links}): toe {rc['compliance_toe_per_fy_tyre'] * 1000 * dg:+.4f} deg "
                     "per kN of cornering force with the tyre's aligning moment (pneumatic "
                     f"trail {rc['pneumatic_trail'] * mm:.0f} mm), i.e. "
                     f"{rc['compliance_understeer'] * GRAVITY * dg:+.3f} deg/g of compliance "
                     "understeer (vehicle.linkage.kc).")
    first = next(iter(rcs))
    lines += ["", "## NRMSE (normalised by the equivalent car's peak) and steady values", "",
              "| run | NRMSE ay | NRMSE yaw rate | NRMSE roll | ay eq / lk [m/s2] | "
              "yaw rate eq / lk [rad/s] | roll eq / lk [deg] | "
              f"{first} RC height / lateral at that roll [mm] |",
              "|---|---|---|---|---|---|---|---|"]
    for case, r in result["runs"].items():
        m, st = r["metrics"], r["steady"]
        eq, lk = st[EQUIVALENT], st[LINKAGE]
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
        h, y = _rc_at(rcs[first], roll_pk)
        lines.append(f"| {label} | {m['ay']['nrmse']:.3f} | {m['yaw_rate']['nrmse']:.3f} | "
                     f"{m['roll']['nrmse']:.3f} | {vals[0]:.2f} / {vals[1]:.2f} | "
                     f"{vals[2]:.4f} / {vals[3]:.4f} | {vals[4]:.2f} / {vals[5]:.2f} | "
                     f"{h * mm:.0f} / {y * mm:+.0f} |")
    for axle, rc in rcs.items():
        lines += ["", f"## Roll-centre migration, {axle} axle (K&C rig, body roll, right side "
                  "down +)", "", "| roll [deg] | RC height [mm] | RC lateral [mm] | "
                  "camber L / R [deg] |", "|---|---|---|---|"]
        for i in range(0, len(rc["roll"]), 2):
            if rc["roll"][i] < -1e-9:
                continue
            lines.append(f"| {rc['roll'][i] * dg:.1f} | {rc['height'][i] * mm:.1f} | "
                         f"{rc['lateral'][i] * mm:+.1f} | {rc['camber_left'][i] * dg:+.2f} / "
                         f"{rc['camber_right'][i] * dg:+.2f} |")
    lines += _planar_table(result)
    if "steady_turn" in result:
        lines += _steady_turn_table(result["steady_turn"])
    lines += ["", "## Where they part", "", _diagnosis(result), ""]
    return "\n".join(lines)


def _diagnosis(result: dict) -> str:
    rcs = result["roll_centre"]
    mm = 1000.0
    first = next(iter(rcs))
    lc = result["runs"]["lane_change"]["metrics"]
    steps = [(k, r) for k, r in result["runs"].items() if k.startswith("step_")]
    rows = []
    for k, r in steps:
        eq, lk = r["steady"][EQUIVALENT], r["steady"][LINKAGE]
        h, _ = _rc_at(rcs[first], lk["roll"])
        rows.append((eq["ay"], 1 - lk["roll"] / eq["roll"], h, lk["yaw_rate"] / eq["yaw_rate"] - 1))
    trend = " -> ".join(f"{100 * d:.1f} % at {ay:.1f} m/s2 ({first} RC {h * mm:.0f} mm)"
                        for ay, d, h, _ in rows)
    yaw = " -> ".join(f"{100 * y:+.1f} %" for *_, y in rows)
    heights = ", ".join(f"{a} {rc['design_height'] * mm:.0f} mm" for a, rc in rcs.items())
    budget = sum(rc["compliance_understeer"] for rc in rcs.values()) * GRAVITY * 180 / math.pi
    text = (f"Lateral acceleration and yaw rate agree closely in the lane change (NRMSE ay "
            f"{lc['ay']['nrmse']:.3f}, yaw rate {lc['yaw_rate']['nrmse']:.3f}): same tyres, "
            "steer, wheel rates and bars. Roll is where they part: the equivalent car's roll "
            f"centres are on the ground, the linkage's are high at design ({heights}), so "
            "part of the lateral load transfer goes through the links (geometric, no roll) "
            "instead of the springs. Roll deficit of the linkage car in the step steers: "
            f"{trend}: it follows the kinematic roll-centre height, which migrates down and "
            "sideways with roll (tables above). Yaw-rate difference in the step steers: "
            f"{yaw}. The links' compliance adds {budget:+.3f} deg/g of understeer by the rig "
            "at small slip (the aligning moment shrinks as the slip grows, and with it this "
            "share), which the equivalent car does not have.")
    st = result.get("steady_turn")
    if st:
        p = st["parting"]
        eq, lk = st[EQUIVALENT], st[LINKAGE]
        def part(q):
            first = (f"first above {100 * PART_THRESHOLD:.0f} % at {q['first_ay_above']:.1f} "
                     "m/s2" if q["first_ay_above"] is not None else
                     f"never above {100 * PART_THRESHOLD:.0f} %")
            return (f"{first}, at most {100 * q['max_diff']:+.1f} % (at {q['max_diff_ay']:.1f} "
                    f"m/s2), {100 * q['limit_diff']:+.1f} % in the last bin "
                    f"({q['limit_ay']:.1f} m/s2)")

        text += (" On the 40 m circle (ISO 4138) the understeer gradients are "
                 f"{eq['understeer_gradient_deg_per_g']:.2f} and "
                 f"{lk['understeer_gradient_deg_per_g']:.2f} deg/g (equivalent / linkage), "
                 f"the roll gradients {eq['roll_gradient_deg_per_g']:.2f} and "
                 f"{lk['roll_gradient_deg_per_g']:.2f} deg/g, the highest lateral acceleration "
                 f"{eq['max_ay']:.2f} and {lk['max_ay']:.2f} m/s2. Steer at equal lateral "
                 f"acceleration: {part(p['steer'])}; roll: {part(p['roll'])}.")
    return text


def _plots(res: dict, out: Path, tag: str) -> list[Path]:
    """Steady-state ay, yaw rate and roll against steer in the step steers; steer and roll
    against ay on the circle; the roll-centre migration of each linkage axle."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = sorted((float(k[5:]), v) for k, v in res["runs"].items() if k.startswith("step_"))
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), dpi=100)
    for ax, ch, scale, unit in zip(axes, ("ay", "yaw_rate", "roll"), (1.0, 180 / math.pi,
                                                                       180 / math.pi),
                                   ("m/s^2", "deg/s", "deg")):
        for car, style in ((EQUIVALENT, "ko-"), (LINKAGE, "rs--")):
            ax.plot([a for a, _ in steps], [scale * v["steady"][car][ch] for _, v in steps],
                    style, label=car)
        ax.set_xlabel("road-wheel steer [rad]")
        ax.set_ylabel(f"steady {ch} [{unit}]")
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    fig.suptitle(f"step steers at {kmh(STEP_SPEED):.0f} km/h: equivalent car vs {res['label']}")
    fig.tight_layout()
    paths = [out / f"steady_{tag}.png"]
    fig.savefig(paths[-1])
    plt.close(fig)
    if "steady_turn" in res:
        st = res["steady_turn"]
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), dpi=100)
        for car, style in ((EQUIVALENT, "ko-"), (LINKAGE, "rs--")):
            c = st[car]["curve"]
            axes[0].plot([r["ay"] for r in c], [r["steer_deg"] for r in c], style, label=car)
            axes[1].plot([r["ay"] for r in c], [r["roll_deg"] for r in c], style, label=car)
        for ax, lab in zip(axes, ("road-wheel steer [deg]", "roll [deg]")):
            ax.set_xlabel("lateral acceleration [m/s^2]")
            ax.set_ylabel(lab)
            ax.grid(True, alpha=0.3)
        axes[0].legend()
        fig.suptitle(f"ISO 4138, R = 40 m: equivalent car vs {res['label']}")
        fig.tight_layout()
        paths.append(out / f"steady_turn_{tag}.png")
        fig.savefig(paths[-1])
        plt.close(fig)
    fig, ax = plt.subplots(figsize=(5, 3.6), dpi=100)
    for (axle, rc), color in zip(res["roll_centre"].items(), ("b", "m")):
        ax.plot(np.degrees(rc["roll"]), 1000 * np.asarray(rc["height"]), f"{color}-",
                label=f"{axle} height")
        ax.plot(np.degrees(rc["roll"]), 1000 * np.asarray(rc["lateral"]), f"{color}--",
                label=f"{axle} lateral")
    ax.set_xlabel("body roll [deg]")
    ax.set_ylabel("roll centre [mm]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("kinematic roll centre (K&C rig)")
    fig.tight_layout()
    paths.append(out / f"roll_centre_{tag}.png")
    fig.savefig(paths[-1])
    plt.close(fig)
    return paths


def layout_tag(front: str, rear: str) -> str:
    short = {"double_wishbone": "dw", "mcpherson": "mcp", EQUIVALENT: "eq"}
    return f"{short.get(front, front)}_front_{short.get(rear, rear)}_rear"


def write_report(out: str | Path, preset: str = "sedan", layouts=(("double_wishbone",
                 EQUIVALENT),), amplitudes=STEP_AMPLITUDES, steady_turn: bool = True) -> Path:
    """Run the comparison of each (front, rear) layout and write ``linkage_compare.md``
    (and ``.json``, keyed by layout tag) with its plots in ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    texts, data = [], {}

    # 2 cars x (lane change, the step steers, the steady turn) per layout
    bar = progress(len(layouts) * 2 * (1 + len(amplitudes) + bool(steady_turn)),
                   "linkage-compare", "run")
    for front, rear in layouts:
        res = run_pair(preset, front, rear, amplitudes, steady_turn=steady_turn,
                       tick=lambda: bar.update(1))
        tag = layout_tag(front, rear)
        data[tag] = res
        texts.append(report_markdown(res))
        pngs = _plots(res, out, tag)
        texts.append("\n".join(f"![{p.stem}]({p.name})" for p in pngs))
    bar.close()
    path = out / "linkage_compare.md"
    path.write_text("\n\n".join(texts))
    (out / "linkage_compare.json").write_text(json.dumps(data, indent=1, default=str))
    return path


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("preset", nargs="?", default="sedan",
                   help="vehicle preset or file whose axles are compared")
    p.add_argument("--out", default="out/linkage_compare")
    p.add_argument("--front", default="double_wishbone",
                   choices=("double_wishbone", "mcpherson", EQUIVALENT, "all"),
                   help="front axle of the linkage car (all: double_wishbone and mcpherson)")
    p.add_argument("--rear", default=EQUIVALENT, choices=("double_wishbone", EQUIVALENT),
                   help="rear axle of the linkage car")
    p.add_argument("--no-steady-turn", action="store_true",
                   help="skip the ISO 4138 r40 steady turn (2 x 72 s simulated)")


def main(args=None) -> int:
    """CLI entry: ``args`` an argparse Namespace or a list of words."""
    if args is None or isinstance(args, (list, tuple)):
        ap = argparse.ArgumentParser(prog="vehicle linkage-compare",
                                     description=__doc__.split("\n\n")[0])
        add_arguments(ap)
        args = ap.parse_args(args)
    fronts = ("double_wishbone", "mcpherson") if args.front == "all" else (args.front,)
    try:
        path = write_report(args.out, args.preset, [(f, args.rear) for f in fronts],
                            steady_turn=not args.no_steady_turn)
    except ValueError as exc:
        raise SystemExit(f"vehicle linkage-compare: {exc}") from None
    print(path.read_text())
    print(f"  {path}")
    return 0


__all__ = ["run_pair", "roll_centre_migration", "report_markdown", "write_report", "main",
           "add_arguments", "steady_turn_pair", "layout_overrides", "layout_tag"]

if __name__ == "__main__":  # python -m vehicle.studies.linkage_compare sedan --out DIR
    raise SystemExit(main())
