"""The standard manoeuvres on the sedan: their metrics against closed forms and against the
ranges usual for passenger cars.

Independent values:
* linear single-track model (vehicle.derived): understeer gradient
  K = (m / L)(b / C_f - a / C_r) and side-slip gradient -m a / (L C_r), which the ISO 4138
  run must reproduce with the linear tyre (no load sensitivity, no saturation);
* braking: v0^2 / (2 mu g) with mu the tyre's peak friction (Tyre.peak_friction) when the
  brake balance lets both axles reach it; the brake-balance closed form of
  vehicle.manoeuvres.braking otherwise;
* usual passenger-car ranges (ours, from published test data of saloons): understeer
  gradient 0.5 to 4 deg/g; ISO 7401 at 80 km/h and 4 m/s^2: yaw-rate response time 0.1 to
  0.4 s, lateral-acceleration response time 0.15 to 0.6 s, yaw-rate peak response time 0.2
  to 0.8 s, yaw-rate overshoot below 40 %; roll gradient 2 to 8 deg/g.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from vehicle.conventions import GRAVITY
from vehicle.manoeuvres import braking, deg_per_g, fmvss126, iso3888, iso4138, iso7401
from vehicle.scenario import load_scenario


def _linear_tyre_overrides():
    from vehicle.params import load_preset

    fiala = load_preset("sedan").raw["tyre"]["fiala"]
    ov = {f"tyre.linear.{k}": v for k, v in fiala.items() if k not in ("umin", "umax")}
    ov["tyre.model"] = "linear"
    return ov


# ------------------------------------------------------------------------------ ISO 4138 --
@pytest.fixture(scope="module")
def iso4138_left40():
    sc = load_scenario("iso4138_r40_left").with_changes(duration=50.0)  # up to ~5.3 m/s^2
    r = sc.run()
    return r, iso4138.evaluate(r, scenario=sc)


def test_iso4138_sedan_understeer_in_the_usual_range(iso4138_left40):
    r, out = iso4138_left40
    assert r.meta["mujoco_warnings"] == {}
    u = out["understeer_gradient_deg_per_g"]
    assert 0.5 < u < 4.0, out                      # a saloon understeers moderately
    assert out["understeer_fit_r2"] > 0.95
    assert out["radius_m"] == pytest.approx(40.0, rel=0.01)
    assert 2.0 < out["roll_gradient_deg_per_g"] < 8.0
    assert out["side_slip_gradient_deg_per_g"] < 0  # the nose turns in as a_y rises
    # the understeer grows towards the limit (the Fiala tyre's load sensitivity)
    assert out["understeer_gradient_at_4_deg_per_g"] > out["understeer_gradient_at_2_deg_per_g"]


def test_iso4138_with_the_linear_tyre_matches_the_single_track_model():
    from vehicle.derived import derive

    ov = _linear_tyre_overrides()
    sc = load_scenario("iso4138_r40_left").with_changes(duration=45.0)
    r = sc.run(ov)
    out = iso4138.evaluate(r, scenario=sc)
    d = derive(sc.vehicle(ov))
    # 15 % (measured +8 %): the MuJoCo car differs from the single-track model by its roll,
    # the wheels tilting with the body, the Ackermann geometry and the load transfer (no
    # effect on a linear tyre)
    assert out["understeer_gradient"] == pytest.approx(d.understeer_gradient, rel=0.15)
    slip = -d.total_mass * d.cg_to_front_axle / (sc.vehicle(ov).wheelbase
                                                 * d.cornering_stiffness_rear)
    assert out["side_slip_gradient"] == pytest.approx(slip, rel=0.10)


@pytest.mark.slow
def test_iso4138_both_directions_and_radii():
    res = {R: iso4138.run(R) for R in (40, 100)}
    for R, both in res.items():
        left, right = both["left"], both["right"]
        for key in ("understeer_gradient", "roll_gradient", "side_slip_gradient"):
            # a symmetric car: mirror-image runs (2 %: the speed controller and the path
            # follower see the same, mirrored, state)
            assert left[key] == pytest.approx(right[key], rel=0.02), (R, key)
        assert 0.5 < both["mean"]["understeer_gradient_deg_per_g"] < 4.0
        # the quasi-steady limit on the circle (path held within 0.5 m), below the tyres'
        # 0.98 mu: the inner front tyre, unloaded by the load transfer, saturates from
        # 0.6 g on and the outer one would need ~0.3 rad (the Fiala's cornering stiffness
        # does not grow with load), so the path follower loses the 100 m circle at 0.79 g
        # (0.91 g on the 40 m one); with damping beyond friction it held 0.85 g
        assert left["max_ay_g"] > 0.75
    # a constant understeer gradient does not depend on the radius (linear range, 30 %)
    assert res[100]["mean"]["understeer_gradient"] == pytest.approx(
        res[40]["mean"]["understeer_gradient"], rel=0.3)


# ------------------------------------------------------------------------------ ISO 7401 --
def test_iso7401_step_steer_response_times_in_the_usual_range():
    sc = load_scenario("iso7401_step_steer_80kmh")
    out = iso7401.evaluate(sc.run(), scenario=sc)
    assert out["lateral_acceleration_steady"] == pytest.approx(4.0, rel=0.1)  # the target
    assert 200 <= out["peak_steering_wheel_rate_deg_per_s"] <= 500          # ISO 7401
    assert 0.10 < out["yaw_rate_response_time_s"] < 0.40
    assert 0.15 < out["lateral_acceleration_response_time_s"] < 0.60
    assert out["lateral_acceleration_response_time_s"] > out["yaw_rate_response_time_s"]
    assert 0.2 < out["yaw_rate_peak_response_time_s"] < 0.8
    assert 0.0 <= out["yaw_rate_overshoot"] < 0.4
    assert out["speed_kmh"] == pytest.approx(80.0, abs=1.0)


# ----------------------------------------------------------------------------- FMVSS 126 --
@pytest.fixture(scope="module")
def sis():
    sc = load_scenario("fmvss126_sis_80kmh")
    return sc, fmvss126.evaluate_sis(sc.run(), scenario=sc)


def test_fmvss_a_exceeds_the_steady_angle_by_the_ramp_lag(sis):
    """A from the slowly increasing steer is the angle of 0.3 g *during the ramp*; the
    lateral acceleration lags the steer by about its time constant T, so A exceeds the
    steady-state angle for 0.3 g by about 13.5 deg/s x T. Held at A, the steady turn gives
    a little more than 0.3 g; the lag found is of the order of the step-steer time
    constant (ISO 7401 lateral acceleration response time / ln 10 ~ 0.15 s)."""
    sc, out = sis
    A = out["a_exact_deg"]
    assert 10.0 < A < 40.0 and out["fit_r2"] > 0.99 and out["peak_ay_g"] > 0.5
    held = sc.with_changes(duration=5.0, **{"driver.steer": {
        "type": "constant", "value": A, "units": "deg", "at": "steering_wheel"}})
    r = held.run()
    ay_g = np.mean(r["ay"][r.time > 4.0]) / GRAVITY
    assert 0.3 < ay_g < 0.36
    a_steady = A * 0.3 / ay_g          # linear at 0.3 g
    lag = (A - a_steady) / fmvss126.SIS_RATE_DEG_PER_S
    assert 0.05 < lag < 0.35, lag


def test_fmvss_sine_with_dwell_at_5a(sis):
    _, s = sis
    sc = load_scenario("fmvss126_swd_80kmh")
    A = s["a_deg"]
    run = sc.with_changes(**{"driver.steer.amplitude": 5 * A})
    out = fmvss126.evaluate_swd(run.run(), scenario=run, a_deg=A)
    assert out["amplitude_in_a"] == pytest.approx(5.0)
    assert out["cos_s"] == pytest.approx(1.0 + 1 / 0.7 + 0.5, abs=0.006)
    assert out["yaw_rate_ratio_1_00_percent"] <= 35.0
    assert out["yaw_rate_ratio_1_75_percent"] <= 20.0
    assert out["lateral_displacement_m"] >= 1.83
    assert out["passed"] and not out["rolled_over"]


@pytest.mark.slow
def test_fmvss_full_series_both_directions():
    res = fmvss126.run_series()
    a = res["a_deg"]
    assert res["sis"][0]["a_exact_deg"] == pytest.approx(res["sis"][1]["a_exact_deg"], rel=1e-3)
    amps = fmvss126.amplitude_series(a)
    assert len(res["runs"]) == 2 * len(amps)
    for run in res["runs"]:
        assert math.isfinite(run["yaw_rate_ratio_1_00_percent"])
        if run["amplitude_in_a"] <= 6.0 + 1e-6:   # up to 6A the sedan recovers (no ESC:
            assert run["passed"], run              # from 6.5A on it spins)
        # its static stability factor T / 2h = 1.13 exceeds the tyres' peak friction (1.0),
        # so the sedan cannot tip over on a flat road (with damping beyond friction it did,
        # from 7.5A on)
        assert not run["rolled_over"], run
    left = [r for r in res["runs"] if r["direction"] == "left"]
    right = [r for r in res["runs"] if r["direction"] == "right"]
    for lr, rr in zip(left, right):               # mirror images
        assert lr["yaw_rate_ratio_1_00_percent"] == pytest.approx(
            rr["yaw_rate_ratio_1_00_percent"], abs=0.5)


# ------------------------------------------------------------------------------ braking --
def test_braking_with_the_ideal_balance_reaches_the_tyre_friction():
    sc = load_scenario("braking_ideal_split_100kmh")
    out = braking.evaluate(sc.run(), scenario=sc)
    assert out["locked_wheels"] == []
    # within 10 % of v0^2 / (2 mu g) (+ v0 t_b / 2 for the 0.4 s brake build-up)
    assert out["stopping_distance_m"] == pytest.approx(out["closed_form_friction_distance_m"],
                                                       rel=0.10)
    assert out["mfdd"] == pytest.approx(out["demanded_deceleration"], rel=0.03)
    assert out["peak_pitch_deg"] > 0                  # nose down


def test_braking_on_the_own_balance_below_rear_lock():
    sc = load_scenario("braking_threshold_100kmh")
    out = braking.evaluate(sc.run(), scenario=sc)
    assert out["first_axle_to_lock"] == "rear" and out["locked_wheels"] == []
    assert out["stopping_distance_m"] == pytest.approx(
        out["closed_form_adhesion_distance_m"], rel=0.10)
    assert out["mfdd"] == pytest.approx(out["demanded_deceleration"], rel=0.03)
    assert out["stopping_distance_m"] > out["closed_form_friction_distance_m"]


# ------------------------------------------------------------------------------ ISO 3888 --
def test_iso3888_1_passes_at_80kmh():
    sc = load_scenario("iso3888_1_80kmh")
    out = iso3888.evaluate(sc.run(), scenario=sc)
    assert out["passed"], out
    assert out["entry_speed_kmh"] == pytest.approx(80.0, abs=1.0)
    assert out["gates_missed"] == [] and out["n_cones_struck"] == 0


def test_iso3888_2_passes_slowly_and_strikes_cones_fast():
    base = load_scenario("iso3888_2_60kmh")
    slow = iso3888.run_at(base, 50.0)
    assert slow["passed"], slow
    fast = iso3888.run_at(base, 75.0)
    assert not fast["passed"] and fast["n_cones_struck"] > 0
    assert fast["exit_speed_kmh"] < fast["entry_speed_kmh"]   # coasting after the entry


@pytest.mark.slow
def test_iso3888_highest_passing_speeds():
    one = iso3888.highest_passing_speed("iso3888_1_80kmh", start_kmh=60.0)
    two = iso3888.highest_passing_speed("iso3888_2_60kmh", start_kmh=40.0)
    assert 75.0 <= one["highest_passing_kmh"] < 100.0, one
    assert 50.0 <= two["highest_passing_kmh"] < 75.0, two
    assert not one["limited_by_search"] and not two["limited_by_search"]


# -------------------------------------------------------------------------------- humps --
def test_hump_metrics_grow_with_speed_and_see_the_split():
    from vehicle import metrics

    def hump(name):
        sc = load_scenario(name)
        return metrics.for_scenario(sc, sc.run())["hump"]

    slow, fast = hump("hump_flat_top_20kmh"), hump("hump_flat_top_40kmh")
    assert fast["peak_vertical_acceleration"] > slow["peak_vertical_acceleration"]
    # the 1 m ramps are crossed in 0.18 s and 0.09 s, both short against the 0.7 s pitch
    # period: the body takes the same spring and damper impulse (k h t, c h) whatever the
    # speed, so the peak pitch rates agree (10 %; measured 0.1 % apart)
    assert fast["peak_pitch_rate_deg_per_s"] == pytest.approx(
        slow["peak_pitch_rate_deg_per_s"], rel=0.1)
    split = hump("hump_split_30kmh")
    assert split["peak_roll_deg"] > 1.0
    assert slow["peak_roll_deg"] < 1e-6             # both tracks: no roll at all
