"""ISO 3888 severe lane-change tracks (part 1 double lane change, part 2 obstacle avoidance):
the geometry a scenario's ``[course]`` builds, the cones and the footprint test. The run's
evaluation against them (pass/fail, the highest passing speed) is vehicle.manoeuvres.iso3888.

Earth axes (vehicle.conventions): x along the track, y to the left; the track starts at
``x_start`` and lane 1 is centred on y = 0 (where the car starts). Lane widths from the
vehicle width w (``geometry.body_width``).

ISO 3888-1 (double lane change), sections 15, 30, 25, 25, 15, 15 m; gated sections 1
(width 1.1 w + 0.25), 3 (1.2 w + 0.25), 5 and 6 (1.3 w + 0.25). The lateral offset of
3.5 m is taken between the *right-hand* lane edges: lane 3's right edge lies 3.5 m to the
left of lane 1's, and lanes 5 and 6 share lane 1's right edge (as in the ISO 3888-1:2018
track drawing; some published implementations instead put 3.5 m between the lane centre
lines, ``offset_reference = "centre_line"``, which is 0.05 w narrower).

ISO 3888-2 (obstacle avoidance), sections 12, 13.5, 11, 12.5, 12 m; gated sections 1
(1.1 w + 0.25), 3 (w + 1) and 5 (1.3 w + 0.25, at least 3 m). Lane 3's right edge lies 1 m
to the left of lane 1's left edge; lane 5 shares lane 1's left edge (and so extends further
to the right). In part 2 the driver releases the accelerator at the entry of section 1
(:class:`vehicle.drivers.Release`); the result is the highest entry speed passed without a
cone strike.

Cones (:meth:`Track.cones`, data for the renderer: ``render(..., cones=track.cones())``)
stand on both edges of every gated section, at its two ends and evenly in between at most
``cone_spacing`` (3 m, our choice: the standards' drawings place discrete cones) apart. A cone
of base radius r stands r outside the lane edge (the lane is tangent to the cone bases);
r = 0 by default (cones as points on the edge).

Cone strikes: the vehicle footprint is the ``body_length`` x ``body_width`` rectangle of the
body shell (centred half way between the axles, vehicle/build.py) at the chassis position
and yaw of every output sample; a cone is struck when its base circle overlaps it. The
run passes when no cone is struck, the CG went through every gated section between its
edges (``gates_missed`` lists the sections it went round) and the car has left the last
section without spinning (|yaw| < 90 deg) or rolling over (|roll| < 45 deg).

The driver follows :meth:`Track.reference_line` (straight lines in the gated lanes joined by
half-cosine transitions, designed for the least peak curvature that keeps the footprint
0.1 m from the cones, :func:`design_line`) with a Stanley :class:`PathFollower` and a speed
controller (scenarios/iso3888_1_80kmh.toml, iso3888_2_60kmh.toml).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vehicle.drivers import Polyline

PART1_SECTIONS = (15.0, 30.0, 25.0, 25.0, 15.0, 15.0)
PART2_SECTIONS = (12.0, 13.5, 11.0, 12.5, 12.0)


@dataclass(frozen=True)
class Lane:
    """A gated section: x0 <= x <= x1 between the edges y_right < y_left."""

    section: int
    x0: float
    x1: float
    y_right: float
    y_left: float

    @property
    def width(self) -> float:
        return self.y_left - self.y_right

    @property
    def centre(self) -> float:
        return 0.5 * (self.y_left + self.y_right)


@dataclass
class Track:
    """A lane-change track: its sections, gated lanes and cones."""

    standard: str
    vehicle_width: float
    x_start: float
    sections: tuple
    lanes: tuple
    cone_spacing: float = 3.0
    cone_radius: float = 0.0
    vehicle_length: float = 4.5      # footprint for the line design (body_length)
    footprint_offset: float = 0.0    # body centre ahead of the CG [m], (a - b) / 2
    design_margin: float = 0.1       # m, cone clearance kept by the designed line

    @property
    def entry_x(self) -> float:
        return self.x_start

    @property
    def exit_x(self) -> float:
        return self.sections[-1][1]

    def cones(self) -> list[tuple[float, float]]:
        """Cone positions [(x, y), ...] (module docstring)."""
        pts = set()
        r = self.cone_radius
        for lane in self.lanes:
            n = int(math.ceil((lane.x1 - lane.x0) / self.cone_spacing - 1e-9)) + 1
            for x in np.linspace(lane.x0, lane.x1, n):
                pts.add((round(float(x), 6), round(lane.y_right - r, 6)))
                pts.add((round(float(x), 6), round(lane.y_left + r, 6)))
        return sorted(pts)

    def reference_line(self, ds: float = 0.25, run_in: float = 200.0,
                       run_out: float = 200.0) -> Polyline:
        """The line the driver follows (:func:`design_line`): in each gated lane a straight
        line offset from the lane centre, joined across the open sections by half-cosine
        transitions y = y_a + (y_b - y_a)(1 - cos(pi u)) / 2, u from 0 to 1 between x_a and
        x_b. Offsets and transition ends are chosen for the smallest peak curvature at which
        the car's footprint, placed on the line with the line's heading, keeps
        ``design_margin`` (0.1 m) from every cone."""
        pieces, y0 = design_line(self)
        return Polyline.from_function(lambda x: _line_y(x, pieces, y0),
                                      self.x_start - run_in, self.exit_x + run_out, ds)

    def lane_at(self, x: float) -> Lane | None:
        for lane in self.lanes:
            if lane.x0 <= x <= lane.x1:
                return lane
        return None


def _line_y(x, pieces, y0):
    y = y0
    for xa, xb, ya, yb in pieces:
        if x >= xb:
            y = yb
        elif x > xa:
            return ya + (yb - ya) * 0.5 * (1 - math.cos(math.pi * (x - xa) / (xb - xa)))
        else:
            return y
    return y


_DESIGNS: dict = {}


def design_line(track: "Track"):
    """(pieces, y0) of the reference line: ``pieces`` = [(x_a, x_b, y_a, y_b), ...] one per
    open section, ``y0`` the line's y before the first.

    A grid search (deterministic, cached per track): the line in each gated lane sits at the
    lane centre moved by 0, 1/4, 1/2 or 3/4 of the lane's slack ((lane width - w) / 2)
    towards the next lane change, and each transition may start up to 8 m before its open
    section and end up to 8 m after it (1 m steps). Of the candidates whose footprint keeps
    ``design_margin`` from the cones near the transition (footprint on the line, yawed to its
    heading), the one of least peak |y''| is taken; without any such candidate, the one of
    greatest clearance.
    """
    key = (track.standard, track.vehicle_width, track.x_start, track.sections, track.lanes,
           track.cone_spacing, track.cone_radius, track.vehicle_length,
           track.footprint_offset, track.design_margin)
    if key in _DESIGNS:
        return _DESIGNS[key]
    gates = _merged(track.lanes)
    cones = np.asarray(track.cones())
    w, L, xo = track.vehicle_width, track.vehicle_length, track.footprint_offset
    fractions = (0.0, 0.25, 0.5, 0.75)
    ext = np.arange(0.0, 8.01, 1.0)

    def target(k, frac, towards):
        g = gates[k]
        slack = max((g.width - w) / 2, 0.0)
        return g.centre + towards * frac * slack

    def score(xa, xb, ya, yb, near):
        xs = np.arange(xa - L, xb + L + 0.01, 0.25)
        u = np.clip((xs - xa) / (xb - xa), 0.0, 1.0)
        ys = ya + (yb - ya) * 0.5 * (1 - np.cos(np.pi * u))
        dy = (yb - ya) * 0.5 * np.pi / (xb - xa) * np.sin(np.pi * u)
        d = clearances(xs, ys, np.arctan(dy), near, L, w, xo, track.cone_radius)
        curv = abs(yb - ya) * 0.5 * (np.pi / (xb - xa)) ** 2
        return float(d.min()), curv

    def best_transition(k, ya_opts, yb_opts):
        a, b = gates[k], gates[k + 1]
        near = cones[(cones[:, 0] >= a.x0 - L) & (cones[:, 0] <= b.x1 + L)]
        best = None
        for ya in ya_opts:
            for yb in yb_opts:
                for e0 in ext:
                    for e1 in ext:
                        xa, xb = a.x1 - e0, b.x0 + e1
                        clear, curv = score(xa, xb, ya, yb, near)
                        ok = clear >= track.design_margin
                        rank = (0, curv) if ok else (1, -clear)
                        if best is None or rank < best[0]:
                            best = (rank, (xa, xb, ya, yb))
        return best

    total = None
    n = len(gates)
    for f_mid in fractions:
        # the middle lane (3888 lane 3) is approached and left towards lanes 1 and 5
        towards_mid = 1.0 if gates[0].centre > gates[1].centre else -1.0
        ymid = target(1, f_mid, towards_mid)
        first = best_transition(0, [target(0, f, math.copysign(1, gates[1].centre -
                                                                gates[0].centre))
                                    for f in fractions], [ymid])
        pieces, rank = [first[1]], [first[0]]
        if n > 2:
            last = best_transition(1, [ymid], [target(2, f, math.copysign(1, gates[1].centre -
                                                                         gates[2].centre))
                                              for f in fractions])
            pieces.append(last[1])
            rank.append(last[0])
        r = max(rank)
        if total is None or r < total[0]:
            total = (r, pieces)
    design = (total[1], total[1][0][2])
    _DESIGNS[key] = design
    return design


def _merged(lanes):
    """Adjacent gated sections of equal edges (3888-1 sections 5 and 6) as one lane."""
    out = []
    for lane in lanes:
        if out and abs(out[-1].x1 - lane.x0) < 1e-9 and out[-1].y_right == lane.y_right \
                and out[-1].y_left == lane.y_left:
            out[-1] = Lane(out[-1].section, out[-1].x0, lane.x1, lane.y_right, lane.y_left)
        else:
            out.append(lane)
    return out


def _bounds(lengths, x_start):
    edges = np.concatenate([[0.0], np.cumsum(lengths)]) + x_start
    return tuple((float(a), float(b)) for a, b in zip(edges[:-1], edges[1:]))


def double_lane_change(vehicle_width: float, x_start: float = 0.0, offset: float = 3.5,
                       offset_reference: str = "right_edge", **kw) -> Track:
    """ISO 3888-1 for a car of width ``vehicle_width`` [m] (module docstring)."""
    w = vehicle_width
    b1, b3, b5 = 1.1 * w + 0.25, 1.2 * w + 0.25, 1.3 * w + 0.25
    sec = _bounds(PART1_SECTIONS, x_start)
    r1 = -b1 / 2
    if offset_reference == "right_edge":
        r3, r5 = r1 + offset, r1
    elif offset_reference == "centre_line":
        r3, r5 = offset - b3 / 2, -b5 / 2
    else:
        raise ValueError(f"offset_reference = {offset_reference!r}: use 'right_edge' or "
                         "'centre_line'")
    lanes = (Lane(1, *sec[0], r1, r1 + b1), Lane(3, *sec[2], r3, r3 + b3),
             Lane(5, *sec[4], r5, r5 + b5), Lane(6, *sec[5], r5, r5 + b5))
    return Track("ISO 3888-1", w, x_start, sec, lanes, **kw)


def obstacle_avoidance(vehicle_width: float, x_start: float = 0.0, **kw) -> Track:
    """ISO 3888-2 for a car of width ``vehicle_width`` [m] (module docstring)."""
    w = vehicle_width
    b1, b3, b5 = 1.1 * w + 0.25, w + 1.0, max(1.3 * w + 0.25, 3.0)
    sec = _bounds(PART2_SECTIONS, x_start)
    l1 = b1 / 2
    r3 = l1 + 1.0
    lanes = (Lane(1, *sec[0], -b1 / 2, l1), Lane(3, *sec[2], r3, r3 + b3),
             Lane(5, *sec[4], l1 - b5, l1))
    return Track("ISO 3888-2", w, x_start, sec, lanes, **kw)


# -------------------------------------------------------------------------- footprint --
def footprint(x, y, yaw, length: float, width: float, x_offset: float = 0.0) -> np.ndarray:
    """Corners (n, 4, 2) of the body rectangle: front left, front right, rear right, rear
    left; centred ``x_offset`` ahead of (x, y) along the heading ``yaw``."""
    x, y, yaw = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (x, y, yaw))
    c, s = np.cos(yaw), np.sin(yaw)
    local = np.array([[length / 2, width / 2], [length / 2, -width / 2],
                      [-length / 2, -width / 2], [-length / 2, width / 2]])
    local[:, 0] += x_offset
    cx = x[:, None] + c[:, None] * local[:, 0] - s[:, None] * local[:, 1]
    cy = y[:, None] + s[:, None] * local[:, 0] + c[:, None] * local[:, 1]
    return np.stack([cx, cy], axis=-1)


def clearances(x, y, yaw, cones, length: float, width: float, x_offset: float = 0.0,
               cone_radius: float = 0.0) -> np.ndarray:
    """Signed distance (n_samples, n_cones) [m] from each cone's base circle to the body
    rectangle: negative when they overlap (a strike)."""
    x, y, yaw = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (x, y, yaw))
    cones = np.asarray(cones, dtype=float).reshape(-1, 2)
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    dx = cones[None, :, 0] - x[:, None]
    dy = cones[None, :, 1] - y[:, None]
    u = np.abs(c * dx + s * dy - x_offset) - length / 2
    v = np.abs(-s * dx + c * dy) - width / 2
    outside = np.hypot(np.maximum(u, 0.0), np.maximum(v, 0.0))
    inside = np.minimum(np.maximum(u, v), 0.0)
    return outside + inside - cone_radius


def cone_strikes(t, x, y, yaw, cones, length: float, width: float, x_offset: float = 0.0,
                 cone_radius: float = 0.0) -> list[dict]:
    """The cones struck: [{"cone": index, "x", "y", "time": first contact}, ...]."""
    d = clearances(x, y, yaw, cones, length, width, x_offset, cone_radius)
    hit = d < 0
    out = []
    for j in np.flatnonzero(hit.any(axis=0)):
        i = int(np.argmax(hit[:, j]))
        out.append({"cone": int(j), "x": float(cones[j][0]), "y": float(cones[j][1]),
                    "time": float(np.asarray(t)[i])})
    return out


# ------------------------------------------------------------------------- evaluation --
def track_for(spec: dict, vehicle_width: float, vehicle_length: float = 4.5,
              footprint_offset: float = 0.0) -> Track:
    """A track from a scenario's ``[course]`` table (type iso3888_1 or iso3888_2)."""
    kw = {k: float(spec[k]) for k in ("cone_spacing", "cone_radius", "design_margin")
          if k in spec}
    kw.update(vehicle_length=vehicle_length, footprint_offset=footprint_offset)
    x_start = spec.get("x_start", 30.0)
    w = spec.get("vehicle_width", vehicle_width)
    if spec["type"] == "iso3888_1":
        return double_lane_change(w, x_start, spec.get("offset", 3.5),
                                  spec.get("offset_reference", "right_edge"), **kw)
    return obstacle_avoidance(w, x_start, **kw)


__all__ = ["Lane", "Track", "design_line", "double_lane_change", "obstacle_avoidance",
           "footprint", "clearances", "cone_strikes", "track_for", "PART1_SECTIONS",
           "PART2_SECTIONS"]
