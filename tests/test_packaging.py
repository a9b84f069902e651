"""Packaging: the data folders are found from the editable install and from a built wheel."""
from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_editable_install_finds_data():
    from vehicle import paths

    # the editable install maps the top-level folders into the package
    assert (paths.mjcf_dir() / "car.xml").is_file()
    assert len(list(paths.scenarios_dir().glob("*.toml"))) >= 5
    assert "sedan" in paths.preset_names()


@pytest.mark.slow
def test_built_wheel_contains_and_finds_data(tmp_path):
    """Build the wheel, install it (no deps) into a bare folder, import from there only."""
    wheel_dir = tmp_path / "wheel"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                    "-q", "-w", str(wheel_dir), str(ROOT)], check=True,
                   capture_output=True, text=True)
    wheels = list(wheel_dir.glob("*.whl"))
    assert len(wheels) == 1
    names = set(zipfile.ZipFile(wheels[0]).namelist())
    # every subpackage of the source tree is in the wheel
    for init in (ROOT / "vehicle").rglob("__init__.py"):
        rel = init.relative_to(ROOT).as_posix()
        assert rel in names, f"{rel} missing from the wheel (pyproject packages list)"
    for required in ("vehicle/mjcf/car.xml", "vehicle/mjcf/scene.xml",
                     "vehicle/presets/sedan.toml", "vehicle/scenarios/hump_round_top_20kmh.toml",
                     "vehicle/render/video.py", "vehicle/contact/kernel.py"):
        assert required in names, f"{required} missing from the wheel"
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target",
                    str(target), str(wheels[0])], check=True, capture_output=True, text=True)
    code = ("import vehicle.paths as p, vehicle.params as v; "
            "print(p.mjcf_dir()); v.load_preset('sedan'); "
            "print(len(list(p.scenarios_dir().glob('*.toml'))))")
    env = dict(os.environ, PYTHONPATH=str(target), PYTHONNOUSERSITE="1")
    # run outside the repository so the source tree cannot be picked up by accident
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True, cwd=tmp_path, env=env).stdout.split()
    assert Path(out[0]).is_relative_to(target), out
    assert int(out[1]) >= 5
