"""Time per evaluation of whole runs over all 50 maps (a benchmark, not a test).

Each planner runs once per map (seed ``--seed``) at the map's full budget, one process, one after
the other, and the benchmark prints its CPU time and wall time summed over the maps divided by
the evaluations used: the per-evaluation cost over the experiment's maps, weighted as the
experiments weight them (large maps have large budgets). The last planner named is the baseline:
every other row gives its ratio to it, measured in the same run. By default CMAES (the compiled
implementation) against CMAES-cma (the same algorithm through the ``cma`` package) and DE (a
planner whose own work is small, for scale).

Run: ``python -m rp2b bench --suite per_evaluation [--planners CMAES,DE,CMAES-cma] [--maps M1,M2]
[--seed 0]``.
"""
from __future__ import annotations

import argparse
import os
import time

__all__ = ["main", "per_evaluation"]


def per_evaluation(planner: str, maps, seed: int = 0) -> dict:
    """CPU and wall seconds of one full-budget run of ``planner`` on each of ``maps``, summed, and
    the evaluations they used."""
    from rp2b.runner import run
    run(planner, "M3", seed=seed, budget_scale=0.02)   # imports and compiled kernels loaded first
    cpu = wall = 0.0
    fes = 0
    for m in maps:
        c0, w0 = time.process_time(), time.perf_counter()
        r = run(planner, m, seed=seed)
        cpu += time.process_time() - c0
        wall += time.perf_counter() - w0
        fes += int(r.fes_used)
    return {"cpu": cpu, "wall": wall, "fes": fes}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks per_evaluation",
                                 description="time per evaluation of whole runs over all maps")
    ap.add_argument("--planners", default="CMAES,DE,CMAES-cma",
                    help="comma-separated names; the last is the baseline (default CMAES,DE,CMAES-cma)")
    ap.add_argument("--maps", default=None, help="comma-separated maps (default: all 50)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from rp2b.maps import map_ids
    maps = args.maps.split(",") if args.maps else list(map_ids())
    names = [s for s in args.planners.split(",") if s]
    print(f"{len(maps)} maps, one run each at the full budget (seed {args.seed}), one process", flush=True)
    head = f"{'planner':<11}{'evaluations':>13}{'CPU s':>9}{'us/eval CPU':>13}{'us/eval wall':>14}{'ratio':>8}"
    print(head)
    print("-" * len(head))
    rows = {n: per_evaluation(n, maps, args.seed) for n in names}
    base = rows[names[-1]]
    base_us = base["cpu"] / max(base["fes"], 1)
    for n in names:
        r = rows[n]
        us = r["cpu"] / max(r["fes"], 1)
        print(f"{n:<11}{r['fes']:>13}{r['cpu']:>9.1f}{1e6 * us:>13.2f}{1e6 * r['wall'] / max(r['fes'], 1):>14.2f}"
              f"{us / base_us:>8.3f}", flush=True)
    print(f"ratio: CPU time per evaluation against {names[-1]}'s, measured in this run")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
