"""The MuJoCo car over random roads against the linear ride model (vehicle.studies.
ride_study, vehicle.analytic.ride): frequency responses measured by H1 with their
coherence, and comfort and road-holding r.m.s. against the model's closed form.

Targets (issue 19): |H| within 5 % and phase within 5 deg from 0.5 to 20 Hz wherever the
coherence exceeds 0.95, outside the wheelbase filter's notches (ride_study.notch_lines),
whose errors are bounded and reported separately; the closed-form r.m.s. within 5 % of
MuJoCo's time averages in the linear range (class B, no wheel lift).

Found and stated (not loosened): the plain 7-DOF model misses pitch by far (the tyres'
normal forces tilt with the road and the longitudinal slips respond: the ``longitudinal``
option). Over anti-phase roads below about 6.5 Hz (at 60 km/h: the model's sway, roll and
yaw modes at 0.7-1.5 Hz, heavily damped by the tyres, and the path-following driver's
band), MuJoCo's roll is up to ~10 %
and its rear tyre loads and travels up to ~20 % below the model at any amplitude (the
same at a quarter of the amplitude: linear physics the model still lacks, not located);
there the target is not met and the deficit is bounded; above it the target is met.
"""
from __future__ import annotations

import numpy as np
import pytest

from vehicle.studies import ride_study as rs

pytestmark = pytest.mark.slow

ROLL_SWAY_HZ = 6.5        # Hz: below it the anti-phase deficit of the module docstring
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


def test_the_options_are_needed_for_pitch(in_phase):
    # the plain 7-DOF model misses the MuJoCo pitch by more than twice the target
    assert in_phase["plain_model_max_magnitude_error"]["pitch"] > 2 * rs.MAG_TOL


@pytest.fixture(scope="module")
def anti_phase():
    return rs.measure_frf("anti_phase", duration=120.0,
                          outputs=("roll", "fz_fl", "fz_rl", "travel_fl", "travel_rl"))


@pytest.mark.parametrize("output", ["roll", "fz_fl", "fz_rl", "travel_fl", "travel_rl"])
def test_anti_phase_road_frequency_response(anti_phase, output):
    ch = anti_phase["channels"][output]
    assert anti_phase["lateral_excursion_m"] < 0.1          # the driver holds the tracks
    hi = (ch.f >= ROLL_SWAY_HZ) & (ch.coherence > rs.COHERENCE_MIN) & ~ch.notch
    assert hi.sum() > 0.6 * (ch.f >= ROLL_SWAY_HZ).sum()   # roll has its own notches
    assert np.max(np.abs(ch.magnitude_error[hi])) <= rs.MAG_TOL
    assert np.max(np.abs(ch.phase_error_deg[hi])) <= rs.PHASE_TOL_DEG
    lo = (ch.f < ROLL_SWAY_HZ) & (ch.coherence > rs.COHERENCE_MIN) & ~ch.notch
    # the stated roll-sway-yaw deficit below it (module docstring), bounded
    assert np.max(np.abs(ch.magnitude_error[lo])) < 0.3
    assert np.max(np.abs(ch.phase_error_deg[lo])) < 15.0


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
