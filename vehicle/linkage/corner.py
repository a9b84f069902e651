"""One linkage corner on its own: its closure at an imposed wheel travel and tie-rod length,
and what it weighs at the tyre.

:class:`Corner` compiles one corner (vehicle.linkage.build.build_corner: its worldbody the
car body, fixed) and solves its loops with the wheel centre's height as the one extra
constraint: travel s [m] (> 0 bump, vehicle.conventions) = wheel-centre height above its
design height, tie-rod change dl [m] (> 0 longer) on the ``tie_rod`` equality. That is the
position a K&C machine's floating pad gives (vertical position imposed, fore-aft and sideways
free; vehicle.linkage.rig), without the machine: the car's set-up (vehicle.linkage.setup)
is computed from this, so building a car builds no rig.

Every position is the exact closure (vehicle.linkage.build.close_loops, Gauss-Newton on the
equality residuals plus the height row), every force the quasi-static balance
(vehicle.linkage.build.equilibrium).

Frames and signs: the hardpoint frame (vehicle.linkage.hardpoints; ISO axes, origin on the
ground under the axle line on the centreline). :func:`wheel_attitude` gives the wheel's ISO
inclination ``gamma`` = asin(a . z) of the spin axis a (upright y axis; positive top to the
right) and its heading ``steer`` about z (positive to the left) -- the one home of those two
formulas, which the rig's measurements use too.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np

from vehicle.conventions import GRAVITY
from vehicle.linkage.build import (SPRING, TIE_ROD, TRAVEL_JOINT, UPRIGHT, SpringSetup,
                                   WheelSetup, build_corner, close_loops, equilibrium)
from vehicle.linkage.hardpoints import HardpointError, Hardpoints

_Z = np.array([0.0, 0.0, 1.0])


def wheel_attitude(R: np.ndarray) -> tuple[float, float]:
    """(gamma, steer) [rad] of an upright of rotation matrix ``R`` (3x3, body frame):
    ISO inclination of the spin axis (positive top to the right) and heading about z
    (positive to the left)."""
    a = R[:, 1]
    gamma = math.asin(float(a @ _Z))
    xw = np.cross(a, _Z)
    xw /= np.linalg.norm(xw)
    return gamma, math.atan2(xw[1], xw[0])


class Corner:
    """One corner alone, gravity on, positions solved exactly at imposed (travel, tie rod).

    ``hp`` the left-side hardpoints (with the masses the car gives them), ``side`` +1 left,
    -1 right (mirrored), ``wheel`` the wheel on the upright (its mass counts in
    :meth:`pad_load`)."""

    def __init__(self, hp: Hardpoints, side: int = 1, wheel: WheelSetup | None = None):
        self.hp, self.side = hp, side
        spec = build_corner(hp, side, spring=SpringSetup(), wheel=wheel)
        spec.option.gravity = [0.0, 0.0, -GRAVITY]
        self.m = spec.compile()
        self.d = mujoco.MjData(self.m)
        m = self.m
        O = mujoco.mjtObj
        self._upright = mujoco.mj_name2id(m, O.mjOBJ_BODY, UPRIGHT)
        self._spring = mujoco.mj_name2id(m, O.mjOBJ_TENDON, SPRING)
        self._tie = mujoco.mj_name2id(m, O.mjOBJ_EQUALITY, TIE_ROD)
        joint = mujoco.mj_name2id(m, O.mjOBJ_JOINT, TRAVEL_JOINT[hp.type])
        self._travel_qpos = m.jnt_qposadr[joint]
        self._z0 = float(hp.for_side(side).wheel_centre[2])
        self._jac = np.zeros((3, m.nv))
        self.travel = 0.0
        self.reset()

    def _height_row(self, model, data):
        """The extra constraint: wheel-centre height - (design height + travel)."""
        mujoco.mj_jacBody(model, data, self._jac, None, self._upright)
        r = data.xpos[self._upright][2] - (self._z0 + self.travel)
        return np.array([r]), self._jac[2:3].copy()

    def reset(self) -> None:
        """Back to the design position (travel 0, tie rod at its design length)."""
        self.d.qpos[:] = self.m.qpos0
        self.set(0.0, 0.0)

    def set(self, travel: float, tie_rod: float = 0.0) -> None:
        """Impose the wheel travel [m] and the tie-rod length change [m] and close the loops
        (from the current position: walk in small steps for large moves)."""
        self.travel = float(travel)
        self.m.eq_data[self._tie][0] = tie_rod
        try:
            close_loops(self.m, self.d, extra=self._height_row)
        except RuntimeError as exc:
            raise HardpointError(
                f"{self.hp.path or self.hp.name}: the linkage cannot reach wheel travel "
                f"{travel * 1000:+.1f} mm with tie-rod change {tie_rod * 1000:+.2f} mm "
                f"({exc}); check the hardpoints (a link at full stretch, or arms that lock)"
            ) from None

    # ---- what the car's set-up reads --------------------------------------------------
    def spring_length(self) -> float:
        """Length [m] of the coil-over (seat to seat)."""
        return float(self.d.ten_length[self._spring])

    def travel_joint(self) -> float:
        """Position of the corner's travel joint (rad of the lower-arm hinge of a double
        wishbone, m of the strut slide of a MacPherson; vehicle.linkage.build)."""
        return float(self.d.qpos[self._travel_qpos])

    def steer(self) -> float:
        """Road-wheel heading [rad] about z, positive to the left (:func:`wheel_attitude`)."""
        return wheel_attitude(self.d.xmat[self._upright].reshape(3, 3))[1]

    def pad_load(self) -> float:
        """Upward force [N] on the wheel centre that holds the corner's own weight (gravity,
        no spring) at the current position: the load the linkage puts on its tyre (by
        virtual work, sum of m_i g dz_i/ds over its moving bodies)."""
        f, ids, resid = equilibrium(self.m, self.d, extra=self._height_row)
        if np.max(np.abs(resid)) > 1e-6 * max(1.0, np.max(np.abs(f))):
            raise RuntimeError(f"corner statics: unbalanced generalized force {resid}")
        return float(f[ids == -1][0])


__all__ = ["Corner", "wheel_attitude"]
