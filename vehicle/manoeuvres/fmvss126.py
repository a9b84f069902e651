"""FMVSS 126 (49 CFR 571.126) electronic stability control: the two steering manoeuvres
and the performance limits, applied to the simulated car (which has no ESC).

Slowly increasing steer (S7.6): at 80 km/h the steering-wheel angle is ramped at
13.5 deg/s until the lateral acceleration reaches about 0.5 g; "A" is the steering-wheel
angle that produces 0.3 g, from a straight-line fit of |a_y| against |delta_H|. Our fit
window is 0.1 g <= |a_y| <= 0.375 g (a choice: the linear part of the curve around 0.3 g).
Scenario: scenarios/fmvss126_sis_80kmh.toml (the standard averages the runs in both
directions; :func:`run_series` does too).

Sine with dwell (S7.9): from 80 km/h, coasting (pedals released at the start of steer), a
0.7 Hz sine of the steering wheel with a 500 ms dwell at its second peak; amplitudes from
1.5A in steps of 0.5A up to the larger of 6.5A and 270 deg (at most 300 deg), in both
initial directions. Characteristic instants (S7.11, S3 definitions):

* BOS, beginning of steer: the steering-wheel angle first reaches 5 deg (either sign);
* COS, completion of steer: the steering-wheel angle returns to zero after the dwell;
* psi_peak: the first local peak of yaw rate after the steering wheel angle changes sign.

Limits (S5.2, S5.3): the yaw rate 1.00 s after COS at most 35 % of psi_peak, 1.75 s after
COS at most 20 %; for amplitudes of 5A and more the lateral displacement of the CG 1.07 s
after BOS at least 1.83 m (GVWR up to 3 500 kg). Not in the standard: the run also fails
when the car rolls over (|roll| >= 45 deg; ``two_wheel_lift_s`` reports the longest lift
of both wheels of one side). The standard integrates the lateral
acceleration twice; the simulation has the CG path, so the displacement is measured
directly: the CG's distance from its position at BOS, perpendicular to its heading at BOS,
counted positive towards the initial steer.
Scenario: scenarios/fmvss126_swd_80kmh.toml.
"""
from __future__ import annotations

import math

import numpy as np

from vehicle import signals as m
from vehicle.conventions import GRAVITY, kmh
from vehicle.manoeuvres import params_of, steer_command
from vehicle.scenario import load_scenario

SPEED_KMH = 80.0
SIS_RATE_DEG_PER_S = 13.5
SWD_FREQUENCY = 0.7
SWD_DWELL = 0.5
BOS_THRESHOLD_DEG = 5.0
YAW_RATIO_1_00_MAX = 0.35
YAW_RATIO_1_75_MAX = 0.20
LATERAL_DISPLACEMENT_MIN = 1.83    # m, vehicles up to 3 500 kg GVWR
LATERAL_DISPLACEMENT_TIME = 1.07   # s after BOS
LATERAL_DISPLACEMENT_FROM_A = 5.0  # applies to amplitudes of 5A and more
ROLLOVER_DEG = 45.0                # our addition: |roll| beyond this is a rollover


def _ratio(scenario, result, ratio):
    if ratio is not None:
        return ratio
    if scenario is None:
        return 16.0

    return params_of(scenario, result)["steering.ratio"]


def a_from_sis(swa_deg: np.ndarray, ay: np.ndarray, ay_low_g: float = 0.1,
               ay_high_g: float = 0.375, target_g: float = 0.3) -> tuple[float, float]:
    """(A [deg], r^2): the steering-wheel angle of ``target_g`` from a straight-line fit
    of |a_y| against |delta_H| over ``ay_low_g <= |a_y| / g <= ay_high_g``."""
    s = np.abs(np.asarray(swa_deg, dtype=float))
    a = np.abs(np.asarray(ay, dtype=float)) / GRAVITY
    sel = (a >= ay_low_g) & (a <= ay_high_g)
    if sel.sum() < 5:
        raise ValueError(f"the run never covers {ay_low_g} to {ay_high_g} g of lateral "
                         "acceleration")
    slope, intercept, r2 = m.linear_fit(s[sel], a[sel])
    return (target_g - intercept) / slope, r2


def evaluate_sis(result, scenario=None, ay_low_g: float = 0.1, ay_high_g: float = 0.375,
                 target_g: float = 0.3, ratio: float | None = None) -> dict:
    """Slowly increasing steer: A, the fit, and the peak lateral acceleration reached."""
    ratio = _ratio(scenario, result, ratio)
    swa = np.degrees(steer_command(result) * ratio)
    A, r2 = a_from_sis(swa, result["ay"], ay_low_g, ay_high_g, target_g)
    i = int(np.argmax(np.abs(result["ay"])))
    return {"a_deg": round(A, 1), "a_exact_deg": A, "fit_r2": r2,
            "direction": "left" if swa[i] >= 0 else "right",
            "peak_ay_g": float(abs(result["ay"][i]) / GRAVITY),
            "speed_kmh": float(kmh(np.mean(result["vx"])))}


def swd_instants(t: np.ndarray, swa_deg: np.ndarray) -> dict:
    """BOS, the first sign change, COS and the initial steer direction of a sine with dwell
    (see the module docstring)."""
    swa = np.asarray(swa_deg, dtype=float)
    idx = np.flatnonzero(np.abs(swa) >= BOS_THRESHOLD_DEG)
    if idx.size == 0:
        raise ValueError(f"the steering-wheel angle never reaches {BOS_THRESHOLD_DEG} deg")
    s0 = 1.0 if swa[idx[0]] > 0 else -1.0
    bos = m.crossing_time(t, s0 * swa, BOS_THRESHOLD_DEG, rising=True)
    sign_change = m.crossing_time(t, s0 * swa, 0.0, start=bos, rising=False)
    # the second lobe's extreme (the dwell), then the return to zero
    after = t >= sign_change
    i_dwell = int(np.flatnonzero(after)[np.argmin(s0 * swa[after])])
    cos = m.crossing_time(t, s0 * swa, 0.0, start=t[i_dwell], rising=True)
    if not math.isfinite(cos):
        raise ValueError("the steering wheel never returns to zero after the dwell")
    return {"bos": bos, "sign_change": sign_change, "cos": cos, "direction": s0,
            "amplitude_deg": float(np.max(np.abs(swa)))}


def yaw_rate_ratios(t: np.ndarray, swa_deg: np.ndarray, yaw_rate: np.ndarray) -> dict:
    """psi_peak and the ratios psi(COS + 1.00 s) / psi_peak, psi(COS + 1.75 s) / psi_peak."""
    inst = swd_instants(t, swa_deg)
    s0 = inst["direction"]
    r = -s0 * np.asarray(yaw_rate, dtype=float)  # the second lobe's yaw rate, positive
    k0 = int(np.searchsorted(t, inst["sign_change"]))
    peak_i = None
    for k in range(max(k0, 1), len(t) - 1):
        if r[k] > 0 and r[k] >= r[k - 1] and r[k] >= r[k + 1]:
            peak_i = k
            break
    if peak_i is None:
        raise ValueError("no yaw-rate peak after the steering reversal")
    peak = float(r[peak_i])
    r1 = m.value_at(t, r, inst["cos"] + 1.0) / peak
    r175 = m.value_at(t, r, inst["cos"] + 1.75) / peak
    return dict(inst, yaw_rate_peak=-s0 * peak, time_of_peak=float(t[peak_i]),
                ratio_1_00=r1, ratio_1_75=r175)


def lateral_displacement(t, x, y, yaw, bos: float, direction: float,
                         after: float = LATERAL_DISPLACEMENT_TIME) -> float:
    """CG displacement [m] ``after`` seconds after BOS, perpendicular to the heading at BOS,
    positive towards the initial steer ``direction`` (+1 left)."""
    x0, y0, h0 = (m.value_at(t, x, bos), m.value_at(t, y, bos), m.value_at(t, yaw, bos))
    x1, y1 = m.value_at(t, x, bos + after), m.value_at(t, y, bos + after)
    return direction * (-(x1 - x0) * math.sin(h0) + (y1 - y0) * math.cos(h0))


def evaluate_swd(result, scenario=None, a_deg: float | None = None,
                 ratio: float | None = None) -> dict:
    """One sine-with-dwell run: instants, yaw-rate ratios, lateral displacement and the
    pass/fail of each limit. With ``a_deg`` (the SIS result) the amplitude is also given in
    multiples of A, and the displacement limit applies from 5A on."""
    ratio = _ratio(scenario, result, ratio)
    t = result["time"]
    swa = np.degrees(steer_command(result) * ratio)
    rr = yaw_rate_ratios(t, swa, result["yaw_rate"])
    disp = lateral_displacement(t, result["x"], result["y"], result["yaw"], rr["bos"],
                                rr["direction"])
    out = {"amplitude_deg": rr["amplitude_deg"], "direction": "left" if rr["direction"] > 0
           else "right", "bos_s": rr["bos"], "cos_s": rr["cos"],
           "yaw_rate_peak_deg_per_s": math.degrees(rr["yaw_rate_peak"]),
           "yaw_rate_ratio_1_00_percent": 100.0 * rr["ratio_1_00"],
           "yaw_rate_ratio_1_75_percent": 100.0 * rr["ratio_1_75"],
           "lateral_displacement_m": disp}
    out["pass_yaw_rate_1_00"] = bool(rr["ratio_1_00"] <= YAW_RATIO_1_00_MAX)
    out["pass_yaw_rate_1_75"] = bool(rr["ratio_1_75"] <= YAW_RATIO_1_75_MAX)
    needs_disp = a_deg is not None and rr["amplitude_deg"] >= LATERAL_DISPLACEMENT_FROM_A * \
        a_deg - 1e-6
    if a_deg is not None:
        out["amplitude_in_a"] = rr["amplitude_deg"] / a_deg
    out["pass_lateral_displacement"] = bool(disp >= LATERAL_DISPLACEMENT_MIN) if needs_disp \
        else None
    # not in the standard: a car that tips over has not passed, whatever its yaw rate does
    out["peak_roll_deg"] = math.degrees(float(np.max(np.abs(result["roll"]))))
    out["two_wheel_lift_s"] = _two_wheel_lift(result)
    out["rolled_over"] = bool(out["peak_roll_deg"] >= ROLLOVER_DEG)
    out["passed"] = out["pass_yaw_rate_1_00"] and out["pass_yaw_rate_1_75"] and \
        out["pass_lateral_displacement"] is not False and not out["rolled_over"]
    return out


def _two_wheel_lift(result) -> float:
    """The longest time [s] both wheels of one side were off the road together (0 without
    the tyre-load channels)."""
    t = result["time"]
    if "fz_fl" not in result.channels:
        return 0.0
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    longest = 0
    for a, b in (("fl", "rl"), ("fr", "rr")):
        off = (result[f"fz_{a}"] <= 0) & (result[f"fz_{b}"] <= 0)
        run = 0
        for v in off:
            run = run + 1 if v else 0
            longest = max(longest, run)
    return longest * dt


def amplitude_series(a_deg: float) -> list[float]:
    """Steering-wheel amplitudes [deg] of one series (S7.9.4): 1.5A, 2A, ... in steps of
    0.5A; the final run is the larger of 6.5A and 270 deg, but never above 300 deg."""
    final = min(max(6.5 * a_deg, 270.0), 300.0)
    amps, k = [], 3
    while k * 0.5 * a_deg < final - 1e-9:
        amps.append(k * 0.5 * a_deg)
        k += 1
    amps.append(final)
    return amps


def run_series(overrides=None, directions=(1, -1), amplitudes=None, sis="fmvss126_sis_80kmh",
               swd="fmvss126_swd_80kmh") -> dict:
    """The whole test on the shipped scenarios: SIS in each direction -> A (the mean of the
    |A|), then the sine-with-dwell series in each direction. Returns
    {"a_deg", "sis": [...], "runs": [...], "passed"}; ``amplitudes`` [deg] replaces the
    standard's series (a shorter check)."""
    sis_sc = load_scenario(sis)
    sis_runs = []
    sim = sis_sc.simulation(overrides)
    base_amp = sis_sc.raw["driver"]["steer"]["rate"]
    for d in directions:
        sc = sis_sc.with_changes(**{"driver.steer.rate": d * abs(base_amp)})
        sis_runs.append(evaluate_sis(sc.run(overrides, simulation=sim), scenario=sc))
    a = round(float(np.mean([r["a_exact_deg"] for r in sis_runs])), 1)
    swd_sc = load_scenario(swd)
    sim = swd_sc.simulation(overrides)
    runs = []
    for d in directions:
        for amp in (amplitudes if amplitudes is not None else amplitude_series(a)):
            sc = swd_sc.with_changes(**{"driver.steer.amplitude": d * amp,
                                        "driver.steer.units": "deg",
                                        "driver.steer.at": "steering_wheel"})
            runs.append(evaluate_swd(sc.run(overrides, simulation=sim), scenario=sc, a_deg=a))
    return {"a_deg": a, "sis": sis_runs, "runs": runs,
            "passed": all(r["passed"] for r in runs)}
