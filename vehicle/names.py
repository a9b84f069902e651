"""Every MJCF name the library relies on, in one module.

A car attached to a scene under prefix ``car`` has, for corner ``fl``:
``car/chassis``, ``car/fl/upright`` (suspension slide and, in front, the steer hinge),
``car/fl/wheel`` (spin hinge), joints ``car/fl/suspension``, ``car/fl/steer``,
``car/fl/spin``; tendons ``car/arb_front``, ``car/arb_rear``; equalities ``car/steer_fl``
(``car/fl/tie_rod`` on a linkage corner);
actuators ``car/drive_fl`` and the tyre relaxation states ``car/relax_fl_x``, ``..._y``.
Corner names and order: vehicle.conventions.CORNERS.
"""
from __future__ import annotations

CHASSIS = "chassis"
CHASSIS_FRONT = "chassis_front"      # the front part of a torsionally flexible body
TWIST_JOINT = "body_twist"           # its hinge about the body x axis
UPRIGHT = "upright"
WHEEL = "wheel"
SUSPENSION_JOINT = "suspension"
STEER_JOINT = "steer"
SPIN_JOINT = "spin"
CORNER_SITE = "corner_{corner}"
ARB_TENDON = "arb_{axle}"            # axle: front / rear
STEER_EQUALITY = "steer_{corner}"    # front corners only
DRIVE_ACTUATOR = "drive_{corner}"
RELAX_ACTUATOR = "relax_{corner}_{axis}"  # axis: x (slip ratio), y (slip angle)
# linkage corners (vehicle.linkage.car): the travel joint (lower-arm hinge or strut
# slide) is named SUSPENSION_JOINT (its position / travel_rate is the travel channel; the
# bar tendon acts on it); a front linkage corner steers through its tie rod ``car/fl/
# tie_rod``: the equality's eq_data[0] (a rigid tie rod) or the spring length of the tendon
# of that name (a compliant one), in place of STEER_EQUALITY.
TIE_ROD_EQUALITY = "tie_rod"
LINKAGE_TYPES = ("double_wishbone", "mcpherson")
ROAD_PATCH = "road_patch_{index}"
ROAD_PATCH_VISUAL = "road_patch_{index}_visual"
FLOOR = "floor"


def full(prefix: str, *parts: str) -> str:
    """Join a car prefix and element names the way PyMJCF does: ``car/fl/spin``."""
    return "/".join((prefix,) + parts) if prefix else "/".join(parts)
