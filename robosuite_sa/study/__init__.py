"""Metrics, studies, statistics and plots."""

from robosuite_sa.study.metrics import count_inputs
from robosuite_sa.study.runner import Condition, StudyResult, StudySpec, run_study, study_preset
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
