"""Frequency responses and closed-form RMS of the linear ride model (vehicle.analytic.ride)
against its own time-domain integration, and their limits and symmetries.

Independent references: the model's state equation integrated exactly for a sinusoidal
road (first-order hold, matrix exponential), fitted by least squares; the long-wave
limits of a car on a road (the body follows, the suspension does not move); the variance
of the model's time response over one full period of a generated road (the random-phase
series has exactly the class PSD per line, vehicle.roughness), against the integral of
|H|^2 S over the band.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from vehicle import comfort
from vehicle.analytic.ride import RideModel
from vehicle.conventions import CORNERS
from vehicle.road import Road
from vehicle.roughness import Roughness

V = 60 / 3.6
OUTPUTS = ["heave", "pitch", "roll", "fz_fl", "fz_rr", "travel_fl", "travel_rl"]


@pytest.fixture(scope="module")
def sedan(sedan_tyre):
    p, tyre = sedan_tyre
    return {"plain": RideModel(p, tyre),
            "full": RideModel(p, tyre, gravity=True, unsprung_inertia=True, lateral=True,
                              yaw=True, longitudinal=True, crossfall=True,
                              driver_preview=10.0)}


def _fit(t, y, w):
    """H with y = Re(H e^{jwt}) + offset + drift (least squares)."""
    basis = np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t), t - t.mean()])
    (c, s, _, _), *_ = np.linalg.lstsq(basis, y, rcond=None)
    return complex(c, -s)


@pytest.mark.parametrize("name", ["plain", "full"])
@pytest.mark.parametrize("f", [0.8, 1.5, 11.0])
def test_frequency_response_is_the_steady_state_of_the_state_equation(sedan, name, f):
    """A sine under the front-left wheel only: the steady response of the integrated
    state equation equals H(jw) (0.3 %, 0.3 deg: fitting over whole periods)."""
    model = sedan[name]
    w = 2 * math.pi * f
    periods = 40 if f < 5 else 200
    dt = 1.0 / (f * 1000)      # the hold is exact for linear pieces: (w dt)^2 / 12 error
    t = np.arange(0, periods / f + dt / 2, dt)
    u = np.zeros((t.size, 10))
    u[:, 0] = 1e-3 * np.cos(w * t)
    u[:, 4] = -1e-3 * w * np.sin(w * t)
    u[:, 8] = u[:, 0]                        # paper law's rb: unused with the relative law
    X = model.integrate(t, u, speed=V)
    r = model.result(t, X, u, V * t, meta={"speed": V})
    H = model.wheel_frequency_response([f], OUTPUTS, V)[:, 0, 0]
    last = t >= t[-1] - 10 / f                # the last ten periods (transients gone)
    for o, h in zip(OUTPUTS, H):
        y = r[o] - (model.static_load[CORNERS.index(o[-2:])] if o.startswith("fz") else 0.0)
        got = _fit(t[last], y[last], w) / 1e-3
        assert abs(got) == pytest.approx(abs(h), rel=3e-3, abs=1e-9 * abs(H).max()), o
        if abs(h) > 1e-3 * np.abs(H).max():
            assert np.degrees(abs(np.angle(got / h))) < 0.3, o


def test_long_waves_the_body_follows_the_road(sedan):
    rough_in = Roughness(gd0=1e-4, road_class=None, coherence="in_phase", length=500)
    rough_anti = Roughness(gd0=1e-4, road_class=None, coherence="anti_phase", length=500)
    model = sedan["full"]
    f = [0.02]
    h = dict(zip(OUTPUTS, model.road_frequency_response(f, OUTPUTS, V, rough_in)[:, 0]))
    assert abs(h["heave"]) == pytest.approx(1.0, abs=0.02)
    for o in ("travel_fl", "travel_rl"):
        assert abs(h[o]) < 0.02
    assert abs(h["fz_fl"]) < 0.05 * model.kt
    assert abs(h["roll"]) < 1e-9                         # in-phase: no roll
    a = dict(zip(OUTPUTS, model.road_frequency_response(f, OUTPUTS, V, rough_anti)[:, 0]))
    assert abs(a["heave"]) < 1e-9 and abs(a["pitch"]) < 1e-9     # anti-phase: roll only
    # the plain model's body rolls with the road: left up by 1, right down by 1 -> 2 / track
    # (ISO: positive); with gravity and the crossfall the weight's component down the
    # slope rolls it further (m g h / K_roll, less the pendulum: the full model)
    t = model.params.front.track
    p = dict(zip(OUTPUTS, sedan["plain"].road_frequency_response(f, OUTPUTS, V,
                                                                 rough_anti)[:, 0]))
    assert p["roll"].real == pytest.approx(2 / t, rel=0.01)
    assert a["roll"].real > 1.05 * 2 / t


def test_seat_acceleration_is_the_second_derivative(sedan):
    model = sedan["plain"]
    f = np.array([0.7, 2.0, 9.0])
    seat = comfort.SeatPoint()
    r = seat.body_offset(model.params)
    H = model.wheel_frequency_response(f, ["heave", "pitch", "roll", "seat_acceleration"], V)
    z = H[0] - r[0] * H[1] + r[1] * H[2]
    assert np.allclose(H[3], -(2 * np.pi * f) ** 2 * z, rtol=1e-9)


@pytest.mark.parametrize("coherence", ["isotropic", "anti_phase"])
def test_closed_form_rms_is_the_model_time_response(sedan_tyre, coherence):
    """Over one whole period of a generated road the model's time-domain RMS equals the
    closed form (integral of |H|^2 S) within 1 %: the per-line power is exact."""
    p, tyre = sedan_tyre
    model = RideModel(p, tyre, gravity=True, unsprung_inertia=True, longitudinal=True)
    period = 300.0
    rough = Roughness("C", coherence=coherence, length=period + 80.0, period=period,
                      track=p.front.track, seed=7, n_max=4.0, x_start=0.0)
    road = Road(roughness=rough)
    lead = 3.0                                           # s for the transient to decay
    # start with the rear axle past the fade-in: x_cg from fade + b
    x0 = rough.fade + p.b
    dt = 0.002
    r = model.simulate(road, V, lead + period / V, dt=dt, x0=x0)
    t = r["time"]
    win = t >= lead
    win &= t < lead + period / V
    outs = ["fz_fl", "fz_rr", "travel_fl", "travel_rl", "heave", "pitch", "roll"]
    closed = model.rms_over_road(outs, V, rough)
    for o in outs:
        y = r[o][win]
        got = float(np.sqrt(np.mean((y - y.mean()) ** 2)))
        if coherence == "anti_phase" and o in ("heave", "pitch"):
            assert got < 1e-6 * closed["roll"] * 1000     # symmetric car: no heave, pitch
            continue
        assert got == pytest.approx(closed[o], rel=0.01), o


def test_options_are_checked(sedan_tyre):
    p, tyre = sedan_tyre
    with pytest.raises(ValueError, match="yaw option needs lateral"):
        RideModel(p, tyre, yaw=True)
    with pytest.raises(ValueError, match="crossfall option needs lateral"):
        RideModel(p, tyre, crossfall=True)
    with pytest.raises(ValueError, match="driver_preview"):
        RideModel(p, tyre, lateral=True, driver_preview=10.0)
    with pytest.raises(ValueError, match="speed > 0"):
        RideModel(p, tyre, longitudinal=True).state_space(0.0)


def test_ride_metric_on_known_signals(sedan_tyre):
    """vehicle.manoeuvres.ride on synthetic channels: a 4 Hz vertical sine of the body,
    tyre loads and travels with known r.m.s. (ISO 2631-1 Wk gain from vehicle.comfort)."""
    from vehicle.manoeuvres import ride as ride_metric
    from vehicle.results import Result

    p, _ = sedan_tyre
    dt, f, amp = 0.002, 4.0, 2e-3
    t = np.arange(0.0, 30.0, dt)
    w = 2 * math.pi * f
    s = np.sin(w * t)
    ch = {"time": t, "x": 20.0 * t, "vx": np.full_like(t, 20.0), "z": 0.6 + amp * s,
          "yaw": 0 * t, "pitch": 0 * t, "roll": 0 * t}
    for i, c in enumerate(CORNERS):
        ch[f"fz_{c}"] = 3000.0 + (100.0 + 10 * i) * s
        ch[f"travel_{c}"] = 0.004 * s
    out = ride_metric.evaluate(Result(channels=ch, meta={"vehicle": p.raw}), x_from=100.0,
                               x_to=500.0)
    a_w = abs(comfort.response(f, "Wk")) * amp * w * w / math.sqrt(2)
    assert out["seat_a_w_m_per_s2"] == pytest.approx(a_w, rel=0.01)
    assert out["seat_vdv_m_per_s1_75"] == pytest.approx(
        (3 / 8 * (math.sqrt(2) * a_w) ** 4 * out["duration_s"]) ** 0.25, rel=0.01)
    assert out["dynamic_load_ratio_fl"] == pytest.approx(100 / math.sqrt(2) / 3000, rel=1e-3)
    assert out["dynamic_load_ratio_max"] == pytest.approx(130 / math.sqrt(2) / 3000, rel=1e-3)
    assert out["travel_rms_rl_mm"] == pytest.approx(4 / math.sqrt(2), rel=1e-3)
    assert out["wheel_lift"] == []
    with pytest.raises(ValueError, match="does not cover"):
        ride_metric.evaluate(Result(channels=ch, meta={"vehicle": p.raw}), x_from=1e4)
