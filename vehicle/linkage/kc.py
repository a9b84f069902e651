"""Kinematics-and-compliance (K&C) rig for a linkage axle: body fixed, wheels on pads.

    vehicle kc PRESET --out DIR [--suspension double_wishbone|mcpherson|all]
                                [--hardpoints FILE.toml] [--set PATH=VALUE ...]

The rig scene (:func:`build_rig`): the car body is fixed to the world; both corners of the
hardpoint file's axle (``meta.axle``, front or rear; vehicle.linkage.build, left and
mirrored right) hang from it. Under each wheel
a pad (a body on a vertical slide) carries a carrier body on two horizontal slides, joined
to the upright's wheel centre by an equality connect: the pad imposes the wheel centre's
*vertical* position and leaves it free to move fore-aft and sideways, as the floating pads
of a K&C machine do. The equality ``travel_<corner>`` (joint equality on the pad slide,
``polycoef[0]`` = travel) sets the wheel travel; the corner's own ``tie_rod`` equality
(``eq_data[0]`` = tie-rod length change, vehicle.linkage.build) sets the steering; zero
holds the design toe.
Gravity is off: the pads' forces are those of the springs (preloaded so that the static
sprung corner load is carried at design position) and of the forces applied at the contact
patch.

Every position is the exact closure of MuJoCo's equality constraints (``close_loops``:
Gauss-Newton on ``efc_pos`` / ``efc_J``), every force the quasi-static balance of the
equality forces against the tendon springs and the applied loads (``equilibrium``), so the
numbers have no solver softness; the same MJCF also runs in ``mj_step`` (tests).

Quantities, per corner, in the body frame (signs: vehicle.conventions; travel s > 0 bump):
* ``gamma``: ISO inclination asin(a . z) of the spin axis a (upright y axis), positive top
  to the right; ``camber``: the K&C camber of that wheel, positive top *outwards*
  (= -side * gamma), so camber gain in bump is negative for a usual linkage;
* ``steer``: wheel heading about z, positive to the left (ISO); ``toe``: positive toe-in
  (= -side * steer);
* ``caster``: steering axis in the side view, positive top rearwards; ``kpi``: in the front
  view, positive top inboard; ``scrub``: ground intercept of the steering axis inboard of
  the contact point (positive), lateral; ``trail``: intercept ahead of the contact point;
* contact point: ISO-W (wheel plane and pad plane, nearest the wheel centre), as in
  vehicle.contact, with the pad plane at the travel height; ``half_track``: its lateral
  distance from the centreline; ``track``: left minus right;
* ``spring_length``; motion ratio ``MR = -dL_spring/ds``; ``wheel_load`` the pad force;
  wheel rate ``dF/ds``;
* roll centre: each wheel's force line passes through its contact point perpendicular (in
  the front view) to the velocity, per unit travel of that wheel, of the upright's material
  point at the contact point (central differences of the solved poses); the kinematic roll
  centre is where the left and right lines meet, its height taken above the ground line
  through both contact points. The force method (lateral force at the patch -> change of
  pad force) gives the same point by virtual work and is reported as a check;
* ``travel_joint_rate``: motion of the corner's travel joint per wheel travel (the lower-arm
  hinge's rad/m of a double wishbone, the strut slide's m/m of a MacPherson; vehicle.
  linkage.build, TRAVEL_JOINT): the car's travel channel, bar and stops act through it;
  ``steer_per_tie_rod``: road-wheel angle per metre of tie-rod lengthening (the steering
  input of the car, vehicle.linkage.car).

Bump: both pads move together from -rebound_clearance to +bump_clearance. Roll: the body's
roll angle phi (positive right side down) is imposed by the pads: s_left = -(t/2) tan(phi),
s_right = +(t/2) tan(phi), t the design track; ``gamma_ground = gamma + phi`` is then the
inclination to the (tilted) road. Contact-patch forces at design: a lateral force Fy and a
braking force Fx applied to the upright at the contact point (the brake locks wheel to
upright): the change of pad force gives the roll centre (force method) and the braking
anti-pitch (anti-dive on a front axle, anti-lift on a rear one, ``anti_braking_pct``, with
the axle's brake share); the tie-rod force the steering (toe-link) load. Link
compliance (the tie rod and the arm legs as springs in series with the rigid links,
stiffness from the hardpoint file's ``[compliance]``; the car models them so): each link's
force change under a test force over its stiffness is its extension, and the closure at those lengths gives the
compliance steer, camber and patch displacement per newton (first order, exact for the
linear springs at small loads). The arm pivots and ball joints stay rigid.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from vehicle.linkage.build import (LINKAGE_SOLIMP, LINKAGE_SOLREF, SITE_CONTACT,
                                   SITE_KINGPIN_LOWER, SITE_KINGPIN_UPPER, SPRING, TIE_ROD,
                                   TRAVEL_JOINT, LEGS, UPRIGHT, SpringSetup, WheelSetup,
                                   add_corner, close_loops, corner_site_position, equilibrium)
from vehicle.conventions import GRAVITY
from vehicle.linkage.hardpoints import (SHIPPED, TYPES, HardpointError, Hardpoints,
                                        load_hardpoints)

FD_STEP = 1e-3          # m of travel for central differences
BUMP_STEP = 0.005       # m between points of the bump curves
ROLL_MAX = math.radians(4.0)
ROLL_POINTS = 33
TEST_FORCE = 1000.0     # N applied at the contact patch
TEST_MOMENT = 100.0     # N m about z on the upright (an aligning moment)
AXLE_CORNERS = {"front": (("fl", 1), ("fr", -1)), "rear": (("rl", 1), ("rr", -1))}
PAD_MASS, CARRIER_MASS = 50.0, 10.0   # kg, only for runs under mj_step


@dataclass
class _Ids:
    name: str
    side: int
    upright: int
    contact: int
    kp_lower: int
    kp_upper: int
    spring: int
    eq_travel: int
    eq_tie_rod: int
    pad_qpos: int
    arm_qpos: int


def axle_index(hp: Hardpoints) -> int:
    """0 for a front-axle hardpoint file, 1 for a rear one (vehicle.params axles order)."""
    return 0 if hp.axle == "front" else 1


def wheel_setup(params, tyre, axle: int = 0) -> WheelSetup:
    from vehicle.derived import UPRIGHT_MASS_FRACTION

    ax = params.axles[axle]
    return WheelSetup(mass=(1 - UPRIGHT_MASS_FRACTION) * ax.unsprung_mass,
                      spin_inertia=ax.wheel_spin_inertia, radius=tyre.unloaded_radius,
                      width=getattr(tyre, "width", 0.205))


def build_rig(hp: Hardpoints, params, tyre, spring: SpringSetup | None = None,
              compliant: bool = False, anti_roll_bar: tuple[float, float] | None = None
              ) -> mujoco.MjSpec:
    """The rig scene (``mujoco.MjSpec``): fixed body, the axle's two corners, a pad under
    each wheel (``compliant``: the corners' links as the car has them,
    vehicle.linkage.build; ``anti_roll_bar``: (bar rate [N/m], travel-joint rate) -- the
    car's bar, a fixed tendon over the two travel joints with coefficients +-1/rate,
    vehicle.linkage.car)."""
    slide = mujoco.mjtJoint.mjJNT_SLIDE
    box = mujoco.mjtGeom.mjGEOM_BOX
    root = mujoco.MjSpec()
    root.modelname = "kc_rig"
    root.compiler.degree = False
    root.option.timestep = 0.001
    root.option.gravity = [0, 0, 0]
    root.option.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    root.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    root.worldbody.add_light(name="sun", type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                             pos=[0, 0, 5], dir=[-0.3, 0.2, -1])
    h = params.cg_height
    chassis = root.worldbody.add_body(name="chassis", pos=[0, 0, h])  # no joint: fixed
    i_axle = axle_index(hp)
    x_axle = params.axles[i_axle].x
    chassis.add_geom(type=box, size=[0.3, 0.25, 0.05], pos=[x_axle, 0, 0.55 - h],
                     contype=0, conaffinity=0, group=2, rgba=[0.13, 0.32, 0.62, 0.4])
    wheel = wheel_setup(params, tyre, i_axle)
    site_pos = corner_site_position(params, i_axle)
    origin = np.array(site_pos) + np.array([0, 0, h])
    for name, side in AXLE_CORNERS[hp.axle]:
        add_corner(root, chassis, name, hp, side, site_pos, spring, wheel, compliant=compliant,
                   rig_sites=True)
        wc = origin + hp.for_side(side).wheel_centre
        # heavy pad and carrier (a K&C machine's platform): MuJoCo's soft constraints sag
        # in proportion to load over effective mass, so light rig bodies would not hold
        pad = root.worldbody.add_body(name=f"pad_{name}", pos=list(wc), explicitinertial=True,
                                      mass=PAD_MASS, ipos=[0, 0, 0], inertia=[1.0] * 3)
        pad.add_joint(name=f"pad_{name}", type=slide, axis=[0, 0, 1])
        pad.add_geom(type=box, size=[0.25, 0.2, 0.01], pos=[0, 0, -hp.loaded_radius - 0.01],
                     contype=0, conaffinity=0, group=2, rgba=[0.6, 0.6, 0.6, 1])
        carrier = pad.add_body(name=f"carrier_{name}", explicitinertial=True,
                               mass=CARRIER_MASS, ipos=[0, 0, 0], inertia=[0.1] * 3)
        carrier.add_joint(name=f"carrier_{name}_x", type=slide, axis=[1, 0, 0])
        carrier.add_joint(name=f"carrier_{name}_y", type=slide, axis=[0, 1, 0])
        root.add_equality(name=f"pad_{name}", type=mujoco.mjtEq.mjEQ_CONNECT,
                          objtype=mujoco.mjtObj.mjOBJ_BODY, name1=f"{name}/{UPRIGHT}",
                          name2=f"carrier_{name}", data=[0.0] * 12,
                          solref=list(LINKAGE_SOLREF))
        root.add_equality(name=f"travel_{name}", type=mujoco.mjtEq.mjEQ_JOINT,
                          name1=f"pad_{name}", data=[0.0] * 12, solref=list(LINKAGE_SOLREF))
    if anti_roll_bar is not None:
        k_bar, rate = anti_roll_bar
        bar = root.add_tendon(name="anti_roll_bar", stiffness=[k_bar, 0.0, 0.0])
        for (name, _), coef in zip(AXLE_CORNERS[hp.axle], (1.0, -1.0)):
            bar.wrap_joint(f"{name}/{TRAVEL_JOINT[hp.type]}", coef / rate)
    if compliant:      # run under mj_step: near-hard closures, as on the car
        for eq in root.equalities:
            eq.solimp = list(LINKAGE_SOLIMP)
    return root


class KCRig:
    """A compiled rig with named access to the corners; positions solved exactly."""

    def __init__(self, hp: Hardpoints, params, tyre, spring: SpringSetup | None = None,
                 compliant: bool = False, anti_roll_bar: tuple[float, float] | None = None):
        """``compliant``: the links that ``hp.compliance`` names are springs, as on the car
        (for runs under ``mj_step``; the exact closures and statics of this class assume
        rigid links, the default). ``anti_roll_bar``: see :func:`build_rig` (default none:
        the K&C figures of the bare axle)."""
        self.hp, self.params, self.tyre = hp, params, tyre
        self.spring = spring or SpringSetup()
        self.compliant = compliant
        self.spec = build_rig(hp, params, tyre, self.spring, compliant, anti_roll_bar)
        self.m = self.spec.compile()
        self.d = mujoco.MjData(self.m)
        self.axle_index = axle_index(hp)
        self.axle = params.axles[self.axle_index]
        self.origin = np.array([self.axle.x, 0.0, 0.0])  # hardpoint frame in the world
        m = self.m

        def nid(kind, name, required=True):
            i = mujoco.mj_name2id(m, kind, name)
            if i < 0 and required:
                raise KeyError(name)
            return i

        O = mujoco.mjtObj
        self.ids = []
        for name, side in AXLE_CORNERS[hp.axle]:
            pad_j = nid(O.mjOBJ_JOINT, f"pad_{name}")
            arm_j = nid(O.mjOBJ_JOINT, f"{name}/{TRAVEL_JOINT[hp.type]}")
            self.ids.append(_Ids(
                name, side, nid(O.mjOBJ_BODY, f"{name}/{UPRIGHT}"),
                nid(O.mjOBJ_SITE, f"{name}/{SITE_CONTACT}"),
                nid(O.mjOBJ_SITE, f"{name}/{SITE_KINGPIN_LOWER}"),
                nid(O.mjOBJ_SITE, f"{name}/{SITE_KINGPIN_UPPER}"),
                nid(O.mjOBJ_TENDON, f"{name}/{SPRING}"),
                nid(O.mjOBJ_EQUALITY, f"travel_{name}"),
                nid(O.mjOBJ_EQUALITY, f"{name}/{TIE_ROD}", required=not compliant),
                m.jnt_qposadr[pad_j], m.jnt_qposadr[arm_j]))
        # the links that the car may model as springs: (equality id, [compliance] key)
        leg_key = "upper_link" if hp.type == "double_wishbone" else "lower_link"
        self.links = [] if compliant else [
            [(nid(O.mjOBJ_EQUALITY, f"{name}/{leg}"), leg_key) for leg in LEGS[hp.type]]
            + [(nid(O.mjOBJ_EQUALITY, f"{name}/{TIE_ROD}"), "tie_rod")]
            for name, _ in AXLE_CORNERS[hp.axle]]
        self.reset()
        self.half_track = [abs(self.measure()[k]["contact"][1]) for k in range(2)]
        self.track = sum(self.half_track)

    # ---- positions ---------------------------------------------------------------------
    def reset(self) -> None:
        self.d.qpos[:] = self.m.qpos0
        for c in self.ids:
            self.m.eq_data[c.eq_travel][0] = 0.0
            if c.eq_tie_rod >= 0:
                self.m.eq_data[c.eq_tie_rod][0] = 0.0
        close_loops(self.m, self.d)

    def set_travel(self, s_left: float, s_right: float, tie_rod=0.0) -> None:
        """Impose the wheel travels [m] and the tie-rod length changes [m] (one number for
        both sides or a (left, right) pair; + longer) and close the loops."""
        dl = (tie_rod, tie_rod) if np.isscalar(tie_rod) else tuple(tie_rod)
        if self.compliant and any(dl):
            raise ValueError("a compliant rig steers through its tie rods' spring lengths")
        for c, s, d in zip(self.ids, (s_left, s_right), dl):
            self.m.eq_data[c.eq_travel][0] = s
            if c.eq_tie_rod >= 0:
                self.m.eq_data[c.eq_tie_rod][0] = d
        try:
            close_loops(self.m, self.d)
        except RuntimeError as exc:
            raise HardpointError(
                f"{self.hp.path or self.hp.name}: the linkage cannot reach wheel travel "
                f"{s_left * 1000:+.1f} / {s_right * 1000:+.1f} mm with tie-rod change "
                f"{dl[0] * 1000:+.2f} / {dl[1] * 1000:+.2f} mm ({exc}); check the "
                "hardpoints (a link at full stretch, or arms that lock)") from None

    def travels(self) -> tuple[float, float]:
        return tuple(float(self.m.eq_data[c.eq_travel][0]) for c in self.ids)

    def pose(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Upright origin (wheel centre) in the hardpoint frame and its rotation matrix."""
        c = self.ids[k]
        return (self.d.xpos[c.upright] - self.origin).copy(), \
            self.d.xmat[c.upright].reshape(3, 3).copy()

    # ---- measurements ------------------------------------------------------------------
    def measure(self) -> list[dict]:
        """Kinematic quantities of both corners at the current (closed) position."""
        out = []
        n = np.array([0.0, 0.0, 1.0])
        for k, c in enumerate(self.ids):
            wc, R = self.pose(k)
            a = R[:, 1]
            gamma = math.asin(float(a @ n))
            xw = np.cross(a, n)
            xw /= np.linalg.norm(xw)
            steer = math.atan2(xw[1], xw[0])
            z_ground = float(self.d.qpos[c.pad_qpos])
            u = n - (n @ a) * a
            un = np.linalg.norm(u)
            contact = wc - (wc[2] - z_ground) / un * (u / un)
            lo = self.d.site_xpos[c.kp_lower] - self.origin
            up = self.d.site_xpos[c.kp_upper] - self.origin
            kp = up - lo
            ground = lo + (z_ground - lo[2]) / kp[2] * kp
            out.append(dict(
                travel=z_ground, gamma=gamma, camber=-c.side * gamma, steer=steer,
                toe=-c.side * steer, caster=math.atan2(-kp[0], kp[2]),
                kpi=math.atan2(-c.side * kp[1], kp[2]),
                scrub=c.side * (contact[1] - ground[1]), trail=ground[0] - contact[0],
                contact=contact, half_track=abs(contact[1]), wheel_centre=wc,
                spring_length=float(self.d.ten_length[c.spring]),
                travel_joint=float(self.d.qpos[c.arm_qpos])))
        return out

    def loads(self, applied: list[np.ndarray | None] | None = None) -> dict:
        """Quasi-static pad loads [N] (upwards on the wheel) and tie-rod forces, with optional
        forces (3-vectors, body frame) applied to each upright at its contact point."""
        qfrc = np.zeros(self.m.nv)
        if applied is not None:
            meas = self.measure()
            for k, force in enumerate(applied):
                if force is None:
                    continue
                point = meas[k]["contact"] + self.origin
                mujoco.mj_applyFT(self.m, self.d, np.asarray(force, float), np.zeros(3), point,
                                  self.ids[k].upright, qfrc)
        f, ids, resid = equilibrium(self.m, self.d, qfrc)
        if np.max(np.abs(resid)) > 1e-6 * max(1.0, np.max(np.abs(f))):
            raise RuntimeError(f"rig statics: unbalanced generalized force {resid}")
        pad = [float(f[ids == c.eq_travel][0]) for c in self.ids]
        tie = [float(f[ids == c.eq_tie_rod][0]) for c in self.ids]
        return {"wheel_load": pad, "tie_rod_force": tie}

    def link_forces(self) -> dict:
        """The rigid links' and closures' forces [N] by equality id at the current position,
        no applied load (a ``reference`` for :meth:`link_compliance`)."""
        return self._link_forces(None)[0]

    def link_compliance(self, applied: list[np.ndarray | None],
                        torques: list[np.ndarray | None] | None = None,
                        reference: dict | None = None) -> list[dict]:
        """First-order compliance of the links that ``hp.compliance`` makes springs, under
        forces (3-vectors, body frame) applied at the contact points: the change of each
        rigid link's force, over its stiffness, is its extension (a spring in series with
        a rigid link); the links are given those lengths (their equality data) and the
        loops closed. Returns per corner the changes of toe and camber [rad] and of the
        contact point and wheel centre [m] (body frame). ``torques`` (3-vectors, body
        frame, N m) act on the uprights as well, e.g. a tyre's aligning moment.
        ``reference``: the link forces to count the change from (:meth:`link_forces`, e.g.
        at design position, so that the spring and pad load changes of the current travel
        count as well); default the current position without the applied loads. Rigid
        links (no stiffness given) do not yield; all-rigid gives zeros."""
        comp = self.hp.compliance
        base = self._link_forces(None)[0] if reference is None else reference
        loaded, _, _ = self._link_forces(applied, torques)
        meas0 = self.measure()
        q0 = self.d.qpos.copy()
        data0 = self.m.eq_data[:, 0].copy()
        for c, links in zip(self.ids, self.links):
            for eq, key in links:
                if key in comp:
                    self.m.eq_data[eq][0] += -(loaded[eq] - base[eq]) / comp[key]
        close_loops(self.m, self.d)
        meas = self.measure()
        self.m.eq_data[:, 0] = data0
        self.d.qpos[:] = q0
        close_loops(self.m, self.d)
        return [{"toe": b["toe"] - a["toe"], "camber": b["camber"] - a["camber"],
                 "contact": b["contact"] - a["contact"],
                 "wheel_centre": b["wheel_centre"] - a["wheel_centre"]}
                for a, b in zip(meas0, meas)]

    def _link_forces(self, applied, torques=None) -> tuple[dict, np.ndarray, np.ndarray]:
        """Equality forces (by equality id) at the current position under forces
        ``applied`` at the contact points and ``torques`` on the uprights (body frame)."""
        qfrc = np.zeros(self.m.nv)
        if applied is not None:
            meas = self.measure()
            for k, force in enumerate(applied):
                if force is not None:
                    torque = np.zeros(3) if torques is None or torques[k] is None \
                        else np.asarray(torques[k], float)
                    mujoco.mj_applyFT(self.m, self.d, np.asarray(force, float), torque,
                                      meas[k]["contact"] + self.origin, self.ids[k].upright,
                                      qfrc)
        f, ids, resid = equilibrium(self.m, self.d, qfrc)
        return {int(i): float(v) for i, v in zip(ids, f)}, f, resid

    def contact_velocity(self, k: int, h: float = FD_STEP) -> np.ndarray:
        """Velocity, per metre of corner ``k``'s own travel, of the upright's material point
        at its current contact point (central differences of the solved poses)."""
        q0 = self.d.qpos.copy()
        s = list(self.travels())
        p0, R0 = self.pose(k)
        local = R0.T @ (self.measure()[k]["contact"] - p0)
        pts = []
        for ds in (h, -h):
            s2 = list(s)
            s2[k] += ds
            self.set_travel(*s2)
            p, R = self.pose(k)
            pts.append(p + R @ local)
        self.d.qpos[:] = q0
        self.set_travel(*s)
        return (pts[0] - pts[1]) / (2 * h)

    def roll_centre(self) -> tuple[float, float, list[float]]:
        """Kinematic roll centre at the current position: (lateral position y, height above
        the ground line through both contact points, [each wheel's own centreline height])."""
        meas = self.measure()
        lines, own = [], []
        for k in range(2):
            v = self.contact_velocity(k)
            p = meas[k]["contact"]
            d = np.array([-v[2], v[1]])        # front view (y, z), perpendicular to v
            lines.append((p[1:], d))
            t = -p[1] / d[0]
            own.append(float(p[2] + t * d[1] - p[2]))
        (p1, d1), (p2, d2) = lines
        t = np.linalg.solve(np.column_stack([d1, -d2]), p2 - p1)
        rc = p1 + t[0] * d1
        (yl, zl), (yr, zr) = p1, p2
        z_ground = zl + (rc[0] - yl) * (zr - zl) / (yr - yl)
        return float(rc[0]), float(rc[1] - z_ground), own


# --------------------------------------------------------------------------------------------
# Spring installation from the vehicle's wheel rate and load
# --------------------------------------------------------------------------------------------
def design_motion_ratio(hp: Hardpoints, params, tyre, h: float = FD_STEP
                        ) -> tuple[float, float]:
    """Motion ratio MR = -dL_spring/ds at design position and its slope dMR/ds [1/m]
    (central differences on a spring-less rig)."""
    rig = KCRig(hp, params, tyre, SpringSetup())
    lengths = {}
    for s in (h, 0.0, -h):
        rig.set_travel(s, s)
        lengths[s] = rig.measure()[0]["spring_length"]
    mr = -(lengths[h] - lengths[-h]) / (2 * h)
    slope = -(lengths[h] - 2 * lengths[0.0] + lengths[-h]) / h ** 2
    return mr, slope


def spring_setup(hp: Hardpoints, params, tyre, preload: bool = True,
                 load: float | None = None) -> SpringSetup:
    """Coil rate, free length and damper for the axle's wheel rate ``spring_rate`` and wheel
    damping ``damping`` (vehicle file) at design position.

    The spring force F_s = W / MR carries the pad load W (virtual work; by default the
    axle's sprung corner load, none without ``preload``), and the wheel rate of a preloaded
    linkage is k MR^2 + F_s dMR/ds, so k_coil = (k_wheel - F_s dMR/ds) / MR^2; the damper
    c = c_wheel / MR^2 (coil-over: same motion ratio)."""
    from vehicle.derived import derive

    mr, slope = design_motion_ratio(hp, params, tyre)
    i = axle_index(hp)
    ax = params.axles[i]
    if load is None:
        d = derive(params, tyre)
        load = (d.front, d.rear)[i].sprung_corner_load if preload else 0.0
    force = load / mr
    k = (ax.spring_rate - force * slope) / mr ** 2
    length = KCRig(hp, params, tyre, SpringSetup()).measure()[0]["spring_length"]
    return SpringSetup(coil_rate=k, free_length=length + force / k,
                       damping=ax.damping / mr ** 2)


def make_rig(suspension: str | Hardpoints = "double_wishbone", params=None, tyre=None,
             preload: bool = True) -> KCRig:
    """The K&C rig of a hardpoint file (name, type or path) on a vehicle (default sedan)."""
    from vehicle.params import load_preset
    from vehicle.tyres import make_tyre

    params = load_preset("sedan") if params is None else params
    tyre = make_tyre(params) if tyre is None else tyre
    hp = suspension if isinstance(suspension, Hardpoints) else load_hardpoints(suspension)
    check_match(hp, params, tyre)
    return KCRig(hp, params, tyre, spring_setup(hp, params, tyre, preload))


def check_match(hp: Hardpoints, params, tyre, tol: float = 2e-3) -> None:
    """Warn when the hardpoints were laid out for another track or ride height."""
    import warnings

    from vehicle.derived import derive

    i = axle_index(hp)
    track = 2 * hp.wheel_centre[1]
    d = derive(params, tyre)
    z = (d.front, d.rear)[i].wheel_centre_height
    ax = params.axles[i]
    if abs(track - ax.track) > tol or abs(hp.loaded_radius - z) > tol:
        warnings.warn(f"{hp.name}: hardpoints laid out for track {track:.4f} m and wheel "
                      f"centre {hp.loaded_radius:.4f} m; {params.name} has "
                      f"{ax.track:.4f} m and {z:.4f} m (the rig uses the hardpoints)",
                      stacklevel=3)


def trim_bump_steer(hp: Hardpoints, params, tyre, travels=(-0.06, -0.03, 0.03, 0.06),
                    tol: float = 1e-7, max_iter: int = 12) -> tuple[np.ndarray, float]:
    """The tie rod's (toe link's) inner point, moved in y and z, that zeroes the toe at
    ``travels`` [m] in least squares: the bump-steer trim of a hardpoint layout.

    Gauss-Newton on the rig's exact closures, the point moved in the compiled model
    (``site_pos``, mirrored on the right, ``mj_setConst`` for the new tie-rod length).
    Returns (the left-side point [x, y, z] in the hardpoint frame, the largest remaining
    |toe| [rad] over ``travels``)."""
    rig = KCRig(hp, params, tyre, SpringSetup())
    m = rig.m
    sites = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{c.name}/tie_rod_inner")
             for c in rig.ids]
    p0 = m.site_pos[sites[0]].copy()

    def toes(yz):
        for k, c in zip(sites, rig.ids):
            m.site_pos[k] = [p0[0], c.side * yz[0], yz[1]]
        mujoco.mj_setConst(m, rig.d)
        out = []
        for s in travels:
            rig.reset()
            rig.set_travel(s, s)
            out.append(rig.measure()[0]["toe"])
        rig.reset()
        return np.array(out)

    yz = p0[1:].copy()
    r = toes(yz)
    for _ in range(max_iter):
        if np.max(np.abs(r)) < tol:
            break
        h = 1e-5
        jac = np.column_stack([(toes(yz + h * e) - r) / h for e in np.eye(2)])
        yz = yz - np.linalg.lstsq(jac, r, rcond=None)[0]
        r = toes(yz)
    return np.array([p0[0], yz[0], yz[1]]), float(np.max(np.abs(r)))


# --------------------------------------------------------------------------------------------
# The tests of a K&C machine
# --------------------------------------------------------------------------------------------
def design_point(rig: KCRig, h: float = FD_STEP) -> dict:
    """Every number at design position (SI; see the module docstring)."""
    from vehicle.derived import derive

    rig.reset()
    m0 = rig.measure()
    left = m0[0]
    base = rig.loads()["wheel_load"][0]
    samples = {}
    for s in (2 * h, h, -h, -2 * h):
        rig.set_travel(s, s)
        samples[s] = (rig.measure()[0], rig.loads()["wheel_load"][0])
    rig.reset()
    d = lambda key: (samples[h][0][key] - samples[-h][0][key]) / (2 * h)  # noqa: E731
    mr = -d("spring_length")
    # MR at +-h from +-2h and 0: its slope
    mr_p = -(samples[2 * h][0]["spring_length"] - left["spring_length"]) / (2 * h)
    mr_m = -(left["spring_length"] - samples[-2 * h][0]["spring_length"]) / (2 * h)
    dmr = (mr_p - mr_m) / (2 * h)
    rate = (samples[h][1] - samples[-h][1]) / (2 * h)
    k = rig.spring.coil_rate
    spring_force = k * (rig.spring.free_length - left["spring_length"]) \
        if rig.spring.free_length >= 0 else 0.0
    y_rc, h_rc, own = rig.roll_centre()
    v = rig.contact_velocity(0)
    # force method at the patch: lateral and braking force on both uprights
    fy = rig.loads([np.array([0, c.side * TEST_FORCE, 0]) for c in rig.ids])
    fx = rig.loads([np.array([-TEST_FORCE, 0, 0])] * 2)
    dz_fy = fy["wheel_load"][0] - base
    dz_fx = fx["wheel_load"][0] - base
    dyds_force = -dz_fy / TEST_FORCE                      # left: Fy = +F (outwards)
    dxds_force = -dz_fx / (-TEST_FORCE)
    p = rig.params
    # braking anti-pitch: anti-dive in front (patch path forward in bump), anti-lift at the
    # rear (patch path rearward in bump), each with the axle's brake share
    front = rig.axle_index == 0
    share = p["brakes.front_fraction"] if front else 1.0 - p["brakes.front_fraction"]
    sgn_axle = 1.0 if front else -1.0
    anti = lambda t: 100.0 * sgn_axle * t * p.wheelbase * share / p.cg_height  # noqa: E731
    # roll stiffness from +-0.5 deg of roll
    phi = math.radians(0.5)
    moments = []
    for sgn in (1, -1):
        s = rig.half_track[0] * math.tan(sgn * phi)
        rig.set_travel(-s, s)
        loads = rig.loads()["wheel_load"]
        meas = rig.measure()
        moments.append(sum(loads[i] * meas[i]["wheel_centre"][1] for i in range(2)))
    rig.reset()
    k_roll = -(moments[0] - moments[1]) / (2 * phi)
    # steering: road-wheel angle per metre of tie-rod lengthening, both wheels
    steer = []
    for dr in (h, -h):
        rig.set_travel(0.0, 0.0, tie_rod=dr)
        steer.append([mm["steer"] for mm in rig.measure()])
    rig.reset()
    steer_per_tie_rod = [(steer[0][i] - steer[1][i]) / (2 * h) for i in range(2)]
    der = derive(p, rig.tyre)
    der_axle = (der.front, der.rear)[rig.axle_index]
    # link compliance (vehicle.linkage.hardpoints [compliance]): a lateral force towards the
    # centreline (the outer wheel's cornering force) and a braking force, per newton
    inboard = [np.array([0, -c.side * TEST_FORCE, 0]) for c in rig.ids]
    c_fy = rig.link_compliance(inboard)[0]
    c_fx = rig.link_compliance([np.array([-TEST_FORCE, 0, 0])] * 2)[0]
    # the same lateral force as a tyre gives it, with its aligning moment Mz = -t_p Fy (ISO)
    t_p = rig.tyre.pneumatic_trail(der_axle.static_corner_load)
    c_tyre = rig.link_compliance(inboard, [np.array([0, 0, -t_p * f[1]]) for f in inboard])[0]
    c_per_n = c_tyre["toe"] / TEST_FORCE
    # the same as steer coefficients of the planar model (vehicle.analytic.planar,
    # compliance_steer): ISO steer of the left wheel per N of its Fy and per N m of its Mz
    # (ISO-W; the right wheel is the mirror image), from forces on both wheels mirrored
    k_fy = -rig.link_compliance([np.array([0, c.side * TEST_FORCE, 0]) for c in rig.ids]
                                )[0]["toe"] / TEST_FORCE
    k_mz = -rig.link_compliance([np.zeros(3)] * 2, [np.array([0, 0, c.side * TEST_MOMENT])
                                                    for c in rig.ids])[0]["toe"] / TEST_MOMENT
    # steady-state understeer from that compliance steer: each wheel steers by c Fy_wheel,
    # Fy_wheel = m_axle a_y / 2 (vehicle.conventions: toe-out of the outer front wheel is
    # understeer, of the outer rear wheel oversteer)
    m_axle = 2 * der_axle.static_corner_load / GRAVITY
    us_compliance = (-1.0 if front else 1.0) * c_per_n * m_axle / 2
    return {
        "suspension": rig.hp.type, "hardpoints": rig.hp.name, "axle": rig.hp.axle,
        "camber": left["camber"], "gamma": left["gamma"], "toe": left["toe"],
        "caster": left["caster"], "kpi": left["kpi"], "scrub": left["scrub"],
        "trail": left["trail"], "track": rig.track,
        "wheel_centre_height": float(left["wheel_centre"][2]),
        "camber_gain": d("camber"), "bump_steer": d("toe"), "caster_gain": d("caster"),
        "half_track_gain": d("half_track"),
        "roll_centre_height": h_rc, "roll_centre_lateral": y_rc,
        "roll_centre_height_own": own[0],
        "roll_centre_height_force": left["contact"][1] * dyds_force,
        "anti_braking_pct_kinematic": anti(v[0]), "anti_braking_pct_force": anti(dxds_force),
        "motion_ratio": mr, "motion_ratio_slope": dmr,
        "coil_rate": k, "spring_free_length": rig.spring.free_length,
        "spring_length": left["spring_length"], "spring_force": spring_force,
        "wheel_rate": rate, "wheel_rate_closed_form": k * mr ** 2,
        "wheel_rate_preload_term": spring_force * dmr, "wheel_rate_target": rig.axle.spring_rate,
        "wheel_load": base, "sprung_corner_load": der_axle.sprung_corner_load,
        "roll_stiffness": k_roll, "roll_stiffness_closed_form": rate * rig.track ** 2 / 2,
        "travel_joint_rate": d("travel_joint"), "steer_per_tie_rod": steer_per_tie_rod[0],
        "tie_rod_force_per_fy": (fy["tie_rod_force"][0] - rig.loads()["tie_rod_force"][0])
        / TEST_FORCE,
        "compliance": dict(rig.hp.compliance),
        "compliance_toe_per_fy": c_fy["toe"] / TEST_FORCE,
        "compliance_camber_per_fy": c_fy["camber"] / TEST_FORCE,
        "lateral_compliance": -c_fy["contact"][1] * rig.ids[0].side / TEST_FORCE,
        "compliance_toe_per_fx": c_fx["toe"] / TEST_FORCE,
        "pneumatic_trail": t_p, "compliance_toe_per_fy_tyre": c_per_n,
        "compliance_understeer": us_compliance,
        "compliance_steer_per_fy": k_fy, "compliance_steer_per_mz": k_mz,
        "longitudinal_compliance": -c_fx["wheel_centre"][0] / TEST_FORCE,
    }


_COLUMNS = ("travel", "camber", "gamma", "toe", "steer", "caster", "kpi", "scrub", "trail",
            "half_track", "spring_length", "wheel_load")


def bump_curves(rig: KCRig, step: float = BUMP_STEP) -> dict[str, np.ndarray]:
    """Parallel bump and rebound, -rebound_clearance..+bump_clearance: left-wheel columns
    plus track, motion ratio, wheel rate and roll-centre height."""
    ax = rig.axle
    up = np.arange(0.0, ax.bump_clearance + 1e-9, step)
    down = -np.arange(step, ax.rebound_clearance + 1e-9, step)
    rows = {}
    for branch in (up, down):
        rig.reset()
        for s in branch:
            rig.set_travel(s, s)
            meas = rig.measure()
            row = {c: meas[0][c] for c in _COLUMNS if c in meas[0]}
            row["wheel_load"] = rig.loads()["wheel_load"][0]
            row["track"] = meas[0]["contact"][1] - meas[1]["contact"][1]
            row["roll_centre_height"] = rig.roll_centre()[1]
            rows[round(float(s), 9)] = row
    rig.reset()
    keys = sorted(rows)
    out = {c: np.array([rows[s][c] for s in keys]) for c in rows[keys[0]]}
    out["track_change"] = out["track"] - rig.track
    out["motion_ratio"] = -np.gradient(out["spring_length"], out["travel"])
    out["wheel_rate"] = np.gradient(out["wheel_load"], out["travel"])
    return out


def roll_curves(rig: KCRig, max_angle: float = ROLL_MAX, points: int = ROLL_POINTS
                ) -> dict[str, np.ndarray]:
    """Body roll phi (positive right side down) imposed by opposite pad travels."""
    t2 = rig.half_track[0]
    rows = {}
    angles = np.linspace(-max_angle, max_angle, points)
    for branch in (angles[angles >= 0], angles[angles < 0][::-1]):
        rig.reset()
        for phi in branch:
            s = t2 * math.tan(phi)
            rig.set_travel(-s, s)
            meas = rig.measure()
            loads = rig.loads()["wheel_load"]
            y_rc, h_rc, _ = rig.roll_centre()
            row = {"roll": phi}
            for k, tag in ((0, "left"), (1, "right")):
                for c in ("travel", "camber", "gamma", "toe", "caster", "kpi", "scrub"):
                    row[f"{c}_{tag}"] = meas[k][c]
                row[f"gamma_ground_{tag}"] = meas[k]["gamma"] + phi
                row[f"wheel_load_{tag}"] = loads[k]
            row["roll_moment"] = sum(loads[i] * meas[i]["wheel_centre"][1] for i in range(2))
            row["track"] = meas[0]["contact"][1] - meas[1]["contact"][1]
            row["roll_centre_height"] = h_rc
            row["roll_centre_lateral"] = y_rc
            rows[round(float(phi), 12)] = row
    rig.reset()
    keys = sorted(rows)
    return {c: np.array([rows[k][c] for k in keys]) for c in rows[keys[0]]}


# --------------------------------------------------------------------------------------------
# Files
# --------------------------------------------------------------------------------------------
#: units of the K&C curve columns (a ``_left`` / ``_right`` column has its quantity's unit)
CURVE_UNITS = {
    "travel": "m", "camber": "rad", "gamma": "rad", "gamma_ground": "rad", "toe": "rad",
    "steer": "rad", "caster": "rad", "kpi": "rad", "scrub": "m", "trail": "m",
    "half_track": "m", "spring_length": "m", "wheel_load": "N", "track": "m",
    "track_change": "m", "roll_centre_height": "m", "roll_centre_lateral": "m",
    "motion_ratio": "1", "wheel_rate": "N/m", "roll": "rad", "roll_moment": "N m",
}


def curve_unit(column: str) -> str:
    """The unit of a K&C curve column (:data:`CURVE_UNITS`); KeyError for an unknown one."""
    for tag in ("_left", "_right"):
        if column.endswith(tag):
            column = column[: -len(tag)]
    return CURVE_UNITS[column]


def _write_csv(path: Path, curves: dict[str, np.ndarray]) -> None:
    """The curves as CSV, each header cell ``name [unit]`` (as a result's channels.csv:
    vehicle.results.Result.read_csv reads both), SI units."""
    cols = list(curves)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([f"{c} [{curve_unit(c)}]" for c in cols])
        for i in range(len(curves[cols[0]])):
            w.writerow([f"{curves[c][i]:.9g}" for c in cols])


def _plot(path: Path, x, xlabel, panels, title) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ncol = 3
    nrow = math.ceil(len(panels) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(12, 3.0 * nrow), squeeze=False)
    for ax, (label, series) in zip(axes.flat, panels):
        for name, y in series:
            ax.plot(x, y, label=name)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        if len(series) > 1:
            ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


#: units of the design-point figures (:func:`design_point`; ``_design.json`` carries them)
DESIGN_UNITS = {
    **{k: "rad" for k in ("camber", "gamma", "toe", "caster", "kpi")},
    **{k: "m" for k in ("scrub", "trail", "track", "wheel_centre_height", "roll_centre_height",
                        "roll_centre_lateral", "roll_centre_height_own",
                        "roll_centre_height_force", "spring_free_length", "spring_length",
                        "pneumatic_trail")},
    **{k: "rad/m" for k in ("camber_gain", "bump_steer", "caster_gain", "travel_joint_rate",
                            "steer_per_tie_rod")},
    **{k: "N/m" for k in ("coil_rate", "wheel_rate", "wheel_rate_closed_form",
                          "wheel_rate_preload_term", "wheel_rate_target")},
    **{k: "rad/N" for k in ("compliance_toe_per_fy", "compliance_camber_per_fy",
                            "compliance_toe_per_fx", "compliance_toe_per_fy_tyre",
                            "compliance_steer_per_fy")},
    "half_track_gain": "1", "motion_ratio": "1", "motion_ratio_slope": "1/m",
    "anti_braking_pct_kinematic": "%", "anti_braking_pct_force": "%",
    "spring_force": "N", "wheel_load": "N", "sprung_corner_load": "N",
    "roll_stiffness": "N m/rad", "roll_stiffness_closed_form": "N m/rad",
    "tie_rod_force_per_fy": "1", "lateral_compliance": "m/N",
    "longitudinal_compliance": "m/N", "compliance_understeer": "rad/(m/s^2)",
    "compliance_steer_per_mz": "rad/(N m)", "compliance": "N/m per link (damping_time: s)",
}


def write_report(rig: KCRig, out: Path) -> list[Path]:
    """``<name>_design.json``, ``<name>_bump.csv/.png``, ``<name>_roll.csv/.png`` in ``out``
    (``<name>`` the hardpoint file's name, e.g. sedan_dw_front)."""
    tag = rig.hp.name
    dp = design_point(rig)              # everything computed before anything is written
    bump = bump_curves(rig)
    roll = roll_curves(rig)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    files = [out / f"{tag}_design.json", out / f"{tag}_bump.csv", out / f"{tag}_roll.csv",
             out / f"{tag}_bump.png", out / f"{tag}_roll.png"]
    files[0].write_text(json.dumps({**dp, "units": {k: DESIGN_UNITS[k] for k in dp
                                                    if k in DESIGN_UNITS}}, indent=2))
    _write_csv(files[1], bump)
    _write_csv(files[2], roll)
    dg, mm = 180 / math.pi, 1000.0
    s = bump["travel"] * mm
    _plot(files[3], s, "wheel travel [mm] (+ bump)", [
        ("camber [deg] (+ top out)", [("", bump["camber"] * dg)]),
        ("toe [deg] (+ in)", [("", bump["toe"] * dg)]),
        ("track change [mm]", [("", bump["track_change"] * mm)]),
        ("caster [deg]", [("", bump["caster"] * dg)]),
        ("kingpin inclination [deg]", [("", bump["kpi"] * dg)]),
        ("scrub radius [mm]", [("", bump["scrub"] * mm)]),
        ("wheel rate [N/mm]", [("", bump["wheel_rate"] / mm)]),
        ("motion ratio [1]", [("", bump["motion_ratio"])]),
        ("roll-centre height [mm]", [("", bump["roll_centre_height"] * mm)]),
    ], f"{rig.hp.name}: parallel bump / rebound (left wheel)")
    r = roll["roll"] * dg
    _plot(files[4], r, "body roll [deg] (+ right side down)", [
        ("camber to body [deg] (+ top out)", [("left", roll["camber_left"] * dg),
                                              ("right", roll["camber_right"] * dg)]),
        ("inclination to road, ISO [deg]", [("left", roll["gamma_ground_left"] * dg),
                                            ("right", roll["gamma_ground_right"] * dg)]),
        ("toe [deg] (+ in)", [("left", roll["toe_left"] * dg), ("right", roll["toe_right"] * dg)]),
        ("roll-centre height [mm]", [("", roll["roll_centre_height"] * mm)]),
        ("roll-centre lateral [mm] (+ left)", [("", roll["roll_centre_lateral"] * mm)]),
        ("roll moment [N m]", [("", roll["roll_moment"])]),
    ], f"{rig.hp.name}: roll (body fixed, pads opposite)")
    return files


def summary_lines(dp: dict) -> list[str]:
    dg, mm = 180 / math.pi, 1000.0
    return [
        f"{dp['hardpoints']} ({dp['suspension']}, {dp['axle']} axle) at design position:",
        f"  camber {dp['camber'] * dg:+.2f} deg, toe {dp['toe'] * dg:+.2f} deg, caster "
        f"{dp['caster'] * dg:.2f} deg, KPI {dp['kpi'] * dg:.2f} deg, scrub "
        f"{dp['scrub'] * mm:.1f} mm, trail {dp['trail'] * mm:.1f} mm, track {dp['track']:.4f} m",
        f"  camber gain {dp['camber_gain'] * dg / mm:+.4f} deg/mm, bump steer "
        f"{dp['bump_steer'] * dg / mm:+.5f} deg/mm, half-track gain {dp['half_track_gain']:+.3f}",
        f"  roll centre {dp['roll_centre_height'] * mm:.1f} mm (force method "
        f"{dp['roll_centre_height_force'] * mm:.1f} mm), "
        f"{'anti-dive' if dp['axle'] == 'front' else 'anti-lift'} "
        f"{dp['anti_braking_pct_kinematic']:.1f} %",
        f"  motion ratio {dp['motion_ratio']:.4f} (slope {dp['motion_ratio_slope']:+.3f} /m), "
        f"coil {dp['coil_rate'] / 1000:.2f} N/mm; wheel rate {dp['wheel_rate']:.0f} N/m vs "
        f"k MR^2 {dp['wheel_rate_closed_form']:.0f} N/m (preload term "
        f"{dp['wheel_rate_preload_term']:+.0f} N/m)",
        f"  link compliance ({_compliance_text(dp['compliance'])}): per kN towards the "
        f"centreline toe {dp['compliance_toe_per_fy'] * 1000 * dg:+.4f} deg, camber "
        f"{dp['compliance_camber_per_fy'] * 1000 * dg:+.4f} deg, patch "
        f"{dp['lateral_compliance'] * 1e6:.3f} mm; per kN of braking toe "
        f"{dp['compliance_toe_per_fx'] * 1000 * dg:+.4f} deg",
        f"  with the tyre's aligning moment (pneumatic trail {dp['pneumatic_trail'] * mm:.0f} "
        f"mm): toe {dp['compliance_toe_per_fy_tyre'] * 1000 * dg:+.4f} deg/kN, compliance "
        f"understeer {dp['compliance_understeer'] * GRAVITY * dg:+.3f} deg/g",
        f"  roll stiffness {dp['roll_stiffness'] / 1000:.2f} kN m/rad vs k_w t^2/2 "
        f"{dp['roll_stiffness_closed_form'] / 1000:.2f}; wheel load {dp['wheel_load']:.0f} N "
        f"(sprung corner load {dp['sprung_corner_load']:.0f} N)",
    ]


def _compliance_text(comp: dict) -> str:
    if not comp:
        return "all links rigid"
    return ", ".join(f"{k} {v / 1e6:g} kN/mm" for k, v in comp.items() if k != "damping_time")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("preset", nargs="?", default="sedan", help="vehicle preset or file")
    p.add_argument("--out", default="out/kc", help="report folder")
    p.add_argument("--suspension", default="all",
                   choices=("all",) + TYPES + tuple(SHIPPED.values()),
                   help="a shipped hardpoint file by name, a type (its front file), or all "
                   "(default: every shipped file, front and rear)")
    p.add_argument("--hardpoints", default=None, help="a hardpoint file instead (TOML)")
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")


def main(args=None) -> int:
    """``vehicle kc PRESET --out DIR``: ``args`` an argparse Namespace or a list of words."""
    if args is None or isinstance(args, (list, tuple)):
        ap = argparse.ArgumentParser(prog="vehicle kc", description=__doc__.split("\n\n")[0])
        add_arguments(ap)
        args = ap.parse_args(args)
    from vehicle.params import load_preset

    params = load_preset(args.preset, getattr(args, "set", None))
    if getattr(args, "hardpoints", None):
        sources = [args.hardpoints]
    elif args.suspension == "all":
        sources = list(SHIPPED.values())
    else:
        sources = [args.suspension]
    for src in sources:
        rig = make_rig(src, params)
        files = write_report(rig, Path(args.out))
        print("\n".join(summary_lines(json.loads(files[0].read_text()))))
        for f in files:
            print(f"  {f}")
    return 0


__all__ = ["KCRig", "build_rig", "make_rig", "spring_setup", "design_motion_ratio",
           "wheel_setup", "check_match",
           "trim_bump_steer",
           "design_point", "bump_curves", "roll_curves", "write_report", "main",
           "add_arguments"]


if __name__ == "__main__":  # python -m vehicle.linkage.kc sedan --out DIR
    raise SystemExit(main())
