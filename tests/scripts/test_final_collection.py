"""The apps end without Python's last full collection (scripts/_common.skip_final_collection)."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

CYCLE = """
import sys
{before}
class Finalized:
    def __del__(self):
        print("finalized", flush=True)
node = Finalized()
node.self = node  # a reference cycle: only a collection finalizes it
del node
"""


def _run(before: str) -> str:
    code = textwrap.dedent(CYCLE.format(before=before))
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout


@pytest.mark.parametrize("calls", [1, 2])
def test_after_skip_final_collection_a_cycle_alive_at_exit_is_left_to_the_os(calls: int) -> None:
    skip = "from robosuite_sa.scripts._common import skip_final_collection\n"
    skip += "skip_final_collection()\n" * calls  # an app's main called twice in one process
    assert _run(skip) == ""


def test_without_it_python_finalizes_that_cycle_at_exit() -> None:
    """The control: the same process without the call runs the cycle's finalizer."""
    assert _run("from robosuite_sa.scripts import _common") == "finalized\n"
