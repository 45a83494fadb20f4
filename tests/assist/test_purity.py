"""The assistance core stays free of simulator imports (DESIGN.md, module boundaries)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import robosuite_sa.assist

FORBIDDEN = {"robosuite", "mujoco", "pygame"}
MODULES = sorted(Path(robosuite_sa.assist.__file__).parent.glob("*.py"))


@pytest.mark.parametrize("path", MODULES, ids=lambda p: p.name)
def test_assist_module_imports_no_simulator(path: Path) -> None:
    tree = ast.parse(path.read_text())
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imported |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            imported.add(node.module.split(".")[0])
    assert not imported & FORBIDDEN, f"{path.name} imports {imported & FORBIDDEN}"


def test_there_are_modules_to_check() -> None:
    assert {p.name for p in MODULES} >= {"model.py", "config.py", "shared_autonomy.py"}
