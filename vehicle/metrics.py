"""Scalar metrics of a result, for summary.json (signs and units: vehicle.results).

Two layers:

* plain functions of channel arrays (vehicle.signals, names kept here too: crossing times,
  steady values, straight-line fits and gradients, step-response times, stopping distance,
  mean fully developed deceleration), each checked on synthetic signals whose answer is
  known (tests/test_metrics*.py);
* the standard manoeuvre metrics built on them, in vehicle.manoeuvres (ISO 7401 response
  times, ISO 4138 gradients, FMVSS 126 ratios, ISO 3888 cone strikes, braking, humps). A
  scenario file names the ones to compute in its ``[metrics]`` table;
  :func:`summary` adds them to the general metrics under their names, and
  :func:`for_scenario` computes them for a scenario and its result.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from vehicle import manoeuvres
from vehicle.conventions import CORNERS
from vehicle.scenario import from_dict
from vehicle.signals import (crossing_time, gradient, linear_fit,  # noqa: F401 (kept as API)
                             mean_fully_developed_deceleration, peak_abs, steady_value,
                             step_response, stopping_distance, value_at)


# ---------------------------------------------------------------------------- summary --
def summary(result, scenario=None) -> dict:
    """General metrics of any run (peaks, extents of travel, final state, model warnings),
    plus the manoeuvre metrics its scenario's ``[metrics]`` table names when the result came
    from a scenario (vehicle.manoeuvres): flat keys ``"name.metric"`` (e.g.
    ``"iso7401_step.yaw_rate_response_time_s"``), so that sweeps can pick them like the
    general ones. ``scenario``: the parsed scenario of the run, when the caller has it (else
    it is parsed again from the result's metadata)."""
    ch = result.channels
    out = {
        "duration_s": float(ch["time"][-1] - ch["time"][0]),
        "distance_m": float(ch["x"][-1] - ch["x"][0]),
        "final_speed_m_per_s": float(ch["speed"][-1]),
        "lateral_offset_m": float(ch["y"][-1] - ch["y"][0]),
        "peak_abs_ay_m_per_s2": peak_abs(ch["ay"]),
        "peak_abs_ax_m_per_s2": peak_abs(ch["ax"]),
        "peak_abs_yaw_rate_rad_per_s": peak_abs(ch["yaw_rate"]),
        "peak_abs_side_slip_rad": peak_abs(ch["side_slip"]),
        "peak_abs_roll_rad": peak_abs(ch["roll"]),
        "peak_abs_roll_rate_rad_per_s": peak_abs(ch["roll_rate"]),
        "peak_abs_pitch_rad": peak_abs(ch["pitch"]),
        "peak_abs_heave_m": peak_abs(ch["heave"]),
    }
    for c in CORNERS:
        t = ch[f"travel_{c}"]
        out[f"max_bump_travel_{c}_m"] = float(np.max(t))
        out[f"max_rebound_travel_{c}_m"] = float(-np.min(t))
        out[f"min_fz_{c}_N"] = float(np.min(ch[f"fz_{c}"]))
        out[f"max_fz_{c}_N"] = float(np.max(ch[f"fz_{c}"]))
    out["realtime_factor"] = result.meta.get("realtime_factor")
    out["mujoco_warnings"] = result.meta.get("mujoco_warnings", {})
    scen = result.meta.get("scenario") or {}
    if (scen.get("raw") or {}).get("metrics"):
        path = Path(scen["path"]) if scen.get("path") else None
        parsed = scenario if scenario is not None else from_dict(scen["raw"], path)
        for name, values in for_scenario(parsed, result).items():
            for key, value in values.items():
                out[f"{name}.{key}"] = value
    return out


def for_scenario(scenario, result) -> dict:
    """The manoeuvre metrics named in ``scenario``'s ``[metrics]`` table, computed on
    ``result`` (a run of that scenario): ``{name: {metric: value}}``. A metric that cannot be
    computed on this run (a run cut short, a car that never reached steady state) gives
    ``{"error": "why"}`` instead of failing the whole summary."""
    return manoeuvres.compute(scenario, result)
