"""Reading recorded episodes: what the reader restores is what the study ran, and bad input
is an error naming the file and the dataset (or, with skip_bad, a counted skip)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest

from robosuite_sa.fit.data import FitDataError, find_episodes, read_episodes

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def read(recorded):
    return read_episodes([recorded.root])


def test_the_reader_restores_what_the_study_ran(recorded, read) -> None:
    assert read.skipped == []
    assert sorted(e.mode for e in read.episodes) == ["communication", "teleop"]
    for e in read.episodes:
        spec = next(s for s in recorded.episodes if s.mode == e.mode)
        trace = recorded.traces[e.mode]
        assert e.participant == "study1/p000"
        assert e.steps == len(trace.eef) - 1
        # the end effector restored from the recorded states is the one the episode had
        np.testing.assert_allclose(e.eef, np.array(trace.eef[:-1]), atol=1e-9)
        assert e.operator_params == spec.params.to_dict()
        assert set(e.intended) == {str(e.intended[0])}
        assert (e.own >= 0).all()  # the intended goal is always among the step's goals


def test_recording_leaves_the_episode_unchanged(recorded) -> None:
    """The same episode without --record gives the same CSV row (the study's results do not
    depend on whether it records)."""
    import dataclasses

    from robosuite_sa.study.participant_episode import run_episode

    spec = next(s for s in recorded.episodes if s.mode == "communication")
    row, _ = run_episode(dataclasses.replace(spec, record_to=None))
    assert row == recorded.rows["communication"]


def test_the_shown_belief_is_the_belief_after_the_step_before(read) -> None:
    e = next(x for x in read.episodes if x.mode == "communication")
    own, top, lead = e.shown_own()
    assert np.isfinite(own).all()
    n_goals = int((e.goal_names[0] != "").sum())
    assert own[0] == pytest.approx(1.0 / n_goals)  # before the first step: the prior
    t = np.arange(1, e.steps)
    np.testing.assert_allclose(own[t], e.belief_after[t - 1, e.own[t]])
    assert (lead[t][top[t]] == 0).all() and (lead[t][~top[t]] > 0).all()


DAMAGES = {
    "no human-action stream": (lambda g: g.__delitem__("human_actions"), ["human_actions"]),
    "streams of different lengths": (
        lambda g: _replace(g, "alpha", g["alpha"][:-3]),
        ["alpha", "rows"],
    ),
    "NaN": (lambda g: _set(g, "actions", 2, np.nan), ["actions"]),
    "unknown mode": (lambda g: g.attrs.__setitem__("mode", "shared"), ["mode", "shared"]),
    # issue 35: a NaN threshold was accepted, a negative k gave "math domain error"
    "NaN input_threshold": (
        lambda g: _edit_config(g, input_threshold=float("nan")),
        ["`input_threshold` = nan", "[0, 1)"],
    ),
    "negative k": (lambda g: _edit_config(g, k=-0.01), ["`k` = -0.01", "(0, 1]"]),
    # issue 35: human actions times 1e300 were fitted
    "huge human actions": (
        lambda g: _replace(g, "human_actions", g["human_actions"][()] * 1e300),
        ["human_actions", "env actions stay in [-1, 1]"],
    ),
}


def _edit_config(group, **changes) -> None:
    config = json.loads(group.attrs["assist_config"])
    config.update(changes)
    group.attrs["assist_config"] = json.dumps(config)


def _damaged(recorded, tmp_path: Path, case: str) -> Path:
    src = next(recorded.root.rglob("ep_*.hdf5"))
    dst = tmp_path / case.replace(" ", "_") / "ep_000001.hdf5"
    dst.parent.mkdir()
    shutil.copy(src, dst)
    with h5py.File(dst, "r+") as f:
        DAMAGES[case][0](f["episode"])
    return dst


@pytest.mark.parametrize("case", list(DAMAGES))
def test_bad_input_is_an_error_naming_file_and_dataset(recorded, tmp_path, case) -> None:
    path = _damaged(recorded, tmp_path, case)
    with pytest.raises(FitDataError) as err:
        read_episodes([path])
    message = str(err.value)
    assert str(path) in message
    for name in DAMAGES[case][1]:
        assert name in message


def test_with_skip_bad_every_bad_episode_is_counted_with_its_reason(recorded, tmp_path) -> None:
    bad = [_damaged(recorded, tmp_path, case) for case in DAMAGES]
    good = next(recorded.root.rglob("ep_*.hdf5"))
    result = read_episodes([*bad, good], skip_bad=True)
    assert [e.where for e in result.episodes] == [f"{good}: episode"]
    assert [s.where for s in result.skipped] == [f"{p}: episode" for p in bad]
    for skip, case in zip(result.skipped, DAMAGES, strict=True):
        assert DAMAGES[case][1][0] in skip.reason
    with pytest.raises(FitDataError, match="no episode to fit"):
        read_episodes(bad, skip_bad=True)


def _replace(group, name, data) -> None:
    del group[name]
    group[name] = data


def _set(group, name, row, value) -> None:
    data = group[name][()]
    data[row] = value
    _replace(group, name, data)


def test_an_empty_directory_and_a_missing_path_are_errors(tmp_path) -> None:
    with pytest.raises(FitDataError, match=r"empty.*no \.hdf5 file"):
        (tmp_path / "empty").mkdir()
        find_episodes([tmp_path / "empty"])
    with pytest.raises(FitDataError, match="nowhere: no such file"):
        find_episodes([tmp_path / "nowhere"])
    not_episodes = tmp_path / "other.hdf5"
    with h5py.File(not_episodes, "w") as f:
        f["x"] = np.zeros(3)
    with pytest.raises(FitDataError, match=r"other\.hdf5 holds no recorded episode.*holds x"):
        find_episodes([not_episodes])


def test_the_same_file_named_twice_is_read_once_and_the_skip_said(recorded) -> None:
    path = next(recorded.root.rglob("ep_*.hdf5"))
    refs, skipped = find_episodes([path, recorded.root])
    assert len(refs) == 2
    assert [s.reason for s in skipped] == ["named twice on the command line"]


def test_skip_bad_skips_files_that_cannot_be_opened(recorded, tmp_path) -> None:
    # Issue 35: --skip-bad stopped at an empty, truncated or non-HDF5 file, although the docs
    # say it skips what cannot be read.
    good = next(recorded.root.rglob("ep_*.hdf5"))
    folder = tmp_path / "mixed"
    folder.mkdir()
    shutil.copy(good, folder / "ep_000001.hdf5")
    (folder / "ep_000002.hdf5").write_bytes(b"")
    (folder / "ep_000003.hdf5").write_bytes(b"not an hdf5 file at all")
    (folder / "ep_000004.hdf5").write_bytes(good.read_bytes()[:2048])
    with pytest.raises(FitDataError, match=r"ep_000002\.hdf5 is not a readable HDF5 file"):
        read_episodes([folder])
    result = read_episodes([folder], skip_bad=True)
    assert [e.where for e in result.episodes] == [f"{folder / 'ep_000001.hdf5'}: episode"]
    skipped = {Path(s.where).name: s.reason for s in result.skipped}
    assert set(skipped) == {"ep_000002.hdf5", "ep_000003.hdf5", "ep_000004.hdf5"}
    assert all("not a readable HDF5 file" in r for r in skipped.values())
