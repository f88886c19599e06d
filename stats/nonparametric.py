"""Non-parametric tests on a problems x algorithms matrix (lower is better).

Every function takes a 2-D array or a :class:`pandas.DataFrame` with one row
per problem (map) and one column per algorithm, and returns a small result
object with ``statistic`` and ``pvalue`` in the style of :mod:`scipy.stats`.

References:
- Friedman M (1937) J Am Stat Assoc 32:675; Derrac J, Garcia S, Molina D,
  Herrera F (2011) Swarm Evol Comput 1:3 (the tutorial the paper follows).
- Wilcoxon F (1945) Biometrics Bull 1:80; MATLAB ``signrank`` (normal
  approximation ``z = (W - n(n+1)/4) / sqrt(n(n+1)(2n+1)/24 - sum(t^3-t)/48)``,
  zero differences dropped, no continuity correction) which the paper used.
- Page EB (1963) J Am Stat Assoc 58:216; Derrac J, Garcia S, Hui S,
  Suganthan PN, Herrera F (2014) Inf Sci 289:41 (Page test on convergence).
- Nemenyi P (1963); Conover WJ, Iman RL (1979); Demsar J (2006) JMLR 7:1
  (critical difference).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import pandas as pd
from scipy import stats as _st

__all__ = [
    "tie_values", "rank_within_rows", "FriedmanResult", "friedman", "friedman_from_rank_sums",
    "SignedRankResult", "signed_rank", "signed_rank_exact_pvalue", "WilcoxonTable", "wilcoxon_vs_reference",
    "wilcoxon_categories", "PageResult", "page_trend", "PosthocResult", "posthoc",
    "competition_rank",
]


def _as_frame(matrix) -> pd.DataFrame:
    if isinstance(matrix, pd.DataFrame):
        return matrix.astype(float)
    a = np.asarray(matrix, dtype=float)
    if a.ndim != 2:
        raise ValueError(f"expected a 2-D problems x algorithms matrix, got shape {a.shape}")
    return pd.DataFrame(a, columns=[f"A{j + 1}" for j in range(a.shape[1])])


def tie_values(values, tolerance: float = 0.0, decimals: int | None = None) -> np.ndarray:
    """The values that ranking compares, with near-equal values made equal.

    ``decimals``: round to that many decimals first (the paper prints four).
    ``tolerance``: then, in increasing order, every value within
    ``tolerance`` of the smallest value of its group joins that group and
    takes the group's smallest value; the next value beyond starts a new
    group. Groups are anchored at their first value, so a chain of small
    steps never merges values further apart than ``tolerance``. Non-finite
    values are left as they are. Works along the last axis.

    >>> tie_values([3.0, 1.0 + 1e-12, 1.0, 2.0], tolerance=1e-8).tolist()
    [3.0, 1.0, 1.0, 2.0]
    >>> tie_values([1.00004, 1.00006], decimals=4).tolist()
    [1.0, 1.0001]
    """
    v = np.array(values, dtype=float, copy=True)
    if tolerance < 0 or not np.isfinite(tolerance):
        raise ValueError(f"tie tolerance must be a finite number >= 0, got {tolerance!r}")
    if decimals is not None:
        v = np.round(v, int(decimals))
    if tolerance == 0 or v.size == 0:
        return v
    flat = v.reshape(-1, v.shape[-1]) if v.ndim else v.reshape(1, 1)
    for row in flat:
        fin = np.flatnonzero(np.isfinite(row))
        order = fin[np.argsort(row[fin], kind="stable")]
        anchor = np.nan
        for i in order:
            if not row[i] - anchor <= tolerance:   # also true for the first value (anchor NaN)
                anchor = row[i]
            row[i] = anchor
    return flat.reshape(v.shape)


def rank_within_rows(matrix, missing: str = "worst", *, tie_tolerance: float = 0.0,
                     tie_decimals: int | None = None) -> pd.DataFrame:
    """Rank the algorithms within each problem, 1 = lowest value; ties get mid-ranks.

    ``missing="worst"``: a NaN cell ranks after every finite value (NaN cells
    of one row tie with each other). ``missing="drop"``: rows with any NaN
    are removed. ``tie_tolerance`` / ``tie_decimals``: values that
    :func:`tie_values` makes equal tie (default: only exactly equal values).
    """
    df = _as_frame(matrix)
    if missing == "drop":
        df = df.dropna(axis=0, how="any")
    elif missing != "worst":
        raise ValueError("missing must be 'worst' or 'drop'")
    vals = df.to_numpy(dtype=float, copy=True)
    vals = tie_values(vals, tie_tolerance, tie_decimals) if vals.size else vals
    vals[~np.isfinite(vals)] = np.inf
    r = _st.rankdata(vals, axis=1, method="average") if vals.size else vals
    return pd.DataFrame(r, index=df.index, columns=df.columns)


def competition_rank(values, ascending: bool = True) -> np.ndarray:
    """Integer ranks 1..k, ties sharing the smallest rank ("1224" ranking)."""
    v = np.asarray(values, dtype=float)
    v = v if ascending else -v
    return _st.rankdata(v, method="min").astype(int)


# ----------------------------------------------------------------------------- Friedman

@dataclass
class FriedmanResult:
    """Friedman test on ranks within problems.

    ``statistic``/``pvalue`` are those selected by ``tie_correction``; both
    the corrected and the uncorrected values are kept. ``ranks`` are the
    per-problem ranks, ``sum_ranks``/``mean_ranks``/``rank`` per algorithm
    (``rank`` 1 = best, smallest mean rank; ties share the smallest rank).
    """
    statistic: float
    pvalue: float
    tie_correction: bool
    statistic_uncorrected: float
    pvalue_uncorrected: float
    statistic_corrected: float
    pvalue_corrected: float
    correction_factor: float
    n: int
    k: int
    df: int
    sum_ranks: pd.Series
    mean_ranks: pd.Series
    rank: pd.Series
    ranks: pd.DataFrame | None = None
    method: str = "Friedman chi-square (ranks within problems, mid-ranks for ties)"

    def table(self) -> pd.DataFrame:
        t = pd.DataFrame({"sum_rank": self.sum_ranks, "mean_rank": self.mean_ranks, "rank": self.rank})
        t.index.name = "algorithm"
        return t

    def summary(self) -> dict:
        return {"statistic": self.statistic, "pvalue": self.pvalue, "tie_correction": self.tie_correction,
                "statistic_uncorrected": self.statistic_uncorrected,
                "pvalue_uncorrected": self.pvalue_uncorrected,
                "statistic_corrected": self.statistic_corrected, "pvalue_corrected": self.pvalue_corrected,
                "correction_factor": self.correction_factor, "n": self.n, "k": self.k, "df": self.df,
                "method": self.method}


def _friedman_chi2(sum_ranks: np.ndarray, n: int) -> float:
    k = sum_ranks.size
    return float(12.0 / (n * k * (k + 1)) * np.sum(sum_ranks ** 2) - 3.0 * n * (k + 1))


def friedman_from_rank_sums(sum_ranks, n: int, *, correction_factor: float = 1.0) -> FriedmanResult:
    """Friedman chi-square from the algorithms' rank sums over ``n`` problems.

    chi2 = 12 / (n k (k+1)) * sum_j R_j^2 - 3 n (k+1), df = k - 1. The tie
    correction divides by ``correction_factor`` = 1 - sum(t^3 - t) / (n (k^3 - k))
    which needs the per-problem ties, so from rank sums alone only the
    uncorrected value is known (the default factor 1).
    """
    s = sum_ranks if isinstance(sum_ranks, pd.Series) else pd.Series(np.asarray(sum_ranks, dtype=float))
    R = s.to_numpy(dtype=float)
    k = R.size
    if k < 2 or n < 1:
        raise ValueError("need at least 2 algorithms and 1 problem")
    chi_u = _friedman_chi2(R, n)
    chi_c = chi_u / correction_factor if correction_factor > 0 else np.nan
    p_u = float(_st.chi2.sf(chi_u, k - 1))
    p_c = float(_st.chi2.sf(chi_c, k - 1)) if np.isfinite(chi_c) else np.nan
    mean = s / n
    rank = pd.Series(competition_rank(mean.to_numpy()), index=s.index)
    corrected = correction_factor != 1.0
    return FriedmanResult(statistic=chi_c if corrected else chi_u, pvalue=p_c if corrected else p_u,
                          tie_correction=corrected, statistic_uncorrected=chi_u, pvalue_uncorrected=p_u,
                          statistic_corrected=chi_c, pvalue_corrected=p_c, correction_factor=correction_factor,
                          n=n, k=k, df=k - 1, sum_ranks=s.astype(float), mean_ranks=mean.astype(float),
                          rank=rank)


def friedman(matrix, *, tie_correction: bool = True, missing: str = "worst", tie_tolerance: float = 0.0,
             tie_decimals: int | None = None) -> FriedmanResult:
    """Friedman test: rank the algorithms within each problem, compare rank sums.

    ``matrix``: problems x algorithms (the paper: per-map median costs).
    ``tie_correction`` (default True, as scipy.stats.friedmanchisquare)
    divides chi2 by 1 - sum over problems and tie groups of (t^3 - t) /
    (n (k^3 - k)); both values are returned whatever the choice.
    ``missing``, ``tie_tolerance``, ``tie_decimals``: see
    :func:`rank_within_rows` (near-equal medians tie, and the tie correction
    counts them as ties).

    >>> r = friedman([[1, 2, 3], [1, 3, 2], [1, 2, 3], [2, 1, 3]])
    >>> r.sum_ranks.tolist(), round(r.statistic, 4)
    ([5.0, 8.0, 11.0], 4.5)
    """
    ranks = rank_within_rows(matrix, missing=missing, tie_tolerance=tie_tolerance, tie_decimals=tie_decimals)
    n, k = ranks.shape
    if n < 1 or k < 2:
        raise ValueError(f"need >= 1 problem and >= 2 algorithms, got {n} x {k}")
    ties = 0.0
    for row in ranks.to_numpy():
        _, counts = np.unique(row, return_counts=True)
        ties += float(np.sum(counts ** 3 - counts))
    factor = 1.0 - ties / (n * (k ** 3 - k))
    base = friedman_from_rank_sums(ranks.sum(axis=0), n)
    chi_c = base.statistic_uncorrected / factor if factor > 0 else np.nan
    p_c = float(_st.chi2.sf(chi_c, k - 1)) if np.isfinite(chi_c) else np.nan
    base.statistic_corrected, base.pvalue_corrected, base.correction_factor = chi_c, p_c, factor
    base.tie_correction = bool(tie_correction)
    if tie_correction:
        base.statistic, base.pvalue = chi_c, p_c
    base.ranks = ranks
    base.method += ", tie-corrected" if tie_correction else ", no tie correction"
    return base


# ----------------------------------------------------------------------------- Wilcoxon

@dataclass
class SignedRankResult:
    """Wilcoxon signed-rank test of paired values, reference vs other.

    d = other - reference (lower is better, so d > 0 means the reference is
    better). ``plus``/``equal``/``minus``: problems where the reference is
    better / equal within ``tolerance`` / worse. ``r_plus``/``r_minus``: rank
    sums of the positive / negative differences; ``statistic`` = R+ (MATLAB's
    ``signedrank``). ``n_used``: non-zero differences ranked.
    """
    statistic: float
    pvalue: float
    r_plus: float
    r_minus: float
    plus: int
    equal: int
    minus: int
    n_used: int
    zstat: float
    method: str
    tolerance: float
    significant: bool
    alpha: float


def signed_rank_exact_pvalue(abs_ranks: np.ndarray, r_plus: float) -> float:
    """Two-sided exact p of R+ under the null (each sign +/- with probability 1/2).

    The null distribution is enumerated by dynamic programming over the
    doubled ranks (mid-ranks are multiples of 1/2, so ties are handled
    exactly); p = min(1, 2 min(P(T <= R+), P(T >= R+))), scipy's convention.
    """
    r2 = np.rint(np.asarray(abs_ranks, dtype=float) * 2).astype(np.int64)
    total = int(r2.sum())
    dist = np.zeros(total + 1, dtype=float)
    dist[0] = 1.0
    for r in r2:
        shifted = np.zeros_like(dist)
        shifted[r:] = dist[:total + 1 - r]
        dist = 0.5 * (dist + shifted)
    t = int(round(2 * r_plus))
    cdf = dist[:t + 1].sum()
    sf = dist[t:].sum()
    return float(min(1.0, 2.0 * min(cdf, sf)))


def signed_rank(reference, other, *, tolerance: float = 1e-4, method: str = "approx",
                alpha: float = 0.05, drop_equal: bool = True) -> SignedRankResult:
    """Wilcoxon signed-rank test of ``reference`` against ``other`` (paired arrays).

    - Pairs with a NaN are left out.
    - ``tolerance``: |d| <= tolerance counts as "=" (the same mean to the
      stated tolerance). With ``drop_equal`` (default) these differences are
      treated as zero differences and dropped before ranking, as MATLAB's
      signrank drops exact zeros; with ``drop_equal=False`` only exact zeros
      are dropped.
    - ``method="approx"`` (default): normal approximation without continuity
      correction, variance with the tie adjustment (MATLAB signrank);
      ``"exact"``: the exact null distribution (:func:`signed_rank_exact_pvalue`);
      ``"auto"``: exact when at most 15 differences are ranked (MATLAB's
      default switch), otherwise approx.

    >>> r = signed_rank(np.zeros(50), np.arange(1, 51))
    >>> r.plus, r.r_plus, f"{r.pvalue:.3g}"
    (50, 1275.0, '7.56e-10')
    """
    x = np.asarray(reference, dtype=float)
    y = np.asarray(other, dtype=float)
    if x.shape != y.shape:
        raise ValueError("reference and other must have the same shape")
    ok = np.isfinite(x) & np.isfinite(y)
    d = y[ok] - x[ok]
    eq = np.abs(d) <= tolerance
    plus, minus, equal = int(np.sum(d > tolerance)), int(np.sum(d < -tolerance)), int(np.sum(eq))
    used = d[~eq] if drop_equal else d[d != 0]
    n = used.size
    if n == 0:
        return SignedRankResult(0.0, 1.0, 0.0, 0.0, plus, equal, minus, 0, 0.0, method, tolerance, False, alpha)
    ranks = _st.rankdata(np.abs(used), method="average")
    r_plus = float(ranks[used > 0].sum())
    r_minus = float(ranks[used < 0].sum())
    _, t = np.unique(np.abs(used), return_counts=True)
    var = n * (n + 1) * (2 * n + 1) / 24.0 - float(np.sum(t ** 3 - t)) / 48.0
    z = (r_plus - n * (n + 1) / 4.0) / np.sqrt(var) if var > 0 else 0.0
    use = method
    if method == "auto":
        use = "exact" if n <= 15 else "approx"
    if use == "approx":
        p = float(2.0 * _st.norm.sf(abs(z)))
    elif use == "exact":
        p = signed_rank_exact_pvalue(ranks, r_plus)
    else:
        raise ValueError("method must be 'approx', 'exact' or 'auto'")
    p = min(p, 1.0)
    return SignedRankResult(statistic=r_plus, pvalue=p, r_plus=r_plus, r_minus=r_minus, plus=plus,
                            equal=equal, minus=minus, n_used=n, zstat=float(z), method=use,
                            tolerance=tolerance, significant=bool(p < alpha), alpha=alpha)


@dataclass
class WilcoxonTable:
    """Reference against each other algorithm; ``table`` has one row per algorithm."""
    reference: str
    table: pd.DataFrame
    signs: pd.DataFrame  # problems x algorithms of '+', '=', '-' (or '' for a missing pair)
    method: str
    tolerance: float
    alpha: float


def wilcoxon_vs_reference(matrix, reference: str, *, tolerance: float = 1e-4, method: str = "approx",
                          alpha: float = 0.05, drop_equal: bool = True) -> WilcoxonTable:
    """:func:`signed_rank` of column ``reference`` against every other column,
    with Holm-adjusted p-values (statsmodels ``multipletests``) over the
    comparisons. The paper pairs the 50 maps' mean costs."""
    from statsmodels.stats.multitest import multipletests

    df = _as_frame(matrix)
    if reference not in df.columns:
        raise KeyError(f"reference {reference!r} not among the algorithms {list(df.columns)}")
    rows, signs = [], {}
    x = df[reference].to_numpy()
    for a in df.columns:
        if a == reference:
            continue
        y = df[a].to_numpy()
        r = signed_rank(x, y, tolerance=tolerance, method=method, alpha=alpha, drop_equal=drop_equal)
        rows.append({"algorithm": a, "plus": r.plus, "equal": r.equal, "minus": r.minus,
                     "r_plus": r.r_plus, "r_minus": r.r_minus, "n_used": r.n_used, "z": r.zstat,
                     "pvalue": r.pvalue, "significant": r.significant, "method": r.method})
        d = y - x
        s = np.where(~(np.isfinite(d)), "", np.where(d > tolerance, "+", np.where(d < -tolerance, "-", "=")))
        signs[a] = s
    t = pd.DataFrame(rows)
    if len(t):
        p = t["pvalue"].to_numpy()
        t["pvalue_holm"] = multipletests(p, alpha=alpha, method="holm")[1]
        t["significant_holm"] = t["pvalue_holm"] < alpha
    t = t.set_index("algorithm") if len(t) else t
    sg = pd.DataFrame(signs, index=df.index)
    return WilcoxonTable(reference, t, sg, method, tolerance, alpha)


def wilcoxon_categories(signs: pd.DataFrame, categories: pd.Series) -> pd.DataFrame:
    """Per-category +/=/- counts (paper Figs. 13, 14, 18, 19).

    ``signs``: problems x algorithms of '+', '=', '-' (WilcoxonTable.signs);
    ``categories``: category of each problem. Long table with columns
    algorithm, category, plus, equal, minus, n.
    """
    cat = categories.reindex(signs.index).fillna("")
    rows = []
    for a in signs.columns:
        for c in pd.unique(cat):
            s = signs.loc[cat == c, a]
            rows.append({"algorithm": a, "category": c, "plus": int((s == "+").sum()),
                         "equal": int((s == "=").sum()), "minus": int((s == "-").sum()),
                         "n": int(s.isin(["+", "=", "-"]).sum())})
    return pd.DataFrame(rows, columns=["algorithm", "category", "plus", "equal", "minus", "n"])


# ----------------------------------------------------------------------------- Page

@dataclass
class PageResult:
    """Page's L test for an ordered (increasing) alternative across columns.

    ``statistic`` = L = sum_j j * R_j with R_j the column rank sums (ranks
    within rows, mid-ranks for ties) and j = 1..N the predicted order.
    ``pvalue``: one-sided, for an increasing trend. ``pvalue_decreasing``:
    the same test with the order reversed. ``direction`` reads the result.
    """
    statistic: float
    pvalue: float
    method: str
    n_rows: int
    n_cols: int
    statistic_decreasing: float
    pvalue_decreasing: float
    direction: str
    alpha: float
    column_rank_sums: np.ndarray = field(repr=False, default=None)


def _page_L(ranks: np.ndarray) -> float:
    N = ranks.shape[1]
    return float(np.sum(np.arange(1, N + 1) * ranks.sum(axis=0)))


def _page_p(L: float, m: int, n: int, ranks: np.ndarray, method: str) -> tuple[float, str]:
    use = method
    if method == "auto":
        use = "exact" if (m <= 12 and n <= 8) else "asymptotic"
    if use == "asymptotic":
        mean = m * n * (n + 1) ** 2 / 4.0
        var = m * n ** 2 * (n + 1) * (n ** 2 - 1) / 144.0
        return float(_st.norm.sf((L - mean) / np.sqrt(var))), use
    if use == "exact":
        return float(_st.page_trend_test(ranks, ranked=True, method="exact").pvalue), use
    raise ValueError("method must be 'asymptotic', 'exact' or 'auto'")


def page_trend(matrix, *, method: str = "auto", alpha: float = 0.05, labels: tuple[str, str] = ("A", "B")) -> PageResult:
    """Page's trend test, rows = problems (blocks), columns = ordered treatments.

    Under the null every within-row ordering is equally likely; the
    alternative is that values increase from the first column to the last.
    ``method``: ``"asymptotic"`` (normal approximation, E[L] = m n (n+1)^2 / 4,
    Var[L] = m n^2 (n+1) (n^2-1) / 144), ``"exact"`` (scipy's exact null
    distribution), ``"auto"`` (exact for m <= 12 rows and n <= 8 columns,
    as scipy). Matches scipy.stats.page_trend_test.

    Reading for convergence (Derrac et al. 2014): the matrix holds A - B of
    median best-so-far costs at successive cut points. Under minimisation an
    increasing trend means A is ahead early and B closes the gap later, so
    A converges faster; a decreasing trend means B converges faster.
    ``labels`` name A and B in ``direction``.
    """
    a = _as_frame(matrix).to_numpy(dtype=float)
    a = a[np.all(np.isfinite(a), axis=1)]
    m, n = a.shape
    if m < 1 or n < 3:
        raise ValueError(f"Page test needs >= 1 complete row and >= 3 columns, got {m} x {n}")
    ranks = _st.rankdata(a, axis=1, method="average")
    L = _page_L(ranks)
    p, used = _page_p(L, m, n, ranks, method)
    rev = ranks[:, ::-1]
    Ld = _page_L(rev)
    pd_, _ = _page_p(Ld, m, n, rev, used)
    A, B = labels
    if p < alpha:
        direction = f"increasing: {A} - {B} grows, {A} converges faster"
    elif pd_ < alpha:
        direction = f"decreasing: {A} - {B} shrinks, {B} converges faster"
    else:
        direction = "no significant trend"
    return PageResult(statistic=L, pvalue=p, method=used, n_rows=m, n_cols=n, statistic_decreasing=Ld,
                      pvalue_decreasing=pd_, direction=direction, alpha=alpha,
                      column_rank_sums=ranks.sum(axis=0))


# ----------------------------------------------------------------------------- post-hoc

@dataclass
class PosthocResult:
    """Pairwise post-hoc p-values after a Friedman test, with mean ranks and
    the Nemenyi critical difference CD = q_alpha sqrt(k (k+1) / (6 n))
    (Demsar 2006; q_alpha the studentized range quantile / sqrt 2)."""
    method: str
    pvalues: pd.DataFrame
    mean_ranks: pd.Series
    critical_difference: float
    alpha: float
    n: int
    k: int
    p_adjust: str | None


def posthoc(matrix, *, method: str = "nemenyi", alpha: float = 0.05, p_adjust: str | None = "holm",
            missing: str = "worst") -> PosthocResult:
    """Nemenyi or Conover post-hoc test on the Friedman ranks (scikit-posthocs).

    The ranks within problems are computed as in :func:`friedman` (NaN =
    worst) and handed to ``posthoc_nemenyi_friedman`` /
    ``posthoc_conover_friedman`` (ranking ranks leaves them unchanged).
    ``p_adjust`` applies to Conover only (Nemenyi controls the family-wise
    error by construction).
    """
    import scikit_posthocs as sp

    ranks = rank_within_rows(matrix, missing=missing)
    n, k = ranks.shape
    data = ranks.reset_index(drop=True)
    if method == "nemenyi":
        p = sp.posthoc_nemenyi_friedman(data)
        adj = None
    elif method == "conover":
        p = sp.posthoc_conover_friedman(data, p_adjust=p_adjust)
        adj = p_adjust
    else:
        raise ValueError("method must be 'nemenyi' or 'conover'")
    p = p.reindex(index=ranks.columns, columns=ranks.columns)
    q = _st.studentized_range.ppf(1 - alpha, k, 1e6) / np.sqrt(2.0) if k >= 2 else np.nan
    cd = float(q * np.sqrt(k * (k + 1) / (6.0 * n)))
    return PosthocResult(method, p, ranks.mean(axis=0), cd, alpha, n, k, adj)
