"""Progress of long work (sweeps, studies, linkage-compare) on stderr, and the command's
logging set-up.

On a terminal the bar is tqdm's (redrawn in place). Anywhere else -- a log file, a pipe, CI
-- nothing is redrawn: a plain line (``"sweep: 12/40 cases (30%), 8.1 s, about 19 s left"``)
is logged at most every :data:`LOG_INTERVAL` seconds and at the end, so a log holds no
carriage return and no half line. Both go through the ``vehicle`` logger at INFO, so ``-q``
(WARNING) silences them and a library user's logging configuration decides where they go.

    with progress(total=len(cases), desc="sweep", unit="case") as bar:
        for c in cases:
            ...
            bar.update(1)
"""
from __future__ import annotations

import logging
import sys
import time

LOGGER = "vehicle"
LOG_INTERVAL = 10.0   # s between two plain progress lines


def log() -> logging.Logger:
    return logging.getLogger(LOGGER)


def configure(verbosity: int = 0, stream=None) -> None:
    """The command's logging: ``verbosity`` -1 (``-q``: warnings and errors), 0 (progress and
    run summaries too) or 1+ (``-v``: debug detail), to ``stream`` (stderr), one plain line
    per message (warnings and errors prefixed with their level)."""
    level = logging.WARNING if verbosity < 0 else logging.INFO if verbosity == 0 \
        else logging.DEBUG
    logger = log()
    for h in list(logger.handlers):
        if getattr(h, "_vehicle_cli", False):
            logger.removeHandler(h)
    handler = logging.StreamHandler(stream or sys.stderr)
    handler._vehicle_cli = True
    handler.setFormatter(_Formatter())
    logger.addHandler(handler)
    logger.setLevel(level)
    logger.propagate = False


class _Formatter(logging.Formatter):
    def format(self, record):
        msg = record.getMessage()
        if record.levelno >= logging.WARNING:
            return f"vehicle: {record.levelname.lower()}: {msg}"
        return msg


class Stages:
    """A study's progress told in stages of unknown number (``stages("ride study")(text)``,
    then ``close()``): on a terminal a tqdm counter whose postfix is the last stage's text,
    elsewhere each stage as one logged line; nothing when INFO is off (``-q``)."""

    def __init__(self, desc: str, stream=None):
        self.desc, self.stream = desc, stream or sys.stderr
        self.bar = None
        if log().isEnabledFor(logging.INFO) and _tty(self.stream):
            from tqdm import tqdm

            self.bar = tqdm(total=None, desc=desc, unit="stage", file=self.stream,
                            dynamic_ncols=True, leave=True)

    def __call__(self, text: str) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(text, refresh=False)
            self.bar.update(1)
        else:
            log().info(f"{self.desc}: {text}")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def _tty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


def progress(total: int, desc: str, unit: str = "it", initial: int = 0, stream=None):
    """A progress counter for ``total`` steps (``update(n)``, ``set_postfix_str(text)``,
    ``close()``; a context manager): tqdm on a terminal, plain logged lines elsewhere,
    nothing when the ``vehicle`` logger is not enabled for INFO (module docstring)."""
    stream = stream or sys.stderr
    if not log().isEnabledFor(logging.INFO):
        return _Plain(total, desc, unit, initial, silent=True)
    if _tty(stream):
        from tqdm import tqdm

        return tqdm(total=total, desc=desc, unit=unit, initial=initial, file=stream,
                    dynamic_ncols=True, leave=True)
    return _Plain(total, desc, unit, initial)


class _Plain:
    """tqdm's interface, as whole lines through the logger (never a carriage return)."""

    def __init__(self, total: int, desc: str, unit: str, initial: int = 0,
                 silent: bool = False, interval: float = LOG_INTERVAL):
        self.total, self.desc, self.unit, self.n = total, desc, unit, initial
        self.start_n, self.silent, self.interval = initial, silent, interval
        self.t0 = self.last = time.perf_counter()
        self.postfix = ""
        self.closed = False

    def update(self, n: int = 1) -> None:
        self.n += n
        now = time.perf_counter()
        if self.n >= self.total or now - self.last >= self.interval:
            self.last = now
            self._line(now)

    def set_postfix_str(self, text: str, refresh: bool = True) -> None:
        self.postfix = text

    def line(self, now: float | None = None) -> str:
        """The progress line as it stands."""
        now = time.perf_counter() if now is None else now
        el = now - self.t0
        done = self.n - self.start_n
        rate = done / el if el > 0 else 0.0
        pct = f" ({100 * self.n / self.total:.0f}%)" if self.total else ""
        text = f"{self.desc}: {self.n}/{self.total} {self.unit}s{pct}, {el:.1f} s"
        if self.n < self.total and rate > 0:
            text += f", about {(self.total - self.n) / rate:.0f} s left"
        return text + (f", {self.postfix}" if self.postfix else "")

    def _line(self, now: float) -> None:
        if not self.silent:
            log().info(self.line(now))

    def close(self) -> None:
        if not self.closed and self.n < self.total and self.n > self.start_n:
            self._line(time.perf_counter())
        self.closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
