"""Tyre models and the registry that maps a vehicle file's ``tyre.model`` to a class.

Interface: vehicle.tyres.base.Tyre. Shipped: "linear", "fiala", "magic_formula".
A user registers their own model with :func:`register` (a factory taking the vehicle
parameters) or passes a Tyre instance straight to :func:`vehicle.simulate.simulate`.
"""
from __future__ import annotations

from typing import Callable

from vehicle.tyres.base import Tyre
from vehicle.tyres.fiala import FialaTyre, LinearTyre

_REGISTRY: dict[str, Callable] = {}


def register(name: str, factory: Callable) -> None:
    """Make ``tyre.model = name`` build ``factory(params)`` (params: VehicleParams); from
    then on a vehicle file may name it (vehicle.params checks ``tyre.model`` against
    :func:`models`)."""
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"tyre model name {name!r}: use a word such as 'my_tyre'")
    _REGISTRY[name] = factory


def models() -> tuple[str, ...]:
    """The registered model names: the valid values of ``tyre.model``."""
    return tuple(_REGISTRY)


def _fiala(params):
    return FialaTyre(**params.raw["tyre"]["fiala"])


def _linear(params):
    return LinearTyre(**params.raw["tyre"]["linear"])


def _magic_formula(params):
    from vehicle.tyres.magic_formula import MagicFormulaTyre

    return MagicFormulaTyre.from_file(params.tyre_file)


register("fiala", _fiala)
register("linear", _linear)
register("magic_formula", _magic_formula)


def make_tyre(params) -> Tyre:
    """The tyre of a car, from its ``[tyre]`` section."""
    model = params.tyre_model
    if model not in _REGISTRY:
        raise ValueError(f"tyre.model = {model!r}: not registered; known: {', '.join(_REGISTRY)}")
    return _REGISTRY[model](params)


__all__ = ["Tyre", "FialaTyre", "LinearTyre", "make_tyre", "register", "models"]
