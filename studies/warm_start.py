"""The paper's warm-start claim tested at its word (Section 6.2, Fig. 11; docs/qsmode.md, "Warm start").

For QSMODE and DQSMODE (the learning configurations), on every map and for each of 3 pairs: a cold run
at the full budget saves its model (seed ``derive_seed(2025, planner, map, k)``); warm runs with
another seed (``derive_seed(2026, ...)``) load it, in three configurations:

- ``values``: the learned values alone (the default, the paper's reading);
- ``values+polish``: and the run first follows its learned route, refined by the local search with
  at most 0.8 % of MaxFEs (``warm_polish``);
- ``experience+polish``: and the model's map experience (the cells its chains proved free, the
  reward table; ``warm_experience``).

A warm run is stopped at 10 % of the budget (the measure reads no further; its schedules are the
full budget's). The measure: the best-so-far at 0.1 %, 1 %, 5 % and 10 % of the budget against the
cold runs' final median, and the share of maps whose warm runs (median over the pairs) are within
1 % of it by 1 % of the budget. The new task: on every fifth map the model's map with start and
goal exchanged, 3 cold runs there for its own final median and the warm runs loading the original
task's models.

    python studies/warm_start.py [--pairs 3] [--maps all] [--cache results/warm_start_runs.parquet]
        [--out studies/warm_start.md]
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from stats.tidy import best_at  # noqa: E402

PLANNERS = ("QSMODE", "DQSMODE")
CONFIGS = {"values": {}, "values+polish": {"warm_polish": 0.008},
           "experience+polish": {"warm_experience": True, "warm_polish": 0.008}}
FRACTIONS = (0.001, 0.01, 0.05, 0.10)
STOP_AT = 0.10
MODELS = ROOT / "results" / "warm_start_models"


def _swapped(m):
    """The map with start and goal exchanged (the same obstacles: a new task on a familiar map)."""
    return dataclasses.replace(m, start=m.goal, goal=m.start)


def _run(planner: str, m, seed: int, settings: dict, stop_at: float | None):
    """One run; with ``stop_at`` it ends after that fraction of the budget (a BudgetExhausted raised
    by the problem once its evaluations reach it; MaxFEs, and so every schedule, stays the full one)."""
    from rp2b.problem import BudgetExhausted, Problem
    from rp2b.registry import get_planner
    from rp2b.runner import run
    if stop_at is None:
        return run(planner, m, seed, settings=settings)
    cls = get_planner(planner)
    algo = cls(**settings)
    real = Problem.evaluate

    def evaluate(self, X, *a, **k):
        if self.fes >= stop_at * self.max_fes:
            raise BudgetExhausted
        return real(self, X, *a, **k)
    Problem.evaluate = evaluate
    try:
        return run(planner, m, seed, planner_obj=algo)
    finally:
        Problem.evaluate = real


def collect(pairs: int, maps: list[str], cache: Path) -> pd.DataFrame:
    from rp2b.aggregate import records_to_frame
    from rp2b.maps import get_map
    from rp2b.registry import load_all
    from rp2b.runner import derive_seed
    load_all()
    have = pd.read_parquet(cache) if cache.exists() else pd.DataFrame()
    done = set(zip(have["planner"], have["map"], have["task"], have["variant"], have["run"])) if len(have) else set()
    MODELS.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    new_task_maps = maps[::5]
    for planner in PLANNERS:
        for mid in maps:
            base = get_map(mid)
            rows = []
            for k in range(pairs):
                model = str(MODELS / f"{planner}_{mid}_{k}")
                key = (planner, mid, "same", "cold", k)
                if key not in done or not Path(model).exists():
                    rec = _run(planner, base, derive_seed(2025, planner, mid, k), {"save_model_path": model}, None)
                    rows.append({**rec.to_dict(), "task": "same", "variant": "cold", "run": k})
                tasks = [("same", base)] + ([("swapped", _swapped(base))] if mid in new_task_maps else [])
                for task, m in tasks:
                    if task == "swapped" and (planner, mid, task, "cold", k) not in done:
                        rec = _run(planner, m, derive_seed(2025, planner, mid + "-swapped", k), {}, None)
                        rows.append({**rec.to_dict(), "task": task, "variant": "cold", "run": k})
                    for name, s in CONFIGS.items():
                        if (planner, mid, task, name, k) in done:
                            continue
                        rec = _run(planner, m, derive_seed(2026, planner, mid, k),
                                   {"warm_start_path": model, **s}, STOP_AT)
                        rows.append({**rec.to_dict(), "task": task, "variant": name, "run": k})
            if rows:
                f = records_to_frame(rows)
                f["task"] = [r["task"] for r in rows]
                have = pd.concat([have, f], ignore_index=True) if len(have) else f
                have.to_parquet(cache, index=False)
            print(f"{planner} {mid}: done ({time.perf_counter() - t0:.0f} s)", file=sys.stderr, flush=True)
    return have


def analyse(df: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per (planner, task, configuration, map): the cold final median and the warm runs' median
    best-so-far at each fraction; and per (planner, task, configuration) the summary."""
    rows = []
    for (p, task, m), g in df.groupby(["planner", "task", "map"]):
        cold = g[g["variant"] == "cold"]
        if not len(cold):
            continue
        target = float(np.median(cold["cost"]))
        budget = int(cold["budget"].iloc[0])
        for name in CONFIGS:
            w = g[g["variant"] == name]
            if not len(w):
                continue
            r = {"planner": p, "task": task, "configuration": name, "map": m, "cold_final_median": target,
                 "pairs": len(w)}
            for f in FRACTIONS:
                at = int(np.ceil(f * budget))
                r[f"best_at_{f * 100:g}pct"] = float(np.nanmedian(
                    [best_at(a, b, at) for a, b in zip(w["trace_fes"], w["trace_best"])]))
                r[f"ratio_at_{f * 100:g}pct"] = r[f"best_at_{f * 100:g}pct"] / target
            r["route_found"] = float(np.mean([str(i).find('"warm_route": true') >= 0 for i in w["info"]]))
            rows.append(r)
    per_map = pd.DataFrame(rows)
    summ = []
    for (p, task, name), g in per_map.groupby(["planner", "task", "configuration"], sort=False):
        s = {"planner": p, "task": task, "configuration": name, "maps": len(g)}
        for f in FRACTIONS:
            s[f"median ratio at {f * 100:g} %"] = float(np.median(g[f"ratio_at_{f * 100:g}pct"]))
        s["maps within 1 % by 1 %"] = int((g["ratio_at_1pct"] <= 1.01).sum())
        s["maps within 1 % by 10 %"] = int((g["ratio_at_10pct"] <= 1.01).sum())
        s["runs with a route"] = float(g["route_found"].mean()) if name != "values" else np.nan
        summ.append(s)
    return per_map, pd.DataFrame(summ)


def main() -> int:
    from rp2b.maps import map_ids
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pairs", type=int, default=3)
    ap.add_argument("--maps", default="all", help="all, or comma-separated ids")
    ap.add_argument("--cache", type=Path, default=ROOT / "results" / "warm_start_runs.parquet")
    ap.add_argument("--out", type=Path, default=ROOT / "studies" / "warm_start.md")
    a = ap.parse_args()
    maps = map_ids() if a.maps == "all" else [m.strip() for m in a.maps.split(",")]
    df = collect(a.pairs, maps, a.cache)
    per_map, summ = analyse(df)
    per_map.to_csv(a.out.with_suffix(".per_map.csv"), index=False)
    summ.to_csv(a.out.with_suffix(".csv"), index=False)
    a.out.write_text("# Warm start at its word\n\nMade by `studies/warm_start.py` "
                     f"({len(set(per_map['map']))} maps, {a.pairs} pairs; ratios are the warm runs' median "
                     "best-so-far over the cold runs' final median cost; docs/qsmode.md, \"Warm start\").\n\n"
                     + summ.to_markdown(index=False, floatfmt=".3f") + "\n\nPer map: "
                     f"[{a.out.with_suffix('.per_map.csv').name}]({a.out.with_suffix('.per_map.csv').name}).\n")
    print(a.out.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
