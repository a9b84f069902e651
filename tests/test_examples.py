"""The examples of examples/ run as a user would run them and show what they say they show.

Each example is a script with ``main(argv) -> figures``; these tests load it from its file
(as ``python examples/X.py`` would) and check its figures against something independent of
the example: closed forms (static loads, the linear bicycle model), the correlation targets
of vehicle.correlation, and the direction of the anti-roll-bar finding the example reports.
"""
from __future__ import annotations

import runpy
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


def example(name: str):
    """The ``main`` of examples/<name>.py, loaded from the file."""
    return runpy.run_path(str(EXAMPLES / f"{name}.py"), run_name=f"example_{name}")["main"]


def test_every_example_is_tested():
    tested = {"first_run", "custom_tyre", "sweep_front_bar", "correlation"}
    shipped = {p.stem for p in EXAMPLES.glob("*.py")}
    mine = shipped - {p for p in shipped if p.startswith("suite")}  # the suite's own tests
    assert tested <= shipped and not (mine - tested), sorted(mine - tested)


def test_first_run(tmp_path, capsys):
    figs = example("first_run")(["--out", str(tmp_path)])
    # at rest the car stands on the closed-form static loads (m g b / L at the front axle);
    # 1e-4: the suspension and tyre springs settle the start state to far below a newton
    assert figs["front_axle_load_N"] == pytest.approx(figs["front_axle_load_closed_form_N"],
                                                      rel=1e-4)
    assert figs["total_load_N"] == pytest.approx(figs["total_weight_N"], rel=1e-4)
    # the split hump: the front bar carries the left wheel's bump into the body's roll
    # (peak roll rate up by several per cent) and holds the hump-side wheel's travel down
    assert figs["with_bar"]["peak_roll_rate_deg_s"] > 1.05 * \
        figs["no_front_bar"]["peak_roll_rate_deg_s"]
    assert figs["with_bar"]["peak_travel_fl_mm"] < figs["no_front_bar"]["peak_travel_fl_mm"]
    for label in ("with_bar", "no_front_bar"):
        assert (tmp_path / label / "channels.csv").is_file()
        assert (tmp_path / label / "result.npz").is_file()
    assert "closed form" in capsys.readouterr().out


def test_custom_tyre_matches_the_bicycle_model():
    figs = example("custom_tyre")(["--speed", "20", "--steer", "0.01"])
    assert figs["understeer_gradient"] > 0
    # the user's NumPy tyre in the MuJoCo car against V / (L + K V^2) with the same tyre's
    # cornering stiffness: within 1 %, the share of tanh's curvature at these slips (about
    # 0.3 %) and of roll and pitch the bicycle model leaves out
    assert figs["gain"] == pytest.approx(figs["closed_form"], rel=0.01)
    # registered by name, the same tyre gives the same run
    assert figs["gain_registered"] == pytest.approx(figs["gain"], rel=1e-9)
    assert 1.0 < figs["peak_ay"] < 2.0  # the linear range the comparison holds in


@pytest.mark.slow
def test_sweep_front_bar(tmp_path):
    rows = example("sweep_front_bar")(["--out", str(tmp_path)])
    assert [r["status"] for r in rows] == ["ok"] * 3
    rates = [float(r["suspension.front.anti_roll_bar_rate"]) for r in rows]
    roll_rate = [float(r["hump.peak_roll_rate_deg_per_s"]) for r in rows]
    travel = [float(r["max_bump_travel_fl_m"]) for r in rows]
    assert rates == sorted(rates)
    assert np.all(np.diff(roll_rate) > 0) and np.all(np.diff(travel) < 0)
    # the bar adds k_bar t^2 of roll stiffness to its axle (vehicle.conventions)
    k = [r["front_roll_stiffness_Nm_per_rad"] for r in rows]
    from vehicle.params import load_preset

    t = load_preset("sedan")["geometry.track_front"]
    assert k[1] - k[0] == pytest.approx((rates[1] - rates[0]) * t * t, rel=1e-9)
    assert (tmp_path / "summary.csv").is_file() and (tmp_path / "manifest.json").is_file()


@pytest.mark.slow
def test_correlation_meets_the_targets(tmp_path):
    from vehicle.correlation import CHECKED_CONFIGURATION, PEAK_TIME_TARGET, TARGETS

    report = example("correlation")(["--out", str(tmp_path)])
    checked = report["configurations"][CHECKED_CONFIGURATION]
    for ch, target in TARGETS.items():
        assert checked[ch]["nrmse"] <= target, (ch, checked[ch]["nrmse"])
    for ch in ("ay", "yaw_rate"):
        assert abs(checked[ch]["peak_time_diff"]) <= PEAK_TIME_TARGET
    assert report["meets_targets"]
    assert (tmp_path / "correlation.md").is_file()
    assert (tmp_path / "fig_6_63_overlay.png").is_file()
