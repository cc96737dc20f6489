# One-command set-up: `make demo` and `make test` work on a fresh machine with python3 and make.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
# Every install is held to the versions of constraints.txt (see its header).
PIP    := $(BIN)/python -m pip install -q -c constraints.txt

.PHONY: demo test test-slow bench reproduce docs test-docs constraints clean

$(VENV)/.base: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(PIP) -e '.[plot]'
	touch $@

$(VENV)/.test: $(VENV)/.base
	$(PIP) -e '.[test]'
	touch $@

$(VENV)/.docs: $(VENV)/.base
	$(PIP) -e '.[docs]'
	touch $@

$(VENV)/.docs-test: $(VENV)/.docs
	$(PIP) -e '.[docs-test]'
	touch $@

# The kernels of the common fits compiled into numba's cache first (`manifit warmup`,
# WARMUP_JOBS processes at a time): every later process loads them.
WARMUP_JOBS ?= 2

demo: $(VENV)/.base
	$(BIN)/manifit warmup --jobs $(WARMUP_JOBS)
	$(BIN)/manifit demo

# Two pytest-xdist workers, each test file on one of them (its module fixtures built
# once); `make test TEST_WORKERS=auto` takes one per core, `TEST_WORKERS=0` none.
TEST_WORKERS ?= 2

test: $(VENV)/.test
	$(BIN)/python -m pytest -n $(TEST_WORKERS) --dist loadfile src tests

test-slow: $(VENV)/.test
	$(BIN)/python -m pytest src tests -m slow

bench: $(VENV)/.base
	$(BIN)/python benchmarks/run.py

reproduce: $(VENV)/.base
	$(BIN)/manifit reproduce --section all

# The documentation site (warnings are errors) into docs/_build/html.
docs: $(VENV)/.docs
	cd docs && MPLBACKEND=agg ../$(BIN)/python -m sphinx -W --keep-going -b html . _build/html

# The built site in headless Chromium (skipped without chromium).
test-docs: $(VENV)/.docs-test $(VENV)/.test
	$(BIN)/python -m pytest tests/test_docs.py -m docs

# constraints.txt anew from today's newest releases (then run `make test` and `make docs`).
constraints:
	rm -rf .venv-constraints
	$(PYTHON) -m venv .venv-constraints
	.venv-constraints/bin/python -m pip install -q --upgrade pip
	.venv-constraints/bin/python -m pip install -q -e '.[plot,test,docs,docs-test,dask]'
	{ sed -n '/^#/p' constraints.txt; .venv-constraints/bin/python -m pip freeze --exclude-editable \
		| grep -v '^#' | sed 's/$$/ ; python_version >= "3.11"/'; } > constraints.new
	mv constraints.new constraints.txt
	rm -rf .venv-constraints

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache manifit-demo manifit-reproduce \
		docs/_build docs/_generated docs/api/generated docs/api/manifit*.rst docs/auto_examples
