"""The speed-hump study's map of the anti-roll-bar finding (vehicle.studies.hump_study)
and the closed forms behind its reasons (vehicle.studies.hump_physics).

The study runs once per module on a reduced grid (0.9 and 3.7 m humps at 5, 20, 40 km/h,
with and without the bars, plus the full-width humps at 20 km/h: 16 cars in two fleets,
about 20 s). Independent expectations, each with its tolerance:

* the in-phase limit: over a full-width hump the bars change nothing (no left-right
  difference): every travel, the seat a_w agree to rounding, the roll is ~1e-16 rad;
* the bars act on the twist only: each axle's bounce/pitch part agrees within 3 % (the
  remainder is the nonlinearity of tyre and geometry; measured 0.5 % here, 1.8 % on the
  full grid);
* the rear wheels' road input begins one wheelbase of travel after the front ones' (1 cm:
  the pitch moves the contact points by millimetres), and on the short hump at speed the
  rear corner's travel peak follows the front's by L/V (10 %: the peaks are where each
  wheel's own impact puts them);
* the quasi-static closed form of the warp split against the MuJoCo car standing on a
  20 mm block under one wheel, with and without the bars (1 % + 0.05 mm: measured
  0.01 mm), and against the 5 km/h crossing of the 3.7 m hump, three roll periods long
  (twists within 12 %, the bars' margins within 3 points: measured 10 % and 2 points);
* the body-fixed hop model for the hump-side front corner on the short hump at speed
  (bar margin within 1.5 points: measured 0.3);
* the one-degree-of-freedom roll model for the roll margins where the wheels follow the
  hump (within 5 points and the same sign: measured 3.3 points);
* the report's and the console's statements are recomputed from the map.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from vehicle import comfort
from vehicle.conventions import CORNERS
from vehicle.road import Feature
from vehicle.studies import hump_physics as hp
from vehicle.studies import hump_study
from vehicle.studies.hump_study import NO_BAR, TRAVEL_MEASURES, Case

pytestmark = pytest.mark.slow   # the reduced grid: about 20 s of CPU

SPEEDS = (5.0, 20.0, 40.0)
LENGTHS = (0.9, 3.7)
FULL = (20.0,)


@pytest.fixture(scope="module")
def study():
    return hump_study.run(SPEEDS, LENGTHS, FULL)


@pytest.fixture(scope="module")
def report(study, tmp_path_factory):
    out = tmp_path_factory.mktemp("hump_study")
    return out, hump_study.write_report(study, out)


def _entries(study):
    for l in LENGTHS:
        for v in SPEEDS:
            yield l, v, study.map[f"{l:g}"][f"{v:g}"]


# ------------------------------------------------------------------------ the map itself --
def test_map_entries_are_the_cases(study):
    assert [f["mujoco_warnings"] for f in study.meta["fleets"]] == [{}] * len(study.meta["fleets"])
    assert sum(f["cars"] for f in study.meta["fleets"]) == len(study.numbers) == 16
    for l, v, e in _entries(study):
        b = study.numbers[Case(v, l, "split", True).name]
        n = study.numbers[Case(v, l, "split", False).name]
        assert b["anti_roll_bar_rate_front"] > 0 and n["anti_roll_bar_rate_front"] == 0
        for c in CORNERS:
            tb = b["travel"][c]
            assert e[c]["with"] == pytest.approx(max(tb["bump"], -tb["rebound"]))
        assert e["front"]["with"] == max(e["fl"]["with"], e["fr"]["with"])
        assert e["rear"]["without"] == max(e["rl"]["without"], e["rr"]["without"])
        assert e["all"]["with"] == max(e[c]["with"] for c in CORNERS)
        assert e["rms"]["with"] == pytest.approx(
            math.sqrt(np.mean([b["travel"][c]["rms"] ** 2 for c in CORNERS])))
        for k in ("roll", "roll_rate", "all", "rms", "front_twist"):
            assert e[k]["margin_pct"] == pytest.approx(
                100 * (e[k]["with"] - e[k]["without"]) / e[k]["without"])
        roll_up = e["roll"]["margin_pct"] > 0 and e["roll_rate"]["margin_pct"] > 0
        for k in TRAVEL_MEASURES + CORNERS:
            assert e["holds"][k] == (e[k]["margin_pct"] < 0 and roll_up)
        # the left-track hump lifts the left: positive roll (right side down) dominates
        assert b["max_roll"] == pytest.approx(b["peak_abs_roll"])
        # the hump-side front wheel's travel: a part of the 75 mm hump (the quasi-static
        # share is 0.11, hump_physics.warp_shares), never more than the hump
        assert 0.08 * 0.075 < b["travel"]["fl"]["bump"] < 0.075


def test_in_phase_limit_bars_change_nothing(study):
    for l in LENGTHS:
        b = study.numbers[Case(20.0, l, "full", True).name]
        n = study.numbers[Case(20.0, l, "full", False).name]
        for c in (b, n):
            assert c["peak_abs_roll"] < 1e-9 and c["peak_abs_roll_rate"] < 1e-8
            for left, right in (("fl", "fr"), ("rl", "rr")):
                assert c["travel"][left]["bump"] == pytest.approx(c["travel"][right]["bump"],
                                                                  abs=1e-9)
        for c in CORNERS:
            for k in ("bump", "rebound", "rms"):
                assert b["travel"][c][k] == pytest.approx(n["travel"][c][k], abs=1e-9)
        assert b["a_w"] == pytest.approx(n["a_w"], rel=1e-9)
    r = study.reasons["twist_only"]
    assert r["full_width_max_travel_difference_m"] < 1e-9
    # split humps: the bars act on the twist only, the bounce/pitch parts stay
    for _, _, e in _entries(study):
        for k in ("front_bounce", "rear_bounce"):
            assert abs(e[k]["margin_pct"]) < 3.0
    assert r["max_abs_bounce_margin_pct"] == pytest.approx(
        max(abs(e[k]["margin_pct"]) for _, _, e in _entries(study)
            for k in ("front_bounce", "rear_bounce")))


def test_rear_input_one_wheelbase_later(study):
    L = study.params.wheelbase
    for name, n in study.numbers.items():
        on = n["road_onset_s"]
        if n["layout"] == "split":
            assert on["fr"] is None and on["rr"] is None, name
        assert n["rear_delay_distance_m"] == pytest.approx(L, abs=0.01), name
        assert n["rear_delay_nominal_s"] == pytest.approx(L / (n["speed_kmh"] / 3.6))
        # the delay in time: L/V, stretched by the speed lost on the hump
        assert 0.99 < n["rear_delay_s"] / n["rear_delay_nominal_s"] < 1.0 / (
            n["min_speed_kmh"] / n["speed_kmh"]) + 0.01, name
    # on the short hump at speed each hump-side corner peaks at its own wheel's impact
    e = study.map["0.9"]["40"]
    for bar in ("with", "without"):
        dt = e["t_peak"]["rl"][bar] - e["t_peak"]["fl"][bar]
        assert dt == pytest.approx(e["rear_delay_nominal_s"], rel=0.10)


# --------------------------------------------------------------- quasi-static closed form --
def test_closed_form_warp_split_against_the_car_on_a_block():
    """The MuJoCo car standing with one wheel on a 20 mm block settles to the travel of
    hump_physics.quasi_static_travel, with and without the bars, front or rear block."""
    from vehicle.drivers import cruise
    from vehicle.params import load_preset
    from vehicle.road import Road
    from vehicle.simulate import Simulation, make_car

    pb = load_preset("sedan")
    pn = pb.with_overrides(NO_BAR)
    h, x_rear = 0.02, 30.0
    road = Road(features=(
        Feature("flat_top", pb.a - 0.85, 1.7, h, ramp_length=0.3, y_min=0.25),
        Feature("flat_top", x_rear - pb.b - 0.85, 1.7, h, ramp_length=0.3, y_min=0.25)))
    params = (pb, pn, pb, pn)
    sim = Simulation([make_car(p, name=f"car{k}") for k, p in enumerate(params)], road,
                     0.001, lateral_spacing=0.0)
    sim.reset(speeds=0.0, x0=[0.0, 0.0, x_rear, x_rear])
    res = sim.run(4.0, [cruise(0.0) for _ in params], 0.01)
    for k, (r, p) in enumerate(zip(res, params)):
        z = hump_study.road_input(r, p, road)[-1]
        hump_side = "fl" if k < 2 else "rl"
        assert z[CORNERS.index(hump_side)] == pytest.approx(h, abs=1e-6)
        assert np.sum(z) == pytest.approx(h, abs=1e-6)   # one wheel on the block
        sim_travel = np.array([r[f"travel_{c}"][-1] for c in CORNERS])
        expect = hp.quasi_static_travel(p, z[None])[0]
        assert np.max(np.abs(sim_travel - expect)) < 0.01 * np.max(np.abs(expect)) + 5e-5
        # settled: the body's roll is the closed form's too
        w = hp.warp_shares(p)["front input" if k < 2 else "rear input"]
        track = p.front.track if k < 2 else p.rear.track
        assert r["roll"][-1] == pytest.approx(w["body_roll"] * h / track, rel=0.02)


def test_warp_shares_by_hand():
    """The closed form's split for a front-only input, from the sedan's rates by hand."""
    from vehicle.params import load_preset

    p = load_preset("sedan")
    kt = 158294.1398119115
    ks_f = 24453.137879749014 * 1.38684 ** 2 / 2 + 15000 * 1.38684 ** 2
    ks_r = 19635.504745231297 * 1.36398 ** 2 / 2 + 5000 * 1.36398 ** 2
    kf = ks_f * (kt * 1.38684 ** 2 / 2) / (ks_f + kt * 1.38684 ** 2 / 2)
    kr = ks_r * (kt * 1.36398 ** 2 / 2) / (ks_r + kt * 1.36398 ** 2 / 2)
    w = hp.warp_shares(p)
    G = w["gravity_term"]
    # the leaning masses: sprung CG and four wheel centres (about 6.2 kN m/rad)
    assert 9.81 * 965.71 * 0.61373 < G < 9.81 * (965.71 * 0.61373 + 4 * 31.9 * 0.344)
    phi = kf / (kf + kr - G)
    assert w["front input"]["body_roll"] == pytest.approx(phi, rel=1e-9)
    assert w["front input"]["front_twist"] == pytest.approx(kf * (1 - phi) / ks_f, rel=1e-9)
    assert w["front input"]["rear_twist"] == pytest.approx(kr * phi / ks_r, rel=1e-9)
    assert w["front_share_suspension"] == pytest.approx(ks_f / (ks_f + ks_r), rel=1e-12)


def test_low_speed_crossing_follows_the_closed_form(study):
    """5 km/h over the 3.7 m hump (L/V = 3 roll periods): the axle twists and the bars'
    margins of the quasi-static closed form, driven by the recorded road input."""
    r = study.reasons["low_speed"]["per_length"]["3.7"]
    assert r["hump_duration_over_roll_period"] > 2.5
    for k, dev in r["twist_deviation_pct"].items():
        assert abs(dev) < 12.0, k
    e = study.map["3.7"]["5"]
    for k in ("front_twist", "rear_twist", "all"):
        assert e[k]["margin_pct"] == pytest.approx(r["closed_form"][k]["margin_pct"], abs=3.0)
    # the largest travel: the rear twist under the front input, at rr
    assert r["closed_form_all_corner"] == e["all_corner"]["with"] == "rr"
    # recompute the closed form from the stored histories
    h = study.histories[Case(5.0, 3.7, "split", True).name]
    w = h["t"] >= -0.3
    z = np.stack([h[f"road_{c}"] for c in CORNERS], axis=1)[w]
    q = hp.quasi_static_travel(study.params, z)
    assert r["closed_form"]["rear_twist"]["with"] == pytest.approx(
        np.max(np.abs(q[:, 2] - q[:, 3])) / 2)


# ---------------------------------------------------------------- fast and dynamic limits --
def test_short_hump_front_corner_is_the_wheel_on_its_tyre(study):
    sh = study.reasons["short_humps"]
    pts = {(r["length_m"], r["speed_kmh"]) for r in sh["points"]}
    assert pts == {(0.9, 20.0), (0.9, 40.0)}       # l/V <= 0.3 bounce periods
    for r in sh["points"]:
        assert r["fl"]["sim_margin_pct"] == pytest.approx(r["fl"]["model_margin_pct"], abs=1.5)
    assert sh["max_front_deviation_points"] < 1.5
    # the model, recomputed; and its static limit: the tyre-spring divider (-7.6 %)
    p = study.params
    V = 40 / 3.6
    f = Feature("round_top", 0.0, 0.9, 0.075)
    mw = hp.fixed_body_hop_travel(p, 0, f, V, True)
    mn = hp.fixed_body_hop_travel(p, 0, f, V, False)
    e = study.map["0.9"]["40"]
    assert 100 * (mw / mn - 1) == pytest.approx(e["fl"]["margin_pct"], abs=1.5)
    kt = 158294.1398119115
    assert hp.divider_margin(p, 0) == pytest.approx(-100 * 15000 / (kt + 24453.137879749014
                                                                     + 15000))
    slow = Feature("round_top", 0.0, 4.0, 0.075)    # slow against the hop: the divider
    x = hp.fixed_body_hop_travel(p, 0, slow, 1.0, True, dt=5e-4)
    assert x == pytest.approx(0.075 * kt / (kt + 24453.137879749014 + 15000), rel=0.01)


def test_roll_follows_the_one_dof_roll_model(study):
    ro = study.reasons["roll"]
    follows = [r for r in ro["points"] if r["wheel_follows"]]
    assert len(follows) >= 4
    for r in follows:
        assert r["sim_roll_margin_pct"] == pytest.approx(r["model_roll_margin_pct"], abs=5.0)
        assert (r["sim_roll_margin_pct"] > 0) == (r["model_roll_margin_pct"] > 0)
        assert (r["sim_roll_rate_margin_pct"] > 0) == (r["model_roll_rate_margin_pct"] > 0)
    # the roll frequency: sqrt((K - G) / I) with and without the bars
    f = ro["roll_frequency_hz"]
    assert f[0] > f[1] and 1.4 < f[0] < 1.8 and 1.0 < f[1] < 1.3
    # where the wheels do not follow (0.9 m at 40 km/h) the roll is not higher with the
    # bars, and the model without wheel hop misses that: the rear kick adds to the softer
    # car's roll, whose peak comes after it, while the stiffer car's came before
    hop = {(r["length_m"], r["speed_kmh"]): r for r in ro["roll_not_higher_hopping"]}
    r = hop[(0.9, 40.0)]
    assert r["sim_roll_margin_pct"] <= 0 < r["model_roll_margin_pct"]
    assert r["t_peak_roll_with_s"] < r["rear_delay_s"] < r["t_peak_roll_without_s"]


def test_warp_moves_rearwards(study):
    w = study.reasons["warp_rearwards"]
    ft = [e["front_twist"]["margin_pct"] for _, _, e in _entries(study)]
    rt = [e["rear_twist"]["margin_pct"] for _, _, e in _entries(study)]
    assert max(ft) < -5.0                           # the front always twists less
    assert w["front_twist_lower_points"] == len(ft) == w["grid_points"]
    assert w["front_twist_margin_range_pct"] == [min(ft), max(ft)]
    assert w["rear_twist_higher_points"] == sum(x > 0 for x in rt) >= 4
    assert w["rear_twist_max_margin_pct"] == max(rt) > 10.0
    q = w["quasi_static"]
    assert q["front input"]["front_twist"]["margin_pct"] < -15
    assert abs(q["front input"]["rear_twist"]["margin_pct"]) < 5
    assert q["rear input"]["rear_twist"]["margin_pct"] > 10
    assert w["front_share_suspension"][1] > w["front_share_suspension"][0] + 0.05


# ----------------------------------------------------------- the statements and the lines --
def test_conditions_are_the_holding_grid_points(study):
    for k in TRAVEL_MEASURES + CORNERS:
        c = study.conditions[k]
        assert c["grid_points_holding"] == sum(e["holds"][k] for _, _, e in _entries(study))
        for l in LENGTHS:
            ranges = c["ranges_kmh"][f"{l:g}"]
            for v in SPEEDS:
                inside = any(a - 1e-9 <= v <= b + 1e-9 for a, b in ranges)
                assert inside == study.map[f"{l:g}"][f"{v:g}"]["holds"][k], (k, l, v)
            for a, b in ranges:
                assert min(SPEEDS) <= a <= b <= max(SPEEDS)
                for end in (a, b):
                    if end in SPEEDS:
                        continue
                    # an interpolated end: the zero of a margin between two grid speeds
                    lo = max(v for v in SPEEDS if v < end)
                    hi = min(v for v in SPEEDS if v > end)
                    e0, e1 = (study.map[f"{l:g}"][f"{v:g}"] for v in (lo, hi))
                    zeros = []
                    for m, sign in ((k, -1), ("roll", 1), ("roll_rate", 1)):
                        y0, y1 = sign * e0[m]["margin_pct"], sign * e1[m]["margin_pct"]
                        if (y0 > 0) != (y1 > 0):
                            zeros.append(lo + (hi - lo) * y0 / (y0 - y1))
                    assert any(abs(end - z) < 1e-9 for z in zeros), (k, l, end)


def test_console_lines_name_the_conditions(study):
    lines = hump_study.console_lines(study.conditions, study.map)
    text = "\n".join(lines)
    assert "-> holds" not in text and "does not hold" not in text
    for k in ("all", "front", "rear", "rms"):
        line = next(x for x in lines if hump_study.MEASURE_NAMES[k] in x)
        assert study.conditions[k]["text"] in line
        assert f"({study.conditions[k]['grid_points_holding']}/6 grid points)" in line
    n_roll = sum(e["roll"]["margin_pct"] > 0 for _, _, e in _entries(study))
    assert f"roll angle higher with the bars at {n_roll}/6" in text


def test_report_statements_match_the_data(study, report):
    out, _ = report
    md = (out / "report.md").read_text()
    for line in hump_study.console_lines(study.conditions, study.map):
        assert line in md
    w = study.reasons["warp_rearwards"]
    assert (f"front-axle twist is lower with the bars at {w['front_twist_lower_points']}/"
            f"{w['grid_points']} grid points") in md
    assert f"rear-axle twist higher at {w['rear_twist_higher_points']}/{w['grid_points']}" in md
    assert w["rear_twist_higher_where"] in md
    ro = study.reasons["roll"]
    assert f"within {ro['max_roll_deviation_points_wheel_follows']:.1f} points" in md
    assert "0.9 m 40 km/h" in md                     # the roll failure named, with its cause
    sh = study.reasons["short_humps"]
    assert f"largest difference {sh['max_front_deviation_points']:.1f} points" in md
    for l, v, e in _entries(study):                  # every map row, from the map
        row = next(x for x in md.splitlines() if x.startswith(f"| {l:g} m | {v:g} |"))
        assert f"{e['all']['margin_pct']:+.1f}" in row and f"{e['roll']['margin_pct']:+.1f}" in row
        flags = "".join("x" if e["holds"][k] else "." for k in ("all", "front", "rear", "rms"))
        assert row.endswith(f"| {flags} |")


def test_report_files(study, report):
    out, paths = report
    names = {p.name for p in paths}
    assert {"report.md", "summary.json", "timeseries.npz", "map.png",
            "histories_split.png"} <= names
    for p in paths:
        assert p.exists() and p.stat().st_size > 2000, p
        if p.suffix == ".png":
            assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
            assert p.stat().st_size > 30_000, p  # plots with content, not an empty canvas
    summ = json.loads((out / "summary.json").read_text())
    assert len(summ["cases"]) == 16
    assert set(summ["map"]) == {"0.9", "3.7"} and set(summ["map"]["0.9"]) == {"5", "20", "40"}
    one = summ["cases"][Case(20.0, 3.7, "split", False).name]
    assert set(one["travel"]) == set(CORNERS)
    assert one["anti_roll_bar_rate_front"] == 0.0 and one["anti_roll_bar_rate_rear"] == 0.0
    assert summ["reasons"]["twist_only"]["full_width_cases"] == 2
    with np.load(out / "timeseries.npz") as z:
        assert f"{Case(40.0, 0.9, 'split', True).name}/road_fl" in z.files


# ------------------------------------------------------------------------ comfort, fleets --
def test_seat_comfort_values(study):
    for name, n in study.numbers.items():
        wk = n["seat"]["vertical_Wk"]
        assert 0.05 < wk["a_w"] < 3.0, name
        assert wk["vdv"] >= wk["a_w"] * wk["duration"] ** 0.25 * (1 - 1e-9), name  # Hoelder
        assert wk["crest_factor"] > 2.0, name       # a transient event, not a sine
        assert n["seat"]["fs_hz"] == pytest.approx(500.0)
    for l in LENGTHS:  # faster over the hump: harsher
        assert (study.numbers[Case(40.0, l, "split", True).name]["a_w"]
                > study.numbers[Case(5.0, l, "split", True).name]["a_w"])


def test_seat_acceleration_cross_check(study):
    """One differentiation of exact velocities against two of the recorded positions."""
    name = Case(20.0, 3.7, "split", True).name
    sim, k = study.sims[name]
    kin = comfort.seat_acceleration(study.results[name], sim, k)
    t = kin["time"]
    az2 = np.gradient(np.gradient(kin["pos"][:, 2], t), t)
    fs = kin["fs"]
    a1 = comfort.evaluate(kin["az"], fs, "Wk", slice(100, -100)).a_w
    a2 = comfort.evaluate(az2, fs, "Wk", slice(100, -100)).a_w
    assert a1 == pytest.approx(a2, rel=0.02)
    assert np.corrcoef(kin["az"][100:-100], az2[100:-100])[0, 1] > 0.99


def test_fleets_group_by_duration():
    from vehicle.params import load_preset

    L = load_preset("sedan").wheelbase
    cs = hump_study.cases((5.0, 10.0, 20.0, 50.0), (0.9, 3.7), (20.0,))
    dur = {c: hump_study.case_duration(c, L) for c in cs}
    groups = hump_study.fleets(dur, max_cars=5, ratio=0.7)
    assert sorted(c.name for g in groups for c in g) == sorted(c.name for c in cs)
    for g in groups:
        assert len(g) <= 5
        assert min(dur[c] for c in g) >= 0.7 * max(dur[c] for c in g)
    # the slowest case needs the lead, the hump under both axles and the tail
    slow = Case(5.0, 3.7, "split", True)
    assert dur[slow] == pytest.approx(hump_study.T_LEAD + (3.7 + L) / (5 / 3.6)
                                      + hump_study.T_AFTER)


def test_bad_grid_named():
    with pytest.raises(ValueError, match="speeds: 0 km/h"):
        hump_study.plan(speeds=(0.0, 20.0))
    with pytest.raises(ValueError, match="lengths: -1 m"):
        hump_study.plan(lengths=(-1.0,))
    with pytest.raises(ValueError, match="repeated"):
        hump_study.plan(speeds=(20.0, 20.0))
    with pytest.raises(SystemExit, match="--speeds 'fast'"):
        hump_study.main(["--speeds", "fast"])
    with pytest.raises(SystemExit, match="speeds: 0 km/h is outside"):
        hump_study.main(["--speeds", "0,20"])


def test_cli_entry(tmp_path, capsys):
    """`vehicle study hump` on a one-point grid (2 cars: a few seconds)."""
    assert hump_study.main(["--out", str(tmp_path), "--speeds", "20", "--lengths", "3.7",
                            "--full-speeds", ""]) == 0
    summ = json.loads((tmp_path / "summary.json").read_text())
    assert set(summ["map"]) == {"3.7"} and len(summ["cases"]) == 2
    out = capsys.readouterr().out
    assert "by the all-corner peak |travel|: 3.7 m hump:" in out
