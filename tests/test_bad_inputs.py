"""Every bad input is a clear error: a table of bad inputs, by class, run through the
command line's main() in-process. Each must give a non-zero exit and exactly one line on
stderr that names the file (or option, or override) and holds the offending token or key, and
never a traceback nor a line of the file's content.

Classes (:data:`CLASSES`): vehicle files, vehicle values, scenario files, scenario values,
roads, sweep files, hardpoint files, .tir files, CSV tables, command-line options, output
paths, caps (run size, heightfield cells, case count, input size), overrides. The runtime
failures (divergence, a closed pipe, Ctrl-C) are in tests/test_runtime_failures.py.
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from vehicle import paths
from vehicle.cli import main

SEDAN = paths.preset_path("sedan").read_text()
TIR = (paths.presets_dir() / "sedan.tir").read_text()
SECRET = "SECRET-CONTENT-LINE root:x:0:0:root:/root:/bin/bash"

SCENARIO = """[scenario]
name = "t"
duration = 1.0
[initial]
speed_kmh = 20.0
[driver]
speed_kmh = 20.0
"""
HUMP = """[road]
features = [{ type = "round_top", x_start = 12.0, length = 3.7, height = 0.075 }]
"""
SWEEP = """[sweep]
name = "s"
scenario = "base.toml"
[[sweep.axes]]
path = "suspension.front.anti_roll_bar_rate"
values = [0.0, 10000.0]
[outputs]
metrics = ["peak_abs_roll_rad"]
"""
HARDPOINTS = (paths.hardpoints_dir() / "sedan_dw_front.toml").read_text()


@dataclass
class Bad:
    """One bad input: ``argv`` (with ``{tmp}`` for the test's folder), the ``files`` to
    write there first (name -> text or bytes), the exit code and the substrings the error
    line must hold."""

    cls: str
    argv: str
    files: dict = field(default_factory=dict)
    needles: tuple = ()
    code: int = 2
    id: str = ""


def vehicle_file(old: str, new: str) -> str:
    assert old in SEDAN, old
    return SEDAN.replace(old, new, 1)


def tir_file(old: str, new: str) -> str:
    assert re.search(old, TIR, flags=re.M), old
    return re.sub(old, new, TIR, count=1, flags=re.M)


def scen(extra: str = "", base: str = SCENARIO) -> str:
    return base + extra


def line_of(text: str, needle: str) -> int:
    return next(i for i, s in enumerate(text.splitlines(), 1) if needle in s)


INFO = "info {tmp}/car.toml"
RUN = "run {tmp}/s.toml --out {tmp}/out"
SW = "sweep {tmp}/sw.toml --out {tmp}/out --mode serial"
TYRE = "tyre {tmp}/t.tir --fz 4000"

CASES: list[Bad] = [
    # ---------------------------------------------------------------- vehicle files --
    Bad("vehicle file", INFO, {"car.toml": b"\x00\x01\x02binary\xff"}, ("car.toml", "binary")),
    Bad("vehicle file", INFO, {"car.toml": "[meta]\nname = 'caf\xe9'\n".encode("latin-1")},
        ("car.toml:2", "not UTF-8")),
    Bad("vehicle file", "info {tmp}/dir.toml", {"dir.toml/x": ""}, ("dir.toml", "folder")),
    Bad("vehicle file", "info {tmp}/none.toml", {}, ("none.toml", "no such file")),
    Bad("vehicle file", "info /dev/zero.toml", {}, ("/dev/zero.toml",)),
    Bad("vehicle file", INFO, {"car.toml": SEDAN + "[mass\n"}, ("car.toml", "not valid TOML",
                                                               "line")),
    Bad("vehicle file", INFO, {"car.toml": vehicle_file("[brakes]", "[brakez]")},
        ("car.toml", "unknown section [brakez]", "did you mean 'brakes'")),
    Bad("vehicle file", INFO, {"car.toml": vehicle_file("sprung_mass =", "sprung_mas =")},
        ("car.toml:", "'sprung_mas'", "did you mean 'sprung_mass'")),
    Bad("vehicle file", INFO, {"car.toml": vehicle_file("sprung_mass = 965.7108098804363",
                                                        "")},
        ("car.toml", "missing required key 'sprung_mass'")),
    Bad("vehicle file", INFO, {"car.toml": "mass = 5\n" + SEDAN.replace("[mass]", "[massx]")},
        ("car.toml",)),
    Bad("vehicle file", INFO, {"car.toml": ""}, ("car.toml", "missing")),
    Bad("vehicle file", "info nosuchpreset", {}, ("'nosuchpreset'", "shipped presets")),
    Bad("vehicle file", "info sedn", {}, ("did you mean 'sedan'",)),
    # --------------------------------------------------------------- vehicle values --
    Bad("vehicle values", "info sedan --set mass.sprung_mass=1e300", {},
        ("--set mass.sprung_mass=1e300 (command line)", "1e+300", "60000")),
    Bad("vehicle values", "info sedan --set mass.sprung_mass=1e-12", {},
        ("command line", "mass.sprung_mass", ">= 10")),
    Bad("vehicle values", "info sedan --set suspension.front.spring_rate=1e300", {},
        ("suspension.front.spring_rate", "1e+09")),
    Bad("vehicle values", "info sedan --set mass.yaw_inertia=1e5", {},
        ("mass.yaw_inertia", "triangle inequality")),
    Bad("vehicle values", "info sedan --set mass.product_xz=1e6", {},
        ("product_xz", "positive-definite")),
    Bad("vehicle values", "info sedan --set tyre.contact_points=2.5", {},
        ("tyre.contact_points", "2.5", "whole number")),
    Bad("vehicle values", "info sedan --set tyre.contact_points=2", {},
        ("tyre.contact_points = 2", "3 to 64")),
    Bad("vehicle values", "info sedan --set mass.sprung_mass=nan", {},
        ("mass.sprung_mass", "nan", "finite")),
    Bad("vehicle values", "info sedan --set mass.sprung_mass=inf", {},
        ("mass.sprung_mass", "inf", "finite")),
    Bad("vehicle values", "info sedan --set mass.sprung_mass=heavy", {},
        ("mass.sprung_mass", "'heavy'", "must be a number")),
    Bad("vehicle values", "info sedan --set mass.sprung_mass=true", {},
        ("mass.sprung_mass", "True", "must be a number")),
    Bad("vehicle values", "info sedan --set tyre.transient=1", {},
        ("tyre.transient", "true or false")),
    Bad("vehicle values", "info sedan --set suspension.rear.damping=-1", {},
        ("suspension.rear.damping", "must be >= 0")),
    Bad("vehicle values", "info sedan --set steering.ackermann=1.5", {},
        ("steering.ackermann", "1.5")),
    Bad("vehicle values", "info sedan --set tyre.model=pacejka", {},
        ("tyre.model", "'pacejka'", "'fiala'")),
    Bad("vehicle values", "info sedan --set driveline.layout=4wd", {},
        ("driveline.layout", "'4wd'", "'awd'")),
    Bad("vehicle values", "info sedan --set mass.cg_to_front_axle=3.0", {},
        ("cg_to_front_axle", "0 < cg_to_front_axle < wheelbase")),
    Bad("vehicle values", "info sedan --set suspension.front.spring_rate=100 "
        "--set suspension.rear.spring_rate=100 --set suspension.front.anti_roll_bar_rate=0 "
        "--set suspension.rear.anti_roll_bar_rate=0", {}, ("roll", "falls over")),
    Bad("vehicle values", "info sedan --set tyre.fiala.vertical_stiffness=2000", {},
        ("vertical_stiffness", "flattens the tyre")),
    Bad("vehicle values", "info sedan --set tyre.fiala.umin=1.2", {},
        ("tyre.fiala.umin", "exceeds umax")),
    Bad("vehicle values", "info sedan --set tyre.file=",
        {}, ("tyre.file",)),
    Bad("vehicle values", INFO, {"car.toml": vehicle_file("sprung_mass = 965.7108098804363",
                                                          "sprung_mass = 1e300")},
        ("car.toml:", "mass.sprung_mass", "1e+300")),
    Bad("vehicle values", INFO, {"car.toml": vehicle_file('model = "fiala"',
                                                          'model = "magic_formula"')
                                 .replace('file = "sedan.tir"', 'file = "none.tir"')},
        ("tyre.file", "none.tir")),
    Bad("vehicle values", "info sedan --set driveline.front_torque_fraction=0.3", {},
        ("front_torque_fraction", "no effect", "'awd'")),
    Bad("vehicle values", "info sedan --set tyre.linear.trail=0.01", {},
        ("tyre.linear.trail", "no effect")),
    # --------------------------------------------------------------- scenario files --
    Bad("scenario file", RUN, {"s.toml": b"\x00\x00binary"}, ("s.toml", "binary")),
    Bad("scenario file", RUN, {"s.toml": "[scenario]\nname = '\xe9'\n".encode("latin-1")},
        ("s.toml:2", "not UTF-8")),
    Bad("scenario file", "run {tmp} --out {tmp}/out", {}, ("folder", "not a scenario file")),
    Bad("scenario file", "run {tmp}/missing.toml --out {tmp}/out", {},
        ("missing.toml", "no such scenario file")),
    Bad("scenario file", "run /dev/zero --out {tmp}/out", {}, ("/dev/zero",)),
    Bad("scenario file", "run lane_chnge --out {tmp}/out", {}, ("did you mean",)),
    Bad("scenario file", RUN, {"s.toml": "[scenario\nname='x'\n"}, ("s.toml", "TOML")),
    Bad("scenario file", RUN, {"s.toml": scen("[raod]\n")}, ("s.toml", "unknown section [raod]")),
    Bad("scenario file", RUN, {"s.toml": scen("sped = 3\n").replace("[driver]\n", "")
                               .replace("speed_kmh = 20.0\n", "", 1)},
        ("s.toml",)),
    Bad("scenario file", RUN, {"s.toml": "[scenario]\nduration = 1\n"}, ("needs a name",)),
    Bad("scenario file", RUN, {"s.toml": "scenario = 5\n"}, ("[scenario] must be a table",)),
    Bad("scenario file", RUN, {"s.toml": scen("[vehicle]\npreset = 'lorry'\n")},
        ("s.toml:", "'lorry'", "shipped presets")),
    Bad("scenario file", RUN, {"s.toml": scen("[vehicle.set]\n'mass.sprung_mas' = 1\n")},
        ("s.toml:", "'sprung_mas'", "did you mean")),
    Bad("scenario file", RUN, {"s.toml": scen("[vehicle.set]\n'mass.sprung_mass' = 1e300\n")},
        ("s.toml:9", "mass.sprung_mass")),
    Bad("scenario file", RUN, {"s.toml": scen("[metrics]\nhump_metric = true\n")},
        ("s.toml:", "unknown metric 'hump_metric'")),
    Bad("scenario file", RUN, {"s.toml": scen("[metrics]\nhump = { x_frm = 3 }\n" + HUMP)},
        ("s.toml:", "unknown option 'x_frm'")),
    Bad("scenario file", RUN, {"s.toml": scen("[course]\ntype = 'slalom'\n")},
        ("course.type", "'slalom'")),
    # -------------------------------------------------------------- scenario values --
    Bad("scenario values", RUN, {"s.toml": scen().replace("duration = 1.0", "duration = 'x'")},
        ("s.toml:3", "scenario.duration", "'x'", "must be a number")),
    Bad("scenario values", RUN, {"s.toml": scen().replace("duration = 1.0", "duration = nan")},
        ("s.toml:3", "scenario.duration", "finite")),
    Bad("scenario values", RUN, {"s.toml": scen().replace("duration = 1.0", "duration = -1")},
        ("s.toml:3", "must be > 0")),
    Bad("scenario values", RUN, {"s.toml": scen().replace("duration = 1.0",
                                                          "duration = 1.0\ntimestep = 0.05")},
        ("s.toml:4", "too coarse")),
    Bad("scenario values", RUN, {"s.toml": scen().replace(
        "duration = 1.0", "duration = 1.0\noutput_interval = 5.0")},
        ("s.toml:4", "output_interval", "longer than the run")),
    Bad("scenario values", RUN, {"s.toml": scen("[vehicle.set]\n'suspension.front.spring_rate'"
                                                " = 1e7\n").replace("duration = 1.0",
                                                                    "duration = 0.2\ntimestep"
                                                                    " = 0.004\noutput_"
                                                                    "interval = 0.004")},
        ("timestep", "largest stable timestep")),
    Bad("scenario values", RUN, {"s.toml": scen().replace(
        "duration = 1.0", "duration = 1.0\noutput_interval = 0.0015")},
        ("output_interval", "whole number of timesteps")),
    Bad("scenario values", RUN, {"s.toml": scen("steer = 50.0\n")},
        ("s.toml:", "driver.steer", "50", "max_road_wheel_angle")),
    Bad("scenario values", RUN, {"s.toml": scen("steer = { type = 'sine', amplitude = 2.0, "
                                                "frequency = 1.0 }\n")},
        ("driver.steer.amplitude", "max_road_wheel_angle")),
    Bad("scenario values", RUN, {"s.toml": scen("steer = { type = 'ramp', rate = 1.0 }\n")},
        ("driver.steer.rate", "a ramp takes a limit")),
    Bad("scenario values", RUN, {"s.toml": scen("steer = { type = 'step', value = 0.01, "
                                                "rate_limit = 'fast' }\n")},
        ("s.toml:", "driver.steer.rate_limit", "'fast'")),
    Bad("scenario values", RUN, {"s.toml": scen("steer = { type = 'step', value = 0.01, "
                                                "rate_limit = -1 }\n")},
        ("driver.steer.rate_limit", "must be > 0")),
    Bad("scenario values", RUN, {"s.toml": scen("steer = { type = 'sine', amplitude = 0.01, "
                                                "frequency = 0 }\n")},
        ("driver.steer.frequency", "must be > 0")),
    Bad("scenario values", RUN, {"s.toml": scen("steer = 'left'\n")},
        ("driver.steer", "'left'", "a number or a table")),
    Bad("scenario values", RUN, {"s.toml": scen("steer = { type = 'step', value = 0.01, "
                                                "at = 'hands' }\n")},
        ("driver.steer.at", "'hands'")),
    Bad("scenario values", RUN, {"s.toml": scen("kp = 'x'\n")}, ("driver.kp", "'x'")),
    Bad("scenario values", RUN, {"s.toml": "[scenario]\nname='t'\n[driver]\nkp = 3.0\n"},
        ("driver.kp", "no effect", "speed target")),
    Bad("scenario values", RUN, {"s.toml": scen("speed = 5.0\n")},
        ("give either driver.speed or driver.speed_kmh",)),
    Bad("scenario values", RUN, {"s.toml": scen().replace("speed_kmh = 20.0\n[driver]",
                                                          "speed_kmh = -20.0\n[driver]")},
        ("initial.speed_kmh", "-20")),
    Bad("scenario values", RUN, {"s.toml": scen("brake = 100.0\n")},
        ("s.toml:8", "driver.brake would have no effect", "speed target")),
    Bad("scenario values", RUN, {"s.toml": "[scenario]\nname='t'\n[driver]\nbrake = -10.0\n"},
        ("driver.brake", ">= 0")),
    Bad("scenario values", RUN, {"s.toml": scen("[metrics]\nhump = true\n")},
        ("metric 'hump' needs a road feature",)),
    Bad("scenario values", RUN, {"s.toml": "[scenario]\nname='t'\n[metrics]\nhump = true\n"
                                 + HUMP},
        ("metric 'hump' needs the car to move",)),
    Bad("scenario values", RUN, {"s.toml": scen("[metrics]\nhump = { x_from = 100.0 }\n"
                                                + HUMP)},
        ("x_from", "holds no road feature")),
    Bad("scenario values", RUN, {"s.toml": scen("[metrics]\nbraking = true\n")},
        ("'braking' needs a brake input",)),
    Bad("scenario values", RUN, {"s.toml": scen("[metrics]\niso3888 = true\n")},
        ("'iso3888' needs an ISO 3888 course",)),
    Bad("scenario values", RUN, {"s.toml": scen("[metrics]\nhump = { x_from = 'a' }\n"
                                                + HUMP)},
        ("metrics.hump.x_from", "'a'", "must be a number")),
    Bad("scenario values", RUN, {"s.toml": scen("[course]\ntype = 'circle'\nradius = -1\n")},
        ("course.radius", "must be > 0")),
    Bad("scenario values", RUN, {"s.toml": scen("[driver.path]\nline = 'circle'\nradius = 40\n"
                                                "max_steer = 1.0\n")},
        ("driver.path.max_steer", "max_road_wheel_angle")),
    Bad("scenario values", RUN, {"s.toml": scen("[driver.path]\nline = 'points'\nx = [0, 1]\n"
                                                "y = ['a', 1]\n")},
        ("driver.path.y", "finite numbers")),
    Bad("scenario values", RUN, {"s.toml": "[scenario]\nname = 5\n"},
        ("scenario.name", "must be a string")),
    # ------------------------------------------------------------------------ roads --
    Bad("roads", RUN, {"s.toml": scen("[road]\nfeatures = 5\n")},
        ("s.toml:", "road.features = 5", "must be a list")),
    Bad("roads", RUN, {"s.toml": scen("[road]\nfeatures = [5]\n")},
        ("road.features[0]", "must be a table")),
    Bad("roads", RUN, {"s.toml": scen("[road]\nwidth = -8.0\n")}, ("road.width", "-8")),
    Bad("roads", RUN, {"s.toml": scen("[road]\ngrade = nan\n")}, ("road.grade", "finite")),
    Bad("roads", RUN, {"s.toml": scen("[road]\nfriction = 0\n")}, ("road.friction", "0")),
    Bad("roads", RUN, {"s.toml": scen("[road]\ntolerance = 0\n")}, ("road.tolerance", "0")),
    Bad("roads", RUN, {"s.toml": scen("[road]\nfeatures = [{ type = 'round_top', x_start = "
                                      "nan, length = 3.7, height = 0.075 }]\n")},
        ("road.features[0]", "x_start", "finite")),
    Bad("roads", RUN, {"s.toml": scen("[road]\nfeatures = [{ type = 'round_top', x_start = "
                                      "1.0, length = 3.7, height = 0.075, edge_ramp = 0, "
                                      "y_min = 0.2 }]\n")},
        ("road.features[0]", "edge_ramp")),
    Bad("roads", RUN, {"s.toml": scen("[road]\nfeatures = [{ type = 'round_top', x_start = "
                                      "1.0, length = 3.7, height = 'x' }]\n")},
        ("road.features[0]", "height", "must be a number")),
    Bad("roads", RUN, {"s.toml": scen("[road]\nfeatures = [{ type = 'round_top', x_start = "
                                      "1.0, length = 3.7, height = 3.0 }]\n")},
        ("road.features[0]", "height")),
    Bad("roads", RUN, {"s.toml": scen("[road]\nfeatures = [{ type = 'bump', x_start = 1.0, "
                                      "length = 3.7, height = 0.05 }]\n")},
        ("road.features[0]", "'bump'", "round_top")),
    Bad("roads", RUN, {"s.toml": scen("[road]\nfeatures = [{ type = 'round_top', x_start = "
                                      "1.0, length = 3.7, height = 0.05 }, { type = "
                                      "'round_top', x_start = 2.0, length = 3.7, height = "
                                      "0.05 }]\n")},
        ("overlap",)),
    Bad("roads", RUN, {"s.toml": scen("[road]\nlanes = 2\n")}, ("unknown key 'lanes'",)),
    # ------------------------------------------------------------------- sweep files --
    Bad("sweep files", SW, {"sw.toml": b"\x00binary", "base.toml": scen()},
        ("sw.toml", "binary")),
    Bad("sweep files", "sweep {tmp}/none.toml --out {tmp}/out", {}, ("none.toml",)),
    Bad("sweep files", SW, {"sw.toml": "[sweep\n", "base.toml": scen()}, ("sw.toml", "TOML")),
    Bad("sweep files", SW, {"sw.toml": SWEEP.replace("[sweep]", "[sweep]\ndesing = 'grid'"),
                            "base.toml": scen()}, ("sw.toml", "did you mean 'design'")),
    Bad("sweep files", SW, {"sw.toml": "[sweep]\nname='s'\nscenario='base.toml'\n",
                            "base.toml": scen()}, ("at least one",)),
    Bad("sweep files", SW, {"sw.toml": SWEEP.replace('path = "suspension.front.anti_roll_bar_'
                                                     'rate"\n', ""), "base.toml": scen()},
        ("needs a path",)),
    Bad("sweep files", SW, {"sw.toml": SWEEP.replace("values = [0.0, 10000.0]",
                                                     "linspace = [0.0, 1.0, 0]"),
                            "base.toml": scen()}, ("linspace points n = 0",)),
    Bad("sweep files", SW, {"sw.toml": SWEEP.replace("values = [0.0, 10000.0]",
                                                     "linspace = [0.0, 1.0, 2.5]"),
                            "base.toml": scen()}, ("linspace points n = 2.5",)),
    Bad("sweep files", SW, {"sw.toml": SWEEP.replace("values = [0.0, 10000.0]", "values = []"),
                            "base.toml": scen()}, ("has no values",)),
    Bad("sweep files", SW, {"sw.toml": SWEEP.replace("values = [0.0, 10000.0]",
                                                     "values = 'many'"),
                            "base.toml": scen()}, ("must be a list",)),
    Bad("sweep files", SW, {"sw.toml": SWEEP.replace("[sweep]", "[sweep]\ndesign = 'lhs'\n"
                                                     "samples = 4").replace(
        "values = [0.0, 10000.0]", "range = [1.0, 0.0]"), "base.toml": scen()},
        ("range", "lo < hi")),
    Bad("sweep files", SW, {"sw.toml": SWEEP.replace("[sweep]", "[sweep]\ndesign = 'lhs'\n"
                                                     "samples = 0").replace(
        "values = [0.0, 10000.0]", "range = [0.0, 1.0]"), "base.toml": scen()},
        ("sweep.samples", ">= 1")),
    Bad("sweep files", SW, {"sw.toml": SWEEP.replace('"peak_abs_roll_rad"',
                                                     '"peak_abs_rol_rad"'),
                            "base.toml": scen()}, ("unknown metric 'peak_abs_rol_rad'",
                                                   "did you mean 'peak_abs_roll_rad'")),
    Bad("sweep files", SW, {"sw.toml": SWEEP.replace('"peak_abs_roll_rad"', '"hump.x"'),
                            "base.toml": scen()}, ("unknown metric 'hump.x'",)),
    Bad("sweep files", SW, {"sw.toml": SWEEP.replace("suspension.front.anti_roll_bar_rate",
                                                     "initial.sped_kmh"),
                            "base.toml": scen()}, ("axis 'initial.sped_kmh'",
                                                   "did you mean 'speed_kmh'")),
    Bad("sweep files", SW, {"sw.toml": SWEEP.replace("values = [0.0, 10000.0]",
                                                     "values = ['stiff', 1.0]"),
                            "base.toml": scen()},
        ("axis 'suspension.front.anti_roll_bar_rate' = 'stiff'", "must be a number")),
    Bad("sweep files", SW, {"sw.toml": SWEEP.replace("suspension.front.anti_roll_bar_rate",
                                                     "initial.speed").replace(
        "values = [0.0, 10000.0]", "values = [5.0, 10.0]"), "base.toml": scen()},
        ("axis 'initial.speed'", "no effect", "initial.speed_kmh")),
    Bad("sweep files", SW, {"sw.toml": SWEEP + "[[sweep.axes]]\npath = 'suspension.front."
                            "anti_roll_bar_rate'\nvalues = [1.0]\n".replace(
                                "[outputs]", ""), "base.toml": scen()},
        ("sw.toml",)),
    Bad("sweep files", SW, {"sw.toml": SWEEP.replace("scenario = \"base.toml\"",
                                                     "scenario = \"nobase.toml\""),
                            "base.toml": scen()}, ("sweep.scenario", "nobase.toml")),
    Bad("sweep files", SW, {"sw.toml": SWEEP.replace("[outputs]", "[outputs]\ntime_histories"
                                                     " = 'yes'"), "base.toml": scen()},
        ("time_histories", "true or false")),
    Bad("sweep files", SW, {"sw.toml": SWEEP, "base.toml": scen("[raod]\n")},
        ("base scenario", "unknown section [raod]")),
    # --------------------------------------------------------------- hardpoint files --
    Bad("hardpoint files", "info sedan --set suspension.front.type=double_wishbone "
        "--set suspension.front.hardpoints={tmp}/hp.toml", {"hp.toml": b"\x00\xffbin"},
        ("suspension.front.hardpoints", "binary")),
    Bad("hardpoint files", "info sedan --set suspension.front.type=double_wishbone "
        "--set suspension.front.hardpoints={tmp}/hp.toml",
        {"hp.toml": re.sub(r"^upper_ball\s*=", "upper_bal =", HARDPOINTS, count=1, flags=re.M)},
        ("suspension.front.hardpoints", "upper_ball")),
    Bad("hardpoint files", "info sedan --set suspension.front.type=double_wishbone "
        "--set suspension.front.hardpoints={tmp}/hp.toml",
        {"hp.toml": re.sub(r"lower_ball\s*=\s*\[[^\]]*\]", "lower_ball = ['a', 0.7, 0.1]",
                           HARDPOINTS, count=1)},
        ("hardpoints.lower_ball", "[x, y, z]")),
    Bad("hardpoint files", "info sedan --set suspension.front.type=double_wishbone "
        "--set suspension.front.hardpoints={tmp}/hp.toml",
        {"hp.toml": re.sub(r"lower_ball\s*=\s*\[[^\]]*\]", "lower_ball = [0.0, 1e6, 0.1]",
                           HARDPOINTS, count=1)},
        ("hardpoints.lower_ball", "within 5 m")),
    Bad("hardpoint files", "info sedan --set suspension.front.type=double_wishbone "
        "--set suspension.front.hardpoints={tmp}/hp.toml", {"hp.toml": "[meta\n"},
        ("hp.toml", "TOML")),
    Bad("hardpoint files", "info sedan --set suspension.front.type=double_wishbone "
        "--set suspension.front.hardpoints={tmp}/none.toml", {},
        ("none.toml", "no such file")),
    # ---------------------------------------------------------------------- .tir files --
    Bad(".tir files", TYRE, {"t.tir": SECRET + "\n[MODEL]\nFITTYP = 61\n"},
        ("t.tir, line 1", "before the first [SECTION]")),
    Bad(".tir files", TYRE, {"t.tir": b"\x00\x01binary"}, ("t.tir", "binary")),
    Bad(".tir files", "tyre /dev/zero --fz 4000", {}, ("/dev/zero", "not a regular file")),
    Bad(".tir files", "tyre {tmp} --fz 4000", {}, ("is a folder",)),
    Bad(".tir files", TYRE, {"t.tir": tir_file(r"^PDY1\s*=.*$", "PDY1 = 1e308")},
        ("t.tir, line", "PDY1", "1e+308")),
    Bad(".tir files", TYRE, {"t.tir": tir_file(r"^PCY1\s*=.*$", "PCY1 = 0")},
        ("t.tir, line", "PCY1", "(0, 4]")),
    Bad(".tir files", TYRE, {"t.tir": tir_file(r"^PKY1\s*=.*$", "PKY1 = 0")},
        ("t.tir, line", "PKY1")),
    Bad(".tir files", TYRE, {"t.tir": tir_file(r"^QDZ1\s*=.*$", "QDZ1 = 1e200")},
        ("t.tir, line", "QDZ1", "plausible")),
    Bad(".tir files", TYRE, {"t.tir": tir_file(r"^LMUY\s*=.*$", "LMUY = 0")},
        ("t.tir", "Fy", "LMUY")),
    Bad(".tir files", TYRE, {"t.tir": tir_file(r"^FNOMIN\s*=.*$", "FNOMIN = 1e12")},
        ("t.tir, line", "FNOMIN")),
    Bad(".tir files", TYRE, {"t.tir": tir_file(r"^PDY1\s*=.*$", "PDY1 = 1.O")},
        ("t.tir, line", "bad number for PDY1", "'1.O'")),
    Bad(".tir files", TYRE, {"t.tir": tir_file(r"^PDY1\s*=.*$", "")},
        ("t.tir", "missing PDY1")),
    Bad(".tir files", "info sedan --set tyre.model=magic_formula --set tyre.file={tmp}/t.tir",
        {"t.tir": SECRET + "\n"}, ("--set tyre.file=", "t.tir, line 1")),
    # ----------------------------------------------------------------------- CSV tables --
    Bad("CSV tables", RUN, {"s.toml": scen("steer = { type = 'table', csv = 'st.csv' }\n"),
                            "st.csv": "t,v\n0,0\n1,0.01\n"}, ("st.csv:1", "no column 'time'")),
    Bad("CSV tables", RUN, {"s.toml": scen("steer = { type = 'table', csv = 'st.csv' }\n"),
                            "st.csv": "time,value,note\n0,0,x\n1,0.0l," + SECRET + "\n"},
        ("st.csv:3", "column 'value'", "'0.0l'", "not a number")),
    Bad("CSV tables", RUN, {"s.toml": scen("steer = { type = 'table', csv = 'st.csv' }\n"),
                            "st.csv": "time,value\n0,0\n1,nan\n"},
        ("st.csv:3", "not finite")),
    Bad("CSV tables", RUN, {"s.toml": scen("steer = { type = 'table', csv = 'st.csv' }\n"),
                            "st.csv": "time,value\n0,0\n0,0.01\n"},
        ("st.csv", "increase strictly")),
    Bad("CSV tables", RUN, {"s.toml": scen("steer = { type = 'table', csv = 'st.csv' }\n"),
                            "st.csv": "time,value\n0,0\n"}, ("st.csv", "two rows")),
    Bad("CSV tables", RUN, {"s.toml": scen("steer = { type = 'table', csv = 'st.csv' }\n"),
                            "st.csv": b"time,value\n\x00\x00"}, ("st.csv", "binary")),
    Bad("CSV tables", RUN, {"s.toml": scen("steer = { type = 'table', csv = 'none.csv' }\n")},
        ("driver.steer.csv", "none.csv", "no such file")),
    Bad("CSV tables", RUN, {"s.toml": scen("steer = { type = 'table', csv = 'd' }\n"),
                            "d/x": ""}, ("driver.steer.csv", "folder")),
    Bad("CSV tables", RUN, {"s.toml": scen("steer = { type = 'table', csv = 'st.csv' }\n"),
                            "st.csv": "time,value\n0,0\n1,2.0\n"},
        ("driver.steer", "max_road_wheel_angle")),
    Bad("CSV tables", RUN, {"s.toml": scen("steer = { type = 'table', times = [0, 1], "
                                           "values = ['a', 0] }\n")},
        ("driver.steer.values", "finite numbers")),
    # ------------------------------------------------------------------ command line --
    Bad("command-line options", "sweep x.toml --out {tmp}/o --workers -1", {},
        ("--workers", "'-1'", "1 to 1024")),
    Bad("command-line options", "sweep x.toml --out {tmp}/o --workers two", {},
        ("--workers", "'two'")),
    Bad("command-line options", "sweep x.toml --out {tmp}/o --fleet-size 0", {},
        ("--fleet-size", "'0'")),
    Bad("command-line options", "sweep x.toml --out {tmp}/o --mode threads", {},
        ("--mode", "'threads'")),
    Bad("command-line options", "sweep x.toml --out {tmp}/o --scheduler nowhere", {},
        ("--scheduler", "'nowhere'", "tcp://host:8786")),
    Bad("command-line options", "sweep x.toml --out {tmp}/o --scheduler-timeout -1", {},
        ("--scheduler-timeout", "'-1'")),
    Bad("command-line options", "tyre sedan.tir --fz nan", {}, ("--fz", "'nan'", "finite")),
    Bad("command-line options", "tyre sedan.tir --fz -5", {}, ("--fz", "'-5'")),
    Bad("command-line options", "tyre sedan.tir --fz 4000 --alpha 5", {}, ("--alpha", "'5'")),
    Bad("command-line options", "tyre sedan.tir --fz 4000 --mu 0", {}, ("--mu", "'0'")),
    Bad("command-line options", "tyre sedan.tir --fz 4000 --side 0", {},
        ("--side", "invalid choice: 0")),
    Bad("command-line options", "tyre sedan.tir", {}, ("--fz", "required")),
    Bad("command-line options", "tyre-curves sedan.tir --out {tmp}/o --loads a,b", {},
        ("--loads", "'a,b'")),
    Bad("command-line options", "run", {}, ("scenario",)),
    Bad("command-line options", "frobnicate", {}, ("'frobnicate'",)),
    Bad("command-line options", "study bumps --out {tmp}/o", {}, ("'bumps'",)),
    # --------------------------------------------------------------------- overrides --
    Bad("overrides", "info sedan --set spring_rate", {}, ("--set", "PATH=VALUE")),
    Bad("overrides", "info sedan --set a..b=1", {}, ("--set", "malformed path")),
    Bad("overrides", "info sedan --set =3", {}, ("--set", "malformed path")),
    Bad("overrides", "info sedan --set suspension.frnt.spring_rate=1", {},
        ("--set suspension.frnt.spring_rate=1 (command line)", "did you mean "
                                                               "'suspension.front'")),
    Bad("overrides", "info sedan --set initial.speed_kmh=40", {},
        ("--set initial.speed_kmh=40 (command line)", "scenario keys")),
    Bad("overrides", "info sedan --set tyre.fiala=3", {}, ("names the section [tyre.fiala]",)),
    Bad("overrides", "info sedan --set mass.sprung_mass=1000 --set vehicle.mass.sprung_mass="
        "1100", {}, ("sets mass.sprung_mass again",)),
    Bad("overrides", "run straight_72kmh --out {tmp}/o --set initial.sped_kmh=40", {},
        ("--set initial.sped_kmh=40 (command line)", "did you mean 'speed_kmh'")),
    Bad("overrides", "run hump_split_20kmh --out {tmp}/o --set initial.speed=20", {},
        ("--set initial.speed=20 (command line)", "no effect", "initial.speed_kmh")),
    Bad("overrides", "run straight_72kmh --out {tmp}/o --set initial.speed_kmh=fast", {},
        ("--set initial.speed_kmh=fast (command line)", "'fast'", "must be a number")),
    Bad("overrides", "run straight_72kmh --out {tmp}/o --set road.features.0.height=0.1", {},
        ("--set road.features.0.height=0.1 (command line)", "out of range")),
    Bad("overrides", "run straight_72kmh --out {tmp}/o --set roadd.friction=1", {},
        ("unknown section 'roadd'", "did you mean 'road'")),
    Bad("overrides", "run straight_72kmh --out {tmp}/o --set vehicle.presett=x", {},
        ("unknown key 'presett' in [vehicle]",)),
    Bad("overrides", "run straight_72kmh --out {tmp}/o --set steering.max_road_wheel_angle="
        "0.01 --set driver.steer=0.02", {}, ("driver.steer", "max_road_wheel_angle")),
    Bad("overrides", "run hump_split_20kmh --out {tmp}/o --set suspension.front.spring_rate="
        "1e300", {}, ("--set suspension.front.spring_rate=1e300 (command line)", "1e+300")),
    Bad("overrides", "correlate straight_72kmh --out {tmp}/o --set mass.sprung_mass=-1", {},
        ("--set mass.sprung_mass=-1 (command line)", "must be > 0")),
    # -------------------------------------------------------------------- output paths --
    Bad("output paths", "run straight_72kmh --out {tmp}/afile", {"afile": "x"},
        ("--out", "afile", "is a file")),
    Bad("output paths", "run straight_72kmh --out {tmp}/afile/sub", {"afile": "x"},
        ("--out", "afile", "is a file, so no folder")),
    Bad("output paths", "run straight_72kmh --out /proc/self/newdir", {},
        ("--out", "/proc", "cannot write")),
    Bad("output paths", "sweep x.toml --out {tmp}/afile", {"afile": "x"},
        ("--out", "is a file")),
    Bad("output paths", "mjcf sedan -o {tmp}", {}, ("-o", "is a folder")),
    Bad("output paths", "mjcf sedan -o /proc/self/x.xml", {}, ("cannot write",)),
    Bad("output paths", "kc --out {tmp}/afile", {"afile": "x"}, ("--out", "is a file")),
    Bad("output paths", "study hump --out {tmp}/afile/x", {"afile": "x"},
        ("--out", "is a file")),
    Bad("output paths", "tyre-curves sedan.tir --out /proc/self/x", {}, ("cannot write",)),
    # ---------------------------------------------------------------------------- caps --
    Bad("caps", RUN, {"s.toml": scen().replace("duration = 1.0",
                                               "duration = 1.0\ntimestep = 1e-9")},
        ("s.toml:4", "timestep", "floor", "Hz")),
    Bad("caps", RUN, {"s.toml": scen().replace("duration = 1.0", "duration = 2e5")},
        ("s.toml:3", "steps", "cap")),
    Bad("caps", RUN, {"s.toml": scen().replace("duration = 1.0", "duration = 9e4\ntimestep = "
                                               "0.01\noutput_interval = 0.01")},
        ("samples", "memory", "cap")),
    Bad("caps", RUN, {"s.toml": scen("[road]\nfeatures = [{ type = 'round_top', x_start = 1.0,"
                                     " length = 1e4, height = 0.075, y_min = 0.2 }]\n")},
        ("road.features[0]", "round_top", "heightfield cells", "cap")),
    Bad("caps", RUN, {"s.toml": scen("[road]\ntolerance = 1e-4\nfeatures = [{ type = 'round_"
                                     "top', x_start = 1.0, length = 3.7, height = 0.075, y_min "
                                     "= 0.2 }, { type = 'round_top', x_start = 10.0, length = "
                                     "900, height = 0.075, y_min = 0.2 }]\n")},
        ("road.features[1]", "heightfield cells")),
    Bad("caps", SW, {"sw.toml": SWEEP.replace("values = [0.0, 10000.0]",
                                              "linspace = [0.0, 1.0, 100000]") +
                     "[[sweep.axes]]\npath = 'initial.x'\nlinspace = [0.0, 1.0, 100000]\n"
                     "[[sweep.axes]]\npath = 'road.friction'\nlinspace = [0.5, 1.0, 4.7]\n",
                     "base.toml": scen()}, ("sw.toml",)),
    Bad("caps", SW, {"sw.toml": SWEEP.replace("values = [0.0, 10000.0]",
                                              "linspace = [0.0, 1.0, 100000]").replace(
        "[outputs]", "[[sweep.axes]]\npath = 'initial.x'\nlinspace = [0.0, 1.0, 470000]\n"
        "[outputs]"), "base.toml": scen()}, ("linspace points",)),
    Bad("caps", SW, {"sw.toml": SWEEP.replace("values = [0.0, 10000.0]",
                                              "linspace = [0.0, 1.0, 100000]").replace(
        "[outputs]", "[[sweep.axes]]\npath = 'initial.x'\nlinspace = [0.0, 1.0, 47000]\n"
        "[outputs]"), "base.toml": scen()}, ("4.7e+09 cases", "cap")),
    Bad("caps", INFO, {"car.toml": "big"}, ("car.toml", "MiB input cap"), id="size"),
]
CLASSES = sorted({c.cls for c in CASES})


def _materialise(tmp: Path, case: Bad) -> list[str]:
    for name, content in case.files.items():
        p = tmp / name
        p.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            p.write_bytes(content)
        else:
            p.write_text(content)
    if case.id == "size":  # a sparse file over the input cap: nothing is read
        from vehicle.userio import MAX_INPUT_BYTES

        with open(tmp / "car.toml", "wb") as f:
            f.truncate(MAX_INPUT_BYTES + 1)
    tir = paths.presets_dir() / "sedan.tir"
    words = case.argv.replace("sedan.tir", str(tir)).split()
    return [w.replace("{tmp}", str(tmp)) for w in words]


def _run(argv, capsys) -> tuple[int, str]:
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse
        code = exc.code
    return code, capsys.readouterr().err


@pytest.mark.parametrize("case", CASES, ids=[f"{c.cls}:{i}" for i, c in enumerate(CASES)])
def test_bad_input_is_one_clear_line(case, tmp_path, capsys):
    argv = _materialise(tmp_path, case)
    code, err = _run(argv, capsys)
    assert code == case.code, (argv, err)
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    for needle in case.needles:
        assert needle in lines[0], (needle, lines[0])
    assert "SECRET-CONTENT-LINE" not in err, err  # never a file's content
    assert not (tmp_path / "out").exists(), "a refused run left an output folder"


def test_every_class_is_tried_many_times():
    """The table covers each class with several inputs (the report counts them)."""
    counts = {c: sum(1 for b in CASES if b.cls == c) for c in CLASSES}
    assert len(CLASSES) >= 12 and all(n >= 5 for n in counts.values()), counts


def test_a_registered_tyre_model_is_valid_in_a_vehicle_file(tmp_path):
    """vehicle.tyres.register makes a new tyre.model name valid (the allowed models come from
    the registry), and an unregistered one names the registered ones."""
    from vehicle import tyres
    from vehicle.params import ParameterError, load_vehicle

    car = tmp_path / "car.toml"
    car.write_text(vehicle_file('model = "fiala"', 'model = "my_brush_tyre"'))
    with pytest.raises(ParameterError, match="'my_brush_tyre' is not one of"):
        load_vehicle(car)
    tyres.register("my_brush_tyre", lambda params: tyres.FialaTyre(
        **params.raw["tyre"]["fiala"]))
    try:
        p = load_vehicle(car)
        assert p.tyre_model == "my_brush_tyre"
        t = tyres.make_tyre(p)
        assert t.unloaded_radius == p["tyre.fiala.unloaded_radius"]
    finally:
        tyres._REGISTRY.pop("my_brush_tyre")


def test_a_set_error_names_the_command_line_not_the_file(tmp_path, capsys):
    """The same bad value from the file names the file's line; from --set, the command
    line."""
    car = tmp_path / "car.toml"
    car.write_text(vehicle_file("spring_rate = 24453.137879749014",
                                "spring_rate = -1.0"))
    code, err = _run(["info", str(car)], capsys)
    assert code == 2 and f"{car}:{line_of(car.read_text(), 'spring_rate = -1.0')}" in err
    code, err = _run(["info", "sedan", "--set", "suspension.front.spring_rate=-1"], capsys)
    assert code == 2 and "(command line)" in err and "sedan.toml" not in err
