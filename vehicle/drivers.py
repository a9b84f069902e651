"""Drivers: what steers, drives and brakes a car.

Signs: vehicle.conventions (steer positive left, road-wheel angle unless ``at =
"steering_wheel"``). Units SI; torques at the wheels [N m], summed over the car.

A driver is asked, once per output sample ``t_k``, for the command to reach at
``t_{k+1}``; the tyre kernel ramps linearly from the previous command, so open-loop profiles
are followed exactly at the sample instants and closed-loop controllers act as sampled
controllers with a first-order hold (one sample of delay).

Open loop: profiles (constant, step, ramp, sine, sine with dwell, table from CSV, scaled
copies) for the steer (road wheel or steering wheel, with a rate limit), the drive and
the brake torque (:class:`OpenLoopTorque`).

Closed loop:
* :class:`PathFollower` steers along a :class:`ReferencePath` (:class:`Polyline`,
  :class:`Circle`) by
  pure pursuit or by the Stanley law; its gains are scaled with speed (see the class).
* :class:`SpeedPI` holds a speed target through drive and brake torque;
  :class:`Release` lets go of the pedals (coasting) from a time or a distance on, as the
  ISO 3888-2 and FMVSS 126 drivers do.

A steering object either has ``road_wheel_angle(t)`` (open loop) or ``steer(t, obs)``
(closed loop); a longitudinal controller either ``torques(t, vx)`` or ``control(t, obs)``.
Both may have ``reset()``; :class:`Driver` dispatches.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


# ------------------------------------------------------------------------------ profiles --
class Profile:
    """A scalar function of time."""

    def __call__(self, t: float) -> float:  # pragma: no cover - interface
        raise NotImplementedError


@dataclass
class Constant(Profile):
    value: float = 0.0

    def __call__(self, t):
        return self.value


@dataclass
class Step(Profile):
    """0 before ``t0``, then ``value``, reached at ``rate`` per second (inf: a jump)."""

    value: float
    t0: float = 0.0
    rate: float = math.inf

    def __call__(self, t):
        if t <= self.t0:
            return 0.0
        if math.isinf(self.rate):
            return self.value
        return math.copysign(min(abs(self.value), self.rate * (t - self.t0)), self.value)


@dataclass
class Ramp(Profile):
    """0 before ``t0``, then ``rate * (t - t0)`` (optionally held at ``limit``)."""

    rate: float
    t0: float = 0.0
    limit: float = math.inf

    def __call__(self, t):
        v = self.rate * max(0.0, t - self.t0)
        return math.copysign(min(abs(v), self.limit), v) if v else 0.0


@dataclass
class Sine(Profile):
    """``amplitude * sin(2 pi f (t - t0))`` for ``cycles`` periods from ``t0``, else 0."""

    amplitude: float
    frequency: float
    t0: float = 0.0
    cycles: float = 1.0

    def __call__(self, t):
        u = t - self.t0
        if u <= 0 or u >= self.cycles / self.frequency:
            return 0.0
        return self.amplitude * math.sin(2 * math.pi * self.frequency * u)


@dataclass
class SineWithDwell(Profile):
    """FMVSS 126 sine with dwell: 3/4 of a sine at ``frequency``, with a ``dwell`` at the
    second peak (the one of sign opposite to ``amplitude``'s first lobe)."""

    amplitude: float
    frequency: float = 0.7
    dwell: float = 0.5
    t0: float = 0.0

    def __call__(self, t):
        u = t - self.t0
        T = 1.0 / self.frequency
        w = 2 * math.pi * self.frequency
        if u <= 0:
            return 0.0
        if u < 0.75 * T:
            return self.amplitude * math.sin(w * u)
        if u < 0.75 * T + self.dwell:
            return -self.amplitude
        u2 = u - self.dwell
        if u2 < T:
            return self.amplitude * math.sin(w * u2)
        return 0.0

    @property
    def end_of_steer(self) -> float:
        return self.t0 + 1.0 / self.frequency + self.dwell


@dataclass
class Table(Profile):
    """Linear interpolation in (time, value) pairs; held at the ends."""

    times: np.ndarray
    values: np.ndarray

    def __post_init__(self):
        self.times = np.asarray(self.times, dtype=float)
        self.values = np.asarray(self.values, dtype=float)
        if self.times.ndim != 1 or self.times.shape != self.values.shape or self.times.size < 2:
            raise ValueError("table profile: times and values must be 1-D, same length >= 2")
        if np.any(np.diff(self.times) <= 0):
            raise ValueError("table profile: times must increase strictly")

    @classmethod
    def from_csv(cls, path: str | Path, time_column: str = "time", value_column: str = "value"):
        """Read a CSV with a header row naming ``time_column`` and ``value_column`` (a
        regular UTF-8 file within vehicle.userio's size cap); errors name the file, the line
        and the column, never the file's text."""
        from vehicle.userio import InputError, read_text, token

        path = Path(path)
        lines = read_text(path, "CSV table").splitlines()
        if not lines:
            raise InputError(f"{path}: empty CSV (expected a header row naming "
                             f"{time_column!r} and {value_column!r})")
        header = [h.strip() for h in lines[0].split(",")]
        for col in (time_column, value_column):
            if col not in header:
                raise InputError(f"{path}:1: no column {token(col)} in the header; it names "
                                 f"{len(header)} column(s)"
                                 + (f": {', '.join(map(repr, header))}" if len(header) <= 20
                                    and all(len(h) <= 40 for h in header) else ""))
        it, iv = header.index(time_column), header.index(value_column)
        times, values = [], []
        for num, line in enumerate(lines[1:], start=2):
            if not line.strip():
                continue
            parts = line.split(",")
            for col, i, dest in ((time_column, it, times), (value_column, iv, values)):
                field_ = parts[i].strip() if i < len(parts) else ""
                try:
                    v = float(field_)
                except ValueError:
                    raise InputError(f"{path}:{num}: column {col!r}: {token(field_, 30)} is "
                                     "not a number") from None
                if not math.isfinite(v):
                    raise InputError(f"{path}:{num}: column {col!r}: {field_} is not finite")
                dest.append(v)
        if len(times) < 2:
            raise InputError(f"{path}: a table needs at least two rows of numbers, got "
                             f"{len(times)}")
        bad = next((k for k in range(1, len(times)) if times[k] <= times[k - 1]), None)
        if bad is not None:
            raise InputError(f"{path}: column {time_column!r} must increase strictly; it does "
                             f"not at data row {bad + 1} ({times[bad - 1]:g} then "
                             f"{times[bad]:g})")
        return cls(np.array(times), np.array(values))

    def __call__(self, t):
        return float(np.interp(t, self.times, self.values))


@dataclass
class Scaled(Profile):
    """``gain * profile(t) + offset`` (unit changes, a speed ramp starting from a speed)."""

    profile: Profile
    gain: float = 1.0
    offset: float = 0.0

    def __call__(self, t):
        return self.gain * self.profile(t) + self.offset


# ------------------------------------------------------------------------------ steering --
@dataclass
class Steering:
    """An open-loop steer profile at the road wheels or at the steering wheel."""

    profile: Profile = field(default_factory=Constant)
    at: str = "road_wheel"           # or "steering_wheel"
    ratio: float = 16.0              # steering ratio, used when at == "steering_wheel"
    rate_limit: float = math.inf     # rad/s at the road wheels

    def __post_init__(self):
        if self.at not in ("road_wheel", "steering_wheel"):
            raise ValueError(f"steering.at = {self.at!r}: use 'road_wheel' or 'steering_wheel'")
        self._last_t = None
        self._last = 0.0

    def road_wheel_angle(self, t: float) -> float:
        v = self.profile(t)
        if self.at == "steering_wheel":
            v /= self.ratio
        if self._last_t is not None and math.isfinite(self.rate_limit):
            dt = max(t - self._last_t, 0.0)
            v = min(max(v, self._last - self.rate_limit * dt), self._last + self.rate_limit * dt)
        self._last_t, self._last = t, v
        return v

    def steer(self, t: float, obs: dict) -> float:
        """The closed-loop interface: an open-loop profile ignores the observation."""
        return self.road_wheel_angle(t)

    def reset(self) -> None:
        self._last_t = None


# -------------------------------------------------------------------------- longitudinal --
@dataclass
class SpeedPI:
    """PI speed control through drive and brake torque.

    torque = m r (kp e + ki integral e) with e = target(t) - vx [m/s], m the car mass and r
    the wheel radius, so that kp is in 1/s (a bandwidth) and ki in 1/s^2 whatever the car.
    A positive torque drives, a negative one brakes (at ``brake_gain`` times the demand).
    Through :meth:`control` (the simulation's path) the integral starts at the observation's
    ``road_load_torque``: a driver already holding the start speed, not one who has just
    lifted off.
    """

    target: Profile
    kp: float = 2.0
    ki: float = 0.5
    brake_gain: float = 1.0

    def reset(self, mass: float, radius: float):
        self._scale = mass * radius
        self._integral = 0.0
        self._t = None

    def torques(self, t: float, vx: float) -> tuple[float, float]:
        e = self.target(t) - vx
        if self._t is not None:
            self._integral += e * (t - self._t)
        self._t = t
        u = self._scale * (self.kp * e + self.ki * self._integral)
        if u >= 0:
            return u, 0.0
        return 0.0, -u * self.brake_gain

    def control(self, t: float, obs: dict) -> tuple[float, float]:
        if self._t is None and self.ki > 0 and "road_load_torque" in obs:
            self._integral = obs["road_load_torque"] / (self._scale * self.ki)
        return self.torques(t, obs["vx"])


@dataclass
class OpenLoopTorque:
    """Drive and brake torque profiles [N m] (brake >= 0)."""

    drive: Profile = field(default_factory=Constant)
    brake: Profile = field(default_factory=Constant)

    def reset(self, mass: float, radius: float):
        pass

    def torques(self, t: float, vx: float) -> tuple[float, float]:
        return self.drive(t), max(0.0, self.brake(t))


@dataclass
class Release:
    """``inner`` until ``time`` [s] or until the car's x passes ``x`` [m], then no drive and
    no brake (the driver takes the foot off the pedals and the car coasts)."""

    inner: object
    time: float = math.inf
    x: float = math.inf

    def reset(self, mass: float, radius: float):
        self.inner.reset(mass, radius)
        self._released = False

    def control(self, t: float, obs: dict) -> tuple[float, float]:
        if not getattr(self, "_released", False):
            self._released = t >= self.time or obs["x"] >= self.x
        if self._released:
            return 0.0, 0.0
        return _lon(self.inner, t, obs)


def _lon(ctrl, t, obs):
    if hasattr(ctrl, "control"):
        return ctrl.control(t, obs)
    return ctrl.torques(t, obs["vx"])


@dataclass
class Driver:
    """Steering plus longitudinal control. ``command(t, obs)`` -> (steer, drive, brake)."""

    steering: Steering = field(default_factory=Steering)
    longitudinal: object = field(default_factory=OpenLoopTorque)

    def reset(self, mass: float, radius: float):
        if hasattr(self.steering, "reset"):
            self.steering.reset()
        else:
            self.steering._last_t = None
        self.longitudinal.reset(mass, radius)

    def command(self, t: float, obs: dict) -> tuple[float, float, float]:
        if hasattr(self.steering, "steer"):
            steer = self.steering.steer(t, obs)
        else:
            steer = self.steering.road_wheel_angle(t)
        drive, brake = _lon(self.longitudinal, t, obs)
        return steer, drive, brake


def cruise(speed: float, steer: Profile | None = None) -> Driver:
    """Hold ``speed`` [m/s] with a PI controller, steering with ``steer`` (road wheels)."""
    return Driver(Steering(steer or Constant(0.0)), SpeedPI(Constant(speed)))


# ------------------------------------------------------------------------- path following --
def _wrap(angle: float) -> float:
    """An angle brought into (-pi, pi]."""
    return math.atan2(math.sin(angle), math.cos(angle))


class ReferencePath:
    """A reference line in the road plane (earth axes, vehicle.conventions).

    ``project(x, y, hint)`` -> (s, e, heading, curvature): arc length of the nearest point,
    the signed lateral distance of (x, y) from the line (positive to the *left* of the
    direction of travel), and the line's heading [rad] and curvature [1/m, positive turning
    left] there. ``hint`` is an arc length near the answer (the follower's last one), which
    keeps the search local and stops it jumping to another part of the line.
    ``point(s)`` -> (x, y, heading, curvature).
    """

    def project(self, x: float, y: float, hint: float | None = None):  # pragma: no cover
        raise NotImplementedError

    def point(self, s: float):  # pragma: no cover
        raise NotImplementedError


class Polyline(ReferencePath):
    """A line through points (x_i, y_i), traversed in their order; straight beyond the ends.

    Curvature is the derivative of the heading along the arc length (central differences),
    so give points densely (``from_function`` samples every ``ds`` metres).
    """

    def __init__(self, x, y):
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if x.ndim != 1 or x.shape != y.shape or x.size < 2:
            raise ValueError("Polyline: x and y must be 1-D, of equal length >= 2")
        seg = np.hypot(np.diff(x), np.diff(y))
        if np.any(seg <= 0):
            raise ValueError("Polyline: consecutive points must differ")
        self.x, self.y = x, y
        self.s = np.concatenate([[0.0], np.cumsum(seg)])
        self.seg_heading = np.unwrap(np.arctan2(np.diff(y), np.diff(x)))
        # heading at the nodes: mean of the adjacent segments (ends: their segment)
        h = np.empty(x.size)
        h[0], h[-1] = self.seg_heading[0], self.seg_heading[-1]
        h[1:-1] = 0.5 * (self.seg_heading[:-1] + self.seg_heading[1:])
        self.heading = h
        self.curvature = np.gradient(h, self.s) if x.size > 2 else np.zeros(2)
        self.length = float(self.s[-1])

    @classmethod
    def from_function(cls, f, x0: float, x1: float, ds: float = 0.1) -> "Polyline":
        """The graph y = f(x) for x0 <= x <= x1, sampled every ``ds`` metres of x."""
        xs = np.linspace(x0, x1, int(math.ceil((x1 - x0) / ds)) + 1)
        return cls(xs, np.asarray([f(v) for v in xs], dtype=float))

    def point(self, s: float):
        if s <= 0.0 or s >= self.length:
            i, s_end = (0, 0.0) if s <= 0.0 else (-1, self.length)
            h = self.heading[i]
            d = s - s_end
            return (float(self.x[i] + d * math.cos(h)), float(self.y[i] + d * math.sin(h)),
                    float(h), 0.0)
        return (float(np.interp(s, self.s, self.x)), float(np.interp(s, self.s, self.y)),
                float(np.interp(s, self.s, self.heading)),
                float(np.interp(s, self.s, self.curvature)))

    def project(self, x: float, y: float, hint: float | None = None):
        n = self.x.size - 1
        if hint is None:
            lo, hi = 0, n
        else:
            k = int(np.clip(np.searchsorted(self.s, hint) - 1, 0, n - 1))
            lo, hi = max(0, k - 20), min(n, k + 200)
        x0, y0 = self.x[lo:hi], self.y[lo:hi]
        dx, dy = self.x[lo + 1:hi + 1] - x0, self.y[lo + 1:hi + 1] - y0
        L2 = dx * dx + dy * dy
        u = np.clip(((x - x0) * dx + (y - y0) * dy) / L2, 0.0, 1.0)
        d2 = (x0 + u * dx - x) ** 2 + (y0 + u * dy - y) ** 2
        j = int(np.argmin(d2))
        i = lo + j
        uj = float(u[j])
        # before the first or beyond the last point: continue the end segments straight on
        if i == 0 or i == n - 1:
            hseg = self.seg_heading[i]
            along = (x - self.x[i]) * math.cos(hseg) + (y - self.y[i]) * math.sin(hseg)
            seglen = self.s[i + 1] - self.s[i]
            if (i == 0 and along < 0) or (i == n - 1 and along > seglen):
                uj = along / seglen
        s = float(self.s[i] + uj * (self.s[i + 1] - self.s[i]))
        hseg = self.seg_heading[i]
        px, py = self.x[i] + uj * dx[j], self.y[i] + uj * dy[j]
        e = -(x - px) * math.sin(hseg) + (y - py) * math.cos(hseg)
        _, _, h, k = self.point(s)
        return s, float(e), h, k


class Circle(ReferencePath):
    """A circle of ``radius`` about (cx, cy), driven anticlockwise (``direction`` +1, a left
    turn) or clockwise (-1), arc length measured from the point at angle ``theta0``."""

    def __init__(self, radius: float, cx: float = 0.0, cy: float = 0.0, direction: int = 1,
                 theta0: float = -math.pi / 2):
        if not radius > 0:
            raise ValueError(f"Circle: radius = {radius} must be > 0")
        if direction not in (1, -1):
            raise ValueError(f"Circle: direction = {direction}: use +1 (left) or -1 (right)")
        self.radius, self.cx, self.cy = float(radius), float(cx), float(cy)
        self.direction, self.theta0 = direction, float(theta0)

    @classmethod
    def through(cls, x: float, y: float, heading: float, radius: float, direction: int):
        """The circle through (x, y) tangent to ``heading`` there, turning to ``direction``."""
        cx = x - direction * radius * math.sin(heading)
        cy = y + direction * radius * math.cos(heading)
        return cls(radius, cx, cy, direction, math.atan2(y - cy, x - cx))

    def point(self, s: float):
        th = self.theta0 + self.direction * s / self.radius
        return (self.cx + self.radius * math.cos(th), self.cy + self.radius * math.sin(th),
                th + self.direction * math.pi / 2, self.direction / self.radius)

    def project(self, x: float, y: float, hint: float | None = None):
        R, d = self.radius, self.direction
        th = math.atan2(y - self.cy, x - self.cx)
        s = d * R * (th - self.theta0)
        if hint is not None:  # the lap nearest the hint
            lap = 2 * math.pi * R
            s += lap * round((hint - s) / lap)
        dist = math.hypot(x - self.cx, y - self.cy)
        _, _, h, k = self.point(s)
        return s, d * (R - dist), h, k


@dataclass
class PathFollower:
    """Closed-loop steering along a :class:`ReferencePath` (road-wheel angle, vehicle.conventions).

    The observation (x, y, yaw, vx, vy, yaw_rate of the sprung CG) is first predicted to the
    instant the command is for (one output sample ahead, see the module docstring).

    ``method = "pure_pursuit"`` (default): the rear axle chases the point of the path a
    preview distance ``D = max(min_preview, preview_time * vx)`` ahead of its own nearest
    point; the arc through that point has curvature ``k = 2 sin(eta) / D`` (eta: bearing of the
    point from the rear axle's direction of travel). ``method = "stanley"``: at the front
    axle, ``delta_fb = (path heading - course) + atan(-stanley_gain * e / (soft_speed + vx))``
    with ``course`` the front axle's direction of travel (yaw plus the axle's slip angle
    atan((vy + a r) / vx), so that a steady turn needs no cross-track error), plus the
    path's curvature ``k`` as feedforward, taken ``feedforward_preview * vx`` ahead of the
    front axle (``feedforward_preview`` [s] makes up for the lag of the car's yaw response).

    Either way the curvature becomes a steer angle with the car's steady-state steer
    characteristic, ``delta = atan(L k) + understeer_gradient * vx^2 * k`` (linear bicycle:
    delta = L / R + K a_y, a_y = vx^2 k), so the gains scale with speed: the preview distance
    grows with speed (pure pursuit), the cross-track gain falls as 1 / speed (Stanley), and
    the understeer term grows with speed squared. ``integral_gain`` [rad per m s] adds
    ``-integral_gain * integral(e dt)`` (e at the rear axle, pure pursuit, or front axle,
    Stanley) to remove the steady offset on a circle. The result is clipped to ``max_steer``
    and to ``rate_limit`` [rad/s].

    Gains (defaults; tuned on the sedan, vehicle/presets/sedan.toml): pure pursuit
    preview_time 0.6 s with min_preview 5 m (at 80 km/h a 13 m preview); Stanley
    stanley_gain 2.0 (m/s per m of cross-track error: at 80 km/h 0.09 rad of steer per m)
    with soft_speed 1 m/s and feedforward_preview 0.05 s. Stanley tracks a lane change
    more closely (ISO 3888: 0.1 to 0.2 m at 80 km/h, against 0.4 m or more for pure pursuit,
    which cuts corners); pure pursuit with integral_gain 0.05 holds a circle to 1 cm
    (ISO 4138). ``wheelbase`` and ``cg_to_rear`` [m] locate the axles from the sprung CG;
    :meth:`for_vehicle` takes them (and the understeer gradient) from the car's parameters.
    """

    path: ReferencePath
    wheelbase: float = 2.6
    cg_to_rear: float = 1.4
    method: str = "pure_pursuit"
    preview_time: float = 0.6
    min_preview: float = 5.0
    understeer_gradient: float = 0.0
    stanley_gain: float = 2.0
    soft_speed: float = 1.0
    feedforward_preview: float = 0.05
    integral_gain: float = 0.0
    max_steer: float = 0.6
    rate_limit: float = math.inf

    def __post_init__(self):
        if self.method not in ("pure_pursuit", "stanley"):
            raise ValueError(f"path follower method = {self.method!r}: use 'pure_pursuit' or "
                             "'stanley'")
        for name in ("preview_time", "min_preview", "wheelbase", "max_steer"):
            if not getattr(self, name) > 0:
                raise ValueError(f"path follower {name} = {getattr(self, name)} must be > 0")
        self.reset()

    @classmethod
    def for_vehicle(cls, params, path: ReferencePath, tyre=None, **kw) -> "PathFollower":
        """A follower with the axle positions, understeer gradient (vehicle.derived) and
        steer limit of the car ``params``; ``kw`` sets any other field."""
        from vehicle.derived import derive

        kw.setdefault("understeer_gradient", max(derive(params, tyre).understeer_gradient, 0.0))
        kw.setdefault("max_steer", params["steering.max_road_wheel_angle"])
        return cls(path, wheelbase=params.wheelbase, cg_to_rear=params.b, **kw)

    def reset(self) -> None:
        self._hint = None
        self._integral = 0.0
        self._t = None
        self._last = 0.0
        self.last_error = 0.0

    def _steer_of(self, k: float, v: float) -> float:
        return math.atan(self.wheelbase * k) + self.understeer_gradient * v * v * k

    def steer(self, t: float, obs: dict) -> float:
        dt = max(t - obs["t"], 0.0)
        yaw = obs["yaw"] + obs["yaw_rate"] * dt
        c, s_ = math.cos(obs["yaw"]), math.sin(obs["yaw"])
        x = obs["x"] + (c * obs["vx"] - s_ * obs["vy"]) * dt
        y = obs["y"] + (s_ * obs["vx"] + c * obs["vy"]) * dt
        v = max(obs["vx"], 0.0)
        vy, r = obs["vy"], obs["yaw_rate"]
        ch, sh = math.cos(yaw), math.sin(yaw)
        if self.method == "pure_pursuit":
            b = self.cg_to_rear
            px, py = x - b * ch, y - b * sh
            s, e, _, _ = self.path.project(px, py, self._hint)
            D = max(self.min_preview, self.preview_time * v)
            tx, ty, _, _ = self.path.point(s + D)
            dist = math.hypot(tx - px, ty - py)
            # bearing from the rear axle's direction of travel (its heading plus its slip)
            course = yaw + (math.atan2(vy - b * r, v) if v > 1.0 else 0.0)
            eta = _wrap(math.atan2(ty - py, tx - px) - course)
            delta = self._steer_of(2.0 * math.sin(eta) / max(dist, 1e-6), v)
        else:
            a = self.wheelbase - self.cg_to_rear
            px, py = x + a * ch, y + a * sh
            s, e, h, k = self.path.project(px, py, self._hint)
            if self.feedforward_preview > 0:
                k = self.path.point(s + self.feedforward_preview * v)[3]
            # heading error of the front axle's direction of travel (heading plus its slip)
            course = yaw + (math.atan2(vy + a * r, v) if v > 1.0 else 0.0)
            delta = (_wrap(h - course) + math.atan2(-self.stanley_gain * e, self.soft_speed + v)
                     + self._steer_of(k, v))
        self._hint = s
        self.last_error = e
        if self._t is not None:
            self._integral += e * (t - self._t)
        delta -= self.integral_gain * self._integral
        delta = min(max(delta, -self.max_steer), self.max_steer)
        if self._t is not None and math.isfinite(self.rate_limit):
            step = self.rate_limit * (t - self._t)
            delta = min(max(delta, self._last - step), self._last + step)
        self._t, self._last = t, delta
        return delta
