"""Readings of the classical planners against the paper's Tables 3 and 4 (docs/classical.md, "Readings").

Each reading is a registered variant of one classical planner (baselines/classical/readings.py).
Every reading and every planner of Table 4 runs on the 50 maps with runs 0-2 of the full experiment
(seeds ``derive_seed(2025, planner, map, run)``, the full budget; QSMODE and DQSMODE are taken from a
paper run's records where there, else run). Then, as the fidelity study does for Table 2, each
reading is put in its planner's place in Table 4's ranking, alone and with the paper-like set
together (stats.fidelity.substituted_rankings), and Kendall's tau with the paper's Friedman and
SNE-SR ranks is computed (report.paper.ranking_agreement); beside it, Table 3's agreement per
reading: maps where success agrees, and the mean |ours - paper| best number of waypoints.

    python studies/classical_readings.py [--runs 3] [--records results/paper/runs]
        [--cache results/classical_readings_runs.parquet] [--out studies/classical_readings.md]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import pandas as pd  # noqa: E402

BASE_SEED = 2025
PLANNERS = ["A*", "Dijkstra", "RRT", "RRT*", "APF", "DWA", "QSMODE", "DQSMODE"]
#: other sets measured beside the registered paper-like one (docs/classical.md, "Readings")
OTHER_SETS = {"set: raw tree paths + manhattan": ["RRT-raw", "RRT*-raw", "A*-manhattan"],
              "set: rope shortcut + manhattan (Table 3's waypoints)": ["RRT-rope-shortcut", "RRT*-rope-shortcut",
                                                                      "A*-manhattan"]}


def _records(folder: Path | None, planner: str, m: str, run: int) -> dict | None:
    if folder is None:
        return None
    slug = planner.replace("*", "star")
    f = folder / "main" / slug / m / f"run{run}.json"
    try:
        return json.loads(f.read_text())
    except (OSError, json.JSONDecodeError):
        return None


def collect(runs: int, records: Path | None, cache: Path) -> pd.DataFrame:
    """The runs of every planner of Table 4 (study main) and every classical reading (study fidelity)."""
    from rp2b.aggregate import records_to_frame
    from rp2b.maps import map_ids
    from rp2b.registry import REGISTRY, load_all
    from rp2b.runner import derive_seed, run
    load_all()
    readings = {n: c for n, c in REGISTRY.items() if "fidelity" in c.studies and c.family == "classical"}
    have = pd.read_parquet(cache) if cache.exists() else pd.DataFrame()
    done = set(zip(have["study"], have["variant"], have["planner"], have["map"], have["run"])) if len(have) else set()
    new, t0 = [], time.perf_counter()
    todo = [("main", "", p, p, {}) for p in PLANNERS] + \
           [("fidelity", n, c.variant_of, n, dict(c.variant_settings)) for n, c in readings.items()]
    for study, variant, planner, seed_name, settings in todo:
        for m in map_ids():
            for i in range(runs):
                if (study, variant, planner, m, i) in done:
                    continue
                seed = derive_seed(BASE_SEED, planner, m, i)   # a reading runs with its planner's seeds
                rec = _records(records, planner, m, i) if study == "main" else None
                if rec is None or rec.get("seed") != seed:
                    rec = run(planner, m, seed, settings=settings).to_dict()
                rec.update({"experiment": "classical-readings", "study": study, "variant": variant, "run": i})
                new.append(rec)
        print(f"{study} {variant or planner}: done ({time.perf_counter() - t0:.0f} s)", file=sys.stderr, flush=True)
        if new:
            have = pd.concat([have, records_to_frame(new)], ignore_index=True) if len(have) else records_to_frame(new)
            new = []
            have.to_parquet(cache, index=False)
    return have


def analyse(df: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    from report.paper import paper_table, paper_table3, ranking_agreement
    from rp2b.registry import REGISTRY
    from stats.descriptive import success_waypoints
    from stats.fidelity import substituted_rankings
    main = df[df["study"] == "main"]
    readings = {n: REGISTRY[n].variant_of for n in sorted(set(df.loc[df["study"] == "fidelity", "variant"]))}
    combination = [n for n in readings if "paper-like" in REGISTRY[n].studies]
    rk = substituted_rankings(main, df, PLANNERS, readings, combination)
    for label, names in OTHER_SETS.items():
        if all(n in readings for n in names):
            other = substituted_rankings(main, df, PLANNERS, {n: readings[n] for n in names}, names)
            rk = pd.concat([rk, other[other["setting"] == "paper-like"].assign(setting=label)], ignore_index=True)
    paper = paper_table("table4")
    taus = []
    for setting, g in rk.groupby("setting", sort=False):
        agr = ranking_agreement(g, paper)
        row = {"setting": setting, "replaced": g["replaced"].iloc[0]}
        for col in ("friedman_rank", "sne_sr_rank"):
            row[f"{col}_tau"] = agr.get(col, {}).get("tau")
        row["ranks (Friedman)"] = ", ".join(f"{a} {int(r)}" for a, r in
                                            g.sort_values("friedman_rank")[["algorithm", "friedman_rank"]].values)
        taus.append(row)
    # Table 3: success agreement and the waypoint gap of each reading, beside its planner's default
    p3 = paper_table3()
    rows = []
    for label, planner, d in [(p, p, main[main["planner"] == p]) for p in PLANNERS[:6]] + \
            [(n, readings[n], df[(df["study"] == "fidelity") & (df["variant"] == n)]) for n in readings]:
        sw = success_waypoints(d.assign(study="main", variant=""), [planner])
        sr_p, wp_p = f"{planner}_success_rate", f"{planner}_best_waypoints"
        sw = sw.merge(p3[["map", sr_p, wp_p]], on="map", how="left")
        both = (sw["success_rate"] > 0) == (sw[sr_p] > 0)
        solved = (sw["success_rate"] > 0) & (sw[sr_p] > 0) & (sw[wp_p] > 0)
        rows.append({"reading": label, "planner": planner, "success agrees on": int(both.sum()),
                     "mean best wp": float(sw.loc[sw["success_rate"] > 0, "best_waypoints"].mean()),
                     "mean |ours - paper| wp": float((sw.loc[solved, "best_waypoints"] - sw.loc[solved, wp_p]).abs().mean()),
                     "mean median cost": float(d.groupby("map")["cost"].median().mean())})
    return pd.DataFrame(taus), pd.DataFrame(rows)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--records", type=Path, default=None, help="a paper run's runs/ folder (QSMODE, DQSMODE)")
    ap.add_argument("--cache", type=Path, default=ROOT / "results" / "classical_readings_runs.parquet")
    ap.add_argument("--out", type=Path, default=ROOT / "studies" / "classical_readings.md")
    a = ap.parse_args()
    df = collect(a.runs, a.records, a.cache)
    taus, t3 = analyse(df)
    taus.to_csv(a.out.with_suffix(".tau.csv"), index=False)
    t3.to_csv(a.out.with_suffix(".table3.csv"), index=False)
    fmt = lambda t: t.to_markdown(index=False, floatfmt=".3f")  # noqa: E731
    a.out.write_text("# Classical readings against Tables 3 and 4\n\nMade by `studies/classical_readings.py` "
                     f"({a.runs} runs per planner and map, the full budget).\n\n## Table 4: Kendall's tau\n\n"
                     + fmt(taus) + "\n\n## Table 3: success and waypoints\n\n" + fmt(t3) + "\n")
    print(a.out.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
