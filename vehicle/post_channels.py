"""Channels computed after a run from what the run recorded (no work in the step loop).

Every function here takes arrays over the run's output samples (shape ``(n,)`` or ``(n, 4)``
with the corners in vehicle.conventions.CORNERS order) and returns channel arrays; the run
records the MuJoCo state (qpos, qvel) and the tyre kernel's per-wheel output columns
(vehicle.contact.OUT_COLUMNS), and these are functions of them. Channel definitions, signs
and units: vehicle.results.

* ``spring_force_c``, ``damper_force_c``, ``bar_force_c`` [N], per corner: the suspension's
  forces at the wheel (wheel-equivalent, along the wheel's travel: the force at the tyre that
  balances them by virtual work), positive pushing the body up and the wheel down (a spring
  in compression); both exclude the bump stops. The equivalent corner's, exactly: the
  spring's is the corner's sprung load at design plus ``spring_rate`` times the travel
  (MuJoCo's joint spring about its preloaded reference), the damper's ``damping`` times the
  travel rate. A linkage corner's (vehicle.linkage) from its coil-over through the motion
  ratio MR(s) of the installed K&C set-up, to second order in travel (the bushings' give is
  not included): at design the spring's is the pad load the coil was preloaded for (the
  corner load less the linkage's own weight at the pad). The anti-roll bar's is
  ``k_bar (s_side - s_other)`` (``anti_roll_bar_rate``: MuJoCo's bar tendon, whose length is
  the travel difference, on either corner type), equal and opposite on the two wheels of an
  axle, zero whenever they travel alike.
* ``camber_c`` [rad], per wheel: the ISO 8855 camber angle relative to the car body, positive
  with the wheel's top leaning outboard (away from the car's centre line), as a K&C rig
  measures it. It is recovered exactly from the recorded inclination ``gamma_c`` (to the
  road normal ``n``, ISO-W: positive top towards -y_W, i.e. rightwards for a wheel heading
  forward), the wheel's steer ``steer_c`` in the body and the body's attitude: the spin axis
  in the body frame is ``a_b = (-sin psi cos e, cos psi cos e, sin e)``, and ``R a_b . n =
  sin gamma`` fixes its elevation ``e``; the camber is ``-side e`` (side +1 left). The
  equivalent corner's wheel stays upright in the body (camber 0 for any roll); a linkage
  corner's follows its camber curve (vehicle.linkage.kc).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vehicle.conventions import CORNER_AXLE, CORNER_SIDE, CORNERS


@dataclass(frozen=True)
class CornerRates:
    """Per corner (CORNERS order), the coil-over and its installation at the design
    position: ``coil_force`` the spring's force at design [N] (compression positive),
    ``coil_rate`` [N/m], ``coil_damping`` [N s/m], ``motion_ratio`` MR = -dL/ds (L the coil's
    length, s the wheel travel) and ``motion_ratio_slope`` dMR/ds [1/m]; ``bar`` the
    anti-roll bar's rate [N/m] (its axle's). The equivalent corner's spring is at the wheel:
    MR = 1, no slope, the coil's force its sprung corner load."""

    coil_force: np.ndarray
    coil_rate: np.ndarray
    coil_damping: np.ndarray
    motion_ratio: np.ndarray
    motion_ratio_slope: np.ndarray
    bar: np.ndarray


def corner_rates(params, tyre) -> CornerRates:
    """The :class:`CornerRates` of a car: the vehicle file's rates and vehicle.derived's
    sprung loads for an equivalent axle, the installed coil-over of the K&C set-up
    (vehicle.linkage.car.axle_setup, cached: the one the car was built with) for a linkage
    axle."""
    from vehicle import names
    from vehicle.derived import derive

    d = derive(params, tyre)
    rows = []
    for a in CORNER_AXLE:
        ax = params.axles[a]
        if ax.type in names.LINKAGE_TYPES:
            from vehicle.linkage.car import axle_setup

            setup = axle_setup(params, tyre, a)
            rows.append((setup.spring_force, setup.spring.coil_rate, setup.spring.damping,
                         setup.motion_ratio, setup.motion_ratio_slope, ax.anti_roll_bar_rate))
        else:
            rows.append(((d.front, d.rear)[a].sprung_corner_load, ax.spring_rate, ax.damping,
                         1.0, 0.0, ax.anti_roll_bar_rate))
    cols = np.array(rows, float).T
    return CornerRates(*cols)


def suspension_forces(rates: CornerRates, travel: np.ndarray, travel_rate: np.ndarray
                      ) -> dict[str, np.ndarray]:
    """``spring_force_c``, ``damper_force_c``, ``bar_force_c`` [N] from the travel [m] and
    travel rate [m/s], each of shape (n, 4) (module docstring). The coil's length change is
    -(MR s + MR' s^2 / 2), its force at the wheel the coil force times MR(s) = MR + MR' s
    (virtual work), the damper's c MR(s)^2 ds/dt: exact for the equivalent corner (MR = 1),
    to second order in travel for a linkage corner."""
    s = np.asarray(travel, float)
    v = np.asarray(travel_rate, float)
    r = rates
    mr = r.motion_ratio + r.motion_ratio_slope * s
    coil = r.coil_force + r.coil_rate * (r.motion_ratio * s + 0.5 * r.motion_ratio_slope * s * s)
    spring = coil * mr
    damper = r.coil_damping * mr * mr * v
    # the other wheel of the same axle: fl <-> fr, rl <-> rr
    other = [CORNERS.index(c) for c in ("fr", "fl", "rr", "rl")]
    bar = r.bar * (s - s[:, other])
    out = {}
    for i, c in enumerate(CORNERS):
        out[f"spring_force_{c}"] = spring[:, i]
        out[f"damper_force_{c}"] = damper[:, i]
        out[f"bar_force_{c}"] = bar[:, i]
    return out


def camber(rot: np.ndarray, normal: np.ndarray, gamma: np.ndarray, steer: np.ndarray
           ) -> dict[str, np.ndarray]:
    """``camber_c`` [rad] from the body's rotation matrices ``rot`` (n, 3, 3) (body to
    earth), the road normals ``normal`` (n, 4, 3), the inclinations ``gamma`` (n, 4) and the
    wheels' steer angles in the body ``steer`` (n, 4) (module docstring)."""
    out = {}
    for i, c in enumerate(CORNERS):
        n_b = np.einsum("nji,nj->ni", rot, normal[:, i])   # the normal in the body frame
        h = np.stack([-np.sin(steer[:, i]), np.cos(steer[:, i])], -1)
        a_coef = np.einsum("ni,ni->n", h, n_b[:, :2])      # A cos e + B sin e = sin gamma
        b_coef = n_b[:, 2]
        r = np.hypot(a_coef, b_coef)
        elev = np.arcsin(np.clip(np.sin(gamma[:, i]) / r, -1.0, 1.0)) - np.arctan2(a_coef,
                                                                                 b_coef)
        out[f"camber_{c}"] = -CORNER_SIDE[i] * elev
    return out
