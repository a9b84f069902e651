"""Foundation: the car at rest and its free vertical vibration, against closed forms.

* Static loads: sum of Fz = m g; axle split from the sprung CG position (moment balance)
  plus the unsprung weights; ride height = design CG height.
* Free response with the dampers removed: heave and pitch frequencies against the half-car
  closed form (docs/closed_forms.md, axle ride rates = spring and tyre in series), wheel hop
  against the quarter-car closed form.

All at zero speed (no tyre tangential forces to speak of).
"""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from vehicle import names
from vehicle.conventions import CORNERS, GRAVITY
from vehicle.derived import half_car_frequencies, quarter_car_frequencies
from vehicle.drivers import Driver

UNDAMPED = {"suspension.front.damping": 0.0, "suspension.rear.damping": 0.0,
            "tyre.fiala.vertical_damping": 0.0}


@pytest.fixture(scope="module")
def rest(make_sim):
    sim = make_sim()
    sim.reset(speeds=0.0)
    return sim, sim.run(1.0, Driver(), output_dt=0.005)


@pytest.fixture(scope="module")
def undamped(make_sim):
    return make_sim(overrides=UNDAMPED)


def _masses(p):
    ms = p.sprung_mass
    muf, mur = p.front.unsprung_mass, p.rear.unsprung_mass
    return ms, muf, mur, ms + 2 * muf + 2 * mur


def _kt(p):
    return p["tyre.fiala.vertical_stiffness"]


# ------------------------------------------------------------------------------ at rest --
def test_rest_total_load_equals_weight(rest):
    sim, r = rest
    _, _, _, m = _masses(sim.cars[0].params)
    fz = sum(r[f"fz_{c}"][-1] for c in CORNERS)
    # 0.5 %: under a fifth of one wheel's unsprung mass (31.9 kg, 2.9 % of the car), the
    # smallest mass a modelling slip could lose; the car starts in equilibrium (measured 0)
    assert fz == pytest.approx(m * GRAVITY, rel=0.005)


def test_rest_axle_split_matches_cg_position(rest):
    sim, r = rest
    p = sim.cars[0].params
    ms, muf, mur, _ = _masses(p)
    L = p.wheelbase
    # moment balance of the sprung mass about the axles, plus the unsprung weights
    front = ms * GRAVITY * p.b / L + 2 * muf * GRAVITY
    rear = ms * GRAVITY * p.a / L + 2 * mur * GRAVITY
    # 1 % of an axle load is the sprung CG moved by 16 mm (0.6 % of the wheelbase); the
    # car starts in equilibrium (measured 1e-15)
    assert r["fz_fl"][-1] + r["fz_fr"][-1] == pytest.approx(front, rel=0.01)
    assert r["fz_rl"][-1] + r["fz_rr"][-1] == pytest.approx(rear, rel=0.01)
    # left = right on a symmetric car (1e-6 relative: numerical symmetry)
    assert r["fz_fl"][-1] == pytest.approx(r["fz_fr"][-1], rel=1e-6)
    assert r["fz_rl"][-1] == pytest.approx(r["fz_rr"][-1], rel=1e-6)


def test_rest_ride_height_is_design_cg_height(rest):
    sim, r = rest
    # 2 mm: a fifth of the sag a 10 % error in one front spring's preload would cause
    # (0.1 F_s / k_s = 11 mm); the preloads carry the static loads at zero travel (measured 0)
    assert r["z"][-1] == pytest.approx(sim.cars[0].params.cg_height, abs=0.002)
    for c in CORNERS:
        assert abs(r[f"travel_{c}"][-1]) < 0.002


def test_rest_car_stays_put(rest):
    _, r = rest
    # no speed, no input: the car must not move (1 mm, 1 mrad)
    assert np.max(np.abs(r["x"])) < 1e-3
    assert np.max(np.abs(r["y"])) < 1e-3
    assert np.max(np.abs(r["yaw"])) < 1e-3


# ------------------------------------------------------------------------ free response --
def _crossing_frequency(t, x):
    """Frequency [Hz] from the mean-crossings of ``x`` (linear interpolation of each)."""
    x = x - x.mean()
    s = np.signbit(x)
    i = np.nonzero(s[1:] != s[:-1])[0]
    tc = t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
    assert len(tc) >= 10, "too few crossings to measure a frequency"
    return (len(tc) - 1) / (2.0 * (tc[-1] - tc[0]))


def _half_car(p):
    kt = _kt(p)
    ride = [ax.spring_rate * kt / (ax.spring_rate + kt) for ax in p.axles]  # series
    return half_car_frequencies(2 * ride[0], 2 * ride[1], p.sprung_mass,
                                p["mass.pitch_inertia"], p.a, p.b)


def _free_run(sim, dof_offset, value, duration):
    sim.reset(speeds=0.0)
    sim.data.qvel[sim.car_index[0].free_dof + dof_offset] = value
    mujoco.mj_forward(sim.model, sim.data)
    return sim.run(duration, Driver(), output_dt=0.005)


def test_heave_frequency_matches_half_car(undamped):
    p = undamped.cars[0].params
    f_bounce, _ = _half_car(p)
    r = _free_run(undamped, 2, 0.1, 10.0)  # 0.1 m/s up: about +-11 mm of heave
    f = _crossing_frequency(r["time"], r["z"])
    # 5 %: the half-car closed form neglects the unsprung masses (about 1 %) and the
    # weak bounce-pitch coupling
    assert f == pytest.approx(f_bounce, rel=0.05)


def test_pitch_frequency_matches_half_car(undamped):
    p = undamped.cars[0].params
    _, f_pitch = _half_car(p)
    r = _free_run(undamped, 4, 0.05, 10.0)  # 0.05 rad/s about +y (nose down)
    f = _crossing_frequency(r["time"], r["pitch"])
    # 5 %: as for heave
    assert f == pytest.approx(f_pitch, rel=0.05)


def test_undamped_free_response_keeps_its_amplitude(undamped):
    # with all dampers removed the heave must not decay (independent: energy conservation);
    # compare the peak-to-peak of the first and last 2 s: within 15 % (numerical damping
    # of the implicit integrator and the tyre's tangential states)
    r = _free_run(undamped, 2, 0.1, 10.0)
    t, z = r["time"], r["z"]
    first = np.ptp(z[(t > 0.0) & (t < 2.0)])
    last = np.ptp(z[t > 8.0])
    assert last == pytest.approx(first, rel=0.15)


def test_wheel_hop_frequency_matches_quarter_car(undamped):
    sim = undamped
    p = sim.cars[0].params
    m, d = sim.model, sim.data
    sim.reset(speeds=0.0)
    # all four wheels upward relative to the body, in phase (anti-roll bars stay idle)
    for c in CORNERS:
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, names.full("car", c, "suspension"))
        d.qvel[m.jnt_dofadr[j]] = 0.2
    mujoco.mj_forward(m, d)
    r = sim.run(4.0, Driver(), output_dt=0.005)
    t = r["time"]
    kt = _kt(p)
    for c, ax, share in (("fl", p.front, p.b), ("rl", p.rear, p.a)):
        ms_corner = p.sprung_mass * share / p.wheelbase / 2
        _, f_hop = quarter_car_frequencies(ax.spring_rate, kt, ms_corner, ax.unsprung_mass)
        x = r[f"fz_{c}"] - r[f"fz_{c}"].mean()
        n = 1 << 16
        spec = np.abs(np.fft.rfft(x * np.hanning(x.size), n))
        freq = np.fft.rfftfreq(n, t[1] - t[0])
        band = (freq > 5.0) & (freq < 40.0)
        f = freq[band][np.argmax(spec[band])]
        # 4 %: the 4 s record resolves 0.25 Hz (2 %), and the exact two-mass quarter car holds
        # for the vertical-slide corner (measured 0.0 %); 4 % still catches a 10 % error in
        # the unsprung mass (4.7 %) or a 20 % error in the tyre's vertical rate (8 %)
        assert f == pytest.approx(f_hop, rel=0.04), c
