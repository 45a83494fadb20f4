"""Resets in a process with a large heap: robosuite's garbage collection and a leak, side by side.

Run: ``python benchmarks/bench_reset_heap.py [--task Seasoning] [--resets 30] [--objects 1000000]
[--rounds 2]`` (prints figures; no assertions). robosuite 1.5.2's ``MjSim.free`` ends with a full
``gc.collect()``, whose cost grows with the number of objects the process holds (0.3-0.4 s in a
test worker); ``close()`` runs it, and so does ``reset_from_xml_string``, which robosuite's
``DataCollectionWrapper`` calls at the start of every recorded episode (and playback at every
demo). A plain hard reset does not free the old sim (robosuite 1.5.2 destroys it only with the
``mujoco`` renderer): it drops it, and before issue 21 a closure on the sim
(``render_in_own_context``) kept it in a reference cycle, so each reset left its model copy and
data behind until some later collection. Two variants, each in a fresh process that first makes
``--objects`` small lists (a heap like a worker's), alternating round by round:

- ``before``: robosuite's ``MjSim.free`` (with the collection) and the closure that held the sim;
- ``after``: today's path (``_CompiledSim.free`` without the collection, the sim held weakly);
- ``hugepages``: today's path in a process started with ``GLIBC_TUNABLES=glibc.malloc.hugetlb=1``
  (what tests/conftest.py sets for the suite): glibc then asks for transparent huge pages for its
  large allocations, so copying the 60 MB compiled scene at each hard reset faults in 2 MiB
  pages instead of 4 KiB ones.

Each process runs ``--resets`` rounds of a step and ``reset()``, then as many
``reset_from_xml_string`` (a recorded episode's start, the XML taken once), and prints the CPU time
of each (median), the resident memory before and after the plain resets, and what a final
``gc.collect()`` finds. Ends with one JSON line of the figures.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

VARIANTS = ("before", "after", "hugepages")
HUGE_PAGES = "glibc.malloc.hugetlb=1"


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def _closure_over_the_sim(sim: Any) -> None:
    """``render_in_own_context`` as it was before issue 21: the closure holds the sim and its
    bound ``render``, and is stored on the sim (a reference cycle)."""
    plain = sim.render

    def render_current(*args: Any, **kwargs: Any) -> Any:
        ctx = sim._render_context_offscreen
        if ctx is not None:
            ctx.gl_ctx.make_current()
        return plain(*args, **kwargs)

    sim.render = render_current


def child(variant: str, task: str, resets: int, objects: int) -> dict[str, float]:
    import gc

    import numpy as np
    import robosuite as suite
    from robosuite.utils.binding_utils import MjSim

    import robosuite_sa  # noqa: F401  (registers the tasks)
    from robosuite_sa.envs import base, compiled

    if variant == "before":
        compiled._CompiledSim.free = MjSim.free  # type: ignore[method-assign]
        base.render_in_own_context = _closure_over_the_sim
    # held: a large heap of objects the collector tracks (lists; a tuple or dict of atomic
    # values it stops tracking)
    heap = [[i] for i in range(objects)]  # noqa: F841
    env = suite.make(
        task, robots="Panda", has_renderer=False, has_offscreen_renderer=False, use_camera_obs=False
    )
    env.reset()
    first = _rss_mb()
    cpu, from_xml = [], []
    for _ in range(resets):
        env.step(np.zeros(env.action_dim))
        start = time.process_time()
        env.reset()
        cpu.append(time.process_time() - start)
    last = _rss_mb()
    xml = env.sim.model.get_xml()
    for _ in range(resets):
        env.step(np.zeros(env.action_dim))
        start = time.process_time()
        env.reset_from_xml_string(xml)
        from_xml.append(time.process_time() - start)
    found = gc.collect()
    return {
        "reset_cpu_s": statistics.median(cpu),
        "reset_from_xml_cpu_s": statistics.median(from_xml),
        "rss_first_mb": first,
        "rss_last_mb": last,
        "garbage_found": float(found),
    }


def _environment(variant: str) -> dict[str, str]:
    env = dict(os.environ)
    tunables = [t for t in env.pop("GLIBC_TUNABLES", "").split(":") if t]
    tunables = [t for t in tunables if not t.startswith("glibc.malloc.hugetlb")]
    if variant == "hugepages":
        tunables.append(HUGE_PAGES)
    if tunables:
        env["GLIBC_TUNABLES"] = ":".join(tunables)
    return env


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--task", default="Seasoning")
    parser.add_argument("--resets", type=int, default=30)
    parser.add_argument("--objects", type=int, default=1_000_000)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--variant", choices=VARIANTS, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.variant:
        print(json.dumps(child(args.variant, args.task, args.resets, args.objects)))
        return
    runs: dict[str, list[dict[str, float]]] = {v: [] for v in VARIANTS}
    for _ in range(args.rounds):
        for variant in VARIANTS:
            done = subprocess.run(
                [
                    sys.executable,
                    __file__,
                    "--variant",
                    variant,
                    "--task",
                    args.task,
                    "--resets",
                    str(args.resets),
                    "--objects",
                    str(args.objects),
                ],
                capture_output=True,
                text=True,
                check=True,
                env=_environment(variant),
            )
            runs[variant].append(json.loads(done.stdout.strip().splitlines()[-1]))
    figures = {v: {k: statistics.median(r[k] for r in rs) for k in rs[0]} for v, rs in runs.items()}
    print(
        f"{args.task}, {args.resets} resets per process, {args.objects} objects held, "
        f"{args.rounds} rounds (medians)"
    )
    for v, f in figures.items():
        print(
            f"  {v:9s}  reset {f['reset_cpu_s'] * 1000:4.0f} ms, reset_from_xml_string "
            f"{f['reset_from_xml_cpu_s'] * 1000:4.0f} ms of CPU   RSS over the resets "
            f"{f['rss_first_mb']:5.0f} -> {f['rss_last_mb']:5.0f} MB   "
            f"a last gc.collect() finds {f['garbage_found']:.0f}"
        )
    for key, what in (("reset_cpu_s", "a reset"), ("reset_from_xml_cpu_s", "a reset from XML")):
        ratio = figures["before"][key] / figures["after"][key]
        huge = figures["after"][key] / figures["hugepages"][key]
        print(f"  {what}: before / after = {ratio:.2f}, after / hugepages = {huge:.2f}")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
