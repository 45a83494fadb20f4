"""What collecting demonstrations costs: per-step overhead and making an episode durable.

Run: ``python benchmarks/bench_collect.py`` (prints figures; no assertions).
Options: ``--task``, ``--steps`` (steps per episode), ``--reps``, ``--episodes``.

1. Per-step overhead, in one run: the same recorded operator actions are stepped through
   ``SharedAutonomyWrapper(env)`` (plain) and through the collection stack
   ``SharedAutonomyWrapper(RecordingWrapper(env))`` plus the stream buffer (collect),
   alternating episode by episode so that load on the machine hits both alike, and each
   episode from the same placements (the env's rng reseeded), so that both simulate the same
   contacts. The ratio of the median per-step times is the overhead. Resets are timed apart
   (the recording reset reloads the model from its XML, as robosuite's DataCollectionWrapper
   does).
2. Durability: the time to write one finished episode to its own file with fsync and rename
   (what happens between two episodes), and to assemble ``demo.hdf5`` from N episode files
   (gather checks every episode file as playback does, then copies it).
3. Fletcher-32: the same episode written with the checksum filter on every dataset (what the
   collector does) and without it, alternating file by file, and each file read back and
   checked (``check_episode_file``, which reads every dataset): the cost per episode of the
   checksums, as a ratio measured in the same run.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import statistics
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("PYNPUT_BACKEND", "dummy")

import h5py
import numpy as np

from robosuite_sa import AssistConfig, SharedAutonomyWrapper, loop
from robosuite_sa.collection import (
    CollectionSettings,
    EpisodeBuffer,
    RecordingWrapper,
    build_env,
    gather,
    make_sim_operator,
)
from robosuite_sa.collection.episode_file import episode_path, write_episode
from robosuite_sa.collection.gather import check_episode_file
from robosuite_sa.sources import ReplaySource, SimSource

SEED = 7  # every episode of both stacks starts from the same placements


def operator_actions(env: object, steps: int) -> list[np.ndarray]:
    """The sim operator's actions for one episode, recorded once, to replay in both stacks."""
    wrapper = SharedAutonomyWrapper(env, AssistConfig.paper("aligned"))
    actions: list[np.ndarray] = []
    loop.run(
        wrapper,
        SimSource(make_sim_operator(env)),
        horizon=steps,
        seed=SEED,
        success_hold=None,  # the full length, also after success
        on_step=lambda step: actions.append(step.action),
    )
    return actions


def _reset(wrapper: SharedAutonomyWrapper, env: object) -> float:
    """Reseed and reset; the seconds the reset took."""
    env.reseed(SEED)  # type: ignore[attr-defined]
    started = time.perf_counter()
    wrapper.reset()
    return time.perf_counter() - started


def run_plain(
    wrapper: SharedAutonomyWrapper, env: object, actions: list[np.ndarray]
) -> tuple[float, float]:
    """The actions replayed through the one episode loop, nothing recorded: (reset s, step s)."""
    reset_s = _reset(wrapper, env)
    started = time.perf_counter()
    loop.run(wrapper, ReplaySource(actions), horizon=None, reset=False, success_hold=None)
    return reset_s, (time.perf_counter() - started) / len(actions)


def run_collect(
    wrapper: SharedAutonomyWrapper, env: object, actions: list[np.ndarray]
) -> tuple[float, float, EpisodeBuffer]:
    """The same through the recording stack, each step into the episode's buffer."""
    reset_s = _reset(wrapper, env)
    buffer = EpisodeBuffer()

    def record(step: loop.StepRecord) -> None:
        buffer.record(step.action, step.phase, step.intended_goal, step.reward, step.info)

    started = time.perf_counter()
    loop.run(
        wrapper, ReplaySource(actions), horizon=None, reset=False, success_hold=None, on_step=record
    )
    return reset_s, (time.perf_counter() - started) / len(actions), buffer


def recording_work_s(env: object, buffer: EpisodeBuffer, reps: int = 5) -> float:
    """Seconds per step of what recording adds, in isolation: robosuite's wrapper's state
    copy, action copy and success check, and the stream buffer's record of the step."""
    sim = env.sim  # type: ignore[attr-defined]
    infos = [
        {
            "assist": {
                "goal_names": names,
                "belief": dict(zip(names, belief, strict=True)),
                "robot_action": robot,
                "executed_action": executed,
                "alpha": alpha,
            }
        }
        for (names, belief), robot, executed, alpha in zip(
            buffer.beliefs, buffer.robot_actions, buffer.executed, buffer.alpha, strict=True
        )
    ]
    best = float("inf")
    for _ in range(reps):
        sink = EpisodeBuffer()
        started = time.perf_counter()
        for info, action in zip(infos, buffer.human_actions, strict=True):
            sim.get_state().flatten()
            np.array(action)
            env._check_success()  # type: ignore[attr-defined]
            sink.record(action, "phase", "goal", 0.0, info)
        best = min(best, (time.perf_counter() - started) / len(infos))
    return best


@contextlib.contextmanager
def no_checksums() -> object:
    """Write datasets without the Fletcher-32 filter, for the comparison (the collector's
    own writes always have it)."""
    real = h5py.Group.create_dataset

    def plain(self: h5py.Group, name: str, *args: object, **kwargs: object) -> object:
        kwargs["fletcher32"] = False
        return real(self, name, *args, **kwargs)

    h5py.Group.create_dataset = plain  # type: ignore[method-assign]
    try:
        yield
    finally:
        h5py.Group.create_dataset = real  # type: ignore[method-assign]


def checksum_cost(
    directory: Path, finished: object, session: dict[str, str], n: int
) -> dict[str, list[float]]:
    """Seconds to write and to read back and check one episode, with and without Fletcher-32,
    alternating (``n`` files each)."""
    directory.mkdir(parents=True)
    times: dict[str, list[float]] = {k: [] for k in ("write", "write0", "read", "read0")}
    sizes: dict[str, int] = {}
    for index in range(1, 2 * n + 1):
        checked = index % 2 == 1
        path = episode_path(directory, index)
        context = contextlib.nullcontext() if checked else no_checksums()
        started = time.perf_counter()
        with context:
            write_episode(path, finished, session)  # type: ignore[arg-type]
        times["write" if checked else "write0"].append(time.perf_counter() - started)
        started = time.perf_counter()
        check_episode_file(path)
        times["read" if checked else "read0"].append(time.perf_counter() - started)
        sizes["checked" if checked else "plain"] = path.stat().st_size
    with h5py.File(episode_path(directory, 1), "r") as f:
        assert all(f["episode"][k].fletcher32 for k in f["episode"])
    with h5py.File(episode_path(directory, 2), "r") as f:
        assert not any(f["episode"][k].fletcher32 for k in f["episode"])
    times["size"] = [float(sizes["checked"]), float(sizes["plain"])]
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--task", default="Seasoning")
    parser.add_argument("--steps", type=int, default=200, help="steps per episode")
    parser.add_argument("--reps", type=int, default=10, help="episodes per stack")
    parser.add_argument("--episodes", type=int, default=20, help="episode files to gather")
    args = parser.parse_args()
    print(f"CPUs: {os.cpu_count()}, load average: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")

    settings = CollectionSettings(task=args.task, device="sim")
    env, env_info = build_env(settings)
    actions = operator_actions(env, args.steps)
    config = AssistConfig.paper("aligned")
    plain = SharedAutonomyWrapper(env, config)
    with tempfile.TemporaryDirectory() as tmp:
        recorder = RecordingWrapper(env, tmp)
        collect = SharedAutonomyWrapper(recorder, config)
        plain_step, collect_step, plain_reset, collect_reset = [], [], [], []
        buffer = None
        run_plain(plain, env, actions[:10])  # warm up both paths
        run_collect(collect, env, actions[:10])
        for _ in range(args.reps):
            r, s = run_plain(plain, env, actions)
            plain_reset.append(r)
            plain_step.append(s)
            r, s, buffer = run_collect(collect, env, actions)
            collect_reset.append(r)
            collect_step.append(s)
        assert buffer is not None
        work_s = recording_work_s(env, buffer)
        finished = buffer.finish(
            states=recorder.recorded_states(),
            actions=recorder.recorded_actions(),
            model_file=recorder.model_xml,
            ep_meta=recorder.ep_meta,
            mode=config.mode,
            assist_config=config.to_dict(),
            success=True,
            operator="sim",
            seed=0,
        )
        session = {"env": args.task, "env_info": env_info, "repository_version": "bench"}
        directory = Path(tmp) / "demos"
        episodes = directory / "episodes"
        episodes.mkdir(parents=True)
        write_s = []
        for index in range(1, args.episodes + 1):
            started = time.perf_counter()
            path = write_episode(episode_path(episodes, index), finished, session)
            write_s.append(time.perf_counter() - started)
        size_kb = path.stat().st_size / 1024
        started = time.perf_counter()
        gather(directory, "all")
        gather_s = time.perf_counter() - started
        demo_mb = (directory / "demo.hdf5").stat().st_size / 2**20
        fletcher = checksum_cost(Path(tmp) / "fletcher", finished, session, args.episodes)
    env.close()

    p, c = statistics.median(plain_step), statistics.median(collect_step)
    p_min, c_min = min(plain_step), min(collect_step)
    print(f"\n{args.task}, {args.steps} steps per episode, {args.reps} episodes per stack")
    print(f"plain wrapped step:      {p * 1e3:7.3f} ms median, {p_min * 1e3:.3f} ms best episode")
    print(f"collection step:         {c * 1e3:7.3f} ms median, {c_min * 1e3:.3f} ms best episode")
    print(
        f"per-step overhead ratio: {c / p:7.3f} median, {c_min / p_min:.3f} best"
        "  (collect / plain, same run)"
    )
    print(
        f"recording work alone:    {work_s * 1e6:7.1f} us per step "
        f"({100 * work_s / p_min:.2f} % of the best plain step)"
    )
    print(
        f"reset plain / recording: {statistics.median(plain_reset) * 1e3:7.1f} ms / "
        f"{statistics.median(collect_reset) * 1e3:.1f} ms (XML reload)"
    )
    w = np.array(write_s) * 1e3
    print(f"\nepisode durable (write + fsync + rename), {args.steps} steps, {size_kb:.0f} kB:")
    print(
        f"  median {np.median(w):.1f} ms, p90 {np.percentile(w, 90):.1f} ms, max {w.max():.1f} ms"
        f" over {len(w)} episodes"
    )
    print(
        f"gather of {args.episodes} episodes into demo.hdf5 ({demo_mb:.1f} MB): "
        f"{gather_s * 1e3:.0f} ms"
    )
    med = {k: statistics.median(v) * 1e3 for k, v in fletcher.items() if k != "size"}
    checked_kb, plain_kb = (x / 1024 for x in fletcher["size"])
    print(f"\nFletcher-32 on every dataset, {args.episodes} episode files each, alternating:")
    print(
        f"  write (+ fsync):  {med['write']:.2f} ms with, {med['write0']:.2f} ms without "
        f"(ratio {med['write'] / med['write0']:.3f}, +{med['write'] - med['write0']:.2f} ms "
        "per episode)"
    )
    print(
        f"  read and check:   {med['read']:.2f} ms with, {med['read0']:.2f} ms without "
        f"(ratio {med['read'] / med['read0']:.3f}, +{med['read'] - med['read0']:.2f} ms "
        "per episode)"
    )
    print(f"  file size:        {checked_kb:.0f} kB with, {plain_kb:.0f} kB without")


if __name__ == "__main__":
    main()
