"""The tests of a K&C machine (vehicle.linkage.rig) on a linkage axle: the design point,
bump and roll curves, contact-patch forces, link compliance, the bump-steer trim.

Quantities and signs: vehicle.linkage.rig. The rig of a hardpoint file (:func:`make_rig`)
carries the coil-over the car would get (vehicle.linkage.setup); :func:`installed_design` is
the design point of a car's own linkage axle (vehicle.linkage.car). Files and the
``vehicle kc`` command: vehicle.studies.kc_report.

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
force change under a test force over its stiffness is its extension, and the closure at
those lengths gives the compliance steer, camber and patch displacement per newton (first
order, exact for the linear springs at small loads). The arm pivots and ball joints stay rigid.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np

from vehicle.conventions import GRAVITY
from vehicle.derived import derive
from vehicle.linkage.build import SpringSetup
from vehicle.linkage.car import axle_setup
from vehicle.linkage.hardpoints import HardpointError, Hardpoints, load_hardpoints
from vehicle.linkage.rig import KCRig, build_rig
from vehicle.linkage.setup import FD_STEP, check_match, spring_setup
from vehicle.params import load_preset
from vehicle.tyres import make_tyre

BUMP_STEP = 0.005       # m between points of the bump curves
ROLL_MAX = math.radians(4.0)
ROLL_POINTS = 33
TEST_FORCE = 1000.0     # N applied at the contact patch
TEST_MOMENT = 100.0     # N m about z on the upright (an aligning moment)


def make_rig(suspension: str | Hardpoints = "double_wishbone", params=None, tyre=None,
             preload: bool = True) -> KCRig:
    """The K&C rig of a hardpoint file (name, type or path) on a vehicle (default sedan)."""
    params = load_preset("sedan") if params is None else params
    tyre = make_tyre(params) if tyre is None else tyre
    hp = suspension if isinstance(suspension, Hardpoints) else load_hardpoints(suspension)
    check_match(hp, params, tyre)
    return KCRig(hp, params, tyre, spring_setup(hp, params, tyre, preload))


def installed_design(params, tyre, axle: int = 0) -> dict:
    """:func:`design_point` of the linkage axle ``axle`` (0 front, 1 rear) of ``params`` as
    the car builds it (vehicle.linkage.car.axle_setup: its masses and coil-over)."""
    s = axle_setup(params, tyre, axle)
    return design_point(KCRig(s.hp, params, tyre, s.spring))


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


def design_point(rig: KCRig, h: float = FD_STEP) -> dict:
    """Every number at design position (SI; see the module docstring)."""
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


__all__ = ["KCRig", "build_rig", "make_rig", "installed_design", "spring_setup", "check_match",
           "trim_bump_steer", "design_point", "bump_curves", "roll_curves", "HardpointError",
           "load_hardpoints", "SpringSetup"]
