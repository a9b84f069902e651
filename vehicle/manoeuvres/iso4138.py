"""ISO 4138 steady-state circular driving, constant-radius method.

The car follows a circle of constant radius (40 m and 100 m here; the standard prefers
100 m, 40 m is its smallest) while the speed is raised slowly, so that every sample is
close to a steady state; run in both directions. From the quasi-steady samples:

* steer against lateral acceleration (``curve``: the mean road-wheel and steering-wheel
  angles in lateral-acceleration bins);
* understeer gradient U = d(delta)/d(a_y) - d(L/R)/d(a_y) [rad per m/s^2; reported in
  deg/g], delta the mean road-wheel steer. The second term is the kinematic (Ackermann)
  steer L/R, taken from the measured path curvature R = v_x / r, so that the small drift of
  the radius with speed is not counted as understeer;
* roll gradient d(phi)/d(a_y) and side-slip gradient d(beta)/d(a_y) (beta at the CG);
* the steering-wheel gradient d(delta_H)/d(a_y), delta_H = ratio x the commanded road-wheel
  angle (``steer_command``; it differs from the actual one by the steering's compliance).

Gradients are straight-line fits over ``ay_min <= |a_y| <= ay_max`` (default 1 to 4 m/s^2,
the linear range of a passenger car), plus local gradients at 2, 4, 6 m/s^2 (fits over
+-``local_halfwidth``). A right-hand turn is mirrored (all signs flipped) so that both
directions give positive understeer and roll gradients. Samples count as quasi-steady when
the run has settled (``settle_time``), the car is within ``max_path_error`` of the circle
and the lateral acceleration is still rising (the speed ramp); the highest lateral
acceleration reached on the circle is reported as ``max_ay``.

Scenarios: scenarios/iso4138_r40_left.toml, _r40_right, _r100_left, _r100_right; the
procedure :func:`run` drives both directions and averages (``combine``).
"""
from __future__ import annotations

import math

import numpy as np

from vehicle import signals as m
from vehicle.conventions import GRAVITY, kmh
from vehicle.manoeuvres import deg_per_g, params_of, steer_command
from vehicle.scenario import load_scenario

LOCAL_AT = (2.0, 4.0, 6.0)


def _path_error(result, scenario):
    course = getattr(scenario, "course", None) if scenario is not None else None
    path = getattr(course, "path", None)
    if path is None:
        return None
    return np.array([path.project(x, y)[1] for x, y in zip(result["x"], result["y"])])


def evaluate(result, scenario=None, ay_min: float = 1.0, ay_max: float = 4.0,
             max_path_error: float = 0.5, settle_time: float = 3.0,
             local_halfwidth: float = 0.5, wheelbase: float | None = None,
             ratio: float | None = None, path_error=None) -> dict:
    """The ISO 4138 gradients of one constant-radius run (see the module docstring).

    ``wheelbase`` and ``ratio`` default to the scenario's car; ``path_error`` [m] (per
    sample) defaults to the distance from the scenario's course circle, if it has one.
    """
    if scenario is not None and (wheelbase is None or ratio is None):
        p = params_of(scenario, result)
        wheelbase = p.wheelbase if wheelbase is None else wheelbase
        ratio = p["steering.ratio"] if ratio is None else ratio
    if wheelbase is None:
        raise ValueError("iso4138.evaluate needs the wheelbase (or a scenario)")
    ratio = 16.0 if ratio is None else ratio
    t = result["time"]
    ay, vx, r = result["ay"], result["vx"], result["yaw_rate"]
    sign = 1.0 if np.median(ay[t >= settle_time] if (t >= settle_time).any() else ay) >= 0 \
        else -1.0
    ay_n = sign * ay
    steer_n = sign * result["steer"]              # the road wheels' actual angle
    wheel_n = sign * steer_command(result) * ratio  # the steering wheel's
    kin_n = sign * wheelbase * r / np.maximum(vx, 0.1)
    roll_n = sign * result["roll"]
    beta_n = sign * result["side_slip"]
    ok = t >= settle_time
    err = _path_error(result, scenario) if path_error is None else np.asarray(path_error)
    if err is not None:
        ok &= np.abs(err) <= max_path_error
    # lateral acceleration still rising: stop at the first sample beyond the peak on path
    if ok.any():
        i_peak = int(np.argmax(np.where(ok, ay_n, -np.inf)))
        ok &= np.arange(len(t)) <= i_peak
    if ok.sum() < 10:
        raise ValueError("fewer than 10 quasi-steady samples on the circle")
    a, dlt, kin, ph, be = ay_n[ok], steer_n[ok], kin_n[ok], roll_n[ok], beta_n[ok]
    swa = wheel_n[ok]
    out = {"direction": "left" if sign > 0 else "right",
           "radius_m": float(np.median(vx[ok] / np.maximum(np.abs(r[ok]), 1e-6))),
           "max_ay": float(a.max()), "max_ay_g": float(a.max() / GRAVITY),
           "speed_at_max_ay_kmh": float(kmh(vx[ok][np.argmax(a)]))}
    us, r2, n = m.gradient(a, dlt - kin, ay_min, ay_max)
    out["understeer_gradient"] = us
    out["understeer_gradient_deg_per_g"] = deg_per_g(us)
    out["understeer_fit_r2"] = r2
    out["n_points"] = n
    dswa, _, _ = m.gradient(a, swa, ay_min, ay_max)
    out["steering_wheel_gradient_deg_per_g"] = deg_per_g(dswa)
    roll, _, _ = m.gradient(a, ph, ay_min, ay_max)
    out["roll_gradient"] = roll
    out["roll_gradient_deg_per_g"] = deg_per_g(roll)
    slip, _, _ = m.gradient(a, be, ay_min, ay_max)
    out["side_slip_gradient"] = slip
    out["side_slip_gradient_deg_per_g"] = deg_per_g(slip)
    for level in LOCAL_AT:
        try:
            g, _, _ = m.gradient(a, dlt - kin, level - local_halfwidth, level + local_halfwidth)
            out[f"understeer_gradient_at_{level:g}_deg_per_g"] = deg_per_g(g)
        except ValueError:
            out[f"understeer_gradient_at_{level:g}_deg_per_g"] = float("nan")
    # steer against lateral acceleration, binned every 0.5 m/s^2
    edges = np.arange(0.0, a.max() + 0.5, 0.5)
    curve = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (a >= lo) & (a < hi)
        if sel.sum() >= 3:
            d = float(dlt[sel].mean())
            curve.append({"ay": float(a[sel].mean()), "steer_deg": math.degrees(d),
                          "steering_wheel_deg": math.degrees(float(swa[sel].mean())),
                          "roll_deg": math.degrees(float(ph[sel].mean())),
                          "side_slip_deg": math.degrees(float(be[sel].mean()))})
    out["curve"] = curve
    return out


def combine(left: dict, right: dict) -> dict:
    """Mean of the left- and right-hand values (the standard reports both and their mean)."""
    keys = [k for k in left if isinstance(left[k], float) and k in right]
    out = {k: 0.5 * (left[k] + right[k]) for k in keys if k.endswith(("gradient",
                                                                       "_deg_per_g"))}
    out["max_ay"] = min(left["max_ay"], right["max_ay"])
    return out


def run(radius: int = 40, overrides=None) -> dict:
    """Both directions of scenarios/iso4138_r{radius}_{left,right}.toml; returns
    {"left": ..., "right": ..., "mean": ...}."""
    res = {}
    for side in ("left", "right"):
        sc = load_scenario(f"iso4138_r{radius}_{side}")
        res[side] = evaluate(sc.run(overrides), scenario=sc)
    res["mean"] = combine(res["left"], res["right"])
    return res
