"""The markers tell the truth: without ``sim`` no MuJoCo model, without ``render`` no render
context, in the test's process and in the Python processes it starts (tests/sim_guard.py)."""

from __future__ import annotations

import subprocess
import sys

import mujoco
import pytest
from sim_guard import MODEL_BUILDERS, UnmarkedSimulation

TINY = "<mujoco><worldbody><geom size='0.1'/></worldbody></mujoco>"


@pytest.mark.parametrize("builder", MODEL_BUILDERS)
def test_an_unmarked_test_cannot_build_a_model(builder: str) -> None:
    with pytest.raises(UnmarkedSimulation, match=r"test_sim_guard\.py.*@pytest\.mark\.sim"):
        getattr(mujoco.MjModel, builder)(TINY)


def test_an_unmarked_test_cannot_open_a_render_context() -> None:
    with pytest.raises(UnmarkedSimulation, match=r"@pytest\.mark\.render"):
        mujoco.MjrContext(None, 0)


def test_a_process_started_by_an_unmarked_test_cannot_build_a_model() -> None:
    code = f"import mujoco; mujoco.MjModel.from_xml_string({TINY!r})"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode != 0
    assert "UnmarkedSimulation" in done.stderr and "@pytest.mark.sim" in done.stderr


@pytest.mark.sim
def test_a_sim_test_builds_models_here_and_in_its_processes() -> None:
    assert mujoco.MjModel.from_xml_string(TINY).ngeom == 1
    code = f"import mujoco; print(mujoco.MjModel.from_xml_string({TINY!r}).ngeom)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "1"
