"""Reading the tidy results table and turning it into problem x algorithm matrices.

The table (``results/<experiment>/runs.parquet``, docs/architecture.md) has one
row per run. The statistics use these columns: ``study``, ``variant``,
``planner``, ``map``, ``category``, ``status``, ``cost``, ``success``,
``n_waypoints``, ``budget``, ``trace_fes``, ``trace_best``, ``path_x``,
``path_y``. Missing optional columns are filled with defaults so that partial
tables (e.g. hand-made ones) still work.

Conventions (docs/statistics.md):
- a run whose ``cost`` is missing (the planner raised before evaluating
  anything, status ``failed``) takes no part in the cost aggregates; it is
  counted in ``n_failed``;
- an unsuccessful run that returned a path (collision, goal not reached) is
  scored with the cost of what it returned (spec: statistics.md);
- an (algorithm, map) cell without any cost is NaN in the matrices; the tests
  state how they treat NaN.
"""
from __future__ import annotations

from pathlib import Path
from typing import Iterable, Sequence

import numpy as np
import pandas as pd

__all__ = [
    "REQUIRED_COLUMNS", "read_runs", "normalise_runs", "main_runs", "study_runs",
    "cost_matrix", "map_categories", "map_order", "cut_point_values", "trace_at", "best_at",
    "AGGREGATES",
]

REQUIRED_COLUMNS = ("planner", "map", "cost")

_DEFAULTS = {
    "experiment": "", "study": "main", "variant": "", "run": 0, "category": "",
    "status": "ok", "error": None, "success": True, "n_waypoints": 0, "budget": 0,
    "reached_goal": True, "collision_free": True,
}

#: Aggregates of cost over runs that the matrices can hold.
AGGREGATES = ("best", "worst", "mean", "median", "std")


def read_runs(path: str | Path) -> pd.DataFrame:
    """Read ``runs.parquet`` (or a CSV with the same columns) and normalise it."""
    path = Path(path)
    if path.suffix.lower() == ".csv":
        df = pd.read_csv(path)
    else:
        df = pd.read_parquet(path)
    return normalise_runs(df)


def normalise_runs(df: pd.DataFrame) -> pd.DataFrame:
    """Check required columns, fill optional ones, coerce types (a copy)."""
    missing = [c for c in REQUIRED_COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"results table lacks required column(s) {missing}; has {list(df.columns)}")
    df = df.copy()
    for c, v in _DEFAULTS.items():
        if c not in df.columns:
            df[c] = v
    df["study"] = df["study"].fillna("main").astype(str).replace("", "main")
    df["variant"] = df["variant"].fillna("").astype(str)
    df["planner"] = df["planner"].astype(str)
    df["map"] = df["map"].astype(str)
    df["category"] = df["category"].fillna("").astype(str)
    df["status"] = df["status"].fillna("ok").astype(str)
    df["cost"] = pd.to_numeric(df["cost"], errors="coerce").astype(float)
    df.loc[~np.isfinite(df["cost"]), "cost"] = np.nan
    df["success"] = df["success"].fillna(False).astype(bool)
    df["n_waypoints"] = pd.to_numeric(df["n_waypoints"], errors="coerce").fillna(0).astype(int)
    df["budget"] = pd.to_numeric(df["budget"], errors="coerce").fillna(0).astype(int)
    return df


def study_runs(df: pd.DataFrame, study: str) -> pd.DataFrame:
    return df[df["study"] == study]


def main_runs(df: pd.DataFrame) -> pd.DataFrame:
    """The main comparison: study ``main`` with the default settings (empty variant)."""
    d = df[df["study"] == "main"]
    if (d["variant"] != "").any() and (d["variant"] == "").any():
        d = d[d["variant"] == ""]
    return d


def _natural_key(s: str):
    import re
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", s)]


def map_order(maps: Iterable[str]) -> list[str]:
    """Map ids in natural order (M1, M2, ..., M10, ...)."""
    return sorted(set(maps), key=_natural_key)


def map_categories(df: pd.DataFrame) -> pd.Series:
    """Category of each map (first value seen), indexed by map id in natural order."""
    s = df.groupby("map")["category"].first()
    return s.reindex(map_order(s.index))


def cost_matrix(df: pd.DataFrame, aggregate: str = "median", algorithms: Sequence[str] | None = None,
                maps: Sequence[str] | None = None, by: str = "planner") -> pd.DataFrame:
    """Maps x algorithms matrix of one aggregate of cost over runs.

    ``aggregate`` is one of :data:`AGGREGATES`. Runs without a cost are left
    out; a cell with no cost at all is NaN. Rows are in natural map order,
    columns in the order of ``algorithms`` (default: sorted names).
    ``by`` names the column that holds the algorithm (``variant`` for studies).
    """
    if aggregate not in AGGREGATES:
        raise ValueError(f"aggregate must be one of {AGGREGATES}, got {aggregate!r}")
    func = {"best": "min", "worst": "max", "mean": "mean", "median": "median", "std": "std"}[aggregate]
    d = df[np.isfinite(df["cost"])] if len(df) else df
    m = d.groupby(["map", by])["cost"].agg(func).unstack(by) if len(d) else pd.DataFrame()
    rows = map_order(df["map"]) if maps is None else list(maps)
    cols = sorted(df[by].unique()) if algorithms is None else list(algorithms)
    m = m.reindex(index=rows, columns=cols)
    m.index.name, m.columns.name = "map", "algorithm"
    return m.astype(float)


def trace_at(trace_fes, trace_best, fes: np.ndarray) -> np.ndarray:
    """Best-so-far at evaluation counts ``fes`` from one run's sampled trace.

    The value at ``f`` is the one recorded at the largest sampled count
    <= ``f`` (the best-so-far is a step function); before the first sample
    the first recorded value is used. An empty trace gives NaN.
    """
    tf = np.asarray(trace_fes if trace_fes is not None else [], dtype=float)
    tb = np.asarray(trace_best if trace_best is not None else [], dtype=float)
    fes = np.asarray(fes, dtype=float)
    if tf.size == 0 or tb.size == 0:
        return np.full(fes.shape, np.nan)
    ok = np.isfinite(tb)
    tf, tb = tf[ok], tb[ok]
    if tf.size == 0:
        return np.full(fes.shape, np.nan)
    order = np.argsort(tf, kind="stable")
    tf, tb = tf[order], np.minimum.accumulate(tb[order])
    idx = np.searchsorted(tf, fes, side="right") - 1
    return tb[np.clip(idx, 0, tf.size - 1)]


def best_at(trace_fes, trace_best, at: int) -> float:
    """One run's best-so-far after ``at`` evaluations: the value logged at the largest count <= ``at``
    (the trace as logged, in increasing counts), NaN before the first logged count. Unlike
    :func:`trace_at` it neither skips non-finite entries nor uses the first value earlier."""
    fes, best = np.asarray(trace_fes, dtype=np.int64), np.asarray(trace_best, dtype=float)
    i = np.searchsorted(fes, at, side="right") - 1
    return float(best[i]) if i >= 0 else np.nan


def cut_point_values(df: pd.DataFrame, fractions: Sequence[float]) -> pd.DataFrame:
    """Per-run best-so-far at fractions of each run's budget.

    Returns one row per run with ``planner, map, run`` and one column per
    fraction (named by the fraction). Runs without a trace give NaN.
    """
    fr = np.asarray(fractions, dtype=float)
    rows = []
    for rec in df[["planner", "map", "run", "budget", "trace_fes", "trace_best"]].itertuples(index=False):
        budget = rec.budget
        if not budget:
            tf = np.asarray(rec.trace_fes if rec.trace_fes is not None else [], dtype=float)
            budget = tf.max() if tf.size else 0
        vals = trace_at(rec.trace_fes, rec.trace_best, np.ceil(fr * budget))
        rows.append((rec.planner, rec.map, rec.run, *vals))
    return pd.DataFrame(rows, columns=["planner", "map", "run", *[float(f) for f in fr]])
