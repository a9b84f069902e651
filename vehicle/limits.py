"""Caps that keep a run within the machine, checked before any work starts.

* Timestep floor: :func:`min_timestep` = 1 / (:data:`STEPS_PER_PERIOD` * f_max), with f_max the
  car's fastest natural mode (:func:`fastest_mode_hz`: an unsprung mass on its spring, tyre and
  bump stop in parallel, the stiffest corner; the sedan's wheel hop on the stops is 17 Hz,
  a floor of 5.7 us). A finer step gains no accuracy and only takes longer; 1e-9 s would need
  a billion steps per second simulated.
* Step count: duration / timestep <= :data:`MAX_STEPS` (1e8 steps: about an hour of computing
  at the car's ~30 us per step).
* Output size: the samples (duration / output interval + 1) times the cars, at
  :data:`BYTES_PER_SAMPLE` each in memory (recorded states, channels, the files' copies),
  at most :func:`max_run_bytes` (2 GiB, or half the machine's memory if that is less).
* Sweep cases: at most :data:`MAX_CASES`, counted before the grid is built.

The ceiling of the timestep (stability) is another stream's (vehicle/stability.py); the
heightfield cap lives with the road (vehicle.road.MAX_CELLS), the input-file cap with the
readers (vehicle.userio.MAX_INPUT_BYTES).
"""
from __future__ import annotations

import math
import os

from vehicle.tyres import make_tyre
from vehicle.userio import InputError

STEPS_PER_PERIOD = 10_000
MAX_STEPS = 100_000_000
#: Memory per output sample per car [bytes]: ~150 recorded doubles (26 kernel outputs per
#: wheel, the states), ~80 channels, their table for the files, with a margin for linkage
#: cars (more joints).
BYTES_PER_SAMPLE = 4096
MAX_RUN_BYTES = 2 * 1024 ** 3
MAX_CASES = 100_000
MAX_TIMESTEP = 0.01  # s, the tyre dynamics' ceiling (vehicle.simulate)


class RunSizeError(InputError):
    """A run too large (or too finely stepped) for the machine; the message says which cap."""


def check_run(duration: float, timestep: float, output_interval: float, n_cars: int = 1,
              params=None, tyre=None) -> None:
    """:func:`run_problem` as a RunSizeError (also for a duration, timestep or interval that
    is not a positive finite number)."""
    for name, v in (("duration", duration), ("timestep", timestep),
                    ("output interval", output_interval)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v < math.inf:
            raise RunSizeError(f"{name} = {v!r:.40} must be a positive finite number [s]")
    problem = run_problem(duration, timestep, output_interval, n_cars, params, tyre)
    if problem:
        raise RunSizeError(problem)


def max_run_bytes() -> int:
    """The memory a run may take: :data:`MAX_RUN_BYTES` or half the machine's, the smaller."""
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        total = 2 * MAX_RUN_BYTES
    return int(min(MAX_RUN_BYTES, total // 2))


def fastest_mode_hz(params, tyre=None) -> float:
    """The highest natural frequency of the car's corners [Hz]: sqrt((k_spring + k_tyre +
    k_stop) / m_unsprung) / 2 pi over both axles (the wheel hop with the bump stop engaged)."""
    if tyre is None:
        tyre = make_tyre(params)
    kt = float(tyre.vertical_stiffness)
    f = 0.0
    for ax in params.axles:
        k = ax.spring_rate + kt + ax.bump_stop_rate
        f = max(f, math.sqrt(k / ax.unsprung_mass) / (2 * math.pi))
    return f


def min_timestep(params, tyre=None) -> float:
    """The finest useful timestep of the car [s] (module docstring)."""
    return 1.0 / (STEPS_PER_PERIOD * fastest_mode_hz(params, tyre))


def run_problem(duration: float, timestep: float, output_interval: float, n_cars: int = 1,
                params=None, tyre=None, names=("duration", "timestep", "output interval")
                ) -> str | None:
    """What is wrong with running ``n_cars`` for ``duration`` [s] at ``timestep`` with
    samples every ``output_interval``, or None. ``params`` (with ``tyre``) adds the car's
    timestep floor; ``names`` are the three quantities' names in messages."""
    n_dur, n_dt, n_out = names
    if params is not None:
        floor = min_timestep(params, tyre)
        if timestep < floor * (1 - 1e-9):
            return (f"{n_dt} = {timestep:g} s is below the car's floor of {floor:.3g} s "
                    f"({STEPS_PER_PERIOD} steps per period of its fastest mode, "
                    f"{fastest_mode_hz(params, tyre):.3g} Hz); a finer step gains nothing")
    steps = duration / timestep
    if steps > MAX_STEPS:
        return (f"{n_dur} / {n_dt} = {duration:g} s / {timestep:g} s = {steps:.3g} steps, "
                f"over the cap of {MAX_STEPS:.0e} steps (about an hour of computing): shorten "
                "the run or lengthen the timestep")
    samples = duration / max(output_interval, timestep) + 1
    need = samples * n_cars * BYTES_PER_SAMPLE
    cap = max_run_bytes()
    if need > cap:
        return (f"{samples:.3g} output samples{f' x {n_cars} cars' if n_cars > 1 else ''} "
                f"({n_dur} {duration:g} s, {n_out} {output_interval:g} s) need about "
                f"{_size(need)} of memory and files, over the cap of {_size(cap)}: lengthen "
                "the output interval or shorten the run")
    return None


def _size(n: float) -> str:
    for unit in ("bytes", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g} PiB"  # pragma: no cover


__all__ = ["RunSizeError", "check_run", "min_timestep", "fastest_mode_hz", "run_problem", "max_run_bytes", "MAX_STEPS",
           "MAX_CASES", "BYTES_PER_SAMPLE", "STEPS_PER_PERIOD", "MAX_TIMESTEP"]
