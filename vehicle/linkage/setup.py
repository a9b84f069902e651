"""The car's set-up of a linkage axle, computed from the linkage itself (vehicle.linkage.corner):
the wheel, the coil-over, the travel joint's rate, the steer ratio and the steering map.

Nothing here builds a K&C rig: the rig (vehicle.linkage.rig, vehicle.linkage.kc) measures
the car that this set-up makes, and its design figures agree with these numbers
(tests/test_linkage_setup.py).

Formulas (travel s [m], > 0 bump; central differences of step :data:`FD_STEP` on the exact
closures of one corner, the right corner the mirror image):

* motion ratio MR = -dL_spring/ds at design, and its slope dMR/ds [1/m];
* coil-over (:func:`spring_setup`): the spring force F_s = W / MR carries the pad load W
  (virtual work), and the wheel rate of a preloaded linkage is k MR^2 + F_s dMR/ds, so
  k_coil = (k_wheel - F_s dMR/ds) / MR^2, free length = design length + F_s / k_coil, and
  the damper c = c_wheel / MR^2 (coil-over: same motion ratio);
* linkage weight at the pad: the upward force at the wheel centre that holds the corner's
  own weight with no spring (:meth:`Corner.pad_load`);
* ``travel_joint_rate`` d(joint)/ds; ``steer_per_tie_rod`` d(steer)/d(dl) [rad/m] at design;
* steering map (:func:`steer_map`): per side, the least-squares polynomial dl(delta) of
  order :data:`STEER_MAP_ORDER` through the exact closures of road-wheel angle against
  tie-rod length over +-max angle, at design wheel-centre height.
"""
from __future__ import annotations

import warnings

import numpy as np

from vehicle.derived import UPRIGHT_MASS_FRACTION, derive
from vehicle.linkage.build import SpringSetup, WheelSetup
from vehicle.linkage.corner import Corner
from vehicle.linkage.hardpoints import Hardpoints

FD_STEP = 1e-3          # m of travel (or of tie-rod length) for central differences
STEER_FIT_POINTS = 41
STEER_MAP_ORDER = 5     # the kernel's polynomial (vehicle.contact, WP_STEER_C1..C5)


def axle_index(hp: Hardpoints) -> int:
    """0 for a front-axle hardpoint file, 1 for a rear one (vehicle.params axles order)."""
    return 0 if hp.axle == "front" else 1


def wheel_setup(params, tyre, axle: int = 0) -> WheelSetup:
    """The wheel on a linkage upright: the equivalent car's wheel mass (the unsprung mass
    less the upright share, vehicle.derived) and spin inertia, the tyre's size (every
    vehicle.tyres.base.Tyre has a width)."""
    ax = params.axles[axle]
    return WheelSetup(mass=(1 - UPRIGHT_MASS_FRACTION) * ax.unsprung_mass,
                      spin_inertia=ax.wheel_spin_inertia, radius=tyre.unloaded_radius,
                      width=tyre.width)


def check_match(hp: Hardpoints, params, tyre, tol: float = 2e-3) -> None:
    """Warn when the hardpoints were laid out for another track or ride height."""
    i = axle_index(hp)
    track = 2 * hp.wheel_centre[1]
    d = derive(params, tyre)
    z = (d.front, d.rear)[i].wheel_centre_height
    ax = params.axles[i]
    if abs(track - ax.track) > tol or abs(hp.loaded_radius - z) > tol:
        warnings.warn(f"{hp.name}: hardpoints laid out for track {track:.4f} m and wheel "
                      f"centre {hp.loaded_radius:.4f} m; {params.name} has "
                      f"{ax.track:.4f} m and {z:.4f} m (the rig uses the hardpoints)",
                      stacklevel=3)


def design_motion_ratio(hp: Hardpoints, h: float = FD_STEP,
                        corner: Corner | None = None) -> tuple[float, float]:
    """Motion ratio MR = -dL_spring/ds at design position and its slope dMR/ds [1/m]."""
    c = corner or Corner(hp)
    lengths = {}
    for s in (h, 0.0, -h):
        c.set(s)
        lengths[s] = c.spring_length()
    c.reset()
    mr = -(lengths[h] - lengths[-h]) / (2 * h)
    slope = -(lengths[h] - 2 * lengths[0.0] + lengths[-h]) / h ** 2
    return mr, slope


def spring_setup(hp: Hardpoints, params, tyre=None, preload: bool = True,
                 load: float | None = None, corner: Corner | None = None) -> SpringSetup:
    """Coil rate, free length and damper for the axle's wheel rate ``spring_rate`` and wheel
    damping ``damping`` (vehicle file) at design position, the spring carrying the pad load
    ``load`` [N] (default: the axle's sprung corner load, none without ``preload``; ``tyre``
    is then needed for it)."""
    c = corner or Corner(hp)
    mr, slope = design_motion_ratio(hp, corner=c)
    i = axle_index(hp)
    ax = params.axles[i]
    if load is None:
        d = derive(params, tyre)
        load = (d.front, d.rear)[i].sprung_corner_load if preload else 0.0
    force = load / mr
    k = (ax.spring_rate - force * slope) / mr ** 2
    return SpringSetup(coil_rate=k, free_length=c.spring_length() + force / k,
                       damping=ax.damping / mr ** 2)


def travel_joint_rate(corner: Corner, h: float = FD_STEP) -> float:
    """d(travel joint)/ds at design: rad/m of a double wishbone's lower-arm hinge, m/m of a
    MacPherson's strut slide."""
    q = []
    for s in (h, -h):
        corner.set(s)
        q.append(corner.travel_joint())
    corner.reset()
    return (q[0] - q[1]) / (2 * h)


def steer_per_tie_rod(corner: Corner, h: float = FD_STEP) -> float:
    """Road-wheel angle per metre of tie-rod lengthening [rad/m] at design."""
    delta = []
    for dl in (h, -h):
        corner.set(0.0, dl)
        delta.append(corner.steer())
    corner.reset()
    return (delta[0] - delta[1]) / (2 * h)


def steer_map(corners, max_angle: float, points: int = STEER_FIT_POINTS):
    """Per side, the quintic tie-rod length change [m] against road-wheel angle [rad] over
    +-``max_angle``, fitted to the exact closures of ``corners`` (left, right
    :class:`Corner`); returns (coefficients per side, (dl, steer) samples per side, max
    angle error of the fit [rad]).

    The samples walk out from design in small steps of tie-rod length (each closure starts
    from the last one), on each side separately, until the wheel reaches ``max_angle``."""
    left = corners[0]
    left.set(0.0, 1e-4)
    g0 = abs(left.steer()) / 1e-4          # rad/m near design
    left.reset()
    out, table, err = [], [], 0.0
    for c in corners:
        rows = {0.0: 0.0}
        for direction in (1.0, -1.0):
            c.reset()
            dl, step = 0.0, abs(max_angle / g0) / (points // 2)
            while True:
                dl += direction * step
                c.set(0.0, dl)
                delta = c.steer()
                rows[dl] = delta
                if abs(delta) >= max_angle * 1.02 or len(rows) > 4 * points:
                    break
        c.reset()
        dls = np.array(sorted(rows))
        deltas = np.array([rows[v] for v in dls])
        basis = np.column_stack([deltas ** (j + 1) for j in range(STEER_MAP_ORDER)])
        coef = np.linalg.lstsq(basis, dls, rcond=None)[0]
        # angle error: residual length over the local slope d(dl)/d(delta)
        slope = np.gradient(dls, deltas)
        err = max(err, float(np.max(np.abs((basis @ coef - dls) / slope))))
        out.append(tuple(float(v) for v in coef))
        table.append((dls, deltas))
    return tuple(out), tuple(table), err


__all__ = ["FD_STEP", "STEER_FIT_POINTS", "STEER_MAP_ORDER", "axle_index", "wheel_setup",
           "check_match", "design_motion_ratio", "spring_setup", "travel_joint_rate",
           "steer_per_tie_rod", "steer_map"]
