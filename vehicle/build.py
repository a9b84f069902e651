"""Compose the MuJoCo model of one car or a fleet, with ``mujoco.MjSpec``: the scene
(mjcf/scene.xml, which includes the car's classes, mjcf/car.xml), the cars' bodies, joints,
tendons and actuators created in code from the vehicle parameters, and the road's
heightfield patches.

Two variants of one build, with the same bodies, joints and actuators in the same order
(so the same ``qpos`` / ``qvel`` / ``act`` layout):

* physics (``visual=False``, what :class:`vehicle.simulate.Simulation` steps): only what
  the dynamics needs -- no geoms, sites, cameras, lights or textures, and no joint-less
  frame bodies; the fine road heightfields stay (the tyre kernel reads them). A chassis
  collision box and the floor plane only with ``body.rollover_guard = true``;
* visual (``visual=True``, render/): the same plus the drawn body shell, cabin and wheels,
  the corner sites, the driver camera, floor, light, textures and a coarse copy of each
  road patch to draw.

Why MjSpec (measured, bench/bench_build.py): PyMJCF took ~0.16-0.27 s per car (element
objects, namespacing, XML generation and a re-parse) and dm_control's Physics on top;
MjSpec creates the elements in C++ and compiles them directly, a car in a few ms. The
derived figures (vehicle.derived.derive) are computed once per parameter set. Attaching
parsed templates (``MjSpec.attach``) was measured too and grows quadratically with the
fleet (1.8 s for 128 cars), so the cars are created element by element into one spec.

Geometry (vehicle.conventions): the chassis body origin is the sprung CG, on the free
joint ``car/free``; a corner's upright sits at its wheel centre at the design (static)
position: x at the axle, y = +-track/2, z at the loaded wheel-centre height minus the CG
height. Each suspension spring's reference length is set so that the static corner load
is carried at zero travel, hence the car settles at its design ride height.

Commands (vehicle.contact writes them into MjData every step; nothing into MjModel):
``ctrl`` of the brake dampers, the tyre-state integrators and the steer servos, and the
drive torques on the spin joints' ``qfrc_applied``. The steer servo (class steer_servo) stands for the steering system at the road
wheel: stiffness ``steering.stiffness`` and damping ``steering.damping`` (force
kp (delta_cmd - delta) - kv d(delta)/dt); its static yield under an aligning moment Mz is
Mz / kp and it lags a steer ramp by kv / kp (9 ms for the sedan).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from vehicle import names, paths
from vehicle.contact import NCM
from vehicle.conventions import CORNER_AXLE, CORNER_SIDE, CORNERS, GRAVITY
from vehicle.derived import (UPRIGHT_INERTIA, UPRIGHT_MASS_FRACTION, WHEEL_TRANSVERSE_INERTIA,
                             derive)
from vehicle.params import VehicleParams
from vehicle.road import HeightfieldPatch, Road, patches
from vehicle.formulas import effective_rolling_radius
from vehicle.build_parts import add_wheel_visual, steer_servo  # noqa: F401 (their home)
from vehicle.tyres.base import Tyre

BUMP_STOP_DAMPING = 1500.0    # N s/m in the travel-stop constraints
STEER_RANGE_MARGIN = 1.5      # hinge range = margin * max road-wheel angle
#: quaternion turning a cylinder's z axis onto the wheel's spin axis (y)
#: drawn-only elements of mjcf/scene.xml, dropped from the physics variant
_SCENE_VISUAL = {"texture": ("sky", "grid"), "material": ("road", "hump"), "light": ("sun",)}
_TRN_JOINT, _TRN_TENDON = mujoco.mjtTrn.mjTRN_JOINT, mujoco.mjtTrn.mjTRN_TENDON


@dataclass(frozen=True)
class CarSpec:
    """What the builder needs of one car: its parameters, its tyre, its name (prefix)."""

    params: VehicleParams
    tyre: object
    name: str = "car"


# --------------------------------------------------------------------------------------------
# the scene
# --------------------------------------------------------------------------------------------
_TEXT: dict[str, str] = {}


def _text(name: str) -> str:
    if name not in _TEXT:
        _TEXT[name] = (paths.mjcf_dir() / name).read_text()
    return _TEXT[name]


def scene_spec(visual: bool, floor_needed: bool = False) -> mujoco.MjSpec:
    """mjcf/scene.xml with the car's classes (the drawn-only parts dropped unless
    ``visual``; the floor plane kept for ``floor_needed``, without its material)."""
    spec = mujoco.MjSpec.from_string(_text("scene.xml"),
                                     include={"car.xml": _text("car.xml").encode()})
    if not visual:
        for kind, items in _SCENE_VISUAL.items():
            for name in items:
                spec.delete(getattr(spec, kind)(name))
        floor = spec.geom(names.FLOOR)
        if floor_needed:
            floor.material = ""
        else:
            spec.delete(floor)
    return spec


def build_scene(cars: list[CarSpec], road: Road, lateral_spacing: float = 0.0, *,
                timestep: float = 0.001, visual: bool = False
                ) -> tuple[mujoco.MjSpec, list[HeightfieldPatch]]:
    """A scene with the cars (car ``k`` at y = k * lateral_spacing) and the road.

    ``visual``: the drawn variant (see the module docstring); same state layout."""
    guard = any(c.params["body.rollover_guard"] for c in cars)
    spec = scene_spec(visual, floor_needed=guard)
    spec.option.timestep = timestep
    spec.nuserdata = NCM * len(cars)          # the cars' command rows (vehicle.contact)
    if visual or guard:
        floor = spec.geom(names.FLOOR)
        floor.size = [road.length / 2, max(20.0, road.width), 0.1]
        floor.pos = [road.length / 2 - 20.0, 0, 0]
        if road.grade:
            floor.quat = _quat_y(-math.atan(road.grade))
            floor.pos = [floor.pos[0], 0, road.grade * floor.pos[0]]
    road_patches = patches(road)
    for k, p in enumerate(road_patches):
        _add_patch(spec, k, p, visual)
    for k, car in enumerate(cars):
        add_car(spec, car, y=k * lateral_spacing, visual=visual)
    return spec, road_patches


def set_bump_stop(model: mujoco.MjModel, joint: int, rate: float, damping: float,
                  scale: float) -> None:
    """The travel stops of suspension ``joint`` as a stop of ``rate`` [N/m] and ``damping``
    [N s/m] at the wheel, beyond the joint's range (``scale``: wheel travel [m] per unit of
    the joint's coordinate). MuJoCo reads a negative solref (-k', -b') as a reference
    acceleration from stiffness and damping scaled by the impedance, so that a limit row held
    beyond the impedance's width carries (k' r + b' v) / ((1 - d_max) w0) (w0 =
    dof_invweight0, the row's diagonal approximation; d_max of solimp;
    tests/test_bump_stops.py measures it): a stiffness K in the joint's coordinate is
    k' = K (1 - d_max) w0, a damping C is b' = C (1 - d_max) w0. Written into the compiled
    model (w0 exists only there); the raw file rate as k' would be 1 / ((1 - d_max) w0),
    about 560 times, stiffer."""
    w0 = float(model.dof_invweight0[model.jnt_dofadr[joint]])
    dmax = float(model.jnt_solimp[joint, 1])
    k_q, c_q = rate * scale ** 2, damping * scale ** 2
    model.jnt_solref[joint] = (-k_q * (1.0 - dmax) * w0, -c_q * (1.0 - dmax) * w0)


def compile_scene(spec: mujoco.MjSpec) -> mujoco.MjModel:
    """The compiled MjModel (named access: ``vehicle.simulate.Simulation.physics``)."""
    return spec.compile()


def _quat_y(angle: float) -> list[float]:
    return [math.cos(angle / 2), 0.0, math.sin(angle / 2), 0.0]


def _add_patch(spec: mujoco.MjSpec, k: int, p: HeightfieldPatch, visual: bool) -> None:
    """The fine heightfield (hidden group 4, read by the tyres) and, when drawn, a coarse
    one to draw."""
    base = 0.05
    name = names.ROAD_PATCH.format(index=k)
    hf = spec.add_hfield(name=name, nrow=p.nrow, ncol=p.ncol, size=[p.rx, p.ry, p.z_range, base])
    hf.userdata = p.normalized()      # rows from -y up, as hfield_data (unlike the XML's)
    spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_HFIELD, hfieldname=name,
                            pos=[p.x0 + p.rx, p.y0 + p.ry, p.z_min], contype=0, conaffinity=0,
                            group=4)
    if not visual:
        return
    # coarse copy for drawing: at most 60 rows and ~7200 cells (drawing a 2 cm field is very
    # slow); a field of few rows (a rough-road tile) keeps more columns
    step_r = max(1, int(math.ceil(p.nrow / 60)))
    step_c = max(1, int(math.ceil(p.ncol / max(120, 7200 // -(-p.nrow // step_r)))))
    coarse = p.heights[::step_r, ::step_c]
    if coarse.shape[1] < 2 or coarse.shape[0] < 2:
        coarse = p.heights
    vname = names.ROAD_PATCH_VISUAL.format(index=k)
    lo, rng = float(coarse.min()), max(float(coarse.max() - coarse.min()), 1e-6)
    # keep the drawn copy the same footprint as the fine one
    rx_c = p.rx * (coarse.shape[1] - 1) * step_c / max(p.ncol - 1, 1)
    ry_c = p.ry * (coarse.shape[0] - 1) * step_r / max(p.nrow - 1, 1)
    vf = spec.add_hfield(name=vname, nrow=coarse.shape[0], ncol=coarse.shape[1],
                         size=[rx_c, ry_c, rng, base])
    vf.userdata = ((coarse - lo) / rng).ravel()
    spec.worldbody.add_geom(name=vname, type=mujoco.mjtGeom.mjGEOM_HFIELD, hfieldname=vname,
                            material="hump", pos=[p.x0 + rx_c, p.y0 + ry_c, lo + 0.002],
                            contype=0, conaffinity=0, group=2)


# --------------------------------------------------------------------------------------------
# one car
# --------------------------------------------------------------------------------------------
def add_car(spec: mujoco.MjSpec, car: CarSpec, y: float = 0.0, visual: bool = False) -> None:
    """Create car ``car`` (prefix ``car.name``) in ``spec`` at (0, y), at design height."""
    from vehicle.linkage import car as lcar

    params, tyre, p = car.params, car.tyre, car.name
    d = derive(params, tyre)
    raw = params.raw
    ms = params.sprung_mass
    h = params.cg_height
    inertia = raw["mass"]
    full = [inertia["roll_inertia"], inertia["pitch_inertia"], inertia["yaw_inertia"], 0.0,
            -inertia["product_xz"], 0.0]
    cls = spec.find_default
    chassis = spec.worldbody.add_body(name=names.full(p, names.CHASSIS), pos=[0.0, y, h],
                                      explicitinertial=True, ipos=[0, 0, 0])
    chassis.add_freejoint(name=names.full(p, names.FREE_JOINT))
    k_twist = raw["body"]["torsional_stiffness"]
    front_body = chassis
    if k_twist > 0.0:
        # torsionally flexible body: a front part on a hinge about the body x axis at ground
        # level below the sprung CG (the roll axis of the equivalent suspension, so twisting
        # moves no contact point sideways), carrying the front corners. Each part keeps its
        # CG at the sprung CG and the share of the sprung mass (and inertia) of its axle's
        # static load, so the total mass, CG and inertia are those of the rigid body.
        f_front = params.b / params.wheelbase
        chassis.mass = ms * (1 - f_front)
        chassis.fullinertia = [(1 - f_front) * v for v in full]
        front_body = chassis.add_body(name=names.full(p, names.CHASSIS_FRONT),
                                      explicitinertial=True, mass=ms * f_front,
                                      ipos=[0, 0, 0])
        front_body.fullinertia = [f_front * v for v in full]
        front_body.add_joint(cls("body_twist"), name=names.full(p, names.TWIST_JOINT),
                             pos=[0, 0, -h], stiffness=k_twist,
                             damping=raw["body"]["torsional_damping"])
    else:
        chassis.mass = ms
        chassis.fullinertia = full
    if visual:
        _add_body_visual(chassis, p, params, cls)
    if params["body.rollover_guard"]:
        length, width = raw["geometry"]["body_length"], raw["geometry"]["body_width"]
        chassis.add_geom(cls("rollover_guard"), name=names.full(p, names.ROLLOVER_GUARD),
                         size=[length / 2, width / 2, 0.3],
                         pos=[(params.a - params.b) / 2, 0, 0.55 - h])

    steering = (raw["steering"]["stiffness"], raw["steering"]["damping"])
    susp_joints, arb_coef = {}, {}
    for i, corner in enumerate(CORNERS):
        axle_i = CORNER_AXLE[i]
        axle = params.axles[axle_i]
        ad = (d.front, d.rear)[axle_i]
        side = CORNER_SIDE[i]
        parent = front_body if axle_i == 0 else chassis
        centre = [axle.x, side * axle.track / 2, ad.wheel_centre_height - h]
        prefix = names.full(p, corner)
        if visual:
            parent.add_site(name=names.full(p, names.CORNER_SITE.format(corner=corner)),
                            pos=centre)
        if axle.type in names.LINKAGE_TYPES:
            # a linkage corner (vehicle.linkage.car): its frame is the hardpoint frame, on
            # the ground under the axle line on the centreline
            setup = lcar.axle_setup(params, tyre, axle_i)
            steer = lcar.add_car_corner(spec, parent, prefix, setup, side, axle,
                                        lcar.corner_site(params, axle_i), BUMP_STOP_DAMPING,
                                        steering if axle_i == 0 else None, visual)
            arb_coef[corner] = 1.0 / setup.travel_rate
        else:
            steer = _corner(spec, parent, prefix, centre, axle, ad, tyre,
                            steering if axle_i == 0 else None,
                            raw["steering"]["max_road_wheel_angle"], visual)
            arb_coef[corner] = 1.0
        susp_joints[corner] = names.full(prefix, names.SUSPENSION_JOINT)
        spin = names.full(prefix, names.SPIN_JOINT)
        spec.add_actuator(cls("brake"), name=names.full(p, names.BRAKE_ACTUATOR.format(
            corner=corner)), target=spin, trntype=_TRN_JOINT)
        for ax in ("x", "y"):
            spec.add_actuator(cls("tyre_state"), name=names.full(p, names.RELAX_ACTUATOR.format(
                corner=corner, axis=ax)), target=spin, trntype=_TRN_JOINT)
        if steer is not None:
            _steer_actuator(spec, names.full(p, names.STEER_ACTUATOR.format(corner=corner)),
                            *steer)
    for j, axle_name in enumerate(("front", "rear")):
        left, right = CORNERS[2 * j], CORNERS[2 * j + 1]
        tendon = spec.add_tendon(cls("anti_roll_bar"),
                                 name=names.full(p, names.ARB_TENDON.format(axle=axle_name)),
                                 stiffness=params.axles[j].anti_roll_bar_rate)
        tendon.wrap_joint(susp_joints[left], arb_coef[left])
        tendon.wrap_joint(susp_joints[right], -arb_coef[right])


def _steer_actuator(spec, name: str, target: str, kind: str, gain: float, bias) -> None:
    """The steer actuator (class ``kind``: steer_servo or tie_rod_drive) on the joint or
    tendon ``target``: force gain * ctrl + bias . (1, q, dq/dt)."""
    trn = _TRN_JOINT if spec.joint(target) is not None else _TRN_TENDON
    act = spec.add_actuator(spec.find_default(kind), name=name, target=target, trntype=trn)
    act.gainprm[0] = gain
    act.biasprm[:3] = bias


def _add_body_visual(chassis, prefix: str, params: VehicleParams, cls) -> None:
    """The drawn body shell and cabin, and the driver's camera."""
    raw, h = params.raw, params.cg_height
    length, width = raw["geometry"]["body_length"], raw["geometry"]["body_width"]
    x_mid = (params.a - params.b) / 2
    chassis.add_geom(cls("body_visual"), name=names.full(prefix, names.SHELL),
                     size=[length / 2, width / 2, 0.2], pos=[x_mid, 0, 0.45 - h])
    chassis.add_geom(cls("cabin"), name=names.full(prefix, names.CABIN),
                     size=[length * 0.25, width / 2 * 0.9, 0.2], pos=[x_mid - 0.2, 0, 0.85 - h])
    chassis.add_camera(name=names.full(prefix, names.DRIVER_CAMERA), pos=[0, 0.35, 0.5],
                       mode=mujoco.mjtCamLight.mjCAMLIGHT_FIXED,
                       quat=[0.5, 0.5, -0.5, -0.5])


def _corner(spec, parent, prefix: str, centre, axle, ad, tyre, steering, max_steer: float,
            visual: bool):
    """An equivalent corner: upright on a vertical slide (and, with ``steering`` = the
    steering system's (stiffness, damping), a steer hinge), a wheel on its spin hinge.
    Returns the steer actuator's (target, kind, gain, bias) or None."""
    cls = spec.find_default
    mu = axle.unsprung_mass
    upright = parent.add_body(name=names.full(prefix, names.UPRIGHT), pos=centre,
                              explicitinertial=True, ipos=[0, 0, 0],
                              mass=UPRIGHT_MASS_FRACTION * mu,
                              inertia=[UPRIGHT_INERTIA] * 3)
    # spring force -k (q - qref) carries the static sprung corner load at q = 0
    upright.add_joint(cls("suspension"), name=names.full(prefix, names.SUSPENSION_JOINT),
                      stiffness=axle.spring_rate, damping=axle.damping,
                      springref=-ad.sprung_corner_load / axle.spring_rate,
                      range=[-axle.rebound_clearance, axle.bump_clearance],
                      # placeholders: set_bump_stop writes the compiled model's
                      solref_limit=[-axle.bump_stop_rate, -BUMP_STOP_DAMPING])
    steer = None
    if steering is not None:
        jname = names.full(prefix, names.STEER_JOINT)
        upright.add_joint(cls("steer"), name=jname,
                          range=[-STEER_RANGE_MARGIN * max_steer, STEER_RANGE_MARGIN * max_steer])
        steer = (jname,) + steer_servo(*steering)
    iy = axle.wheel_spin_inertia
    wheel = upright.add_body(name=names.full(prefix, names.WHEEL), explicitinertial=True,
                             ipos=[0, 0, 0],
                             mass=(1 - UPRIGHT_MASS_FRACTION) * mu,
                             inertia=[WHEEL_TRANSVERSE_INERTIA * iy, iy,
                                      WHEEL_TRANSVERSE_INERTIA * iy])
    wheel.add_joint(cls("spin"), name=names.full(prefix, names.SPIN_JOINT))
    if visual:
        add_wheel_visual(spec, wheel, prefix, tyre.unloaded_radius,
                         getattr(tyre, "width", Tyre.width))
    return steer


def static_wheel_speed(params: VehicleParams, tyre, speed: float) -> np.ndarray:
    """Wheel spin rates [rad/s] for free rolling at ``speed`` (effective radius of contact)."""
    d = derive(params, tyre)
    out = []
    for i in range(4):
        ad = (d.front, d.rear)[CORNER_AXLE[i]]
        defl = ad.static_tyre_deflection
        out.append(speed / effective_rolling_radius(tyre.unloaded_radius, defl))
    return np.array(out)


__all__ = ["CarSpec", "add_car", "add_wheel_visual", "build_scene", "compile_scene",
           "scene_spec", "static_wheel_speed", "steer_servo", "GRAVITY"]
