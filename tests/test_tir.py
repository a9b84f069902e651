"""Tests of the .tir reader/writer (vehicle/tyres/tir.py).

Independent values: the numbers printed in the public files themselves (read here as text,
not through the parser), hand-computed unit conversions, and line numbers counted in the
small files written by each test.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from vehicle.tyres.tir import (KEY_DIMENSIONS, SI_UNITS, TirError, TirFile, parse_tir,
                               read_tir, write_tir)

from data_files import MF52, MF61, MFPY, PUBLIC_TIR
from data_files import SEDAN_TIR as SEDAN

PUBLIC = list(PUBLIC_TIR)


def _raw_values(path: Path) -> dict[str, str]:
    """KEY -> value text, by a deliberately naive scan (independent of the parser)."""
    out = {}
    for line in path.read_text(encoding="latin-1").splitlines():
        m = re.match(r"\s*([A-Z_0-9]+)\s*=\s*([-+0-9.eE]+)\s*(\$.*)?$", line)
        if m and m.group(1) not in out:
            out[m.group(1)] = m.group(2)
    return out


# -- the public files ---------------------------------------------------------------------
@pytest.mark.parametrize("path", PUBLIC + [SEDAN], ids=lambda p: p.name)
def test_every_number_in_the_file_is_read_exactly(path):
    """Every numeric KEY = value line equals float(text) (exact: same decimal string), for
    the dimensionless keys (all files are SI, so dimensional ones are unscaled too)."""
    tir = read_tir(path)
    raw = _raw_values(path)
    assert len(raw) > 80  # the scan really found the coefficients
    for key, text in raw.items():
        if key in SI_UNITS:   # UNITS entries are strings
            continue
        assert tir.get(key) == float(text), key


def test_public_files_line_ends_and_versions():
    """The mfeval files are CRLF (checked on the bytes), mfpy is LF; versions as tests/data/README.md lists them."""
    assert b"\r\n" in MF52.read_bytes() and b"\r\n" in MF61.read_bytes()
    assert b"\r\n" not in MFPY.read_bytes()
    assert [read_tir(p).version for p in PUBLIC] == ["5.2", "6.1", "5.2"]
    assert read_tir(SEDAN).version == "6.1"


def test_shape_table_unknown_keys_and_strings_kept():
    tir = read_tir(MF52)
    shape = tir.tables["SHAPE"]
    assert shape.columns == ("radial", "width")
    assert shape.rows == [(1.0, 0.0), (1.0, 0.4), (1.0, 0.9), (0.9, 1.0)]
    # keys no model uses are kept, strings unquoted, E-notation as written in the file
    assert tir.get("USER_SUB_ID") == 815.0 and tir.get("N_TIRE_STATES") == 4.0
    assert tir.get("FILE_FORMAT") == "ASCII"
    assert tir.get("PHX1") == 8.731e-5 and tir.get("PTX2") == -6.148e-4
    assert read_tir(MF61).get("TYRESIDE") == "RIGHT"
    assert read_tir(MFPY).get("TYRESIDE") == "Left"
    # the same key name in two sections stays apart: [UNITS] MASS vs [INERTIA] MASS
    t61 = read_tir(MF61)
    assert t61.sections["INERTIA"]["MASS"] == 17.451
    assert t61.sections["UNITS"]["MASS"] == "kg"
    assert t61.get("MASS") == 17.451


# -- parse edge cases ---------------------------------------------------------------------
EDGE = """[MDI_HEADER]
FILE_TYPE  ='tir'
! a bang comment line
$ a dollar comment line
[model]
FITTYP = 61            $ inline comment
NAME   = 'a$b ! c'     $ the $ and ! inside quotes are text
[VERTICAL]
VERTICAL_STIFFNESS = 1.75e+005 $stiff
FNOMIN=4000$no spaces
[COEFFS]
A1 = -3.7604e-005
A2 = 7.724E-4 ! bang inline comment
A3 = 1.0D+03
A4 = .5
A5 = +2.
\tA6\t=\t3\t$ tabs
[TABLE_X]
{x   y}
 1.0  2.0
-1e-3 4 $ row comment
"""


@pytest.mark.parametrize("eol", ["\n", "\r\n"], ids=["LF", "CRLF"])
def test_parse_edge_cases(eol):
    tir = parse_tir(EDGE.replace("\n", eol), source="edge.tir")
    assert tir.version == "6.1"
    assert tir.get("NAME") == "a$b ! c"
    assert tir.get("VERTICAL_STIFFNESS") == 175000.0
    assert tir.get("FNOMIN") == 4000.0
    assert [tir.get(f"A{i}") for i in range(1, 7)] == [-3.7604e-05, 7.724e-4, 1000.0, 0.5,
                                                       2.0, 3.0]
    assert tir.tables["TABLE_X"].columns == ("x", "y")
    assert tir.tables["TABLE_X"].rows == [(1.0, 2.0), (-1e-3, 4.0)]
    assert tir.line_numbers[("COEFFS", "A3")] == 14
    assert "model" not in tir.sections and "MODEL" in tir.sections


def test_crlf_and_lf_give_the_same_file():
    text = MF61.read_bytes().decode()
    a = parse_tir(text, "a")
    b = parse_tir(text.replace("\r\n", "\n"), "b")
    assert a.sections == b.sections


# -- units --------------------------------------------------------------------------------
def _mfpy_text() -> str:
    return MFPY.read_text()


def _set(text: str, key: str, value: str) -> str:
    new, n = re.subn(rf"(?m)^(\s*{key}\s*=\s*)[^$\n]*", lambda m: m.group(1) + value + " ",
                     text, count=1)
    assert n == 1, key
    return new


def test_units_conversion_to_si(tmp_path):
    """mm, kN, deg, bar: values written in those units read back as the SI values of the
    original file (hand conversions: 1 mm = 1e-3 m, 1 kN = 1e3 N, 1 deg = pi/180 rad,
    1 bar = 1e5 Pa; stiffness in kN/mm = 1e6 N/m; damping kN s/mm = 1e6 N s/m)."""
    si = read_tir(MFPY)
    text = _mfpy_text()
    text = _set(text, "LENGTH", "'mm'")
    text = _set(text, "FORCE", "'kN'")
    text = _set(text, "ANGLE", "'deg'")
    text = _set(text, "UNLOADED_RADIUS", "300")            # 0.30 m
    text = _set(text, "WIDTH", "200")                      # 0.20 m
    text = _set(text, "FNOMIN", "3")                       # 3000 N
    text = _set(text, "FZMAX", "10")                       # 10000 N
    text = _set(text, "VERTICAL_STIFFNESS", "0.2")         # 200000 N/m
    text = _set(text, "VERTICAL_DAMPING", "5e-5")          # 50 N s/m
    text = _set(text, "ALPMAX", "11.459155902616464")      # 0.2 rad
    text = _set(text, "ALPMIN", "-11.459155902616464")
    text = _set(text, "CAMMAX", "5.729577951308232")       # 0.1 rad
    text = _set(text, "CAMMIN", "-5.729577951308232")
    text = _set(text, "FZMIN", "1")                        # 1000 N
    text = _set(text, "RIM_RADIUS", "200")
    text = _set(text, "RIM_WIDTH", "200")
    text = _set(text, "LONGVL", "20000")                   # 20 m/s
    text = _set(text, "VXLOW", "1000")                     # 1 m/s
    text = _set(text, "PKY1", "-10")                       # dimensionless: unchanged
    text = text.replace("[MODEL]", "[OPERATING_CONDITIONS]\nINFLPRES = 2.2\n[MODEL]")
    text = text.replace("[UNITS]", "[UNITS]\n PRESSURE = 'bar'")
    path = tmp_path / "mm_kN_deg.tir"
    path.write_text(text)
    tir = read_tir(path)
    for key, want in (("UNLOADED_RADIUS", 0.3), ("WIDTH", 0.2), ("FNOMIN", 3000.0),
                      ("FZMAX", 10000.0), ("VERTICAL_STIFFNESS", 200000.0),
                      ("VERTICAL_DAMPING", 50.0), ("ALPMAX", 0.2), ("ALPMIN", -0.2),
                      ("CAMMIN", -0.1), ("FZMIN", 1000.0), ("VXLOW", 1.0), ("LONGVL", 20.0),
                      ("INFLPRES", 2.2e5), ("PKY1", -10.0)):
        assert tir.get(key) == pytest.approx(want, rel=1e-14), key   # float rounding only
        if key != "INFLPRES":                                       # (not in the SI file)
            assert si.get(key) == want, key
    assert tir.sections["UNITS"]["LENGTH"] == "meter"
    assert tir.source_units["LENGTH"] == "mm" and tir.source_units["PRESSURE"] == "bar"
    # the model built from the converted file gives the SI file's forces (rounding only)
    from vehicle.tyres.magic_formula import MagicFormulaTyre
    with pytest.warns(UserWarning, match="no relaxation data"):
        a, b = MagicFormulaTyre(si), MagicFormulaTyre(tir)
    args = ([2500.0, 3000.0], [0.05, -0.1], [0.03, -0.1], [0.02, -0.05], [15.0, 25.0])
    np.testing.assert_allclose(b.forces(*args), a.forces(*args), rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("unit,scale", [("'Pa'", 1.0), ("'kPa'", 1e3), ("'psi'", 6894.757293168),
                                        ("'bar'", 1e5)])
def test_pressure_units(unit, scale):
    text = f"[UNITS]\nPRESSURE = {unit}\n[OPERATING_CONDITIONS]\nNOMPRES = 2\n"
    assert parse_tir(text).get("NOMPRES") == pytest.approx(2 * scale, rel=1e-15)


def test_pressure_defaults_to_force_per_area():
    """ADAMS: without PRESSURE, pressures are FORCE/LENGTH^2 (kN/mm^2 = 1e9 Pa)."""
    text = "[UNITS]\nLENGTH = 'mm'\nFORCE = 'kN'\n[OPERATING_CONDITIONS]\nNOMPRES = 2.2e-4\n"
    assert parse_tir(text).get("NOMPRES") == pytest.approx(2.2e5, rel=1e-14)


def test_dimension_table_covers_the_model_keys():
    for key in ("UNLOADED_RADIUS", "WIDTH", "FNOMIN", "FZMIN", "FZMAX", "VERTICAL_STIFFNESS",
                "VERTICAL_DAMPING", "ALPMIN", "ALPMAX", "CAMMIN", "CAMMAX", "LONGVL", "VXLOW",
                "INFLPRES", "NOMPRES", "PRESMIN", "PRESMAX", "LONGITUDINAL_STIFFNESS",
                "LATERAL_STIFFNESS"):
        assert key in KEY_DIMENSIONS
    # Magic Formula coefficients and scaling factors are dimensionless: never converted
    from vehicle.tyres.magic_formula import PARAM_NAMES, SCALING_DEFAULTS
    assert not any(re.fullmatch(r"[PQRS][A-Z]{2}\d+", k) for k in KEY_DIMENSIONS)
    assert not set(SCALING_DEFAULTS) & set(KEY_DIMENSIONS)
    assert {"PKY1", "QSY1", "LMUY"} <= set(PARAM_NAMES)


# -- malformed files: each its own message ------------------------------------------------
def _write(tmp_path, text: str, name: str = "bad.tir") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def _line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


def test_truncated_line_names_line_and_key(tmp_path):
    text = _mfpy_text()
    n = _line_of(text, "PKY1 ")
    cut = "\n".join(text.splitlines()[:n - 1] + ["PKY1                     = "])
    p = _write(tmp_path, cut, "truncated.tir")
    with pytest.raises(TirError, match=rf"truncated\.tir, line {n}: no value for PKY1"):
        read_tir(p)


def test_truncated_file_names_missing_section_and_key(tmp_path):
    """Cut cleanly before [ALIGNING_COEFFICIENTS]: the file parses, the model refuses it."""
    from vehicle.tyres.magic_formula import MagicFormulaTyre
    text = _mfpy_text()
    cut = text[:text.index("[ALIGNING_COEFFICIENTS]")]
    p = _write(tmp_path, cut, "short.tir")
    tir = read_tir(p)
    with pytest.raises(TirError, match=r"short\.tir: section \[ALIGNING_COEFFICIENTS\] is "
                                       r"missing; it must hold QBZ1"):
        MagicFormulaTyre(tir)


def test_missing_section(tmp_path):
    from vehicle.tyres.magic_formula import MagicFormulaTyre
    text = _mfpy_text()
    start = text.index("$-------------------------------------------------------------LATERAL")
    end = text.index("$--------------------------------------------------------OVERTURNING")
    p = _write(tmp_path, text[:start] + text[end:], "nolat.tir")
    with pytest.raises(TirError, match=r"nolat\.tir: section \[LATERAL_COEFFICIENTS\] is "
                                       r"missing; it must hold PCY1"):
        MagicFormulaTyre(p)


def test_missing_coefficient_names_key_and_section(tmp_path):
    from vehicle.tyres.magic_formula import MagicFormulaTyre
    text = _mfpy_text()
    n = _line_of(text, "PKY2 ")
    lines = text.splitlines()
    del lines[n - 1]
    p = _write(tmp_path, "\n".join(lines), "nopky2.tir")
    with pytest.raises(TirError, match=r"nopky2\.tir: missing PKY2 in section "
                                       r"\[LATERAL_COEFFICIENTS\] \(needed by MF 5\.2\)"):
        MagicFormulaTyre(p)


def test_bad_number(tmp_path):
    text = _set(_mfpy_text(), "PDY1", "1.O")          # letter O, not zero
    n = _line_of(text, "PDY1 ")
    p = _write(tmp_path, text, "badnum.tir")
    with pytest.raises(TirError, match=rf"badnum\.tir, line {n}: bad number for PDY1: '1\.O'"):
        read_tir(p)


@pytest.mark.parametrize("value", ["__import__('os')", "nan", "inf", "1e", "2*3", "1,5"])
def test_nothing_is_evaluated(value):
    with pytest.raises(TirError, match=r"x\.tir, line 2: bad number for A"):
        parse_tir(f"[S]\nA = {value}\n", source="x.tir")


def test_unknown_unit(tmp_path):
    text = _set(_mfpy_text(), "LENGTH", "'furlong'")
    n = _line_of(text, "LENGTH")
    p = _write(tmp_path, text, "furlong.tir")
    with pytest.raises(TirError, match=rf"furlong\.tir, line {n}: unknown LENGTH unit "
                                       rf"'furlong'; valid: 'meter'.*'mm'"):
        read_tir(p)


def test_unknown_version_fittyp(tmp_path):
    text = _set(_mfpy_text(), "FITTYP", "7")
    n = _line_of(text, "FITTYP")
    p = _write(tmp_path, text, "v7.tir")
    tir = read_tir(p)
    with pytest.raises(TirError, match=rf"v7\.tir, line {n}: FITTYP = 7\.0 is not a supported "
                                       rf"Magic Formula version; valid FITTYP: 6 \(MF 5\.2\), "
                                       rf"21 \(MF 5\.2\), 61 \(MF 6\.1\), 62 \(MF 6\.2\)"):
        tir.version


def test_versions_from_property_file_format():
    base = "[MODEL]\nPROPERTY_FILE_FORMAT = '{}'\n"
    assert parse_tir(base.format("PAC2002")).version == "5.2"
    assert parse_tir(base.format("MF_05")).version == "5.2"
    assert parse_tir(base.format("MF_61")).version == "6.1"
    assert parse_tir(base.format("MF_62")).version == "6.2"
    assert parse_tir(base.format("USER") + "FITTYP = 21\n").version == "5.2"
    with pytest.raises(TirError, match=r"t\.tir, line 2: PROPERTY_FILE_FORMAT = 'PAC89' is "
                                       r"not a supported Magic Formula format; valid: "
                                       r"'PAC2002'"):
        parse_tir(base.format("PAC89"), "t.tir").version
    with pytest.raises(TirError, match=r"t\.tir: no Magic Formula version"):
        parse_tir(base.format("USER"), "t.tir").version
    with pytest.raises(TirError, match=r"FITTYP = 61 \(MF 6\.1\) contradicts "
                                       r"PROPERTY_FILE_FORMAT = 'PAC2002'"):
        parse_tir(base.format("PAC2002") + "FITTYP = 61\n", "t.tir").version


@pytest.mark.parametrize("text,msg", [
    ("[S]\nA = 'open\n", r"x\.tir, line 2: unterminated string for A"),
    # the message names the line, never its text (a file that is not a .tir is not echoed)
    ("[S]\nthis is not a line\n", r"x\.tir, line 2: cannot parse this line \(expected KEY"),
    ("A = 1\n[S]\n", r"x\.tir, line 1: key A appears before the first \[SECTION\]"),
    ("[S\nA = 1\n", r"x\.tir, line 1: cannot parse section header '\[S'"),
    ("[S]\nA = 1\nA = 2\n", r"x\.tir, line 3: A given twice in \[S\] with different values "
                           r"\(first on line 2\)"),
    ("[S]\n{a b\n", r"x\.tir, line 2: cannot parse table header"),
    ("[S]\nA = 'x' y\n", r"x\.tir, line 2: unexpected text after the string for A"),
])
def test_other_malformed_lines(text, msg):
    with pytest.raises(TirError, match=msg):
        parse_tir(text, source="x.tir")


def test_missing_file_and_error_type(tmp_path):
    with pytest.raises(TirError, match=r"nothere\.tir: cannot read"):
        read_tir(tmp_path / "nothere.tir")
    assert issubclass(TirError, ValueError)


# -- writing ------------------------------------------------------------------------------
@pytest.mark.parametrize("path", PUBLIC + [SEDAN], ids=lambda p: p.name)
def test_round_trip(tmp_path, path):
    a = read_tir(path)
    out = write_tir(a, tmp_path / "copy.tir")
    b = read_tir(out)
    assert b.sections == a.sections
    assert {k: (v.columns, v.rows) for k, v in b.tables.items()} == \
        {k: (v.columns, v.rows) for k, v in a.tables.items()}
    assert b.version == a.version
    # and again: writing the re-read file gives the same text
    assert write_tir(b, tmp_path / "copy2.tir").read_text() == out.read_text()


def test_round_trip_after_unit_conversion_and_awkward_values(tmp_path):
    text = ("[UNITS]\nLENGTH = 'mm'\n[DIMENSION]\nUNLOADED_RADIUS = 316.1\n"
            "[X]\nA = 0.1\nB = -3.7604e-005\nC = 1e300\nD = 5e-324\nE = 123456789012345678\n"
            "F = 'text with $ sign'\n")
    a = parse_tir(text)
    b = read_tir(write_tir(a, tmp_path / "w.tir"))
    assert b.sections == a.sections
    assert b.get("UNLOADED_RADIUS") == 316.1 * 1e-3   # stored in SI, written in SI
    assert b.get("D") == 5e-324 and b.get("E") == 123456789012345678.0
    assert b.get("F") == "text with $ sign"


def test_with_values_copy_is_independent():
    a = read_tir(MF52)
    b = a.with_values(PHX1=0.0, remove=("PEX4",))
    assert a.get("PHX1") == 8.731e-5 and b.get("PHX1") == 0.0
    assert "PEX4" in a and "PEX4" not in b
    assert b.locate("PHX1") == "LONGITUDINAL_COEFFICIENTS"
    assert isinstance(b, TirFile) and np.isfinite(b.get("FNOMIN"))
    assert math.isclose(a.get("FNOMIN"), 9416.6)
