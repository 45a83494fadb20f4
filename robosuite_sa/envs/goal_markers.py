"""The belief shown in the scene: one visual-only marker disc per candidate goal.

:class:`GoalMarkersMixin` builds ``MAX_GOALS`` mocap bodies with one disc each into the env's
model and moves, colours and sizes them from a belief (:meth:`~GoalMarkersMixin.set_goal_markers`);
how a belief looks is the pure :func:`~robosuite_sa.envs.markers.marker_style`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from robosuite.utils.mjcf_utils import new_body, new_geom

from robosuite_sa.assist.goals import GoalSet
from robosuite_sa.checks import check_belief
from robosuite_sa.envs.markers import MARKER_HALF_HEIGHT, MARKER_LIFT, marker_style

__all__ = ["HIDDEN_MARKER_POS", "GoalMarkersMixin"]

HIDDEN_MARKER_POS = np.array([0.0, 0.0, -5.0])
"""Where a marker not in use waits: below the floor, out of every camera's view."""


class GoalMarkersMixin:
    """The env's goal markers: built into the model, found in it, shown from a belief.

    The env calls the private hooks :meth:`_init_goal_markers` when it is made,
    :meth:`_add_goal_markers` when it builds its model and :meth:`_find_goal_markers` when it
    sets up its references (each makes sense only there). It calls the public
    :meth:`reset_goal_markers` at a reset, :meth:`refresh_goal_markers` before each control
    step and :meth:`make_goal_markers_uniform` when the phase changes; these are safe to call
    at any time. The env provides ``sim``, ``goals()``, ``MAX_GOALS``, ``TABLE_TOP_Z``,
    ``MARKER_FOOTPRINT`` and ``DEFAULT_FOOTPRINT``.
    """

    sim: Any
    MAX_GOALS: ClassVar[int]
    TABLE_TOP_Z: ClassVar[float]
    MARKER_FOOTPRINT: ClassVar[dict[str, float]]
    DEFAULT_FOOTPRINT: ClassVar[float]

    if TYPE_CHECKING:

        def goals(self) -> GoalSet: ...  # the env's

    def _init_goal_markers(self) -> None:
        self._marker_geom_ids: list[int] = []
        self._marker_mocap_ids: list[int] = []
        self._markers_shown = False
        self._marker_belief: NDArray[np.float64] | None = None
        self._markers_goals: GoalSet | None = None  # the goals the markers show now

    def set_goal_markers(self, belief: ArrayLike | None) -> None:
        """Show the belief in the scene, one disc per candidate goal; ``None`` hides them.

        Each disc lies on the table under its goal, wider than the item or place it marks
        (:attr:`MARKER_FOOTPRINT`), so it shows as a ring around it without hiding it. The
        discs are visual only (geom group 1, no collision) and follow the goals as they
        move (updated every control step). Colour and ring width come from
        :func:`~robosuite_sa.envs.markers.marker_style`. When the phase changes, and with it
        the goal set, the shown markers switch to a uniform belief over the new goals until
        the next call; a reset hides them.

        Args:
            belief: ``(len(goals()),)`` belief over the current goals, or ``None``.

        Raises:
            InvalidInput: if the belief's length is not the number of current goals, or it is
                not a valid (non-negative, finite, positive-sum) vector.
        """
        if belief is None:
            self._markers_shown = False
            self._marker_belief = None
        else:
            n = len(self.goals())
            # Checked as marker_style checks it, before anything changes; our own copy.
            b = check_belief(
                belief, "belief", size=n, normalised=False, copy=True, shape_note=f"for {n} goals"
            )
            self._markers_shown = True
            self._marker_belief = b
        self._update_markers(now=True)

    def reset_goal_markers(self) -> None:
        """Hide the markers for a new episode, as every reset does.

        Unlike ``set_goal_markers(None)`` this leaves the geoms' world positions to the
        ``forward`` that follows a reset.
        """
        self._markers_shown = False
        self._marker_belief = None
        self._update_markers()

    def refresh_goal_markers(self) -> None:
        """Move shown markers to the current goals, unless they show these very goals already.

        :meth:`goals` is cached per simulation instant, so the check costs nothing while the
        goals stand still; hidden markers stay as they are (and :meth:`goals` is not asked).
        """
        if self._markers_shown and self.goals() is not self._markers_goals:
            self._update_markers()

    def make_goal_markers_uniform(self) -> None:
        """Make a shown belief uniform over the current goals; hidden markers stay hidden.

        For a new goal set (a new phase), which the old belief does not describe. The discs
        change at their next update (:meth:`refresh_goal_markers` or :meth:`set_goal_markers`).
        """
        if self._markers_shown and self._marker_belief is not None:
            self._marker_belief = _uniform(len(self.goals()))

    @property
    def goal_marker_geom_ids(self) -> NDArray[np.intp]:
        """The marker discs' geom ids in ``sim.model``, one per goal slot (a copy)."""
        return np.array(self._marker_geom_ids, dtype=np.intp)

    @property
    def goal_marker_mocap_ids(self) -> NDArray[np.intp]:
        """The marker bodies' mocap ids (rows of ``sim.data.mocap_pos``), one per goal slot (a
        copy)."""
        return np.array(self._marker_mocap_ids, dtype=np.intp)

    def _add_goal_markers(self, worldbody: Any) -> None:
        """Append ``MAX_GOALS`` hidden mocap bodies with one marker disc each."""
        for i in range(self.MAX_GOALS):
            body = new_body(name=f"goal_marker{i}", pos=tuple(HIDDEN_MARKER_POS), mocap=True)
            body.append(
                new_geom(
                    name=f"goal_marker{i}_vis",
                    type="cylinder",
                    size=(0.02, MARKER_HALF_HEIGHT),
                    rgba=(1, 1, 1, 0),
                    group=1,
                    contype=0,
                    conaffinity=0,
                )
            )
            worldbody.append(body)

    def _find_goal_markers(self, model: Any) -> None:
        """The marker geoms' and mocap bodies' ids in the loaded ``model``."""
        self._marker_geom_ids = [
            model.geom_name2id(f"goal_marker{i}_vis") for i in range(self.MAX_GOALS)
        ]
        self._marker_mocap_ids = [
            int(model.body_mocapid[model.body_name2id(f"goal_marker{i}")])
            for i in range(self.MAX_GOALS)
        ]

    def _update_markers(self, now: bool = False) -> None:
        """Move and colour the marker geoms from the current goals and belief.

        Args:
            now: also write the geoms' world positions, so that a render before the next
                physics step shows them (cheaper than a full ``mj_forward``).
        """
        m, d = self.sim.model, self.sim.data
        self._markers_goals = None
        if self._markers_shown and self._marker_belief is not None:
            goals = self._markers_goals = self.goals()
            if len(self._marker_belief) != len(goals):
                self._marker_belief = _uniform(len(goals))
            rgba, ring = marker_style(self._marker_belief)
            radius = ring + np.array(
                [self.MARKER_FOOTPRINT.get(n, self.DEFAULT_FOOTPRINT) for n in goals.names]
            )
            positions = np.array(goals.positions, dtype=np.float64)
            positions[:, 2] = self.TABLE_TOP_Z + MARKER_LIFT  # on the table, under the goal
        else:
            rgba, radius, positions = np.zeros((0, 4)), np.zeros(0), np.zeros((0, 3))
        ids = zip(self._marker_geom_ids, self._marker_mocap_ids, strict=True)
        for i, (gid, mid) in enumerate(ids):
            if i < len(radius):
                m.geom_rgba[gid] = rgba[i]
                m.geom_size[gid, 0] = radius[i]
                d.mocap_pos[mid] = positions[i]
            else:
                m.geom_rgba[gid, 3] = 0.0
                d.mocap_pos[mid] = HIDDEN_MARKER_POS
            if now:  # the marker geom sits at its mocap body's origin
                d.geom_xpos[gid] = d.mocap_pos[mid]


def _uniform(n: int) -> NDArray[np.float64]:
    """The uniform belief over ``n`` goals."""
    return np.full(n, 1.0 / n)
