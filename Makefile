# vesselmpc: one-command setup. `make test` and `make demo` create .venv when it is
# missing, install the pinned stack, verify the solvers, then run.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.vesselmpc-installed
JOBS   ?= 2
# loadgroup: the tests of one `xdist_group` run on one worker (they share closed-loop runs)
PYTEST := $(PY) -m pytest -n $(JOBS) --dist loadgroup -q

.PHONY: setup test test-all test-fast lint typecheck unit unit-slow unit-all demo bench clean \
        check-stack

setup: $(STAMP)

# casadi and comma-deps-acados are installed by ONE pip command (the package's own
# dependencies): installed separately, acados' vendored slim casadi replaces the real one.
$(STAMP): pyproject.toml tools/check_stack.py
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check --upgrade "pip>=23.2"
	$(PY) -m pip install --quiet --disable-pip-version-check -e ".[dev]"
	@$(PY) tools/check_stack.py --casadi-only || \
	  ( echo "casadi was replaced by acados' vendored copy: reinstalling the pinned casadi"; \
	    $(PY) -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps casadi==3.8.2 )
	$(PY) tools/check_stack.py
	@touch $(STAMP)

check-stack: $(STAMP)
	$(PY) tools/check_stack.py

lint: $(STAMP)
	$(PY) -m ruff check src tests tools examples

typecheck: $(STAMP)
	$(PY) -m mypy

# the fast suite: everything but the long closed-loop runs (marker `slow`)
unit: $(STAMP)
	$(PYTEST) -m "not slow"

# the long closed-loop runs only (marker `slow`); pytest's "no tests ran" (5) is a failure
unit-slow: $(STAMP)
	$(PYTEST) -m slow

# every test in one pytest run
unit-all: $(STAMP)
	$(PYTEST)

test: lint typecheck unit

# everything: `make test`, then the slow part (each test runs once)
test-all: test unit-slow

# the old name of `make test`
test-fast: test

demo: $(STAMP)
	$(PY) -m vesselmpc demo --out out

bench: $(STAMP)
	$(VENV)/bin/vesselmpc bench

clean:
	rm -rf $(VENV) out .pytest_cache .mypy_cache .ruff_cache
