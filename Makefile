# flexarm: the two commands of the README do all set-up on a fresh machine.
#   make reproduce   reproduce the paper on the built-in default arm (writes report/)
#   make test        run the test suite
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: reproduce test lint bench venv clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --upgrade pip >/dev/null
	$(BIN)/python -m pip install -e ".[dev,control]"
	touch $(STAMP)

venv: $(STAMP)

reproduce: $(STAMP)
	$(BIN)/flexarm reproduce --out report

test: $(STAMP)
	$(BIN)/python -m pytest -n 2 -q

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples

bench: $(STAMP)
	$(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) report .pytest_cache
