"""Plots of a finished sweep folder (vehicle.sweep): PNG files beside summary.csv.

* one line plot per metric against the first axis, one line per value of the second axis;
* a heatmap per metric when the sweep is a two-axis grid;
* an overlay of chosen cases' time histories when the sweep kept them.
"""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np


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
    for m in metrics:
        fig, ax = plt.subplots(figsize=(6, 4), dpi=100)
        keys = sorted({r[group] for r in rows}, key=_num) if group else [None]
        for g in keys:
            sel = [r for r in rows if group is None or r[group] == g]
            sel.sort(key=lambda r: _num(r[x_axis]))
            ax.plot([_num(r[x_axis]) for r in sel], [_num(r[m]) for r in sel], "o-",
                    label=f"{group} = {g}" if group else None)
        ax.set_xlabel(x_axis)
        ax.set_ylabel(m)
        ax.grid(True, alpha=0.3)
        if group:
            ax.legend(fontsize=8)
        fig.tight_layout()
        p = out / f"line_{m}.png"
        fig.savefig(p)
        plt.close(fig)
        written.append(p)
        if len(axes) == 2:
            xs = sorted({_num(r[axes[0]]) for r in rows})
            ys = sorted({_num(r[axes[1]]) for r in rows})
            grid = np.full((len(ys), len(xs)), np.nan)
            for r in rows:
                grid[ys.index(_num(r[axes[1]])), xs.index(_num(r[axes[0]]))] = _num(r[m])
            fig, ax = plt.subplots(figsize=(6, 4), dpi=100)
            im = ax.imshow(grid, origin="lower", aspect="auto",
                           extent=(xs[0], xs[-1], ys[0], ys[-1]) if len(xs) > 1 and len(ys) > 1
                           else None)
            fig.colorbar(im, label=m)
            ax.set_xlabel(axes[0])
            ax.set_ylabel(axes[1])
            fig.tight_layout()
            p = out / f"heatmap_{m}.png"
            fig.savefig(p)
            plt.close(fig)
            written.append(p)
    chosen = [c for c in overlay_cases if (out / "cases" / f"{c}.npz").exists()]
    if chosen:
        fig, ax = plt.subplots(figsize=(7, 4), dpi=100)
        for c in chosen:
            with np.load(out / "cases" / f"{c}.npz") as z:
                ax.plot(z["time"], z[channel], label=c)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(channel)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        p = out / f"overlay_{channel}.png"
        fig.savefig(p)
        plt.close(fig)
        written.append(p)
    return written
