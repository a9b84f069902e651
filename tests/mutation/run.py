"""Mutation testing of the physics core with mutmut (``make mutation``; issue 20).

Usage (from the repository root, with the project's venv)::

    .venv/bin/python tests/mutation/run.py                 # every module of modules.toml
    .venv/bin/python tests/mutation/run.py fiala metrics   # some of them
    .venv/bin/python tests/mutation/run.py --list          # the modules and their tests
    .venv/bin/python tests/mutation/run.py fiala --tests tests/test_tyre_rig.py
                                                           # another test selection
    .venv/bin/python tests/mutation/run.py --report        # the last results again
    .venv/bin/python tests/mutation/run.py --update fiala  # re-run only survivors and the
                                                           # mutants of changed functions

For each module (one at a time) a scratch copy of the package and the tests is made in
``build/mutation/<module>/`` and mutmut runs there, with ``VEHICLE_NO_JIT=1`` so that every
kernel is the plain Python mutmut can see into. mutmut does not mutate decorated functions;
in the scratch copy of the module under test two decorators are therefore written another
way, with the same meaning:

* ``@jit`` is removed: with ``VEHICLE_NO_JIT=1`` it is the identity (vehicle/_jit.py);
* ``@property`` on a method becomes ``name = property(name)`` after the method.

The repository itself is never modified. Each surviving mutant is then either matched by an
entry of ``tests/mutation/equivalent.toml`` (module, function, the line before and after the
mutation, and why the mutant cannot change a result) or reported as a survivor with its diff.

Score per module: killed / (all - equivalent - not scored), where "all" counts survivors,
mutants no selected test calls ("no tests") and time-outs as not killed, and "not scored"
are the not-killed mutants in code that modules.toml leaves to a later phase of issue 20
(``deferred_functions``, ``deferred_lines``: code another stream is changing) or names as
tooling (``tooling_functions``). The run exits with status 1
when a module scores below ``TARGET`` or a survivor is not explained.
"""
from __future__ import annotations

import argparse
import ast
import json
import os
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
WORK = ROOT / "build" / "mutation"
TARGET = 0.90   # issue 20: at least 90 % of the non-equivalent mutants killed per module

STATUS_ORDER = ("killed", "survived", "no tests", "timeout", "suspicious", "segfault",
                "skipped", "not checked")


def load_modules() -> dict[str, dict]:
    return tomllib.loads((HERE / "modules.toml").read_text(encoding="utf-8"))


def load_equivalents() -> dict[str, list[dict]]:
    """``{module: [{function or functions, before, after, why}, ...]}`` from
    equivalent.toml; an entry with ``rule = "case"`` instead of before/after matches every
    mutant of its functions that changes only the letter case of the line (keys looked up
    case-insensitively)."""
    data = tomllib.loads((HERE / "equivalent.toml").read_text(encoding="utf-8"))
    for module, entries in data.items():
        for e in entries:
            if "functions" in e:           # one reason for the same line in several functions
                e.setdefault("function", "")
            if e.get("rule") == "case":    # any mutant that only changes letter case
                e.setdefault("before", "")
                e.setdefault("after", "")
            missing = {"function", "before", "after", "why"} - set(e)
            if missing:
                raise SystemExit(f"equivalent.toml [[{module}]] {e}: missing {sorted(missing)}")
    return data


# ------------------------------------------------------------------ preparing the copy --
# Decorators written as a call after the function (same meaning) so that mutmut, which skips
# decorated functions, mutates the body. ``jit`` is dropped instead: under VEHICLE_NO_JIT=1 it
# is the identity (vehicle/_jit.py). Decorators with arguments (``@jit(inline=...)``,
# ``@dataclass(...)``, numba's ``@overload``/``@intrinsic``/``@cfunc``) are left alone except
# ``jit(...)``, which is dropped likewise.
_CALL_AFTER = ("property", "staticmethod", "classmethod", "cached_property")


def rewrite_decorators(source: str) -> str:
    """``@jit`` / ``@jit(...)`` removed; ``@property``, ``@staticmethod``, ``@classmethod``,
    ``@cached_property`` and the module's own single-name decorators of top-level functions
    (``@_once_per_parameter_set``) written as ``name = deco(name)`` after the function."""
    tree = ast.parse(source)
    own = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    lines = source.splitlines(keepends=True)
    edits: list[tuple[int, str, str]] = []   # (line index, "drop" | "after", text)
    for node in ast.walk(tree):
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        for dec in node.decorator_list:
            target = dec.func if isinstance(dec, ast.Call) else dec
            name = target.id if isinstance(target, ast.Name) else getattr(target, "attr", "")
            call_after = not isinstance(dec, ast.Call) and (name in _CALL_AFTER or name in own)
            if name != "jit" and not call_after:
                continue
            if dec.lineno != dec.end_lineno or len(node.decorator_list) != 1:
                raise SystemExit(f"cannot rewrite the decorator of {node.name} (line "
                                 f"{dec.lineno}): one single-line decorator expected")
            edits.append((dec.lineno - 1, "drop", ""))
            if call_after:
                indent = lines[node.lineno - 1][:node.col_offset]
                edits.append((node.end_lineno - 1, "after",
                              f"{indent}{node.name} = {name}({node.name})\n"))
    for index, kind, text in sorted(edits, reverse=True):
        if kind == "drop":
            lines[index] = "\n"       # keep the line numbers of the rest
        else:
            lines.insert(index + 1, text)
    return "".join(lines)


# Appended to the scratch copy's tests/conftest.py: mutmut runs each mutant in a process
# forked after the clean run, so a memo filled then (vehicle.derived's per-parameter-set
# memo of derive(), the lru caches of preset files and tyre checks) would hand a mutant the
# unmutated results; every test starts with them empty.
_FRESH_MEMOS = """

@pytest.fixture(autouse=True)
def _mutation_fresh_memos():
    import functools
    import vehicle.derived, vehicle.params, vehicle.stability
    from vehicle.tyres import checks
    for cell in vehicle.derived.derive.__closure__ or ():
        if isinstance(cell.cell_contents, dict):
            cell.cell_contents.clear()
    for mod in (vehicle.params, vehicle.stability, checks):
        for obj in vars(mod).values():
            if hasattr(obj, "cache_clear"):
                obj.cache_clear()
    yield
"""


def add_fresh_memos(tests_dir: Path) -> None:
    conftest = tests_dir / "conftest.py"
    text = conftest.read_text(encoding="utf-8") if conftest.exists() else ""
    if "import pytest" not in text:
        text = "import pytest\n" + text
    conftest.write_text(text + _FRESH_MEMOS, encoding="utf-8")


def prepare(name: str, spec: dict, tests: list[str], pytest_args: list[str],
            work: Path) -> Path:
    """A fresh ``work`` folder with the package, the tests and mutmut's config."""
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".pytest_cache")
    shutil.copytree(ROOT / "vehicle", work / "vehicle", ignore=ignore)
    shutil.copytree(ROOT / "tests", work / "tests", ignore=ignore)
    add_fresh_memos(work / "tests")
    src = work / spec["source"]
    src.write_text(rewrite_decorators(src.read_text(encoding="utf-8")), encoding="utf-8")
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    markers = pyproject["tool"]["pytest"]["ini_options"].get("markers", [])
    config = {
        "source_paths": ["vehicle"],
        "only_mutate": [spec["source"]],
        "pytest_add_cli_args_test_selection": tests,
        "pytest_add_cli_args": ["-p", "no:cacheprovider", "-q", *pytest_args],
        "timeout_multiplier": 10.0,
        "timeout_constant": 5.0,
        "use_git_change_detection": False,
    }
    text = "[tool.mutmut]\n" + "".join(f"{k} = {json.dumps(v)}\n" for k, v in config.items())
    text += "\n[tool.pytest.ini_options]\nmarkers = " + json.dumps(markers) + "\n"
    (work / "pyproject.toml").write_text(text, encoding="utf-8")
    return work


# ---------------------------------------------------------------------- the results --
_DUMP = r"""
import json, sys
from mutmut.mutation.data import SourceFileMutationData
from mutmut.mutation.diff_apply import get_diff_for_mutant
from mutmut.stats import status_by_exit_code
from mutmut.utils.file_utils import walk_mutatable_files
out = []
for path in walk_mutatable_files():
    m = SourceFileMutationData(path=path)
    m.load()
    for key, code in m.exit_code_by_key.items():
        status = status_by_exit_code[code]
        diff = "" if status == "killed" else get_diff_for_mutant(key, path=path)
        out.append({"name": key, "status": status, "diff": diff})
json.dump(out, sys.stdout)
"""


def changed_lines(diff: str) -> tuple[str, str]:
    """The removed and the added lines of a unified diff, stripped and joined by ' / '."""
    body = [ln for ln in diff.splitlines()[2:] if ln[:1] in "+-"]
    before = " / ".join(ln[1:].strip() for ln in body if ln.startswith("-"))
    after = " / ".join(ln[1:].strip() for ln in body if ln.startswith("+"))
    return before, after


def function_of(mutant: str) -> str:
    """``vehicle.tyres.fiala.x_fiala_forces__mutmut_12`` -> ``fiala_forces``; methods
    (``xǁClassǁmethod__mutmut_3``) -> ``Class.method``."""
    tail = mutant.rpartition(".")[2]
    tail = tail[2:] if tail.startswith("x_") else tail.lstrip("x")
    tail = tail.rpartition("__mutmut_")[0]
    parts = [p for p in tail.split("ǁ") if p]
    return ".".join(parts)


def is_deferred(m: dict, spec: dict) -> bool:
    """A mutant in code that modules.toml does not score: deferred to a later phase (another
    stream is changing it: ``deferred_functions``, or a changed line holding one of the
    ``deferred_lines`` words) or tooling rather than physics (``tooling_functions``: timing
    benchmarks, numba helpers that do nothing under VEHICLE_NO_JIT=1)."""
    if m["function"] in spec.get("deferred_functions", []) + spec.get("tooling_functions", []):
        return True
    return any(w in m["before"] for w in spec.get("deferred_lines", []))


def classify(name: str, mutants: list[dict], equivalents: dict[str, list[dict]],
             spec: dict | None = None) -> dict:
    """Counts per status, with survivors that match equivalent.toml moved to 'equivalent'
    and the not-killed mutants of deferred code to 'deferred' (neither is scored)."""
    spec = spec or {}
    entries = equivalents.get(name, [])
    used = [0] * len(entries)
    counts = {s: 0 for s in STATUS_ORDER}
    counts["equivalent"] = 0
    counts["deferred"] = 0
    unexplained = []
    for m in mutants:
        status = m["status"]
        if status != "killed":
            m["function"] = function_of(m["name"])
            m["before"], m["after"] = changed_lines(m["diff"])
            if is_deferred(m, spec):
                status = "deferred"
        if status == "survived":
            for i, e in enumerate(entries):
                if m["function"] in e.get("functions", [e["function"]]) and (
                        (e["before"] == m["before"] and e["after"] == m["after"])
                        or (e.get("rule") == "case" and m["before"] != m["after"]
                            and m["before"].lower() == m["after"].lower())):
                    status = "equivalent"
                    used[i] += 1
                    m["why"] = e["why"]
                    break
        m["class"] = status
        counts[status] = counts.get(status, 0) + 1
        if status not in ("killed", "equivalent", "deferred"):
            unexplained.append(m)
    total = len(mutants)
    scored = total - counts["equivalent"] - counts["deferred"]
    score = counts["killed"] / scored if scored else 1.0
    stale = [e for e, n in zip(entries, used) if n == 0]
    return {"counts": counts, "total": total, "score": score, "unexplained": unexplained,
            "stale": stale}


def work_dir(name: str, custom_tests: bool) -> Path:
    """build/mutation/<name>/, or <name>-tests/ for a run with other test files (so that it
    never overwrites the module's own results)."""
    return WORK / (f"{name}-tests" if custom_tests else name)


def selected_names(spec: dict) -> list[str]:
    """mutmut's name patterns for a module whose modules.toml entry lists ``functions``
    (only those are mutated: a bounded run of a large module; an update runs them all
    again); [] = every mutant (an update: those without a result)."""
    if "functions" not in spec:
        return []
    module = spec["source"][:-3].replace("/", ".")
    out = []
    for f in spec["functions"]:
        cls, _, meth = f.rpartition(".")
        out.append(f"{module}.xǁ{cls}ǁ{meth}__mutmut_*" if cls
                   else f"{module}.x_{f}__mutmut_*")
    return out


def in_selection(spec: dict, mutants: list[dict]) -> list[dict]:
    """The mutants of the entry's ``functions`` (all without that key)."""
    if "functions" not in spec:
        return mutants
    keep = set(spec["functions"])
    return [m for m in mutants if function_of(m["name"]) in keep]


def run_module(name: str, spec: dict, tests: list[str] | None, children: int) -> dict:
    work = prepare(name, spec, tests or spec["tests"], spec.get("pytest_args", []),
                   work_dir(name, bool(tests)))
    tests = tests or spec["tests"]
    env = dict(os.environ, VEHICLE_NO_JIT="1", MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"),
               PYTHONDONTWRITEBYTECODE="1")
    print(f"== {name}: mutating {spec['source']} against {' '.join(tests)} "
          f"({children} process(es))", flush=True)
    t0 = time.perf_counter()
    with open(work / "mutmut.log", "w", encoding="utf-8") as log:
        rc = subprocess.run([sys.executable, "-m", "mutmut", "run", "--max-children",
                             str(children), *selected_names(spec)], cwd=work, env=env,
                            stdout=log, stderr=subprocess.STDOUT).returncode
    elapsed = time.perf_counter() - t0
    if rc != 0:
        tail = (work / "mutmut.log").read_text(encoding="utf-8", errors="replace")[-3000:]
        raise SystemExit(f"mutmut failed on {name} (exit {rc}); end of {work}/mutmut.log:\n"
                         f"{tail}")
    dump = subprocess.run([sys.executable, "-c", _DUMP], cwd=work, env=env, check=True,
                          capture_output=True, text=True).stdout
    result = {"module": name, "source": spec["source"], "tests": tests,
              "seconds": elapsed, "mutants": in_selection(spec, json.loads(dump))}
    (work / "result.json").write_text(json.dumps(result, indent=1), encoding="utf-8")
    return result


_RESET = r"""
import sys
from mutmut.mutation.data import SourceFileMutationData
from mutmut.stats import status_by_exit_code
from mutmut.utils.file_utils import walk_mutatable_files
n = 0
for path in walk_mutatable_files():
    m = SourceFileMutationData(path=path)
    m.load()
    for key, code in m.exit_code_by_key.items():
        if code is not None and status_by_exit_code[code] != "killed":
            m.exit_code_by_key[key] = None
            n += 1
    m.save()
print(n)
"""


def update_module(name: str, spec: dict, children: int, reset: bool = True) -> dict:
    """Bring the last run of ``name`` up to date without running every mutant again: the
    package and the tests are copied afresh into its folder; mutmut itself regenerates the
    mutants of the functions whose source changed (and drops the results of those) and keeps
    the verdicts of the others; the mutants the last run did not kill are reset, so they run
    again against the current tests (not with ``reset=False``: an interrupted update goes
    on where it stopped). Without a previous run this is a full run."""
    work = work_dir(name, False)
    if not (work / "result.json").exists() or not (work / "mutants").is_dir():
        return run_module(name, spec, None, children)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".pytest_cache")
    for sub in ("vehicle", "tests"):
        for dest in (work / sub, work / "mutants" / sub):
            if sub == "vehicle" and dest.parent.name == "mutants":
                continue                  # mutmut writes mutants/vehicle itself
            shutil.rmtree(dest, ignore_errors=True)
            shutil.copytree(ROOT / sub, dest, ignore=ignore)
            if sub == "tests":
                add_fresh_memos(dest)
    src = work / spec["source"]
    src.write_text(rewrite_decorators(src.read_text(encoding="utf-8")), encoding="utf-8")
    env = dict(os.environ, VEHICLE_NO_JIT="1", MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"),
               PYTHONDONTWRITEBYTECODE="1")
    reset = subprocess.run([sys.executable, "-c", _RESET], cwd=work, env=env, check=True,
                           capture_output=True, text=True).stdout.strip() if reset else "no"
    print(f"== {name}: updating ({reset} not-killed mutants again, and those of changed "
          f"functions) against {' '.join(spec['tests'])}", flush=True)
    t0 = time.perf_counter()
    with open(work / "mutmut.log", "a", encoding="utf-8") as log:
        rc = subprocess.run([sys.executable, "-m", "mutmut", "run", "--max-children",
                             str(children), *selected_names(spec)],
                            cwd=work, env=env, stdout=log, stderr=subprocess.STDOUT).returncode
    if rc != 0:
        raise SystemExit(f"mutmut failed on {name} (exit {rc}); see {work}/mutmut.log")
    dump = subprocess.run([sys.executable, "-c", _DUMP], cwd=work, env=env, check=True,
                          capture_output=True, text=True).stdout
    previous = json.loads((work / "result.json").read_text(encoding="utf-8"))
    # "seconds" stays the time of the last full run (what `make mutation` costs)
    result = dict(previous, mutants=in_selection(spec, json.loads(dump)),
                  update_seconds=time.perf_counter() - t0)
    (work / "result.json").write_text(json.dumps(result, indent=1), encoding="utf-8")
    return result


def report(results: list[dict], equivalents: dict[str, list[dict]],
           modules: dict[str, dict]) -> bool:
    """Print the table and the unexplained survivors; True when every module passes."""
    ok = True
    rows = []
    for r in results:
        c = classify(r["module"], r["mutants"], equivalents, modules.get(r["module"]))
        k = c["counts"]
        rows.append((r["module"], c["total"], k["killed"], k["survived"], k["equivalent"],
                     k["timeout"], k["no tests"], k["deferred"], c["score"], r["seconds"]))
        for m in c["unexplained"]:
            ok = False
            print(f"\n-- {r['module']}: {m['class']}: {m['name']}\n{m['diff']}")
        for e in c["stale"]:
            print(f"\n-- {r['module']}: equivalent.toml entry matches no surviving mutant "
                  f"(fixed by a test, or the code moved): {e['function']}: {e['before']!r} "
                  f"-> {e['after']!r}")
        if c["score"] < TARGET:
            ok = False
    print("\n| module | mutants | killed | survived | equivalent | timed out | no tests "
          "| not scored | score | run time |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for mod, total, kil, sur, eq, to, nt, dfr, score, sec in rows:
        print(f"| {mod} | {total} | {kil} | {sur} | {eq} | {to} | {nt} | {dfr} "
              f"| {100 * score:.1f} % | {sec / 60:.1f} min |")
    print(f"\nscore = killed / (mutants - equivalent - not scored); target {100 * TARGET:.0f} % "
          f"per module. Not scored: not-killed mutants in code modules.toml defers to a later "
          f"phase or names as tooling.")
    return ok


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("modules", nargs="*", help="module keys of modules.toml (default: all)")
    ap.add_argument("--list", action="store_true", help="list the modules and their tests")
    ap.add_argument("--tests", nargs="+", help="run the mutants against these test files")
    ap.add_argument("--update", "--recheck", action="store_true",
                    help="bring the last run up to date: run again the mutants it did not "
                         "kill and those of functions changed since")
    ap.add_argument("--resume", action="store_true",
                    help="with --update: go on with an interrupted update (no reset)")
    ap.add_argument("--report", action="store_true",
                    help="report the results of the last run again (no mutation run)")
    ap.add_argument("--max-children", type=int, default=int(os.environ.get("MUTATION_JOBS", 2)),
                    help="test processes at once (default 2, or $MUTATION_JOBS)")
    args = ap.parse_args(argv)
    modules = load_modules()
    if args.list:
        for key, spec in modules.items():
            print(f"{key}: {spec['source']} <- {' '.join(spec['tests'])}")
        return 0
    unknown = [m for m in args.modules if m not in modules]
    if unknown:
        ap.error(f"unknown module(s) {', '.join(unknown)}; valid: {', '.join(modules)}")
    names = args.modules or list(modules)
    equivalents = load_equivalents()
    results = []
    for name in names:
        if args.report:
            path = work_dir(name, bool(args.tests)) / "result.json"
            if not path.exists():
                ap.error(f"{path}: no results; run the module first")
            results.append(json.loads(path.read_text(encoding="utf-8")))
        elif args.update:
            results.append(update_module(name, modules[name], args.max_children,
                                         reset=not args.resume))
        else:
            results.append(run_module(name, modules[name], args.tests, args.max_children))
    return 0 if report(results, equivalents, modules) else 1


if __name__ == "__main__":
    sys.exit(main())
