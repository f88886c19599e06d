"""Speed benchmark of the RL planners (``python -m benchmarks rl``, ``python -m rp2b bench --suite rl``).

Runs MODE, QSMODE and DQSMODE (``--planners`` for others, e.g. the literal
variants) once each with the same seed on each map (default M37 and M50,
``--all-maps`` for all 50, full budget) and prints the wall time, the share
of it spent scoring paths (full-path evaluations through ``problem.evaluate``
plus RL reward queries through ``problem.segment_costs``), the RL share, the
rollout's goal share and the ratio to MODE. With several maps a last block
sums the wall times over the maps: the targets are QSMODE / MODE <= 2 and
DQSMODE / MODE <= 3 over all 50 maps. ``--budget-scale 0.05`` gives a quick
run. Timings on a shared machine are noisy; the ratios are measured within
one process, one run after another. ``--repeat K`` runs every planner K times
on each map (the order of the planners rotated between rounds) and takes each
planner's median wall time on the map, so that one disturbed run moves the
sums less. A short warm-up run compiles the numba kernels first.
"""
from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

PLANNERS = ("MODE", "QSMODE", "DQSMODE")
#: wall time / MODE's, summed over all 50 maps at the full budget
TARGETS = {"QSMODE": 2.0, "DQSMODE": 3.0}


class _Timed:
    """Wrap a callable and accumulate the time spent in it."""

    def __init__(self, fn):
        self.fn, self.seconds, self.calls = fn, 0.0, 0

    def __call__(self, *a, **k):
        t = time.perf_counter()
        try:
            return self.fn(*a, **k)
        finally:
            self.seconds += time.perf_counter() - t
            self.calls += 1


def timed_run(planner: str, map_id: str, seed: int, budget_scale: float) -> dict:
    """One run with the scoring time measured (the runner's problem, built here to wrap it)."""
    from rp2b.cost import CostModel
    from rp2b.maps import get_map
    from rp2b.problem import BudgetExhausted, Problem
    from rp2b.registry import get_planner

    m = get_map(map_id)
    cm = CostModel(m)
    score = _Timed(cm.cost)
    seg = _Timed(cm.evaluate_polylines)
    cm.evaluate_polylines = seg  # reward queries go through this
    b = m.bounds
    problem = Problem(score, np.tile([b.xmin, b.ymin], m.nd), np.tile([b.xmax, b.ymax], m.nd),
                      max(1, int(round(budget_scale * m.max_fes))), map=m, cost_model=cm)
    algo = get_planner(planner)()
    t0 = time.perf_counter()
    try:
        algo.solve(problem, np.random.default_rng(seed))
    except BudgetExhausted:
        pass
    wall = time.perf_counter() - t0
    return {"planner": planner, "map": map_id, "wall": wall, "fes": problem.fes,
            "cost": float(problem.best_cost), "score_s": score.seconds, "reward_s": seg.seconds,
            "rl_s": float(algo.info.get("rl_time", 0.0)), "iterations": algo.iterations,
            "gradient_steps": algo.info.get("gradient_steps"),
            "goal_share": _goal_share(algo)}


def _goal_share(algo):
    return algo.info.get("rl_goal_share")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks rl", description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="*", default=["M37", "M50"])
    ap.add_argument("--all-maps", action="store_true", help="all 50 maps (and their sums)")
    ap.add_argument("--planners", nargs="*", default=list(PLANNERS), help="MODE comes first in any case")
    ap.add_argument("--budget-scale", type=float, default=1.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--repeat", type=int, default=1,
                    help="runs per planner and map (median wall time; default 1)")
    ap.add_argument("--json", default=None, help="also write the measurements to this file")
    a = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    try:                        # one thread for the literal DQSMODE's network, where torch is installed
        import torch
    except ImportError:
        pass
    else:
        torch.set_num_threads(1)
    from rp2b.maps import builtin_maps
    maps = list(builtin_maps()) if a.all_maps else a.maps
    planners = ["MODE"] + [p for p in a.planners if p != "MODE"]
    for p in planners:  # compile numba kernels, warm torch
        timed_run(p, "M22", 0, 0.01)
    rows = []
    print(f"{'map':5s} {'planner':16s} {'wall s':>8s} {'FEs':>8s} {'cost':>9s} {'scoring':>8s} "
          f"{'reward q.':>9s} {'RL part':>8s} {'goal':>6s} {'ratio':>6s}")
    if a.repeat < 1:
        ap.error("--repeat must be at least 1")
    for mid in maps:
        runs = {p: [] for p in planners}
        for k in range(a.repeat):      # rotate the order, so no planner always runs first
            for p in planners[k % len(planners):] + planners[:k % len(planners)]:
                runs[p].append(timed_run(p, mid, a.seed, a.budget_scale))
        base = None
        for p in planners:
            rs = sorted(runs[p], key=lambda r: r["wall"])
            r = dict(rs[(len(rs) - 1) // 2])           # the median run (the lower one of an even count)
            r["walls"] = [x["wall"] for x in runs[p]]
            rows.append(r)
            if p == "MODE":
                base = r["wall"]
            r["ratio"] = r["wall"] / base
            g = r["goal_share"]
            print(f"{mid:5s} {p:16s} {r['wall']:8.2f} {r['fes']:8d} {r['cost']:9.4f} "
                  f"{(r['score_s'] + r['reward_s']) / r['wall']:8.1%} {r['reward_s'] / r['wall']:9.1%} "
                  f"{r['rl_s'] / r['wall']:8.1%} {'' if g is None else f'{g:.0%}':>6s} {r['ratio']:6.2f}",
                  flush=True)
    ok = True
    if len(maps) > 1:
        how = f", median of {a.repeat} runs" if a.repeat > 1 else ""
        print(f"\nsummed over {len(maps)} maps (budget scale {a.budget_scale:g}, seed {a.seed}{how}):")
        total = {p: sum(r["wall"] for r in rows if r["planner"] == p) for p in planners}
        for p in planners:
            tgt = TARGETS.get(p)
            ratio = total[p] / total["MODE"]
            ok &= tgt is None or ratio <= tgt
            print(f"  {p:16s} {total[p]:9.2f} s   / MODE {ratio:5.2f}   {'' if tgt is None else f'target <= {tgt:g}'}")
        print("all summed ratios within target" if ok else "some summed ratio above its target")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
