"""What the RL part adds: the ``rl`` study (configurations on common seeds) and warm against cold.

Per configuration (the runs' ``variant`` in study ``rl``; studies/study_rl.md):

- ``goal_share``: the share of iterations whose rollout reached the goal,
  among the iterations in which the population held a collision-free path
  (pooled over runs and maps: sum of ``rl_goal_iterations`` / sum of
  ``rl_feasible_iterations`` of the records' ``info``); ``maps_at_80`` the
  number of maps whose pooled share is at least 0.8;
- ``rl_paths`` and ``rl_accepted`` per run (rollouts that reached the goal,
  and their paths that replaced the worst individual);
- final cost against the reference (MODE): Wilcoxon signed-rank test over the
  maps on per-map median costs (+ the configuration better, - worse,
  ``tolerance`` = ties), p-values Holm-corrected over the configurations;
- Page's test against the reference on the convergence traces
  (:func:`stats.studies.page_convergence` of configuration - reference:
  ``page_p`` for an increasing trend, the configuration converging faster;
  ``page_p_decreasing`` for the reference converging faster).

Warm against cold (the ``warm_start`` study): per map the median best-so-far
at 1 %, 5 % and 10 % of the budget, cold and warm, and the evaluations each
needs to come within 1 % of the cold runs' median final cost.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pandas as pd

from .nonparametric import wilcoxon_vs_reference
from .studies import PAGE_FRACTIONS, page_convergence
from .tidy import best_at, cost_matrix, map_order

__all__ = ["RLStudyResult", "rl_study", "warm_cold", "holm", "WARM_FRACTIONS", "info_column",
           "rl_configurations", "RL_SETTING_KEYS"]

#: The settings that make up an RL configuration (planners/qsmode.py: RL_LITERAL, RL_LEARNING).
RL_SETTING_KEYS = ("mode2_transitions", "chain_paths", "q_init", "update_order", "rollout_rule", "reward_table")
_LEARNING = {"mode2_transitions": "cells", "chain_paths": "collision_free", "q_init": "pessimistic",
             "update_order": "backward", "rollout_rule": "no_revisit", "reward_table": True}
_LITERAL = {"mode2_transitions": "waypoints", "q_init": "zero", "update_order": "forward", "rollout_rule": "stay",
            "reward_table": False}


def rl_configurations(runs: pd.DataFrame, planners=("QSMODE", "DQSMODE")) -> dict:
    """Which RL configuration produced each planner's main-study runs, from the records' settings:
    {planner: "learning" | "literal" | "custom: k=v, ..."}."""
    out = {}
    if "settings" not in runs.columns:
        return out
    d = runs[runs["study"] == "main"]
    for p in planners:
        g = d[d["planner"] == p]
        if not len(g):
            continue
        try:
            st = g["settings"].iloc[0]
            st = json.loads(st) if isinstance(st, str) else dict(st)
        except (TypeError, ValueError):
            continue
        rl = {k: st[k] for k in RL_SETTING_KEYS if k in st}
        if not rl:
            out[p] = "literal"          # records from before the setting existed
        elif rl == _LEARNING:
            out[p] = "learning"
        elif all(rl.get(k) == v for k, v in _LITERAL.items()):
            out[p] = "literal"
        else:
            out[p] = "custom: " + ", ".join(f"{k}={v}" for k, v in rl.items())
    return out

#: Budget fractions of the warm-against-cold comparison.
WARM_FRACTIONS = (0.001, 0.01, 0.05, 0.10)


def holm(pvalues: Sequence[float]) -> np.ndarray:
    """Holm's step-down adjusted p-values (NaN stays NaN)."""
    p = np.asarray(pvalues, dtype=float)
    out = np.full(p.shape, np.nan)
    ok = np.flatnonzero(np.isfinite(p))
    if not ok.size:
        return out
    order = ok[np.argsort(p[ok], kind="stable")]
    m = len(order)
    running = 0.0
    for i, j in enumerate(order):
        running = max(running, min(1.0, (m - i) * p[j]))
        out[j] = running
    return out


def info_column(runs: pd.DataFrame, key: str) -> pd.Series:
    """One numeric field of the records' ``info`` (JSON strings or dicts), NaN where absent."""
    def get(v):
        if isinstance(v, str):
            try:
                v = json.loads(v)
            except ValueError:
                return np.nan
        if not isinstance(v, dict):
            return np.nan
        x = v.get(key)
        return float(x) if isinstance(x, (int, float)) and not isinstance(x, bool) else np.nan
    if "info" not in runs.columns:
        return pd.Series(np.nan, index=runs.index)
    return runs["info"].map(get).astype(float)


@dataclass
class RLStudyResult:
    table: pd.DataFrame        # one row per configuration
    per_map: pd.DataFrame      # configuration, map, category, goal share, accepted, median cost
    signs: pd.DataFrame        # maps x configurations: +1 better than the reference, -1 worse, 0 tie
    reference: str


def rl_study(runs: pd.DataFrame, *, reference: str = "MODE", configurations: Sequence[str] | None = None,
             tolerance: float = 1e-4, method: str = "approx", alpha: float = 0.05,
             fractions: Sequence[float] = PAGE_FRACTIONS) -> RLStudyResult:
    d = runs[runs["study"] == "rl"].copy()
    if not len(d):
        raise ValueError("no runs of the rl study")
    confs = list(configurations) if configurations else list(dict.fromkeys(d["variant"]))
    confs = [c for c in confs if c in set(d["variant"])]
    if reference not in confs:
        raise ValueError(f"rl study: the reference {reference!r} has no runs")
    d["goal_it"] = info_column(d, "rl_goal_iterations")
    d["feas_it"] = info_column(d, "rl_feasible_iterations")
    d["rl_paths"] = info_column(d, "rl_paths")
    d["rl_accepted"] = info_column(d, "rl_accepted")
    ok = d[np.isfinite(d["cost"])]
    cats = d.groupby("map")["category"].first()
    g = ok.groupby(["variant", "map"])
    per_map = g.agg(runs=("cost", "size"), median_cost=("cost", "median"), goal_it=("goal_it", "sum"),
                    feas_it=("feas_it", "sum"), rl_paths=("rl_paths", "mean"),
                    rl_accepted=("rl_accepted", "mean")).reset_index()
    # a configuration without an RL part has no share (its info lacks the counters)
    has = g["feas_it"].count().reset_index(drop=True) > 0
    per_map["goal_share"] = np.where(has & (per_map["feas_it"] > 0), per_map["goal_it"] / per_map["feas_it"],
                                     np.nan)
    per_map.insert(2, "category", per_map["map"].map(cats))
    per_map = per_map.rename(columns={"variant": "configuration"})
    per_map["order"] = per_map["map"].map({m: i for i, m in enumerate(map_order(per_map["map"]))})
    per_map = per_map.sort_values(["configuration", "order"]).drop(columns="order").reset_index(drop=True)

    # each configuration against the reference on the (map, run) pairs both have: a configuration may
    # run on fewer maps or runs (the single-setting ablations), and the seeds are common
    mat = cost_matrix(ok, "median", algorithms=confs, by="variant")
    others = [c for c in confs if c != reference]
    ref_ok = ok[ok["variant"] == reference]
    ref_keys = set(zip(ref_ok["map"], ref_ok["run"]))
    wt_rows, sign_cols, paired = {}, {}, {}
    for c in others:
        c_ok = ok[ok["variant"] == c]
        keys = ref_keys & set(zip(c_ok["map"], c_ok["run"]))
        sub = pd.concat([x[[k in keys for k in zip(x["map"], x["run"])]] for x in (ref_ok, c_ok)])
        paired[c] = sub
        mc = cost_matrix(sub, "median", algorithms=[reference, c], by="variant").dropna(how="any")
        if not len(mc):
            continue
        w = wilcoxon_vs_reference(mc, reference, tolerance=tolerance, method=method, alpha=alpha)
        wt_rows[c] = w.table.loc[c]
        # the configuration's view: + where it is better than the reference
        sign_cols[c] = w.signs[c].map({"+": "-", "-": "+"}).fillna(w.signs[c])
    signs = pd.DataFrame(sign_cols, columns=others).reindex(mat.index)
    wt = pd.DataFrame(wt_rows).T
    rows = []
    for c in confs:
        pm = per_map[per_map["configuration"] == c]
        r = {"configuration": c, "planner": d.loc[d["variant"] == c, "planner"].iloc[0],
             "maps": int(pm["map"].nunique()), "runs": int((d["variant"] == c).sum())}
        feas, goal = pm["feas_it"].sum(), pm["goal_it"].sum()
        has_rl = bool(pm["goal_share"].notna().any())
        r["goal_share"] = float(goal / feas) if has_rl and feas > 0 else np.nan
        r["maps_at_80"] = int((pm["goal_share"] >= 0.8).sum()) if has_rl else np.nan
        r["rl_paths_per_run"] = float(d.loc[d["variant"] == c, "rl_paths"].mean()) if has_rl else np.nan
        r["rl_accepted_per_run"] = float(d.loc[d["variant"] == c, "rl_accepted"].mean()) if has_rl else np.nan
        r["median_of_map_medians"] = float(mat[c].dropna().median()) if c in mat.columns else np.nan
        if c != reference and c in wt.index:
            row = wt.loc[c]
            # wilcoxon_vs_reference counts from the reference's side: its "minus" maps are where c is better
            r["better"], r["equal"], r["worse"] = int(row["minus"]), int(row["equal"]), int(row["plus"])
            r["wilcoxon_p"] = float(row["pvalue"])
            try:
                pt = paired[c].copy()
                pt["planner"] = pt["variant"]
                pc = page_convergence(pt, c, reference, fractions=fractions, alpha=alpha)
                r["page_L"], r["page_p"] = float(pc.result.statistic), float(pc.result.pvalue)
                r["page_p_decreasing"] = float(pc.result.pvalue_decreasing)
                r["page_direction"] = pc.result.direction
            except ValueError:
                r["page_L"] = r["page_p"] = r["page_p_decreasing"] = np.nan
                r["page_direction"] = ""
        rows.append(r)
    table = pd.DataFrame(rows)
    if "wilcoxon_p" in table.columns:
        table["wilcoxon_p_holm"] = holm(table["wilcoxon_p"].to_numpy())
    return RLStudyResult(table, per_map, signs, reference)


def warm_cold(runs: pd.DataFrame, *, planner=None,
              fractions: Sequence[float] = WARM_FRACTIONS, within: float = 0.01) -> pd.DataFrame:
    """Per map: median best-so-far at the budget ``fractions``, cold and warm, and the evaluations
    needed to come within ``within`` of the cold runs' median final cost (median over runs; NaN for
    a run that never gets there)."""
    d = runs[(runs["study"] == "warm_start") & runs["variant"].isin(["cold", "warm"])]
    if planner is not None:     # a name or a list of names
        d = d[d["planner"].isin([planner] if isinstance(planner, str) else list(planner))]
    d = d[d["trace_fes"].map(lambda v: v is not None and len(v) > 0)]
    if not len(d):
        raise ValueError("no warm_start runs with traces")
    rows = []
    for (p, m), g in d.groupby(["planner", "map"]):
        cold = g[g["variant"] == "cold"]
        if not len(cold) or not (g["variant"] == "warm").any():
            continue
        target = float(np.median(cold["cost"])) * (1 + within)
        budget = int(g["budget"].iloc[0])
        row = {"planner": p, "map": m, "category": g["category"].iloc[0], "budget": budget,
               "cold_final_median": float(np.median(cold["cost"]))}
        for v in ("cold", "warm"):
            gv = g[g["variant"] == v]
            for f in fractions:
                at = int(np.ceil(f * budget))
                vals = [best_at(fe, b, at) for fe, b in zip(gv["trace_fes"], gv["trace_best"])]
                row[f"{v}_best_at_{100 * f:g}pct"] = float(np.nanmedian(vals))
            hit = [_first_within(fe, b, target) for fe, b in zip(gv["trace_fes"], gv["trace_best"])]
            row[f"{v}_fes_to_within_1pct"] = float(np.median(hit)) if np.all(np.isfinite(hit)) else \
                (float(np.nanmedian(hit)) if np.any(np.isfinite(hit)) else np.nan)
            row[f"{v}_runs_within_1pct"] = int(np.isfinite(hit).sum())
            row[f"{v}_runs"] = int(len(gv))
        rows.append(row)
    out = pd.DataFrame(rows)
    if len(out):
        out["order"] = out["map"].map({m: i for i, m in enumerate(map_order(out["map"]))})
        out = out.sort_values(["planner", "order"]).drop(columns="order").reset_index(drop=True)
    return out


def _first_within(fes, best, target: float) -> float:
    """First logged evaluation count whose best-so-far is at most ``target`` (the trace is logged
    every 1 % of the budget and on a log grid, so this is an upper bound at that resolution)."""
    fes, best = np.asarray(fes, dtype=np.int64), np.asarray(best, dtype=float)
    hit = np.flatnonzero(best <= target)
    return float(fes[hit[0]]) if hit.size else np.nan
