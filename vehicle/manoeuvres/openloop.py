"""Open-loop handling runs: a held steer (steady state) and a single lane change.

``evaluate_steady_state`` (scenarios/steady_turn_60kmh.toml): means over the last
``window`` seconds of speed, lateral acceleration, yaw rate, road-wheel steer, side slip and
roll; the yaw-rate and lateral-acceleration gains per road-wheel radian; the path radius
v / r; and the one-point understeer estimate (delta - L r / v) / a_y.

``evaluate_lane_change`` (scenarios/lane_change_seed_80kmh.toml, the seed study's lane
change with a reduced road-wheel steer): peaks of lateral acceleration, yaw rate, roll and
side slip, the lateral offset and heading at the end, the peak yaw-rate gain (peak r / peak
delta) and the lag of the yaw-rate peak behind the steer input's peak (``steer_command``, the
driver's input; the steady state uses the wheels' actual ``steer``).
"""
from __future__ import annotations

import math

import numpy as np

from vehicle import signals as m
from vehicle.conventions import GRAVITY, kmh
from vehicle.manoeuvres import deg_per_g, params_of, steer_command


def evaluate_steady_state(result, scenario=None, window: float = 1.0, wheelbase=None
                          ) -> dict:
    if wheelbase is None:
        wheelbase = params_of(scenario, result).wheelbase
    t = result["time"]
    lo = t[-1] - window
    v, ay, r, d = (m.steady_value(t, result[c], lo) for c in ("vx", "ay", "yaw_rate", "steer"))
    out = {"speed_kmh": kmh(v), "ay": ay, "ay_g": ay / GRAVITY,
           "yaw_rate_deg_per_s": math.degrees(r), "steer_deg": math.degrees(d),
           "side_slip_deg": math.degrees(m.steady_value(t, result["side_slip"], lo)),
           "roll_deg": math.degrees(m.steady_value(t, result["roll"], lo)),
           "radius_m": v / r if r else float("inf")}
    if d:
        out["yaw_rate_gain_per_s"] = r / d
        out["ay_gain"] = ay / d
    if ay:
        out["understeer_estimate_deg_per_g"] = deg_per_g((d - wheelbase * r / v) / ay)
    return out


def evaluate_lane_change(result, scenario=None) -> dict:
    t = result["time"]
    steer, r = steer_command(result), result["yaw_rate"]
    # the first lobe: the peaks of steer and yaw rate of the sign the steer starts with
    s0 = float(np.sign(steer[np.flatnonzero(np.abs(steer) > 0.1 * np.max(np.abs(steer)))[0]]))\
        if np.any(steer) else 1.0
    i_s = int(np.argmax(s0 * steer))
    i_r = int(np.argmax(s0 * r))
    out = {"peak_abs_ay_g": float(np.max(np.abs(result["ay"]))) / GRAVITY,
           "peak_abs_yaw_rate_deg_per_s": math.degrees(float(np.max(np.abs(r)))),
           "peak_abs_roll_deg": math.degrees(float(np.max(np.abs(result["roll"])))),
           "peak_abs_side_slip_deg": math.degrees(float(np.max(np.abs(result["side_slip"])))),
           "final_lateral_offset_m": float(result["y"][-1] - result["y"][0]),
           "final_heading_deg": math.degrees(float(result["yaw"][-1] - result["yaw"][0]))}
    if steer[i_s]:
        out["peak_yaw_rate_gain_per_s"] = float(np.max(np.abs(r)) / np.max(np.abs(steer)))
        out["yaw_rate_peak_lag_s"] = float(t[i_r] - t[i_s])
    return out
