"""Export the runs in IOHprofiler's format, so that IOHanalyzer and iohinspector load them.

One folder per planner, and in it per map Mk (function id k):

- ``IOHprofiler_f{k}_{Mk}.json``: the meta data (IOHexperimenter's JSON format: version, suite,
  function id and name, ``maximization: false``, the algorithm, the attributes
  ``evaluations raw_y``, one scenario of dimension 2 nd with its runs, each with its instance, its
  evaluations and its best solution);
- ``data_f{k}_{Mk}/IOHprofiler_f{k}_DIM{2 nd}.dat``: one block per run, a header line
  ``evaluations raw_y`` and one line per logged improvement of the best-so-far, the first at
  evaluation 1.

The run index (not the seed) is the instance, as IOH numbers repeated runs. The evaluations are
those of the budget grid the records log (every 1 % of the budget and 25 log-spaced points), so
an improvement between two logged points appears at the later one. Runs without a trace (the
classical planners, failed runs) are not exported. The best solution's ``x`` is empty: the tidy
table keeps the path, not the waypoints.

    python -m stats export-ioh RESULTS_DIR OUT_DIR     # RESULTS_DIR/runs.parquet, or a .parquet file
"""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["export_ioh", "IOH_VERSION", "function_id"]

IOH_VERSION = "0.3.3"
SUITE = "RP2B-24"


def function_id(map_id: str, order: list[str]) -> int:
    """k for Mk; other map names are numbered after the 50 RP2B-24 maps in table order."""
    m = re.fullmatch(r"M(\d+)", map_id)
    return int(m.group(1)) if m else 1000 + order.index(map_id)


def _dimension(map_id: str) -> int:
    """The search dimension 2 nd of a built-in map (0 for another map)."""
    from rp2b.maps import builtin_maps
    maps = builtin_maps()
    return 2 * int(maps[map_id].nd) if map_id in maps else 0


def _block(fes, best) -> list[str]:
    fes = np.asarray(fes, dtype=np.int64)
    best = np.asarray(best, dtype=float)
    ok = np.isfinite(best)
    fes, best = fes[ok], best[ok]
    lines = ["evaluations raw_y"]
    last = np.inf
    for i, (e, b) in enumerate(zip(fes, best)):
        if i == 0 or b < last:
            lines.append(f"{int(e)} {b:.17g}")
            last = b
    return lines


def export_ioh(runs: pd.DataFrame, out: str | Path) -> dict:
    """Write the export; returns {planner: number of runs written}."""
    out = Path(out)
    d = runs[(runs["study"] == "main") & (runs["status"] == "ok")]
    d = d[d["trace_fes"].map(lambda v: v is not None and len(v) > 0)]
    from .tidy import map_order
    order = map_order(d["map"].unique())
    written: dict[str, int] = {}
    for planner, gp in d.groupby("planner", sort=True):
        folder = out / re.sub(r"[^A-Za-z0-9_.+-]+", "_", planner.replace("*", "star"))
        folder.mkdir(parents=True, exist_ok=True)
        n = 0
        for m in map_order(gp["map"].unique()):
            g = gp[gp["map"] == m].sort_values("run")
            fid = function_id(m, order)
            dim = _dimension(m) or 2 * int(g["n_waypoints"].max())
            rel = f"data_f{fid}_{m}/IOHprofiler_f{fid}_DIM{dim}.dat"
            (folder / rel).parent.mkdir(parents=True, exist_ok=True)
            lines, meta_runs = [], []
            for _, r in g.iterrows():
                fes = np.asarray(r["trace_fes"], dtype=np.int64)
                best = np.asarray(r["trace_best"], dtype=float)
                if fes.size == 0 or fes[0] != 1:
                    continue
                lines += _block(fes, best)
                fin = np.isfinite(best)
                j = int(np.flatnonzero(fin)[np.argmin(best[fin])]) if fin.any() else 0
                meta_runs.append({"instance": int(r["run"]), "evals": int(r["fes_used"]) if "fes_used" in r else
                                  int(fes[-1]),
                                  "best": {"evals": int(fes[j]), "x": [], "y": float(best[j])}})
            (folder / rel).write_text("\n".join(lines) + "\n")
            meta = {"version": IOH_VERSION, "suite": SUITE, "function_id": fid, "function_name": m,
                    "maximization": False,
                    "algorithm": {"name": planner, "info": "rp2b run records (docs/statistics.md)"},
                    "attributes": ["evaluations", "raw_y"],
                    "scenarios": [{"dimension": dim, "path": rel, "runs": meta_runs}]}
            (folder / f"IOHprofiler_f{fid}_{m}.json").write_text(json.dumps(meta, indent=1) + "\n")
            n += len(meta_runs)
        written[planner] = n
    return written


def main(args) -> int:
    from .tidy import read_runs
    src = Path(args.results)
    path = src / "runs.parquet" if src.is_dir() else src
    if not path.exists():
        print(f"export-ioh: error: {path}: no such tidy table", flush=True)
        return 2
    w = export_ioh(read_runs(path), args.out)
    print(f"{args.out}: {sum(w.values())} runs of {len(w)} planners in IOHprofiler's format")
    return 0
