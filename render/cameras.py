"""Camera rigs for replayed runs, and the pinhole geometry to project world points to pixels.

All cameras but ``driver`` are MuJoCo *free* cameras (lookat, distance, azimuth, elevation,
in degrees). MuJoCo's free camera looks along ``f = (cos el cos az, cos el sin az, sin el)``
from ``lookat - distance f``, with image up ``u = (-sin el cos az, -sin el sin az, cos el)``
and the vertical field of view ``model.vis.global_.fovy``; :func:`project` uses exactly that.

Kinds (:data:`CAMERAS`; :data:`NOTES` says which way each looks, for the frame's note). The
moving ones track the car at a distance set from its size (:class:`CarSize`, from the
vehicle parameters) so that it fills a given share of the picture (:data:`FILL`):

* ``chase``: behind the car, looking along its heading, the car's width about 34 % of the
  picture's. The look-at point is the car's CG; heading and height are low-pass filtered
  (time constants ``YAW_TAU``, ``Z_TAU``), so yaw and heave are seen, not followed.
* ``front``: the same from ahead, looking back at the car (its left is on the image right).
* ``side``: from the car's right (-y), square to the road, travelling with the car (look-at
  x = the car's x, y filtered): the car's length about 60 % of the picture, +x to the right.
* ``top``: from above, image right = +x, image up = +y (left); the car's length about 30 %
  of the picture's width; follows x, and y filtered.
* ``corner``: the wheels of one side (the hump side, :func:`hump_side`), from outside and
  ahead of them, a little above hub height, looking back along the car at 30 deg: both
  wheels, their arches, travel and contact patches in view.
* ``trackside``: a fixed camera square to the road on the right, far enough to see the car's
  whole path of the rendered interval (the car crosses the picture left to right).
* ``wheel``: close-up of the front-left wheel from outside, a little ahead of it.
* ``driver``: the car's fixed ``driver`` camera (the visual model's).

Filters are first-order, ``s += (1 - exp(-dt / tau)) (target - s)``, started at the first
frame's value, so the same frames give the same pictures.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

CAMERAS = ("chase", "side", "front", "top", "corner", "trackside", "wheel", "driver")
YAW_TAU = 0.35   # s
Z_TAU = 0.6      # s
Y_TAU = 0.6      # s, lateral follow of the side and top views
#: share of the picture's width the car fills: (which size, share)
FILL = {"chase": ("width", 0.34), "front": ("width", 0.34), "side": ("length", 0.60),
        "top": ("length", 0.30)}
ELEVATION = {"chase": -9.0, "front": -8.0, "side": -6.0, "top": -90.0, "corner": -10.0,
             "wheel": -2.0, "trackside": -4.0}
CORNER_ANGLE = 30.0     # deg, the corner camera's view off square to the car's side
CORNER_FILL = 0.62      # share of the picture's width the two wheels of a side fill
WHEEL_DISTANCE = 2.2    # m
NOTES = {
    "chase": "chase: from behind, looking forward",
    "front": "front: from ahead, looking back (car's left on image right)",
    "side": "side: from the car's right, forward = image right",
    "top": "top: from above, forward = right, left = up",
    "corner": "corner: {side} wheels from outside, ahead, looking back",
    "trackside": "trackside: fixed, from the right of the road, forward = right",
    "wheel": "wheel: front-left wheel from outside",
    "driver": "driver: from the driver's seat, looking forward",
}


@dataclass(frozen=True)
class CarSize:
    """What the cameras frame [m]: body length and width, wheelbase, wheel radius, and the
    x of the body's middle from the sprung CG (forward +)."""

    length: float = 4.5
    width: float = 1.8
    wheelbase: float = 2.7
    wheel_radius: float = 0.32
    x_mid: float = 0.0

    @classmethod
    def of(cls, params, wheel_radius: float) -> "CarSize":
        g = params.raw["geometry"]
        return cls(float(g["body_length"]), float(g["body_width"]), float(params.wheelbase),
                   float(wheel_radius), 0.5 * float(params.a - params.b))


def hump_side(road) -> int:
    """+1 (left) or -1 (right): the side of the car whose wheels cross the road's features
    (a split hump's band; the left when they span both tracks or there are none)."""
    left = right = 0
    for f in getattr(road, "features", ()):
        lo, hi = float(f.y_min), float(f.y_max)
        left += hi > 0.25
        right += lo < -0.25
    return -1 if right > left else 1


def camera_frame(lookat, distance: float, azimuth: float, elevation: float):
    """(position, forward, up) of a MuJoCo free camera, angles in degrees."""
    az, el = math.radians(azimuth), math.radians(elevation)
    f = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    u = np.array([-math.sin(el) * math.cos(az), -math.sin(el) * math.sin(az), math.cos(el)])
    return np.asarray(lookat, float) - distance * f, f, u


def project(points, cam, width: int, height: int, fovy: float = 45.0) -> np.ndarray:
    """Pixel coordinates (column, row; row 0 at the top) of world ``points`` (n, 3) seen by
    the free camera ``cam`` (an MjvCamera or a dict with lookat/distance/azimuth/elevation)
    in a ``width`` x ``height`` image with vertical field of view ``fovy`` [deg]."""
    get = (lambda k: cam[k]) if isinstance(cam, dict) else (lambda k: getattr(cam, k))
    pos, f, u = camera_frame(get("lookat"), get("distance"), get("azimuth"), get("elevation"))
    r = np.cross(f, u)
    p = np.atleast_2d(np.asarray(points, float)) - pos
    xc, yc, zc = p @ r, p @ u, p @ f
    fpx = 0.5 * height / math.tan(math.radians(fovy) / 2)
    return np.column_stack([0.5 * width + fpx * xc / zc, 0.5 * height - fpx * yc / zc])


def _filt(s: dict, key: str, target: float, dt: float, tau: float) -> float:
    if key not in s:
        s[key] = target
    else:
        s[key] += (1.0 - math.exp(-dt / tau)) * (target - s[key])
    return s[key]


def framing_distance(kind: str, size: CarSize, fovy: float, aspect: float) -> float:
    """Distance [m] from the look-at point (the CG) at which the car fills FILL[kind] of the
    picture's width (chase, front: its width, seen from its end; side, top: its length)."""
    tan_h = math.tan(math.radians(fovy) / 2) * aspect
    which, share = FILL[kind]
    if which == "width":     # the near end of the body is half a length nearer
        return 0.5 * size.length + size.width / (2 * tan_h * share)
    return size.length / (2 * tan_h * share) + (0.5 * size.width if kind == "side" else 1.5)


def corner_distance(size: CarSize, fovy: float, aspect: float) -> float:
    """Distance [m] at which a side's two wheels (the wheelbase seen CORNER_ANGLE off square,
    plus a wheel diameter) fill CORNER_FILL of the picture's width."""
    tan_h = math.tan(math.radians(fovy) / 2) * aspect
    span = size.wheelbase * math.cos(math.radians(CORNER_ANGLE)) + 4 * size.wheel_radius
    return span / (2 * tan_h * CORNER_FILL)


class CameraRig:
    """Per-frame MjvCamera of one kind; ``update(pos, yaw, wheels)`` in frame order, with
    ``wheels`` the world positions (4, 3) of the wheel centres (fl, fr, rl, rr)."""

    def __init__(self, kind: str, model, fps: float, path_xy: np.ndarray | None = None,
                 aspect: float = 4 / 3, distance: float | None = None,
                 elevation: float | None = None, size: CarSize | None = None,
                 side: int = 1):
        import mujoco

        if kind not in CAMERAS:
            raise ValueError(f"camera {kind!r}: choose one of {', '.join(CAMERAS)}")
        self.kind = kind
        self.dt = 1.0 / fps
        self.state: dict = {}
        self.cam = mujoco.MjvCamera()
        self.fovy = float(model.vis.global_.fovy)
        self.size = size or CarSize()
        self.side = 1 if side >= 0 else -1
        self.note = NOTES[kind].format(side="left" if self.side > 0 else "right")
        self.elevation = elevation if elevation is not None else ELEVATION.get(kind)
        if kind in FILL:
            d0 = framing_distance(kind, self.size, self.fovy, aspect)
        elif kind == "corner":
            d0 = corner_distance(self.size, self.fovy, aspect)
        else:
            d0 = WHEEL_DISTANCE
        self.distance = distance if distance is not None else d0
        if kind == "driver":
            cid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, "car/driver")
            if cid < 0:
                raise ValueError("this model has no driver camera")
            self.cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
            self.cam.fixedcamid = cid
            return
        self.cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        if kind == "trackside":
            if path_xy is None or len(path_xy) == 0:
                raise ValueError("the trackside camera needs the car's path to frame it")
            x0, x1 = float(np.min(path_xy[:, 0])), float(np.max(path_xy[:, 0]))
            y0, y1 = float(np.min(path_xy[:, 1])), float(np.max(path_xy[:, 1]))
            half_w = 0.5 * (x1 - x0) + 0.5 * self.size.length + 1.0
            hfov = 2 * math.atan(math.tan(math.radians(self.fovy) / 2) * aspect)
            dist = max(10.0, half_w / math.tan(hfov / 2)) + 0.5 * (y1 - y0)
            self.distance = distance if distance is not None else dist
            self.cam.lookat[:] = [0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.6]
            self.cam.distance, self.cam.azimuth = self.distance, 90.0
            self.cam.elevation = self.elevation

    def update(self, pos: np.ndarray, yaw: float, wheels: np.ndarray | None = None):
        k, s, dt, cam = self.kind, self.state, self.dt, self.cam
        if k in ("driver", "trackside"):
            return cam
        yaw_s = math.degrees(_filt(s, "yaw", yaw, dt, YAW_TAU))
        z_s = _filt(s, "z", float(pos[2]), dt, Z_TAU)
        cam.distance, cam.elevation = self.distance, self.elevation
        if k == "chase":
            cam.lookat[:] = [pos[0], pos[1], z_s]
            cam.azimuth = yaw_s
        elif k == "front":
            cam.lookat[:] = [pos[0], pos[1], z_s]
            cam.azimuth = yaw_s + 180.0
        elif k == "side":
            y_s = _filt(s, "y", float(pos[1]), dt, Y_TAU)
            cam.lookat[:] = [pos[0], y_s, z_s]
            cam.azimuth = 90.0
        elif k == "top":
            y_s = _filt(s, "y", float(pos[1]), dt, Y_TAU)
            cam.lookat[:] = [pos[0], y_s, 0.0]
            cam.azimuth = 90.0
        elif k == "corner":
            w = np.asarray(wheels, float) if wheels is not None else np.tile(pos, (4, 1))
            pair = w[[0, 2]] if self.side > 0 else w[[1, 3]]
            mid = pair.mean(axis=0)
            zc = _filt(s, "zc", float(mid[2]), dt, Z_TAU)
            cam.lookat[:] = [mid[0], mid[1], zc]
            cam.azimuth = yaw_s - self.side * (90.0 + CORNER_ANGLE)
        elif k == "wheel":
            w = pos if wheels is None else np.asarray(wheels, float)[0]
            cam.lookat[:] = w
            cam.azimuth = yaw_s - 110.0
        return cam
