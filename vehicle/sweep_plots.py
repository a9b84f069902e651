"""Plots of a finished sweep folder (vehicle.sweep): PNG files beside summary.csv.

* one line plot per metric against the first axis, one line per value of the second axis;
* a heat map per metric when the sweep is a two-axis grid: one cell per case, its edges
  half-way to the neighbouring values (so unevenly spaced values such as 15, 20, 30 km/h
  keep their spacing), the axis tick and the cell's value written at the case's own axis
  values;
* an overlay of chosen cases' time histories when the sweep kept them.

Labels and units (vehicle.display): an axis from the vehicle file schema (vehicle.params)
or its key's suffix (``speed_kmh``), a metric from its name's unit suffix (vehicle.metrics:
``peak_abs_roll_rate_rad_per_s`` -> peak |roll rate| [deg/s]), a channel from the channel
schema (vehicle.results). Values are shown in the display units (degrees, mm, km/h). Every
figure uses constrained layout, so no label is cut.
"""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from vehicle import display


def _table(out: Path):
    rows = list(csv.DictReader((out / "summary.csv").open()))
    manifest = json.loads((out / "manifest.json").read_text())
    axes = [a["path"] for a in manifest["sweep"]["sweep"]["axes"]]
    rows = [r for r in rows if r.get("status", "ok") == "ok"]  # finished cases only
    metrics = [k for k in rows[0] if k not in axes and k not in ("case", "status", "error")] \
        if rows else []
    return rows, axes, metrics


def _num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return np.nan


def cell_edges(values) -> np.ndarray:
    """Edges (n + 1) of cells centred on sorted ``values``: half-way between neighbours, the
    outer ones as far out as the nearest inner edge (half the value, or 0.5, either side of
    a single value)."""
    v = np.asarray(values, float)
    if v.size == 1:
        half = 0.5 * abs(v[0]) or 0.5
        return np.array([v[0] - half, v[0] + half])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def _fmt(v: float) -> str:
    return f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"


def plot_sweep(out: str | Path, overlay_cases=(), channel: str = "roll_rate") -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    rows, axes, metrics = _table(out)
    written = []
    if not rows:
        return written
    x_axis = axes[0]
    group = axes[1] if len(axes) > 1 else None
    dx = display.parameter(x_axis)
    dg = display.parameter(group) if group else None
    for m in metrics:
        dm = display.metric(m)
        fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=100, layout="constrained")
        keys = sorted({r[group] for r in rows}, key=_num) if group else [None]
        for g in keys:
            sel = [r for r in rows if group is None or r[group] == g]
            sel.sort(key=lambda r: _num(r[x_axis]))
            ax.plot([dx(_num(r[x_axis])) for r in sel], [dm(_num(r[m])) for r in sel], "o-",
                    label=f"{dg.label} = {_fmt(dg(_num(g)))} {dg.unit}" if group else None)
        ax.set_xlabel(dx.text())
        ax.set_ylabel(dm.text())
        ax.grid(True, alpha=0.3)
        if group:
            ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        p = out / f"line_{m}.png"
        fig.savefig(p)
        plt.close(fig)
        written.append(p)
        if len(axes) == 2:
            written.append(_heatmap(out, rows, axes, m, plt))
    chosen = [c for c in overlay_cases if (out / "cases" / f"{c}.npz").exists()]
    if chosen:
        dc = display.channel(channel)
        fig, ax = plt.subplots(figsize=(7, 4), dpi=100, layout="constrained")
        for c in chosen:
            with np.load(out / "cases" / f"{c}.npz") as z:
                ax.plot(z["time"], dc(z[channel]), label=c)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(dc.text())
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        p = out / f"overlay_{channel}.png"
        fig.savefig(p)
        plt.close(fig)
        written.append(p)
    return written


def _heatmap(out: Path, rows, axes, m: str, plt) -> Path:
    """One metric over a two-axis grid (cells: cell_edges; ticks at the values)."""
    dx, dy, dm = display.parameter(axes[0]), display.parameter(axes[1]), display.metric(m)
    xs = sorted({_num(r[axes[0]]) for r in rows})
    ys = sorted({_num(r[axes[1]]) for r in rows})
    grid = np.full((len(ys), len(xs)), np.nan)
    for r in rows:
        grid[ys.index(_num(r[axes[1]])), xs.index(_num(r[axes[0]]))] = dm(_num(r[m]))
    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=100, layout="constrained")
    xe, ye = dx(cell_edges(xs)), dy(cell_edges(ys))
    im = ax.pcolormesh(xe, ye, np.ma.masked_invalid(grid), shading="flat", cmap="viridis")
    fig.colorbar(im, ax=ax, label=dm.text())
    lo, hi = np.nanmin(grid), np.nanmax(grid)
    for i, y in enumerate(ys):
        for j, x in enumerate(xs):
            if np.isfinite(grid[i, j]):
                dark = hi > lo and (grid[i, j] - lo) / (hi - lo) < 0.55
                ax.text(dx(x), dy(y), _fmt(grid[i, j]), ha="center", va="center", fontsize=8,
                        color="white" if dark else "black")
    ax.set_xticks([dx(x) for x in xs], [_fmt(dx(x)) for x in xs])
    ax.set_yticks([dy(y) for y in ys], [_fmt(dy(y)) for y in ys])
    ax.set_xlabel(dx.text())
    ax.set_ylabel(dy.text())
    p = out / f"heatmap_{m}.png"
    fig.savefig(p)
    plt.close(fig)
    return p
