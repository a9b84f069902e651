"""Shared test helpers (kept small): a factory of sedan simulations; the K&C rigs of the
shipped hardpoint files.

Building a Simulation compiles the MJCF (about 1 s), so test modules build one per module
scope with ``make_sim`` and reuse it through ``Simulation.reset``.
"""
from __future__ import annotations

import pytest

from vehicle.linkage.hardpoints import SHIPPED


@pytest.fixture(scope="session")
def make_sim():
    """``make_sim(road=None, overrides=None)`` -> a new sedan Simulation."""
    from vehicle.road import Road
    from vehicle.simulate import Simulation, make_car

    def factory(road=None, overrides=None, **kw):
        return Simulation(make_car("sedan", overrides=overrides), road or Road(), **kw)

    return factory


def write_text(tmp_path, text: str, name: str = "s.toml"):
    """Write ``text`` to ``tmp_path / name`` and return the path (scenario-file tests)."""
    p = tmp_path / name
    p.write_text(text)
    return p


def assert_scenario_error(tmp_path, text: str, needle: str) -> None:
    """A scenario file with ``text`` is refused with a message naming the file and holding
    ``needle``."""
    from vehicle.scenario import ScenarioError, load_scenario

    p = write_text(tmp_path, text)
    with pytest.raises(ScenarioError) as exc:
        load_scenario(p)
    msg = str(exc.value)
    assert needle in msg, msg
    assert str(p) in msg, msg


# ---- the K&C rigs of the shipped hardpoint files (tests/test_kc_rig.py,
# tests/test_linkage_kinematics.py): built once, every test leaves them reset ----------------
LINKAGE_FILES = {name: kind for (_axle, kind), name in SHIPPED.items()}


@pytest.fixture(scope="session")
def sedan_tyre():
    """(sedan parameters, its tyre)."""
    from vehicle.params import load_preset
    from vehicle.tyres import make_tyre

    p = load_preset("sedan")
    return p, make_tyre(p)


@pytest.fixture(scope="session")
def kc_rigs(sedan_tyre):
    """The installed (sprung, preloaded) K&C rig of each shipped hardpoint file, by name."""
    from vehicle.linkage import kc

    p, tyre = sedan_tyre
    return {k: kc.make_rig(k, p, tyre) for k in LINKAGE_FILES}


@pytest.fixture(scope="session")
def kc_design(kc_rigs):
    """kc.design_point of each rig of kc_rigs."""
    from vehicle.linkage import kc

    return {k: kc.design_point(r) for k, r in kc_rigs.items()}
