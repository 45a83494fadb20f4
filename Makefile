# The two commands of the README: `make demo` (the main job) and `make test` (the tests).
# Each creates the virtual environment and installs the project into it on first use.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python

# Headless by default: Mesa's EGL renders offscreen, SDL and pynput need no display.
export MUJOCO_GL ?= egl
export PYOPENGL_PLATFORM ?= egl
export SDL_VIDEODRIVER ?= dummy
export SDL_AUDIODRIVER ?= dummy
export PYNPUT_BACKEND ?= dummy

.PHONY: demo core-demo test test-fast lint bench install clean

# The install ends with what a new environment otherwise does in its first run: the package's
# bytecode (pip compiles the libraries it installs, not an editable install), and robosuite's
# controller maths, which numba compiles on first use (about 15 s of CPU) and caches inside
# robosuite's package; until that cache exists every process that steps an env compiles it
# again (the first demo, both test workers and the apps they start).
$(VENV)/.installed: pyproject.toml requirements/lerobot-no-deps.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev,gym,ray,lerobot,online]'
	$(PY) -m pip install --quiet --no-deps -r requirements/lerobot-no-deps.txt
	$(PY) -m compileall -q robosuite_sa
	$(PY) -c "$$WARM_NUMBA"
	touch $@

# One step of robosuite's Lift with the default arm controller compiles all of it.
define WARM_NUMBA
import logging; logging.disable(logging.WARNING)
import numpy, robosuite
env = robosuite.make("Lift", robots="Panda", has_renderer=False, has_offscreen_renderer=False, use_camera_obs=False)
env.reset(); env.step(numpy.zeros(env.action_dim)); env.close()
endef
export WARM_NUMBA

install: $(VENV)/.installed

demo: $(VENV)/.installed
	$(VENV)/bin/robosuite-sa-demo

core-demo: $(VENV)/.installed
	$(VENV)/bin/robosuite-sa-core-demo

lint: $(VENV)/.installed
	$(VENV)/bin/ruff check .

# The suite on every core (pytest-xdist; TEST_WORKERS=0 runs it in this one process). Each
# worker takes whole modules, the slow ones first (tests/conftest.py).
TEST_WORKERS ?= auto

# The tests write Python's bytecode caches (__pycache__/, ignored by git) even where the
# environment says not to (PYTHONDONTWRITEBYTECODE, set on this project's machines): without
# them every worker compiles and assertion-rewrites the test modules again (8 s of collection
# instead of 3.5 s) and every app a test starts compiles robosuite-sa again.
test test-fast: export PYTHONDONTWRITEBYTECODE =

test: lint
	$(PY) -m pytest -n $(TEST_WORKERS) --durations=30

# The fast subset: no MuJoCo model is built (the markers are enforced, see tests/sim_guard.py),
# and no test marked slow (one that starts Ray) or browser (headless Chromium) runs.
test-fast: $(VENV)/.installed
	$(PY) -m pytest -m "not sim and not slow and not browser" -n $(TEST_WORKERS)

bench: $(VENV)/.installed
	for b in benchmarks/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache .hypothesis
