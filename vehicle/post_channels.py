"""Channels computed after a run from what the run recorded (no work in the step loop).

Every function here takes arrays over the run's output samples (shape ``(n,)`` or ``(n, 4)``
with the corners in vehicle.conventions.CORNERS order) and returns channel arrays; the run
records the MuJoCo state (qpos, qvel) and the tyre kernel's per-wheel output columns
(vehicle.contact.OUT_COLUMNS), and these are functions of them. Channel definitions, signs
and units: vehicle.results.

* ``spring_force_c``, ``damper_force_c``, ``bar_force_c`` [N], per corner: the suspension's
  forces at the wheel (wheel-equivalent, along the wheel's travel), positive pushing the body
  up and the wheel down (a spring in compression). The spring's is the corner's sprung load
  at design plus the wheel rate times the travel (``spring_rate``, the equivalent corner's
  slide spring exactly: MuJoCo's joint spring about its preloaded reference), the damper's
  the wheel damping times the travel rate; both exclude the bump stops. The anti-roll bar's
  is ``k_bar (s_side - s_other)`` (``anti_roll_bar_rate``: MuJoCo's bar tendon, whose length
  is the travel difference), equal and opposite on the two wheels of an axle, zero whenever
  they travel alike. For a linkage corner (vehicle.linkage) the spring and damper forces are
  to first order in travel (the wheel rate and damping at the design position; the coil's
  motion ratio changes with travel and the bushings' give is not included); the bar's is
  exact there too.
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
    """Per corner (CORNERS order), the suspension's wheel-equivalent constants: ``load`` the
    sprung corner load at design [N], ``spring`` the wheel rate [N/m], ``damping`` the wheel
    damping [N s/m], ``bar`` the anti-roll bar's rate [N/m] (its axle's)."""

    load: np.ndarray
    spring: np.ndarray
    damping: np.ndarray
    bar: np.ndarray


def corner_rates(params, tyre) -> CornerRates:
    """The :class:`CornerRates` of a car (vehicle file values and vehicle.derived's loads)."""
    from vehicle.derived import derive

    d = derive(params, tyre)
    axles = [params.axles[a] for a in CORNER_AXLE]
    loads = [(d.front, d.rear)[a].sprung_corner_load for a in CORNER_AXLE]
    return CornerRates(load=np.array(loads, float),
                       spring=np.array([ax.spring_rate for ax in axles], float),
                       damping=np.array([ax.damping for ax in axles], float),
                       bar=np.array([ax.anti_roll_bar_rate for ax in axles], float))


def suspension_forces(rates: CornerRates, travel: np.ndarray, travel_rate: np.ndarray
                      ) -> dict[str, np.ndarray]:
    """``spring_force_c``, ``damper_force_c``, ``bar_force_c`` [N] from the travel [m] and
    travel rate [m/s], each of shape (n, 4)."""
    s = np.asarray(travel, float)
    v = np.asarray(travel_rate, float)
    spring = rates.load + rates.spring * s
    damper = rates.damping * v
    # the other wheel of the same axle: fl <-> fr, rl <-> rr
    other = [CORNERS.index(c) for c in ("fr", "fl", "rr", "rl")]
    bar = rates.bar * (s - s[:, other])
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
