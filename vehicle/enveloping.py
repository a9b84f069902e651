"""Tyre enveloping: the single-point contact against the multi-point (radial-spring) one
over short, steep obstacles, the convergence with the number of points, and where each
contact model stops being valid.

A single contact point under the wheel centre follows the road's own profile, so a 50 mm,
0.3 m rubber hump or a step gives the load spike of a point rolling over a ridge; a real
tyre envelops the obstacle with its contact patch and the force rises over the patch length.
The radial-spring contact of vehicle.contact (``tyre.contact_points = N``) spreads the
contact over the lower arc of the wheel; its static load equals the single point's by
construction, and its response converges as N grows.

Validity (:func:`contact_validity`, checked for every road a Simulation runs on; a road
beyond it is warned about on the console and in the result's ``meta["contact_validity"]``).
R is the unloaded radius, d0 the static deflection, 2a = 2 sqrt(2 R d0) the contact patch
length (0.23 m for the sedan):

* both models: an obstacle no higher than the tyre's section height, taken as
  ``SECTION_HEIGHT_FRACTION`` R (a 205/55 R16 on R = 0.32 m: 113 mm, 0.35 R). Higher, the
  rim would strike the obstacle: no tyre model here represents that.
* single point: the road under the wheel centre must be what a tyre of radius R can touch:
  the rigid ring's envelope of the profile (the highest centre a circle of radius R may take
  over it, less R) may differ from the profile by at most ``SINGLE_POINT_ERROR`` d0 (so the
  load errs by at most 10 % of the static load). Long smooth humps qualify (their radius of
  curvature well above R, their features longer than the patch); a step of more than
  0.1 d0 (2 mm for the sedan), a cleat or a pothole shorter than the patch does not.
* enveloping (N springs over +-theta_max): the obstacle's edge must meet the tyre within
  the springs' arc (the ring's contact angle, asin of the edge's distance ahead of the
  centre over R, at most theta_max: for a step of height h, acos(1 - h / R)), and the
  obstacle must be longer than the springs' spacing at the tread, 2 R theta_max / (N - 1),
  or it falls between them. Inside those bounds each spring is shortened to where its ray
  first meets the road, so the force on a step's edge points along the line from the edge
  to the wheel centre (backwards and up at a step up).

The convergence study over a hump and a step (``vehicle enveloping``):
vehicle.studies.enveloping_study.
"""
from __future__ import annotations

import math

import numpy as np

from vehicle.derived import derive
from vehicle.road import Road

SECTION_HEIGHT_FRACTION = 0.38   # of R: the tyre's section height (the rim below it)
SINGLE_POINT_ERROR = 0.1         # of the static deflection: the single point's allowance


def _ring_envelope(z: np.ndarray, ds: float, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """The rigid ring's envelope of a profile ``z`` sampled every ``ds`` (the highest
    position of a circle of radius R resting on it, less R) and the horizontal offset of
    its contact point from the centre, per sample."""
    n = len(z)
    k = int(radius / ds)
    env = np.full(n, -np.inf)
    arg = np.zeros(n)
    for j in range(-k, k + 1):
        lift = math.sqrt(max(radius * radius - (j * ds) ** 2, 0.0)) - radius
        shifted = np.full(n, -np.inf)
        if j >= 0:
            shifted[:n - j] = z[j:]
        else:
            shifted[-j:] = z[:n + j]
        cand = shifted + lift
        better = cand > env
        env[better] = cand[better]
        arg[better] = j * ds
    return env, arg


def contact_validity(road: Road, params, tyre) -> dict:
    """Where the car's contact model is valid on ``road`` (module docstring): ``valid``,
    ``model`` (its description), ``findings`` (per feature beyond it: what, the value, the
    limit) and ``message`` (one line, empty when valid)."""
    r0 = tyre.unloaded_radius
    d = derive(params, tyre)
    d0 = min(d.front.static_tyre_deflection, d.rear.static_tyre_deflection)
    npts = int(params["tyre.contact_points"])
    thmax = params["tyre.contact_half_angle"]
    model = ("single point" if npts <= 1 else
             f"enveloping ({npts} radial springs over +-{thmax:.2f} rad)")
    findings = []
    for i, f in enumerate(road.features):
        ramp = f.ramp_length if f.ramp_length > 0 else (0.002 if f.type == "step" else f.length)
        ds = max(min(0.002, ramp / 4, f.length / 200), f.length / 20000)
        u = np.arange(-2.5 * r0, f.length + 2.5 * r0, ds)
        z = f.profile(u)
        height = float(np.max(np.abs(z)))
        name = f"road feature {i} ({f.type} at x = {f.x_start:g} m, {height * 1000:.0f} mm)"
        section = SECTION_HEIGHT_FRACTION * r0
        if height > section:
            findings.append({"feature": i, "what": f"{name}: higher than the tyre's section "
                             f"height {section * 1000:.0f} mm (the rim would strike it)",
                             "value": height, "limit": section})
        env, offset = _ring_envelope(z, ds, r0)
        inside = slice(int(r0 / ds), len(z) - int(r0 / ds))
        if npts <= 1:
            err = float(np.max((env - z)[inside]))
            limit = SINGLE_POINT_ERROR * d0
            if err > limit:
                findings.append({"feature": i, "what": f"{name}: the single point departs "
                                 f"{err * 1000:.1f} mm from what the tyre can touch (the "
                                 f"ring's envelope; limit {SINGLE_POINT_ERROR:g} x the static "
                                 f"deflection, {limit * 1000:.1f} mm): use tyre.contact_points",
                                 "value": err, "limit": limit})
        else:
            angle = float(np.max(np.arcsin(np.minimum(np.abs(offset[inside]) / r0, 1.0))))
            if angle > thmax + 1e-9:
                findings.append({"feature": i, "what": f"{name}: its edge meets the tyre at "
                                 f"{angle:.2f} rad from the downward radius, outside the "
                                 f"springs' arc +-{thmax:.2f} rad (tyre.contact_half_angle)",
                                 "value": angle, "limit": thmax})
            spacing = 2 * r0 * thmax / (npts - 1)
            if f.type != "step" and f.length < spacing:
                findings.append({"feature": i, "what": f"{name}: shorter ({f.length:g} m) "
                                 f"than the springs' spacing {spacing * 1000:.0f} mm at the "
                                 "tread (tyre.contact_points)", "value": f.length,
                                 "limit": spacing})
    message = ""
    if findings:
        message = (f"the {model} contact is not valid on this road: "
                   + "; ".join(x["what"] for x in findings))
    return {"model": model, "valid": not findings, "findings": findings, "message": message}
