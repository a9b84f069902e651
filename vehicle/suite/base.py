"""What every vehicle task shares: the action, the start of an episode, path and comfort
observations.

Action (``steer``, ``drive``, ``brake``), normalised, shape (3,):

* ``steer`` in [-1, 1]: the bicycle-equivalent road-wheel angle as a fraction of the car's
  ``steering.max_road_wheel_angle`` (positive left, vehicle.conventions);
* ``drive`` in [0, 1]: drive torque at the wheels as a fraction of ``driveline.max_torque``
  (the kernel also applies ``driveline.max_power``);
* ``brake`` in [0, 1]: total brake torque as a fraction of ``brakes.max_torque``.

Each action is ramped linearly from the previous one over the task's control timestep
(VehiclePhysics.set_command), the way ``Simulation.run`` ramps a driver's commands, so a
policy's step changes reach the steering servo and tyres without a jump. Actions outside
the bounds are clipped.

An episode starts at the task's speed, from x = 0, with a seeded random lateral offset,
heading and speed (``Task.random``: the same seed gives the same episode), the tyre slips
settled for the drive torque that holds the start speed.

Rewards are per control step in [0, 1] (dm_control.utils.rewards.tolerance factors);
a failed episode (off the course, a cone struck, or a state the tyre kernel flags as
implausible -- a car rolled over or spun beyond the model's range; its reward 0) ends with
discount 0.
"""
from __future__ import annotations

import bisect
import math

import numpy as np
from dm_control.rl import control
from dm_env import specs

from vehicle import comfort
from vehicle.conventions import GRAVITY

ACTION_NAMES = ("steer", "drive", "brake")
#: ISO 2631-1:1997 Annex C: below 0.315 m/s^2 "not uncomfortable", up to 1 m/s^2 "fairly
#: uncomfortable" at most: the comfort factor is 1 below the first, 0.1 at the second
COMFORT_BOUND = 0.315
COMFORT_MARGIN = 1.0 - COMFORT_BOUND
RUNNING_RMS_TIME = 1.0     # s, the running r.m.s. time constant of ISO 2631-1 6.3.1


_GAUSS = math.sqrt(-2.0 * math.log(0.1))


def tolerance(x: float, lo: float, hi: float, margin: float) -> float:
    """dm_control.utils.rewards.tolerance(x, (lo, hi), margin) with its default Gaussian
    sigmoid (1 inside the bounds, 0.1 at ``margin`` outside), in scalar math: the same
    numbers without numpy's per-call cost on the per-step path."""
    d = (lo - x) if x < lo else ((x - hi) if x > hi else 0.0)
    if d == 0.0:
        return 1.0
    if margin <= 0.0:
        return 0.0
    z = d / margin * _GAUSS
    return math.exp(-0.5 * z * z)


def action_scale(params) -> np.ndarray:
    """(3,) the SI value of a full action: steer [rad], drive [N m], brake [N m]."""
    return np.array([params["steering.max_road_wheel_angle"], params["driveline.max_torque"],
                     params["brakes.max_torque"]])


class VehicleTask(control.Task):
    """A task on a :class:`vehicle.suite.physics.VehiclePhysics` (module docstring).

    Subclasses set ``control_timestep`` [s], ``start_speed`` [m/s] and implement
    ``get_observation``, ``get_reward``, ``observation_spec`` and may extend
    ``get_termination``."""

    control_timestep = 0.02
    start_speed = 20.0
    #: seeded start spread: lateral offset [m], heading [rad], speed (fraction)
    start_spread = (0.1, 0.01, 0.02)

    def __init__(self, random=None):
        """``random``: a seed (int), a numpy RandomState, or None (a fresh seed)."""
        if not isinstance(random, np.random.RandomState):
            random = np.random.RandomState(random)
        self._random = random
        self._scale = None
        self.failed = False

    # --------------------------------------------------------------------------- action --
    def action_spec(self, physics):
        return specs.BoundedArray((3,), np.float64, minimum=[-1.0, 0.0, 0.0],
                                  maximum=[1.0, 1.0, 1.0], name=",".join(ACTION_NAMES))

    def _action_scale(self, physics) -> np.ndarray:
        if self._scale is None:
            self._scale = action_scale(physics.params)
        return self._scale

    def before_step(self, action, physics):
        a = np.asarray(action, dtype=float)
        if a.shape != (3,) or not np.all(np.isfinite(a)):
            raise ValueError(f"action {a!r:.80}: expected 3 finite numbers (steer, drive, "
                             "brake)")
        s = self._action_scale(physics)
        physics.set_command(s[0] * min(max(a[0], -1.0), 1.0), s[1] * min(max(a[1], 0.0), 1.0),
                            s[2] * min(max(a[2], 0.0), 1.0), self.control_timestep)

    def action_from_command(self, physics, steer: float, drive: float, brake: float
                            ) -> np.ndarray:
        """The normalised action of a command in SI units (clipped to the bounds)."""
        s = self._action_scale(physics)
        return np.array([min(max(steer / s[0], -1.0), 1.0), min(max(drive / s[1], 0.0), 1.0),
                         min(max(brake / s[2], 0.0), 1.0)])

    # -------------------------------------------------------------------------- episode --
    def initialize_episode(self, physics):
        dy, dpsi, dv = self.start_spread
        r = self.random
        y = r.uniform(-dy, dy)
        yaw = r.uniform(-dpsi, dpsi)
        v = self.start_speed * (1.0 + r.uniform(-dv, dv))
        physics.reset_to(v, 0.0, y, yaw)
        self.failed = False

    @property
    def random(self) -> np.random.RandomState:
        """The task's random state (the episode's start)."""
        return self._random

    def after_step(self, physics):
        pass

    def get_reward(self, physics):
        """The step's reward in [0, 1]; 0 once the state has left the plausible range."""
        if physics.implausible is not None:
            return 0.0
        return self.reward(physics)

    def reward(self, physics) -> float:  # pragma: no cover - interface
        raise NotImplementedError

    def get_termination(self, physics):
        if self.failed or physics.implausible is not None:
            return 0.0
        return None

    def shipped_driver(self, physics):
        """The project's own driver for this task (a vehicle.drivers.Driver), the baseline
        a policy is compared with."""
        raise NotImplementedError


def car_observations(physics) -> dict:
    """Observations every task gives, SI units: ``velocity`` (v_x, v_y of the CG in the
    intermediate frame), ``yaw_rate``, ``side_slip``, ``roll_pitch`` (roll, pitch),
    ``travel`` and ``tyre_loads`` per corner (fl, fr, rl, rr)."""
    roll, pitch, yaw = physics.euler()
    vx, vy = physics._planar_velocity(yaw)
    return {"velocity": np.array([vx, vy]), "yaw_rate": np.array([physics.yaw_rate()]),
            "side_slip": np.array([math.atan2(vy, max(vx, 1e-9))]),
            "roll_pitch": np.array([roll, pitch]),
            "travel": physics.suspension_travel(), "tyre_loads": physics.tyre_loads()}


def car_observation_spec() -> dict:
    shapes = {"velocity": 2, "yaw_rate": 1, "side_slip": 1, "roll_pitch": 2, "travel": 4,
              "tyre_loads": 4}
    return {k: specs.Array((n,), np.float64, name=k) for k, n in shapes.items()}


class PathTracker:
    """Where the car is relative to a vehicle.drivers.ReferencePath.

    :meth:`update` projects the sprung CG on the path (keeping the last arc length as the
    search hint) and returns (s, e, heading error): arc length [m], lateral offset of the CG
    [m] (positive left of the path) and the car's heading minus the path's [rad].
    :meth:`preview` gives the path points ``distances`` [m] ahead of the CG's projection in
    the car's horizontal frame, shape (n, 2) (x forward, y left).

    Speed: on a Polyline, ``Polyline.project`` searches 220 segments around its hint with
    numpy (about as long as the control step's 20 physics steps); the car moves a few
    segments per control step, so the tracker searches the ``WINDOW`` segments around its
    hint in scalar arithmetic -- the same nearest point, offset and interpolated heading as
    ``Polyline.project`` (tested equal) -- and hands over to ``Polyline.project`` at the
    first update, at the path's end segments and whenever the nearest point lies at the
    window's edge. Other paths use their own ``project`` and ``point``."""

    WINDOW = (4, 12)      # segments searched behind and ahead of the hint's

    def __init__(self, path, distances=(5.0, 10.0, 20.0, 30.0)):
        from vehicle.drivers import Polyline

        self.path = path
        self.distances = tuple(float(d) for d in distances)
        self._poly = isinstance(path, Polyline)
        if self._poly:
            self._xs, self._ys = path.x.tolist(), path.y.tolist()
            self._ss, self._hs = path.s.tolist(), path.heading.tolist()
            self._seg_h = path.seg_heading.tolist()
        self.reset()

    def reset(self) -> None:
        self._hint = None
        self.s = self.e = self.heading_error = 0.0

    def _project(self, x: float, y: float):
        """(s, e, heading) of the nearest point (Polyline.project's answer)."""
        hint = self._hint
        if not self._poly or hint is None:
            return self.path.project(x, y, hint)[:3]
        xs, ys, ss = self._xs, self._ys, self._ss
        n = len(xs) - 1
        k = min(max(bisect.bisect_left(ss, hint) - 1, 0), n - 1)
        lo, hi = max(0, k - self.WINDOW[0]), min(n, k + self.WINDOW[1])
        best, i, ui = math.inf, lo, 0.0
        for j in range(lo, hi):
            x0, y0 = xs[j], ys[j]
            dx, dy = xs[j + 1] - x0, ys[j + 1] - y0
            u = ((x - x0) * dx + (y - y0) * dy) / (dx * dx + dy * dy)
            u = 0.0 if u < 0.0 else (1.0 if u > 1.0 else u)
            d2 = (x0 + u * dx - x) ** 2 + (y0 + u * dy - y) ** 2
            if d2 < best:
                best, i, ui = d2, j, u
        if i == 0 or i == n - 1 or (i == lo and lo > 0) or (i == hi - 1 and hi < n):
            return self.path.project(x, y, hint)[:3]
        s = ss[i] + ui * (ss[i + 1] - ss[i])
        hseg = self._seg_h[i]
        px = xs[i] + ui * (xs[i + 1] - xs[i])
        py = ys[i] + ui * (ys[i + 1] - ys[i])
        e = -(x - px) * math.sin(hseg) + (y - py) * math.cos(hseg)
        return s, e, self._interp(self._hs, s)

    def _interp(self, values: list, s: float) -> float:
        """``numpy.interp(s, path.s, values)`` for s inside the path."""
        ss = self._ss
        j = min(max(bisect.bisect_right(ss, s) - 1, 0), len(ss) - 2)
        return values[j] + (values[j + 1] - values[j]) * (s - ss[j]) / (ss[j + 1] - ss[j])

    def update(self, physics):
        x, y = physics._raw.qpos[physics._q:physics._q + 2].tolist()
        s, e, h = self._project(x, y)
        self._hint = s
        psi = physics.yaw()
        self.s, self.e = s, e
        self.heading_error = math.atan2(math.sin(psi - h), math.cos(psi - h))
        self._pose = (x, y, psi)
        return s, e, self.heading_error

    def preview(self) -> np.ndarray:
        x, y, psi = self._pose
        c, sn = math.cos(psi), math.sin(psi)
        out = np.empty((len(self.distances), 2))
        for k, d in enumerate(self.distances):
            s = self.s + d
            if self._poly and 0.0 < s < self.path.length:
                px, py = self._interp(self._xs, s), self._interp(self._ys, s)
            else:
                px, py = self.path.point(s)[:2]
            dx, dy = px - x, py - y
            out[k, 0] = c * dx + sn * dy
            out[k, 1] = -sn * dx + c * dy
        return out


class SeatComfort:
    """ISO 2631-1 whole-body vibration at the driver's seat, streamed at the control rate.

    Every control step (``update``): the seat point's acceleration over the step from its
    velocities (VehiclePhysics.seat_velocity: a = dv / dt, the step's mean, which
    attenuates 8 Hz by 1 % at 100 Hz), turned into what a seat accelerometer reads, body
    axes R^T (a - g) less the static 1 g on z; each axis weighted causally with
    vehicle.comfort's discrete ISO 2631 filters (Wd on x and y, Wk on z, the prewarped
    bilinear sections of ``comfort.digital_sos`` at the control rate); the running r.m.s.
    with the exponential time constant of 1 s (ISO 2631-1 6.3.1); the total a_v = the root
    sum of squares of the three axes (multiplying factors k = 1, the comfort assessment of
    ISO 2631-1 8.2.3). ``episode_a_w`` is the whole-episode r.m.s. of each weighted axis."""

    def __init__(self, dt: float):
        fs = 1.0 / dt
        wd, wk = comfort.digital_sos("Wd", fs), comfort.digital_sos("Wk", fs)
        #: per axis (x, y, z) its sections' (b0, b1, b2, a1, a2)
        self._sos = [[(b0, b1, b2, a1, a2) for b0, b1, b2, _, a1, a2 in sos.tolist()]
                     for sos in (wd, wd, wk)]
        self.dt = dt
        self._decay = math.exp(-dt / RUNNING_RMS_TIME)
        self.reset(None)

    def reset(self, physics) -> None:
        self._z = [[[0.0, 0.0] for _ in axis] for axis in self._sos]
        self._ms = [0.0, 0.0, 0.0]
        self._sum = [0.0, 0.0, 0.0]
        self._n = 0
        self.a_v = 0.0
        self._v = physics._seat_velocity() if physics is not None else None

    def update(self, physics) -> float:
        """Advance one control step; returns the running total a_v [m/s^2]."""
        v = physics._seat_velocity()
        inv = 1.0 / self.dt
        a = [(v[i] - self._v[i]) * inv for i in range(3)]
        self._v = v
        a[2] += GRAVITY
        r = physics._raw.xmat[physics._chassis].tolist()
        # body axes R^T (a - g), less the static 1 g on z
        reading = (r[0] * a[0] + r[3] * a[1] + r[6] * a[2],
                   r[1] * a[0] + r[4] * a[1] + r[7] * a[2],
                   r[2] * a[0] + r[5] * a[1] + r[8] * a[2] - GRAVITY)
        decay = self._decay
        total = 0.0
        for i in range(3):
            x = reading[i]
            for (b0, b1, b2, a1, a2), z in zip(self._sos[i], self._z[i]):
                y = b0 * x + z[0]
                z[0] = b1 * x - a1 * y + z[1]
                z[1] = b2 * x - a2 * y
                x = y
            self._ms[i] = decay * self._ms[i] + (1.0 - decay) * x * x
            self._sum[i] += x * x
            total += self._ms[i]
        self._n += 1
        self.a_v = math.sqrt(total)
        return self.a_v

    @property
    def episode_a_w(self) -> np.ndarray:
        """(3,) whole-episode r.m.s. of the weighted x, y, z seat accelerations [m/s^2]."""
        return np.sqrt(np.array(self._sum) / max(self._n, 1))

