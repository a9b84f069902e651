"""Ghosts: another model's motion of the same car, drawn over the MuJoCo car so that the two
can be compared frame by frame; and the ghost's drawn shape.

A ghost trajectory is a dict of 1-D arrays (:func:`ghost_arrays`): ``time``, ``x``, ``y``,
``yaw`` always (ISO 8855 earth axes, vehicle.conventions), and optionally ``z`` (sprung-CG
height; default: the design CG height above the road under it), ``pitch``, ``roll`` (ISO
z-y-x Euler angles, default 0), ``travel_fl`` ... ``travel_rr`` (suspension jounce, wheel up
relative to the body, default 0) and ``steer_fl``, ``steer_fr`` (road-wheel angles, default
0); a ``channels`` entry (a dict of channel arrays with their own ``time``) may carry the
model's outputs for the plot panel.

The analytic models as ghosts, each refused where it does not apply
(:func:`applicability`, :class:`GhostNotApplicable`):

* ``planar`` (:func:`planar_ghost`): the planar model (vehicle.analytic.planar) with the run's
  recorded steer and speed, from its initial pose, in the configuration with what the MuJoCo
  car has (``"dynamic"``: a roll degree of freedom, tyres in series, tyre relaxation; the
  one the correlation checks its targets on), so the ghost rolls too. It has no road:
  refused on a road with features (humps, tables, steps), a rough road or a grade.
* ``ride`` (:func:`ride_ghost`): the 7-DOF full-car ride model (vehicle.analytic.ride, with
  its pendulum-stiffness and unsprung-inertia terms and the lateral sway degree of freedom),
  driven by the road under the wheels along the run's recorded x. It has no steering, yaw or
  longitudinal load transfer: refused when the car steers (|steer| over 0.5 deg or the
  heading changes by more than 2 deg) or brakes or accelerates (|ax| over 1 m/s^2 as a
  0.25 s mean).
* ``auto``: whichever applies (ride on a road with features, planar otherwise).

Drawn shape (:func:`ghost_parts`): the car's own body parts, inflated by ``GHOST_MARGIN`` on
every side (so that no ghost surface is ever coplanar with a car surface, even when the two
coincide), translucent in the ghost's own colour (magenta: no car, road, paint or cone
colour is near it), and outlined by opaque edges of the same shape (its feature edges), so
that the car is always seen through it; its wheels are translucent hoops with an opaque rim
ring. The translucent parts are in :data:`TRANSLUCENT_GROUP`, which the segmentation pass
leaves out (they hide nothing).
"""
from __future__ import annotations

import math

import numpy as np

from vehicle.conventions import CORNERS

GHOST_FILL = (0.85, 0.12, 0.85, 0.08)
GHOST_EDGE = (0.80, 0.05, 0.80, 1.0)
GHOST_COLOUR_NAME = "magenta"
GHOST_MARGIN = 0.03          # m, the ghost's surfaces lie this far outside the car's
GHOST_EDGE_WIDTH = 0.018     # m
TRANSLUCENT_GROUP = 5
MODELS = ("planar", "ride", "auto")
STRAIGHT_STEER = math.radians(0.5)     # rad, |steer| above which the ride model is refused
#: vehicle.analytic.planar.CONFIGURATIONS entry of the planar ghost
PLANAR_CONFIGURATION = "dynamic"
STRAIGHT_HEADING = math.radians(2.0)   # rad, heading change above which it is refused
STEADY_AX = 1.0                        # m/s^2, |ax| above which it is refused ...
AX_WINDOW = 0.25                       # s, ... as a mean over this window
POSE_KEYS = ("z", "pitch", "roll") + tuple(f"travel_{c}" for c in CORNERS) + (
    "steer_fl", "steer_fr")


class GhostNotApplicable(ValueError):
    """The analytic model asked for as a ghost does not describe this run; says why."""


def ghost_arrays(ghost) -> dict:
    """``{"time", "x", "y", "yaw"[, pose keys][, "channels"]}`` 1-D float arrays of equal
    length from ``ghost`` (a dict of arrays, a vehicle.results.Result or a vehicle.analytic
    PlanarResult, case 0)."""
    ch = getattr(ghost, "channels", ghost)
    try:
        out = {k: np.asarray(ch[k], dtype=float) for k in ("time", "x", "y", "yaw")}
    except (KeyError, TypeError, IndexError) as exc:
        raise ValueError("a ghost needs arrays time, x, y, yaw (a dict, a Result or a "
                         f"PlanarResult): {exc}") from None
    for k in POSE_KEYS:
        if k in ch and not isinstance(ch[k], dict):
            out[k] = np.asarray(ch[k], dtype=float)
    for k in ("x", "y", "yaw") + POSE_KEYS:
        if k in out and out[k].ndim == 2:          # PlanarResult: (n_cases, n_out), case 0
            out[k] = out[k][0]
    n = out["time"].size
    if n < 1 or any(v.shape != (n,) for v in out.values()):
        raise ValueError("ghost arrays time, x, y, yaw (and any pose arrays) must be 1-D "
                         "and of equal length")
    if n > 1 and np.any(np.diff(out["time"]) <= 0):
        raise ValueError("ghost time must increase strictly")
    if isinstance(ch, dict) and isinstance(ch.get("channels"), dict):
        out["channels"] = ch["channels"]
    return out


def ghost_pose(g: dict, t: float) -> tuple[float, float, float]:
    """Planar pose (x, y, yaw) of ghost arrays at time ``t`` (held at the ends)."""
    tt = g["time"]
    return (float(np.interp(t, tt, g["x"])), float(np.interp(t, tt, g["y"])),
            float(np.interp(t, tt, g["yaw"])))


def ghost_state(g: dict, t: float) -> dict:
    """Every pose value of ghost arrays at time ``t`` (only the keys it has)."""
    tt = g["time"]
    return {k: float(np.interp(t, tt, v)) for k, v in g.items()
            if k != "time" and k != "channels"}


# ---- which model applies --------------------------------------------------------------------
def _road_reasons(meta: dict) -> list[str]:
    road = meta.get("road") or {}
    out = []
    feats = road.get("features") or []
    if feats:
        kinds = sorted({f.get("type", "?") for f in feats})
        out.append(f"the road has {len(feats)} feature(s) ({', '.join(kinds)})")
    if road.get("roughness"):
        out.append("the road is rough (ISO 8608 section)")
    if road.get("grade"):
        out.append(f"the road has a grade of {100 * float(road['grade']):.1f} %")
    return out


def _moving_mean(t, v, window: float) -> np.ndarray:
    """Mean of ``v`` over the last ``window`` seconds at each sample, samples before the
    start counting as zero (a start transient of a few samples does not count as braking)."""
    t, v = np.asarray(t, float), np.asarray(v, float)
    if t.size < 2:
        return v
    n = max(1, int(round(window / float(np.median(np.diff(t))))))
    c = np.concatenate([[0.0], np.cumsum(v)])
    k = np.arange(1, v.size + 1)
    lo = np.maximum(k - n, 0)
    return (c[k] - c[lo]) / n


def _steering_reasons(result) -> list[str]:
    ch = result.channels
    out = []
    for name in ("steer_command", "steer"):
        if name in ch:
            peak = float(np.max(np.abs(ch[name])))
            if peak > STRAIGHT_STEER:
                out.append(f"the car steers (|{name}| up to {math.degrees(peak):.1f} deg, "
                           f"over {math.degrees(STRAIGHT_STEER):.1f})")
            break
    if "yaw" in ch:
        dpsi = float(np.max(np.abs(np.asarray(ch["yaw"]) - ch["yaw"][0])))
        if dpsi > STRAIGHT_HEADING:
            out.append(f"its heading changes by {math.degrees(dpsi):.1f} deg")
    if "ax" in ch:
        ax = float(np.max(np.abs(_moving_mean(ch["time"], ch["ax"], AX_WINDOW))))
        if ax > STEADY_AX:
            out.append(f"it brakes or accelerates (|ax| up to {ax:.1f} m/s^2 over "
                       f"{AX_WINDOW:g} s, over {STEADY_AX:.1f})")
    return out


def applicability(result) -> dict[str, str | None]:
    """For each analytic ghost (``planar``, ``ride``): None if it applies to ``result``,
    else why not (one sentence)."""
    road, steer = _road_reasons(result.meta or {}), _steering_reasons(result)
    planar = ("the planar model has no road (no heave, pitch or wheel travel from it), and "
              + "; ".join(road)
              if road else None)
    if steer:
        ride = ("the 7-DOF ride model has no steering, yaw or longitudinal load transfer, "
                "and " + "; ".join(steer))
    elif not road:
        ride = "the road is flat: the ride model's only input is the road under the wheels"
    else:
        ride = None
    return {"planar": planar, "ride": ride}


def model_ghost(result, name: str) -> tuple[dict, str]:
    """(ghost arrays, label) of analytic model ``name`` (MODELS) for ``result``; raises
    GhostNotApplicable naming why, and which model would apply."""
    if name not in MODELS:
        raise ValueError(f"--ghost {name!r}: one of {', '.join(MODELS)}, or a CSV file with "
                         "columns time, x, y, yaw")
    why = applicability(result)
    if name == "auto":
        ok = [m for m in ("ride", "planar") if why[m] is None]
        if not ok:
            raise GhostNotApplicable("--ghost auto: no analytic model applies to this run: "
                                     + "; ".join(f"{m}: {r}" for m, r in why.items()))
        name = ok[0]
    if why[name] is not None:
        other = [m for m in ("planar", "ride") if m != name and why[m] is None]
        hint = f"; --ghost {other[0]} applies here" if other else ""
        raise GhostNotApplicable(f"--ghost {name}: {why[name]}{hint}")
    if name == "planar":
        return planar_ghost(result, check=False), "planar model"
    return ride_ghost(result, check=False), "ride model (7-DOF)"


def _check(result, name: str) -> None:
    why = applicability(result)[name]
    if why is not None:
        raise GhostNotApplicable(f"{name} ghost: {why}")


# ---- the models -------------------------------------------------------------------------
def planar_ghost(result, dt: float = 1e-3, check: bool = True, **planar_kw) -> dict:
    """The analytic planar model's path for ``result``'s recorded steer and speed.

    The planar model (vehicle.analytic.PlanarModel, prescribed-speed mode) in its
    :data:`PLANAR_CONFIGURATION` configuration (``planar_kw`` override its options) is built
    from the result's vehicle parameters, driven by its ``steer`` (bicycle road-wheel angle)
    and ``vx`` channels, and its path is placed at the result's initial x, y, yaw. Its
    front wheels are drawn at the steer angle, its body at the model's roll angle (when the
    model has a roll degree of freedom). ``check``: refuse a run it does not apply to.
    """
    from vehicle.analytic import PlanarModel
    from vehicle.analytic.planar import CONFIGURATIONS
    from vehicle.params import from_dict

    if check:
        _check(result, "planar")
    planar_kw = dict(CONFIGURATIONS[PLANAR_CONFIGURATION], **planar_kw)
    t = np.asarray(result["time"], float)
    t0 = float(t[0])
    steer, vx = np.asarray(result["steer"], float), np.asarray(result["vx"], float)
    model = PlanarModel(from_dict(result.meta["vehicle"]), **planar_kw)
    out_dt = float(np.median(np.diff(t))) if t.size > 1 else dt
    every = max(1, int(round(out_dt / dt)))
    res = model.simulate(float(t[-1] - t0), dt,
                         steer=lambda s: np.interp(np.asarray(s) + t0, t, steer),
                         speed=lambda s: np.interp(np.asarray(s) + t0, t, vx),
                         output_every=every)
    g = ghost_arrays(res)
    x0, y0, psi0 = float(result["x"][0]), float(result["y"][0]), float(result["yaw"][0])
    c, s = math.cos(psi0), math.sin(psi0)
    time = g["time"] + t0
    out = {"time": time, "x": x0 + c * g["x"] - s * g["y"],
           "y": y0 + s * g["x"] + c * g["y"], "yaw": psi0 + g["yaw"]}
    delta = np.interp(time, t, steer)
    out["steer_fl"] = out["steer_fr"] = delta
    chans = {"time": time}
    for k, v in res.channels.items():
        v = np.asarray(v)
        if k != "time" and v.ndim == 2 and v.shape[1] == time.size:
            chans[k] = v[0]
    out["channels"] = chans
    if "roll" in chans and np.any(chans["roll"]):
        out["roll"] = np.asarray(chans["roll"], float)      # the model's body roll, posed
    return out


def ride_ghost(result, dt: float = 1e-3, check: bool = True) -> dict:
    """The 7-DOF ride model's motion for ``result``: heave, pitch, roll and the four wheel
    travels over the result's road, the model's sprung CG moving along the result's recorded
    x (vehicle.analytic.ride.RideModel with gravity, unsprung_inertia and lateral, the
    options that match the MuJoCo car). Heading held at the initial yaw; y = initial y plus
    the model's sway. ``check``: refuse a run it does not apply to."""
    from vehicle.analytic.ride import RideModel
    from vehicle.params import from_dict
    from vehicle.render.scene import road_from_meta
    from vehicle.tyres import make_tyre

    if check:
        _check(result, "ride")
    params = from_dict(result.meta["vehicle"])
    model = RideModel(params, make_tyre(params), gravity=True, unsprung_inertia=True,
                      lateral=True)
    t = np.asarray(result["time"], float)
    t0 = float(t[0])
    x = np.asarray(result["x"], float)
    speed = float(np.mean(result["vx"])) if "vx" in result.channels else float(
        np.mean(result["speed"]))
    duration = float(t[-1] - t0)
    res = model.simulate(road_from_meta(result.meta), speed, duration, dt,
                         x_path=lambda s: np.interp(np.asarray(s) + t0, t, x))
    ch = res.channels
    time = np.asarray(ch["time"], float) + t0
    y0, psi0 = float(result["y"][0]), float(result["yaw"][0])
    out = {"time": time, "x": np.asarray(ch["x"], float),
           "y": y0 + np.asarray(ch.get("y", np.zeros_like(time)), float),
           "yaw": np.full_like(time, psi0),
           "z": params.cg_height + np.asarray(ch["heave"], float),
           "pitch": np.asarray(ch["pitch"], float), "roll": np.asarray(ch["roll"], float)}
    for c in CORNERS:
        out[f"travel_{c}"] = np.asarray(ch[f"travel_{c}"], float)
    out["channels"] = dict(ch, time=time)
    return out


# ---- drawn shape ------------------------------------------------------------------------------
def ghost_parts(body_parts, wheel_radius: float, wheel_width: float, name: str = "ghost"):
    """(body parts, wheel parts) of the ghost from the car's own body ``body_parts``
    (render.parts.Part meshes in the chassis frame): see the module docstring. Wheel parts
    are in a wheel's own frame (spin axis y)."""
    from vehicle.render import parts as P

    body = []
    for k, p in enumerate(body_parts):
        if p.type == "box":
            v, f = P.box_mesh(p.size)
            v = P.rotate(v, p.quat) + np.asarray(p.pos, float)
        elif p.type == "mesh":
            v, f = P.rotate(p.vertices, p.quat) + np.asarray(p.pos, float), p.faces
        else:
            continue
        vi = P.inflate(v, GHOST_MARGIN)
        body.append(P.Part(f"{name}_body_{k}", "mesh", vertices=vi, faces=f,
                           rgba=GHOST_FILL, group=TRANSLUCENT_GROUP))
        ev, ef = P.edge_mesh(vi, P.feature_edges(vi, f), GHOST_EDGE_WIDTH)
        if len(ef):
            body.append(P.Part(f"{name}_edges_{k}", "mesh", vertices=ev, faces=ef,
                               rgba=GHOST_EDGE))
    r, w = wheel_radius + GHOST_MARGIN, wheel_width / 2 + GHOST_MARGIN
    hoop_v, hoop_f = P.ring_mesh(r, r - 0.6 * GHOST_MARGIN - 0.05, w)
    rim_v, rim_f = P.merge([P.ring_mesh(r + 0.5 * GHOST_EDGE_WIDTH,
                                        r - 0.5 * GHOST_EDGE_WIDTH, 0.5 * GHOST_EDGE_WIDTH,
                                        y=s * w) for s in (-1, 1)])
    wheel = [P.Part(f"{name}_tyre", "mesh", vertices=hoop_v, faces=hoop_f, rgba=GHOST_FILL,
                    group=TRANSLUCENT_GROUP),
             P.Part(f"{name}_rim", "mesh", vertices=rim_v, faces=rim_f, rgba=GHOST_EDGE)]
    return body, wheel
