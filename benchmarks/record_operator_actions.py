"""Record the simulated operator's actions on seeded episodes, to compare two checkouts bit for bit.

Run it with ``PYTHONPATH`` set to each checkout and compare the printed digests (or the
``--out`` files): a refactoring that leaves the operator's behaviour unchanged prints the same
digest for every episode, and the same digest of sampled participants.

    PYTHONPATH=/path/to/checkout python benchmarks/record_operator_actions.py --out a.npz
"""

from __future__ import annotations

import argparse
import hashlib
import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYNPUT_BACKEND", "dummy")

import numpy as np

# (task, env options, mode, env seed, operator seed, steps)
EPISODES = (
    ("ReachCube", (("layout", 0),), "teleop", 3, 11, 120),
    ("ReachCube", (("layout", 1),), "aligned", 4, 12, 120),
    ("Seasoning", (), "communication", 5, 13, 150),
    ("Seasoning", (), "learning", 6, 14, 150),
)


def run(
    task: str, options: tuple, mode: str, env_seed: int, op_seed: int, steps: int
) -> np.ndarray:
    """The operator's actions over ``steps`` control steps of one seeded episode (it goes on
    after success: the comparison wants the same number of steps on both checkouts)."""
    try:  # the one episode loop, robosuite_sa/loop.py (robosuite_sa/episode.py before issue 24)
        from robosuite_sa import loop as episode
    except ImportError:
        from robosuite_sa import episode  # type: ignore[no-redef]
    from robosuite_sa.assist import AssistConfig
    from robosuite_sa.operators import ParticipantDistribution, SimulatedOperator
    from robosuite_sa.sources import SimSource

    try:
        from robosuite_sa.study.participant_episode import make_env
    except ImportError:
        from robosuite_sa.study.episode import make_env  # type: ignore[no-redef]
    from robosuite_sa.wrappers import SharedAutonomyWrapper

    env = make_env(task, options, steps)
    config = AssistConfig.preset("paper", mode)
    wrapper = SharedAutonomyWrapper(env, config)
    params = ParticipantDistribution().sample(np.random.default_rng(op_seed))
    operator = SimulatedOperator(
        env, params, np.random.default_rng(op_seed), assisted=config.assists
    )
    actions: list[np.ndarray] = []
    episode.run(
        wrapper,
        SimSource(operator),
        horizon=steps,
        seed=env_seed,
        success_hold=None,
        on_step=lambda step: actions.append(np.array(step.action, dtype=np.float64)),
    )
    return np.array(actions)


def main() -> None:
    """Print one digest per episode and one of 50 sampled participants."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="write the actions to this .npz")
    args = parser.parse_args()
    import robosuite_sa
    from robosuite_sa.operators import ParticipantDistribution

    print(f"package: {Path(robosuite_sa.__file__).parent}")
    recorded: dict[str, np.ndarray] = {}
    for task, options, mode, env_seed, op_seed, steps in EPISODES:
        actions = run(task, options, mode, env_seed, op_seed, steps)
        key = f"{task}-{mode}-{env_seed}"
        recorded[key] = actions
        digest = hashlib.sha256(actions.tobytes()).hexdigest()[:16]
        moving = int(np.count_nonzero(np.any(actions[:, :6] != 0.0, axis=1)))
        print(f"{key:28s} steps={len(actions)} moving={moving} sha256={digest}")
    rng = np.random.default_rng(2024)
    people = [ParticipantDistribution().sample(rng).to_dict() for _ in range(50)]
    blob = np.array([[p[k] for k in sorted(p)] for p in people])
    print(f"{'50 participants':28s} sha256={hashlib.sha256(blob.tobytes()).hexdigest()[:16]}")
    if args.out is not None:
        np.savez(args.out, participants=blob, **recorded)


if __name__ == "__main__":
    main()
