"""The direction of the imports inside vehicle/ (read from the source, imports inside functions
included): the library never imports its applications (vehicle.studies, the run-to-folder
vehicle.scenario_run, the CLI), the car never imports the K&C rig that measures it, and no
import circle exists beyond the one still open inside the tyre package (Tyre.forces' default
evaluates the compiled kernels through vehicle.tyres.dispatch, which holds the models' kernels),
so that a new one fails here.
"""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "vehicle"
APPLICATIONS = ("vehicle.studies", "vehicle.scenario_run", "vehicle.cli")
#: circles still open (see the docstring); a circle must lie inside one of these: the tyre
#: package's base class, its dispatch and the two compiled models.
OPEN_CIRCLES = (
    {"vehicle.tyres.base", "vehicle.tyres.dispatch", "vehicle.tyres.fiala",
     "vehicle.tyres.magic_formula"},
)


def _module(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module(p): p for p in PKG.rglob("*.py")}


def _imports(name: str) -> set[str]:
    """The vehicle modules ``name`` imports (a name imported from a package counts as its
    submodule when one of that name exists)."""
    out = set()
    for node in ast.walk(ast.parse(MODULES[name].read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name in MODULES}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module in MODULES:
                out.add(node.module)
            out |= {f"{node.module}.{a.name}" for a in node.names
                    if f"{node.module}.{a.name}" in MODULES}
    return out - {name}


GRAPH = {m: _imports(m) for m in MODULES}


def _reach(start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for nxt in GRAPH[todo.pop()] - seen:
            seen.add(nxt)
            todo.append(nxt)
    return seen


def _is_application(m: str) -> bool:
    return any(m == a or m.startswith(a + ".") for a in APPLICATIONS)


def test_the_library_never_imports_its_applications():
    wrong = {m: sorted(a for a in GRAPH[m] if _is_application(a))
             for m in GRAPH if not _is_application(m)}
    assert {m: a for m, a in wrong.items() if a} == {}


def test_the_car_never_reaches_the_kc_rig():
    for car_side in ("vehicle.build", "vehicle.simulate", "vehicle.linkage.car",
                     "vehicle.linkage.setup", "vehicle.linkage.corner"):
        assert not _reach(car_side) & {"vehicle.linkage.rig", "vehicle.linkage.kc"}, car_side
    assert "vehicle.linkage.car" in _reach("vehicle.linkage.kc")     # the rig uses the car


def test_no_new_import_circle():
    circles = {frozenset({m} | {n for n in _reach(m) if m in _reach(n)})
               for m in GRAPH if m in _reach(m)}
    assert sum(map(len, GRAPH.values())) > 100          # the imports were read
    for c in circles:
        assert any(c <= allowed for allowed in OPEN_CIRCLES), sorted(c)
