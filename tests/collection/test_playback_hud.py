"""The HUD that playback rebuilds from a demo is the one the operator saw while collecting."""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest

from robosuite_sa.collection import CollectionSettings, Collector
from robosuite_sa.collection.demo_playback import hud_at
from robosuite_sa.sources import SimSource, make_sim_operator

pytestmark = pytest.mark.sim


class WatchedSource(SimSource):
    """The simulated operator of ``--device sim``, keeping the HUD it is shown before each
    step (what a person would see on the window at that state)."""

    def __init__(self, sim_operator: Any) -> None:
        super().__init__(sim_operator)
        self.seen: list[Any] = []

    def action(self, hud: Any) -> Any:
        self.seen.append(hud)
        return super().action(hud)


def test_hud_at_is_the_hud_the_operator_saw_at_every_step(tmp_path: Path) -> None:
    """Seasoning goes through four phases, so the goal set changes mid-episode: the rebuilt
    HUD must follow it (prior at the start of a phase, then the recorded belief)."""
    settings = CollectionSettings(task="Seasoning", mode="aligned", device="sim", horizon=400)
    collector = Collector(tmp_path / "demos", settings)
    try:
        source = WatchedSource(make_sim_operator(collector.env, seed=0, assisted=True))
        collector.source = source
        report = collector.run(1, max_attempts=1)
    finally:
        collector.close()
    assert report.kept == 1
    with h5py.File(tmp_path / "demos" / "demo.hdf5", "r") as f:
        group = f["data/demo_1"]
        steps = len(group["actions"])
        assert len(source.seen) == steps
        rebuilt = [hud_at(group, t) for t in range(steps)]
    phases = [hud.phase for hud in source.seen]
    assert len(set(phases)) >= 3  # the goal set changed at least twice
    for t, (shown, again) in enumerate(zip(source.seen, rebuilt, strict=True)):
        assert again.goal_names == shown.goal_names, t
        assert (again.phase, again.mode) == (shown.phase, shown.mode), t
        np.testing.assert_allclose(again.belief, shown.belief, rtol=0, atol=1e-12, err_msg=t)
        assert again.alpha == pytest.approx(shown.alpha, abs=1e-12), t
        assert again.waiting == shown.waiting, t
    # The robot waited at the start of the episode and of a later phase, and not throughout.
    waits = [hud.waiting for hud in source.seen]
    assert waits[0] and not all(waits)
    assert any(w and not prev for prev, w in itertools.pairwise(waits))
