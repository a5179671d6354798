# priorlib — set-up, reproduction and tests. Only Python 3.11 is needed on the machine.
PYTHON ?= python3.11
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: reproduce test lab venv benchmarks clean-venv

# (Re)create .venv when it is missing or older than the lock (or pyproject.toml).
$(STAMP): environment.lock pyproject.toml
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -r environment.lock
	$(PY) -m pip install --quiet -e . --no-deps
	touch $(STAMP)

venv: $(STAMP)

## every chapter at the default profile -> figures/, data/results/, figures/README.md
reproduce: $(STAMP)
	$(PY) -m priorlib run all --profile default
	$(PY) -m priorlib report

## pytest on the package + nbval on every notebook at the smoke profile
test: $(STAMP)
	PRIORLIB_PROFILE=smoke MPLBACKEND=Agg $(PY) -m pytest -q tests notebooks --nbval-lax --nbval-current-env

## JupyterLab on notebooks/
lab: $(STAMP)
	$(VENV)/bin/jupyter lab notebooks/

benchmarks: $(STAMP)
	$(PY) benchmarks/value_iteration.py
	$(PY) benchmarks/nav_world.py
	$(PY) benchmarks/pirate.py
	$(PY) benchmarks/slam.py
	$(PY) benchmarks/agents.py

clean-venv:
	rm -rf $(VENV)
