"""Robot logs without MuJoCo state (fit.logs): good logs read right, damaged ones named exactly.

Every log here is written by the test itself: two participants reaching one of three goals on
a slow arm (0.03125 m/s per unit of stick, 200 Hz), as the paper's own logs are laid out.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from robosuite_sa.fit.data import FitDataError, read_episodes
from robosuite_sa.fit.human_model import episode_table
from robosuite_sa.fit.logs import FIT_RATE_HZ, REQUIRED_COLUMNS, read_log_directory
from robosuite_sa.fit.people import behaviour_rows, from_log
from robosuite_sa.scripts import fit

SPEED = 0.03125
PERIOD = 0.005
GOALS = {"red": [0.65, 0.1, 0.1], "yellow": [0.5, -0.25, 0.1], "green": [0.45, 0.275, 0.1]}
START = np.array([0.3075, 0.0, 0.4874])


def _episode(rng: np.random.Generator, samples: int, belief: bool) -> dict[str, np.ndarray]:
    """A push at full deflection toward green for the first half, then letting go while the
    robot carries the arm on; belief columns that rise toward green if ``belief``."""
    goal = np.array(GOALS["green"])
    eef = np.empty((samples, 3))
    stick = np.zeros((samples, 3))
    human_v = np.zeros((samples, 3))
    robot_v = np.zeros((samples, 3))
    s = START.copy()
    for i in range(samples):
        eef[i] = s
        direction = (goal - s) / max(np.linalg.norm(goal - s), 1e-9)
        if i < samples // 2 and i > 20:
            push = np.round(direction + rng.normal(0, 0.05, 3), 4)
            push = np.clip(push / np.abs(push).max(), -1.0, 1.0)
            push[np.abs(push) < 0.1] = 0.0
            stick[i] = push
            human_v[i] = SPEED * push
        elif i >= samples // 2:
            robot_v[i] = 0.08 * direction
        s = s + PERIOD * (human_v[i] + robot_v[i])
    out = {"eef": eef, "stick": stick, "human_v": human_v, "robot_v": robot_v}
    if belief:
        green = np.clip(np.linspace(1 / 3, 0.9, samples), 0, 1)
        out["belief"] = np.stack([(1 - green) / 2, (1 - green) / 2, green], axis=1)
    return out


def _write_csv(path: Path, ep: dict[str, np.ndarray], names: list[str] | None) -> None:
    header = list(REQUIRED_COLUMNS) + ([f"belief_{g}" for g in names] if names else [])
    rows = []
    for i in range(len(ep["eef"])):
        values = [str(i)]
        values += [f"{v:.6f}" for v in ep["eef"][i]]
        values += [f"{v:.4f}" for v in ep["stick"][i]]
        values += [f"{v:.6f}" for v in ep["human_v"][i]]
        values += [f"{v:.6f}" for v in ep["robot_v"][i]]
        if names:
            values += [f"{v:.5f}" for v in ep["belief"][i]]
        rows.append(",".join(values))
    path.write_text(",".join(header) + "\n" + "\n".join(rows) + "\n")


def write_logs(root: Path, *, belief: bool = True, goals: bool = True) -> Path:
    """Four episodes: participants a and b, each with and without the interface."""
    root.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(0)
    entries = []
    for who in ("a", "b"):
        for condition in ("with_interface", "without_interface"):
            name = f"{who}_{condition}.csv"
            ep = _episode(rng, 400, belief)
            _write_csv(root / name, ep, list(GOALS) if belief and goals else None)
            entries.append(
                {
                    "file": name,
                    "participant": who,
                    "condition": condition,
                    "goals": GOALS if goals else None,
                    "true_goal": "green",
                    "samples": 400,
                    "sample_period_s": PERIOD,
                    "layout": 1,
                }
            )
    (root / "episodes.json").write_text(json.dumps(entries, indent=1))
    return root


@pytest.fixture
def logs(tmp_path: Path) -> Path:
    return write_logs(tmp_path / "logs")


def _entries(root: Path) -> list[dict]:
    return json.loads((root / "episodes.json").read_text())


def _save(root: Path, entries: list[dict]) -> None:
    (root / "episodes.json").write_text(json.dumps(entries))


def test_a_log_directory_reads_at_the_control_rate_with_the_logs_belief(logs: Path) -> None:
    episodes, skipped = read_log_directory(logs)
    assert skipped == [] and len(episodes) == 4
    log = episodes[0]
    assert log.speed_per_unit == pytest.approx(SPEED)  # measured from |human_v| / |stick|
    assert log.belief_source == "log" and log.goal_names == ("red", "yellow", "green")
    assert log.mode == "communication" and episodes[1].mode == "learning"
    ep = log.to_episode()
    assert ep.control_freq == FIT_RATE_HZ and ep.steps == 40  # every 10th of 400 samples
    assert ep.config["k"] == pytest.approx(SPEED / FIT_RATE_HZ)
    np.testing.assert_allclose(ep.eef, log.eef[::10])
    np.testing.assert_allclose(ep.human[:, :3], log.stick[::10])
    # the command in units of a full axis: the stick's own Cartesian command over the speed
    np.testing.assert_allclose(ep.human_world, log.human_velocity[::10] / SPEED, atol=1e-4)
    assert (ep.own == 2).all() and ep.intended[0] == "green"
    # the belief shown before step t is the belief at the sample before it
    assert ep.shown_belief[5] == pytest.approx(log.belief[49])
    own, top, _ = ep.shown_own()
    assert own[0] == pytest.approx(1 / 3, abs=1e-4) and top[-1]
    # the likelihood sees the active window only: the first input to the arrival
    active = ep.active_steps()
    assert 0 < active.sum() < ep.steps and active[np.argmax(active) :][: active.sum()].all()
    table, left = episode_table(ep, 0)
    assert left == ep.steps - active.sum() and len(table) == active.sum()
    assert table.release.sum() == (np.abs(ep.human[active, :3]).max(axis=1) == 0).sum()


def test_a_display_period_holds_the_shown_belief_between_refreshes(logs: Path) -> None:
    entries = _entries(logs)
    entries[0]["display_period_s"] = 0.5
    _save(logs, entries)
    log = read_log_directory(logs)[0][0]
    shown = log.shown_belief()
    assert shown is not None
    np.testing.assert_array_equal(shown[100:200], np.repeat(shown[100:101], 100, axis=0))
    assert not np.allclose(shown[200], shown[100])


def test_without_belief_columns_the_belief_is_replayed_by_the_core(tmp_path: Path) -> None:
    root = write_logs(tmp_path / "logs", belief=False)
    episodes, _ = read_log_directory(root)
    log = episodes[0]
    assert log.belief_source == "replayed"
    assert log.belief is not None and log.belief.shape == (400, 3)
    np.testing.assert_allclose(log.belief.sum(axis=1), 1.0)
    # pushed at green for 180 samples (3 cm at this arm's speed): the belief leans there,
    # and letting go (the second half) changes nothing in communication
    green = log.belief[:, 2]
    assert int(np.argmax(log.belief[-1])) == 2 and green[199] > 0.4
    assert (np.diff(green[:200]) >= -1e-12).all()
    np.testing.assert_array_equal(log.belief[210:], np.repeat(log.belief[210:211], 190, 0))
    assert log.to_episode().config["belief_source"] == "replayed"


def test_goals_unknown_leave_only_what_needs_no_goal(tmp_path: Path) -> None:
    root = write_logs(tmp_path / "logs", belief=False, goals=False)
    episodes, _ = read_log_directory(root)
    log = episodes[0]
    assert log.goal_names == () and log.belief is None and log.belief_source == "none"
    ep = log.to_episode()
    assert (ep.own == -1).all()
    table, left = episode_table(ep, 0)
    assert len(table) == 0 and left == ep.steps
    rows = behaviour_rows([from_log(x) for x in episodes])
    assert rows[("push_full_share", "with_interface")] > 0.9
    assert np.isnan(rows[("p_let_go_own", "with_interface")])


def test_read_episodes_takes_a_log_directory_as_it_takes_a_collection(logs: Path) -> None:
    result = read_episodes([logs])
    assert len(result.episodes) == 4 and len(result.logs) == 4
    assert result.participants == ["a", "b"]


def _damage(root: Path, name: str, row: int, column: str, value: str) -> None:
    path = root / name
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    cells = lines[row].split(",")
    cells[header.index(column)] = value
    lines[row] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (
            lambda r: _damage(r, "a_with_interface.csv", 17, "stick_1", "nan"),
            "a_with_interface.csv: row 17, column stick_1: nan",
        ),
        (
            lambda r: _damage(r, "b_without_interface.csv", 3, "eef_z", "abc"),
            "b_without_interface.csv: row 3, column eef_z: 'abc' is not a number",
        ),
        (
            lambda r: _damage(r, "a_with_interface.csv", 250, "stick_0", "1.7"),
            "a_with_interface.csv: row 250, column stick_0: 1.7",
        ),
        (
            lambda r: _damage(r, "a_with_interface.csv", 9, "belief_red", "0.9"),
            "a_with_interface.csv: row 9, columns belief_red, belief_yellow, belief_green",
        ),
        (
            lambda r: _damage(r, "a_with_interface.csv", 9, "sample", "3"),
            "a_with_interface.csv: row 9, column sample: 3",
        ),
    ],
    ids=["nan", "not-a-number", "stick-out-of-range", "belief-sum", "sample-count"],
)
def test_a_damaged_csv_names_file_row_and_column(logs: Path, damage, message) -> None:
    damage(logs)
    with pytest.raises(FitDataError, match=message.replace("(", r"\(")) as err:
        read_log_directory(logs)
    assert "row" in str(err.value)


def test_a_missing_column_is_named_with_what_a_log_needs(logs: Path) -> None:
    path = logs / "b_with_interface.csv"
    lines = path.read_text().splitlines()
    keep = [i for i, c in enumerate(lines[0].split(",")) if c != "human_vy"]
    path.write_text("\n".join(",".join(line.split(",")[i] for i in keep) for line in lines))
    with pytest.raises(FitDataError, match=r"b_with_interface.csv: no column human_vy"):
        read_log_directory(logs)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"condition": "with"}, "`condition` is 'with', not one of with_interface"),
        ({"file": "gone.csv"}, "names gone.csv, which is not a file in"),
        ({"mode": "learning"}, "`mode` 'learning' does not go with `condition` 'with_interface'"),
        ({"true_goal": "blue"}, "`true_goal` 'blue' is not one of its goals"),
        ({"samples": 401}, "`samples` is 401, but a_with_interface.csv has 400 rows"),
        ({"goals": {"red": [1, 2]}}, "goal 'red' must be \\[x, y, z\\]"),
        ({"sample_period_s": -1}, "`sample_period_s` must be in \\(0, 1\\] s"),
        ({"colour": "red"}, "unknown field\\(s\\) colour"),
    ],
    ids=["condition", "missing-file", "mode", "true-goal", "samples", "goal", "period", "field"],
)
def test_a_damaged_index_names_the_entry_and_field(logs: Path, change, message) -> None:
    entries = _entries(logs)
    entries[0].update(change)
    _save(logs, entries)
    with pytest.raises(FitDataError, match=message) as err:
        read_log_directory(logs)
    assert "episodes.json: entry 0" in str(err.value)


def test_belief_columns_must_match_the_entrys_goals(logs: Path) -> None:
    entries = _entries(logs)
    entries[1]["goals"] = {"red": GOALS["red"], "green": GOALS["green"]}
    _save(logs, entries)
    with pytest.raises(FitDataError, match="belief columns belief_red, belief_yellow"):
        read_log_directory(logs)


def test_skip_bad_keeps_the_good_entries_and_names_the_bad(logs: Path) -> None:
    _damage(logs, "b_with_interface.csv", 5, "robot_vx", "inf")
    episodes, skipped = read_log_directory(logs, skip_bad=True)
    assert len(episodes) == 3
    ((where, reason),) = skipped
    assert "b_with_interface.csv" in where and "row 5, column robot_vx" in reason


def test_the_fit_exits_2_on_a_damaged_log_and_writes_nothing(logs: Path, tmp_path, capsys):
    _damage(logs, "a_without_interface.csv", 40, "human_vx", "NaN")
    out = tmp_path / "out"
    assert fit.main([str(logs), "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "a_without_interface.csv: row 40, column human_vx" in err
    assert not out.exists()  # not even the directory


def test_the_fit_runs_on_a_log_directory(logs: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    code = fit.main(
        [str(logs), "--out", str(out), "--no-progress", "--no-intervals", "--resamples", "20"]
    )
    assert code == 0
    doc = json.loads((out / "fit.json").read_text())
    assert doc["episodes"] == 4 and set(doc["participants"]) == {"a", "b"}
    report = (out / "report.md").read_text()
    assert "resampled to 20 Hz" in report and "The belief shown: from the log" in report
