"""Scenario files: a TOML file describes one manoeuvre run end to end.

    [scenario]  name, description, duration [s], timestep [s], output_interval [s], tags
    [vehicle]   preset (name or path to a vehicle TOML); [vehicle.set] dotted overrides
    [road]      grade, friction, width, tolerance, length, features = [{type, x_start,
                length, height, ...}] (vehicle.road), [road.roughness] an ISO 8608 rough
                section (vehicle.roughness: class, seed, ...)
    [initial]   speed [m/s] or speed_kmh (not both), x [m]
    [course]    the test track, shared by the driver, the metrics and the renderer (cones):
                type = iso3888_1 | iso3888_2 (x_start, offset, offset_reference,
                cone_spacing, cone_radius, vehicle_width, design_margin;
                vehicle.manoeuvres.iso3888) | circle (radius, direction = left | right,
                through the initial position, heading +x)
    [driver]    speed / speed_kmh (not both): PI speed target, a number or a profile table
                (omit for open-loop torque); kp, ki (with a speed target); release_time [s] /
                release_x [m]: pedals released (coasting) from then on
    [driver.steer]  type = constant | step | ramp | sine | sine_with_dwell | table,
                    at = road_wheel | steering_wheel, units = rad | deg, rate_limit [rad/s],
                    offset, and the profile's own keys (value, t0, rate, amplitude, ...);
                    a table reads ``csv`` (a file beside the scenario) or times/values
    [driver.path]   closed-loop steering instead of [driver.steer] (vehicle.drivers.
                    PathFollower): line = course | circle | points (radius, direction; x, y),
                    method = pure_pursuit | stanley, preview_time, min_preview, stanley_gain,
                    soft_speed, feedforward_preview, integral_gain, understeer_gradient (default: the car's,
                    vehicle.derived), rate_limit, max_steer
    [driver.drive], [driver.brake]  open-loop torque profiles [N m], same profile types;
                    units = "fraction" gives them as fractions of driveline.max_torque and
                    brakes.max_torque
    [metrics]   manoeuvre metrics for summary.json: name = true, or name = {options}
                (vehicle.manoeuvres lists the names and their options)

Signs: vehicle.conventions. Overrides (``--set``, sweep axes, ``overrides=``) use the
language of vehicle.overrides, for scenario and vehicle keys alike.

Everything is checked when the file is loaded, before anything runs: every key and the type
and plausible range of every value; the car itself (its preset and [vehicle.set]); the run
size (vehicle.limits: a timestep floor from the car's fastest mode, a step cap, the output's
memory); the output interval (a whole number of timesteps, no longer than the run); a steer
input that stays within the car's steering.max_road_wheel_angle (a larger one would be
clipped without a word); keys that would have no effect (``kp`` without a speed target, a
speed given in two units); each metric's needs (``hump`` needs a road feature and a speed,
``iso3888`` an ISO 3888 course, ``braking`` a brake input, ...; a metric of the file that
overrides make inapplicable is dropped and named under ``metrics_not_computed`` in
summary.json). Errors name the file and
the line (or the override that caused them), the key, the value and what would be valid.

A run into its output folder (channels, result, summary.json): vehicle.scenario_run.
"""
from __future__ import annotations

import copy
import difflib
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vehicle import limits, paths
from vehicle import overrides as ovl
from vehicle import road as road_mod
from vehicle.conventions import mps
from vehicle.drivers import (Circle, Constant, Driver, OpenLoopTorque, PathFollower, Polyline,
                             Profile, Ramp, Release, Scaled, Sine, SineWithDwell, SpeedPI,
                             Steering, Step, Table)
from vehicle.manoeuvres import METRICS, OPTIONS
from vehicle.manoeuvres.iso3888_track import track_for
from vehicle.params import (SCHEMA, ParameterError, find_line, is_vehicle_path,
                            load_preset, vehicle_overrides)
from vehicle.simulate import Simulation, make_car
from vehicle.tyres import make_tyre
from vehicle.userio import InputError, finite_number, read_toml, token


class ScenarioError(InputError):
    """A scenario file is invalid; the message names the file, line and key."""


SECTIONS = {
    "scenario": {"name", "description", "duration", "timestep", "output_interval", "tags"},
    "vehicle": {"preset", "set"},
    "road": {"grade", "friction", "width", "tolerance", "length", "features", "roughness"},
    "initial": {"speed", "speed_kmh", "x"},
    "driver": {"speed", "speed_kmh", "steer", "drive", "brake", "kp", "ki", "path",
               "release_time", "release_x"},
    "course": {"type", "x_start", "offset", "offset_reference", "cone_spacing", "cone_radius",
               "vehicle_width", "design_margin", "radius", "direction"},
    "metrics": None,  # names checked against vehicle.manoeuvres
}
PROFILE_KEYS = {
    "constant": {"value"},
    "step": {"value", "t0", "rate"},
    "ramp": {"rate", "t0", "limit"},
    "sine": {"amplitude", "frequency", "t0", "cycles"},
    "sine_with_dwell": {"amplitude", "frequency", "dwell", "t0"},
    "table": {"csv", "time_column", "value_column", "times", "values"},
}
PROFILE_COMMON = {"type", "at", "units", "rate_limit", "offset"}
COURSE_TYPES = ("iso3888_1", "iso3888_2", "circle")
PATH_KEYS = {"line", "radius", "direction", "x", "y", "method", "preview_time", "min_preview",
             "stanley_gain", "soft_speed", "feedforward_preview", "integral_gain",
             "understeer_gradient", "rate_limit", "max_steer"}
#: Plausible ranges (lo, hi, unit) of the scenario's numbers; lo excluded where the key is in
#: _POSITIVE. Profile values (torques, angles) are bounded by the car instead.
RANGES = {
    "scenario.duration": (0.0, 1e6, "s"), "scenario.timestep": (0.0, 1.0, "s"),
    "scenario.output_interval": (0.0, 1e4, "s"), "initial.speed": (0.0, 120.0, "m/s"),
    "initial.speed_kmh": (0.0, 432.0, "km/h"), "initial.x": (-1e5, 1e5, "m"),
    "driver.kp": (0.0, 100.0, "1/s"), "driver.ki": (0.0, 100.0, "1/s^2"),
    "driver.release_time": (0.0, 1e6, "s"), "driver.release_x": (-1e5, 1e5, "m"),
    "profile.t0": (0.0, 1e6, "s"), "profile.frequency": (0.0, 100.0, "Hz"),
    "profile.cycles": (0.0, 1e4, ""), "profile.dwell": (0.0, 100.0, "s"),
    "profile.rate_limit": (0.0, 1e3, "rad/s"),
    "path.preview_time": (0.0, 10.0, "s"), "path.min_preview": (0.0, 200.0, "m"),
    "path.stanley_gain": (0.0, 100.0, "m/s per m"), "path.soft_speed": (0.0, 100.0, "m/s"),
    "path.feedforward_preview": (0.0, 5.0, "s"), "path.integral_gain": (0.0, 10.0,
                                                                        "rad per m s"),
    "path.understeer_gradient": (-0.1, 0.1, "rad per m/s^2"),
    "path.rate_limit": (0.0, 1e3, "rad/s"), "path.max_steer": (0.0, 1.2, "rad"),
    "path.radius": (0.0, 1e4, "m"), "course.radius": (0.0, 1e4, "m"),
    "course.x_start": (-1e5, 1e5, "m"), "course.offset": (0.0, 50.0, "m"),
    "course.cone_spacing": (0.0, 100.0, "m"), "course.cone_radius": (0.0, 2.0, "m"),
    "course.vehicle_width": (0.0, 5.0, "m"), "course.design_margin": (0.0, 5.0, "m"),
}
_POSITIVE = {"scenario.duration", "scenario.timestep", "scenario.output_interval",
             "profile.frequency", "profile.cycles", "profile.rate_limit", "path.preview_time",
             "path.min_preview", "path.soft_speed", "path.rate_limit", "path.max_steer",
             "path.radius", "course.radius", "course.offset", "course.cone_spacing",
             "course.cone_radius", "course.vehicle_width"}
#: keys that say the same thing in two units (the second wins; giving both is an error)
ALIASES = (("initial.speed", "initial.speed_kmh"), ("driver.speed", "driver.speed_kmh"))
#: samples of a steer, speed or brake input checked against the car's limits
CHECK_SAMPLES = 4000


def _near(path: str, key: str) -> bool:
    """True when dotted ``path`` and ``key`` are the same, or one holds the other."""
    return path == key or path.startswith(key + ".") or key.startswith(path + ".")


class _Where:
    """Locates keys for messages: the override that set a key (its origin), else the file
    and line."""

    def __init__(self, path: Path | None, text: str | None, origins: dict[str, str]):
        self.path, self.text, self.origins = path, text, origins

    def __call__(self, section: str, key: str | None = None) -> str:
        dotted = f"{section}.{key}" if key is not None else section
        for p, origin in self.origins.items():
            if _near(p, dotted):
                return origin
        return _locate(self.path, self.text, section, key)


class Course:
    """The test track of a scenario: ``path`` (the line a path follower takes, computed on
    first use), ``track`` (an ISO 3888 track or None) and :meth:`cones`."""

    def __init__(self, type: str, path=None, track=None):
        self.type, self._path, self.track = type, path, track

    @property
    def path(self):
        if self._path is None:
            self._path = self.track.reference_line()
        return self._path

    def cones(self) -> list[tuple[float, float]]:
        return self.track.cones() if self.track is not None else []


@dataclass
class Scenario:
    """A parsed scenario; :meth:`run` simulates it and returns the Result. ``raw`` holds the
    whole scenario (its [vehicle.set] includes every vehicle override), ``origins`` where each
    overridden key came from."""

    name: str
    description: str
    path: Path | None
    raw: dict
    duration: float
    timestep: float
    output_interval: float
    vehicle_preset: str
    vehicle_overrides: dict
    road: road_mod.Road
    initial_speed: float
    initial_x: float
    driver_spec: dict = field(default_factory=dict)
    metrics_spec: dict = field(default_factory=dict)
    course_spec: dict = field(default_factory=dict)
    origins: dict = field(default_factory=dict)
    _vehicle_ovs: list = field(default_factory=list, repr=False)
    #: the car as validated with the scenario (vehicle() gives it; read-only by convention)
    _params: object = field(default=None, repr=False, compare=False)
    #: metrics of the file that overrides made inapplicable: name -> why (summary.json)
    metrics_not_computed: dict = field(default_factory=dict)

    def vehicle(self, overrides=None):
        """The scenario's car (VehicleParams), with further ``overrides`` (any keys of the
        language; only the vehicle's matter here)."""
        if overrides:
            return self.with_overrides(overrides).vehicle()
        if self._params is None:
            self._params = load_preset(_preset_path(self.vehicle_preset, self.path),
                                       self._vehicle_ovs)
        return self._params

    @property
    def course(self) -> Course | None:
        """The ``[course]`` (None without one), built for the scenario's own car."""
        if not self.course_spec:
            return None
        if getattr(self, "_course", None) is None:
            self._course = _make_course(self.course_spec, self.vehicle(), self.initial_x,
                                        self._where)
        return self._course

    def cones(self) -> list[tuple[float, float]]:
        """Cone positions [(x, y), ...] of the course (for the renderer); [] without one."""
        return self.course.cones() if self.course is not None else []

    def driver(self, params=None) -> Driver:
        """The scenario's driver for the car ``params`` (default: the scenario's own)."""
        params = self.vehicle() if params is None else params
        course = self.course if params is None else (
            _make_course(self.course_spec, params, self.initial_x, self._where)
            if self.course_spec else None)
        return _make_driver(self.driver_spec, params, self._where, course, self)

    @property
    def _where(self) -> _Where:
        text = None
        if self.path is not None:
            try:
                text = read_toml(self.path, "scenario file")[1]
            except InputError:
                text = None
        return _Where(self.path, text, self.origins)

    def with_overrides(self, overrides, origin: str = "Python") -> "Scenario":
        """A new scenario with ``overrides`` (vehicle.overrides: scenario and vehicle keys)
        applied and validated again."""
        ovs = ovl.parse(overrides, origin)
        if not ovs:
            s = copy.copy(self)
            s._course = None
            return s
        return from_dict(self.raw, self.path, overrides=ovs, origins=self.origins)

    def with_changes(self, duration: float | None = None, **changes) -> "Scenario":
        """A copy with a new ``duration`` and/or changed keys: ``changes`` maps dotted keys
        (vehicle.overrides; ``"driver.speed_kmh"``, ``"initial.speed"``; a value of None
        removes the key) to new values; the changed scenario is validated again."""
        if duration is not None:
            changes = {"scenario.duration": float(duration), **changes}
        return self.with_overrides(
            [ovl.Override(ovl.check_path(k, f"with_changes {k!r}"), v, f"with_changes {k!r}")
             for k, v in changes.items()])

    def simulation(self, overrides=None, tyre=None):
        """A Simulation of this scenario's car and road, to pass to :meth:`run` when
        several runs share them (a speed search, an amplitude series)."""
        sc = self.with_overrides(overrides) if overrides else self
        return Simulation(make_car(sc.vehicle(), tyre=tyre), sc.road, sc.timestep)

    def run(self, overrides=None, tyre=None, simulation=None):
        """Simulate the scenario (with ``overrides`` of any scenario or vehicle key);
        ``simulation`` (from :meth:`simulation`, with the same overrides and tyre) is reused
        instead of building a new model."""
        if overrides:
            return self.with_overrides(overrides).run(tyre=tyre, simulation=simulation)
        params = self.vehicle()
        sim = simulation
        if sim is None:
            sim = Simulation(make_car(params, tyre=tyre), self.road, self.timestep)
        elif abs(sim.model.opt.timestep - self.timestep) > 1e-12:
            raise ValueError("the simulation passed to Scenario.run has another timestep")
        sim.reset(speeds=self.initial_speed, x0=self.initial_x)
        result = sim.run(self.duration, self.driver(params), self.output_interval)
        result.meta["scenario"] = {"name": self.name, "description": self.description,
                                   "path": str(self.path) if self.path else None,
                                   "raw": self.raw}
        if self.course is not None:
            result.meta["cones"] = [list(c) for c in self.cones()]
        return result


def _preset_path(preset: str, scenario_path: Path | None) -> str:
    """A preset name as is; a relative vehicle-file path relative to the scenario file."""
    if scenario_path is not None and str(preset).endswith(".toml") \
            and not Path(preset).is_absolute():
        return str((Path(scenario_path).parent / preset).resolve())
    return preset


def _locate(path, text, section, key=None) -> str:
    """file:line of ``key`` in ``[section]`` (or of an inline table holding it)."""
    loc = str(path) if path else "<scenario>"
    line = None
    if text:
        line = find_line(text, section, key)
        if line is None and "." in section:  # an inline table: the parent's key
            parent, last = section.rsplit(".", 1)
            line = find_line(text, parent, last)
        if line is None and key is not None:
            line = find_line(text, section)
    return f"{loc}:{line}" if line else loc


def list_scenarios(directory: Path | None = None) -> list[tuple[str, str, Path]]:
    """(name, description, path) of every scenario file in ``directory`` (the shipped ones)."""
    directory = Path(directory) if directory else paths.scenarios_dir()
    out = []
    for p in sorted(directory.glob("*.toml")):
        s = load_scenario(p)
        out.append((s.name, s.description, p))
    return out


def find_scenario(name_or_path: str) -> Path:
    """A scenario file: a path (``*.toml`` or holding a folder separator), else a shipped
    scenario's name."""
    text = str(name_or_path)
    p = Path(text)
    if p.suffix == ".toml" or "/" in text:
        if p.is_dir():
            raise ScenarioError(f"{p}: is a folder, not a scenario file")
        if not p.exists():
            raise ScenarioError(f"{p}: no such scenario file")
        return p
    shipped = paths.scenarios_dir() / f"{text}.toml"
    if shipped.is_file():
        return shipped
    names = [q.stem for q in paths.scenarios_dir().glob("*.toml")]
    near = difflib.get_close_matches(p.stem, names, n=1)
    hint = f" (did you mean {near[0]!r}?)" if near else ""
    raise ScenarioError(f"no scenario {token(text)}{hint}; shipped: "
                        f"{', '.join(sorted(names))} (or give a path to a .toml file)")


def load_scenario(path: str | Path, overrides=None) -> Scenario:
    """Read and validate a scenario file (or a shipped scenario by name), with overrides."""
    path = find_scenario(str(path))
    raw, text = read_toml(path, "scenario file", ScenarioError)
    return from_dict(raw, path, text, overrides=overrides)


def _hint(word, options) -> str:
    near = difflib.get_close_matches(str(word), list(options), n=1)
    return f" (did you mean {near[0]!r}?)" if near else ""


# ------------------------------------------------------------------------ the overrides --
def split_overrides(overrides, origin: str = "Python"
                    ) -> tuple[list[ovl.Override], list[ovl.Override]]:
    """(vehicle keys, scenario keys) of overrides in the language of vehicle.overrides; the
    ``speed_kmh`` alias becomes its two keys, replacing the m/s keys; an unknown first
    segment is an error naming the nearest section of either file."""
    veh, scen = [], []
    for ov in ovl.parse(overrides, origin):
        if ov.path == ovl.SPEED_ALIAS:
            scen += ovl.expand_aliases([ov])  # the m/s keys go (_resolve_aliases)
            continue
        if is_vehicle_path(ov.path):
            veh.append(ov)
            continue
        head = ov.parts[0]
        if head not in SECTIONS:
            roots = [*SECTIONS, *dict.fromkeys(s.split(".")[0] for s in SCHEMA),
                     ovl.SPEED_ALIAS]
            raise ov.fail(f"unknown section {head!r}{_hint(head, roots)} for "
                          f"{ov.path!r}; scenario sections: {', '.join(SECTIONS)}; vehicle "
                          f"sections: {', '.join(roots[len(SECTIONS):-1])}; or speed_kmh",
                          ScenarioError)
        if head == "vehicle" and len(ov.parts) > 1 and ov.parts[1] not in SECTIONS["vehicle"]:
            raise ov.fail(f"unknown key {ov.parts[1]!r} in [vehicle]"
                          f"{_hint(ov.parts[1], SECTIONS['vehicle'])}; valid: preset, set, or "
                          "a vehicle key (vehicle.suspension.front.spring_rate)", ScenarioError)
        scen.append(ov)
    try:
        veh = vehicle_overrides(veh)
    except ParameterError as exc:
        raise ScenarioError(str(exc)) from None
    ovl.check_unique(scen)
    return veh, scen


def _resolve_aliases(raw: dict, scen_ovs: list[ovl.Override], where) -> None:
    """Keys given in two units (ALIASES), in place: an override of the winning unit replaces
    the file's other unit; an override of the losing unit while the file gives the winning
    one would have no effect, an error; both units left standing is an error."""
    set_by = {ov.path: ov for ov in scen_ovs if ov.value is not None}
    for lo, hi in ALIASES:
        sec, k_lo = lo.split(".")
        k_hi = hi.split(".")[1]
        table = raw.get(sec)
        if not isinstance(table, dict):
            continue
        if lo in set_by and hi not in set_by and k_hi in table:
            raise set_by[lo].fail(f"{lo} would have no effect: the scenario gives {hi} "
                                  f"({_locate(where.path, where.text, sec, k_hi)}), which "
                                  f"takes precedence; override {hi} instead", ScenarioError)
        if hi in set_by and lo not in set_by:
            table.pop(k_lo, None)


def _check_both_units(raw: dict, where) -> None:
    for lo, hi in ALIASES:
        sec, k_lo = lo.split(".")
        table = raw.get(sec)
        if isinstance(table, dict) and k_lo in table and hi.split(".")[1] in table:
            raise ScenarioError(f"{where(sec, k_lo)}: give either {lo} or {hi}, not both")


# ------------------------------------------------------------------------------- loading --
def from_dict(raw: dict, path: Path | None = None, text: str | None = None, overrides=None,
              origins: dict | None = None) -> Scenario:
    """Validate a scenario table (with ``overrides`` applied) and return the Scenario.
    ``origins`` maps keys already overridden to where that came from (for messages)."""
    if text is None and path is not None and Path(path).is_file():
        try:  # line numbers for errors in a changed copy of a file
            text = read_toml(path, "scenario file", ScenarioError)[1]
        except ScenarioError:
            text = None
    if not isinstance(raw, dict):
        raise ScenarioError(f"{path or '<scenario>'}: a scenario must be a table of sections")
    veh_ovs, scen_ovs = split_overrides(overrides)
    origins = dict(origins or {})
    raw = copy.deepcopy(raw)
    for ov in scen_ovs:
        origins[ov.path] = ov.origin
    where = _Where(path, text, origins)
    _resolve_aliases(raw, scen_ovs, where)
    for ov in scen_ovs:
        try:
            ovl.set_path(raw, ov)
        except ovl.OverrideError as exc:
            raise ScenarioError(str(exc)) from None
    if veh_ovs:  # the vehicle overrides become part of the scenario's [vehicle.set]
        vehicle = raw.setdefault("vehicle", {})
        if not isinstance(vehicle, dict):
            raise ScenarioError(f"{where('vehicle')}: [vehicle] must be a table")
        vset = vehicle.setdefault("set", {})
        if not isinstance(vset, dict):
            raise ScenarioError(f"{where('vehicle', 'set')}: vehicle.set must be a table")
        for ov in veh_ovs:
            vset[ov.path] = ov.value
            origins[f"vehicle.set.{ov.path}"] = ov.origin
    return _validate(raw, path, where)


def _validate(raw: dict, path, where: _Where) -> Scenario:
    for sec, val in raw.items():
        if sec not in SECTIONS:
            raise ScenarioError(f"{where(sec)}: unknown section [{sec}]{_hint(sec, SECTIONS)}; "
                                f"valid: {', '.join(SECTIONS)}")
        if not isinstance(val, dict):
            raise ScenarioError(f"{where(sec)}: [{sec}] must be a table, not {token(val)}")
        if SECTIONS[sec] is None:
            continue
        for key in val:
            if key not in SECTIONS[sec]:
                raise ScenarioError(f"{where(sec, key)}: unknown key {key!r} in [{sec}]"
                                    f"{_hint(key, SECTIONS[sec])}; valid: "
                                    f"{', '.join(sorted(SECTIONS[sec]))}")
    _check_both_units(raw, where)
    sc = raw.get("scenario", {})
    if "name" not in sc:
        raise ScenarioError(f"{where('scenario')}: [scenario] needs a name")
    for key in ("name", "description"):
        if key in sc and not isinstance(sc[key], str):
            raise ScenarioError(f"{where('scenario', key)}: scenario.{key} = "
                                f"{token(sc[key])} must be a string")
    if not sc["name"].strip():
        raise ScenarioError(f"{where('scenario', 'name')}: scenario.name is empty")
    tags = sc.get("tags", [])
    if not isinstance(tags, list) or not all(isinstance(t, str) for t in tags):
        raise ScenarioError(f"{where('scenario', 'tags')}: scenario.tags = {token(tags)} must "
                            "be a list of strings")

    def number(sec, key, default):
        return _number(raw.get(sec, {}).get(key, default), f"{sec}.{key}", where(sec, key),
                       f"{sec}.{key}")

    duration = number("scenario", "duration", 5.0)
    timestep = number("scenario", "timestep", 0.001)
    if timestep > limits.MAX_TIMESTEP:
        raise ScenarioError(f"{where('scenario', 'timestep')}: scenario.timestep = {timestep:g}"
                            f" s is too coarse for the tyre dynamics: use at most "
                            f"{limits.MAX_TIMESTEP:g} s")
    output_interval = number("scenario", "output_interval", 0.005)
    if output_interval < timestep * (1 - 1e-9):
        raise ScenarioError(f"{where('scenario', 'output_interval')}: scenario.output_interval "
                            f"= {output_interval:g} s is shorter than scenario.timestep = "
                            f"{timestep:g} s")
    steps = output_interval / timestep
    if abs(steps - round(steps)) > 1e-6 * steps:
        raise ScenarioError(f"{where('scenario', 'output_interval')}: scenario.output_interval "
                            f"= {output_interval:g} s is not a whole number of timesteps "
                            f"({timestep:g} s): use {round(steps) * timestep:g} s")
    if output_interval > duration * (1 + 1e-9):
        raise ScenarioError(f"{where('scenario', 'output_interval')}: scenario.output_interval "
                            f"= {output_interval:g} s is longer than the run (scenario.duration "
                            f"= {duration:g} s): it would record one sample")
    veh = raw.get("vehicle", {})
    preset = veh.get("preset", "sedan")
    if not isinstance(preset, str) or not preset:
        raise ScenarioError(f"{where('vehicle', 'preset')}: vehicle.preset = {token(preset)} "
                            "must be a preset name or a path to a vehicle file")
    vset = veh.get("set", {})
    if not isinstance(vset, dict):
        raise ScenarioError(f"{where('vehicle', 'set')}: vehicle.set must be a table of "
                            "dotted keys")
    try:  # each [vehicle.set] key located at its own line (or the override that set it)
        veh_ovs = vehicle_overrides([ovl.Override(
            ovl.check_path(k, where("vehicle.set", k)), v, where("vehicle.set", k))
            for k, v in vset.items()])
        params = load_preset(_preset_path(preset, path), veh_ovs)
    except InputError as exc:
        msg = str(exc)
        if msg.startswith("unknown vehicle preset"):
            msg = f"{where('vehicle', 'preset')}: {msg}"
        raise ScenarioError(msg) from None
    try:
        tyre = make_tyre(params)
    except InputError as exc:
        raise ScenarioError(f"{where('vehicle', 'preset')}: {exc}") from None
    problem = limits.run_problem(duration, timestep, output_interval, 1, params, tyre, (
        "scenario.duration", "scenario.timestep", "scenario.output_interval"))
    if problem:
        raise ScenarioError(f"{where('scenario', 'timestep' if 'below' in problem else 'duration')}"
                            f": {problem}")
    try:
        road = road_mod.from_dict(raw.get("road", {}), where("road"))
    except (ValueError, TypeError) as exc:
        raise ScenarioError(str(exc)) from None
    init = raw.get("initial", {})
    if "speed_kmh" in init:
        speed = mps(number("initial", "speed_kmh", 0.0))
    else:
        speed = number("initial", "speed", 0.0)
    x0 = number("initial", "x", 0.0)
    course_spec = dict(raw.get("course", {}))
    _check_course(course_spec, where)
    metrics_spec = _check_metrics(raw.get("metrics", {}), where)
    scen = Scenario(name=sc["name"], description=sc.get("description", ""),
                    path=Path(path) if path else None, raw=raw, duration=duration,
                    timestep=timestep, output_interval=output_interval, vehicle_preset=preset,
                    vehicle_overrides=dict(vset), road=road, initial_speed=speed,
                    initial_x=x0, driver_spec=raw.get("driver", {}),
                    metrics_spec=metrics_spec, course_spec=course_spec,
                    origins=dict(where.origins), _vehicle_ovs=veh_ovs, _params=params)
    # build the driver once for the scenario's own car (a straight stand-in for the costlier
    # ISO 3888 line), which checks its keys and keeps its inputs within the car's limits
    course = None
    if course_spec:
        course = _make_course(course_spec, params, x0, where)
        if course.track is not None:
            course = Course(course.type, Polyline([0.0, 1.0], [0.0, 0.0]))
    _make_driver(scen.driver_spec, params, where, course, scen)
    _check_metric_needs(scen, where)
    return scen


def _number(val, name: str, loc: str, rule: str | None = None) -> float:
    """``val`` as a finite float in the range of ``RANGES[rule]``; ScenarioError otherwise."""
    val = finite_number(val, f"{loc}: {name}", ScenarioError)
    if rule in RANGES:
        lo, hi, unit = RANGES[rule]
        positive = rule in _POSITIVE
        if (val <= lo if positive else val < lo) or val > hi:
            if positive and lo == 0 and val <= 0:
                why = "must be > 0"
            else:
                why = f"must lie in {'(' if positive else '['}{lo:g}, {hi:g}]"
            raise ScenarioError(f"{loc}: {name} = {val:g} {why}{f' ({unit})' if unit else ''}")
    return val


# ------------------------------------------------------------------------------ metrics --
def _check_metrics(spec: dict, where) -> dict:
    out = {}
    for name, val in spec.items():
        if name not in METRICS:
            raise ScenarioError(f"{where('metrics', name)}: unknown metric {name!r}"
                                f"{_hint(name, METRICS)}; valid: {', '.join(METRICS)}")
        if val is False:
            continue
        if val is True:
            out[name] = {}
            continue
        if not isinstance(val, dict):
            raise ScenarioError(f"{where('metrics', name)}: metrics.{name} = {token(val)}: "
                                "give true, false or a table of options")
        for key, v in val.items():
            if key not in OPTIONS[name]:
                valid = ", ".join(sorted(OPTIONS[name])) or "none"
                raise ScenarioError(f"{where('metrics.' + name, key)}: unknown option {key!r}"
                                    f" of metric {name!r}{_hint(key, OPTIONS[name])}; valid: "
                                    f"{valid}")
            _number(v, f"metrics.{name}.{key}", where("metrics." + name, key))
        out[name] = {k: float(v) for k, v in val.items()}
    return out


def _check_metric_needs(scen: Scenario, where) -> None:
    """Each metric needs a run it can measure (module docstring)."""
    d = scen.driver_spec
    steer = d.get("steer")
    steer_type = steer.get("type", "constant") if isinstance(steer, dict) else (
        "constant" if steer is not None else None)
    speed_target = any(k in d for k in ("speed", "speed_kmh"))
    course = scen.course_spec.get("type")
    path_line = d.get("path", {}).get("line", "course") if isinstance(d.get("path"),
                                                                       dict) else None
    needs = {
        "hump": (bool(scen.road.features), "a road feature (road.features)"),
        "braking": ("brake" in d, "a brake input (driver.brake)"),
        "iso3888": (course in ("iso3888_1", "iso3888_2"),
                    "an ISO 3888 course ([course] type = 'iso3888_1' or 'iso3888_2')"),
        "iso4138": (course == "circle" or path_line == "circle",
                    "a circle to drive ([course] type = 'circle' or driver.path.line = "
                    "'circle')"),
        "iso7401_step": (steer_type == "step", "a step steer (driver.steer type = 'step')"),
        "fmvss126_sis": (steer_type == "ramp", "a steer ramp (driver.steer type = 'ramp')"),
        "fmvss126_swd": (steer_type == "sine_with_dwell",
                         "a sine with dwell (driver.steer type = 'sine_with_dwell')"),
    }
    overridden = any(not p.startswith("vehicle.set.") for p in scen.origins)
    for name, options in list(scen.metrics_spec.items()):
        ok, what = needs.get(name, (True, ""))
        if not ok and overridden:
            # the file's metric fitted the file; the overrides changed the run under it
            scen.metrics_not_computed[name] = f"needs {what}"
            del scen.metrics_spec[name]
            scen.raw.get("metrics", {}).pop(name, None)
            continue
        if not ok:
            raise ScenarioError(f"{where('metrics', name)}: metric {name!r} needs {what}; "
                                "this scenario has none")
        if name == "hump":
            if not (scen.initial_speed > 0 or speed_target):
                raise ScenarioError(f"{where('metrics', name)}: metric 'hump' needs the car to "
                                    "move: give initial.speed_kmh > 0 or a driver speed")
            lo, hi = options.get("x_from", -math.inf), options.get("x_to", math.inf)
            if not lo < hi:
                raise ScenarioError(f"{where('metrics.hump', 'x_from')}: metrics.hump.x_from "
                                    f"= {lo:g} m must be < x_to = {hi:g} m")
            if not any(f.x_start < hi and f.x_end > lo for f in scen.road.features):
                raise ScenarioError(f"{where('metrics.hump', 'x_from')}: the window x_from.."
                                    f"x_to = {lo:g}..{hi:g} m holds no road feature")


# ------------------------------------------------------------------------------- course --
def _check_course(spec: dict, where) -> None:
    if not spec:
        return
    kind = spec.get("type")
    if kind not in COURSE_TYPES:
        raise ScenarioError(f"{where('course', 'type')}: course.type = {token(kind)}"
                            f"{_hint(str(kind), COURSE_TYPES)}; valid: {', '.join(COURSE_TYPES)}")
    own = {"circle": {"type", "radius", "direction"}}.get(
        kind, SECTIONS["course"] - {"radius", "direction"})
    for key in spec:
        if key not in own:
            raise ScenarioError(f"{where('course', key)}: course.{key} does not apply to a "
                                f"{kind} course; valid: {', '.join(sorted(own))}")
        if key not in ("type", "direction", "offset_reference"):
            _number(spec[key], f"course.{key}", where("course", key), f"course.{key}")
    if kind == "circle":
        if "radius" not in spec:
            raise ScenarioError(f"{where('course')}: a circle course needs radius > 0 [m]")
        if spec.get("direction", "left") not in ("left", "right"):
            raise ScenarioError(f"{where('course', 'direction')}: course.direction = "
                                f"{token(spec['direction'])}: use 'left' or 'right'")
    elif spec.get("offset_reference", "right_edge") not in ("right_edge", "centre_line"):
        raise ScenarioError(f"{where('course', 'offset_reference')}: course.offset_reference "
                            f"= {token(spec['offset_reference'])}: use 'right_edge' or "
                            "'centre_line'")


def _make_course(spec: dict, params, x0: float, where) -> Course:
    if spec["type"] == "circle":
        d = 1 if spec.get("direction", "left") == "left" else -1
        return Course("circle", Circle.through(x0, 0.0, 0.0, float(spec["radius"]), d))
    if params is not None:
        g = params.raw["geometry"]
        dims = (g["body_width"], g["body_length"], 0.5 * (params.a - params.b))
    else:
        dims = (1.8, 4.5, 0.0)
    try:
        track = track_for(spec, *dims)
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"{where('course')}: {exc}") from None
    return Course(spec["type"], None, track)


# ------------------------------------------------------------------------------ drivers --
def _profile(spec, where, section: str, fraction_of: float = 1.0, base_dir=None
             ) -> tuple[Profile, dict]:
    if isinstance(spec, (int, float)) and not isinstance(spec, bool):
        return Constant(_number(spec, section, where(*_split(section)))), {}
    if not isinstance(spec, dict):
        raise ScenarioError(f"{where(*_split(section))}: {section} = {token(spec)} must be a "
                            "number or a table")
    kind = spec.get("type", "constant")
    if kind not in PROFILE_KEYS:
        raise ScenarioError(f"{where(section, 'type')}: {section}.type = {token(kind)}"
                            f"{_hint(kind, PROFILE_KEYS)}; valid: {', '.join(PROFILE_KEYS)}")
    allowed = PROFILE_KEYS[kind] | PROFILE_COMMON
    for key in spec:
        if key not in allowed:
            raise ScenarioError(f"{where(section, key)}: unknown key {key!r} for a {kind} "
                                f"profile; valid: {', '.join(sorted(allowed))}")
    units = spec.get("units", "rad")
    valid_units = ("rad", "deg", "N m", "fraction") if section in ("driver.drive",
                                                                   "driver.brake") \
        else ("rad", "deg", "N m")
    if units not in valid_units:
        raise ScenarioError(f"{where(section, 'units')}: {section}.units = {token(units)}: use "
                            f"{', '.join(repr(u) for u in valid_units)}")
    scale = math.pi / 180 if units == "deg" else (fraction_of if units == "fraction" else 1.0)
    for key in spec:  # every number of the profile (times and values of a table below)
        if key in ("type", "at", "units", "csv", "time_column", "value_column", "times",
                   "values"):
            continue
        _number(spec[key], f"{section}.{key}", where(section, key),
                f"profile.{key}" if key in ("t0", "frequency", "cycles", "dwell",
                                            "rate_limit") else None)
    args = {k: v for k, v in spec.items() if k in PROFILE_KEYS[kind]}
    try:
        if kind == "constant":
            prof = Constant(scale * args.get("value", 0.0))
        elif kind == "step":
            if "rate" in args and not args["rate"] > 0:
                raise ScenarioError(f"{where(section, 'rate')}: {section}.rate = "
                                    f"{args['rate']:g} must be > 0 (per second)")
            prof = Step(scale * args["value"], args.get("t0", 0.0),
                        scale * args.get("rate", math.inf))
        elif kind == "ramp":
            if "limit" in args and not args["limit"] > 0:
                raise ScenarioError(f"{where(section, 'limit')}: {section}.limit = "
                                    f"{args['limit']:g} must be > 0")
            prof = Ramp(scale * args["rate"], args.get("t0", 0.0),
                        scale * args.get("limit", math.inf))
        elif kind == "sine":
            prof = Sine(scale * args["amplitude"], args["frequency"], args.get("t0", 0.0),
                        args.get("cycles", 1.0))
        elif kind == "sine_with_dwell":
            prof = SineWithDwell(scale * args["amplitude"], args.get("frequency", 0.7),
                                 args.get("dwell", 0.5), args.get("t0", 0.0))
        else:
            prof = _table(args, where, section, base_dir)
            prof.values = prof.values * scale
        if "offset" in spec:
            prof = Scaled(prof, 1.0, scale * float(spec["offset"]))
    except KeyError as exc:
        raise ScenarioError(f"{where(section)}: a {kind} profile needs key "
                            f"{exc.args[0]!r}") from None
    except InputError:
        raise
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"{where(section)}: {section}: {exc}") from None
    return prof, spec


def _split(section: str) -> tuple[str, str]:
    parent, _, key = section.rpartition(".")
    return parent, key


def _table(args: dict, where, section: str, base_dir) -> Table:
    """A table profile from ``csv`` (a file relative to the scenario) or times/values."""
    if "csv" in args:
        if "times" in args or "values" in args:
            raise ScenarioError(f"{where(section, 'csv')}: give a table either as csv or as "
                                "times and values, not both")
        for key in ("csv", "time_column", "value_column"):
            if key in args and not isinstance(args[key], str):
                raise ScenarioError(f"{where(section, key)}: {section}.{key} = "
                                    f"{token(args[key])} must be a string")
        csv_path = Path(args["csv"])
        if not csv_path.is_absolute() and base_dir is not None:
            csv_path = Path(base_dir) / csv_path
        try:
            return Table.from_csv(csv_path, args.get("time_column", "time"),
                                  args.get("value_column", "value"))
        except InputError as exc:
            raise ScenarioError(f"{where(section, 'csv')}: {section}.csv: {exc}") from None
    for key in ("times", "values"):
        v = args.get(key)
        if v is None:
            raise KeyError(key)
        if not isinstance(v, list) or not all(
                isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                for x in v):
            raise ScenarioError(f"{where(section, key)}: {section}.{key} must be a list of "
                                "finite numbers")
    return Table(args["times"], args["values"])


def _path_follower(spec, params, where, course) -> PathFollower:
    sec = "driver.path"
    if not isinstance(spec, dict):
        raise ScenarioError(f"{where(sec)}: driver.path = {token(spec)} must be a table")
    for key in spec:
        if key not in PATH_KEYS:
            raise ScenarioError(f"{where(sec, key)}: unknown key {key!r} in driver.path"
                                f"{_hint(key, PATH_KEYS)}; valid: {', '.join(sorted(PATH_KEYS))}")
    line = spec.get("line", "course")
    for key in ("radius", "preview_time", "min_preview", "stanley_gain", "soft_speed",
                "feedforward_preview", "integral_gain", "understeer_gradient", "rate_limit",
                "max_steer"):
        if key in spec:
            _number(spec[key], f"driver.path.{key}", where(sec, key), f"path.{key}")
    if line == "course":
        if course is None:
            raise ScenarioError(f"{where(sec, 'line')}: driver.path.line = 'course' needs a "
                                "[course] section (or line = 'circle' / 'points')")
        path = course.path
    elif line == "circle":
        if "radius" not in spec:
            raise ScenarioError(f"{where(sec)}: driver.path.line = 'circle' needs radius [m]")
        direction = spec.get("direction", "left")
        if direction not in ("left", "right"):
            raise ScenarioError(f"{where(sec, 'direction')}: driver.path.direction = "
                                f"{token(direction)}: use 'left' or 'right'")
        d = 1 if direction == "left" else -1
        path = Circle.through(0.0, 0.0, 0.0, float(spec["radius"]), d)
    elif line == "points":
        for key in ("x", "y"):
            v = spec.get(key)
            if v is None:
                raise ScenarioError(f"{where(sec)}: driver.path.line = 'points' needs {key!r}")
            if not isinstance(v, list) or not all(
                    isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c)
                    for c in v):
                raise ScenarioError(f"{where(sec, key)}: driver.path.{key} must be a list of "
                                    "finite numbers [m]")
        try:
            path = Polyline(spec["x"], spec["y"])
        except ValueError as exc:
            raise ScenarioError(f"{where(sec)}: driver.path: {exc}") from None
    else:
        raise ScenarioError(f"{where(sec, 'line')}: driver.path.line = {token(line)}; valid: "
                            "course, circle, points")
    method = spec.get("method", "pure_pursuit")
    if method not in ("pure_pursuit", "stanley"):
        raise ScenarioError(f"{where(sec, 'method')}: driver.path.method = {token(method)}"
                            f"{_hint(method, ('pure_pursuit', 'stanley'))}; valid: "
                            "pure_pursuit, stanley")
    kw = {k: float(spec[k]) for k in ("preview_time", "min_preview", "stanley_gain",
                                      "soft_speed", "feedforward_preview", "integral_gain",
                                      "understeer_gradient", "rate_limit", "max_steer")
          if k in spec}
    kw["method"] = method
    limit = params["steering.max_road_wheel_angle"]
    if kw.get("max_steer", 0.0) > limit:
        raise ScenarioError(f"{where(sec, 'max_steer')}: driver.path.max_steer = "
                            f"{kw['max_steer']:g} rad exceeds the car's "
                            f"steering.max_road_wheel_angle = {limit:g} rad")
    try:
        return PathFollower.for_vehicle(params, path, **kw)
    except ValueError as exc:
        raise ScenarioError(f"{where(sec)}: driver.path: {exc}") from None


def _speed_target(spec, where, duration: float) -> Profile:
    key = "speed_kmh" if "speed_kmh" in spec else "speed"
    val = spec[key]
    scale = mps(1.0) if key == "speed_kmh" else 1.0
    if isinstance(val, dict):
        if "units" in val:
            raise ScenarioError(f"{where('driver.' + key, 'units')}: a speed profile has no "
                                f"units key (driver.{key} is in {'km/h' if scale < 1 else 'm/s'})")
        prof, _ = _profile(val, where, f"driver.{key}")
        target = Scaled(prof, scale, 0.0)
    else:
        target = Constant(_number(val, f"driver.{key}", where("driver", key)) * scale)
    _, top, _ = RANGES["initial.speed"]
    lo, hi = _bounds(target, duration)
    if lo < 0 or hi > top:
        unit = "km/h" if scale < 1 else "m/s"
        raise ScenarioError(f"{where('driver', key)}: the speed target driver.{key} ranges "
                            f"over {lo / scale:g}..{hi / scale:g} {unit} within the run: it "
                            f"must stay within 0..{top / scale:g} {unit}")
    return target


def _bounds(profile, duration: float) -> tuple[float, float]:
    """(lowest, highest) value of ``profile`` over 0 <= t <= duration: exact for the
    profiles of vehicle.drivers, sampled for any other."""
    d = duration
    if isinstance(profile, Constant):
        return profile.value, profile.value
    if isinstance(profile, Scaled):
        lo, hi = _bounds(profile.profile, d)
        a, b = profile.gain * lo + profile.offset, profile.gain * hi + profile.offset
        return min(a, b), max(a, b)
    if isinstance(profile, Step):
        if profile.t0 >= d:
            return 0.0, 0.0
        v = profile.value if math.isinf(profile.rate) else math.copysign(
            min(abs(profile.value), profile.rate * (d - profile.t0)), profile.value)
        return min(0.0, v), max(0.0, v)
    if isinstance(profile, Ramp):
        v = profile.rate * max(0.0, d - profile.t0)
        v = math.copysign(min(abs(v), profile.limit), v)
        return min(0.0, v), max(0.0, v)
    if isinstance(profile, Sine):
        span = min(profile.cycles / profile.frequency, d - profile.t0)
        if span <= 0:
            return 0.0, 0.0
        phase = 2 * math.pi * profile.frequency * span
        top = 1.0 if phase >= math.pi / 2 else math.sin(phase)
        bottom = -1.0 if phase >= 1.5 * math.pi else min(0.0, math.sin(phase))
        a = profile.amplitude
        return (a * bottom, a * top) if a >= 0 else (a * top, a * bottom)
    if isinstance(profile, SineWithDwell):
        return (-abs(profile.amplitude), abs(profile.amplitude)) if d > profile.t0 else (0, 0)
    if isinstance(profile, Table):
        times = [t for t in profile.times if 0.0 <= t <= d] + [0.0, d]
        vals = [float(v) for v in np.interp(times, profile.times, profile.values)]
        return min(vals), max(vals)
    vals = [profile(d * i / CHECK_SAMPLES) for i in range(CHECK_SAMPLES + 1)]
    return min(vals), max(vals)


def _check_steer(steering: Steering, spec, params, where, duration: float) -> None:
    """The road-wheel angle of an open-loop steer stays within the car's limit."""
    limit = params["steering.max_road_wheel_angle"]
    ratio = steering.ratio if steering.at == "steering_wheel" else 1.0
    lo, hi = _bounds(steering.profile, duration)
    worst = max(abs(lo), abs(hi)) / ratio
    if worst > limit * (1 + 1e-9):
        key = next((k for k in ("amplitude", "value", "rate", "limit", "values", "csv")
                    if isinstance(spec, dict) and k in spec), None)
        name = f"driver.steer{'.' + key if key else ''}"
        raise ScenarioError(f"{where('driver.steer', key) if key else where('driver', 'steer')}"
                            f": {name} asks up to {worst:.4g} rad at the road wheels within "
                            f"the run, beyond the car's steering.max_road_wheel_angle = "
                            f"{limit:g} rad; it would be clipped"
                            + (" (a ramp takes a limit)" if isinstance(steering.profile, Ramp)
                               else ""))


def _make_driver(spec: dict, params, where, course=None, scen: Scenario | None = None
                 ) -> Driver:
    duration = scen.duration if scen is not None else 0.0
    base_dir = scen.path.parent if scen is not None and scen.path is not None else None
    if "path" in spec:
        if "steer" in spec:
            raise ScenarioError(f"{where('driver', 'steer')}: give either an open-loop steer "
                                "profile or a driver.path, not both")
        steering = _path_follower(spec["path"], params, where, course)
    else:
        steer_spec = spec.get("steer", 0.0)
        prof, s = _profile(steer_spec, where, "driver.steer", base_dir=base_dir)
        at = s.get("at", "road_wheel") if isinstance(s, dict) else "road_wheel"
        if at not in ("road_wheel", "steering_wheel"):
            raise ScenarioError(f"{where('driver.steer', 'at')}: driver.steer.at = "
                                f"{token(at)}: use 'road_wheel' or 'steering_wheel'")
        rate_limit = float(s.get("rate_limit", math.inf)) if s else math.inf
        steering = Steering(prof, at=at, ratio=params["steering.ratio"], rate_limit=rate_limit)
        _check_steer(steering, s, params, where, duration)
    if "speed" in spec or "speed_kmh" in spec:
        if "drive" in spec:
            raise ScenarioError(f"{where('driver', 'drive')}: give either a speed target or an "
                                "open-loop drive profile, not both")
        if "brake" in spec:
            raise ScenarioError(f"{where('driver', 'brake')}: driver.brake would have no "
                                "effect: the speed target (driver.speed or speed_kmh) drives "
                                "and brakes; remove one of them (release_time lets go)")
        kp = _number(spec.get("kp", 2.0), "driver.kp", where("driver", "kp"), "driver.kp")
        ki = _number(spec.get("ki", 0.5), "driver.ki", where("driver", "ki"), "driver.ki")
        lon = SpeedPI(_speed_target(spec, where, duration), kp=kp, ki=ki)
    else:
        for key in ("kp", "ki"):
            if key in spec:
                raise ScenarioError(f"{where('driver', key)}: driver.{key} would have no "
                                    "effect: it is a gain of the speed controller, and the "
                                    "driver has no speed target (driver.speed or speed_kmh)")
        max_drive = params["driveline.max_torque"]
        max_brake = params["brakes.max_torque"]
        drive, _ = _profile(spec.get("drive", 0.0), where, "driver.drive", max_drive,
                            base_dir)
        brake, bspec = _profile(spec.get("brake", 0.0), where, "driver.brake", max_brake,
                                base_dir)
        if _bounds(brake, duration)[0] < 0:
            raise ScenarioError(f"{where(*_split('driver.brake'))}: driver.brake goes down to "
                                f"{_bounds(brake, duration)[0]:g} N m within the run: a brake "
                                "torque must be >= 0")
        lon = OpenLoopTorque(drive, brake)
    if "release_time" in spec or "release_x" in spec:
        vals = {key: _number(spec[key], f"driver.{key}", where("driver", key), f"driver.{key}")
                for key in ("release_time", "release_x") if key in spec}
        lon = Release(lon, time=vals.get("release_time", math.inf),
                      x=vals.get("release_x", math.inf))
    return Driver(steering, lon)


__all__ = ["Scenario", "ScenarioError", "load_scenario", "from_dict", "find_scenario",
           "list_scenarios", "split_overrides", "Course", "SECTIONS"]
