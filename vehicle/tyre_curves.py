"""Tyre curves of any tyre model: the data (CSV) and the plots (PNG).

Signs: vehicle.conventions (ISO-W). Slip angles in the plots are in degrees (an edge).
Curves: Fy and Mz against slip angle and Fx against slip ratio at several loads, and the
combined-slip friction ellipse (Fx against Fy for slip-angle sweeps at fixed slip ratios and
slip-ratio sweeps at fixed slip angles) at the middle load. Titles name the tyre by its file
(``205_60R15.tir, Magic Formula 6.1``) or, for a tyre without one, by its model; legends sit
outside the data; constrained layout keeps every label in the picture.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np


def curves(tyre, loads, n: int = 181, alpha_max: float = 0.25, kappa_max: float = 0.5,
           gamma: float = 0.0, speed: float = 20.0) -> dict[str, np.ndarray]:
    """Sweeps as arrays. Keys: alpha, kappa (inputs) and fy_<i>, mz_<i>, fx_<i> per load i."""
    alpha = np.linspace(-alpha_max, alpha_max, n)
    kappa = np.linspace(-kappa_max, kappa_max, n)
    out = {"alpha": alpha, "kappa": kappa}
    z = np.zeros(n)
    for i, fz in enumerate(loads):
        fa = np.asarray(tyre.forces(np.full(n, fz), z, alpha, np.full(n, gamma),
                                    np.full(n, speed)))
        fk = np.asarray(tyre.forces(np.full(n, fz), kappa, z, np.full(n, gamma),
                                    np.full(n, speed)))
        out[f"fy_{i}"], out[f"mz_{i}"], out[f"fx_{i}"] = fa[:, 1], fa[:, 2], fk[:, 0]
    return out


def ellipse(tyre, fz: float, n: int = 121, speed: float = 20.0):
    """Combined slip: lists of (label, fx, fy) curves at load fz."""
    lines = []
    for a in (0.02, 0.05, 0.1, 0.2):
        k = np.linspace(-0.6, 0.6, n)
        f = np.asarray(tyre.forces(np.full(n, fz), k, np.full(n, a), np.zeros(n),
                                   np.full(n, speed)))
        lines.append((f"alpha {math.degrees(a):.1f} deg", f[:, 0], f[:, 1]))
    for kap in (0.02, 0.05, 0.1, -0.05, -0.1):
        a = np.linspace(-0.3, 0.3, n)
        f = np.asarray(tyre.forces(np.full(n, fz), np.full(n, kap), a, np.zeros(n),
                                   np.full(n, speed)))
        lines.append((f"kappa {kap:+.2f}", f[:, 0], f[:, 1]))
    return lines


def tyre_title(tyre) -> str:
    """The tyre as a plot names it: its property file and model version, or its model."""
    tir = getattr(tyre, "tir", None)
    source = getattr(tir, "source", None)
    if source and not str(source).startswith("<"):
        version = getattr(tyre, "version", None) or getattr(tir, "version", None)
        return f"{Path(str(source)).name}, Magic Formula {version}" if version else \
            Path(str(source)).name
    return {"fiala": "Fiala tyre", "linear": "linear tyre"}.get(tyre.name, tyre.name)


def write(tyre, out: str | Path, loads=None) -> list[Path]:
    """CSV and PNG files of the curves into folder ``out``; returns the paths written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if loads is None:
        f0 = getattr(tyre, "fnomin", 4000.0)
        loads = [0.5 * f0, f0, 1.5 * f0]
    c = curves(tyre, loads)
    written = []
    path = out / "tyre_curves.csv"
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        cols = ["alpha [rad]", "kappa [1]"]
        for i, fz in enumerate(loads):
            cols += [f"fy at {fz:.0f} N [N]", f"mz at {fz:.0f} N [N m]", f"fx at {fz:.0f} N [N]"]
        w.writerow(cols)
        for j in range(len(c["alpha"])):
            row = [c["alpha"][j], c["kappa"][j]]
            for i in range(len(loads)):
                row += [c[f"fy_{i}"][j], c[f"mz_{i}"][j], c[f"fx_{i}"][j]]
            w.writerow([f"{v:.6g}" for v in row])
    written.append(path)
    deg = np.degrees(c["alpha"])
    title = tyre_title(tyre)
    for key, xlab, ylab, x in (("fy", "slip angle [deg]", "Fy [N]", deg),
                               ("mz", "slip angle [deg]", "Mz [N m]", deg),
                               ("fx", "slip ratio [1]", "Fx [N]", c["kappa"])):
        fig, ax = plt.subplots(figsize=(6.4, 4), dpi=100, layout="constrained")
        for i, fz in enumerate(loads):
            ax.plot(x, c[f"{key}_{i}"], label=f"Fz {fz:.0f} N")
        ax.set_xlabel(xlab)
        ax.set_ylabel(ylab)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        ax.set_title(f"{title}: {ylab.split()[0]} (ISO-W signs)", fontsize=10)
        p = out / f"{key}.png"
        fig.savefig(p)
        plt.close(fig)
        written.append(p)
    fig, ax = plt.subplots(figsize=(7, 5), dpi=100, layout="constrained")
    for label, fx, fy in ellipse(tyre, loads[len(loads) // 2]):
        ax.plot(fy, fx, label=label, lw=1)
    ax.set_xlabel("Fy [N]")
    ax.set_ylabel("Fx [N]")
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False,
              title="sweep at fixed", title_fontsize=7)
    ax.set_title(f"{title}: combined slip at Fz {loads[len(loads) // 2]:.0f} N", fontsize=10)
    p = out / "friction_ellipse.png"
    fig.savefig(p)
    plt.close(fig)
    written.append(p)
    return written
