# One-command set-up: `make demo` and `make test` work on a fresh machine with python3 and make.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin

.PHONY: demo test test-slow bench reproduce clean

$(VENV)/.base: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[plot]'
	touch $@

$(VENV)/.test: $(VENV)/.base
	$(BIN)/python -m pip install -q -e '.[test]'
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

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache manifit-demo manifit-reproduce
