"""vehicle/metrics.py on signals whose answer is known without the module: every expected
value below is computed here from the signal's definition (a line crossing a level at a
time found by algebra, a mean of known samples, a least-squares line and its r^2 from the
normal equations, kinematics of a piecewise-constant deceleration), including the edges of
each window and the corner cases (a level met exactly at a sample, a start past the end, a
signal that never settles, a negative step). tests/test_metrics_synthetic.py covers the
ISO manoeuvre metrics built on these.
"""
from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from vehicle import metrics as m
from vehicle.conventions import CORNERS
from vehicle.results import Result

DT = 0.001


# ---------------------------------------------------------------------- value helpers --
def test_peak_abs_and_value_at():
    assert m.peak_abs(np.array([0.5, -2.5, 1.0])) == 2.5
    assert math.isnan(m.peak_abs(np.array([])))
    t = np.array([0.0, 1.0, 3.0])
    x = np.array([2.0, 4.0, -4.0])
    assert m.value_at(t, x, 2.0) == 0.0                     # half-way between 4 and -4
    assert m.value_at(t, x, 0.0) == 2.0 and m.value_at(t, x, 3.0) == -4.0   # ends included
    assert m.value_at(t, x, 0.25) == 2.5
    assert math.isnan(m.value_at(t, x, -1e-9)) and math.isnan(m.value_at(t, x, 3.0 + 1e-9))


def test_crossing_time_exact_cases():
    """Level reached on a sample, between samples (linear interpolation, algebra), in one
    direction only, after ``start``, never; a flat stretch at the level is not a crossing."""
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    x = np.array([0.0, 1.0, 3.0, 3.0, 1.0, -1.0])
    assert m.crossing_time(t, x, 2.0) == 1.5                # 1 -> 3 over [1, 2]
    assert m.crossing_time(t, x, 2.0, rising=True) == 1.5
    assert m.crossing_time(t, x, 2.0, rising=False) == 3.5  # 3 -> 1 over [3, 4]
    assert m.crossing_time(t, x, 2.0, start=1.7) == 3.5     # the rise is before start
    assert m.crossing_time(t, x, 0.0, start=3.2) == 4.5     # start between samples
    assert m.crossing_time(t, x, 1.0) == 1.0                # met on a sample
    assert m.crossing_time(t, x, 3.0, start=2.0) == 2.0     # on the start sample itself
    assert m.crossing_time(t, x, 1.0, start=1.5, rising=False) == 4.0
    assert math.isnan(m.crossing_time(t, x, 1.0, start=1.5, rising=True))
    assert math.isnan(m.crossing_time(t, x, 5.0))
    assert math.isnan(m.crossing_time(t, x, 0.0, start=9.0))  # start past the record
    assert m.crossing_time(t, x, 3.0, start=2.5) == 3.0       # flat at the level: t = 3
    # level reached exactly at the end of a rising segment counts as rising (b >= 0)
    assert m.crossing_time(t, x, 3.0, rising=True) == 2.0
    # ... and at the end of a falling segment as falling (b <= 0)
    assert m.crossing_time(t, x, -1.0, start=0.5, rising=False) == 5.0
    # a negative-going crossing found with rising=None
    assert m.crossing_time(t, -x, -2.0, start=2.5) == 3.5


def test_steady_value_windows():
    t = np.arange(11.0)                                     # 0 .. 10 s
    x = t ** 2
    assert m.steady_value(t, x, 8.0) == (64 + 81 + 100) / 3   # to the end, ends included
    assert m.steady_value(t, x, 2.0, 4.0) == (4 + 9 + 16) / 3
    assert m.steady_value(t, x, 2.5, 3.5) == 9.0
    with pytest.raises(ValueError, match=r"no samples between 3.2 s and 3.8 s"):
        m.steady_value(t, x, 3.2, 3.8)


def test_linear_fit_and_gradient_against_the_normal_equations():
    """Least squares by the normal equations written out (slope = Sxy / Sxx), r^2 = 1 -
    SSres / SStot; gradient uses exactly the samples with lo <= x <= hi."""
    rng = np.random.default_rng(7)
    x = np.arange(-20, 61) / 10.0                       # 0.1 steps, exact tenths
    y = 0.37 * x - 1.2 + rng.normal(0.0, 0.3, x.size)
    xm, ym = x.mean(), y.mean()
    slope = np.sum((x - xm) * (y - ym)) / np.sum((x - xm) ** 2)
    icpt = ym - slope * xm
    r2 = 1 - np.sum((y - slope * x - icpt) ** 2) / np.sum((y - ym) ** 2)
    s, i, r = m.linear_fit(x, y)
    assert (s, i, r) == pytest.approx((slope, icpt, r2), rel=1e-10)
    assert 0.5 < r2 < 0.99
    assert m.linear_fit([1.0, 2.0, 3.0], [5.0, 5.0, 5.0]) == pytest.approx((0.0, 5.0, 1.0),
                                                                            abs=1e-12)
    for bad in (([1.0], [2.0]), ([2.0, 2.0, 2.0], [1.0, 2.0, 3.0])):
        with pytest.raises(ValueError, match="at least two distinct x values"):
            m.linear_fit(*bad)
    # gradient over [0, 2]: the samples 0, 0.1, ..., 2.0 (21 of them, both ends included)
    sel = (x >= 0.0) & (x <= 2.0)
    g, r2g, n = m.gradient(x, y, 0.0, 2.0)
    want = m.linear_fit(x[sel], y[sel])
    assert n == 21 and sel.sum() == 21
    assert (g, r2g) == pytest.approx((want[0], want[2]), rel=1e-12)
    assert m.gradient(x, y, 0.0, 0.4, min_points=5)[2] == 5
    with pytest.raises(ValueError, match=r"only 4 samples with 0.0 <= x <= 0.3: cannot fit"):
        m.gradient(x, y, 0.0, 0.3)


# ---------------------------------------------------------------------- step response --
def _lag(t, t0, tau, k, u0=0.0, y0=0.0, du=1.0):
    u = u0 + np.where(t >= t0, du, 0.0)
    y = y0 + np.where(t >= t0, k * du * (1 - np.exp(-(t - t0) / tau)), 0.0)
    return u, y


def test_step_response_baseline_sign_and_window():
    """A first-order lag with nonzero initial values and a negative step: the baseline is
    removed, the response time is tau ln 10 from the 50 % instant, the steady value and the
    gain are those of the lag; a window given as t_steady is used as given."""
    t = np.arange(0.0, 3.0, DT)
    u, y = _lag(t, 0.4, 0.1, 2.5, u0=0.3, y0=-1.0, du=-0.02)
    r = m.step_response(t, u, y, steady_window=0.5)
    assert r["t50"] == pytest.approx(0.4 - 0.5 * DT, abs=1e-12)   # half-way between samples
    assert r["steady"] == pytest.approx(-0.05 * (1 - np.exp(-2.35 / 0.1)), rel=1e-9)
    assert r["input_steady"] == pytest.approx(-0.02, rel=1e-12)
    assert r["gain"] == pytest.approx(2.5, rel=1e-9)
    t90 = 0.4 + 0.1 * math.log(10)
    assert r["response_time"] == pytest.approx(t90 - r["t50"], abs=DT)
    assert r["overshoot"] == 0.0 and math.isnan(r["peak"])
    # the window [1.0, 1.1] s: the lag is not yet settled there (steady smaller, exactly)
    r2 = m.step_response(t, u, y, t_steady=(1.0, 1.1))
    sel = (t >= 1.0) & (t <= 1.1)
    assert r2["steady"] == pytest.approx(float(np.mean(y[sel] - y[0])), rel=1e-12)
    for bad_u, bad_y in ((np.zeros_like(t), y), (u, np.full_like(t, 3.0))):
        with pytest.raises(ValueError, match="no step in the input or no response"):
            m.step_response(t, bad_u, bad_y)


def test_step_response_peak_threshold_and_first_peak():
    """An overshoot is reported only beyond 0.5 % of the steady value, at the first local
    maximum after the 90 % instant: a response with a 0.3 % bump has none, one with 2 % has
    its peak where the bump is built (and the second, larger bump is not taken)."""
    t = np.arange(0.0, 4.0, DT)
    u = np.where(t >= 0.5, 1.0, 0.0)
    base = np.where(t >= 0.5, 1 - np.exp(-(t - 0.5) / 0.05), 0.0)

    def bump(centre, height):
        return height * np.exp(-((t - centre) / 0.03) ** 2)

    small = m.step_response(t, u, base + bump(1.0, 0.003), steady_window=1.0)
    assert small["overshoot"] == 0.0 and math.isnan(small["peak_response_time"])
    big = base + bump(1.0, 0.02) + bump(1.6, 0.05)
    r = m.step_response(t, u, big, steady_window=1.0)
    k = int(np.argmax(np.where(t < 1.3, big, 0.0)))
    assert r["peak"] == big[k]
    assert r["peak_response_time"] == pytest.approx(t[k] - r["t50"], abs=1e-12)
    assert r["overshoot"] == pytest.approx((big[k] - r["steady"]) / r["steady"], rel=1e-12)
    assert 0.015 < r["overshoot"] < 0.025
    # a negative response (steer left, yaw right): the same peak, mirrored
    rn = m.step_response(t, u, -big, steady_window=1.0)
    assert rn["peak"] == -big[k] and rn["overshoot"] == pytest.approx(r["overshoot"], rel=1e-12)
    assert rn["gain"] == pytest.approx(-r["gain"], rel=1e-12)


# ----------------------------------------------------------------------------- braking --
def _stop(v0, legs, t_end=8.0, heading=0.0, hold=0.5):
    """Speed and path of a car braking from v0 after ``hold`` s with decelerations
    ``legs = [(a, v_until), ...]`` (each until the speed falls to v_until), exact
    kinematics sampled at DT; the path runs at ``heading`` to the x axis."""
    t = np.arange(0.0, t_end, DT)
    v = np.empty_like(t)
    s = np.empty_like(t)
    for i, ti in enumerate(t):
        tt, vv, ss = hold, v0, v0 * min(ti, hold)
        if ti > hold:
            for a, v_until in legs:
                dt_leg = (vv - v_until) / a
                if ti - tt <= dt_leg:
                    d = ti - tt
                    ss += vv * d - 0.5 * a * d * d
                    vv -= a * d
                    tt = ti
                    break
                ss += (vv * vv - v_until * v_until) / (2 * a)
                tt += dt_leg
                vv = v_until
        v[i], s[i] = vv, ss
    return t, s * math.cos(heading), s * math.sin(heading), v


def test_stopping_distance_on_a_diagonal_path_and_a_car_that_never_stops():
    """Distance is measured along the path (x and y), from t_start until speed <= v_stop."""
    v0, a = 20.0, 6.0
    t, x, y, v = _stop(v0, [(a, 0.0)], heading=0.6)
    dist, dur = m.stopping_distance(t, x, y, v, t_start=0.5)
    assert dist == pytest.approx(v0 ** 2 / (2 * a), rel=1e-5)
    assert dur == pytest.approx((v0 - 0.01) / a, abs=1e-9)   # default v_stop 0.01 m/s
    # to v_stop = 5 m/s instead: (v0^2 - 25) / (2 a)
    dist5, dur5 = m.stopping_distance(t, x, y, v, t_start=0.5, v_stop=5.0)
    assert dist5 == pytest.approx((v0 ** 2 - 25.0) / (2 * a), rel=1e-5)
    assert dur5 == pytest.approx(15.0 / a, abs=1e-9)
    # from t_start = 1.5 s the distance already covered is not counted
    s15 = v0 * 1.0 - 0.5 * a * 1.0
    assert m.stopping_distance(t, x, y, v, t_start=1.5)[0] == pytest.approx(
        v0 ** 2 / (2 * a) - s15, rel=1e-5)
    t, x, y, v = _stop(v0, [(a, 8.0)])
    assert all(math.isnan(q) for q in m.stopping_distance(t, x, y, v, t_start=0.5))


def test_mfdd_of_a_two_stage_deceleration():
    """ECE R13-H MFDD = (vb^2 - ve^2) / (2 (se - sb)) with vb = 0.8 v0, ve = 0.1 v0: for
    4 m/s^2 down to 0.5 v0 and then 9 m/s^2 it is neither deceleration nor their mean;
    expected value from the kinematics of the two legs. A car that never falls to 0.1 v0:
    nan."""
    v0 = 30.0
    t, x, y, v = _stop(v0, [(4.0, 15.0), (9.0, 0.0)], heading=-0.3)
    vb, vm, ve = 24.0, 15.0, 3.0
    s = (vb ** 2 - vm ** 2) / (2 * 4.0) + (vm ** 2 - ve ** 2) / (2 * 9.0)
    want = (vb ** 2 - ve ** 2) / (2 * s)
    assert m.mean_fully_developed_deceleration(t, x, y, v, v0) == pytest.approx(want, rel=1e-4)
    assert 5.0 < want < 6.5
    t, x, y, v = _stop(v0, [(4.0, 5.0)])
    assert math.isnan(m.mean_fully_developed_deceleration(t, x, y, v, v0))
    t, x, y, v = _stop(v0, [(4.0, 26.0)])            # never down to 0.8 v0 either
    assert math.isnan(m.mean_fully_developed_deceleration(t, x, y, v, v0))


# ----------------------------------------------------------------------------- summary --
def _full_result(t, meta=None, **over):
    rng = np.random.default_rng(11)
    ch = {"time": t}
    for name in ("x", "y", "yaw", "vx", "vy", "ay", "ax", "yaw_rate", "steer", "roll",
                 "side_slip", "pitch", "speed", "z", "heave", "pitch_rate", "roll_rate",
                 "brake_command"):
        ch[name] = rng.normal(0.0, 1.0, t.size)
    for c in CORNERS:
        ch[f"travel_{c}"] = rng.normal(0.0, 0.02, t.size)
        ch[f"fz_{c}"] = 3000.0 + rng.normal(0.0, 300.0, t.size)
    ch.update(over)
    return Result(channels=ch, meta=meta or {})


def test_summary_general_metrics_are_the_arrays_extremes():
    t = np.linspace(2.0, 7.0, 501)
    r = _full_result(t, meta={"realtime_factor": 12.5, "mujoco_warnings": {"nefc": 2}})
    ch = r.channels
    s = m.summary(r)
    assert s["duration_s"] == 5.0
    assert s["distance_m"] == ch["x"][-1] - ch["x"][0]
    assert s["final_speed_m_per_s"] == ch["speed"][-1]
    assert s["lateral_offset_m"] == ch["y"][-1] - ch["y"][0]
    for key, name in (("ay", "ay"), ("ax", "ax"), ("yaw_rate", "yaw_rate"),
                      ("side_slip", "side_slip"), ("roll", "roll"), ("roll_rate", "roll_rate"),
                      ("pitch", "pitch"), ("heave", "heave")):
        unit = {"ay": "m_per_s2", "ax": "m_per_s2", "yaw_rate": "rad_per_s",
                "side_slip": "rad", "roll": "rad", "roll_rate": "rad_per_s", "pitch": "rad",
                "heave": "m"}[key]
        assert s[f"peak_abs_{key}_{unit}"] == np.abs(ch[name]).max(), key
    for c in CORNERS:
        assert s[f"max_bump_travel_{c}_m"] == ch[f"travel_{c}"].max()
        assert s[f"max_rebound_travel_{c}_m"] == -ch[f"travel_{c}"].min()
        assert s[f"min_fz_{c}_N"] == ch[f"fz_{c}"].min()
        assert s[f"max_fz_{c}_N"] == ch[f"fz_{c}"].max()
    assert s["realtime_factor"] == 12.5 and s["mujoco_warnings"] == {"nefc": 2}
    s0 = m.summary(_full_result(t))
    assert s0["realtime_factor"] is None and s0["mujoco_warnings"] == {}
    assert not any("." in k for k in s0)               # no scenario: no manoeuvre metrics


def test_summary_adds_the_scenario_metrics_with_their_options():
    """A result from a scenario whose [metrics] table names iso7401_step with a
    steady_window option: summary() adds its values under "iso7401_step.<metric>", and the
    option is used (the yaw rate is still rising over the last 2 s but settled over the
    last 0.5 s, so the two windows give the two means computed here)."""
    text = """
[scenario]
name = "synthetic_step"
duration = 6.0
[initial]
speed_kmh = 80.0
[driver]
speed_kmh = 80.0
steer = { type = "step", value = 0.02, rate = 1.0, t0 = 1.0 }
[metrics]
iso7401_step = { steady_window = 0.5 }
"""
    raw = tomllib.loads(text)
    t = np.arange(0.0, 6.0, DT)
    u, yaw = _lag(t, 1.0, 0.6, 10.0, du=0.02)
    _, ay = _lag(t, 1.0, 0.05, 200.0, du=0.02)
    r = _full_result(t, meta={"scenario": {"raw": raw, "path": None}}, steer=u, yaw_rate=yaw,
                     ay=ay)
    s = m.summary(r)
    last = t >= t[-1] - 0.5
    assert s["iso7401_step.yaw_rate_steady"] == pytest.approx(np.mean(yaw[last]), rel=1e-12)
    assert s["iso7401_step.lateral_acceleration_response_time_s"] == pytest.approx(
        0.05 * math.log(10), abs=2 * DT)
    assert s["iso7401_step.t50_s"] == pytest.approx(1.0 - 0.5 * DT, abs=1e-9)
    raw["metrics"]["iso7401_step"]["steady_window"] = 2.0
    s2 = m.summary(_full_result(t, meta={"scenario": {"raw": raw, "path": None}}, steer=u,
                                yaw_rate=yaw, ay=ay))
    last2 = t >= t[-1] - 2.0
    assert s2["iso7401_step.yaw_rate_steady"] == pytest.approx(np.mean(yaw[last2]), rel=1e-12)
    assert s2["iso7401_step.yaw_rate_steady"] < s["iso7401_step.yaw_rate_steady"] * 0.999
    # for_scenario gives the same numbers as a nested dict
    from vehicle.scenario import from_dict

    nested = m.for_scenario(from_dict(raw), r)
    assert nested["iso7401_step"]["yaw_rate_steady"] == s2["iso7401_step.yaw_rate_steady"]


# ----------------------------------------------------------- edges the mutants showed --
def test_crossing_time_first_segment_last_sample_and_touching():
    t = np.array([0.0, 1.0, 2.0])
    # a start inside a sample interval: a crossing later in that interval counts, an
    # earlier one does not
    assert m.crossing_time(t, [0.0, 1.0, 3.0], 0.5, start=0.25) == 0.5
    assert m.crossing_time(t, [0.0, 1.0, 0.0], 0.5, start=0.75) == 1.5
    assert math.isnan(m.crossing_time(t, [0.0, 1.0, 1.0], 0.5, start=0.75))
    assert m.crossing_time(t, [0.5, 0.0, 0.5], 0.5, start=0.2) == 2.0   # the sample is before
    assert m.crossing_time(t, [0.0, 1.0, 3.0], 0.5) == 0.5          # in the first segment
    assert m.crossing_time(t, [3.0, 2.0, 1.0], 1.0) == 2.0          # on the last sample
    assert math.isnan(m.crossing_time(t, [1.0, 0.0, 1.0], 0.0, rising=True))   # touches only
    assert math.isnan(m.crossing_time(t, [-1.0, 0.0, -1.0], 0.0, rising=False))
    assert math.isnan(m.crossing_time(t, [0.2, 0.5, 0.8], 0.0, rising=True))   # never below
    assert math.isnan(m.crossing_time(t, [-0.8, -0.5, -0.2], 0.0, rising=False))


def test_linear_fit_two_points_small_variance_and_gradient_minimum():
    assert m.linear_fit([0.0, 1.0], [1.0, 3.0]) == pytest.approx((2.0, 1.0, 1.0), rel=1e-12)
    x = np.arange(10) * 1e-3
    y = 2e-4 * x + 1e-4 * np.array([1, -1, 0, 1, -1, 0, 1, -1, 0, 1])
    s, i, r2 = m.linear_fit(x, y)
    want = 1 - np.sum((y - s * x - i) ** 2) / np.sum((y - y.mean()) ** 2)
    assert np.sum((y - y.mean()) ** 2) < 1 and r2 == pytest.approx(want, rel=1e-12) and r2 < 0.5
    with pytest.raises(ValueError, match=r"^a straight-line fit needs at least two distinct x "
                                         r"values$"):
        m.linear_fit([1.0], [1.0])
    xs = np.arange(5.0)
    assert m.gradient(xs, 3 * xs, 0.0, 4.0) == pytest.approx((3.0, 1.0, 5), rel=1e-12)


def test_step_response_defaults_baselines_and_windows():
    """Default steady window 1 s; the baseline is the first sample (a step already at the
    second sample); t_steady also sets the input's steady value; messages in full."""
    t = np.arange(0.0, 3.0, DT)
    u, y = _lag(t, 0.0005, 0.4, 2.0, du=0.05)            # the step at the second sample
    r = m.step_response(t, u, y)
    last = t >= t[-1] - 1.0
    assert r["steady"] == pytest.approx(np.mean(y[last]), rel=1e-12)
    assert r["input_steady"] == pytest.approx(0.05, rel=1e-12)
    assert r["t50"] == pytest.approx(0.5 * DT, rel=1e-9)
    creep = u + np.where(t > 1.0, 0.01 * (t - 1.0), 0.0)   # the input still creeping
    r2 = m.step_response(t, creep, y, t_steady=(1.2, 1.4))
    sel = (t >= 1.2) & (t <= 1.4)
    assert r2["input_steady"] == pytest.approx(np.mean(creep[sel]), rel=1e-12)
    assert r2["gain"] == pytest.approx(np.mean(y[sel]) / np.mean(creep[sel]), rel=1e-12)
    with pytest.raises(ValueError, match=r"^step_response: no step in the input or no "
                                         r"response$"):
        m.step_response(t, np.zeros_like(t), y)
    flag = np.where(t >= 0.5, True, False)                 # an on/off input
    rb = m.step_response(t, flag, _lag(t, 0.5, 0.1, 3.0)[1])
    assert rb["input_steady"] == 1.0 and rb["gain"] == pytest.approx(3.0, rel=1e-6)


def test_step_response_90_percent_is_the_first_rise_after_t50():
    """A response that is already above 90 % at the 50 % instant (a bump), falls back and
    rises for good later: the response time is measured to the later rise; one that jumps
    straight above its steady value and decays: no 90 % rise after t50 (nan), no peak."""
    t = np.arange(0.0, 5.0, DT)
    u = np.clip(t - 1.0, 0.0, 1.0)                          # ramp 1 -> 2 s, t50 = 1.5 s
    rise = np.where(t >= 2.5, 1 - np.exp(-(t - 2.5) / 0.1), 0.0)
    y = rise + 0.95 * np.exp(-((t - 1.5) / 0.1) ** 2)
    r = m.step_response(t, u, y)
    assert r["t50"] == pytest.approx(1.5, abs=1e-9)
    assert r["response_time"] == pytest.approx(1.0 + 0.1 * math.log(10), abs=2 * DT)
    jump = np.where(t >= 1.0, 1.0 + np.exp(-(t - 1.0) / 0.2), 0.0)
    rj = m.step_response(t, np.where(t >= 1.0, 1.0, 0.0), jump)
    assert math.isnan(rj["response_time"]) and math.isnan(rj["peak"])
    assert rj["overshoot"] == 0.0 and math.isnan(rj["peak_response_time"])


def test_step_response_peak_edges():
    """A peak on the second sample, on the second-to-last sample, and exactly at 1.005 of
    the steady value (not an overshoot: the rule is 'beyond 0.5 %')."""
    t = np.arange(12) * 0.1
    u = np.r_[0.0, np.ones(11)]
    y = np.r_[0.0, 1.02, 1.0, np.ones(9)]                  # 90 % between samples 0 and 1
    r = m.step_response(t, u, y, t_steady=(0.5, 1.1))
    assert r["peak"] == 1.02 and r["peak_response_time"] == pytest.approx(0.1 - 0.05, abs=1e-12)
    y2 = np.r_[0.0, 0.5, 0.95, np.ones(7), 1.03, 1.0]      # peak at index 10 of 12
    r2 = m.step_response(t, u, y2, t_steady=(0.3, 0.9))
    assert r2["peak"] == 1.03 and r2["overshoot"] == pytest.approx(0.03, rel=1e-9)
    y3 = np.r_[0.0, 0.5, 1.005, np.ones(9)]
    r3 = m.step_response(t, u, y3, t_steady=(0.4, 1.1))
    assert r3["steady"] == 1.0 and r3["overshoot"] == 0.0 and math.isnan(r3["peak"])


def test_braking_metrics_ignore_what_happens_before_the_stop_they_measure():
    """A record that first slows through the thresholds, drives off again and then makes
    the measured stop: the stopping distance from t_start and the MFDD of the last stop
    (v0 = 20 m/s, 8 m/s^2) are those of the kinematics, not of the earlier dip."""
    dt = 0.001
    t = np.arange(0.0, 14.0, dt)
    v = np.interp(t, [0.0, 2.0, 3.0, 7.0, 8.0, 10.5, 14.0],
                  [10.0, 0.0, 0.0, 20.0, 20.0, 0.0, 0.0])
    x = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * dt)])
    y = np.zeros_like(x)
    dist, dur = m.stopping_distance(t, x, y, v, t_start=8.0)
    assert dist == pytest.approx(20.0 ** 2 / 16.0, rel=1e-4)
    assert dur == pytest.approx((20.0 - 0.01) / 8.0, abs=1e-6)
    # from rest (t_start = 2.5 s) the car first drives off: the stop measured is the later one
    assert m.stopping_distance(t, x, y, v, t_start=2.5)[1] == pytest.approx(10.5 - 0.00125 - 2.5,
                                                                            abs=1e-6)
    assert m.mean_fully_developed_deceleration(t, x, y, v, 20.0) == pytest.approx(8.0, rel=1e-4)


def test_summary_resolves_the_scenarios_own_vehicle_file(tmp_path):
    """A scenario whose [vehicle] preset is a file beside it (steering ratio 12): summary()
    finds it through the recorded scenario path, so the steering-wheel angle is the road
    wheel angle times 12."""
    from vehicle import paths

    car = (paths.presets_dir() / "sedan.toml").read_text().replace(
        "ratio = 16.0", "ratio = 12.0")
    assert "ratio = 12.0" in car
    (tmp_path / "car.toml").write_text(car)
    text = """
[scenario]
name = "own_car"
duration = 4.0
[vehicle]
preset = "car.toml"
[driver]
speed_kmh = 50.0
steer = { type = "step", value = 0.02, rate = 1.0, t0 = 1.0 }
[metrics]
iso7401_step = true
"""
    (tmp_path / "s.toml").write_text(text)
    t = np.arange(0.0, 4.0, DT)
    u, yaw = _lag(t, 1.0, 0.1, 10.0, du=0.02)
    meta = {"scenario": {"raw": tomllib.loads(text), "path": str(tmp_path / "s.toml")}}
    s = m.summary(_full_result(t, meta=meta, steer=u, yaw_rate=yaw, ay=yaw * 14.0))
    assert s["iso7401_step.steering_wheel_angle_deg"] == pytest.approx(math.degrees(0.02 * 12),
                                                                       rel=1e-9)


def test_crossing_time_at_the_start_instant():
    """The level met exactly on the start sample (whatever the direction it came from), a
    crossing exactly at a start between samples, small same-sign values with either
    direction allowed (no crossing), and a flat top: the peak is its first sample."""
    t = np.array([0.0, 1.0, 2.0])
    assert m.crossing_time(t, [2.0, 1.0, 3.0], 1.0, start=1.0, rising=True) == 1.0
    assert m.crossing_time(t, [0.0, 1.0, 0.0], 0.5, start=0.5) == 0.5
    assert math.isnan(m.crossing_time(t, [0.2, 0.5, 0.8], 0.0))
    tt = np.arange(12) * 0.1
    u = np.r_[0.0, np.ones(11)]
    y = np.r_[0.0, 0.5, 0.95, 1.03, 1.03, 1.0, np.ones(6)]
    r = m.step_response(tt, u, y, t_steady=(0.6, 1.1))
    assert r["peak_response_time"] == pytest.approx(0.3 - r["t50"], abs=1e-12)
