# Two commands for a new user: `make demo` and `make test`. Both create .venv when needed.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
OUT    ?= out/demo
# The suite runs on both cores (pytest-xdist); TEST_WORKERS=0 runs it in one process.
TEST_WORKERS ?= 2
export MUJOCO_GL ?= egl
export PYOPENGL_PLATFORM ?= egl

.PHONY: demo test venv bench mutation clean

venv: $(STAMP)

$(STAMP): pyproject.toml requirements.lock
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.lock
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/vehicle demo --out $(OUT)

test: $(STAMP)
	$(PY) -m pytest -q -n $(TEST_WORKERS)

# Mutation testing of the physics core (not part of `make test`; README "Mutation testing").
# One module: `make mutation MODULES=fiala`; all of tests/mutation/modules.toml by default.
mutation: $(STAMP)
	$(PY) tests/mutation/run.py $(MODULES)

bench: $(STAMP)
	$(PY) bench/bench_step.py
	$(PY) bench/bench_build.py
	$(PY) bench/bench_lean.py
	$(PY) bench/bench_fleet.py
	$(PY) bench/bench_linkage.py

clean:
	rm -rf $(VENV) out build *.egg-info
