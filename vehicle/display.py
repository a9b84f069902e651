"""Human labels and display units at the user-facing edge: plots and video overlays.

Inside the library everything is SI (vehicle.conventions); here, and only here, a value is
converted for a reader:

* angles rad -> deg, angular rates rad/s -> deg/s;
* the car's speed (``speed``, ``vx``, a ``*_kmh`` key) in km/h;
* small lengths (heave, suspension travel, tyre deflection, road height under a wheel)
  m -> mm; positions stay in m;
* forces N -> kN; accelerations stay in m/s^2.

Three sources of names, each with its unit from where the fact lives:

* channels: label and unit from the channel schema, vehicle.results (``LABELS``, ``UNITS``);
* summary metrics: the unit is the suffix of the metric's name (``peak_abs_roll_rad``,
  ``..._m_per_s2``; vehicle.metrics' naming), the label the rest (``abs`` -> ``|...|``);
* sweep axes: a vehicle key's unit from the vehicle file schema (vehicle.params ``SCHEMA``),
  a scenario key's from its suffix (``speed_kmh``).

:func:`channel`, :func:`metric` and :func:`parameter` return a :class:`Display`: the label,
the display unit, and the factor from the SI value.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

DEG = 180.0 / math.pi
#: SI unit -> (display unit, factor), unless the quantity says otherwise (_SMALL, _SPEEDS)
_BY_UNIT = {"rad": ("deg", DEG), "rad/s": ("deg/s", DEG), "N": ("kN", 1e-3),
            "1": ("1", 1.0), "": ("1", 1.0)}
#: quantities in m shown in mm
_SMALL = ("heave", "travel", "deflection", "zr", "zw")
_SPEEDS = ("speed", "vx")
#: unit suffixes of metric and scenario key names, longest first
_SUFFIXES = (("_m_per_s2", "m/s^2"), ("_rad_per_s", "rad/s"), ("_deg_per_s", "deg/s"),
             ("_m_per_s", "m/s"), ("_per_s", "1/s"), ("_kmh", "km/h"), ("_rad", "rad"),
             ("_deg", "deg"), ("_mm", "mm"), ("_n_m", "N m"), ("_hz", "Hz"), ("_pct", "%"),
             ("_m", "m"), ("_s", "s"), ("_n", "N"))
#: units a vehicle-schema meaning may start with, longest first
_SCHEMA_UNITS = ("N m s/rad", "N m/rad", "N s/m", "N/rad", "N/m", "kg m^2", "N m", "m/s",
                 "kg", "rad", "W", "m", "N", "s")
_GENERIC_SECTIONS = ("mass", "geometry", "meta")
_CORNER_WORDS = ("fl", "fr", "rl", "rr")
_PRETTY = {"m/s^2": "m/s²", "kg m^2": "kg m²", "deg": "°", "deg/s": "°/s"}


@dataclass(frozen=True)
class Display:
    """How one quantity is shown: ``label [unit]``, values times ``factor`` (from SI)."""

    label: str
    unit: str
    factor: float = 1.0

    def text(self, pretty: bool = True) -> str:
        """``label [unit]`` (``label [1]`` for a pure number, vehicle.results.UNITS)."""
        return f"{self.label} [{pretty_unit(self.unit) if pretty else self.unit}]"

    def __call__(self, value):
        return value * self.factor

    def with_label(self, label: str) -> "Display":
        return replace(self, label=label)


def pretty_unit(unit: str) -> str:
    """A unit as printed on a plot or overlay (m/s^2 -> m/s², deg -> °)."""
    return _PRETTY.get(unit, unit)


def convert(quantity: str, si_unit: str) -> tuple[str, float]:
    """(display unit, factor) of a quantity named ``quantity`` stored in ``si_unit``."""
    base = quantity.rsplit("_", 1)[0] if quantity[-3:] in ("_fl", "_fr", "_rl", "_rr") \
        else quantity
    if si_unit == "m" and base in _SMALL:
        return "mm", 1e3
    if si_unit == "m/s" and base in _SPEEDS:
        return "km/h", 3.6
    return _BY_UNIT.get(si_unit, (si_unit, 1.0))


def channel(name: str, labels: dict | None = None, units: dict | None = None) -> Display:
    """Display of a result channel (vehicle.results); ``labels``/``units`` add derived
    channels that are not in the schema (e.g. the render's seat a_w)."""
    from vehicle.results import LABELS, UNITS

    label = (labels or {}).get(name) or LABELS.get(name) or name.replace("_", " ")
    unit = (units or {}).get(name, UNITS.get(name, ""))
    return Display(label, *convert(name, unit))


def _split_suffix(name: str) -> tuple[str, str]:
    for suffix, unit in _SUFFIXES:
        if name.endswith(suffix) and len(name) > len(suffix):
            return name[:-len(suffix)], unit
    return name, ""


def metric(name: str) -> Display:
    """Display of a summary metric named with its unit as suffix (vehicle.metrics):
    ``peak_abs_roll_rate_rad_per_s`` -> ``peak |roll rate| [deg/s]``."""
    stem, unit = _split_suffix(name)
    words = stem.split("_")
    if "abs" in words:
        i = words.index("abs")
        rest = " ".join(words[i + 1:])
        text = " ".join(words[:i] + [f"|{rest}|"])
    else:
        text = " ".join(words)
    quantity = "_".join(w for w in words if w not in ("peak", "abs", "max", "min", "bump"))
    return Display(_words(text), *convert(quantity, unit))


def parameter(path: str) -> Display:
    """Display of a sweep axis: a vehicle key (``vehicle.suspension.front.spring_rate``, unit
    from vehicle.params.SCHEMA) or a scenario key (unit from its suffix: ``speed_kmh``)."""
    from vehicle.params import SCHEMA

    dotted = path[len("vehicle."):] if path.startswith("vehicle.") else path
    section, _, key = dotted.rpartition(".")
    if section in SCHEMA and key in SCHEMA[section]:
        meaning = SCHEMA[section][key][3]
        unit = next((u for u in _SCHEMA_UNITS if meaning == u or meaning.startswith(u + " ")
                     or meaning.startswith(u + ",")), "1")
        where = "" if section in _GENERIC_SECTIONS else section.split(".")[-1]
        return Display(_words(" ".join(w for w in (where, key) if w)), *convert(key, unit))
    stem, unit = _split_suffix(key or dotted)
    return Display(_words(" ".join(w for w in (section.replace(".", " "), stem) if w)),
                   unit or "1", 1.0)


def _words(name: str) -> str:
    """``front_anti_roll_bar_rate fl`` -> ``front anti-roll bar rate FL``."""
    words = [w.upper() if w in _CORNER_WORDS else w for w in name.replace("_", " ").split()]
    return " ".join(words).replace("anti roll", "anti-roll")
