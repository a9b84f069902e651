"""Speed of the planar four-wheel model (vehicle.analytic.planar), as ratios to a baseline
measured in the same run.

Baseline: the bare ``mj_step`` of the sedan at a 1 ms step (the tyre callback removed and the
tyre forces frozen at their last values, so the car stays on its wheels) -- the floor of the
MuJoCo car. Each planar figure is the wall time of one RK4 step of one case (dt = 1 ms, a 10 s
one-sine lane change at 90 km/h, Fiala tyre) divided by that floor, and the real-time factor.

Paths measured:

* compiled, the shipped tyre's kernel inlined: 1 case and 20 cases at once (per case);
* the same source with a plain-NumPy tyre (``Tyre.forces`` called once per loop iteration
  for all wheels of all cases; the path a user's own tyre class takes): 1 and 20 cases;
* each option of the model alone (relaxation, roll degree of freedom, tyres in series) and
  the MuJoCo-matched configuration, compiled, 1 case.

Run: ``.venv/bin/python bench/bench_planar.py`` (``--quick`` for shorter runs).
"""
from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from vehicle.analytic.planar import PlanarModel, simulate_cases
from vehicle.drivers import cruise
from vehicle.params import load_preset
from vehicle.simulate import Simulation, make_car
from vehicle.tyres.base import Tyre


class NumpyTyre(Tyre):
    """The preset's tyre evaluated through the plain-Python interface: ``forces`` loops in
    NumPy over the shipped kernel's parameters (here simply the vectorised linear tyre)."""

    name = "numpy_linear"

    def __init__(self, inner):
        self.unloaded_radius = inner.unloaded_radius
        self.vertical_stiffness = inner.vertical_stiffness
        self.width = inner.width
        p = inner.params_for(1)
        self.cslip, self.calpha = float(p[2]), float(p[3])

    def forces(self, fz, kappa, alpha, gamma, vx, mu=1.0, side=1):
        fz, kappa, alpha = (np.asarray(v, dtype=float) for v in (fz, kappa, alpha))
        out = np.zeros(fz.shape + (4,))
        on = fz > 0
        out[..., 0] = np.where(on, self.cslip * kappa, 0.0)
        out[..., 1] = np.where(on, -self.calpha * alpha, 0.0)
        return out


def bare_step_s(n: int = 3000) -> float:
    """Seconds per bare mj_step of the sedan (forces frozen), median of three."""
    sim = Simulation(make_car("sedan"))
    m, d = sim.model, sim.data
    out = []
    for _ in range(3):
        sim.reset(speeds=20.0)
        sim.run(0.2, cruise(20.0))   # tyre forces of a cruise, then frozen
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, nstep=n)
        out.append((time.perf_counter() - t0) / n)
    return float(np.median(out))


def _lane_change(t):
    t = np.asarray(t, dtype=float)
    return np.where((t >= 0.5) & (t < 2.5), 0.03 * np.sin(np.pi * (t - 0.5)), 0.0)


def planar_step_s(model, t_end: float, n_cases: int = 1, repeats: int = 3, **kw) -> float:
    """Seconds per RK4 step and case (integrator only: the run's own wall time)."""
    simulate_cases(model, 0.02, 1e-3, steer=_lane_change, speed=25.0, n_cases=n_cases, **kw)
    out = []
    for _ in range(repeats):
        r = simulate_cases(model, t_end, 1e-3, steer=_lane_change, speed=25.0,
                           n_cases=n_cases, output_every=10, **kw)
        out.append(r.meta["wall_time_s"] / (n_cases * round(t_end / 1e-3)))
    return float(np.median(out))


def cases(quick: bool) -> list[tuple[str, object, int, float, dict]]:
    p = load_preset("sedan")
    fiala = PlanarModel(p)
    numpy_tyre = PlanarModel(p, NumpyTyre(fiala.tyre))
    t_c = 2.0 if quick else 10.0
    t_py = 0.5 if quick else 2.0
    rows = [("compiled Fiala, 1 case", fiala, 1, t_c, {}),
            ("compiled Fiala, 20 cases (per case)", fiala, 20, t_c, {}),
            ("NumPy tyre, 1 case", numpy_tyre, 1, t_py, {}),
            ("NumPy tyre, 20 cases (per case)", numpy_tyre, 20, t_py, {})]
    options = (("relaxation", {"relaxation": True}),
               ("roll dof", {"roll_dof": True}),
               ("roll dof, tyres in series",
                {"roll_dof": True, "roll_stiffness": "with_tyres", "unsprung_path": "body"}))
    for label, kw in options:
        rows.append((f"compiled Fiala + {label}, 1 case", PlanarModel(p, **kw), 1, t_c, {}))
    rows.append(("compiled Fiala, configuration 'dynamic'", PlanarModel.configured(p), 1,
                 t_c, {}))
    rows.append(("NumPy tyre, configuration 'dynamic'",
                 PlanarModel.configured(p, NumpyTyre(fiala.tyre)), 1, t_py, {}))
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter runs")
    args = ap.parse_args(argv)
    bare = bare_step_s(1000 if args.quick else 3000)
    dt = 1e-3
    print(f"baseline: bare mj_step of the sedan {bare * 1e6:.2f} us ({dt / bare:.0f} x real "
          "time at 1 ms)")
    print(f"{'planar model, dt = 1 ms':<52}{'us/step':>9}{'x bare':>9}{'x real time':>13}")
    for label, model, n, t_end, kw in cases(args.quick):
        s = planar_step_s(model, t_end, n, **kw)
        print(f"{label:<52}{s * 1e6:9.2f}{s / bare:9.2f}{dt / s:13.0f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
