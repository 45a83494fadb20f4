"""A short study end to end: every output written, and the same seed gives the same CSV."""

from __future__ import annotations

import json

import pytest

from robosuite_sa.scripts import study
from robosuite_sa.study.report import write_csv
from robosuite_sa.study.runner import build_episodes, run_study, study_preset

pytestmark = pytest.mark.sim

# 20 steps: the modes' inputs already differ, and differ by participant for four of the six
# pairs (a t statistic to check) but not for the other two (the NaN case to check).
ARGS = ["study2", "--participants", "2", "--tasks", "Utensil", "--horizon", "20", "--no-progress"]


@pytest.fixture(scope="module")
def first_run(tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("study_a")
    assert study.main([*ARGS, "--out", str(out)]) == 0
    return out


def test_a_short_study_writes_every_output(first_run) -> None:
    for name in (
        "episodes.csv",
        "summary.json",
        "total_inputs.png",
        "input_magnitude_over_time.png",
        "report.md",
    ):
        assert (first_run / name).stat().st_size > 0, name
    lines = (first_run / "episodes.csv").read_text().splitlines()
    assert len(lines) == 1 + 2 * 4  # header, 2 participants x 4 modes (teleop by default)
    summary = json.loads((first_run / "summary.json").read_text())
    assert {t["df"] for t in summary["tests"]} == {1}
    assert len(summary["tests"]) == 6  # six pairs of methods for one task, teleop included
    assert {t["b"] for t in summary["tests"] if t["a"] == "aligned"} == {
        "communication",
        "learning",
        "teleop",
    }
    assert all("p_wilcoxon" in t for t in summary["tests_completed_by_both"])
    report = (first_run / "report.md").read_text()
    assert "Wilcoxon" in report and "teleop" in report


def test_the_report_states_the_tests_of_this_runs_episodes(first_run) -> None:
    """The t-tests in summary.json and report.md are those of the episodes in the CSV,
    recomputed here with scipy from the CSV alone."""
    import csv
    import math

    from scipy import stats

    from robosuite_sa.study.report_md import _f

    with open(first_run / "episodes.csv") as fh:
        rows = list(csv.DictReader(fh))
    inputs = {(r["mode"], r["participant"]): float(r["total_inputs"]) for r in rows}
    summary = json.loads((first_run / "summary.json").read_text())
    report = (first_run / "report.md").read_text()
    assert {(t["a"], t["b"]) for t in summary["tests"]} == {
        ("aligned", "communication"), ("aligned", "learning"), ("aligned", "teleop"),
        ("communication", "learning"), ("communication", "teleop"), ("learning", "teleop"),
    }  # fmt: skip
    for t in summary["tests"]:
        a = [inputs[(t["a"], p)] for p in ("0", "1")]
        b = [inputs[(t["b"], p)] for p in ("0", "1")]
        assert t["mean_a"] == pytest.approx(sum(a) / 2) and t["mean_b"] == pytest.approx(sum(b) / 2)
        d = [x - y for x, y in zip(a, b, strict=True)]
        if d[0] != d[1]:  # scipy's t for two pairs with differing differences
            expected = float(stats.ttest_rel(a, b).statistic)
            assert t["t"] == pytest.approx(expected)
        else:
            assert math.isnan(t["t"]) or math.isinf(t["t"])
        row = (
            f"| Utensil | {t['a']} vs {t['b']} | 2 | {_f(t['mean_a'], 0)} | {_f(t['mean_b'], 0)} | "
        )
        assert row + f"{_f(t['t'])} | 1 |" in report, row


def test_the_same_seed_gives_the_same_csv_with_two_workers(first_run, tmp_path) -> None:
    # the study of ARGS on a pool of two processes (its CSV only: the figures and the report
    # follow from the rows, and first_run checks that they are written)
    (spec,) = study.parse_args([*ARGS, "--out", str(tmp_path)]).specs
    rows = run_study(spec, workers=2, progress=False).rows
    csv = write_csv(rows, tmp_path / "episodes.csv")
    assert csv.read_text() == (first_run / "episodes.csv").read_text()


def test_the_design_is_paired_and_the_order_randomised() -> None:
    spec = study_preset("study1", participants=4)
    episodes = build_episodes(spec)
    assert len(episodes) == 4 * 3 * 3  # layouts x (teleop, learning, communication)
    for p in range(4):
        mine = [e for e in episodes if e.participant == p]
        assert sorted(e.order for e in mine) == list(range(9))
        for cond in {e.condition for e in mine}:
            pair = [e for e in mine if e.condition == cond]
            assert len({(e.env_seed, e.operator_seed) for e in pair}) == 1  # same seeds
    orders = {tuple(e.order for e in episodes if e.participant == p) for p in range(4)}
    assert len(orders) > 1


def test_unknown_modes_fail_before_any_simulation(capsys) -> None:
    with pytest.raises(SystemExit):
        study.parse_args(["study2", "--modes", "auto"])
    assert "auto" in capsys.readouterr().err


def test_seeds_are_keyed_by_the_condition_not_its_position() -> None:
    # A subset run (`--tasks Utensil`) reproduces the full study's Utensil episodes.
    def seeds(spec):
        return {
            (e.participant, e.condition, e.mode): (e.env_seed, e.operator_seed, e.params)
            for e in build_episodes(spec)
        }

    full = seeds(study_preset("study2", participants=3))
    for task in ("Utensil", "Drink"):
        subset = seeds(study_preset("study2", participants=3, tasks=[task], modes=["aligned"]))
        assert subset and all(full[k] == v for k, v in subset.items())
    assert len({v[0] for k, v in full.items() if k[0] == 0}) == 3  # one env seed per task


def test_every_participant_seed_follows_the_one_recipe_that_old_results_were_drawn_with() -> None:
    # participant_params and build_episodes both draw from participant_seed; the recipe is
    # spelled out here by hand, so that a change to it (which would make every committed
    # result and journal irreproducible) fails
    import numpy as np

    from robosuite_sa.study.runner import condition_key, participant_params, participant_seed

    def by_hand(seed: int, *key: int) -> np.random.SeedSequence:
        return np.random.SeedSequence(seed, spawn_key=key)

    spec = study_preset("study2", participants=2, seed=5)
    episodes = build_episodes(spec)
    cells = len(spec.conditions) * len(spec.modes)
    for p in range(2):
        assert participant_seed(5, p, 1).generate_state(4).tolist() == (
            by_hand(5, p, 1).generate_state(4).tolist()
        )
        drawn = spec.distribution.sample(np.random.default_rng(by_hand(5, p, 0)))
        mine = [e for e in episodes if e.participant == p]
        assert participant_params(spec, p) == drawn and {e.params for e in mine} == {drawn}
        order = np.random.default_rng(by_hand(5, p, 1)).permutation(cells)
        assert [mine[int(i)].order for i in order] == list(range(cells))
        for e in mine:
            seeds = by_hand(5, p, 2, condition_key(e.condition)).generate_state(2)
            assert (e.env_seed, e.operator_seed) == (int(seeds[0]), int(seeds[1]))
