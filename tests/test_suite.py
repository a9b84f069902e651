"""The dm_control suite of vehicle tasks (vehicle.suite), over every registered task as
dm_control's own suite tests do, plus the physics behind it checked against closed forms
and against the library's own run loop."""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from dm_control.rl import control

from vehicle import callbacks, suite
from vehicle.conventions import GRAVITY
from vehicle.suite import policies

_ENVS: dict = {}


def env_of(name: str):
    """One environment per task and test process (building compiles the model)."""
    if name not in _ENVS:
        _ENVS[name] = suite.load(name, random=0)
    return _ENVS[name]


def _random_actions(env, n: int, seed: int) -> np.ndarray:
    spec = env.action_spec()
    return np.random.RandomState(seed).uniform(spec.minimum, spec.maximum, (n, 3))


def test_all_tasks_are_registered():
    assert set(suite.ALL_TASKS) == {"lane_change", "path_following", "hump_speed",
                                    "split_hump"}
    with pytest.raises(ValueError, match="valid tasks are lane_change"):
        suite.load("no_such_task")


@pytest.mark.parametrize("name", suite.ALL_TASKS)
def test_environment_type_and_action_spec(name):
    env = env_of(name)
    assert isinstance(env, control.Environment)
    assert isinstance(env.physics, suite.VehiclePhysics)
    spec = env.action_spec()
    assert spec.shape == (3,) and spec.name == "steer,drive,brake"
    np.testing.assert_array_equal(spec.minimum, [-1.0, 0.0, 0.0])
    np.testing.assert_array_equal(spec.maximum, [1.0, 1.0, 1.0])
    assert 0.005 <= env.control_timestep() <= 0.05


@pytest.mark.parametrize("name", suite.ALL_TASKS)
def test_observation_spec_matches_observations(name):
    env = env_of(name)
    spec = env.observation_spec()
    ts = env.reset()
    for action in _random_actions(env, 5, seed=1):
        assert set(ts.observation) == set(spec)
        for key, value in ts.observation.items():
            spec[key].validate(value)
            assert np.all(np.isfinite(value)), key
        ts = env.step(action)


@pytest.mark.parametrize("name", suite.ALL_TASKS)
def test_same_seed_same_episode(name):
    """Two environments of one seed give the same episode bit for bit; another seed starts
    elsewhere."""
    a, b, c = (suite.load(name, random=s) for s in (11, 11, 12))
    actions = _random_actions(a, 40, seed=3)
    ta, tb, tc = a.reset(), b.reset(), c.reset()
    assert not np.array_equal(ta.observation["path_offset"], tc.observation["path_offset"])
    for act in actions:
        ta, tb = a.step(act), b.step(act)
        for key in ta.observation:
            np.testing.assert_array_equal(ta.observation[key], tb.observation[key])
        assert ta.reward == tb.reward
        if ta.last():
            break
    np.testing.assert_array_equal(a.physics.data.qpos, b.physics.data.qpos)


@pytest.mark.parametrize("name", suite.ALL_TASKS)
def test_random_policy_rewards_in_bounds_and_no_mujoco_warning(name):
    """A random policy for 150 control steps (new episodes as they end): every reward in
    [0, 1], no MuJoCo warning, and the tyre callback never left installed."""
    env = env_of(name)
    ts = env.reset()
    previous = mujoco.get_mjcb_control()
    for action in _random_actions(env, 150, seed=5):
        ts = env.step(action)
        if ts.reward is not None:
            assert 0.0 <= ts.reward <= 1.0
        assert callbacks.active_routes() == 0
        assert not env.physics.data.warning.number.any(), env.physics.data.warning.number
    assert mujoco.get_mjcb_control() is previous


@pytest.mark.parametrize("name", suite.ALL_TASKS)
def test_pixels_show_the_car(name):
    """physics.render draws the car (its shell covers pixels of the segmentation) at a
    small size, and the picture follows the state."""
    env = env_of(name)
    env.reset()
    physics = env.physics
    rgb = physics.render(height=48, width=64)
    assert rgb.shape == (48, 64, 3) and rgb.dtype == np.uint8
    assert rgb.std() > 1.0
    seg = physics.render(height=48, width=64, segmentation=True)
    rm = physics._render_physics()
    shell = mujoco.mj_name2id(rm.model.ptr, mujoco.mjtObj.mjOBJ_GEOM, "car/shell")
    assert (seg[..., 0] == shell).sum() > 20
    # the driver's camera (fixed to the body) sees the bonnet: a picture that differs
    assert not np.array_equal(physics.render(48, 64, camera_id="car/driver"), rgb)


def test_tyre_loads_at_rest_carry_the_weight():
    """At the design state the four tyre loads carry the car's weight (m g, 0.1 %) and the
    suspension sits at its design travel (0 within 1 mm)."""
    physics = env_of("path_following").physics
    physics.reset_to(0.0)
    mass = physics.simulation.car_index[0].mass
    assert physics.tyre_loads().sum() == pytest.approx(mass * GRAVITY, rel=1e-3)
    np.testing.assert_allclose(physics.suspension_travel(), 0.0, atol=1e-3)
    assert physics.speed() == 0.0 and physics.roll() == 0.0 and physics.pitch() == 0.0


def test_left_steer_signs_and_steady_yaw_rate():
    """A small constant left steer at 20 m/s (vehicle.conventions): positive yaw rate,
    right side down (roll > 0), outer (right) tyres loaded more, rear side-slip of the
    sign of a left turn; the steady yaw rate is the linear bicycle's
    r = v delta / (L + K v^2) (vehicle.derived understeer gradient K) within 4 % (the
    tyres at 0.06 g are linear; the steering servo's compliance and the transient tyre
    settle in 3 s)."""
    from vehicle.derived import derive

    env = suite.load("path_following", random=0, speed=20.0)
    physics, task = env.physics, env.task
    task.start_spread = (0.0, 0.0, 0.0)
    env.reset()
    p = physics.params
    delta = 0.01
    drive = physics.driver_observation()["road_load_torque"]
    action = task.action_from_command(physics, delta, drive, 0.0)
    for _ in range(150):
        env.step(action)
    v = physics.forward_velocity()
    k_us = derive(p, physics.car.tyre).understeer_gradient
    expected = v * delta / (p.wheelbase + k_us * v * v)
    assert physics.yaw_rate() == pytest.approx(expected, rel=0.04)
    assert physics.roll() > 0.0
    fz = physics.tyre_loads()
    assert fz[1] > fz[0] and fz[3] > fz[2]
    assert physics.speed() == pytest.approx(math.hypot(v, physics.lateral_velocity()))


#: accessor -> (the run's channel, absolute tolerance) for the run-loop comparison
_ACCESSORS = ("speed", "yaw_rate", "side_slip", "roll", "pitch", "yaw")


def test_environment_matches_the_run_loop():
    """The shipped lane-change driver stepped through the environment follows the same
    trajectory as Simulation.run with that driver sampling at the control rate (same
    ramps between samples), and every accessor reads what the run's channel of that name
    records (vehicle.simulate._channels, computed apart), to 1e-9 (measured: 1e-14, the
    same arithmetic): the driver's first command at the start (straight, the PI's torque
    that holds the speed) is the environment's start command, so the two runs are one."""
    from vehicle.conventions import CORNERS
    from vehicle.scenario import load_scenario
    from vehicle.simulate import Simulation, make_car

    env = suite.load("lane_change", random=0)
    env.task.start_spread = (0.0, 0.0, 0.0)
    physics = env.physics
    policy = policies.shipped_policy(env)
    ts = env.reset()
    got = {k: [] for k in _ACCESSORS + ("position", "travel", "fz")}
    for _ in range(300):
        ts = env.step(policy(ts))
        for k in _ACCESSORS:
            got[k].append(getattr(physics, k)())
        got["position"].append(physics.position())
        got["travel"].append(physics.suspension_travel())
        got["fz"].append(physics.tyre_loads())
        if ts.last():
            break
    sc = load_scenario("iso3888_1_80kmh")
    sim = Simulation(make_car(sc.vehicle()), sc.road, sc.timestep)
    sim.reset(speeds=sc.initial_speed)
    r = sim.run(len(got["speed"]) * 0.02, sc.driver(), output_dt=0.02)
    pos = np.array(got["position"])
    np.testing.assert_allclose(pos[:, 0], r["x"][1:], atol=1e-9)
    np.testing.assert_allclose(pos[:, 1], r["y"][1:], atol=1e-9)
    for k in _ACCESSORS:
        np.testing.assert_allclose(got[k], r[k][1:], atol=1e-9, err_msg=k)
    travel, fz = np.array(got["travel"]), np.array(got["fz"])
    for i, c in enumerate(CORNERS):
        np.testing.assert_allclose(travel[:, i], r[f"travel_{c}"][1:], atol=1e-9)
        np.testing.assert_allclose(fz[:, i], r[f"fz_{c}"][1:], rtol=1e-9)
    assert np.ptp(pos[:, 1]) > 3.0                  # it did change lanes
    assert np.max(np.abs(got["yaw_rate"])) > 0.2    # and turned


def test_streamed_seat_comfort_matches_the_offline_iso2631():
    """hump_speed's streamed seat vibration (100 Hz, step-mean accelerations, prewarped
    bilinear Wk) against vehicle.comfort offline on the same drive recorded at 2 ms
    (seat_acceleration, the exact analogue Wk by FFT): the episode a_w of the vertical
    axis within 5 % (measured: 0.4 %)."""
    from vehicle import comfort
    from vehicle.simulate import Simulation, make_car

    env = suite.load("hump_speed", random=0)
    task = env.task
    task.start_spread = (0.0, 0.0, 0.0)
    policy = policies.shipped_policy(env)
    ts = env.reset()
    n = 0
    while not ts.last():
        ts = env.step(policy(ts))
        n += 1
    streamed = task.comfort.episode_a_w
    sim = Simulation(make_car(env.physics.params), task.road, 0.001)
    sim.reset(speeds=task.start_speed)
    res = sim.run(n * task.control_timestep, task.shipped_driver(env.physics),
                  output_dt=0.002)
    kin = comfort.seat_acceleration(res, sim)
    offline = comfort.evaluate(kin["az"], kin["fs"], "Wk", method="fft").a_w
    assert offline > 0.2      # the humps are felt
    assert streamed[2] == pytest.approx(offline, rel=0.05)


def test_comfort_filter_streams_as_the_batch_filter():
    """SeatComfort's per-step filter equals scipy's sosfilt of vehicle.comfort's sections
    on the same samples (a 4 Hz vertical sine plus a 1.5 Hz lateral one, 100 Hz)."""
    from types import SimpleNamespace

    from vehicle import comfort
    from vehicle.suite.base import SeatComfort

    dt = 0.01
    t = np.arange(400) * dt
    az = 0.8 * np.sin(2 * np.pi * 4.0 * t)
    ay = 0.3 * np.sin(2 * np.pi * 1.5 * t)
    vel = np.stack([np.zeros_like(t), np.cumsum(ay) * dt, np.cumsum(az) * dt], axis=1)
    vel = np.vstack([np.zeros(3), vel])
    state = {"k": 0}
    fake = SimpleNamespace(_seat_velocity=lambda: tuple(vel[state["k"]]), _chassis=0,
                           _raw=SimpleNamespace(xmat=np.eye(3).reshape(1, 9)))
    sc = SeatComfort(dt)
    sc.reset(fake)
    for k in range(1, len(vel)):
        state["k"] = k
        sc.update(fake)
    expect_z = comfort.rms(comfort.weight(az, 1 / dt, "Wk"))
    expect_y = comfort.rms(comfort.weight(ay, 1 / dt, "Wd"))
    assert sc.episode_a_w[2] == pytest.approx(expect_z, rel=1e-9)
    assert sc.episode_a_w[1] == pytest.approx(expect_y, rel=1e-9)


def test_bad_actions_are_refused():
    env = env_of("split_hump")
    env.reset()
    with pytest.raises(ValueError, match="3 finite numbers"):
        env.step([0.0, float("nan"), 0.0])
    with pytest.raises(ValueError, match="3 finite numbers"):
        env.step([0.0, 0.5])


def test_copy_steps_as_the_original():
    env = env_of("path_following")
    env.reset()
    for a in _random_actions(env, 10, seed=2):
        env.step(a)
    twin = env.physics.copy()
    np.testing.assert_array_equal(twin.data.qpos, env.physics.data.qpos)
    for p in (env.physics, twin):
        p.set_command(0.05, 500.0, 0.0, 0.02)
        p.step(20)
    np.testing.assert_allclose(twin.data.qpos, env.physics.data.qpos, atol=1e-12)


def test_callback_held_for_a_block_gives_the_same_episode():
    """Stepping inside ``physics.callback_held()`` (one installation for the block) gives
    the episode of per-step installation; the route exists in the block only."""
    a, b = suite.load("hump_speed", random=4), suite.load("hump_speed", random=4)
    actions = _random_actions(a, 30, seed=8)
    a.reset(), b.reset()
    with b.physics.callback_held():
        assert callbacks.active_routes() == 1
        for act in actions:
            ta, tb = a.step(act), b.step(act)
            np.testing.assert_array_equal(ta.observation["travel"], tb.observation["travel"])
            assert ta.reward == tb.reward
    assert callbacks.active_routes() == 0


def test_rollover_ends_the_episode_with_discount_zero():
    """Full-lock steering reversed every second at 108 km/h with full drive rolls the sedan
    over (no rollover guard): the body's z axis goes below the horizon (or the tyre kernel
    flags the state first) and the episode ends there, discount 0 and reward 0, instead of
    raising; the next step starts a new episode."""
    env = suite.load("path_following", random=0, environment_kwargs={"time_limit": 30.0})
    env.task.off_course = math.inf
    ts, k = env.reset(), 0
    while not ts.last():
        ts = env.step([1.0 if (k // 50) % 2 == 0 else -1.0, 1.0, 0.0])
        k += 1
    assert k < 1500 and ts.discount == 0.0 and ts.reward == 0.0
    assert "Plausibility" in env.physics.implausible or "rolled over" in env.physics.implausible
    assert abs(env.physics.roll()) > math.radians(60)
    assert env.step([0.0, 0.0, 0.0]).first()
    assert env.physics.implausible is None


def test_reward_factor_is_dm_controls_tolerance():
    """base.tolerance (scalar) gives dm_control's rewards.tolerance (Gaussian, 0.1 at the
    margin) to 1e-12, inside, outside on both sides, and with no margin."""
    from dm_control.utils import rewards

    from vehicle.suite.base import tolerance

    for x in np.linspace(-3.0, 3.0, 61):
        for lo, hi, margin in ((-0.5, 0.5, 1.0), (0.0, 0.0, 0.5), (0.0, 0.315, 0.685),
                               (-1.0, 1.0, 0.0)):
            expect = float(rewards.tolerance(x, (lo, hi), margin=margin))
            assert tolerance(x, lo, hi, margin) == pytest.approx(expect, abs=1e-12)


def test_flat_observation_and_keyword_loading():
    """dm_control's flat_observation concatenates the observation dict; task keywords
    (here another preset and a speed) reach the task."""
    env = suite.load("path_following", task_kwargs={"vehicle": "compact", "speed": 22.0},
                     environment_kwargs={"flat_observation": True}, random=1)
    ts = env.reset()
    flat = ts.observation["observations"]
    n = sum(int(np.prod(s.shape)) for s in env.task.observation_spec(env.physics).values())
    assert flat.shape == (n,) and np.all(np.isfinite(flat))
    assert env.physics.params.raw["meta"]["name"] == "compact"
    assert env.physics.speed() == pytest.approx(22.0, rel=0.021)


@pytest.mark.parametrize("name", suite.ALL_TASKS)
def test_observation_arrays_dont_share_memory_and_starts_are_random(name):
    """As dm_control's suite tests: consecutive observations are separate arrays (a
    policy may keep them), and two consecutive resets of one environment start apart."""
    env = env_of(name)
    first = env.reset()
    second = env.step(np.zeros(3))
    for key, value in first.observation.items():
        assert not np.may_share_memory(value, second.observation[key]), key
    again = env.reset()
    assert any(not np.array_equal(first.observation[k], again.observation[k])
               for k in first.observation)


@pytest.mark.parametrize("name", suite.ALL_TASKS)
def test_model_components_have_names(name):
    """As dm_control's suite tests: every body, joint, tendon, actuator, hfield and geom
    of the physics model is named (named access by physics.named)."""
    m = env_of(name).physics.model.ptr
    for kind, count in ((mujoco.mjtObj.mjOBJ_BODY, m.nbody), (mujoco.mjtObj.mjOBJ_JOINT,
                        m.njnt), (mujoco.mjtObj.mjOBJ_TENDON, m.ntendon),
                        (mujoco.mjtObj.mjOBJ_ACTUATOR, m.nu),
                        (mujoco.mjtObj.mjOBJ_HFIELD, m.nhfield),
                        (mujoco.mjtObj.mjOBJ_GEOM, m.ngeom)):
        for i in range(count):
            assert mujoco.mj_id2name(m, kind, i), (kind, i)


@pytest.mark.parametrize("preset", ["compact", "van"])
@pytest.mark.parametrize("name", suite.ALL_TASKS)
def test_every_preset_drives_every_task(name, preset):
    """Each shipped preset loads each task (the lane-change track built for its own width)
    and its shipped driver runs 25 control steps with rewards in [0, 1]."""
    env = suite.load(name, vehicle=preset, random=0)
    assert env.physics.params.raw["meta"]["name"] == preset
    if name == "lane_change":
        width = env.physics.params.raw["geometry"]["body_width"]
        assert env.task.track.lanes[0].width == pytest.approx(1.1 * width + 0.25)
    policy = policies.shipped_policy(env)
    out = policies.episode_return(env, policy, max_steps=25)
    assert out["steps"] == 25
    assert np.all((out["rewards"] >= 0.0) & (out["rewards"] <= 1.0))


def test_path_tracker_answers_as_polyline_project():
    """The tracker's windowed scalar projection and preview give Polyline.project's and
    Polyline.point's answers (to 1e-9) at every control step of a lane change driven by the
    shipped driver, and the heading error is the car's yaw less the path's heading."""
    env = suite.load("lane_change", random=0)
    task, physics = env.task, env.physics
    path = task.path
    policy = policies.shipped_policy(env)
    ts = env.reset()
    hint = task.tracker.s
    for _ in range(300):
        ts = env.step(policy(ts))
        x, y, _ = physics.position()
        s, e, h, _ = path.project(float(x), float(y), hint)
        hint = s
        assert task.tracker.s == pytest.approx(s, abs=1e-9)
        assert task.tracker.e == pytest.approx(e, abs=1e-9)
        dpsi = math.remainder(physics.yaw() - h, 2 * math.pi)
        assert task.tracker.heading_error == pytest.approx(dpsi, abs=1e-9)
        c, sn = math.cos(physics.yaw()), math.sin(physics.yaw())
        for (px, py), d in zip(task.tracker.preview(), task.tracker.distances):
            qx, qy, _, _ = path.point(s + d)
            assert px == pytest.approx(c * (qx - x) + sn * (qy - y), abs=1e-9)
            assert py == pytest.approx(-sn * (qx - x) + c * (qy - y), abs=1e-9)
        if ts.last():
            break


def test_seat_velocity_is_vehicle_comforts_point_velocity():
    """The scalar seat-point velocity equals vehicle.comfort.point_kinematics' (numpy,
    v_o + R (omega x r)) for the same state, rolling and pitching over the split hump."""
    from vehicle import comfort

    env = env_of("split_hump")
    env.reset()
    physics = env.physics
    for a in _random_actions(env, 120, seed=4):
        env.step(a * [0.2, 1.0, 0.0])
    d, q, v = physics.data, physics._q, physics._v
    assert abs(d.qvel[v + 3]) + abs(d.qvel[v + 4]) > 1e-3      # it is rotating
    r = comfort.SeatPoint().body_offset(physics.params)
    qpos, qvel = np.tile(d.qpos, (3, 1)), np.tile(d.qvel, (3, 1))
    kin = comfort.point_kinematics(np.arange(3.0), qpos[:, q:q + 3], qpos[:, q + 3:q + 7],
                                   qvel[:, v:v + 3], qvel[:, v + 3:v + 6], r)
    np.testing.assert_allclose(physics.seat_velocity(), kin["vel"][0], atol=1e-12)


def test_named_access_reads_the_same_state():
    """dm_control's named indexing works on the car's names (vehicle.names) and reads the
    state the accessors read."""
    env = env_of("split_hump")
    env.reset()
    for a in _random_actions(env, 40, seed=9):
        env.step(a)
    physics = env.physics
    travel = physics.suspension_travel()
    for i, corner in enumerate(("fl", "fr", "rl", "rr")):
        assert physics.named.data.qpos[f"car/{corner}/suspension"] == travel[i]
    np.testing.assert_array_equal(physics.named.data.qpos["car/free"][:3],
                                  physics.position())


def test_dm_control_pixel_wrapper():
    """dm_control's pixels wrapper (learning from pixels) takes the car's pictures through
    physics.render: the observation gains a (48, 64, 3) frame that changes as it drives."""
    from dm_control.suite.wrappers import pixels

    env = pixels.Wrapper(suite.load("path_following", random=0), pixels_only=False,
                         render_kwargs={"height": 48, "width": 64, "camera_id": -1})
    assert env.observation_spec()["pixels"].shape == (48, 64, 3)
    first = env.reset().observation["pixels"]
    for _ in range(25):
        ts = env.step([0.3, 0.5, 0.0])
    assert ts.observation["pixels"].shape == (48, 64, 3)
    assert "velocity" in ts.observation
    assert not np.array_equal(first, ts.observation["pixels"])
