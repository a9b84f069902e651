"""The model a video is drawn from: the result's own scene, rebuilt, dressed to be seen.

:func:`build_render_model` rebuilds the scene of a saved result with the project's builder
(vehicle.build, from the vehicle parameters and road in ``result.meta``; its visual variant
where the builder makes one), so the stored ``qpos`` fit it exactly, and adds, before
compiling, drawn-only parts (render.parts: no contacts, no mass, no degrees of freedom, so
the replayed states are unchanged and the physics model never carries them):

* the car (:func:`dress_car`): render.carbody's body -- made from the vehicle's dimensions,
  or the user's mesh -- on the chassis, and tyre, rim and spokes on each wheel body, in
  place of the builder's shell, cabin and wheel cylinders;
* the road (:func:`dress_road`, render.roadpaint): verge, asphalt, lane lines following the
  surface, hump paint, and a low sun;
* traffic cones at given (x, y) (:func:`cone_parts`), standing on the road surface;
* a ground shadow under the body and a contact patch under each wheel
  (:func:`add_ground_shadows`), posed per frame by the renderer; real shadows on request
  (:func:`add_shadow_light`);
* a ghost car (:func:`add_ghost`, render.ghost): mocap bodies for its body and wheels,
  posed per frame from another model's trajectory.

Drawing cost on a CPU rasteriser (Mesa llvmpipe): multisampling is what matters most (4
samples, MuJoCo's default, cost a factor of about 3.5 at 640x480), so it is off unless
``antialias=True``; the fine road heightfield stays hidden (group 4) and the builder's
coarse copy (group 2) is drawn; every marking is one mesh (one draw call); the drawn floor
plane is hidden and the ground drawn once as boxes; far road chunks are culled per frame
(render.video.View.cull); no shadow map unless asked. The ground reaches 200 m to either
side and 200 m beyond both ends of the road, so that trackside cameras stand on it.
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
    ghost_mocap: int = -1         # mocap index of the ghost's body, -1 without one
    ghost_wheel_mocaps: dict = field(default_factory=dict)   # corner -> mocap index
    shadow_mocap: int = -1        # the car's ground shadow (mocap index)
    patch_mocaps: dict = field(default_factory=dict)   # corner -> its contact patch's
    ghost_geoms: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    ghost_body_geoms: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # opaque
    corner_pos: dict = field(default_factory=dict)   # corner -> design wheel centre, chassis
    wheel_geoms: dict = field(default_factory=dict)  # corner -> drawn geom ids of its wheel
    body_geoms: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # body shell
    cullable: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # (geom, x0, x1)
    wheel_radius: float = 0.3     # m, unloaded tyre radius
    wheel_width: float = 0.2      # m
    cone_geoms: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    physics: object = None        # what keeps the model alive (PyMJCF Physics, or the spec)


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


def dress_road(scene, road, lanes, x0: float, x1: float, half_width: float) -> dict:
    """Asphalt, verge, lane lines, hump paint and the sun (render.roadpaint): the ground
    from x0 to x1 and out to +-half_width (the drawn floor plane is hidden, group 3), the
    markings over the physics floor's extent. Returns the x range of each lane-line chunk
    (name -> (x0, x1)), for distance culling."""
    from vehicle.render import parts as P
    from vehicle.render import roadpaint as R

    P.add_speckle_material(scene, "render_asphalt", R.ASPHALT, R.ASPHALT_SPECKLE, 0.3, 0.5)
    P.add_speckle_material(scene, "render_verge", R.VERGE, R.VERGE_SPECKLE, 0.4, 0.25)
    P.set_material_rgba(scene, "hump", R.HUMP_RED)
    tiles = R.rough_tiles(road)
    for k in range(len(road.features), len(tiles) + len(road.features)):
        # the rough section's drawn tiles are road, not humps
        tile = _find(scene, "geom", names.ROAD_PATCH_VISUAL.format(index=k))
        if tile is not None:
            P.set_geom_material(scene, names.ROAD_PATCH_VISUAL.format(index=k),
                                "render_asphalt")
    for k, f in enumerate(road.features):
        # a tinted hump is drawn by its tint (render.roadpaint): its heightfield copy hidden
        copy = _find(scene, "geom", names.ROAD_PATCH_VISUAL.format(index=k))
        if copy is not None and R.tinted(f, 0.5 * road.width):
            copy.group = 3
    floor = _find(scene, "geom", names.FLOOR)
    if floor is not None:
        floor.group = 3
    parts = R.ground_parts(road, lanes or LANES, x0 - FLOOR_MARGIN, x1 + FLOOR_MARGIN,
                           half_width, tiles)
    if lanes:
        parts += R.lane_parts(road, lanes, x0, x1, tiles)
    parts += R.hump_tint_parts(road) + R.hump_paint_parts(road)
    P.add_parts(scene, None, parts)
    P.set_lights(scene, "sun", R.sun_direction(), diffuse=0.8, ambient=0.0,
                 head_ambient=0.28, head_diffuse=0.38, fill_direction=R.fill_direction(),
                 fill=R.FILL)
    return {p.name: (float(p.vertices[:, 0].min()), float(p.vertices[:, 0].max()))
            for p in parts if p.name.startswith("render_lanes_")}


def frustum_mesh(r0: float, r1: float, z0: float, z1: float, n: int = 16):
    """A closed cone frustum about the z axis (vertices, faces wound outwards)."""
    from vehicle.render.parts import orient_consistently, quads_to_triangles

    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = lambda r, z: np.column_stack([r * np.cos(a), r * np.sin(a), np.full(n, z)])
    v = np.vstack([ring(r0, z0), ring(r1, z1), [[0, 0, z0], [0, 0, z1]]])
    side = quads_to_triangles([(i, (i + 1) % n, n + (i + 1) % n, n + i) for i in range(n)])
    caps = [(2 * n, (i + 1) % n, i) for i in range(n)] + [(2 * n + 1, n + i, n + (i + 1) % n)
                                                          for i in range(n)]
    return v, orient_consistently(v, np.vstack([side, np.array(caps)]))


def cone_parts(cones, road) -> list:
    """Traffic cones (orange, a white band, a dark square base) at each (x, y), standing on
    the road surface: all cones as three meshes in the world frame (three draw calls for a
    whole ISO 3888 course)."""
    from vehicle.render.parts import Part, box_mesh, merge

    cones = [tuple(map(float, c[:2])) for c in (cones or [])]
    if not cones:
        return []
    h, rb = CONE_HEIGHT, CONE_BASE
    pieces = {"orange": [], "white": [], "base": []}
    for x, y in cones:
        at = np.array([x, y, _ground(road, x, y)])
        for key, (r0, r1, z0, z1) in (("orange", (rb, rb * 0.62, 0.02, 0.26)),
                                      ("white", (rb * 0.62, rb * 0.42, 0.26, 0.36)),
                                      ("orange", (rb * 0.42, rb * 0.15, 0.36, h))):
            v, f = frustum_mesh(r0 + (0.004 if key == "white" else 0.0),
                                r1 + (0.004 if key == "white" else 0.0), z0, z1)
            pieces[key].append((v + at, f))
        v, f = box_mesh((rb + 0.03, rb + 0.03, 0.01))
        pieces["base"].append((v + at + [0.0, 0.0, 0.01], f))
    colours = {"orange": CONE_RGBA, "white": (0.95, 0.95, 0.95, 1.0),
               "base": (0.12, 0.12, 0.12, 1.0)}
    out = []
    for key, meshes in pieces.items():
        v, f = merge(meshes)
        out.append(Part(f"render_cones_{key}", "mesh", vertices=v, faces=f, rgba=colours[key]))
    return out


#: the builder's own drawn parts of a car, replaced by render.carbody's
_BUILDER_BODY = ("shell", "cabin")
_BUILDER_WHEEL = ("tyre", "rim", "spoke")


def _find(scene, kind: str, name: str):
    from vehicle.render.parts import _is_spec

    if _is_spec(scene):
        return getattr(scene, kind)(name)
    return scene.find(kind, name)


def _remove(scene, element) -> None:
    from vehicle.render.parts import _is_spec

    if element is None:
        return
    if _is_spec(scene):
        scene.delete(element)
    else:
        element.remove()


def design_wheel_centres_of(params, tyre) -> dict[str, np.ndarray]:
    """Design wheel centres (chassis frame) from the vehicle parameters (vehicle.derived):
    x at the axle, y at half the track, z at the loaded wheel-centre height."""
    from vehicle.conventions import CORNER_AXLE, CORNER_SIDE
    from vehicle.derived import derive

    d = derive(params, tyre)
    out = {}
    for i, c in enumerate(CORNERS):
        ax, ad = params.axles[CORNER_AXLE[i]], (d.front, d.rear)[CORNER_AXLE[i]]
        out[c] = np.array([ax.x, CORNER_SIDE[i] * ax.track / 2,
                           ad.wheel_centre_height - params.cg_height])
    return out


def car_shape(params, tyre):
    """render.carbody.CarShape of the car."""
    from vehicle.render.carbody import CarShape

    return CarShape.of(params, design_wheel_centres_of(params, tyre), tyre.unloaded_radius,
                       getattr(tyre, "width", 0.2))


def car_body_parts(params, tyre, car: str) -> list:
    """The car's drawn body (render.carbody: the user's mesh named by geometry.body_mesh, or
    the body made from the dimensions) as Parts in the chassis frame."""
    from vehicle.render import carbody

    shape = car_shape(params, tyre)
    mesh = params.raw["geometry"].get("body_mesh", "")
    if mesh:
        return carbody.user_body_parts(mesh, shape, f"{car}_body")
    return carbody.body_parts(shape, f"{car}_body")


def dress_car(scene, car: str, params, tyre, body_parts) -> None:
    """Replace the builder's drawn shell, cabin and wheels by render.carbody's body (on the
    chassis) and wheels (on each wheel body, so they spin and steer with it)."""
    from vehicle.render.carbody import wheel_parts
    from vehicle.render.parts import add_parts

    for part in _BUILDER_BODY:
        _remove(scene, _find(scene, "geom", names.full(car, part)))
    add_parts(scene, _find(scene, "body", names.full(car, names.CHASSIS)), body_parts)
    radius, width = tyre.unloaded_radius, getattr(tyre, "width", 0.2)
    for c in CORNERS:
        for part in _BUILDER_WHEEL:
            _remove(scene, _find(scene, "geom", names.full(car, c, part)))
        add_parts(scene, _find(scene, "body", names.full(car, c, names.WHEEL)),
                  wheel_parts(radius, width, f"{car}_{c}_wheel"))


SHADOW_RGBA = (0.02, 0.02, 0.03, 0.38)
PATCH_RGBA = (0.0, 0.0, 0.0, 0.6)
PATCH_LENGTH = 0.28      # m, a tyre's drawn contact patch (the tyre leaves it when it lifts)
SHADOW_LIFT = 0.006      # m above the road (over the paint)


def add_ground_shadows(scene, car: str, shape) -> None:
    """Cheap shadows that the renderer poses per frame on the road (render.video.View):
    a soft dark footprint under the body and a dark contact patch under each wheel, where
    the tyre meets the road -- a wheel that lifts leaves its patch, so lift is seen. Both
    translucent (render.ghost.TRANSLUCENT_GROUP: not in the segmentation pass)."""
    from vehicle.render.ghost import TRANSLUCENT_GROUP
    from vehicle.render.parts import Part, add_body, add_parts

    half_l, half_w = 0.5 * shape.length - 0.15, 0.5 * shape.width - 0.05
    v, f = disc_mesh(1.05 * half_l, 1.15 * half_w, 16)
    add_parts(scene, add_body(scene, None, f"{car}_shadow", (0, 0, -1), True),
              [Part(f"{car}_shadow_geom", "mesh", vertices=v, faces=f, rgba=SHADOW_RGBA,
                    group=TRANSLUCENT_GROUP)])
    v, f = disc_mesh(0.5 * PATCH_LENGTH, 0.5 * shape.tyre_width + 0.01, 10)
    for c in CORNERS:
        add_parts(scene, add_body(scene, None, f"{car}_{c}_patch", (0, 0, -1), True),
                  [Part(f"{car}_{c}_patch_geom", "mesh", vertices=v, faces=f, rgba=PATCH_RGBA,
                        group=TRANSLUCENT_GROUP)])


def disc_mesh(rx: float, ry: float, n: int, thickness: float = 0.002):
    """A flat elliptic disc (a closed prism of ``n`` sides), semi-axes rx, ry, on z = 0."""
    from vehicle.render.parts import quads_to_triangles

    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = np.column_stack([rx * np.cos(a), ry * np.sin(a)])
    v = np.vstack([np.column_stack([ring, np.full(n, z)]) for z in (0.0, -thickness)]
                  + [[[0, 0, 0], [0, 0, -thickness]]])
    top = [(2 * n, i, (i + 1) % n) for i in range(n)]
    bot = [(2 * n + 1, n + (i + 1) % n, n + i) for i in range(n)]
    side = quads_to_triangles([(i, n + i, n + (i + 1) % n, (i + 1) % n) for i in range(n)])
    return v, np.vstack([np.array(top), np.array(bot), side])


def add_shadow_light(scene, car: str) -> None:
    """Real shadows (``shadows=True``): the sun moves with the car (a directional light on
    the chassis tracking its centre of mass, so the shadow map covers it wherever it is) and
    casts shadows; costs about 2.5x the frame time on a CPU renderer."""
    from vehicle.render import roadpaint as R
    from vehicle.render.parts import _is_spec

    d = R.sun_direction()
    pos = [-30.0 * c for c in d]
    if _is_spec(scene):
        import mujoco

        chassis = scene.body(names.full(car, names.CHASSIS))
        chassis.add_light(name=f"{car}_sun", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
                          type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, castshadow=True,
                          pos=pos, dir=list(d), diffuse=list(scene.light("sun").diffuse))
        scene.light("sun").diffuse = [0.0, 0.0, 0.0]
        scene.visual.quality.shadowsize = 2048
    else:
        chassis = scene.find("body", names.full(car, names.CHASSIS))
        sun = scene.find("light", "sun")
        chassis.add("light", name=f"{car}_sun", mode="trackcom", directional=True,
                    castshadow=True, pos=pos, dir=list(d), diffuse=list(sun.diffuse))
        sun.diffuse = [0.0, 0.0, 0.0]
        scene.visual.quality.shadowsize = 2048


def add_ghost(scene, car: str, body_parts, wheel_radius: float, wheel_width: float
              ) -> dict[str, list[str]]:
    """The ghost car (render.ghost.ghost_parts): a mocap body for its body, posed per frame
    at the ghost's sprung CG, and one mocap body per wheel, posed at the ghost's wheel
    centres (no physics, no qpos). Returns the geom names per mocap body name."""
    from vehicle.render.ghost import ghost_parts
    from vehicle.render.parts import add_body, add_parts

    body, wheel = ghost_parts(body_parts, wheel_radius, wheel_width, GHOST_BODY)
    out = {GHOST_BODY: add_parts(scene, add_body(scene, None, GHOST_BODY, (0, 0, 1), True),
                                 body)}
    for corner in CORNERS:
        name = f"{GHOST_BODY}_{corner}"
        out[name] = add_parts(scene, add_body(scene, None, name, (0, 0, 1), True),
                              [p.with_(name=f"{name}_{p.name.split('_', 1)[1]}")
                               for p in wheel])
    return out


def design_wheel_centres(m, chassis: int, wheels: dict) -> dict[str, np.ndarray]:
    """Wheel-centre positions (chassis frame) of the car at its design pose (qpos0: every
    joint at zero travel, any corner type)."""
    import mujoco

    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    R = d.xmat[chassis].reshape(3, 3)
    return {c: R.T @ (d.xpos[b] - d.xpos[chassis]) for c, b in wheels.items()}


def _visual_scene(build_scene, car, road, meta):
    """The builder's scene of one car and the road, its visual variant where the builder
    makes one (vehicle.build: MjSpec with ``visual=True``; PyMJCF scenes are drawn as
    built), at the result's timestep."""
    import inspect

    kw = {}
    sig = inspect.signature(build_scene).parameters
    if "visual" in sig:
        kw["visual"] = True
    if "timestep" in sig:
        kw["timestep"] = float(meta.get("timestep", 0.001))
    scene, _ = build_scene([car], road, **kw)
    return scene


def _visual_global(scene):
    from vehicle.render.parts import _is_spec

    return scene.visual.global_ if _is_spec(scene) else scene.visual.get_children("global")


def _compile(scene):
    """(MjModel, what keeps it alive) of a scene being built."""
    from vehicle.render.parts import _is_spec

    if _is_spec(scene):
        return scene.compile(), scene
    from vehicle.build import compile_scene

    physics = compile_scene(scene)
    return physics.model.ptr, physics


def _drawn_geoms_of(m, body: int) -> np.ndarray:
    """Drawn geoms (group 2) of ``body``'s tree (the car: chassis, uprights, wheels)."""
    root = m.body_rootid[body]
    return np.array([g for g in range(m.ngeom) if m.body_rootid[m.geom_bodyid[g]] == root
                     and m.geom_group[g] == 2], int)


def build_render_model(result, *, cones=None, ghost: bool = False, lanes=LANES,
                       antialias: bool = False, max_width: int = 1280,
                       max_height: int = 720, shadows: bool = False,
                       edit=None) -> RenderModel:
    """Rebuild ``result``'s scene (one car) with the drawn extras; see the module docstring.
    ``edit``: a function given the scene's ``mujoco.MjSpec`` before it is compiled (a caller's
    own cameras, say)."""
    import mujoco

    from vehicle.build import CarSpec, build_scene
    from vehicle.params import from_dict
    from vehicle.render.carbody import shell_parts
    from vehicle.render.parts import add_parts
    from vehicle.tyres import make_tyre

    meta = result.meta
    if "vehicle" not in meta:
        raise ValueError("the result's metadata has no vehicle parameters: cannot rebuild "
                         "its model (was it saved by vehicle.results.Result.save?)")
    params = from_dict(meta["vehicle"])
    road = road_from_meta(meta)
    tyre = make_tyre(params)
    car = meta.get("car_name", "car")
    scene = _visual_scene(build_scene, CarSpec(params, tyre, car), road, meta)
    glob = _visual_global(scene)
    glob.offwidth = int(max_width)       # the buffer is cleared whole every frame: no bigger
    glob.offheight = int(max_height)     # than the picture (a 1280x720 one costs ~30 %)
    scene.visual.quality.offsamples = 4 if antialias else 0
    floor = _find(scene, "geom", names.FLOOR)
    x0, x1 = float(floor.pos[0]) - float(floor.size[0]), float(floor.pos[0]) + float(
        floor.size[0])
    # drawn only: wide enough for a trackside camera to stand on it (the physics floor is
    # +-20 m); the drawn ground itself is render.roadpaint's (the plane is hidden)
    floor.size = [float(floor.size[0]) + FLOOR_MARGIN,
                  max(float(floor.size[1]), FLOOR_HALF_WIDTH), FLOOR_QUAD]
    chunks = dress_road(scene, road, lanes, x0, x1, float(floor.size[1]))
    body = car_body_parts(params, tyre, car)
    dress_car(scene, car, params, tyre, body)
    add_ground_shadows(scene, car, car_shape(params, tyre))
    if shadows:
        add_shadow_light(scene, car)
    cone_names = add_parts(scene, None, cone_parts(cones, road))
    ghost_names = {}
    if ghost:
        ghost_names = add_ghost(scene, car, shell_parts(body),
                                tyre.unloaded_radius, getattr(tyre, "width", 0.2))
    if edit is not None:
        edit(scene)
    m, keep = _compile(scene)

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
        car_geoms=_drawn_geoms_of(m, bid(names.full(car, names.CHASSIS))), physics=keep,
        cone_geoms=np.array([gid(n) for n in cone_names], int))
    rm.corner_pos = design_wheel_centres(m, rm.chassis, rm.wheels)
    cull = [(gid(n), a, b) for n, (a, b) in chunks.items()]
    for g in range(m.ngeom):      # the drawn road patches (humps, rough tiles)
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_HFIELD and m.geom_group[g] == 2:
            half = float(m.hfield_size[m.geom_dataid[g]][0])
            cull.append((g, float(m.geom_pos[g][0]) - half, float(m.geom_pos[g][0]) + half))
    rm.cullable = np.array(cull, float).reshape(-1, 3)
    rm.wheel_radius, rm.wheel_width = float(tyre.unloaded_radius), float(
        getattr(tyre, "width", 0.2))
    chassis_bodies = [b for b in (rm.chassis, mujoco.mj_name2id(
        m, mujoco.mjtObj.mjOBJ_BODY, names.full(car, names.CHASSIS_FRONT))) if b >= 0]
    rm.body_geoms = np.array([g for g in range(m.ngeom) if m.geom_bodyid[g] in chassis_bodies
                              and m.geom_group[g] == 2], int)
    for c in CORNERS:
        b = rm.wheels[c]
        rm.wheel_geoms[c] = np.array([g for g in range(m.ngeom) if m.geom_bodyid[g] == b
                                      and m.geom_group[g] == 2], int)
    rm.shadow_mocap = int(m.body_mocapid[bid(f"{car}_shadow")])
    rm.patch_mocaps = {c: int(m.body_mocapid[bid(f"{car}_{c}_patch")]) for c in CORNERS}
    if ghost:
        rm.ghost_mocap = int(m.body_mocapid[bid(GHOST_BODY)])
        rm.ghost_wheel_mocaps = {c: int(m.body_mocapid[bid(f"{GHOST_BODY}_{c}")])
                                 for c in CORNERS}
        rm.ghost_geoms = np.array([gid(n) for ns in ghost_names.values() for n in ns], int)
        rm.ghost_body_geoms = np.array([gid(n) for n in ghost_names[GHOST_BODY]
                                        if "_edges_" in n], int)
    return rm
