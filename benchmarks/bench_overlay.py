"""How long the belief HUD takes to draw, and what an mp4 frame costs to write.

Run: ``python benchmarks/bench_overlay.py`` (prints a table; no assertions).
Options: ``--samples DIR`` also writes HUD samples at 256 and 1024 to look at;
``--quick`` runs fewer repetitions.
Target (issue #5): at most 1 ms per draw at 512x512 with five goals.

Every draw sees a new belief and alpha (drawn from a seeded Dirichlet), as in an episode.
Timings are per call of ``draw_into`` on the same frame (the HUD drawn over the previous
one costs the same as over a fresh frame); ``draw`` adds one frame copy.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from robosuite_sa.render import BeliefOverlay, HudState, VideoRecorder, save_png

GOALS = ("salt", "pepper", "plate", "mug", "soda can")
TARGET_MS_512 = 1.0


def gradient_frame(size: int) -> np.ndarray:
    """A synthetic scene: a colour gradient with a darker 'table' in the lower half."""
    y, x = np.mgrid[0:size, 0:size] / (size - 1)
    rgb = np.stack([60 + 150 * x, 90 + 120 * y, 200 - 120 * x * y], axis=-1)
    table = y > 0.55
    rgb[table] = rgb[table] * 0.6 + np.array([140.0, 110.0, 80.0]) * 0.4
    return rgb.astype(np.uint8)


def hud_states(n: int, n_goals: int, seed: int = 0) -> list[HudState]:
    rng = np.random.default_rng(seed)
    names = GOALS[:n_goals] if n_goals <= len(GOALS) else [f"goal {i}" for i in range(n_goals)]
    return [
        HudState(
            goal_names=names,
            belief=rng.dirichlet(np.full(n_goals, 0.7)),
            alpha=float(rng.uniform()),
            mode="aligned",
            phase="grasp",
        )
        for _ in range(n)
    ]


def draw_times_ms(size: int, reps: int, n_goals: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """Per-call times of ``draw_into`` and ``draw`` (milliseconds), after a warm-up."""
    overlay = BeliefOverlay()
    frame = gradient_frame(size)
    huds = hud_states(256, n_goals)
    overlay.warm_up(frame.shape, huds[0])
    for hud in huds:  # every percentage and alpha string rendered once: steady state
        overlay.draw_into(frame, hud)
    into = np.empty(reps)
    for i in range(reps):
        hud = huds[i % len(huds)]
        t0 = time.perf_counter()
        overlay.draw_into(frame, hud)
        into[i] = time.perf_counter() - t0
    copy = np.empty(reps // 4)
    for i in range(len(copy)):
        hud = huds[i % len(huds)]
        t0 = time.perf_counter()
        overlay.draw(frame, hud)
        copy[i] = time.perf_counter() - t0
    return into * 1e3, copy * 1e3


def cold_start_ms(size: int) -> float:
    """First draw of a new overlay: fonts, layout, static layer, first strings."""
    frame = gradient_frame(size)
    hud = hud_states(1, 5)[0]
    t0 = time.perf_counter()
    BeliefOverlay().draw_into(frame, hud)
    return (time.perf_counter() - t0) * 1e3


def mp4_ms_per_frame(size: int, n_frames: int) -> tuple[float, int]:
    """Wall time per frame of writing ``n_frames`` HUD frames (open to close), file size."""
    overlay = BeliefOverlay()
    base = gradient_frame(size)
    frames = [overlay.draw(base, hud) for hud in hud_states(n_frames, 5)]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.mp4"
        t0 = time.perf_counter()
        with VideoRecorder(path, fps=20) as video:
            for f in frames:
                video.add_frame(f)
        elapsed = time.perf_counter() - t0
        return elapsed / n_frames * 1e3, path.stat().st_size


def write_samples(out: Path) -> list[Path]:
    overlay = BeliefOverlay()
    confident = HudState(
        goal_names=GOALS,
        belief=[0.64, 0.21, 0.08, 0.05, 0.02],
        alpha=0.55,
        mode="aligned",
        phase="grasp",
    )
    unsure = HudState(
        goal_names=("salt", "pepper", "left of the plate, by the fork", "mug"),
        belief=[0.31, 0.42, 0.17, 0.10],
        alpha=0.3,
        mode="communication",
        phase="carry",
    )
    written = []
    for size in (256, 1024):
        for name, hud in (("confident", confident), ("unsure", unsure)):
            path = out / f"overlay_{size}_{name}.png"
            written.append(save_png(path, overlay.draw(gradient_frame(size), hud)))
    return written


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=Path, help="also write HUD sample PNGs here")
    parser.add_argument("--quick", action="store_true", help="fewer repetitions")
    args = parser.parse_args()
    scale = 0.2 if args.quick else 1.0

    print("BeliefOverlay draw time, 5 goals (ms)")
    print(f"{'frame':>10} {'median':>8} {'p99':>8} {'draw()':>8} {'cold':>8}")
    for size, reps in ((256, 5000), (512, 5000), (1024, 2000)):
        into, copy = draw_times_ms(size, max(200, int(reps * scale)))
        print(
            f"{size:>4}x{size:<5} {np.median(into):8.3f} {np.percentile(into, 99):8.3f} "
            f"{np.median(copy):8.3f} {cold_start_ms(size):8.1f}"
        )
        if size == 512:
            median_512 = float(np.median(into))
    verdict = "meets" if median_512 <= TARGET_MS_512 else "MISSES"
    print(f"512x512 median {median_512:.3f} ms {verdict} the {TARGET_MS_512:g} ms target")
    print("  (median/p99: draw_into; draw(): median with the frame copy; cold: first draw)")

    print("\n9 goals at 512x512 (ms)")
    into, _ = draw_times_ms(512, max(200, int(2000 * scale)), n_goals=9)
    print(f"{'':>10} {np.median(into):8.3f} {np.percentile(into, 99):8.3f}")

    print("\nVideoRecorder mp4 (libx264, quality 7) write time per frame")
    print(f"{'frame':>10} {'frames':>7} {'ms/frame':>9} {'kB/frame':>9}")
    for size, n in ((256, 200), (512, 100)):
        n = max(20, int(n * scale))
        ms, nbytes = mp4_ms_per_frame(size, n)
        print(f"{size:>4}x{size:<5} {n:7d} {ms:9.2f} {nbytes / n / 1e3:9.2f}")

    if args.samples is not None:
        for path in write_samples(args.samples):
            print(f"wrote {path}")


if __name__ == "__main__":
    main()
