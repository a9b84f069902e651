"""The vehicle tasks: ISO 3888-1 lane change, path following at speed, speed tracking over
humps, the split hump. Shared parts (action, start, path and comfort observations):
vehicle.suite.base. Rewards per control step lie in [0, 1] (products of
base.tolerance factors, dm_control's Gaussian tolerance).

``lane_change`` (scenarios/iso3888_1_80kmh.toml: its road, course, speed and driver)
    Through the ISO 3888-1 cones at 80 km/h (vehicle.manoeuvres.iso3888: the track for the
    car's width and its designed reference line). Reward: tracking of the reference line
    (1 on it, 0.1 at 0.5 m off, Gaussian) times speed holding (1 within 1 m/s of the entry
    speed, 0.1 at 6 m/s off) times cone clearance (1 while the body keeps 0.1 m from every
    cone, 0.1 when it touches one). A cone strike by the body footprint
    (iso3888.clearances) ends the episode with discount 0; leaving the track 10 m past its
    exit ends it with discount 1. Control at 50 Hz.

``path_following`` (a 6 m wide double curve, repeated, at 108 km/h)
    The line y = 3 (1 - cos(2 pi (x - 30) / 120)) m beyond a 30 m run-in, three periods:
    peak curvature 3 (2 pi / 120)^2 = 8.2e-3 1/m, a lateral acceleration of 0.75 g at 30 m/s
    (the sedan's tyres well beyond their linear range).
    Reward: tracking (1 within 0.1 m, 0.1 at 1.1 m) times speed holding (as above). More
    than 2.5 m off the line ends the episode with discount 0. Control at 50 Hz.

``hump_speed`` (three round-top humps 3.7 m x 75 mm across the road, 30 km/h)
    The hump of scenarios/hump_round_top_30kmh.toml at x = 15, 40 and 65 m. Reward: speed
    tracking of 30 km/h (1 within 0.5 m/s, 0.1 at 3.5 m/s off) times ride comfort, the
    running ISO 2631-1 a_v at the driver's seat (base.SeatComfort: 1 below 0.315 m/s^2,
    0.1 at 1 m/s^2) -- slowing for a hump trades one for the other. More than 2 m off the
    centre line ends the episode with discount 0. Control at 100 Hz.

``split_hump`` (scenarios/hump_split_20kmh.toml: the round-top hump under the left track)
    As hump_speed at the scenario's 20 km/h, the comfort term seeing the roll the one-sided
    hump excites (the lateral seat acceleration, Wd), times lane keeping (1 within 0.2 m of
    the centre line, 0.1 at 1.2 m).

Each task's ``shipped_driver`` is the project's own driver for it (the scenario's, or a
Stanley path follower with a PI speed controller), the baseline a policy is scored against
(vehicle.suite.policies).
"""
from __future__ import annotations

import math

import numpy as np
from dm_env import specs

from vehicle.drivers import Constant, Driver, PathFollower, Polyline, SpeedPI
from vehicle.manoeuvres import iso3888
from vehicle.road import Feature, Road
from vehicle.suite.base import (COMFORT_BOUND, COMFORT_MARGIN, PathTracker, SeatComfort,
                                VehicleTask, car_observation_spec, car_observations,
                                tolerance)

CONE_BOUND = 0.1        # m: the cone factor is 1 at this clearance or more, 0.1 touching
SPEED_BOUND, SPEED_MARGIN = 1.0, 5.0       # m/s: speed factor 1 within, 0.1 at bound + margin


def _spec(n, name):
    return specs.Array((n,), np.float64, name=name)


def _speed_factor(v: float, target: float, bound: float = SPEED_BOUND,
                  margin: float = SPEED_MARGIN) -> float:
    return tolerance(v - target, -bound, bound, margin)


class _PathTask(VehicleTask):
    """Follow ``path`` at ``start_speed``; reward = tracking x speed holding."""

    track_bound = 0.1        # m, tracking factor 1 within
    track_margin = 0.5       # m, 0.1 at bound + margin
    off_course = math.inf    # m, |e| beyond this fails the episode

    def __init__(self, path, speed: float, random=None):
        super().__init__(random=random)
        self.path = path
        self.start_speed = float(speed)
        self.tracker = PathTracker(path)

    def initialize_episode(self, physics):
        super().initialize_episode(physics)
        self.tracker.reset()
        self.tracker.update(physics)

    def after_step(self, physics):
        _, e, _ = self.tracker.update(physics)
        if abs(e) > self.off_course:
            self.failed = True

    def get_observation(self, physics):
        obs = car_observations(physics)
        obs["speed_error"] = np.array([physics.forward_velocity() - self.start_speed])
        obs["path_offset"] = np.array([self.tracker.e, self.tracker.heading_error])
        obs["path_preview"] = self.tracker.preview().ravel()
        return obs

    def observation_spec(self, physics):
        spec = car_observation_spec()
        spec.update(speed_error=_spec(1, "speed_error"), path_offset=_spec(2, "path_offset"),
                    path_preview=_spec(2 * len(self.tracker.distances), "path_preview"))
        return spec

    def reward(self, physics):
        track = tolerance(self.tracker.e, -self.track_bound, self.track_bound,
                          self.track_margin)
        return track * _speed_factor(physics.forward_velocity(), self.start_speed)

    def shipped_driver(self, physics):
        return Driver(PathFollower.for_vehicle(physics.params, self.path, method="stanley"),
                      SpeedPI(Constant(self.start_speed)))


class LaneChange(_PathTask):
    """ISO 3888-1 double lane change (module docstring)."""

    control_timestep = 0.02
    track_bound = 0.0
    scenario = "iso3888_1_80kmh"

    def __init__(self, scenario, params, random=None):
        g = params.raw["geometry"]
        self.track = iso3888.track_for(scenario.course_spec, g["body_width"],
                                       g["body_length"], 0.5 * (params.a - params.b))
        super().__init__(self.track.reference_line(), scenario.initial_speed, random)
        self._scenario = scenario
        self._cones = np.asarray(self.track.cones())
        self._footprint = (g["body_length"], g["body_width"], 0.5 * (params.a - params.b))
        self.clearance = math.inf

    def initialize_episode(self, physics):
        super().initialize_episode(physics)
        self.clearance = self._clearance(physics)

    def _clearance(self, physics) -> float:
        """Smallest distance [m] of the body footprint to a cone within 8 m along x."""
        x, y = physics._raw.qpos[physics._q:physics._q + 2]
        near = self._cones[np.abs(self._cones[:, 0] - x) < 8.0]
        if not len(near):
            return 8.0
        L, w, xo = self._footprint
        return min(8.0, float(iso3888.clearances(x, y, physics.yaw(), near, L, w, xo,
                                                 self.track.cone_radius).min()))

    def after_step(self, physics):
        super().after_step(physics)
        self.clearance = self._clearance(physics)
        if self.clearance < 0.0:
            self.failed = True

    def get_termination(self, physics):
        if self.failed or physics.implausible is not None:
            return 0.0
        if physics._raw.qpos[physics._q] > self.track.exit_x + 10.0:
            return 1.0
        return None

    def reward(self, physics):
        return super().reward(physics) * tolerance(self.clearance, CONE_BOUND, math.inf,
                                                   CONE_BOUND)

    def get_observation(self, physics):
        obs = super().get_observation(physics)
        obs["cone_clearance"] = np.array([self.clearance])
        return obs

    def observation_spec(self, physics):
        spec = super().observation_spec(physics)
        spec["cone_clearance"] = _spec(1, "cone_clearance")
        return spec

    def shipped_driver(self, physics):
        return self._scenario.driver(physics.params)


def following_path(amplitude: float = 3.0, wavelength: float = 120.0, run_in: float = 30.0,
                   periods: int = 3) -> Polyline:
    """The path_following line (module docstring), sampled every 0.25 m."""
    x_end = run_in + periods * wavelength

    def y(x):
        u = x - run_in
        return 0.0 if u <= 0 else amplitude * (1 - math.cos(2 * math.pi * u / wavelength))

    return Polyline.from_function(y, -20.0, x_end + 200.0, 0.25)


class PathFollowing(_PathTask):
    """Path following at speed (module docstring)."""

    control_timestep = 0.02
    track_margin = 1.0
    off_course = 2.5


class _RideTask(VehicleTask):
    """Hold ``speed`` along y = 0 over the road's humps; reward = speed x comfort (x lane
    keeping when ``lane_bound`` is set)."""

    control_timestep = 0.01
    start_spread = (0.05, 0.005, 0.02)
    speed_bound, speed_margin = 0.5, 3.0
    lane_bound, lane_margin = None, 1.0
    off_course = 2.0

    def __init__(self, road: Road, speed: float, random=None):
        super().__init__(random=random)
        self.road = road
        self.start_speed = float(speed)
        self.comfort = SeatComfort(self.control_timestep)
        self._humps = np.array(sorted((f.x_start, f.x_end, f.height) for f in road.features))
        # the centre line, in 0.5 m segments (the tracker's windowed search)
        self.path = Polyline.from_function(lambda x: 0.0, -50.0, 500.0, 0.5)
        self.tracker = PathTracker(self.path, distances=())

    def initialize_episode(self, physics):
        super().initialize_episode(physics)
        self.comfort.reset(physics)
        self.tracker.reset()
        self.tracker.update(physics)

    def after_step(self, physics):
        self.comfort.update(physics)
        _, e, _ = self.tracker.update(physics)
        if abs(e) > self.off_course:
            self.failed = True

    def _next_hump(self, x: float) -> tuple[float, float]:
        ahead = self._humps[self._humps[:, 1] > x]
        if not len(ahead):
            return 100.0, 0.0
        return min(float(ahead[0, 0] - x), 100.0), float(ahead[0, 2])

    def get_observation(self, physics):
        obs = car_observations(physics)
        obs["speed_error"] = np.array([physics.forward_velocity() - self.start_speed])
        obs["path_offset"] = np.array([self.tracker.e, self.tracker.heading_error])
        obs["next_hump"] = np.array(self._next_hump(physics._raw.qpos[physics._q]))
        obs["seat_a_v"] = np.array([self.comfort.a_v])
        return obs

    def observation_spec(self, physics):
        spec = car_observation_spec()
        spec.update(speed_error=_spec(1, "speed_error"), path_offset=_spec(2, "path_offset"),
                    next_hump=_spec(2, "next_hump"), seat_a_v=_spec(1, "seat_a_v"))
        return spec

    def reward(self, physics):
        r = _speed_factor(physics.forward_velocity(), self.start_speed, self.speed_bound,
                          self.speed_margin)
        r *= tolerance(self.comfort.a_v, 0.0, COMFORT_BOUND, COMFORT_MARGIN)
        if self.lane_bound is not None:
            r *= tolerance(self.tracker.e, -self.lane_bound, self.lane_bound,
                           self.lane_margin)
        return r

    def shipped_driver(self, physics):
        return self._scenario.driver(physics.params)


class HumpSpeed(_RideTask):
    """Speed tracking over three humps (module docstring)."""

    scenario = "hump_round_top_30kmh"
    hump_x = (15.0, 40.0, 65.0)

    def __init__(self, scenario, params, random=None):
        f = scenario.road.features[0]
        feats = tuple(Feature(f.type, x, f.length, f.height, f.ramp_length, f.y_min, f.y_max,
                              f.edge_ramp) for x in self.hump_x)
        road = Road(features=feats, grade=scenario.road.grade,
                    friction=scenario.road.friction, width=scenario.road.width,
                    tolerance=scenario.road.tolerance, length=scenario.road.length)
        super().__init__(road, scenario.initial_speed, random)
        self._scenario = scenario


class SplitHump(_RideTask):
    """The split hump under the left track (module docstring)."""

    scenario = "hump_split_20kmh"
    lane_bound = 0.2

    def __init__(self, scenario, params, random=None):
        super().__init__(scenario.road, scenario.initial_speed, random)
        self._scenario = scenario
