"""Pieces every car builder shares (vehicle.build's equivalent corners, vehicle.linkage's
corners, the tyre rig): the steer servo's actuator parameters and the drawn wheel. Below the
builders, so that the linkage corners need not import the car builder that builds them."""
from __future__ import annotations

import math

from vehicle import names

#: rotation taking a cylinder's z axis onto the wheel's spin axis y
_Z_TO_Y = (math.sqrt(0.5), -math.sqrt(0.5), 0.0, 0.0)


def steer_servo(stiffness: float, damping: float, scale: float = 1.0, offset: float = 0.0):
    """The steer servo's (kind, gain, bias) for a steering system of ``stiffness`` [N m/rad]
    and ``damping`` [N m s/rad] at the road wheel, acting on a coordinate q that moves
    ``1 / scale`` per radian of steer (1 for the steer hinge; a tie rod's length: scale =
    the road-wheel angle per metre of tie rod), about ``offset`` (q's design value): force
    k (offset + ctrl - q) - c dq/dt with k = stiffness scale^2, c = damping scale^2."""
    k, c = stiffness * scale ** 2, damping * scale ** 2
    return "steer_servo", k, (k * offset, -k, -c)


def add_wheel_visual(spec, wheel, prefix: str, radius: float, width: float,
                     alpha: float = 1.0) -> None:
    """The drawn tyre, rim and spoke of a wheel body (classes tyre, rim, spoke)."""
    cls = spec.find_default
    for part, size in ((names.TYRE_GEOM, [radius, width / 2]),
                       (names.RIM_GEOM, [0.62 * radius, width / 2 + 0.002]),
                       (names.SPOKE_GEOM, [0.6 * radius, width / 2 + 0.004, 0.05 * radius])):
        g = wheel.add_geom(cls(part), name=names.full(prefix, part), size=size + [0] * (
            3 - len(size)), quat=list(_Z_TO_Y) if part != names.SPOKE_GEOM else [1, 0, 0, 0])
        if alpha < 1.0 and part != names.SPOKE_GEOM:
            g.rgba[3] = alpha
