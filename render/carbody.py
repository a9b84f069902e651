"""The drawn car: a low-poly body made from the vehicle's dimensions (or the user's own OBJ or
STL mesh, scaled to them), and wheels that show steer, spin and travel.

Only the visual model gets these parts (render.scene adds them to the builder's visual
variant): the physics model that vehicle.simulate steps has none, so they cost the step
nothing.

Frames (vehicle.conventions): every part is in its body's frame -- the chassis frame
(origin the sprung CG, x forward, y left, z up) for the body, a wheel's frame (spin axis
y) for the wheels. The ground under the car at design ride height is ``z = z_ground``
(from the design wheel-centre heights and the tyre radius).

The generated body (:func:`body_parts`) is lofted through cross-sections at stations along
x, from the dimensions the vehicle file gives (body length and width, wheelbase and axle
positions, tracks, tyre radius and width) and a height taken as 2.35 x the sprung CG
height (1.44 m for the sedan, 1.40 m for the compact, 1.89 m for the van, within 5 % of
the cars they stand for), clipped to 1.25-2.2 m:

* a lower body (paint) whose plan view tapers at both ends, its top following the profile
  of bumper, bonnet, belt line and boot (a "saloon") or of a short nose and a tall cab (a
  "van", when the height is over 0.37 of the length);
* wheel arches: at each axle the outer part of the lower body is cut away over a circle of
  the tyre radius plus the bump clearance and 2.5 cm, so the upper half of each wheel and
  its travel in the arch are in view; the body's sides stand 3 cm inside the tyres'
  outer faces and turn in by 7 cm towards the bottom, so the tyres' lower halves stand out
  from behind and ahead too;
* a glasshouse (dark glass) between windscreen and rear window, narrower at the roof
  (tumblehome), and a roof panel (paint) over it; a van's glass ends at the B-pillar, 1.3 m
  behind the windscreen's base, and its load space above the belt line is paint; a
  saloon's ends 15 cm ahead of its rear window, which is glass between painted C-pillars;
* head lamps (white), a grille (dark) and tail lamps (red), dark bumpers along the bottom
  of both ends, and number plates (white at the front, yellow at the rear, as in the UK), so
  that front and rear differ from every side.

Wheels (:func:`wheel_parts`): a tyre (dark), a rim (silver) and five spokes on both faces,
one of them red, so that the wheel's angle is unambiguous at any spin rate below half a
turn a frame (at 30 frames/s: 15 turns/s, 116 km/h for the sedan; faster wheels alias).

A user mesh (:func:`user_body_parts`, vehicle file key ``geometry.body_mesh``): an OBJ (v/f
records) or STL (binary or ASCII) file in vehicle axes (x forward, y left, z up, any origin
and unit), scaled so that its length and width are the body's and its height by their mean
scale, centred over the axles' mid-point, its lowest point on the ground.
"""
from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vehicle.render.parts import (Part, merge, orient_consistently, orient_outward,
                                  quads_to_triangles)

PAINT = (0.13, 0.32, 0.62, 1.0)        # the body colour (tests find the car by it)
GLASS = (0.10, 0.13, 0.18, 1.0)
TYRE = (0.07, 0.07, 0.08, 1.0)
RIM = (0.78, 0.79, 0.80, 1.0)
SPOKE = (0.35, 0.36, 0.38, 1.0)
MARK = (0.90, 0.12, 0.08, 1.0)          # the one red spoke: the wheel's angle
HEAD_LAMP = (0.98, 0.97, 0.88, 1.0)
TAIL_LAMP = (0.85, 0.05, 0.05, 1.0)
GRILLE = (0.10, 0.10, 0.11, 1.0)
BUMPER = (0.12, 0.12, 0.13, 1.0)
PLATE_FRONT = (0.95, 0.95, 0.93, 1.0)
PLATE_REAR = (0.96, 0.78, 0.10, 1.0)
PLATE = (0.52, 0.111)                   # m, a UK number plate (width, height)
BUMPER_H = 0.10                         # m
HEIGHT_PER_CG = 2.35
HEIGHT_RANGE = (1.25, 2.2)              # m
VAN_RATIO = 0.37                        # height / length above which the body is a van
VAN_CAB = 1.3                           # m, a van's side glass behind the windscreen's base
C_PILLAR = 0.15                         # m, a saloon's side glass ends this far ahead of
                                        # the rear window's top
REAR_WINDOW_INSET = 0.12                # m, the C-pillars' width across the rear window
ARCH_MARGIN = 0.025                     # m, arch radius = tyre radius + bump clearance + this
SIDE_INSET = 0.03                       # m, body sides this far inside the tyres' outer faces
UNDERCUT = 0.07                         # m, the sides turn in by this below the sill line
Z_TO_Y = (math.sqrt(0.5), -math.sqrt(0.5), 0.0, 0.0)   # a cylinder's axis onto the spin axis
N_SPOKES = 5


@dataclass(frozen=True)
class CarShape:
    """The dimensions the drawn car is made from [m], chassis frame (origin the sprung CG):
    axle x positions, wheel-centre heights at design, half tracks, tyre radius and width,
    body length and width, bump clearances (front, rear) and the ground's z."""

    x_front_axle: float
    x_rear_axle: float
    z_wheel_front: float
    z_wheel_rear: float
    half_track_front: float
    half_track_rear: float
    tyre_radius: float
    tyre_width: float
    length: float
    width: float
    bump_front: float = 0.08
    bump_rear: float = 0.08
    cg_height: float = 0.6

    @property
    def z_ground(self) -> float:
        return 0.5 * (self.z_wheel_front + self.z_wheel_rear) - self.tyre_radius

    @property
    def height(self) -> float:
        lo, hi = HEIGHT_RANGE
        return float(np.clip(HEIGHT_PER_CG * self.cg_height, lo, hi))

    @property
    def x_mid(self) -> float:
        return 0.5 * (self.x_front_axle + self.x_rear_axle)

    @property
    def van(self) -> bool:
        return self.height / self.length > VAN_RATIO

    @classmethod
    def of(cls, params, wheel_centres: dict, tyre_radius: float, tyre_width: float
           ) -> "CarShape":
        """From vehicle parameters and the design wheel centres (chassis frame)."""
        g = params.raw["geometry"]
        fl, rl = np.asarray(wheel_centres["fl"]), np.asarray(wheel_centres["rl"])
        fr, rr = np.asarray(wheel_centres["fr"]), np.asarray(wheel_centres["rr"])
        ax = params.axles
        return cls(float(0.5 * (fl[0] + fr[0])), float(0.5 * (rl[0] + rr[0])),
                   float(0.5 * (fl[2] + fr[2])), float(0.5 * (rl[2] + rr[2])),
                   float(0.5 * (fl[1] - fr[1])), float(0.5 * (rl[1] - rr[1])),
                   float(tyre_radius), float(tyre_width), float(g["body_length"]),
                   float(g["body_width"]), float(ax[0].bump_clearance),
                   float(ax[1].bump_clearance), float(params.cg_height))


# ---- the generated body ---------------------------------------------------------------------
def _profile(s: CarShape):
    """Key points (x, height above ground) of the lower body's top, the glasshouse's roof
    line, and the x range of the glasshouse and the roof panel."""
    H, xf, xr = s.height, s.x_mid + 0.5 * s.length, s.x_mid - 0.5 * s.length
    if s.van:
        belt = 0.50 * H
        x_ws, x_bl = xf - 0.30, xr + 0.06
        top = [(xf, 0.36 * H), (xf - 0.08, 0.44 * H), (x_ws, belt), (x_bl, belt),
               (xr + 0.02, belt - 0.02), (xr, 0.45 * H)]
        x_a, x_c = x_ws - 0.45, x_bl + 0.12
    else:
        belt = 0.63 * H
        x_ws = s.x_front_axle - 0.45
        x_bl = s.x_rear_axle - 0.40
        top = [(xf, 0.43 * H), (xf - 0.10, 0.50 * H), (x_ws, belt), (x_bl, belt + 0.02),
               (xr + 0.10, belt + 0.01), (xr, 0.53 * H)]
        x_a = x_ws - 1.2 * (H - belt)       # windscreen raked about 50 deg from upright
        x_c = x_bl + 0.9 * (H - belt)
    roof = [(x_ws, belt), (x_a, H), (x_c, H), (x_bl, belt + 0.01)]
    # the floor, rising ahead of the front wheels and behind the rear ones to the bumpers'
    # lower edges (so the tyres show under the overhangs from ahead and behind)
    fa, ra = _arches(s)
    bottom = [(xf, 0.25 * H), (fa[0] + 0.6 * fa[2], 0.12 * H), (ra[0] - 0.6 * ra[2], 0.12 * H),
              (xr, 0.33 * H)]
    return top, roof, bottom, (x_ws, x_bl), (x_a - 0.04, x_c + 0.04)


def _interp(x, pts):
    px, pz = zip(*sorted(pts))
    return np.interp(x, px, pz)


def _arches(s: CarShape):
    """(x, z centre, radius) of the two wheel arches."""
    return [(s.x_front_axle, s.z_wheel_front, s.tyre_radius + s.bump_front + ARCH_MARGIN),
            (s.x_rear_axle, s.z_wheel_rear, s.tyre_radius + s.bump_rear + ARCH_MARGIN)]


def _stations(s: CarShape, extra=()) -> np.ndarray:
    xf, xr = s.x_mid + 0.5 * s.length, s.x_mid - 0.5 * s.length
    xs = [xf, xf - 0.04, xf - 0.10, xf - 0.22, xf - 0.4, xr + 0.4, xr + 0.22, xr + 0.10,
          xr + 0.04, xr, s.x_mid] + list(extra)
    for xa, _, r in _arches(s):
        xs += list(xa + r * np.cos(np.linspace(0, np.pi, 11)))
        xs += [xa - r - 0.02, xa + r + 0.02]
    xs = np.unique(np.round(np.clip(xs, xr, xf), 4))[::-1]        # front to rear
    return xs


def _loft(sections: list[np.ndarray], cap: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """A closed mesh through cross-sections (each (k, 3), the same k, in order around)."""
    k = len(sections[0])
    v = np.vstack(sections)
    quads = []
    for i in range(len(sections) - 1):
        a, b = i * k, (i + 1) * k
        for j in range(k):
            j2 = (j + 1) % k
            quads.append((a + j, a + j2, b + j2, b + j))
    f = [quads_to_triangles(quads)]
    if cap:
        extra = []
        for i, sec in ((0, sections[0]), (len(sections) - 1, sections[-1])):
            c = len(v) + len(extra)
            extra.append(sec.mean(axis=0))
            f.append(np.array([(c, i * k + j, i * k + (j + 1) % k) for j in range(k)]))
        v = np.vstack([v, extra])
    return v, np.vstack(f)


def body_parts(s: CarShape, name: str = "body") -> list[Part]:
    """The generated body's parts in the chassis frame (see the module docstring)."""
    H, zg = s.height, s.z_ground
    top, roof, bottom, (x_ws, x_bl), (x_r0, x_r1) = _profile(s)
    xf, xr = s.x_mid + 0.5 * s.length, s.x_mid - 0.5 * s.length
    out_f = s.half_track_front + 0.5 * s.tyre_width
    out_r = s.half_track_rear + 0.5 * s.tyre_width
    wb = min(0.5 * s.width, min(out_f, out_r) - SIDE_INSET)
    y_in = max(0.3, min(s.half_track_front, s.half_track_rear) - 0.5 * s.tyre_width - 0.04)
    arches = _arches(s)
    xs = _stations(s, [x_ws, x_bl])

    def half_width(x):
        d = min(xf - x, x - xr)
        return wb - 0.12 * (1.0 - min(d / 0.5, 1.0)) ** 2

    sections = []
    for x in xs:
        w = half_width(x)
        zt, zb = zg + float(_interp(x, top)), zg + float(_interp(x, bottom))
        z_sh = zt - min(0.08, 0.3 * (zt - zb))
        z_ob = zb
        for xa, za, r in arches:
            if abs(x - xa) < r:
                z_ob = max(z_ob, min(za + math.sqrt(r * r - (x - xa) ** 2), z_sh - 0.03))
        yi = min(y_in, w - UNDERCUT - 0.03)
        z_lip = z_ob + 0.25 * (z_sh - z_ob)       # the sides turn under below this
        half = [(yi, zb), (yi, z_ob), (w - UNDERCUT, z_ob), (w, z_lip), (w, z_sh),
                (w - 0.06, zt)]
        ring = [(0.0, zb)] + half + [(0.0, zt)] + [(-y, z) for y, z in reversed(half)]
        sections.append(np.array([(x, y, z) for y, z in ring]))
    v, f = _loft(sections)
    f = orient_consistently(v, f)
    parts = [Part(f"{name}_paint", "mesh", vertices=v, faces=f, rgba=PAINT)]

    # the glasshouse, from the windscreen base to the rear window base; a van's is glass
    # over the cab only (to the B-pillar, VAN_CAB behind the windscreen's base), paint over
    # the load space behind it
    x_c = roof[2][0]                    # where the roof meets the rear window
    x_cab = max(x_bl, x_ws - VAN_CAB) if s.van else x_c + C_PILLAR
    gx = np.unique(np.concatenate([np.linspace(x_ws, x_bl, 14), [p[0] for p in roof],
                                   [x_cab]]))[::-1]

    def upper(x):
        w = half_width(x) - 0.06
        z0 = zg + float(_interp(x, top)) - 0.01
        z1 = max(z0 + 0.01, zg + float(_interp(x, roof)))
        w1 = w - 0.22 * (z1 - z0) / max(H - 0.5 * H, 1e-6) * 0.5
        return np.array([(x, w, z0), (x, w1, z1), (x, -w1, z1), (x, -w, z0)])

    for part, xs, rgba in (("glass", gx[gx >= x_cab - 1e-9], GLASS),
                           ("upper", gx[gx <= x_cab + 1e-9], PAINT)):
        if len(xs) < 2:
            continue
        gv, gf = _loft([upper(x) for x in xs])
        parts.append(Part(f"{name}_{part}", "mesh", vertices=gv,
                          faces=orient_consistently(gv, gf), rgba=rgba))
    if not s.van:
        # a saloon's rear window: glass on the painted slope between the C-pillars
        wx = np.linspace(x_c - 0.03, x_bl + 0.04, 6)
        sec = []
        for x in wx:
            (_, w1, z1) = upper(x)[1]
            y = max(0.1, w1 - REAR_WINDOW_INSET)
            sec.append(np.array([(x, y, z1 - 0.01), (x, y, z1 + 0.006), (x, -y, z1 + 0.006),
                                 (x, -y, z1 - 0.01)]))
        rv, rf = _loft(sec)
        parts.append(Part(f"{name}_rear_window", "mesh", vertices=rv,
                          faces=orient_consistently(rv, rf), rgba=GLASS))
    # the roof panel over the flat of the glasshouse
    rx = [x for x in gx if x_r0 >= x >= x_r1] or [x_r0, x_r1]
    rx = np.unique(np.concatenate([[x_r0, x_r1], rx]))[::-1]
    panel = []
    for x in rx:
        z1 = zg + float(_interp(x, roof))
        w = half_width(x) - 0.06
        z0 = zg + float(_interp(x, top)) - 0.01
        w1 = w - 0.22 * (z1 - z0) / max(0.5 * H, 1e-6) * 0.5
        panel.append(np.array([(x, w1 + 0.012, z1 - 0.035), (x, w1 - 0.02, z1 + 0.012),
                               (x, -w1 + 0.02, z1 + 0.012), (x, -w1 - 0.012, z1 - 0.035)]))
    pv, pf = _loft(panel)
    parts.append(Part(f"{name}_roof", "mesh", vertices=pv,
                      faces=orient_consistently(pv, pf), rgba=PAINT))
    parts += _lamps(s, name, half_width, top, zg)
    return parts


#: body parts that are detail on the shell (not part of its outline: a ghost leaves them out)
DETAIL_PARTS = ("rear_window",)


def shell_parts(parts: list[Part]) -> list[Part]:
    """The meshes of ``parts`` that make the body's shell (not its boxes or DETAIL_PARTS)."""
    return [p for p in parts if p.type == "mesh"
            and not any(p.name.endswith("_" + d) for d in DETAIL_PARTS)]


def _lamps(s: CarShape, name: str, half_width, top, zg) -> list[Part]:
    """Head lamps, grille and tail lamps: boxes standing 1 cm proud of the body's ends."""
    xf, xr = s.x_mid + 0.5 * s.length, s.x_mid - 0.5 * s.length
    H = s.height
    zf = zg + float(_interp(xf, top)) - 0.06
    zr = zg + float(_interp(xr, top)) - 0.07
    wf, wr = half_width(xf), half_width(xr)
    lamp_w = 0.14 if not s.van else 0.12
    parts = []
    for side in (1, -1):
        parts.append(Part(f"{name}_head_{'l' if side > 0 else 'r'}", "box",
                          size=(0.02, lamp_w / 2, 0.04),
                          pos=(xf - 0.005, side * (wf - 0.03 - lamp_w / 2), zf), rgba=HEAD_LAMP))
        parts.append(Part(f"{name}_tail_{'l' if side > 0 else 'r'}", "box",
                          size=(0.02, lamp_w / 2, 0.05),
                          pos=(xr + 0.005, side * (wr - 0.03 - lamp_w / 2), zr), rgba=TAIL_LAMP))
    gw = max(0.1, wf - 0.1 - lamp_w)
    parts.append(Part(f"{name}_grille", "box", size=(0.015, gw, 0.04 if not s.van else 0.06),
                      pos=(xf - 0.005, 0.0, zf - 0.01 * H), rgba=GRILLE))
    # bumpers (dark, along the bottom of each end) and number plates (UK: white at the
    # front, on the bumper; yellow at the rear, above it)
    _, _, bottom, _, _ = _profile(s)
    for end, x, w, plate, on_bumper in (("front", xf, wf, PLATE_FRONT, True),
                                        ("rear", xr, wr, PLATE_REAR, False)):
        out = 1.0 if end == "front" else -1.0
        zb = zg + float(_interp(x, bottom))
        parts.append(Part(f"{name}_bumper_{end}", "box", size=(0.03, w - 0.02, 0.5 * BUMPER_H),
                          pos=(x - out * 0.015, 0.0, zb + 0.5 * BUMPER_H), rgba=BUMPER))
        zp = zb + (0.5 * BUMPER_H if on_bumper else BUMPER_H + 0.5 * PLATE[1] + 0.02)
        parts.append(Part(f"{name}_plate_{end}", "box",
                          size=(0.01, 0.5 * PLATE[0], 0.5 * PLATE[1]),
                          pos=(x + out * (0.02 if on_bumper else 0.0), 0.0, zp), rgba=plate))
    return parts


# ---- wheels ------------------------------------------------------------------------------
def wheel_parts(radius: float, width: float, name: str = "wheel") -> list[Part]:
    """A wheel in its own frame (spin axis y): tyre, rim, and N_SPOKES spokes on each face
    merged into one mesh, the first spoke (pointing +x at zero spin angle) red."""
    half = 0.5 * width
    parts = [Part(f"{name}_tyre", "cylinder", size=(radius, half), quat=Z_TO_Y, rgba=TYRE),
             Part(f"{name}_rim", "cylinder", size=(0.64 * radius, half + 0.003), quat=Z_TO_Y,
                  rgba=RIM)]
    grey, red = [], []
    for k in range(N_SPOKES):
        a = 2 * math.pi * k / N_SPOKES
        c, s = math.cos(a), math.sin(a)
        for face in (1, -1):
            # a bar from the hub to the rim's edge, in the wheel's x-z plane
            y = face * (half + 0.006)
            r0, r1, t = 0.08 * radius, 0.62 * radius, 0.045 * radius
            corners = []
            for r in (r0, r1):
                for off in (-t, t):
                    for dy in (-0.004, 0.004):
                        corners.append((r * c - off * s, y + dy, r * s + off * c))
            v = np.array(corners)
            f = quads_to_triangles([(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6),
                                    (0, 2, 6, 4), (1, 5, 7, 3)])
            (red if k == 0 else grey).append((v, orient_outward(v, f)))
    gv, gf = merge(grey)
    rv, rf = merge(red)
    parts.append(Part(f"{name}_spokes", "mesh", vertices=gv, faces=gf, rgba=SPOKE))
    parts.append(Part(f"{name}_mark", "mesh", vertices=rv, faces=rf, rgba=MARK))
    return parts


# ---- a user's mesh ---------------------------------------------------------------------------
class MeshFileError(ValueError):
    """An OBJ or STL file that cannot be read; the message names the file and line."""


def read_mesh(path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n, 3) and triangles (m, 3) of an OBJ file (``v`` and ``f`` records; faces
    of more than three vertices split as fans) or an STL file (binary or ASCII)."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise MeshFileError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    suffix = path.suffix.lower()
    if suffix == ".obj":
        v, f = _read_obj(path, data.decode("utf-8", errors="replace"))
    elif suffix == ".stl":
        v, f = _read_stl(path, data)
    else:
        raise MeshFileError(f"{path}: a body mesh must be an .obj or .stl file")
    if len(v) < 4 or len(f) < 4:
        raise MeshFileError(f"{path}: {len(v)} vertices and {len(f)} triangles: not a body")
    if not np.all(np.isfinite(v)):
        raise MeshFileError(f"{path}: non-finite vertex coordinates")
    return v, f


def _read_obj(path: Path, text: str):
    verts, faces = [], []
    for n, line in enumerate(text.splitlines(), 1):
        rec = line.split()
        if not rec or rec[0].startswith("#"):
            continue
        try:
            if rec[0] == "v":
                verts.append([float(x) for x in rec[1:4]])
                if len(verts[-1]) != 3:
                    raise ValueError("a vertex needs x y z")
            elif rec[0] == "f":
                idx = [int(tok.split("/")[0]) for tok in rec[1:]]
                idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
                if len(idx) < 3 or min(idx) < 0 or max(idx) >= len(verts):
                    raise ValueError(f"face indices {rec[1:]} outside the {len(verts)} "
                                     "vertices read so far")
                faces += [(idx[0], idx[j], idx[j + 1]) for j in range(1, len(idx) - 1)]
        except ValueError as exc:
            raise MeshFileError(f"{path}, line {n}: {exc}") from None
    return np.asarray(verts, float).reshape(-1, 3), np.asarray(faces, int).reshape(-1, 3)


def _read_stl(path: Path, data: bytes):
    if len(data) >= 84:
        n = struct.unpack("<I", data[80:84])[0]
        if len(data) == 84 + 50 * n:
            rec = np.frombuffer(data[84:], dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)),
                                                           ("a", "<u2")]), count=n)
            v = rec["v"].reshape(-1, 3).astype(float)
            return v, np.arange(len(v)).reshape(-1, 3)
    text = data.decode("ascii", errors="replace")
    if not text.lstrip().lower().startswith("solid"):
        raise MeshFileError(f"{path}: neither a binary STL (size does not match its triangle "
                            "count) nor an ASCII one (no 'solid' header)")
    verts = []
    for n, line in enumerate(text.splitlines(), 1):
        rec = line.split()
        if rec and rec[0] == "vertex":
            try:
                verts.append([float(x) for x in rec[1:4]])
            except ValueError:
                raise MeshFileError(f"{path}, line {n}: bad vertex {line.strip()!r}") from None
    v = np.asarray(verts, float).reshape(-1, 3)
    if len(v) % 3:
        raise MeshFileError(f"{path}: {len(v)} vertices is not a whole number of triangles")
    return v, np.arange(len(v)).reshape(-1, 3)


def user_body_parts(path, s: CarShape, name: str = "body") -> list[Part]:
    """The user's mesh scaled to the body (see the module docstring), in the chassis frame."""
    v, f = read_mesh(path)
    lo, hi = v.min(axis=0), v.max(axis=0)
    ext = hi - lo
    if ext[0] <= 0 or ext[1] <= 0 or ext[2] <= 0:
        raise MeshFileError(f"{path}: the mesh is flat (extent {ext.tolist()} m)")
    sx, sy = s.length / ext[0], s.width / ext[1]
    scale = np.array([sx, sy, 0.5 * (sx + sy)])
    centre = 0.5 * (lo + hi)
    out = (v - [centre[0], centre[1], lo[2]]) * scale + [s.x_mid, 0.0, s.z_ground]
    return [Part(f"{name}_mesh", "mesh", vertices=out, faces=f, rgba=PAINT)]
