# priorlib — set-up, reproduction and tests. Only Python 3.11 is needed on the machine.
PYTHON ?= python3.11
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: figures book reproduce verify test lab venv benchmarks clean-venv

# (Re)create .venv when it is missing or older than the lock (or pyproject.toml). pip installs without byte-compiling
# and compileall compiles on both cores (pip compiles on one; where PYTHONDONTWRITEBYTECODE is set nothing is
# compiled on import), skipping, as pip does, the few files some packages ship that are not Python 3.
$(STAMP): environment.lock pyproject.toml
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --no-compile -r environment.lock
	$(PY) -m compileall -q -j 0 $(VENV)/lib > /dev/null || true
	$(PY) -m pip install --quiet -e . --no-deps
	touch $(STAMP)

venv: $(STAMP)

## redraw figures/ and figures/README.md from the published results in data/results/ (computes nothing, ~1 min)
figures: $(STAMP)
	$(PY) -m priorlib figures all

## the static site book/ (ignored): the claims report as its front page, a page per chapter from the notebook executed
## at default in the figures-only mode (no unit recomputed, ~1 min per chapter); open book/index.html
book: $(STAMP)
	$(PY) -m priorlib book

## recompute every published result from scratch into data/verify/recomputed-<commit>/ (never over the
## published ones) and compare: data/verify/README.md (~2 h on 2 cores)
reproduce: $(STAMP)
	$(PY) -m priorlib reproduce all

## the comparison alone, over a finished (or interrupted) reproduce
verify: $(STAMP)
	$(PY) -m priorlib verify all

## pytest on the package + nbval on every notebook at the smoke profile, one test worker per logical CPU (at most 4);
## a file's tests stay in one worker, in order (a notebook's cells share a kernel; tests/conftest.py). The test workers
## fill the cores, so a notebook runs its units in its own process (PRIORLIB_WORKERS=1) instead of a pool on top of
## them; the pools and Ray are tested by tests/report/test_executors.py, test_store_parallel.py, test_backends.py.
test: $(STAMP)
	PRIORLIB_PROFILE=smoke PRIORLIB_PROGRESS=text PRIORLIB_WORKERS=1 MPLBACKEND=Agg $(PY) -m pytest -q \
	  -n logical --maxprocesses 4 --dist loadgroup tests notebooks --nbval-lax --nbval-current-env

## JupyterLab on notebooks/ (at the default profile; `PRIORLIB_PROFILE=smoke make lab` opens every notebook at smoke). A
## notebook saved there is stripped of its outputs (jupyter_server_config.py). As root (a container) it passes
## --allow-root, which Jupyter otherwise refuses.
lab: $(STAMP)
	$(VENV)/bin/jupyter lab --config=jupyter_server_config.py $(if $(filter 0,$(shell id -u)),--allow-root) notebooks/

benchmarks: $(STAMP)
	$(PY) benchmarks/value_iteration.py
	$(PY) benchmarks/nav_world.py
	$(PY) benchmarks/pirate.py
	$(PY) benchmarks/slam.py
	$(PY) benchmarks/agents.py
	$(PY) benchmarks/learning.py --throughput-only
	$(PY) benchmarks/determinism.py --settings native,native_repeat,pinned_compatible,priorlib_default

clean-venv:
	rm -rf $(VENV)
