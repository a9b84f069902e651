"""Linkage corners (vehicle.linkage): hardpoint files, the MJCF mechanism, and its geometry at
design position against closed forms computed here from the TOML numbers alone.

Independent references (none uses vehicle.linkage's measurement code):
* steering-axis angles and offsets from the two hardpoints of the axis (atan of their
  differences; intercept with the ground by similar triangles);
* the roll centre of the instant-centre construction: each arm's plane (its pivot axis and
  its ball joint; for the strut, the plane through the top mount normal to the strut axis)
  cut with the transverse plane of the wheel centre gives two lines of the front view, which
  meet at the instant centre IC; the roll centre is where the line contact patch -> IC
  crosses the centreline (Milliken, RCVD ch. 17; Dixon, Suspension Geometry and
  Computation, ch. 6). Tolerance 5 mm (the issue's); the construction ignores the steer
  rotation that a residual bump steer adds, worth about (t/2) * trail * d(toe)/ds.
"""
from __future__ import annotations

import copy
import math
import tomllib

import mujoco
import numpy as np
import pytest

from vehicle import paths
from vehicle.linkage import build, hardpoints, kc

from conftest import LINKAGE_FILES as FILES   # every shipped hardpoint file: its type

DW_FRONT, MCP_FRONT, DW_REAR = "sedan_dw_front", "sedan_mcpherson_front", "sedan_dw_rear"
DEG = math.pi / 180


def _raw(name: str) -> dict:
    return tomllib.loads((paths.hardpoints_dir() / f"{name}.toml").read_text())


def _pts(raw: dict) -> dict[str, np.ndarray]:
    return {k: np.asarray(v, float) for k, v in raw["hardpoints"].items()}


def instant_centre_roll_centre(raw: dict) -> tuple[float, float, float]:
    """(y_IC, z_IC, roll-centre height) of the left corner by the two-plane construction."""
    p = _pts(raw)
    wc = np.asarray(raw["wheel"]["centre"], float)

    def arm_plane(front, rear, ball):
        n = np.cross(front - rear, ball - rear)
        return n / np.linalg.norm(n), ball

    planes = [arm_plane(p["lower_arm_front"], p["lower_arm_rear"], p["lower_ball"])]
    if raw["meta"]["type"] == "double_wishbone":
        planes.append(arm_plane(p["upper_arm_front"], p["upper_arm_rear"], p["upper_ball"]))
    else:
        e = p["strut_top"] - p["strut_lower"]
        planes.append((e / np.linalg.norm(e), p["strut_top"]))
    # each plane n . (x - q) = 0 cut by x = x_wc: n_y y + n_z z = n . q - n_x x_wc
    a = np.array([[n[1], n[2]] for n, _ in planes])
    b = np.array([n @ q - n[0] * wc[0] for n, q in planes])
    y_ic, z_ic = np.linalg.solve(a, b)
    y_c = wc[1]                                   # contact point under the wheel centre
    return float(y_ic), float(z_ic), float(z_ic * y_c / (y_c - y_ic))


# ---- hardpoint files ---------------------------------------------------------------------
@pytest.mark.parametrize("kind", FILES)
def test_hardpoint_file_loads_and_mirrors(kind):
    hp = hardpoints.load_hardpoints(kind)
    assert hp.type == FILES[kind] and set(hp.points) == set(hardpoints.POINTS[FILES[kind]])
    assert hp.axle == kind.rsplit("_", 1)[1]
    right = hp.for_side(-1)
    for k, v in hp.points.items():
        assert right[k] == pytest.approx(v * [1, -1, 1], abs=0)
    assert right.for_side(1)["lower_ball"] == pytest.approx(hp["lower_ball"])


def test_hardpoint_errors(tmp_path):
    raw = _raw(DW_FRONT)
    bad = copy.deepcopy(raw)
    del bad["hardpoints"]["upper_ball"]
    with pytest.raises(hardpoints.HardpointError, match="upper_ball"):
        hardpoints.from_dict(bad)
    bad = copy.deepcopy(raw)
    bad["hardpoints"]["lower_ball"][1] *= -1
    with pytest.raises(hardpoints.HardpointError, match="left"):
        hardpoints.from_dict(bad)
    bad = copy.deepcopy(raw)
    bad["compliance"]["upper_arm"] = 1e6
    with pytest.raises(hardpoints.HardpointError, match="unknown compliance key.*upper_link"):
        hardpoints.from_dict(bad)
    bad = copy.deepcopy(raw)
    bad["compliance"]["tie_rod"] = -3e6
    with pytest.raises(hardpoints.HardpointError, match="compliance.tie_rod must be a positive"):
        hardpoints.from_dict(bad)
    bad = copy.deepcopy(_raw(MCP_FRONT))
    bad["compliance"]["upper_link"] = 1e6        # a MacPherson has no upper arm
    with pytest.raises(hardpoints.HardpointError, match="for mcpherson"):
        hardpoints.from_dict(bad)
    bad = copy.deepcopy(raw)
    bad["meta"]["axle"] = "middle"
    with pytest.raises(hardpoints.HardpointError, match="meta.axle"):
        hardpoints.from_dict(bad)
    bad = copy.deepcopy(_raw(MCP_FRONT))
    bad["hardpoints"]["spring_lower"][0] += 0.01
    with pytest.raises(hardpoints.HardpointError, match="strut axis"):
        hardpoints.from_dict(bad)


# ---- the mechanism -----------------------------------------------------------------------
@pytest.mark.parametrize("kind", FILES)
def test_corner_is_a_one_dof_linkage(kind):
    """Joints minus independent loop-closure equations: travel and spin remain (the tie
    rod's length, an equality datum, sets the steer)."""
    import mujoco

    hp = hardpoints.load_hardpoints(kind)
    for side in (1, -1):
        m = build.build_corner(hp, side, "c").compile()
        d = mujoco.MjData(m)
        r, jac, _ = build._equality_rows(m, d)
        assert np.max(np.abs(r)) < 1e-12                      # closed at qpos0 = design
        assert m.nv - np.linalg.matrix_rank(jac) == 2         # travel + spin
        names = {m.joint(i).name for i in range(m.njnt)}
        travel = build.TRAVEL_JOINT[FILES[kind]]
        assert {"spin", travel} <= names and "rack" not in names


@pytest.mark.parametrize("kind", FILES)
def test_joint_signs_positive_in_bump(kc_rigs, kind):
    """The travel joint (lower-arm hinge, rad; strut slide, m) moves positive in bump on
    both sides: the hinge by ~L_arm^-1 rad per m, the slide by about its motion ratio."""
    rig = kc_rigs[kind]
    rig.set_travel(0.02, 0.02)
    left, right = (m["travel_joint"] for m in rig.measure())
    rig.reset()
    assert right == pytest.approx(left, rel=1e-9)
    if FILES[kind] == "double_wishbone":
        assert 0.04 < left < 0.1                      # rad: ~3 rad/m on a ~0.35 m arm
    else:
        assert 0.017 < left < 0.02                    # m: the strut's motion ratio ~0.95


@pytest.mark.parametrize("kind", FILES)
def test_left_right_mirror(kc_rigs, kind):
    rig = kc_rigs[kind]
    rig.set_travel(0.05, -0.03)
    a = rig.measure()
    rig.set_travel(-0.03, 0.05)
    b = rig.measure()
    rig.reset()
    for key in ("camber", "toe", "caster", "kpi", "scrub", "trail", "half_track",
                "spring_length"):
        assert a[0][key] == pytest.approx(b[1][key], abs=1e-9), key
    assert a[0]["gamma"] == pytest.approx(-b[1]["gamma"], abs=1e-9)


# ---- geometry at design position: closed forms ------------------------------------------
@pytest.mark.parametrize("kind", FILES)
def test_steering_axis_closed_form(kc_design, kind):
    raw = _raw(kind)
    p = _pts(raw)
    lo = p["lower_ball"]
    up = p["upper_ball"] if FILES[kind] == "double_wishbone" else p["strut_top"]
    wc = np.asarray(raw["wheel"]["centre"])
    k = up - lo
    caster = math.atan(-k[0] / k[2])
    kpi = math.atan(-k[1] / k[2])
    t = -lo[2] / k[2]                             # down to the ground z = 0
    ground = lo + t * k
    dp = kc_design[kind]
    assert dp["caster"] == pytest.approx(caster, abs=1e-4 * DEG)
    assert dp["kpi"] == pytest.approx(kpi, abs=1e-4 * DEG)
    assert dp["scrub"] == pytest.approx(wc[1] - ground[1], abs=1e-6)
    assert dp["trail"] == pytest.approx(ground[0] - wc[0], abs=1e-6)
    assert dp["camber"] == pytest.approx(0.0, abs=1e-9)
    assert dp["toe"] == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("kind", [DW_FRONT, MCP_FRONT])
def test_design_targets_for_the_sedan(kc_design, sedan_tyre, kind):
    """The issue's plausibility targets for the sedan's front corner."""
    from vehicle.derived import derive

    p, tyre = sedan_tyre
    dp = kc_design[kind]
    assert dp["track"] == pytest.approx(p.front.track, abs=1e-4)
    assert dp["wheel_centre_height"] == pytest.approx(derive(p, tyre).front.wheel_centre_height,
                                                      abs=2e-3)
    assert 10 * DEG <= dp["kpi"] <= 13.5 * DEG
    assert 5 * DEG <= dp["caster"] <= 7 * DEG
    assert 0 <= dp["scrub"] <= 0.020
    assert abs(dp["bump_steer"]) < 0.02 * DEG / 25e-3     # < 0.02 deg per 25 mm
    assert dp["camber_gain"] < 0                         # top in, in bump
    if FILES[kind] == "double_wishbone":
        assert 0.050 <= dp["roll_centre_height"] <= 0.120


def test_design_targets_for_the_sedan_rear(kc_design, sedan_tyre):
    """The rear corner: the sedan's rear track and static wheel-centre height, no caster,
    a trimmed toe link (bump steer < 0.02 deg per 25 mm), camber gain in bump, and a roll
    centre above the front one (the roll axis falls towards the front)."""
    from vehicle.derived import derive

    p, tyre = sedan_tyre
    dp = kc_design[DW_REAR]
    assert dp["axle"] == "rear"
    assert dp["track"] == pytest.approx(p.rear.track, abs=1e-4)
    assert dp["wheel_centre_height"] == pytest.approx(derive(p, tyre).rear.wheel_centre_height,
                                                      abs=2e-3)
    assert dp["caster"] == pytest.approx(0.0, abs=1e-9)
    assert abs(dp["bump_steer"]) < 0.02 * DEG / 25e-3
    assert dp["camber_gain"] < 0
    assert kc_design[DW_FRONT]["roll_centre_height"] < dp["roll_centre_height"] <= 0.130
    assert 0.0 < dp["anti_braking_pct_kinematic"] < 20.0                # anti-lift


@pytest.mark.parametrize("kind", FILES)
def test_roll_centre_instant_centre_construction(kc_design, kind):
    _, _, h_ic = instant_centre_roll_centre(_raw(kind))
    assert kc_design[kind]["roll_centre_height"] == pytest.approx(h_ic, abs=5e-3)
    assert kc_design[kind]["roll_centre_lateral"] == pytest.approx(0.0, abs=1e-6)


def test_roll_centre_tracks_a_changed_geometry(sedan_tyre, kc_design):
    """Lower the upper arm's inner pivots by 30 mm: both the rig and the construction see
    the roll centre rise by tens of millimetres, and still agree within 5 mm."""
    p, tyre = sedan_tyre
    raw = copy.deepcopy(_raw(DW_FRONT))
    for k in ("upper_arm_front", "upper_arm_rear"):
        raw["hardpoints"][k][2] -= 0.030
    _, _, h_ic = instant_centre_roll_centre(raw)
    rig = kc.KCRig(hardpoints.from_dict(raw), p, tyre)
    h_rig = rig.roll_centre()[1]
    assert h_ic - kc_design[DW_FRONT]["roll_centre_height"] > 0.015
    assert h_rig == pytest.approx(h_ic, abs=5e-3)


@pytest.mark.parametrize("kind", FILES)
def test_linkage_runs_in_mujoco_dynamics(kc_rigs, kind):
    """The same MJCF under mj_step: a 2 Hz, 30 mm pad input keeps the corner's loops closed
    (MuJoCo's soft equalities within 0.5 mm) and the wheel follows the exact kinematics
    (camber and toe within 0.1 deg of the closed-loop solution at the same pad travel)."""
    rig = kc_rigs[kind]
    m, d = rig.m, rig.d
    rig.reset()
    d.qvel[:] = 0
    worst = 0.0
    for i in range(600):
        s = 0.03 * math.sin(2 * math.pi * 2.0 * i * m.opt.timestep)
        for c in rig.ids:
            m.eq_data[c.eq_travel][0] = s
        mujoco.mj_step(m, d)
        if i % 50 == 49:
            r, _, ids = build._equality_rows(m, d)
            corner = [abs(x) for x, k in zip(r, ids) if "/" in m.equality(k).name]
            worst = max(worst, max(corner))
    assert worst < 5e-4
    dyn = rig.measure()
    travel = [float(d.qpos[c.pad_qpos]) for c in rig.ids]
    assert max(abs(t) for t in travel) > 0.01
    rig.set_travel(*travel)                           # exact closure at the same travel
    ref = rig.measure()
    rig.reset()
    for k in range(2):
        assert dyn[k]["camber"] == pytest.approx(ref[k]["camber"], abs=0.1 * DEG)
        assert dyn[k]["toe"] == pytest.approx(ref[k]["toe"], abs=0.1 * DEG)
