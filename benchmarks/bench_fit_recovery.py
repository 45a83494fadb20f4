"""Recover what we put in: the fitting of robosuite-sa-fit against known truth (issue 20).

Run: ``python benchmarks/bench_fit_recovery.py [--recorded OUT/recorded] [--rerun-tasks Utensil]``
(prints figures; no assertions). The last lines are one JSON object per parameter:
``{"parameter", "median_error", "worst_error", "unit", "target", "met", "n", "of"}`` (``n``
fits of what ``of`` says: participants, or participant x mode fits for beta).

1. **beta, Boltzmann data.** ``--boltzmann N`` participants per human model (default 8), each
   with a known ``beta`` (log-uniform in 60-400 1/m) and release measure ``V``, act exactly by
   ``exp(-beta Q)`` with a release atom (:func:`robosuite_sa.fit.simulate.simulate_boltzmann`:
   the assistance core runs every step, so the belief the ``belief`` model weighs effort by
   evolves under the operator's own inputs) in every mode; ``beta`` is fitted per participant
   and mode under the generating model (target: within 20 %).
2. **Model comparison.** For the same participants, the held-out log-likelihood (each episode
   left out in turn, :func:`robosuite_sa.fit.beta.held_out`) of ``b(theta)|u|`` minus ``|u|``
   over all the participant's episodes: the model comparison picks the generating model when
   the sign agrees. Printed per generating model: how many of N it picked.
3. **Operator parameters.** ``--recorded DIR`` (a study run with ``robosuite-sa-study
   --record``): the simulated operator's parameters fitted per participant
   (:func:`robosuite_sa.fit.operator.fit_operators`) against the parameters in the files.
   Targets: release threshold within 0.05, reaction delay within one control step; the other
   parameters are printed with no target.
4. **Fitted participants run again** (``--rerun-tasks``, with ``--recorded``): the fitted
   participants are written as ``participants.json`` and the same study (same seed) is run
   again on those tasks with ``--participants-from``; per episode the total inputs of the
   fitted participant against the original's on the same seeds, and against the spread of the
   other participants' episodes of the same condition and mode.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import numpy as np

from robosuite_sa.assist import AssistConfig
from robosuite_sa.assist.config import MODES
from robosuite_sa.fit.beta import fit_beta, held_out
from robosuite_sa.fit.likelihood import ball_volume
from robosuite_sa.fit.simulate import BoltzmannParticipant, simulate_boltzmann

#: Targets of the issue: parameter -> (unit, bound).
TARGETS = {
    "beta_effort": ("relative", 0.2),
    "beta_belief": ("relative", 0.2),
    "release_threshold": ("absolute", 0.05),
    "reaction_delay_s": ("control steps", 1.0),
}


def _summary(name: str, errors: list[float], unit: str, of: str = "participants") -> dict:
    target = TARGETS.get(name, (unit, None))[1]
    errs = np.abs(np.asarray(errors, dtype=float))
    worst = float(errs.max()) if errs.size else math.nan
    return {
        "parameter": name,
        "median_error": float(np.median(errs)) if errs.size else math.nan,
        "worst_error": worst,
        "unit": unit,
        "target": target,
        "met": None if target is None else bool(worst <= target),
        "n": int(errs.size),
        "of": of,
    }


def boltzmann_recovery(n: int, episodes: int, horizon: int, seed: int) -> tuple[list, dict]:
    """Parts 1 and 2: beta errors per human model, and the model comparison's picks."""
    rng = np.random.default_rng(seed)
    k = AssistConfig.paper("teleop").k
    rows, picks = [], {}
    for truth_model in ("effort", "belief"):
        errors, picked = [], 0
        for p in range(n):
            truth = BoltzmannParticipant(
                beta=float(math.exp(rng.uniform(math.log(60.0), math.log(400.0)))),
                log_volume=math.log(ball_volume(k)) + float(rng.uniform(-2.0, 0.0)),
                human_model=truth_model,
            )
            total_diff, total_steps = 0.0, 0
            per_mode = []
            for mode in MODES:
                table = simulate_boltzmann(rng, truth, mode, episodes=episodes, horizon=horizon)
                fit = fit_beta(table, truth_model, interval=False)
                errors.append(fit.beta / truth.beta - 1.0)
                per_mode.append(f"{mode} {fit.beta:.0f}")
                for h in held_out(table):
                    total_diff += h.difference * h.steps
                    total_steps += h.steps
            d = total_diff / max(total_steps, 1)
            chosen = "belief" if d > 0 else "effort"
            picked += chosen == truth_model
            print(
                f"  {truth_model} p{p}: beta {truth.beta:.0f}; fitted {', '.join(per_mode)}; "
                f"held-out belief-effort {d:+.4f} nats/step -> {chosen}",
                flush=True,
            )
        rows.append(_summary(f"beta_{truth_model}", errors, "relative", "participant x mode fits"))
        picks[truth_model] = (picked, n)
    return rows, picks


def operator_recovery(recorded: Path) -> tuple[list, list]:
    """Part 3: every fitted operator parameter against the truth in the files."""
    from robosuite_sa.fit.data import read_episodes
    from robosuite_sa.fit.operator import fit_operators

    data = read_episodes([recorded], progress=True)
    fits = fit_operators(data.episodes)
    truth = {}
    freq = data.episodes[0].control_freq
    for e in data.episodes:
        if e.operator_params is not None:
            truth.setdefault(e.participant, e.operator_params)
    errors: dict[str, list[float]] = {}
    for f in fits:
        t = truth[f.participant]
        line = []
        for name, value in sorted(f.fitted.items()):
            if name == "deadzone_compensation":
                continue  # pinned, not fitted
            if name == "reaction_delay_s":
                err = round(value * freq) - round(t[name] * freq)
            else:
                err = value - t[name]
            errors.setdefault(name, []).append(err)
            line.append(f"{name} {value:.3g} ({t[name]:.3g})")
        print(f"  {f.participant}: " + "; ".join(line), flush=True)
    rows = []
    for name, errs in sorted(errors.items()):
        unit = "control steps" if name == "reaction_delay_s" else "absolute"
        rows.append(_summary(name, errs, unit))
    return rows, fits


def rerun(recorded: Path, fits: list, tasks: list[str], workers: int) -> None:
    """Part 4: the fitted participants run again on the same seeds."""
    from robosuite_sa.fit.participants import write_participants

    study_dir = recorded.parent
    run = json.loads((study_dir / "run.json").read_text())
    original = {}
    for line in (study_dir / "episodes.jsonl").read_text().splitlines():
        row = json.loads(line).get("row")
        if row:
            original[(f"p{row['participant']:03d}", row["condition"], row["mode"])] = row
    order = sorted(fits, key=lambda f: f.participant)
    with tempfile.TemporaryDirectory() as tmp:
        file = write_participants(
            Path(tmp) / "participants.json", [f.participant_entry() for f in order]
        )
        out = Path(tmp) / "rerun"
        cmd = [
            sys.executable,
            "-m",
            "robosuite_sa.scripts.study",
            run["study"],
            "--participants-from",
            str(file),
            "--seed",
            str(run["seed"]),
            "--horizon",
            str(run["horizon"]),
            "--tasks",
            *tasks,
            "--out",
            str(out),
            "--workers",
            str(workers),
            "--no-progress",
            *(["--modes", *run["modes"]] if run.get("modes") else []),
        ]
        print("  " + " ".join(cmd[2:]), flush=True)
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        rows = [json.loads(x).get("row") for x in (out / "episodes.jsonl").read_text().splitlines()]
    closer, within, n = 0, 0, 0
    for row in rows:
        if not row:
            continue
        who = f"p{row['participant']:03d}"
        if (who, row["condition"], row["mode"]) not in original:
            continue  # the original study did not run this episode
        mine = original[(who, row["condition"], row["mode"])]["total_inputs"]
        others = [
            r["total_inputs"]
            for (p, c, m), r in original.items()
            if c == row["condition"] and m == row["mode"] and p != who
        ]
        new = row["total_inputs"]
        spread = (min([*others, mine]), max([*others, mine]))
        typical = float(np.median([abs(o - mine) for o in others])) if others else math.nan
        n += 1
        within += spread[0] <= new <= spread[1]
        closer += abs(new - mine) < typical
        print(
            f"  {who} {row['condition']:>10} {row['mode']:>13}: inputs {new} fitted, {mine} "
            f"original (others {spread[0]}-{spread[1]}, median |other - original| {typical:.0f})"
        )
    print(
        f"  within the participants' spread: {within}/{n}; closer to the original than the "
        f"median other participant: {closer}/{n}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--boltzmann", type=int, default=8, help="participants per human model (0: none)"
    )
    parser.add_argument("--episodes", type=int, default=10, help="Boltzmann episodes per mode")
    parser.add_argument("--horizon", type=int, default=150, help="Boltzmann steps per episode")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--recorded", type=Path, help="a study's OUT/recorded (--record)")
    parser.add_argument("--rerun-tasks", nargs="+", help="part 4 on these tasks")
    parser.add_argument("--workers", type=int, default=1, help="workers of part 4's study")
    args = parser.parse_args()
    started = time.perf_counter()
    print(
        f"1-2. Boltzmann operators: {args.boltzmann} per human model, {args.episodes} "
        f"episodes of at most {args.horizon} steps per mode",
        flush=True,
    )
    rows: list = []
    if args.boltzmann > 0:  # 0: parts 3 and 4 only
        rows, picks = boltzmann_recovery(args.boltzmann, args.episodes, args.horizon, args.seed)
        for model, (picked, n) in picks.items():
            print(f"  data from {model}: the held-out comparison picked {model} for {picked}/{n}")
    if args.recorded is not None:
        print(f"3. Simulated operators recorded in {args.recorded}", flush=True)
        more, fits = operator_recovery(args.recorded)
        rows += more
        if args.rerun_tasks:
            print("4. Fitted participants run again (same seeds)", flush=True)
            rerun(args.recorded, fits, args.rerun_tasks, args.workers)
    print(f"\n{'parameter':>22} {'median':>9} {'worst':>9} {'unit':>14} {'target':>7}  met  n")
    for r in rows:
        target = "-" if r["target"] is None else f"{r['target']:g}"
        met = "-" if r["met"] is None else ("yes" if r["met"] else "NO")
        print(
            f"{r['parameter']:>22} {r['median_error']:9.4g} {r['worst_error']:9.4g} "
            f"{r['unit']:>14} {target:>7}  {met:>3}  {r['n']} {r['of']}"
        )
    print(f"wall time {time.perf_counter() - started:.0f} s; load {os.getloadavg()[0]:.2f}")
    for r in rows:
        print(json.dumps(r))


if __name__ == "__main__":
    main()
