"""Speed benchmark of the six classical planners (not a test).

Runs every classical planner on every map with one seed and prints, per
planner, the median and total wall time per map and the number of
successes, then the six planners' total. ``python -m
baselines.classical.benchmark [--maps M1 M2 ...] [--seed 0] [--planners A*
RRT] [--baseline DWA-noplan]``: ``--baseline`` times more planners in the
same run and prints each planner's total time as a ratio to theirs (e.g.
the plan-following DWA against the plan-less one). The numba kernels are
compiled (or loaded from the cache) by one warm-up run per planner before
timing.
"""
from __future__ import annotations

import argparse
import os
import statistics
import time

CLASSICAL = ("A*", "Dijkstra", "RRT", "RRT*", "APF", "DWA")


def main(argv=None) -> int:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from rp2b.maps import map_ids
    from rp2b.runner import run

    ap = argparse.ArgumentParser(prog="python -m benchmarks classical", description=__doc__.split("\n")[0])
    ap.add_argument("--maps", nargs="*", default=None, help="map ids (default: all 50)")
    ap.add_argument("--planners", nargs="*", default=list(CLASSICAL))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--baseline", nargs="*", default=[], help="planners timed as well, for the ratios")
    a = ap.parse_args(argv)
    maps = a.maps or map_ids()
    t_all = time.perf_counter()
    print(f"{'planner':10s} {'maps':>5s} {'success':>8s} {'median s/map':>13s} {'max s':>8s} {'total s':>8s}")
    totals = {}
    for name in list(a.planners) + [b for b in a.baseline if b not in a.planners]:
        run(name, "M1", a.seed, settings={"max_iterations": 5})  # warm-up: compile / load kernels
        times, ok = [], 0
        for mid in maps:
            t0 = time.perf_counter()
            r = run(name, mid, a.seed)
            times.append(time.perf_counter() - t0)
            ok += bool(r.success)
        totals[name] = sum(times)
        print(f"{name:10s} {len(maps):5d} {ok:8d} {statistics.median(times):13.4f} {max(times):8.3f} {sum(times):8.2f}",
              flush=True)
    print(f"{', '.join(a.planners)}: {sum(totals[n] for n in a.planners):.1f} s in all")
    for b in a.baseline:
        print(f"time / {b}: " + ", ".join(f"{n} {totals[n] / totals[b]:.3f}" for n in a.planners))
    print(f"total wall time {time.perf_counter() - t_all:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
