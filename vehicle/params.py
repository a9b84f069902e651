"""Vehicle parameters: one TOML file describes one car; this module reads and checks it.

Signs, units and the meaning of each rate: vehicle.conventions. Every number of a car lives
in its TOML file (presets in vehicle/presets/); everything computed from them lives in
vehicle.derived. The schema below is the single list of valid keys, with units and rules.

Every number has a type and a plausible range (the rule of its schema line): wide enough for
any road vehicle and for the limiting cases of closed-form checks (a near-massless wheel, a
near-rigid tyre, a tyre without cornering stiffness), narrow enough to catch absurd
magnitudes (1e300, 1e-12) and wrong signs; values outside are errors naming the file and line (or the override that set them),
the key, the value and the valid range. Relations between values are checked too: the CG
inside the wheelbase, a physical inertia tensor, a car that stands up in roll, a tyre that is
not crushed by its static load. ``tyre.model`` accepts every model registered with
:func:`vehicle.tyres.register`.

Overrides use the dotted-path language of vehicle.overrides (``suspension.front.spring_rate
=30000``, with or without a leading ``vehicle.``), from Python (:func:`load_vehicle`
``overrides=``) and from the command line (``--set``); an error caused by an override names
the override, not the file's line.
"""
from __future__ import annotations

import difflib
import functools
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vehicle import overrides as ovl
from vehicle import paths
from vehicle.conventions import GRAVITY
from vehicle.userio import InputError, finite_number, read_toml, token


class ParameterError(InputError):
    """A vehicle or scenario file holds an invalid key or value; the message says which."""


# --------------------------------------------------------------------------------------------
# Schema: section -> key -> (type, default or REQUIRED, rule, unit/meaning)
# rules: a Range of plausible values (numbers), "any", a tuple of allowed strings, or
# TYRE_MODELS (the names registered in vehicle.tyres).
# --------------------------------------------------------------------------------------------
REQUIRED = object()
TYRE_MODELS = "registered tyre model"


@dataclass(frozen=True)
class Range:
    """Plausible values of a number for a road vehicle (from a go-kart to a heavy truck):
    ``lo <= v <= hi``, with ``lo`` excluded when ``open_lo`` (a quantity that must be > 0)."""

    lo: float
    hi: float
    open_lo: bool = False

    def text(self) -> str:
        return f"{'(' if self.open_lo else '['}{self.lo:g}, {self.hi:g}]"

    def violation(self, v: float) -> str | None:
        """None if ``v`` is valid, else what it must be (``"must be > 0"``, ...)."""
        if v <= self.lo if self.open_lo else v < self.lo:
            if v <= 0 and (self.lo > 0 or self.open_lo):  # a quantity that must be positive
                return "must be > 0"
            if self.lo == 0:
                return "must be >= 0"
            return f"must be {'>' if self.open_lo else '>='} {self.lo:g}"
        if v > self.hi:
            return f"must be <= {self.hi:g}"
        return None


def pos(hi: float, lo: float = 0.0) -> Range:
    """A positive quantity: (0, hi], or [lo, hi] when a physical lower bound is given."""
    return Range(lo, hi, open_lo=lo == 0.0)


def nonneg(hi: float) -> Range:
    return Range(0.0, hi)


FRACTION = Range(0.0, 1.0)

_AXLE_SCHEMA = {
    "type": (str, "equivalent", ("equivalent", "double_wishbone", "mcpherson"),
             "suspension model of this axle: equivalent (vertical slide) or a linkage "
             "(vehicle.linkage; shipped hardpoints: double_wishbone front and rear, "
             "mcpherson front)"),
    "hardpoints": (str, "", "any", "linkage types: hardpoint file, a shipped name "
                   "(sedan_dw_front) or a path (relative to the vehicle file); "
                   "empty = the shipped file of the type"),
    "spring_rate": (float, REQUIRED, pos(1e9, 100.0), "N/m, wheel rate per corner"),
    "damping": (float, REQUIRED, nonneg(1e8), "N s/m, wheel rate per corner"),
    "bump_clearance": (float, 0.08, pos(0.5), "m of jounce from design position to bump stop"),
    "rebound_clearance": (float, 0.10, pos(0.5), "m of rebound from design position to stop"),
    "bump_stop_rate": (float, 2.0e5, pos(1e10, 1e3), "N/m, rate of the travel stops"),
    "anti_roll_bar_rate": (float, 0.0, nonneg(1e9),
                           "N/m per metre of left-right relative travel (vehicle.conventions)"),
    "unsprung_mass": (float, REQUIRED, pos(2000.0, 1e-10), "kg per corner"),
    "wheel_spin_inertia": (float, REQUIRED, pos(200.0, 1e-10), "kg m^2 per wheel, about the spin axis"),
}

SCHEMA: dict[str, dict[str, tuple]] = {
    "meta": {
        "name": (str, REQUIRED, "any", "preset name"),
        "description": (str, "", "any", "one line"),
        "source": (str, "", "any", "citation of the numbers"),
    },
    "mass": {
        "sprung_mass": (float, REQUIRED, pos(60000.0, 10.0), "kg"),
        "roll_inertia": (float, REQUIRED, pos(1e6, 0.1), "kg m^2, Ixx of the sprung mass about its CG"),
        "pitch_inertia": (float, REQUIRED, pos(1e7, 0.1), "kg m^2, Iyy"),
        "yaw_inertia": (float, REQUIRED, pos(1e7, 0.1), "kg m^2, Izz"),
        "product_xz": (float, 0.0, Range(-1e6, 1e6), "kg m^2, product of inertia: integral of x z dm (the tensor holds -Ixz)"),
        "cg_to_front_axle": (float, REQUIRED, pos(20.0), "m, sprung CG behind the front axle"),
        "cg_height": (float, REQUIRED, pos(5.0, 0.05), "m, sprung CG above ground at design ride height"),
    },
    "geometry": {
        "wheelbase": (float, REQUIRED, pos(20.0, 0.5), "m"),
        "track_front": (float, REQUIRED, pos(4.0, 0.3), "m"),
        "track_rear": (float, REQUIRED, pos(4.0, 0.3), "m"),
        "body_length": (float, 4.5, pos(30.0, 0.5), "m, for visuals and cone strikes"),
        "body_width": (float, 1.8, pos(5.0, 0.3), "m, for visuals and lane widths"),
        "body_mesh": (str, "", "any", "OBJ or STL file drawn as the body in videos (vehicle "
                      "axes, scaled to body_length x body_width), relative to the vehicle "
                      "file; empty: a body made from the dimensions (vehicle.render.carbody)"),
    },
    "body": {
        "torsional_stiffness": (float, 0.0, nonneg(1e9),
                                "N m/rad between front and rear halves; 0 = rigid body"),
        "torsional_damping": (float, 0.0, nonneg(1e7), "N m s/rad"),
        "rollover_guard": (bool, False, "any",
                           "a chassis collision box against the floor plane (rollover runs)"),
    },
    "suspension.front": _AXLE_SCHEMA,
    "suspension.rear": _AXLE_SCHEMA,
    "steering": {
        "ratio": (float, 16.0, pos(100.0, 1.0), "steering-wheel angle per road-wheel angle"),
        "ackermann": (float, 0.5, FRACTION, "0 parallel steer, 1 full Ackermann"),
        "max_road_wheel_angle": (float, 0.6, pos(1.2), "rad"),
        "stiffness": (float, 6.2e5, pos(1e9, 1e3), "N m/rad at each road wheel: the steering "
                      "system holding the commanded angle (a position servo, vehicle.build)"),
        "damping": (float, 5.6e3, nonneg(1e7), "N m s/rad at each road wheel (the servo's)"),
    },
    "tyre": {
        "model": (str, "fiala", TYRE_MODELS, "tyre model (vehicle.tyres.register adds models)"),
        "file": (str, "", "any", ".tir file for magic_formula, relative to the vehicle file"),
        "transient": (bool, True, "any", "first-order relaxation of the slips (low speed)"),
        "low_speed_damping": (float, 8000.0, nonneg(1e6),
                              "N s/m, extra slip damping below low_speed (vehicle.contact)"),
        "low_speed": (float, 2.0, pos(20.0), "m/s, speed under which low_speed_damping fades in"),
        "contact_points": (int, 1, Range(1, 64),
                           "1: single-point contact; N >= 3: N radial springs (enveloping)"),
        "contact_half_angle": (float, 0.6, pos(1.5),
                               "rad, half the arc the enveloping springs cover"),
        "carcass_damping_ratio": (float, 0.3, nonneg(5.0),
                                  "damping ratio of the slip-deflection springs (vehicle.contact)"),
    },
    "tyre.fiala": {
        "unloaded_radius": (float, REQUIRED, pos(2.0, 0.05), "m"),
        "width": (float, REQUIRED, pos(1.5, 0.02), "m"),
        "vertical_stiffness": (float, REQUIRED, pos(1e14, 1e3), "N/m"),
        "vertical_damping": (float, REQUIRED, nonneg(1e8), "N s/m"),
        "cslip": (float, REQUIRED, pos(1e10), "N per unit slip ratio"),
        "calpha": (float, REQUIRED, pos(1e10), "N/rad"),
        "umin": (float, REQUIRED, pos(5.0, 0.01), "friction at full slide"),
        "umax": (float, REQUIRED, pos(5.0, 0.01), "friction at zero slip"),
        "rolling_resistance": (float, 0.0, nonneg(0.5), "Fx_rr / Fz"),
        "relaxation_length_kappa": (float, 0.3, pos(10.0, 1e-3), "m"),
        "relaxation_length_alpha": (float, 0.5, pos(10.0, 1e-3), "m"),
    },
    "driveline": {
        "layout": (str, "rwd", ("rwd", "fwd", "awd"), "driven axles"),
        "front_torque_fraction": (float, 0.5, FRACTION, "awd only: share of drive torque in front"),
        "max_torque": (float, 4000.0, pos(1e6), "N m, total drive torque at the wheels"),
        "max_power": (float, 1.25e5, pos(1e7), "W, at the wheels"),
    },
    "brakes": {
        "front_fraction": (float, 0.66, FRACTION, "brake balance: share of brake torque in front"),
        "max_torque": (float, 8000.0, pos(1e6), "N m, total brake torque"),
    },
}
# tyre.linear takes the Fiala keys (umin/umax unused) plus a pneumatic trail.
SCHEMA["tyre.linear"] = {
    **{k: v for k, v in SCHEMA["tyre.fiala"].items() if k not in ("umin", "umax")},
    "trail": (float, 0.0, nonneg(0.5), "m, pneumatic trail for Mz"),
}
_OPTIONAL_SECTIONS = {"tyre.fiala", "tyre.linear"}
#: the first segments of vehicle keys (vehicle.overrides)
_ROOTS = tuple(dict.fromkeys(section.split(".")[0] for section in SCHEMA))


# --------------------------------------------------------------------------------------------
# Typed view of a validated file
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Axle:
    """Suspension and wheel numbers of one axle; rates are per corner (vehicle.conventions)."""

    type: str
    spring_rate: float
    damping: float
    bump_clearance: float
    rebound_clearance: float
    bump_stop_rate: float
    anti_roll_bar_rate: float
    unsprung_mass: float
    wheel_spin_inertia: float
    track: float
    x: float  # m, axle position ahead of the sprung CG (front > 0, rear < 0)
    hardpoints: str = ""  # linkage axles: the resolved hardpoint file (a path); else ""


@dataclass(frozen=True)
class VehicleParams:
    """A validated car. ``raw`` is the nested dict it was built from (for overrides, saving)."""

    name: str
    raw: dict
    source_path: Path | None
    front: Axle
    rear: Axle
    tyre_model: str
    tyre_file: Path | None
    extra: dict = field(default_factory=dict)

    # convenient accessors of the flat sections
    def __getitem__(self, dotted: str) -> Any:
        return get_path(self.raw, dotted)

    @property
    def axles(self) -> tuple[Axle, Axle]:
        return (self.front, self.rear)

    @property
    def sprung_mass(self) -> float:
        return self.raw["mass"]["sprung_mass"]

    @property
    def wheelbase(self) -> float:
        return self.raw["geometry"]["wheelbase"]

    @property
    def a(self) -> float:
        """Sprung CG to front axle [m]."""
        return self.raw["mass"]["cg_to_front_axle"]

    @property
    def b(self) -> float:
        """Sprung CG to rear axle [m]."""
        return self.wheelbase - self.a

    @property
    def cg_height(self) -> float:
        return self.raw["mass"]["cg_height"]

    def with_overrides(self, overrides) -> "VehicleParams":
        """A new car with overrides (vehicle.overrides: a dict, PATH=VALUE strings or
        Override objects) applied and validated again."""
        return from_dict(self.raw, self.source_path, overrides=overrides)

    def to_toml(self) -> str:
        """The car as TOML text (reads back to the same parameters)."""
        return dump_toml(self.raw)


# --------------------------------------------------------------------------------------------
# Dotted paths and overrides (the language: vehicle.overrides)
# --------------------------------------------------------------------------------------------
def get_path(tree: dict, dotted: str) -> Any:
    node: Any = tree
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            raise ParameterError(f"no parameter {dotted!r}")
        node = node[part]
    return node


parse_value = ovl.parse_value


def parse_override(item) -> tuple[str, Any]:
    """``"a.b.c=1.5"`` (or an Override) -> ``("a.b.c", 1.5)`` (vehicle.overrides)."""
    ov = item if isinstance(item, ovl.Override) else ovl.parse_item(item)
    return ov.path, ov.value


def is_vehicle_path(path: str) -> bool:
    """True when the first segment of ``path`` (after an optional ``vehicle.``) is a section
    of the vehicle file (vehicle.overrides)."""
    parts = path.split(".")
    if parts[0] == "vehicle" and len(parts) > 1 and parts[1] != "preset":
        parts = parts[1:]
    return parts[0] in _ROOTS


def vehicle_path(path: str) -> str:
    """``path`` without its optional leading ``vehicle.``."""
    return path[len("vehicle."):] if path.startswith("vehicle.") and is_vehicle_path(path) \
        else path


def vehicle_overrides(overrides, origin: str = "Python") -> list[ovl.Override]:
    """Overrides (any form vehicle.overrides.parse takes) as vehicle keys, each checked to
    name a key of the schema; a scenario key or an unknown key is an error naming the
    override and the nearest valid key."""
    out = []
    for ov in ovl.parse(overrides, origin):
        path = vehicle_path(ov.path)
        section, _, key = path.rpartition(".")
        if path in SCHEMA:
            raise ov.fail(f"{path!r} names the section [{path}]; give one of its keys: "
                          f"{', '.join(SCHEMA[path])}", ParameterError)
        if section not in SCHEMA:
            near = _nearest(section, SCHEMA.keys()) or _nearest(path, _all_keys())
            note = "" if near or path.split(".")[0] in _ROOTS else (
                "; scenario keys (initial.*, driver.*, road.*, scenario.*) apply only where "
                "a scenario runs")
            raise ov.fail(f"unknown section {section or path!r}{near} for {path!r}; valid "
                          f"vehicle sections: {', '.join(SCHEMA)}{note}", ParameterError)
        if key not in SCHEMA[section]:
            raise ov.fail(f"unknown key {key!r} in [{section}]"
                          f"{_nearest(key, SCHEMA[section].keys())}; valid keys: "
                          f"{', '.join(SCHEMA[section])}", ParameterError)
        out.append(ov.with_path(path))
    ovl.check_unique(out)
    return out


def apply_overrides(raw: dict, overrides) -> dict:
    """Copy of ``raw`` with vehicle overrides set (unknown paths are errors naming the
    nearest key); the values are checked when the result is validated (:func:`from_dict`)."""
    return ovl.applied(raw, vehicle_overrides(overrides))


def _all_keys():
    return [f"{sec}.{k}" for sec, keys in SCHEMA.items() for k in keys]


def _nearest(word: str, options) -> str:
    match = difflib.get_close_matches(word, list(options), n=1, cutoff=0.5)
    return f" (did you mean {match[0]!r}?)" if match else ""


def _inactive(raw: dict, path: str, overridden) -> str | None:
    """Why overriding ``path`` would change nothing in car ``raw`` (before validation: absent
    keys take their schema defaults), or None. A key made inactive by another key that is
    itself overridden (``overridden``: their paths) is not reported: varying both together
    (a sweep over body stiffness with a fixed damping, 0 included) is deliberate."""
    def get(section: str, key: str):
        node = raw
        for part in section.split("."):
            node = node.get(part, {}) if isinstance(node, dict) else {}
        default = SCHEMA[section][key][1]
        return node.get(key, default) if isinstance(node, dict) else default

    section, _, key = path.rpartition(".")
    model, layout = get("tyre", "model"), get("driveline", "layout")
    rules = (
        (section in ("tyre.fiala", "tyre.linear") and section != f"tyre.{model}", "tyre.model",
         f"tyre.model = {model!r} does not use [{section}]"),
        (path == "tyre.file" and model != "magic_formula", "tyre.model",
         f"tyre.file is read only by tyre.model = 'magic_formula', not {model!r}"),
        (path == "driveline.front_torque_fraction" and layout != "awd", "driveline.layout",
         f"driveline.layout = {layout!r}: the torque split applies to 'awd' only"),
        (path == "tyre.contact_half_angle" and get("tyre", "contact_points") == 1,
         "tyre.contact_points",
         "tyre.contact_points = 1 (single-point contact) has no enveloping arc"),
        (path == "body.torsional_damping" and get("body", "torsional_stiffness") == 0,
         "body.torsional_stiffness",
         "body.torsional_stiffness = 0 (a rigid body) has no twist to damp"),
    )
    return next((why for hit, by, why in rules if hit and by not in overridden), None)


# --------------------------------------------------------------------------------------------
# Loading and validation
# --------------------------------------------------------------------------------------------
def find_line(text: str, section: str, key: str | None = None) -> int | None:
    """1-based line of ``key`` inside ``[section]`` of TOML ``text`` (best effort)."""
    return _line_index(text).get((section, key))


@functools.lru_cache(maxsize=32)
def _line_index(text: str) -> dict:
    """(section, key) -> first line of that key in that section, (section, None) -> the
    section's header line; one pass over the text (validation asks for every key)."""
    index: dict = {}
    current = ""
    for num, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if s.startswith("[") and s.endswith("]"):
            current = s.strip("[]").strip()
            index.setdefault((current, None), num)
            continue
        if "=" in s:
            index.setdefault((current, s.split("=", 1)[0].strip().strip("\"'")), num)
    return index


def _where(path: Path | None, text: str | None, section: str, key: str | None,
           origins: dict | None = None) -> str:
    """Where to point a message about ``section.key``: the override that set it, else the
    file and line."""
    if origins and key is not None and f"{section}.{key}" in origins:
        return origins[f"{section}.{key}"]
    loc = str(path) if path else "<parameters>"
    line = find_line(text, section, key) if text else None
    return f"{loc}:{line}" if line else loc


def load_vehicle(path: str | Path, overrides=None) -> VehicleParams:
    """Read and validate a vehicle TOML file with overrides (vehicle.overrides) applied."""
    path = Path(path)
    raw, text = read_toml(path, "vehicle file", ParameterError)
    return from_dict(raw, path, text, overrides=overrides)


def load_preset(name: str, overrides=None) -> VehicleParams:
    """A shipped preset by name (``sedan``), or a path to a vehicle file (``*.toml``)."""
    if not isinstance(name, (str, Path)):
        raise ParameterError(f"vehicle {token(name)}: give a preset name or a vehicle file "
                             "path")
    candidate = Path(name)
    if candidate.suffix == ".toml" or os.sep in str(name):
        return load_vehicle(candidate, overrides)
    available = paths.preset_names()
    if name not in available:
        raise ParameterError(f"unknown vehicle preset {token(str(name))}"
                             f"{_nearest(str(name), available)}; shipped presets: "
                             f"{', '.join(available)} (or give a path to a .toml file)")
    return load_vehicle(paths.preset_path(name), overrides)


def from_dict(raw: dict, source_path: Path | None = None, text: str | None = None,
              overrides=None) -> VehicleParams:
    """Validate a nested dict (with ``overrides`` applied) against SCHEMA; the typed car."""
    if not isinstance(raw, dict):
        raise ParameterError(f"{source_path or '<parameters>'}: a vehicle must be a table of "
                             "sections")
    ovs = vehicle_overrides(overrides)
    raw = ovl.applied(raw, ovs)
    origins = {o.path: o.origin for o in ovs}
    for ov in ovs:
        reason = _inactive(raw, ov.path, origins)
        if reason:
            raise ov.fail(f"{ov.path} would have no effect: {reason}", ParameterError)
    flat_sections = _flatten_sections(raw, source_path, text, origins)
    model = flat_sections.get("tyre", {}).get("model", "fiala")
    needed = set(SCHEMA) - _OPTIONAL_SECTIONS
    if model in ("fiala", "linear"):
        needed.add(f"tyre.{model}")
    for section in sorted(needed | (set(flat_sections) & _OPTIONAL_SECTIONS)):
        given = flat_sections.get(section, {})
        spec = SCHEMA[section]
        for key, (typ, default, rule, unit) in spec.items():
            if key not in given:
                if default is REQUIRED:
                    raise ParameterError(
                        f"{_where(source_path, text, section, None)}: [{section}] is missing "
                        f"required key {key!r} ({unit})")
                given[key] = default
                continue
            given[key] = _check_value(given[key], typ, rule, section, key, unit,
                                      lambda s=section, k=key: _where(source_path, text, s,
                                                                      k, origins))
        _set_section(raw, section, given)
    _check_relations(raw, lambda sec, key=None: _where(source_path, text, sec, key, origins),
                     origins)
    return _build(raw, source_path, origins, text)


def _flatten_sections(raw: dict, source_path, text, origins) -> dict[str, dict]:
    """{"suspension.front": {...}, ...}; unknown sections and keys are errors."""
    out: dict[str, dict] = {}

    def walk(node: dict, prefix: str):
        values = {}
        for key, val in node.items():
            dotted = f"{prefix}.{key}" if prefix else key
            if isinstance(val, dict):
                if dotted not in SCHEMA and not any(s.startswith(dotted + ".") for s in SCHEMA):
                    raise ParameterError(
                        f"{_where(source_path, text, dotted, None)}: unknown section "
                        f"[{dotted}]{_nearest(dotted, SCHEMA.keys())}; valid sections: "
                        f"{', '.join(SCHEMA)}")
                walk(val, dotted)
            else:
                if prefix not in SCHEMA:
                    where = _where(source_path, text, prefix, key, origins)
                    what = (f"[{dotted}] must be a table of keys" if dotted in SCHEMA or any(
                        s.startswith(dotted + ".") for s in SCHEMA) else
                        f"key {key!r} outside a valid section")
                    raise ParameterError(f"{where}: {what}; valid sections: "
                                         f"{', '.join(SCHEMA)}")
                if key not in SCHEMA[prefix]:
                    raise ParameterError(
                        f"{_where(source_path, text, prefix, key, origins)}: unknown key "
                        f"{key!r} in [{prefix}]{_nearest(key, SCHEMA[prefix].keys())}; valid "
                        f"keys: {', '.join(SCHEMA[prefix])}")
                values[key] = val
        if prefix in SCHEMA:
            out[prefix] = values

    walk(raw, "")
    return out


def _set_section(raw: dict, section: str, values: dict) -> None:
    node = raw
    for part in section.split("."):
        node = node.setdefault(part, {})
    node.update(values)


class _Deferred:
    """Text computed only when formatted into a message (a location found on error)."""

    def __init__(self, fn):
        self.fn = fn

    def __format__(self, spec):
        return format(self.fn(), spec)


def _check_value(val, typ, rule, section, key, unit, locate):
    """``val`` checked against the schema line; ``locate()`` gives the location of an
    error (computed only then)."""
    where = _Deferred(locate)
    name = f"{section}.{key} = {token(val)}"
    if typ in (float, int):
        val = finite_number(val, f"{where}: {section}.{key}", ParameterError, unit)
        if typ is int:
            if not val.is_integer():
                raise ParameterError(f"{where}: {name} must be a whole number ({unit})")
            val = int(val)
        if isinstance(rule, Range):
            why = rule.violation(val)
            if why:
                raise ParameterError(f"{where}: {name} {why} ({unit}; plausible range "
                                     f"{rule.text()})")
        return val
    if typ is bool:
        if not isinstance(val, bool):
            raise ParameterError(f"{where}: {name} must be true or false")
        return val
    if not isinstance(val, str):
        raise ParameterError(f"{where}: {name} must be a string ({unit})")
    if rule == TYRE_MODELS:
        from vehicle.tyres import models  # the registry imports the tyre kernels (numba)

        rule = models()
    if isinstance(rule, tuple) and val not in rule:
        raise ParameterError(f"{where}: {name} is not one of "
                             f"{', '.join(map(repr, rule))}{_nearest(val, rule)}")
    return val


def _inertia_violation(ixx: float, iyy: float, izz: float, ixz: float) -> str | None:
    """Why (Ixx, Iyy, Izz, Ixz) is not the inertia of a rigid body, or None: the tensor
    [[Ixx, 0, -Ixz], [0, Iyy, 0], [-Ixz, 0, Izz]] must be positive definite and its principal
    moments satisfy the triangle inequality (each <= the sum of the other two)."""
    if ixx * izz <= ixz * ixz:
        return (f"product_xz^2 = {ixz * ixz:.4g} must be < roll_inertia * yaw_inertia = "
                f"{ixx * izz:.4g} (a positive-definite tensor)")
    mean, half = (ixx + izz) / 2, math.hypot((ixx - izz) / 2, ixz)
    moments = sorted((mean - half, iyy, mean + half))
    if moments[0] + moments[1] < moments[2] * (1 - 1e-9):
        return (f"its principal moments {', '.join(f'{m:.4g}' for m in moments)} kg m^2 break "
                f"the triangle inequality ({moments[0]:.4g} + {moments[1]:.4g} < "
                f"{moments[2]:.4g}), which every rigid body satisfies")
    return None


def _check_relations(raw: dict, where, origins: dict) -> None:
    """Relations between values (module docstring); ``where(section, key)`` locates."""
    m, g = raw["mass"], raw["geometry"]
    if not m["cg_to_front_axle"] < g["wheelbase"]:
        raise ParameterError(
            f"{where('mass', 'cg_to_front_axle')}: mass.cg_to_front_axle = "
            f"{m['cg_to_front_axle']} puts the CG outside the wheelbase "
            f"({g['wheelbase']} m): need 0 < cg_to_front_axle < wheelbase")
    for axle in ("front", "rear"):
        if g[f"track_{axle}"] > 4.0 * g["wheelbase"]:
            raise ParameterError(f"{where('geometry', f'track_{axle}')}: geometry.track_{axle}"
                                 f" = {g[f'track_{axle}']} is over four wheelbases: check "
                                 "units (m)")
    keys = ("roll_inertia", "pitch_inertia", "yaw_inertia", "product_xz")
    bad = _inertia_violation(*(m[k] for k in keys))
    if bad:
        culprit = next((k for k in keys if f"mass.{k}" in origins), "yaw_inertia")
        given = ", ".join(f"{k} = {m[k]:g}" for k in keys)
        raise ParameterError(f"{where('mass', culprit)}: [mass] {given} is not the inertia "
                             f"of a rigid body: {bad}")
    tyre = raw["tyre"]
    if tyre["model"] == "magic_formula" and not tyre["file"]:
        raise ParameterError(f"{where('tyre', 'model')}: tyre.model = 'magic_formula' needs "
                             "tyre.file (a .tir file)")
    if tyre["contact_points"] == 2:
        raise ParameterError(f"{where('tyre', 'contact_points')}: tyre.contact_points = 2: "
                             "use 1 (single-point contact) or 3 to 64 radial springs")
    ms, a = m["sprung_mass"], m["cg_to_front_axle"]
    b = g["wheelbase"] - a
    sus = raw["suspension"]
    if tyre["model"] in ("fiala", "linear"):
        tsec = f"tyre.{tyre['model']}"
        sec = tyre[tyre["model"]]
        radius, kt = sec["unloaded_radius"], sec["vertical_stiffness"]
        if radius >= m["cg_height"] + 1.0:
            raise ParameterError(f"{where(tsec, 'unloaded_radius')}: "
                                 f"{tsec}.unloaded_radius = {radius:g} m is "
                                 f"implausibly large against mass.cg_height = "
                                 f"{m['cg_height']:g} m")
        for axle, share in (("front", b), ("rear", a)):
            load = ms * GRAVITY * share / g["wheelbase"] / 2 + \
                sus[axle]["unsprung_mass"] * GRAVITY
            if load / kt > 0.3 * radius:
                raise ParameterError(
                    f"{where(tsec, 'vertical_stiffness')}: {tsec}.vertical_stiffness = "
                    f"{kt:g} N/m: the static {axle} "
                    f"corner load {load:.0f} N flattens the tyre by {load / kt:.3g} m, over "
                    f"30 % of its radius ({radius:g} m); need at least "
                    f"{load / (0.3 * radius):.4g} N/m")
    if tyre["model"] == "fiala":
        f = tyre["fiala"]
        if f["umin"] > f["umax"]:
            raise ParameterError(f"{where('tyre.fiala', 'umin')}: tyre.fiala.umin = "
                                 f"{f['umin']} exceeds umax = {f['umax']}")
    # the car must stand up: suspension roll and pitch stiffness above the toppling moment
    # of the sprung weight about the ground (m g h per radian)
    k_roll = sum(sus[ax]["spring_rate"] * g[f"track_{ax}"] ** 2 / 2
                 + sus[ax]["anti_roll_bar_rate"] * g[f"track_{ax}"] ** 2 for ax in sus)
    k_pitch = 2 * (sus["front"]["spring_rate"] * a * a + sus["rear"]["spring_rate"] * b * b)
    topple = ms * GRAVITY * m["cg_height"]
    for name, k, keys in (("roll", k_roll, "spring_rate and anti_roll_bar_rate"),
                          ("pitch", k_pitch, "spring_rate")):
        if not k > topple:
            raise ParameterError(
                f"{where('suspension.front', 'spring_rate')}: the suspension's {name} "
                f"stiffness {k:.4g} N m/rad is below the toppling moment of the sprung weight "
                f"m g h = {topple:.4g} N m/rad: the car falls over in {name}; raise the "
                f"{keys} (or lower mass.cg_height, mass.sprung_mass)")


LINKAGE_TYPES = ("double_wishbone", "mcpherson")


def _resolve_hardpoints(axle: str, sec: dict, source_path: Path | None, where) -> str:
    """The hardpoint file of a linkage axle as a path ("" for the equivalent axle); checks
    that the file loads and describes a suspension of the axle's type."""
    kind, given = sec["type"], sec.get("hardpoints", "")
    name = f"suspension.{axle}"
    loc = where(name, "hardpoints" if given else "type")
    if kind not in LINKAGE_TYPES:
        if given:
            raise ParameterError(f"{loc}: {name}.hardpoints = {token(given)} needs a linkage "
                                 f"{name}.type ({', '.join(LINKAGE_TYPES)}), not {kind!r}")
        return ""
    from vehicle.linkage.hardpoints import SHIPPED, HardpointError, load_hardpoints

    if not given and (axle, kind) not in SHIPPED:
        raise ParameterError(f"{loc}: {name}.type = {kind!r}: no shipped {axle} {kind} "
                             f"hardpoint file; give {name}.hardpoints (shipped: "
                             f"{', '.join(f'{a} {t}' for a, t in SHIPPED)})")
    text = given or SHIPPED[(axle, kind)]
    if text.endswith(".toml") and not Path(text).is_absolute() and source_path is not None:
        candidate = (Path(source_path).parent / text)
        if candidate.exists():
            text = str(candidate.resolve())
    try:
        hp = load_hardpoints(text)
    except HardpointError as exc:
        raise ParameterError(f"{loc}: {name}.hardpoints = {token(text, 60)}: {exc}") from None
    if hp.type != kind:
        raise ParameterError(f"{loc}: {name}.hardpoints = {token(text, 60)} describes a "
                             f"{hp.type!r} suspension but {name}.type = {kind!r}")
    if hp.axle != axle:
        raise ParameterError(f"{loc}: {name}.hardpoints = {token(text, 60)} is laid out for "
                             f"the {hp.axle} axle (meta.axle), not the {axle}")
    return str(hp.path)


def _build(raw: dict, source_path: Path | None, origins: dict | None = None,
           text: str | None = None) -> VehicleParams:
    def where(section, key=None):
        return _where(source_path, text, section, key, origins)

    a = raw["mass"]["cg_to_front_axle"]
    b = raw["geometry"]["wheelbase"] - a
    axles = []
    for axle, x in (("front", a), ("rear", -b)):
        sec = raw["suspension"][axle]
        values = {k: sec[k] for k in _AXLE_SCHEMA}
        values["hardpoints"] = _resolve_hardpoints(axle, sec, source_path, where)
        axles.append(Axle(track=raw["geometry"][f"track_{axle}"], x=x, **values))
    tyre_file = None
    if raw["tyre"]["model"] == "magic_formula":
        tyre_file = Path(raw["tyre"]["file"])
        if not tyre_file.is_absolute():
            base = source_path.parent if source_path else paths.presets_dir()
            tyre_file = (base / tyre_file).resolve()
        from vehicle.tyres.magic_formula import check_tir_file  # the MF kernels (numba)

        try:
            check_tir_file(tyre_file)
        except InputError as exc:
            raise ParameterError(f"{where('tyre', 'file')}: tyre.file = "
                                 f"{token(raw['tyre']['file'], 60)}: {exc}") from None
    _resolve_body_mesh(raw, source_path, where)
    return VehicleParams(name=raw["meta"]["name"], raw=raw, source_path=source_path,
                         front=axles[0], rear=axles[1], tyre_model=raw["tyre"]["model"],
                         tyre_file=tyre_file)


def _resolve_body_mesh(raw: dict, source_path: Path | None, where) -> None:
    """geometry.body_mesh made absolute (relative to the vehicle file), so that a result's
    metadata names a file a later process can open; checked to exist."""
    given = raw["geometry"].get("body_mesh", "")
    if not given:
        return
    path = Path(given)
    if not path.is_absolute():
        path = ((source_path.parent if source_path else paths.presets_dir()) / path).resolve()
    if not path.is_file() or path.suffix.lower() not in (".obj", ".stl"):
        raise ParameterError(f"{where('geometry', 'body_mesh')}: geometry.body_mesh = "
                             f"{token(given, 60)}: no .obj or .stl file there ({path})")
    raw["geometry"]["body_mesh"] = str(path)


# --------------------------------------------------------------------------------------------
# Writing TOML (tomllib only reads); enough for the flat schema above.
# --------------------------------------------------------------------------------------------
def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def dump_toml(tree: dict) -> str:
    """Nested dict -> TOML text (tables for dicts, inline values otherwise)."""
    lines: list[str] = []

    def emit(node: dict, prefix: str):
        scalars = {k: v for k, v in node.items() if not isinstance(v, dict)}
        tables = {k: v for k, v in node.items() if isinstance(v, dict)}
        if prefix and scalars:
            lines.append(f"[{prefix}]")
        for k, v in scalars.items():
            lines.append(f"{k} = {_toml_value(v)}")
        if prefix and scalars:
            lines.append("")
        for k, v in tables.items():
            emit(v, f"{prefix}.{k}" if prefix else k)

    emit(tree, "")
    return "\n".join(lines) + "\n"
