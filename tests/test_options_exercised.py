"""Options of vehicle and scenario files that no other test turned on (issue 20.3), each set
in a file (or as the file's override) and checked against a number computed here from the
option's documented meaning: the published ISO 3888 lane widths, the path follower's and
the speed controller's equations written out, a CSV read by hand, the inertia tensor's
eigen-decomposition, the power balance T omega = P and the coast-down of rolling resistance.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from vehicle import names
from vehicle.conventions import GRAVITY
from vehicle.params import load_preset
from vehicle.scenario import from_dict, load_scenario
from vehicle.simulate import Simulation, make_car

CORNERS = ("fl", "fr", "rl", "rr")


def _scenario(driver: dict, duration: float = 2.0, **sections):
    raw = {"scenario": {"name": "options", "duration": duration},
           "vehicle": {"preset": "sedan"}, "initial": {"speed": 20.0}, "driver": driver}
    raw.update(sections)
    return from_dict(raw)


def _obs(x=0.0, y=0.0, v=20.0, t=0.0):
    return {"t": t, "x": x, "y": y, "yaw": 0.0, "vx": v, "vy": 0.0, "yaw_rate": 0.0,
            "road_load_torque": 0.0}


STRAIGHT = {"line": "points", "x": [-200.0, 600.0], "y": [0.0, 0.0],
            "understeer_gradient": 0.0}


# ------------------------------------------------------------------ the path follower --
@pytest.mark.parametrize("v, expected_preview", [(30.0, 15.0), (4.0, 7.0)])
def test_pure_pursuit_preview_time_and_min_preview(v, expected_preview):
    """D = max(min_preview, preview_time v): at 30 m/s the 0.5 s preview (15 m), at 4 m/s
    the 7 m floor. The steer is the arc through the previewed point from the rear axle:
    delta = atan(L 2 sin(eta) / d), eta the point's bearing, d its distance."""
    sc = _scenario({"speed": 20.0, "path": {**STRAIGHT, "method": "pure_pursuit",
                                            "preview_time": 0.5, "min_preview": 7.0}})
    params = sc.vehicle()
    e0 = 0.4                                   # the CG 0.4 m left of the line
    steer = sc.driver(params).steering.steer(0.0, _obs(y=e0, v=v))
    L = params.wheelbase
    eta = math.atan2(-e0, expected_preview)    # rear axle at (-b, e0), point at (-b + D, 0)
    d = math.hypot(expected_preview, e0)
    assert steer == pytest.approx(math.atan(L * 2.0 * math.sin(eta) / d), rel=1e-9)
    assert steer < 0                           # left of the line: steer right


@pytest.mark.parametrize("v", [3.0, 25.0])
def test_stanley_gain_and_soft_speed(v):
    """Stanley on a straight line with the car parallel to it: delta = atan(-k e / (v_s + v))
    with the file's k = 3 (m/s per m) and v_s = 2 m/s; e = 0.4 m at the front axle."""
    sc = _scenario({"speed": 20.0, "path": {**STRAIGHT, "method": "stanley",
                                            "stanley_gain": 3.0, "soft_speed": 2.0,
                                            "feedforward_preview": 0.0}})
    steer = sc.driver().steering.steer(0.0, _obs(y=0.4, v=v))
    assert steer == pytest.approx(math.atan2(-3.0 * 0.4, 2.0 + v), rel=1e-9)


def test_path_integral_gain():
    """integral_gain adds -k_i * integral(e dt): two commands 0.1 s apart at the same 0.4 m
    offset differ by k_i * 0.4 * 0.1 (Stanley, offset and speed unchanged)."""
    sc = _scenario({"speed": 20.0, "path": {**STRAIGHT, "method": "stanley",
                                            "integral_gain": 0.5, "feedforward_preview": 0.0}})
    follower = sc.driver().steering
    first = follower.steer(0.0, _obs(y=0.4, v=20.0, t=0.0))
    second = follower.steer(0.1, _obs(y=0.4, v=20.0, t=0.1))
    assert second - first == pytest.approx(-0.5 * 0.4 * 0.1, rel=1e-9)


# ------------------------------------------------------------------ the speed controller --
def test_speed_pi_gains_kp_ki():
    """torque = m r (kp e + ki integral e) with the file's kp = 1.5 1/s, ki = 0.8 1/s^2:
    e = 2 m/s at t = 0 (no integral yet), e = 1 m/s at t = 0.5 s (integral 1 * 0.5)."""
    sc = _scenario({"speed": 20.0, "kp": 1.5, "ki": 0.8})
    drv = sc.driver()
    m, r = 1500.0, 0.3
    drv.longitudinal.reset(m, r)
    drive0, brake0 = drv.longitudinal.torques(0.0, 18.0)
    drive1, _ = drv.longitudinal.torques(0.5, 19.0)
    assert brake0 == 0.0
    assert drive0 == pytest.approx(m * r * 1.5 * 2.0, rel=1e-12)
    assert drive1 == pytest.approx(m * r * (1.5 * 1.0 + 0.8 * 1.0 * 0.5), rel=1e-12)
    # above the target the same law brakes
    _, brake2 = drv.longitudinal.torques(0.6, 25.0)
    assert brake2 == pytest.approx(m * r * -(1.5 * -5.0 + 0.8 * (0.5 - 5.0 * 0.1)), rel=1e-12)


# ------------------------------------------------------------------ a CSV steer table --
def test_table_time_and_value_columns(tmp_path):
    """time_column / value_column pick the columns of the CSV; the steer between rows is the
    linear interpolation of the picked ones (the other column is ignored)."""
    (tmp_path / "steer.csv").write_text(
        "decoy,t_s,delta_rad\n9,0.0,0.00\n9,1.0,0.02\n9,2.0,-0.01\n", encoding="utf-8")
    text = """
[scenario]
name = "table"
duration = 2.0
[vehicle]
preset = "sedan"
[initial]
speed = 20.0
[driver]
speed = 20.0
[driver.steer]
type = "table"
csv = "steer.csv"
time_column = "t_s"
value_column = "delta_rad"
"""
    (tmp_path / "s.toml").write_text(text, encoding="utf-8")
    steering = load_scenario(tmp_path / "s.toml").driver().steering
    for t, expected in ((0.25, 0.005), (1.0, 0.02), (1.5, 0.005), (1.9, -0.007)):
        assert steering.road_wheel_angle(t) == pytest.approx(expected, abs=1e-12)


# ------------------------------------------------------------------ ISO 3888 courses --
def _lane_widths(track):
    return {lane.section: lane.y_left - lane.y_right for lane in track.lanes}


@pytest.mark.parametrize("given", ["course", "body"])
def test_iso3888_1_lane_widths_from_vehicle_width(given):
    """ISO 3888-1:2018 Table 1: lane widths 1.1 w + 0.25 (section 1), 1.2 w + 0.25 (3) and
    1.3 w + 0.25 (5, 6) m for a car of width w: from course.vehicle_width, else from the
    car's geometry.body_width."""
    w = 2.05
    over = {"course.vehicle_width": w} if given == "course" else {"geometry.body_width": w}
    sc = load_scenario("scenarios/iso3888_1_80kmh.toml").with_overrides(over)
    widths = _lane_widths(sc.course.track)
    assert widths[1] == pytest.approx(1.1 * w + 0.25, abs=1e-12)
    assert widths[3] == pytest.approx(1.2 * w + 0.25, abs=1e-12)
    assert widths[5] == pytest.approx(1.3 * w + 0.25, abs=1e-12)


def test_iso3888_2_lane_widths_from_vehicle_width():
    """ISO 3888-2:2011 Table 1: 1.1 w + 0.25 (section 1), w + 1 (3), 1.3 w + 0.25 but at
    least 3 m (5)."""
    sc = load_scenario("scenarios/iso3888_2_60kmh.toml")
    for w, lane5 in ((1.6, 3.0), (2.3, 1.3 * 2.3 + 0.25)):
        widths = _lane_widths(sc.with_overrides({"course.vehicle_width": w}).course.track)
        assert widths[1] == pytest.approx(1.1 * w + 0.25, abs=1e-12)
        assert widths[3] == pytest.approx(w + 1.0, abs=1e-12)
        assert widths[5] == pytest.approx(lane5, abs=1e-12)


# ------------------------------------------------------------------ body and inertia --
def test_rollover_guard_box_is_the_body_length_and_width():
    """body.rollover_guard adds a chassis box of the file's body_length x body_width."""
    car = make_car("sedan", {"body.rollover_guard": True, "geometry.body_length": 4.2,
                             "geometry.body_width": 1.9})
    m = Simulation(car).model
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, names.full("car", names.ROLLOVER_GUARD))
    assert g >= 0
    assert m.geom_size[g][:2] == pytest.approx([2.1, 0.95], abs=1e-12)
    plain = Simulation(make_car("sedan")).model
    assert mujoco.mj_name2id(plain, mujoco.mjtObj.mjOBJ_GEOM,
                             names.full("car", names.ROLLOVER_GUARD)) == -1


def test_product_of_inertia_tilts_the_principal_axes():
    """mass.product_xz = integral x z dm enters the sprung body's tensor as -Ixz (ISO 8855):
    MuJoCo's principal moments and axes (body_inertia, body_iquat) rebuild the tensor
    [[Ixx, 0, -Ixz], [0, Iyy, 0], [-Ixz, 0, Izz]], and the tilt of the principal x axis
    about y is 0.5 atan(2 Ixz / (Izz - Ixx)) (numpy's eigen-decomposition here)."""
    ixz = 150.0
    car = make_car("sedan", {"mass.product_xz": ixz})
    m = Simulation(car).model
    body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, names.full("car", names.CHASSIS))
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, m.body_iquat[body])
    R = R.reshape(3, 3)
    tensor = R @ np.diag(m.body_inertia[body]) @ R.T
    raw = car.params.raw["mass"]
    expected = np.array([[raw["roll_inertia"], 0.0, -ixz], [0.0, raw["pitch_inertia"], 0.0],
                         [-ixz, 0.0, raw["yaw_inertia"]]])
    assert np.allclose(tensor, expected, rtol=0, atol=1e-6 * raw["yaw_inertia"])
    vals, vecs = np.linalg.eigh(expected)
    assert np.sort(m.body_inertia[body]) == pytest.approx(vals, rel=1e-9)
    ixx_axis = vecs[:, np.argmin(np.abs(vals - raw["roll_inertia"]))]
    tilt = math.atan2(-ixx_axis[2], ixx_axis[0]) if ixx_axis[0] > 0 else \
        math.atan2(ixx_axis[2], -ixx_axis[0])
    theory = 0.5 * math.atan2(2 * ixz, raw["yaw_inertia"] - raw["roll_inertia"])
    assert abs(tilt) == pytest.approx(abs(theory), rel=1e-9)


# ------------------------------------------------------------------ drive power, release --
def _wheel_power(r):
    return sum(r[f"drive_torque_{c}"] * r[f"omega_{c}"] for c in CORNERS)


def _m_eff(params):
    """Translating mass plus the wheels' spin inertia reflected to the road (I / R0^2)."""
    m = params.sprung_mass + 2 * (params.front.unsprung_mass + params.rear.unsprung_mass)
    r0 = params["tyre.fiala.unloaded_radius"]
    return m, m + 2 * (params.front.wheel_spin_inertia + params.rear.wheel_spin_inertia) / r0**2


@pytest.mark.slow
def test_max_power_limits_the_drive():
    """driveline.max_power = 30 kW with 3 kN m asked at 25 m/s: the wheels take T omega = P
    (the torque alone would be 10x that), and the car accelerates at (P / v - C_rr m g) /
    m_eff (tyre slip costs about 1 %; 4 % allowed)."""
    P = 3.0e4
    car = make_car("sedan", {"driveline.max_power": P, "driveline.max_torque": 3000.0})
    sim = Simulation(car)
    sim.reset(speeds=25.0)
    from vehicle.drivers import Constant, Driver, OpenLoopTorque
    r = sim.run(2.0, Driver(longitudinal=OpenLoopTorque(Constant(3000.0))), 0.01)
    late = r["time"] > 0.5
    assert _wheel_power(r)[late] == pytest.approx(np.full(late.sum(), P), rel=2e-3)
    m, m_eff = _m_eff(car.params)
    crr = car.params["tyre.fiala.rolling_resistance"]
    v = r["vx"][late]
    accel = np.polyfit(r["time"][late], v, 1)[0]
    theory = (P / v.mean() - crr * m * GRAVITY) / m_eff
    assert accel == pytest.approx(theory, rel=0.04)


@pytest.mark.slow
@pytest.mark.parametrize("key, value", [("release_time", 1.0), ("release_x", 25.0)])
def test_release_lets_the_car_coast(key, value):
    """driver.release_time / release_x: the open-loop drive of 800 N m acts until then and
    no torque after; the car then coasts down at C_rr m g / m_eff (rolling resistance of
    the Fiala tyre, no aerodynamic drag in the model; 6 % allowed for the load transfer
    and the tyre's relaxation)."""
    sc = _scenario({"drive": 800.0, key: value}, duration=2.5)
    r = sc.run()
    params = sc.vehicle()
    drive = sum(r[f"drive_torque_{c}"] for c in CORNERS)
    t = r["time"]
    released = t >= value if key == "release_time" else r["x"] >= value
    first = int(np.argmax(released))
    assert 0 < first < t.size - 50
    assert drive[: first - 1] == pytest.approx(np.full(first - 1, 800.0), rel=1e-9)
    assert np.abs(drive[first + 1:]).max() < 1e-6 * 800.0
    m, m_eff = _m_eff(params)
    crr = params["tyre.fiala.rolling_resistance"]
    coast = t >= t[first] + 0.5
    decel = -np.polyfit(t[coast], r["vx"][coast], 1)[0]
    assert decel == pytest.approx(crr * m * GRAVITY / m_eff, rel=0.06)


# ------------------------------------------------------------------ steering limits --
def test_max_road_wheel_angle_clips_the_command():
    """steering.max_road_wheel_angle = 0.3 rad with 0.5 rad asked: each front wheel is
    commanded the Ackermann split of 0.3 rad (delta + A (atan(L tan d / (L - s t/2 tan d))
    - delta), s = +1 left, -1 right), and the wheels reach it (servo yield < 2 mrad at
    3 m/s)."""
    from vehicle.drivers import Constant, Driver, Steering

    car = make_car("sedan", {"steering.max_road_wheel_angle": 0.3})
    sim = Simulation(car)
    sim.reset(speeds=3.0)
    r = sim.run(1.0, Driver(Steering(Constant(0.5))), 0.01)
    p = car.params
    L, half, ack, d = p.wheelbase, p.front.track / 2, p["steering.ackermann"], 0.3
    for c, side in (("fl", 1), ("fr", -1)):
        ideal = math.atan(L * math.tan(d) / (L - side * half * math.tan(d)))
        expected = d + ack * (ideal - d)
        assert r[f"steer_command_{c}"][-1] == pytest.approx(expected, abs=1e-9)
        assert r[f"steer_{c}"][-1] == pytest.approx(expected, abs=2e-3)


# ------------------------------------------------------------------ road features --
def test_feature_band_y_min_y_max_and_edge_ramp():
    """A road feature of a scenario's [road] table confined to y_min..y_max: full height
    inside the band, falling linearly to 0 over edge_ramp outside it (vehicle.road)."""
    h, L = 0.06, 4.0
    sc = _scenario({"speed": 10.0}, road={"features": [
        {"type": "sinusoidal", "x_start": 20.0, "length": L, "height": h, "y_min": -0.5,
         "y_max": 1.0, "edge_ramp": 0.4}]})
    x = 20.0 + L / 2                         # the crest: h
    ys = np.array([-1.0, -0.9, -0.7, -0.5, 0.0, 1.0, 1.1, 1.3, 1.4, 2.0])
    weight = np.clip(np.minimum((ys + 0.9) / 0.4, (1.4 - ys) / 0.4), 0.0, 1.0)
    assert sc.road.height(np.full(ys.size, x), ys) == pytest.approx(h * weight, abs=1e-12)
    # along x: the half-cosine 0.5 h (1 - cos(2 pi u / L)) on the band
    u = np.array([0.5, 1.0, 3.0])
    assert sc.road.height(20.0 + u, np.zeros(3)) == pytest.approx(
        0.5 * h * (1 - np.cos(2 * np.pi * u / L)), abs=1e-12)


def test_steering_stiffness_and_damping_set_the_servo_time_constant():
    """steering.stiffness kp and steering.damping kv: the steer hinge follows a step of its
    target as the first-order lag of the servo, exp(-t kp / kv) (the wheel's steer inertia
    is small: about 1 ms against the 50 ms asked here; 10 % allowed for it and the tyre's
    moment at 3 m/s)."""
    from vehicle.drivers import Driver, Steering, Step

    kp, kv = 2.0e5, 1.0e4                      # tau = 50 ms (the sedan's own: 9 ms)
    car = make_car("sedan", {"steering.stiffness": kp, "steering.damping": kv})
    sim = Simulation(car)
    sim.reset(speeds=3.0)
    t0, step = 0.2, 0.02
    r = sim.run(0.6, Driver(Steering(Step(step, t0))), 0.001)
    t = r["time"]
    for c in ("fl", "fr"):
        err = (r[f"steer_command_{c}"] - r[f"steer_{c}"]) / r[f"steer_command_{c}"][-1]
        after = t > t0 + 0.005
        # the time the error falls to 1/e of the step: the servo's time constant
        t_e = t[after][np.argmax(err[after] < math.exp(-1.0))] - t0
        assert t_e == pytest.approx(kv / kp, rel=0.1), c


def _footprint_clearance(x, y, heading, cones, length, width, x_off, radius):
    """Smallest distance [m] from the cones' edges to a length x width rectangle centred
    x_off ahead of each line point and turned to the line's heading (negative: overlap)."""
    c, s = np.cos(heading)[:, None], np.sin(heading)[:, None]
    bx, by = x[:, None] + x_off * c, y[:, None] + x_off * s
    dx = (cones[None, :, 0] - bx) * c + (cones[None, :, 1] - by) * s
    dy = -(cones[None, :, 0] - bx) * s + (cones[None, :, 1] - by) * c
    qx, qy = np.abs(dx) - length / 2, np.abs(dy) - width / 2
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    inside = np.minimum(np.maximum(qx, qy), 0.0)
    return float((outside + inside).min()) - radius


@pytest.mark.slow
def test_course_design_margin_is_kept_by_the_reference_line():
    """course.design_margin: the driver's reference line through the ISO 3888-1 cones keeps
    the body's footprint (body_length x body_width, on the line, turned to its heading) that
    far from every cone (checked here with the rectangle's own distance, on the line sampled
    every 0.25 m: 1 cm allowed); a larger margin costs curvature."""
    sc = load_scenario("scenarios/iso3888_1_80kmh.toml")
    params = sc.vehicle()
    g = params.raw["geometry"]
    peaks = {}
    for margin in (0.02, 0.15):
        track = sc.with_overrides({"course.design_margin": margin}).course.track
        line = track.reference_line()
        sel = (line.x > track.entry_x - 5) & (line.x < track.exit_x + 5)
        x, y = line.x[sel], line.y[sel]
        heading = np.arctan(np.gradient(y, x))
        clear = _footprint_clearance(x, y, heading, np.asarray(track.cones()),
                                     g["body_length"], g["body_width"],
                                     0.5 * (params.a - params.b), track.cone_radius)
        assert clear >= margin - 0.01, margin
        peaks[margin] = float(np.max(np.abs(np.gradient(np.gradient(y, x), x))))
    assert peaks[0.15] > peaks[0.02]
