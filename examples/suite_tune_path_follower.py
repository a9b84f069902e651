"""Tune a path follower on the suite's ``path_following`` task by random search, and beat
the shipped driver.

The task (vehicle.suite.tasks): follow a 6 m double curve at 108 km/h, 0.75 g at its
peaks, rewarded for tracking and for holding the speed. The shipped driver is the
project's Stanley path follower with its default gains (vehicle.drivers.PathFollower:
stanley_gain 2, feedforward_preview 0.05 s) and a PI speed controller. Here the same
follower's gains -- stanley_gain, feedforward_preview, soft_speed -- are tuned by a
(1+1) random search: each trial perturbs the best gains so far (log-normal steps that
shrink as the search goes on) and is kept if its episode return is higher.

    .venv/bin/python examples/suite_tune_path_follower.py --budget 20

prints the shipped driver's return, each trial and the best gains.
"""
from __future__ import annotations

import argparse
import math

import numpy as np

from vehicle import suite
from vehicle.drivers import Constant, Driver, PathFollower, SpeedPI
from vehicle.suite.policies import DriverPolicy, episode_return, shipped_policy

#: the tuned gains, their shipped values (PathFollower's defaults) and their ranges
GAINS = {"stanley_gain": (2.0, 0.3, 10.0), "feedforward_preview": (0.05, 0.0, 0.4),
         "soft_speed": (1.0, 0.1, 10.0)}


def follower_policy(env, gains: dict) -> DriverPolicy:
    """The shipped driver with other path-follower gains."""
    task = env.task
    steering = PathFollower.for_vehicle(env.physics.params, task.path, method="stanley",
                                        **gains)
    return DriverPolicy(env, Driver(steering, SpeedPI(Constant(task.start_speed))))


def _perturb(gains: dict, rng: np.random.RandomState, sigma: float) -> dict:
    out = {}
    for name, (_, lo, hi) in GAINS.items():
        v = gains[name]
        v = v * math.exp(sigma * rng.randn()) if name != "feedforward_preview" else \
            v + 0.1 * sigma * rng.randn()
        out[name] = min(max(v, lo), hi)
    return out


def tune(budget: int = 20, seed: int = 0, time_limit: float | None = None,
         verbose: bool = True) -> dict:
    """Random search of ``budget`` trials on the episode of task seed ``seed``; returns the
    shipped and best returns, the best gains and every trial."""
    env_kw = {"time_limit": time_limit} if time_limit else None
    env = suite.load("path_following", random=seed, environment_kwargs=env_kw)

    def score(policy) -> float:
        env.task.random.seed(seed)      # every trial drives the same episode
        return episode_return(env, policy)["return"]

    shipped = score(shipped_policy(env))
    best = {name: v[0] for name, v in GAINS.items()}
    best_score = start = score(follower_policy(env, best))
    if verbose:
        print(f"shipped driver: return {shipped:.2f}")
    rng = np.random.RandomState(seed)
    trials = []
    for k in range(budget):
        sigma = 0.5 * (1.0 - k / max(budget, 1)) + 0.1
        cand = _perturb(best, rng, sigma)
        s = score(follower_policy(env, cand))
        trials.append({"gains": cand, "return": s})
        if s > best_score:
            best, best_score = cand, s
        if verbose:
            print(f"trial {k + 1:3d}: return {s:8.2f}  best {best_score:8.2f}  " +
                  ", ".join(f"{n} {v:.3g}" for n, v in cand.items()))
    if verbose:
        print(f"best: return {best_score:.2f} ({best_score / shipped - 1:+.1%} on the "
              "shipped driver) with " + ", ".join(f"{n} = {v:.3g}" for n, v in best.items()))
    return {"shipped": shipped, "start": start, "best": best_score, "gains": best,
            "trials": trials}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=int, default=20, help="number of trials (default 20)")
    ap.add_argument("--seed", type=int, default=0, help="task and search seed (default 0)")
    ap.add_argument("--time-limit", type=float, default=None,
                    help="episode length [s] (default: the task's, 15 s)")
    args = ap.parse_args(argv)
    tune(args.budget, args.seed, args.time_limit)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
