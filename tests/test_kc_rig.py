"""The K&C rig (vehicle.linkage.kc): rates and forces against closed forms, curves and files.

Closed forms (stated tolerances; each compares two different measurements of the rig, or
the rig against the vehicle file):
* wheel rate = k_coil MR^2 (virtual work; exact when the spring carries no preload or MR is
  stationary), MR = -dL_spring/ds from the spring tendon's length, k_coil the compiled
  tendon stiffness, the wheel rate from the pad forces. 2 % (the issue's). With the
  installed preload F_s the exact form is k MR^2 + F_s dMR/ds: 1 %;
* pad load at design = the sedan's sprung corner load (the spring preload through MR);
* roll stiffness = k_w t^2 / 2 (vehicle.conventions), 2 %;
* link compliance: the rig's first-order prediction (rigid link forces over the link
  stiffnesses, closed at those lengths) against the compliant rig -- the links as the car's
  springs -- settled under mj_step with the same contact-patch force: toe and camber
  within 2 % (the solver's residual softness of the remaining closures);
* force method = kinematic method for the roll centre (lateral force at the patch) and the
  braking anti-pitch (anti-dive in front, anti-lift at the rear; braking force at the
  patch), by virtual work: 1 mm and 0.5 %-points.

Every test runs over the shipped files of both axles (front double wishbone and MacPherson,
rear double wishbone), each against its own axle's numbers in the vehicle file.
"""
from __future__ import annotations

import argparse
import csv
import math

import numpy as np
import pytest

from vehicle.linkage import kc
from vehicle.studies import kc_report

from conftest import LINKAGE_FILES

KINDS = tuple(LINKAGE_FILES)
DEG = math.pi / 180


def _rate_and_mr(rig, h=1e-3):
    """Wheel rate from pad forces and MR from spring length, both at design position."""
    load, length = {}, {}
    for s in (h, 0.0, -h):
        rig.set_travel(s, s)
        load[s] = rig.loads()["wheel_load"][0]
        length[s] = rig.measure()[0]["spring_length"]
    rig.reset()
    rate = (load[h] - load[-h]) / (2 * h)
    mr = -(length[h] - length[-h]) / (2 * h)
    dmr = -(length[h] - 2 * length[0.0] + length[-h]) / h ** 2
    k = float(rig.m.tendon_stiffness[rig.ids[0].spring])
    force = k * (float(rig.m.tendon_lengthspring[rig.ids[0].spring][0]) - length[0.0])
    return rate, mr, dmr, k, force


@pytest.mark.parametrize("kind", KINDS)
def test_wheel_rate_is_spring_rate_times_mr_squared_without_preload(sedan_tyre, kind):
    p, tyre = sedan_tyre
    rig = kc.make_rig(kind, p, tyre, preload=False)
    rate, mr, _, k, force = _rate_and_mr(rig)
    assert force == pytest.approx(0.0, abs=1e-6)
    assert 0.5 < mr < 1.05
    assert rate == pytest.approx(k * mr ** 2, rel=0.02)


def test_wheel_rate_double_wishbone_installed(kc_rigs):
    """The installed (preloaded) double wishbone: its MR is nearly stationary at design,
    so k MR^2 alone holds within the issue's 2 %."""
    rate, mr, dmr, k, force = _rate_and_mr(kc_rigs["sedan_dw_front"])
    assert force > 1000.0                              # a real preload
    assert rate == pytest.approx(k * mr ** 2, rel=0.02)


@pytest.mark.parametrize("kind", KINDS)
def test_wheel_rate_with_preload_term(kc_rigs, sedan_tyre, kind):
    p, _ = sedan_tyre
    rate, mr, dmr, k, force = _rate_and_mr(kc_rigs[kind])
    assert rate == pytest.approx(k * mr ** 2 + force * dmr, rel=0.01)
    # the installation gives the sedan's wheel rate of that axle
    assert rate == pytest.approx(kc_rigs[kind].axle.spring_rate, rel=0.02)


@pytest.mark.parametrize("kind", KINDS)
def test_design_load_is_sprung_corner_load(kc_rigs, kc_design, sedan_tyre, kind):
    from vehicle.derived import derive

    p, tyre = sedan_tyre
    d = derive(p, tyre)
    w = (d.front, d.rear)[kc_rigs[kind].axle_index].sprung_corner_load
    assert kc_design[kind]["wheel_load"] == pytest.approx(w, rel=0.005)
    rig = kc_rigs[kind]
    loads = rig.loads()["wheel_load"]
    assert loads[1] == pytest.approx(loads[0], rel=1e-9)      # mirrored right corner


@pytest.mark.parametrize("kind", KINDS)
def test_roll_stiffness_closed_form(kc_design, kind):
    dp = kc_design[kind]
    assert dp["roll_stiffness"] == pytest.approx(dp["wheel_rate"] * dp["track"] ** 2 / 2,
                                                 rel=0.02)


@pytest.mark.parametrize("kind", KINDS)
def test_force_methods_match_kinematics(kc_design, kind):
    dp = kc_design[kind]
    assert dp["roll_centre_height_force"] == pytest.approx(dp["roll_centre_height"], abs=1e-3)
    assert dp["anti_braking_pct_force"] == pytest.approx(dp["anti_braking_pct_kinematic"],
                                                         abs=0.5)
    # anti-dive 5-30 % in front; a modest anti-lift at the rear
    lo, hi = (5.0, 30.0) if dp["axle"] == "front" else (2.0, 20.0)
    assert lo < dp["anti_braking_pct_kinematic"] < hi


def test_bump_curves(kc_rigs, kc_design):
    rig = kc_rigs["sedan_dw_front"]
    c = kc.bump_curves(rig, step=0.01)
    i0 = int(np.argmin(np.abs(c["travel"])))
    assert c["travel"][0] == pytest.approx(-rig.params.front.rebound_clearance)
    assert c["travel"][-1] == pytest.approx(rig.params.front.bump_clearance)
    dp = kc_design["sedan_dw_front"]
    assert c["roll_centre_height"][i0] == pytest.approx(dp["roll_centre_height"], abs=1e-6)
    assert c["wheel_rate"][i0] == pytest.approx(dp["wheel_rate"], rel=0.01)
    assert c["track_change"][i0] == pytest.approx(0.0, abs=1e-9)
    assert np.all(np.diff(c["camber"]) < 0)               # camber gain: top in, in bump
    # the roll centre falls in bump (it moves with the body towards the ground)
    assert c["roll_centre_height"][-1] < c["roll_centre_height"][i0] < c["roll_centre_height"][0]


def test_roll_curves_symmetric(kc_rigs):
    rig = kc_rigs["sedan_dw_rear"]
    c = kc.roll_curves(rig, max_angle=2 * DEG, points=9)
    mid = len(c["roll"]) // 2
    assert c["roll"][mid] == pytest.approx(0.0, abs=1e-12)
    assert c["camber_left"] == pytest.approx(c["camber_right"][::-1], abs=1e-9)
    assert c["roll_centre_height"] == pytest.approx(c["roll_centre_height"][::-1], abs=1e-7)
    assert c["roll_centre_lateral"] == pytest.approx(-c["roll_centre_lateral"][::-1], abs=1e-7)
    # right side down: the right wheel goes into bump, and the bar-less axle resists
    assert c["travel_right"][-1] > 0 > c["travel_left"][-1]
    assert c["roll_moment"][-1] < 0


def test_cli_writes_csv_and_png(tmp_path):
    ap = argparse.ArgumentParser()
    kc_report.add_arguments(ap)
    args = ap.parse_args(["sedan", "--out", str(tmp_path), "--suspension", "sedan_dw_rear"])
    assert kc_report.main(args) == 0
    for name in ("sedan_dw_rear_bump.csv", "sedan_dw_rear_roll.csv",
                 "sedan_dw_rear_bump.png", "sedan_dw_rear_roll.png",
                 "sedan_dw_rear_design.json"):
        assert (tmp_path / name).stat().st_size > 500, name
    with open(tmp_path / "sedan_dw_rear_bump.csv") as fh:
        # header cells "name [unit]" (units in the K&C CSVs, as in channels.csv)
        rows = [{k.split(" [")[0]: v for k, v in r.items()} for r in csv.DictReader(fh)]
    assert {"travel", "camber", "toe", "caster", "kpi", "scrub", "track_change",
            "motion_ratio", "wheel_rate", "roll_centre_height"} <= set(rows[0])
    assert (tmp_path / "sedan_dw_rear_bump.png").read_bytes()[:4] == b"\x89PNG"
    assert float(rows[0]["travel"]) == pytest.approx(-0.1)     # the rear rebound clearance


@pytest.mark.parametrize("kind", KINDS)
def test_link_compliance_matches_the_compliant_rig_under_mj_step(kc_rigs, sedan_tyre, kind):
    import mujoco

    p, tyre = sedan_tyre
    rigid = kc_rigs[kind]
    assert rigid.hp.compliance["tie_rod"] > 0
    force = 3000.0                              # N towards the centreline, both wheels
    loads = [np.array([0, -c.side * force, 0]) for c in rigid.ids]
    pred = rigid.link_compliance(loads)
    rig = kc.KCRig(rigid.hp, p, tyre, rigid.spring, compliant=True)
    m, d = rig.m, rig.d

    def settle(applied):
        rig.reset()
        d.qvel[:] = 0
        for _ in range(1500):
            d.qfrc_applied[:] = 0
            if applied:
                for k, c in enumerate(rig.ids):
                    point = rig.measure()[k]["contact"] + rig.origin
                    mujoco.mj_applyFT(m, d, loads[k], np.zeros(3), point, c.upright,
                                      d.qfrc_applied)
            mujoco.mj_step(m, d)
        assert np.max(np.abs(d.qvel)) < 1e-5                # settled
        return rig.measure()

    free, loaded = settle(False), settle(True)
    for k in range(2):
        for key in ("toe", "camber"):
            measured = loaded[k][key] - free[k][key]
            assert abs(pred[k][key]) > 2e-5, key               # a real yield (> 0.001 deg)
            assert measured == pytest.approx(pred[k][key], rel=0.02), (k, key)


def test_rigid_links_give_zero_compliance(sedan_tyre):
    import dataclasses

    p, tyre = sedan_tyre
    hp = dataclasses.replace(kc.load_hardpoints("sedan_dw_front"), compliance={})
    rig = kc.KCRig(hp, p, tyre, kc.spring_setup(hp, p, tyre))
    out = rig.link_compliance([np.array([0, -1000.0, 0]), np.array([0, 1000.0, 0])])
    assert all(abs(o["toe"]) < 1e-12 and abs(o["camber"]) < 1e-12 for o in out)


def test_impossible_geometry_is_a_clear_error(tmp_path):
    """A lower ball joint moved 0.3 m outboard: the arms lock before full rebound. The CLI
    names the file and the travel, exits with 2 and writes nothing."""
    from vehicle import cli, paths

    text = (paths.hardpoints_dir() / "sedan_dw_front.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("lower_ball = [0.005, 0.6530, 0.125]",
                                "lower_ball = [0.005, 0.9530, 0.125]"))
    with pytest.raises(kc.HardpointError, match=r"bad.toml: the linkage cannot reach wheel "
                                                r"travel -90.0"):
        kc_report.write_report(kc.make_rig(str(bad)), tmp_path / "out")
    assert not (tmp_path / "out").exists()
    assert cli.main(["kc", "sedan", "--hardpoints", str(bad), "--out",
                     str(tmp_path / "cli")]) == 2
    assert not (tmp_path / "cli").exists()


@pytest.mark.parametrize("kind", KINDS)
def test_compliance_coefficients_superpose(kc_design, kind):
    """The planar model's steer coefficients and the cornering-force figures are one linear
    map seen two ways: steer per N of Fy equals toe per N towards the centreline (the
    mirror relation, vehicle.analytic.planar), and the tyre-like load (Fy with Mz = -t_p Fy)
    is their superposition (5e-4: the closures at the yielded lengths are exact, so the map
    is linear to first order only; the second-order terms are 1e-5 to 2e-4 at the 1 kN
    test)."""
    dp = kc_design[kind]
    assert dp["compliance_steer_per_fy"] == pytest.approx(dp["compliance_toe_per_fy"],
                                                          rel=5e-4)
    combined = dp["compliance_toe_per_fy"] - dp["compliance_steer_per_mz"] * dp["pneumatic_trail"]
    assert dp["compliance_toe_per_fy_tyre"] == pytest.approx(combined, rel=5e-4)
    assert dp["compliance_steer_per_mz"] > 0          # an aligning moment steers the wheel its way
