"""A CLI that helps: --version, help for every option with its default and choices, -v/-q
through logging, progress that behaves in a log file, the run summary's time figures, tyre
--stiffness as MFeval defines it, an honest `vehicle mjcf`, `vehicle export`, the sweep's
Latin hypercube from scipy.stats.qmc, and the units of every reported figure."""
from __future__ import annotations

import argparse
import io
import json
import logging
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vehicle import cli
from vehicle.figure_units import unit_of, units_of

ROOT = Path(__file__).resolve().parents[1]
TIR = ROOT / "vehicle" / "presets" / "sedan.tir"


def _actions(p: argparse.ArgumentParser, name: str = "vehicle"):
    for a in p._actions:
        if isinstance(a, argparse._SubParsersAction):
            for sub, sp in a.choices.items():
                yield from _actions(sp, f"{name} {sub}")
        else:
            yield name, a, p


# ------------------------------------------------------------------------------- version --
def test_version_prints_package_and_mujoco_versions():
    import mujoco

    out = subprocess.run([sys.executable, "-m", "vehicle.cli", "--version"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    from importlib.metadata import version

    assert out.stdout.startswith(f"vehicle {version('vehicle-mujoco')} ")
    assert f"MuJoCo {mujoco.__version__}" in out.stdout


# ---------------------------------------------------------------------------------- help --
def test_every_option_has_help_with_its_default_and_choices():
    missing, no_default, no_choices = [], [], []
    for name, a, p in _actions(cli.parser()):
        if a.help == argparse.SUPPRESS or isinstance(a, argparse._HelpAction):
            continue
        if not (a.help and a.help.strip()):
            missing.append(f"{name} {a.option_strings or a.dest}")
            continue
        assert p.formatter_class is cli._HelpFormatter, name
        text = cli._HelpFormatter(prog=name)._expand_help(a)
        if a.option_strings and a.nargs != 0 and not a.required and a.default not in (
                None, [], "", argparse.SUPPRESS) and "default" not in text:
            no_default.append(f"{name} {a.option_strings}")
        if a.choices and not isinstance(a.choices, dict) and not all(
                str(c) in text for c in a.choices):
            no_choices.append(f"{name} {a.option_strings or a.dest}")
    assert not missing, f"options without help: {missing}"
    assert not no_default, f"help without its default: {no_default}"
    assert not no_choices, f"help without its choices: {no_choices}"


def test_help_text_shows_a_default_and_the_choices(capsys):
    with pytest.raises(SystemExit):
        cli.main(["sweep", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "(default: 64)" in text                              # --fleet-size
    assert "(choices: serial, processes, fleet) (default: processes)" in text


# ---------------------------------------------------------------------- logging, progress --
def test_progress_in_a_log_file_is_whole_lines_without_carriage_returns():
    from vehicle.progress import configure, progress

    buf = io.StringIO()   # not a terminal
    configure(0, stream=buf)
    try:
        bar = progress(5, "sweep", "case", stream=buf)
        bar.interval = 0.0   # a line per update, to see each
        for _ in range(5):
            bar.set_postfix_str("0 failed")
            bar.update(1)
        bar.close()
    finally:
        configure(-1)
    text = buf.getvalue()
    assert "\r" not in text
    lines = text.splitlines()
    assert lines[0].startswith("sweep: 1/5 cases (20%)") and "0 failed" in lines[0]
    assert lines[-1].startswith("sweep: 5/5 cases (100%)")
    assert len(lines) == 5


def test_progress_on_a_terminal_is_tqdm_and_quiet_silences_it():
    from tqdm import tqdm

    from vehicle.progress import configure, progress

    class Tty(io.StringIO):
        def isatty(self):
            return True

    configure(0, stream=io.StringIO())
    try:
        bar = progress(3, "hump study", "case", stream=Tty())
        assert isinstance(bar, tqdm)
        bar.close()
        configure(-1, stream=io.StringIO())
        out = io.StringIO()
        quiet = progress(3, "x", stream=out)
        quiet.update(3)
        quiet.close()
        assert out.getvalue() == ""
    finally:
        configure(-1)


def test_study_stages_are_lines_in_a_log_and_tqdm_on_a_terminal():
    from tqdm import tqdm

    from vehicle.progress import Stages, configure

    class Tty(io.StringIO):
        def isatty(self):
            return True

    buf = io.StringIO()
    configure(0, stream=buf)
    try:
        with Stages("hump study", stream=io.StringIO()) as st:
            st("fleet 1/2: 45 cars")
            st("fleet 2/2: 45 cars")
        assert buf.getvalue().splitlines() == ["hump study: fleet 1/2: 45 cars",
                                               "hump study: fleet 2/2: 45 cars"]
        tty = Tty()
        with Stages("ride study", stream=tty) as st:
            assert isinstance(st.bar, tqdm)
            st("FRF heave")
        assert "ride study" in tty.getvalue() and "FRF heave" in tty.getvalue()
    finally:
        configure(-1)


def test_quiet_and_verbose_set_the_vehicle_logger_level():
    from vehicle.progress import configure, log

    for verbosity, level in ((-1, logging.WARNING), (0, logging.INFO), (2, logging.DEBUG)):
        configure(verbosity, stream=io.StringIO())
        assert log().level == level
    configure(-1)
    # one handler, however often it is configured
    assert sum(getattr(h, "_vehicle_cli", False) for h in log().handlers) == 1
    args = cli.parser().parse_args(["-q", "scenarios"])
    assert args.quiet is True
    args = cli.parser().parse_args(["scenarios", "-vv"])
    assert args.verbose == 2


def test_run_summary_says_loop_time_and_total_time():
    from vehicle.scenario_run import run_line

    line = run_line("x", {"duration": 6.0, "wall_time_s": 0.15, "realtime_factor": 40.0},
                    2.28, "out/x")
    assert "6.00 s simulated" in line
    assert "stepping loop 0.15 s wall = 40x real time" in line
    assert "2.28 s wall in all (build, run, metrics, files)" in line


# ------------------------------------------------------------------------------- tyre --
def _tyre_json(*words):
    out = subprocess.run([sys.executable, "-m", "vehicle.cli", "tyre", str(TIR), "--json",
                          *words], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_tyre_stiffness_is_signed_as_mfeval_at_the_files_conditions():
    """The sedan file: PKY1 x FNOMIN = -17 x 4000 = -68 kN/rad at FNOMIN (its header), PKX1
    x FNOMIN = 80 kN; Kya < 0 in ISO-W (Fy opposes alpha); evaluated at LONGVL = 16.67 m/s
    on the file's own side (TYRESIDE = LEFT)."""
    r = _tyre_json("--fz", "4000", "--stiffness")
    assert r["side"] == "left" and r["file_tyreside"] == "LEFT"
    assert r["vx_m_per_s"] == pytest.approx(16.67)
    assert r["Kya_N_per_rad"] == pytest.approx(-68000.0, rel=1e-9)
    assert r["Kxk_N"] == pytest.approx(80000.0, rel=1e-9)
    # the model's own slope at the point agrees (no camber; the shifts are second order)
    assert r["dfy_dalpha_N_per_rad"] == pytest.approx(r["Kya_N_per_rad"], rel=1e-3)
    assert r["dfx_dkappa_N"] == pytest.approx(r["Kxk_N"], rel=1e-6)


def test_tyre_other_side_mirrors_the_file():
    left = _tyre_json("--fz", "3000", "--alpha", "0.05", "--gamma", "0.02", "--stiffness")
    right = _tyre_json("--fz", "3000", "--alpha", "-0.05", "--gamma", "-0.02", "--side", "-1",
                       "--stiffness")
    assert right["side"] == "right"
    # mirrored inputs, mirrored outputs: Fy and Mz change sign, Fx and the stiffness do not
    assert right["fy_N"] == pytest.approx(-left["fy_N"], rel=1e-9)
    assert right["mz_Nm"] == pytest.approx(-left["mz_Nm"], rel=1e-9)
    assert right["Kya_N_per_rad"] == pytest.approx(left["Kya_N_per_rad"], rel=1e-9)


# ------------------------------------------------------------------------------- mjcf --
@pytest.mark.parametrize("contact", [False, True])
def test_mjcf_export_says_what_it_lacks_and_behaves_so(tmp_path, contact):
    import mujoco

    path = tmp_path / "car.xml"
    words = ["mjcf", "sedan", "-o", str(path)] + (["--contact"] if contact else [])
    assert cli.main(words) == 0
    text = path.read_text()
    head = text[:1500]
    m = mujoco.MjModel.from_xml_path(str(path))   # the comment keeps the XML valid
    d = mujoco.MjData(m)
    body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "car/chassis")
    mujoco.mj_forward(m, d)
    z0 = float(d.xpos[body][2])
    d.qvel[0] = 10.0
    mujoco.mj_step(m, d, nstep=2000)
    z = float(d.xpos[body][2])
    if contact:
        assert "APPROXIMATE tyre contact" in head
        # stands within 3 cm of its design height (the MuJoCo contact is stiffer than the
        # tyre: the static tyre deflection is not taken up) and rolls on
        assert abs(z - z0) < 0.03 and d.qvel[0] > 8.0
    else:
        assert "NO TYRE FORCES" in head
        assert z < z0 - 1.0       # falls through the road, as the comment says


# ----------------------------------------------------------------------------- export --
def test_export_command_round_trips_a_result_folder(tmp_path):
    from vehicle.drivers import cruise
    from vehicle.results import Result
    from vehicle.simulate import simulate

    r = simulate("sedan", duration=0.2, speed=10.0, driver=cruise(10.0))
    r.save(tmp_path / "res")
    for suffix in (".parquet", ".mat"):
        out = tmp_path / f"run{suffix}"
        assert cli.main(["export", str(tmp_path / "res"), "-o", str(out)]) == 0
        back = Result.read_parquet(out) if suffix == ".parquet" else Result.read_mat(out)
        np.testing.assert_array_equal(back["fz_fl"], r["fz_fl"])
    assert cli.main(["export", str(tmp_path / "res"), "-o", str(tmp_path / "x.xlsx")]) == 2


# ------------------------------------------------------------------------------ sweeps --
def test_lhs_design_is_scipys_latin_hypercube_and_reproducible():
    from scipy.stats import qmc

    from vehicle.sweep import unit_samples

    u = unit_samples("lhs", 12, 3, seed=7)
    ref = qmc.LatinHypercube(d=3, rng=np.random.default_rng(7)).random(12)
    np.testing.assert_array_equal(u, ref)
    # one point in each of the 12 strata of every axis
    for j in range(3):
        assert sorted(np.floor(u[:, j] * 12).astype(int)) == list(range(12))
    np.testing.assert_array_equal(u, unit_samples("lhs", 12, 3, seed=7))
    assert not np.array_equal(u, unit_samples("lhs", 12, 3, seed=8))
    assert qmc.discrepancy(u) < qmc.discrepancy(unit_samples("random", 12, 3, seed=7))


def test_lhs_sweep_cases_span_the_ranges_once_per_stratum():
    from vehicle.sweep import from_dict

    sw = from_dict({"sweep": {"name": "l", "scenario": "hump_split_20kmh", "design": "lhs",
                              "samples": 8, "seed": 3,
                              "axes": [{"path": "suspension.front.anti_roll_bar_rate",
                                        "range": [0.0, 40000.0]},
                                       {"path": "road.friction", "range": [0.5, 1.0]}]}})
    bar = np.array([c["suspension.front.anti_roll_bar_rate"] for c in sw.cases])
    mu = np.array([c["road.friction"] for c in sw.cases])
    assert sorted(np.floor(bar / 5000.0).astype(int)) == list(range(8))
    assert sorted(np.floor((mu - 0.5) / 0.0625).astype(int)) == list(range(8))
    again = from_dict(sw.raw)
    assert again.cases == sw.cases


# ------------------------------------------------------------------------------- units --
def test_figure_units_name_the_gradients_as_the_text_does():
    from vehicle.manoeuvres import deg_per_g

    assert unit_of("iso4138.roll_gradient") == "rad/(m/s^2)"
    assert unit_of("iso4138.roll_gradient_deg_per_g") == "deg/g"
    # the two figures of one slope differ by exactly that unit conversion
    slope = 0.008   # rad/(m/s^2)
    # g = vehicle.conventions.GRAVITY (9.81 m/s^2, MuJoCo's default), as every closed form
    from vehicle.conventions import GRAVITY

    assert GRAVITY == 9.81
    assert deg_per_g(slope) == pytest.approx(slope * 180 / math.pi * 9.81, rel=1e-12)
    for key, unit in (("peak_abs_ay_m_per_s2", "m/s^2"), ("min_fz_fl_N", "N"),
                      ("hump.max_bump_fl_mm", "mm"), ("iso7401_step.t50_s", "s"),
                      ("braking.mfdd", "m/s^2"), ("steady_state.speed_kmh", "km/h"),
                      ("iso7401_step.yaw_rate_gain", "1/s"), ("hump.min_load_fraction_rr", "1"),
                      ("fmvss126_swd.yaw_rate_ratio_1_00_percent", "%"),
                      ("braking.brake_torque_Nm", "N m")):
        assert unit_of(key) == unit, key


def test_a_run_summary_carries_a_unit_for_every_figure(tmp_path):
    from vehicle.scenario_run import run_scenario

    _, summ = run_scenario("steady_turn_60kmh", tmp_path / "o", ["scenario.duration=1.5"],
                           quiet=True)
    on_disk = json.loads((tmp_path / "o" / "summary.json").read_text())
    units = on_disk["units"]
    numbers = {k for k, v in on_disk.items()
               if isinstance(v, (int, float)) and not isinstance(v, bool)}
    assert numbers <= set(units)
    assert "?" not in units.values(), {k: v for k, v in units.items() if v == "?"}
    assert units["steady_state.ay"] == "m/s^2" and units["peak_abs_roll_rad"] == "rad"
    assert units_of({"new_metric": 1.0}) == {"new_metric": "?"}   # a figure without a unit


def test_kc_csv_headers_carry_units(tmp_path, kc_rigs):
    from vehicle.results import Result
    from vehicle.studies import kc_report

    rig = next(iter(kc_rigs.values()))
    files = kc_report.write_report(rig, tmp_path)
    for f in files:
        if f.suffix == ".csv":
            header = f.read_text().splitlines()[0].split(",")
            assert all(re.fullmatch(r"[a-z_]+ \[[^\]]+\]", h) for h in header), header
            cols = Result.read_csv(f)
            assert "travel" in cols or "roll" in cols
    design = json.loads([f for f in files if f.name.endswith("_design.json")][0].read_text())
    numbers = {k for k, v in design.items()
               if isinstance(v, (int, float)) and not isinstance(v, bool)}
    assert numbers <= set(design["units"]), numbers - set(design["units"])
    assert design["units"]["camber_gain"] == "rad/m"
    assert design["units"]["roll_stiffness"] == "N m/rad"
    bump = [f for f in files if f.name.endswith("_bump.csv")][0]
    header = bump.read_text().splitlines()[0]
    assert "travel [m]" in header and "wheel_rate [N/m]" in header
    assert "motion_ratio [1]" in header and "camber [rad]" in header


def test_sweep_writes_parquet_with_numbers_and_units(tmp_path):
    """pyarrow is locked, so summary.parquet is always written beside summary.csv: the
    metrics as float64 columns carrying their units, the same numbers as the CSV."""
    import csv

    import pyarrow.parquet as pq

    from vehicle.sweep import from_dict, run_sweep

    sw = from_dict({"sweep": {"name": "t", "scenario": "steady_turn_60kmh", "design": "lhs",
                              "samples": 2, "seed": 1,
                              "axes": [{"path": "road.friction", "range": [0.6, 1.0]},
                                       {"path": "scenario.duration", "range": [0.4, 0.5]}]},
                    "outputs": {"metrics": ["peak_abs_ay_m_per_s2", "steady_state.ay"]}})
    res = run_sweep(sw, tmp_path / "o", mode="serial", quiet=True)
    assert res["failed"] == 0
    table = pq.read_table(tmp_path / "o" / "summary.parquet")
    field = table.schema.field("peak_abs_ay_m_per_s2")
    assert str(field.type) == "double" and field.metadata[b"unit"] == b"m/s^2"
    assert table.schema.field("steady_state.ay").metadata[b"unit"] == b"m/s^2"
    assert str(table.schema.field("error").type) == "string"
    rows = list(csv.DictReader((tmp_path / "o" / "summary.csv").open()))
    np.testing.assert_allclose(table.column("peak_abs_ay_m_per_s2").to_numpy(),
                               [float(r["peak_abs_ay_m_per_s2"]) for r in rows], rtol=1e-12)


def test_correlation_report_names_its_units():
    from vehicle.correlation import correlation_units

    u = correlation_units(["ay", "yaw_rate", "side_slip"])
    assert u["nrmse"] == "1" and u["peak_time_diff"] == "s"
    assert u["peak"] == {"ay": "m/s^2", "yaw_rate": "rad/s", "side_slip": "rad"}
    assert u["peak_ay_mujoco"] == "m/s^2"
