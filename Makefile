# Two commands do all the set-up on a fresh machine:
#   make reproduce   creates .venv, installs upu3, runs `upu3 reproduce` (Figs. 2-5 into results/)
#   make test        creates .venv, installs upu3 with its test extras, runs ruff and pytest
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin

.PHONY: reproduce test lint bench clean

$(BIN)/python:
	$(PYTHON) -c 'import sys; assert sys.version_info >= (3, 11), "upu3 needs Python >= 3.11"'
	$(PYTHON) -m venv $(VENV)

$(VENV)/.installed-base: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(VENV)/.installed-test: pyproject.toml $(VENV)/.installed-base
	$(BIN)/python -m pip install --quiet -e '.[test,codegen,engines]'
	touch $@

reproduce: $(VENV)/.installed-base
	$(BIN)/upu3 reproduce

test: $(VENV)/.installed-test
	$(BIN)/ruff check src tests benchmarks tools
	$(BIN)/ruff format --check src tests benchmarks tools
	$(BIN)/python -m pytest

bench: $(VENV)/.installed-test
	$(BIN)/python benchmarks/bench_inverse_dynamics.py

clean:
	rm -rf $(VENV) results build src/*.egg-info .pytest_cache .ruff_cache
