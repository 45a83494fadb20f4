"""Study throughput: simulated episodes per minute, process pool and Ray, 1 and 2 workers, and
the full Study 2's wall time.

Run: ``python benchmarks/bench_study.py [--participants 4] [--horizon 300] [--no-ray] [--no-full]``
(prints a table; no assertions). Every small run is the same study (Utensil, the four default
modes) measured in this one process, so the ratios are meaningful even on a shared machine; the
parallel efficiency of an executor is ``(rate with 2 workers) / (2 x rate with 1 worker)``. Each
run includes starting its workers (a forked pool worker inherits the imports; a Ray actor imports
robosuite itself, a few seconds once per actor), so a short study understates Ray's steady rate.
Then, unless ``--no-full``, the full default Study 2 (12 participants x 3 tasks x 4 modes, teleop
included, horizon 1000) with 2 workers: the target is at most 5 minutes on an idle 2-core
machine. Episodes end at success or the horizon, so the rate depends on the operator and the
assistance as much as on the simulator.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("PYNPUT_BACKEND", "dummy")

from robosuite_sa.study.executor import Executor, LocalExecutor
from robosuite_sa.study.runner import run_study, study_preset


def _spec(args: argparse.Namespace):
    return study_preset(
        "study2", participants=args.participants, tasks=[args.task], horizon=args.horizon
    )


def measure(args: argparse.Namespace, executor: Executor, label: str) -> float:
    """Run the study on ``executor``; print and return its episodes per minute."""
    started = time.perf_counter()
    result = run_study(_spec(args), progress=False, executor=executor)
    wall = time.perf_counter() - started
    steps = sum(r["steps"] for r in result.rows)
    rate = len(result.rows) / wall * 60.0
    print(
        f"{label:<18} {len(result.rows)} episodes, {steps} control steps in {wall:6.1f} s -> "
        f"{rate:6.1f} episodes/min, {steps / wall:5.0f} steps/s, load {os.getloadavg()[0]:.2f}"
    )
    return rate


def bench_executors(args: argparse.Namespace) -> dict[tuple[str, int], float]:
    """Episodes/min of the process pool and of Ray with 1 and 2 workers, and the efficiencies."""
    rates: dict[tuple[str, int], float] = {}
    for workers in (1, 2):
        rates[("process", workers)] = measure(
            args, LocalExecutor(workers, force=True), f"process x{workers}"
        )
    if not args.no_ray:
        from robosuite_sa.study.executor import RayExecutor

        started = time.perf_counter()
        ray_executor = RayExecutor(2, force=True)  # one local Ray instance with 2 CPUs
        print(f"ray.init (local, 2 CPUs): {time.perf_counter() - started:.1f} s")
        try:
            for workers in (1, 2):
                ray_executor.workers = workers
                rates[("ray", workers)] = measure(args, ray_executor, f"ray x{workers}")
        finally:
            ray_executor.close()
    for name in ("process", "ray"):
        if (name, 2) in rates:
            efficiency = rates[(name, 2)] / (2.0 * rates[(name, 1)])
            print(f"parallel efficiency, {name} (2 workers): {efficiency:.2f}")
    if ("ray", 2) in rates:
        print(f"ray / process at 2 workers: {rates[('ray', 2)] / rates[('process', 2)]:.2f}")
    return rates


def bench_journal(n: int = 200) -> float:
    """Seconds the driver spends making one 1000-step episode durable (JSON line + fsync)."""
    import tempfile

    import numpy as np

    from robosuite_sa.operators.participant_model import OperatorParams
    from robosuite_sa.study.journal import StudyJournal
    from robosuite_sa.study.participant_episode import EpisodeSpec, EpisodeTrace

    spec = EpisodeSpec(
        participant=0,
        task="Utensil",
        condition="Utensil",
        mode="aligned",
        env_seed=1,
        operator_seed=2,
        params=OperatorParams(),
    )
    row = {f"metric_{i}": 0.123456789 * i for i in range(20)}
    trace = EpisodeTrace(human=[np.full(6, 0.5) for _ in range(1000)])
    with tempfile.TemporaryDirectory() as directory:
        journal = StudyJournal(directory, {"bench": True}, resume=False)
        started = time.perf_counter()
        for i in range(n):
            journal.append(f"episode {i}", spec, row, trace)
        each = (time.perf_counter() - started) / n
        size = journal.path.stat().st_size / n
        journal.close()
    print(
        f"journal: {each * 1e3:.2f} ms and {size / 1024:.1f} KiB per 1000-step episode "
        f"(a driver ceiling of {1 / each:.0f} episodes/s), load {os.getloadavg()[0]:.2f}"
    )
    return each


def bench_full_study2() -> float:
    """Wall time (s) of the full default Study 2 on the process pool with 2 workers."""
    spec = study_preset("study2")
    print(f"load average before the full Study 2: {os.getloadavg()}")
    started = time.perf_counter()
    result = run_study(spec, workers=2, progress=False)
    wall = time.perf_counter() - started
    steps = sum(r["steps"] for r in result.rows)
    print(
        f"full Study 2 ({spec.participants} participants x {len(spec.conditions)} tasks x "
        f"{len(spec.modes)} modes = {len(result.rows)} episodes, {steps} steps), 2 workers: "
        f"{wall / 60:.2f} min (target <= 5 min idle)"
    )
    return wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--participants", type=int, default=4)
    parser.add_argument("--horizon", type=int, default=300)
    parser.add_argument("--task", default="Utensil")
    parser.add_argument("--no-ray", action="store_true", help="only the process pool")
    parser.add_argument("--no-full", action="store_true", help="skip the full Study 2 run")
    args = parser.parse_args()
    print(f"CPUs: {os.cpu_count()}, load average: {os.getloadavg()}")
    bench_executors(args)
    bench_journal()
    if not args.no_full:
        bench_full_study2()
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
