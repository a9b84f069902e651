"""Closed forms behind the speed-hump study's map (vehicle.studies.hump_study), and the
reasons its report gives, each with the numbers it rests on.

Models of the equivalent-suspension car (vertical slides fixed to the body; the roll axis
on the ground; vehicle.derived), linear, undamped unless stated:

* :func:`quasi_static_travel`: the slow-crossing limit, the travel of the car standing on
  the road heights under its four wheels (the warp split between the axles);
* :func:`warp_shares`: the same per unit of road roll at one axle;
* :func:`roll_frequency_hz`: the body's roll mode; :func:`roll_model_peaks` the body's
  roll over a split hump with the wheels following the road (one degree of freedom);
* :func:`fixed_body_hop_travel`: the fast-crossing limit of one corner, the wheel on its
  tyre against a body that has not yet moved (a short hump at speed);
  :func:`divider_margin` its static limit, the bar's share of the corner stiffness.

Signs: vehicle.conventions (travel + bump, roll + right side down; a left-track hump
rolls the body positive). Units SI; margins in percent of the value without the bars.
"""
from __future__ import annotations

import math

import numpy as np

from vehicle.conventions import CORNER_AXLE, CORNER_SIDE, CORNERS, GRAVITY, kmh, mps
from vehicle.derived import derive
from vehicle.road import Feature
from vehicle.studies.hump_cases import NO_BAR, Case
from vehicle.tyres import make_tyre


def _tyre(params, tyre=None):
    return make_tyre(params) if tyre is None else tyre


def _gravity_roll(params, d) -> float:
    """Roll 'negative stiffness' of the leaning masses [N m/rad]: g (m_s h_s + sum m_u h_w)."""
    h_w = (d.front.wheel_centre_height, d.rear.wheel_centre_height)
    mu = (params.front.unsprung_mass, params.rear.unsprung_mass)
    return GRAVITY * (params.sprung_mass * params.cg_height + 2 * (mu[0] * h_w[0] + mu[1] * h_w[1]))


def quasi_static_travel(params, z_road, tyre=None) -> np.ndarray:
    """Suspension travel [m] (n, 4; fl, fr, rl, rr; + bump) of the car at rest on a road
    that is ``z_road`` (n, 4) [m] high under the four wheels: the quasi-static limit of a
    slow crossing (no inertia, no damping), linear in the inputs.

    Roll (left-right difference, per axle i = f, r): road roll phi_ri = (z_L - z_R) / t_i;
    each axle is its suspension roll stiffness K_si (springs k_w t^2 / 2 + bar k_bar t^2) in
    series with its tyres' (k_t t^2 / 2), K_i = K_si K_ti / (K_si + K_ti). The body rolls
    to the moment balance sum_i K_i (phi_ri - phi) + G phi = 0, G = g (m_s h_s + sum m_u h_w)
    (the sprung CG and the wheel centres lean over the contact patches, which the
    equivalent suspension's body-fixed slides carry with the body: the roll axis is on the
    ground), so

        phi = sum_i K_i phi_ri / (sum_i K_i - G),     M_i = K_i (phi_ri - phi),

    and axle i's suspension twists by M_i / K_si: travel_L - travel_R = t_i M_i / K_si.
    Bounce and pitch (left-right mean u_i per axle): the two axle loads are fixed by statics
    except for the weight's shift when the body pitches (about the wheel centres, where the
    pitch pivot of the slides is), G_p = g m_s (h_s - h_w): with the corner ride rates
    k_i = k_w k_t / (k_w + k_t) and theta the nose-up pitch,

        theta = (u_f - u_r) / (L - G_p (1 / (2 k_f) + 1 / (2 k_r)) / L),
        F_f = -F_r = -G_p theta / L,   mean travel_i = F_i / (2 k_wi).

    In words: an input at one axle is split between the axles by the body's roll; the
    stiffer an axle is in roll (a bar), the more of its own input it passes to the body and
    the less it deflects, and the more the *other* axle is twisted by that roll.
    """
    z = np.atleast_2d(np.asarray(z_road, dtype=float))
    if z.ndim != 2 or z.shape[-1] != 4:
        raise ValueError(f"z_road: shape {z.shape}, expected (n, 4) for fl, fr, rl, rr")
    tyre = _tyre(params, tyre)
    d = derive(params, tyre)
    tr = np.array([params.front.track, params.rear.track])
    ks = np.array([d.front.roll_stiffness, d.rear.roll_stiffness])
    k = np.array([d.front.roll_stiffness_with_tyres, d.rear.roll_stiffness_with_tyres])
    G = _gravity_roll(params, d)
    phi_r = np.stack([(z[:, 0] - z[:, 1]) / tr[0], (z[:, 2] - z[:, 3]) / tr[1]], axis=1)
    phi = (phi_r @ k) / (k.sum() - G)
    M = k * (phi_r - phi[:, None])
    diff = tr * M / ks                                         # travel_L - travel_R per axle
    kw = np.array([params.front.spring_rate, params.rear.spring_rate])
    kt = tyre.vertical_stiffness
    k_ride = kw * kt / (kw + kt)
    L = params.wheelbase
    h_w = (d.front.wheel_centre_height, d.rear.wheel_centre_height)
    h_w_cg = h_w[0] + (h_w[1] - h_w[0]) * params.a / L
    Gp = GRAVITY * params.sprung_mass * (params.cg_height - h_w_cg)
    u = np.stack([(z[:, 0] + z[:, 1]) / 2, (z[:, 2] + z[:, 3]) / 2], axis=1)
    theta = (u[:, 0] - u[:, 1]) / (L - Gp * (1 / (2 * k_ride[0]) + 1 / (2 * k_ride[1])) / L)
    F_f = -Gp * theta / L
    mean = np.stack([F_f / (2 * kw[0]), -F_f / (2 * kw[1])], axis=1)
    out = np.empty_like(z)
    for i, _ in enumerate(CORNERS):
        a = CORNER_AXLE[i]
        out[:, i] = mean[:, a] + CORNER_SIDE[i] * diff[:, a] / 2
    return out


def warp_shares(params, tyre=None) -> dict:
    """Quasi-static suspension twist per unit road roll at one axle (the roll part of
    :func:`quasi_static_travel`): ``"front input"`` and ``"rear input"`` each give the body
    roll and the |twist| of the front and rear suspension [rad/rad]; plus the axles' roll
    stiffnesses [N m/rad] (suspension, and with the tyres in series), the front shares and
    the gravity term G."""
    d = derive(params, _tyre(params, tyre))
    ks = np.array([d.front.roll_stiffness, d.rear.roll_stiffness])
    k = np.array([d.front.roll_stiffness_with_tyres, d.rear.roll_stiffness_with_tyres])
    G = _gravity_roll(params, d)
    out = {"roll_stiffness_suspension": ks.tolist(), "roll_stiffness_with_tyres": k.tolist(),
           "gravity_term": G, "front_share_suspension": float(ks[0] / ks.sum()),
           "front_share_with_tyres": float(k[0] / k.sum())}
    for i, name in enumerate(("front input", "rear input")):
        phi_r = np.zeros(2)
        phi_r[i] = 1.0
        phi = float(phi_r @ k) / (k.sum() - G)
        twist = k * (phi_r - phi) / ks
        out[name] = {"body_roll": phi, "front_twist": float(abs(twist[0])),
                     "rear_twist": float(abs(twist[1]))}
    return out


def roll_frequency_hz(params, tyre=None) -> float:
    """Undamped roll frequency of the sprung body [Hz] about the ground-level roll axis of
    the equivalent suspension, the axles' suspension and tyre roll stiffnesses in series
    and the gravity term: sqrt((K_f + K_r - m_s g h_s) / (I_xx + m_s h_s^2)) / 2 pi."""
    d = derive(params, _tyre(params, tyre))
    k = d.front.roll_stiffness_with_tyres + d.rear.roll_stiffness_with_tyres
    ms, h = params.sprung_mass, params.cg_height
    i_roll = params["mass.roll_inertia"] + ms * h * h
    return math.sqrt((k - ms * GRAVITY * h) / i_roll) / (2 * math.pi)


def roll_model_peaks(params, feature, speed: float, tyre=None, dt: float = 1e-3
                     ) -> tuple[float, float]:
    """Peak |roll| [rad] and |roll rate| [rad/s] of a one-degree-of-freedom roll model of
    the body crossing the split hump ``feature`` (its profile; under the left track) at
    ``speed`` [m/s]: the wheels follow the road (no unsprung dynamics), the front road roll
    phi_rf(t) = z(V t) / t_f arrives first, the rear one phi_rr(t) = z(V t - L) / t_r
    L / V later, and

        I phi'' + (C_f + C_r) phi' + (K_f + K_r - G) phi = sum_i (K_i phi_ri + C_i phi_ri')

    with I = I_xx + m_s h_s^2 (about the ground-level roll axis), K_i the axles' roll
    stiffness with the tyres in series, C_i = c_i t_i^2 / 2 the dampers' roll damping and G
    the gravity term of :func:`quasi_static_travel`. Valid while the wheels follow the
    hump, i.e. the hump lasts well over a wheel-hop period."""
    from scipy import signal

    d = derive(params, _tyre(params, tyre))
    k = np.array([d.front.roll_stiffness_with_tyres, d.rear.roll_stiffness_with_tyres])
    tr = np.array([params.front.track, params.rear.track])
    c = np.array([params.front.damping, params.rear.damping]) * tr ** 2 / 2
    G = _gravity_roll(params, d)
    i_roll = params["mass.roll_inertia"] + params.sprung_mass * params.cg_height ** 2
    L = params.wheelbase
    t = np.arange(0.0, (feature.length + L) / speed + 2.0, dt)
    ph = np.stack([feature.profile(speed * t) / tr[0],
                   feature.profile(speed * t - L) / tr[1]])
    u = k @ ph + c @ np.gradient(ph, t, axis=1)
    _, phi, _ = signal.lsim(signal.lti([1.0], [i_roll, c.sum(), k.sum() - G]), u, t)
    return float(np.max(np.abs(phi))), float(np.max(np.abs(np.gradient(phi, t))))


def fixed_body_hop_travel(params, axle: int, feature, speed: float, bar: bool = True,
                          tyre=None, dt: float = 1e-4) -> float:
    """Peak bump travel [m] of one corner of ``axle`` (0 front, 1 rear) crossing the hump
    ``feature`` (a vehicle.road.Feature; its profile only) at ``speed`` [m/s] with the body
    held still: m_u x'' + c x' + (k_w + k_bar + k_t) x = k_t z(V t), x the wheel's (= the
    travel's) rise, c the corner damper. With the body still, a single wheel's bar acts as
    k_bar (the other end of the bar does not move). The fast-crossing limit of a short
    hump: valid while l / V is short against the body's bounce, pitch and roll periods."""
    from scipy import signal

    ax = params.axles[axle]
    kt = _tyre(params, tyre).vertical_stiffness
    k = ax.spring_rate + (ax.anti_roll_bar_rate if bar else 0.0) + kt
    f_hop = math.sqrt(k / ax.unsprung_mass) / (2 * math.pi)
    t = np.arange(0.0, feature.length / speed + 4.0 / f_hop, dt)
    z = feature.profile(speed * t)
    _, x, _ = signal.lsim(signal.lti([kt], [ax.unsprung_mass, ax.damping, k]), z, t)
    return float(np.max(x))


def divider_margin(params, axle: int, tyre=None) -> float:
    """The bar's effect [%] on a corner's travel in the limit of a fast input with the body
    still, statically: the wheel sits where the tyre and the corner's springs share the
    input, x = z k_t / (k_t + k_w + k_bar): margin = -k_bar / (k_t + k_w + k_bar)."""
    ax = params.axles[axle]
    kt = _tyre(params, tyre).vertical_stiffness
    return -100.0 * ax.anti_roll_bar_rate / (kt + ax.spring_rate + ax.anti_roll_bar_rate)


def physics_figures(params) -> dict:
    """The figures the report's reasons rest on, for the car with and without its bars."""
    nobar = params.with_overrides(NO_BAR)
    out = {}
    for key, p in (("with_bars", params), ("without_bars", nobar)):
        d = derive(p)
        out[key] = {"warp": warp_shares(p), "roll_frequency_hz": roll_frequency_hz(p),
                    "bounce_frequency_hz": d.bounce_frequency_hz,
                    "pitch_frequency_hz": d.pitch_frequency_hz,
                    "wheel_hop_frequency_hz": [d.front.wheel_hop_frequency_hz,
                                               d.rear.wheel_hop_frequency_hz]}
    out["divider_margin_pct"] = [divider_margin(params, 0), divider_margin(params, 1)]
    out["tyre_vertical_stiffness_N_per_m"] = _tyre(params).vertical_stiffness
    out["wheelbase_m"] = params.wheelbase
    return out


# --------------------------------------------------------------------------------- reasons --
#: a hump is "short" at a speed when it passes in less than this share of the bounce period
SHORT_HUMP_PERIOD_SHARE = 0.3
#: the wheels follow a hump (the roll model holds) when it lasts this many wheel-hop periods
WHEEL_FOLLOWS_HOP_PERIODS = 1.5


def _pct(a: float, b: float) -> float:
    return 100.0 * (a - b) / b if b else math.nan


def _speed_runs(runs: list[tuple[float, float]]) -> str:
    """'5-10, 20 km/h' from runs of grid speeds [(first, last), ...]."""
    return ", ".join(f"{a:g}-{b:g}" if a != b else f"{a:g}" for a, b in runs) + " km/h"


def _runs(flags: list[bool], speeds: list[float]) -> list[tuple[float, float]]:
    """Runs of consecutive grid speeds whose flag is set, as (first, last) pairs."""
    out, i = [], 0
    while i < len(flags):
        if flags[i]:
            j = i
            while j + 1 < len(flags) and flags[j + 1]:
                j += 1
            out.append((speeds[i], speeds[j]))
            i = j + 1
        else:
            i += 1
    return out


def where_text(fmap: dict, test, speeds, lengths) -> str:
    """'0.9 m: 5-10 km/h; 3.7 m: 20-50 km/h' for the grid points where ``test(entry)``."""
    parts = []
    for l in lengths:
        row = fmap[f"{l:g}"]
        runs = _runs([bool(test(row[f"{v:g}"])) for v in speeds], list(speeds))
        if runs:
            parts.append(f"{l:g} m: {_speed_runs(runs)}")
    return "; ".join(parts) or "nowhere"


def reasons(study) -> dict:
    """The physical reasons of the report, each with the numbers it rests on (computed from
    the study's map, its cases and the closed forms above; see the report's "Why")."""
    m, fmap, N = study.meta, study.map, study.numbers
    speeds, lengths = m["speeds_kmh"], m["lengths_m"]
    P = m["physics"]
    pb, pn = study.params, study.params.with_overrides(NO_BAR)
    L = pb.wheelbase
    pts = [(l, v, fmap[f"{l:g}"][f"{v:g}"]) for l in lengths for v in speeds]
    out = {}

    # 1. the bars act on the twist only -------------------------------------------------
    bounce = [abs(e[k]["margin_pct"]) for _, _, e in pts for k in ("front_bounce", "rear_bounce")]
    full = [(N[Case(v, l, "full", True).name], N[Case(v, l, "full", False).name])
            for l in lengths for v in m["full_speeds_kmh"]]
    out["twist_only"] = {
        "max_abs_bounce_margin_pct": max(bounce),
        "full_width_cases": len(full),
        "full_width_max_travel_difference_m": max(
            (abs(b["travel"][c][k] - n["travel"][c][k]) for b, n in full for c in CORNERS
             for k in ("bump", "rebound")), default=None),
        "full_width_max_abs_roll_rad": max((max(b["roll"], n["roll"]) for b, n in full),
                                           default=None),
        "full_width_max_a_w_rel_difference": max(
            (abs(b["a_w"] - n["a_w"]) / n["a_w"] for b, n in full), default=None)}

    # 2. the warp moves rearwards --------------------------------------------------------
    wb, wn = P["with_bars"]["warp"], P["without_bars"]["warp"]
    qs = {}
    for inp in ("front input", "rear input"):
        qs[inp] = {k: {"with": wb[inp][k], "without": wn[inp][k],
                       "margin_pct": _pct(wb[inp][k], wn[inp][k])}
                   for k in ("body_roll", "front_twist", "rear_twist")}
    ft = [e["front_twist"]["margin_pct"] for _, _, e in pts]
    rt = [e["rear_twist"]["margin_pct"] for _, _, e in pts]
    out["warp_rearwards"] = {
        "front_share_suspension": [wn["front_share_suspension"], wb["front_share_suspension"]],
        "front_share_with_tyres": [wn["front_share_with_tyres"], wb["front_share_with_tyres"]],
        "quasi_static": qs, "grid_points": len(pts),
        "front_twist_lower_points": sum(x < 0 for x in ft),
        "front_twist_margin_range_pct": [min(ft), max(ft)],
        "rear_twist_higher_points": sum(x > 0 for x in rt),
        "rear_twist_max_margin_pct": max(rt),
        "rear_twist_higher_where": where_text(
            fmap, lambda e: e["rear_twist"]["margin_pct"] > 0, speeds, lengths)}

    # 3. low speed: the quasi-static warp split -----------------------------------------
    v0 = min(speeds)
    f_roll = (P["with_bars"]["roll_frequency_hz"], P["without_bars"]["roll_frequency_hz"])
    low = {"speed_kmh": v0, "L_over_V_s": L / mps(v0),
           "roll_period_s": [1 / f_roll[0], 1 / f_roll[1]], "per_length": {}}
    for l in lengths:
        e = fmap[f"{l:g}"][f"{v0:g}"]
        row = {"all_corner": e["all_corner"], "all_margin_pct": e["all"]["margin_pct"],
               "roll_margin_pct": e["roll"]["margin_pct"],
               "hump_duration_over_roll_period": l / mps(v0) * f_roll[1]}
        cf = {}
        for bar, p in ((True, pb), (False, pn)):
            h = study.histories[Case(v0, l, "split", bar).name]
            w = h["t"] >= -0.3
            z = np.stack([h[f"road_{c}"] for c in CORNERS], axis=1)[w]
            q = quasi_static_travel(p, z)
            cf[bar] = {"all": float(np.max(np.abs(q))),
                       "front_twist": float(np.max(np.abs(q[:, 0] - q[:, 1]) / 2)),
                       "rear_twist": float(np.max(np.abs(q[:, 2] - q[:, 3]) / 2)),
                       "all_corner": CORNERS[int(np.argmax(np.max(np.abs(q), axis=0)))]}
        row["closed_form"] = {k: {"with": cf[True][k], "without": cf[False][k],
                                  "margin_pct": _pct(cf[True][k], cf[False][k])}
                              for k in ("all", "front_twist", "rear_twist")}
        row["closed_form_all_corner"] = cf[True]["all_corner"]
        row["twist_deviation_pct"] = {
            f"{k}_{'with' if bar else 'without'}": _pct(e[k]["with" if bar else "without"],
                                                         cf[bar][k])
            for k in ("front_twist", "rear_twist") for bar in (True, False)}
        low["per_length"][f"{l:g}"] = row
    out["low_speed"] = low

    # 4. the roll: a one-degree-of-freedom roll model, valid while the wheels follow -----
    hop = P["with_bars"]["wheel_hop_frequency_hz"]
    template = m["hump"]
    follows = WHEEL_FOLLOWS_HOP_PERIODS / hop[0]
    rows = []
    for l, v, e in pts:
        V = mps(v)
        f = Feature(template["type"], 0.0, l, template["height_m"])
        rb, qb = roll_model_peaks(pb, f, V)
        rn, qn = roll_model_peaks(pn, f, V)
        b, n = N[Case(v, l, "split", True).name], N[Case(v, l, "split", False).name]
        rows.append({"length_m": l, "speed_kmh": v, "hump_duration_s": l / V,
                     "wheel_follows": l / V >= follows,
                     "model_roll_margin_pct": _pct(rb, rn),
                     "sim_roll_margin_pct": e["roll"]["margin_pct"],
                     "model_roll_rate_margin_pct": _pct(qb, qn),
                     "sim_roll_rate_margin_pct": e["roll_rate"]["margin_pct"],
                     "t_peak_roll_with_s": b["t_peak_roll"],
                     "t_peak_roll_without_s": n["t_peak_roll"],
                     "rear_delay_s": b["rear_delay_s"]})
    ok = [r for r in rows if r["wheel_follows"]]
    hopping = [r for r in rows if not r["wheel_follows"]]
    out["roll"] = {
        "points": rows, "roll_frequency_hz": list(f_roll),
        "roll_period_s": [1 / f for f in f_roll],
        "wheel_follows_min_duration_s": follows,
        "max_roll_deviation_points_wheel_follows": max(
            (abs(r["model_roll_margin_pct"] - r["sim_roll_margin_pct"]) for r in ok),
            default=None),
        "roll_sign_agreement_wheel_follows": [
            sum((r["model_roll_margin_pct"] > 0) == (r["sim_roll_margin_pct"] > 0) for r in ok),
            len(ok)],
        "roll_rate_sign_agreement_wheel_follows": [
            sum((r["model_roll_rate_margin_pct"] > 0) == (r["sim_roll_rate_margin_pct"] > 0)
                for r in ok), len(ok)],
        "roll_sign_agreement_hopping": [
            sum((r["model_roll_margin_pct"] > 0) == (r["sim_roll_margin_pct"] > 0)
                for r in hopping), len(hopping)],
        "roll_not_higher_where": where_text(
            fmap, lambda e: e["roll"]["margin_pct"] <= 0, speeds, lengths),
        "roll_not_higher_wheel_follows": [
            {k: r[k] for k in ("length_m", "speed_kmh", "sim_roll_margin_pct",
                               "model_roll_margin_pct", "hump_duration_s")}
            for r in ok if r["sim_roll_margin_pct"] <= 0],
        "roll_rate_not_higher_where": where_text(
            fmap, lambda e: e["roll_rate"]["margin_pct"] <= 0, speeds, lengths),
        "roll_not_higher_hopping": [
            {k: r[k] for k in ("length_m", "speed_kmh", "sim_roll_margin_pct",
                               "model_roll_margin_pct", "t_peak_roll_with_s",
                               "t_peak_roll_without_s", "rear_delay_s")}
            for r in hopping if r["sim_roll_margin_pct"] <= 0]}

    # 5. short humps at speed: the wheel against a still body ---------------------------
    f_b = P["with_bars"]["bounce_frequency_hz"]
    short = []
    for l, v, e in pts:
        V = mps(v)
        if l / V > SHORT_HUMP_PERIOD_SHARE / f_b:
            continue
        f = Feature(template["type"], 0.0, l, template["height_m"])
        b, n = N[Case(v, l, "split", True).name], N[Case(v, l, "split", False).name]
        row = {"length_m": l, "speed_kmh": v, "hump_duration_s": l / V}
        for axle, c in ((0, "fl"), (1, "rl")):
            mw = fixed_body_hop_travel(pb, axle, f, V, True)
            mn = fixed_body_hop_travel(pb, axle, f, V, False)
            row[c] = {"model_with": mw, "model_without": mn,
                      "model_margin_pct": _pct(mw, mn),
                      "sim_with": b["travel"][c]["bump"], "sim_without": n["travel"][c]["bump"],
                      "sim_margin_pct": _pct(b["travel"][c]["bump"], n["travel"][c]["bump"])}
        short.append(row)
    out["short_humps"] = {
        "points": short, "bounce_period_s": 1 / f_b, "threshold_s": SHORT_HUMP_PERIOD_SHARE / f_b,
        "hop_period_s": [1 / f for f in hop], "divider_margin_pct": P["divider_margin_pct"],
        "max_front_deviation_points": max(
            (abs(r["fl"]["model_margin_pct"] - r["fl"]["sim_margin_pct"]) for r in short),
            default=None),
        "max_rear_deviation_points": max(
            (abs(r["rl"]["model_margin_pct"] - r["rl"]["sim_margin_pct"]) for r in short),
            default=None),
        # the speed above which the front wheel's input is shorter than its hop period
        "speed_hump_shorter_than_hop_kmh": {f"{l:g}": kmh(l * hop[0]) for l in lengths}}

    # 6. the front-to-rear delay ---------------------------------------------------------
    split = [n for n in N.values() if n["layout"] == "split"]
    out["timing"] = {
        "max_delay_distance_error_m": max(abs(n["rear_delay_distance_m"] - L) for n in split),
        "max_delay_time_error_pct": max(
            abs(_pct(n["rear_delay_s"], n["rear_delay_nominal_s"])) for n in split),
        "min_speed_ratio": min(n["min_speed_kmh"] / n["speed_kmh"] for n in split),
        "L_over_V_s": {f"{v:g}": L / mps(v) for v in speeds}}
    return out
