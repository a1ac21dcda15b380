# Quickstart: `make run` (set up .venv, install, run the main job) and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test docs lint bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/parallelgrasp reproduce --out out

# pytest builds the site too (tests/test_docs_site.py), so a broken page or reference fails it
test: $(STAMP)
	$(BIN)/ruff check src tests scripts benchmarks docs/hooks
	$(BIN)/lint-imports --no-logo
	$(BIN)/python -m pytest -q

# the documentation site, into site/ (open site/index.html); warnings are errors
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --site-dir site

bench: $(STAMP)
	$(BIN)/python benchmarks/workspace_speed.py

clean:
	rm -rf $(VENV) out site .pytest_cache .import_linter_cache
