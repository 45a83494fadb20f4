"""The beginning of the robot's motion in a setting, computed by the assistance core.

The robot of the paper's online study is the paper's shared-autonomy robot: it infers the goal
and moves toward what it believes while the participant watches. Here the core
(:class:`~robosuite_sa.assist.SharedAutonomy`, ``AssistConfig.paper("learning")``, with the
robot allowed to move before anyone's input, ``wait_for_input=False``) steps the setting with
nobody at the stick: its belief starts at the setting's ``prior`` and, with no input to read,
stays there (the paper's baselines draw no evidence from silence); the robot's action moves the
end effector by ``k`` per unit of action per step, alpha rising from its start. The page plays
these positions, and shows these beliefs as the HUD does (``int(100 b + 0.5)`` per cent).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robosuite_sa.assist import AssistConfig, GoalSet, SharedAutonomy
from robosuite_sa.online.settings import OnlineSetting

__all__ = ["Motion", "percent", "robot_motion"]


@dataclass(frozen=True)
class Motion:
    """The robot's motion: ``positions`` ``(T + 1, 2)`` (m, from the start) and ``beliefs``
    ``(T + 1, G)`` over the setting's objects, in their order."""

    positions: np.ndarray
    beliefs: np.ndarray

    def to_dict(self) -> dict[str, list[list[float]]]:
        """JSON-able, rounded to 0.1 mm and 1e-4."""
        return {
            "positions": np.round(self.positions, 4).tolist(),
            "beliefs": np.round(self.beliefs, 4).tolist(),
        }


def percent(belief: float) -> int:
    """The belief as the HUD shows it (rounded half up to a whole per cent)."""
    return int(belief * 100.0 + 0.5)


def robot_motion(setting: OnlineSetting, steps: int) -> Motion:
    """``steps`` control steps of the core's robot alone in ``setting``."""
    cfg = AssistConfig.paper("learning", wait_for_input=False)
    sa = SharedAutonomy(cfg)
    goals = np.array([[*o.position, 0.0] for o in setting.objects])
    sa.reset(GoalSet([o.name for o in setting.objects], goals), [o.prior for o in setting.objects])
    s = np.array([*setting.robot_start, 0.0])
    positions, beliefs = [s[:2].copy()], [sa.belief.copy()]
    for _ in range(steps):
        out = sa.step(s, np.zeros(3))
        s = s + cfg.k * out.blended_action
        positions.append(s[:2].copy())
        beliefs.append(out.belief.copy())
    return Motion(np.array(positions), np.array(beliefs))
