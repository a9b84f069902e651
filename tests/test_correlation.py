"""The Simulink-vs-ADAMS cross-check: the planar four-wheel model against the MuJoCo car.

Independent references: closed forms for the metrics; the planar model (its own equations,
tested in test_planar.py) and the linear bicycle model (closed forms) for the MuJoCo car.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from vehicle.analytic.bicycle import BicycleModel
from vehicle.analytic.planar import PlanarModel, simulate_cases
from vehicle.correlation import PEAK_TIME_TARGET, TARGETS, compare_channel, cross_check
from vehicle.drivers import Constant, Driver, SpeedPI, Steering, Step
from vehicle.simulate import Simulation, make_car

# ------------------------------------------------------------------ metrics on known signals


def test_metrics_on_synthetic_signals():
    t = np.linspace(0, 6 * np.pi, 6001)  # three whole periods
    ref = np.sin(t)
    # a 10 % larger copy: NRMSE = RMS(0.1 sin) / 1 = 0.1 / sqrt(2)
    m = compare_channel("x", t, ref, t, 1.1 * ref)
    t = np.linspace(0, 10, 2001)
    assert m.nrmse == pytest.approx(0.1 / np.sqrt(2), rel=1e-3)
    assert m.peak_test == pytest.approx(1.1, rel=1e-4) and m.r == pytest.approx(1.0)
    # a 40 ms delay: peak time difference +40 ms (grid 5 ms), r = cos(0.04)
    m = compare_channel("x", t, np.exp(-(t - 3) ** 2), t, np.exp(-(t - 3.04) ** 2))
    assert m.peak_time_diff == pytest.approx(0.04, abs=0.0051)
    # negative main excursion: peaks taken on the negative side
    m = compare_channel("x", t, -np.exp(-(t - 3) ** 2), t, -0.5 * np.exp(-(t - 3) ** 2))
    assert m.peak_ref == pytest.approx(-1.0, rel=1e-6) and m.peak_test == pytest.approx(-0.5)


# ---------------------------------------------------------------------- the seed lane change


@pytest.fixture(scope="module")
def lane_change(tmp_path_factory):
    out = tmp_path_factory.mktemp("corr")
    return cross_check("lane_change_seed_80kmh", out), out


def test_lane_change_meets_targets(lane_change):
    """Issue targets on the checked configuration ("dynamic": roll degree of freedom, tyres
    in series, tyre relaxation): NRMSE yaw rate and ay <= 5 %, side-slip <= 10 %, peak time
    difference <= 30 ms; the manoeuvre peaks at 3-4 m/s^2. The planar model is driven by the
    wheels' actual angle, not the command."""
    report, out = lane_change
    assert 3.0 <= report["peak_ay_mujoco"] <= 4.0
    assert report["configuration"] == "dynamic"
    assert "command" not in report["steer_input"]
    dyn = report["configurations"]["dynamic"]
    for ch, target in TARGETS.items():
        assert dyn[ch]["nrmse"] <= target, (ch, dyn[ch])
    for ch in ("ay", "yaw_rate"):
        assert abs(dyn[ch]["peak_time_diff"]) <= PEAK_TIME_TARGET, (ch, dyn[ch])
        assert dyn[ch]["r"] > 0.99
    # the seed model and the quasi-static roll-stiffness law are reported alongside; in this
    # moderate manoeuvre they agree with each other to within a percent
    seed, rs = report["configurations"]["seed"], report["configurations"]["roll_stiffness"]
    for ch in ("ay", "yaw_rate"):
        assert abs(seed[ch]["nrmse"] - rs[ch]["nrmse"]) < 0.01
    assert report["options"]["seed"]["load_transfer"] == "geometric"
    assert report["options"]["dynamic"]["roll_dof"] is True
    # with the roll degree of freedom the CG's own side-slip (which swings as the body rolls)
    # is reproduced too; the roll-free models cannot
    assert dyn["side_slip_at_cg"]["nrmse"] < 0.05 < seed["side_slip_at_cg"]["nrmse"]
    on_disk = json.loads((out / "correlation.json").read_text())
    assert on_disk["meets_targets"] is True and on_disk["configuration"] == "dynamic"
    assert "configuration `dynamic`" in (out / "correlation.md").read_text()
    for f in ("correlation.md", "fig_6_63_overlay.png", "mujoco/channels.csv"):
        assert (out / f).stat().st_size > 500


@pytest.mark.slow
def test_lane_change_with_steady_state_slips_also_meets_targets():
    """The MuJoCo car with steady-state slips (no relaxation, no carcass): the "dynamic"
    configuration follows the car's tyre.transient (no relaxation either) and meets the
    same targets."""
    report = cross_check("lane_change_seed_80kmh", None, overrides={"tyre.transient": False})
    assert report["options"]["dynamic"]["relaxation"] is False
    dyn = report["configurations"]["dynamic"]
    for ch, target in TARGETS.items():
        assert dyn[ch]["nrmse"] <= target, (ch, dyn[ch])
    for ch in ("ay", "yaw_rate"):
        assert abs(dyn[ch]["peak_time_diff"]) <= PEAK_TIME_TARGET, (ch, dyn[ch])


# ------------------------------------------------- beyond the linear range: 60-120 km/h

# one 0.5 Hz sine of road-wheel steer (the seed lane change) at three speeds, amplitudes
# [rad] for a peak ay of about 3.3 and 5 m/s^2 (measured on the MuJoCo car)
SINES = [(60, 0.040, (3.0, 3.7)), (60, 0.068, (4.7, 5.3)),
         (100, 0.020, (3.0, 3.7)), (100, 0.0345, (4.7, 5.3)),
         (120, 0.017, (3.0, 3.7)), (120, 0.0285, (4.7, 5.3))]


@pytest.mark.slow
@pytest.mark.parametrize("kmh, amplitude, band", SINES,
                         ids=[f"{k}kmh_{a}rad" for k, a, _ in SINES])
def test_sine_steer_beyond_the_linear_range(kmh, amplitude, band):
    """Issue 13 point 6: NRMSE of ay and yaw rate <= 5 %, side-slip <= 10 % and the ay and
    yaw-rate peak-time differences <= 30 ms at 60, 100 and 120 km/h up to a peak ay of
    5 m/s^2, for the "dynamic" configuration (measured: <= 1.6 %, <= 10 ms). The seed model
    (no roll, quasi-static geometric transfer) is reported too; at 5 m/s^2 the dynamic
    configuration's ay and yaw-rate errors are below the seed's."""
    changes = {"initial.speed_kmh": kmh, "driver.speed_kmh": kmh,
               "driver.steer.amplitude": amplitude}
    report = cross_check("lane_change_seed_80kmh", None, changes=changes)
    assert band[0] <= report["peak_ay_mujoco"] <= band[1]
    dyn = report["configurations"]["dynamic"]
    for ch, target in TARGETS.items():
        assert dyn[ch]["nrmse"] <= target, (ch, dyn[ch])
    for ch in ("ay", "yaw_rate"):
        assert abs(dyn[ch]["peak_time_diff"]) <= PEAK_TIME_TARGET, (ch, dyn[ch])
    assert report["meets_targets"] is True
    if band[0] > 4.0:
        seed = report["configurations"]["seed"]
        for ch in ("ay", "yaw_rate"):
            assert dyn[ch]["nrmse"] < seed[ch]["nrmse"], ch


# ------------------------------------------------------------- linear range vs the bicycle


@pytest.fixture(scope="module")
def sedan_sim():
    car = make_car("sedan", overrides={"tyre.transient": False})
    return Simulation(car), BicycleModel.from_params(car.params, car.tyre)


def _steady(sim, speed, delta, duration=5.0):
    sim.reset(speeds=speed)
    r = sim.run(duration, Driver(Steering(Step(delta, 0.2, rate=0.1)), SpeedPI(Constant(speed))))
    sel = slice(-200, None)  # last second, steady
    return r["yaw_rate"][sel].mean(), r["ay"][sel].mean(), r["vx"][sel].mean()


@pytest.mark.slow
def test_yaw_rate_gain_matches_bicycle_at_low_ay(sedan_sim):
    """At ay <= 1 m/s^2 the steady yaw-rate gain is within 3 % of the bicycle model's
    (axle cornering stiffness and pneumatic trail from the tyre at the static loads)."""
    sim, bm = sedan_sim
    for speed, delta in ((10.0, 0.01), (20.0, 0.004), (25.0, 0.003)):
        r, ay, vx = _steady(sim, speed, delta)
        assert ay <= 1.0
        assert r / delta == pytest.approx(float(bm.yaw_rate_gain(vx)), rel=0.03), (speed, ay)


@pytest.mark.slow
def test_understeer_gradient_matches_bicycle(sedan_sim):
    """K from MuJoCo steady states (delta = L/R + K ay, i.e. the constant-radius gradient
    d delta / d ay evaluated on each steady state) within 10 % of the bicycle estimate."""
    sim, bm = sedan_sim
    L = sim.cars[0].params.wheelbase
    ks = []
    for speed, delta in ((15.0, 0.006), (20.0, 0.004), (20.0, 0.008)):
        r, ay, vx = _steady(sim, speed, delta)
        ks.append((delta - L * r / vx) / ay)
    assert np.mean(ks) == pytest.approx(bm.understeer_gradient, rel=0.10)
    assert bm.understeer_gradient > 0


@pytest.mark.slow
def test_stiffer_front_bar_adds_understeer_in_both_models():
    """Front bar 15 -> 40 kN/m at ay ~ 4 m/s^2: the yaw gain falls in MuJoCo and in the
    planar model (roll-stiffness law), both by a similar amount (Fiala's load sensitivity
    near the limit is what turns load transfer into understeer)."""
    speed, delta = 20.0, 0.034
    gains = {}
    for bar in (15000.0, 40000.0):
        car = make_car("sedan", overrides={"suspension.front.anti_roll_bar_rate": bar,
                                           "tyre.transient": False})
        r, ay, vx = _steady(Simulation(car), speed, delta)
        model = PlanarModel(car.params, car.tyre, load_transfer="roll_stiffness")
        res = simulate_cases(model, 5.0, 1e-3, steer=lambda t: np.minimum(
            np.maximum(t - 0.2, 0) * 0.1, delta), speed=speed, output_every=5)
        gains[bar] = (r / delta, res["yaw_rate"][0, -1] / delta, ay)
    (mj_soft, pl_soft, ay_soft), (mj_stiff, pl_stiff, _) = gains[15000.0], gains[40000.0]
    assert 3.0 < ay_soft < 5.0
    assert mj_stiff < mj_soft * 0.995
    assert pl_stiff < pl_soft * 0.995
    # the two models see the same trend to within a factor two
    drop_mj, drop_pl = 1 - mj_stiff / mj_soft, 1 - pl_stiff / pl_soft
    assert 0.5 < drop_mj / drop_pl < 2.0


@pytest.mark.slow
def test_understeer_gradient_constant_radius_run_matches_bicycle():
    """The ISO 4138 constant-radius run (100 m, speed raised slowly): the understeer gradient
    fitted over the linear range 0.3-1.2 m/s^2 is within 10 % of the bicycle estimate
    (cornering stiffness and pneumatic trail at the static loads). Above that range the
    Fiala tyre's curvature already adds understeer (1.3 deg/g over 1-4 m/s^2)."""
    from vehicle.manoeuvres import iso4138
    from vehicle.scenario import load_scenario

    sc = load_scenario("iso4138_r100_left")
    r = sc.run()
    k = iso4138.evaluate(r, sc, ay_min=0.3, ay_max=1.2)["understeer_gradient"]
    car = make_car("sedan")
    bm = BicycleModel.from_params(car.params, car.tyre)
    assert k == pytest.approx(bm.understeer_gradient, rel=0.10)
