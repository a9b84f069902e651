"""Single-car stepping and building cost, each figure a ratio to the reference floor car
(bench/floor.py: the bare mechanism's mj_step) measured in the same run.

Per 1 ms step of the sedan with the Fiala tyre at 20 m/s:

* bare: the car's own model and state, the tyre callback removed and its forces frozen at
  their last values (the car stays on its wheels, the constraint set is the same);
* kernel: ``mj_step`` with the compiled tyre callback installed;
* run loop: ``Simulation.run`` (callback, cruise driver and recording at 200 Hz);
* python tyre: ``mj_step`` with a plain-NumPy tyre (the path a user's own class takes).

Building: ``make_car`` plus ``Simulation`` for one car, in a process that has built one
before (compiled kernels loaded), with new parameters each time (a sweep's case: nothing
cached per parameter set can help) and with the same parameters again.

Ratios are medians over interleaved rounds of figure / floor measured in the same round.
"""
from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from floor import Rounds, floor_step_seconds, header
from vehicle import callbacks
from vehicle.drivers import cruise
from vehicle.simulate import Simulation, make_car
from vehicle.tyres.base import Tyre

SPEED = 20.0


class NumpyFiala(Tyre):
    """The shipped Fiala evaluated through the plain-Python interface (vectorised NumPy)."""

    def __init__(self, inner):
        self.inner = inner
        for k in ("unloaded_radius", "vertical_stiffness", "vertical_damping", "width"):
            setattr(self, k, getattr(inner, k))

    def forces(self, fz, kappa, alpha, gamma, vx, mu=1.0, side=1):
        fz, kappa, alpha, vx = (np.asarray(v, dtype=float) for v in (fz, kappa, alpha, vx))
        p = self.inner.params_for(1)
        cs, ca, umin, umax = p[2], p[3], p[4], p[5]
        ta = np.tan(alpha)
        ssa = np.minimum(1.0, np.hypot(kappa, ta))
        fmax = mu * (umax - (umax - umin) * ssa) * fz
        ak = np.abs(kappa)
        fx = np.where(2 * cs * ak < fmax, cs * kappa,
                      np.sign(kappa) * (fmax - fmax ** 2 / (4 * np.maximum(ak, 1e-12) * cs)))
        h = 1 - ca * np.abs(ta) / (3 * np.maximum(fmax, 1e-9))
        fy = np.where(h > 0, -fmax * (1 - h ** 3) * np.sign(alpha), -fmax * np.sign(alpha))
        mz = np.where(h > 0, fmax * p[1] * (1 - h) * h ** 3 * np.sign(alpha), 0.0)
        my = -p[6] * fz * p[0] * np.clip(vx / 0.1, -1, 1)
        return np.column_stack([fx, fy, mz, my])

    def relaxation_lengths(self, fz, side=1):
        return self.inner.relaxation_lengths(fz, side)

    def peak_friction(self, fz, side=1):
        return self.inner.peak_friction(fz, side)

    def slip_stiffness(self, fz, side=1):
        return self.inner.slip_stiffness(fz, side)

    def cornering_stiffness(self, fz, side=1):
        return self.inner.cornering_stiffness(fz, side)


def _per_step(m, d, n):
    t0 = time.perf_counter()
    mujoco.mj_step(m, d, nstep=n)
    return (time.perf_counter() - t0) / n


def _build(k: int | None) -> float:
    """Seconds to build one car; ``k``: a new anti-roll-bar rate (new parameters)."""
    t0 = time.perf_counter()
    ov = None if k is None else {"suspension.front.anti_roll_bar_rate": 15000.0 + k}
    Simulation(make_car("sedan", ov))
    return time.perf_counter() - t0


def measure(n: int, rounds: int) -> Rounds:
    sim = Simulation(make_car("sedan"))
    m, d = sim.model, sim.data
    car = make_car("sedan")
    py = Simulation(make_car("sedan", tyre=NumpyFiala(car.tyre)))
    _build(None)
    r = Rounds(rounds)
    for k in r:
        r.add("floor", floor_step_seconds(n))
        sim.reset(speeds=SPEED)
        with callbacks.installed(d, sim.pipeline):
            mujoco.mj_step(m, d, nstep=200)
            r.add("kernel", _per_step(m, d, n))
        r.add("bare", _per_step(m, d, min(n, 3000)))   # forces frozen, callback gone
        sim.reset(speeds=SPEED)
        t0 = time.perf_counter()
        sim.run(n * m.opt.timestep, cruise(SPEED), output_dt=0.005)
        r.add("run", (time.perf_counter() - t0) / n)
        py.reset(speeds=SPEED)
        with callbacks.installed(py.data, py.pipeline):
            r.add("python", _per_step(py.model, py.data, max(200, n // 20)))
        r.add("build_new", _build(k + 1))
        r.add("build_same", _build(None))
        r.add("floor", floor_step_seconds(n))
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=10000)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    r = measure(args.steps, args.rounds)
    dt = 0.001
    print(header(r))
    print(f"{'per 1 ms step':<36}{'us/step':>9}{'x floor':>9}{'x real time':>13}")
    for key, label in (("floor", "floor car mj_step"),
                       ("bare", "sedan bare mj_step (forces frozen)"),
                       ("kernel", "mj_step + compiled Fiala callback"),
                       ("run", "Simulation.run (200 Hz recording)"),
                       ("python", "mj_step + NumPy tyre callback")):
        s = r.seconds(key)
        print(f"{label:<36}{s * 1e6:9.2f}{r.ratio(key):9.2f}{dt / s:13.0f}")
    print(f"{'building one car':<36}{'ms':>9}{'floor steps':>13}")
    for key, label in (("build_new", "make_car + Simulation, new params"),
                       ("build_same", "make_car + Simulation, same params")):
        print(f"{label:<36}{r.seconds(key) * 1e3:9.1f}{r.ratio(key):13.0f}")


if __name__ == "__main__":
    main()
