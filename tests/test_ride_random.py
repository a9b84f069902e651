"""The MuJoCo car over random roads against the linear ride model (vehicle.studies.
ride_study, vehicle.analytic.ride): frequency responses measured by H1 with their
coherence, and comfort and road-holding r.m.s. against the model's closed form.

Targets (issue 19): |H| within 5 % and phase within 5 deg from 0.5 to 20 Hz wherever the
coherence exceeds 0.95, outside the wheelbase filter's notches (ride_study.notch_lines),
whose errors are bounded and reported separately; the closed-form r.m.s. within 5 % of
MuJoCo's time averages in the linear range (class B, no wheel lift).

Found and stated (not loosened): the plain 7-DOF model misses pitch by far (the tyres'
normal forces tilt with the road and the longitudinal slips respond: the ``longitudinal``
option). Over anti-phase and one-track roads below about 6.5 Hz roll couples with sway and
yaw through the tyres' lateral forces; there MuJoCo's roll was 10 % and its rear tyre load
and travel 21-25 % below the model (most of it at any amplitude) until the model had (each
found by a MuJoCo run against the model with and without it; vehicle.analytic.ride's
docstring gives the figures): the crossfall's tilted normal at the contact point (it had
been put through the wheel centre), the wheels' spin gyroscope (spin inertia cut 1.7 -> 0.2 kg m^2: MuJoCo's
yaw +25 %, the model's +26 %), the aligning moments (a linear tyre with and without its
trail: rear load +13 % in MuJoCo, +14 % in the model), the sampled driver (its course
term one sample old too) and the steer servo's lag (MuJoCo's steer lags its command by
9 ms) and the lateral tyre at the road's slip level (MuJoCo's FRF moves with the amplitude
as the statistically linearised model does). Also checked: the cornering stiffness
doubled (MuJoCo's rear load +250 % at 1.75 Hz, the model's +262 %), 40 and 90 km/h, the
van and the Magic Formula tyre (ride_study's docstring: within 4.4-5.2 %). Above 6.5 Hz
MuJoCo's 1 ms implicitfast step is the difference (the suspension dampers' c h / 2 of
inertia, the recorded velocity half a step behind: RideModel's integrator_step). test_each_lateral_term_is_needed drops each in turn from the model against the same
measurement: each alone breaks the target. The steer servo yields under the front aligning
moments and the spin gyroscope's roll-rate moment (MuJoCo's steer over its command then
matches the model's to 0.15 %). With a tyre that has camber thrust (the sedan's Magic
Formula file) the wheels' camber with the body's roll relative to the road is needed too
(rear tyre load 21 % / 18 deg without it).
"""
from __future__ import annotations

import numpy as np
import pytest

from vehicle.studies import ride_study as rs

pytestmark = pytest.mark.slow

IN_PHASE_OUTPUTS = ("heave", "pitch", "seat_acceleration", "fz_fl", "fz_rl", "travel_fl",
                    "travel_rl")


@pytest.fixture(scope="module")
def in_phase():
    return rs.measure_frf("in_phase", duration=rs.FRF_DURATION, outputs=IN_PHASE_OUTPUTS)


@pytest.mark.parametrize("output", IN_PHASE_OUTPUTS)
def test_in_phase_road_frequency_response(in_phase, output):
    ch = in_phase["channels"][output]
    s = ch.summary()
    assert s["coherent_lines"] >= 0.8 * s["lines"], s
    assert s["max_magnitude_error"] <= rs.MAG_TOL, s
    assert s["max_phase_error_deg"] <= rs.PHASE_TOL_DEG, s
    if s["notch_lines"]:
        # in a notch the residual is second-order: bounded, reported apart
        assert (s["notch_max_magnitude_error"] or 0.0) < 0.3, s


def test_mujocos_step_above_the_wheel_hop(in_phase):
    """Above 6.5 Hz over the in-phase road every output but pitch is within 2.2 % and 1.5
    deg of the model that has MuJoCo's implicitfast step (integrator_step = 1 ms: the
    suspension dampers' c h / 2 of inertia per travel; measured 0.8-1.7 %, 0.6 deg); the
    continuous model is 2.9-4.1 % and up to 2.7 deg off there (the seat acceleration
    already advanced by MuJoCo's half-step velocity lag)."""
    outs = [o for o in IN_PHASE_OUTPUTS if o != "pitch"]
    run, model = in_phase["run"], in_phase["model"]
    assert model.integrator_step == pytest.approx(1e-3)

    def worst(m):
        chs = rs.compare_frf(run, m, outs)
        out = []
        for ch in chs.values():
            ok = (ch.coherence > rs.COHERENCE_MIN) & ~ch.notch & (ch.f > 6.5)
            out.append((np.max(np.abs(ch.magnitude_error[ok])),
                        np.max(np.abs(ch.phase_error_deg[ok]))))
        return np.array(out)

    w = worst(model)
    assert np.all(w[:, 0] < 0.022) and np.all(w[:, 1] < 1.5), w
    assert worst(model.variant(integrator_step=0.0))[:, 0].min() > 0.025


def test_the_options_are_needed_for_pitch(in_phase):
    # the plain 7-DOF model misses the MuJoCo pitch by more than twice the target
    assert in_phase["plain_model_max_magnitude_error"]["pitch"] > 2 * rs.MAG_TOL


ANTI_PHASE_OUTPUTS = ("roll", "seat_acceleration", "fz_fl", "fz_rl", "travel_fl",
                      "travel_rl")


@pytest.fixture(scope="module")
def anti_phase():
    return rs.measure_frf("anti_phase", duration=rs.FRF_DURATION, outputs=ANTI_PHASE_OUTPUTS)


@pytest.mark.parametrize("output", ANTI_PHASE_OUTPUTS)
def test_anti_phase_road_frequency_response(anti_phase, output):
    assert anti_phase["lateral_excursion_m"] < 0.1          # the driver holds the tracks
    s = anti_phase["channels"][output].summary()
    assert s["coherent_lines"] >= 0.8 * s["lines"], s     # roll has its own notches
    assert s["max_magnitude_error"] <= rs.MAG_TOL, s
    assert s["max_phase_error_deg"] <= rs.PHASE_TOL_DEG, s
    if s["notch_lines"]:
        assert (s["notch_max_magnitude_error"] or 0.0) < 0.3, s
    # the lateral tyres work at the slip level the model found for this road
    assert 0.002 < min(anti_phase["slip_rms"]) < max(anti_phase["slip_rms"]) < 0.006


@pytest.mark.parametrize("term, drop", [
    ("gyroscopic", {"gyroscopic": False}), ("aligning", {"aligning": False}),
    ("steering", {"steering_lag": False, "driver_sample": 0.0}),
    ("slip level", {"slip_rms": None})])
def test_each_lateral_term_is_needed(anti_phase, term, drop):
    """Without any one of them the model misses MuJoCo's anti-phase FRFs by more than the
    target somewhere (measured 8-24 % at 60 km/h: gyroscope 9.7 %, aligning 23.6 %, steering
    8.2 %, slip level 10.1 %, mostly the rear tyre load and travel at 1-2 Hz)."""
    other = anti_phase["model"].variant(**drop)
    chs = rs.compare_frf(anti_phase["run"], other, ANTI_PHASE_OUTPUTS)
    worst = max(ch.summary()["max_magnitude_error"] for ch in chs.values())
    assert worst > 1.2 * rs.MAG_TOL, term


def test_steer_follows_its_command_as_mujocos_servo(anti_phase):
    """MuJoCo's recorded steer over its recorded command (the servo's transfer, H1 of each
    against the road) against the model's, 0.5-3 Hz: within 0.2 % and 0.2 deg. The model's
    servo carries the front aligning moments and the spin gyroscope's roll-rate moment on
    the steered corners (without them MuJoCo's ratio is 0.7-1.0 % below the model's)."""
    chs = rs.compare_frf(anti_phase["run"], anti_phase["model"], ("steer", "steer_command"))
    s, c = chs["steer"], chs["steer_command"]
    ok = (s.f <= 3.0) & (s.coherence > rs.COHERENCE_MIN) & (c.coherence > rs.COHERENCE_MIN)
    r = (s.h / c.h)[ok] / (s.h_model / c.h_model)[ok]
    assert ok.sum() > 30
    assert np.max(np.abs(np.abs(r) - 1)) < 2e-3
    assert np.max(np.abs(np.degrees(np.angle(r)))) < 0.2


@pytest.fixture(scope="module")
def magic_formula_anti_phase():
    return rs.measure_frf("anti_phase", duration=150.0, outputs=ANTI_PHASE_OUTPUTS,
                          overrides={"tyre.model": "magic_formula"})


def test_camber_thrust_with_the_magic_formula_tyre(magic_formula_anti_phase):
    """The sedan on its Magic Formula tyre (camber thrust -2340 N/rad, which the Fiala tyre
    lacks) over the anti-phase road, 150 s: the reference model (camber included) within
    6.5 % and 5 deg on every output (measured 5.0 % and 3.4 deg; the 300 s run: 4.5 %; the
    margin is the shorter run's random error, 1-2 % at 0.6-1 Hz); the model without the
    camber terms misses by more than 15 % and 12 deg (measured 20.5 % and 18.1 deg, the rear
    tyre load at 2.2 Hz)."""
    res = magic_formula_anti_phase
    worst = [(s["max_magnitude_error"], s["max_phase_error_deg"])
             for s in (ch.summary() for ch in res["channels"].values())]
    assert max(m for m, _ in worst) < 0.065 and max(p for _, p in worst) < 5.0, worst
    chs = rs.compare_frf(res["run"], res["model"].variant(camber=False), ANTI_PHASE_OUTPUTS)
    off = [ch.summary() for ch in chs.values()]
    assert max(s["max_magnitude_error"] for s in off) > 0.15
    assert max(s["max_phase_error_deg"] for s in off) > 12.0


@pytest.fixture(scope="module")
def single_track():
    return rs.measure_frf("single_track", duration=rs.FRF_DURATION)


@pytest.mark.parametrize("output", rs.FRF_OUTPUTS)
def test_single_track_road_frequency_response(single_track, output):
    """The left track only: the in-phase and anti-phase halves at once, every output."""
    assert single_track["lateral_excursion_m"] < 0.1
    s = single_track["channels"][output].summary()
    assert s["coherent_lines"] >= 0.8 * s["lines"], s
    assert s["max_magnitude_error"] <= rs.MAG_TOL, s
    assert s["max_phase_error_deg"] <= rs.PHASE_TOL_DEG, s
    if s["notch_lines"]:
        assert (s["notch_max_magnitude_error"] or 0.0) < 0.3, s


@pytest.fixture(scope="module")
def class_b():
    return rs.run_fleet("B", (50.0, 80.0))


@pytest.mark.parametrize("figure", [k for k, _, _ in rs.FIGURES] + ["seat_vdv"])
def test_rms_over_class_b_matches_the_closed_form(class_b, figure):
    for row in class_b:
        mj, cf = row["mujoco"], row["closed_form"]
        assert not any(mj[f"wheel_lift_{c}"] for c in ("fl", "fr", "rl", "rr"))
        assert mj[figure] == pytest.approx(cf[figure], rel=0.05), (row["speed_kmh"], figure)
    # and the figures move the way ride engineers know: faster is rougher
    assert class_b[1]["mujoco"][figure] > class_b[0]["mujoco"][figure]
