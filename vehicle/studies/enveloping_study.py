"""The enveloping study (``vehicle enveloping``): the sedan at 20 km/h over a 50 mm rubber hump
and a 50 mm step with 1 to 41 contact points: the front-left load against the front axle's
position (PNG per obstacle) and the peak, static load and steepest rate per point count
(CSV). The contact models and their validity: vehicle.enveloping.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from vehicle.conventions import mps
from vehicle.drivers import cruise
from vehicle.road import Feature, Road
from vehicle.simulate import Simulation, make_car

OBSTACLES = {
    "rubber_hump": Feature("round_top", 8.0, 0.3, 0.05),
    "step": Feature("step", 8.0, 1.0, 0.05, ramp_length=0.002),
}


def run(feature: Feature, points: int, speed: float = mps(20.0), duration: float = 2.5,
        vehicle: str = "sedan"):
    """The car over ``feature`` with ``points`` contact points; returns the Result."""
    sim = Simulation(make_car(vehicle, overrides={"tyre.contact_points": points}),
                     Road(features=(feature,)))
    sim.reset(speeds=speed)
    return sim.run(duration, cruise(speed), output_dt=0.001)


def convergence(feature: Feature, counts=(1, 5, 11, 21, 41), speed: float = mps(20.0)) -> dict:
    """Peak front-left load, its steepest rate and the time history per number of points."""
    out = {}
    for n in counts:
        r = run(feature, n, speed)
        fz = r["fz_fl"]
        out[n] = {"peak_fz_N": float(fz.max()), "static_fz_N": float(fz[:200].mean()),
                  "max_rate_N_per_s": float(np.max(np.abs(np.diff(fz))) / 0.001),
                  "time": r["time"], "fz": fz, "x_front": r["x"] + r.meta["vehicle"]["mass"][
                      "cg_to_front_axle"]}
    return out


def report(out_dir: str | Path, counts=(1, 5, 11, 21, 41)) -> list[Path]:
    """Plots (load against front-axle position per obstacle, all point counts) and a CSV."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    rows = ["obstacle,points,peak_fz_N,static_fz_N,max_rate_N_per_s"]
    for name, feat in OBSTACLES.items():
        res = convergence(feat, counts)
        fig, ax = plt.subplots(figsize=(7, 4), dpi=100)
        for n, d in res.items():
            sel = (d["x_front"] > feat.x_start - 0.6) & (d["x_front"] < feat.x_start + 1.2)
            ax.plot(d["x_front"][sel] - feat.x_start, d["fz"][sel] / 1000,
                    label="single point" if n == 1 else f"{n} points", lw=1.4 if n == 1 else 1)
            rows.append(f"{name},{n},{d['peak_fz_N']:.1f},{d['static_fz_N']:.1f},"
                        f"{d['max_rate_N_per_s']:.0f}")
        ax.set_xlabel("front axle position from the obstacle's start [m]")
        ax.set_ylabel("front-left tyre load Fz [kN]")
        ax.set_title(f"{name}: 50 mm, sedan at 20 km/h")
        ax.grid(True, alpha=0.3)
        ax.legend()
        fig.tight_layout()
        p = out / f"enveloping_{name}.png"
        fig.savefig(p)
        plt.close(fig)
        written.append(p)
    p = out / "enveloping.csv"
    p.write_text("\n".join(rows) + "\n")
    written.append(p)
    return written


__all__ = ["OBSTACLES", "run", "convergence", "report"]
