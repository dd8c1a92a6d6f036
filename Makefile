# seatfit: `make demo` and `make test` are all a new user needs.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: install test demo bench sample-data clean

install: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev,cohort,tdms,uff]'
	touch $(STAMP)

# Two workers (or one per core), each taking whole test files so module fixtures are
# built once; `make test PYTEST_ARGS=` runs in one process.
# One BLAS thread per process (seatfit/threads.py): the workers already fill the cores.
PYTEST_ARGS ?= -n auto --dist loadfile
ONE_BLAS_THREAD := OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
test: install
	$(ONE_BLAS_THREAD) $(PY) -m pytest -q --durations=15 $(PYTEST_ARGS)

# The user's loop on the sample lateral study: estimate + fit, diagnose, refit with
# the suggested effect, report; the objective before and after is printed.
# DEMO_OUT is the folder of the store, suggested config and report (make demo DEMO_OUT=/tmp/d).
DEMO_OUT ?= results
demo: install
	$(VENV)/bin/seatfit run configs/demo.yaml --out $(DEMO_OUT)/demo.h5 --quiet
	$(VENV)/bin/seatfit diagnose configs/demo.yaml --store $(DEMO_OUT)/demo.h5 --write-config $(DEMO_OUT)/demo-suggested.yaml
	$(VENV)/bin/seatfit fit $(DEMO_OUT)/demo-suggested.yaml --quiet
	$(VENV)/bin/seatfit report $(DEMO_OUT)/demo-suggested.yaml --out $(DEMO_OUT)/demo-report

bench: install
	for b in benchmarks/bench_*.py; do echo "== $$b"; $(ONE_BLAS_THREAD) $(PY) $$b || exit 1; done

sample-data: install
	$(PY) sample_data/make_sample_data.py
	$(PY) sample_data/make_impact_data.py
	$(PY) sample_data/make_localised_data.py

clean:
	rm -rf $(VENV) results .pytest_cache
