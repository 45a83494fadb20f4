"""The one episode loop, with a fake wrapper and scripted sources: no MuJoCo is built."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest

from robosuite_sa import loop
from robosuite_sa.errors import InvalidConfig
from robosuite_sa.sources import ActionSource, ReplaySource


@dataclass
class FakeConfig:
    shows_belief: bool


@dataclass
class FakeWrapper:
    """The part of SharedAutonomyWrapper the loop uses; success at the steps in ``succeed``.

    Each step's phase is ``p<t>`` (t: steps so far), so a record shows whether it was read
    before or after its step. There is no ``_check_success``: the loop must read the info.
    """

    shows_belief: bool = False
    succeed: Sequence[int] = ()
    done_at: int | None = None
    success_key: bool = True
    t: int = 0
    seeds: list[int] = field(default_factory=list)
    resets: int = 0
    actions: list[np.ndarray] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.config = FakeConfig(self.shows_belief)

    @property
    def task_phase(self) -> str:
        return f"p{self.t}"

    @property
    def intended_goal(self) -> str:
        return f"g{self.t}"

    def reseed(self, seed: int) -> None:
        self.seeds.append(seed)

    def reset(self) -> None:
        self.resets += 1
        self.t = 0

    def hud_state(self) -> str:
        return f"hud{self.t}"

    def step(self, action: Any) -> tuple[None, float, bool, dict[str, Any]]:
        self.actions.append(np.asarray(action))
        self.t += 1
        info: dict[str, Any] = {"assist": {"alpha": 0.5}}
        if self.success_key:
            info["success"] = self.t in self.succeed
        return None, float(self.t), self.t == self.done_at, info


class Scripted:
    """A source that gives ``n`` actions, then None with ``reason``; it records the HUDs."""

    operator = "scripted"

    def __init__(self, n: int | None = None, reason: str = "save") -> None:
        self.n, self.reason = n, reason
        self.huds: list[Any] = []
        self.starts = 0

    def start(self) -> None:
        self.starts += 1

    def action(self, hud: Any) -> np.ndarray | None:
        self.huds.append(hud)
        if self.n is not None and len(self.huds) > self.n:
            return None
        return np.full(7, float(len(self.huds)))

    def end_reason(self) -> str:
        return self.reason


def test_it_stops_at_the_horizon_without_success() -> None:
    wrapper = FakeWrapper()
    result = loop.run(wrapper, Scripted(), horizon=5)
    assert (result.steps, result.success, result.ended) == (5, False, "horizon")
    assert len(result.step_busy_s) == 5 and wrapper.resets == 1


@pytest.mark.parametrize(("hold", "steps"), [(0, 3), (2, 5), (4, 7)], ids=["at-once", "2", "4"])
def test_it_stops_after_the_success_hold(hold: int, steps: int) -> None:
    # success only at step 3: a success that lapses still ends the episode after the hold
    result = loop.run(FakeWrapper(succeed=[3]), Scripted(), horizon=50, success_hold=hold)
    assert (result.steps, result.success, result.ended) == (steps, True, "success")


def test_without_a_hold_success_does_not_end_it() -> None:
    result = loop.run(FakeWrapper(succeed=[2]), Scripted(), horizon=6, success_hold=None)
    assert (result.steps, result.success, result.ended) == (6, True, "horizon")


def test_the_envs_done_ends_it() -> None:
    result = loop.run(FakeWrapper(done_at=4), Scripted(), horizon=None)
    assert (result.steps, result.success, result.ended) == (4, False, "done")


@pytest.mark.parametrize("reason", ["save", "discard", "quit"])
def test_a_source_ending_it_gives_its_reason(reason: str) -> None:
    wrapper = FakeWrapper()
    result = loop.run(wrapper, Scripted(n=3, reason=reason), horizon=None)
    assert (result.steps, result.ended) == (3, reason)
    assert len(wrapper.actions) == 3  # the None is never stepped


@pytest.mark.parametrize("shown", [True, False], ids=["shown", "hidden"])
def test_the_hud_goes_to_the_source_only_when_the_interface_shows_it(shown: bool) -> None:
    source = Scripted()
    loop.run(FakeWrapper(shows_belief=shown), source, horizon=3)
    assert source.huds == (["hud0", "hud1", "hud2"] if shown else [None, None, None])


def test_success_comes_from_the_step_info() -> None:
    with pytest.raises(InvalidConfig, match="no `success`"):
        loop.run(FakeWrapper(success_key=False), Scripted(), horizon=3)


def test_on_step_sees_the_phase_and_goal_before_each_step() -> None:
    records: list[loop.StepRecord] = []
    loop.run(FakeWrapper(succeed=[2]), Scripted(), horizon=9, on_step=records.append)
    assert [r.index for r in records] == [0, 1]
    assert [(r.phase, r.intended_goal) for r in records] == [("p0", "g0"), ("p1", "g1")]
    assert [r.reward for r in records] == [1.0, 2.0]
    assert [r.info["success"] for r in records] == [False, True]
    np.testing.assert_array_equal(records[1].action, np.full(7, 2.0))


def test_reseed_reset_and_start_happen_as_asked() -> None:
    wrapper, source = FakeWrapper(), Scripted()
    loop.run(wrapper, source, horizon=1, seed=11)
    loop.run(wrapper, source, horizon=1)  # no seed: the env's generator goes on
    loop.run(wrapper, source, horizon=1, reset=False)  # the caller reset it
    assert wrapper.seeds == [11] and wrapper.resets == 2 and source.starts == 3


class FakeClock:
    """``time.perf_counter`` and ``time.sleep`` of the episode module, on a clock that moves
    only when the loop sleeps or a step spends time (``busy``: seconds per step, in order)."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch, busy: Sequence[float] = ()) -> None:
        self.now = 100.0
        self.busy = list(busy)
        self.sleeps: list[float] = []
        monkeypatch.setattr(loop.time, "perf_counter", lambda: self.now)
        monkeypatch.setattr(loop.time, "sleep", self.sleep)

    def sleep(self, seconds: float) -> None:
        self.sleeps.append(seconds)
        self.now += seconds

    def wrapper(self) -> FakeWrapper:
        clock = self

        class Busy(FakeWrapper):
            def step(self, action: Any) -> tuple[None, float, bool, dict[str, Any]]:
                clock.now += clock.busy.pop(0) if clock.busy else 0.0
                return super().step(action)

        return Busy()


def test_paced_steps_start_at_their_deadlines(monkeypatch: pytest.MonkeyPatch) -> None:
    clock = FakeClock(monkeypatch, busy=[0.01, 0.02, 0.01])
    starts: list[float] = []
    loop.run(
        clock.wrapper(),
        Scripted(),
        horizon=3,
        rate_hz=20.0,
        on_step=lambda _: starts.append(clock.now),
    )
    # Step k ends at its deadline 100 + 0.05 k plus its busy time: the wait fills the period.
    np.testing.assert_allclose(starts, [100.01, 100.07, 100.11])
    np.testing.assert_allclose(clock.sleeps, [0.04, 0.03])
    clock.sleeps.clear()
    loop.run(clock.wrapper(), Scripted(), horizon=3)  # unpaced
    assert clock.sleeps == []


def test_a_late_step_neither_delays_nor_hurries_the_schedule(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # Step 1 overruns by 20 ms: step 2 starts at once, 20 ms late, and step 3 on its deadline.
    clock = FakeClock(monkeypatch, busy=[0.07, 0.01, 0.01, 0.01])
    result = loop.run(clock.wrapper(), Scripted(), horizon=4, rate_hz=20.0)
    np.testing.assert_allclose(result.step_late_s, [0.0, 0.02, 0.0, 0.0], atol=1e-12)
    assert result.on_time_steps == 3
    np.testing.assert_allclose(result.elapsed_s, 0.16)  # 3 periods and the last step's busy
    # Overrunning by more than a period (130 ms): the schedule restarts from the late step.
    clock = FakeClock(monkeypatch, busy=[0.18, 0.01, 0.01])
    result = loop.run(clock.wrapper(), Scripted(), horizon=3, rate_hz=20.0)
    np.testing.assert_allclose(result.step_late_s, [0.0, 0.13, 0.0], atol=1e-12)


def test_idle_gets_each_deadline_in_place_of_the_sleep(monkeypatch: pytest.MonkeyPatch) -> None:
    clock = FakeClock(monkeypatch, busy=[0.01, 0.01, 0.01])
    deadlines: list[float] = []

    def idle(until: float) -> None:
        deadlines.append(until)
        clock.now = max(clock.now, until - 0.002)  # returns a little early: the loop waits

    loop.run(clock.wrapper(), Scripted(), horizon=3, rate_hz=20.0, idle=idle)
    np.testing.assert_allclose(deadlines, [100.0, 100.05, 100.1])
    np.testing.assert_allclose(clock.sleeps, [])  # the idle hook spent the time, not sleep
    deadlines.clear()
    loop.run(clock.wrapper(), Scripted(n=2), horizon=None, idle=idle)  # unpaced: now
    assert len(deadlines) == 3  # before each of the two steps and before the source's end


def test_falling_behind_is_warned_about(
    monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    clock = FakeClock(monkeypatch, busy=[0.06] * 200)  # every step over the 50 ms period
    with caplog.at_level("WARNING", logger="robosuite_sa.loop"):
        result = loop.run(clock.wrapper(), Scripted(), horizon=200, rate_hz=20.0)
    assert result.on_time_steps == 1
    warnings = [r.getMessage() for r in caplog.records]
    assert len(warnings) == 2  # every 5 s of the 12 s run
    assert "falling behind" in warnings[0] and "16.7 steps/s of 20" in warnings[0]
    caplog.clear()
    clock = FakeClock(monkeypatch, busy=[0.01] * 200)
    with caplog.at_level("WARNING", logger="robosuite_sa.loop"):
        loop.run(clock.wrapper(), Scripted(), horizon=200, rate_hz=20.0)
    assert not caplog.records


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"horizon": 0}, "horizon"),
        ({"horizon": 2.5}, "horizon"),
        ({"horizon": 3, "success_hold": -1}, "success_hold"),
        ({"horizon": 3, "rate_hz": 0.0}, "rate_hz"),
        ({"horizon": 3, "seed": 1, "reset": False}, "seed"),
    ],
    ids=["horizon-0", "horizon-float", "hold-negative", "rate-0", "seed-without-reset"],
)
def test_bad_arguments_name_what_is_wrong(kwargs: dict[str, Any], match: str) -> None:
    with pytest.raises(InvalidConfig, match=match):
        loop.run(FakeWrapper(), Scripted(), **kwargs)


def test_a_replay_plays_its_actions_then_saves() -> None:
    actions = np.arange(12.0).reshape(4, 3)
    wrapper, source = FakeWrapper(), ReplaySource(actions)
    assert isinstance(source, ActionSource)
    result = loop.run(wrapper, source, horizon=None)
    assert (result.steps, result.ended) == (4, "save")
    np.testing.assert_array_equal(np.array(wrapper.actions), actions)
    result = loop.run(wrapper, source, horizon=2)  # start() rewinds it
    np.testing.assert_array_equal(np.array(wrapper.actions[4:]), actions[:2])


def test_a_raw_env_or_no_source_is_refused_before_any_step() -> None:
    # Issue 35: both raised AttributeError from inside the loop.
    class RawEnv:  # what robosuite.make gives: reset and step, no config, no HUD
        def reset(self) -> None: ...

        def step(self, action: Any) -> None: ...

    with pytest.raises(InvalidConfig, match=r"needs a SharedAutonomyWrapper.*got RawEnv"):
        loop.run(RawEnv(), Scripted(3), horizon=5)
    wrapper = FakeWrapper()
    with pytest.raises(InvalidConfig, match=r"needs an action source .*got NoneType"):
        loop.run(wrapper, None, horizon=5)  # type: ignore[arg-type]
    assert wrapper.resets == 0 and wrapper.actions == []
