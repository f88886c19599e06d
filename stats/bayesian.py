"""Bayesian signed-rank test with a region of practical equivalence (rope), on normalised per-map
scores: what "practically equivalent" looks like beside the paper's Wilcoxon test.

A. Benavoli, G. Corani, J. Demsar, M. Zaffalon, "Time for a change: a tutorial for comparing
multiple classifiers through Bayesian analysis", JMLR 18(77), 2017; the test of
``baycomp.SignedRankTest`` (Benavoli et al., ICML 2014), as J. Carrasco et al. (Swarm and
Evolutionary Computation 54:100665, 2020), which the paper cites, recommend for metaheuristics.

Per map the score of an algorithm is its normalised median cost (median - f_ref) / f_ref, f_ref
the map's anytime reference value (:mod:`stats.anytime`), so that 1 % means the same on every map.
The rope is +-1 % of the reference (``rope`` = 0.01). For a pair (A, B) the posterior of the
Dirichlet-process signed-rank model gives P(A better) (B - A > rope), P(equivalent) and
P(B better). baycomp's own convention is "left = the first argument scores higher", made for
accuracies; our scores are costs, so A's "better" is baycomp's right-hand mass when A is passed
first (tested).

>>> import numpy as np
>>> r = bayes_signed_rank(np.zeros(20), np.full(20, 0.5), rope=0.01, nsamples=2000, seed=1)
>>> r["p_a_better"] > 0.99
True
"""
from __future__ import annotations

from typing import Sequence

import numpy as np
import pandas as pd

__all__ = ["ROPE", "NSAMPLES", "bayes_signed_rank", "normalised_scores", "bayesian_pairs"]

ROPE = 0.01
NSAMPLES = 10000


def bayes_signed_rank(a, b, *, rope: float = ROPE, nsamples: int = NSAMPLES, seed: int = 0,
                      prior: float = 0.5) -> dict:
    """P(a better), P(equivalent), P(b better) for paired per-map scores where smaller is better
    (maps with a NaN in either are left out)."""
    from baycomp import SignedRankTest
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    ok = np.isfinite(a) & np.isfinite(b)
    a, b = a[ok], b[ok]
    if a.size < 2:
        return {"n": int(a.size), "p_a_better": np.nan, "p_equivalent": np.nan, "p_b_better": np.nan}
    # baycomp: diff = y - x; left = P(diff < -rope) = x "higher"; right = P(diff > rope)
    left, mid, right = SignedRankTest(a, b, rope, prior=prior, nsamples=nsamples, random_state=seed).probs()
    return {"n": int(a.size), "p_a_better": float(right), "p_equivalent": float(mid), "p_b_better": float(left)}


def normalised_scores(runs: pd.DataFrame, reference: pd.Series, algorithms: Sequence[str]) -> pd.DataFrame:
    """maps x algorithms: (per-map median cost - reference) / reference of the main-study runs."""
    from .tidy import cost_matrix
    d = runs[runs["study"] == "main"]
    med = cost_matrix(d, "median", algorithms=list(algorithms))
    ref = reference.reindex(med.index)
    return med.sub(ref, axis=0).div(ref, axis=0)


def bayesian_pairs(scores: pd.DataFrame, pairs: Sequence[tuple[str, str]], *, rope: float = ROPE,
                   nsamples: int = NSAMPLES, seed: int = 0, group: str = "") -> pd.DataFrame:
    rows = []
    for a, b in pairs:
        if a not in scores.columns or b not in scores.columns:
            continue
        r = bayes_signed_rank(scores[a], scores[b], rope=rope, nsamples=nsamples, seed=seed)
        d = (scores[b] - scores[a]).dropna()
        rows.append({"group": group, "a": a, "b": b, **r, "rope": rope,
                     "maps_a_better": int((d > rope).sum()), "maps_equivalent": int((d.abs() <= rope).sum()),
                     "maps_b_better": int((d < -rope).sum())})
    return pd.DataFrame(rows)
