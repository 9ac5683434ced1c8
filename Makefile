# Quick start: `make run` (set up and run the main job), `make test` (set up and run the tests).
# Every install takes the tested versions of constraints.txt; `make lock` refreshes them from
# the newest releases that pyproject.toml allows, `make test-latest` runs the tests on those.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
CONSTRAINTS := constraints.txt
EXTRAS := test,dask,docs

.PHONY: run test docs test-latest lock bench clean site prediction

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q -c $(CONSTRAINTS) pip

$(STAMP): pyproject.toml $(CONSTRAINTS) | $(BIN)/python
	$(BIN)/python -m pip install -q -c $(CONSTRAINTS) -e ".[$(EXTRAS)]"
	touch $(STAMP)

run: $(STAMP)
	MPLBACKEND=Agg $(BIN)/python -m wave_actuator_ocp.studies.main_job --out results --workers 2

# The site study of the shipped buoy year (NDBC 44005, 2012): every bin solved with its own
# spring and with the springs shared by the site (opt-in: 34 bins, about 45 min for their
# own springs and 45 min for the 44 designs on two workers, then the irregular realisations
# and the paper's 20 N/m design, about 4 min; resumable).
site: $(STAMP)
	MPLBACKEND=Agg $(BIN)/wave-ocp site --out results/site-study --workers 2

# What prediction is worth with the whole tank: four causal laws tuned (spring included), then
# three 1200 s realisations of each and the non-causal optimum on them (resumable; opt-in).
prediction: $(STAMP)
	MPLBACKEND=Agg $(BIN)/python -m wave_actuator_ocp.studies.prediction results/prediction --workers 2

# Two test processes (pytest-xdist; long tests stolen by an idle process): the suite is about
# 8 min of CPU, under 4 min on 2 cores.
test: $(STAMP)
	MPLBACKEND=Agg $(BIN)/python -m pytest -q -n 2 --dist worksteal

# The documentation site (Sphinx, warnings are errors); open docs/_build/html/index.html.
# It runs the examples (the gallery) and includes results/results.md from `make run`, if any.
docs: $(STAMP)
	MPLBACKEND=Agg $(BIN)/sphinx-build -W --keep-going -b html docs docs/_build/html

# The suite against the newest releases pyproject.toml allows (a separate venv; not in CI).
test-latest:
	rm -rf .venv-latest
	$(PYTHON) -m venv .venv-latest
	.venv-latest/bin/python -m pip install -q --upgrade pip
	.venv-latest/bin/python -m pip install -q --upgrade -e ".[$(EXTRAS)]"
	.venv-latest/bin/python -m pip freeze --exclude-editable | sed 's/^/  /'
	MPLBACKEND=Agg .venv-latest/bin/python -m pytest -q -n 2

# Re-resolve every dependency in a fresh venv and record the versions in constraints.txt.
lock:
	rm -rf .venv-lock
	$(PYTHON) -m venv .venv-lock
	.venv-lock/bin/python -m pip install -q --upgrade pip
	.venv-lock/bin/python -m pip install -q -e ".[$(EXTRAS)]"
	{ echo "# Tested versions of every direct and transitive dependency (Python 3.11, Linux x86_64)."; \
	  echo "# Installs use it: pip install -c constraints.txt -e '.[$(EXTRAS)]'. Refresh with 'make lock'."; \
	  .venv-lock/bin/python -m pip freeze --all --exclude-editable; } > $(CONSTRAINTS).new
	mv $(CONSTRAINTS).new $(CONSTRAINTS)
	rm -rf .venv-lock
	@echo "constraints.txt refreshed: run 'make test' before committing it"

bench: $(STAMP)
	$(BIN)/python benchmarks/simulate.py
	$(BIN)/python benchmarks/ocp.py
	$(BIN)/python benchmarks/sweep.py
	$(BIN)/python benchmarks/hydro.py
	$(BIN)/python benchmarks/irregular.py
	$(BIN)/python benchmarks/noncausal.py
	$(BIN)/python benchmarks/site.py --quick

clean:
	rm -rf $(VENV) .venv-latest .venv-lock results docs/_build docs/_generated \
	  docs/auto_examples docs/sg_execution_times.rst
