"""Plain functions of channel arrays: peaks, values at a time, crossing times, steady values,
straight-line fits and gradients, step-response times, stopping distance, mean fully
developed deceleration (signs and units: vehicle.results).

Each is checked on synthetic signals whose answer is known (tests/test_metrics*.py). The
standard manoeuvre metrics are built on them (vehicle.manoeuvres); the summary of a run is
vehicle.metrics. Nothing here knows a scenario or a model.
"""
from __future__ import annotations

import math

import numpy as np


def peak_abs(x: np.ndarray) -> float:
    return float(np.max(np.abs(x))) if len(x) else float("nan")


# ------------------------------------------------------------------------ signal helpers --
def x_window(x: np.ndarray, x_from: float | None, x_to: float | None) -> np.ndarray:
    """Boolean mask of the samples with x_from <= x <= x_to (None: unbounded on that side)."""
    sel = np.ones(len(x), bool)
    if x_from is not None:
        sel &= x >= x_from
    if x_to is not None:
        sel &= x <= x_to
    return sel


def value_at(t: np.ndarray, x: np.ndarray, when: float) -> float:
    """``x`` at time ``when`` (linear interpolation); nan outside the record."""
    t = np.asarray(t, dtype=float)
    if not t[0] <= when <= t[-1]:
        return float("nan")
    return float(np.interp(when, t, x))


def crossing_time(t: np.ndarray, x: np.ndarray, level: float, start: float | None = None,
                  rising: bool | None = None) -> float:
    """First time at or after ``start`` at which ``x`` reaches ``level`` (linear
    interpolation between samples, including the sample interval that ``start`` falls in);
    ``rising`` True/False restricts the direction (None: either). nan if it never does."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float) - level
    t_from = -math.inf if start is None else start
    i0 = 0 if start is None else int(np.searchsorted(t, start))
    if i0 >= len(t):
        return float("nan")
    if i0 > 0 and t[i0] > start:
        i0 -= 1             # start lies inside the interval t[i0 - 1] .. t[i0]: search it too
    if x[i0] == 0.0 and t[i0] >= t_from:
        return float(t[i0])
    a, b = x[i0:-1], x[i0 + 1:]
    if rising is None:
        hit = (a * b <= 0) & (a != b)
    elif rising:
        hit = (a < 0) & (b >= 0)
    else:
        hit = (a > 0) & (b <= 0)
    for k in i0 + np.flatnonzero(hit):
        tc = float(t[k] + (t[k + 1] - t[k]) * x[k] / (x[k] - x[k + 1]))
        if tc >= t_from:
            return tc
    return float("nan")


def steady_value(t: np.ndarray, x: np.ndarray, t_from: float, t_to: float | None = None
                 ) -> float:
    """Mean of ``x`` over ``t_from <= t <= t_to`` (to the end by default)."""
    t = np.asarray(t, dtype=float)
    sel = (t >= t_from) & (t <= (t[-1] if t_to is None else t_to))
    if not sel.any():
        raise ValueError(f"no samples between {t_from} s and {t_to} s")
    return float(np.mean(np.asarray(x)[sel]))


def linear_fit(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    """Least-squares straight line y = slope x + intercept; returns (slope, intercept, r^2)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.size < 2 or np.ptp(x) == 0:
        raise ValueError("a straight-line fit needs at least two distinct x values")
    slope, intercept = np.polyfit(x, y, 1)
    res = y - (slope * x + intercept)
    ss = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(res ** 2)) / ss if ss > 0 else 1.0
    return float(slope), float(intercept), r2


def gradient(x: np.ndarray, y: np.ndarray, lo: float, hi: float, min_points: int = 5
             ) -> tuple[float, float, int]:
    """dy/dx by a straight-line fit over the samples with ``lo <= x <= hi``; returns
    (slope, r^2, number of points). Raises ValueError with too few points."""
    x = np.asarray(x, dtype=float)
    sel = (x >= lo) & (x <= hi)
    n = int(sel.sum())
    if n < min_points:
        raise ValueError(f"only {n} samples with {lo} <= x <= {hi}: cannot fit a gradient")
    slope, _, r2 = linear_fit(x[sel], np.asarray(y, dtype=float)[sel])
    return slope, r2, n


def step_response(t: np.ndarray, u: np.ndarray, y: np.ndarray, steady_window: float = 1.0,
                  t_steady: tuple[float, float] | None = None) -> dict:
    """ISO 7401 step-response characteristics of ``y`` to the step input ``u``.

    * ``t50``: when ``u`` first reaches half its final value (the reference instant);
    * ``steady``: mean of ``y`` over ``t_steady`` (default: the last ``steady_window`` s);
    * ``response_time``: from t50 until ``y`` first reaches 90 % of ``steady``;
    * ``peak``, ``peak_response_time``: the first local extreme of ``y`` beyond ``steady``
      (in the direction of the response) and its time from t50; nan when ``y`` never
      exceeds ``steady`` by 0.5 % (no overshoot);
    * ``overshoot``: (peak - steady) / steady [1], 0 without a peak.
    Values before the step are taken as the baseline (subtracted from ``u`` and ``y``).
    """
    t = np.asarray(t, dtype=float)
    u = np.asarray(u, dtype=float) - u[0]
    y = np.asarray(y, dtype=float) - y[0]
    lo, hi = t_steady if t_steady is not None else (t[-1] - steady_window, t[-1])
    u_ss = steady_value(t, u, lo, hi)
    y_ss = steady_value(t, y, lo, hi)
    if u_ss == 0 or y_ss == 0:
        raise ValueError("step_response: no step in the input or no response")
    su, sy = math.copysign(1.0, u_ss), math.copysign(1.0, y_ss)
    t50 = crossing_time(t, su * u, 0.5 * abs(u_ss), rising=True)
    t90 = crossing_time(t, sy * y, 0.9 * abs(y_ss), start=t50, rising=True)
    out = {"t50": t50, "steady": y_ss, "input_steady": u_ss, "gain": y_ss / u_ss,
           "response_time": t90 - t50}
    yn = sy * y
    after = np.flatnonzero(t >= t90) if math.isfinite(t90) else np.array([], int)
    peak_i = None
    for k in after[:-1]:
        if k > 0 and yn[k] >= yn[k - 1] and yn[k] >= yn[k + 1] and yn[k] > abs(y_ss) * 1.005:
            peak_i = int(k)
            break
    if peak_i is None:
        out.update(peak=float("nan"), peak_response_time=float("nan"), overshoot=0.0)
    else:
        out.update(peak=float(y[peak_i]), peak_response_time=float(t[peak_i] - t50),
                   overshoot=float((yn[peak_i] - abs(y_ss)) / abs(y_ss)))
    return out


# ---------------------------------------------------------------------------- braking --
def stopping_distance(t: np.ndarray, x: np.ndarray, y: np.ndarray, speed: np.ndarray,
                      t_start: float, v_stop: float = 0.01) -> tuple[float, float]:
    """(distance [m], time [s]) travelled from ``t_start`` until ``speed`` first falls to
    ``v_stop``; (nan, nan) if the car does not stop within the record."""
    t = np.asarray(t, dtype=float)
    t_stop = crossing_time(t, speed, v_stop, start=t_start, rising=False)
    if not math.isfinite(t_stop):
        return float("nan"), float("nan")
    path = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    return (float(np.interp(t_stop, t, path) - np.interp(t_start, t, path)),
            float(t_stop - t_start))


def mean_fully_developed_deceleration(t: np.ndarray, x: np.ndarray, y: np.ndarray,
                                      speed: np.ndarray, v0: float) -> float:
    """MFDD [m/s^2] of UN ECE R13-H: (v_b^2 - v_e^2) / (2 (s_e - s_b)), v_b = 0.8 v0 and
    v_e = 0.1 v0, s the distance travelled when those speeds are reached."""
    t = np.asarray(t, dtype=float)
    path = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    tb = crossing_time(t, speed, 0.8 * v0, rising=False)
    te = crossing_time(t, speed, 0.1 * v0, start=tb, rising=False)
    if not (math.isfinite(tb) and math.isfinite(te)):
        return float("nan")
    sb, se = np.interp(tb, t, path), np.interp(te, t, path)
    return float(((0.8 * v0) ** 2 - (0.1 * v0) ** 2) / (2.0 * (se - sb)))


__all__ = ["peak_abs", "value_at", "crossing_time", "steady_value", "linear_fit", "gradient", "step_response", "stopping_distance", "mean_fully_developed_deceleration"]
