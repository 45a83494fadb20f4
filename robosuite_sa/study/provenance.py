"""What a result was computed with: the package's and the simulator's versions, the processor.

MuJoCo's results are exact for one build on one processor type, not across processor types
(the same seed and code gave the demo 196 steps on one machine and 195 on another), so every
study report and session records where it ran.
"""

from __future__ import annotations

import platform
from functools import lru_cache
from importlib import metadata
from pathlib import Path

__all__ = ["environment"]

_PACKAGES = ("robosuite-sa", "robosuite", "mujoco", "numpy", "scipy")


@lru_cache(maxsize=1)
def _processor() -> str:
    """The processor's model name (``/proc/cpuinfo`` on Linux), else what platform says."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() in ("model name", "Model", "cpu model"):
                return value.strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def environment() -> dict[str, str]:
    """The versions of the package, robosuite, MuJoCo, NumPy, SciPy and Python, the processor
    model and the machine type, as plain strings."""
    versions = {}
    for name in _PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return {
        **versions,
        "python": platform.python_version(),
        "processor": _processor(),
        "machine": platform.machine(),
        "system": platform.system(),
    }
