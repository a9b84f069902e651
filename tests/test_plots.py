"""Plots: labels with units from the schemas, nothing cut off, heat-map cells where their
values are, legends off the data, tyre plots named by their file.

Every figure the plotting code saves is checked as it is saved (Figure.savefig wrapped):
everything drawn (axis labels, tick labels, titles, legend entries, cell labels) lies inside
the figure, so nothing is cut off in the PNG.
"""
from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from vehicle import display
from vehicle.sweep_plots import cell_edges, plot_sweep

BAR = "vehicle.suspension.front.anti_roll_bar_rate"


@pytest.fixture
def saved(monkeypatch):
    """The figures saved during a test, each checked for text outside the picture."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    figures = []
    original = Figure.savefig

    def checked(fig, *a, **kw):
        out = original(fig, *a, **kw)
        # everything drawn (labels, tick labels, titles, legends, colour bars) lies inside
        # the picture: the tight box of the drawn artists, in inches, within the figure's
        tight = fig.get_tightbbox(fig.canvas.get_renderer())
        w, h = fig.get_size_inches()
        assert tight.x0 >= -0.01 and tight.y0 >= -0.01 and tight.x1 <= w + 0.01 \
            and tight.y1 <= h + 0.01, f"{a[0] if a else fig}: drawn text beyond the " \
            f"figure: {tight} outside (0, 0, {w}, {h})"
        r = fig.canvas.get_renderer()
        fig._checked_extents = [(ax.get_window_extent(r), ax.get_legend().get_window_extent(r)
                                 if ax.get_legend() else None) for ax in fig.axes]
        figures.append((fig, str(a[0]) if a else ""))
        return out

    monkeypatch.setattr(Figure, "savefig", checked)
    return figures


def _sweep_folder(path, speeds=(15.0, 20.0, 30.0)):
    json.dump({"sweep": {"sweep": {"axes": [{"path": BAR}, {"path": "speed_kmh"}]}}},
              (path / "manifest.json").open("w"))
    rows = []
    for k in np.linspace(0.0, 40000.0, 5):
        for v in speeds:
            rows.append({"case": f"c{len(rows):03d}", BAR: k, "speed_kmh": v,
                         "peak_abs_roll_rate_rad_per_s": 0.2 + 0.1 * v / 30 + k / 2e5,
                         "max_bump_travel_fl_m": 0.03 - k / 4e6, "status": "ok"})
    rows.append(dict(rows[0], case="c999", status="failed"))
    with (path / "summary.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return rows


def test_display_labels_and_units_come_from_the_schemas():
    from vehicle.params import SCHEMA
    from vehicle.results import UNITS

    assert display.channel("yaw_rate").text() == "yaw rate [°/s]"
    assert display.channel("yaw_rate").factor == pytest.approx(180 / math.pi)
    assert display.channel("travel_fl").text() == "travel FL [mm]"
    assert display.channel("speed").text() == "speed [km/h]"
    assert display.channel("fz_rr").factor == pytest.approx(1e-3)
    assert UNITS["travel_fl"] == "m" and UNITS["yaw_rate"] == "rad/s"
    m = display.metric("peak_abs_roll_rate_rad_per_s")
    assert m.text() == "peak |roll rate| [°/s]" and m.factor == pytest.approx(180 / math.pi)
    assert display.metric("max_bump_travel_fl_m").text() == "max bump travel FL [mm]"
    assert display.metric("peak_abs_ay_m_per_s2").text() == "peak |ay| [m/s²]"
    assert display.metric("stopping_distance_m").text() == "stopping distance [m]"
    # a vehicle key's unit is the schema's (N/m for a bar rate), a scenario key's its suffix
    assert SCHEMA["suspension.front"]["anti_roll_bar_rate"][3].startswith("N/m")
    assert display.parameter(BAR).text() == "front anti-roll bar rate [N/m]"
    assert display.parameter("vehicle.mass.sprung_mass").text() == "sprung mass [kg]"
    assert display.parameter("vehicle.steering.ratio").text() == "steering ratio [1]"
    assert display.parameter("speed_kmh").text() == "speed [km/h]"
    assert display.parameter("road.friction").text() == "road friction [1]"


def test_cell_edges_half_way_between_values():
    np.testing.assert_allclose(cell_edges([15.0, 20.0, 30.0]), [12.5, 17.5, 25.0, 35.0])
    np.testing.assert_allclose(cell_edges([0.0, 1e4, 2e4]), [-5e3, 5e3, 1.5e4, 2.5e4])
    np.testing.assert_allclose(cell_edges([2.0]), [1.0, 3.0])


def test_sweep_plots(tmp_path, saved):
    """Heat map of an uneven speed axis (15, 20, 30 km/h): mesh rows from 12.5 to 35 with
    edges half-way, ticks and cell labels at the values themselves, values in display units;
    labels from the schemas; the failed case left out; no text cut off."""
    rows = _sweep_folder(tmp_path)
    written = plot_sweep(tmp_path)
    names = sorted(p.name for p in written)
    assert names == sorted(["line_peak_abs_roll_rate_rad_per_s.png",
                            "heatmap_peak_abs_roll_rate_rad_per_s.png",
                            "line_max_bump_travel_fl_m.png", "heatmap_max_bump_travel_fl_m.png"])
    figs = {p.rsplit("/", 1)[-1]: f for f, p in saved}
    heat = figs["heatmap_peak_abs_roll_rate_rad_per_s.png"]
    ax = heat.axes[0]
    assert ax.get_xlabel() == "front anti-roll bar rate [N/m]"
    assert ax.get_ylabel() == "speed [km/h]"
    np.testing.assert_allclose(ax.get_yticks(), [15, 20, 30])
    mesh = ax.collections[0]
    coords = mesh.get_coordinates()
    np.testing.assert_allclose(np.unique(coords[..., 1]), [12.5, 17.5, 25.0, 35.0])
    np.testing.assert_allclose(np.unique(coords[..., 0]), [-5e3, 5e3, 15e3, 25e3, 35e3, 45e3])
    # each cell's label sits at the case's own values and reads its value in deg/s
    texts = {(t.get_position()[0], t.get_position()[1]): t.get_text() for t in ax.texts}
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(texts) == len(ok)
    for r in ok:
        want = math.degrees(r["peak_abs_roll_rate_rad_per_s"])
        assert float(texts[(r[BAR], r["speed_kmh"])]) == pytest.approx(want, rel=5e-3)
    assert heat.axes[1].get_ylabel() == "peak |roll rate| [°/s]"      # the colour bar
    line = figs["line_max_bump_travel_fl_m.png"].axes[0]
    assert line.get_ylabel() == "max bump travel FL [mm]"
    y = line.lines[0].get_ydata()
    np.testing.assert_allclose(y[0], 1e3 * ok[0]["max_bump_travel_fl_m"])
    leg = line.get_legend()
    assert [t.get_text() for t in leg.get_texts()] == [f"speed = {v:g} km/h"
                                                       for v in (15, 20, 30)]
    # the legend is outside the data (right of the axes)
    ax_box, leg_box = figs["line_max_bump_travel_fl_m.png"]._checked_extents[0]
    assert leg_box.x0 >= ax_box.x1 - 1


def test_tyre_plots_named_by_file_with_legends_off_the_data(tmp_path, saved):
    from tests.data_files import data_file
    from vehicle.tyre_curves import tyre_title, write
    from vehicle.tyres.magic_formula import MagicFormulaTyre

    path = data_file("mfeval_MagicFormula61_Parameters.tir")
    tyre = MagicFormulaTyre.from_file(path)
    assert tyre_title(tyre).startswith("mfeval_MagicFormula61_Parameters.tir")
    write(tyre, tmp_path)
    figs = {p.rsplit("/", 1)[-1]: f for f, p in saved}
    assert set(figs) == {"fy.png", "mz.png", "fx.png", "friction_ellipse.png"}
    for name, fig in figs.items():
        ax = fig.axes[0]
        assert "mfeval_MagicFormula61_Parameters.tir" in ax.get_title(), name
        assert "magic_formula" not in ax.get_title()
        ax_box, leg_box = fig._checked_extents[0]
        assert leg_box.x0 >= ax_box.x1 - 1, f"{name}: legend over the data"


def test_hump_report_figures_fit(tmp_path, saved):
    """The hump study's map and histories (vehicle.studies.hump_report, figure code only),
    drawn from a synthetic study of the right shape: nothing drawn beyond the figure, the
    long map title wrapped, the speed axis labelled with its unit."""
    from types import SimpleNamespace

    from vehicle.conventions import CORNERS
    from vehicle.studies import hump_report
    from vehicle.studies.hump_study import Case

    speeds, lengths = [5.0, 20.0, 40.0], [0.9, 3.7]
    rng = np.random.default_rng(0)
    keys = hump_report.HEAT_MEASURES
    smap = {f"{l:g}": {f"{v:g}": dict({k: {"margin_pct": float(rng.uniform(-40, 40))}
                                       for k in keys},
                                      holds={k: bool(rng.integers(2)) for k in
                                             ("front", "rear", "all", "rms") + CORNERS})
                       for v in speeds} for l in lengths}
    t = np.linspace(-0.5, 3.0, 200)
    hist = {}
    for l in lengths:
        for v in speeds:
            for bar in (True, False):
                h = {"t": t, "roll": 0.03 * np.sin(3 * t), "roll_rate": 0.1 * np.cos(3 * t)}
                for c in CORNERS:
                    h[f"travel_{c}"] = 0.02 * np.sin(5 * t)
                    h[f"road_{c}"] = 0.075 * np.clip(np.sin(2 * t), 0, None)
                hist[Case(v, l, "split", bar).name] = h
    study = SimpleNamespace(meta={"speeds_kmh": speeds, "lengths_m": lengths}, map=smap,
                            histories=hist)
    paths = hump_report.plots(study, tmp_path)
    assert sorted(p.name for p in paths) == ["histories_split.png", "map.png"]
    figs = {p.rsplit("/", 1)[-1]: f for f, p in saved}
    title = figs["map.png"]._suptitle.get_text()
    assert "\n" in title and "the finding holds" in title.replace("\n", " ")
    assert figs["map.png"].axes[-2].get_xlabel() == "speed [km/h]"
