"""The linear bicycle (single-track) model: closed forms, state matrix, frequency and time
response. The linear reference of the planar four-wheel model (vehicle.analytic.planar).

Frame and signs (vehicle.conventions, ISO 8855): body axes x forward, y left, z up; yaw rate
r positive turning left; road-wheel steer delta positive left; slip angle
alpha = atan(V_y / |V_x|) of the contact point, so an axle's lateral force is
Fy = -C alpha with C > 0. The total CG is a behind the front axle and b ahead of the rear
axle, L = a + b; at constant forward speed V, small angles:

    alpha_f = (vy + a r) / V - delta        alpha_r = (vy - b r) / V        (linearised)
    m (vy' + V r) = Fyf + Fyr               Iz r' = a Fyf - b Fyr
    Fyf = -Cf alpha_f                       Fyr = -Cr alpha_r

State x = [vy, r], input delta:  x' = A x + B delta with

    A = [[-(Cf + Cr) / (m V),        -(a Cf - b Cr) / (m V) - V],
         [-(a Cf - b Cr) / (Iz V),   -(a^2 Cf + b^2 Cr) / (Iz V)]]
    B = [Cf / m, a Cf / Iz]

Outputs: yaw rate r = [0, 1] x; lateral acceleration ay = vy' + V r = (Fyf + Fyr) / m
= [-(Cf + Cr)/(m V), -(a Cf - b Cr)/(m V)] x + (Cf / m) delta; side slip beta = vy / V.

Closed forms (docs/closed_forms.md): understeer gradient K = (m / L)(b / Cf - a / Cr)
[rad per m/s^2]; steady state delta = L / R + K ay; r / delta = V / (L + K V^2);
ay / delta = V^2 / (L + K V^2); beta / delta = (b - m a V^2 / (L Cr)) / (L + K V^2);
characteristic speed sqrt(L / K) (K > 0), critical speed sqrt(-L / K) (K < 0).
Yaw natural frequency and damping from the characteristic polynomial s^2 - tr(A) s + det(A):
    wn^2 = det A = Cf Cr L^2 / (m Iz V^2) (1 + K V^2 / L),
    2 zeta wn = -tr A = (Cf + Cr) / (m V) + (a^2 Cf + b^2 Cr) / (Iz V).
Above the critical speed det A < 0 (unstable): natural frequency and damping are ``nan``.

Inputs from a car (:meth:`BicycleModel.from_params`): total mass, total-CG a and b and the
axle cornering stiffnesses of the tyre model at the static loads, all from
vehicle.derived.derive; the yaw inertia of the whole car about the total CG from
:func:`total_yaw_inertia` (vehicle.derived has none: see there).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from vehicle.derived import Derived, derive
from vehicle.params import VehicleParams

def total_yaw_inertia(params: VehicleParams, derived: Derived | None = None) -> float:
    """Yaw inertia [kg m^2] of the whole car about the total-mass CG (vehicle.derived)."""
    d = derive(params) if derived is None else derived
    return float(d.total_yaw_inertia)


@dataclass(frozen=True)
class BicycleModel:
    """Linear bicycle model; frame, equations and closed forms in the module docstring.

    mass [kg], yaw_inertia [kg m^2] about the CG, a / b [m] CG to front / rear axle,
    cf / cr [N/rad] axle cornering stiffnesses (both wheels, positive).
    Speed arguments ``v`` [m/s] may be scalars or arrays (closed forms broadcast).
    """

    mass: float
    yaw_inertia: float
    a: float
    b: float
    cf: float
    cr: float
    tf: float = 0.0   # pneumatic trails [m]: each axle's force acts t behind the axle
    tr: float = 0.0

    @classmethod
    def from_params(cls, params: VehicleParams, tyre=None,
                    derived: Derived | None = None) -> "BicycleModel":
        """The car's bicycle: total mass and CG, static-load axle cornering stiffness of
        ``tyre`` (default the car's own) from vehicle.derived, total yaw inertia."""
        d = derive(params, tyre) if derived is None else derived
        return cls(mass=d.total_mass, yaw_inertia=total_yaw_inertia(params, d),
                   a=d.cg_to_front_axle, b=d.cg_to_rear_axle,
                   cf=d.cornering_stiffness_front, cr=d.cornering_stiffness_rear,
                   tf=d.pneumatic_trail_front, tr=d.pneumatic_trail_rear)

    # -- closed forms -----------------------------------------------------------------------
    @property
    def wheelbase(self) -> float:
        return self.a + self.b

    @property
    def _arms(self) -> tuple[float, float]:
        """Yaw moment arms of the axle forces: a - t_f and b + t_r."""
        return self.a - self.tf, self.b + self.tr

    @property
    def understeer_gradient(self) -> float:
        """K = (m / L*)((b + t_r) / Cf - (a - t_f) / Cr), L* = a - t_f + b + t_r
        [rad per m/s^2]; > 0 understeer. With zero trails, (m / L)(b / Cf - a / Cr)."""
        af, br = self._arms
        return self.mass / (af + br) * (br / self.cf - af / self.cr)

    @property
    def characteristic_speed(self) -> float:
        """sqrt(L / K) [m/s] for K > 0 (yaw gain peaks there); inf if neutral, nan if K < 0."""
        k = self.understeer_gradient
        return math.sqrt(self.wheelbase / k) if k > 0 else (math.inf if k == 0 else math.nan)

    @property
    def critical_speed(self) -> float:
        """sqrt(-L / K) [m/s] for K < 0 (unstable above); nan otherwise."""
        k = self.understeer_gradient
        return math.sqrt(-self.wheelbase / k) if k < 0 else math.nan

    def yaw_rate_gain(self, v):
        """Steady-state r / delta = V / (L + K V^2) [1/s]."""
        v = np.asarray(v, dtype=float)
        return v / (self.wheelbase + self.understeer_gradient * v * v)

    def lateral_acceleration_gain(self, v):
        """Steady-state ay / delta = V^2 / (L + K V^2) [m/s^2 per rad]."""
        v = np.asarray(v, dtype=float)
        return v * v / (self.wheelbase + self.understeer_gradient * v * v)

    def curvature_gain(self, v):
        """Steady-state (1 / R) / delta = 1 / (L + K V^2) [1/m per rad]."""
        v = np.asarray(v, dtype=float)
        return 1.0 / (self.wheelbase + self.understeer_gradient * v * v)

    def side_slip_gain(self, v):
        """Steady-state beta / delta = (b - m (a - t_f) V^2 / (L* Cr)) / (L + K V^2) [1]."""
        v = np.asarray(v, dtype=float)
        af, br = self._arms
        return (self.b - self.mass * af * v * v / ((af + br) * self.cr)) * self.curvature_gain(v)

    def steady_state(self, v) -> dict:
        """All steady-state gains per rad of road-wheel steer at speed ``v``."""
        return {"yaw_rate": self.yaw_rate_gain(v), "ay": self.lateral_acceleration_gain(v),
                "curvature": self.curvature_gain(v), "side_slip": self.side_slip_gain(v)}

    # -- state space ------------------------------------------------------------------------
    def state_matrix(self, v: float) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) of x' = A x + B delta, x = [vy, r] (module docstring), at speed ``v``."""
        m, iz, a, b, cf, cr = self.mass, self.yaw_inertia, self.a, self.b, self.cf, self.cr
        af, br = self._arms  # yaw moment arms (trails); slip kinematics use a and b
        v = float(v)
        A = np.array([[-(cf + cr) / (m * v), -(a * cf - b * cr) / (m * v) - v],
                      [-(af * cf - br * cr) / (iz * v), -(af * a * cf + br * b * cr) / (iz * v)]])
        B = np.array([cf / m, af * cf / iz])
        return A, B

    def output_matrices(self, v: float) -> dict[str, tuple[np.ndarray, float]]:
        """(C, D) per output: ``yaw_rate``, ``ay``, ``side_slip``, ``vy``: y = C x + D delta."""
        m, a, b, cf, cr = self.mass, self.a, self.b, self.cf, self.cr
        v = float(v)
        return {
            "vy": (np.array([1.0, 0.0]), 0.0),
            "yaw_rate": (np.array([0.0, 1.0]), 0.0),
            "ay": (np.array([-(cf + cr) / (m * v), -(a * cf - b * cr) / (m * v)]), cf / m),
            "side_slip": (np.array([1.0 / v, 0.0]), 0.0),
        }

    def eigenvalues(self, v: float) -> np.ndarray:
        """Roots of s^2 - tr(A) s + det(A) (complex, ascending imaginary part)."""
        A, _ = self.state_matrix(v)
        tr, det = A[0, 0] + A[1, 1], A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
        disc = complex(tr * tr / 4 - det)
        root = np.sqrt(disc)
        return np.array([tr / 2 - root, tr / 2 + root])

    def natural_frequency(self, v: float) -> float:
        """Undamped yaw natural frequency sqrt(det A) [rad/s]; nan when unstable."""
        A, _ = self.state_matrix(v)
        det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
        return math.sqrt(det) if det > 0 else math.nan

    def damping_ratio(self, v: float) -> float:
        """-tr(A) / (2 sqrt(det A)) [1]; nan when unstable."""
        A, _ = self.state_matrix(v)
        wn = self.natural_frequency(v)
        return -(A[0, 0] + A[1, 1]) / (2 * wn) if wn == wn else math.nan

    def frequency_response(self, v: float, omega) -> dict[str, np.ndarray]:
        """H(j omega) = C (j omega I - A)^-1 B + D of each output per rad of steer.

        ``omega`` [rad/s] scalar or array; returns complex arrays ``yaw_rate`` [1/s],
        ``ay`` [m/s^2 per rad], ``side_slip``, ``vy`` (at omega = 0: the steady gains).
        """
        A, B = self.state_matrix(v)
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        s = 1j * w
        # (sI - A)^-1 B for a 2x2 A, explicitly (vectorised over omega)
        det = (s - A[0, 0]) * (s - A[1, 1]) - A[0, 1] * A[1, 0]
        x0 = ((s - A[1, 1]) * B[0] + A[0, 1] * B[1]) / det
        x1 = (A[1, 0] * B[0] + (s - A[0, 0]) * B[1]) / det
        out = {}
        for name, (C, D) in self.output_matrices(v).items():
            out[name] = C[0] * x0 + C[1] * x1 + D
        return out

    def time_response(self, v: float, t, steer, x0=(0.0, 0.0)) -> dict[str, np.ndarray]:
        """Response to road-wheel steer samples ``steer`` [rad] at uniform times ``t`` [s].

        Exact discretisation of the state equation for a piecewise-linear input (first-order
        hold): with M = [[A, B, 0], [0, 0, 1], [0, 0, 0]] and expm(M dt) = [[Phi, G0, G1], ...],
        x[k+1] = Phi x[k] + G0 u[k] + G1 (u[k+1] - u[k]) / dt. Returns channels ``time``,
        ``vy``, ``yaw_rate``, ``ay``, ``side_slip``, ``steer`` (names of vehicle.results).
        """
        t = np.asarray(t, dtype=float)
        u = np.broadcast_to(np.asarray(steer, dtype=float), t.shape).astype(float)
        if t.ndim != 1 or t.size < 2:
            raise ValueError("time_response: t must be a 1-D array of at least two samples")
        dt = float(t[1] - t[0])
        if not np.allclose(np.diff(t), dt, rtol=1e-9, atol=1e-12):
            raise ValueError("time_response: t must be uniformly spaced")
        A, B = self.state_matrix(v)
        M = np.zeros((4, 4))
        M[:2, :2] = A
        M[:2, 2] = B
        M[2, 3] = 1.0
        E = scipy.linalg.expm(M * dt)
        phi, g0, g1 = E[:2, :2], E[:2, 2], E[:2, 3]
        x = np.empty((t.size, 2))
        x[0] = x0
        for k in range(t.size - 1):
            x[k + 1] = phi @ x[k] + g0 * u[k] + g1 * (u[k + 1] - u[k]) / dt
        out = {"time": t, "steer": u}
        for name, (C, D) in self.output_matrices(v).items():
            out[name] = x @ C + D * u
        return out


__all__ = ["BicycleModel", "total_yaw_inertia"]
