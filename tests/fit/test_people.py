"""Real people against simulated ones: the behaviour metrics, the push law fitted back from logs
whose truth is known, the population built from the fits and the files that hold one."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from robosuite_sa.devices.sticks import saturate, scaled_deadzone
from robosuite_sa.errors import InvalidConfig, UnknownName
from robosuite_sa.fit.logs import read_log_directory
from robosuite_sa.fit.operator import OperatorFit, fit_operator
from robosuite_sa.fit.people import BehaviourTrace, behaviour_rows, comparison_rows
from robosuite_sa.fit.population import fit_population
from robosuite_sa.operators.participant_model import (
    OperatorParams,
    ParticipantDistribution,
    sample_direction,
)
from robosuite_sa.operators.populations import (
    load_population,
    population,
    population_document,
    write_population,
)

from .test_logs import GOALS, PERIOD, SPEED, START, _write_csv

DEADZONE = 0.1


def _trace(stick, eef, own, condition="without_interface", speed=0.25, period=0.05):
    return BehaviourTrace(
        participant="x",
        condition=condition,
        period_s=period,
        speed_per_unit=speed,
        stick=np.asarray(stick, dtype=float),
        eef=np.asarray(eef, dtype=float),
        own_leads=np.asarray(own, dtype=float),
    )


def test_the_metrics_count_what_the_trace_shows() -> None:
    """Ten samples idle, then 20 at full push along x (1.2 m/s: the norm caps at 1 for the push
    size), 10 let go while the arm coasts, 10 pushes at half; the arm ends at x = 1."""
    stick = np.zeros((50, 3))
    stick[10:30, 0] = 1.2
    stick[40:50, 0] = 0.5
    eef = np.zeros((50, 3))
    eef[:, 0] = np.concatenate([np.zeros(10), np.linspace(0, 0.8, 30), np.linspace(0.8, 1, 10)])
    own = np.where(np.arange(50) < 35, 1.0, 0.0)  # one's own goal leads, then another
    rows = behaviour_rows([_trace(stick, eef, own)])
    get = {k[0]: v for k, v in rows.items() if k[1] == "without_interface"}
    assert get["idle_start_s"] == pytest.approx(0.5)
    assert get["push_size"] == pytest.approx((20 * 1.0 + 10 * 0.5) / 30)
    assert get["push_norm"] == pytest.approx((20 * 1.2 + 10 * 0.5) / 30)
    assert get["push_full_share"] == pytest.approx(20 / 30)
    # active: the first input (10) to the first sample within 0.1 m of the end (x >= 0.9: 45)
    active = 45 - 10
    assert get["let_go_share"] == pytest.approx(10 / active)
    assert get["p_let_go_own"] == pytest.approx(5 / 25)  # 30..34 let go while one's own led
    # another goal led for 10 active samples only: too few for a probability (MIN_SAMPLES)
    assert math.isnan(get["p_let_go_other"])
    # 35 samples x 0.05 s at 0.25 m/s per unit over the straight line from sample 10 to 45
    straight = eef[45, 0] - eef[10, 0]
    assert get["active_time_norm"] == pytest.approx(active * 0.05 * 0.25 / straight)
    assert get["inputs_0.02s"] == pytest.approx(30 * 0.05 / 0.02)  # the stick held each 0.05 s


def test_the_closest_population_is_named_and_near_misses_tie() -> None:
    stick = np.zeros((40, 3))
    stick[5:35, 0] = 1.0
    eef = np.zeros((40, 3))
    eef[:, 0] = np.linspace(0, 1, 40)
    real = [_trace(stick, eef, np.ones(40))]
    half = stick.copy()
    half[5:35, 0] = 0.5
    rows = comparison_rows(
        real, {"far": [_trace(half, eef, np.ones(40))], "same": real, "same2": real}
    )
    size = next(r for r in rows if r["metric"] == "push_size")
    assert size["real"] == 1.0 and size["far"] == 0.5 and size["closest"] == "tie"
    rows = comparison_rows(real, {"far": [_trace(half, eef, np.ones(40))], "same": real})
    assert next(r for r in rows if r["metric"] == "push_size")["closest"] == "same"
    assert not next(r for r in rows if r["metric"] == "push_norm")["compared"]  # the gate's


def _rim_episode(rng: np.random.Generator, tau: float, samples: int) -> dict[str, np.ndarray]:
    """A person at 200 Hz: bouts of pushes toward green whose thumb rises as a first-order lag
    of ``tau`` to 1.08 of the gate (the simulated thumb's law), read through the pad's
    deadzone; 0.4 s let go between bouts; the arm moves at the log's slow speed."""
    goal = np.array(GOALS["green"])
    eef = np.empty((samples, 3))
    stick = np.zeros((samples, 3))
    s = START.copy()
    thumb = np.zeros(3)
    lag = 1.0 - math.exp(-PERIOD / tau)
    for i in range(samples):
        eef[i] = s
        phase = i % 240  # 1.2 s: 0.8 s pushing, 0.4 s let go
        if phase < 160 and i >= 40:
            if phase % 10 == 0:  # a new aim every 20 Hz step
                aim = 1.08 * sample_direction(goal - s, 600.0, rng)
            thumb += lag * (aim - thumb)
            stick[i] = np.round(scaled_deadzone(saturate(thumb), DEADZONE), 4)
        else:
            thumb[:] = 0.0
        s = s + PERIOD * SPEED * stick[i]
    human_v = SPEED * stick
    return {"eef": eef, "stick": stick, "human_v": human_v, "robot_v": np.zeros_like(stick)}


def _write_rim_logs(root: Path, taus: dict[str, float]) -> Path:
    root.mkdir(parents=True)
    rng = np.random.default_rng(7)
    entries = []
    for who, tau in taus.items():
        for condition in ("with_interface", "without_interface"):
            name = f"{who}_{condition}.csv"
            ep = _rim_episode(rng, tau, 1600)
            _write_csv(root / name, ep, None)
            entries.append(
                {
                    "file": name,
                    "participant": who,
                    "condition": condition,
                    "goals": GOALS,
                    "true_goal": "green",
                    "samples": 1600,
                    "sample_period_s": PERIOD,
                }
            )
    (root / "episodes.json").write_text(json.dumps(entries))
    return root


def test_the_push_law_is_fitted_back_from_logs_whose_truth_is_known(tmp_path: Path) -> None:
    """Two people at the rim with thumbs of 20 and 50 ms: effort 1, each thumb's time constant
    within 25 %, the direction noise seen as steady aim, and the population spans both."""
    taus = {"fast": 0.02, "slow": 0.05}
    logs, _ = read_log_directory(_write_rim_logs(tmp_path / "logs", taus))
    fits = []
    for who, tau in taus.items():
        mine = [log for log in logs if log.participant == who]
        fit = fit_operator(who, [log.to_episode() for log in mine], mine)
        assert fit.fitted["effort"] == 1.0, fit.notes
        assert fit.fitted["smoothing_s"] == pytest.approx(tau, rel=0.25), fit.details
        assert fit.fitted["rationality"] > 100
        fits.append(fit)
    dist, notes = fit_population(fits)
    ranges = {n: (lo, hi) for n, lo, hi in dist.ranges}
    lo, hi = ranges["smoothing_s"]
    assert lo == pytest.approx(fits[0].fitted["smoothing_s"]) and hi > 1.5 * lo
    assert dict(dist.fixed)["effort"] == 1.0 and "2 participants" in notes["smoothing_s"]
    drawn = dist.sample(np.random.default_rng(0))
    assert drawn.effort == 1.0 and lo <= drawn.smoothing_s <= hi


def test_a_field_only_one_participant_shows_comes_from_the_pooled_fit() -> None:
    one = OperatorFit("a", fitted={"pause_rate": 0.3, "effort": 0.8})
    two = OperatorFit("b", fitted={"effort": 0.9})
    pooled = OperatorFit("everyone", fitted={"pause_rate": 0.12}, notes={"pause_rate": "why"})
    dist, notes = fit_population([one, two], pooled)
    assert dict(dist.fixed)["pause_rate"] == 0.12 and "pooled" in notes["pause_rate"]
    assert ("effort", 0.8, 0.9) in dist.ranges
    assert "default population's draw" in notes["release_threshold"]
    # with no pooled fit the one participant's value is everyone's
    alone, _ = fit_population([one, two])
    assert dict(alone.fixed)["pause_rate"] == 0.3


def test_a_population_file_round_trips_and_a_bad_one_is_named(tmp_path: Path) -> None:
    dist = ParticipantDistribution(
        fixed=(("effort", 1.0),), ranges=(("release_threshold", 0.5, 0.6),)
    )
    path = write_population(tmp_path / "p.json", population_document(dist, name="mine"))
    assert load_population(path) == dist
    doc = json.loads(path.read_text())
    for change, words in [
        (lambda d: d.update(format="other"), "not a population file"),
        (lambda d: d["ranges"].update(release_threshold=[0.5]), "ranges.release_threshold"),
        (lambda d: d["ranges"].update(release_threshold=[0.7, 0.6]), "release_threshold"),
        (lambda d: d["fixed"].update(effort=float("nan")), "fixed.effort"),
        (lambda d: d["fixed"].update(grip=1.0), "grip"),
    ]:
        bad = json.loads(json.dumps(doc))
        change(bad)
        (tmp_path / "bad.json").write_text(json.dumps(bad))
        with pytest.raises(InvalidConfig, match=words):
            load_population(tmp_path / "bad.json")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(InvalidConfig, match="not a readable JSON"):
        load_population(tmp_path / "bad.json")


def test_the_named_people_population_pushes_at_the_rim() -> None:
    people = population("people")
    drawn = [people.sample(np.random.default_rng(i)) for i in range(5)]
    assert all(p.effort == 1.0 and p.fine_effort == 1.0 for p in drawn)
    assert all(p.pause_rate > 0 for p in drawn)  # people let go to watch the robot
    assert population("default") == ParticipantDistribution()
    assert population("default").sample(np.random.default_rng(0)).effort < 1.0
    with pytest.raises(UnknownName, match="default, people"):
        population("robots")
    assert isinstance(drawn[0], OperatorParams)


def test_no_push_near_the_goal_means_no_take_over(tmp_path: Path) -> None:
    """People who stop pushing well short of their goal and let the robot finish (the logs
    of test_logs: pushes for the first half, the robot carrying the arm after) take over at 0,
    not at the middle of the flat likelihood below their nearest push."""
    from .test_logs import write_logs

    logs, _ = read_log_directory(write_logs(tmp_path / "logs"))
    mine = [log for log in logs if log.participant == "a"]
    fit = fit_operator("a", [log.to_episode() for log in mine], mine)
    assert fit.fitted["take_over_distance"] == 0.0
    assert "the robot finished every reach" in fit.notes["take_over_distance"]


def test_the_robots_inference_rate_is_recovered_from_its_logged_belief(tmp_path: Path) -> None:
    """Belief columns made by this package's core at a known share of the preset's evidence
    per push: the fit finds that share again."""
    from dataclasses import replace

    from robosuite_sa.fit.logs import FIT_RATE_HZ
    from robosuite_sa.fit.people_sim import fit_inference_scale, replay_belief

    from .test_logs import write_logs

    logs, _ = read_log_directory(write_logs(tmp_path / "logs"))
    made = []
    for log in logs:
        belief, _ = replay_belief(log, 0.2)
        held = np.repeat(belief, round(0.05 / log.period_s), axis=0)[: log.samples]
        assert len(log.step_indices(FIT_RATE_HZ)) == len(belief)
        made.append(replace(log, belief=held))
    assert fit_inference_scale(made) == pytest.approx(0.2, rel=0.15)
    assert fit_inference_scale(logs) != pytest.approx(0.2, rel=0.15)  # the logs' own belief


def test_push_aim_tells_over_then_down_from_straight_at_the_goal(tmp_path: Path) -> None:
    """test_logs' people push straight at the goal (with noise): aim near 1. The same logs with
    every push's height part removed (over the goal first, as the paper's people went): the
    horizontal aim stays, the 3-D aim and the height agreement fall."""
    from dataclasses import replace

    from robosuite_sa.fit.people import push_aim

    from .test_logs import write_logs

    logs, _ = read_log_directory(write_logs(tmp_path / "logs"))
    straight = push_aim(logs)
    assert straight["cos_3d"] > 0.95 and straight["z_agrees"] > 0.9
    assert straight["consistency"] > 0.95
    flat = []
    for log in logs:
        stick, velocity = log.stick.copy(), log.human_velocity.copy()
        stick[:, 2] = 0.0
        velocity[:, 2] = 0.0
        flat.append(replace(log, stick=stick, human_velocity=velocity))
    over = push_aim(flat)
    assert over["cos_xy"] == pytest.approx(straight["cos_xy"], abs=0.02)
    assert over["cos_3d"] < straight["cos_3d"] - 0.1 and over["z_agrees"] == 0.0


def test_a_row_a_population_cannot_give_is_not_compared() -> None:
    stick = np.zeros((40, 3))
    stick[5:35, 0] = 1.0
    eef = np.zeros((40, 3))
    eef[:, 0] = np.linspace(0, 1, 40)
    real = [_trace(stick, eef, np.zeros(40))]  # another goal leads throughout
    unseen = [_trace(stick, eef, np.ones(40))]  # one's own goal leads throughout
    rows = comparison_rows(real, {"a": real, "b": unseen})
    other = next(r for r in rows if r["metric"] == "p_let_go_other")
    assert math.isnan(other["b"]) and not other["compared"] and "closest" not in other


def test_the_beta_figure_numbers_its_axis_over_many_decades() -> None:
    """The paper's logs give β from 0.1 to 10000 with open intervals (drawn to a factor 100):
    eleven decades, over which matplotlib's 1-2-5 log ticks vanish. The axis still shows
    numbers, and the rows name the participants."""
    import matplotlib.pyplot as plt

    from robosuite_sa.fit.beta import BetaFit
    from robosuite_sa.fit.human_model import ModelFit
    from robosuite_sa.fit.report import beta_figure

    def fit(beta: float, low: float, high: float) -> BetaFit:
        return BetaFit("effort", beta, low, high, -5.0, 0.3, -10.0, 100, 30, 2)

    fits = [
        ModelFit("p06", "learning", {"effort": fit(10000.0, 7000.0, math.inf)}),
        ModelFit("p07", "learning", {"effort": fit(1500.0, 1260.0, 1750.0)}),
        ModelFit("p06", "communication", {"effort": fit(0.1, 0.0, 143.0)}),
        ModelFit("p07", "communication", {"effort": fit(1400.0, 1170.0, 1670.0)}),
    ]
    fig = beta_figure(fits)
    fig.canvas.draw()
    for ax in fig.axes:
        labels = [t.get_text() for t in ax.get_xticklabels() if t.get_text()]
        assert len(labels) >= 3, labels
    assert [t.get_text() for t in fig.axes[0].get_yticklabels()] == ["p06", "p07"]
    plt.close(fig)


def test_the_comparison_figure_draws_the_behaviours_it_names() -> None:
    """The bars are behaviour_rows' values (real, then each population, per condition) and the
    histogram is push_size_histogram's: a full push and a half push, side by side."""
    import matplotlib.pyplot as plt

    from robosuite_sa.fit.people import FIGURE_ROWS, comparison_figure, push_size_histogram

    stick = np.zeros((40, 3))
    stick[5:35, 0] = 1.0
    eef = np.zeros((40, 3))
    eef[:, 0] = np.linspace(0, 1, 40)
    half = stick.copy()
    half[5:35, 0] = 0.5
    real, sim = [_trace(stick, eef, np.ones(40))], [_trace(half, eef, np.ones(40))]
    fig = comparison_figure(real, {"fitted": sim})
    left, right = fig.axes
    heights = [b.get_height() for b in right.patches]
    expected = []
    for _, metric in FIGURE_ROWS:  # the trace is "without_interface": only those bars
        for traces in (real, sim):
            value = behaviour_rows(traces).get((metric, "without_interface"), math.nan)
            if math.isfinite(value):
                expected.append(value)
    assert heights == pytest.approx(expected)
    assert 1.0 in heights and 0.0 in heights  # the real push at the rim, the simulated not
    (line_real, line_sim) = left.get_lines()
    np.testing.assert_allclose(line_real.get_ydata(), push_size_histogram(real)[1])
    edges = push_size_histogram(sim)[0]
    assert line_real.get_ydata()[-1] == 1.0  # every real push in the last bin, the rim
    assert (
        edges[np.argmax(line_sim.get_ydata())] <= 0.5 < edges[np.argmax(line_sim.get_ydata()) + 1]
    )
    plt.close(fig)
