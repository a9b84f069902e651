"""Straight-line braking (from 100 km/h in the shipped scenarios).

Measured (metrics.stopping_distance, metrics.mean_fully_developed_deceleration):

* stopping distance and time from the brake onset (the first sample with a brake command)
  to standstill; the speed at the onset;
* mean deceleration v0 / t_stop and the mean fully developed deceleration (MFDD, UN ECE
  R13-H, between 0.8 v0 and 0.1 v0);
* peak pitch and the pitch gradient (mean pitch over mean deceleration in g while fully
  developed), positive nose down;
* wheel lock: corners whose slip ratio fell below ``lock_slip`` (-0.5) while the car moved
  faster than 1 m/s.

Closed forms (rigid car, total mass m, CG height h, wheelbase L, static axle load shares
psi_f, psi_r, brake front share phi, tyre peak friction mu from
vehicle.tyres.base.Tyre.peak_friction at the static corner loads, times the road friction):

* friction-limited deceleration mu g: both axles at their peak (an ideal brake split);
  stopping distance v0^2 / (2 mu g);
* adhesion-limited deceleration of the car's own brake split (the axle that locks first,
  with load transfer chi = h / L): front a_f = mu psi_f / (phi - mu chi), rear
  a_r = mu psi_r / (1 - phi + mu chi), a_lim = min(a_f, a_r, mu) g;
* the ideal front share at a deceleration z g is psi_f + chi z.

A brake command built up over t_b adds about v0 t_b / 2 to the distance at full
deceleration; ``closed_form_*_distance_m`` include it.
"""
from __future__ import annotations

import math

import numpy as np

from vehicle import signals as m
from vehicle.conventions import CORNERS, GRAVITY, kmh
from vehicle.derived import derive
from vehicle.formulas import effective_rolling_radius
from vehicle.manoeuvres import params_of
from vehicle.tyres import make_tyre


def _static(params, tyre=None):
    tyre = make_tyre(params) if tyre is None else tyre
    d = derive(params, tyre)
    mu = min(tyre.peak_friction(d.front.static_corner_load)[0],
             tyre.peak_friction(d.rear.static_corner_load)[0])
    return d, tyre, mu


def friction_limit(params, tyre=None, road_friction: float = 1.0) -> dict:
    """mu, chi, static shares and the limit decelerations [m/s^2] (module docstring)."""
    d, tyre, mu = _static(params, tyre)
    mu *= road_friction
    chi = d.cg_height / params.wheelbase
    psi_f = d.front_weight_fraction
    psi_r = 1.0 - psi_f
    phi = params["brakes.front_fraction"]
    a_f = mu * psi_f / (phi - mu * chi) if phi > mu * chi else math.inf
    a_r = mu * psi_r / (1.0 - phi + mu * chi)
    z = min(a_f, a_r, mu)
    return {"mu": mu, "chi": chi, "psi_front": psi_f, "brake_front_fraction": phi,
            "front_lock_deceleration": a_f * GRAVITY, "rear_lock_deceleration": a_r * GRAVITY,
            "adhesion_limit_deceleration": z * GRAVITY, "friction_deceleration": mu * GRAVITY,
            "first_to_lock": "front" if a_f < a_r else "rear", "total_mass": d.total_mass,
            "rolling_radius": effective_rolling_radius(tyre.unloaded_radius,
                                                      d.front.static_tyre_deflection)}


def ideal_front_fraction(params, deceleration: float, tyre=None) -> float:
    """The brake front share that loads both axles equally at ``deceleration`` [m/s^2]."""
    d, _, _ = _static(params, tyre)
    return d.front_weight_fraction + d.cg_height / params.wheelbase * deceleration / GRAVITY


def torque_for(params, deceleration: float, tyre=None) -> float:
    """Total brake torque [N m] that decelerates the car at ``deceleration`` (no
    resistances): m a r_e."""
    f = friction_limit(params, tyre)
    return f["total_mass"] * deceleration * f["rolling_radius"]


def evaluate(result, scenario=None, lock_slip: float = -0.5, params=None, tyre=None) -> dict:
    """Braking metrics of one run and the closed forms for its car (module docstring)."""
    if params is None:
        if scenario is None:
            raise ValueError("braking.evaluate needs params or a scenario")
        params = params_of(scenario, result)
    t, x, y, v = result["time"], result["x"], result["y"], result["speed"]
    brake = result["brake_command"]
    on = np.flatnonzero(brake > 0)
    if on.size == 0:
        raise ValueError("no brake command in this run")
    i0 = max(int(on[0]) - 1, 0)  # the command ramps from the sample before
    t0 = float(t[i0])
    v0 = float(v[i0])
    # the signed forward speed: a car that rebounds backwards after stopping (its brake dive
    # unwinding) passes through zero between two samples, where |v| may never be sampled low
    dist, t_stop = m.stopping_distance(t, x, y, result["vx"], t0)
    mfdd = m.mean_fully_developed_deceleration(t[i0:], x[i0:], y[i0:], v[i0:], v0)
    b_final = float(np.max(brake))
    t_build = m.crossing_time(t, brake, b_final, start=t0, rising=True) - t0
    fully = (v <= 0.8 * v0) & (v >= 0.1 * v0) & (t > t0)
    out = {"brake_onset_s": t0, "initial_speed_kmh": kmh(v0),
           "stopping_distance_m": dist, "stopping_time_s": t_stop,
           "mean_deceleration": v0 / t_stop if t_stop > 0 else float("nan"),
           "mfdd": mfdd, "mfdd_g": mfdd / GRAVITY,
           "brake_build_up_s": t_build, "brake_torque_Nm": b_final,
           "peak_pitch_deg": math.degrees(float(np.max(result["pitch"])))}
    if fully.any():
        dec = -float(np.mean(result["ax"][fully]))
        out["pitch_gradient_deg_per_g"] = math.degrees(
            float(np.mean(result["pitch"][fully]))) / (dec / GRAVITY)
    moving = (v > 1.0) & (t >= t0)
    out["locked_wheels"] = [c for c in CORNERS
                            if np.any(result[f"kappa_{c}"][moving] < lock_slip)]
    road_mu = (result.meta.get("road") or {}).get("friction", 1.0)
    lim = friction_limit(params, tyre, road_mu)
    tb = t_build if math.isfinite(t_build) else 0.0
    out["mu_peak"] = lim["mu"]
    out["friction_deceleration"] = lim["friction_deceleration"]
    out["adhesion_limit_deceleration"] = lim["adhesion_limit_deceleration"]
    out["first_axle_to_lock"] = lim["first_to_lock"]
    out["closed_form_friction_distance_m"] = v0 ** 2 / (2 * lim["friction_deceleration"]) \
        + v0 * tb / 2
    out["closed_form_adhesion_distance_m"] = v0 ** 2 / (
        2 * lim["adhesion_limit_deceleration"]) + v0 * tb / 2
    demand = b_final / (lim["total_mass"] * lim["rolling_radius"])
    out["demanded_deceleration"] = demand
    out["closed_form_demand_distance_m"] = v0 ** 2 / (
        2 * min(demand, lim["adhesion_limit_deceleration"])) + v0 * tb / 2
    return out
