# Quickstart: `make run` (set up .venv, install, run the main job) and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test lint bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/parallelgrasp reproduce --out out

test: $(STAMP)
	$(BIN)/ruff check src tests scripts benchmarks
	$(BIN)/lint-imports --no-logo
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python benchmarks/workspace_speed.py

clean:
	rm -rf $(VENV) out .pytest_cache .import_linter_cache
