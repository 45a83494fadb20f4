"""Simulated operators: what a person at the gamepad would do, from what they can perceive."""

from robosuite_sa.operators.scripted import ScriptedOperator

__all__ = ["ScriptedOperator"]
