"""Aggregate run records into the tidy results table (one row per run).

The schema is documented in docs/architecture.md: scalar fields of the
record as columns, ``settings``/``versions``/``info`` as JSON strings, the
trace and the path as list columns (``trace_fes``, ``trace_best``,
``path_x``, ``path_y``). Written as Parquet.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable

import pandas as pd

__all__ = ["records_to_frame", "aggregate_files", "SCALAR_COLUMNS"]

SCALAR_COLUMNS = [
    "experiment", "study", "variant", "run", "planner", "family", "kind", "map", "category", "seed",
    "status", "error", "settings_digest", "budget", "budget_scale", "fes_used", "reward_queries",
    "iterations", "wall_time", "cost", "length", "violation", "collision_free", "reached_goal",
    "success", "n_path_points", "n_waypoints",
]


def _row(rec: dict) -> dict:
    row = {k: rec.get(k) for k in SCALAR_COLUMNS}
    row["study"] = row["study"] or "main"
    row["variant"] = row["variant"] or ""
    row["experiment"] = row["experiment"] or ""
    for k in ("settings", "versions", "cost_options"):
        row[k] = json.dumps(rec.get(k) or {}, sort_keys=True)
    info = {k: v for k, v in (rec.get("info") or {}).items() if k != "traceback"}
    row["info"] = json.dumps(info, sort_keys=True, default=str)
    row["trace_fes"] = [int(x) for x in rec.get("trace_fes") or []]
    row["trace_best"] = [float("nan") if x is None else float(x) for x in rec.get("trace_best") or []]
    path = rec.get("path") or []
    row["path_x"] = [float(p[0]) for p in path]
    row["path_y"] = [float(p[1]) for p in path]
    return row


def records_to_frame(records: Iterable[dict]) -> pd.DataFrame:
    df = pd.DataFrame([_row(r) for r in records])
    if df.empty:
        return df
    for c in ("cost", "length", "violation", "wall_time", "budget_scale"):
        df[c] = pd.to_numeric(df[c], errors="coerce").astype(float)
    for c in ("run", "seed", "budget", "fes_used", "reward_queries", "iterations", "n_path_points", "n_waypoints"):
        df[c] = pd.to_numeric(df[c], errors="coerce").fillna(0).astype("int64")
    for c in ("collision_free", "reached_goal", "success"):
        df[c] = df[c].fillna(False).astype(bool)
    return df


def finished_records(folder: str | Path) -> pd.DataFrame:
    """The tidy rows of every finished run record under ``folder`` (``**/run*.json``, in name
    order); a record still being written (not yet valid JSON) is skipped."""
    records = []
    for f in sorted(Path(folder).rglob("run*.json")):
        try:
            records.append(json.loads(f.read_text()))
        except json.JSONDecodeError:
            continue
    return records_to_frame(records)


def aggregate_files(files: Iterable[str | Path], out: str | Path) -> pd.DataFrame:
    records: list[dict] = []
    for f in files:
        data = json.loads(Path(f).read_text())
        records.extend(data if isinstance(data, list) else [data])
    df = records_to_frame(records)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    df.to_parquet(tmp, index=False)
    tmp.replace(out)
    return df
