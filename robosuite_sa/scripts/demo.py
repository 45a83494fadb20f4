"""robosuite-sa-demo: one assisted episode, headless, recorded with the belief overlay.

The project's main job: it needs no gamepad and no display. A simulated operator
(:class:`~robosuite_sa.operators.SimulatedOperator`, the median participant, its noise seeded by
``--seed``) runs a task (default Seasoning, mode aligned) under shared autonomy; the demo
writes an mp4 of the offscreen camera with the HUD, a PNG of the last frame, and prints the
episode's metrics.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robosuite_sa import AssistConfig, SharedAutonomyWrapper, loop
from robosuite_sa.errors import EXIT_NO_SPACE, DiskFull
from robosuite_sa.render import VideoRecorder, save_png
from robosuite_sa.scripts._common import (
    TASKS,
    SessionConfig,
    add_session_arguments,
    check_output_dir,
    configure_logging,
    make_session_env,
    path_argument,
    session_from_args,
    skip_final_collection,
)
from robosuite_sa.sources import SimSource, make_sim_operator
from robosuite_sa.study.metrics import count_inputs

__all__ = ["TASKS", "DemoConfig", "DemoResult", "main", "parse_args", "run_demo"]

logger = logging.getLogger(__name__)


@dataclass(frozen=True, kw_only=True)
class DemoConfig(SessionConfig):
    """What the demo runs: the shared options plus where to write and for how long."""

    out: Path = Path("out/demo")
    horizon: int | None = None
    """Control steps at most; None: the env's default horizon."""


@dataclass(frozen=True)
class DemoResult:
    """What one demo episode did and where it wrote its files."""

    success: bool
    steps: int
    task_time_s: float
    operator_inputs: int
    video: Path
    last_frame: Path
    wall_time_s: float


def parse_args(argv: Sequence[str] | None = None) -> DemoConfig:
    """Parse and check the command line; unknown names exit with the allowed values."""
    parser = argparse.ArgumentParser(prog="robosuite-sa-demo", description=__doc__.split("\n")[0])
    add_session_arguments(parser, size=256)
    parser.add_argument(
        "--out", type=path_argument, default=Path("out/demo"), help="output directory"
    )
    parser.add_argument("--horizon", type=int, default=None, help="control steps at most")
    args = parser.parse_args(argv)
    if args.horizon is not None and args.horizon < 1:
        parser.error(f"--horizon must be at least 1, got {args.horizon}")
    session = session_from_args(parser, args)
    check_output_dir(parser, args.out)  # before the env is built, not after the episode
    return DemoConfig(**session, out=args.out, horizon=args.horizon)


def run_demo(cfg: DemoConfig) -> DemoResult:
    """Run one episode as ``cfg`` says and write its video and last frame."""
    started = time.perf_counter()
    env = make_session_env(cfg, **({} if cfg.horizon is None else {"horizon": cfg.horizon}))
    assist = AssistConfig.preset(cfg.preset, cfg.mode)
    wrapper = SharedAutonomyWrapper(env, assist)
    wrapper.reset()
    source = SimSource(make_sim_operator(env, seed=cfg.seed, assisted=assist.assists))
    cfg.out.mkdir(parents=True, exist_ok=True)
    stem = f"{cfg.task.lower()}_{cfg.mode}"
    video_path = cfg.out / f"{stem}.mp4"
    human: list[np.ndarray] = []
    with VideoRecorder(video_path, fps=env.control_freq) as video:
        frames = [wrapper.render_frame(cfg.camera, cfg.size, cfg.size)]
        video.add_frame(frames[0])

        def record(step: loop.StepRecord) -> None:
            human.append(step.action[:6].copy())
            frames[0] = wrapper.render_frame(cfg.camera, cfg.size, cfg.size)
            video.add_frame(frames[0])

        # reset above, for the first frame: the loop only starts the operator
        result = loop.run(wrapper, source, horizon=env.horizon, reset=False, on_step=record)
    png_path = save_png(cfg.out / f"{stem}.png", frames[0])
    env.close()
    return DemoResult(
        success=result.success,
        steps=result.steps,
        task_time_s=result.steps / env.control_freq,
        operator_inputs=count_inputs(np.array(human), control_freq=env.control_freq),
        video=video_path,
        last_frame=png_path,
        wall_time_s=time.perf_counter() - started,
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point: ``robosuite-sa-demo --help``.

    Exit status: 0 done, 2 a bad option, 74 no space left for the video or the PNG (the
    partial file is removed).
    """
    configure_logging(logging.WARNING)
    skip_final_collection()
    cfg = parse_args(argv)
    print(f"robosuite-sa demo: {cfg.task} on {cfg.robot}, mode {cfg.mode}, preset {cfg.preset}")
    try:
        result = run_demo(cfg)
    except DiskFull as exc:
        print(f"robosuite-sa-demo: error: {exc}", file=sys.stderr)
        return EXIT_NO_SPACE
    print(f"success:          {result.success}")
    print(f"task time:        {result.task_time_s:.2f} s ({result.steps} control steps)")
    print(f"operator inputs:  {result.operator_inputs} (stick samples every 0.02 s)")
    print(f"video:            {result.video}")
    print(f"last frame:       {result.last_frame}")
    print(f"wall time:        {result.wall_time_s:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
