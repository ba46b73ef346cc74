# flexarm: the two commands of the README do all set-up on a fresh machine.
#   make reproduce   reproduce the paper on the built-in default arm (writes report/)
#   make test        run the test suite
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: reproduce test lint bench venv clean browser-deps bytecode

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --upgrade pip >/dev/null
	$(BIN)/python -m pip install -e ".[dev,control]"
	touch $(STAMP)

venv: $(STAMP)

# flexarm's own modules as bytecode (an editable install has none, and with PYTHONDONTWRITEBYTECODE set Python
# never writes them): each process of a report would otherwise compile them again, about 0.5 s
bytecode: $(STAMP)
	@$(BIN)/python -m compileall -q src >/dev/null || echo "note: could not write bytecode under src/ (each run compiles the modules again)"

reproduce: bytecode
	$(BIN)/flexarm reproduce --certified --out report

# Headless Chromium for tests/report/test_browser.py, installed with apt-get when missing. Best effort: without
# apt-get (or without root/sudo) nothing fails here and the browser test skips, saying why.
browser-deps:
	@if [ -x /usr/bin/chromium ] && [ -x /usr/bin/chromedriver ]; then :; \
	elif ! command -v apt-get >/dev/null 2>&1; then \
	  echo "note: apt-get not available; the browser test will skip (needs chromium and chromium-driver)"; \
	else \
	  if [ "$$(id -u)" = 0 ]; then SUDO=; elif command -v sudo >/dev/null 2>&1; then SUDO="sudo -n"; \
	  else SUDO=none; fi; \
	  if [ "$$SUDO" = none ]; then echo "note: not root and no sudo; the browser test will skip"; \
	  else echo "installing chromium and chromium-driver with apt-get (log: $(VENV)/apt-chromium.log)"; \
	    { $$SUDO apt-get update && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y chromium \
	      chromium-driver; } >$(VENV)/apt-chromium.log 2>&1 \
	      || echo "note: apt-get could not install chromium; the browser test will skip"; \
	  fi; \
	fi

test: bytecode browser-deps
	OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 $(BIN)/python -m pytest -n 2 -q

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/lint-imports

bench: $(STAMP)
	$(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) report .pytest_cache
	find src tests benchmarks examples -name __pycache__ -prune -exec rm -rf {} +
