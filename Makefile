# One-command set-up: `make demo` and `make test` work on a fresh machine with python3 and make.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin

.PHONY: demo test test-slow bench reproduce docs test-docs clean

$(VENV)/.base: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[plot]'
	touch $@

$(VENV)/.test: $(VENV)/.base
	$(BIN)/python -m pip install -q -e '.[test]'
	touch $@

$(VENV)/.docs: $(VENV)/.base
	$(BIN)/python -m pip install -q -e '.[docs]'
	touch $@

demo: $(VENV)/.base
	$(BIN)/manifit demo

test: $(VENV)/.test
	$(BIN)/python -m pytest src tests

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
test-docs: $(VENV)/.docs $(VENV)/.test
	$(BIN)/python -m pytest tests/test_docs.py -m docs

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache manifit-demo manifit-reproduce \
		docs/_build docs/_generated docs/api/generated docs/api/manifit*.rst docs/auto_examples
