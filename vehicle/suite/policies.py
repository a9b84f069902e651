"""Policies for the suite's environments, and scoring.

:class:`DriverPolicy` runs one of the project's drivers (vehicle.drivers.Driver: a path
follower, a PI speed controller, ...) as a policy: every control step it gives the driver
the observation a Simulation gives it (VehiclePhysics.driver_observation) and asks for the
command at the end of the step, which the environment then ramps to -- the same timing as
``Simulation.run`` with the driver at the task's control rate. ``task.shipped_driver``
is the baseline; :func:`episode_return` scores any policy.
"""
from __future__ import annotations

import numpy as np


class DriverPolicy:
    """``policy(time_step) -> action`` from a vehicle.drivers.Driver (module docstring)."""

    def __init__(self, env, driver):
        self.env, self.driver = env, driver
        self._t_reset = None

    def __call__(self, time_step) -> np.ndarray:
        physics, task = self.env.physics, self.env.task
        if time_step.first():
            ci = physics.simulation.car_index[0]
            self.driver.reset(ci.mass, ci.tyre.unloaded_radius)
        t_next = physics.time() + self.env.control_timestep()
        steer, drive, brake = self.driver.command(t_next, physics.driver_observation())
        return task.action_from_command(physics, steer, drive, brake)


def shipped_policy(env) -> DriverPolicy:
    """The task's own driver (``task.shipped_driver``) as a policy."""
    return DriverPolicy(env, env.task.shipped_driver(env.physics))


def random_policy(env, seed: int = 0):
    """Uniform random actions within the action spec."""
    spec = env.action_spec()
    rng = np.random.RandomState(seed)
    return lambda time_step: rng.uniform(spec.minimum, spec.maximum)


def episode_return(env, policy, max_steps: int | None = None) -> dict:
    """Run one episode of ``policy`` from ``env.reset()``: its ``return`` (sum of rewards),
    ``steps``, ``discount`` of the last step (0: failed) and ``rewards``. The tyre callback
    is held for the episode (VehiclePhysics.callback_held), not installed per step."""
    rewards = []
    with env.physics.callback_held():
        ts = env.reset()
        while not ts.last() and (max_steps is None or len(rewards) < max_steps):
            ts = env.step(policy(ts))
            rewards.append(ts.reward)
    return {"return": float(np.sum(rewards)), "steps": len(rewards),
            "discount": None if not ts.last() else float(ts.discount),
            "rewards": np.asarray(rewards)}
