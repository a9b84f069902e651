"""The model a video is drawn from: the result's own scene, rebuilt, plus things to see.

:func:`build_render_model` rebuilds the scene of a saved result with the project's builder
in its visual variant (vehicle.build, ``visual=True``, from the vehicle parameters and road
in ``result.meta``: the physics car's bodies and joints in the same order plus its drawn
shell and wheels), so the stored ``qpos`` fit it exactly, and adds, before compiling,
drawn-only geoms (group 2, no contacts, no degrees of freedom, so the replayed states are
unchanged):

* lane markings on the floor (:data:`LANES`: ego lane centred on y = 0, 3.5 m wide, a dashed
  line to the left lane and solid edges), following the road grade;
* traffic cones at given (x, y) (:func:`add_cones`), standing on the road surface;
* a translucent *ghost* car (:func:`add_ghost`): a mocap body with the car's shell, cabin and
  wheels, posed per frame from another trajectory (x, y, yaw), e.g. the analytic planar
  model's;
* a wheel marker whose spin can be seen: the corner template's spoke (a bar through the hub,
  symmetric under half a turn, so it aliases at 90 km/h and 30 frames/s) becomes a single
  radial bar, symmetric only under a full turn.

Drawing cost on a CPU rasteriser (Mesa llvmpipe): multisampling is what matters (4 samples,
MuJoCo's default, costs a factor of about 3.5 at 640x480), so it is off unless
``antialias=True``; the floor plane is drawn as a 1 m grid of quads instead of its 0.1 m
physics value; the fine road heightfield stays hidden (group 4) and the coarse copy that the
builder made for drawing (group 2) is shown; no shadows. The floor is drawn 400 m wide and
200 m longer at both ends, so that trackside cameras stand on it and see no edge behind.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vehicle import names
from vehicle.conventions import CORNERS

#: Lane lines as (y [m], dashed): right edge, the dashed line to the left lane, left edge.
LANES: tuple[tuple[float, bool], ...] = ((-1.75, False), (1.75, True), (5.25, False))
LINE_WIDTH = 0.12      # m
DASH, GAP = 3.0, 6.0   # m, dashed line: 3 m paint, 6 m gap
CONE_HEIGHT, CONE_BASE = 0.5, 0.17   # m (base radius)
GHOST_RGBA = (1.0, 0.55, 0.1, 0.35)
GHOST_BODY = "ghost"
FLOOR_HALF_WIDTH = 200.0   # m
FLOOR_MARGIN = 200.0       # m added to both ends of the drawn floor
FLOOR_QUAD = 10.0          # m, drawn quad size: vertex work on llvmpipe grows with the count
CONE_RGBA = (1.0, 0.35, 0.0, 1.0)


@dataclass
class RenderModel:
    """A compiled model to draw one result, with the ids the renderer needs."""

    model: object                 # mujoco.MjModel
    params: object                # vehicle.params.VehicleParams
    road: object                  # vehicle.road.Road
    car: str                      # prefix of the car's names
    chassis: int                  # body id
    wheels: dict[str, int]        # corner -> wheel body id
    car_geoms: np.ndarray         # drawn geoms of the car's body shell (segmentation tests)
    ghost_mocap: int = -1         # mocap index of the ghost, -1 without one
    ghost_geoms: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    cone_geoms: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    spec: object = None           # the mujoco.MjSpec it was compiled from


def road_from_meta(meta: dict):
    """The vehicle.road.Road of a result's metadata (JSON null = an unbounded band)."""
    from vehicle.road import Feature, Road

    rd = dict(meta.get("road") or {})
    if rd.get("roughness"):
        from vehicle.roughness import from_dict as roughness_from_dict

        rd["roughness"] = roughness_from_dict(rd["roughness"], "result road.roughness")
    else:
        rd.pop("roughness", None)
    feats = []
    for f in rd.pop("features", []) or []:
        f = dict(f)
        for k, inf in (("y_min", -math.inf), ("y_max", math.inf)):
            if f.get(k) is None:
                f[k] = inf
        feats.append(Feature(**f))
    return Road(features=tuple(feats), **rd)


def _ground(road, x: float, y: float) -> float:
    return float(np.asarray(road.height(np.array([x]), np.array([y]))).ravel()[0])


def add_lanes(spec, road, lanes=LANES, x_range: tuple[float, float] | None = None) -> None:
    """Paint lane lines (thin boxes just above the floor plane) along the road."""
    import mujoco

    floor = spec.geom(names.FLOOR)
    fx, half = float(floor.pos[0]), float(floor.size[0])
    x0, x1 = x_range or (fx - half, fx + half)
    theta = math.atan(road.grade)
    c = math.cos(theta)
    spec.add_material(name="render_lane", rgba=[0.93, 0.93, 0.9, 1], specular=0.1,
                      reflectance=0)
    quat = [math.cos(-theta / 2), 0.0, math.sin(-theta / 2), 0.0]

    def strip(name, xa, xb, y):
        xm = 0.5 * (xa + xb)
        spec.worldbody.add_geom(
            name=name, type=mujoco.mjtGeom.mjGEOM_BOX, material="render_lane", contype=0,
            conaffinity=0, group=2, size=[0.5 * (xb - xa) / c, LINE_WIDTH / 2, 0.002],
            pos=[xm, y, road.grade * xm + 0.002 / c], quat=quat)

    for i, (y, dashed) in enumerate(lanes):
        if not dashed:
            strip(f"render_lane_{i}", x0, x1, y)
            continue
        xs = np.arange(x0, x1 - DASH, DASH + GAP)
        for j, xa in enumerate(xs):
            strip(f"render_lane_{i}_{j}", xa, xa + DASH, y)


def _cone_mesh(r0: float, r1: float, z0: float, z1: float, n: int = 16) -> list[float]:
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = lambda r, z: np.column_stack([r * np.cos(a), r * np.sin(a), np.full(n, z)])
    return np.vstack([ring(r0, z0), ring(r1, z1)]).ravel().tolist()


def add_cones(spec, cones, road) -> list[str]:
    """Add a traffic cone (orange, white band, dark base) at each (x, y), on the road surface.

    Drawn only (no contact): a visual marker of the manoeuvre. Returns the geom names.
    """
    import mujoco

    cones = [tuple(map(float, c[:2])) for c in (cones or [])]
    if not cones:
        return []
    h, rb = CONE_HEIGHT, CONE_BASE
    for name, verts in (("render_cone_lower", _cone_mesh(rb, rb * 0.62, 0.02, 0.26)),
                        ("render_cone_band", _cone_mesh(rb * 0.62 + 0.004, rb * 0.42 + 0.004,
                                                        0.26, 0.36)),
                        ("render_cone_upper", _cone_mesh(rb * 0.42, rb * 0.15, 0.36, h))):
        spec.add_mesh(name=name, uservert=verts)
    mesh, box = mujoco.mjtGeom.mjGEOM_MESH, mujoco.mjtGeom.mjGEOM_BOX
    out = []
    for k, (x, y) in enumerate(cones):
        z = _ground(road, x, y)
        body = spec.worldbody.add_body(name=f"render_cone_{k}", pos=[x, y, z])
        common = dict(contype=0, conaffinity=0, group=2)
        body.add_geom(name=f"render_cone_{k}_base", type=box, size=[rb + 0.03] * 2 + [0.01],
                      pos=[0, 0, 0.01], rgba=[0.12, 0.12, 0.12, 1], **common)
        for part, rgba in (("lower", CONE_RGBA), ("band", (0.95, 0.95, 0.95, 1)),
                           ("upper", CONE_RGBA)):
            body.add_geom(name=f"render_cone_{k}_{part}", type=mesh,
                          meshname=f"render_cone_{part}", rgba=list(rgba), **common)
        out += [f"render_cone_{k}_{p}" for p in ("base", "lower", "band", "upper")]
    return out


def add_ghost(spec, car: str, rgba=GHOST_RGBA) -> None:
    """A translucent copy of the car's drawn shape on a mocap body (no physics, no qpos).

    The body origin is the car's sprung CG; the renderer sets its pose from the ghost
    trajectory at ride height. Wheels sit at their design positions and do not spin.
    """
    import mujoco

    ghost = spec.worldbody.add_body(name=GHOST_BODY, mocap=True, pos=[0, 0, 1])
    common = dict(contype=0, conaffinity=0, group=2, rgba=list(rgba))
    for part in (names.SHELL, names.CABIN):
        g = spec.geom(names.full(car, part))
        ghost.add_geom(name=f"{GHOST_BODY}_{part}", type=mujoco.mjtGeom.mjGEOM_BOX,
                       size=list(g.size), pos=list(g.pos), **common)
    for corner in CORNERS:
        site = spec.site(names.full(car, names.CORNER_SITE.format(corner=corner)))
        tyre = spec.geom(names.full(car, corner, names.TYRE_GEOM))
        ghost.add_geom(name=f"{GHOST_BODY}_{corner}_tyre", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                       size=list(tyre.size), pos=list(site.pos), quat=list(tyre.quat), **common)


def _radial_spokes(spec, car: str, tyre) -> None:
    r0 = tyre.unloaded_radius
    for corner in CORNERS:
        spoke = spec.geom(names.full(car, corner, names.SPOKE_GEOM))
        if spoke is None:
            continue
        w = float(spoke.size[1])
        spoke.size = [0.31 * r0, w, 0.07 * r0]
        spoke.pos = [0.31 * r0, 0, 0]
        spoke.rgba = [0.95, 0.15, 0.05, 1]


def build_render_model(result, *, cones=None, ghost: bool = False, lanes=LANES,
                       antialias: bool = False, max_width: int = 1280,
                       max_height: int = 720) -> RenderModel:
    """Rebuild ``result``'s scene (one car) with the drawn extras; see the module docstring."""
    import mujoco

    from vehicle.build import CarSpec, build_scene, compile_scene
    from vehicle.params import from_dict
    from vehicle.tyres import make_tyre

    meta = result.meta
    if "vehicle" not in meta:
        raise ValueError("the result's metadata has no vehicle parameters: cannot rebuild "
                         "its model (was it saved by vehicle.results.Result.save?)")
    params = from_dict(meta["vehicle"])
    road = road_from_meta(meta)
    tyre = make_tyre(params)
    car = meta.get("car_name", "car")
    spec, _ = build_scene([CarSpec(params, tyre, car)], road,
                          timestep=float(meta.get("timestep", 0.001)), visual=True)
    spec.visual.global_.offwidth = int(max_width)    # the buffer is cleared whole every
    spec.visual.global_.offheight = int(max_height)  # frame: no bigger than the picture
    spec.visual.quality.offsamples = 4 if antialias else 0
    if lanes:
        add_lanes(spec, road, lanes)
    floor = spec.geom(names.FLOOR)
    # drawn only: wide enough for a trackside camera to stand on it (the physics floor is
    # +-20 m), in quads of FLOOR_QUAD (the physics value, 0.1 m, gives 200 x 200 quads, the
    # most MuJoCo draws, and costs ~15 ms a frame)
    floor.size = [float(floor.size[0]) + FLOOR_MARGIN,
                  max(float(floor.size[1]), FLOOR_HALF_WIDTH), FLOOR_QUAD]
    _radial_spokes(spec, car, tyre)
    cone_names = add_cones(spec, cones, road)
    if ghost:
        add_ghost(spec, car)
    m = compile_scene(spec)

    def gid(n):
        return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n)

    def bid(n):
        i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n)
        if i < 0:
            raise KeyError(f"no body {n!r} in the render model")
        return i

    rm = RenderModel(
        model=m, params=params, road=road, car=car,
        chassis=bid(names.full(car, names.CHASSIS)),
        wheels={c: bid(names.full(car, c, names.WHEEL)) for c in CORNERS},
        car_geoms=np.array([gid(names.full(car, names.SHELL))]), spec=spec,
        cone_geoms=np.array([gid(n) for n in cone_names], int))
    if ghost:
        b = bid(GHOST_BODY)
        rm.ghost_mocap = int(m.body_mocapid[b])
        rm.ghost_geoms = np.array([gid(f"{GHOST_BODY}_shell")])
    return rm
