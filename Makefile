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

# The main job: one default simulated session (connection goal, 90 s, seed 0) in
# logs/session-connection-0/.
run: $(STAMP)
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/hri-sim session

test: $(STAMP)
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/python -m pytest -n 2 -q

clean:
	rm -rf $(VENV)
