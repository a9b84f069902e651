"""Reader and writer of tyre property files (.tir, the MDI/ADAMS/TNO text format).

Format handled
--------------
* ``[SECTION]`` headers (case-insensitive, stored upper case), ``KEY = value`` lines.
* Comments: whole lines starting with ``$`` or ``!``; inline comments after a value starting
  with ``$`` or ``!`` (outside quotes).
* Values: single- (or double-) quoted strings, or numbers in any Fortran/C spelling
  (``1.75e+005``, ``-3.7604e-005``, ``7.724E-4``, ``1.0D+03``). ``nan``/``inf`` and bare words
  are refused. Numbers are stored as ``float``.
* Table sections such as ``[SHAPE]``: an optional ``{col1 col2}`` header followed by rows of
  numbers; kept as :class:`TirTable` (a section may hold both keys and a table).
* CRLF or LF line ends, tabs, blank lines.
* ``[UNITS]`` (a file without it is read as SI): every dimensional key listed in
  :data:`KEY_DIMENSIONS` is converted to SI on reading (LENGTH, FORCE, ANGLE, MASS, TIME, PRESSURE; unknown unit names are refused with the
  valid choices). When PRESSURE is absent it is FORCE/LENGTH^2, as in ADAMS. After reading, the
  in-memory ``[UNITS]`` section says SI and :attr:`TirFile.source_units` keeps what the file
  said. Magic Formula coefficients (P*, Q*, R*, S*, L*, ...) are dimensionless by definition
  of the format (their angles are radians, speeds are relative to LONGVL) and are never scaled.
  Unknown keys are kept unconverted.
* The Magic Formula version: ``FITTYP`` (6 or 21 -> MF 5.2, 61 -> MF 6.1, 62 -> MF 6.2) or
  ``PROPERTY_FILE_FORMAT`` ('PAC2002', 'MF_05', 'MF_52' -> 5.2; 'MF_61' -> 6.1; 'MF_62' -> 6.2;
  'USER' defers to FITTYP). See :attr:`TirFile.version`.

Errors are :class:`TirError` (a ``ValueError``); the message names the file and the line
(unparsable line, bad number, unknown unit or version) or the key and its section (a missing
coefficient, raised by :meth:`TirFile.number`). A message shows at most the offending token
(a key, a number), never a line of the file: a file that is not a .tir file at all (say
``/etc/passwd``) is refused without echoing it. Files are read through vehicle.userio: a
regular file of at most 32 MiB, text (NUL bytes are refused), UTF-8 or else Latin-1.
Nothing is evaluated: values are parsed with a regular expression and ``float``.
The plausibility of the coefficients of a Magic Formula tyre is checked by
vehicle.tyres.checks.

:func:`write_tir` writes a file that :func:`read_tir` reads back to equal values (floats are
written with ``repr``, which round-trips exactly).
"""
from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from vehicle.userio import InputError, read_text, token

__all__ = [
    "TirError", "TirTable", "TirFile", "read_tir", "parse_tir", "write_tir",
    "UNIT_SCALES", "KEY_DIMENSIONS", "SI_UNITS", "VERSIONS_BY_FITTYP",
    "VERSIONS_BY_FORMAT", "default_section",
]


class TirError(InputError):
    """A malformed, incomplete or unsupported tyre property file."""


# ---------------------------------------------------------------------------------------
# Units
# ---------------------------------------------------------------------------------------
#: Scale to SI of every accepted unit name (lower case), per [UNITS] key.
UNIT_SCALES: dict[str, dict[str, float]] = {
    "LENGTH": {"meter": 1.0, "meters": 1.0, "metre": 1.0, "metres": 1.0, "m": 1.0,
               "mm": 1e-3, "millimeter": 1e-3, "millimeters": 1e-3, "millimetre": 1e-3,
               "cm": 1e-2, "centimeter": 1e-2, "centimetre": 1e-2, "km": 1e3,
               "kilometer": 1e3, "kilometre": 1e3, "inch": 0.0254, "in": 0.0254,
               "inches": 0.0254, "foot": 0.3048, "feet": 0.3048, "ft": 0.3048},
    "FORCE": {"newton": 1.0, "newtons": 1.0, "n": 1.0, "kn": 1e3, "kilonewton": 1e3,
              "kilonewtons": 1e3, "lbf": 4.4482216152605, "pound_force": 4.4482216152605,
              "kgf": 9.80665, "kilogram_force": 9.80665},
    "ANGLE": {"radian": 1.0, "radians": 1.0, "rad": 1.0,
              "degree": math.pi / 180.0, "degrees": math.pi / 180.0, "deg": math.pi / 180.0},
    "MASS": {"kg": 1.0, "kilogram": 1.0, "kilograms": 1.0, "g": 1e-3, "gram": 1e-3,
             "grams": 1e-3, "tonne": 1e3, "tonnes": 1e3, "lbm": 0.45359237,
             "pound_mass": 0.45359237, "slug": 14.593902937},
    "TIME": {"second": 1.0, "seconds": 1.0, "sec": 1.0, "s": 1.0, "millisecond": 1e-3,
             "ms": 1e-3, "minute": 60.0, "min": 60.0, "hour": 3600.0, "h": 3600.0},
    "PRESSURE": {"pascal": 1.0, "pa": 1.0, "n/m2": 1.0, "n/m^2": 1.0, "kpa": 1e3,
                 "kilopascal": 1e3, "mpa": 1e6, "megapascal": 1e6, "bar": 1e5,
                 "psi": 6894.757293168},
}
#: How the in-memory [UNITS] section reads after conversion (and what write_tir writes).
SI_UNITS: dict[str, str] = {"LENGTH": "meter", "FORCE": "newton", "ANGLE": "radian",
                            "MASS": "kg", "TIME": "second", "PRESSURE": "pascal"}

_L, _F, _A, _M, _T, _P = "LENGTH", "FORCE", "ANGLE", "MASS", "TIME", "PRESSURE"
#: Dimensional keys and their dimension as exponents of the [UNITS] base units. Every key
#: not listed here is dimensionless (all Magic Formula coefficients) or unknown, and is kept.
KEY_DIMENSIONS: dict[str, dict[str, int]] = {
    **{k: {_L: 1} for k in ("UNLOADED_RADIUS", "WIDTH", "RIM_RADIUS", "RIM_WIDTH",
                            "BOTTOM_OFFST", "ROAD_INCREMENT", "ELLIPS_MAX_STEP")},
    **{k: {_F: 1} for k in ("FNOMIN", "FZMIN", "FZMAX")},
    **{k: {_F: 1, _L: -1} for k in ("VERTICAL_STIFFNESS", "BOTTOM_STIFF",
                                    "LONGITUDINAL_STIFFNESS", "LATERAL_STIFFNESS")},
    "VERTICAL_DAMPING": {_F: 1, _T: 1, _L: -1},
    "YAW_STIFFNESS": {_F: 1, _L: 1, _A: -1},
    **{k: {_A: 1} for k in ("ALPMIN", "ALPMAX", "CAMMIN", "CAMMAX")},
    **{k: {_L: 1, _T: -1} for k in ("LONGVL", "VXLOW")},
    **{k: {_P: 1} for k in ("INFLPRES", "NOMPRES", "PRESMIN", "PRESMAX")},
    **{k: {_M: 1} for k in ("MASS", "BELT_MASS", "MBELT")},
    **{k: {_M: 1, _L: 2} for k in ("IXX", "IYY", "BELT_IXX", "BELT_IYY")},
    "GRAVITY": {_L: 1, _T: -2},
    **{k: {_T: -1} for k in ("FREQ_LONG", "FREQ_LAT", "FREQ_YAW", "FREQ_WINDUP")},
}

# ---------------------------------------------------------------------------------------
# Versions
# ---------------------------------------------------------------------------------------
VERSIONS_BY_FITTYP: dict[int, str] = {6: "5.2", 21: "5.2", 61: "6.1", 62: "6.2"}
VERSIONS_BY_FORMAT: dict[str, str] = {"PAC2002": "5.2", "MF_05": "5.2", "MF_52": "5.2",
                                      "MF52": "5.2", "MF_61": "6.1", "MF61": "6.1",
                                      "MF_62": "6.2", "MF62": "6.2"}
_DEFER_FORMATS = ("USER",)  # PROPERTY_FILE_FORMAT values that leave the version to FITTYP


def default_section(key: str) -> str:
    """The section a key belongs in by the MF-Tyre/ADAMS layout (for lookups and messages)."""
    k = key.upper()
    fixed = {
        "FNOMIN": "VERTICAL", "VERTICAL_STIFFNESS": "VERTICAL", "VERTICAL_DAMPING": "VERTICAL",
        "BREFF": "VERTICAL", "DREFF": "VERTICAL", "FREFF": "VERTICAL",
        "UNLOADED_RADIUS": "DIMENSION", "WIDTH": "DIMENSION", "ASPECT_RATIO": "DIMENSION",
        "RIM_RADIUS": "DIMENSION", "RIM_WIDTH": "DIMENSION",
        "FITTYP": "MODEL", "TYRESIDE": "MODEL", "LONGVL": "MODEL", "VXLOW": "MODEL",
        "PROPERTY_FILE_FORMAT": "MODEL",
        "INFLPRES": "OPERATING_CONDITIONS", "NOMPRES": "OPERATING_CONDITIONS",
        "PRESMIN": "INFLATION_PRESSURE_RANGE", "PRESMAX": "INFLATION_PRESSURE_RANGE",
        "FZMIN": "VERTICAL_FORCE_RANGE", "FZMAX": "VERTICAL_FORCE_RANGE",
        "KPUMIN": "LONG_SLIP_RANGE", "KPUMAX": "LONG_SLIP_RANGE",
        "ALPMIN": "SLIP_ANGLE_RANGE", "ALPMAX": "SLIP_ANGLE_RANGE",
        "CAMMIN": "INCLINATION_ANGLE_RANGE", "CAMMAX": "INCLINATION_ANGLE_RANGE",
        "LONGITUDINAL_STIFFNESS": "STRUCTURAL", "LATERAL_STIFFNESS": "STRUCTURAL",
        "MASS": "INERTIA",   # the tyre mass; the unit of mass is looked up in [UNITS] itself
    }
    if k in fixed:
        return fixed[k]
    if k in SI_UNITS:
        return "UNITS"
    if re.fullmatch(r"PCF[XY]\d+", k):
        return "STRUCTURAL"
    if re.fullmatch(r"L[A-Z]+", k):
        return "SCALING_COEFFICIENTS"
    if re.fullmatch(r"QSY\d+", k):
        return "ROLLING_COEFFICIENTS"
    if re.fullmatch(r"QSX\d+|PPMX\d+", k):
        return "OVERTURNING_COEFFICIENTS"
    if re.fullmatch(r"(P[A-Z]X|R[A-Z]X)\d+", k):
        return "LONGITUDINAL_COEFFICIENTS"
    if re.fullmatch(r"(P[A-Z]Y|R[A-Z]Y)\d+", k):
        return "LATERAL_COEFFICIENTS"
    if re.fullmatch(r"(Q[A-Z]Z|SSZ|PPZ)\d+", k):
        return "ALIGNING_COEFFICIENTS"
    return "MODEL"


# ---------------------------------------------------------------------------------------
# Data
# ---------------------------------------------------------------------------------------
@dataclass
class TirTable:
    """A table section such as [SHAPE]: column names (possibly empty) and numeric rows."""

    columns: tuple[str, ...] = ()
    rows: list[tuple[float, ...]] = field(default_factory=list)
    header_line: str = ""  # the original "{...}" line, written back verbatim


_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][+-]?\d+)?")
_SECTION = re.compile(r"\[\s*([A-Za-z0-9_ ]*?)\s*\]\s*(?:[$!].*)?")
_KEYLINE = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)\s*=\s*(.*)")

Value = float | str


def _to_float(text: str) -> float | None:
    if not _NUMBER.fullmatch(text):
        return None
    return float(text.replace("D", "e").replace("d", "e"))


def _split_comment(text: str) -> str:
    """Text before an inline $ or ! comment (quotes are handled by the caller)."""
    cut = len(text)
    for mark in "$!":
        i = text.find(mark)
        if i >= 0:
            cut = min(cut, i)
    return text[:cut].strip()


class TirFile:
    """A parsed property file: ``sections[SECTION][KEY] -> float | str`` (SI values).

    Keys and section names are upper case. :attr:`line_numbers` maps ``(section, key)`` to the
    line the key was read from (1-based) for messages. Unknown sections and keys are kept
    and written back.
    """

    def __init__(self, sections: dict[str, dict[str, Value]] | None = None,
                 tables: dict[str, TirTable] | None = None, *, source: str = "<tir>",
                 line_numbers: dict[tuple[str, str], int] | None = None,
                 source_units: dict[str, str] | None = None):
        self.sections: dict[str, dict[str, Value]] = sections if sections is not None else {}
        self.tables: dict[str, TirTable] = tables if tables is not None else {}
        self.source = source
        self.line_numbers = line_numbers if line_numbers is not None else {}
        self.source_units = source_units if source_units is not None else dict(SI_UNITS)

    # -- lookup -----------------------------------------------------------------------------
    def locate(self, key: str, section: str | None = None) -> str | None:
        """Section holding ``key``: ``section`` (default: its standard one) if it is there,
        else the first other section (never [UNITS]) that has it, else ``None``."""
        key = key.upper()
        sec = (section or default_section(key)).upper()
        if key in self.sections.get(sec, {}):
            return sec
        for name, values in self.sections.items():
            if name != "UNITS" and key in values:
                return name
        return None

    def __contains__(self, key: str) -> bool:
        return self.locate(key) is not None

    def get(self, key: str, default=None, section: str | None = None):
        """Value of ``key`` or ``default`` (see :meth:`locate`)."""
        sec = self.locate(key, section)
        return default if sec is None else self.sections[sec][key.upper()]

    def where(self, key: str, section: str | None = None) -> str:
        """``"FILE, line N"`` (or ``"FILE, section [S]"``) for messages about ``key``."""
        key = key.upper()
        sec = self.locate(key, section)
        if sec is None:
            return f"{self.source}, section [{(section or default_section(key)).upper()}]"
        line = self.line_numbers.get((sec, key))
        return f"{self.source}, line {line}" if line else f"{self.source}, section [{sec}]"

    def number(self, key: str, section: str | None = None, default: float | None = None,
               purpose: str = "") -> float:
        """A numeric value; a missing key raises :class:`TirError` naming it and its section,
        unless ``default`` is given. ``purpose`` is added to the message (who needs it)."""
        key = key.upper()
        sec = self.locate(key, section)
        if sec is None:
            if default is not None:
                return float(default)
            want = (section or default_section(key)).upper()
            why = f" (needed by {purpose})" if purpose else ""
            if want not in self.sections:
                raise TirError(f"{self.source}: section [{want}] is missing; it must hold "
                               f"{key}{why}")
            raise TirError(f"{self.source}: missing {key} in section [{want}]{why}")
        val = self.sections[sec][key]
        if isinstance(val, str):
            raise TirError(f"{self.where(key, sec)}: {key} = '{val}' must be a number")
        return float(val)

    def string(self, key: str, default: str | None = None,
               section: str | None = None) -> str | None:
        """A string value (numbers are returned in their repr)."""
        val = self.get(key, None, section)
        if val is None:
            return default
        return val if isinstance(val, str) else repr(val)

    # -- editing ----------------------------------------------------------------------------
    def copy(self) -> "TirFile":
        return copy.deepcopy(self)

    def with_values(self, values: dict[str, Value] | None = None, *,
                    remove: tuple[str, ...] = (), **kw: Value) -> "TirFile":
        """A copy with keys set (in the section holding them, else their standard section)
        and ``remove`` keys deleted. Used to derive variants of a file (e.g. shifts zeroed)."""
        new = self.copy()
        for key, val in {**(values or {}), **kw}.items():
            key = key.upper()
            sec = new.locate(key) or default_section(key)
            new.sections.setdefault(sec, {})[key] = float(val) if not isinstance(val, str) else val
        for key in remove:
            sec = new.locate(key)
            if sec is not None:
                del new.sections[sec][key.upper()]
        return new

    # -- version ----------------------------------------------------------------------------
    @property
    def version(self) -> str:
        """'5.2', '6.1' or '6.2' from FITTYP / PROPERTY_FILE_FORMAT (see module docstring)."""
        fittyp = self.get("FITTYP")
        fmt = self.get("PROPERTY_FILE_FORMAT")
        fmt_version = None
        valid_fit = ", ".join(f"{k} (MF {v})" for k, v in VERSIONS_BY_FITTYP.items())
        valid_fmt = ", ".join(f"'{k}'" for k in (*VERSIONS_BY_FORMAT, *_DEFER_FORMATS))
        if fmt is not None:
            name = str(fmt).strip().upper()
            if name in VERSIONS_BY_FORMAT:
                fmt_version = VERSIONS_BY_FORMAT[name]
            elif name not in _DEFER_FORMATS:
                raise TirError(f"{self.where('PROPERTY_FILE_FORMAT')}: PROPERTY_FILE_FORMAT = "
                               f"'{fmt}' is not a supported Magic Formula format; valid: "
                               f"{valid_fmt} (with 'USER' the version comes from FITTYP)")
        if fittyp is not None:
            if isinstance(fittyp, str) or not float(fittyp).is_integer() \
                    or int(fittyp) not in VERSIONS_BY_FITTYP:
                raise TirError(f"{self.where('FITTYP')}: FITTYP = {fittyp!r} is not a supported "
                               f"Magic Formula version; valid FITTYP: {valid_fit}")
            fit_version = VERSIONS_BY_FITTYP[int(fittyp)]
            if fmt_version is not None and fmt_version != fit_version:
                raise TirError(f"{self.where('FITTYP')}: FITTYP = {int(fittyp)} (MF {fit_version})"
                               f" contradicts PROPERTY_FILE_FORMAT = '{fmt}' (MF {fmt_version})")
            return fit_version
        if fmt_version is not None:
            return fmt_version
        raise TirError(f"{self.source}: no Magic Formula version: give FITTYP in [MODEL] "
                       f"(valid: {valid_fit}) or PROPERTY_FILE_FORMAT (valid: {valid_fmt})")

    def __repr__(self) -> str:
        n = sum(len(v) for v in self.sections.values())
        return f"TirFile({self.source!r}, {len(self.sections)} sections, {n} keys)"


# ---------------------------------------------------------------------------------------
# Reading
# ---------------------------------------------------------------------------------------
def read_tir(path) -> TirFile:
    """Read a .tir file (any line ends) and return a :class:`TirFile` with SI values."""
    path = Path(path)
    try:
        text = read_text(path, "tyre property file", fallback="latin-1")
    except InputError as exc:
        raise TirError(str(exc)) from None
    return parse_tir(text, source=str(path))


def parse_tir(text: str, source: str = "<string>") -> TirFile:
    """Parse the text of a .tir file; ``source`` names it in error messages."""
    sections: dict[str, dict[str, Value]] = {}
    tables: dict[str, TirTable] = {}
    lines_of: dict[tuple[str, str], int] = {}
    current: str | None = None
    for lineno, line in enumerate(text.splitlines(), start=1):
        s = line.strip().replace("\t", " ")
        if not s or s[0] in "$!":
            continue
        where = f"{source}, line {lineno}"
        if s.startswith("["):
            m = _SECTION.fullmatch(s)
            if not m or not m.group(1):
                raise TirError(f"{where}: cannot parse section header {token(s, 30)} "
                               f"(expected [NAME])")
            current = m.group(1).strip().upper().replace(" ", "_")
            sections.setdefault(current, {})
            continue
        if current is None:
            m = _KEYLINE.fullmatch(s)
            what = f"key {token(m.group(1), 30)[1:-1]}" if m else "text"
            raise TirError(f"{where}: {what} appears before the first [SECTION] header (is "
                           "this a .tir file?)")
        if s.startswith("{"):
            if not s.rstrip().endswith("}"):
                raise TirError(f"{where}: cannot parse table header {token(s, 30)} "
                               "(expected {...})")
            tab = tables.setdefault(current, TirTable())
            tab.columns = tuple(s.strip()[1:-1].split())
            tab.header_line = s.strip()
            continue
        m = _KEYLINE.fullmatch(s)
        if m:
            key = m.group(1).upper()
            rest = m.group(2).strip()
            if rest[:1] in ("'", '"'):
                q = rest[0]
                end = rest.find(q, 1)
                if end < 0:
                    raise TirError(f"{where}: unterminated string for {key}")
                value: Value = rest[1:end]
                tail = rest[end + 1:].strip()
                if tail and tail[0] not in "$!":
                    raise TirError(f"{where}: unexpected text after the string for {key}")
            else:
                num = _split_comment(rest)
                if not num:
                    raise TirError(f"{where}: no value for {key} (truncated line?)")
                f = _to_float(num)
                if f is None:
                    raise TirError(f"{where}: bad number for {key}: {token(num, 30)}")
                value = f
            sec = sections[current]
            if key in sec and sec[key] != value:
                raise TirError(f"{where}: {key} given twice in [{current}] with different "
                               f"values (first on line {lines_of[(current, key)]})")
            sec[key] = value
            lines_of.setdefault((current, key), lineno)
            continue
        body = _split_comment(s)
        tokens = body.split()
        nums = [_to_float(t) for t in tokens]
        if tokens and all(v is not None for v in nums):
            row = tuple(float(v) for v in nums if v is not None)
            tables.setdefault(current, TirTable()).rows.append(row)
            continue
        raise TirError(f"{where}: cannot parse this line (expected KEY = value, [SECTION], "
                       f"a $ comment or a table row)")
    tir = TirFile(sections, tables, source=source, line_numbers=lines_of)
    _convert_units(tir)
    return tir


def _convert_units(tir: TirFile) -> None:
    """Scale the dimensional keys to SI in place; replace [UNITS] by the SI names."""
    units = tir.sections.get("UNITS", {})
    scale: dict[str, float] = {}
    source_units: dict[str, str] = {}
    for base, choices in UNIT_SCALES.items():
        if base not in units:
            continue
        name = units[base]
        where = f"{tir.source}, line {tir.line_numbers.get(('UNITS', base), '?')}"
        if not isinstance(name, str):
            raise TirError(f"{where}: {base} = {name!r} must be a quoted unit name")
        try:
            scale[base] = choices[name.strip().lower()]
        except KeyError:
            raise TirError(f"{where}: unknown {base} unit '{name}'; valid: "
                           f"{', '.join(repr(c) for c in choices)}") from None
        source_units[base] = name
    for base in ("LENGTH", "FORCE", "ANGLE", "MASS", "TIME"):
        scale.setdefault(base, 1.0)
    if "PRESSURE" not in scale:  # ADAMS: pressure in FORCE / LENGTH^2 when not given
        scale["PRESSURE"] = scale["FORCE"] / scale["LENGTH"] ** 2
    for sec, values in tir.sections.items():
        if sec == "UNITS":
            continue
        for key, val in values.items():
            dims = KEY_DIMENSIONS.get(key)
            if dims is None or isinstance(val, str):
                continue
            factor = 1.0
            for base, exp in dims.items():
                factor *= scale[base] ** exp
            if factor != 1.0:
                values[key] = val * factor
    tir.source_units = {**SI_UNITS, **source_units}
    if "UNITS" in tir.sections:
        # Other [UNITS] entries (none is standard) are kept as they were.
        extra = {k: v for k, v in units.items() if k not in UNIT_SCALES}
        tir.sections["UNITS"] = {**SI_UNITS, **extra}


# ---------------------------------------------------------------------------------------
# Writing
# ---------------------------------------------------------------------------------------
def _format_value(key: str, val: Value) -> str:
    if isinstance(val, str):
        if "'" in val or "\n" in val:
            raise TirError(f"cannot write {key} = {val!r}: a quote or newline in a string")
        return f"'{val}'"
    f = float(val)
    if not math.isfinite(f):
        raise TirError(f"cannot write {key} = {f!r}: not a finite number")
    if f.is_integer() and abs(f) < 1e15:
        return str(int(f))
    return repr(f)


def write_tir(tir: TirFile, path) -> Path:
    """Write ``tir`` (SI values, [UNITS] in SI) so that :func:`read_tir` gives equal values."""
    path = Path(path)
    order = list(tir.sections)
    for name in tir.tables:
        if name not in order:
            order.append(name)
    # [MDI_HEADER] first and [UNITS] next, as tools expect; the rest in stored order.
    head = [s for s in ("MDI_HEADER", "UNITS") if s in order]
    order = head + [s for s in order if s not in head]
    if "UNITS" not in order:
        order.insert(len(head), "UNITS")
    out: list[str] = []
    for name in order:
        out.append(f"[{name}]")
        values = tir.sections.get(name, {})
        if name == "UNITS":
            values = {**SI_UNITS, **{k: v for k, v in values.items() if k not in SI_UNITS}}
        for key, val in values.items():
            out.append(f"{key:<25}= {_format_value(key, val)}")
        tab = tir.tables.get(name)
        if tab is not None:
            if tab.columns or tab.header_line:
                out.append(tab.header_line or "{" + " ".join(tab.columns) + "}")
            for row in tab.rows:
                out.append(" ".join(_format_value(name, v) for v in row))
    path.write_text("\n".join(out) + "\n", encoding="utf-8")
    return path
