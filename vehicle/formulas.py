"""The formulas every model of the car shares: one home, so the MuJoCo car, its contact kernel
and the analytic models (planar, ride) compute them alike.

Signs and frames: vehicle.conventions (ISO 8855; steer positive left; side +1 left, -1 right).
g is vehicle.conventions.GRAVITY. Each function is plain ``math`` compiled by vehicle._jit, so
the kernels call it as they would their own code.
"""
from __future__ import annotations

import math

from vehicle._jit import jit


@jit
def effective_rolling_radius(r0, deflection):
    """R_e = R0 - delta / 3 [m]: the rolling radius of a tyre of unloaded radius ``r0`` [m] at
    radial ``deflection`` [m] (the contact patch's slip velocity V_sx = V_x - Omega R_e;
    Pacejka, Tire and Vehicle Dynamics, sec. 7.2, the effective radius of a radial tyre, close
    to R0 - delta/3 in the usual range). A tyre off the road (deflection <= 0) rolls on R0."""
    return r0 - deflection / 3.0 if deflection > 0.0 else r0


@jit
def road_wheel_angle(steer, wheelbase, half_track, side, ackermann):
    """One front wheel's road-wheel angle [rad] from the bicycle-equivalent ``steer`` [rad].

    The ideal (Ackermann) angle of the wheel on ``side`` (+1 left, -1 right) at ``half_track``
    [m] from the centre line, ``wheelbase`` [m] ahead of the rear axle, for a turn centre on
    the rear axle line: atan(L tan(delta) / (L - side t/2 tan(delta))), the inner wheel (left
    in a left turn) steering more. ``ackermann`` blends: 0 parallel steer (both wheels at
    ``steer``), 1 full Ackermann."""
    ts = math.tan(steer)
    ideal = math.atan(wheelbase * ts / (wheelbase - side * half_track * ts))
    return steer + ackermann * (ideal - steer)


def drive_split(layout: str, front_torque_fraction: float) -> tuple[float, float]:
    """Share of the drive torque on the (front, rear) axle: ``layout`` 'rwd', 'fwd' or 'awd'
    (then ``front_torque_fraction`` on the front)."""
    if layout == "rwd":
        return 0.0, 1.0
    if layout == "fwd":
        return 1.0, 0.0
    return front_torque_fraction, 1.0 - front_torque_fraction
