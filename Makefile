# Quick start: `make run` (set up and run the main job), `make test` (set up and run the tests).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q -e ".[test,dask]"
	touch $(STAMP)

run: $(STAMP)
	MPLBACKEND=Agg $(BIN)/python -m wave_actuator_ocp.studies.main_job --out results --workers 2

test: $(STAMP)
	MPLBACKEND=Agg $(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python benchmarks/simulate.py
	$(BIN)/python benchmarks/ocp.py
	$(BIN)/python benchmarks/sweep.py
	$(BIN)/python benchmarks/hydro.py
	$(BIN)/python benchmarks/irregular.py

clean:
	rm -rf $(VENV) results
