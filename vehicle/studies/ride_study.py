"""Ride over random roads: frequency responses of the MuJoCo car against the linear ride
model (vehicle.analytic.ride), and comfort and road holding against speed, road class,
anti-roll bar and damping, each MuJoCo figure next to the model's closed form.

    from vehicle.studies import ride_study
    study = ride_study.run()                       # a few minutes; quick=True: about one
    ride_study.write_report(study, "out/ride")     # report.md, summary.json, PNGs

Frequency responses (:func:`measure_frf`)
-----------------------------------------
The car drives straight at ``FRF_SPEED_KMH`` over a road made for the purpose
(vehicle.roughness, Gd(n0) = 256e-6 m^3, w = 2, spatial band 0.3 / V .. 60 / V cycles/m):

* ``in_phase``: both tracks the same (z_R = z_L);
* ``anti_phase``: z_R = -z_L;
* ``single_track``: the left track only, the right one smooth;

every input reaching the rear wheels L / V after the front ones (a road, not a four-post
rig). Input: the road height the tyre kernel reads under the front-left wheel centre
(replayed from the recorded states). Outputs: heave, pitch, roll, the seat's vertical
acceleration (the H1 of the seat point's exact vertical velocity times j w), the dynamic
tyre loads and travels fl, rl (the seat's velocity advanced by half a timestep: MuJoCo's
velocity at a sample is the mean over the step just taken). H1 = G_xy / G_xx and the coherence, Welch with Hann
windows of ``FRF_SEGMENT`` s, 50 % overlap. The model: ``reference_model`` (gravity,
unsprung inertia, lateral with yaw, the tyres' aligning moments and the wheels' spin
gyroscope, the crossfall's tilted normal, longitudinal with the driver's speed control
and, on the roads that need steering, the path follower linearised, sampled as the run
samples it and steering through the steer servo's lag; its lateral tyres linearised at the slip
level the road gives), its :func:`~vehicle.analytic.ride.road_frequency_response` at the
run's mean speed. Targets: |H| within 5 % and phase within 5 deg, 0.5-20 Hz, wherever
the coherence exceeds 0.95, except in the wheelbase filter's notches
(:func:`notch_lines`: lines where the model's |H| falls below a quarter of its largest
value within a third of an octave), which are reported separately: there the front and
rear contributions cancel and what is left is second-order.

What the anti-phase and one-track roads needed (below about 6.5 Hz, where roll couples
with sway and yaw through the tyres' lateral forces, vehicle.analytic.ride's options):
the crossfall's tilted normal acting at the contact point (ground level), the wheels'
spin gyroscope, the aligning moments, the sampled driver and the steer servo's lag,
and the lateral tyre at the road's slip level. Each was found by a MuJoCo experiment
against the model with and without it (tests/test_ride_random.py's docstring lists
them). Measured at 60 km/h, 300 s per road, worst line over 0.5-6.5 Hz (coherence above
0.95, notches apart), MuJoCo against the model without them (main before this work: no
servo, gyroscope, aligning moments or slip level, crossfall through the wheel centre) /
with them:

    anti-phase    roll -11.4 / -1.6 %, rear tyre load -23.9 / -2.7 %, rear travel
                  -27.8 / +3.2 %, front tyre load -12.4 / -2.7 %; phase 10.7 / 2.3 deg
    one track     roll -10.3 / -1.6 %, rear tyre load -14.9 / -2.5 %, rear travel
                  -14.6 / -2.8 %, front tyre load -11.0 / -2.3 %; phase 5.8 / 1.5 deg

Above 6.5 Hz the lateral terms do not matter; what was left there (2-4.5 % at 14-20 Hz,
the same over every road, and the seat acceleration's phase, -w h / 2) is MuJoCo's
integration at the 1 ms step: its implicit suspension dampers act as c h / 2 of inertia on
each travel (RideModel's ``integrator_step``, in the reference model) and its recorded
velocities are half a step behind its positions (:func:`compare_frf` advances the seat's).
With both, every output of the three cases is within 1.5 % and 1.2 deg above 6.5 Hz but
pitch (3.5 %). Also measured over the anti-phase road (worst output below 6.5 Hz): the
sedan at 40 km/h 5.1 %, at 90 km/h 4.4 %; the van 5.2 % (its worst lines 2 sigma of the
H1 random error from the model); the sedan on its Magic Formula tyre 4.8 % (21 % without
the camber terms). The model with the sedan's measured steer as its input gives MuJoCo's
yaw, sway and roll within 1 % at 0.5-3 Hz; what the closed loop adds near the
driver-vehicle sway mode (0.5-0.65 Hz, damping ratio 0.2-0.5) is the rest.

:func:`run_frf` makes the MuJoCo run and :func:`compare_frf` sets any model against it,
so one run serves several models (tests/test_ride_random.py drops each term in turn).

Comfort and road holding (:func:`rms_table`)
--------------------------------------------
Over ISO 8608 roads with the isotropic coherence (period ``RMS_PERIOD`` m), the seat's
Wk-weighted a_w (ISO 2631-1), the VDV, the dynamic tyre load r.m.s. over the static load
and the suspension travel r.m.s., each: the model's closed form (the integral of |H|^2 S
over the road's band, vehicle.analytic.ride.rms_over_road; VDV = (3 T)^(1/4) a_w for a
Gaussian process, ISO 2631-1's eVDV = 1.4 a_w T^(1/4) printed beside it) and MuJoCo's time
average over whole road periods (so that the random-phase road's cross terms vanish and
the two compare without statistical scatter). Several cars (speeds, or parameter
variants) run as one fleet on one road.
"""
from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from vehicle import comfort, names, spectral
from vehicle.conventions import CORNERS, mps
from vehicle.roughness import Roughness

FRF_SPEED_KMH = 60.0
FRF_DURATION = 300.0          # s per road
FRF_SEGMENT = 16.0            # s, Welch segments (0.0625 Hz lines)
FRF_BAND = (0.5, 20.0)        # Hz
FRF_GD0 = 256e-6              # m^3 (ISO 8608 class C level)
FRF_CASES = ("in_phase", "anti_phase", "single_track")
FRF_OUTPUTS = ("heave", "pitch", "roll", "seat_acceleration", "fz_fl", "fz_rl", "travel_fl",
               "travel_rl")
#: per case, the outputs the road excites (a symmetric car on an in-phase road does not
#: roll; on an anti-phase one it neither heaves nor pitches)
CASE_OUTPUTS = {"in_phase": tuple(o for o in FRF_OUTPUTS if o != "roll"),
                "anti_phase": tuple(o for o in FRF_OUTPUTS if o not in ("heave", "pitch")),
                "single_track": FRF_OUTPUTS}
COHERENCE_MIN = 0.95
MAG_TOL, PHASE_TOL_DEG = 0.05, 5.0
OUTPUT_DT = 0.005             # s: the FRF band ends at 20 Hz, the road's at 60 Hz
RMS_OUTPUT_DT = 0.002         # s: the RMS runs' output (and driver) interval
RMS_PERIOD = 400.0            # m, period of the RMS roads
RMS_SETTLE = 4.0              # s before the first whole period
RMS_CLASSES = ("A", "B", "C", "D", "E")
RMS_SPEEDS_KMH = (30.0, 50.0, 80.0, 110.0, 130.0)
MUJOCO_RMS = {"B": (50.0, 80.0, 110.0), "C": (50.0, 80.0)}
SWEEP_CLASS, SWEEP_SPEED_KMH = "C", 80.0
BAR_SCALES = (0.0, 0.5, 1.0, 2.0)
DAMPER_SCALES = (0.5, 1.0, 1.5, 2.0)
RMS_OUTPUTS = ("seat_acceleration",) + tuple(f"fz_{c}" for c in CORNERS) + tuple(
    f"travel_{c}" for c in CORNERS)


def reference_model(params, tyre, speed: float, steering: bool = True,
                    driver_sample: float = OUTPUT_DT, road: Roughness | None = None,
                    timestep: float = 0.001):
    """The linear model the MuJoCo runs are compared with (module docstring): every
    option of vehicle.analytic.ride that the MuJoCo car has (gravity, unsprung inertia,
    lateral and yaw with the tyres' aligning moments and the wheels' spin gyroscope,
    crossfall, longitudinal with the speed controller); with ``steering`` the path
    follower of the runs (vehicle.drivers.PathFollower's default pure pursuit, preview
    max(min_preview, preview_time V)) linearised at ``speed``, sampled every
    ``driver_sample`` s (the run's output interval) and steering through the steer servo's lag.
    ``road``: linearise the lateral tyres at the slip level they reach over it
    (RideModel.linearised_for_road). ``timestep``: the MuJoCo runs' step, whose implicit
    suspension damping adds c h / 2 of inertia to each travel (RideModel's
    ``integrator_step``; 0 for the continuous car)."""
    from vehicle.analytic.ride import RideModel
    from vehicle.drivers import PathFollower

    steer = {}
    if steering:
        f = PathFollower.__dataclass_fields__
        steer = dict(driver_preview=max(f["min_preview"].default,
                                        f["preview_time"].default * speed),
                     steering_lag=True, driver_sample=driver_sample)
    model = RideModel(params, tyre, gravity=True, unsprung_inertia=True, lateral=True,
                      yaw=True, longitudinal=True, crossfall=True, gyroscopic=True,
                      aligning=True, camber=True, integrator_step=timestep, **steer)
    return model.linearised_for_road(speed, road) if road is not None else model


def frf_road(case: str, speed: float, duration: float, track: float, seed: int = 2,
             gd0: float = FRF_GD0) -> Roughness:
    """The road of one FRF case (module docstring), long enough for ``duration`` s."""
    kw = {"in_phase": dict(coherence="in_phase"),
          "anti_phase": dict(coherence="anti_phase"),
          "single_track": dict(coherence="in_phase", right_class="none")}
    if case not in kw:
        raise ValueError(f"FRF case {case!r}: one of {', '.join(FRF_CASES)}")
    return Roughness(road_class=None, gd0=gd0, length=speed * duration + 40.0, x_start=5.0,
                     track=track, n_min=0.3 / speed, n_max=60.0 / speed, seed=seed,
                     **kw[case])


def wheel_road_heights(sim, result, car: int = 0) -> np.ndarray:
    """(n, 4) road heights the tyre kernel reads under each wheel centre of car ``car``,
    from the recorded states (kinematics replayed)."""
    import vehicle.contact as vc

    m = sim.model
    d = mujoco.MjData(m)
    prefix = sim.cars[car].name
    ups = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, names.full(prefix, c, names.UPRIGHT))
           for c in CORNERS]
    fw, ro = sim.pipeline.fw, int(sim.pipeline.iw[vc.H_ROAD])
    qpos = result.states["qpos"]
    out = np.empty((len(qpos), 4))
    for k, q in enumerate(qpos):
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        for i, b in enumerate(ups):
            out[k, i] = vc.road_height(fw, ro, d.xpos[b, 0], d.xpos[b, 1])[0]
    return out


def notch_lines(f: np.ndarray, h_model: np.ndarray) -> np.ndarray:
    """Lines in a notch of the model's response: |H| below a quarter of its largest
    value within a third of an octave either side."""
    mag = np.abs(h_model)
    out = np.zeros(f.size, bool)
    for k, fk in enumerate(f):
        near = (f >= fk / 2 ** (1 / 3)) & (f <= fk * 2 ** (1 / 3))
        out[k] = mag[k] < 0.25 * mag[near].max()
    return out


@dataclass
class FRFChannel:
    f: np.ndarray
    h: np.ndarray            # MuJoCo H1 (per m of road under the front-left wheel)
    coherence: np.ndarray
    h_model: np.ndarray
    random_error: np.ndarray  # expected normalised random error of |H1|
    notch: np.ndarray

    @property
    def magnitude_error(self) -> np.ndarray:
        return np.abs(self.h) / np.abs(self.h_model) - 1

    @property
    def phase_error_deg(self) -> np.ndarray:
        return np.degrees(np.angle(self.h / self.h_model))

    def summary(self) -> dict:
        ok = (self.coherence > COHERENCE_MIN) & ~self.notch
        nt = (self.coherence > COHERENCE_MIN) & self.notch
        me, pe = np.abs(self.magnitude_error), np.abs(self.phase_error_deg)

        def worst(sel, err):
            if not sel.any():
                return None, None
            k = int(np.argmax(np.where(sel, err, -1)))
            return float(err[k]), float(self.f[k])

        m, fm = worst(ok, me)
        p, fp = worst(ok, pe)
        mn, fmn = worst(nt, me)
        return {"lines": int(self.f.size), "coherent_lines": int(ok.sum()),
                "notch_lines": int(self.notch.sum()),
                "max_magnitude_error": m, "at_hz": fm, "max_phase_error_deg": p,
                "phase_at_hz": fp, "min_coherence": float(self.coherence.min()),
                "median_coherence": float(np.median(self.coherence)),
                "notch_max_magnitude_error": mn, "notch_at_hz": fmn,
                "meets_target": bool(ok.any() and m <= MAG_TOL and p <= PHASE_TOL_DEG)}


#: entries of a measure_frf result that are objects, not figures (left out of summary.json)
FRF_OBJECTS = ("channels", "model", "roughness", "run")


#: the recorded channels an FRF run keeps besides FRF_OUTPUTS (the lateral motion, to
#: compare other outputs of the model against the same run)
FRF_RECORDED = ("y", "yaw", "steer", "steer_command", "vx") + tuple(
    f"fy_{c}" for c in CORNERS) + tuple(f"fz_{c}" for c in CORNERS) + tuple(
    f"travel_{c}" for c in CORNERS)


@dataclass
class FRFRun:
    """One MuJoCo run of an FRF case: ``zr`` (n, 4) the road heights under the wheel
    centres, ``channels`` the recorded outputs (FRF_OUTPUTS and FRF_RECORDED, with
    ``seat_velocity`` the seat point's vertical velocity), all after RMS_SETTLE s, sampled
    at ``fs`` Hz; the car's ``params`` and ``tyre``, the ``roughness``."""

    case: str
    params: object
    tyre: object
    roughness: Roughness
    fs: float
    zr: np.ndarray
    channels: dict
    mean_speed: float
    lateral_excursion_m: float
    build_s: float
    run_s: float
    settings: dict = field(default_factory=dict)


def run_frf(case: str, speed_kmh: float = FRF_SPEED_KMH, duration: float = FRF_DURATION,
            seed: int = 2, timestep: float = 0.001, vehicle="sedan",
            overrides=None) -> FRFRun:
    """The MuJoCo run of one FRF case (module docstring): the car at ``speed_kmh`` over
    :func:`frf_road`, steered by the path follower on the straight line y = 0 wherever the
    road is not symmetric, its speed held by the PI controller."""
    from vehicle.drivers import Constant, Driver, PathFollower, Polyline, SpeedPI, Steering
    from vehicle.road import Road
    from vehicle.simulate import Simulation, make_car

    V = mps(speed_kmh)
    car = make_car(vehicle, overrides)
    rough = frf_road(case, V, duration, car.params.front.track, seed)
    road = Road(roughness=rough, length=rough.x_end + 50.0)
    t0 = time.perf_counter()
    sim = Simulation(car, road, timestep)
    build_s = time.perf_counter() - t0
    sim.reset(speeds=V)
    steer = PathFollower.for_vehicle(car.params, Polyline([-10.0, 1e6], [0.0, 0.0])) \
        if case_steers(case) else Steering(Constant(0.0))
    r = sim.run(duration, Driver(steer, SpeedPI(Constant(V))), output_dt=OUTPUT_DT)
    run_s = time.perf_counter() - t0 - build_s
    zr = wheel_road_heights(sim, r)
    seat = comfort.seat_acceleration(r, sim)
    t = r["time"]
    sel = t > RMS_SETTLE
    keep = {o: np.asarray(r[o])[sel].copy() for o in FRF_OUTPUTS + FRF_RECORDED
            if o != "seat_acceleration" and o in r.channels}
    keep["seat_velocity"] = seat["vel"][sel, 2].copy()
    return FRFRun(case, car.params, car.tyre, rough, 1.0 / float(np.median(np.diff(t))),
                  zr[sel].copy(), keep, float(np.mean(r["vx"][sel])), float(np.ptp(r["y"])),
                  build_s, run_s, {"speed_kmh": speed_kmh, "duration_s": duration,
                                   "timestep_s": timestep, "seed": seed})


def case_steers(case: str) -> bool:
    """Whether the driver steers in an FRF case: a symmetric (in-phase) road needs no
    steering to run straight."""
    return case != "in_phase"


def compare_frf(run: FRFRun, model, outputs=FRF_OUTPUTS,
                segment: float = FRF_SEGMENT) -> dict:
    """FRFChannel per output: MuJoCo's H1 from ``run`` against ``model``'s
    road_frequency_response at the run's mean speed (module docstring). Any output of the
    model that the run recorded may be named (``sway`` is the channel ``y``)."""
    nper = int(round(segment * run.fs))
    u = run.zr[:, 0]
    V = run.mean_speed
    out = {}
    for o in outputs:
        if o == "seat_acceleration":
            y = run.channels["seat_velocity"]
        else:
            y = run.channels[{"sway": "y"}.get(o, o)]
        e = spectral.h1(u, y, run.fs, nper)
        h = e.h
        if o == "seat_acceleration":
            # MuJoCo's velocity at a sample is the step's mean, (q_k - q_k-1) / h: half a
            # step behind the positions and the road it is compared with
            h = h * (2j * np.pi * e.f) * np.exp(1j * np.pi * e.f * run.settings["timestep_s"])
        b = (e.f >= FRF_BAND[0]) & (e.f <= FRF_BAND[1])
        hm = model.road_frequency_response(e.f[b], [o], V, run.roughness)[0]
        out[o] = FRFChannel(e.f[b], h[b], e.coherence[b], hm, e.magnitude_error()[b],
                            notch_lines(e.f[b], hm))
    return out


def measure_frf(case: str, speed_kmh: float = FRF_SPEED_KMH, duration: float = FRF_DURATION,
                seed: int = 2, timestep: float = 0.001, segment: float = FRF_SEGMENT,
                outputs=FRF_OUTPUTS, vehicle="sedan", overrides=None) -> dict:
    """One FRF case in MuJoCo against the reference model (module docstring). The result
    holds the figures, the ``channels`` (FRFChannel per output), the ``model``, the
    ``roughness`` and the ``run`` (FRFRun: to evaluate other models or outputs against the
    same measurement with :func:`compare_frf`)."""
    from vehicle.analytic.ride import RideModel

    run = run_frf(case, speed_kmh, duration, seed, timestep, vehicle, overrides)
    V = run.mean_speed
    model = reference_model(run.params, run.tyre, V, case_steers(case), OUTPUT_DT,
                            run.roughness, run.settings["timestep_s"])
    channels = compare_frf(run, model, outputs, segment)
    plain = compare_frf(run, RideModel(run.params, run.tyre), outputs, segment)
    plain_err = {}
    for o, ch in channels.items():
        ok = (ch.coherence > COHERENCE_MIN) & ~ch.notch
        plain_err[o] = float(np.max(np.abs(np.abs(ch.h[ok]) / np.abs(plain[o].h_model[ok])
                                           - 1))) if ok.any() else None
    return {"case": case, "speed_kmh": speed_kmh, "mean_speed": V, "duration_s": duration,
            "timestep_s": timestep, "segment_s": segment, "channels": channels,
            "plain_model_max_magnitude_error": plain_err, "build_s": run.build_s,
            "run_s": run.run_s, "lateral_excursion_m": run.lateral_excursion_m,
            "road_spacing_m": run.roughness.spacing,
            "slip_rms": None if model.slip_rms is None else model.slip_rms.tolist(),
            "model": model, "roughness": run.roughness, "run": run}


# --------------------------------------------------------------------------- RMS ------
def rms_road(road_class: str, length: float, track: float, seed: int = 5,
             period: float = RMS_PERIOD) -> Roughness:
    return Roughness(road_class, length=length, x_start=5.0, track=track, seed=seed,
                     period=period)


def closed_form(model, rough: Roughness, speed: float, duration: float) -> dict:
    """The model's closed-form ride figures over ``rough`` at ``speed`` (module
    docstring); ``duration`` [s] for the VDV."""
    m = model
    rms = m.rms_over_road(RMS_OUTPUTS, speed, rough, weighting={"seat_acceleration": "Wk"})
    out = {"seat_a_w": rms["seat_acceleration"],
           "seat_vdv": (3.0 * duration) ** 0.25 * rms["seat_acceleration"],
           "seat_evdv": 1.4 * duration ** 0.25 * rms["seat_acceleration"]}
    for i, c in enumerate(CORNERS):
        out[f"dynamic_load_ratio_{c}"] = rms[f"fz_{c}"] / float(m.static_load[i])
        out[f"travel_rms_{c}"] = rms[f"travel_{c}"]
    return out


def measured(result, sim, car: int, rough: Roughness) -> dict:
    """MuJoCo's ride figures over whole road periods after RMS_SETTLE s."""
    t, x = result["time"], result["x"]
    kin = comfort.seat_acceleration(result, sim, car)
    aw = comfort.weight(kin["az"], kin["fs"], "Wk")
    x_a = float(np.interp(RMS_SETTLE, t, x))
    periods = int((x[-1] - x_a) // rough.effective_period)
    if periods < 1:
        raise ValueError("the run covers no whole road period")
    win = (x >= x_a) & (x < x_a + periods * rough.effective_period)
    out = {"seat_a_w": comfort.rms(aw[win]), "seat_vdv": comfort.vdv(aw[win], kin["fs"]),
           "periods": periods, "duration_s": float(t[win][-1] - t[win][0]),
           "mean_speed": float(np.mean(result["vx"][win]))}
    for c in CORNERS:
        fz = result[f"fz_{c}"][win]
        out[f"dynamic_load_ratio_{c}"] = float(np.std(fz) / np.mean(fz))
        out[f"travel_rms_{c}"] = float(np.std(result[f"travel_{c}"][win]))
        out[f"wheel_lift_{c}"] = bool(np.min(fz) <= 0.0)
    return out


def run_fleet(road_class: str, speeds_kmh, variants=None, vehicle="sedan", seed: int = 5,
              timestep: float = 0.001) -> list[dict]:
    """MuJoCo runs over one ISO 8608 road: one car per (speed, variant overrides), in one
    fleet; each with its closed form beside it."""
    from vehicle.build import CarSpec
    from vehicle.drivers import Constant, Driver, PathFollower, Polyline, SpeedPI
    from vehicle.params import load_preset
    from vehicle.road import Road
    from vehicle.simulate import Simulation
    from vehicle.tyres import make_tyre

    variants = variants or [{}]
    cases = [(float(v), dict(ov)) for v in speeds_kmh for ov in variants]
    v_min = min(mps(v) for v, _ in cases)
    v_max = max(mps(v) for v, _ in cases)
    duration = RMS_SETTLE + RMS_PERIOD / v_min + 1.0
    specs, drivers = [], []
    for k, (v, ov) in enumerate(cases):
        p = load_preset(vehicle, ov)
        specs.append(CarSpec(p, make_tyre(p), f"car{k}"))
        drivers.append(Driver(PathFollower.for_vehicle(p, Polyline([-10.0, 1e6], [0.0, 0.0])),
                              SpeedPI(Constant(mps(v)))))
    rough = rms_road(road_class, v_max * duration + 30.0, specs[0].params.front.track, seed)
    road = Road(roughness=rough, length=rough.x_end + 50.0)
    t0 = time.perf_counter()
    sim = Simulation(specs, road, timestep, lateral_spacing=0.0)
    sim.reset(speeds=[mps(v) for v, _ in cases], x0=0.0)
    results = sim.run(duration, drivers, output_dt=RMS_OUTPUT_DT)
    results = results if isinstance(results, list) else [results]
    wall = time.perf_counter() - t0
    rows = []
    for k, ((v, ov), r) in enumerate(zip(cases, results)):
        mj = measured(r, sim, k, rough)
        cf = closed_form(reference_model(specs[k].params, specs[k].tyre, mj["mean_speed"],
                                         driver_sample=RMS_OUTPUT_DT, road=rough,
                                         timestep=timestep),
                         rough, mj["mean_speed"], mj["duration_s"])
        rows.append({"road_class": road_class, "speed_kmh": v, "overrides": ov, "mujoco": mj,
                     "closed_form": cf, "wall_s": wall, "fleet_size": len(cases)})
    return rows


def analytic_map(vehicle="sedan", classes=RMS_CLASSES, speeds_kmh=RMS_SPEEDS_KMH,
                 duration: float = 60.0) -> list[dict]:
    """Closed-form figures over classes x speeds (no MuJoCo)."""
    from vehicle.params import load_preset
    from vehicle.tyres import make_tyre

    p = load_preset(vehicle)
    tyre = make_tyre(p)
    models = {v: reference_model(p, tyre, mps(v)) for v in speeds_kmh}
    out = []
    for c in classes:
        rough = rms_road(c, 1000.0, p.front.track)
        for v in speeds_kmh:
            out.append({"road_class": c, "speed_kmh": v,
                        **closed_form(models[v], rough, mps(v), duration)})
    return out


def sweep_closed_form(path: str, scales, vehicle="sedan", road_class=SWEEP_CLASS,
                      speed_kmh=SWEEP_SPEED_KMH) -> list[dict]:
    """Closed-form figures with the vehicle values at ``path`` (comma-separated dotted
    keys) scaled by each of ``scales``."""
    from vehicle.params import load_preset
    from vehicle.tyres import make_tyre

    base = load_preset(vehicle)
    out = []
    for s in scales:
        ov = {k: s * base[k] for k in path.split(",")}
        p = load_preset(vehicle, ov)
        rough = rms_road(road_class, 1000.0, p.front.track)
        out.append({"scale": float(s), **closed_form(
            reference_model(p, make_tyre(p), mps(speed_kmh)), rough, mps(speed_kmh), 60.0)})
    return out


BAR_PATH = "suspension.front.anti_roll_bar_rate,suspension.rear.anti_roll_bar_rate"
DAMPER_PATH = "suspension.front.damping,suspension.rear.damping"


def _scaled(path: str, scales, vehicle="sedan") -> list[dict]:
    from vehicle.params import load_preset

    base = load_preset(vehicle)
    return [{k: s * base[k] for k in path.split(",")} for s in scales]


@dataclass
class Study:
    frf: dict = field(default_factory=dict)          # case -> measure_frf result
    rms: list = field(default_factory=list)          # run_fleet rows (speed x class)
    analytic: list = field(default_factory=list)     # analytic_map rows
    bar: dict = field(default_factory=dict)          # {"closed_form": [...], "mujoco": [...]}
    damper: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)


def run(quick: bool = False, progress=print) -> Study:
    """The whole study (module docstring); ``quick``: fewer RMS runs. The FRF records are
    FRF_DURATION s either way (a 120 s record's H1 random error, 2-4 % where the coherence
    is near 0.95, would hide the 5 % target; the compiled runs take seconds)."""
    st = Study()
    wall0 = time.perf_counter()
    duration = FRF_DURATION
    for case in FRF_CASES:
        st.frf[case] = measure_frf(case, duration=duration, outputs=CASE_OUTPUTS[case])
        if progress:
            progress(f"FRF {case}: {duration:g} s simulated in {st.frf[case]['run_s']:.1f} s")
    classes = {"B": (80.0,)} if quick else MUJOCO_RMS
    for c, speeds in classes.items():
        st.rms += run_fleet(c, speeds)
        if progress:
            progress(f"RMS class {c}: {len(speeds)} cars, {st.rms[-1]['wall_s']:.1f} s")
    st.analytic = analytic_map()
    fine = np.linspace(0.0, 2.0, 9)
    st.bar = {"closed_form": sweep_closed_form(BAR_PATH, fine),
              "scales": list(BAR_SCALES)}
    st.damper = {"closed_form": sweep_closed_form(DAMPER_PATH, np.linspace(0.5, 2.0, 7)),
                 "scales": list(DAMPER_SCALES)}
    if not quick:
        rows = run_fleet(SWEEP_CLASS, (SWEEP_SPEED_KMH,),
                         _scaled(BAR_PATH, BAR_SCALES) + _scaled(DAMPER_PATH, DAMPER_SCALES))
        st.bar["mujoco"] = rows[:len(BAR_SCALES)]
        st.damper["mujoco"] = rows[len(BAR_SCALES):]
        if progress:
            progress(f"bar and damper sweeps: {len(rows)} cars, {rows[0]['wall_s']:.1f} s")
    st.meta = {"quick": quick, "wall_s": time.perf_counter() - wall0,
               "frf_speed_kmh": FRF_SPEED_KMH, "frf_duration_s": duration,
               "frf_segment_s": FRF_SEGMENT, "coherence_min": COHERENCE_MIN,
               "targets": {"magnitude": MAG_TOL, "phase_deg": PHASE_TOL_DEG},
               "rms_period_m": RMS_PERIOD, "sweep": {"class": SWEEP_CLASS,
                                                     "speed_kmh": SWEEP_SPEED_KMH}}
    return st


# ------------------------------------------------------------------------- report -----
FIGURES = (("seat_a_w", "seat a_w (Wk) [m/s^2]", 1.0),
           ("dynamic_load_ratio_fl", "dyn. load RMS / static, fl [1]", 1.0),
           ("dynamic_load_ratio_rl", "dyn. load RMS / static, rl [1]", 1.0),
           ("travel_rms_fl", "travel RMS fl [mm]", 1000.0),
           ("travel_rms_rl", "travel RMS rl [mm]", 1000.0))


def rms_errors(row: dict) -> dict:
    """MuJoCo / closed form - 1 per figure of a run_fleet row."""
    return {k: row["mujoco"][k] / row["closed_form"][k] - 1 for k, _, _ in FIGURES}


def _plots(st: Study, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    for case, res in st.frf.items():
        chans = res["channels"]
        fig, ax = plt.subplots(3, len(chans), figsize=(3.2 * len(chans), 8.5), sharex=True,
                               squeeze=False, layout="constrained")
        for j, (o, ch) in enumerate(chans.items()):
            ax[0, j].loglog(ch.f, np.abs(ch.h), "-", lw=1.2, label="MuJoCo H1")
            ax[0, j].loglog(ch.f, np.abs(ch.h_model), "--", lw=1.2, label="ride model")
            ax[1, j].semilogx(ch.f, np.degrees(np.angle(ch.h)), "-", lw=1.0)
            ax[1, j].semilogx(ch.f, np.degrees(np.angle(ch.h_model)), "--", lw=1.0)
            ax[2, j].semilogx(ch.f, ch.coherence, "k-", lw=1.0)
            ax[2, j].axhline(COHERENCE_MIN, color="r", lw=0.7, ls=":")
            ax[2, j].set_ylim(0, 1.05)
            unit = {"heave": "m/m", "pitch": "rad/m", "roll": "rad/m",
                    "seat_acceleration": "(m/s^2)/m"}.get(o, "N/m" if o.startswith("fz")
                                                          else "m/m")
            ax[0, j].set_title(f"{o} [{unit}]", fontsize=9)
            ax[2, j].set_xlabel("frequency [Hz]")
            for a in ax[:, j]:
                a.grid(True, which="both", alpha=0.3)
        ax[0, 0].legend(fontsize=8)
        ax[0, 0].set_ylabel("|H|")
        ax[1, 0].set_ylabel("phase [deg]")
        ax[2, 0].set_ylabel("coherence")
        fig.suptitle(f"{case.replace('_', '-')} road at {res['speed_kmh']:g} km/h: MuJoCo H1 "
                     "vs ride model (per m of road under the front-left wheel)")
        p = out / f"frf_{case}.png"
        fig.savefig(p, dpi=90)
        plt.close(fig)
        paths.append(p)
    # comfort and road holding against speed and class
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5), layout="constrained")
    for c in sorted({r["road_class"] for r in st.analytic}):
        rows = [r for r in st.analytic if r["road_class"] == c]
        v = [r["speed_kmh"] for r in rows]
        for a, key, scale in zip(ax, ("seat_a_w", "dynamic_load_ratio_rl", "travel_rms_fl"),
                                 (1.0, 1.0, 1000.0)):
            line, = a.semilogy(v, [scale * r[key] for r in rows], "-", label=f"class {c}")
            mj = [r for r in st.rms if r["road_class"] == c]
            if mj:
                a.semilogy([r["speed_kmh"] for r in mj], [scale * r["mujoco"][key] for r in mj],
                           "o", color=line.get_color())
    for a, t in zip(ax, ("seat a_w (Wk) [m/s^2]", "dynamic load RMS / static, rl [1]",
                         "travel RMS fl [mm]")):
        a.set_xlabel("speed [km/h]")
        a.set_title(t, fontsize=10)
        a.grid(True, which="both", alpha=0.3)
    ax[0].legend(fontsize=8, title="lines: closed form; o: MuJoCo")
    p = out / "rms_speed_class.png"
    fig.savefig(p, dpi=100)
    plt.close(fig)
    paths.append(p)
    # the sweeps
    for name, sw, xl in (("bar", st.bar, "anti-roll bar rates x"),
                         ("damper", st.damper, "damping x")):
        fig, ax = plt.subplots(1, 4, figsize=(17, 4.2), layout="constrained")
        cf = sw["closed_form"]
        s = [r["scale"] for r in cf]
        for a, (key, title, scale) in zip(ax[:3], FIGURES[:1] + FIGURES[2:4]):
            a.plot(s, [scale * r[key] for r in cf], "-", label="closed form")
            if sw.get("mujoco"):
                a.plot(sw["scales"], [scale * r["mujoco"][key] for r in sw["mujoco"]], "o",
                       label="MuJoCo")
            a.set_xlabel(xl)
            a.set_title(title, fontsize=10)
            a.grid(True, alpha=0.3)
        ax[0].legend(fontsize=8)
        ax[3].plot([r["dynamic_load_ratio_rl"] for r in cf], [r["seat_a_w"] for r in cf],
                   "-o", ms=3)
        for r in cf:
            ax[3].annotate(f"{r['scale']:g}", (r["dynamic_load_ratio_rl"], r["seat_a_w"]),
                           fontsize=7)
        ax[3].set_xlabel("dynamic load RMS / static, rl")
        ax[3].set_ylabel("seat a_w [m/s^2]")
        ax[3].set_title("the trade-off (closed form)", fontsize=10)
        ax[3].grid(True, alpha=0.3)
        fig.suptitle(f"ISO 8608 class {SWEEP_CLASS}, {SWEEP_SPEED_KMH:g} km/h")
        p = out / f"sweep_{name}.png"
        fig.savefig(p, dpi=100)
        plt.close(fig)
        paths.append(p)
    return paths


def _fmt(v, spec=".1f", scale=1.0):
    return "-" if v is None else format(scale * v, spec)


def _markdown(st: Study, pngs) -> str:
    m = st.meta
    L = ["# Ride over random roads: MuJoCo against the linear ride model", "",
         f"Sedan, straight line. FRFs at {m['frf_speed_kmh']:g} km/h over "
         f"{m['frf_duration_s']:g} s per road, H1 with {m['frf_segment_s']:g} s Hann "
         f"segments; targets |H| within {100 * MAG_TOL:g} % and phase within "
         f"{PHASE_TOL_DEG:g} deg at lines with coherence > {COHERENCE_MIN} (0.5-20 Hz), "
         "notches of the wheelbase filter reported apart. Model: gravity, unsprung "
         "inertia, lateral + yaw (aligning moments, spin gyroscope, crossfall), "
         "longitudinal with the driver, sampled path follower and steering lag, lateral "
         "tyres at the road's slip level (vehicle.analytic.ride).", "",
         "## Frequency responses", "",
         "| road | output | coherent lines | max mag. err | at [Hz] | max phase err [deg] | "
         "min / median coherence | notch lines | notch mag. err | plain 7-DOF mag. err | "
         "target |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for case, res in st.frf.items():
        for o, ch in res["channels"].items():
            s = ch.summary()
            L.append(f"| {case} | {o} | {s['coherent_lines']}/{s['lines']} | "
                     f"{_fmt(s['max_magnitude_error'], '.1f', 100)} % | {_fmt(s['at_hz'], '.2f')}"
                     f" | {_fmt(s['max_phase_error_deg'])} | {s['min_coherence']:.3f} / "
                     f"{s['median_coherence']:.3f} | {s['notch_lines']} | "
                     f"{_fmt(s['notch_max_magnitude_error'], '.0f', 100)} % | "
                     f"{_fmt(res['plain_model_max_magnitude_error'][o], '.0f', 100)} % | "
                     f"{'met' if s['meets_target'] else 'not met'} |")
    L += ["", "## Comfort and road holding: MuJoCo against the closed form", "",
          "| class | speed [km/h] | a_w MuJoCo / closed [m/s^2] | VDV MuJoCo / closed "
          "[m/s^1.75] | dyn. load rl | travel fl [mm] | errors a_w, load fl, load rl, "
          "travel fl, travel rl |", "|---|---|---|---|---|---|---|"]
    for r in st.rms:
        mj, cf, e = r["mujoco"], r["closed_form"], rms_errors(r)
        L.append(f"| {r['road_class']} | {r['speed_kmh']:g} | {mj['seat_a_w']:.3f} / "
                 f"{cf['seat_a_w']:.3f} | {mj['seat_vdv']:.2f} / {cf['seat_vdv']:.2f} | "
                 f"{mj['dynamic_load_ratio_rl']:.3f} / {cf['dynamic_load_ratio_rl']:.3f} | "
                 f"{1000 * mj['travel_rms_fl']:.2f} / {1000 * cf['travel_rms_fl']:.2f} | "
                 + ", ".join(f"{100 * v:+.1f} %" for v in e.values()) + " |")
    L += ["", "## Closed form against speed and class", "",
          "| class | " + " | ".join(f"{v:g} km/h" for v in RMS_SPEEDS_KMH) + " |",
          "|---|" + "---|" * len(RMS_SPEEDS_KMH)]
    for c in RMS_CLASSES:
        rows = [r for r in st.analytic if r["road_class"] == c]
        L.append(f"| {c} | " + " | ".join(
            f"a_w {r['seat_a_w']:.2f}, load {r['dynamic_load_ratio_rl']:.2f}, travel "
            f"{1000 * r['travel_rms_fl']:.1f} mm" for r in rows) + " |")
    for name, sw in (("Anti-roll bars (both axles scaled)", st.bar),
                     ("Dampers (both axles scaled)", st.damper)):
        L += ["", f"## {name}: class {SWEEP_CLASS} at {SWEEP_SPEED_KMH:g} km/h", "",
              "| scale | a_w [m/s^2] | load fl | load rl | travel fl [mm] | MuJoCo a_w, load rl "
              "|", "|---|---|---|---|---|---|"]
        mj = {round(s, 6): r for s, r in zip(sw["scales"], sw.get("mujoco") or [])}
        for r in sw["closed_form"]:
            x = mj.get(round(r["scale"], 6))
            L.append(f"| {r['scale']:g} | {r['seat_a_w']:.3f} | {r['dynamic_load_ratio_fl']:.3f}"
                     f" | {r['dynamic_load_ratio_rl']:.3f} | {1000 * r['travel_rms_fl']:.2f} | "
                     + (f"{x['mujoco']['seat_a_w']:.3f}, {x['mujoco']['dynamic_load_ratio_rl']:.3f}"
                        if x else "-") + " |")
    L += ["", f"Wall time {m['wall_s']:.0f} s.", "", "## Plots", ""]
    L += [f"![{p.stem}]({p.name})" for p in pngs]
    return "\n".join(L) + "\n"


def _jsonable(st: Study) -> dict:
    frf = {}
    for case, res in st.frf.items():
        frf[case] = {k: v for k, v in res.items() if k not in FRF_OBJECTS}
        frf[case]["channels"] = {o: {"summary": ch.summary(), "f": ch.f.tolist(),
                                     "mag": np.abs(ch.h).tolist(),
                                     "phase_deg": np.degrees(np.angle(ch.h)).tolist(),
                                     "coherence": ch.coherence.tolist(),
                                     "model_mag": np.abs(ch.h_model).tolist(),
                                     "model_phase_deg": np.degrees(np.angle(ch.h_model)).tolist()}
                                 for o, ch in res["channels"].items()}
    return {"meta": st.meta, "frf": frf, "rms": st.rms, "analytic": st.analytic,
            "bar": st.bar, "damper": st.damper}


def write_report(st: Study, out) -> list[Path]:
    """``report.md``, ``summary.json`` and the PNGs into ``out``."""
    from vehicle.results import write_json

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    pngs = _plots(st, out)
    write_json(out / "summary.json", _jsonable(st))
    (out / "report.md").write_text(_markdown(st, pngs))
    return [out / "report.md", out / "summary.json", *pngs]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="out/ride_study", help="report folder")
    p.add_argument("--quick", action="store_true",
                   help="shorter FRF records, one MuJoCo RMS run, no MuJoCo sweeps")


def main(args=None) -> int:
    """``vehicle study ride --out DIR [--quick]``."""
    if args is None or isinstance(args, (list, tuple)):
        ap = argparse.ArgumentParser(prog="vehicle study ride",
                                     description=__doc__.split("\n\n")[0])
        add_arguments(ap)
        args = ap.parse_args(args)
    from vehicle.progress import Stages

    # tqdm on a terminal, whole lines in a log (-q silences it)
    with Stages("ride study") as stages:
        st = run(quick=bool(getattr(args, "quick", False)), progress=stages)
    for p in write_report(st, args.out):
        print(f"  {p}")
    for case, res in st.frf.items():
        worst = max((ch.summary()["max_magnitude_error"] or 0.0)
                    for ch in res["channels"].values())
        print(f"  FRF {case}: worst coherent magnitude error {100 * worst:.1f} %")
    for r in st.rms:
        e = rms_errors(r)
        print(f"  class {r['road_class']} {r['speed_kmh']:g} km/h: " + ", ".join(
            f"{k} {100 * v:+.1f} %" for k, v in e.items()))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
