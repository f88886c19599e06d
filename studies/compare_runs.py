"""Two sets of runs of the same planners' maps side by side: per-map medians and a Wilcoxon
signed-rank test over the maps (the check that a reimplementation, e.g. the compiled CMAES
against CMAES-cma, gives statistically indistinguishable final costs).

    python studies/compare_runs.py A_JOB.json B_JOB.json [--labels A B] [--markdown OUT.md]

A and B are job outputs (``python -m rp2b run-job ... --out``) or tidy tables (.parquet).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd


def load(path: str) -> pd.DataFrame:
    if path.endswith(".parquet"):
        return pd.read_parquet(path)
    from rp2b.aggregate import read_job_output, records_to_frame
    return records_to_frame(read_job_output(path))


def compare(a: pd.DataFrame, b: pd.DataFrame, labels=("A", "B"), tolerance: float = 1e-4) -> tuple[pd.DataFrame, dict]:
    from stats.nonparametric import signed_rank
    from stats.tidy import map_order
    ma = a.groupby("map")["cost"].median()
    mb = b.groupby("map")["cost"].median()
    t = pd.DataFrame({labels[0]: ma, labels[1]: mb}).dropna()
    t = t.reindex(map_order(t.index))
    t["ratio"] = t[labels[1]] / t[labels[0]]
    r = signed_rank(t[labels[0]].to_numpy(), t[labels[1]].to_numpy(), tolerance=tolerance)
    wa, wb = a.groupby("map")["wall_time"].sum(), b.groupby("map")["wall_time"].sum()
    fa, fb = a.groupby("map")["fes_used"].sum(), b.groupby("map")["fes_used"].sum()
    summary = {"maps": len(t), f"{labels[1]} better": r.minus, "equal": r.equal, f"{labels[1]} worse": r.plus,
               "wilcoxon_p": r.pvalue, "median ratio": float(np.median(t["ratio"])),
               f"{labels[0]} us/FE": 1e6 * float(wa.sum() / fa.sum()),
               f"{labels[1]} us/FE": 1e6 * float(wb.sum() / fb.sum())}
    return t, summary


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("a")
    p.add_argument("b")
    p.add_argument("--labels", nargs=2, default=["A", "B"])
    p.add_argument("--markdown", help="also write the per-map table and the summary as Markdown")
    args = p.parse_args(argv)
    t, s = compare(load(args.a), load(args.b), tuple(args.labels))
    with pd.option_context("display.max_rows", 100, "display.width", 120):
        print(t.round(4))
    for k, v in s.items():
        print(f"{k}: {v:.4g}" if isinstance(v, float) else f"{k}: {v}")
    if args.markdown:
        lines = ["| map | " + " | ".join(t.columns) + " |", "|---" * (len(t.columns) + 1) + "|"]
        lines += [f"| {m} | " + " | ".join(f"{v:.4f}" for v in row) + " |" for m, row in t.iterrows()]
        lines += ["", "| | |", "|---|---|"] + [f"| {k} | {v:.4g} |" if isinstance(v, float) else f"| {k} | {v} |"
                                                for k, v in s.items()]
        Path(args.markdown).write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
