"""The assistance core stays free of the simulator (docs/design.md, module boundaries)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

FORBIDDEN = ("robosuite", "mujoco", "pygame", "OpenGL")
CORE = [
    "robosuite_sa.assist",
    "robosuite_sa.assist.model",
    "robosuite_sa.assist.config",
    "robosuite_sa.assist.goals",
    "robosuite_sa.assist.core",
]


def _modules_after(code: str) -> list[str]:
    probe = f"{code}\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    done = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, env=env, timeout=120
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("module", CORE)
def test_importing_the_core_loads_no_simulator(module: str) -> None:
    loaded = _modules_after(f"import {module}")
    assert module in loaded
    pulled = sorted(m for m in loaded if m.split(".")[0] in FORBIDDEN)
    assert not pulled, f"import {module} loaded {pulled[:5]}"


def test_the_core_runs_without_the_simulator() -> None:
    loaded = _modules_after(
        "import numpy as np\n"
        "from robosuite_sa.assist import AssistConfig, GoalSet, SharedAutonomy\n"
        "sa = SharedAutonomy(AssistConfig.paper('aligned'))\n"
        "sa.reset(GoalSet(['a', 'b'], [[0.4, 0.03, 0.85], [0.4, -0.03, 0.85]]))\n"
        "sa.step(np.zeros(3), np.array([1.0, 0.1, -0.3]))"
    )
    assert not [m for m in loaded if m.split(".")[0] in FORBIDDEN]


def test_the_package_still_registers_the_tasks_once_robosuite_is_imported() -> None:
    """``import robosuite_sa`` first, robosuite afterwards: the tasks are registered."""
    loaded = _modules_after(
        "import robosuite_sa\n"
        "import robosuite\n"
        "from robosuite.environments.base import REGISTERED_ENVS\n"
        "assert {'Seasoning', 'Drink', 'Utensil', 'ReachCube'} <= set(REGISTERED_ENVS)"
    )
    assert "robosuite_sa.envs" in loaded
