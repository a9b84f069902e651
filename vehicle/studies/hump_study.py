"""Speed-hump ride study: where the second seed's anti-roll-bar finding holds, and why.

The seed (Azman, King & Rahnejat 2007, Proc. IMechE Part K 221; docs/azman_2007_speed_bumps.md
and docs/speed_humps.md) drove a car over a split
speed hump (one wheel track only) with and without its anti-roll bar and found that *with
the bar the suspension deflection is lower, yet the body roll angle and roll rate are
higher*. This study maps that finding instead of testing it at one point:

* split UK round-top humps (75 mm high, the base scenario's) of ``LENGTHS_M`` = 0.9, 1.8 and
  3.7 m under the left wheel track, at ``SPEEDS_KMH`` = 5 to 50 km/h;
* the sedan with its anti-roll bars and without them (both bar rates 0);
* full-width humps of every length at ``FULL_SPEEDS_KMH`` (both tracks, the in-phase limit
  in which a bar sees no left-right difference and must change nothing);
* per case and per corner: peak bump, peak rebound, peak |travel| and r.m.s. travel; the
  measures of the map: peak |travel| of each corner, of the front axle (max of fl, fr), of
  the rear axle (max of rl, rr) and of all four corners, and the r.m.s. over the four
  corners; peak |roll| and peak |roll rate|; the driver's-seat ISO 2631 a_w;
* the finding by a travel measure holds where that travel is lower with the bars *and* both
  roll measures are higher; the report names, per measure and hump length, the speed ranges
  where it holds (the ends interpolated on the margin that changes sign) and gives the
  physical reasons, with the figures they rest on (vehicle.studies.hump_physics: the
  roll-stiffness shares, the quasi-static warp split, the front-rear delay L/V against the
  body's roll period, the hump duration against the wheel-hop period).

    from vehicle.studies import hump_study
    study = hump_study.run()                  # 90 cases in a few fleets: about 1 min
    paths = hump_study.write_report(study, "out/hump_study")

Cases are generated from one base scenario (``scenarios/hump_split_20kmh.toml``: its car,
hump height and lateral extent, timestep and cruise driver). One road holds every hump
(split and full, each length), spaced so that no car reaches a hump but its own; each car
starts so that its front axle reaches its hump ``T_LEAD`` seconds after the start. Cases run
in fleets (vehicle.fleet: many cars in one MjModel, never touching) grouped by the time they
need (:func:`fleets`), so the fast cases do not ride along for the slowest one's duration.

Channels and signs: vehicle.results, vehicle.conventions (roll positive = right side down,
so the left-track hump rolls the body positive; travel positive in bump). Windows: peaks
over t >= T_LEAD - 0.3 s; r.m.s. travel and seat comfort over the event window
[T_LEAD - 0.5 s, rear axle off the hump + 1.5 s]; heave, pitch, roll and travel as
deviations from their mean before the hump (0.2 s .. T_LEAD - 0.05 s). The road input under
each wheel is the road height at the wheel's design contact point placed by the body's
recorded x, y and yaw (the pitch moves it by < 1 cm).

Margins are (with - without) / without in percent.
"""
from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from vehicle import comfort
from vehicle.build import CarSpec
from vehicle.conventions import CORNER_AXLE, CORNER_SIDE, CORNERS, kmh
from vehicle.params import parse_override
from vehicle.scenario import load_scenario
from vehicle.simulate import Simulation
from vehicle.studies import hump_physics, hump_report
from vehicle.studies.hump_cases import (FULL_SPEEDS_KMH, LAYOUTS, LENGTHS_M,  # noqa: F401
                                        MAP_MEASURES, MEASURE_NAMES, NO_BAR, PART_MEASURES,
                                        SPEEDS_KMH, TRAVEL_MEASURES, Case, cases)
from vehicle.studies.hump_report import console_lines
from vehicle.tyres import make_tyre

BASE_SCENARIO = "hump_split_20kmh"
T_LEAD = 0.6          # s from the start until the front axle reaches the hump
T_AFTER = 2.0         # s simulated after the rear axle leaves the hump
OUTPUT_DT = 0.002     # s: fs = 500 Hz, above twice Wk's 100 Hz band limit
COMFORT_BEFORE = 0.5  # s of the event window before the hump
COMFORT_AFTER = 1.5   # s of the event window after the rear axle leaves the hump
PEAK_BEFORE = 0.3     # s before the hump where the peak window opens
FLEET_MAX_CARS = 32   # cars per fleet (memory of the recorded states)
FLEET_DURATION_RATIO = 0.7  # a fleet takes cases needing >= this share of its longest run
ONSET = 1e-3          # m of road input under a wheel that counts as its arrival
HUMP_SPACING_MARGIN = 5.0   # m between the farthest reach of one hump's cars and the next

def _check_grid(speeds, lengths, full_speeds) -> None:
    for what, vals, lo, hi in (("speeds", speeds, 1.0, 150.0), ("lengths", lengths, 0.1, 20.0),
                               ("full speeds", full_speeds, 1.0, 150.0)):
        for v in vals:
            if not (math.isfinite(v) and lo <= v <= hi):
                unit = "m" if what == "lengths" else "km/h"
                raise ValueError(f"hump study {what}: {v:g} {unit} is outside [{lo:g}, {hi:g}]")
        if len(set(vals)) != len(vals):
            raise ValueError(f"hump study {what}: repeated values in {list(vals)}")
    if not speeds or not lengths:
        raise ValueError("hump study: give at least one speed and one hump length")


def case_duration(case: Case, wheelbase: float) -> float:
    """Simulated time a case needs [s]: the lead, the hump under both axles, T_AFTER."""
    return T_LEAD + (case.length_m + wheelbase) / case.speed + T_AFTER


def _overrides(overrides) -> dict:
    """Vehicle overrides as a dict: from a dict or a list of ``PATH=VALUE`` words."""
    if not overrides:
        return {}
    if isinstance(overrides, dict):
        return dict(overrides)
    return dict(parse_override(o) for o in overrides)


def plan(speeds=SPEEDS_KMH, lengths=LENGTHS_M, full_speeds=FULL_SPEEDS_KMH,
         base: str = BASE_SCENARIO, output_dt: float = OUTPUT_DT, overrides=None) -> dict:
    """The road, the humps, the per-case scenarios (from the base one) and durations.
    ``overrides`` (dict, or ``PATH=VALUE`` words) change the car of every case; the no-bar
    cases then set both bar rates to 0."""
    speeds, lengths, full_speeds = (tuple(float(v) for v in s)
                                    for s in (speeds, lengths, full_speeds))
    _check_grid(speeds, lengths, full_speeds)
    sc = load_scenario(base)
    split = [f for f in sc.road.features if f.type == "round_top"]
    if len(split) != 1 or not math.isfinite(split[0].y_min):
        raise ValueError(f"{base}: expected one split round_top hump")
    template = split[0]
    user = _overrides(overrides)
    params = sc.vehicle(user)
    L = params.wheelbase
    cs = cases(speeds, lengths, full_speeds)
    dur = {c: case_duration(c, L) for c in cs}
    v_max = max(c.speed for c in cs)
    reach = v_max * (max(dur.values()) - T_LEAD) + template.length  # past a hump's start
    humps, x = {}, template.x_start
    for l in lengths:
        for lay in LAYOUTS:
            if lay == "full" and not full_speeds:
                continue
            f = replace(template, x_start=x, length=l)
            if lay == "full":
                f = replace(f, y_min=-math.inf, y_max=math.inf)
            humps[(l, lay)] = f
            # the next hump: beyond this one's cars (front wheels incl.) for the whole run,
            # and the next cars start behind it with their rear wheels clear of this one
            x += max(reach, l) + params.a + HUMP_SPACING_MARGIN
    feats = [dict(type=f.type, x_start=f.x_start, length=f.length, height=f.height,
                  edge_ramp=f.edge_ramp,
                  **({"y_min": f.y_min} if math.isfinite(f.y_min) else {}),
                  **({"y_max": f.y_max} if math.isfinite(f.y_max) else {}))
             for f in humps.values()]
    scen = {}
    for c in cs:
        h = humps[(c.length_m, c.layout)]
        x0 = h.x_start - params.a - c.speed * T_LEAD
        scen[c] = sc.with_changes(duration=dur[c], **{
            "scenario.name": f"hump_study_{c.name}", "scenario.output_interval": output_dt,
            "road.features": feats, "road.length": x + reach, "initial.speed_kmh": c.speed_kmh,
            "initial.x": x0, "driver.speed_kmh": c.speed_kmh,
            "vehicle.set": {**sc.vehicle_overrides, **user, **c.overrides}})
    road = next(iter(scen.values())).road
    return {"base": sc, "template": template, "humps": humps, "road": road, "scenarios": scen,
            "durations": dur, "output_dt": output_dt, "speeds": speeds, "lengths": lengths,
            "full_speeds": full_speeds, "params": params, "overrides": user}


def fleets(durations: dict, max_cars: int = FLEET_MAX_CARS,
           ratio: float = FLEET_DURATION_RATIO) -> list[list]:
    """Cases grouped into fleets: longest first; a fleet is closed when it holds
    ``max_cars`` or the next case needs less than ``ratio`` of its longest duration."""
    order = sorted(durations, key=lambda c: (-durations[c], c.name))
    groups: list[list] = []
    for c in order:
        g = groups[-1] if groups else None
        if g is None or len(g) >= max_cars or durations[c] < ratio * durations[g[0]]:
            groups.append([c])
        else:
            g.append(c)
    return groups


# -------------------------------------------------------------------------------- analysis --
def _ref(t, y):
    i = (t > 0.2) & (t < T_LEAD - 0.05)
    return float(np.mean(y[i])) if i.any() else 0.0


def road_input(result, params, road) -> np.ndarray:
    """Road height [m] (n, 4) under each wheel's design contact point, placed by the body's
    recorded x, y and yaw."""
    x, y, yaw = result["x"], result["y"], result["yaw"]
    c, s = np.cos(yaw), np.sin(yaw)
    out = np.empty((len(x), 4))
    for i, _ in enumerate(CORNERS):
        axle = params.axles[CORNER_AXLE[i]]
        xb, yb = axle.x, CORNER_SIDE[i] * axle.track / 2
        out[:, i] = road.height(x + c * xb - s * yb, y + s * xb + c * yb)
    return out


def _onset(t, z):
    i = np.nonzero(z > ONSET)[0]
    if not len(i):
        return None
    k = int(i[0])
    if k == 0:
        return float(t[0])
    # linear between the samples around the threshold
    return float(t[k - 1] + (ONSET - z[k - 1]) / (z[k] - z[k - 1]) * (t[k] - t[k - 1]))


def analyse(case: Case, result, sim, car: int, pl: dict, seat: comfort.SeatPoint) -> tuple:
    """Per-case numbers (SI; see the module docstring) and the time histories to plot."""
    t = result.time
    p = sim.cars[car].params
    v = case.speed
    w = t >= T_LEAD - PEAK_BEFORE
    t_off = T_LEAD + (case.length_m + p.wheelbase) / v
    win = (t >= T_LEAD - COMFORT_BEFORE) & (t <= t_off + COMFORT_AFTER)
    sl = slice(int(np.argmax(win)), int(len(win) - np.argmax(win[::-1])))
    out = {"case": case.name, "speed_kmh": case.speed_kmh, "length_m": case.length_m,
           "layout": case.layout, "anti_roll_bar": case.bar,
           "anti_roll_bar_rate_front": p["suspension.front.anti_roll_bar_rate"],
           "anti_roll_bar_rate_rear": p["suspension.rear.anti_roll_bar_rate"]}
    for ch in ("heave", "pitch", "roll"):
        y = result[ch] - _ref(t, result[ch])
        out[f"peak_abs_{ch}"] = float(np.max(np.abs(y[w])))
    out["peak_abs_roll_rate"] = float(np.max(np.abs(result["roll_rate"][w])))
    roll = result["roll"] - _ref(t, result["roll"])
    out["t_peak_roll"] = float(t[w][int(np.argmax(np.abs(roll[w])))] - T_LEAD)
    out["min_speed_kmh"] = float(kmh(np.min(result["vx"][w])))
    out["max_roll"] = float(np.max(result["roll"][w] - _ref(t, result["roll"])))
    z_in = road_input(result, p, pl["road"])
    travel, onset = {}, {}
    for i, c in enumerate(CORNERS):
        y = result[f"travel_{c}"]
        off = _ref(t, y)
        yw = y[w] - off
        k = int(np.argmax(np.abs(yw)))
        travel[c] = {"bump": float(np.max(yw)), "rebound": float(np.min(yw)),
                     "peak_abs": float(abs(yw[k])), "t_peak": float(t[w][k] - T_LEAD),
                     "rms": float(np.sqrt(np.mean((y[sl] - off) ** 2))),
                     "pre_hump_offset": off,
                     "peak_road_input": float(np.max(z_in[:, i]))}
        onset[c] = _onset(t, z_in[:, i])
    out["travel"] = travel
    # each axle's travel = a bounce/pitch part (mean of its corners, which no bar touches)
    # and a twist part (half the left-right difference, which the bar resists)
    for axle, (cl, cr) in (("front", ("fl", "fr")), ("rear", ("rl", "rr"))):
        yl = result[f"travel_{cl}"] - travel[cl]["pre_hump_offset"]
        yr = result[f"travel_{cr}"] - travel[cr]["pre_hump_offset"]
        out[f"{axle}_bounce"] = float(np.max(np.abs((yl + yr)[w] / 2)))
        out[f"{axle}_twist"] = float(np.max(np.abs((yl - yr)[w] / 2)))
    out["road_onset_s"] = {c: (None if o is None else o - T_LEAD) for c, o in onset.items()}
    out["front"] = max(travel[c]["peak_abs"] for c in ("fl", "fr"))
    out["rear"] = max(travel[c]["peak_abs"] for c in ("rl", "rr"))
    out["all"] = max(travel[c]["peak_abs"] for c in CORNERS)
    out["all_corner"] = max(CORNERS, key=lambda c: travel[c]["peak_abs"])
    out["rms"] = float(np.sqrt(np.mean([travel[c]["rms"] ** 2 for c in CORNERS])))
    side = ("fl", "rl") if case.layout == "split" else ("fl", "rl", "fr", "rr")
    on_f, on_r = onset["fl"], onset["rl"]
    out["rear_delay_s"] = None if on_f is None or on_r is None else on_r - on_f
    if out["rear_delay_s"] is not None:  # distance travelled between the two arrivals
        vx = result["vx"]
        dist = np.concatenate([[0.0], np.cumsum((vx[1:] + vx[:-1]) / 2 * np.diff(t))])
        out["rear_delay_distance_m"] = float(np.interp(on_r, t, dist) - np.interp(on_f, t, dist))
    out["rear_delay_nominal_s"] = p.wheelbase / v
    out["hump_side_corners"] = list(side)
    kin = comfort.seat_acceleration(result, sim, car, seat)
    fs = kin["fs"]
    wk = comfort.evaluate(kin["az"], fs, "Wk", sl)
    wd = comfort.evaluate(kin["ay_body"], fs, "Wd", sl)
    out["seat"] = {"point_body_m": kin["r_body"].tolist(), "fs_hz": fs,
                   "window_s": [float(t[sl.start]), float(t[sl.stop - 1])],
                   "vertical_Wk": wk.as_dict(), "lateral_Wd": wd.as_dict(),
                   "peak_abs_az_unweighted": float(np.max(np.abs(kin["az"][sl])))}
    out["a_w"] = wk.a_w
    out["vdv"] = wk.vdv
    out["roll"] = out["peak_abs_roll"]
    out["roll_rate"] = out["peak_abs_roll_rate"]
    for c in CORNERS:
        out[c] = travel[c]["peak_abs"]
    hist = {"t": t - T_LEAD, "roll": result["roll"], "roll_rate": result["roll_rate"],
            "heave": result["heave"] - _ref(t, result["heave"]),
            "pitch": result["pitch"] - _ref(t, result["pitch"]),
            "seat_az": kin["az"], "seat_aw": comfort.weight(kin["az"], fs, "Wk")}
    for i, c in enumerate(CORNERS):
        hist[f"travel_{c}"] = result[f"travel_{c}"]
        hist[f"road_{c}"] = z_in[:, i]
    return out, hist


def _pct(with_bar: float, without: float) -> float:
    return 100.0 * (with_bar - without) / without if without else math.nan


def build_map(numbers: dict, speeds, lengths, layout: str = "split") -> dict:
    """The map: ``map[f"{length:g}"][f"{speed:g}"][measure]`` = with, without, margin_pct,
    for every measure of MAP_MEASURES, plus ``holds[measure]`` for the travel measures and
    corners (travel lower with the bars and both roll measures higher)."""
    out = {}
    for l in lengths:
        row = {}
        for v in speeds:
            b = numbers[Case(float(v), float(l), layout, True).name]
            n = numbers[Case(float(v), float(l), layout, False).name]
            e = {m: {"with": b[m], "without": n[m], "margin_pct": _pct(b[m], n[m])}
                 for m in MAP_MEASURES}
            roll_up = e["roll"]["margin_pct"] > 0 and e["roll_rate"]["margin_pct"] > 0
            e["holds"] = {m: bool(e[m]["margin_pct"] < 0 and roll_up)
                          for m in TRAVEL_MEASURES + CORNERS}
            e["all_corner"] = {"with": b["all_corner"], "without": n["all_corner"]}
            e["rear_delay_s"] = b["rear_delay_s"]
            e["rear_delay_nominal_s"] = b["rear_delay_nominal_s"]
            e["t_peak"] = {c: {"with": b["travel"][c]["t_peak"],
                               "without": n["travel"][c]["t_peak"]} for c in CORNERS}
            row[f"{v:g}"] = e
        out[f"{l:g}"] = row
    return out


def _criteria(e: dict, measure: str) -> dict:
    """The three signed margins whose signs make the finding (positive = satisfied)."""
    return {measure: -e[measure]["margin_pct"], "roll": e["roll"]["margin_pct"],
            "roll_rate": e["roll_rate"]["margin_pct"]}


def holding_ranges(fmap: dict, measure: str, length: str) -> list[tuple[float, float]]:
    """Speed intervals [km/h] where the finding holds by ``measure`` on hump ``length``:
    runs of grid speeds where it holds, each end moved to the interpolated zero of the first
    margin that changes sign towards the neighbouring grid speed (a single grid point that
    holds gives an interval around it)."""
    row = fmap[length]
    vs = sorted(row, key=float)
    ok = [row[v]["holds"][measure] for v in vs]
    out = []
    i = 0
    while i < len(vs):
        if not ok[i]:
            i += 1
            continue
        j = i
        while j + 1 < len(vs) and ok[j + 1]:
            j += 1
        lo = float(vs[i]) if i == 0 else _crossing(row[vs[i]], row[vs[i - 1]], measure,
                                                   float(vs[i]), float(vs[i - 1]))
        hi = float(vs[j]) if j == len(vs) - 1 else _crossing(row[vs[j]], row[vs[j + 1]],
                                                             measure, float(vs[j]),
                                                             float(vs[j + 1]))
        out.append((lo, hi))
        i = j + 1
    return out


def _crossing(e_in, e_out, measure, v_in, v_out) -> float:
    """Speed between v_in (holds) and v_out (does not) where the first criterion fails."""
    a, b = _criteria(e_in, measure), _criteria(e_out, measure)
    best = v_out
    for k in a:
        if b[k] <= 0 < a[k]:
            v = v_in + (v_out - v_in) * a[k] / (a[k] - b[k])
            if abs(v - v_in) < abs(best - v_in):
                best = v
    return best


def _fmt_ranges(ranges, v_lo, v_hi) -> str:
    if not ranges:
        return "nowhere"
    if len(ranges) == 1 and ranges[0] == (v_lo, v_hi):
        return f"at every speed ({v_lo:g}-{v_hi:g} km/h)"
    return ", ".join(f"{a:.1f}-{b:.1f} km/h" if round(a, 1) != round(b, 1) else f"{a:.1f} km/h"
                     for a, b in ranges)


def conditions(fmap: dict, speeds, lengths) -> dict:
    """Per measure, per hump length: the speed ranges where the finding holds and the text."""
    out = {}
    v_lo, v_hi = min(speeds), max(speeds)
    for m in TRAVEL_MEASURES + CORNERS:
        per = {f"{l:g}": holding_ranges(fmap, m, f"{l:g}") for l in lengths}
        n_hold = sum(e["holds"][m] for row in fmap.values() for e in row.values())
        n_all = sum(len(row) for row in fmap.values())
        text = "; ".join(f"{l} m hump: {_fmt_ranges(r, v_lo, v_hi)}" for l, r in per.items())
        out[m] = {"ranges_kmh": {l: [list(r) for r in rr] for l, rr in per.items()},
                  "grid_points_holding": n_hold, "grid_points": n_all, "text": text}
    return out


@dataclass
class Study:
    numbers: dict          # case name -> per-case numbers
    histories: dict        # case name -> time histories (t from the front axle's arrival)
    map: dict              # split-hump map (build_map)
    full_map: dict         # full-width (in-phase) map, same layout
    conditions: dict       # per measure: where the finding holds (conditions)
    meta: dict
    params: object = None         # the car with its bars (VehicleParams)
    reasons: dict | None = None   # the report's reasons with their numbers (hump_physics)
    results: dict | None = None   # case name -> vehicle.results.Result (with states)
    sims: dict | None = None      # case name -> (Simulation, car index)


def run(speeds=SPEEDS_KMH, lengths=LENGTHS_M, full_speeds=FULL_SPEEDS_KMH,
        base: str = BASE_SCENARIO, output_dt: float = OUTPUT_DT,
        seat: comfort.SeatPoint | None = None, progress=None,
        max_cars: int = FLEET_MAX_CARS, overrides=None, keep_results: bool = True) -> Study:
    """Run the grid in fleets and analyse it; ``overrides`` as for :func:`plan`.
    ``keep_results=False`` drops each fleet's MuJoCo model and recorded states once its
    cases are analysed (Study.results and Study.sims are then None): less memory."""
    seat = seat or comfort.SeatPoint()
    pl = plan(speeds, lengths, full_speeds, base, output_dt, overrides)
    scen, dur = pl["scenarios"], pl["durations"]
    groups = fleets(dur, max_cars)
    numbers, hist, results, sims, fleet_meta = {}, {}, {}, {}, []
    wall0 = time.perf_counter()
    for gi, group in enumerate(groups):
        t0 = time.perf_counter()
        specs, drivers = [], []
        for k, c in enumerate(group):
            params = scen[c].vehicle()
            specs.append(CarSpec(params, make_tyre(params), f"car{k}"))
            drivers.append(scen[c].driver(params))
        first = scen[group[0]]
        sim = Simulation(specs, pl["road"], first.timestep, lateral_spacing=0.0)
        sim.reset(speeds=[scen[c].initial_speed for c in group],
                  x0=[scen[c].initial_x for c in group])
        t1 = time.perf_counter()
        duration = max(dur[c] for c in group)
        res = sim.run(duration, drivers, first.output_interval, record_states=True)
        res = res if isinstance(res, list) else [res]
        t2 = time.perf_counter()
        for k, (c, r) in enumerate(zip(group, res)):
            numbers[c.name], hist[c.name] = analyse(c, r, sim, k, pl, seat)
            if keep_results:
                results[c.name] = r
                sims[c.name] = (sim, k)
        fleet_meta.append({"cars": len(group), "duration_s": duration, "build_s": t1 - t0,
                           "run_s": t2 - t1, "analyse_s": time.perf_counter() - t2,
                           "mujoco_warnings": res[0].meta.get("mujoco_warnings", {})})
        del res, sim
        if progress:
            progress(f"fleet {gi + 1}/{len(groups)}: {len(group)} cars x {duration:.2f} s: "
                     f"build {t1 - t0:.1f} s, run {t2 - t1:.1f} s")
    wall = time.perf_counter() - wall0
    fmap = build_map(numbers, pl["speeds"], pl["lengths"], "split")
    full = build_map(numbers, pl["full_speeds"], pl["lengths"], "full") \
        if pl["full_speeds"] else {}
    cond = conditions(fmap, pl["speeds"], pl["lengths"])
    t = pl["template"]
    first = next(iter(scen.values()))
    P = pl["params"]
    meta = {"base_scenario": base, "speeds_kmh": list(pl["speeds"]),
            "lengths_m": list(pl["lengths"]), "full_speeds_kmh": list(pl["full_speeds"]),
            "cases": [c.name for c in scen],
            "hump": {"type": t.type, "height_m": t.height, "split_y_min_m": t.y_min,
                     "split_edge_ramp_m": t.edge_ramp,
                     "x_start_m": {f"{k[1]}_{k[0]:g}m": f.x_start
                                   for k, f in pl["humps"].items()}},
            "vehicle": first.vehicle_preset, "vehicle_overrides": pl["overrides"],
            "anti_roll_bar_rates_N_per_m": {"front": P["suspension.front.anti_roll_bar_rate"],
                                            "rear": P["suspension.rear.anti_roll_bar_rate"]},
            "wheelbase_m": P.wheelbase, "timestep_s": first.timestep,
            "output_dt_s": first.output_interval, "t_lead_s": T_LEAD,
            "seat_point": {"behind_front_axle_m": seat.behind_front_axle, "y_m": seat.y,
                           "z_m": seat.z},
            "event_window": f"[{-COMFORT_BEFORE} s, rear axle off the hump + {COMFORT_AFTER}"
                            " s] from the front axle's arrival",
            "weighting": "ISO 2631-1 Wk (vertical) / Wd (lateral), prewarped bilinear IIR",
            "seat_acceleration": "d/dt (central differences) of the seat point's exact "
                                 "velocity from the recorded qpos/qvel",
            "fleets": fleet_meta, "n_cases": len(scen), "wall_s": wall,
            "physics": hump_physics.physics_figures(P)}
    if progress:
        progress(f"{len(scen)} cases in {len(groups)} fleets: {wall:.1f} s wall")
    study = Study(numbers, hist, fmap, full, cond, meta, P, None,
                  results if keep_results else None, sims if keep_results else None)
    study.reasons = hump_physics.reasons(study)
    return study




# ------------------------------------------------------------------------------ report, CLI --
def write_report(study: Study, out) -> list[Path]:
    """``report.md``, ``summary.json``, ``timeseries.npz`` and the PNGs into ``out``
    (vehicle.studies.hump_report)."""
    return hump_report.write_report(study, out)


def _floats(text: str, what: str) -> tuple[float, ...]:
    try:
        vals = tuple(float(v) for v in str(text).split(",") if v.strip())
    except ValueError:
        raise SystemExit(f"vehicle study hump: --{what} {text!r}: expected comma-separated "
                         "numbers, e.g. 5,10,20") from None
    return vals


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="out/hump_study", help="report folder")
    p.add_argument("--speeds", default=",".join(f"{v:g}" for v in SPEEDS_KMH),
                   help="comma-separated speeds of the split humps [km/h]")
    p.add_argument("--lengths", default=",".join(f"{v:g}" for v in LENGTHS_M),
                   help="comma-separated hump lengths [m]")
    p.add_argument("--full-speeds", default=",".join(f"{v:g}" for v in FULL_SPEEDS_KMH),
                   help="speeds of the full-width (in-phase) humps [km/h]; empty for none")
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                   help="vehicle override for every case (the no-bar cases still set both "
                        "bar rates to 0), e.g. tyre.contact_points=15")


def main(args=None) -> int:
    """``vehicle study hump``: ``args`` an argparse Namespace (see add_arguments) or a list
    of command-line words."""
    if args is None or isinstance(args, (list, tuple)):
        ap = argparse.ArgumentParser(prog="vehicle study hump",
                                     description=__doc__.split("\n\n")[0])
        add_arguments(ap)
        args = ap.parse_args(args)

    def opt(name, default):
        v = getattr(args, name, None)
        return ",".join(f"{x:g}" for x in default) if v is None else v

    speeds = _floats(opt("speeds", SPEEDS_KMH), "speeds")
    lengths = _floats(opt("lengths", LENGTHS_M), "lengths")
    full = _floats(opt("full_speeds", FULL_SPEEDS_KMH), "full-speeds")
    try:
        _check_grid(speeds, lengths, full)
    except ValueError as exc:
        raise SystemExit(f"vehicle study hump: {exc}") from None
    from vehicle.progress import Stages

    # a fleet per stage: tqdm on a terminal, whole lines in a log (-q silences it)
    with Stages("hump study") as stages:
        study = run(speeds, lengths, full, progress=stages,
                    overrides=getattr(args, "set", None), keep_results=False)
    for p in write_report(study, args.out):
        print(f"  {p}")
    print("\n".join(console_lines(study.conditions, study.map)))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
