"""The car with linkage axles (vehicle.linkage.car via vehicle/build.py), selected per axle
by ``suspension.<axle>.type`` in the vehicle file, with the unchanged tyre callback.

Layouts: double wishbone or MacPherson in front, double wishbone at the rear, and double
wishbones on both axles. Checks: static equilibrium at design ride height (sum Fz = m g,
0.5 %; ride height and travel within 5 mm), total mass equal to the equivalent car's,
steering to the commanded road-wheel angle (1 %, the fitted map and the constraint
softness) and the rear toe held at design at rest, the compliance steer of each wheel in a
turn against the K&C rig's link compliance, 1 s of random inputs without a MuJoCo warning,
the seed lane change without divergence and close to the equivalent car, mirrored step
steers giving mirrored responses, parameter validation, and the comparison report.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from vehicle.conventions import CORNERS, GRAVITY
from vehicle.drivers import Constant, Driver, OpenLoopTorque, Steering, Table
from vehicle.params import ParameterError, load_preset
from vehicle.simulate import Simulation, make_car

LAYOUTS = {"double_wishbone": {"suspension.front.type": "double_wishbone"},
           "mcpherson": {"suspension.front.type": "mcpherson"},
           "dw_rear": {"suspension.rear.type": "double_wishbone"},
           "dw_both": {"suspension.front.type": "double_wishbone",
                       "suspension.rear.type": "double_wishbone"}}
KINDS = tuple(LAYOUTS)
STEERED = ("double_wishbone", "mcpherson", "dw_both")     # a linkage front axle


def _ov(kind):
    return LAYOUTS.get(kind, {"suspension.front.type": kind})


@pytest.fixture(scope="module")
def sims():
    return {k: Simulation(make_car("sedan", overrides=_ov(k))) for k in KINDS}


def _upright_steer(sim, corner):
    m, d = sim.model, sim.data
    ch = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "car/chassis")
    u = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"car/{corner}/upright")
    a = (d.xmat[ch].reshape(3, 3).T @ d.xmat[u].reshape(3, 3))[:, 1]
    return math.atan2(-a[0], a[1])


@pytest.mark.parametrize("kind", KINDS)
def test_settles_at_design(sims, kind):
    sim = sims[kind]
    eq = Simulation(make_car("sedan"))
    assert sim.car_index[0].mass == pytest.approx(eq.car_index[0].mass, rel=1e-9)
    sim.reset()
    r = sim.run(2.0, Driver())
    fz = sum(r[f"fz_{c}"][-1] for c in CORNERS)
    assert fz == pytest.approx(sim.car_index[0].mass * GRAVITY, rel=0.005)
    assert abs(r["heave"][-1]) < 0.005
    for c in CORNERS:
        assert abs(r[f"travel_{c}"][-1]) < 0.005, c
    assert r.meta["mujoco_warnings"] == {}


@pytest.mark.parametrize("kind", STEERED)
@pytest.mark.parametrize("angle", (0.05, 0.3))
def test_steers_to_commanded_angle(sims, kind, angle):
    """At rest, the front wheels reach the kernel's Ackermann road-wheel angles through the
    tie-rod map (its fit error < 1e-4 rad) within 1 %; the rear wheels keep zero toe."""
    sim = sims[kind]
    sim.reset()
    r = sim.run(1.0, Driver(Steering(Constant(angle))))
    for corner in ("fl", "fr"):
        cmd = r[f"steer_command_{corner}"][-1]
        assert abs(cmd) > 0.8 * angle
        assert _upright_steer(sim, corner) == pytest.approx(cmd, rel=0.01, abs=2e-4), corner
    for corner in ("rl", "rr"):
        assert abs(_upright_steer(sim, corner)) < 2e-4, corner


@pytest.mark.parametrize("kind", ("dw_both", "mcpherson"))
def test_compliance_steer_in_a_turn_matches_the_rig(sims, kind):
    """A 0.03 rad step steer at 80 km/h (~4 m/s^2): each wheel's compliance steer in the car
    (upright heading less its own heading at rest and less the rigid linkage's heading at
    the car's wheel travels and tie-rod lengths, both from the K&C rig's exact closure)
    against the rig's first-order link compliance at that pose, counted from the link
    forces at design (rest), with the car's anti-roll bar on the rig, under the wheel's own
    steady tyre force Fy and aligning moment Mz and the upright's and wheel's centripetal
    inertia (vehicle.linkage.kc.KCRig.link_compliance). Measured 1-13 % apart; 15 %: the
    rig leaves out the lower arm's own inertia, the tyres' Fx and the load transfer's
    effect on the tyre's point of action."""
    from vehicle.drivers import Step, cruise
    from vehicle.linkage import kc
    from vehicle.linkage.car import axle_setup

    sim = sims[kind]
    car = sim.cars[0]
    sim.reset()
    sim.run(1.0, Driver())
    rest = {c: _upright_steer(sim, c) for c in CORNERS}
    sim.reset(speeds=80 / 3.6)
    r = sim.run(4.0, cruise(80 / 3.6, Step(0.03, t0=0.5, rate=0.4)))
    assert 3.5 < r["ay"][-1] < 4.5
    for axle, corners in ((0, ("fl", "fr")), (1, ("rl", "rr"))):
        if car.params.axles[axle].type == "equivalent":
            continue
        s = axle_setup(car.params, car.tyre, axle)
        bar = (car.params.axles[axle].anti_roll_bar_rate, s.travel_rate)
        rig = kc.KCRig(s.hp, car.params, car.tyre, s.spring, anti_roll_bar=bar)
        at_rest = rig.link_forces()
        dl = [np.polyval(list(s.steer_map[k][::-1]) + [0.0], r[f"steer_command_{c}"][-1])
              if axle == 0 else 0.0 for k, c in enumerate(corners)]
        rig.set_travel(*(r[f"travel_{c}"][-1] for c in corners), tie_rod=dl)
        rigid = rig.measure()
        # the tyre's Fy at the patch and Mz; the upright's and wheel's own centripetal
        # inertia -m a_y at the wheel centre (at the patch plus its moment about x)
        ay = r["ay"][-1]
        forces, torques = [], []
        for k, c in enumerate(corners):
            mass = sum(float(sim.model.body(f"car/{c}/{b}").mass[0]) for b in ("upright", "wheel"))
            lever = rigid[k]["wheel_centre"][2] - rigid[k]["contact"][2]
            forces.append(np.array([0.0, r[f"fy_{c}"][-1] - mass * ay, 0.0]))
            torques.append(np.array([lever * mass * ay, 0.0, r[f"mz_{c}"][-1]]))
        pred = rig.link_compliance(forces, torques, reference=at_rest)
        for k, c in enumerate(corners):
            measured = _upright_steer(sim, c) - rest[c] - rigid[k]["steer"]
            expected = -rig.ids[k].side * pred[k]["toe"]        # steer = -side * toe
            assert abs(expected) > 1e-4, c                       # a real yield (> 0.006 deg)
            assert measured == pytest.approx(expected, rel=0.15), c


@pytest.mark.parametrize("kind", ("dw_both",))
def test_mirrored_step_steers_mirror(sims, kind):
    """Left and right 0.04 rad step steers: yaw rate and ay of opposite sign, equal size
    to 1e-6 relative (the left and right corners are exact mirror images); left turn:
    positive yaw rate and ay (ISO 8855)."""
    from vehicle.drivers import Step, cruise

    sim = sims[kind]
    out = []
    for a in (0.04, -0.04):
        sim.reset(speeds=80 / 3.6)
        out.append(sim.run(2.0, cruise(80 / 3.6, Step(a, t0=0.5, rate=0.4))))
    left, right = out
    assert left["yaw_rate"][-1] > 0.1 and left["ay"][-1] > 2.0
    for ch in ("yaw_rate", "ay", "roll"):
        assert right[ch][-1] == pytest.approx(-left[ch][-1], rel=1e-6), ch


@pytest.mark.parametrize("kind", KINDS)
def test_random_inputs_no_warning(sims, kind):
    sim = sims[kind]
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 1.0, 21)
    steer = Table(times=tuple(t), values=tuple(rng.uniform(-0.15, 0.15, t.size)))
    drive = Table(times=tuple(t), values=tuple(rng.uniform(0.0, 1500.0, t.size)))
    brake = Table(times=tuple(t), values=tuple(rng.uniform(0.0, 1.0, t.size) ** 4 * 3000.0))
    drv = Driver(Steering(steer), OpenLoopTorque(drive=drive, brake=brake))
    sim.reset(speeds=15.0)
    r = sim.run(1.0, drv)
    assert r.meta["mujoco_warnings"] == {}
    assert np.all(np.isfinite(r["yaw_rate"]))
    assert np.max(np.abs(r["yaw_rate"])) > 0.05          # it did steer


def test_lane_change_close_to_equivalent():
    from vehicle.correlation import compare
    from vehicle.scenario import find_scenario, load_scenario

    sc = load_scenario(find_scenario("lane_change_seed_80kmh"))
    ref = sc.run()
    res = sc.run(overrides=_ov("double_wishbone"))
    assert res.meta["mujoco_warnings"] == {}
    assert res["time"][-1] == pytest.approx(sc.duration, abs=0.01)
    m = compare(ref.channels, res.channels, ("ay", "yaw_rate", "roll"))
    assert m["ay"].nrmse < 0.05 and m["yaw_rate"].nrmse < 0.05
    assert m["roll"].nrmse < 0.15
    # the higher roll centre: less roll than the equivalent car, same sign
    assert 0.8 < m["roll"].peak_test / m["roll"].peak_ref < 1.0


def test_params_validation(tmp_path):
    p = load_preset("sedan", _ov("double_wishbone"))
    assert p.front.hardpoints.endswith("sedan_dw_front.toml")
    assert load_preset("sedan").front.hardpoints == ""
    p = load_preset("sedan", {**_ov("mcpherson"), "suspension.front.hardpoints":
                              "sedan_mcpherson_front"})
    assert p.front.type == "mcpherson"
    with pytest.raises(ParameterError, match="describes a 'double_wishbone'"):
        load_preset("sedan", {**_ov("mcpherson"),
                              "suspension.front.hardpoints": "sedan_dw_front"})
    p = load_preset("sedan", {"suspension.rear.type": "double_wishbone"})
    assert p.rear.hardpoints.endswith("sedan_dw_rear.toml")
    with pytest.raises(ParameterError, match="no shipped rear mcpherson"):
        load_preset("sedan", {"suspension.rear.type": "mcpherson"})
    with pytest.raises(ParameterError, match="laid out for the front axle"):
        load_preset("sedan", {"suspension.rear.type": "double_wishbone",
                              "suspension.rear.hardpoints": "sedan_dw_front"})
    with pytest.raises(ParameterError, match="needs a linkage"):
        load_preset("sedan", {"suspension.front.hardpoints": "sedan_dw_front"})
    with pytest.raises(ParameterError, match="cannot read"):
        load_preset("sedan", {**_ov("double_wishbone"),
                              "suspension.front.hardpoints": str(tmp_path / "none.toml")})
    with pytest.raises(ParameterError, match="not one of"):
        load_preset("sedan", {"suspension.front.type": "multilink"})


def test_compare_report(tmp_path):
    from vehicle.studies import linkage_compare as compare

    path = compare.write_report(tmp_path, amplitudes=(0.02, 0.06), steady_turn=False)
    text = path.read_text()
    assert "NRMSE" in text and "Roll-centre migration" in text and "lane change" in text
    assert compare.main(["sedan", "--out", str(tmp_path / "cli"), "--no-steady-turn",
                         "--front", "equivalent", "--rear", "double_wishbone"]) == 0
    text = (tmp_path / "cli" / "linkage_compare.md").read_text()
    assert "rear axle" in text and "front axle" not in text
    with pytest.raises(SystemExit, match="at least one axle"):
        compare.main(["sedan", "--out", str(tmp_path / "none"), "--front", "equivalent"])


@pytest.mark.slow
def test_equivalent_model_fitted_from_the_rig_tracks_the_linkage_car_better(tmp_path):
    """The book's point: an equivalent roll-stiffness model is good for handling. Fitted
    from the K&C rig, the planar model follows the linkage car more closely in a brisk step
    steer (0.06 rad at 80 km/h, ~5.8 m/s^2) than the seed's model with the roll centres on
    the ground: with the rig's front roll-centre height, and more so with its link
    compliance steer as well (4 % against 7 % NRMSE here)."""
    import json

    from vehicle.studies.linkage_compare import write_report

    md = write_report(tmp_path, amplitudes=(0.06,), steady_turn=False)
    res = json.loads((tmp_path / "linkage_compare.json").read_text())["dw_front_eq_rear"]
    for png in ("steady_dw_front_eq_rear.png", "roll_centre_dw_front_eq_rear.png"):
        assert (tmp_path / png).stat().st_size > 5000
    assert "rig RC" in md.read_text()
    pl = res["runs"]["step_0.06"]["planar"]
    for ch in ("ay", "yaw_rate"):
        ground, rig = pl["planar_ground_rc"][ch]["nrmse"], pl["planar_rig_rc"][ch]["nrmse"]
        full = pl["planar_rig_rc_compliance"][ch]["nrmse"]
        assert full < rig < ground, (ch, full, rig, ground)
        assert full < 0.05 and ground < 0.08


def _roll_gradient(ms, h, h_axis, k_roll):
    """Closed-form steady roll per lateral acceleration [rad per m/s^2] of a sprung mass
    ``ms`` with its CG ``h`` above the ground rolling about an axis ``h_axis`` high against
    the roll stiffness ``k_roll`` (gravity's overturning term included)."""
    arm = h - h_axis
    return ms * arm / (k_roll - ms * GRAVITY * arm)


@pytest.mark.slow
def test_steady_turn_towards_the_limit_both_axles(tmp_path):
    """ISO 4138 on the 40 m circle, both axles double wishbones, against the equivalent car.

    * roll: the ratio of the linkage car's roll gradient (1-4 m/s^2) to the equivalent car's
      equals the closed-form ratio for a roll axis through the rig's design roll centres
      (at the sprung CG) against one on the ground, within 3 % (the roll centres migrate a
      few mm over that range, the tyres' own roll compliance is in both cars);
    * handling: understeer gradients within 10 % of each other, the highest lateral
      acceleration on the circle within 5 %, and the planar model fitted from the rig (roll
      centres and link compliance steer) within 1 % of the linkage car's ay up to 4 m/s^2
      (where the equivalent model holds);
    * the report names where they part."""
    from vehicle.derived import derive
    from vehicle.studies import linkage_compare as compare

    res = compare.run_pair("sedan", "double_wishbone", "double_wishbone", amplitudes=(0.04,))
    st = res["steady_turn"]
    eq, lk = st["equivalent"], st["linkage"]
    p = load_preset("sedan")
    d = derive(p, make_car("sedan").tyre)
    ms, h = p["mass.sprung_mass"], p.cg_height
    k = d.front.roll_stiffness_with_tyres + d.rear.roll_stiffness_with_tyres
    zf, zr = res["planar_roll_centres"]
    a_s = p["mass.cg_to_front_axle"]
    h_axis = zf + (zr - zf) * a_s / p.wheelbase
    assert 0.08 < h_axis < 0.11
    expected = _roll_gradient(ms, h, h_axis, k) / _roll_gradient(ms, h, 0.0, k)
    measured = lk["roll_gradient"] / eq["roll_gradient"]
    assert measured == pytest.approx(expected, rel=0.03)
    assert lk["understeer_gradient"] == pytest.approx(eq["understeer_gradient"], rel=0.10)
    assert lk["max_ay"] == pytest.approx(eq["max_ay"], rel=0.05)
    for row in st["planar"]["planar_rig_rc_compliance"]:
        if row["ay"] <= 4.0:
            assert abs(row["ay_error"]) < 0.01, row
    md = compare.report_markdown(res)
    assert "Steady turn towards the limit" in md and "first above 5 %" in md


def test_info_reports_the_linkage_axles(capsys):
    """``vehicle info`` lists each linkage axle's K&C design figures (text and JSON); an
    equivalent car has none."""
    import json

    from vehicle import cli

    rear = 'suspension.rear.type="double_wishbone"'
    assert cli.main(["info", "sedan", "--json", "--set", rear]) == 0
    data = json.loads(capsys.readouterr().out)
    assert list(data["linkage"]) == ["rear"]
    assert data["linkage"]["rear"]["roll_centre_height"] == pytest.approx(0.1099, abs=1e-3)
    assert cli.main(["info", "sedan", "--set", 'suspension.front.type="mcpherson"']) == 0
    text = capsys.readouterr().out
    assert "front linkage sedan_mcpherson_front (mcpherson): roll centre 69.7 mm" in text
    assert cli.main(["info", "sedan", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["linkage"] == {}


def test_linkage_cars_in_a_fleet_run_as_alone():
    """A fleet of a full-linkage car, the same without front bar, and an equivalent car in
    one MuJoCo model: the linkage car's run equals its single-car run bit for bit (the cars
    share nothing), and the bar-less one yaws more (less front roll stiffness share)."""
    from vehicle.drivers import Step, cruise

    ov = LAYOUTS["dw_both"]
    cars = [make_car("sedan", ov, name="a"),
            make_car("sedan", {**ov, "suspension.front.anti_roll_bar_rate": 0.0}, name="b"),
            make_car("sedan", name="c")]
    def drv():                  # one driver per car: a driver keeps controller state
        return cruise(80 / 3.6, Step(0.04, t0=0.5, rate=0.4))

    fleet = Simulation(cars)
    fleet.reset(speeds=80 / 3.6)
    runs = fleet.run(3.0, [drv() for _ in cars])
    alone = Simulation(make_car("sedan", ov))
    alone.reset(speeds=80 / 3.6)
    ref = alone.run(3.0, drv())
    for ch in ("yaw_rate", "ay", "roll", "travel_fl", "steer_fr"):
        assert np.array_equal(runs[0][ch], ref[ch]), ch
    assert runs[1]["yaw_rate"][-1] > 1.1 * runs[0]["yaw_rate"][-1]
    shared = drv()
    with pytest.raises(ValueError, match="same Driver object"):
        fleet.run(1.0, [shared] * 3)


@pytest.mark.parametrize("kind", ("dw_both", "mcpherson"))
def test_two_millisecond_step_matches_one(kind):
    """The compliant links are stiff springs (explicit in MuJoCo's integrator, their damping
    implicit): the seed lane change at a 2 ms step stays within 0.5 % NRMSE of 1 ms in ay,
    yaw rate and roll (measured 0.06-0.17 %), with no MuJoCo warning."""
    from vehicle.correlation import compare
    from vehicle.scenario import find_scenario, load_scenario

    sc = load_scenario(find_scenario("lane_change_seed_80kmh"))
    res = {}
    for dt in (0.001, 0.002):
        sim = Simulation(make_car("sedan", _ov(kind)), sc.road, dt)
        sim.reset(speeds=sc.initial_speed, x0=sc.initial_x)
        res[dt] = sim.run(sc.duration, sc.driver(sim.cars[0].params), sc.output_interval)
        assert res[dt].meta["mujoco_warnings"] == {}
    m = compare(res[0.001].channels, res[0.002].channels, ("ay", "yaw_rate", "roll"))
    for ch, v in m.items():
        assert v.nrmse < 0.005, ch


def test_rigid_links_car_closes_its_loops_with_equalities(tmp_path):
    """A hardpoint file without ``[compliance]``: the legs are MuJoCo equalities (closed
    loops), the tie rod is held by the steering servo (steering.stiffness referred to the
    rod, an actuator on its tendon; no equality to write), and the car still settles at
    design and reaches the commanded road-wheel angle (1 %)."""
    from vehicle import paths

    text = (paths.hardpoints_dir() / "sedan_dw_front.toml").read_text()
    rigid = tmp_path / "dw_rigid.toml"
    rigid.write_text(text[:text.index("[compliance]")])
    sim = Simulation(make_car("sedan", {"suspension.front.type": "double_wishbone",
                                        "suspension.front.hardpoints": str(rigid)}))
    m = sim.model
    eqs = {m.equality(i).name for i in range(m.neq)}
    assert {"car/fl/upper_link_front", "car/fr/upper_link_rear"} <= eqs
    assert "car/fl/tie_rod" not in eqs
    act = sim.wheels[0].steer
    assert m.actuator(act).name == "car/steer_fl"
    assert m.actuator_trntype[act] == mujoco.mjtTrn.mjTRN_TENDON
    assert m.tendon(m.actuator_trnid[act, 0]).name == "car/fl/tie_rod"
    sim.reset()
    r = sim.run(1.5, Driver(Steering(Constant(0.05))))
    for c in ("fl", "fr"):
        assert abs(r[f"travel_{c}"][-1]) < 0.005
        assert _upright_steer(sim, c) == pytest.approx(r[f"steer_command_{c}"][-1], rel=0.01,
                                                       abs=2e-4)
    assert r.meta["mujoco_warnings"] == {}
