"""MJCF of one linkage corner (double wishbone or MacPherson strut) with dm_control PyMJCF.

The corner model's frame is the hardpoint frame of vehicle.linkage.hardpoints (origin on
the ground at design ride height, under the axle line, on the centreline; ISO axes), and its
worldbody stands for the car body: attach it to a site of the chassis placed at that origin
(for the car: ``[axle.x, 0, -cg_height]`` in the chassis frame; for the K&C rig likewise).
Every body is built at its design position with its frame parallel to the body axes, so
``qpos0`` is the closed, design configuration and every loop-closing equality holds there.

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
Steering: the equality ``tie_rod`` is MuJoCo's single-tendon equality, length - design
length = ``eq_data[0]``; that datum is the tie rod's length change [m] (positive longer),
zero on a rear axle (a fixed toe link) and written by the tyre kernel on a steered axle
(vehicle.linkage.car: the road-wheel angle through the rig's inverse map). Lengthening a
tie rod that sits behind the axle pushes the steering arm outwards: toe-in (the left wheel
steers right, the right wheel left). This stands
for a rack whose ends move along y: to first order a rack travel r changes the tie rod's
length by r u_y (u the rod's unit vector, |u_y| ~ 0.99 here); it saves the rack's DOF and
its constraint row per corner (~12 % of the car's step).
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
from dm_control import mjcf

from vehicle import names
from vehicle.linkage.hardpoints import DOUBLE_WISHBONE, MCPHERSON, Hardpoints, strut_axis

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
    body.add("geom", type="capsule", fromto=list(a) + list(b), size=[radius], rgba=rgba,
             contype=0, conaffinity=0, group=2, density=0)


def _inertial(body, mass, inertia, pos=(0, 0, 0)):
    body.add("inertial", pos=list(pos), mass=mass, diaginertia=[inertia] * 3)


def build_corner(hp: Hardpoints, side: int, name: str = "corner",
                 spring: SpringSetup | None = None, wheel: WheelSetup | None = None,
                 compliant: bool = False) -> mjcf.RootElement:
    """One corner as a PyMJCF model named ``name`` (``fl``, ``fr`` ...).

    ``hp`` the left-side hardpoints (mirrored here for ``side = -1``), ``spring`` the
    coil-over (default: no spring), ``wheel`` the wheel's mass and size. ``compliant``: the
    links that ``hp.compliance`` names are springs (see :func:`_link`), the others rigid.
    """
    def link(tendon, nm):
        _link(c, tendon, nm, hp.compliance if compliant else {})

    spring = spring or SpringSetup()
    wheel = wheel or WheelSetup()
    h = hp.for_side(side)
    c = mjcf.RootElement(model=name)
    c.compiler.angle = "radian"
    wb = c.worldbody
    wc = h.wheel_centre
    r_loaded = h.loaded_radius

    # the tie rod's inner ball joint, fixed to the body (its length is the steering input)
    inner_site = wb.add("site", name="tie_rod_inner", pos=list(h["tie_rod_inner"]), size=[0.01])

    lf, lr, lb = h["lower_arm_front"], h["lower_arm_rear"], h["lower_ball"]
    lmid = 0.5 * (lf + lr)

    def legs(front, rear, ball_site, names, key):
        """Close an A-arm (pivots ``front``, ``rear`` on the body) on ``ball_site``."""
        for leg, pivot in zip(names, (front, rear)):
            site = wb.add("site", name=f"{leg}_pivot", pos=list(pivot), size=[0.01])
            t = c.tendon.add("spatial", name=leg, width=0.012, rgba=[0.35, 0.35, 0.38, 1])
            t.add("site", site=site)
            t.add("site", site=ball_site)
            link(t, key)

    if h.type == DOUBLE_WISHBONE:
        # lower arm, hinged on the body; the upright on its ball joint
        lower = wb.add("body", name=LOWER_ARM, pos=list(lmid))
        _inertial(lower, hp.masses["lower_arm"], ARM_INERTIA, pos=(lb - lmid) * 0.5)
        lower.add("joint", name=LOWER_ARM, type="hinge", axis=list(arm_axis(lf, lr, lb)),
                  pos=[0, 0, 0])
        _capsule(lower, lf - lmid, lb - lmid)
        _capsule(lower, lr - lmid, lb - lmid)
        lower.add("site", name=SITE_ARB, pos=list(h["arb_link"] - lmid), size=[0.01])
        upright = lower.add("body", name=UPRIGHT, pos=list(wc - lmid))
        upright.add("joint", name=LOWER_BALL, type="ball", pos=list(lb - wc))
        uf, ur, ub = h["upper_arm_front"], h["upper_arm_rear"], h["upper_ball"]
        ball = upright.add("site", name=UPPER_BALL, pos=list(ub - wc), size=[0.012])
        legs(uf, ur, ball, LEGS[DOUBLE_WISHBONE], "upper_link")
        upright.add("site", name=SITE_KINGPIN_LOWER, pos=list(lb - wc), size=[0.012])
        upright.add("site", name=SITE_KINGPIN_UPPER, pos=list(ub - wc), size=[0.012])
        _capsule(upright, lb - wc, ub - wc, radius=0.02, rgba=(0.55, 0.3, 0.2, 1))
        spring_upper = wb.add("site", name="spring_upper", pos=list(h["spring_upper"]),
                              size=[0.01])
        spring_lower = lower.add("site", name="spring_lower", pos=list(h["spring_lower"] - lmid),
                                 size=[0.01])
        upright_mass = hp.masses["upright"] + hp.masses["upper_arm"]   # the legs are massless
    elif h.type == MCPHERSON:
        top = h["strut_top"]
        e = strut_axis(h)
        strut = wb.add("body", name=STRUT, pos=list(top))
        _inertial(strut, hp.masses["strut"], 0.02, pos=-0.15 * e)
        strut.add("joint", name=STRUT_TOP, type="ball", pos=[0, 0, 0])
        _capsule(strut, [0, 0, 0], -0.3 * e, radius=0.012)
        strut.add("site", name=SITE_KINGPIN_UPPER, pos=[0, 0, 0], size=[0.012])
        spring_upper = strut.add("site", name="spring_upper", pos=list(h["spring_upper"] - top),
                                 size=[0.01])
        upright = strut.add("body", name=UPRIGHT, pos=list(wc - top))
        upright.add("joint", name=STRUT, type="slide", axis=list(e), pos=[0, 0, 0])
        upright.add("site", name=SITE_KINGPIN_LOWER, pos=list(lb - wc), size=[0.012])
        spring_lower = upright.add("site", name="spring_lower",
                                   pos=list(h["spring_lower"] - wc), size=[0.01])
        _capsule(upright, h["strut_lower"] - wc, h["spring_lower"] - wc, radius=0.03,
                 rgba=(0.55, 0.3, 0.2, 1))
        _capsule(upright, lb - wc, h["strut_lower"] - wc, radius=0.02, rgba=(0.55, 0.3, 0.2, 1))
        ball = upright.add("site", name=LOWER_BALL, pos=list(lb - wc), size=[0.01])
        legs(lf, lr, ball, LEGS[MCPHERSON], "lower_link")
        upright.add("site", name=SITE_ARB, pos=list(h["arb_link"] - wc), size=[0.01])
        upright_mass = hp.masses["upright"] + hp.masses["lower_arm"]   # the legs are massless
    else:  # pragma: no cover - rejected by the loader
        raise ValueError(h.type)

    _inertial(upright, upright_mass, UPRIGHT_INERTIA)
    upright.add("site", name=SITE_WHEEL_CENTRE, pos=[0, 0, 0], size=[0.015])
    upright.add("site", name=SITE_CONTACT, pos=[0, 0, -r_loaded], size=[0.015])
    tro = upright.add("site", name="tie_rod_outer", pos=list(h["tie_rod_outer"] - wc),
                      size=[0.01])
    _capsule(upright, [0, 0, 0], h["tie_rod_outer"] - wc, radius=0.012, rgba=(0.55, 0.3, 0.2, 1))

    w = upright.add("body", name=WHEEL, pos=[0, 0, 0])
    iy = wheel.spin_inertia
    w.add("inertial", pos=[0, 0, 0], mass=wheel.mass,
          diaginertia=[WHEEL_TRANSVERSE_INERTIA * iy, iy, WHEEL_TRANSVERSE_INERTIA * iy])
    w.add("joint", name=SPIN, type="hinge", axis=[0, 1, 0], limited=False, damping=0)
    vis = dict(contype=0, conaffinity=0, group=2, density=0)
    w.add("geom", name="tyre", type="cylinder", size=[wheel.radius, wheel.width / 2],
          zaxis=[0, 1, 0], rgba=[0.08, 0.08, 0.08, 0.6], **vis)
    w.add("geom", name="rim", type="cylinder", size=[0.62 * wheel.radius, wheel.width / 2 + 0.002],
          zaxis=[0, 1, 0], rgba=[0.75, 0.75, 0.78, 0.6], **vis)
    w.add("geom", name="spoke", type="box",
          size=[0.6 * wheel.radius, wheel.width / 2 + 0.004, 0.05 * wheel.radius],
          rgba=[0.9, 0.2, 0.1, 1], **vis)

    # tie rod: constant-length spatial tendon between its two ball joints
    tie = c.tendon.add("spatial", name=TIE_ROD, width=0.008, rgba=[0.2, 0.6, 0.2, 1])
    tie.add("site", site=inner_site)
    tie.add("site", site=tro)
    link(tie, "tie_rod")
    # the coil-over
    sp = c.tendon.add("spatial", name=SPRING, width=0.02, rgba=[0.8, 0.7, 0.1, 1],
                      stiffness=spring.coil_rate, damping=spring.damping,
                      springlength=[spring.free_length, spring.free_length]
                      if spring.free_length >= 0 else [-1, -1])
    sp.add("site", site=spring_upper)
    sp.add("site", site=spring_lower)
    return c


def _link(c: mjcf.RootElement, tendon, key: str, compliance: dict) -> None:
    """Make the spatial ``tendon`` (built at its design length) a link: a constant-length
    tendon equality of the same name (rigid), or, when ``compliance`` gives the link's
    stiffness ``k`` under ``key``, a linear spring-damper about its design length
    (``tendon_lengthspring``, stiffness k, damping ``damping_time`` * k): a link with its
    bushings in series, and one constraint row fewer. Either way the steering input of a
    tie rod is its length: ``eq_data[0]`` of the equality, or the spring length."""
    k = compliance.get(key)
    if k is None:
        c.equality.add("tendon", name=tendon.name, tendon1=tendon, solref=list(LINKAGE_SOLREF))
        return
    sites = [el.site for el in tendon.all_children()]
    p0, p1 = (np.asarray(s.pos, float) + _body_offset(s.parent) for s in sites)
    length = float(np.linalg.norm(p1 - p0))
    tendon.stiffness = k
    tendon.damping = compliance["damping_time"] * k
    tendon.springlength = [length, length]


def _body_offset(body) -> np.ndarray:
    """Position of ``body``'s frame in the corner model's frame (bodies are built
    unrotated, so offsets add)."""
    off = np.zeros(3)
    while body is not None and getattr(body, "tag", "") == "body":
        off += np.asarray(body.pos if body.pos is not None else [0, 0, 0], float)
        body = body.parent
    return off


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


def close_loops(model, data, tol: float = 1e-11, max_iter: int = 60) -> int:
    """Move ``data.qpos`` onto the manifold where every active equality holds (Gauss-Newton,
    minimum-norm steps, so unconstrained coordinates such as the wheel spin stay put).
    Returns the number of iterations; raises RuntimeError if it does not converge."""
    for it in range(max_iter):
        r, jac, _ = _equality_rows(model, data)
        if r.size == 0 or np.max(np.abs(r)) < tol:
            return it
        dq = -np.linalg.lstsq(jac, r, rcond=None)[0]
        step = np.max(np.abs(dq))
        if step > 0.05:  # keep far moves on the manifold's basin
            dq *= 0.05 / step
        mujoco.mj_integratePos(model, data.qpos, dq, 1.0)
    raise RuntimeError(f"linkage loops did not close: residual {np.max(np.abs(r)):.3g}")


def equilibrium(model, data, qfrc_applied: np.ndarray | None = None):
    """Quasi-static equality forces at the current (closed) position, zero velocity.

    Solves J^T f + qfrc_passive - qfrc_bias + qfrc_applied = 0 for the equality forces f
    (least squares). Returns (f, equality id of each row, residual generalized force); the
    residual is zero when the constraints carry every load (no free coordinate is loaded).
    """
    data.qvel[:] = 0.0
    r, jac, ids = _equality_rows(model, data)
    mujoco.mj_fwdVelocity(model, data)
    q = data.qfrc_passive - data.qfrc_bias
    if qfrc_applied is not None:
        q = q + qfrc_applied
    f = np.linalg.lstsq(jac.T, -q, rcond=None)[0]
    return f, ids, jac.T @ f + q


__all__ = ["build_corner", "SpringSetup", "WheelSetup", "close_loops", "equilibrium",
           "LINKAGE_SOLREF", "LINKAGE_SOLIMP", "TRAVEL_JOINT", "LEGS",
           "arm_axis", "corner_site_position"]
