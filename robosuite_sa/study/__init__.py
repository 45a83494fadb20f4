"""Metrics, studies, statistics and plots.

The names below are imported on first use (PEP 562), not with the package: a study's driver
and its workers, which import ``robosuite_sa.study.runner`` or ``.executor``, then do not load
``scipy.stats`` (about 0.6 s) until a report needs the tests.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from robosuite_sa.study.metrics import count_inputs
    from robosuite_sa.study.runner import (
        Condition,
        StudyResult,
        StudySpec,
        run_study,
        study_preset,
    )
    from robosuite_sa.study.stats import paired_tests, paired_ttest

__all__ = [
    "Condition",
    "StudyResult",
    "StudySpec",
    "count_inputs",
    "paired_tests",
    "paired_ttest",
    "run_study",
    "study_preset",
]

#: Where each of ``__all__`` is defined.
_HOMES = {
    "count_inputs": "metrics",
    "Condition": "runner",
    "StudyResult": "runner",
    "StudySpec": "runner",
    "run_study": "runner",
    "study_preset": "runner",
    "paired_tests": "stats",
    "paired_ttest": "stats",
}


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{home}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])
