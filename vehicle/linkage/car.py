"""Linkage corners on the car (vehicle/build.py), chosen per axle in the vehicle TOML:

    [suspension.front]
    type = "double_wishbone"        # or "mcpherson"; "equivalent" = the vertical slide
    hardpoints = "sedan_dw_front"   # optional: shipped name or path (default per axle/type)
    [suspension.rear]
    type = "double_wishbone"        # a rear linkage: the tie rod is a fixed toe link

What :func:`axle_setup` derives from the hardpoints and the vehicle file (from the
linkage's own closures, vehicle.linkage.setup: no K&C rig is built), and
:func:`add_car_corner` puts on the chassis:

* masses: the wheel is the equivalent car's (60 % of ``unsprung_mass``, same spin
  inertia); the arms and strut keep the hardpoint file's masses (an arm made of two links
  puts its mass on the upright, vehicle.linkage.build) and the upright takes the rest, so
  that the moving corner weighs ``unsprung_mass`` and the linkage car has the equivalent
  car's total mass (the comparison isolates kinematics, not mass);
* spring: coil rate, free length and damper from the wheel rate ``spring_rate`` and wheel
  damping ``damping`` through the motion ratio (vehicle.linkage.setup.spring_setup), with a
  preload that makes the pad load at design position equal to the equivalent car's *static
  corner load* once the linkage's own weight (vehicle.linkage.corner.Corner.pad_load) is
  counted: the car settles at its design ride height;
* travel: the corner's travel joint (the lower-arm hinge of a double wishbone, the strut
  slide of a MacPherson; vehicle.linkage.build.TRAVEL_JOINT) is named ``suspension``
  (vehicle.names); travel [m] = joint position / ``travel_rate`` (d(joint)/ds at design,
  vehicle.linkage.setup; linear, ~1 % off at full bump). The anti-roll bar is a fixed
  tendon over the two travel joints with coefficients +-1/travel_rate (its length is then
  the travel difference in metres, the equivalent bar's variable) and the bump/rebound
  stops are the joint's range, ``[-rebound, bump] * travel_rate``;
* links: those the hardpoint file's ``[compliance]`` names (tie rod, arm legs) are
  spring-dampers about their design length (vehicle.linkage.build, ``compliant=True``),
  the rest rigid equalities; the K&C rig's kinematics are the rigid closure and its
  compliance figures the first-order yield of those springs (vehicle.linkage.kc);
* steering (front axle): the kernel writes each front wheel's (Ackermann) road-wheel angle
  delta through the corner's map ``dl = c1 delta + c2 delta^2 + ... + c5 delta^5`` into
  the ``ctrl`` of the corner's steer actuator on the tie-rod tendon (MjData; nothing in
  the MjModel moves): a compliant tie rod (spring k about its design length) gets the force
  k dl, as if its spring length were design + dl; a rigid tie rod (no ``[compliance]``
  entry) is held by the steering servo of ``steering.stiffness`` / ``steering.damping``
  referred to the rod (times the squared steer ratio d(delta)/d(length) at design), about
  design length + dl. The coefficients are the least-squares quintic through the corner's
  exact closure of road-wheel angle against tie-rod length, sampled over
  +-``steering.max_road_wheel_angle`` (vehicle.linkage.setup.steer_map); the residual is
  reported as ``steer_map_error`` (< 1e-4 rad on the shipped files). A rear linkage has no
  steer actuator: design toe.
"""
from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass

from vehicle import names
from vehicle.derived import derive
from vehicle.linkage.build import (LINKAGE_SOLIMP, TRAVEL_JOINT, SpringSetup, WheelSetup,
                                   add_corner, corner_site_position)
from vehicle.linkage.corner import Corner
from vehicle.linkage.hardpoints import Hardpoints, load_hardpoints
from vehicle.linkage.setup import (STEER_MAP_ORDER, axle_index, check_match,
                                   design_motion_ratio, spring_setup, steer_map,
                                   steer_per_tie_rod, travel_joint_rate, wheel_setup)
from vehicle.build_parts import steer_servo

MASS_KEYS = ("lower_arm", "upper_arm", "strut")


@dataclass(frozen=True)
class LinkageAxle:
    """Everything the builder needs for one linkage axle (both corners; right = mirror)."""

    axle: int                       # 0 front, 1 rear
    hp: Hardpoints                  # with the upright mass set (see the module docstring)
    spring: SpringSetup
    wheel: WheelSetup
    travel_rate: float              # travel-joint motion (rad or m) per m of wheel travel
    steer_map: tuple                # per side (left, right): (c1..c5), dl [m] = sum c_k delta^k
    steer_table: tuple              # (tie-rod dl [m], steer left [rad], steer right [rad])
    steer_map_error: float          # rad, max |delta - map^-1| over the fitted range
    steer_per_tie_rod: float        # rad/m at design (left wheel)
    linkage_weight_at_pad: float    # N, the linkage's own weight seen at the tyre
    spring_pad_load: float          # N, the spring's share at the tyre at design
    motion_ratio: float             # -dL_spring/ds at design
    motion_ratio_slope: float       # d(motion ratio)/ds at design [1/m]
    spring_force: float             # N, the coil's force at design (compression positive)


def _key(params, tyre, axle: int) -> str:
    return json.dumps([params.raw, str(params.axles[axle].hardpoints), tyre.describe(), axle],
                      sort_keys=True, default=str)


def axle_setup(params, tyre, axle: int = 0) -> LinkageAxle:
    """The linkage axle ``axle`` (0 front, 1 rear) of ``params`` (cached per parameter set
    and tyre)."""
    key = _key(params, tyre, axle)
    if key not in _CACHE:
        if len(_CACHE) > 32:
            _CACHE.clear()
        _CACHE[key] = _axle_setup(params, tyre, axle)
    return _CACHE[key]


_CACHE: dict[str, LinkageAxle] = {}


def _axle_setup(params, tyre, axle: int) -> LinkageAxle:
    ax = params.axles[axle]
    hp0 = load_hardpoints(ax.hardpoints)
    where = f"suspension.{('front', 'rear')[axle]}.hardpoints = {hp0.path}"
    if axle_index(hp0) != axle:
        raise ValueError(f"{where}: the file is laid out for the {hp0.axle} axle")
    wheel = wheel_setup(params, tyre, axle)
    arms = sum(v for k, v in hp0.masses.items() if k in MASS_KEYS)
    upright = ax.unsprung_mass - wheel.mass - arms
    if upright <= 0.5:
        raise ValueError(f"{where}: arms ({arms:.1f} kg) leave {upright:.2f} kg of the "
                         f"{ax.unsprung_mass:.1f} kg unsprung corner for the upright")
    hp = dataclasses.replace(hp0, masses={**hp0.masses, "upright": upright})
    check_match(hp, params, tyre)
    left = Corner(hp, 1, wheel)
    w_pad = left.pad_load()               # the linkage's own weight at the tyre, no spring
    d = derive(params, tyre)
    load = (d.front, d.rear)[axle].static_corner_load - w_pad
    spring = spring_setup(hp, params, load=load, corner=left)
    mr, slope = design_motion_ratio(hp, corner=left)
    if axle == 0:
        coefs, table, err = steer_map((left, Corner(hp, -1, wheel)),
                                            params["steering.max_road_wheel_angle"])
    else:
        coefs, table, err = ((0.0,) * STEER_MAP_ORDER,) * 2, (), 0.0
    return LinkageAxle(axle=axle, hp=hp, spring=spring, wheel=wheel,
                       travel_rate=float(travel_joint_rate(left)), steer_map=coefs,
                       steer_table=table, steer_map_error=err,
                       steer_per_tie_rod=float(steer_per_tie_rod(left)),
                       linkage_weight_at_pad=float(w_pad), spring_pad_load=float(load),
                       motion_ratio=float(mr), motion_ratio_slope=float(slope),
                       spring_force=float(load / mr))


def corner_site(params, axle: int = 0) -> list[float]:
    """The corner frame's origin (ground, axle line, centreline) in the chassis frame."""
    return corner_site_position(params, axle)


def add_car_corner(spec, parent, prefix: str, setup: LinkageAxle, side: int, axle, origin,
                   bump_stop_damping: float, steering=None, visual: bool = False):
    """One linkage corner of the car, named ``prefix/...``, in ``spec`` on the body
    ``parent`` with its hardpoint frame at ``origin``, with the car's names and stops.

    ``steering``: the steering system's (stiffness [N m/rad], damping [N m s/rad]) at the
    road wheel on a steered axle (None: a fixed toe link). Returns the steer actuator's
    (target tendon, kind, gain, bias) (vehicle.build) or None: on a compliant tie rod a
    force k * ctrl (ctrl the tie rod's length change, the kernel's steer target), on a
    rigid one the steering servo about the rod's design length, its stiffness and damping
    referred to the rod through the steer ratio d(delta)/d(length) at design."""

    tie = add_corner(spec, parent, prefix, setup.hp, side, origin, setup.spring, setup.wheel,
                     compliant=True, visual=visual, steered=steering is not None)
    arm = spec.joint(f"{prefix}/{TRAVEL_JOINT[setup.hp.type]}")
    arm.name = f"{prefix}/{names.SUSPENSION_JOINT}"
    rate = setup.travel_rate
    arm.range = [-axle.rebound_clearance * rate, axle.bump_clearance * rate]
    # placeholders: the compiled model gets the stop's rate in N/m at the wheel
    # (vehicle.build.set_bump_stop, called by vehicle.simulate.Simulation)
    arm.solref_limit = [-axle.bump_stop_rate, -bump_stop_damping]
    for eq in spec.equalities:
        if eq.name.startswith(prefix + "/"):
            eq.solimp = list(LINKAGE_SOLIMP)
    if steering is None:
        return None
    if tie["stiffness"] is not None:
        return (tie["tendon"], "tie_rod_drive", tie["stiffness"], (0.0, 0.0, 0.0))
    return (tie["tendon"],) + steer_servo(*steering, scale=setup.steer_per_tie_rod,
                                          offset=tie["length"])


def travel_scale(params, tyre, axle: int = 0) -> float:
    """Metres of wheel travel per radian of the linkage corner's ``suspension`` hinge."""
    return 1.0 / axle_setup(params, tyre, axle).travel_rate


def is_linkage(axle) -> bool:
    return axle.type in names.LINKAGE_TYPES


__all__ = ["LinkageAxle", "axle_setup", "add_car_corner", "corner_site", "travel_scale",
           "is_linkage", "LINKAGE_SOLIMP"]
