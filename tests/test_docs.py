"""The generated references (docs/reference/) match the code, and the examples run.

The reference pages are written by ``python -m vehicle.docs_gen`` from the schemas of
vehicle/params.py, scenario.py and sweep.py and from the channels a run records; these tests
regenerate them and compare with the committed files, so a key, default, range or channel
added to the code without rerunning the generator fails here, with the command that fixes it.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from vehicle import docs_gen, params, scenario

ROOT = Path(__file__).resolve().parent.parent
FIX = "run `python -m vehicle.docs_gen` and commit docs/reference/"


@pytest.fixture(scope="module")
def pages():
    return docs_gen.generate()


@pytest.mark.parametrize("name", sorted(docs_gen.PAGES))
def test_committed_reference_matches_the_code(pages, name):
    committed = ROOT / "docs" / "reference" / name
    assert committed.is_file(), f"docs/reference/{name} is missing: {FIX}"
    assert committed.read_text() == pages[name], f"docs/reference/{name} is stale: {FIX}"


def test_the_check_finds_a_stale_page(pages, tmp_path):
    """The comparison can fail: a page that lost a line is reported, a missing one too."""
    for name, text in pages.items():
        (tmp_path / name).write_text(text)
    assert docs_gen.stale(tmp_path) == []
    vehicle_page = tmp_path / "vehicle_file.md"
    vehicle_page.write_text(vehicle_page.read_text().replace("| `spring_rate` |", "| `x` |"))
    (tmp_path / "channels.md").unlink()
    assert sorted(docs_gen.stale(tmp_path)) == ["channels.md", "vehicle_file.md"]


def test_vehicle_page_lists_every_schema_key_with_its_rule(pages):
    text = pages["vehicle_file.md"]
    for section, spec in params.SCHEMA.items():
        for key, (typ, default, rule, _) in spec.items():
            rows = [line for line in text.splitlines() if line.startswith(f"| `{key}` |")]
            assert rows, f"{section}.{key} not on the vehicle page"
            if isinstance(rule, params.Range):
                assert any(f"| {rule.text()} |" in r for r in rows), (section, key)
            if default is params.REQUIRED:
                assert any("**required**" in r for r in rows), (section, key)


def test_unit_split_of_schema_texts():
    assert docs_gen.split_unit("N s/m, wheel rate per corner") == ("N s/m",
                                                                   "wheel rate per corner")
    assert docs_gen.split_unit("kg m^2, Iyy") == ("kg m^2", "Iyy")
    assert docs_gen.split_unit("N/m per metre of travel") == ("N/m", "per metre of travel")
    assert docs_gen.split_unit("m") == ("m", "")
    assert docs_gen.split_unit("steering-wheel angle per road-wheel angle") == (
        "", "steering-wheel angle per road-wheel angle")
    assert docs_gen.split_unit("0 parallel steer, 1 full Ackermann")[0] == ""


def test_every_scenario_key_the_code_takes_is_described():
    keys = set(docs_gen.scenario_keys())
    missing = sorted(keys - set(docs_gen.SCENARIO_MEANINGS))
    extra = sorted(set(docs_gen.SCENARIO_MEANINGS) - keys)
    assert not missing, f"scenario keys without a meaning in vehicle/docs_gen.py: {missing}"
    assert not extra, f"meanings of keys the scenario loader no longer takes: {extra}"
    assert {"driver.kp", "path.preview_time", "profile.t0"} <= keys


def test_scenario_defaults_are_what_the_loader_fills_in(pages):
    """The defaults on the page are read back from a loaded scenario; a second, independent
    route (a scenario file with the keys left out, through the public loader)."""
    sc = scenario.from_dict({"scenario": {"name": "probe"}, "driver": {"speed": 5.0}})
    text = pages["scenario_file.md"]
    row = next(line for line in text.splitlines() if line.startswith("| `timestep` |"))
    assert f"`{sc.timestep:g}`" in row
    row = next(line for line in text.splitlines() if line.startswith("| `kp` |"))
    assert f"`{sc.driver().longitudinal.kp:g}`" in row


def test_every_sweep_key_is_described():
    keys = docs_gen.sweep_keys()
    assert keys["axes"] == {"path", "values", "linspace", "range"}
    assert keys["outputs"] == {"metrics", "time_histories"}
    assert keys["sweep"] <= set(docs_gen.SWEEP_MEANINGS)


def test_every_recorded_channel_is_defined_and_has_a_unit(pages):
    from vehicle.results import UNITS

    groups, undefined = docs_gen.channel_sections()
    assert not undefined, ("channels without a definition in the vehicle/results.py "
                           f"docstring: {undefined}")
    names = docs_gen.channel_names()
    assert not [n for n in names if n not in UNITS], "channels without a unit in UNITS"
    for n in ("yaw_rate", "ay", "fz_fl", "steer_command_fr", "body_twist"):
        assert f"| `{n}` | {UNITS[n]} |" in pages["channels.md"]
    assert "| `yaw_rate` | rad/s | yaw velocity" in pages["channels.md"]


def test_check_command_exits_zero_on_the_committed_pages():
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-m", "vehicle.docs_gen", "--check"], cwd=ROOT,
                         env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr


# ------------------------------------------------------------------ the hand-written guide --
GUIDE = sorted((ROOT / "docs").rglob("*.md")) + [ROOT / "README.md"]
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def test_every_relative_link_of_the_guide_resolves():
    broken = []
    for page in GUIDE:
        for target in LINK.findall(page.read_text()):
            if re.match(r"[a-z]+://|mailto:|#", target):
                continue
            path = (page.parent / target.split("#")[0]).resolve()
            if not path.exists():
                broken.append(f"{page.relative_to(ROOT)} -> {target}")
    assert not broken, broken


def test_the_index_reaches_every_page_of_the_guide():
    """Every page of docs/ is reachable from docs/index.md by following links."""
    seen, todo = set(), [ROOT / "docs" / "index.md"]
    while todo:
        page = todo.pop().resolve()
        if page in seen or not page.is_file() or page.suffix != ".md":
            continue
        seen.add(page)
        todo += [page.parent / t.split("#")[0] for t in LINK.findall(page.read_text())
                 if not re.match(r"[a-z]+://|mailto:|#", t)]
    pages = {p.resolve() for p in (ROOT / "docs").rglob("*.md")}
    assert not sorted(str(p.relative_to(ROOT)) for p in pages - seen)


def test_validation_cites_only_tests_that_exist():
    text = (ROOT / "docs" / "validation.md").read_text()
    cited = re.findall(r"tests/(test_\w+\.py)::(test_\w+)", text)
    assert len(cited) >= 30
    missing = [f"{f}::{t}" for f, t in cited
               if not (ROOT / "tests" / f).is_file()
               or not re.search(rf"^def {t}\(", (ROOT / "tests" / f).read_text(), re.M)]
    assert not missing, missing


def test_the_guide_names_only_commands_that_exist():
    from vehicle import cli

    commands = {c.name for c in cli.COMMANDS}
    studies = {c.name for c in cli.STUDIES}
    unknown = []
    for page in GUIDE:
        blocks = re.findall(r"^```[^\n]*\n(.*?)^```", page.read_text(), re.S | re.M)
        for line in "\n".join(blocks).splitlines():
            m = re.match(r"\s*vehicle ([a-z][\w-]*)(?: ([a-z]+))?", line)
            if not m:
                continue
            if m.group(1) not in commands:
                unknown.append(f"{page.name}: {line.strip()}")
            elif m.group(1) == "study" and m.group(2) not in studies:
                unknown.append(f"{page.name}: {line.strip()}")
    assert not unknown, unknown


#: pages whose Python blocks run in seconds (the others start studies or render)
RUNNABLE = ("README.md", "docs/getting_started.md", "docs/tyres.md")


@pytest.mark.parametrize("page", RUNNABLE)
def test_python_blocks_of_the_guide_run(page, tmp_path, monkeypatch):
    """The code a newcomer copies from these pages runs as written (in a scratch folder, so
    its relative ``out/`` paths land there)."""
    blocks = re.findall(r"^```python\n(.*?)^```", (ROOT / page).read_text(), re.S | re.M)
    assert blocks, page
    monkeypatch.chdir(tmp_path)
    for block in blocks:
        namespace: dict = {}
        exec(compile(block, f"{page} (python block)", "exec"), namespace)  # our own docs
        if "r" in namespace:
            assert len(namespace["r"]["time"]) > 10


def _toml_blocks(page: Path) -> list[dict]:
    import tomllib

    return [tomllib.loads(b) for b in
            re.findall(r"^```toml\n(.*?)^```", page.read_text(), re.S | re.M)]


def test_toml_blocks_of_the_guide_are_valid_files():
    """Every TOML example of the guide loads as what it shows: a scenario, a sweep, a
    scenario's [road.roughness], or vehicle sections (applied to the sedan)."""
    from vehicle import sweep as sweep_mod

    checked = 0
    for page in GUIDE:
        if "reference" in page.parts:
            continue
        for raw in _toml_blocks(page):
            if "sweep" in raw:
                sweep_mod.from_dict(raw, where=str(page))
            elif "scenario" in raw:
                scenario.from_dict(raw)
            elif set(raw) == {"road"}:
                scenario.from_dict({"scenario": {"name": "docs", "duration": 1.0}, **raw})
            else:
                flat = {f"{sec}.{k}": v for sec, table in _flatten(raw).items()
                        for k, v in table.items()}
                params.load_preset("sedan", flat)
            checked += 1
    assert checked >= 5


def _flatten(raw: dict, prefix: str = "") -> dict[str, dict]:
    out: dict[str, dict] = {}
    for key, val in raw.items():
        if isinstance(val, dict):
            out.update(_flatten(val, f"{prefix}{key}."))
        else:
            out.setdefault(prefix[:-1], {})[key] = val
    return out


def test_a_tyre_registered_in_this_process_leaves_the_reference_alone(pages):
    """Other tests (and the custom-tyre example) register tyres in the same worker: the
    reference lists the shipped models only, whatever ran before."""
    from vehicle import tyres

    tyres.register("docs_probe_tyre", lambda params: None)
    try:
        assert docs_gen.vehicle_file_page() == pages["vehicle_file.md"]
    finally:
        tyres._REGISTRY.pop("docs_probe_tyre")
