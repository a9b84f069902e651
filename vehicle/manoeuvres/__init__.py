"""The manoeuvre library: standard tests and their metrics.

==================  =====================================================  ===================
metric name         what                                                   module
==================  =====================================================  ===================
``iso7401_step``    step steer: response times, peak times, overshoot      iso7401
``iso4138``         steady-state circular driving: understeer, roll and    iso4138
                    side-slip gradients, steer against lateral acceleration
``fmvss126_sis``    slowly increasing steer: the angle A giving 0.3 g      fmvss126
``fmvss126_swd``    sine with dwell: yaw-rate ratios, lateral displacement fmvss126
``iso3888``         ISO 3888-1/-2 lane changes: cone strikes, pass/fail    iso3888
``braking``         straight-line braking: stopping distance, MFDD, pitch  braking
``hump``            hump crossings: body acceleration, pitch, roll, travel humps
``ride``            random road: seat a_w and VDV, dynamic load, travel    ride
``steady_state``    a held steer: gains, side slip, roll at the end        openloop
``lane_change``     open-loop lane change: peaks, lateral offset, yaw gain openloop
==================  =====================================================  ===================

A scenario's ``[metrics]`` table names them: ``iso7401_step = true`` or
``iso4138 = { ay_min = 1.0, ay_max = 4.0 }`` (the options of each are the keyword arguments
of its function, listed in :data:`OPTIONS`). ``compute(scenario, result)`` returns
``{name: {metric: value}}`` (vehicle.metrics.for_scenario). Multi-run procedures (the FMVSS
126 amplitude series, the ISO 3888 speed search, ISO 4138 in both directions) are functions
of the modules, built on scenario files.

Units in the metric names: ``_s``, ``_m``, ``_deg``, ``_kmh``, ``_deg_per_g`` etc.; values
without a unit suffix are SI (vehicle.conventions).
"""
from __future__ import annotations

import math

from vehicle.conventions import GRAVITY
from vehicle.params import from_dict

#: metric name -> (module, function name)
_REGISTRY = {
    "iso7401_step": ("iso7401", "evaluate"),
    "iso4138": ("iso4138", "evaluate"),
    "fmvss126_sis": ("fmvss126", "evaluate_sis"),
    "fmvss126_swd": ("fmvss126", "evaluate_swd"),
    "iso3888": ("iso3888", "evaluate"),
    "braking": ("braking", "evaluate"),
    "hump": ("humps", "evaluate"),
    "ride": ("ride", "evaluate"),
    "steady_state": ("openloop", "evaluate_steady_state"),
    "lane_change": ("openloop", "evaluate_lane_change"),
}

#: options a scenario may give each metric (keyword arguments of its function)
OPTIONS = {
    "iso7401_step": {"steady_window"},
    "iso4138": {"ay_min", "ay_max", "max_path_error", "settle_time", "local_halfwidth"},
    "fmvss126_sis": {"ay_low_g", "ay_high_g", "target_g"},
    "fmvss126_swd": {"a_deg"},
    "iso3888": {"cone_radius"},
    "braking": {"lock_slip"},
    "hump": {"x_from", "x_to"},
    "ride": {"x_from", "x_to"},
    "steady_state": {"window"},
    "lane_change": set(),
}

METRICS = tuple(_REGISTRY)


def function(name: str):
    import importlib

    mod, fn = _REGISTRY[name]
    return getattr(importlib.import_module(f"vehicle.manoeuvres.{mod}"), fn)


def steer_command(result):
    """The driver's steer input, the commanded bicycle-equivalent road-wheel angle [rad]
    (vehicle.results): the channel ``steer_command``; in a result saved before that channel
    existed, ``steer`` held it."""
    ch = result.channels if hasattr(result, "channels") else result
    return ch["steer_command"] if "steer_command" in ch else ch["steer"]


def params_of(scenario, result):
    """The car that ran: the result's recorded parameters (they include command-line
    overrides), else the scenario's."""
    raw = result.meta.get("vehicle") if result is not None else None
    if raw:
        try:
            return from_dict(raw)
        except Exception:  # a result read back from JSON may have lost infinities
            pass
    return scenario.vehicle()


def compute(scenario, result) -> dict:
    out = {}
    for name, options in scenario.metrics_spec.items():
        try:
            out[name] = function(name)(result, scenario=scenario, **options)
        except (ValueError, IndexError, ZeroDivisionError) as exc:
            out[name] = {"error": f"{type(exc).__name__}: {exc}"}
    return out


def deg_per_g(rad_per_mps2: float) -> float:
    """A gradient in rad per m/s^2 as degrees per g (for reports)."""
    return rad_per_mps2 * GRAVITY * 180.0 / math.pi
