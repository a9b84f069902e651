"""The override language: one dotted path and a value change one key of a vehicle or a
scenario, the same on the command line (``--set``), in sweep files (an axis ``path``) and
from Python (``overrides=`` dicts), with the same errors everywhere.

Grammar::

    override  = path "=" value                 (a command-line word; Python: {path: value})
    path      = segment { "." segment }
    segment   = name | index
    name      = letter-or-_ { letter | digit | _ }
    index     = digit { digit }                (an element of a list, counted from 0)
    value     = a TOML value: 30000, 1.5e4, true, "double_wishbone", [0.0, 1.0],
                { type = "step", value = 0.02 }; a word that is not TOML is a string

The first segment says which file the key belongs to:

* a section of the vehicle file (``mass``, ``geometry``, ``body``, ``suspension``,
  ``steering``, ``tyre``, ``driveline``, ``brakes``, ``meta``; vehicle.params.SCHEMA), with or
  without a leading ``vehicle.``: ``suspension.front.spring_rate`` and
  ``vehicle.suspension.front.spring_rate`` are the same key. The path names one key of the
  schema; the value is checked against its type and range.
* a section of the scenario file (``scenario``, ``road``, ``initial``, ``driver``,
  ``course``, ``metrics``, and ``vehicle.preset``; vehicle.scenario): any key or element,
  e.g. ``initial.speed_kmh``, ``driver.steer.amplitude``, ``road.features.0.height``. The
  changed scenario is validated again as a file would be.
* ``speed_kmh`` alone: the speed of the run, ``initial.speed_kmh`` and ``driver.speed_kmh``
  together (replacing whichever speed keys the scenario gives).

Rules, the same in every context:

* an unknown section or key is an error naming the nearest valid one;
* an error caused by an override names where the override came from (``--set ...
  (command line)``, the sweep file's axis, the Python ``overrides`` key), not the line of the
  file it changed;
* an override that would have no effect is an error: a key whose alias the scenario gives
  (``initial.speed`` while ``initial.speed_kmh`` is set), a tyre section of a model not in use,
  ``driveline.front_torque_fraction`` on a car that is not four-wheel driven, ...;
* where only a car is involved (``vehicle info``, ``vehicle mjcf``, ``vehicle kc``,
  :func:`vehicle.params.load_preset`), scenario keys are errors.

This module holds the grammar (parsing, applying to nested tables); vehicle.params checks
vehicle keys, vehicle.scenario scenario keys.
"""
from __future__ import annotations

import copy
import re
import tomllib
from dataclasses import dataclass
from typing import Any

from vehicle.userio import InputError, token

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*|[0-9]+")
#: the shorthand for the speed of the run (module docstring)
SPEED_ALIAS = "speed_kmh"
SPEED_ALIAS_KEYS = ("initial.speed_kmh", "driver.speed_kmh")


class OverrideError(InputError):
    """A malformed override (the path or the value cannot be read)."""


@dataclass(frozen=True)
class Override:
    """One key to change: ``path`` (dotted, as written), ``value`` (a Python value) and
    ``origin`` (where it came from, for messages)."""

    path: str
    value: Any
    origin: str

    @property
    def parts(self) -> tuple[str, ...]:
        return tuple(self.path.split("."))

    def with_path(self, path: str) -> "Override":
        return Override(path, self.value, self.origin)

    def fail(self, what: str, cls=None) -> InputError:
        """An error ``"<origin>: <what>"`` (of class ``cls``, default OverrideError)."""
        return (cls or OverrideError)(f"{self.origin}: {what}")


def parse_value(text: str) -> Any:
    """A command-line value in TOML syntax (numbers, booleans, quoted strings, arrays,
    inline tables); anything else is the string itself."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def check_path(path: Any, origin: str) -> str:
    """``path`` if it is a valid dotted path (grammar above); OverrideError otherwise."""
    if not isinstance(path, str):
        raise OverrideError(f"{origin}: the path {token(path)} must be a string such as "
                            "'suspension.front.spring_rate'")
    parts = path.split(".")
    if not path or not all(_NAME.fullmatch(p) for p in parts):
        raise OverrideError(f"{origin}: malformed path {token(path)}: use dotted names "
                            "(and list indices), e.g. suspension.front.spring_rate or "
                            "road.features.0.height")
    return path


def parse_item(item: str, origin: str | None = None) -> Override:
    """``"a.b.c=1.5"`` -> Override("a.b.c", 1.5, origin)."""
    origin = origin or f"override {token(item, 60)}"
    if not isinstance(item, str) or "=" not in item:
        raise OverrideError(f"{origin}: expected PATH=VALUE, e.g. "
                            "suspension.front.spring_rate=30000 or initial.speed_kmh=40")
    path, _, value = item.partition("=")
    path = path.strip()
    return Override(check_path(path, origin), parse_value(value.strip()), origin)


def command_line_origin(item: str) -> str:
    return f"--set {token(item, 70)[1:-1]} (command line)"


def parse(overrides, origin: str = "Python") -> list[Override]:
    """Overrides from any of the accepted forms: None; a dict {path: value}; a list of
    ``"PATH=VALUE"`` strings; a list of :class:`Override`. ``origin`` says where they come
    from: "command line" gives each the origin ``--set PATH=VALUE (command line)``."""
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [Override(check_path(k, f"{origin} override {token(k)}"), v,
                         f"{origin} override {token(k)}") for k, v in overrides.items()]
    if isinstance(overrides, (str, bytes)):
        raise OverrideError(f"{origin} overrides {token(overrides)}: give a list of "
                            "PATH=VALUE strings or a dict {path: value}")
    out = []
    for item in overrides:
        if isinstance(item, Override):
            out.append(item)
        elif origin == "command line":
            out.append(parse_item(item, command_line_origin(item)))
        else:
            out.append(parse_item(item))
    return out


def expand_aliases(overrides: list[Override]) -> list[Override]:
    """``speed_kmh`` -> its two keys (module docstring); the others unchanged."""
    out = []
    for ov in overrides:
        if ov.path == SPEED_ALIAS:
            out += [ov.with_path(k) for k in SPEED_ALIAS_KEYS]
        else:
            out.append(ov)
    return out


def check_unique(overrides: list[Override]) -> None:
    """Two overrides of the same key (after aliases) are an error naming both."""
    seen: dict[str, Override] = {}
    for ov in overrides:
        first = seen.get(ov.path)
        if first is not None and first.origin != ov.origin:
            raise ov.fail(f"sets {ov.path} again (also set by {first.origin})")
        seen[ov.path] = ov


def set_path(tree: dict, ov: Override, create: bool = True) -> None:
    """Set ``ov.value`` at ``ov.path`` in the nested dicts/lists ``tree`` (in place); a
    value of None removes the key. Missing tables on the way are created (``create``)."""
    node: Any = tree
    parts = ov.parts
    for i, part in enumerate(parts[:-1]):
        if parts[i + 1].isdigit() and isinstance(node, dict) and part not in node:
            raise ov.fail(f"{'.'.join(parts[:i + 1])} is not given, so it has no element "
                          f"{parts[i + 1]} (index out of range)")
        node = _child(node, part, ov, ".".join(parts[:i]), create)
    last, parent = parts[-1], ".".join(parts[:-1])
    if isinstance(node, list):
        k = _index(node, last, ov, parent)
        if ov.value is None:
            raise ov.fail(f"cannot remove element {ov.path} of a list")
        node[k] = ov.value
    elif isinstance(node, dict):
        if ov.value is None:
            node.pop(last, None)
        else:
            node[last] = ov.value
    else:
        raise ov.fail(f"{parent} is {token(node)}, not a table")


def _index(node: list, part: str, ov: Override, parent: str) -> int:
    if not part.isdigit():
        raise ov.fail(f"{parent} is a list; index it with a number 0..{len(node) - 1}, "
                      f"not {token(part)}")
    k = int(part)
    if k >= len(node):
        raise ov.fail(f"{parent}.{k}: index {k} is out of range (the list has {len(node)} "
                      f"element{'s' if len(node) != 1 else ''})")
    return k


def _child(node, part: str, ov: Override, parent: str, create: bool):
    if isinstance(node, list):
        return node[_index(node, part, ov, parent)]
    if not isinstance(node, dict):
        raise ov.fail(f"{parent} is {token(node)}, not a table")
    if part not in node:
        if not create:
            raise ov.fail(f"{parent + '.' if parent else ''}{part} does not exist")
        node[part] = {}
    return node[part]


def applied(tree: dict, overrides: list[Override]) -> dict:
    """A deep copy of ``tree`` with the overrides set in order."""
    out = copy.deepcopy(tree)
    for ov in overrides:
        set_path(out, ov)
    return out


__all__ = ["Override", "OverrideError", "parse", "parse_item", "parse_value", "check_path",
           "expand_aliases", "check_unique", "set_path", "applied", "SPEED_ALIAS",
           "command_line_origin"]
