"""ISO 7401 lateral transient response, step steer input (open loop).

The car runs straight at the test speed (80 km/h in the standard), the steering wheel is
turned as fast as practical (200 to 500 deg/s) to the angle that gives the target
steady-state lateral acceleration (4 m/s^2 in the standard) and held. Characteristic values
(metrics.step_response on each channel):

* response time T_Y: from the instant the steer input (``steer_command``, the steering wheel
  over the ratio) reaches 50 % of its final value to the
  instant the response first reaches 90 % of its steady-state value;
* peak response time T_Ymax: from the same 50 % instant to the first peak of the response;
* overshoot U_Y = (Y_max - Y_ss) / Y_ss.

Computed for the yaw rate and the lateral acceleration, plus the steady-state gains (per
road-wheel radian and per steering-wheel degree) and the speed held. Steady state: the mean
over the last ``steady_window`` seconds of the run.

Scenario: scenarios/iso7401_step_steer_80kmh.toml (and step_steer_80kmh.toml).
"""
from __future__ import annotations

import math

import numpy as np

from vehicle import signals as m
from vehicle.conventions import kmh
from vehicle.manoeuvres import params_of, steer_command


def evaluate(result, scenario=None, steady_window: float = 1.0, ratio: float | None = None
             ) -> dict:
    """ISO 7401 characteristic values of a step-steer run (see the module docstring)."""
    if ratio is None:
        ratio = 16.0
        if scenario is not None:
            ratio = params_of(scenario, result)["steering.ratio"]
    t, steer = result["time"], steer_command(result)
    out = {}
    for key, ch in (("yaw_rate", "yaw_rate"), ("lateral_acceleration", "ay")):
        r = m.step_response(t, steer, result[ch], steady_window=steady_window)
        out[f"{key}_response_time_s"] = r["response_time"]
        out[f"{key}_peak_response_time_s"] = r["peak_response_time"]
        out[f"{key}_overshoot"] = r["overshoot"]
        out[f"{key}_steady"] = r["steady"]
        out[f"{key}_gain"] = r["gain"]
    t50 = m.step_response(t, steer, result["yaw_rate"], steady_window=steady_window)["t50"]
    out["t50_s"] = t50
    lo = t[-1] - steady_window
    out["steer_steady_rad"] = m.steady_value(t, steer, lo)
    out["steering_wheel_angle_deg"] = math.degrees(out["steer_steady_rad"] * ratio)
    rate = np.gradient(steer, t)
    out["peak_steering_wheel_rate_deg_per_s"] = math.degrees(float(np.max(np.abs(rate))) * ratio)
    out["speed_kmh"] = kmh(m.steady_value(t, result["vx"], lo))
    out["side_slip_steady_deg"] = math.degrees(m.steady_value(t, result["side_slip"], lo))
    out["roll_steady_deg"] = math.degrees(m.steady_value(t, result["roll"], lo))
    return out
