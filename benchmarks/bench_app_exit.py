"""How long an app takes to end once its work is done, with and without the last collection.

Run: ``python benchmarks/bench_app_exit.py [--rounds 3]`` (prints figures; no assertions).

At exit Python collects every reference cycle still alive; the apps skip that collection
(``robosuite_sa.scripts._common.skip_final_collection``: an exit handler freezes the heap and
the operating system takes it back). Each case runs an app's ``main`` in a fresh process, which
prints the time when ``main`` returns; the figure is the wall time from there to the process's
end, as the parent sees it. Two variants, alternating round by round:

- ``skip``: the app as it is;
- ``collect``: the same, with the exit handler taken off after ``main`` returns (Python's
  last full collection runs, as it did before).

Cases: the demo (``robosuite-sa-demo --horizon 10``), a LeRobot export of a two-episode
ReachCube collection (made first by ``robosuite-sa-collect --device sim``), and the same export
stopped by SIGTERM as soon as it begins writing (what a user's Ctrl-C waits for). Ends with one
JSON line of the medians, in seconds.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYNPUT_BACKEND", "dummy")

HERE = Path(__file__).resolve().parent.parent

CHILD = """
import atexit, gc, sys, time
from robosuite_sa.scripts import {module} as app
try:
    code = app.main({argv!r})
finally:
    print("MAIN-RETURNED", repr(time.time()), file=sys.stderr, flush=True)
    if {collect!r}:
        atexit.unregister(gc.freeze)
sys.exit(code)
"""


def run_case(module: str, argv: list[str], collect: bool, sigterm_when: Path | None) -> float:
    """Seconds from ``main``'s return to the process's end."""
    code = CHILD.format(module=module, argv=argv, collect=collect)
    env = {**os.environ, "PYTHONPATH": str(HERE)}
    proc = subprocess.Popen(
        [sys.executable, "-c", code],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    if sigterm_when is not None:
        while not sigterm_when.exists() and proc.poll() is None:
            time.sleep(0.02)
        proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=600)
    ended = time.time()
    marks = [line.split()[1] for line in err.splitlines() if line.startswith("MAIN-RETURNED")]
    if not marks:
        tail = err[-2000:]
        raise SystemExit(f"{module} {argv}: no return mark (exit {proc.returncode}):\n{tail}")
    return ended - float(marks[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()

    work = Path(tempfile.mkdtemp(prefix="bench-app-exit-"))
    demos = work / "demos"
    made = subprocess.run(
        [
            *(sys.executable, "-m", "robosuite_sa.scripts.collect", "--directory", str(demos)),
            *("--task", "ReachCube", "--device", "sim", "--episodes", "2", "--no-window"),
            "--quiet",
        ],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(HERE)},
    )
    if made.returncode != 0:
        raise SystemExit(f"the collection for the export failed:\n{made.stderr[-2000:]}")

    def export(k: int, stopped: bool) -> tuple[list[str], Path | None]:
        out = work / f"dataset-{k}-{int(stopped)}"
        argv = ["export", str(demos / "demo.hdf5"), "--lerobot", str(out)]
        return argv, (out.parent / f".{out.name}.tmp") if stopped else None

    cases = {
        "demo": lambda k: (["--horizon", "10", "--out", str(work / f"demo-{k}")], None),
        "lerobot export": lambda k: export(k, False),
        "lerobot export, SIGTERM": lambda k: export(k, True),
    }
    modules = {"demo": "demo", "lerobot export": "collect", "lerobot export, SIGTERM": "collect"}
    times: dict[str, dict[str, list[float]]] = {c: {"skip": [], "collect": []} for c in cases}
    n = 0
    for _ in range(args.rounds):
        for case, make in cases.items():
            for variant in ("skip", "collect"):
                n += 1
                argv, sigterm_when = make(n)
                spent = run_case(modules[case], argv, variant == "collect", sigterm_when)
                times[case][variant].append(spent)
    figures = {}
    print(f"exit time after main returns, median of {args.rounds} rounds (fresh process each)")
    for case, by in times.items():
        skip, collect = statistics.median(by["skip"]), statistics.median(by["collect"])
        figures[case] = {"skip_s": round(skip, 3), "collect_s": round(collect, 3)}
        ratio = skip / collect
        print(f"  {case:26s} skip {skip:6.2f} s   collect {collect:6.2f} s   ratio {ratio:.2f}")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
