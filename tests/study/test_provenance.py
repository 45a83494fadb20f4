"""Every result says what it was computed with and on which processor (issue 23)."""

from __future__ import annotations

from importlib import metadata

from robosuite_sa.study.provenance import environment
from robosuite_sa.study.report_md import _where_line


def test_the_environment_names_the_installed_versions_and_the_processor() -> None:
    env = environment()
    assert env["robosuite"] == metadata.version("robosuite")
    assert env["mujoco"] == metadata.version("mujoco")
    assert env["robosuite-sa"] == metadata.version("robosuite-sa")
    assert env["processor"] and env["processor"] != "unknown"


def test_the_report_says_where_exactness_holds() -> None:
    env = environment()
    line = _where_line(env)
    assert env["processor"] in line and f"MuJoCo {env['mujoco']}" in line
    assert "not exact across processor types" in line
