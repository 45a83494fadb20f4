"""Metrics, studies, statistics and plots."""

from robosuite_sa.study.metrics import count_inputs

__all__ = ["count_inputs"]
