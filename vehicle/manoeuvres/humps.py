"""Hump crossings (round-top, sinusoidal, flat-top table, split humps): ride metrics.

Over the samples with ``x_from <= x <= x_to`` (default: the whole run):

* peak vertical acceleration of the sprung CG (second derivative of z; positive up) and
  its value in g;
* peak pitch and roll angles and rates; peak heave;
* per corner the largest bump and rebound travel, the smallest tyre load as a fraction of
  the static load, and the corners that left the road (Fz = 0: ``wheel_lift``);
* the speed at the hump.
"""
from __future__ import annotations

import math

import numpy as np

from vehicle.conventions import CORNERS, GRAVITY, kmh
from vehicle.signals import x_window


def evaluate(result, scenario=None, x_from: float | None = None, x_to: float | None = None
             ) -> dict:
    t, x = result["time"], result["x"]
    sel = x_window(x, x_from, x_to)
    if sel.sum() < 3:
        raise ValueError("fewer than 3 samples in the x window")
    az = np.gradient(np.gradient(result["z"], t), t)
    out = {"speed_kmh": float(kmh(np.mean(result["vx"][sel]))),
           "peak_vertical_acceleration": float(np.max(np.abs(az[sel]))),
           "peak_heave_m": float(np.max(np.abs(result["heave"][sel]))),
           "peak_pitch_deg": math.degrees(float(np.max(np.abs(result["pitch"][sel])))),
           "peak_pitch_rate_deg_per_s": math.degrees(float(np.max(np.abs(
               result["pitch_rate"][sel])))),
           "peak_roll_deg": math.degrees(float(np.max(np.abs(result["roll"][sel])))),
           "peak_roll_rate_deg_per_s": math.degrees(float(np.max(np.abs(
               result["roll_rate"][sel]))))}
    out["peak_vertical_acceleration_g"] = out["peak_vertical_acceleration"] / GRAVITY
    lift = []
    for c in CORNERS:
        fz = result[f"fz_{c}"]
        travel = result[f"travel_{c}"][sel]
        out[f"max_bump_{c}_mm"] = 1000 * float(np.max(travel))
        out[f"max_rebound_{c}_mm"] = -1000 * float(np.min(travel))
        static = float(fz[0]) if fz[0] > 0 else float(np.median(fz))
        out[f"min_load_fraction_{c}"] = float(np.min(fz[sel])) / static
        if np.min(fz[sel]) <= 0.0:
            lift.append(c)
    out["wheel_lift"] = lift
    return out
