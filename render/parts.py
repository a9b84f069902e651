"""Drawn-only geometry as plain data, and the one function that adds it to a model.

Everything render/ adds to the visual model (the car's body, the ghost, road paint, cones)
is first described as :class:`Part` records -- a geom's type, size, pose, colour and, for a
mesh, its vertices and faces in the parent body's frame -- and then added by
:func:`add_parts`, which is the only code that knows the model-building API. Parts are
always drawn-only: no contacts (contype = conaffinity = 0), no mass (the bodies they go on
have explicit inertias, or are mocap bodies), in visual group 2 unless told otherwise, so the
replayed states are those of the physics model.

Mesh helpers (arrays in metres, frames as named): :func:`box_mesh`, :func:`inflate` (a copy
scaled about its bounding-box centre so that every side moves out by a given margin),
:func:`feature_edges` (edges whose faces meet at more than a given angle: the lines that
outline a low-poly shape) and :func:`edge_parts` (thin boxes along edges).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

DRAWN_GROUP = 2


@dataclass
class Part:
    """One drawn geom. ``type``: box, mesh, cylinder, capsule, ellipsoid, sphere. ``size``
    MuJoCo's (half-sizes, radius, ...); ``pos`` (3,), ``quat`` (w, x, y, z) in the parent
    body's frame; a mesh's ``vertices`` (n, 3) and ``faces`` (m, 3, int, counter-clockwise
    seen from outside) are in the geom's frame."""

    name: str
    type: str
    size: tuple = (0.0, 0.0, 0.0)
    pos: tuple = (0.0, 0.0, 0.0)
    quat: tuple = (1.0, 0.0, 0.0, 0.0)
    rgba: tuple = (0.5, 0.5, 0.5, 1.0)
    vertices: np.ndarray | None = None
    faces: np.ndarray | None = None
    group: int = DRAWN_GROUP
    material: str | None = None
    extra: dict = field(default_factory=dict)

    def with_(self, **changes) -> "Part":
        return replace(self, **changes)


# ---- meshes ------------------------------------------------------------------------------
def box_mesh(half) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (8, 3) and faces (12, 3) of a box of half-sizes ``half`` about the origin."""
    hx, hy, hz = (float(v) for v in half)
    v = np.array([[sx * hx, sy * hy, sz * hz] for sx in (-1, 1) for sy in (-1, 1)
                  for sz in (-1, 1)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4),
             (1, 5, 7, 3)]
    return v, quads_to_triangles(quads)


def quads_to_triangles(quads) -> np.ndarray:
    """Faces (2 n, 3) of ``n`` quads (a, b, c, d), each split along a-c."""
    out = []
    for a, b, c, d in quads:
        out += [(a, b, c), (a, c, d)]
    return np.asarray(out, int)


def orient_outward(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Faces flipped where needed so that each normal points away from the centroid (right
    for the convex and the near-convex shapes built here)."""
    v, f = np.asarray(vertices, float), np.asarray(faces, int).copy()
    c = v.mean(axis=0)
    a, b, d = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    n = np.cross(b - a, d - a)
    flip = np.einsum("ij,ij->i", n, (a + b + d) / 3 - c) < 0
    f[flip] = f[flip][:, ::-1]
    return f


def orient_consistently(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Faces of a closed mesh turned so that neighbours agree (each shared edge runs
    opposite ways in its two faces) and the enclosed volume is positive: every normal
    points out. Works for any closed surface, convex or not; a disconnected mesh is
    handled piece by piece."""
    v, f = np.asarray(vertices, float), np.asarray(faces, int).copy()
    edge_faces: dict[tuple[int, int], list[int]] = {}
    for i, (a, b, c) in enumerate(f):
        for e in ((a, b), (b, c), (c, a)):
            edge_faces.setdefault((min(e), max(e)), []).append(i)
    seen = np.zeros(len(f), bool)

    def directed(i):
        a, b, c = f[i]
        return {(a, b), (b, c), (c, a)}

    for start in range(len(f)):
        if seen[start]:
            continue
        seen[start] = True
        stack, comp = [start], [start]
        while stack:
            i = stack.pop()
            for e in ((f[i][0], f[i][1]), (f[i][1], f[i][2]), (f[i][2], f[i][0])):
                for j in edge_faces[(min(e), max(e))]:
                    if seen[j]:
                        continue
                    if e in directed(j):      # same direction: j is flipped relative to i
                        f[j] = f[j][::-1]
                    seen[j] = True
                    stack.append(j)
                    comp.append(j)
        tri = v[f[comp]]
        vol = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum()
        if vol < 0:
            f[comp] = f[comp][:, ::-1]
    return f


def inflate(vertices: np.ndarray, margin: float) -> np.ndarray:
    """``vertices`` scaled about their bounding-box centre so that the box grows by
    ``margin`` on every side (a shape just outside the original, never coplanar with it)."""
    v = np.asarray(vertices, float)
    lo, hi = v.min(axis=0), v.max(axis=0)
    c, half = 0.5 * (lo + hi), np.maximum(0.5 * (hi - lo), 1e-9)
    return c + (v - c) * (1.0 + margin / half)


def feature_edges(vertices: np.ndarray, faces: np.ndarray, angle_deg: float = 25.0,
                  max_edges: int = 240) -> np.ndarray:
    """Edges (k, 2) of a triangle mesh where the two faces meet at more than ``angle_deg``
    (or that border one face only): the outline of a low-poly shape. At most ``max_edges``,
    the longest kept."""
    v, f = np.asarray(vertices, float), np.asarray(faces, int)
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    faces_of: dict[tuple[int, int], list[int]] = {}
    for i, tri in enumerate(f):
        for a, b in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            faces_of.setdefault((min(a, b), max(a, b)), []).append(i)
    cos_lim = math.cos(math.radians(angle_deg))
    out = [e for e, fs in faces_of.items()
           if len(fs) == 1 or min(float(n[i] @ n[j]) for i in fs for j in fs) < cos_lim]
    out = np.asarray(out, int).reshape(-1, 2)
    if len(out) > max_edges:
        length = np.linalg.norm(v[out[:, 1]] - v[out[:, 0]], axis=1)
        out = out[np.argsort(-length)[:max_edges]]
    return out


def quat_from_x(direction) -> tuple[float, float, float, float]:
    """Unit quaternion (w, x, y, z) turning the x axis onto ``direction``."""
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    c = float(d[0])
    if c < -1 + 1e-9:
        return (0.0, 0.0, 0.0, 1.0)
    axis = np.cross([1.0, 0.0, 0.0], d)
    w = math.sqrt(0.5 * (1 + c))
    xyz = axis / (2 * w)
    return (w, float(xyz[0]), float(xyz[1]), float(xyz[2]))


def edge_parts(name: str, vertices, edges, pos=(0, 0, 0), thickness: float = 0.015,
               rgba=(1, 1, 1, 1), min_length: float = 0.02) -> list[Part]:
    """Thin boxes (square section ``thickness``) along ``edges`` of ``vertices`` (given in a
    frame at ``pos`` of the parent body)."""
    v = np.asarray(vertices, float) + np.asarray(pos, float)
    out = []
    for k, (a, b) in enumerate(np.asarray(edges, int)):
        p, q = v[a], v[b]
        length = float(np.linalg.norm(q - p))
        if length < min_length:
            continue
        out.append(Part(f"{name}_{k}", "box",
                        size=(0.5 * length + 0.5 * thickness, 0.5 * thickness, 0.5 * thickness),
                        pos=tuple(0.5 * (p + q)), quat=quat_from_x(q - p), rgba=tuple(rgba)))
    return out


def rotate(vertices, quat) -> np.ndarray:
    """``vertices`` (n, 3) rotated by the unit quaternion ``quat`` (w, x, y, z)."""
    w, x, y, z = (float(q) for q in quat)
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    return np.asarray(vertices, float) @ R.T


def merge(meshes) -> tuple[np.ndarray, np.ndarray]:
    """One mesh (vertices, faces) of several (drawn as one geom: one draw call)."""
    vs, fs, n = [], [], 0
    for v, f in meshes:
        vs.append(np.asarray(v, float))
        fs.append(np.asarray(f, int) + n)
        n += len(v)
    if not vs:
        return np.zeros((0, 3)), np.zeros((0, 3), int)
    return np.vstack(vs), np.vstack(fs)


def edge_mesh(vertices, edges, thickness: float, min_length: float = 0.02
              ) -> tuple[np.ndarray, np.ndarray]:
    """One mesh of thin square-section bars (side ``thickness``) along ``edges`` of
    ``vertices``, overlapping at the corners: an outline drawn as one geom."""
    v = np.asarray(vertices, float)
    out = []
    for a, b in np.asarray(edges, int).reshape(-1, 2):
        p, q = v[a], v[b]
        length = float(np.linalg.norm(q - p))
        if length < min_length:
            continue
        bv, bf = box_mesh((0.5 * length + 0.5 * thickness, 0.5 * thickness, 0.5 * thickness))
        out.append((rotate(bv, quat_from_x(q - p)) + 0.5 * (p + q), bf))
    return merge(out)


def ring_mesh(r_out: float, r_in: float, half_width: float, y: float = 0.0, n: int = 24
              ) -> tuple[np.ndarray, np.ndarray]:
    """A closed hoop about the y axis (a wheel's spin axis): rectangular section from
    ``r_in`` to ``r_out``, ``y - half_width`` to ``y + half_width``, ``n`` segments."""
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    c, s = np.cos(a), np.sin(a)
    rings = [np.column_stack([r * c, np.full(n, y + side * half_width), r * s])
             for r, side in ((r_out, -1), (r_out, 1), (r_in, 1), (r_in, -1))]
    v = np.vstack(rings)
    quads = []
    for i in range(n):
        j = (i + 1) % n
        for k in range(4):
            k2 = (k + 1) % 4
            quads.append((k * n + i, k * n + j, k2 * n + j, k2 * n + i))
    return v, orient_consistently(v, quads_to_triangles(quads))


# ---- adding parts to a model being built -------------------------------------------------
_TYPES = ("box", "mesh", "cylinder", "capsule", "ellipsoid", "sphere")


def _is_spec(scene) -> bool:
    import mujoco

    return isinstance(scene, mujoco.MjSpec)


def add_body(scene, parent, name: str, pos=(0, 0, 0), mocap: bool = False):
    """A body (``mocap`` for one posed per frame) under ``parent`` (None: the world)."""
    if _is_spec(scene):
        parent = scene.worldbody if parent is None else parent
        return parent.add_body(name=name, pos=list(pos), mocap=mocap)
    parent = scene.worldbody if parent is None else parent
    return parent.add("body", name=name, pos=list(pos), mocap=mocap) if mocap else \
        parent.add("body", name=name, pos=list(pos))


def add_parts(scene, body, parts: list[Part]) -> list[str]:
    """Add ``parts`` to ``body`` (None: the world body) of ``scene`` (a PyMJCF root element
    or a mujoco.MjSpec, before compiling); meshes become assets named after their part.
    Returns the geom names, in order."""
    names = []
    spec = _is_spec(scene)
    if body is None:
        body = scene.worldbody
    for p in parts:
        if p.type not in _TYPES:
            raise ValueError(f"part {p.name}: type {p.type!r} is not one of {_TYPES}")
        common = dict(name=p.name, pos=[float(x) for x in p.pos],
                      quat=[float(x) for x in p.quat], rgba=[float(x) for x in p.rgba],
                      contype=0, conaffinity=0, group=int(p.group), **p.extra)
        if p.material:
            common["material"] = p.material
        if p.type != "mesh":
            common["size"] = [float(x) for x in p.size] + [0.0] * (3 - len(p.size))
        if spec:
            import mujoco

            common["type"] = getattr(mujoco.mjtGeom, f"mjGEOM_{p.type.upper()}")
            if p.type == "mesh":
                scene.add_mesh(name=p.name, uservert=np.asarray(p.vertices, float).ravel()
                               .tolist(), userface=np.asarray(p.faces, int).ravel().tolist())
                common["meshname"] = p.name
            body.add_geom(**common)
        else:
            if p.type == "mesh":
                mesh = scene.asset.add("mesh", name=p.name,
                                       vertex=np.asarray(p.vertices, float).ravel().tolist(),
                                       face=np.asarray(p.faces, int).ravel().tolist())
                common["mesh"] = mesh
            body.add("geom", type=p.type, **common)
        names.append(p.name)
    return names


# ---- materials, lights ------------------------------------------------------------------------
def add_speckle_material(scene, name: str, rgb, speckle, density: float = 0.25,
                         repeat: float = 1.0, pixels: int = 256, specular: float = 0.05) -> None:
    """A material of colour ``rgb`` with a random speckle of colour ``speckle`` (MuJoCo's
    builtin flat texture with random marks, ``density`` of the pixels), repeated every
    ``1 / repeat`` metres of the surface (texuniform)."""
    tex = f"{name}_texture"
    rgb, speckle = [float(c) for c in rgb[:3]], [float(c) for c in speckle[:3]]
    if _is_spec(scene):
        import mujoco

        scene.add_texture(name=tex, type=mujoco.mjtTexture.mjTEXTURE_2D,
                          builtin=mujoco.mjtBuiltin.mjBUILTIN_FLAT,
                          mark=mujoco.mjtMark.mjMARK_RANDOM, random=float(density),
                          rgb1=rgb, rgb2=rgb, markrgb=speckle, width=pixels, height=pixels)
        mat = scene.add_material(name=name, texrepeat=[repeat, repeat], texuniform=True,
                                 specular=specular, reflectance=0.0)
        mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = tex
    else:
        t = scene.asset.add("texture", name=tex, type="2d", builtin="flat", mark="random",
                            random=float(density), rgb1=rgb, rgb2=rgb, markrgb=speckle,
                            width=pixels, height=pixels)
        scene.asset.add("material", name=name, texture=t, texrepeat=[repeat, repeat],
                        texuniform=True, specular=specular, reflectance=0.0)


def set_geom_material(scene, geom_name: str, material: str) -> None:
    if _is_spec(scene):
        scene.geom(geom_name).material = material
    else:
        scene.find("geom", geom_name).material = scene.find("material", material)


def set_material_rgba(scene, material: str, rgba) -> None:
    m = scene.material(material) if _is_spec(scene) else scene.find("material", material)
    if m is not None:
        m.rgba = [float(c) for c in rgba]


def set_lights(scene, sun: str, direction, diffuse, ambient, head_ambient, head_diffuse,
               shadow: bool = False, fill_direction=None, fill: float = 0.0) -> None:
    """The directional light ``sun`` (its direction and colours), MuJoCo's head light, and
    with ``fill`` > 0 a directional fill light ``render_fill`` along ``fill_direction``
    (no shadow)."""
    spec = _is_spec(scene)
    if fill > 0:
        kw = dict(name="render_fill", castshadow=False,
                  dir=[float(c) for c in fill_direction], diffuse=[float(fill)] * 3)
        if spec:
            import mujoco

            scene.worldbody.add_light(type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, **kw)
        else:
            scene.worldbody.add("light", directional=True, **kw)
    light = scene.light(sun) if spec else scene.find("light", sun)
    light.dir = [float(c) for c in direction]
    light.diffuse = [float(diffuse)] * 3
    light.ambient = [float(ambient)] * 3
    light.castshadow = bool(shadow)
    head = scene.visual.headlight
    head.ambient = [float(head_ambient)] * 3
    head.diffuse = [float(head_diffuse)] * 3
