"""The kinematics-and-compliance (K&C) machine for a linkage axle: body fixed, wheels on pads.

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

The rig measures the car (vehicle.linkage.setup gives the springs it is built with); the car
never builds a rig. The tests it runs are in vehicle.linkage.kc, their files in
vehicle.studies.kc_report.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from vehicle.linkage.build import (LINKAGE_SOLIMP, LINKAGE_SOLREF, SITE_CONTACT,
                                   SITE_KINGPIN_LOWER, SITE_KINGPIN_UPPER, SPRING, TIE_ROD,
                                   TRAVEL_JOINT, LEGS, UPRIGHT, SpringSetup, add_corner,
                                   close_loops, corner_site_position, equilibrium)
from vehicle.linkage.corner import wheel_attitude
from vehicle.linkage.hardpoints import HardpointError, Hardpoints
from vehicle.linkage.setup import FD_STEP, axle_index, wheel_setup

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
            gamma, steer = wheel_attitude(R)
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


__all__ = ["KCRig", "build_rig", "AXLE_CORNERS", "PAD_MASS", "CARRIER_MASS"]
