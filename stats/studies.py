"""The studies beyond the main comparison: the Page test on convergence traces
(paper Section 6.2, Fig. 10), the P_rl sensitivity analysis (Section 6.1,
Fig. 9) and cold against warm start."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pandas as pd

from .nonparametric import FriedmanResult, PageResult, friedman, page_trend, wilcoxon_vs_reference
from .tidy import cost_matrix, cut_point_values, map_order

__all__ = ["PAGE_FRACTIONS", "median_traces", "PageConvergence", "page_convergence",
           "parse_variant", "SensitivityResult", "sensitivity", "WarmStartResult", "warm_start"]

#: The paper's N = 19 cut points: 5 %, 10 %, ..., 95 % of the budget.
PAGE_FRACTIONS = tuple(np.round(np.arange(1, 20) * 0.05, 2))


def median_traces(runs: pd.DataFrame, fractions: Sequence[float], algorithms=None, maps=None) -> pd.DataFrame:
    """Median over runs of the best-so-far at each budget fraction.

    Long table: algorithm, map, fraction, median. Runs without a trace are
    ignored; an (algorithm, map) without traces is absent.
    """
    d = runs
    if algorithms is not None:
        d = d[d["planner"].isin(list(algorithms))]
    if maps is not None:
        d = d[d["map"].isin(list(maps))]
    if not len(d):
        return pd.DataFrame(columns=["algorithm", "map", "fraction", "median"])
    cv = cut_point_values(d, fractions)
    long = cv.melt(id_vars=["planner", "map", "run"], var_name="fraction", value_name="value")
    long = long[np.isfinite(long["value"].astype(float))]
    med = long.groupby(["planner", "map", "fraction"])["value"].median().reset_index()
    med.columns = ["algorithm", "map", "fraction", "median"]
    med["fraction"] = med["fraction"].astype(float)
    return med


@dataclass
class PageConvergence:
    """Page test of A - B median best-so-far differences (maps x cut points)."""
    a: str
    b: str
    result: PageResult
    differences: pd.DataFrame  # maps x fractions of median(A) - median(B)
    fractions: tuple
    maps: list

    def summary(self) -> dict:
        r = self.result
        return {"a": self.a, "b": self.b, "L": r.statistic, "pvalue": r.pvalue, "method": r.method,
                "L_decreasing": r.statistic_decreasing, "pvalue_decreasing": r.pvalue_decreasing,
                "direction": r.direction, "alpha": r.alpha, "n_maps": r.n_rows, "n_cut_points": r.n_cols,
                "maps": self.maps, "fractions": list(self.fractions)}


def page_convergence(runs: pd.DataFrame, a: str, b: str, maps: Sequence[str] | None = None,
                     fractions: Sequence[float] = PAGE_FRACTIONS, *, method: str = "auto",
                     alpha: float = 0.05) -> PageConvergence:
    """Page test for the convergence of A against B (Derrac et al. 2014).

    At each cut point (fraction of the budget) take each algorithm's median
    best-so-far over its runs on each map, form A - B, and apply Page's L for
    an increasing trend (rows = maps, columns = cut points in order; ranks
    within each map, mid-ranks for ties). Maps lacking traces of either
    algorithm are left out.
    """
    med = median_traces(runs, fractions, algorithms=[a, b], maps=maps)
    if not len(med):
        raise ValueError(f"no convergence traces for {a!r} and {b!r}")
    piv = med.pivot_table(index=["map", "fraction"], columns="algorithm", values="median")
    for x in (a, b):
        if x not in piv.columns:
            raise ValueError(f"no convergence traces for {x!r}")
    diff = (piv[a] - piv[b]).unstack("fraction")
    diff = diff.reindex(columns=[float(f) for f in fractions])
    diff = diff.reindex(map_order(diff.index)).dropna(how="any")
    res = page_trend(diff.to_numpy(), method=method, alpha=alpha, labels=(a, b))
    return PageConvergence(a, b, res, diff, tuple(float(f) for f in fractions), list(diff.index))


def parse_variant(v: str) -> dict:
    """``"p_rl_init=0.5,p_rl_min=0"`` -> {"p_rl_init": 0.5, "p_rl_min": 0.0}."""
    out = {}
    for part in str(v).split(","):
        if "=" not in part:
            continue
        k, val = part.split("=", 1)
        k, val = k.strip(), val.strip()
        try:
            out[k] = float(val)
        except ValueError:
            out[k] = val
    return out


@dataclass
class SensitivityResult:
    """Friedman over configurations (``variant``) on per-map median costs."""
    friedman: FriedmanResult
    table: pd.DataFrame  # variant, parameters..., sum_rank, mean_rank, rank
    params: list
    planner: str
    best_variant: str


def sensitivity(runs: pd.DataFrame, *, planner: str | None = None, params: Sequence[str] | None = None,
                tie_correction: bool = True, tie_tolerance: float = 0.0,
                tie_decimals: int | None = None) -> SensitivityResult:
    """P_rl sensitivity (paper Section 6.1): the ``sensitivity`` study's runs,
    one configuration per ``variant`` (``key=value`` pairs), Friedman test on
    the maps x configurations matrix of median costs (near-equal medians
    tie as in :func:`stats.nonparametric.rank_within_rows`)."""
    d = runs[runs["study"] == "sensitivity"]
    if planner is not None:
        d = d[d["planner"] == planner]
    if not len(d):
        raise ValueError("no sensitivity runs")
    if planner is None:
        planner = d["planner"].mode().iloc[0]
        d = d[d["planner"] == planner]
    variants = sorted(d["variant"].unique(), key=lambda v: tuple(sorted(parse_variant(v).items(), key=str)))
    mat = cost_matrix(d, "median", algorithms=variants, by="variant")
    fr = friedman(mat, tie_correction=tie_correction, tie_tolerance=tie_tolerance, tie_decimals=tie_decimals)
    t = fr.table().reset_index().rename(columns={"algorithm": "variant"})
    parsed = [parse_variant(v) for v in t["variant"]]
    keys = list(params) if params is not None else []
    if not keys:
        for p in parsed:
            for k in p:
                if k not in keys:
                    keys.append(k)
    for k in keys:
        t.insert(1 + keys.index(k), k, [p.get(k, np.nan) for p in parsed])
    best = t.loc[t["mean_rank"].idxmin(), "variant"]
    return SensitivityResult(fr, t, keys, planner, best)


@dataclass
class WarmStartResult:
    """Cold against warm start: per-map aggregates and a Wilcoxon test per planner
    (reference ``warm``, pairing per-map mean costs)."""
    table: pd.DataFrame  # planner, map, category, variant, n_runs, mean, median, best
    tests: pd.DataFrame  # planner, plus, equal, minus, r_plus, r_minus, pvalue, ...


def warm_start(runs: pd.DataFrame, *, tolerance: float = 1e-4, method: str = "approx",
               alpha: float = 0.05) -> WarmStartResult:
    d = runs[runs["study"] == "warm_start"]
    if not len(d):
        raise ValueError("no warm_start runs")
    dd = d[np.isfinite(d["cost"])]
    agg = dd.groupby(["planner", "map", "variant"]).agg(
        n_runs=("cost", "size"), mean=("cost", "mean"), median=("cost", "median"), best=("cost", "min")
    ).reset_index()
    cats = d.groupby("map")["category"].first()
    agg.insert(2, "category", agg["map"].map(cats))
    tests = []
    for p, g in d.groupby("planner"):
        mat = cost_matrix(g, "mean", by="variant")
        if not {"cold", "warm"} <= set(mat.columns):
            continue
        w = wilcoxon_vs_reference(mat[["warm", "cold"]], "warm", tolerance=tolerance, method=method, alpha=alpha)
        row = w.table.loc["cold"].to_dict()
        row["planner"] = p
        tests.append(row)
    tests = pd.DataFrame(tests)
    if len(tests):
        tests = tests[["planner"] + [c for c in tests.columns if c != "planner"]]
    return WarmStartResult(agg, tests)
