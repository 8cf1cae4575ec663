# Two entry points: `make demo` (the main job) and `make test` (the test suite).
# Both bootstrap .venv with pip on a fresh machine; system packages for headless rendering come from setup.sh.
# `make demo` installs only what the job needs (no test extras, Chromium or Ray: on a fresh machine they would
# take minutes of its 15-minute budget); `make test` installs the rest. DEMO_ARGS passes options to `genrob demo`,
# e.g. `make demo DEMO_ARGS="--robot a2single"`.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: demo test setup clean

$(VENV)/.demo-ready: pyproject.toml scripts/setup.sh
	GENROB_SETUP=demo PY=$(PY) bash scripts/setup.sh
	@touch $@

$(VENV)/.test-ready: pyproject.toml scripts/setup.sh
	PY=$(PY) bash scripts/setup.sh
	@touch $@ $(VENV)/.demo-ready

setup: $(VENV)/.test-ready

demo: $(VENV)/.demo-ready
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/genrob demo $(DEMO_ARGS)

test: $(VENV)/.test-ready
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/python -m pytest -q

clean:
	rm -rf $(VENV) build *.egg-info
