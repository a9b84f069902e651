"""Every MJCF name the library relies on, in one module.

A car built under prefix ``car`` (vehicle.build) has, for corner ``fl``:
bodies ``car/chassis`` (on the free joint ``car/free``), ``car/fl/upright`` (suspension
slide and, in front, the steer hinge), ``car/fl/wheel`` (spin hinge); joints
``car/fl/suspension``, ``car/fl/steer``, ``car/fl/spin``; tendons ``car/arb_front``,
``car/arb_rear``; actuators ``car/brake_fl`` (brake),
``car/relax_fl_x``, ``car/relax_fl_y`` (the tyre's two slip-deflection states) and, on a
steered wheel, ``car/steer_fl`` (the steering servo: on the steer hinge of an equivalent
corner, on the tie-rod tendon ``car/fl/tie_rod`` of a linkage corner); the drive torque acts on the spin joint through MjData.qfrc_applied. The model
has no equality for steering and the kernel writes no command into the MjModel
(vehicle.contact).
Corner names and order: vehicle.conventions.CORNERS.
"""
from __future__ import annotations

CHASSIS = "chassis"
FREE_JOINT = "free"
CHASSIS_FRONT = "chassis_front"      # the front part of a torsionally flexible body
TWIST_JOINT = "body_twist"           # its hinge about the body x axis
UPRIGHT = "upright"
WHEEL = "wheel"
SUSPENSION_JOINT = "suspension"
STEER_JOINT = "steer"
SPIN_JOINT = "spin"
CORNER_SITE = "corner_{corner}"      # visual variant: the design wheel centre on the body
ARB_TENDON = "arb_{axle}"            # axle: front / rear
STEER_ACTUATOR = "steer_{corner}"    # steered corners only
BRAKE_ACTUATOR = "brake_{corner}"
RELAX_ACTUATOR = "relax_{corner}_{axis}"  # axis: x (slip ratio), y (slip angle)
ROLLOVER_GUARD = "rollover_guard"    # optional chassis collision box (body.rollover_guard)
# drawn only (the visual variant, vehicle.build visual=True; render/)
SHELL, CABIN = "shell", "cabin"
TYRE_GEOM, RIM_GEOM, SPOKE_GEOM = "tyre", "rim", "spoke"
DRIVER_CAMERA = "driver"
# linkage corners (vehicle.linkage.car): the travel joint (lower-arm hinge or strut
# slide) is named SUSPENSION_JOINT (its position / travel_rate is the travel channel; the
# bar tendon acts on it); a front linkage corner steers through its tie rod ``car/fl/
# tie_rod`` (a spatial tendon), which the steer actuator drives.
TIE_ROD_EQUALITY = "tie_rod"
LINKAGE_TYPES = ("double_wishbone", "mcpherson")
ROAD_PATCH = "road_patch_{index}"
ROAD_PATCH_VISUAL = "road_patch_{index}_visual"
FLOOR = "floor"


def full(prefix: str, *parts: str) -> str:
    """Join a car prefix and element names: ``car/fl/spin``."""
    return "/".join((prefix,) + parts) if prefix else "/".join(parts)
