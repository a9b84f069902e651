"""Every command in MjData: one MjModel serves any number of MjData (vehicle.contact).

* the kernel writes nothing into the MjModel: the model's bytes (mj_saveModel) are the same
  after a run with steer, drive and brake as before it;
* two Python threads, each stepping its own MjData of one MjModel with its own commands,
  give bit-identical trajectories to stepping each MjData alone (the equivalent car and a
  car with double-wishbone front corners, steered through its tie rods);
* ``mujoco.rollout`` over two MjData (two threads) of one model, four rollouts with their
  own initial states and commands (given as MjData.userdata controls), gives bit-identical
  states to serial stepping of each rollout;
* two Simulations running in two threads at once give the results of running alone.
"""
from __future__ import annotations

import threading

import mujoco
import numpy as np
import pytest
from mujoco import rollout

from vehicle import callbacks
from vehicle.contact import NCM
from vehicle.drivers import Constant, Driver, OpenLoopTorque, Sine, Steering

STEPS = 600
#: (speed [m/s], steer [rad], drive [N m], brake [N m]) per MjData
CASES = ((20.0, 0.03, 400.0, 0.0), (15.0, -0.02, 0.0, 1500.0), (25.0, 0.01, 1200.0, 0.0),
         (10.0, -0.04, 0.0, 300.0))


def _model_bytes(m) -> bytes:
    buf = np.zeros(mujoco.mj_sizeModel(m), np.uint8)
    mujoco.mj_saveModel(m, None, buf)
    return buf.tobytes()


def _start(sim, data, pipe, speed, steer, drive, brake):
    """``data`` at the design state rolling at ``speed``, with constant commands."""
    sim.reset(speeds=speed)
    mujoco.mj_copyData(data, sim.model, sim.data)
    pipe.set_command(0.0, 0.0, steer, steer, drive, drive, brake, brake)


def _in_threads(work, n: int) -> None:
    """``work(k)`` for k < n, each in its own thread, all at once."""
    threads = [threading.Thread(target=work, args=(k,)) for k in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def _alone(sim, data, pipe, case) -> np.ndarray:
    _start(sim, data, pipe, *case)
    out = np.empty((STEPS, sim.model.nq + sim.model.nv + sim.model.na))
    with callbacks.installed(data, pipe):
        for k in range(STEPS):
            mujoco.mj_step(sim.model, data)
            out[k] = np.concatenate([data.qpos, data.qvel, data.act])
    return out


@pytest.fixture(scope="module", params=["equivalent", "double_wishbone"])
def sim(request, make_sim):
    ov = {} if request.param == "equivalent" else {"suspension.front.type": "double_wishbone"}
    return make_sim(overrides=ov)


def test_kernel_writes_no_model_array(sim):
    before = _model_bytes(sim.model)
    sim.reset(speeds=15.0)
    r = sim.run(1.0, Driver(Steering(Sine(0.05, 1.0)), OpenLoopTorque(Constant(800.0),
                                                                      Constant(600.0))))
    assert np.ptp(r["steer_fl"]) > 0.05 and np.max(r["brake_torque_fl"]) > 100.0
    assert _model_bytes(sim.model) == before


def test_two_threads_on_one_model_match_serial(sim):
    m = sim.model
    datas = [mujoco.MjData(m) for _ in range(2)]
    pipes = [sim.pipeline_for(d) for d in datas]
    ref = [_alone(sim, d, p, c) for d, p, c in zip(datas, pipes, CASES)]
    assert np.max(np.abs(ref[0] - ref[1])) > 0.1      # the two cases differ
    got = [np.empty_like(r) for r in ref]
    for d, p, c in zip(datas, pipes, CASES):
        _start(sim, d, p, *c)
    barrier = threading.Barrier(2)

    def work(k):
        d = datas[k]
        barrier.wait()
        for s in range(STEPS):
            mujoco.mj_step(m, d)
            got[k][s] = np.concatenate([d.qpos, d.qvel, d.act])

    with callbacks.installed_all(zip(datas, pipes)):
        _in_threads(work, 2)
    for k in range(2):
        assert np.array_equal(got[k], ref[k]), f"thread {k} differs from stepping alone"


def test_rollout_matches_serial(sim):
    m = sim.model
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    nstate = mujoco.mj_stateSize(m, spec)
    ncar_cmd = m.nuserdata
    assert ncar_cmd == NCM
    initial = np.empty((len(CASES), nstate))
    control = np.zeros((len(CASES), 1, ncar_cmd))
    ref = np.empty((len(CASES), STEPS, nstate))
    d = mujoco.MjData(m)
    pipe = sim.pipeline_for(d)
    for i, case in enumerate(CASES):
        _start(sim, d, pipe, *case)
        mujoco.mj_getState(m, d, initial[i], spec)
        control[i, 0] = d.userdata
        with callbacks.installed(d, pipe):
            for s in range(STEPS):
                mujoco.mj_step(m, d)
                mujoco.mj_getState(m, d, ref[i, s], spec)
    datas = [mujoco.MjData(m) for _ in range(2)]
    with callbacks.installed_all((dd, sim.pipeline_for(dd)) for dd in datas):
        state, _ = rollout.rollout(m, datas, initial, np.repeat(control, STEPS, axis=1),
                                   control_spec=mujoco.mjtState.mjSTATE_USERDATA)
    assert np.max(np.abs(ref[0] - ref[1])) > 0.1
    for i in range(len(CASES)):
        assert np.array_equal(state[i], ref[i]), f"rollout {i} differs from serial stepping"


def test_two_simulations_run_in_threads_as_alone(make_sim):
    """Simulation.run of two simulations in two threads at once (the sweep's two cores):
    each result is bit-identical to running it alone."""
    sims = [make_sim(), make_sim()]
    drivers = [lambda: Driver(Steering(Sine(0.04, 0.8)), OpenLoopTorque(Constant(600.0))),
               lambda: Driver(Steering(Sine(-0.03, 1.1)), OpenLoopTorque(brake=Constant(900.0)))]
    speeds = (18.0, 24.0)

    def one(k):
        sims[k].reset(speeds=speeds[k])
        return sims[k].run(1.0, drivers[k]())

    alone = [one(0), one(1)]
    got = [None, None]

    def work(k):
        got[k] = one(k)

    _in_threads(work, 2)
    for k in range(2):
        for name in ("yaw_rate", "ay", "fx_fl", "steer_fl", "omega_rr"):
            assert np.array_equal(got[k][name], alone[k][name]), (k, name)
        assert np.array_equal(got[k].states["qpos"], alone[k].states["qpos"])
