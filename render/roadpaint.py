"""The drawn road: asphalt, verge, lane markings, the paint on humps and tables, and a light
that shades their slopes.

All drawn only (render.parts), added to the visual model by render.scene:

* asphalt (:data:`ASPHALT`, a fine random speckle so that the road's motion is seen) on the
  carriageway from half a metre outside the right edge line to half a metre outside the
  left one, and a grey-green verge beyond (three boxes in place of the drawn floor plane);
* lane markings (:data:`render.scene.LANES`): solid edge lines and the dashed line between
  the lanes (3 m paint, 6 m gap), 12 cm wide, as one mesh that follows the road surface --
  over a hump too;
* humps, tables and cushions (the road's features) are drawn in red asphalt, tinted in five
  height bands from the foot to the crest (:func:`hump_tint_parts`), with white
  triangles in the manner of the UK's road hump marking (TSRGD diagram 1062): one pair per
  lane on the slope that traffic in that lane meets first, base on the hump's leading edge,
  apex pointing in the direction of travel, sizes assumed (0.9 m base, 1.2 m long or the
  slope's length if shorter); the ego lane (y = -1.75 ... 1.75) runs in +x, the lane to its
  left in -x. A step gets a white line along its edge;
* the sun: a directional light from behind and to the left, 22 deg above the horizon, and a
  weaker head light, so that the slopes of a 75 mm round-top hump (up to 4.6 deg) face it
  at 26.6 and 17.4 deg against the flat road's 22 (about +-10 % of the road's brightness);
  a weak fill light from ahead and to the right, 35 deg up (the sky opposite the sun), so
  that the car's front is not black to a camera ahead of it (body 47 -> 61 grey levels
  from the front camera; ~0.1 ms a frame).

All markings are one mesh each (one draw call); they sit 8 mm above the surface they paint,
the tint 5 mm (3 mm apart: no depth fighting within 70 m of the camera). The tint covers the
whole of a hump or table, so the builder's drawn heightfield copy of it (2 mm above the
surface, a rectangle with flat margins) is hidden: drawing it cost 4 ms a 640x480 frame on
llvmpipe. A step keeps its drawn copy.
"""
from __future__ import annotations

import math

import numpy as np

from vehicle.render.parts import Part, merge, quads_to_triangles

ASPHALT = (0.27, 0.27, 0.29, 1.0)
ASPHALT_SPECKLE = (0.40, 0.40, 0.41)
VERGE = (0.36, 0.42, 0.30, 1.0)
VERGE_SPECKLE = (0.30, 0.36, 0.24)
HUMP_RED = (0.46, 0.16, 0.13, 1.0)
HUMP_CREST = (0.95, 0.55, 0.42, 1.0)    # the tint at a hump's crest
HUMP_BANDS = 5
PAINT_WHITE = (0.94, 0.94, 0.91, 1.0)
LINE_WIDTH = 0.12       # m
DASH, GAP = 3.0, 6.0    # m
SHOULDER = 0.5          # m of asphalt outside an edge line
PAINT_LIFT = 0.008      # m above the surface painted (over the tint bands)
TINT_LIFT = 0.005       # m, the hump's tint bands
ROUGH_LIFT = 0.012      # m, lane lines over a rough section
TRIANGLE_BASE = 0.9     # m (assumed)
TRIANGLE_LENGTH = 1.2   # m (assumed)
SUN_ELEVATION = 22.0    # deg
SUN_AZIMUTH = 160.0     # deg from +x: where the sun stands (behind the car, a little left)
FILL_ELEVATION, FILL_AZIMUTH, FILL = 35.0, -30.0, 0.25   # deg, deg, diffuse level
FINE_STEP = 0.25        # m, surface sampling of the markings over a feature
COARSE_STEP = 20.0      # m, elsewhere (the road is a plane there)
CHUNK = 100.0           # m of lane lines per mesh


def rough_tiles(road) -> list:
    """The drawn heightfield tiles of the road's rough section (vehicle.roughness; none
    without one): HeightfieldPatch records, in the order the builder adds them."""
    rough = getattr(road, "roughness", None)
    return list(rough.patches()) if rough is not None else []


def _spans(tiles) -> list[tuple[float, float, float, float]]:
    """(x0, x1, y0, y1) of each tile."""
    return [(p.x0, p.x0 + 2 * p.rx, p.y0, p.y0 + 2 * p.ry) for p in tiles]


def _x_samples(road, x0: float, x1: float, tiles=()) -> np.ndarray:
    """Stations along x: every COARSE_STEP, and every FINE_STEP over each feature and over
    the rough section's ``tiles``."""
    xs = [np.arange(x0, x1, COARSE_STEP), [x1]]
    for a, b, _, _ in _spans(tiles):
        a, b = max(x0, a), min(x1, b)
        if b > a:
            xs.append(np.arange(a, b, FINE_STEP))
    for f in road.features:
        a, b = max(x0, f.x_start - 0.5), min(x1, f.x_end + 0.5)
        if f.type == "step":
            b = min(x1, f.x_start + max(f.ramp_length, 0.002) + 0.5)
        if b > a:
            xs.append(np.arange(a, b, FINE_STEP))
            xs.append([f.x_start, f.x_end if f.type != "step" else a])
    return np.unique(np.clip(np.concatenate(xs), x0, x1))


def _slab(road, xs, ya, yb, lift: float = PAINT_LIFT):
    """A closed slab (vertices, faces) over the road surface along the stations ``xs``
    (monotonic) between ``ya`` < ``yb`` (scalars or one value per station): top at the
    surface + lift, bottom 2 mm below the surface; faces wound outwards."""
    xs = np.asarray(xs, float)
    n = len(xs)
    ya, yb = np.broadcast_to(ya, (n,)), np.broadcast_to(yb, (n,))
    X = np.repeat(xs, 2)
    Y = np.ravel(np.column_stack([ya, yb]))
    Z = np.asarray(road.height(X, Y), float)
    top = np.column_stack([X, Y, Z + lift])                     # station i: 2i (ya), 2i + 1
    v = np.vstack([top, np.column_stack([X, Y, Z - 0.002])])
    m = 2 * n
    quads = []
    for i in range(n - 1):
        a, b = 2 * i, 2 * (i + 1)
        quads += [(a, b, b + 1, a + 1),                          # top
                  (m + a, m + a + 1, m + b + 1, m + b),          # bottom
                  (a, m + a, m + b, b), (a + 1, b + 1, m + b + 1, m + a + 1)]   # sides
    quads += [(0, 1, m + 1, m), (2 * n - 2, m + 2 * n - 2, m + 2 * n - 1, 2 * n - 1)]
    f = quads_to_triangles(quads)       # outward for increasing x and yb > ya
    return v, (f[:, ::-1] if xs[-1] < xs[0] else f)


def _strip(road, xs: np.ndarray, y0: float, y1: float, lift: float = PAINT_LIFT):
    """A lane line's slab between y0 and y1 along the stations xs."""
    return _slab(road, xs, y0, y1, lift)


def lane_parts(road, lanes, x0: float, x1: float, tiles=(), name: str = "render_lanes"
               ) -> list[Part]:
    """Every lane line as one mesh following the road surface (features and roughness
    included; over a rough section lifted ROUGH_LIFT, since the drawn surface there is a
    coarser copy of the road than the lines' samples)."""
    xs_all = _x_samples(road, x0, x1, tiles)
    lift = ROUGH_LIFT if len(tiles) else PAINT_LIFT
    meshes = []
    for y, dashed in lanes:
        ya, yb = y - LINE_WIDTH / 2, y + LINE_WIDTH / 2
        if not dashed:
            for lo in np.arange(x0, x1, CHUNK):
                hi = min(x1, lo + CHUNK)
                xs = xs_all[(xs_all > lo) & (xs_all < hi)]
                meshes.append(_strip(road, np.concatenate([[lo], xs, [hi]]), ya, yb, lift))
            continue
        for xa in np.arange(x0, x1 - DASH, DASH + GAP):
            xs = xs_all[(xs_all > xa) & (xs_all < xa + DASH)]
            meshes.append(_strip(road, np.concatenate([[xa], xs, [xa + DASH]]), ya, yb, lift))
    # one mesh per CHUNK metres of road, so that the renderer can leave out the chunks far
    # from the car (render.video.View: distance culling)
    out = []
    for k, lo in enumerate(np.arange(x0, x1, CHUNK)):
        mine = [(v, f) for v, f in meshes if lo <= float(v[:, 0].min()) < lo + CHUNK]
        v, f = merge(mine)
        if len(f):
            out.append(Part(f"{name}_{k}", "mesh", vertices=v, faces=f, rgba=PAINT_WHITE))
    return out


def _feature_band(f, road_half_width: float) -> tuple[float, float]:
    """The lateral band [y0, y1] where a feature has its full height (vehicle.road: inside
    y_min ... y_max; it falls to zero over edge_ramp outside), clipped to the road."""
    lo = max(f.y_min, -road_half_width)
    hi = min(f.y_max, road_half_width)
    return lo, hi


def _feature_kinks(f, road_half_width: float) -> list[float]:
    """The lateral stations [m] where a feature's cross-section changes slope, from its
    outer edge on one side to the other's: the edge ramps' feet and tops, clipped to the
    road (one band, [-w/2, w/2], for a feature across the whole road)."""
    ys = [-road_half_width, f.y_min - f.edge_ramp, f.y_min, f.y_max, f.y_max + f.edge_ramp,
          road_half_width]
    ys = sorted({min(max(y, -road_half_width), road_half_width) for y in ys
                 if math.isfinite(y)})
    return [y for y in ys if f.y_min - f.edge_ramp - 1e-9 <= y <= f.y_max + f.edge_ramp + 1e-9]


def _triangle(road, x_base: float, y_c: float, length: float, base: float, direction: int,
              n: int = 8):
    """A painted triangle (closed slab) over the surface: base across the road at x_base,
    apex ``length`` further in ``direction`` (+1: +x)."""
    s = np.linspace(0.0, 1.0, n)
    half = 0.5 * base * (1.0 - s) + 0.01
    return _slab(road, x_base + direction * length * s, y_c - half, y_c + half)


#: lanes and their direction of travel: (y0, y1, direction)
TRAFFIC = ((-1.75, 1.75, 1), (1.75, 5.25, -1))


def hump_paint_parts(road, name: str = "render_hump_paint") -> list[Part]:
    """The white markings of every road feature, as one mesh (see the module docstring)."""
    meshes = []
    for f in road.features:
        lo, hi = _feature_band(f, 0.5 * road.width)
        if f.type == "step":
            x = f.x_start + 0.5 * max(f.ramp_length, 0.002)
            meshes.append(_strip(road, np.array([x - 0.06, x + 0.06]), max(lo, -1.75),
                                 min(hi, 5.25)))
            continue
        slope = f.ramp_length if f.type == "flat_top" else 0.5 * f.length
        length = min(TRIANGLE_LENGTH, 0.9 * slope)
        for y0, y1, direction in TRAFFIC:
            a, b = max(y0, lo), min(y1, hi)
            if b - a < 0.5:
                continue
            n = max(1, min(2, int((b - a) // (TRIANGLE_BASE + 0.3))))
            base = min(TRIANGLE_BASE, (b - a) / n - 0.2)
            x_base = f.x_start + 0.05 if direction > 0 else f.x_end - 0.05
            for k in range(n):
                yc = a + (k + 0.5) * (b - a) / n
                meshes.append(_triangle(road, x_base, yc, length, base, direction))
            if f.type == "flat_top":     # a table: its far ramp is marked for the lane too
                x_far = f.x_end - 0.05 if direction > 0 else f.x_start + 0.05
                for k in range(n):
                    yc = a + (k + 0.5) * (b - a) / n
                    meshes.append(_triangle(road, x_far, yc, length, base, -direction))
    v, faces = merge(meshes)
    return [Part(name, "mesh", vertices=v, faces=faces, rgba=PAINT_WHITE)] if len(faces) else []


def tinted(f, road_half_width: float) -> bool:
    """Whether :func:`hump_tint_parts` covers feature ``f`` (humps and tables at least 20 cm
    wide; not steps)."""
    ys = _feature_kinks(f, road_half_width)
    return f.type != "step" and ys[-1] - ys[0] >= 0.2


def hump_tint_parts(road, name: str = "render_hump_tint") -> list[Part]:
    """Height bands over every hump and table: the feature (its edge ramps included: it
    covers the whole drawn hump, whose heightfield copy is then hidden, render.scene) split
    along x where its centre-line height crosses each of HUMP_BANDS equal steps, each band
    slabs following the surface TINT_LIFT above it (one per lateral stretch between the
    edge ramps' kinks), tinted from the hump's colour at its foot to a lighter red at its
    crest -- like a contour map, so a 75 mm rise reads as one from any camera. One mesh per
    band level."""
    # (slabs TINT_LIFT above the surface, 3 mm below the paint, so no two surfaces fight
    # for the same depth)
    levels = [[] for _ in range(HUMP_BANDS)]
    for f in road.features:
        if not tinted(f, 0.5 * road.width):
            continue
        ys = _feature_kinks(f, 0.5 * road.width)
        u = np.linspace(0.0, f.length, max(40, int(f.length / 0.05)) + 1)
        z = np.abs(f.profile(u)) / abs(f.height)
        k = np.minimum((z * HUMP_BANDS).astype(int), HUMP_BANDS - 1)
        start = 0
        for i in range(1, len(u) + 1):
            if i == len(u) or k[i] != k[start]:
                xs = f.x_start + u[start:i + 1 if i < len(u) else i]
                if len(xs) >= 2:
                    levels[k[start]] += [_slab(road, xs, ya, yb, TINT_LIFT)
                                         for ya, yb in zip(ys[:-1], ys[1:])]
                start = i
    out = []
    for j, meshes in enumerate(levels):
        if meshes:
            v, faces = merge(meshes)
            w = j / max(HUMP_BANDS - 1, 1)
            rgba = tuple(a + w * (b - a) for a, b in zip(HUMP_RED, HUMP_CREST))
            out.append(Part(f"{name}_{j}", "mesh", vertices=v, faces=faces, rgba=rgba))
    return out


def _bands(y0: float, y1: float, half_width: float, tile=None):
    """Lateral bands (ya, yb, material, lowered) of the ground: verge, carriageway, verge;
    under a rough section's tile band (ta, tb) one lowered band (the drawn tile on top)."""
    base = [(-half_width, y0, "render_verge"), (y0, y1, "render_asphalt"),
            (y1, half_width, "render_verge")]
    if tile is None:
        return [(a, b, m, False) for a, b, m in base]
    ta, tb = tile
    out = [(ta, tb, "render_asphalt", True)]
    for a, b, m in base:
        for lo, hi in ((a, min(b, ta)), (max(a, tb), b)):
            if hi - lo > 1e-6:
                out.append((lo, hi, m, False))
    return out


def ground_parts(road, lanes, x0: float, x1: float, half_width: float, tiles=(),
                 name: str = "render_ground") -> list[Part]:
    """The ground as thin boxes (tilted with the grade), their tops at the road plane: the
    verge right of the carriageway, the carriageway (asphalt, from SHOULDER outside the
    outermost lane lines), the verge left of it. They replace the drawn floor plane, so
    each pixel of ground is drawn once (an asphalt strip over the plane cost 4 ms a frame
    on llvmpipe). Along a rough section (its ``tiles``), the band the drawn tiles cover is
    lowered 1 cm below their lowest point instead, so that the tiles are the surface seen
    there."""
    ys = [y for y, _ in lanes] or [-1.75, 5.25]
    y0, y1 = min(ys) - SHOULDER, max(ys) + SHOULDER
    theta = math.atan(road.grade)
    c = math.cos(theta)
    quat = (math.cos(-theta / 2), 0.0, math.sin(-theta / 2), 0.0)
    spans = _spans(tiles)
    segments = [(x0, x1, None)]
    if spans:
        ra, rb = max(x0, min(s[0] for s in spans)), min(x1, max(s[1] for s in spans))
        tile = (min(s[2] for s in spans), max(s[3] for s in spans))
        segments = [(x0, ra, None), (ra, rb, tile), (rb, x1, None)]
    low = min(float(p.heights.min()) for p in tiles) - 0.01 if len(tiles) else 0.0
    out = []
    for k, (xa, xb, tile) in enumerate(segments):
        if xb - xa < 1e-6:
            continue
        xm = 0.5 * (xa + xb)
        for j, (ya, yb, material, lowered) in enumerate(_bands(y0, y1, half_width, tile)):
            top = low if lowered else 0.0
            out.append(Part(f"{name}_{k}_{j}", "box",
                            size=(0.5 * (xb - xa) / c, 0.5 * (yb - ya), 0.005),
                            pos=(xm, 0.5 * (ya + yb), road.grade * xm + (top - 0.005) / c),
                            quat=quat, rgba=(1, 1, 1, 1), material=material))
    return out


def _light_direction(elevation: float, azimuth: float) -> tuple[float, float, float]:
    el, az = math.radians(elevation), math.radians(azimuth)
    return (-math.cos(el) * math.cos(az), -math.cos(el) * math.sin(az), -math.sin(el))


def sun_direction() -> tuple[float, float, float]:
    """Unit vector the sun's light travels along (from the sun, downwards)."""
    return _light_direction(SUN_ELEVATION, SUN_AZIMUTH)


def fill_direction() -> tuple[float, float, float]:
    """Unit vector of the weak fill light (the sky opposite the sun: ahead and right), so
    that the car's front is not black to a camera ahead of it."""
    return _light_direction(FILL_ELEVATION, FILL_AZIMUTH)
