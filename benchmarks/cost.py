"""Cost benchmark: evaluations per second of the batch evaluator.

The numba evaluator (:class:`rp2b.cost.CostModel`), the population-parallel
kernel (:mod:`rp2b.kernels_lanes`, the paths of a block as SIMD lanes) and the
plain NumPy implementation (:class:`rp2b.cost_numpy.NumpyCostModel`) score the
same populations of uniform random waypoints in the map bounds (population 30 by
default, nd = the map's waypoint count), in the same run, alternating in
rounds so that both see the same machine load. A round calls one evaluator
repeatedly on a rotating set of populations for ``duration / (2 rounds)``
seconds; the reported rate is the best round (the usual estimate on a shared
machine, where load only ever slows a round down) and ``--stat median`` gives
the median instead. Time is the process's CPU time by default (evaluations
per second of one core, not diluted when other processes share the core;
``--clock wall`` for elapsed time). Both implementations run single-threaded
(set OMP_NUM_THREADS=1 for NumPy's BLAS, which these array operations do not
use anyway). Before timing, the two implementations are checked to
agree on every benchmark population (largest relative difference printed), and
the lanes kernel to give the numba evaluator's results bit for bit. The column
``lanes/numba`` is the lanes kernel's rate over the current kernel's; with
``--maps all`` a last row gives the ratio over all 50 maps (total evaluations
over total time of each kernel).

Usage::

    python -m benchmarks cost                      # M1, M16, M37, M50, population 30
    python -m benchmarks cost --duration 10 --maps M50 --population 100
    python -m rp2b bench --suite cost --maps all --duration 1
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

from rp2b.cost import CostModel
from rp2b.kernels_lanes import evaluate_lanes
from rp2b.cost_numpy import NumpyCostModel
from rp2b.maps import MapError, get_map, map_ids

__all__ = ["main", "measure", "DEFAULT_MAPS", "SUITES"]

DEFAULT_MAPS = ("M1", "M16", "M37", "M50")
SUITES = ("cost",)


CLOCKS = {"cpu": time.process_time, "wall": time.perf_counter}


def _rate(fn, pops, seconds: float, clock=time.process_time) -> float:
    """Evaluations per second of fn over the rotating populations for about ``seconds`` of ``clock``."""
    n = 0
    calls = 0
    t0 = clock()
    while True:
        X = pops[calls % len(pops)]
        fn(X)
        n += X.shape[0]
        calls += 1
        dt = clock() - t0
        if dt >= seconds:
            return n / dt


def _max_rel_diff(a, b) -> float:
    worst = 0.0
    for x, y in zip(a, b):
        scale = np.maximum(np.abs(y), 1e-300)
        d = np.where(y == 0, np.abs(x), np.abs(x - y) / scale)
        worst = max(worst, float(d.max(initial=0.0)))
    return worst


def _bitwise_equal(a, b) -> bool:
    return all(np.array_equal(np.asarray(x).view(np.int64), np.asarray(y).view(np.int64)) for x, y in zip(a, b))


def measure(map_id: str, population: int = 30, duration: float = 2.0, rounds: int = 5, seed: int = 0,
            n_pops: int = 8, stat: str = "best", spline_points: int = 100, clock: str = "cpu") -> dict:
    """One table row: rates of both implementations on ``map_id`` (duration split over both)."""
    m = get_map(map_id)
    rng = np.random.default_rng(seed)
    b = m.bounds
    lo = np.array([b.xmin, b.ymin])
    hi = np.array([b.xmax, b.ymax])
    pops = [lo + (hi - lo) * rng.random((population, m.nd, 2)) for _ in range(n_pops)]
    fast = CostModel(m, spline_points=spline_points)
    slow = NumpyCostModel(m, spline_points=spline_points)
    def lanes(X):
        return evaluate_lanes(fast, X)
    agree = max(_max_rel_diff(fast.evaluate(X), slow.evaluate(X)) for X in pops)
    same = all(_bitwise_equal(fast.evaluate(X), lanes(X)) for X in pops)
    per = duration / (3 * rounds)
    clk = CLOCKS[clock]
    rf, rl, rs = [], [], []
    for _ in range(rounds):
        rf.append(_rate(fast.evaluate, pops, per, clk))
        rl.append(_rate(lanes, pops, per, clk))
        rs.append(_rate(slow.evaluate, pops, per, clk))
    pick = max if stat == "best" else statistics.median
    f, f2, s = pick(rf), pick(rl), pick(rs)
    return {"map": map_id, "nobst": m.nobst, "nd": m.nd, "population": population,
            "numba": f, "lanes": f2, "numpy": s, "ratio": f / s, "lanes_ratio": f2 / f,
            "lanes_identical": same, "max_rel_diff": agree}


def overall(rows: list[dict]) -> dict:
    """Each kernel's rate over all the rows' maps: as many evaluations on every map (the rows'
    population), so the total time is the sum of 1/rate, and the rate is rows / that sum."""
    n = len(rows)
    f = n / sum(1.0 / r["numba"] for r in rows)
    f2 = n / sum(1.0 / r["lanes"] for r in rows)
    s = n / sum(1.0 / r["numpy"] for r in rows)
    return {"map": "all", "nobst": -1, "numba": f, "lanes": f2, "numpy": s, "ratio": f / s,
            "lanes_ratio": f2 / f, "lanes_identical": all(r["lanes_identical"] for r in rows),
            "max_rel_diff": max(r["max_rel_diff"] for r in rows)}


def _table(rows: list[dict]) -> str:
    head = (f"{'map':<5} {'nobst':>5} {'numba evals/s':>14} {'lanes evals/s':>14} {'lanes/numba':>12} "
            f"{'bitwise':>8} {'numpy evals/s':>14} {'numba/numpy':>12} {'max rel diff':>13}")
    lines = [head, "-" * len(head)]
    for r in rows:
        nob = "" if r["nobst"] < 0 else f"{r['nobst']:d}"
        lines.append(f"{r['map']:<5} {nob:>5} {r['numba']:>14,.0f} {r['lanes']:>14,.0f} {r['lanes_ratio']:>12.2f} "
                     f"{'same' if r['lanes_identical'] else 'DIFFER':>8} {r['numpy']:>14,.0f} "
                     f"{r['ratio']:>12.1f} {r['max_rel_diff']:>13.1e}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="rp2b bench", description=__doc__.split("\n\n")[0])
    ap.add_argument("suite", nargs="?", default="cost", choices=SUITES, help="benchmark suite (default: cost)")
    ap.add_argument("--maps", nargs="+", default=list(DEFAULT_MAPS), help="map ids, or all (default: M1 M16 M37 M50)")
    ap.add_argument("--population", type=int, default=30, help="paths per evaluate() call (default 30)")
    ap.add_argument("--duration", type=float, default=4.0,
                    help="seconds of timing per map, shared by the three implementations (default 4)")
    ap.add_argument("--rounds", type=int, default=5, help="alternating timing rounds per map (default 5)")
    ap.add_argument("--stat", choices=("best", "median"), default="best",
                    help="rate reported over the rounds (default best)")
    ap.add_argument("--clock", choices=tuple(CLOCKS), default="cpu",
                    help="cpu: process CPU time (one core's rate, robust to other load; default), wall: elapsed time")
    ap.add_argument("--spline-points", type=int, default=100, help="spline samples ns (default 100)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the random populations")
    a = ap.parse_args(argv)
    if a.population < 1 or a.duration <= 0 or a.rounds < 1:
        ap.error("--population and --rounds must be at least 1 and --duration positive")
    maps = list(map_ids()) if a.maps == ["all"] else a.maps
    rows = []
    for mid in maps:
        try:
            rows.append(measure(mid, a.population, a.duration, a.rounds, a.seed, stat=a.stat,
                                spline_points=a.spline_points, clock=a.clock))
        except MapError as e:
            ap.error(str(e))
    print(f"cost benchmark: population {a.population}, ns {a.spline_points}, uniform random waypoints, "
          f"{a.rounds} rounds, {a.stat} round, {a.clock} clock")
    if len(rows) > 1:
        rows.append(overall(rows))
    print(_table(rows))
    return 0 if all(r["lanes_identical"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
