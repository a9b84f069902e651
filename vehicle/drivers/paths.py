"""Reference paths in the road plane for a path follower (vehicle.drivers.controllers):
:class:`ReferencePath`, a :class:`Polyline` through points and a :class:`Circle`.

Earth axes (vehicle.conventions): x forward at the start, y to the left; lateral distance
positive to the left of the direction of travel, curvature positive turning left.
"""
from __future__ import annotations

import math

import numpy as np


def _wrap(angle: float) -> float:
    """An angle brought into (-pi, pi]."""
    return math.atan2(math.sin(angle), math.cos(angle))


class ReferencePath:
    """A reference line in the road plane (earth axes, vehicle.conventions).

    ``project(x, y, hint)`` -> (s, e, heading, curvature): arc length of the nearest point,
    the signed lateral distance of (x, y) from the line (positive to the *left* of the
    direction of travel), and the line's heading [rad] and curvature [1/m, positive turning
    left] there. ``hint`` is an arc length near the answer (the follower's last one), which
    keeps the search local and stops it jumping to another part of the line.
    ``point(s)`` -> (x, y, heading, curvature).
    """

    def project(self, x: float, y: float, hint: float | None = None):  # pragma: no cover
        raise NotImplementedError

    def point(self, s: float):  # pragma: no cover
        raise NotImplementedError


class Polyline(ReferencePath):
    """A line through points (x_i, y_i), traversed in their order; straight beyond the ends.

    Curvature is the derivative of the heading along the arc length (central differences),
    so give points densely (``from_function`` samples every ``ds`` metres).
    """

    def __init__(self, x, y):
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if x.ndim != 1 or x.shape != y.shape or x.size < 2:
            raise ValueError("Polyline: x and y must be 1-D, of equal length >= 2")
        seg = np.hypot(np.diff(x), np.diff(y))
        if np.any(seg <= 0):
            raise ValueError("Polyline: consecutive points must differ")
        self.x, self.y = x, y
        self.s = np.concatenate([[0.0], np.cumsum(seg)])
        self.seg_heading = np.unwrap(np.arctan2(np.diff(y), np.diff(x)))
        # heading at the nodes: mean of the adjacent segments (ends: their segment)
        h = np.empty(x.size)
        h[0], h[-1] = self.seg_heading[0], self.seg_heading[-1]
        h[1:-1] = 0.5 * (self.seg_heading[:-1] + self.seg_heading[1:])
        self.heading = h
        self.curvature = np.gradient(h, self.s) if x.size > 2 else np.zeros(2)
        self.length = float(self.s[-1])

    @classmethod
    def from_function(cls, f, x0: float, x1: float, ds: float = 0.1) -> "Polyline":
        """The graph y = f(x) for x0 <= x <= x1, sampled every ``ds`` metres of x."""
        xs = np.linspace(x0, x1, int(math.ceil((x1 - x0) / ds)) + 1)
        return cls(xs, np.asarray([f(v) for v in xs], dtype=float))

    def point(self, s: float):
        if s <= 0.0 or s >= self.length:
            i, s_end = (0, 0.0) if s <= 0.0 else (-1, self.length)
            h = self.heading[i]
            d = s - s_end
            return (float(self.x[i] + d * math.cos(h)), float(self.y[i] + d * math.sin(h)),
                    float(h), 0.0)
        return (float(np.interp(s, self.s, self.x)), float(np.interp(s, self.s, self.y)),
                float(np.interp(s, self.s, self.heading)),
                float(np.interp(s, self.s, self.curvature)))

    def project(self, x: float, y: float, hint: float | None = None):
        n = self.x.size - 1
        if hint is None:
            lo, hi = 0, n
        else:
            k = int(np.clip(np.searchsorted(self.s, hint) - 1, 0, n - 1))
            lo, hi = max(0, k - 20), min(n, k + 200)
        x0, y0 = self.x[lo:hi], self.y[lo:hi]
        dx, dy = self.x[lo + 1:hi + 1] - x0, self.y[lo + 1:hi + 1] - y0
        L2 = dx * dx + dy * dy
        u = np.clip(((x - x0) * dx + (y - y0) * dy) / L2, 0.0, 1.0)
        d2 = (x0 + u * dx - x) ** 2 + (y0 + u * dy - y) ** 2
        j = int(np.argmin(d2))
        i = lo + j
        uj = float(u[j])
        # before the first or beyond the last point: continue the end segments straight on
        if i == 0 or i == n - 1:
            hseg = self.seg_heading[i]
            along = (x - self.x[i]) * math.cos(hseg) + (y - self.y[i]) * math.sin(hseg)
            seglen = self.s[i + 1] - self.s[i]
            if (i == 0 and along < 0) or (i == n - 1 and along > seglen):
                uj = along / seglen
        s = float(self.s[i] + uj * (self.s[i + 1] - self.s[i]))
        hseg = self.seg_heading[i]
        px, py = self.x[i] + uj * dx[j], self.y[i] + uj * dy[j]
        e = -(x - px) * math.sin(hseg) + (y - py) * math.cos(hseg)
        _, _, h, k = self.point(s)
        return s, float(e), h, k


class Circle(ReferencePath):
    """A circle of ``radius`` about (cx, cy), driven anticlockwise (``direction`` +1, a left
    turn) or clockwise (-1), arc length measured from the point at angle ``theta0``."""

    def __init__(self, radius: float, cx: float = 0.0, cy: float = 0.0, direction: int = 1,
                 theta0: float = -math.pi / 2):
        if not radius > 0:
            raise ValueError(f"Circle: radius = {radius} must be > 0")
        if direction not in (1, -1):
            raise ValueError(f"Circle: direction = {direction}: use +1 (left) or -1 (right)")
        self.radius, self.cx, self.cy = float(radius), float(cx), float(cy)
        self.direction, self.theta0 = direction, float(theta0)

    @classmethod
    def through(cls, x: float, y: float, heading: float, radius: float, direction: int):
        """The circle through (x, y) tangent to ``heading`` there, turning to ``direction``."""
        cx = x - direction * radius * math.sin(heading)
        cy = y + direction * radius * math.cos(heading)
        return cls(radius, cx, cy, direction, math.atan2(y - cy, x - cx))

    def point(self, s: float):
        th = self.theta0 + self.direction * s / self.radius
        return (self.cx + self.radius * math.cos(th), self.cy + self.radius * math.sin(th),
                th + self.direction * math.pi / 2, self.direction / self.radius)

    def project(self, x: float, y: float, hint: float | None = None):
        R, d = self.radius, self.direction
        th = math.atan2(y - self.cy, x - self.cx)
        s = d * R * (th - self.theta0)
        if hint is not None:  # the lap nearest the hint
            lap = 2 * math.pi * R
            s += lap * round((hint - s) / lap)
        dist = math.hypot(x - self.cx, y - self.cy)
        _, _, h, k = self.point(s)
        return s, d * (R - dist), h, k


__all__ = ["ReferencePath", "Polyline", "Circle"]
