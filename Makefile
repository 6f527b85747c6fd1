# Two commands on a fresh machine with Python >= 3.11 and pip:
#   make run   - set up .venv and start the workbench on the default scene
#   make test  - set up .venv (and Debian's chromium when missing) and run the whole suite
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: install run test test-quick lint browser bench survey survey-robots results readme clean

# uv installs what pip would (the same versions, diffed) in a fifth of the time (docs/MEASUREMENTS.md
# § ci-install-uv); pip does it where uv cannot be had
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	( $(BIN)/python -m pip install --quiet uv && $(BIN)/uv pip install --quiet --python $(BIN)/python -e '.[test,baselines]' ) \
	  || $(BIN)/python -m pip install --quiet -e '.[test,baselines]'
	touch $(STAMP)

install: $(STAMP)

run: $(STAMP)
	$(BIN)/workbench serve

browser:
	@sh scripts/ensure-chromium.sh

lint: $(STAMP)
	$(BIN)/ruff check robots forcelets scenes workbench benchmarks tests scripts
	$(BIN)/ruff format --check robots forcelets
	$(BIN)/mypy robots forcelets

# the test files on every core (pytest-xdist), each file on one worker, so its module fixtures are built once,
# and every test that drives chromium on one worker, one at a time (tests/conftest.py's groups)
test: $(STAMP) browser lint
	$(BIN)/python -m pytest -q -n auto --dist loadgroup

test-quick: $(STAMP)
	$(BIN)/python -m pytest -q -m "not slow and not browser"

bench: $(STAMP)
	$(BIN)/python -m benchmarks

survey: $(STAMP)
	$(BIN)/workbench survey --workers 2 --out survey-out

# the survey on the other bundled robots, each in CoRA's design scaled to its reach (docs/SURVEY.md), with its
# default switches; the Panda's again with its default intermediate goals off (the engine alone)
SURVEY_ROBOTS := panda xarm7 ur5
survey-robots: $(STAMP)
	for r in $(SURVEY_ROBOTS); do $(BIN)/workbench survey --robot $$r --workers 2 --out survey-out-$$r || exit 1; done
	$(BIN)/workbench survey --robot panda --no-intermediate-goals --workers 2 --out survey-out-panda-goals-off

# the results files README.md quotes (docs/results/), then README.md itself; see scripts/readme.py
results: survey survey-robots
	$(BIN)/workbench showcase all --out showcase-out
	$(BIN)/python -m scripts.readme results --survey survey-out/survey.json --showcases showcase-out
	for r in $(SURVEY_ROBOTS) panda-goals-off; do $(BIN)/python -m scripts.readme results --survey survey-out-$$r/survey.json || exit 1; done
	$(BIN)/python -m scripts.readme

# README.md's measured figures from the results files as they are (benchmarks/results.json: make bench)
readme: $(STAMP)
	$(BIN)/python -m scripts.readme

clean:
	rm -rf $(VENV) .pytest_cache build *.egg-info
