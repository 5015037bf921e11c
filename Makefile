# sketchpatch developer commands. `make help` lists them.
PYTHON ?= python3
VENV ?= .venv
TORCH ?= torch==2.13.0
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PORT ?= 7860
CKPT ?=
# pytest-xdist workers: one per CPU (the 2-core machines run two, each one thread)
TEST_WORKERS ?= auto

.PHONY: help install test lint format demo web bench figures clean

help:  ## list the targets
	@grep -E '^[a-z]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  %-10s %s\n", $$1, $$2}'

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q "$(TORCH)"
	$(BIN)/python -m pip install -q -e ".[dev,svg,svg-out,web,woff,cluster]"
	touch $(STAMP)

install: $(STAMP)  ## create .venv with a CPU torch ($(TORCH)) and the package in editable mode

test: install  ## run the test suite (TEST_WORKERS=1 for one process)
	$(BIN)/python -m pytest -n $(TEST_WORKERS) --dist worksteal

lint: install  ## ruff lint + format check
	$(BIN)/ruff check src tests experiments
	$(BIN)/ruff format --check src tests experiments

format: install  ## apply ruff fixes and formatting
	$(BIN)/ruff check --fix src tests experiments
	$(BIN)/ruff format src tests experiments

demo: install  ## train a small model on a built-in style and stylize the sample sketches
	$(BIN)/python -m experiments.demo.demo.run

web: install  ## local web demo on http://127.0.0.1:7860/ (PORT=..., CKPT=a checkpoint to offer)
	$(BIN)/python -m sketchpatch.web --port $(PORT) $(if $(CKPT),--ckpt $(CKPT))

bench: install  ## training and stylization speed benchmarks -> experiments/speed/bench/bench.{json,md}
	$(BIN)/python -m experiments.speed.bench.run

figures: install  ## rebuild every committed figure and table from recorded runs, stamped (experiments/figures.py)
	$(BIN)/python -m experiments.figures

clean:  ## remove build products and caches (keeps .venv)
	rm -rf build dist *.egg-info .pytest_cache .ruff_cache outputs multirun
