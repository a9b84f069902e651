"""The speed-hump study's report (vehicle.studies.hump_study): ``report.md`` with the map,
where the anti-roll-bar finding holds and why (vehicle.studies.hump_physics.reasons),
``summary.json``, ``timeseries.npz`` and the plots.

Units at this edge: travel in mm, roll in deg and deg/s, margins in percent of the value
without the bars; everything in ``summary.json`` is SI (radians, metres, seconds).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from vehicle.conventions import CORNERS, deg
from vehicle.results import write_json
from vehicle.studies.hump_cases import MEASURE_NAMES, TRAVEL_MEASURES, Case

HEAT_MEASURES = ("fl", "fr", "rl", "rr", "front", "rear", "all", "rms", "front_twist",
                 "rear_twist", "roll", "roll_rate")


def _case(v, l, lay, bar):
    return Case(float(v), float(l), lay, bar).name


def _selected(study) -> list[tuple[float, float]]:
    """(length, speed) pairs whose time histories are plotted: the longest hump at the
    lowest, a middle and the highest grid speed, and the shortest at the highest."""
    speeds, lengths = study.meta["speeds_kmh"], study.meta["lengths_m"]
    pick = sorted({speeds[0], speeds[len(speeds) // 2], speeds[-1]})
    out = [(max(lengths), v) for v in pick]
    if min(lengths) != max(lengths):
        out.append((min(lengths), speeds[-1]))
    return out


def plots(study, out: Path) -> list[Path]:
    """The map as heat maps of the margins, and time histories of selected cases."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m = study.meta
    speeds, lengths = m["speeds_kmh"], m["lengths_m"]
    paths = []
    fig, axs = plt.subplots(4, 3, figsize=(3.0 + 1.25 * len(speeds), 11),
                            squeeze=False, layout="constrained")
    for a, key in zip(axs.ravel(), HEAT_MEASURES):
        grid = np.array([[study.map[f"{l:g}"][f"{v:g}"][key]["margin_pct"] for v in speeds]
                         for l in lengths])
        im = a.imshow(grid, cmap="RdBu_r", vmin=-40, vmax=40, aspect="auto", origin="lower")
        for i, l in enumerate(lengths):
            for j, v in enumerate(speeds):
                e = study.map[f"{l:g}"][f"{v:g}"]
                held = key in TRAVEL_MEASURES + CORNERS and e["holds"][key]
                a.text(j, i, f"{grid[i, j]:+.0f}" + ("*" if held else ""), ha="center",
                       va="center", fontsize=7, fontweight="bold" if held else "normal",
                       color="white" if abs(grid[i, j]) > 28 else "black")
        a.set_xticks(range(len(speeds)), [f"{v:g}" for v in speeds], fontsize=7,
                     rotation=45)
        a.set_yticks(range(len(lengths)), [f"{l:g} m" for l in lengths], fontsize=8)
        a.set_title(MEASURE_NAMES[key], fontsize=9)
    for a in axs[-1]:
        a.set_xlabel("speed [km/h]")
    fig.colorbar(im, ax=axs, shrink=0.5, label="margin with vs without bars [%]")
    import textwrap

    title = ("Split hump: margin (with - without) / without [%]; * (bold): the finding "
             "holds by that travel (lower, with roll and roll rate higher)")
    fig.suptitle("\n".join(textwrap.wrap(title, int(11 * fig.get_figwidth()))), fontsize=10)
    p = out / "map.png"
    fig.savefig(p, dpi=100)
    plt.close(fig)
    paths.append(p)

    sel = _selected(study)
    fig, ax = plt.subplots(len(sel), 6, figsize=(20, 2.3 * len(sel)), squeeze=False,
                           layout="constrained")
    for i, (l, v) in enumerate(sel):
        for bar, style in ((True, "-"), (False, "--")):
            h = study.histories[_case(v, l, "split", bar)]
            lab = "with bars" if bar else "without bars"
            for j, c in enumerate(CORNERS):
                ax[i, j].plot(h["t"], 1000 * h[f"travel_{c}"], style, label=lab)
                if bar:
                    ax[i, j].plot(h["t"], 1000 * h[f"road_{c}"], ":", color="0.5", lw=0.8,
                                  label="road under the wheel")
            ax[i, 4].plot(h["t"], deg(h["roll"]), style, label=lab)
            ax[i, 5].plot(h["t"], deg(h["roll_rate"]), style, label=lab)
        ax[i, 0].set_ylabel(f"{l:g} m, {v:g} km/h\ntravel [mm]")
        ax[i, 4].set_ylabel("roll [deg]")
        ax[i, 5].set_ylabel("roll rate [deg/s]")
        for a in ax[i]:
            a.grid(True, alpha=0.3)
            a.axvline(0.0, color="0.6", lw=0.8)
    for j, c in enumerate(CORNERS):
        ax[0, j].set_title(f"{c} (+ bump)")
    ax[0, 4].set_title("roll (+ right side down)")
    ax[0, 5].set_title("roll rate")
    ax[0, 0].legend(fontsize=7)
    for a in ax[-1]:
        a.set_xlabel("time from front axle at hump [s]")
    p = out / "histories_split.png"
    fig.savefig(p, dpi=80)
    plt.close(fig)
    paths.append(p)
    return paths


def _pc(x) -> str:
    return f"{x:+.1f} %"


def _range(a, b, fmt="{:+.1f}") -> str:
    return f"{fmt.format(a)} to {fmt.format(b)} %"


def why_lines(study) -> list[str]:
    """The report's "Why" section from study.reasons (every number from the data or from
    the closed forms of vehicle.studies.hump_physics)."""
    R, P, m = study.reasons, study.meta["physics"], study.meta
    wb, wn = P["with_bars"], P["without_bars"]
    p = study.params
    t1, w, lo, ro, sh, tm = (R["twist_only"], R["warp_rearwards"], R["low_speed"], R["roll"],
                             R["short_humps"], R["timing"])
    L = ["## Why", "",
         "### 1. The bars act on the twist only", "",
         "Each axle's travel is a bounce/pitch part (the mean of its two corners) plus a twist "
         "part (half their difference). A bar resists only the twist: the bounce/pitch parts "
         f"agree with and without the bars within {t1['max_abs_bounce_margin_pct']:.1f} % at "
         "every grid point (what remains is the model's nonlinearity: tyre load, geometry)."]
    if t1["full_width_cases"]:
        L[-1] += (f" On the full-width humps both tracks rise together (the in-phase limit): "
                  f"every travel agrees to {t1['full_width_max_travel_difference_m']:.1e} m, "
                  f"the roll stays below {t1['full_width_max_abs_roll_rad']:.1e} rad and the "
                  f"seat a_w agrees to {t1['full_width_max_a_w_rel_difference']:.1e} "
                  "(relative): there the bars do nothing.")
    L[-1] += " A bar can lower a corner's peak travel only by the share of it that is twist."
    qs = w["quasi_static"]
    K = wb["warp"]["roll_stiffness_suspension"]
    Kn = wn["warp"]["roll_stiffness_suspension"]
    L += ["", "### 2. The bars move the warp rearwards", "",
          f"The bars add {(K[0] - Kn[0]) / 1000:.1f} kN m/rad of roll stiffness at the front "
          f"and {(K[1] - Kn[1]) / 1000:.1f} at the rear, raising the front share from "
          f"{100 * w['front_share_suspension'][0]:.1f} to "
          f"{100 * w['front_share_suspension'][1]:.1f} % (suspension; "
          f"{100 * w['front_share_with_tyres'][0]:.1f} to "
          f"{100 * w['front_share_with_tyres'][1]:.1f} % with the tyres in series). The "
          "quasi-static warp split (`hump_physics.quasi_static_travel`), per unit of road roll "
          "at one axle, without -> with the bars:", "",
          "| input | body roll | front twist | rear twist |", "|---|---|---|---|"]
    for inp in ("front input", "rear input"):
        q = qs[inp]
        L.append(f"| {inp.split()[0]} wheel on the hump | " + " | ".join(
            f"{q[k]['without']:.3f} -> {q[k]['with']:.3f} ({_pc(q[k]['margin_pct'])})"
            for k in ("body_roll", "front_twist", "rear_twist")) + " |")
    L += ["", "The stiffer front axle passes more of its own input into body roll and deflects "
          "less; that roll is taken by the rear suspension, whose wheels are still on the flat "
          "road; and when the rear wheel is on the hump, the stiffer front holds the body back "
          "and the rear twists more. Measured: the front-axle twist is lower with the bars at "
          f"{w['front_twist_lower_points']}/{w['grid_points']} grid points "
          f"({_range(*w['front_twist_margin_range_pct'])}), the rear-axle twist higher at "
          f"{w['rear_twist_higher_points']}/{w['grid_points']} (up to "
          f"{_pc(w['rear_twist_max_margin_pct'])}; {w['rear_twist_higher_where']}). "
          "Quasi-statically the rear's own bar offsets the larger body roll under a front "
          f"input ({_pc(qs['front input']['rear_twist']['margin_pct'])}); in a dynamic "
          "crossing the front input rolls the body more with the bars (section 4), and the "
          "rear twist it drives grows with it."]
    f_roll = ro["roll_frequency_hz"]
    L += ["", "### 3. Low speed: the quasi-static warp split", "",
          f"At {lo['speed_kmh']:g} km/h the rear wheels reach the hump L/V = "
          f"{lo['L_over_V_s']:.2f} s after the front ones, "
          f"{lo['L_over_V_s'] / lo['roll_period_s'][1]:.1f} roll periods of the car without "
          f"bars ({lo['roll_period_s'][1]:.2f} s; {lo['roll_period_s'][0]:.2f} s with): each "
          "axle's input is met nearly quasi-statically, and the closed form of section 2, "
          "driven by the road heights recorded under the wheels, gives the travel:", "",
          "| hump | l/V in roll periods | all-corner peak at (with / without) | margin | "
          "closed form: at, margin | twist vs closed form (front, rear) | roll margin |",
          "|---|---|---|---|---|---|---|"]
    for l, r in lo["per_length"].items():
        dev = r["twist_deviation_pct"]
        fr_dev = max(abs(dev["front_twist_with"]), abs(dev["front_twist_without"]))
        re_dev = max(abs(dev["rear_twist_with"]), abs(dev["rear_twist_without"]))
        L.append(f"| {l} m | {r['hump_duration_over_roll_period']:.1f} | "
                 f"{r['all_corner']['with']} / {r['all_corner']['without']} | "
                 f"{_pc(r['all_margin_pct'])} | {r['closed_form_all_corner']}, "
                 f"{_pc(r['closed_form']['all']['margin_pct'])} | within {fr_dev:.0f} %, "
                 f"{re_dev:.0f} % | {_pc(r['roll_margin_pct'])} |")
    L += ["", "The largest travel is then the rear twist under the front input, which the bars "
          "leave nearly unchanged, and the body roll rises only by the quasi-static "
          f"{_pc(qs['front input']['body_roll']['margin_pct'])}: at low speed the finding "
          "rests on margins of a few percent either way. (A hump that lasts only about one "
          "roll period, l/V ~ 1, excites the body dynamically even at this speed: hence the "
          "larger deviations from the closed form there.)"]
    rs = ro["roll_sign_agreement_wheel_follows"]
    rq = ro["roll_rate_sign_agreement_wheel_follows"]
    hop_s = ro["wheel_follows_min_duration_s"]
    L += ["", "### 4. Roll: the front and rear inputs against the roll period", "",
          "A one-degree-of-freedom roll model (`hump_physics.roll_model_peaks`: the body on the "
          "axles' roll stiffness with the tyres in series and the dampers, driven by the front "
          "road roll and by the rear one L/V later; no wheel hop) gives the roll margin within "
          f"{ro['max_roll_deviation_points_wheel_follows']:.1f} points of the simulation "
          f"wherever the hump lasts at least {hop_s:.3f} s (1.5 wheel-hop periods), with the "
          f"simulation's sign at {rs[0]}/{rs[1]} of those grid points (roll rate {rq[0]}/"
          f"{rq[1]}). The bars raise the roll stiffness (roll frequency {f_roll[1]:.2f} -> "
          f"{f_roll[0]:.2f} Hz) and the front share, not the roll damping. Where the input "
          "is fast against the roll period the stiffer axle passes more of it into the body: "
          "roll and roll rate rise."]
    follow = ro["roll_not_higher_wheel_follows"]
    T_soft = ro["roll_period_s"][1]
    if follow:
        ratios = [r["hump_duration_s"] / T_soft for r in follow]
        L[-1] += (" Where the front wheel's input lasts a few roll periods, the softer car "
                  "(without bars) overshoots its quasi-static roll more and cancels the "
                  f"stiffer front share's {_pc(w['quasi_static']['front input']['body_roll']['margin_pct'])}: "
                  "the roll is not higher with the bars at " + ", ".join(
                      f"{r['length_m']:g} m {r['speed_kmh']:g} km/h ({r['sim_roll_margin_pct']:+.1f} %, "
                      f"model {r['model_roll_margin_pct']:+.1f} %)" for r in follow)
                  + f", where l/V = {min(ratios):.1f} to {max(ratios):.1f} roll periods of "
                  "the softer car.")
    hopping = ro["roll_not_higher_hopping"]
    if hopping:
        a = hopping[0]
        L[-1] += (" In the wheel-hop regime (hump shorter than that) the model, without wheel "
                  f"hop, agrees in sign at {ro['roll_sign_agreement_hopping'][0]}/"
                  f"{ro['roll_sign_agreement_hopping'][1]} grid points only; where the roll "
                  "fails there (" + ", ".join(f"{r['length_m']:g} m {r['speed_kmh']:g} km/h"
                                               for r in hopping) + ") the impacts are "
                  f"short kicks; at {a['length_m']:g} m {a['speed_kmh']:g} km/h the roll with "
                  f"the bars peaks {a['t_peak_roll_with_s']:.2f} s after the front impact and "
                  f"without them {a['t_peak_roll_without_s']:.2f} s after it, the rear impact "
                  f"coming at L/V = {a['rear_delay_s']:.2f} s: the two kicks add up in the "
                  f"slower roll mode (quarter period {0.25 / f_roll[1]:.2f} s, about L/V) more "
                  f"than in the faster one ({0.25 / f_roll[0]:.2f} s).")
    L[-1] += f" Roll rate not higher with the bars at: {ro['roll_rate_not_higher_where']}."
    L += ["", "### 5. Short humps at speed: the wheel against a still body", ""]
    if sh["points"]:
        fl = [(r["fl"]["model_margin_pct"], r["fl"]["sim_margin_pct"]) for r in sh["points"]]
        first = {}
        for r in sh["points"]:
            first.setdefault(r["length_m"], r["speed_kmh"])
        where = "; ".join(f"the {l:g} m hump from {v:g} km/h" for l, v in first.items())
        L += [f"Where the hump passes in less than {sh['threshold_s']:.2f} s (0.3 bounce "
              f"periods: {where}) the body has hardly moved while the front wheel is on it: "
              "the front corner is its wheel on the tyre against a still body. A bar then only "
              f"adds k_bar = {p.front.anti_roll_bar_rate / 1000:.1f} kN/m to the wheel's "
              f"{p.front.spring_rate / 1000:.1f} kN/m spring and "
              f"{P['tyre_vertical_stiffness_N_per_m'] / 1000:.1f} kN/m tyre: the static divider "
              f"gives {_pc(sh['divider_margin_pct'][0])} (front; rear "
              f"{_pc(sh['divider_margin_pct'][1])}), the body-fixed hop model "
              f"(`hump_physics.fixed_body_hop_travel`) {_range(min(a for a, _ in fl), max(a for a, _ in fl))} "
              f"for the hump-side front bump travel against the simulation's "
              f"{_range(min(b for _, b in fl), max(b for _, b in fl))} (largest difference "
              f"{sh['max_front_deviation_points']:.1f} points). The hump-side rear corner "
              f"departs from the model (by up to {sh['max_rear_deviation_points']:.1f} points): "
              "when the rear wheel arrives, L/V later, the body is rolling from the front "
              "impact, more with the bars (section 4)."]
    else:
        L += [f"No hump of the grid passes in less than {sh['threshold_s']:.2f} s (0.3 bounce "
              "periods), so no grid point is in the still-body limit."]
    fast = [f"{v:.0f} km/h on the {l} m hump"
            for l, v in sh["speed_hump_shorter_than_hop_kmh"].items() if v <= max(m["speeds_kmh"])]
    hop_ms = 1000 * sh["hop_period_s"][0]
    if fast:
        L[-1] += (f" The wheel's input lasts less than a wheel-hop period ({hop_ms:.0f} ms) "
                  "above " + ", ".join(fast) + ": there the tyre, not the spring, takes the "
                  "hump, and the contact model matters (the single-point contact used here "
                  "follows the hump's profile; rerun with `--set tyre.contact_points=15` for "
                  "the enveloping tyre).")
    else:
        L[-1] += (f" At every grid point the wheel's input lasts longer than a wheel-hop "
                  f"period ({hop_ms:.0f} ms).")
    L += ["", "### 6. Timing", "",
          "The rear wheels' road input starts one wheelbase of travel after the front "
          f"wheels' ({m['wheelbase_m']:.3f} m; largest error between the measured onsets "
          f"{1000 * tm['max_delay_distance_error_m']:.1f} mm), that is L/V later within "
          f"{tm['max_delay_time_error_pct']:.1f} % (the cruise driver lets the speed drop to "
          f"{100 * tm['min_speed_ratio']:.0f} % of its target on the hump at worst)."]
    return L


def console_lines(cond: dict, fmap: dict) -> list[str]:
    """What `vehicle study hump` prints: the condition under which the finding holds."""
    n_roll = sum(e["roll"]["margin_pct"] > 0 for r in fmap.values() for e in r.values())
    n_rate = sum(e["roll_rate"]["margin_pct"] > 0 for r in fmap.values() for e in r.values())
    n = sum(len(r) for r in fmap.values())
    lines = ["anti-roll-bar finding (with the bars: travel lower, roll angle and roll rate "
             "higher) holds"]
    for m in ("all", "front", "rear", "rms"):
        c = cond[m]
        lines.append(f"  by the {MEASURE_NAMES[m]}: {c['text']} "
                     f"({c['grid_points_holding']}/{c['grid_points']} grid points)")
    lines.append(f"  roll angle higher with the bars at {n_roll}/{n} grid points, roll rate "
                 f"higher at {n_rate}/{n}")
    return lines


def markdown(study, pngs: list[Path]) -> str:
    m, N = study.meta, study.numbers
    speeds, lengths = m["speeds_kmh"], m["lengths_m"]
    fleets = m["fleets"]
    L = ["# Speed-hump ride study: the anti-roll-bar finding mapped", "",
         f"Car `{m['vehicle']}` with its anti-roll bars (front "
         f"{m['anti_roll_bar_rates_N_per_m']['front']:.0f} N/m, rear "
         f"{m['anti_roll_bar_rates_N_per_m']['rear']:.0f} N/m of left-right travel) and "
         f"without; UK round-top humps {m['hump']['height_m'] * 1000:.0f} mm high and "
         + ", ".join(f"{l:g}" for l in lengths) + " m long under the left wheel track only "
         f"(y >= {m['hump']['split_y_min_m']} m) at " + ", ".join(f"{v:g}" for v in speeds)
         + " km/h" + (", and full width at " + ", ".join(f"{v:g}" for v in m["full_speeds_kmh"])
                      + " km/h" if m["full_speeds_kmh"] else "")
         + f"; {m['n_cases']} cases in {len(fleets)} fleets (MuJoCo, step "
         f"{m['timestep_s'] * 1000:g} ms, output {m['output_dt_s'] * 1000:g} ms), "
         f"{m['wall_s']:.0f} s wall, generated from `{m['base_scenario']}`.", "",
         "Signs (vehicle.conventions): roll + = right side down (the left-track hump rolls "
         "the body positive); travel + = bump. Margins: (with - without) / without.", "",
         "## Where the finding holds", "",
         "The seed's finding: with the bars the suspension deflection is lower, yet the body "
         "roll angle and roll rate are higher. By a travel measure it holds where that travel "
         "is lower with the bars and both roll measures are higher; the ends of each speed "
         "range are interpolated where the first margin changes sign.", ""]
    L += [f"    {line}" for line in console_lines(study.conditions, study.map)]
    L += [""] + why_lines(study)
    L += ["", "## The map (split hump, margins in %)", "",
          "Peak |travel| per corner and axle, all-corner peak, r.m.s. over the four corners "
          "(event window), the axle twists, peak |roll|, |roll rate| and the seat's Wk a_w; "
          "the last column marks where the finding holds by the all-corner, front, rear and "
          "r.m.s. travel (x) or not (.). With- and without-bar values: summary.json, `map`.",
          "", "| hump | speed [km/h] | fl | fr | rl | rr | front | rear | all | r.m.s. | "
          "front twist | rear twist | roll | roll rate | seat a_w | holds (all/front/rear/"
          "rms) |", "|---|---|" + "---|" * 14]
    for l in lengths:
        for v in speeds:
            e = study.map[f"{l:g}"][f"{v:g}"]
            cells = " | ".join(f"{e[k]['margin_pct']:+.1f}" for k in (
                "fl", "fr", "rl", "rr", "front", "rear", "all", "rms", "front_twist",
                "rear_twist", "roll", "roll_rate", "a_w"))
            flags = "".join("x" if e["holds"][k] else "." for k in ("all", "front", "rear",
                                                                     "rms"))
            L.append(f"| {l:g} m | {v:g} | {cells} | {flags} |")
    if study.full_map:
        L += ["", "## Full-width humps (in-phase input)", "",
              "| hump | speed [km/h] | all-corner peak with / without [mm] | peak roll with / "
              "without [deg] | seat a_w with / without [m/s^2] |", "|---|---|---|---|---|"]
        for l, row in study.full_map.items():
            for v, e in row.items():
                L.append(f"| {l} m | {v} | {1000 * e['all']['with']:.2f} / "
                         f"{1000 * e['all']['without']:.2f} | {deg(e['roll']['with']):.1e} / "
                         f"{deg(e['roll']['without']):.1e} | {e['a_w']['with']:.4f} / "
                         f"{e['a_w']['without']:.4f} |")
    L += ["", "## All cases", "",
          "| case | heave [mm] | pitch [deg] | roll [deg] | roll rate [deg/s] | "
          + " | ".join(f"{c} bump / rebound [mm]" for c in CORNERS)
          + " | a_w Wk [m/s^2] | VDV [m/s^1.75] |", "|---|---|---|---|---|" + "---|" * 6]
    for name, n in N.items():
        tr = " | ".join(f"{n['travel'][c]['bump'] * 1000:.1f} / "
                        f"{n['travel'][c]['rebound'] * 1000:.1f}" for c in CORNERS)
        L.append(f"| {name} | {n['peak_abs_heave'] * 1000:.1f} | {deg(n['peak_abs_pitch']):.2f} |"
                 f" {deg(n['peak_abs_roll']):.2f} | {deg(n['peak_abs_roll_rate']):.1f} | {tr} | "
                 f"{n['a_w']:.3f} | {n['vdv']:.3f} |")
    sp = m["seat_point"]
    L += ["", "## Method", "",
          "* Each measure: " + "; ".join(f"`{k}` {MEASURE_NAMES[k]}"
                                         for k in TRAVEL_MEASURES + ("front_twist", "roll")) + ".",
          f"* Peaks over t >= -0.3 s from the front axle's arrival at the hump; heave, pitch, "
          "roll and travel as deviations from their pre-hump mean; r.m.s. travel and seat "
          f"comfort over the event window {m['event_window']}.",
          "* Road input under each wheel: the road height at the wheel's design contact point "
          "placed by the body's recorded x, y and yaw; its onset is where it first exceeds "
          "1 mm.",
          f"* Driver's seat: {sp['behind_front_axle_m']} m behind the front axle, "
          f"{sp['y_m']} m left of the centre line, {sp['z_m']} m above the sprung CG (body "
          f"fixed). {m['seat_acceleration']}; {m['weighting']}.",
          "* Fleets: " + "; ".join(f"{f['cars']} cars x {f['duration_s']:.2f} s (build "
                                   f"{f['build_s']:.1f} s, run {f['run_s']:.1f} s)"
                                   for f in fleets) + "; MuJoCo warnings: "
          + (", ".join(f"{k} {v}" for f in fleets for k, v in f["mujoco_warnings"].items())
             or "none") + ".", "", "## Plots", ""]
    L += [f"![{p.stem}]({p.name})" for p in pngs]
    return "\n".join(L) + "\n"


def write_report(study, out) -> list[Path]:
    """``report.md``, ``summary.json``, ``timeseries.npz`` and the PNGs into ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    pngs = plots(study, out)
    write_json(out / "summary.json", {"meta": study.meta, "conditions": study.conditions,
                                      "map": study.map, "full_width_map": study.full_map,
                                      "reasons": study.reasons, "cases": study.numbers})
    arrays = {f"{c}/{k}": v for c, h in study.histories.items() for k, v in h.items()}
    np.savez_compressed(out / "timeseries.npz", **arrays)
    (out / "report.md").write_text(markdown(study, pngs))
    return [out / "report.md", out / "summary.json", out / "timeseries.npz", *pngs]
