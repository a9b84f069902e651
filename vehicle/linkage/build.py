"""One linkage corner (double wishbone or MacPherson strut), built with ``mujoco.MjSpec``.

:func:`add_corner` creates the corner's bodies, joints, sites, tendons and equalities in a
spec, under a name prefix, in the frame of a parent body that stands for the car body: the
car (vehicle.linkage.car, vehicle/build.py) puts it on its chassis with the hardpoint
frame's origin at ``[axle.x, 0, -cg_height]``; :func:`build_corner` makes a standalone spec
of it; the K&C rig (vehicle.linkage.kc) adds two to its own. The hardpoint frame is that of
vehicle.linkage.hardpoints (origin on the ground at design ride height, under the axle
line, on the centreline; ISO axes). Every body is built at its design position with its
frame parallel to the body axes, so ``qpos0`` is the closed, design configuration and every
loop-closing equality holds there.

Double wishbone (4 joint DOF, 3 constraint equations -> 1 DOF of travel):
    body -- hinge ``lower_arm`` -- lower arm -- ball ``lower_ball`` -- upright -- hinge
    ``spin`` -- wheel; the upper arm is its two legs, the spatial tendons
    ``upper_link_front`` and ``upper_link_rear`` from the body pivots to the upper ball
    joint on the upright, each held at its design length by a tendon equality of the same
    name: a rigid triangle on two body-fixed vertices turns about the axis through them, so
    this is the hinged A-arm exactly, with one DOF and one constraint row fewer than a
    hinged arm body closed by a 3-row connect. The arm's mass goes to the upright (its ball
    end) in the car (vehicle.linkage.car); the legs are massless. Tie rod (toe link on a
    rear axle): the spatial tendon ``tie_rod`` from its inner ball joint on the body to the
    steering arm, held by the equality ``tie_rod`` (a rigid link with ball joints at both
    ends, less its own spin).
MacPherson strut (4 joint DOF, 3 constraint equations -> 1 DOF of travel):
    body -- ball ``strut_top`` (top mount) -- strut rod -- slide ``strut`` along the strut
    axis -- upright (the strut tube and knuckle) -- hinge ``spin`` -- wheel; the lower arm
    is its two legs, the spatial tendons ``lower_link_front`` and ``lower_link_rear`` from
    the body pivots to the lower ball joint on the upright (the hinged A-arm exactly, as
    the double wishbone's upper arm; its mass goes to the upright); tie rod as above.
Travel joint (:data:`TRAVEL_JOINT`): the lower-arm hinge of a double wishbone, the strut
slide of a MacPherson -- the corner's one free coordinate besides the steer; the car names
it ``suspension`` (vehicle.names) and puts the bump stops and the anti-roll bar on it.
Steering: the tie rod's length is the steering input. On the rig the equality ``tie_rod``
(MuJoCo's single-tendon equality, length - design length = ``eq_data[0]``) sets it; on
the car an actuator on the tie-rod tendon does, from MjData (vehicle.linkage.car): a force
k dl on a compliant tie rod (spring k about its design length: the spring length moves by
dl), or the steering servo's force on a rigid one. dl is the tie rod's length change [m]
(positive longer), zero on a rear axle (a fixed toe link). Lengthening a tie rod that sits
behind the axle pushes the steering arm outwards: toe-in (the left wheel steers right, the
right wheel left). This stands for a rack whose ends move along y: to first order a rack
travel r changes the tie rod's length by r u_y (u the rod's unit vector, |u_y| ~ 0.99
here); it saves the rack's DOF and its constraint row per corner.
Spring and damper: the spatial tendon ``spring`` between the seats ``spring_upper`` and
``spring_lower``, with the coil rate as tendon stiffness, the free length as its spring
length and the damper as tendon damping (coil-over: the damper shares the spring's motion
ratio).

Joint signs: the lower-arm hinge turns positive in bump on both sides (its axis is
oriented so that the ball joint rises), the strut slide is positive in bump (axis towards
the top mount), spin is +y on both sides (positive rolling forward; frames are never mirrored, only
the hardpoints are). The upright's frame has its y axis along the spin axis and the wheel
is its child on ``spin`` -- what the tyre kernel (vehicle.contact) reads.

Anti-roll bar hook: the site ``arb_link`` (the drop link's lower end, on the lower arm of a
double wishbone, on the upright of a MacPherson) and the travel joint. A bar of wheel rate
``k_bar`` (vehicle.conventions) is a fixed tendon over the two travel joints with
coefficients +-1/rate, rate = d(joint)/ds the joint motion per wheel travel that the K&C
rig reports (vehicle.linkage.kc, ``travel_joint_rate``); a bar through drop links would be
a spatial tendon pair from ``arb_link``.

Loop closure and statics with MuJoCo's own constraint definitions: :func:`close_loops`
(Newton steps on the equality residuals ``efc_pos`` with their Jacobian ``efc_J``) and
:func:`equilibrium` (the equality forces balancing the passive and applied forces).
"""
from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from vehicle import names
from vehicle.linkage.hardpoints import DOUBLE_WISHBONE, MCPHERSON, Hardpoints, strut_axis
from vehicle.build_parts import add_wheel_visual

# ---- element names inside one corner model (PyMJCF prefixes them: ``fl/lower_arm``) -------
UPRIGHT, WHEEL, SPIN = "upright", "wheel", "spin"    # as vehicle.names
LOWER_ARM, STRUT = "lower_arm", "strut"
UPPER_LINK_FRONT, UPPER_LINK_REAR = "upper_link_front", "upper_link_rear"   # tendons, equalities
LOWER_LINK_FRONT, LOWER_LINK_REAR = "lower_link_front", "lower_link_rear"   # (MacPherson)
#: each type's travel joint (see the module docstring)
TRAVEL_JOINT = {DOUBLE_WISHBONE: LOWER_ARM, MCPHERSON: STRUT}
#: each type's legs (spatial tendons closing an A-arm on the upright's ball joint)
LEGS = {DOUBLE_WISHBONE: (UPPER_LINK_FRONT, UPPER_LINK_REAR),
        MCPHERSON: (LOWER_LINK_FRONT, LOWER_LINK_REAR)}
LOWER_BALL, UPPER_BALL, STRUT_TOP = "lower_ball", "upper_ball", "strut_top"
SPRING, TIE_ROD = "spring", names.TIE_ROD_EQUALITY   # tendons; TIE_ROD is also an equality
SITE_WHEEL_CENTRE, SITE_CONTACT = "wheel_centre", "contact"
SITE_KINGPIN_LOWER, SITE_KINGPIN_UPPER = "kingpin_lower", "kingpin_upper"
SITE_ARB = "arb_link"

LINKAGE_SOLREF = (0.004, 1.0)     # stiff, critically damped loop closures (1 ms steps)
# near-hard loop closures under mj_step (the car; the K&C rig's compliant runs): a soft
# equality's steady error under a load F is about (1 - d) / d * F / (m_eff k) (MuJoCo's
# impedance d, reference stiffness k); the default d = 0.95 lets the light steering linkage
# yield by ~0.03 rad under cornering tie-rod loads, d = 0.9999 holds it to ~1e-4 rad
# (tests/test_linkage_car.py). The exact closures (close_loops) do not depend on it.
LINKAGE_SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)
ARM_INERTIA = 0.03                # kg m^2 per axis, arms (rods of ~0.35 m, 2-3 kg)
UPRIGHT_INERTIA = 0.1             # kg m^2 per axis (as vehicle.derived)
WHEEL_TRANSVERSE_INERTIA = 0.5    # fraction of the spin inertia about x and z (as derived)


@dataclass(frozen=True)
class SpringSetup:
    """The coil-over of one corner: coil rate [N/m], free length [m], damper [N s/m]."""

    coil_rate: float = 0.0
    free_length: float = -1.0      # -1: the design length (no preload)
    damping: float = 0.0


@dataclass(frozen=True)
class WheelSetup:
    """The wheel on the upright: mass [kg], spin inertia [kg m^2], tyre size for drawing."""

    mass: float = 19.0
    spin_inertia: float = 1.7
    radius: float = 0.344
    width: float = 0.205


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def arm_axis(front: np.ndarray, rear: np.ndarray, ball: np.ndarray) -> np.ndarray:
    """Unit pivot axis of an arm, oriented so that a positive rotation raises the ball."""
    axis = _unit(front - rear)
    mid = 0.5 * (front + rear)
    if np.cross(axis, ball - mid)[2] < 0:
        axis = -axis
    return axis


def _capsule(body, a, b, radius=0.012, rgba=(0.35, 0.35, 0.38, 1)):
    if np.linalg.norm(np.asarray(b) - np.asarray(a)) < 1e-6:
        return
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=list(a) + list(b),
                  size=[radius, 0, 0], rgba=list(rgba), contype=0, conaffinity=0, group=2,
                  density=0)


def _body(parent, name, pos, mass, inertia, ipos=(0, 0, 0)):
    return parent.add_body(name=name, pos=list(pos), explicitinertial=True, mass=mass,
                           ipos=list(ipos), inertia=[inertia] * 3)


def add_corner(spec: mujoco.MjSpec, parent, prefix: str, hp: Hardpoints, side: int,
               origin=(0.0, 0.0, 0.0), spring: SpringSetup | None = None,
               wheel: WheelSetup | None = None, compliant: bool = False,
               visual: bool = False, rig_sites: bool = False,
               steered: bool = False) -> dict:
    """Create one corner in ``spec``, its elements named ``prefix/...`` (``prefix`` empty:
    bare names), its hardpoint frame at ``origin`` in the frame of ``parent`` (the body
    standing for the car body).

    ``hp`` the left-side hardpoints (mirrored here for ``side = -1``), ``spring`` the
    coil-over (default: no spring), ``wheel`` the wheel's mass and size. ``compliant``: the
    links that ``hp.compliance`` names are springs (see :func:`_link`), the others rigid.
    ``visual``: drawn arms and wheel (group 2); ``rig_sites``: the measurement sites of the
    K&C rig (wheel centre, contact, kingpin, bar link); ``steered``: the car's steer
    actuator holds the tie rod (a rigid one then gets no equality). Returns the tie rod's
    ``{"tendon": name, "length": design length [m], "stiffness": k or None (rigid)}``.
    """
    def nm(n):
        return f"{prefix}/{n}" if prefix else n

    o = np.asarray(origin, dtype=float)

    def site(body, n, pos, size=0.01, needed=True):
        if needed:
            body.add_site(name=nm(n), pos=list(pos), size=[size, 0, 0])

    def link(tendon, key):
        return _link(spec, tendon, key, hp.compliance if compliant else {})

    def tendon(name, a, b, width, rgba, **kw):
        t = spec.add_tendon(name=nm(name), width=width, rgba=list(rgba), **kw)
        t.wrap_site(nm(a))
        t.wrap_site(nm(b))
        return t

    def capsule(body, a, b, **kw):
        if visual:
            _capsule(body, a, b, **kw)

    spring = spring or SpringSetup()
    wheel = wheel or WheelSetup()
    h = hp.for_side(side)
    wc = h.wheel_centre
    r_loaded = h.loaded_radius
    grey = (0.35, 0.35, 0.38, 1)
    rust = (0.55, 0.3, 0.2, 1)

    # the tie rod's inner ball joint, fixed to the body (its length is the steering input)
    site(parent, "tie_rod_inner", o + h["tie_rod_inner"])
    lf, lr, lb = h["lower_arm_front"], h["lower_arm_rear"], h["lower_ball"]
    lmid = 0.5 * (lf + lr)

    def legs(front, rear, ball, leg_names, key):
        """Close an A-arm (pivots ``front``, ``rear`` on the body) on the site ``ball``."""
        for leg, pivot in zip(leg_names, (front, rear)):
            site(parent, f"{leg}_pivot", o + pivot)
            link(tendon(leg, f"{leg}_pivot", ball, 0.012, grey), key)

    if h.type == DOUBLE_WISHBONE:
        # lower arm, hinged on the body; the upright on its ball joint
        lower = _body(parent, nm(LOWER_ARM), o + lmid, hp.masses["lower_arm"], ARM_INERTIA,
                      ipos=(lb - lmid) * 0.5)
        lower.add_joint(name=nm(LOWER_ARM), type=mujoco.mjtJoint.mjJNT_HINGE,
                        axis=list(arm_axis(lf, lr, lb)), pos=[0, 0, 0])
        capsule(lower, lf - lmid, lb - lmid)
        capsule(lower, lr - lmid, lb - lmid)
        site(lower, SITE_ARB, h["arb_link"] - lmid, needed=rig_sites)
        upright_mass = hp.masses["upright"] + hp.masses["upper_arm"]   # the legs are massless
        upright = _body(lower, nm(UPRIGHT), wc - lmid, upright_mass, UPRIGHT_INERTIA)
        upright.add_joint(name=nm(LOWER_BALL), type=mujoco.mjtJoint.mjJNT_BALL, pos=list(lb - wc))
        uf, ur, ub = h["upper_arm_front"], h["upper_arm_rear"], h["upper_ball"]
        site(upright, UPPER_BALL, ub - wc, size=0.012)
        legs(uf, ur, UPPER_BALL, LEGS[DOUBLE_WISHBONE], "upper_link")
        site(upright, SITE_KINGPIN_LOWER, lb - wc, size=0.012, needed=rig_sites)
        site(upright, SITE_KINGPIN_UPPER, ub - wc, size=0.012, needed=rig_sites)
        capsule(upright, lb - wc, ub - wc, radius=0.02, rgba=rust)
        site(parent, "spring_upper", o + h["spring_upper"])
        site(lower, "spring_lower", h["spring_lower"] - lmid)
    elif h.type == MCPHERSON:
        top = h["strut_top"]
        e = strut_axis(h)
        strut = _body(parent, nm(STRUT), o + top, hp.masses["strut"], 0.02, ipos=-0.15 * e)
        strut.add_joint(name=nm(STRUT_TOP), type=mujoco.mjtJoint.mjJNT_BALL, pos=[0, 0, 0])
        capsule(strut, [0, 0, 0], -0.3 * e, radius=0.012)
        site(strut, SITE_KINGPIN_UPPER, [0, 0, 0], size=0.012, needed=rig_sites)
        site(strut, "spring_upper", h["spring_upper"] - top)
        upright_mass = hp.masses["upright"] + hp.masses["lower_arm"]   # the legs are massless
        upright = _body(strut, nm(UPRIGHT), wc - top, upright_mass, UPRIGHT_INERTIA)
        upright.add_joint(name=nm(STRUT), type=mujoco.mjtJoint.mjJNT_SLIDE, axis=list(e),
                          pos=[0, 0, 0])
        site(upright, SITE_KINGPIN_LOWER, lb - wc, size=0.012, needed=rig_sites)
        site(upright, "spring_lower", h["spring_lower"] - wc)
        capsule(upright, h["strut_lower"] - wc, h["spring_lower"] - wc, radius=0.03, rgba=rust)
        capsule(upright, lb - wc, h["strut_lower"] - wc, radius=0.02, rgba=rust)
        site(upright, LOWER_BALL, lb - wc)
        legs(lf, lr, LOWER_BALL, LEGS[MCPHERSON], "lower_link")
        site(upright, SITE_ARB, h["arb_link"] - wc, needed=rig_sites)
    else:  # pragma: no cover - rejected by the loader
        raise ValueError(h.type)

    site(upright, SITE_WHEEL_CENTRE, [0, 0, 0], size=0.015, needed=rig_sites)
    site(upright, SITE_CONTACT, [0, 0, -r_loaded], size=0.015, needed=rig_sites)
    site(upright, "tie_rod_outer", h["tie_rod_outer"] - wc)
    capsule(upright, [0, 0, 0], h["tie_rod_outer"] - wc, radius=0.012, rgba=rust)

    iy = wheel.spin_inertia
    w = upright.add_body(name=nm(WHEEL), pos=[0, 0, 0], explicitinertial=True, ipos=[0, 0, 0],
                         mass=wheel.mass,
                         inertia=[WHEEL_TRANSVERSE_INERTIA * iy, iy, WHEEL_TRANSVERSE_INERTIA * iy])
    w.add_joint(name=nm(SPIN), type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 1, 0], damping=0)
    if visual:

        add_wheel_visual(spec, w, prefix, wheel.radius, wheel.width, alpha=0.6)

    # tie rod: constant-length spatial tendon between its two ball joints
    tie = tendon(TIE_ROD, "tie_rod_inner", "tie_rod_outer", 0.008, (0.2, 0.6, 0.2, 1))
    tie_length = float(np.linalg.norm(h["tie_rod_outer"] - h["tie_rod_inner"]))
    k_tie = hp.compliance.get("tie_rod") if compliant else None
    if k_tie is not None or not steered:
        k_tie = link(tie, "tie_rod")
    # the coil-over (free length -1: the design length, computed by the compiler)
    free = spring.free_length if spring.free_length >= 0 else -1.0
    tendon(SPRING, "spring_upper", "spring_lower", 0.02, (0.8, 0.7, 0.1, 1),
           stiffness=spring.coil_rate, damping=spring.damping, springlength=[free, free])
    return {"tendon": nm(TIE_ROD), "length": tie_length, "stiffness": k_tie}


def build_corner(hp: Hardpoints, side: int, name: str = "corner",
                 spring: SpringSetup | None = None, wheel: WheelSetup | None = None,
                 compliant: bool = False) -> mujoco.MjSpec:
    """One corner alone (its worldbody the car body), as a ``mujoco.MjSpec`` named
    ``name``, with the rig's measurement sites (:func:`add_corner`)."""
    spec = mujoco.MjSpec()
    spec.modelname = name
    spec.compiler.degree = False
    add_corner(spec, spec.worldbody, "", hp, side, spring=spring, wheel=wheel,
               compliant=compliant, rig_sites=True)
    return spec


def _link(spec, tendon, key: str, compliance: dict):
    """Make the spatial ``tendon`` (built at its design length) a link: a
    constant-length tendon equality of the same name (rigid), or, when ``compliance`` gives
    the link's stiffness ``k`` under ``key``, a linear spring-damper about its design length
    (stiffness k, damping ``damping_time`` * k; spring length -1: the compiler's design
    length): a link with its bushings in series, and one constraint row fewer. Returns k,
    or None for a rigid link."""
    k = compliance.get(key)
    if k is None:
        spec.add_equality(name=tendon.name, type=mujoco.mjtEq.mjEQ_TENDON, name1=tendon.name,
                          solref=list(LINKAGE_SOLREF))
        return None
    tendon.stiffness = [k, 0.0, 0.0]        # (MuJoCo 4: linear coefficient first)
    tendon.damping = [compliance["damping_time"] * k, 0.0, 0.0]
    tendon.springlength = [-1.0, -1.0]
    return float(k)


def corner_site_position(params, axle: int = 0) -> list[float]:
    """Where the corner frame's origin (ground, axle line, centreline) sits in the chassis
    frame of vehicle/build.py (origin at the sprung CG)."""
    return [params.axles[axle].x, 0.0, -params.cg_height]


# --------------------------------------------------------------------------------------------
# Loop closure and statics on a compiled model, with MuJoCo's equality constraints
# --------------------------------------------------------------------------------------------
def _equality_rows(model, data):
    """Rows of the equality constraints: (residuals, dense Jacobian, equality ids)."""
    mujoco.mj_fwdPosition(model, data)
    n = data.nefc
    kind = data.efc_type[:n]
    rows = np.flatnonzero(kind == mujoco.mjtConstraint.mjCNSTR_EQUALITY)
    if mujoco.mj_isSparse(model):
        jac = np.zeros((n, model.nv))
        mujoco.mju_sparse2dense(jac, data.efc_J, data.efc_J_rownnz[:n], data.efc_J_rowadr[:n],
                                data.efc_J_colind)
    else:
        jac = data.efc_J[:n * model.nv].reshape(n, model.nv)
    return data.efc_pos[rows].copy(), jac[rows].copy(), data.efc_id[rows].copy()


def _constraint_rows(model, data, extra=None):
    """The equality rows (:func:`_equality_rows`) and, below them, the rows ``extra(model,
    data) -> (residuals, Jacobian)`` adds (a constraint of the caller's that is no MuJoCo
    equality, e.g. an imposed wheel-centre height; equality id -1)."""
    r, jac, ids = _equality_rows(model, data)
    if extra is None:
        return r, jac, ids
    r_x, jac_x = extra(model, data)
    return (np.concatenate([r, r_x]), np.vstack([jac, jac_x]),
            np.concatenate([ids, np.full(len(r_x), -1)]))


def close_loops(model, data, tol: float = 1e-11, max_iter: int = 60, extra=None) -> int:
    """Move ``data.qpos`` onto the manifold where every active equality (and every row of
    ``extra``, see :func:`_constraint_rows`) holds (Gauss-Newton, minimum-norm steps, so
    unconstrained coordinates such as the wheel spin stay put).
    Returns the number of iterations; raises RuntimeError if it does not converge."""
    for it in range(max_iter):
        r, jac, _ = _constraint_rows(model, data, extra)
        if r.size == 0 or np.max(np.abs(r)) < tol:
            return it
        dq = -np.linalg.lstsq(jac, r, rcond=None)[0]
        step = np.max(np.abs(dq))
        if step > 0.05:  # keep far moves on the manifold's basin
            dq *= 0.05 / step
        mujoco.mj_integratePos(model, data.qpos, dq, 1.0)
    raise RuntimeError(f"linkage loops did not close: residual {np.max(np.abs(r)):.3g}")


def equilibrium(model, data, qfrc_applied: np.ndarray | None = None, extra=None):
    """Quasi-static equality forces at the current (closed) position, zero velocity.

    Solves J^T f + qfrc_passive - qfrc_bias + qfrc_applied = 0 for the equality forces f
    (least squares), with the rows of ``extra`` as well (:func:`_constraint_rows`; id -1).
    Returns (f, equality id of each row, residual generalized force); the residual is zero
    when the constraints carry every load (no free coordinate is loaded).
    """
    data.qvel[:] = 0.0
    r, jac, ids = _constraint_rows(model, data, extra)
    mujoco.mj_fwdVelocity(model, data)
    q = data.qfrc_passive - data.qfrc_bias
    if qfrc_applied is not None:
        q = q + qfrc_applied
    f = np.linalg.lstsq(jac.T, -q, rcond=None)[0]
    return f, ids, jac.T @ f + q


__all__ = ["add_corner", "build_corner", "SpringSetup", "WheelSetup", "close_loops", "equilibrium",
           "LINKAGE_SOLREF", "LINKAGE_SOLIMP", "TRAVEL_JOINT", "LEGS",
           "arm_axis", "corner_site_position"]
