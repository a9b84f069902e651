"""Cross-check of the analytic ride model (vehicle.analytic.ride) against the MuJoCo car:
natural frequencies from free responses, and the time histories over a full-width and a
split speed hump at 20 km/h.

Models compared (all from the same VehicleParams and tyre object as the MuJoCo car):
* ``plain``: the textbook 7-DOF model (the module's defaults);
* ``full``: plus the pendulum stiffness, the unsprung bodies' inertia and, where the tyres
  hold the contact points laterally, the sway DOF with the tyres' lateral relaxation
  (options ``gravity``, ``unsprung_inertia``, ``lateral``).

Frequencies (dampers and tyre damping zeroed by override, tyre low-speed slip damping too;
car at rest): each mode is excited by giving the MuJoCo car the model mode's velocity
pattern through ``sim.data.qvel`` after ``sim.reset(speeds=0)``; its frequency is the
least-squares fit of a sinusoid to the response projected on the mode (M-weighted). The
roll mode is measured twice: with the tyres' lateral force removed (cornering stiffness 1
N/rad: the body rolls about its own CG, as in the plain model), and with the real tyre,
whose lateral relaxation springs C_alpha / sigma (111 kN/m per wheel at rest) hold the
contact points, so roll couples with sway into two modes ("sway" 1.44 Hz, "roll" 5.6 Hz).
The plain model's roll is 2.74 Hz; MuJoCo's free-lateral roll is 2.52 Hz (-7.9 %): the
pendulum stiffness (-10 % of the roll stiffness, lever = the full CG height because the
contact point moves to the bottom of the tilted wheel) and the unsprung inertia (+6 %)
explain it to 0.1 %.

Humps: a 50 mm sinusoidal hump 3.7 m long, the UK round-top chord (docs/speed_humps.md): at
20 km/h it is crossed in 0.67 s, a 1.5 Hz excitation right at the body's heave and pitch
frequencies (1.42, 1.44 Hz), so it excites the body modes hardest, and its 3.7 m
wavelength is long against the tyre's contact patch, where the point-contact tyre of both
models holds (no enveloping). Then the seed's split hump: round-top 3.7 m x 75 mm under the
left track only (y >= 0.25 m; the right wheels at y = -0.69 m see a flat road). NRMSE =
RMS(MuJoCo - model) / max |model| over the event (front wheels 0.5 s before the hump to
2 s after the rear wheels leave it), the model at the constant commanded speed.
The plain model misses the split-hump roll (NRMSE ~14 %) and roll rate (~23 %); the
MuJoCo run with the tyres' lateral force removed matches the vertical-only model to a
few %, which locates the gap in the tyre-held lateral motion of the contact points (at
20 km/h the lateral tyre force lags by sigma / V = 0.08 s and acts mostly as a stiff
spring at the roll frequencies); the ``full`` model with the sway DOF meets the targets.

Not in either model: the speed controller and tyre longitudinal forces (the speed sags by
~2 % over the hump: a measured x(t) brings pitch NRMSE from ~4 % to ~1.5 %). Note: at the
default 1 ms timestep the MuJoCo car cruising on a flat road carries a 21 Hz oscillation of
the tyre longitudinal force (+-1.7 kN at the rear wheels, wheel speed +-18 %) that vanishes
at 0.5 ms or with ``tyre.transient = false``; it is far above the body modes and changes the
NRMSE here by < 1 % (a library matter, reported, not fixed here).
"""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from vehicle import names
from vehicle.analytic.ride import RideModel, nrmse
from vehicle.conventions import CORNERS, mps
from vehicle.drivers import Driver, cruise
from vehicle.road import Feature, Road

UNDAMPED = {"suspension.front.damping": 0.0, "suspension.rear.damping": 0.0,
            "tyre.fiala.vertical_damping": 0.0, "tyre.low_speed_damping": 0.0,
            "tyre.carcass_damping_ratio": 0.0}
NO_LATERAL_TYRE = {"tyre.fiala.calpha": 1.0}     # N/rad: lateral tyre force ~ 0
V = mps(20.0)
X0 = 10.0                                        # hump start [m]; the car starts at x = 0
SINE = Feature("sinusoidal", X0, 3.7, 0.05)
SPLIT = Feature("round_top", X0, 3.7, 0.075, y_min=0.25)
DURATION = 4.8
FULL = {"gravity": True, "unsprung_inertia": True}


# ------------------------------------------------------------------------------ helpers --
def _fit_frequency(t, y, f0):
    """Frequency [Hz] of the sinusoid (plus offset and drift) fitting y best near f0."""
    def residual(f):
        w = 2 * math.pi * f
        basis = np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t), t])
        coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
        return float(np.sum((basis @ coef - y) ** 2))

    grid = np.linspace(0.7 * f0, 1.3 * f0, 601)
    best = grid[int(np.argmin([residual(f) for f in grid]))]
    step = grid[1] - grid[0]
    return minimize_scalar(residual, bracket=(best - step, best, best + step)).x


def _measured_dofs(model, r):
    """The model's generalised displacements from MuJoCo channels."""
    z, th, ph = r["heave"], r["pitch"], r["roll"]
    cols = [z, th, ph] + [z - model.x[i] * th + model.y[i] * ph + r[f"travel_{c}"]
                          for i, c in enumerate(CORNERS)]
    if model.lateral:
        cols.append(r["y"] - r["y"][0])
    return np.column_stack(cols)


def _free_frequency(sim, model, mode, amplitude, duration):
    """MuJoCo frequency of ``mode``: start at rest in the static position with the mode's
    velocity pattern (dominant DOF amplitude ``amplitude`` m or rad), fit the response."""
    v = mode.shape
    v = np.real(v * np.exp(-1j * np.angle(v[np.argmax(np.abs(v))])))
    w = 2 * math.pi * mode.frequency_hz
    k = int(np.argmax(np.abs(v) * np.sqrt(np.diag(model.M))))
    vel = v / abs(v[k]) * amplitude * w
    sim.reset(speeds=0.0)
    m, d = sim.model, sim.data
    free = sim.car_index[0].free_dof
    d.qvel[free + 2] = vel[0]               # heave rate (world z)
    d.qvel[free + 4] = vel[1]               # pitch rate (body y: nose down +)
    d.qvel[free + 3] = vel[2]               # roll rate (body x: right side down +)
    if model.lateral:
        d.qvel[free + 1] = vel[7]           # sway rate (world y)
    for c, s in zip(CORNERS, model.travels(vel)):
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT,
                              names.full("car", c, names.SUSPENSION_JOINT))
        d.qvel[m.jnt_dofadr[j]] = s
    mujoco.mj_forward(m, d)
    r = sim.run(duration, Driver(), output_dt=0.002)
    X = _measured_dofs(model, r)
    eta = X @ (model.M @ v) / (v @ model.M @ v)
    return _fit_frequency(r["time"], eta, mode.frequency_hz)


# ----------------------------------------------------------------------------- fixtures --
@pytest.fixture(scope="module")
def frequencies(make_sim):
    """{label: (MuJoCo Hz, full model Hz, plain model Hz or None)}."""
    out = {}
    sim = make_sim(overrides=UNDAMPED)
    car = sim.cars[0]
    plain = RideModel(car.params, car.tyre)
    full = plain.variant(**FULL)
    pf = plain.frequencies()
    for mode in full.modes():
        if mode.label == "roll":
            continue
        hop = mode.frequency_hz > 5
        amp = 0.002 if hop else (0.005 if mode.label == "pitch" else 0.01)
        f = _free_frequency(sim, full, mode, amp, 1.5 if hop else 4.0)
        out[mode.label] = (f, mode.frequency_hz, pf[mode.label])
    # roll with the real tyre at rest: roll-sway modes of the lateral model. Amplitude
    # 0.2 mrad: the Fiala lateral force softens with slip (C tan a (1 - C |tan a| / (3 mu
    # Fz) ...)), so this mode's MuJoCo frequency falls with amplitude (-12 % at 10 mrad,
    # -1.3 % at 1 mrad, -0.1 % at 0.1 mrad); the linear model is the small-signal limit
    lat = full.variant(lateral=True)
    for mode in lat.modes(damped=True, speed=0.0):
        if mode.label in ("sway", "roll"):
            f = _free_frequency(sim, lat, mode, 2e-4, 4.0)
            out[f"{mode.label}_lateral"] = (f, mode.frequency_hz, None)
    # roll with the tyres' lateral force removed: the body rolls about its own CG
    sim2 = make_sim(overrides={**UNDAMPED, **NO_LATERAL_TYRE})
    car2 = sim2.cars[0]
    plain2 = RideModel(car2.params, car2.tyre)
    full2 = plain2.variant(**FULL)
    f = _free_frequency(sim2, full2, full2.mode("roll"), 0.01, 4.0)
    out["roll"] = (f, full2.mode("roll").frequency_hz, plain2.mode("roll").frequency_hz)
    return out


def _event_window(params, feature, t):
    start = (feature.x_start - params.a) / V - 0.5
    end = (feature.x_end + params.b) / V + 2.0
    return (t >= start) & (t <= end)


@pytest.fixture(scope="module")
def humps(make_sim):
    """{case: (MuJoCo result, {model name: model result at the MuJoCo times}, window)};
    model names with ``_xpath`` follow MuJoCo's measured CG x(t) instead of x = V t."""
    out = {}
    for case, feature, overrides in (("sine", SINE, None), ("split", SPLIT, None),
                                     ("split_no_lateral_tyre", SPLIT, NO_LATERAL_TYRE)):
        road = Road(features=(feature,))
        sim = make_sim(road, overrides=overrides)
        sim.reset(speeds=V)
        r = sim.run(DURATION, cruise(V), output_dt=0.005)
        car = sim.cars[0]
        plain = RideModel(car.params, car.tyre)
        models = {"plain": plain, "vertical": plain.variant(**FULL),
                  "full": plain.variant(**FULL, lateral=True)}
        t = r["time"]
        res = {}
        x_path = lambda time, r=r: np.interp(time, r["time"], r["x"])  # noqa: E731
        for name, model in models.items():
            for suffix, path in (("", None), ("_xpath", x_path)):
                m = model.simulate(road, V, DURATION, dt=0.001, x_path=path)
                res[name + suffix] = {k: np.interp(t, m["time"], m[k]) for k in m.names()}
        out[case] = (r, res, _event_window(car.params, feature, t))
    return out


def _nrmse(humps, case, model, channel):
    r, res, w = humps[case]
    return nrmse(res[model][channel][w], r[channel][w])


# -------------------------------------------------------------------------- frequencies --
@pytest.mark.parametrize("label", ["heave", "pitch", "hop_front", "hop_rear", "tramp_front",
                                   "tramp_rear"])
def test_vertical_mode_frequencies(frequencies, label):
    f_mj, f_full, f_plain = frequencies[label]
    # 3 % in frequency is 6 % in a modal stiffness: more than the models' known omissions,
    # less than a missing spring or mass. Both models meet it; the plain model's pitch is the
    # tightest (-2.7 %: the pendulum stiffness of the wheel-centre lever, -1 %, and the
    # tyres' longitudinal springs at rest, which the models lack)
    assert f_mj == pytest.approx(f_full, rel=0.03)
    assert f_mj == pytest.approx(f_plain, rel=0.03)


def test_roll_frequency_body_free_laterally(frequencies):
    f_mj, f_full, f_plain = frequencies["roll"]
    # 3 % (6 % in roll stiffness), met by the full model (0.1 %); the plain model is 7.9 % high
    # (module docstring), so its gap must be the two terms the full model adds: 1 %
    assert f_mj == pytest.approx(f_full, rel=0.03)
    assert f_full / f_plain == pytest.approx(f_mj / f_plain, abs=0.01)


@pytest.mark.parametrize("label", ["sway_lateral", "roll_lateral"])
def test_roll_sway_frequencies_with_tyres_holding_the_road(frequencies, label):
    f_mj, f_model, _ = frequencies[label]
    # 3 % (6 % in stiffness; the lateral model at rest: tyre relaxation springs)
    assert f_mj == pytest.approx(f_model, rel=0.03)


# -------------------------------------------------------------------------------- humps --
@pytest.mark.parametrize("model", ["plain", "full"])
@pytest.mark.parametrize("channel", ["heave", "pitch"])
def test_sinusoidal_hump_heave_pitch(humps, model, channel):
    # 10 % NRMSE: room for what neither model has (the speed sags ~2 % over the hump: plain
    # heave 2.4 %, pitch 4.9 %, mostly that), not for a missing mode (the plain model without
    # the tyre-held sway misses the split-hump roll by 14 %, its roll rate by 23 %)
    assert _nrmse(humps, "sine", model, channel) <= 0.10
    r, _, _ = humps["sine"]
    assert np.max(np.abs(r["roll"])) < 1e-9     # symmetric hump: no roll in MuJoCo either


@pytest.mark.parametrize("channel", ["heave", "pitch", "roll", "roll_rate"])
def test_split_hump(humps, channel):
    # 10 % NRMSE as above, for the full model (roll 1.4 %, roll rate 4.2 %); the plain
    # model misses roll and roll rate (module docstring), so it is not held to it here
    assert _nrmse(humps, "split", "full", channel) <= 0.10


@pytest.mark.parametrize("channel", ["roll", "roll_rate"])
def test_split_hump_gap_is_the_lateral_tyre(humps, channel):
    # Evidence for the diagnosis, on the measured x(t) (which removes the speed sag's
    # time shift): with the lateral tyre force removed from the MuJoCo car, the model
    # without the sway DOF matches (0.6 % roll, 1.3 % roll rate; 3 % bound); with the real
    # tyre it misses by 10 % and 21 % (asserted as over 5 times the former), and the sway
    # DOF closes the gap (0.6 %, 1.6 %; 3 % bound)
    removed = _nrmse(humps, "split_no_lateral_tyre", "vertical_xpath", channel)
    assert removed <= 0.03
    assert _nrmse(humps, "split", "vertical_xpath", channel) > 5 * removed
    assert _nrmse(humps, "split", "full_xpath", channel) <= 0.03


def test_split_hump_lifts_left_side(humps):
    r, res, w = humps["split"]
    # left track on the hump: positive roll first (ISO: right side down) in both
    k = int(np.argmax(np.abs(res["full"]["roll"])))
    assert res["full"]["roll"][k] > 0 and r["roll"][k] > 0
