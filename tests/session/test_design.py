"""The session's design: the balanced Latin square and the simulated study's episodes."""

from __future__ import annotations

import itertools
import zlib
from collections import Counter

import numpy as np
import pytest

from robosuite_sa.errors import InvalidConfig
from robosuite_sa.session.design import balanced_latin_square, build_design
from robosuite_sa.study.runner import build_episodes, study_preset


@pytest.mark.parametrize("n", [2, 3, 4, 5, 6, 9, 12])
def test_every_condition_once_per_position_and_pairs_balanced(n: int) -> None:
    rows = balanced_latin_square(n)
    assert len(rows) == (2 * n if n % 2 else n)
    for row in rows:
        assert sorted(row) == list(range(n))
    for position in range(n):
        assert Counter(row[position] for row in rows) == {c: len(rows) // n for c in range(n)}
    adjacent = Counter((a, b) for row in rows for a, b in itertools.pairwise(row))
    expected = 2 if n % 2 else 1
    assert set(adjacent) == {(a, b) for a in range(n) for b in range(n) if a != b}
    assert set(adjacent.values()) == {expected}


def test_participants_run_the_square_rows_with_the_simulated_study_episodes() -> None:
    one = build_design("study2", 1, tasks=["Seasoning", "Drink"], modes=["teleop", "aligned"])
    two = build_design("study2", 2, tasks=["Seasoning", "Drink"], modes=["teleop", "aligned"])
    assert one.cells == two.cells and one.square == two.square
    assert [one.cells[i] for i in one.square[0]] == one.order
    assert [two.cells[i] for i in two.square[1]] == two.order
    assert one.order != two.order
    sim = build_episodes(
        study_preset(
            "study2", participants=2, tasks=["Seasoning", "Drink"], modes=["teleop", "aligned"]
        )
    )
    for design, index in ((one, 0), (two, 1)):
        trials = [t for t in design.trials if not t.practice]
        assert [(t.spec.condition, t.spec.mode) for t in trials] == design.order
        assert [t.spec.order for t in trials] == list(range(len(trials)))
        for t in trials:
            same = next(
                e
                for e in sim
                if e.participant == index
                and e.condition == t.spec.condition
                and e.mode == t.spec.mode
            )
            assert (t.spec.env_seed, t.spec.operator_seed, t.spec.params) == (
                same.env_seed,
                same.operator_seed,
                same.params,
            )
            assert t.spec.participant == design.participant


def test_a_practice_trial_in_teleop_precedes_each_task_on_seeds_no_trial_uses() -> None:
    design = build_design("study2", 3, tasks=["Seasoning", "Drink"], practice=1)
    seen: set[str] = set()
    for before, after in itertools.pairwise(design.trials):
        if before.practice:
            assert before.spec.task == after.spec.task and not after.practice
            assert before.spec.mode == "teleop" and after.spec.task not in seen
        if not after.practice:
            seen.add(after.spec.task)
    assert sum(t.practice for t in design.trials) == 2
    seeds = [t.spec.env_seed for t in design.trials]
    assert len(set(seeds)) == len({(t.spec.condition, t.practice) for t in design.trials})
    # the practice's seeds by hand (simulated participant 2's stream 3, practice 0): a change
    # of the recipe would give every recorded session's practice other placements
    for t in (t for t in design.trials if t.practice):
        key = (2, 3, zlib.crc32(t.spec.task.encode("utf-8")), 0)
        seeds = np.random.SeedSequence(0, spawn_key=key).generate_state(2).tolist()
        assert [t.spec.env_seed, t.spec.operator_seed] == seeds


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "3"])
def test_a_participant_is_a_positive_integer(bad: object) -> None:
    with pytest.raises(InvalidConfig, match="positive integer"):
        build_design("study2", bad)  # type: ignore[arg-type]
