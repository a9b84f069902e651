"""Planar four-wheel model (vehicle.analytic.planar): ISO signs, exact mirror symmetry, load
transfer laws, the algebraic loop, anti-roll bar effect, vectorised runs, both backends, the
free-speed mode, and a printed speed measurement.

Signs: vehicle.conventions (ISO 8855: y left, steer and yaw rate positive left).
"""
from __future__ import annotations

import numpy as np
import pytest

from vehicle.analytic import PlanarModel, simulate_cases
from vehicle.conventions import CORNERS, GRAVITY
from vehicle.params import load_preset
from vehicle.tyres.fiala import LinearTyre

from tyre_doubles import NumpyLinear


@pytest.fixture(scope="module")
def sedan():
    return load_preset("sedan")


@pytest.fixture(scope="module")
def model(sedan):
    return PlanarModel(sedan)   # Fiala tyre of the preset, roll-stiffness load transfer


def lane_change(t):
    """A 1 Hz single sine of road-wheel steer from t = 0.5 s (left first)."""
    t = np.asarray(t, dtype=float)
    on = (t >= 0.5) & (t < 1.5)
    return np.where(on, 0.03 * np.sin(2 * np.pi * (t - 0.5)), 0.0)


def test_left_steer_gives_positive_yaw_rate_and_ay(model):
    res = model.simulate(3.0, 1e-3, steer=0.02, speed=20.0, output_every=10)
    c = res.case(0)
    assert c["yaw_rate"][-1] > 0 and c["ay"][-1] > 0
    assert c["y"][-1] > 0 and c["yaw"][-1] > 0
    # ay = V r at steady state (6.38 with vy' = 0)
    assert c["ay"][-1] == pytest.approx(c["vx"][-1] * c["yaw_rate"][-1], rel=1e-6)
    # all tyres push left; the fronts run with negative (ISO) slip angle; the outer (right)
    # wheels carry more load
    for corner in CORNERS:
        assert c[f"fy_{corner}"][-1] > 0 and c[f"alpha_{corner}"][-1] < 0
    assert c["fz_fr"][-1] > c["fz_fl"][-1] and c["fz_rr"][-1] > c["fz_rl"][-1]
    # Ackermann: the inner (left) front wheel steers more
    assert c["steer_fl"][-1] > c["steer"][-1] > c["steer_fr"][-1] > 0


ODD = ("y", "yaw", "vy", "ay", "yaw_rate", "side_slip", "steer")
EVEN = ("x", "vx", "ax", "speed", "fx_required", "loop_evaluations", "loop_residual")
ODD_CORNER = ("steer", "alpha", "fy", "mz")
EVEN_CORNER = ("fz", "fx", "kappa", "omega", "drive_torque", "brake_torque")
MIRROR = {"fl": "fr", "fr": "fl", "rl": "rr", "rr": "rl"}


@pytest.mark.parametrize("mode", ["prescribed", "free"])
def test_mirrored_steer_gives_exactly_mirrored_outputs(model, mode):
    kw = dict(speed=22.0) if mode == "prescribed" else dict(v0=22.0, drive=300.0)
    a = model.simulate(2.5, 1e-3, steer=lane_change, mode=mode, **kw)
    b = model.simulate(2.5, 1e-3, steer=lambda t: -lane_change(t), mode=mode, **kw)
    assert np.max(np.abs(a["yaw_rate"])) > 0.1
    for name in ODD:
        assert np.array_equal(a[name], -b[name]), name
    for name in EVEN:
        assert np.array_equal(a[name], b[name]), name
    for q in ODD_CORNER:
        for c in CORNERS:
            assert np.array_equal(a[f"{q}_{c}"], -b[f"{q}_{MIRROR[c]}"]), (q, c)
    for q in EVEN_CORNER:
        for c in CORNERS:
            assert np.array_equal(a[f"{q}_{c}"], b[f"{q}_{MIRROR[c]}"]), (q, c)


@pytest.mark.parametrize("law", ["geometric", "roll_stiffness"])
def test_load_transfer_laws_conserve_load_and_moment(sedan, law):
    mdl = PlanarModel(sedan, load_transfer=law)
    d = mdl.derived
    m, h = d.total_mass, d.cg_height
    ax = np.array([-3.0, 0.0, 2.0, 1.0])
    ay = np.array([4.0, -5.0, 0.0, 6.0])
    fz = mdl.wheel_loads(ax, ay)
    assert np.all(fz > 0)
    np.testing.assert_allclose(fz.sum(axis=-1), m * GRAVITY, rtol=1e-13)
    # overturning moment about x: (right - left) t / 2 summed = m ay h for both laws
    tf, tr = sedan.front.track, sedan.rear.track
    mx = (fz[:, 1] - fz[:, 0]) * tf / 2 + (fz[:, 3] - fz[:, 2]) * tr / 2
    np.testing.assert_allclose(mx, m * ay * h, rtol=1e-12, atol=1e-9)
    # pitch: rear gains m ax h / L
    L = sedan.wheelbase
    rear = fz[:, 2] + fz[:, 3] - 2 * d.rear.static_corner_load
    np.testing.assert_allclose(rear, m * ax * h / L, rtol=1e-12, atol=1e-9)
    # the front share of the lateral transfer
    front_share = (fz[0, 1] - fz[0, 0]) * tf / 2 / (m * ay[0] * h)
    if law == "geometric":
        assert front_share == pytest.approx(d.cg_to_rear_axle / L, rel=1e-12)
    else:
        ms, hs = sedan.sprung_mass, sedan.cg_height
        uf = 2 * sedan.front.unsprung_mass * d.front.wheel_centre_height
        expect = (d.roll_stiffness_front_fraction * ms * hs + uf) / (m * h)
        assert front_share == pytest.approx(expect, rel=1e-12)
    # and in a run (lane change, no wheel lifts): total load equals the weight throughout
    res = mdl.simulate(2.0, 1e-3, steer=lane_change, speed=25.0, output_every=5)
    total = sum(res[f"fz_{c}"][0] for c in CORNERS)
    np.testing.assert_allclose(total, m * GRAVITY, rtol=1e-12)


def test_algebraic_loop_is_solved(model):
    res = model.simulate(2.5, 1e-3, steer=lane_change, mode="free", v0=25.0, brake=800.0,
                         tol=1e-9)
    meta = res.meta
    assert meta["loop_residual_max"] <= 1e-9
    assert meta["loop_evaluations_max"] < 8
    assert 1.0 <= meta["loop_evaluations_mean"] <= 4.0
    c = res.case(0)
    # the recorded accelerations are the recorded forces over the mass (6.28-6.38) ...
    m = model.mass
    fx_b = sum(c[f"fx_{k}"] * np.cos(c[f"steer_{k}"]) - c[f"fy_{k}"] * np.sin(c[f"steer_{k}"])
               for k in CORNERS)
    fy_b = sum(c[f"fx_{k}"] * np.sin(c[f"steer_{k}"]) + c[f"fy_{k}"] * np.cos(c[f"steer_{k}"])
               for k in CORNERS)
    np.testing.assert_allclose(fx_b / m, c["ax"], atol=1e-9)
    np.testing.assert_allclose(fy_b / m, c["ay"], atol=1e-9)
    # ... and the recorded loads are the load-transfer law at those accelerations
    fz = model.wheel_loads(c["ax"], c["ay"])
    for i, k in enumerate(CORNERS):
        np.testing.assert_allclose(c[f"fz_{k}"], fz[:, i], atol=1e-9 * 400)
    assert np.min(c["ax"]) < -0.5   # the brakes did act


def test_stiffer_front_bar_increases_understeer(sedan):
    stiff = sedan.with_overrides({"suspension.front.anti_roll_bar_rate": 30000.0})
    base_m, stiff_m = PlanarModel(sedan), PlanarModel(stiff)
    assert stiff_m.derived.roll_stiffness_front_fraction > \
        base_m.derived.roll_stiffness_front_fraction
    V, delta = 20.0, 0.034
    res = simulate_cases([base_m, stiff_m], 4.0, 1e-3, steer=delta, speed=V,
                         output_every=100)
    ay = res["ay"][:, -1]
    assert np.all((ay > 3.5) & (ay < 4.5)), ay
    gain = res["yaw_rate"][:, -1] / delta
    assert gain[1] < gain[0] * (1 - 1e-3)
    # with the geometric law the bar cannot matter
    g = simulate_cases([PlanarModel(sedan, load_transfer="geometric"),
                        PlanarModel(stiff, load_transfer="geometric")], 4.0, 1e-3,
                       steer=delta, speed=V, output_every=100)
    assert g["yaw_rate"][0, -1] == g["yaw_rate"][1, -1]


def test_vectorised_run_equals_single_runs(model):
    steers = [lane_change, 0.01, lambda t: -0.5 * lane_change(t), 0.0]
    speeds = [20.0, 25.0, lambda t: 15.0 + 2.0 * t, 30.0]
    mus = [1.0, 0.6, 0.8, 1.0]
    many = model.simulate(2.0, 1e-3, steer=steers, speed=speeds, mu=mus)
    assert many.n_cases == 4
    for i in range(4):
        one = model.simulate(2.0, 1e-3, steer=steers[i], speed=speeds[i], mu=mus[i])
        for name, v in one.case(0).items():
            assert np.array_equal(v, many.case(i)[name]), (i, name)


def _linear_tyres(params):
    """The preset's linear tyre twice: the shipped (compiled) one and the plain-NumPy one."""
    f = params.raw["tyre"]["fiala"]
    lin = LinearTyre(unloaded_radius=f["unloaded_radius"], width=f["width"],
                     vertical_stiffness=f["vertical_stiffness"],
                     vertical_damping=f["vertical_damping"], cslip=f["cslip"],
                     calpha=f["calpha"])
    return lin, NumpyLinear(f["calpha"], f["cslip"], f["unloaded_radius"],
                            f["vertical_stiffness"])


def test_numpy_path_matches_compiled_and_is_vectorised(sedan):
    lin, py = _linear_tyres(sedan)
    comp, nump = PlanarModel(sedan, lin), PlanarModel(sedan, py)
    kw = dict(steer=[lane_change, 0.01], mode="free", v0=[20.0, 25.0], drive=[200.0, 0.0])
    a = comp.simulate(1.0, 2e-3, **kw)
    b = nump.simulate(1.0, 2e-3, **kw)
    assert a.meta["backend"] == "compiled" and b.meta["backend"] == "numpy"
    for name in ("vx", "vy", "yaw_rate", "ay", "x", "y", "fz_fl", "fy_rr", "omega_rl"):
        np.testing.assert_allclose(b[name], a[name], rtol=1e-9, atol=1e-9, err_msg=name)
    one = nump.simulate(1.0, 2e-3, steer=0.01, mode="free", v0=25.0, drive=0.0)
    for name, v in one.case(0).items():
        assert np.array_equal(v, b.case(1)[name]), name
    # the shipped tyre forced through tyre.forces (NumPy path) gives the compiled numbers
    c = comp.simulate(0.2, 2e-3, backend="numpy", **kw)
    d = comp.simulate(0.2, 2e-3, **kw)
    np.testing.assert_allclose(c["yaw_rate"], d["yaw_rate"], rtol=1e-10, atol=1e-12)


def test_free_mode_drive_brake_and_agreement_with_prescribed(model):
    acc = model.simulate(2.0, 1e-3, mode="free", v0=15.0, drive=1500.0, output_every=10)
    c = acc.case(0)
    assert c["vx"][-1] > 15.0 + 1.0 and np.all(c["kappa_rl"][10:] > 0)
    assert np.all(c["drive_torque_fl"] == 0.0) and c["drive_torque_rl"][-1] == 750.0  # rwd
    brk = model.simulate(2.0, 1e-3, mode="free", v0=20.0, brake=2000.0, output_every=10)
    c = brk.case(0)
    assert c["vx"][-1] < 20.0 - 1.0 and np.all(c["kappa_fl"][10:] < 0)
    assert c["fz_fl"][-1] > c["fz_rl"][-1]   # load moves forward under braking
    assert c["brake_torque_fl"][-1] == pytest.approx(2000.0 * 0.66 / 2)
    # coasting in a turn vs the prescribed mode on the same speed trace: equal without
    # rolling resistance; with it the outer wheels' larger drag (Cr Fz) yaws the car out
    # of the turn by ~1 %, which the prescribed mode's implied force at the CG cannot do
    free = model.simulate(3.0, 1e-3, mode="free", v0=20.0, steer=0.015)
    pres = model.simulate(3.0, 1e-3, speed=free["vx"][0], steer=0.015)
    assert 0.97 < free["yaw_rate"][0, -1] / pres["yaw_rate"][0, -1] < 1.0
    no_rr = PlanarModel(load_preset("sedan", {"tyre.fiala.rolling_resistance": 0.0}))
    free = no_rr.simulate(3.0, 1e-3, mode="free", v0=20.0, steer=0.015)
    pres = no_rr.simulate(3.0, 1e-3, speed=free["vx"][0], steer=0.015)
    assert free["yaw_rate"][0, -1] == pytest.approx(pres["yaw_rate"][0, -1], rel=1e-4)


def test_prescribed_distributed_force(model, sedan):
    speed = lambda t: 15.0 + 1.5 * t
    res = model.simulate(2.0, 1e-3, steer=0.01, speed=speed, fx_mode="distributed")
    c = res.case(0)
    np.testing.assert_allclose(c["vx"], speed(res.time), rtol=1e-12)
    # sum of body-x forces = m ax, carried by the driven (rear) wheels
    fx_b = sum(c[f"fx_{k}"] * np.cos(c[f"steer_{k}"]) - c[f"fy_{k}"] * np.sin(c[f"steer_{k}"])
               for k in CORNERS)
    np.testing.assert_allclose(fx_b, model.mass * c["ax"], rtol=1e-9, atol=1e-6)
    assert np.all(c["fx_fl"] == 0.0) and np.all(c["fx_rl"] > 0)
    np.testing.assert_allclose(c["ax"][5:], 1.5 - c["vy"][5:] * c["yaw_rate"][5:], rtol=1e-6)
    # the implied mode yields the same required force without the wheel forces
    imp = model.simulate(2.0, 1e-3, steer=0.01, speed=speed)
    assert imp["fx_required"][0, -1] == pytest.approx(res["fx_required"][0, -1], rel=2e-2)


def test_long_vectorised_run_keeps_the_loop_converged(model):
    """10 s at 1 ms, one case and 20 at once (speed: bench/bench_planar.py): every stage's
    algebraic loop ends within the tolerance, in a few evaluations on average."""
    one = model.simulate(10.0, 1e-3, steer=lane_change, speed=25.0)
    many = model.simulate(10.0, 1e-3, steer=lane_change, speed=25.0, n_cases=20,
                          output_every=10)
    for res in (one, many):
        assert res.meta["loop_residual_max"] <= 1e-9
        assert 1.0 <= res.meta["loop_evaluations_mean"] <= 2.0
    np.testing.assert_array_equal(many["yaw_rate"][7], one["yaw_rate"][0, ::10])


def test_magic_formula_tyre_runs_compiled_and_matches_tyre_forces():
    mdl = PlanarModel(load_preset("sedan", {"tyre.model": "magic_formula"}))
    res = mdl.simulate(2.0, 1e-3, steer=0.02, speed=20.0, output_every=100)
    assert res.meta["backend"] == "compiled"
    assert res["yaw_rate"][0, -1] > 0 and res["ay"][0, -1] > 0
    a = mdl.simulate(0.04, 1e-3, steer=lane_change, speed=20.0, backend="numpy")
    b = mdl.simulate(0.04, 1e-3, steer=lane_change, speed=20.0)
    np.testing.assert_allclose(a["fy_fl"], b["fy_fl"], rtol=1e-10, atol=1e-9)


def test_compliance_steer_closed_form_and_backends(sedan):
    """Compliance steer (k_fy, k_mz per axle): at a steady state every wheel's recorded angle
    is its kinematic one plus k_fy Fy + k_mz Mz (1e-9 rad), the understeer gradient grows by
    the closed form -k_fy (Fy_fl + Fy_fr) / (2 ay) (the mean front steer change per ay;
    3 %: the two front wheels' unequal angles), and the NumPy backend (a user's Python
    tyre) reproduces the compiled one (1e-9)."""
    p = load_preset("sedan", {"steering.ackermann": 0.0})
    k_fy = -2.0e-6                                   # rad/N, toe-out under cornering force
    comp = ((k_fy, 0.0), (0.0, 0.0))
    rigid, soft = PlanarModel(p), PlanarModel(p, compliance_steer=comp)
    v, delta = 20.0, 0.01
    r0 = rigid.simulate(6.0, 1e-3, steer=delta, speed=v, output_every=50).case(0)
    r1 = soft.simulate(6.0, 1e-3, steer=delta, speed=v, output_every=50).case(0)
    for w in ("fl", "fr"):
        assert r1[f"steer_{w}"][-1] == pytest.approx(delta + k_fy * r1[f"fy_{w}"][-1], abs=1e-9)
    assert r1["steer_rl"][-1] == pytest.approx(0.0, abs=1e-12)
    L = p.wheelbase

    def gradient(r):
        return (delta - L * r["yaw_rate"][-1] / v) / r["ay"][-1]

    expected = -k_fy * (r1["fy_fl"][-1] + r1["fy_fr"][-1]) / (2 * r1["ay"][-1])
    assert gradient(r1) - gradient(r0) == pytest.approx(expected, rel=0.03)
    assert expected > 2e-4                            # a visible effect (> 0.1 deg/g)
    # both backends, with compliance on both axles and an aligning-moment term
    lin, py = _linear_tyres(sedan)
    both = ((k_fy, 1e-5), (-5e-7, 1e-5))
    kw = dict(steer=[lane_change, 0.01], mode="free", v0=[20.0, 25.0], drive=[200.0, 0.0])
    a = PlanarModel(sedan, lin, compliance_steer=both).simulate(1.0, 2e-3, **kw)
    b = PlanarModel(sedan, py, compliance_steer=both).simulate(1.0, 2e-3, **kw)
    assert b.meta["backend"] == "numpy"
    for name in ("yaw_rate", "ay", "steer_fl", "steer_rr", "fy_rl"):
        np.testing.assert_allclose(b[name], a[name], rtol=1e-9, atol=1e-9, err_msg=name)
    assert np.max(np.abs(a["steer_rr"])) > 1e-4        # the rear steered by compliance
