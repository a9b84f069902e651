"""Ride over a random road: comfort at the driver's seat (ISO 2631-1) and the road-holding
figures of the classic ride trade-off, from a run's channels.

Over the samples with ``x_from <= x <= x_to`` (sprung-CG x; default on a road with an
ISO 8608 section, vehicle.roughness: from 20 m past the point where the rear wheels are on
the full-amplitude road to where the front wheels reach the fade-out; else the whole run):

* ``seat_a_w_m_per_s2``: Wk-weighted r.m.s. vertical acceleration at the driver's seat
  (vehicle.comfort.SeatPoint), ``seat_vdv_m_per_s1_75`` the vibration dose value over the
  window and ``seat_crest_factor``; the whole record is weighted (the filter settles), the
  window evaluated;
* per corner ``dynamic_load_ratio_c``: the r.m.s. of Fz about its mean over the mean (the
  static load), and ``dynamic_load_ratio_max`` the largest; ``wheel_lift`` the corners
  whose load reached zero;
* per corner ``travel_rms_c_mm``: the r.m.s. suspension travel about its mean;
* ``speed_kmh`` and ``duration_s`` of the window.

The seat's vertical acceleration is the second difference of its height, z_CG + (R r)_z
with R the body's rotation (yaw, pitch, roll channels) and r the seat point: gain
(sin(w dt/2) / (w dt/2))^2, -0.5 % at 20 Hz for a 2 ms output interval (the ride
scenarios' ``output_interval``), -3 % at 5 ms, where Wk is 0.56.
"""
from __future__ import annotations

import math

import numpy as np

from vehicle import comfort
from vehicle.conventions import CORNERS, kmh
from vehicle.manoeuvres import params_of
from vehicle.params import from_dict
from vehicle.signals import x_window

SETTLE = 20.0   # m travelled on the full-amplitude road before the window opens


def default_window(scenario, params) -> tuple[float | None, float | None]:
    """(x_from, x_to) of the module docstring (None: open)."""
    rough = getattr(getattr(scenario, "road", None), "roughness", None)
    if rough is None:
        return None, None
    return (rough.x_start + rough.fade + params.b + SETTLE,
            rough.x_end - rough.fade - params.a)


def seat_vertical_acceleration(result, params, seat: comfort.SeatPoint | None = None
                               ) -> np.ndarray:
    """Vertical acceleration [m/s^2] of the seat point from the channels (module docstring)."""
    seat = seat or comfort.SeatPoint()
    r = seat.body_offset(params)
    yaw, pitch, roll = (np.asarray(result[k], dtype=float) for k in ("yaw", "pitch", "roll"))
    # z row of Rz(yaw) Ry(pitch) Rx(roll)
    rz = -np.sin(pitch) * r[0] + np.cos(pitch) * np.sin(roll) * r[1] + \
        np.cos(pitch) * np.cos(roll) * r[2]
    z = np.asarray(result["z"], dtype=float) + rz
    t = np.asarray(result["time"], dtype=float)
    dt = float(np.median(np.diff(t)))
    acc = np.empty_like(z)
    acc[1:-1] = (z[2:] - 2 * z[1:-1] + z[:-2]) / dt ** 2
    acc[0], acc[-1] = acc[1], acc[-2]
    return acc


def evaluate(result, scenario=None, x_from: float | None = None, x_to: float | None = None
             ) -> dict:
    params = params_of(scenario, result) if scenario is not None else None
    if params is None:
        params = from_dict(result.meta["vehicle"])
    d_from, d_to = default_window(scenario, params) if scenario is not None else (None, None)
    x_from = d_from if x_from is None else x_from
    x_to = d_to if x_to is None else x_to
    t, x = result["time"], result["x"]
    sel = x_window(x, x_from, x_to)
    if sel.sum() < 10:
        raise ValueError(f"fewer than 10 samples with {x_from} <= x <= {x_to} m: the run "
                         "does not cover the rough section")
    idx = np.flatnonzero(sel)
    window = slice(int(idx[0]), int(idx[-1]) + 1)
    fs = 1.0 / float(np.median(np.diff(t)))
    az = seat_vertical_acceleration(result, params)
    wk = comfort.evaluate(az, fs, "Wk", window)
    out = {"speed_kmh": float(kmh(np.mean(result["vx"][window]))),
           "duration_s": float(t[window][-1] - t[window][0]),
           "seat_a_w_m_per_s2": wk.a_w, "seat_vdv_m_per_s1_75": wk.vdv,
           "seat_crest_factor": wk.crest_factor}
    lift, ratios = [], []
    for c in CORNERS:
        fz = np.asarray(result[f"fz_{c}"])[window]
        ratio = float(np.std(fz) / np.mean(fz)) if np.mean(fz) > 0 else math.nan
        out[f"dynamic_load_ratio_{c}"] = ratio
        ratios.append(ratio)
        out[f"travel_rms_{c}_mm"] = 1000 * float(np.std(np.asarray(result[f"travel_{c}"])[window]))
        if np.min(fz) <= 0.0:
            lift.append(c)
    out["dynamic_load_ratio_max"] = float(np.nanmax(ratios))
    out["wheel_lift"] = lift
    return out
