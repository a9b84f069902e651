"""Open-loop profiles of time: constant, step, ramp, sine, sine with dwell, a table (from
CSV), scaled copies. A profile is called with the time [s] and gives the value (steer [rad],
torque [N m], speed [m/s], whatever its user reads), SI units; signs: vehicle.conventions.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vehicle.userio import InputError, read_text, token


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


__all__ = ["Profile", "Constant", "Step", "Ramp", "Sine", "SineWithDwell", "Table", "Scaled"]
