"""The lean car (vehicle.build): what the physics model holds, its visual variant, the
rollover guard, the brake damper, building once per parameter set (the steering servo:
tests/test_recorded_steer.py).

* the physics model has no geoms, sites, equalities or joint-less bodies, and per car
  4 brake + 8 tyre-state + 2 steer actuators (the drive torque on qfrc_applied); its
  visual variant has the same
  joints, actuators and state layout plus the drawn car; ``vehicle mjcf`` writes it;
* the rollover guard is an option: upside down, the car rests on its roof box with it
  (box geometry, closed form); without it the model has no geom to touch anything;
* the brake damper spins a free wheel down at the Coulomb rate T / I and holds it,
  without reversing;
* ``Simulation.physics`` (dm_control, named access) wraps the simulation's own data;
* derived figures and tyre constants are computed once per parameter set.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from vehicle import build, names
from vehicle.contact import BRAKE_HOLD_SPEED
from vehicle.conventions import CORNERS
from vehicle.drivers import Constant, Driver, OpenLoopTorque
from vehicle.road import Road
from vehicle.simulate import Simulation, make_car


@pytest.fixture(scope="module")
def sim(make_sim):
    return make_sim()


@pytest.fixture(scope="module")
def visual(sim):
    return build.compile_scene(build.build_scene(sim.cars, sim.road, visual=True)[0])


def _names(m, obj, n):
    return [mujoco.mj_id2name(m, obj, i) for i in range(n)]


def test_physics_model_is_lean(sim):
    m = sim.model
    assert (m.ngeom, m.nsite, m.neq, m.ncam, m.nlight) == (0, 0, 0, 0, 0)
    # every body but the world moves on a joint of its own: no frame bodies
    assert np.all(m.body_jntnum[1:] >= 1)
    acts = _names(m, mujoco.mjtObj.mjOBJ_ACTUATOR, m.nu)
    for fmt, count in ((names.BRAKE_ACTUATOR, 4), (names.STEER_ACTUATOR, 2)):
        assert sum(a.startswith("car/" + fmt.split("_")[0] + "_") for a in acts) == count
    assert m.nu == 14 and m.na == 8        # two tyre states per wheel
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST


def test_visual_variant_has_the_same_state_layout(sim, visual):
    m, v = sim.model, visual
    assert (v.nq, v.nv, v.na, v.nu, v.nuserdata) == (m.nq, m.nv, m.na, m.nu, m.nuserdata)
    for obj, n in ((mujoco.mjtObj.mjOBJ_JOINT, "njnt"), (mujoco.mjtObj.mjOBJ_ACTUATOR, "nu"),
                   (mujoco.mjtObj.mjOBJ_BODY, "nbody")):
        assert _names(v, obj, getattr(v, n)) == _names(m, obj, getattr(m, n))
    assert np.array_equal(v.qpos0, m.qpos0) and np.array_equal(v.body_mass, m.body_mass)
    geoms = set(_names(v, mujoco.mjtObj.mjOBJ_GEOM, v.ngeom))
    assert {"car/shell", "car/cabin", "car/fl/tyre", "car/rr/spoke", "floor"} <= geoms
    # drawn only: nothing of the visual variant collides or weighs
    car_geoms = [i for i in range(v.ngeom) if v.geom_bodyid[i] > 0]
    assert np.all(v.geom_contype[car_geoms] == 0) and np.all(v.geom_conaffinity[car_geoms] == 0)


def test_vehicle_mjcf_writes_the_composed_car(sim, tmp_path):
    from vehicle.cli import main

    out = tmp_path / "car.xml"
    assert main(["mjcf", "sedan", "-o", str(out)]) == 0
    m = mujoco.MjModel.from_xml_path(str(out))
    assert (m.nq, m.nv, m.na, m.nu) == (sim.model.nq, sim.model.nv, sim.model.na, sim.model.nu)
    # written to MuJoCo's 6 significant digits
    assert m.body_subtreemass[1] == pytest.approx(sim.model.body_subtreemass[1], rel=1e-5)


def test_named_physics_access_wraps_the_same_data(make_sim):
    """dm_control's Physics (created on first use) is a view of the simulation's own
    MjModel and MjData, not a copy."""
    s = make_sim()
    s.reset(speeds=12.0)
    phys = s.physics
    assert phys.data.ptr is s.data and phys.model.ptr._address == s.model._address
    j = mujoco.mj_name2id(s.model, mujoco.mjtObj.mjOBJ_JOINT, "car/fl/spin")
    assert phys.named.data.qvel["car/fl/spin"] == s.data.qvel[s.model.jnt_dofadr[j]] > 30.0
    s.data.qvel[s.model.jnt_dofadr[j]] = 1.5
    assert phys.named.data.qvel["car/fl/spin"] == 1.5


def _upside_down_height(s: Simulation, seconds: float) -> float:
    s.reset()
    q = s.data.qpos
    ci = s.car_index[0]
    q[ci.free_qpos + 2] = 0.5
    q[ci.free_qpos + 3:ci.free_qpos + 7] = (0.0, 1.0, 0.0, 0.0)    # rolled 180 deg
    mujoco.mj_forward(s.model, s.data)
    return float(s.run(seconds, Driver())["z"][-1])


def test_rollover_guard_is_an_option(sim, make_sim):
    guarded = make_sim(overrides={"body.rollover_guard": True})
    m = guarded.model
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "car/" + names.ROLLOVER_GUARD)
    assert g >= 0 and mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, names.FLOOR) >= 0
    p = guarded.cars[0].params
    # on its roof: the box (centre 0.55 m above ground at design, half-height 0.3 m) stands
    # on the floor, so the CG sits (0.55 - h) + 0.3 above it, less MuJoCo's soft-contact
    # penetration (a few mm)
    z_roof = (0.55 - p.cg_height) + 0.3
    assert _upside_down_height(guarded, 1.5) == pytest.approx(z_roof, abs=0.01)
    # without it the physics model has no geom at all: nothing of the body can touch
    assert sim.model.ngeom == 0


def test_brake_spins_a_free_wheel_down_at_the_coulomb_rate(make_sim):
    """The car high above the road (free fall, no tyre force), wheels spinning at 30 rad/s,
    brake 1000 N m: the wheels decelerate at a = M^-1 T (T the four brake torques on the
    spin joints, M the mass matrix: each wheel's own spin inertia, and the body's pitch
    under the brakes' reactions, 0.5 %), dry friction to within 0.1 %, stop within a step
    of a, and stay stopped without reversing."""
    s = make_sim()
    p = s.cars[0].params
    s.reset()
    ci = s.car_index[0]
    s.data.qpos[ci.free_qpos + 2] = 20.0
    for wb in s.wheels:
        s.data.qvel[wb.spin_dof] = 30.0
    mujoco.mj_forward(s.model, s.data)
    brake = 1000.0
    h = s.model.opt.timestep
    r = s.run(0.6, Driver(longitudinal=OpenLoopTorque(brake=Constant(brake))), output_dt=0.002)
    assert np.max(r["fz_fl"]) == 0.0                                  # off the road
    minv = np.linalg.inv(_full_mass(s))
    t = r["time"]
    torque = np.zeros(s.model.nv)
    for wb in s.wheels:
        share = p["brakes.front_fraction"] if wb.axle == 0 else 1 - p["brakes.front_fraction"]
        torque[wb.spin_dof] = brake * share / 2
    first_stop = 30.0 / max(float(minv[wb.spin_dof] @ torque) for wb in s.wheels)
    for wb, c in zip(s.wheels, CORNERS):
        decel = float(minv[wb.spin_dof] @ torque)
        omega = r.states["qvel"][:, wb.spin_dof]
        all_spinning = t < first_stop - 0.005       # the body's pitch changes at each stop
        slope = -np.polyfit(t[all_spinning], omega[all_spinning], 1)[0]
        assert slope == pytest.approx(decel, rel=1e-3), c
        stopped = t[np.argmax(np.abs(omega) < BRAKE_HOLD_SPEED)]
        if wb.axle == 0:                            # the front wheels stop first
            assert first_stop - 0.002 <= stopped < first_stop + h + 0.002, c
        assert np.all(np.abs(omega[t >= stopped]) < BRAKE_HOLD_SPEED), c
        # no reversal beyond a tenth of the hold speed (the floating body's pitch, from the
        # other wheels' braking, moves the upright a little under the held wheel)
        assert np.all(omega >= -0.1 * BRAKE_HOLD_SPEED), c


def _full_mass(s):
    mujoco.mj_forward(s.model, s.data)
    M = np.zeros((s.model.nv, s.model.nv))
    mujoco.mj_fullM(s.model, s.data, M)
    return M


def test_derived_and_tyre_constants_once_per_parameter_set(monkeypatch):
    from vehicle.derived import derive
    from vehicle.tyres.base import Tyre

    calls = {"trail": 0, "peak": 0}
    real_trail, real_peak = Tyre.pneumatic_trail, Tyre.peak_friction

    def trail(self, *a):        # only derive() asks for it: twice per parameter set
        calls["trail"] += 1
        return real_trail(self, *a)

    def peak(self, *a):         # the kernel's low-speed bound: once per tyre and load
        calls["peak"] += 1
        return real_peak(self, *a)

    monkeypatch.setattr(Tyre, "pneumatic_trail", trail)
    monkeypatch.setattr(Tyre, "peak_friction", peak)
    # a parameter set nobody used before (a new tyre and new loads)
    car = make_car("sedan", {"tyre.fiala.cslip": 81234.5, "mass.sprung_mass": 971.25})
    sim = Simulation([build.CarSpec(car.params, car.tyre, f"car{k}") for k in range(4)])
    sim.reset(speeds=10.0)
    assert calls == {"trail": 2, "peak": 2}     # front and rear loads; one tyre, 16 wheels
    Simulation(car).reset(speeds=5.0)
    assert calls == {"trail": 2, "peak": 2}
    assert derive(car.params, car.tyre) is derive(car.params, car.tyre)
