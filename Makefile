# Two entry points: `make demo` (the main job) and `make test` (the test suite).
# Both bootstrap .venv with pip on a fresh machine; system packages for headless rendering come from setup.sh.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: demo test setup clean

$(BIN)/genrob: pyproject.toml scripts/setup.sh
	bash scripts/setup.sh
	@touch $(BIN)/genrob

setup: $(BIN)/genrob

demo: setup
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/genrob demo

test: setup
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/python -m pytest -q

clean:
	rm -rf $(VENV) build *.egg-info
