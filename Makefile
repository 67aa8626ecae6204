# Two set-up-and-go targets: each creates the virtual environment when it is
# missing or older than pyproject.toml, then runs.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

# The 12 regular 2016 logs: not the header-only one, not the short tuning run.
ORIGINAL_LOGS := $(filter-out %_12-53-44.txt %_18-44-59.txt,$(sort $(wildcard tests/fixtures/mpc_hri_2016/*.txt)))

run: $(STAMP)
	$(BIN)/hri-sim replay $(ORIGINAL_LOGS)

test: $(STAMP)
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/python -m pytest -n 2 -q

clean:
	rm -rf $(VENV)
