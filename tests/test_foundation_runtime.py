"""Foundation: the machinery around the physics.

* the global MuJoCo control callback is restored after every run (and after an error), and
  two simulations stepped alternately inside nested ``callbacks.installed`` blocks give the
  same bits as each stepped alone;
* random inputs step without MuJoCo warnings; every model element is named;
* divergence raises SimulationDiverged with the time it happened;
* results save and load without loss, the CSV header carries units.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from vehicle import callbacks
from vehicle.drivers import Constant, Driver, OpenLoopTorque, Profile, Steering, Table
from vehicle.results import UNITS, Result
from vehicle.simulate import SimulationDiverged


@pytest.fixture(scope="module")
def sim(make_sim):
    return make_sim()


# ---------------------------------------------------------------------------- callbacks --
def test_control_callback_restored_after_run(sim):
    before = mujoco.get_mjcb_control()
    assert before is None  # nothing of ours is left over from earlier tests either
    sim.reset(speeds=5.0)
    sim.run(0.1, Driver())
    assert mujoco.get_mjcb_control() is before
    assert callbacks.active_routes() == 0


class _Boom(Profile):
    def __call__(self, t):
        if t > 0.05:
            raise ZeroDivisionError("driver failed")
        return 0.0


def test_control_callback_restored_after_exception_in_run(sim):
    before = mujoco.get_mjcb_control()
    sim.reset(speeds=5.0)
    with pytest.raises(ZeroDivisionError):
        sim.run(0.5, Driver(Steering(_Boom())))
    assert mujoco.get_mjcb_control() is before
    assert callbacks.active_routes() == 0


def test_interleaved_nested_simulations_match_alone(make_sim):
    a, b = make_sim(), make_sim()

    def prepare(s, speed):
        s.reset(speeds=speed)
        # constant steer 0.01 rad, drive 300 N m, brake 200 N m from t = 0 on
        s.pipeline.set_command(0.0, 1e9, 0.01, 0.01, 300.0, 300.0, 200.0, 200.0)

    n = 400

    def alone(s, speed):
        prepare(s, speed)
        out = np.empty((n, s.model.nq))
        with callbacks.installed(s.data, s.pipeline):
            for k in range(n):
                mujoco.mj_step(s.model, s.data)
                out[k] = s.data.qpos
        return out

    ref_a, ref_b = alone(a, 10.0), alone(b, 20.0)
    assert np.max(np.abs(ref_a - ref_b)) > 1.0  # the two runs differ (different speeds)
    prepare(a, 10.0)
    prepare(b, 20.0)
    got_a, got_b = np.empty_like(ref_a), np.empty_like(ref_b)
    with callbacks.installed(a.data, a.pipeline):
        with callbacks.installed(b.data, b.pipeline):
            assert callbacks.active_routes() == 2
            for k in range(n):
                mujoco.mj_step(a.model, a.data)
                got_a[k] = a.data.qpos
                mujoco.mj_step(b.model, b.data)
                got_b[k] = b.data.qpos
        assert callbacks.active_routes() == 1
    assert mujoco.get_mjcb_control() is None
    # exact: each MjData must see only its own tyres, so the arithmetic is identical
    assert np.array_equal(got_a, ref_a)
    assert np.array_equal(got_b, ref_b)


# ------------------------------------------------------------------ warnings and names --
def test_random_inputs_step_without_warnings(sim):
    rng = np.random.default_rng(20240611)
    t = np.linspace(0.0, 1.0, 41)
    driver = Driver(Steering(Table(t, rng.uniform(-0.1, 0.1, t.size))),
                    OpenLoopTorque(Table(t, rng.uniform(0.0, 2500.0, t.size)),
                                   Table(t, rng.uniform(0.0, 3000.0, t.size))))
    sim.reset(speeds=15.0)
    r = sim.run(1.0, driver, output_dt=0.005)
    assert r.meta["mujoco_warnings"] == {}
    table = np.column_stack([r[n] for n in r.names()])
    assert np.isfinite(table).all()
    # the inputs really were random and reached the wheels
    assert np.ptp(r["steer"]) > 0.05 and np.ptp(r["brake_torque_fl"]) > 100.0


OBJECTS = [(mujoco.mjtObj.mjOBJ_BODY, "nbody", 1), (mujoco.mjtObj.mjOBJ_JOINT, "njnt", 0),
           (mujoco.mjtObj.mjOBJ_GEOM, "ngeom", 0), (mujoco.mjtObj.mjOBJ_ACTUATOR, "nu", 0),
           (mujoco.mjtObj.mjOBJ_TENDON, "ntendon", 0)]


@pytest.fixture(scope="module")
def visual_model(sim):
    """The drawn variant of the same car (vehicle.build, visual=True)."""
    from vehicle.build import build_scene, compile_scene

    return compile_scene(build_scene(sim.cars, sim.road, visual=True)[0])


@pytest.mark.parametrize("obj, count, first", OBJECTS, ids=[o[1] for o in OBJECTS])
def test_every_model_element_is_named(sim, visual_model, obj, count, first):
    # the drawn car has elements of every one of these kinds (the physics car no geoms)
    assert getattr(visual_model, count) > first
    for m in (sim.model, visual_model):
        n = getattr(m, count)
        unnamed = [i for i in range(first, n) if not mujoco.mj_id2name(m, obj, i)]
        assert unnamed == []


# ---------------------------------------------------------------------------- divergence --
class _NaNAfter(Profile):
    def __init__(self, t0):
        self.t0 = t0

    def __call__(self, t):
        return math.nan if t >= self.t0 else 0.0


def test_nan_command_raises_diverged_with_time(sim):
    sim.reset(speeds=10.0)
    with pytest.raises(SimulationDiverged) as exc:
        sim.run(1.0, Driver(longitudinal=OpenLoopTorque(drive=_NaNAfter(0.3))))
    e = exc.value
    # the NaN is commanded for t >= 0.3 (asked one 5 ms sample ahead): within 2 samples
    assert 0.29 <= e.time <= 0.31
    assert f"{e.time:.4f}" in str(e)
    assert np.isfinite(e.state["qvel"]).all()  # "the last good state"
    assert mujoco.get_mjcb_control() is None


def test_bad_state_mid_run_raises_diverged_with_time(sim):
    """A NaN in the state at t = 0.4 s: MuJoCo resets the data (badqpos/badqvel warning);
    the exception must still report when that happened, not the time after the reset."""
    t_bad = 0.4

    class Poison(Profile):
        done = False

        def __call__(self, t):
            if t >= t_bad and not self.done:
                self.done = True
                sim.data.qvel[sim.car_index[0].free_dof + 2] = math.nan
            return 0.0

    sim.reset(speeds=10.0)
    with pytest.raises(SimulationDiverged) as exc:
        sim.run(1.0, Driver(Steering(Poison())), output_dt=0.005)
    e = exc.value
    # poisoned at the sample t_bad - 5 ms (drivers are asked one sample ahead); detected
    # at the next sample at the latest: 0.39 .. 0.41 s
    assert 0.39 <= e.time <= 0.41, str(e)
    assert f"{e.time:.4f}" in str(e)


# ------------------------------------------------------------------------------ results --
@pytest.fixture(scope="module")
def short_result(sim):
    sim.reset(speeds=10.0)
    return sim.run(0.5, Driver(Steering(Constant(0.01))), output_dt=0.005)


def test_save_load_identical(short_result, tmp_path):
    r = short_result
    r.save(tmp_path / "res")
    back = Result.load(tmp_path / "res")
    assert back.names() == r.names()
    for n in r.names():
        assert np.array_equal(back[n], r[n]), n
        assert back[n].dtype == r[n].dtype
    assert set(back.states) == set(r.states)
    for n in r.states:
        assert np.array_equal(back.states[n], r.states[n]), n
    assert back.meta["output_dt"] == r.meta["output_dt"]
    assert back.meta["vehicle"]["mass"] == r.meta["vehicle"]["mass"]


def test_csv_header_has_units_and_values(short_result, tmp_path):
    r = short_result
    r.save(tmp_path / "res")
    header = (tmp_path / "res" / "channels.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time [s]"
    assert header == [f"{n} [{UNITS[n]}]" for n in r.names()]
    assert "yaw_rate [rad/s]" in header and "fz_fl [N]" in header
    csv = Result.read_csv(tmp_path / "res" / "channels.csv")
    # %.9g in the file: 1e-8 relative (plus a tiny absolute floor for zeros)
    for n in ("time", "x", "yaw_rate", "fz_fl", "travel_rl"):
        np.testing.assert_allclose(csv[n], r[n], rtol=1e-8, atol=1e-12)
