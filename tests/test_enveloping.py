"""Tyre enveloping: multi-point contact against the single point over short obstacles.

References: the single-point contact's own static load (the radial springs are calibrated to
it, so at rest the two agree), and convergence in the number of points (a discretisation
of a continuous radial-spring tyre must converge).
"""
from __future__ import annotations

import numpy as np
import pytest

from vehicle.contact import radial_spring_rate
from vehicle.studies.enveloping_study import OBSTACLES, convergence


def test_radial_springs_match_the_static_load():
    """On a flat road at the static deflection the springs carry exactly kz * deflection."""
    r0, kz, d = 0.344, 158294.0, 0.0185
    for n in (5, 11, 41):
        kr = radial_spring_rate(r0, kz, d, n, 0.6)
        th = np.linspace(-0.6, 0.6, n)
        comp = np.maximum(0.0, r0 - (r0 - d) / np.cos(th))
        assert np.sum(kr * comp * np.cos(th)) == pytest.approx(kz * d, rel=1e-12)
    with pytest.raises(ValueError, match="none touches"):
        radial_spring_rate(r0, kz, 1e-4, 2, 0.6)  # both springs at +-0.6 rad, off the road


@pytest.fixture(scope="module")
def rubber():
    return convergence(OBSTACLES["rubber_hump"], counts=(1, 5, 11, 21, 41))


@pytest.mark.slow
def test_rubber_hump_single_point_spike_and_enveloped_force(rubber):
    single, env = rubber[1], rubber[21]
    # same static load: the calibration (0.1 %)
    assert env["static_fz_N"] == pytest.approx(single["static_fz_N"], rel=1e-3)
    # the single point rides the 0.3 m ridge: a spike at least 1.5 x the enveloped peak
    # (measured 13.0 kN against 6.5 kN) and a load rate over 10 x steeper
    assert single["peak_fz_N"] > 1.5 * env["peak_fz_N"]
    assert single["max_rate_N_per_s"] > 10 * env["max_rate_N_per_s"]


@pytest.mark.slow
def test_enveloping_converges_with_the_number_of_points(rubber):
    peaks = [rubber[n]["peak_fz_N"] for n in (5, 11, 21, 41)]
    diffs = np.abs(np.diff(peaks))
    # each doubling of the points changes the peak less than the one before, and the last
    # change is within 1 % of the peak
    assert diffs[2] < diffs[0]
    assert diffs[2] < 0.01 * peaks[-1]
