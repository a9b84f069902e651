"""Your own tyre in plain Python: a load-proportional tyre that saturates at the friction
limit, run in the MuJoCo car and checked against the linear bicycle model's closed form.

    .venv/bin/python examples/custom_tyre.py [--speed 20] [--steer 0.01]

A tyre model only describes its steady-state force curves: ``forces(fz, kappa, alpha, gamma,
vx, mu, side)`` over all wheels at once (NumPy arrays of shape (n,)), returning (n, 4)
columns fx, fy, mz, my in ISO-W (vehicle/tyres/base.py; signs: vehicle/conventions.py,
Fy = -C alpha for small alpha). The contact pipeline does the rest for every tyre: the
vertical load from the radial deflection, the slips, their relaxation, the friction bound.
The guide: docs/tyres.md.
"""
from __future__ import annotations

import argparse

import numpy as np

from vehicle import tyres
from vehicle.analytic.bicycle import BicycleModel
from vehicle.drivers import Driver, SpeedPI, Constant, Steering, Step
from vehicle.params import load_preset
from vehicle.simulate import make_car, simulate
from vehicle.tyres.base import Tyre


class TanhTyre(Tyre):
    """Fx = mu Fz tanh(cx kappa), Fy = -mu Fz tanh(cy alpha): the slip stiffnesses are
    ``cx Fz`` and ``cy Fz`` (proportional to the load, so lateral load transfer leaves an
    axle's cornering stiffness unchanged), the forces saturate at mu Fz. No aligning moment,
    no rolling resistance. ``cx``, ``cy`` per unit slip (load-normalised stiffnesses)."""

    name = "tanh_tyre"

    def __init__(self, cx: float, cy: float, unloaded_radius: float, vertical_stiffness: float,
                 vertical_damping: float, width: float, mu: float = 1.0):
        self.cx, self.cy, self.mu = cx, cy, mu
        self.unloaded_radius, self.vertical_stiffness = unloaded_radius, vertical_stiffness
        self.vertical_damping, self.width = vertical_damping, width

    def forces(self, fz, kappa, alpha, gamma, vx, mu=1.0, side=1):
        fz, kappa, alpha = (np.asarray(v, dtype=float) for v in (fz, kappa, alpha))
        peak = self.mu * np.asarray(mu, dtype=float) * np.maximum(fz, 0.0)
        out = np.zeros(np.broadcast(fz, kappa, alpha).shape + (4,))
        out[..., 0] = peak * np.tanh(self.cx * kappa)
        out[..., 1] = -peak * np.tanh(self.cy * alpha)
        return out


def tanh_tyre_for(params) -> TanhTyre:
    """The sedan's own Fiala tyre turned into a TanhTyre with the same stiffnesses at the
    static load of a front wheel (the factory ``tyres.register`` takes)."""
    from vehicle.derived import derive

    f = params.raw["tyre"]["fiala"]
    # the static load of a front wheel (the masses'; asked of the car with its Fiala tyre, as
    # derive(params) would build this very factory's tyre when tyre.model names it)
    fz0 = derive(params, tyres.FialaTyre(**f)).front.static_corner_load
    return TanhTyre(cx=f["cslip"] / fz0, cy=f["calpha"] / fz0, unloaded_radius=f["unloaded_radius"],
                    vertical_stiffness=f["vertical_stiffness"],
                    vertical_damping=f["vertical_damping"], width=f["width"], mu=f["umax"])


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--speed", type=float, default=20.0, help="m/s (default 20)")
    ap.add_argument("--steer", type=float, default=0.01,
                    help="road-wheel step steer, rad (default 0.01: about 1.4 m/s^2)")
    args = ap.parse_args(argv)

    params = load_preset("sedan")
    tyre = tanh_tyre_for(params)
    v, delta = args.speed, args.steer
    driver = Driver(Steering(Step(delta, t0=0.5)), SpeedPI(Constant(v)))
    # 1. pass the tyre object straight to the car
    r = simulate(make_car(params, tyre=tyre), driver=driver, speed=v, duration=4.0)
    late = r["time"] > 3.5
    gain = float(np.mean(r["yaw_rate"][late]) / np.mean(r["steer"][late]))
    # the closed form with the same tyre's cornering stiffness at the static loads
    bike = BicycleModel.from_params(params, tyre)
    closed = float(bike.yaw_rate_gain(v))
    # 2. or register it: then `tyre.model = "tanh_tyre"` is valid in any vehicle file
    tyres.register("tanh_tyre", tanh_tyre_for)
    r2 = simulate("sedan", overrides={"tyre.model": "tanh_tyre"}, driver=driver, speed=v,
                  duration=4.0)
    gain2 = float(np.mean(r2["yaw_rate"][late]) / np.mean(r2["steer"][late]))
    print(f"{tyre.name} at {v:g} m/s, step steer {delta:g} rad: steady yaw-rate gain "
          f"{gain:.4f} 1/s (registered by name: {gain2:.4f}); linear bicycle model "
          f"V / (L + K V^2) = {closed:.4f} 1/s ({100 * (gain / closed - 1):+.2f} %); "
          f"peak ay {np.max(np.abs(r['ay'])):.2f} m/s^2")
    return {"gain": gain, "gain_registered": gain2, "closed_form": closed,
            "understeer_gradient": bike.understeer_gradient,
            "peak_ay": float(np.max(np.abs(r["ay"])))}


if __name__ == "__main__":
    main()
