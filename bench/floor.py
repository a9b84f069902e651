"""The reference floor of every benchmark in bench/: the bare floor car's ``mj_step``.

bench/floor_car.xml is the sedan's mechanism and nothing else (free chassis, four suspension
slides, two steer hinges, four spin hinges; no constraints, contacts, actuators or callback).
A bench prints each of its figures as a ratio to this floor measured in the same run:

    rounds = Rounds(n_rounds)              # interleaved: floor, figure A, figure B, floor, ...
    for _ in rounds:
        rounds.add("floor", floor_step_seconds(steps))
        rounds.add("A", measure_a())
    rounds.ratio("A")                      # median over the rounds of A / floor (same round)

Each round measures the floor next to the figures, so a drift of the machine's speed (other
jobs on the shared cores) touches both alike; the reported ratio is the median over the
rounds of the per-round ratio, the reported absolute time the median of the figure's rounds.
"""
from __future__ import annotations

import time
from pathlib import Path

import mujoco
import numpy as np

FLOOR_XML = Path(__file__).with_name("floor_car.xml")
_MODEL: list = []


def floor_model() -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The compiled floor car (compiled once per process) and a fresh MjData."""
    if not _MODEL:
        _MODEL.append(mujoco.MjModel.from_xml_path(str(FLOOR_XML)))
    m = _MODEL[0]
    return m, mujoco.MjData(m)


def floor_step_seconds(steps: int = 5000) -> float:
    """Wall seconds per ``mj_step`` of the floor car, from its design state at 20 m/s."""
    m, d = floor_model()
    d.qvel[0] = 20.0
    mujoco.mj_step(m, d, nstep=50)
    t0 = time.perf_counter()
    mujoco.mj_step(m, d, nstep=steps)
    return (time.perf_counter() - t0) / steps


class Rounds:
    """Interleaved measurement rounds: ``for _ in Rounds(n)``, then ``add`` per figure."""

    def __init__(self, n: int):
        self.n = n
        self.values: dict[str, list[list[float]]] = {}
        self._round = -1

    def __iter__(self):
        for k in range(self.n):
            self._round = k
            yield k

    def add(self, key: str, seconds: float) -> None:
        rows = self.values.setdefault(key, [[] for _ in range(self.n)])
        rows[self._round].append(seconds)

    def _per_round(self, key: str) -> np.ndarray:
        return np.array([min(r) if r else np.nan for r in self.values[key]])

    def seconds(self, key: str) -> float:
        """Median over the rounds (best within a round) of ``key``'s time."""
        return float(np.nanmedian(self._per_round(key)))

    def ratio(self, key: str, floor: str = "floor") -> float:
        """Median over the rounds of ``key`` / ``floor`` measured in the same round."""
        return float(np.nanmedian(self._per_round(key) / self._per_round(floor)))


def header(rounds: Rounds, steps: int | None = None) -> str:
    us = rounds.seconds("floor") * 1e6
    return (f"floor: bench/floor_car.xml mj_step {us:.2f} us/step ({1e-3 / (us * 1e-6):.0f} x "
            f"real time at 1 ms); ratios are medians over {rounds.n} interleaved rounds of "
            "figure / floor measured in the same round")
