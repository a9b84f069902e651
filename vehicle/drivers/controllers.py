"""Controllers: what turns a profile or a path into the driver's commands.

:class:`Steering` (an open-loop profile at the road wheels or the steering wheel, with a
rate limit), :class:`PathFollower` (pure pursuit or Stanley along a reference path),
:class:`SpeedPI` (a speed target through drive and brake torque), :class:`OpenLoopTorque`,
:class:`Release` (pedals released from a time or a distance on) and :class:`Driver` (one
steering and one longitudinal controller; ``command(t, obs)`` -> (steer, drive, brake)).
Signs and sampling: vehicle.drivers.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from vehicle.derived import derive
from vehicle.drivers.paths import ReferencePath, _wrap
from vehicle.drivers.profiles import Constant, Profile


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


__all__ = ["Steering", "SpeedPI", "OpenLoopTorque", "Release", "Driver", "cruise", "PathFollower"]
