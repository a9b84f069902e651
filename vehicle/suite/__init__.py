"""A dm_control suite of vehicle tasks.

    from vehicle import suite
    env = suite.load("lane_change")            # a dm_control.rl.control.Environment
    ts = env.reset()
    while not ts.last():
        ts = env.step(policy(ts.observation))  # action: steer, drive, brake (normalised)

``suite.ALL_TASKS`` names the tasks (vehicle.suite.tasks describes each, its observation,
reward and termination); the physics is vehicle.suite.physics.VehiclePhysics (named
accessors, the tyre callback, drawing); the action and the episode start are
vehicle.suite.base's; vehicle.suite.policies runs the project's own drivers as policies
(the baseline scores). docs/suite.md is the user's page.
"""
from __future__ import annotations

from dm_control.rl import control

from vehicle.suite import tasks
from vehicle.suite.physics import VehiclePhysics

_LOADERS: dict = {}


def _register(name: str, time_limit: float):
    def wrap(fn):
        fn.time_limit = time_limit
        _LOADERS[name] = fn
        return fn
    return wrap


def _car(scenario, vehicle, overrides):
    """The car: the scenario's own, a preset name or VehicleParams, with ``overrides``."""
    from vehicle.params import load_preset

    if vehicle is None:
        params = scenario.vehicle()
    elif isinstance(vehicle, str):
        params = load_preset(vehicle)
    else:
        params = vehicle
    return params.with_overrides(overrides) if overrides else params


def _scenario(name: str):
    from vehicle.scenario import load_scenario

    return load_scenario(name)


def _environment(physics, task, time_limit, environment_kwargs):
    physics.raise_on_implausible = False     # the task ends the episode (vehicle.suite.base)
    kw = {"time_limit": time_limit, "control_timestep": task.control_timestep}
    kw.update(environment_kwargs or {})
    return control.Environment(physics, task, **kw)


@_register("lane_change", time_limit=9.0)
def lane_change(vehicle=None, overrides=None, random=None, environment_kwargs=None):
    """ISO 3888-1 double lane change at 80 km/h (vehicle.suite.tasks)."""
    sc = _scenario(tasks.LaneChange.scenario)
    params = _car(sc, vehicle, overrides)
    task = tasks.LaneChange(sc, params, random=random)
    physics = VehiclePhysics.build(params, sc.road, sc.timestep, cones=task.track.cones())
    return _environment(physics, task, lane_change.time_limit, environment_kwargs)


@_register("path_following", time_limit=15.0)
def path_following(vehicle="sedan", overrides=None, random=None, environment_kwargs=None,
                   speed: float = 30.0):
    """Path following at ``speed`` [m/s] (vehicle.suite.tasks)."""
    from vehicle.road import Road

    params = _car(None, vehicle, overrides)
    task = tasks.PathFollowing(tasks.following_path(), speed, random=random)
    physics = VehiclePhysics.build(params, Road(), 0.001)
    return _environment(physics, task, path_following.time_limit, environment_kwargs)


@_register("hump_speed", time_limit=9.0)
def hump_speed(vehicle=None, overrides=None, random=None, environment_kwargs=None):
    """Speed tracking over three round-top humps at 30 km/h (vehicle.suite.tasks)."""
    sc = _scenario(tasks.HumpSpeed.scenario)
    params = _car(sc, vehicle, overrides)
    task = tasks.HumpSpeed(sc, params, random=random)
    physics = VehiclePhysics.build(params, task.road, sc.timestep)
    return _environment(physics, task, hump_speed.time_limit, environment_kwargs)


@_register("split_hump", time_limit=6.0)
def split_hump(vehicle=None, overrides=None, random=None, environment_kwargs=None):
    """The split hump under the left track at 20 km/h (vehicle.suite.tasks)."""
    sc = _scenario(tasks.SplitHump.scenario)
    params = _car(sc, vehicle, overrides)
    task = tasks.SplitHump(sc, params, random=random)
    physics = VehiclePhysics.build(params, task.road, sc.timestep)
    return _environment(physics, task, split_hump.time_limit, environment_kwargs)


#: every registered task, by name
ALL_TASKS: tuple[str, ...] = tuple(_LOADERS)


def load(task_name: str, task_kwargs: dict | None = None,
         environment_kwargs: dict | None = None, **kwargs) -> control.Environment:
    """The environment of ``task_name`` (one of ALL_TASKS). ``task_kwargs`` (or keyword
    arguments) go to the task's loader: ``vehicle`` (preset name or VehicleParams),
    ``overrides`` (vehicle keys), ``random`` (seed); ``environment_kwargs`` to
    dm_control's Environment (e.g. ``time_limit``, ``flat_observation``)."""
    if task_name not in _LOADERS:
        raise ValueError(f"suite task {task_name!r:.60}: valid tasks are "
                         f"{', '.join(ALL_TASKS)}")
    kw = dict(task_kwargs or {})
    kw.update(kwargs)
    return _LOADERS[task_name](environment_kwargs=environment_kwargs, **kw)


__all__ = ["ALL_TASKS", "VehiclePhysics", "load", "lane_change", "path_following",
           "hump_speed", "split_hump"]
