"""Roads: a plane (optionally on a grade) plus speed humps, as analytic functions and as
MuJoCo heightfields built from them.

Frame: earth axes of vehicle.conventions (x along the road, y left, z up), SI units.

A road is ``z(x, y) = grade * x + sum of features``. Features (all 0 outside their extent):

* ``round_top``: circular arc of chord ``length`` and ``height`` (UK round-top hump);
* ``sinusoidal``: (h/2)(1 - cos(2 pi u / L));  ``parabolic``: 4 h (u/L)(1 - u/L);
* ``flat_top``: a table, ramps of ``ramp_length`` up and down around a plateau;
* ``step``: rises by ``height`` over ``ramp_length`` (0.002 m if not given) and stays up.

``u = x - x_start``. A feature may cover only a lateral band ``y_min <= y <= y_max`` (a split
hump that one wheel track crosses); its sides then fall to zero over ``edge_ramp`` metres so
that the surface stays continuous.

A road may also carry a rough section (``roughness``: vehicle.roughness, ISO 8608 random
profiles on two correlated wheel tracks) added on top of the plane and the features; its
own module builds its heightfield tiles, which come after the features' patches.

Each feature becomes one MuJoCo heightfield patch whose grid spacing is refined until the
bilinear surface differs from the analytic one by at most ``tolerance`` (1 mm by default),
checked on a grid eight times finer. The contact pipeline reads the heights back from the
compiled MjModel (vehicle.contact), so MuJoCo's heightfield is the road the tyres see.
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, replace

import numpy as np

from vehicle.heightfield import HeightfieldPatch
from vehicle.roughness import HEIGHTFIELD_TOLERANCE, Roughness
from vehicle.roughness import from_dict as _roughness_from_dict
from vehicle.roughness import SPECTRAL_SPACING
from vehicle.userio import finite_number

FEATURE_TYPES = ("round_top", "sinusoidal", "parabolic", "flat_top", "step")
#: The most heightfield cells a road may need (all its features; a split hump needs ~24 000).
#: The refinement checks each patch on a grid 64 times finer, so this also bounds its time
#: and memory (16 million check points).
MAX_CELLS = 250_000
#: Plausible ranges (lo, hi) of the numbers of a road and its features [m, or 1 for grade and
#: friction]; lo is excluded where a quantity must be > 0 (module docstring).
FEATURE_RANGES = {"x_start": (-1e5, 1e5), "length": (0.0, 1e4), "height": (-1.0, 1.0),
                  "ramp_length": (0.0, 1e3), "edge_ramp": (0.0, 10.0)}
ROAD_RANGES = {"grade": (-0.5, 0.5), "friction": (0.0, 3.0), "width": (0.5, 1000.0),
               "tolerance": (1e-4, 0.05), "length": (1.0, 1e5)}
_POSITIVE = {"length", "edge_ramp", "friction"}
#: The most harmonics of a rough section's series (vehicle.roughness; 1000 m at 10 cycles/m:
#: 10 000)
MAX_HARMONICS = 5_000_000


class RoadError(ValueError):
    """An invalid road or feature; the message names the key, the value and the valid range."""


def _number(name: str, v, lo: float, hi: float, allow_inf: bool = False) -> float:
    """``v`` as a float within [lo, hi] (lo excluded for the _POSITIVE names)."""
    short = name.rsplit(".", 1)[-1]
    if allow_inf and isinstance(v, float) and math.isinf(v):
        return v
    v = finite_number(v, name, RoadError)
    below = v <= lo if short in _POSITIVE else v < lo
    if below or v > hi:
        rng = f"{'(' if short in _POSITIVE else '['}{lo:g}, {hi:g}]"
        raise RoadError(f"{name} = {v:g} must lie in {rng} m" if short not in (
            "grade", "friction") else f"{name} = {v:g} must lie in {rng}")
    return v


@dataclass(frozen=True)
class Feature:
    """One hump or step. Lengths in m."""

    type: str
    x_start: float
    length: float
    height: float
    ramp_length: float = 0.0          # flat_top and step only
    y_min: float = -math.inf
    y_max: float = math.inf
    edge_ramp: float = 0.3            # m, lateral fall-off of a split hump (1:4 at 75 mm)

    def __post_init__(self):
        if self.type not in FEATURE_TYPES:
            raise RoadError(f"road feature type {self.type!r:.40}: valid types are "
                            f"{', '.join(FEATURE_TYPES)}")
        for name, (lo, hi) in FEATURE_RANGES.items():
            object.__setattr__(self, name, _number(f"{self.type}.{name}", getattr(self, name),
                                                   lo, hi))
        for name in ("y_min", "y_max"):
            object.__setattr__(self, name, _number(f"{self.type}.{name}", getattr(self, name),
                                                   -100.0, 100.0, allow_inf=True))
        if self.height == 0:
            raise RoadError(f"road feature {self.type}: height = 0 m: give a non-zero height "
                            "(negative for a dip)")
        if self.type == "flat_top" and not 0 < 2 * self.ramp_length < self.length:
            raise RoadError(f"flat_top: need 0 < 2 ramp_length ({self.ramp_length}) < length "
                            f"({self.length})")
        if not self.y_min < self.y_max:
            raise RoadError(f"road feature: y_min = {self.y_min} must be < y_max = "
                            f"{self.y_max}")

    @property
    def x_end(self) -> float:
        return self.x_start + self.length

    def profile(self, u: np.ndarray) -> np.ndarray:
        """Height along the feature, ``u`` measured from x_start; 0 outside [0, length]."""
        u = np.asarray(u, dtype=float)
        L, h = self.length, self.height
        inside = (u >= 0) & (u <= L)
        if self.type == "round_top":
            r = (L * L / (8 * abs(h)) + abs(h) / 2)
            z = np.sqrt(np.maximum(r * r - (u - L / 2) ** 2, 0.0)) - (r - abs(h))
            z = np.sign(h) * np.maximum(z, 0.0)
        elif self.type == "sinusoidal":
            z = 0.5 * h * (1 - np.cos(2 * np.pi * u / L))
        elif self.type == "parabolic":
            z = 4 * h * (u / L) * (1 - u / L)
        elif self.type == "flat_top":
            ramp = self.ramp_length
            z = h * np.clip(np.minimum(u, L - u) / ramp, 0.0, 1.0)
        else:  # step
            ramp = self.ramp_length if self.ramp_length > 0 else 0.002
            z = h * np.clip(u / ramp, 0.0, 1.0)
            return np.where(u >= 0, z, 0.0)
        return np.where(inside, z, 0.0)

    def lateral(self, y: np.ndarray) -> np.ndarray:
        """Lateral weight in [0, 1]: 1 inside the band, falling to 0 over edge_ramp."""
        y = np.asarray(y, dtype=float)
        if math.isinf(self.y_min) and math.isinf(self.y_max):
            return np.ones_like(y)
        e = self.edge_ramp
        lo = np.clip((y - (self.y_min - e)) / e, 0, 1) if math.isfinite(self.y_min) else 1.0
        hi = np.clip(((self.y_max + e) - y) / e, 0, 1) if math.isfinite(self.y_max) else 1.0
        return np.minimum(lo, hi) * np.ones_like(y)

    def height_at(self, x, y) -> np.ndarray:
        return self.profile(np.asarray(x) - self.x_start) * self.lateral(y)


@dataclass(frozen=True)
class Road:
    """A road: plane on ``grade`` (rise per metre along x) plus features; ``friction`` is the
    road friction scale handed to the tyre model (1 = the tyre data's own surface)."""

    features: tuple[Feature, ...] = ()
    grade: float = 0.0
    friction: float = 1.0
    width: float = 8.0                # m, lateral extent of heightfield patches (|y| <= w/2)
    tolerance: float = HEIGHTFIELD_TOLERANCE  # m, max heightfield error vs the analytic road
    length: float = 400.0             # m, drawn length of the plane
    roughness: Roughness | None = None  # an ISO 8608 rough section (vehicle.roughness)

    def __post_init__(self):
        for name, (lo, hi) in ROAD_RANGES.items():
            object.__setattr__(self, name, _number(f"road.{name}", getattr(self, name), lo, hi))
        feats = self.features
        if isinstance(feats, (str, bytes, dict)) or not hasattr(feats, "__iter__"):
            raise RoadError(f"road.features = {feats!r:.40} must be a list of features")
        object.__setattr__(self, "features", tuple(feats))
        for i, f in enumerate(self.features):
            if not isinstance(f, Feature):
                raise RoadError(f"road.features[{i}] = {f!r:.40} must be a Feature")
        if self.roughness is not None:
            if not isinstance(self.roughness, Roughness):
                raise RoadError(f"road.roughness = {self.roughness!r:.40} must be a "
                                "vehicle.roughness.Roughness")
            _check_roughness_size(self.roughness)
            if self.roughness.tolerance != self.tolerance:
                object.__setattr__(self, "roughness", replace(self.roughness,
                                                              tolerance=self.tolerance))
        spans = sorted((f.x_start, f.x_end) for f in self.features if f.type != "step")
        for (a0, a1), (b0, b1) in zip(spans, spans[1:]):
            if b0 < a1:
                raise RoadError(f"road features overlap along x ([{a0}, {a1}] and "
                                f"[{b0}, {b1}])")
        total = 0
        for i, f in enumerate(self.features):
            cells = estimate_cells(f, self.width, self.tolerance)
            total += cells
            if total > MAX_CELLS:
                raise RoadError(
                    f"road.features[{i}] ({f.type}, {f.length:g} m long, x_start = "
                    f"{f.x_start:g} m) needs at least {cells:.3g} heightfield cells at "
                    f"road.tolerance = {self.tolerance:g} m"
                    f"{'' if cells == total else f' ({total:.3g} for the road so far)'}, over "
                    f"the cap of {MAX_CELLS:.3g}: shorten the feature or raise road.tolerance")

    def height(self, x, y) -> np.ndarray:
        """Analytic road height z(x, y) [m]; arrays broadcast."""
        x = np.asarray(x, dtype=float)
        z = self.grade * x + np.zeros(np.broadcast(x, np.asarray(y)).shape)
        for f in self.features:
            z = z + f.height_at(x, y)
        if self.roughness is not None:
            z = z + self.roughness.height(x, y)
        return z

    def tile_index(self) -> tuple[int, float, float]:
        """(tiles, first tile's x, tile length) of the rough section: its patches are the
        last ``tiles`` of :func:`patches`, indexed from x by the tyre kernel."""
        return self.roughness.tile_index() if self.roughness is not None else (0, 0.0, 1.0)


def _check_roughness_size(r: Roughness) -> None:
    """A rough section's size estimated before anything is built: its heightfield nodes
    (the finest start spacing, 1 / (8 n_max) or 0.1 m, over its length, four rows) within
    its own node cap, and its harmonics (n_max x period) within :data:`MAX_HARMONICS`."""
    dx = min(0.1, SPECTRAL_SPACING / r.n_max)
    nodes = (r.length / dx + 1) * 4
    if nodes > r.max_nodes:
        raise RoadError(f"road.roughness: length = {r.length:g} m at n_max = {r.n_max:g} "
                        f"cycles/m needs at least {nodes:.3g} heightfield nodes, over the cap "
                        f"of {r.max_nodes:.3g}: shorten the rough section or lower n_max")
    harmonics = r.n_max * r.effective_period
    if harmonics > MAX_HARMONICS:
        raise RoadError(f"road.roughness: period = {r.effective_period:g} m at n_max = "
                        f"{r.n_max:g} cycles/m gives {harmonics:.3g} harmonics, over the cap "
                        f"of {MAX_HARMONICS:.3g}: shorten the period or lower n_max")


def _grid_for(feature: Feature, width: float, nx: int, ny: int):
    x = np.linspace(feature.x_start - 0.05, feature.x_end + 0.05 if feature.type != "step"
                    else feature.x_start + max(feature.ramp_length, 0.002) + 1.0, nx)
    y_lo = max(-width / 2, feature.y_min - feature.edge_ramp - 0.05)
    y_hi = min(width / 2, feature.y_max + feature.edge_ramp + 0.05)
    y = np.linspace(y_lo, y_hi, ny)
    return x, y


def bilinear(xg: np.ndarray, yg: np.ndarray, heights: np.ndarray, x, y) -> np.ndarray:
    """Bilinear interpolation on a regular grid (the same rule as the contact kernel)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    dx = xg[1] - xg[0]
    dy = yg[1] - yg[0]
    fx = np.clip((x - xg[0]) / dx, 0, len(xg) - 1 - 1e-9)
    fy = np.clip((y - yg[0]) / dy, 0, len(yg) - 1 - 1e-9)
    i = np.floor(fx).astype(int)
    j = np.floor(fy).astype(int)
    tx = fx - i
    ty = fy - j
    h00 = heights[j, i]
    h01 = heights[j, i + 1]
    h10 = heights[j + 1, i]
    h11 = heights[j + 1, i + 1]
    return (h00 * (1 - tx) * (1 - ty) + h01 * tx * (1 - ty) + h10 * (1 - tx) * ty
            + h11 * tx * ty)


def estimate_cells(feature: Feature, width: float, tolerance: float) -> int:
    """About the cells :func:`make_patch` needs (half of it, so as not to refuse a road it
    would build): along x, the start spacing or the one at which the bilinear error reaches
    the target at the profile's largest curvature k (k dx^2 / 8 = 0.9 tolerance) or at its
    kinks (a slope change s across a cell: s dx / 4); across a split band, the same at its
    edge ramps (slope h / edge_ramp)."""
    span_x = feature.length + 0.1 if feature.type != "step" else max(feature.ramp_length,
                                                                       0.002) + 1.05
    h, L = abs(feature.height), feature.length
    target = 0.9 * tolerance
    curvature = {"round_top": 1.0 / (L * L / (8 * h) + h / 2) if h else 0.0,
                 "sinusoidal": 2 * math.pi ** 2 * h / (L * L), "parabolic": 8 * h / (L * L)
                 }.get(feature.type, 0.0)
    kink_slope = {"parabolic": 4 * h / L, "round_top": 0.0}.get(feature.type, 0.0)
    if feature.type in ("flat_top", "step"):
        kink_slope = h / max(feature.ramp_length if feature.ramp_length > 0 else 0.002, 1e-9)
    dx = min(0.1, span_x / 8)
    if curvature > 0:
        dx = min(dx, math.sqrt(8 * target / curvature))
    if kink_slope > 0:
        dx = min(dx, 2 * 4 * target / kink_slope)
    lateral = not (math.isinf(feature.y_min) and math.isinf(feature.y_max))
    ny = 2
    if lateral:
        dy = min(0.1, width / 8, 2 * 4 * target * feature.edge_ramp / h)
        ny = int(math.ceil(width / dy)) + 1
    return (int(math.ceil(span_x / dx)) + 1) * ny


def make_patch(feature: Feature, width: float = 8.0, tolerance: float = 1e-3,
               max_cells: int = MAX_CELLS) -> HeightfieldPatch:
    """The coarsest heightfield within ``tolerance`` of the feature (see module docstring).

    The spacings along x and y are refined separately (by 1.5 each time) against the error
    measured along lines of constant y and constant x, until the error over a grid eight
    times finer (plus the profile's kinks) is below 0.9 ``tolerance``.
    """
    span_x = feature.length + 0.1 if feature.type != "step" else max(feature.ramp_length,
                                                                       0.002) + 1.05
    lateral_split = not (math.isinf(feature.y_min) and math.isinf(feature.y_max))

    def grid(nx, ny):
        xg, yg = _grid_for(feature, width, nx, ny)
        return xg, yg, feature.height_at(*np.meshgrid(xg, yg))

    def kinks(lo, hi, values):
        return [v for v in values if lo < v < hi]

    ramp = feature.ramp_length if feature.ramp_length > 0 else (
        0.002 if feature.type == "step" else 0.0)
    x_kinks = [feature.x_start, feature.x_end, feature.x_start + ramp, feature.x_end - ramp]
    y_kinks = [feature.y_min, feature.y_max, feature.y_min - feature.edge_ramp,
               feature.y_max + feature.edge_ramp]

    def error(nx, ny):
        """Max error along x (at grid y), along y (at grid x), and over the whole patch."""
        xg, yg, heights = grid(nx, ny)
        xf = np.union1d(np.linspace(xg[0], xg[-1], 8 * (nx - 1) + 1), kinks(xg[0], xg[-1], x_kinks))
        yf = (np.union1d(np.linspace(yg[0], yg[-1], 8 * (ny - 1) + 1),
                         kinks(yg[0], yg[-1], y_kinks)) if ny > 2 else yg)

        def err(xs, ys):
            xx, yy = np.meshgrid(xs, ys)
            return np.max(np.abs(bilinear(xg, yg, heights, xx, yy) - feature.height_at(xx, yy)))

        return err(xf, yg), err(xg, yf), err(xf, yf)

    target = 0.9 * tolerance  # margin for points between the check points
    dx = min(0.1, span_x / 8)
    dy = min(0.1, width / 8)
    for _ in range(80):
        nx = int(math.ceil(span_x / dx)) + 1
        ny = int(math.ceil(width / dy)) + 1 if lateral_split else 2
        if nx * ny > max_cells:
            raise RoadError(f"road feature {feature.type} ({feature.length:g} m long, x_start "
                            f"= {feature.x_start:g} m) needs more than {max_cells:.3g} "
                            f"heightfield cells for a {tolerance * 1000:.3g} mm heightfield: "
                            "shorten the feature or raise road.tolerance")
        ex, ey, exy = error(nx, ny)
        if exy <= target:
            break
        if ex > target:
            dx /= 1.5
        if ey > target:
            dy /= 1.5
        if ex <= target and ey <= target:
            dx /= 1.2
            dy /= 1.2
    xg, yg, heights = grid(nx, ny)
    rx = (xg[-1] - xg[0]) / 2
    ry = (yg[-1] - yg[0]) / 2
    return HeightfieldPatch(x0=float(xg[0]), y0=float(yg[0]), rx=float(rx), ry=float(ry),
                            heights=heights)


def patches(road: Road) -> list[HeightfieldPatch]:
    """One heightfield patch per feature of the road, then the rough section's tiles."""
    out = []
    for i, f in enumerate(road.features):
        try:
            out.append(make_patch(f, road.width, road.tolerance))
        except RoadError as exc:
            raise RoadError(f"road.features[{i}]: {exc}") from None
    if road.roughness is not None:
        out += road.roughness.patches()
    return out


def from_dict(d: dict, where: str = "road") -> Road:
    """A road from a scenario's ``[road]`` table (``features`` a list of tables); errors are
    RoadError starting with ``where`` and naming the key (``road.features[1].height``)."""
    if not isinstance(d, dict):
        raise RoadError(f"{where}: [road] must be a table")
    d = dict(d)
    allowed = {"features", "grade", "friction", "width", "tolerance", "length", "roughness"}
    for key in d:
        if key not in allowed:
            near = difflib.get_close_matches(key, allowed, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise RoadError(f"{where}: unknown key {key!r:.40}{hint}; valid: "
                            f"{', '.join(sorted(allowed))}")
    feats = []
    fields = {"type", "x_start", "length", "height", "ramp_length", "y_min", "y_max", "edge_ramp"}
    given = d.pop("features", [])
    if not isinstance(given, list):
        raise RoadError(f"{where}: road.features = {given!r:.40} must be a list of tables, "
                        "e.g. [{ type = 'round_top', x_start = 10, length = 3.7, height = "
                        "0.075 }]")
    for i, fd in enumerate(given):
        if not isinstance(fd, dict):
            raise RoadError(f"{where}: road.features[{i}] = {fd!r:.40} must be a table "
                            f"with keys {', '.join(sorted(fields))}")
        unknown = set(fd) - fields
        if unknown:
            raise RoadError(f"{where}: road.features[{i}]: unknown key(s) {sorted(unknown)}; "
                            f"valid: {', '.join(sorted(fields))}")
        missing = {"type", "x_start", "length", "height"} - set(fd)
        if missing:
            raise RoadError(f"{where}: road.features[{i}]: missing {sorted(missing)}")
        try:
            feats.append(Feature(**fd))
        except (RoadError, TypeError) as exc:
            raise RoadError(f"{where}: road.features[{i}]: {exc}") from None
    if "roughness" in d:
        try:
            d["roughness"] = _roughness_from_dict(d["roughness"], "road.roughness")
        except (ValueError, TypeError) as exc:
            raise RoadError(f"{where}: {exc}") from None
    try:
        return Road(features=tuple(feats), **d)
    except RoadError as exc:
        raise RoadError(f"{where}: {exc}") from None
