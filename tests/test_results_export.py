"""Results where engineers work: pandas, Parquet and MATLAB exports with their units, one
spelling of the dimensionless unit, and the channels computed after the run
(vehicle.post_channels) against closed forms.

Closed forms used:
* a corner's vertical equilibrium: with the slide vertical and the upright not accelerating,
  the tyre's normal load (the tyre kernel's deflection spring, computed independently of the
  suspension channels) equals spring + damper + bar force + the unsprung weight m_u g;
* at rest, the spring force is the corner's sprung load share (vehicle.derived's static
  loads from the CG position, not from the run);
* in a straight run the bar is not twisted (0 N), in a steady turn it pushes the outer
  wheel down and the inner one up, equally;
* the vertical acceleration of a car at rest is 0 and its tyre loads carry its weight;
* the equivalent corner's wheel stays upright in the body: camber 0 while the inclination
  to the road follows the roll;
* Mz's sign (ISO-W): the self-aligning moment opposes the lateral force (pneumatic trail
  behind the contact centre), so in a left turn the front tyres have Fy > 0 and Mz < 0.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from vehicle.conventions import CORNERS, GRAVITY
from vehicle.derived import derive
from vehicle.drivers import Constant, cruise
from vehicle.params import load_preset
from vehicle.results import UNITS, Result

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def sim(make_sim):
    return make_sim()


@pytest.fixture(scope="module")
def at_rest(sim):
    sim.reset(speeds=0.0)
    return sim.run(1.5, cruise(0.0))


@pytest.fixture(scope="module")
def straight(sim):
    sim.reset(speeds=20.0)
    return sim.run(1.5, cruise(20.0))


@pytest.fixture(scope="module")
def left_turn(sim):
    sim.reset(speeds=20.0)
    return sim.run(3.0, cruise(20.0, Constant(0.03)))


def _steady(r: Result, name: str) -> float:
    return float(np.mean(r[name][r.time >= r.time[-1] - 0.5]))


# ------------------------------------------------------------------------------ exports --
def test_parquet_round_trip_keeps_values_units_and_meta(left_turn, tmp_path):
    import pyarrow.parquet as pq

    path = left_turn.to_parquet(tmp_path / "run.parquet")
    schema = pq.read_schema(path)
    assert schema.field("ay").metadata[b"unit"] == b"m/s^2"
    assert schema.field("kappa_fl").metadata[b"unit"] == b"1"
    assert schema.field("spring_force_rr").metadata[b"unit"] == b"N"
    back = Result.read_parquet(path)
    assert list(back.channels) == list(left_turn.channels)
    for n in left_turn.channels:
        np.testing.assert_array_equal(back[n], left_turn[n])   # float64 kept exactly
    assert back.meta["car_name"] == left_turn.meta["car_name"]
    assert back.meta["timestep"] == left_turn.meta["timestep"]


def test_parquet_with_a_wrong_unit_is_refused(left_turn, tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({"ay": pa.array([1.0, 2.0])}).cast(
        pa.schema([pa.field("ay", pa.float64(), metadata={"unit": "g"})]))
    pq.write_table(table, tmp_path / "bad.parquet")
    with pytest.raises(ValueError, match=r"'ay' is in \[g\].*\[m/s\^2\]"):
        Result.read_parquet(tmp_path / "bad.parquet")


def test_mat_round_trip_as_matlab_reads_it(left_turn, tmp_path):
    from scipy.io import loadmat

    path = left_turn.to_mat(tmp_path / "run.mat")
    z = loadmat(path, squeeze_me=True, struct_as_record=False)
    # a MATLAB struct: channels.ay is a column of the samples, units.ay its unit
    assert z["channels"].ay.shape == left_turn["ay"].shape
    np.testing.assert_array_equal(z["channels"].yaw_rate, left_turn["yaw_rate"])
    assert z["units"].yaw_rate == "rad/s" and z["units"].camber_fl == "rad"
    back = Result.read_mat(path)
    assert set(back.channels) == set(left_turn.channels)
    np.testing.assert_array_equal(back["fz_rl"], left_turn["fz_rl"])
    assert back.meta["output_dt"] == left_turn.meta["output_dt"]


def test_pandas_frame_has_every_channel_and_its_unit(left_turn):
    df = left_turn.to_pandas()
    assert list(df.columns) == left_turn.names()
    assert len(df) == len(left_turn.time)
    np.testing.assert_array_equal(df["ay"].to_numpy(), left_turn["ay"])
    assert df.attrs["units"]["ay"] == "m/s^2" and df.attrs["units"]["fz_fl"] == "N"


def test_saved_folder_has_parquet_and_csv_with_units(left_turn, tmp_path):
    out = left_turn.save(tmp_path / "r")
    assert (out / "channels.parquet").is_file()
    header = (out / "channels.csv").read_text().splitlines()[0].split(",")
    assert "az [m/s^2]" in header and "bar_force_fl [N]" in header
    assert "kappa_fl [1]" in header
    csv = Result.read_csv(out / "channels.csv")
    np.testing.assert_allclose(csv["camber_fr"], left_turn["camber_fr"], rtol=1e-8, atol=1e-15)


def test_export_picks_the_format_from_the_suffix(left_turn, tmp_path):
    for suffix in (".parquet", ".mat", ".csv"):
        assert left_turn.export(tmp_path / f"x{suffix}").is_file()
    with pytest.raises(ValueError, match=r"unknown export format '\.xlsx'; valid: \.parquet"):
        left_turn.export(tmp_path / "x.xlsx")


def test_every_channel_has_a_unit(left_turn):
    missing = [n for n in left_turn.channels if not left_turn.unit(n)]
    assert not missing, f"channels without a unit: {missing}"


def test_one_spelling_of_the_dimensionless_unit():
    """'[-]' nowhere in the library, its files or its docs: the unit of a ratio is '1'."""
    hits = []
    for folder in ("vehicle", "render", "docs", "scenarios", "mjcf"):
        for p in (ROOT / folder).rglob("*"):
            if p.suffix in (".py", ".md", ".toml", ".csv", ".xml") and p.is_file():
                for i, line in enumerate(p.read_text(errors="replace").splitlines(), 1):
                    if "[-]" in line:
                        hits.append(f"{p.relative_to(ROOT)}:{i}")
    assert not hits, hits
    assert UNITS["kappa_fl"] == "1"


# ------------------------------------------------------------------ channels, closed forms --
def test_at_rest_spring_force_is_the_corner_load_share(at_rest):
    p = load_preset("sedan")
    d = derive(p)
    for c, ad in zip(CORNERS, (d.front, d.front, d.rear, d.rear)):
        # 0.2 %: the settled travel's spring-rate share (the static loads assume the design
        # position exactly; the car settles within a fraction of a millimetre of it)
        assert _steady(at_rest, f"spring_force_{c}") == pytest.approx(ad.sprung_corner_load,
                                                                       rel=2e-3)
        assert abs(_steady(at_rest, f"bar_force_{c}")) < 1e-6 * ad.sprung_corner_load
        assert abs(_steady(at_rest, f"damper_force_{c}")) < 1.0
    total = sum(_steady(at_rest, f"spring_force_{c}") for c in CORNERS)
    assert total == pytest.approx(p.sprung_mass * GRAVITY, rel=1e-3)
    assert abs(_steady(at_rest, "az")) < 1e-4   # m/s^2


@pytest.mark.parametrize("run", ["at_rest", "straight", "left_turn"])
def test_tyre_load_balances_the_suspension_forces(run, request):
    """Each corner's balance along its slide (the body's z axis, rolled by phi): the tyre's
    normal load Fz and lateral force Fy (ISO-W, in the road plane), the unsprung weight and
    the unsprung mass's lateral acceleration ay against the suspension,

        spring + damper + bar = Fz cos(phi) - Fy sin(phi) - m_u g cos(phi) + m_u ay sin(phi),

    in steady conditions (no vertical acceleration of the wheel): 0.3 % of the load (the
    steady phase still holds the body's small residual pitch and heave motion)."""
    r = request.getfixturevalue(run)
    p = load_preset("sedan")
    phi, ay = _steady(r, "roll"), _steady(r, "ay")
    for i, c in enumerate(CORNERS):
        m_u = p.axles[0 if i < 2 else 1].unsprung_mass
        fz, fy = _steady(r, f"fz_{c}"), _steady(r, f"fy_{c}")
        susp = (_steady(r, f"spring_force_{c}") + _steady(r, f"damper_force_{c}")
                + _steady(r, f"bar_force_{c}"))
        axial = (fz - m_u * GRAVITY) * math.cos(phi) + (m_u * ay - fy) * math.sin(phi)
        assert susp == pytest.approx(axial, rel=3e-3), (run, c)


def test_bar_force_zero_straight_and_outer_wheel_down_in_a_turn(straight, left_turn):
    for c in CORNERS:
        # a symmetric car going straight: both wheels of an axle travel alike
        assert np.max(np.abs(straight[f"bar_force_{c}"])) < 1e-6
    assert _steady(left_turn, "ay") > 2.0   # m/s^2, a real turn
    for left, right in (("fl", "fr"), ("rl", "rr")):
        fl, fr = left_turn[f"bar_force_{left}"], left_turn[f"bar_force_{right}"]
        np.testing.assert_allclose(fl, -fr, atol=1e-9)
        # a left turn: the right (outer) wheel is in bump, the bar pushes it down
        assert _steady(left_turn, f"bar_force_{right}") > 50.0
    p = load_preset("sedan")
    k = p.axles[0].anti_roll_bar_rate
    s_l, s_r = _steady(left_turn, "travel_fl"), _steady(left_turn, "travel_fr")
    assert _steady(left_turn, "bar_force_fr") == pytest.approx(k * (s_r - s_l), rel=1e-9)


def test_vertical_acceleration_in_a_turn_is_small_and_z_is_steady(left_turn):
    # a flat steady turn: the CG neither rises nor falls
    assert abs(_steady(left_turn, "az")) < 0.02


def test_camber_of_the_equivalent_corner_is_zero_while_the_inclination_follows_roll(
        left_turn):
    roll = _steady(left_turn, "roll")
    assert roll > math.radians(0.5)   # a left turn rolls the body right (ISO: positive)
    for c in CORNERS:
        assert np.max(np.abs(left_turn[f"camber_{c}"])) < 1e-9
        # upright in the body: the wheel top leans with the body, to the right: the
        # inclination to the road (ISO-W, + top rightwards) is the roll
        assert _steady(left_turn, f"gamma_{c}") == pytest.approx(roll, rel=0.02)


def test_camber_recovers_a_known_spin_axis():
    """The reconstruction on synthetic geometry: a left wheel whose top leans 2 deg out,
    steered 5 deg, on a body rolled 3 deg and pitched 1 deg, on a road sloping sideways."""
    from vehicle.post_channels import camber

    def rot(axis, a):
        c, s = math.cos(a), math.sin(a)
        return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
                "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
                "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]

    R = rot("z", 0.4) @ rot("y", math.radians(1)) @ rot("x", math.radians(3))
    n = rot("x", math.radians(-4)) @ np.array([0, 0, 1.0])
    out = {}
    for side, cam in ((1, 2.0), (-1, -1.5)):
        e = -side * math.radians(cam)          # the axis' elevation in the body
        psi = math.radians(5)
        a_b = np.array([-math.sin(psi) * math.cos(e), math.cos(psi) * math.cos(e), math.sin(e)])
        gamma = math.asin(float((R @ a_b) @ n))
        out[side] = (gamma, cam)
    rots = np.repeat(R[None], 1, 0)
    normals = np.repeat(n[None, None], 4, 1)
    gam = np.array([[out[1][0], out[-1][0], out[1][0], out[-1][0]]])
    steer = np.full((1, 4), math.radians(5))
    got = camber(rots, normals, gam, steer)
    assert math.degrees(got["camber_fl"][0]) == pytest.approx(2.0, abs=1e-9)
    assert math.degrees(got["camber_fr"][0]) == pytest.approx(-1.5, abs=1e-9)


def test_mz_opposes_fy_in_a_left_turn_and_is_the_tyre_model_at_the_recorded_slips(
        sim, left_turn):
    tyre = sim.cars[0].tyre
    for c, side in (("fl", 1), ("fr", -1)):
        fy, mz = _steady(left_turn, f"fy_{c}"), _steady(left_turn, f"mz_{c}")
        assert fy > 500.0 and mz < -5.0, (c, fy, mz)
        i = -1
        f = np.atleast_2d(tyre.forces(left_turn[f"fz_{c}"][i], left_turn[f"kappa_{c}"][i],
                                      left_turn[f"alpha_{c}"][i], left_turn[f"gamma_{c}"][i],
                                      left_turn[f"vx_{c}"][i], 1.0, side))[0]
        assert left_turn[f"mz_{c}"][i] == pytest.approx(f[2], rel=1e-6, abs=1e-6)


def test_steering_wheel_angle_is_the_command_times_the_ratio(left_turn):
    ratio = load_preset("sedan")["steering.ratio"]
    np.testing.assert_allclose(left_turn["steering_wheel_angle"],
                               left_turn["steer_command"] * ratio, rtol=1e-12)
    assert _steady(left_turn, "steering_wheel_angle") == pytest.approx(0.03 * ratio)


@pytest.mark.slow
def test_linkage_camber_follows_the_kc_rigs_camber_curve():
    """A car on double wishbones front and rear (the shipped hardpoints) in a steady left
    turn: each rear wheel's camber to the body is the K&C rig's bump-curve camber at the
    wheel's recorded travel (vehicle.linkage.kc, an independent kinematic solution of the
    same hardpoints), within 0.5 mrad (0.03 deg: the lateral force's compliance camber,
    about 800 N on the bushings, and the rig's travel measured at the contact patch rather
    than at the wheel centre). The two sides of the axle go opposite ways (one in bump, one in
    rebound), so the curve is checked on both of its branches."""
    from vehicle.linkage import kc
    from vehicle.simulate import Simulation, make_car

    ov = {"suspension.front.type": "double_wishbone", "suspension.rear.type": "double_wishbone"}
    car = make_car("sedan", overrides=ov)
    sim = Simulation(car)
    sim.reset(speeds=20.0)
    r = sim.run(3.0, cruise(20.0, Constant(0.03)))
    bump = kc.bump_curves(kc.make_rig("sedan_dw_rear", car.params, car.tyre))
    travels = []
    for c in ("rl", "rr"):
        s = _steady(r, f"travel_{c}")
        travels.append(s)
        expected = float(np.interp(s, bump["travel"], bump["camber"]))
        assert abs(_steady(r, f"camber_{c}") - expected) < 5e-4, (c, s, expected)
        assert abs(expected) > 5e-3   # a camber the curve really changes (5 mrad and more)
    assert travels[0] < -0.01 < 0.01 < travels[1]   # left (inner) in rebound, right in bump


@pytest.mark.slow
@pytest.mark.parametrize("axle, hardpoints", [(0, "sedan_dw_front"), (1, "sedan_dw_rear")])
def test_linkage_spring_force_is_the_kc_rigs_pad_load(axle, hardpoints):
    """A linkage corner's spring-force channel (the coil-over through its motion ratio,
    vehicle.post_channels) against the installed K&C rig's quasi-static pad load over the
    bump curve (vehicle.linkage.kc: MuJoCo's own equilibrium of the same linkage and coil, no
    gravity): 0.3 % of the design load over +-40 mm (the formula is second order in travel;
    the coil's geometry adds third-order terms), and exactly the preloaded pad load at design.
    The wheel-rate-only (first-order) form misses by about twice as much."""
    from vehicle.linkage import kc
    from vehicle.linkage.car import axle_setup
    from vehicle.post_channels import corner_rates, suspension_forces
    from vehicle.tyres import make_tyre

    p = load_preset("sedan", {"suspension.front.type": "double_wishbone",
                              "suspension.rear.type": "double_wishbone"})
    tyre = make_tyre(p)
    setup = axle_setup(p, tyre, axle)
    bump = kc.bump_curves(kc.KCRig(setup.hp, p, tyre, setup.spring))
    sel = np.abs(bump["travel"]) <= 0.0401
    s = bump["travel"][sel]
    travel = np.zeros((s.size, 4))
    travel[:, 2 * axle] = s
    corner = CORNERS[2 * axle]
    got = suspension_forces(corner_rates(p, tyre), travel, np.zeros_like(travel))
    force = got[f"spring_force_{corner}"]
    load = setup.spring_pad_load
    np.testing.assert_allclose(force, bump["wheel_load"][sel], atol=3e-3 * load)
    assert force[np.argmin(np.abs(s))] == pytest.approx(load, rel=1e-6)   # rig solver tol.
    assert np.ptp(force) > 0.3 * load     # the curve really spans the travel
