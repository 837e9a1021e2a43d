# Two commands for a fresh machine: `make demo` and `make test`.
# Each creates .venv with python3 -m venv and installs what it needs on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-all-test
DEMO_OUT ?= runs/demo

.PHONY: demo test lint typecheck unit clean venv

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[all,test]'
	$(BIN)/ackernav warmup
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(BIN)/ackernav demo -o $(DEMO_OUT)

lint: $(STAMP)
	$(BIN)/ruff check src tests

typecheck: $(STAMP)
	$(BIN)/mypy

unit: $(STAMP)
	$(BIN)/python -m pytest -n 2 --dist loadfile

test: lint typecheck unit

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache
