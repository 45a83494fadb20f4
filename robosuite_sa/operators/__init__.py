"""Simulated operators: what a person at the gamepad would do, from what they can perceive."""

from robosuite_sa.operators.participant_model import OperatorParams, ParticipantDistribution
from robosuite_sa.operators.simulated import SimulatedOperator

__all__ = ["OperatorParams", "ParticipantDistribution", "SimulatedOperator"]
