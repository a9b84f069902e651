"""Every shipped vehicle preset, tested as MuJoCo Menagerie tests every model.

The preset list is read from the presets folder itself (vehicle.paths.preset_names), so a new
vehicle/presets/NAME.toml is tested here with no change to this file. Per preset:

* the file: every number carries a citation tag or [assumed], every tag other than [assumed]
  is introduced in the file's header; the file and its tyre file are shipped (package-data);
* at rest: sum of Fz = m g; the axle split from the sprung CG position (moment balance) plus
  the unsprung weights; left = right; the design ride height;
* free vertical vibration with the dampers removed: bounce and pitch frequencies identified
  from the free response against the half-car closed form (vehicle.derived) and against the
  same half car with the two terms it leaves out; wheel hop against the exact quarter car;
* one second of random steer, drive and brake (seeded) with each tyre model the preset ships,
  at speed and near standstill: no MuJoCo warning, no divergence;
* a slow steady turn at about 0.3 m/s^2: the understeer gradient against the linear bicycle
  model (vehicle.analytic.bicycle), with each tyre model;
* its Magic Formula file against closed forms of its own coefficients, the file's load range
  against the car's static loads, the preset's Fiala numbers against the file.

Independent references: closed forms (quarter car, half car, moment balance, bicycle model,
the MF 6.1 equations at zero slip written out here), the file's own text and pyproject.toml.
"""
from __future__ import annotations

import fnmatch
import json
import math
import re
import tomllib
from pathlib import Path

import mujoco
import numpy as np
import pytest

from vehicle import names, paths
from vehicle.analytic.bicycle import BicycleModel
from vehicle.cli import main
from vehicle.conventions import CORNER_AXLE, CORNERS, GRAVITY
from vehicle.derived import derive, half_car_frequencies, quarter_car_frequencies
from vehicle.drivers import Constant, Driver, OpenLoopTorque, SpeedPI, Steering, Step, Table
from vehicle.params import load_preset
from vehicle.simulate import Simulation, make_car
from vehicle.tyres.magic_formula import MagicFormulaTyre
from vehicle.tyres.tir import read_tir

ROOT = Path(__file__).resolve().parents[1]
PRESETS = paths.preset_names()
UNDAMPED = {"suspension.front.damping": 0.0, "suspension.rear.damping": 0.0}


def test_the_shipped_cars_are_there():
    # the three CommonRoad passenger cars (issue 17.5); more may follow without a change here
    assert {"sedan", "compact", "van"} <= set(PRESETS)


@pytest.fixture(scope="module", params=PRESETS)
def preset(request):
    return request.param


@pytest.fixture(scope="module")
def params(preset):
    return load_preset(preset)


def _tyre_models(p) -> list[str]:
    """The tyre models a preset ships: its own ``tyre.model`` and, when it names a .tir file,
    the Magic Formula model of that file (``--set tyre.model=magic_formula``)."""
    models = [p.tyre_model]
    if p["tyre.file"] and "magic_formula" not in models:
        models.append("magic_formula")
    return models


# which of _tyre_models: the preset's own (fast) and the other one it ships (slow)
TYRE_CHOICE = [pytest.param(0, id="own_tyre"),
               pytest.param(1, id="other_tyre", marks=pytest.mark.slow)]


def _tyre_model(p, choice: int) -> str:
    models = _tyre_models(p)
    if choice >= len(models):
        pytest.skip(f"{p.name} ships one tyre model ({models[0]})")
    return models[choice]


def _tir_path(p) -> Path:
    """The preset's .tir file, resolved by vehicle.params as for ``tyre.model = magic_formula``."""
    return p.with_overrides({"tyre.model": "magic_formula"}).tyre_file


# ------------------------------------------------------------------------------- the file --
_VALUE_LINE = re.compile(r"^\s*(\w+)\s*=\s*([-+0-9.eE]+)\s*(#.*)?$")


def test_every_number_is_cited_or_assumed(params):
    """Each ``key = number`` line carries a tag in its comment ([CR] ... or [assumed]); each
    tag but [assumed] is introduced in the header ("numbers marked [TAG]"). Exempt: the awd
    torque split of a car that is not awd (unused)."""
    text = params.source_path.read_text()
    header = text.split("\n[", 1)[0]
    untagged, tags = [], set()
    for num, line in enumerate(text.splitlines(), start=1):
        m = _VALUE_LINE.match(line)
        if not m:
            continue
        key, _, comment = m.groups()
        if key == "front_torque_fraction" and params["driveline.layout"] != "awd":
            continue
        found = re.findall(r"\[(\w+)\]", comment or "")
        if not found:
            untagged.append(f"{params.source_path.name}:{num}: {line.strip()}")
        tags.update(found)
    assert not untagged, "numbers without a citation or [assumed]:\n" + "\n".join(untagged)
    for tag in tags - {"assumed"}:
        assert f"marked [{tag}]" in header, f"tag [{tag}] is not introduced in the header"
    assert params["meta.source"], "meta.source must cite where the numbers come from"


def test_preset_and_tyre_file_are_shipped(params):
    """pyproject's package-data globs for vehicle.presets cover the file and its .tir."""
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    globs = pyproject["tool"]["setuptools"]["package-data"]["vehicle.presets"]
    files = [params.source_path]
    if params["tyre.file"]:
        files.append(_tir_path(params))
    for f in files:
        rel = f.resolve().relative_to(paths.presets_dir().resolve()).as_posix()
        assert any(fnmatch.fnmatch(rel, g) for g in globs), f"{rel} not in package-data {globs}"


# ------------------------------------------------------------------------------ at rest --
@pytest.fixture(scope="module")
def rest(preset):
    sim = Simulation(make_car(preset))
    sim.reset(speeds=0.0)
    return sim, sim.run(1.0, Driver(), output_dt=0.005)


def test_static_loads(rest):
    sim, r = rest
    p = sim.cars[0].params
    ms, muf, mur = p.sprung_mass, p.front.unsprung_mass, p.rear.unsprung_mass
    m = ms + 2 * muf + 2 * mur
    fz = {c: r[f"fz_{c}"][-1] for c in CORNERS}
    # the car starts in equilibrium at its design position (measured: 1e-15 on the shipped
    # presets). 1e-3 of the weight is 1.1-1.5 kg; 1e-3 of an axle load is the sprung CG
    # moved by 1.0-1.7 mm; 1 mm of travel is a tenth of what a 10 % error in a corner's
    # spring preload would give (0.1 F_s / k_s = 8-15 mm)
    assert sum(fz.values()) == pytest.approx(m * GRAVITY, rel=1e-3)
    # moment balance of the sprung mass about the axles plus the unsprung weights
    front = ms * GRAVITY * p.b / p.wheelbase + 2 * muf * GRAVITY
    rear = ms * GRAVITY * p.a / p.wheelbase + 2 * mur * GRAVITY
    assert fz["fl"] + fz["fr"] == pytest.approx(front, rel=1e-3)
    assert fz["rl"] + fz["rr"] == pytest.approx(rear, rel=1e-3)
    # a symmetric car: left = right to numerical precision (measured 2e-13)
    assert fz["fl"] == pytest.approx(fz["fr"], rel=1e-6)
    assert fz["rl"] == pytest.approx(fz["rr"], rel=1e-6)
    # the spring preloads carry the static loads at zero travel: the design ride height
    assert r["z"][-1] == pytest.approx(p.cg_height, abs=0.001)
    for c in CORNERS:
        assert abs(r[f"travel_{c}"][-1]) < 0.001, c
    assert r.meta["mujoco_warnings"] == {}


# ------------------------------------------------------------------------ free response --
@pytest.fixture(scope="module")
def undamped(preset):
    car = make_car(preset, overrides=UNDAMPED)
    car.tyre.vertical_damping = 0.0  # the tyre's own damping too, whatever the tyre model
    return Simulation(car)


def _joint_dof(sim, corner: str, joint: str) -> int:
    j = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_JOINT, names.full("car", corner, joint))
    return int(sim.model.jnt_dofadr[j])


def _identify_modes(t, x, v0) -> np.ndarray:
    """Natural frequencies [Hz] of x'' = -A x fitted to a free response ``x`` (n, 2) that
    starts at x = 0 with velocity ``v0``: x - v0 t = -A (double integral of x) + c t^2 / 2
    by least squares (integrating, not differentiating, keeps the wheel-hop ripple small;
    c takes up any offset of the equilibrium). Returns the eigenfrequencies, ascending."""
    dt = np.diff(t)[:, None]
    i1 = np.vstack([np.zeros(2), np.cumsum((x[1:] + x[:-1]) / 2 * dt, axis=0)])
    i2 = np.vstack([np.zeros(2), np.cumsum((i1[1:] + i1[:-1]) / 2 * dt, axis=0)])
    s = t - t[0]
    coef, *_ = np.linalg.lstsq(np.column_stack([i2, 0.5 * s * s]), x - np.outer(s, v0),
                               rcond=None)
    w2 = np.sort(np.linalg.eigvals(-coef[:2].T).real)
    return np.sqrt(w2) / (2 * math.pi)


def _half_car(p, tyre, complete: bool) -> np.ndarray:
    """Bounce and pitch frequencies [Hz] of the half car (axle ride rates: spring and tyre in
    series). ``complete`` adds what vehicle.derived.half_car_frequencies leaves out:

    * the sprung corner loads act through the wheel centres, which a pitch angle theta moves
      fore-aft by d theta (d: sprung CG height above the wheel centres), a moment
      sum(F_axle d) theta that lowers the pitch stiffness (the equivalent suspension's
      pitch counterpart of the ms g h of the roll gradient);
    * the unsprung masses: vertically each takes the share k_s / (k_s + k_t) of its
      corner's motion, fore-aft it moves with the body, d theta (less what the total
      momentum keeps back).
    """
    kt = tyre.vertical_stiffness
    rate = [2 * ax.spring_rate * kt / (ax.spring_rate + kt) for ax in p.axles]
    ms, iy, a, b = p.sprung_mass, p["mass.pitch_inertia"], p.a, p.b
    if not complete:
        return np.array(half_car_frequencies(rate[0], rate[1], ms, iy, a, b))
    d = derive(p, tyre)
    x = np.array([a, -b])
    lever = np.array([p.cg_height - ad.wheel_centre_height for ad in (d.front, d.rear)])
    load = np.array([2 * ad.sprung_corner_load for ad in (d.front, d.rear)])
    mu = np.array([2 * ax.unsprung_mass for ax in p.axles])
    share = np.array([ax.spring_rate / (ax.spring_rate + kt) for ax in p.axles])
    kf, kr = rate
    # coordinates z (up) and theta (pitch, nose down): corner motion z - x theta
    K = np.array([[kf + kr, -(kf * a - kr * b)], [-(kf * a - kr * b), kf * a * a + kr * b * b]])
    K[1, 1] -= np.sum(load * lever)
    mv = mu * share ** 2
    m_total = ms + mu.sum()
    M = np.array([[ms + mv.sum(), -np.sum(mv * x)],
                  [-np.sum(mv * x), iy + np.sum(mv * x * x) + np.sum(mu * lever ** 2)
                   - np.sum(mu * lever) ** 2 / m_total]])
    return np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * math.pi)


def test_bounce_and_pitch_frequencies_match_the_half_car(undamped):
    sim = undamped
    p, tyre = sim.cars[0].params, sim.cars[0].tyre
    sim.reset(speeds=0.0)
    ci = sim.car_index[0]
    v0 = np.array([0.1, 0.08])  # m/s up, rad/s nose down: both modes, about 15 mm and 10 mrad
    sim.data.qvel[ci.free_dof + 2], sim.data.qvel[ci.free_dof + 4] = v0
    # each wheel starts with its quasi-static share k_s / (k_s + k_t) of the body's motion
    # above it (the slide's rate is relative to the body), so the hop modes stay quiet
    kt = tyre.vertical_stiffness
    for i, c in enumerate(CORNERS):
        ax = p.axles[CORNER_AXLE[i]]
        v_corner = v0[0] - ax.x * v0[1]
        sim.data.qvel[_joint_dof(sim, c, names.SUSPENSION_JOINT)] = (
            -kt / (ax.spring_rate + kt) * v_corner)
    mujoco.mj_forward(sim.model, sim.data)
    r = sim.run(6.0, Driver(), output_dt=0.005)
    f = _identify_modes(r["time"], np.column_stack([r["z"] - p.cg_height, r["pitch"]]), v0)
    # 3 % against the closed form of vehicle.derived: it leaves out the pitch moment of the
    # corner loads and the unsprung masses, together -0.7 to -1.4 % on the shipped presets
    # (measured); 3 % is a 6 % error in an axle's ride rate or in the pitch inertia
    np.testing.assert_allclose(f, _half_car(p, tyre, complete=False), rtol=0.03)
    # 1 % with those two terms in (measured -0.5 to +0.6 %: the fit and the unsprung
    # masses' motion beyond their quasi-static share); 1 % is a 2 % error in a rate or inertia
    np.testing.assert_allclose(f, _half_car(p, tyre, complete=True), rtol=0.01)
    assert r.meta["mujoco_warnings"] == {}


def _dominant_frequency(t, x, lo: float, hi: float) -> float:
    """Frequency [Hz] of the largest spectral peak of ``x`` in (lo, hi): Hann window, zero
    padding, and a parabola through the log magnitudes of the three bins at the peak."""
    x = x - x.mean()
    n = 1 << 17
    spec = np.abs(np.fft.rfft(x * np.hanning(x.size), n))
    freq = np.fft.rfftfreq(n, t[1] - t[0])
    band = np.nonzero((freq > lo) & (freq < hi))[0]
    i = band[np.argmax(spec[band])]
    y0, y1, y2 = np.log(spec[i - 1:i + 2])
    return float(freq[i] + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2) * (freq[1] - freq[0]))


def test_wheel_hop_matches_the_quarter_car(undamped):
    sim = undamped
    p, tyre = sim.cars[0].params, sim.cars[0].tyre
    d = derive(p, tyre)
    sim.reset(speeds=0.0)
    # all four wheels upward relative to the body, in phase (the anti-roll bars stay idle)
    for c in CORNERS:
        sim.data.qvel[_joint_dof(sim, c, names.SUSPENSION_JOINT)] = 0.2
    mujoco.mj_forward(sim.model, sim.data)
    r = sim.run(2.0, Driver(), output_dt=0.001)
    for c, ax, ad in (("fl", p.front, d.front), ("rl", p.rear, d.rear)):
        _, f_hop = quarter_car_frequencies(ax.spring_rate, tyre.vertical_stiffness,
                                           ad.sprung_corner_mass, ax.unsprung_mass)
        # 1 %: the exact two-mass quarter car (measured +0.02 to +0.03 %); 1 % is a 2 % error
        # in the unsprung mass or a 2.3 % error in the tyre's vertical rate
        assert _dominant_frequency(r["time"], r[f"fz_{c}"], 5.0, 40.0) == pytest.approx(
            f_hop, rel=0.01), c


# ------------------------------------------------------------------------ random inputs --
def _random_driver(p, seed: int) -> Driver:
    """Steer over the full road-wheel range, drive and brake up to the car's limits (each
    off half of the time), new values every 0.1 s, linear in between."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 1.05, 0.1)

    def level(limit):
        return rng.uniform(0.0, 1.0, t.size) * limit * (rng.uniform(size=t.size) < 0.5)

    steer = rng.uniform(-1.0, 1.0, t.size) * p["steering.max_road_wheel_angle"]
    drive, brake = level(p["driveline.max_torque"]), level(p["brakes.max_torque"])
    return Driver(Steering(Table(t, steer)), OpenLoopTorque(Table(t, drive), Table(t, brake)))


@pytest.mark.parametrize("choice", TYRE_CHOICE)
def test_random_inputs_run_without_warning_or_divergence(params, choice):
    model = _tyre_model(params, choice)
    sim = Simulation(make_car(params.with_overrides({"tyre.model": model})))
    for speed, seed in ((25.0, 0), (25.0, 1), (3.0, 2)):
        case = f"{params.name}, {model}, {speed} m/s, seed {seed}"
        sim.reset(speeds=speed)
        r = sim.run(1.0, _random_driver(params, seed))   # raises SimulationDiverged
        assert r.meta["mujoco_warnings"] == {}, case
        for ch in ("x", "z", "roll", "pitch", "vx", "yaw_rate", "fz_fl", "fz_rr"):
            assert np.all(np.isfinite(r[ch])), (case, ch)
        # no divergence in the physical sense either: upright, on its wheels, no energy from
        # nowhere (speed below the start plus a second of full drive, generously)
        assert np.max(np.abs(r["roll"])) < 0.35 and np.max(np.abs(r["pitch"])) < 0.2, case
        assert np.max(np.abs(r["z"] - params.cg_height)) < 0.2, case
        assert np.max(np.abs(r["vx"])) < speed + 5.0, case


# ------------------------------------------------------------------- slow steady turn --
def _road_wheel_angle(sim, r, sel) -> float:
    """Mean actual steer angle [rad] of the front wheels over samples ``sel``: the steer
    joints of equivalent corners (the commanded angle less the steer equality's compliance
    under the aligning moments, about 2 % of K); a linkage front axle's ``steer`` channel."""
    if sim.cars[0].params.front.type in names.LINKAGE_TYPES:
        return float(r["steer"][sel].mean())
    qpos = r.states["qpos"][sel]
    adr = [sim.model.jnt_qposadr[mujoco.mj_name2id(
        sim.model, mujoco.mjtObj.mjOBJ_JOINT, names.full("car", c, names.STEER_JOINT))]
        for c in ("fl", "fr")]
    return float(qpos[:, adr].mean())


def _bicycle_conditions(p, model: str):
    """The car with the tyre model ``model``, its effects outside the bicycle model off:
    rolling resistance (its left-right difference under load transfer is a yaw moment against
    the turn: +0.05 to +0.09 deg/g on the shipped presets) and, for the Magic Formula, the
    camber force and moment of the wheels leaning with the body (LKYC = LKZC = 0; +0.03 to
    +0.10 deg/g)."""
    if model == "magic_formula":
        tir = read_tir(_tir_path(p)).with_values(LMY=0.0, LKYC=0.0, LKZC=0.0)
        q = p.with_overrides({"tyre.model": model})
        return make_car(q, tyre=MagicFormulaTyre(tir))
    return make_car(p, overrides={"tyre.model": model, f"tyre.{model}.rolling_resistance": 0.0})


@pytest.mark.parametrize("choice", TYRE_CHOICE)
def test_understeer_gradient_matches_the_bicycle_model(params, choice):
    """K = (delta - L r / vx) / ay from a steady turn at 20 m/s and about 0.3 m/s^2 (the
    steer ramped in at 0.1 rad/s, the speed held by a PI controller, the last second
    averaged), against the bicycle model's K with the tyre's cornering stiffness and
    pneumatic trail at the static loads. Measured +0.65 to +0.9 % with the Fiala tyre (its
    curve already bends at this ay: Fy = C alpha (1 - C |alpha| / (3 mu Fz) ...)) and -0.7 to
    +1.5 % with the Magic Formula files (ply-steer shift and Fx lever arm). 3 % of K is the
    CG moved by 4-10 mm, or one axle's cornering stiffness changed by 0.6-1.3 %."""
    speed, ay_target = 20.0, 0.3
    model = _tyre_model(params, choice)
    car = _bicycle_conditions(params, model)
    bm = BicycleModel.from_params(car.params, car.tyre)
    L = car.params.wheelbase
    delta = ay_target * (L + bm.understeer_gradient * speed ** 2) / speed ** 2
    sim = Simulation(car)
    sim.reset(speeds=speed)
    r = sim.run(5.0, Driver(Steering(Step(delta, 0.2, rate=0.1)), SpeedPI(Constant(speed))))
    sel = r["time"] > r["time"][-1] - 1.0
    ay, vx = r["ay"][sel].mean(), r["vx"][sel].mean()
    k = (_road_wheel_angle(sim, r, sel) - L * r["yaw_rate"][sel].mean() / vx) / ay
    assert 0.25 < ay < 0.35, (model, ay)
    assert k == pytest.approx(bm.understeer_gradient, rel=0.03), (
        f"{params.name}, {model}: K {math.degrees(k) * GRAVITY:.3f} deg/g, bicycle "
        f"{math.degrees(bm.understeer_gradient) * GRAVITY:.3f} deg/g")


# ------------------------------------------------------------------------- the tyre file --
def _c(tir, key: str) -> float:
    v = tir.get(key)
    return 1.0 if v is None and key.startswith("L") else float(v or 0.0)


def test_tyre_file_matches_closed_forms_of_its_coefficients(params):
    """At zero camber and the nominal pressure (dpi = 0), MF 6.1: Kya = PKY1 Fz0
    sin(PKY4 atan(Fz / (PKY2 Fz0))) LKY, Kxk = Fz (PKX1 + PKX2 dfz) exp(PKX3 dfz) LKX, peak
    mu = (PD1 + PD2 dfz) LMU (no vertical shifts), sigma = K / carcass stiffness,
    My = -R0 Fz0 (QSY1 + QSY3 |V/LONGVL| + QSY4 (V/LONGVL)^4) at Fz0; evaluated by the
    tyre model at 0.5 ... 2 FNOMIN."""
    if not params["tyre.file"]:
        pytest.skip(f"{params.name} names no .tir file")
    path = _tir_path(params)
    tir = read_tir(path)
    assert tir.version == "6.1", f"{path.name}: the closed forms here are MF 6.1's"
    t = MagicFormulaTyre(tir)
    fz0 = _c(tir, "FNOMIN") * _c(tir, "LFZO")
    assert _c(tir, "INFLPRES") == _c(tir, "NOMPRES")
    for key in ("PVX1", "PVX2", "PVY1", "PVY2", "PCFX1", "PCFX2", "PCFY1", "PCFY2"):
        assert _c(tir, key) == 0.0, f"{path.name}: {key} (the closed forms assume 0)"
    for fz in (0.5 * fz0, fz0, 1.5 * fz0, 2.0 * fz0):
        dfz = (fz - fz0) / fz0
        kya = (_c(tir, "PKY1") * fz0 * math.sin(_c(tir, "PKY4") * math.atan(
            fz / (_c(tir, "PKY2") * fz0))) * _c(tir, "LKY"))
        kxk = fz * (_c(tir, "PKX1") + _c(tir, "PKX2") * dfz) * math.exp(
            _c(tir, "PKX3") * dfz) * _c(tir, "LKX")
        # 0.1 %: the numerical slope at zero slip, 5e-4 rad beside a PHY1 shift
        assert t.cornering_stiffness(fz) == pytest.approx(-kya, rel=1e-3), fz
        assert t.slip_stiffness(fz) == pytest.approx(kxk, rel=1e-5), fz
        mux, muy = t.peak_friction(fz)
        # 1e-3: the peak of an 801-point slip sweep
        assert mux == pytest.approx((_c(tir, "PDX1") + _c(tir, "PDX2") * dfz)
                                    * _c(tir, "LMUX"), abs=1e-3), fz
        assert muy == pytest.approx((_c(tir, "PDY1") + _c(tir, "PDY2") * dfz)
                                    * _c(tir, "LMUY"), abs=1e-3), fz
        sk, sa = t.relaxation_lengths([fz])[0]
        assert sk == pytest.approx(kxk / _c(tir, "LONGITUDINAL_STIFFNESS"), rel=1e-9), fz
        assert sa == pytest.approx(abs(kya) / _c(tir, "LATERAL_STIFFNESS"), rel=1e-9), fz
    v0 = _c(tir, "LONGVL")
    for v in (5.0, 20.0, 40.0):
        my = -t.unloaded_radius * fz0 * _c(tir, "LMY") * (
            _c(tir, "QSY1") + _c(tir, "QSY3") * v / v0 + _c(tir, "QSY4") * (v / v0) ** 4)
        assert np.asarray(t.forces(fz0, 0.0, 0.0, 0.0, v)).reshape(-1)[3] == pytest.approx(
            my, rel=1e-9), v


def test_tyre_file_suits_the_car(params):
    """The car's static corner loads lie within 0.5-1.5 FNOMIN (the file is made for a car of
    this weight) and in FZMIN..FZMAX; at those loads Kya / Fz is 8-25 per rad and Kxk / Fz
    10-30 (passenger-car and van tyres), the peak friction 0.7-1.3, the relaxation lengths
    0.5-2.5 free radii."""
    if not params["tyre.file"]:
        pytest.skip(f"{params.name} names no .tir file")
    tir = read_tir(_tir_path(params))
    t = MagicFormulaTyre(tir)
    d = derive(params)
    for axle, fz in (("front", d.front.static_corner_load), ("rear", d.rear.static_corner_load)):
        assert 0.5 * t.fnomin <= fz <= 1.5 * t.fnomin, (axle, fz, t.fnomin)
        assert _c(tir, "FZMIN") < fz < _c(tir, "FZMAX"), axle
        assert 8.0 < t.cornering_stiffness(fz) / fz < 25.0, axle
        assert 10.0 < t.slip_stiffness(fz) / fz < 30.0, axle
        assert all(0.7 < mu < 1.3 for mu in t.peak_friction(fz)), axle
        sk, sa = t.relaxation_lengths([fz])[0]
        assert 0.5 * t.unloaded_radius < sk < 2.5 * t.unloaded_radius, axle
        assert 0.5 * t.unloaded_radius < sa < 2.5 * t.unloaded_radius, axle


def test_fiala_numbers_describe_the_same_tyre_as_the_file(params):
    """A preset with both a [tyre.fiala] section and a .tir file: the same free radius,
    vertical stiffness and width (so switching tyre.model keeps the car's ride height and
    ride); calpha within 5 % of the file's Kya at the mean static corner load m g / 4 and
    umax within 0.05 of its peak mu_y there (so it keeps the linear handling). The sedan's
    Fiala slip stiffness (30 x Fz) is stiffer than sedan.tir's (20 x Fz), so slip stiffness
    and relaxation lengths are not compared."""
    if params.tyre_model != "fiala" or not params["tyre.file"]:
        pytest.skip(f"{params.name}: not a Fiala preset with a .tir file")
    f = params.raw["tyre"]["fiala"]
    t = MagicFormulaTyre.from_file(_tir_path(params))
    assert f["unloaded_radius"] == t.unloaded_radius
    assert f["vertical_stiffness"] == t.vertical_stiffness
    assert f["width"] == t.width
    fz = derive(params).total_mass * GRAVITY / 4
    assert f["calpha"] == pytest.approx(t.cornering_stiffness(fz), rel=0.05)
    assert f["umax"] == pytest.approx(t.peak_friction(fz)[1], abs=0.05)


# Design targets stated in the header of each of the project's own tyre files: FNOMIN [N],
# Kya / Fz [1/rad] and Kxk / Fz at FNOMIN, peak mu_x and mu_y at FNOMIN, relaxation lengths
# sigma_kappa and sigma_alpha at FNOMIN [m].
DESIGN_TARGETS = {
    "sedan.tir": (4000.0, 17.0, 20.0, 1.10, 1.00, 0.40, 0.4533),
    "compact.tir": (3000.0, 15.0, 18.0, 1.05, 0.95, 0.30, 0.40),
    "van.tir": (4000.0, 13.0, 16.0, 0.95, 0.90, 0.256, 0.325),
}


@pytest.mark.parametrize("name", sorted(DESIGN_TARGETS))
def test_project_tyre_files_meet_their_design_targets(name):
    fnomin, kya, kxk, mux, muy, sk, sa = DESIGN_TARGETS[name]
    t = MagicFormulaTyre.from_file(paths.presets_dir() / name)
    assert t.fnomin == fnomin
    assert t.cornering_stiffness(fnomin) / fnomin == pytest.approx(kya, rel=1e-3)
    assert t.slip_stiffness(fnomin) / fnomin == pytest.approx(kxk, rel=1e-5)
    assert t.peak_friction(fnomin) == pytest.approx((mux, muy), abs=1e-3)
    assert tuple(t.relaxation_lengths([fnomin])[0]) == pytest.approx((sk, sa), rel=1e-3)


def test_van_tyre_is_stiffer_and_carries_more_than_the_car_tyres():
    """The van's C-load tyre: higher nominal load and vertical stiffness than the compact's,
    more cornering stiffness in N/rad at its nominal load, and it holds it to a higher load."""
    van, compact = (MagicFormulaTyre.from_file(paths.presets_dir() / f"{n}.tir")
                    for n in ("van", "compact"))
    assert van.fnomin > compact.fnomin
    assert van.vertical_stiffness > compact.vertical_stiffness
    assert van.cornering_stiffness(van.fnomin) > compact.cornering_stiffness(compact.fnomin)
    # the load of peak cornering stiffness: PKY2 x FNOMIN
    loads = np.linspace(1000.0, 12000.0, 45)
    peak = [loads[np.argmax([t.cornering_stiffness(f) for f in loads])] for t in (van, compact)]
    assert peak[0] > peak[1]


# ------------------------------------------------------------------------ the command line --
def test_vehicle_info_and_tyre_commands(params, capsys):
    assert main(["info", params.name, "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    m = params.sprung_mass + 2 * (params.front.unsprung_mass + params.rear.unsprung_mass)
    assert info["preset"] == params.name
    assert info["total_mass"] == pytest.approx(m, rel=1e-12)
    if params["tyre.file"]:
        tir = read_tir(_tir_path(params))
        fz0 = _c(tir, "FNOMIN")
        assert main(["tyre", str(_tir_path(params)), "--fz", str(fz0), "--stiffness",
                     "--json"]) == 0
        out = json.loads(capsys.readouterr().out)
        kya = _c(tir, "PKY1") * fz0 * math.sin(_c(tir, "PKY4") * math.atan(1 / _c(tir, "PKY2")))
        # MFeval's signed stiffnesses at the file's own conditions (its side, LONGVL)
        assert out["Kya_N_per_rad"] == pytest.approx(kya, rel=1e-3)
        assert out["Kxk_N"] == pytest.approx(_c(tir, "PKX1") * fz0, rel=1e-5)


def test_run_a_shipped_scenario_with_another_preset(tmp_path):
    """`vehicle run SCENARIO --vehicle PRESET --set ...`: the scenario's manoeuvre with
    another car, the overrides applied to that car."""
    other = next(n for n in PRESETS if n != "sedan")
    out = tmp_path / "run"
    assert main(["run", "straight_72kmh", "--out", str(out), "--vehicle", other,
                 "--set", "suspension.rear.anti_roll_bar_rate=1234"]) == 0
    meta = json.loads((out / "meta.json").read_text())
    assert meta["vehicle"]["meta"]["name"] == other
    assert meta["vehicle"]["suspension"]["rear"]["anti_roll_bar_rate"] == 1234.0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["distance_m"] == pytest.approx(100.0, rel=0.01)  # 5 s at 20 m/s
    assert main(["run", "straight_72kmh", "--out", str(tmp_path / "bad"), "--vehicle",
                 other + "x"]) == 2
