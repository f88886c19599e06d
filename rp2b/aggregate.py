"""Aggregate run records into the tidy results table (one row per run).

The schema is documented in docs/architecture.md: scalar fields of the
record as columns, ``settings``/``versions``/``info`` as JSON strings, the
trace and the path as list columns (``trace_fes``, ``trace_best``,
``path_x``, ``path_y``). Written as Parquet.
"""
from __future__ import annotations

import json
import shlex
from pathlib import Path
from typing import Iterable

import pandas as pd

__all__ = ["records_to_frame", "aggregate_files", "read_job_output", "JobOutputError", "SCALAR_COLUMNS",
           "median_run"]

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


def median_run(g: pd.DataFrame):
    """The run of ``g`` (rows of one planner on one map) whose cost is the median among the runs
    with a finite cost and a path (the lower median for an even count; ties in the order of ``g``),
    or None: the run the path figures draw, and whose path an archive keeps."""
    import numpy as np
    g = g[np.isfinite(g["cost"].to_numpy(dtype=float)) & g["path_x"].map(lambda v: v is not None and len(v) > 0)]
    if not len(g):
        return None
    g = g.sort_values("cost", kind="stable")
    return g.iloc[(len(g) - 1) // 2]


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


class JobOutputError(ValueError):
    """A job output that is not a list of run records (truncated, damaged, or not a job's output)."""

    def __init__(self, path: str | Path, problem: str) -> None:
        self.path, self.problem = Path(path), problem
        super().__init__(
            f"{path}: {problem}. The job output is truncated or damaged (a full disk, a killed copy?). "
            f"Delete it and run the experiment again (rm {shlex.quote(str(path))}, then the same "
            f"reproduce.sh or snakemake command): the pipeline redoes that job, reading its finished runs "
            f"back from their per-run records (a damaged record is run again); nothing else is redone.")


#: The fields every run record has (rp2b.result.RunResult), checked when a job output is read.
REQUIRED_FIELDS = ("planner", "map", "seed", "status")


def read_job_output(path: str | Path) -> list[dict]:
    """The run records of one job output (``jobs/<study>/<name>/<chunk>.json``: a JSON list of run
    records, or one record); :class:`JobOutputError` names the file and what is wrong with it."""
    path = Path(path)
    try:
        text = path.read_text()
    except UnicodeDecodeError as e:
        raise JobOutputError(path, f"not text ({e.reason} at byte {e.start})") from None
    except OSError as e:
        raise JobOutputError(path, f"cannot be read ({e.strerror})") from None
    if not text.strip():
        raise JobOutputError(path, "empty file, expected a JSON list of run records")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise JobOutputError(path, f"invalid JSON at line {e.lineno}, column {e.colno} ({e.msg}), "
                                   f"expected a JSON list of run records") from None
    records = data if isinstance(data, list) else [data]
    for i, r in enumerate(records):
        if not isinstance(r, dict):
            raise JobOutputError(path, f"entry {i} is a {type(r).__name__}, expected a run record (an object)")
        missing = [k for k in REQUIRED_FIELDS if k not in r]
        if missing:
            raise JobOutputError(path, f"entry {i} lacks the field(s) {', '.join(missing)} of a run record")
    return records


def aggregate_files(files: Iterable[str | Path], out: str | Path, plan: str | Path | None = None) -> pd.DataFrame:
    """The job outputs ``files`` as one table written to ``out``. With a reuse ``plan`` (the JSON of
    :meth:`rp2b.archive.ReusePlan.to_dict`) whose jobs come partly from an archive, every job in the
    plan's order: the archive's rows of an archived job, the records of a job that ran (its output
    among ``files``, found by its key)."""
    files = [Path(f) for f in files]
    spec = json.loads(Path(plan).read_text()) if plan else None
    if spec and spec.get("archive") and any(j["source"] == "archive" for j in spec["jobs"]):
        df = _with_archive(files, spec)
    else:
        records: list[dict] = []
        for f in files:
            records.extend(read_job_output(f))
        df = records_to_frame(records)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    df.to_parquet(tmp, index=False)
    tmp.replace(out)
    return df


def _with_archive(files: list[Path], spec: dict) -> pd.DataFrame:
    from .archive import archive_rows, load_archive
    from .pipeline import Job
    archive = load_archive(spec["archive"])
    if archive.manifest["runs_sha256"] != spec["runs_sha256"]:
        from .archive import ArchiveError
        raise ArchiveError(archive.runs_path, "changed since the experiment's jobs were planned; run the "
                                              "pipeline again to plan them anew")
    arch = archive.runs()
    by_key = {}
    for f in files:
        parts = f.with_suffix("").parts
        if "jobs" in parts:
            i = len(parts) - 1 - parts[::-1].index("jobs")
            by_key["/".join(parts[i + 1:])] = f
    pieces = []
    for j in spec["jobs"]:
        job = Job(j["study"], j["planner"], "", "", j["maps"], j["runs"], {}, variant=j["variant"],
                  warm_start=j["warm_start"], seed_key=j["seed_key"])
        if j["source"] == "archive":
            pieces.append(archive_rows(arch, job, int(spec["base_seed"]), where=archive.runs_path))
        elif j["key"] in by_key:
            pieces.append(records_to_frame(read_job_output(by_key[j["key"]])))
        else:
            raise JobOutputError(j["key"], "no job output given for this job of the plan")
    pieces = [p for p in pieces if len(p)]
    df = pd.concat(pieces, ignore_index=True) if pieces else records_to_frame([])
    return df[[c for c in arch.columns if c in df.columns] + [c for c in df.columns if c not in arch.columns]]
