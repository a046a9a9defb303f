# advcomm — every target installs into .venv on first use (idempotent).
SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip -q --disable-pip-version-check
STAMP := $(VENV)/.installed
export PATH := $(abspath $(VENV))/bin:$(PATH)
export MLFLOW_TRACKING_URI ?= sqlite:///mlflow.db

.DEFAULT_GOAL := help
.PHONY: help install test lint reproduce reproduce-cpu reproduce-cpu-status smoke demo time-thesis mlflow-ui clean

help: ## list the targets
	@grep -hE '^[a-zA-Z0-9_.%-]+:.*## ' $(MAKEFILE_LIST) | \
	  awk 'BEGIN {FS = ":.*## "}; {printf "  make %-21s %s\n", $$1, $$2}'

$(STAMP): pyproject.toml constraints.txt
	test -x $(PY) || python3 -m venv $(VENV)
	# torch first and pinned, so that nothing later resolves a CUDA build
	$(PIP) install -c constraints.txt torch==2.13.0
	$(PIP) install -c constraints.txt -e '.[dev]'
	# BenchMARL without its torchvision requirement (it never imports torchvision)
	$(PIP) install -c constraints.txt --no-deps benchmarl
	touch $@

install: $(STAMP) ## create .venv and install advcomm with pinned dependencies

lint: $(STAMP) ## ruff on the sources, stages, tests, benchmarks and tools
	$(VENV)/bin/ruff check src stages tests benchmarks tools

# One worker per usable CPU (nproc: affinity and cpusets count, hyperthreads too), at most
# four: the two end-to-end DAG runs are the critical path. Which tests share a worker:
# tests/conftest.py, pytest_collection_modifyitems.
TEST_WORKERS ?= $(shell nproc)
test: lint ## lint, then the test suite (unit, integration, smoke end-to-end); TEST_WORKERS=0 runs it without workers
	$(VENV)/bin/pytest -q -n $(TEST_WORKERS) --maxprocesses 4 --dist loadfile --no-loadscope-reorder

reproduce: $(STAMP) ## print its projected wall time here and the faster target, then `dvc repro` (params.yaml, thesis profile)
	$(PY) tools/projected_time.py
	$(VENV)/bin/dvc repro

reproduce-cpu: $(STAMP) ## the whole DAG on profiles/cpu.yaml in ./cpu-run (3 seeds, a stage's three at once on 2 CPU cores); results to docs/results/cpu/; RESUME=1 goes on with the copy's own code
	tools/reproduce_cpu.sh $(if $(RESUME),--resume)

reproduce-cpu-status: ## how far ./cpu-run has got: its sittings, wall time so far, the curves being written
	tools/reproduce_cpu.sh --status

smoke: $(STAMP) ## the whole DAG on the smoke profile, in a throw-away copy
	tools/smoke.sh

demo: $(STAMP) ## the DAG on the demo profile (learns visibly on a CPU) in ./demo-run
	tools/smoke.sh $(CURDIR)/demo-run profiles/demo.yaml

time-thesis: $(STAMP) ## measure the thesis profile's wall time here, stage by stage (~50 min on 2 CPU cores)
	$(PY) benchmarks/thesis_time.py --dest $(CURDIR)/timing-run --out $(CURDIR)/thesis_time.csv

table-%: $(STAMP) ## table-6.1 ... table-6.13: ours vs thesis, rebuilt here if built before, else the committed CPU run's; BUILD=1 rebuilds anyway
	$(PY) tools/show_table.py $(if $(BUILD),--build) $*

figure-%: $(STAMP) ## figure-6.1 ... figure-6.5: the PNG's path, rebuilt here if built before, else the committed CPU run's; BUILD=1 rebuilds anyway
	$(PY) tools/show_table.py $(if $(BUILD),--build) --figure $*

mlflow-ui: $(STAMP) ## serve the MLflow UI on the tracking store; prints the advcomm runs table's URL first
	$(PY) tools/mlflow_ui.py $(if $(PORT),--port $(PORT))

clean: ## remove caches (keeps .venv, data and the artefact store)
	rm -rf .pytest_cache .ruff_cache
	find . -name __pycache__ -not -path './$(VENV)/*' -prune -exec rm -rf {} +
