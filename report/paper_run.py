"""The paper experiment's tables beside the paper's: what docs/paper_run.md is made from.

From a finished experiment's tidy table (the paper run, 30 runs per planner and map) it writes,
into one folder (``docs/paper_run/`` for the paper run), small CSV files and one Markdown page of
tables (``tables.md``):

- ``table2.csv`` / ``table4.csv``: per algorithm of the metaheuristic / classical suite, our
  Friedman mean rank and rank, SNE-SR score and rank at all runs, the same from the first 3 runs
  (runs 0-2 have the seeds of the 3-run full-budget experiment, config/full.yaml), and the paper's;
- ``tau.csv``: Kendall's tau-b of each ranking against the paper's, for every tie rule
  (exact, the 1e-8 tolerance, 4 decimals, both), at all runs and at 3, with the standard
  baselines and, where the paper-like variants' runs are given, with them in place of their
  planners (docs/fidelity.md);
- ``table3.csv``: per classical planner and map, success rate and waypoints of the best path,
  ours and the paper's;
- ``medians.csv``: the medians the paper prints in its text (M1, M16, M22, M24, M49) beside ours;
- ``summary.json``: run counts, failed runs, the experiment and its commit.

    python -m report paper-run RUNS.parquet --out docs/paper_run [--paper-like VARIANTS.parquet ...]
"""
from __future__ import annotations

import json
from pathlib import Path
import numpy as np
import pandas as pd

from stats.pipeline import suite_statistics
from stats.suites import CLASSICAL, METAHEURISTICS
from stats.descriptive import success_waypoints, success_waypoints_wide
from stats.tidy import main_runs

from .paper import paper_medians, paper_table, paper_table3, ranking_agreement

__all__ = ["TIE_RULES", "paper_run_tables", "write_paper_run"]

#: The tie rules of docs/fidelity.md#ties: (label, tie_tolerance, tie_decimals).
TIE_RULES = (("exact", 0.0, None), ("1e-8 (default)", 1e-8, None), ("4 decimals", 0.0, 4),
             ("4 decimals and 1e-8", 1e-8, 4))
SUITES = {"metaheuristics": (METAHEURISTICS, "table2"), "classical": (CLASSICAL, "table4")}
RANK_COLUMNS = ["friedman_mean_rank", "friedman_rank", "sne_sr_score", "sne_sr_rank"]


def _ranking(main: pd.DataFrame, algorithms, tol: float = 1e-8, dec=None) -> pd.DataFrame:
    s = suite_statistics(main, list(algorithms), None, tie_tolerance=tol, tie_decimals=dec)
    return s["ranking"]


def _substitute(main: pd.DataFrame, variants: pd.DataFrame | None) -> pd.DataFrame:
    """``main`` with each planner that has variant runs replaced by them (on the same maps and runs)."""
    if variants is None or not len(variants):
        return main
    v = variants.copy()
    v["study"] = "main"
    return pd.concat([main[~main["planner"].isin(set(v["planner"]))], v], ignore_index=True)


def paper_run_tables(runs: pd.DataFrame, paper_like: pd.DataFrame | None = None,
                     first_runs: int = 3) -> dict:
    main = main_runs(runs)
    n_runs = int(main.groupby(["planner", "map"])["run"].nunique().median()) if len(main) else 0
    early = main[main["run"] < first_runs]
    out: dict = {"n_runs": n_runs}
    taus = []
    for suite, (algs, table) in SUITES.items():
        paper = paper_table(table)
        present = [a for a in algs if a in set(main["planner"])]
        if len(present) < 3:
            continue
        ours = _ranking(main, present)
        three = _ranking(early, present)
        t = ours.set_index("algorithm")[RANK_COLUMNS]
        t = t.join(three.set_index("algorithm")[RANK_COLUMNS].add_suffix("_3runs"))
        p = paper.set_index("algorithm")[RANK_COLUMNS].add_suffix("_paper")
        t = t.join(p, how="left")
        t["friedman_rank_change_3_to_all"] = t["friedman_rank"] - t["friedman_rank_3runs"]
        t["sne_sr_rank_change_3_to_all"] = t["sne_sr_rank"] - t["sne_sr_rank_3runs"]
        out[suite] = t.reset_index().sort_values("friedman_rank").reset_index(drop=True)
        sets = [("standard", main)]
        if paper_like is not None and paper_like["planner"].isin(present).any():
            # the paper-like readings of this suite's planners in their places (the other suite's
            # readings replace planners this ranking does not hold)
            sets.append(("paper-like", _substitute(main, paper_like)))
        for setting, d in sets:
            for label, tol, dec in TIE_RULES:
                for which, dd in ((f"{n_runs}", d), (f"{first_runs}", d[d["run"] < first_runs])):
                    agr = ranking_agreement(_ranking(dd, present, tol, dec), paper)
                    for col in ("friedman_rank", "sne_sr_rank"):
                        a = agr.get(col, {})
                        taus.append({"suite": suite, "ranking": col, "settings": setting, "tie_rule": label,
                                     "runs": int(which), "tau": a.get("tau"), "pvalue": a.get("pvalue"),
                                     "n": a.get("n")})
    out["tau"] = pd.DataFrame(taus)
    # Table 3: success rate and waypoints per classical planner and map
    sw = success_waypoints(main)
    algs3 = [a for a in CLASSICAL if a in set(main["planner"])]
    if algs3:
        ours3 = success_waypoints_wide(sw, algs3)
        p3 = paper_table3()
        out["table3"] = ours3.merge(p3, on="map", how="left", suffixes=("", "_paper"))
    # the medians the paper prints
    med = main[main["status"] == "ok"].groupby(["planner", "map"])["cost"].median().rename("ours").reset_index()
    pm = paper_medians().rename(columns={"algorithm": "planner", "median": "paper"})
    m = pm.merge(med, on=["planner", "map"], how="left")
    m["relative_difference_pct"] = 100 * (m["ours"] - m["paper"]) / m["paper"]
    out["medians"] = m[["map", "planner", "paper", "ours", "relative_difference_pct", "source"]]
    out["summary"] = {"runs": int(len(runs)), "main_runs": int(len(main)),
                      "failed_runs": int((runs["status"] != "ok").sum()),
                      "runs_per_planner_and_map": n_runs,
                      "planners": sorted(main["planner"].unique()),
                      "studies": {k: int(v) for k, v in runs["study"].value_counts().items()},
                      "experiment": sorted(set(runs["experiment"]))}
    return out


def _md(df: pd.DataFrame, floatfmt: str = "{:.4g}") -> str:
    def cell(v):
        if v is None or (isinstance(v, float) and not np.isfinite(v)):
            return ""
        if isinstance(v, (float, np.floating)):
            return str(int(v)) if float(v).is_integer() and abs(v) < 1e6 else floatfmt.format(v)
        return str(v)
    head = "| " + " | ".join(map(str, df.columns)) + " |"
    sep = "|" + "---|" * len(df.columns)
    rows = ["| " + " | ".join(cell(v) for v in r) + " |" for r in df.itertuples(index=False)]
    return "\n".join([head, sep, *rows])


def write_paper_run(runs: pd.DataFrame, out: str | Path, paper_like: pd.DataFrame | None = None,
                    note: str = "") -> dict:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t = paper_run_tables(runs, paper_like)
    parts = [f"# Paper-scale tables ({t['n_runs']} runs per planner and map)", "",
             "Generated by `python -m report paper-run` (report/paper_run.py); docs/paper_run.md discusses "
             "them." + (f" {note}" if note else ""), ""]
    for suite, title in (("metaheuristics", "Table 2 (metaheuristics)"), ("classical", "Table 4 (classical)")):
        if suite in t:
            t[suite].to_csv(out / f"table{2 if suite == 'metaheuristics' else 4}.csv", index=False)
            cols = ["algorithm", "friedman_mean_rank", "friedman_rank", "friedman_rank_3runs", "friedman_rank_paper",
                    "sne_sr_score", "sne_sr_rank", "sne_sr_rank_3runs", "sne_sr_rank_paper"]
            parts += [f"## {title}", "", _md(t[suite][cols]), ""]
    if len(t["tau"]):
        t["tau"].to_csv(out / "tau.csv", index=False)
        piv = t["tau"].pivot_table(index=["suite", "settings", "tie_rule"], columns=["ranking", "runs"],
                                   values="tau").reset_index()
        piv.columns = [" ".join(str(x) for x in c if str(x)) if isinstance(c, tuple) else c for c in piv.columns]
        parts += ["## Kendall's tau against the paper", "", _md(piv, "{:.3f}"), ""]
    if "table3" in t:
        t["table3"].to_csv(out / "table3.csv", index=False)
    t["medians"].to_csv(out / "medians.csv", index=False)
    parts += ["## The medians the paper prints", "", _md(t["medians"]), ""]
    (out / "summary.json").write_text(json.dumps(t["summary"], indent=1) + "\n")
    (out / "tables.md").write_text("\n".join(parts))
    return t


def main(args) -> int:
    from stats.tidy import read_runs
    runs = read_runs(args.runs)
    pl = pd.concat([read_runs(p) for p in args.paper_like]) if args.paper_like else None
    if pl is None and "study" in runs and (runs["study"] == "fidelity").any():
        # the experiment's own fidelity study (config studies.fidelity): its paper-like readings
        from rp2b.registry import REGISTRY, load_all
        load_all()
        like = [n for n, c in REGISTRY.items() if "paper-like" in c.studies]
        pl = runs[(runs["study"] == "fidelity") & runs["variant"].isin(like)]
        pl = pl if len(pl) else None
    write_paper_run(runs, args.out, pl, note=args.note or "")
    print(f"{args.out}: tables.md, table2.csv, table4.csv, tau.csv, table3.csv, medians.csv, summary.json")
    return 0


def add_arguments(sp) -> None:
    sp.add_argument("runs", help="the experiment's tidy table (runs.parquet)")
    sp.add_argument("--out", required=True)
    sp.add_argument("--paper-like", nargs="*", default=[],
                    help="tidy tables of the paper-like variants (default: the experiment's own fidelity "
                         "study's paper-like readings, if it ran one)")
    sp.add_argument("--note", help="a sentence for the page's header (the commit, the machine)")
