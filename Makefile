# Two commands do all the set-up on a fresh machine:
#   make reproduce   creates .venv, installs upu3, runs `upu3 reproduce` (Figs. 2-5 into results/)
#   make test        creates .venv, installs upu3 with its test extras, runs ruff and pytest
# and CI adds
#   make test-floor  the test suite but the slow tests (the documentation site's kept), in
#                    .venv-floor, with the lowest versions pyproject.toml declares
#                    (.ci/floor.txt): every extra's floor is exercised, the long
#                    simulations and subprocess pipelines run once, at the newest versions
#   make docs        the documentation site into site/ (mkdocs build --strict)
# and, while working,
#   make test-fast   the tests but the slow, browser, dask and engines ones (markers in
#                    pyproject.toml); on another Python, e.g.
#                    make test-fast PYTHON=python3.13 VENV=.venv-newest
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
FLOOR_VENV ?= .venv-floor
FLOOR_BIN := $(FLOOR_VENV)/bin
# One pytest-xdist worker a core; the tests that share a started browser, a Dask scheduler
# or the one `upu3 reproduce` run the tests read go to one worker (tests/conftest.py groups
# them), which compiles nothing: the kernel is compiled into numba's cache before the
# workers start (tests/conftest.py).
WORKERS ?= auto
XDIST := -n $(WORKERS) --dist loadgroup
# The slowest tests of every run, printed at its end (where the time goes, in CI logs too).
DURATIONS := --durations=25 --durations-min=2.0
# numba's cache of the kernel, one folder per venv (the floor's numba writes another
# machine code), shared by the workers and every upu3 process the tests start.
NUMBA_CACHE = NUMBA_CACHE_DIR=$(abspath $(VENV))/numba-cache
FLOOR_NUMBA_CACHE = NUMBA_CACHE_DIR=$(abspath $(FLOOR_VENV))/numba-cache
FAST := not slow and not browser and not dask and not engines
FLOOR := not slow or site
# Packages are installed by uv (pinned here; pip installs it into each venv): on this
# 2-core machine it installed the test and docs extras into a new venv in 86 s, where pip
# took 517 s in the same run (docs/performance.md). Bytecode is compiled at install, as pip
# does, and upu3's own sources before a run (COMPILE): where PYTHONDONTWRITEBYTECODE is set,
# as on the machines this is built on, Python would otherwise compile every module again
# in every process (each `upu3` the tests start).
UV_VERSION := 0.13.15
UV = $(BIN)/uv pip install --quiet --compile-bytecode --python $(BIN)/python
FLOOR_UV = $(FLOOR_BIN)/uv pip install --quiet --compile-bytecode --python $(FLOOR_BIN)/python
COMPILE = -m compileall -q src/upu3

.PHONY: reproduce test test-fast test-floor lint bench docs clean

$(BIN)/python:
	$(PYTHON) -c 'import sys; assert sys.version_info >= (3, 11), "upu3 needs Python >= 3.11"'
	$(PYTHON) -m venv $(VENV)

$(BIN)/uv: | $(BIN)/python
	$(BIN)/python -m pip install --quiet uv==$(UV_VERSION)

$(VENV)/.installed-base: pyproject.toml | $(BIN)/uv
	$(UV) -e .
	touch $@

$(VENV)/.installed-test: pyproject.toml $(VENV)/.installed-base
	$(UV) -e '.[test,codegen,engines,report,sweep]'
	touch $@

$(VENV)/.installed-docs: pyproject.toml $(VENV)/.installed-base
	$(UV) -e '.[docs]'
	touch $@

reproduce: $(VENV)/.installed-base
	$(BIN)/python $(COMPILE)
	$(NUMBA_CACHE) $(BIN)/upu3 reproduce

test: $(VENV)/.installed-test $(VENV)/.installed-docs
	$(BIN)/ruff check src tests benchmarks tools
	$(BIN)/ruff format --check src tests benchmarks tools
	$(BIN)/python $(COMPILE)
	$(NUMBA_CACHE) $(BIN)/python -m pytest $(XDIST) $(DURATIONS)

test-fast: $(VENV)/.installed-test
	$(BIN)/python --version
	$(BIN)/python $(COMPILE)
	$(NUMBA_CACHE) $(BIN)/python -m pytest $(XDIST) $(DURATIONS) -m "$(FAST)"

$(FLOOR_BIN)/python:
	$(PYTHON) -c 'import sys; assert sys.version_info >= (3, 11), "upu3 needs Python >= 3.11"'
	$(PYTHON) -m venv $(FLOOR_VENV)

$(FLOOR_BIN)/uv: | $(FLOOR_BIN)/python
	$(FLOOR_BIN)/python -m pip install --quiet uv==$(UV_VERSION)

# Exactly the floors (-r), and upu3 under them as constraints (-c): uv refuses if
# pyproject.toml no longer admits them.
$(FLOOR_VENV)/.installed: pyproject.toml .ci/floor.txt | $(FLOOR_BIN)/uv
	$(FLOOR_UV) -r .ci/floor.txt
	$(FLOOR_UV) -c .ci/floor.txt -e .
	touch $@

test-floor: $(FLOOR_VENV)/.installed
	$(FLOOR_BIN)/uv pip list --python $(FLOOR_BIN)/python --format=freeze | grep -iE '^(numpy|scipy|matplotlib|numba|pytest|pytest-xdist|hypothesis|mujoco|plotly|playwright|dask|distributed|pandas|pyarrow|tqdm|mkdocs|mkdocs-material|mkdocstrings|mkdocstrings-python)=='
	$(FLOOR_BIN)/python $(COMPILE)
	$(FLOOR_NUMBA_CACHE) $(FLOOR_BIN)/python -m pytest -p no:cacheprovider $(XDIST) $(DURATIONS) -m "$(FLOOR)"

# Prints the figures and writes them to docs/performance/<machine>.json (the docs'
# performance page renders one table per file there).
bench: $(VENV)/.installed-test
	$(NUMBA_CACHE) $(BIN)/python benchmarks/bench_kernel.py --data docs/performance

# The site, strictly (a warning, a broken link or a missing reference fails), into site/.
docs: $(VENV)/.installed-docs
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --site-dir site

clean:
	rm -rf $(VENV) $(FLOOR_VENV) .venv-newest results build site src/*.egg-info .pytest_cache .ruff_cache
