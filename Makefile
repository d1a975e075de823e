# make book   -> .venv with the pinned requirements and rik, then the executed book in _build/html
# make test   -> the same .venv, then the test suite without the slow checks (-m "not slow")
# make test-slow -> the slow checks only (every chapter executed, ...); CI runs both
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
JB_FLAGS ?=
# test processes (pytest-xdist): one per core (two on the CI machine); TEST_WORKERS=0 runs
# the tests in this process (easier to debug)
TEST_WORKERS ?= auto
export JUPYTER_PREFER_ENV_PATH := 1

.PHONY: venv test test-slow book book-strict bench clean

venv: $(STAMP)

$(STAMP): requirements.txt pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r requirements.txt
	$(BIN)/python -m pip install --quiet --no-deps -e .
	touch $(STAMP)

test: venv
	$(BIN)/python -m ruff check rik tests book/_ext
	$(BIN)/python -m pytest -m "not slow" -n $(TEST_WORKERS)

test-slow: venv
	$(BIN)/python -m pytest -m slow -n $(TEST_WORKERS)

book: venv
	rm -rf _build
	$(BIN)/jupyter-book build . $(JB_FLAGS)
	@echo "The book: $(CURDIR)/_build/html/index.html"

# what CI runs: every warning is an error
book-strict:
	$(MAKE) book JB_FLAGS="-W -n --keep-going"

bench: venv
	$(BIN)/python -m rik bench

clean:
	rm -rf _build .pytest_cache .hypothesis
