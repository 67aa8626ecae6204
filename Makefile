# Two set-up-and-go targets: each creates the virtual environment when it is
# missing or older than pyproject.toml, then runs. `make docs` adds the docs extra
# to the same environment and builds the documentation site.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
DOCS_STAMP := $(VENV)/.installed-docs

.PHONY: run test test-fast test-robot docs docs-serve clean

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
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/python -m pytest -n 2 --dist loadgroup -q

# The tests that run in the test's own process in a moment (under a minute): all but
# those marked slow (real processes, physics sessions, long solves).
test-fast: $(STAMP)
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/python -m pytest -n 2 -q -m "not slow and not docs"

# The bridge against the real Reachy Mini daemon in its own MuJoCo simulation
# (tests/test_robot_reachy.py). reachy-mini pins MuJoCo 3.3 and an older websockets
# than hri-sim's, so it gets a virtual environment of its own; on Debian its PyGObject
# builds from source against these packages (installed when missing, as root). The
# tests run in a network namespace with only loopback: the daemon announces itself by
# mDNS on UDP 5353 (no flag turns that off), and nothing leaves the machine. One test
# at a time: each has its daemon on port 8000.
REACHY_VENV ?= .venv-reachy
REACHY_STAMP := $(REACHY_VENV)/.installed
REACHY_VERSION ?= 1.13.0
REACHY_DEBS := libgirepository1.0-dev libcairo2-dev pkg-config gir1.2-gstreamer-1.0 \
	python3-gi gir1.2-gst-plugins-base-1.0

$(REACHY_STAMP):
	@if command -v dpkg-query >/dev/null && [ "$$(dpkg-query -W -f='$${Status}\n' $(REACHY_DEBS) \
			2>/dev/null | grep -c 'install ok installed')" != $(words $(REACHY_DEBS)) ]; then \
		apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
			--no-install-recommends $(REACHY_DEBS); fi
	$(PYTHON) -m venv $(REACHY_VENV)
	$(REACHY_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(REACHY_VENV)/bin/python -m pip install --quiet 'reachy-mini[mujoco]==$(REACHY_VERSION)'
	touch $(REACHY_STAMP)

test-robot: $(STAMP) $(REACHY_STAMP)
	unshare $$([ "$$(id -u)" = 0 ] || echo --map-root-user) --net sh -c 'ip link set lo up && \
		HRI_SIM_REACHY_DAEMON=$(abspath $(REACHY_VENV))/bin/reachy-mini-daemon \
		MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/python -m pytest -q tests/test_robot_reachy.py'

# The docs extra (MkDocs, Material, mkdocstrings), into the environment `make test` uses.
$(DOCS_STAMP): $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test,docs]'
	touch $(DOCS_STAMP)

# The site in site/ from docs/ and mkdocs.yml; a broken link or anchor fails it.
docs: $(DOCS_STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --site-dir site

# The same site served at http://127.0.0.1:8000, rebuilt on every change.
docs-serve: $(DOCS_STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs serve --strict --dev-addr 127.0.0.1:8000

clean:
	rm -rf $(VENV) $(REACHY_VENV)
