"""examples/suite_tune_path_follower.py: a random search over a path follower's gains on
the suite's path_following task beats the shipped driver (small budget, short episode)."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "suite_tune_path_follower.py"


def _example():
    spec = importlib.util.spec_from_file_location("suite_tune_path_follower", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
def test_random_search_beats_the_shipped_driver():
    """Four trials on the first 6 s (the first curve and a half at 108 km/h): the best
    return is at least 5 % above the shipped Stanley follower's, with other gains; the
    search starts from the shipped gains, so its first score is the shipped driver's own
    (the same follower through the same policy adapter)."""
    mod = _example()
    out = mod.tune(budget=4, seed=0, time_limit=6.0, verbose=False)
    assert len(out["trials"]) == 4
    assert out["start"] == out["shipped"]
    assert out["best"] >= 1.05 * out["shipped"]
    shipped_gains = {n: v[0] for n, v in mod.GAINS.items()}
    assert out["gains"] != shipped_gains
    assert all(0.0 < t["return"] <= 300.0 for t in out["trials"])   # 300 steps, reward <= 1
