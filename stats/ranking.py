"""SNE-SR ranking (the CEC competitions' score as the paper uses it) and the
ranking regression check for CI.

SNE-SR (Yue et al. 2019, CEC 2020 report; Kumar et al. 2021; paper Sections
8.2 and 9): with best(a, m) the best cost of algorithm a on map m over the
runs and mean(a, m) the mean cost,

- ne(a, m) = best(a, m) / max_a best(a, m), SNE(a) = 0.5 * sum_m ne(a, m),
  Score1(a) = 50 * min_a SNE / SNE(a);
- SR(a) = 0.5 * sum_m rank of a on m by mean cost, Score2(a) = 50 * min_a SR / SR(a);
- Score = Score1 + Score2 (out of 100), ranked with the highest first.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd

from .nonparametric import _as_frame, competition_rank, rank_within_rows

__all__ = ["relative_score", "SNESRResult", "sne_sr", "RankingCheck", "check_ranking",
           "DEFAULT_RANK_COLUMNS"]


def relative_score(values, scale: float = 50.0) -> np.ndarray:
    """scale * min(values) / values: the best (smallest) value scores ``scale``.

    Score1 applies it to SNE and Score2 to SR (or, equivalently, to rank sums:
    the factor 0.5 cancels).
    """
    v = np.asarray(values, dtype=float)
    return scale * np.nanmin(v) / v


@dataclass
class SNESRResult:
    """Per-algorithm SNE, SR, Score1, Score2, Score and rank (``table``),
    with the normalised errors ``ne`` and the mean-cost ranks ``sr_ranks``."""
    table: pd.DataFrame
    ne: pd.DataFrame
    sr_ranks: pd.DataFrame
    sr_on: str


def sne_sr(best, sr_values, *, missing: str = "worst", sr_on: str = "mean", tie_tolerance: float = 0.0,
           tie_decimals: int | None = None) -> SNESRResult:
    """SNE-SR scores from a maps x algorithms matrix of best costs and one of
    mean costs (``sr_values``; ``sr_on`` only labels what it holds).

    A NaN best cost (no run of the algorithm produced a cost on that map)
    gets ne = 1, the worst value on any map; a NaN mean ranks last
    (``missing="worst"``). With ``missing="drop"`` maps with any NaN in
    either matrix are left out of both parts. ``tie_tolerance`` /
    ``tie_decimals``: near-equal values of ``sr_values`` tie in the SR ranks
    (:func:`stats.nonparametric.rank_within_rows`); SNE uses the costs as
    they are.

    >>> best = pd.DataFrame({"A": [1.0, 2.0], "B": [2.0, 2.0]})
    >>> r = sne_sr(best, best)
    >>> r.table["score"].round(4).tolist()
    [100.0, 73.2143]
    """
    b = _as_frame(best)
    s = _as_frame(sr_values).reindex(index=b.index, columns=b.columns)
    if missing == "drop":
        keep = b.notna().all(axis=1) & s.notna().all(axis=1)
        b, s = b[keep], s[keep]
    elif missing != "worst":
        raise ValueError("missing must be 'worst' or 'drop'")
    mx = b.max(axis=1)
    ne = b.div(mx, axis=0)
    ne = ne.where(b.notna(), 1.0)
    sne = 0.5 * ne.sum(axis=0)
    ranks = rank_within_rows(s, missing="worst", tie_tolerance=tie_tolerance, tie_decimals=tie_decimals)
    sr = 0.5 * ranks.sum(axis=0)
    t = pd.DataFrame({"sne": sne, "sr": sr})
    t["score1"] = relative_score(t["sne"])
    t["score2"] = relative_score(t["sr"])
    t["score"] = t["score1"] + t["score2"]
    t["rank"] = competition_rank(t["score"].to_numpy(), ascending=False)
    t.index.name = "algorithm"
    return SNESRResult(t, ne, ranks, sr_on)


# ----------------------------------------------------------------------------- ranking check

#: Rank columns compared by default (when present in the expected table).
DEFAULT_RANK_COLUMNS = ("friedman_rank", "sne_sr_rank")


@dataclass
class RankingCheck:
    """Outcome of :func:`check_ranking`: ``ok`` and a per-algorithm ``diff``
    (algorithm, column, expected, produced, shift, allowed, status)."""
    ok: bool
    diff: pd.DataFrame
    columns: list[str]
    tolerance: float
    messages: list[str]

    def report(self) -> str:
        lines = [f"ranking check: {'OK' if self.ok else 'REGRESSION'} "
                 f"(columns {', '.join(self.columns)}; tolerance: |rank shift| <= {self.tolerance:g})"]
        bad = self.diff[self.diff["status"] != "ok"]
        show = bad if len(bad) else self.diff
        if len(show):
            lines.append(show.to_string(index=False))
        lines.extend(self.messages)
        return "\n".join(lines)


def _read_ranking(path) -> pd.DataFrame:
    df = pd.read_csv(path, comment="#")
    if "algorithm" not in df.columns:
        raise ValueError(f"{path}: ranking CSV needs an 'algorithm' column; has {list(df.columns)}")
    df["algorithm"] = df["algorithm"].astype(str)
    if df["algorithm"].duplicated().any():
        raise ValueError(f"{path}: duplicate algorithms {df['algorithm'][df['algorithm'].duplicated()].tolist()}")
    return df.set_index("algorithm")


def check_ranking(produced, expected, *, tolerance: float = 0.0, columns: Sequence[str] | None = None,
                  allow_missing: bool = False) -> RankingCheck:
    """Compare a produced ranking table with an expected one.

    Both are CSV files (or DataFrames) with an ``algorithm`` column and rank
    columns (``<suite>_ranking.csv`` written by ``python -m stats all``:
    friedman_rank, sne_sr_rank, ...). For every algorithm of the expected
    table and every compared column, the shift |produced - expected| must
    not exceed ``tolerance`` (ranks are integers 1 = best, so tolerance 0
    demands the same ranks, 1 allows each algorithm to move one place).
    An algorithm of the expected table missing from the produced one is a
    regression unless ``allow_missing``; extra produced algorithms are noted.
    ``columns`` default: those of :data:`DEFAULT_RANK_COLUMNS` present in
    the expected table, else every numeric expected column.
    """
    p = produced if isinstance(produced, pd.DataFrame) else _read_ranking(produced)
    e = expected if isinstance(expected, pd.DataFrame) else _read_ranking(expected)
    if "algorithm" in p.columns:
        p = p.set_index("algorithm")
    if "algorithm" in e.columns:
        e = e.set_index("algorithm")
    if columns is None:
        cols = [c for c in DEFAULT_RANK_COLUMNS if c in e.columns]
        if not cols:
            cols = [c for c in e.columns if pd.api.types.is_numeric_dtype(e[c])]
    else:
        cols = list(columns)
    msgs = []
    for c in cols:
        if c not in e.columns:
            raise ValueError(f"column {c!r} not in the expected table (has {list(e.columns)})")
    rows = []
    ok = True
    for c in cols:
        if c not in p.columns:
            msgs.append(f"produced table lacks column {c!r}")
            ok = False
            continue
        for a in e.index:
            ev = float(e.at[a, c])
            if a not in p.index:
                st = "missing-allowed" if allow_missing else "missing"
                ok &= allow_missing
                rows.append((a, c, ev, np.nan, np.nan, tolerance, st))
                continue
            pv = float(p.at[a, c])
            shift = abs(pv - ev)
            good = bool(shift <= tolerance + 1e-12)
            ok &= good
            rows.append((a, c, ev, pv, pv - ev, tolerance, "ok" if good else "regressed"))
    extra = sorted(set(p.index) - set(e.index))
    if extra:
        msgs.append(f"note: produced table has algorithms not in the expected one: {', '.join(extra)}")
    diff = pd.DataFrame(rows, columns=["algorithm", "column", "expected", "produced", "shift", "allowed", "status"])
    return RankingCheck(bool(ok), diff, cols, float(tolerance), msgs)
