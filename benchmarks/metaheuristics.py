"""Overhead benchmark of the metaheuristic baselines (a benchmark, not a test).

For every registered planner of family "metaheuristic" it runs a whole
search with the map's full budget (default M50, the largest: 20 waypoints,
dim 40, MaxFEs = 200,000), so every schedule (population reduction, local
search phase, decaying parameters) runs as in the experiments, and splits
the wall time into the time spent inside ``problem.evaluate`` (scoring
paths) and the rest (the algorithm's own work). ``--fes N`` runs with a
budget of N instead (a quicker look; the schedules are then compressed into
N evaluations). It prints, per algorithm,

- ``rows/it``: evaluations per iteration (its scored batch);
- ``own/it`` and ``score/it``: milliseconds of own work and of scoring per
  iteration;
- ``own/score``: own work divided by scoring time over the run -- the
  target is at most 1 (the algorithm costs no more than scoring its
  batches);
- ``own/score30``: own work per iteration divided by the time to score 30
  paths (a population of 30), for algorithms with larger batches;
- for CMAES-cma (CMAES run through the ``cma`` package), a line with the
  time of ``cma``'s own ask + tell + stop per iteration on its own (trivial
  objective): the floor of that planner's own work, which no change on our
  side can lower; and, with CMAES (the compiled implementation), the ratio
  of the two planners' whole-run wall times and their microseconds per
  evaluation.

Run: ``python -m benchmarks metaheuristics [--map M50] [--fes N]
[--planners GA,DE] [--repeat 3]``, or ``python -m rp2b bench --suite
metaheuristics``. Timings on a shared machine are noisy; the best of
``--repeat`` runs is reported.
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np

__all__ = ["main", "measure"]


def _score30_time(problem, rng, reps: int = 50) -> float:
    """Median time (s) of scoring 30 random paths with the problem's cost model."""
    cm = problem.cost_model
    X = problem.lb + rng.random((30, problem.dim)) * (problem.ub - problem.lb)
    cm.cost(X)  # compile / warm up
    ts = []
    for _ in range(reps):
        t = time.perf_counter()
        cm.cost(X)
        ts.append(time.perf_counter() - t)
    return float(np.median(ts))


def measure(name: str, map_id: str = "M50", fes: int | None = None, seed: int = 0) -> dict:
    """One timed run of planner ``name`` with budget ``fes`` (None: the map's MaxFEs):
    total, scoring and own time, iterations, rows."""
    from rp2b.maps import get_map
    from rp2b.problem import BudgetExhausted, Problem
    from rp2b.registry import get_planner

    problem = Problem.for_map(get_map(map_id), max_fes=fes)
    evaluate = problem.evaluate
    spent = [0.0]

    def timed_evaluate(X):
        t = time.perf_counter()
        try:
            return evaluate(X)
        finally:
            spent[0] += time.perf_counter() - t

    problem.evaluate = timed_evaluate          # the planner sees the same method, timed
    from threadpoolctl import threadpool_limits

    algo = get_planner(name)()
    t0 = time.perf_counter()
    try:
        with threadpool_limits(limits=1):      # as rp2b.runner.run does
            algo.solve(problem, np.random.default_rng(seed))
    except BudgetExhausted:
        pass
    total = time.perf_counter() - t0
    its = max(int(algo.iterations), 1)
    return {"planner": name, "total": total, "score": spent[0], "own": total - spent[0],
            "iterations": its, "rows": problem.fes}


def cma_floor(map_id: str = "M50", iters: int = 400, seed: int = 0) -> tuple[float, int]:
    """Seconds per iteration of cma's own ask + tell + stop for our CMAES's
    strategy on the map's dimension, with a trivial objective (no scoring,
    no box map): the part of CMAES's own work that lies inside the ``cma``
    package. Returns (seconds per iteration, lambda)."""
    import warnings

    from rp2b.maps import get_map
    from rp2b.problem import Problem
    from rp2b.registry import get_planner

    problem = Problem.for_map(get_map(map_id), max_fes=1)
    algo = get_planner("CMAES-cma")()
    algo.rng = np.random.default_rng(seed)
    algo.setup(problem, algo.rng)
    es = algo.es
    best = np.inf
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for _ in range(3):
            t = time.perf_counter()
            for _ in range(iters):
                G = es.ask()
                es.tell(G, [float(np.dot(g, g)) for g in G])
                es.stop()
            best = min(best, (time.perf_counter() - t) / iters)
    return best, int(algo.params["popsize"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks metaheuristics",
                                 description="own work vs scoring time of each metaheuristic")
    ap.add_argument("--map", default="M50")
    ap.add_argument("--fes", type=int, default=None,
                    help="budget of each timed run (default: the map's MaxFEs, a whole run)")
    ap.add_argument("--planners", help="comma-separated names (default: every registered metaheuristic)")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs per planner; the best is kept")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")

    from rp2b.maps import get_map
    from rp2b.problem import Problem
    from rp2b.registry import planner_names

    names = args.planners.split(",") if args.planners else planner_names(family="metaheuristic")
    probe = Problem.for_map(get_map(args.map), max_fes=args.fes)
    s30 = _score30_time(probe, np.random.default_rng(args.seed))
    what = "full budget" if args.fes is None else "budget"
    print(f"map {args.map} (dim {probe.dim}), {what} {probe.max_fes} evaluations per run, best of "
          f"{args.repeat}; scoring 30 paths: {1e3 * s30:.3f} ms", flush=True)
    head = f"{'planner':<9}{'iters':>7}{'rows/it':>9}{'own/it ms':>11}{'score/it ms':>13}" \
           f"{'own/score':>11}{'own/score30':>13}  ok"
    print(head)
    print("-" * len(head))
    worst = 0.0
    score_per_it, wall = {}, {}
    for n in names:
        measure(n, args.map, 300, args.seed)  # warm-up (imports, compilation)
        runs = [measure(n, args.map, args.fes, args.seed) for _ in range(max(args.repeat, 1))]
        r = min(runs, key=lambda d: d["own"] / max(d["score"], 1e-12))
        its = r["iterations"]
        ratio = r["own"] / max(r["score"], 1e-12)
        worst = max(worst, ratio)
        score_per_it[n] = r["score"] / its
        wall[n] = (r["own"] + r["score"], r["rows"])
        print(f"{n:<9}{its:>7}{r['rows'] / its:>9.1f}{1e3 * r['own'] / its:>11.3f}"
              f"{1e3 * r['score'] / its:>13.3f}{ratio:>11.2f}{r['own'] / its / s30:>13.2f}"
              f"  {'yes' if ratio <= 1.0 else 'NO'}", flush=True)
    print(f"largest own/score ratio: {worst:.2f}")
    if "CMAES-cma" in names:
        t, lam = cma_floor(args.map, seed=args.seed)
        print(f"CMAES-cma: cma's own ask + tell + stop alone (trivial objective): {1e3 * t:.3f} ms per "
              f"iteration of {lam}, {t / score_per_it['CMAES-cma']:.2f}x its scoring per iteration")
    if "CMAES" in names and "CMAES-cma" in names:
        a, b = wall["CMAES"], wall["CMAES-cma"]
        print(f"CMAES (compiled) {1e6 * a[0] / a[1]:.1f} us per evaluation, CMAES-cma {1e6 * b[0] / b[1]:.1f}: "
              f"wall-time ratio CMAES / CMAES-cma {a[0] / b[0]:.3f}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
