"""Anytime performance: targets per map, runtime ECDFs, the average runtime aRT and the area over
the convergence curve (AOCC), computed from the best-so-far traces of the tidy table.

The measures follow COCO's anytime assessment (N. Hansen, A. Auger, D. Brockhoff, T. Tusar,
"Anytime performance assessment in blackbox optimization benchmarking", IEEE TEVC 26(6), 2022)
and IOHprofiler (H. Wang, D. Vermetten, F. Ye, C. Doerr, T. Baeck, arXiv:2007.03953); the
definitions as implemented (docs/statistics.md):

- **Reference** per map: the best final cost any planner of a named reference set reached at the
  full budget, stored with the experiment that produced it (``stats/data/anytime_reference.csv``),
  so adding a planner does not move the targets. A map without a stored reference takes the best
  cost in the table itself (reported in the result's notes).
- **Targets** per map: f_ref (1 + delta_j), the precisions delta_j log-spaced from ``delta_min``
  (1e-4) up to the common upper value ``delta_max`` (10), ``n_targets`` (51: ten per decade).
- **Hitting time** of a run for a target: the first logged evaluation count whose best-so-far is
  at most the target; the traces are logged on the budget grid (every 1 % of the budget and 25
  log-spaced points, :func:`rp2b.problem.trace_grid`), so this is an upper bound at that
  resolution. Expressed as a budget fraction FEs / MaxFEs, since budgets differ by map.
- **Runtime ECDF** of an algorithm: the share of its (map, target, run) triples hit by each budget
  fraction; triples never hit stay in the denominator.
- **aRT** per (algorithm, map, target): the evaluations of all runs, each counted up to its
  hitting time or to its last evaluation if it never hits, divided by the number of runs that hit
  (infinite when none does).
- **AOCC** per run: the mean over the budget (as a fraction of MaxFEs, the best-so-far a step
  function between logged points) of the normalised log precision
  q = clip((log10 delta - log10 delta_min) / (log10 delta_max - log10 delta_min), 0, 1),
  delta = (best-so-far - f_ref) / f_ref: 0 for a run at the reference from its first evaluation,
  1 for one that never comes within delta_max; smaller is better, and it grows as a run converges
  later. Its Friedman ranking (per-map median AOCC) stands beside Table 2's.

Runs without a trace (the classical planners, failed runs) take no part and are counted in the
notes.

>>> t = targets(10.0, delta_min=1e-2, delta_max=1.0, n_targets=3)
>>> [round(float(v), 6) for v in t]
[20.0, 11.0, 10.1]
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd

__all__ = ["DEFAULTS", "REFERENCE_FILE", "targets", "deltas", "reference_values", "load_reference", "reference_for",
           "write_reference", "AnytimeResult", "anytime", "budget_fractions"]

#: Targets and budget grid; a suite's ``anytime`` options override them.
DEFAULTS = {"delta_min": 1e-4, "delta_max": 10.0, "n_targets": 51, "n_fractions": 61,
            "fraction_min": 1e-3}
#: The stored reference values (map, reference, planner, experiment).
REFERENCE_FILE = Path(__file__).parent / "data" / "anytime_reference.csv"


def deltas(delta_min: float = DEFAULTS["delta_min"], delta_max: float = DEFAULTS["delta_max"],
           n_targets: int = DEFAULTS["n_targets"]) -> np.ndarray:
    """The precisions, largest (easiest) first."""
    if not 0 < delta_min < delta_max or n_targets < 2:
        raise ValueError(f"targets need 0 < delta_min < delta_max and n_targets >= 2, got "
                         f"{delta_min}, {delta_max}, {n_targets}")
    return np.logspace(np.log10(delta_max), np.log10(delta_min), int(n_targets))


def targets(reference: float, **kw) -> np.ndarray:
    """Target costs reference (1 + delta), easiest first."""
    return float(reference) * (1.0 + deltas(**kw))


def budget_fractions(n: int = DEFAULTS["n_fractions"], lo: float = DEFAULTS["fraction_min"]) -> np.ndarray:
    return np.logspace(np.log10(lo), 0.0, int(n))


def reference_values(runs: pd.DataFrame, planners: Sequence[str] | None = None) -> pd.DataFrame:
    """Per map, the best final cost of the main-study runs of ``planners`` (default all), with the
    planner that found it: the table :func:`write_reference` stores."""
    d = runs[(runs["study"] == "main") & np.isfinite(runs["cost"])]
    if planners is not None:
        d = d[d["planner"].isin(list(planners))]
    if not len(d):
        raise ValueError("no finished main-study runs to take reference values from")
    i = d.groupby("map")["cost"].idxmin()
    out = d.loc[i, ["map", "cost", "planner"]].rename(columns={"cost": "reference"})
    from .tidy import map_order
    return out.set_index("map").reindex(map_order(out["map"])).reset_index()


def write_reference(ref: pd.DataFrame, path: str | Path, source: str) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    head = "".join(f"# {line}\n" for line in source.splitlines())
    path.write_text(head + ref.to_csv(index=False, float_format="%.17g"))


def load_reference(path: str | Path | None = None) -> pd.Series:
    """map -> reference value of the stored table (empty when the file does not exist)."""
    path = Path(path) if path else REFERENCE_FILE
    if not path.exists():
        return pd.Series(dtype=float)
    t = pd.read_csv(path, comment="#")
    if not {"map", "reference"} <= set(t.columns):
        raise ValueError(f"{path}: expected columns map, reference; got {', '.join(t.columns)}")
    return t.set_index("map")["reference"].astype(float)


def reference_for(runs: pd.DataFrame, stored: pd.Series) -> pd.Series:
    """map -> reference value: the stored one, else the best final cost in ``runs`` (main study)."""
    d = runs[(runs["study"] == "main") & np.isfinite(runs["cost"])]
    own = d.groupby("map")["cost"].min()
    ok = stored[stored.index.isin(own.index) & np.isfinite(stored)]
    return pd.concat([ok, own[~own.index.isin(ok.index)]])


@dataclass
class AnytimeResult:
    ecdf: pd.DataFrame          # algorithm, fraction, ecdf (one curve per algorithm)
    art: pd.DataFrame           # algorithm, map, target_index, delta, target, runs, successes, aRT, aRT_fraction
    aocc: pd.DataFrame          # algorithm, map, run, aocc
    aocc_median: pd.DataFrame   # maps x algorithms, per-map median AOCC
    reference: pd.Series        # map -> reference value used
    deltas: np.ndarray
    notes: list = field(default_factory=list)

    def aocc_ranking(self, **friedman_kw) -> pd.DataFrame:
        """Friedman ranking of the algorithms on per-map median AOCC (smaller is better)."""
        from .nonparametric import friedman
        m = self.aocc_median.dropna(how="any")
        fr = friedman(m, **friedman_kw)
        return pd.DataFrame({"algorithm": m.columns, "aocc_mean_rank": fr.mean_ranks.to_numpy(),
                             "aocc_rank": fr.rank.to_numpy(),
                             "aocc_median": m.median().to_numpy()}).sort_values("aocc_rank").reset_index(drop=True)


def _stack(traces_fes, traces_best, grid: np.ndarray) -> np.ndarray:
    """Best-so-far of each run on ``grid`` (the last logged value at or before each grid point)."""
    out = np.full((len(traces_fes), grid.size), np.nan)
    for r, (fe, b) in enumerate(zip(traces_fes, traces_best)):
        fe = np.asarray(fe, dtype=np.int64)
        b = np.asarray(b, dtype=float)
        if fe.size == 0:
            continue
        if fe.size == grid.size and np.array_equal(fe, grid):
            out[r] = b
            continue
        i = np.searchsorted(fe, grid, side="right") - 1
        ok = i >= 0
        out[r, ok] = b[i[ok]]
    return out


def anytime(runs: pd.DataFrame, algorithms: Sequence[str] | None = None, *,
            reference: pd.Series | None = None, options: dict | None = None) -> AnytimeResult:
    """Every anytime measure of the main-study runs of ``algorithms`` (default: every planner with
    traces). ``reference``: map -> value (default the stored table, then the table's own best)."""
    o = {**DEFAULTS, **(options or {})}
    dl = deltas(o["delta_min"], o["delta_max"], o["n_targets"])
    fr = budget_fractions(o["n_fractions"], o["fraction_min"])
    notes: list[str] = []
    d = runs[runs["study"] == "main"]
    if algorithms is not None:
        d = d[d["planner"].isin(list(algorithms))]
    has = d["trace_fes"].map(lambda v: v is not None and len(v) > 0) & (d["status"] == "ok")
    if (~has).any():
        gone = d[~has]
        no_trace = sorted(set(gone["planner"]) - set(d.loc[has, "planner"]))
        if no_trace:
            notes.append(f"no convergence trace, left out: {', '.join(no_trace)}")
        failed = int((gone["status"] != "ok").sum())
        if failed:
            notes.append(f"{failed} failed run(s) left out")
    d = d[has]
    if not len(d):
        raise ValueError("no runs with convergence traces")
    ref = load_reference() if reference is None else reference
    own = d[np.isfinite(d["cost"])].groupby("map")["cost"].min()
    from .tidy import map_order
    missing = map_order([m for m in own.index if m not in ref.index or not np.isfinite(ref.get(m, np.nan))])
    if missing:
        notes.append(f"no stored reference value for {len(missing)} map(s) ({', '.join(missing[:5])}"
                     f"{', ...' if len(missing) > 5 else ''}): the best cost in the table is used")
    ref = pd.concat([ref[~ref.index.isin(missing)], own[missing]])
    below = [m for m in own.index if own[m] < ref[m] * (1 - 1e-12)]
    if below:
        notes.append(f"runs below the stored reference on {len(below)} map(s) ({', '.join(below[:5])}): "
                     f"their precision counts as 0 there")
    algs = list(dict.fromkeys(algorithms)) if algorithms is not None else sorted(d["planner"].unique())
    algs = [a for a in algs if a in set(d["planner"])]

    lo, hi = np.log10(o["delta_min"]), np.log10(o["delta_max"])
    hit_frac = {a: [] for a in algs}
    art_rows, aocc_rows = [], []
    for m, gm in d.groupby("map", sort=False):
        f_ref = float(ref[m])
        tg = f_ref * (1.0 + dl)
        budget = int(gm["budget"].max())
        grid = np.asarray(gm["trace_fes"].iloc[0], dtype=np.int64)
        if budget <= 0:
            budget = int(grid[-1])
        for a, g in gm.groupby("planner", sort=False):
            if a not in hit_frac:
                continue
            B = _stack(g["trace_fes"], g["trace_best"], grid)                 # runs x grid
            # first grid index with best <= target (best is non-increasing), per run and target
            le = B[:, :, None] <= tg[None, None, :]
            any_hit = le.any(axis=1)
            first = np.where(any_hit, le.argmax(axis=1), -1)                 # runs x targets
            fes_hit = np.where(any_hit, grid[np.maximum(first, 0)], np.iinfo(np.int64).max)
            hit_frac[a].append(np.where(any_hit, fes_hit / budget, np.inf).ravel())
            used = g["fes_used"].to_numpy(dtype=np.int64) if "fes_used" in g else np.full(len(g), budget)
            spent = np.where(any_hit, fes_hit, used[:, None]).sum(axis=0)
            succ = any_hit.sum(axis=0)
            art = np.where(succ > 0, spent / np.maximum(succ, 1), np.inf)
            for j in range(dl.size):
                art_rows.append((a, m, j, dl[j], tg[j], len(g), int(succ[j]), float(art[j]),
                                 float(art[j] / budget)))
            # AOCC: the step function of the normalised log precision over the budget
            delta = np.maximum((B - f_ref) / f_ref, 0.0)
            with np.errstate(divide="ignore", invalid="ignore"):
                q = np.clip((np.log10(delta) - lo) / (hi - lo), 0.0, 1.0)
            q = np.where(np.isnan(B), 1.0, q)
            # evaluation k = 1..budget has the best-so-far of the last logged point at or before k
            widths = np.diff(np.append(grid, budget + 1)).astype(float)
            head = float(grid[0] - 1)                         # evaluations before the first logged one
            area = (q * widths[None, :]).sum(axis=1) + head
            for run, v in zip(g["run"].to_numpy(), area / budget):
                aocc_rows.append((a, m, int(run), float(v)))
    ecdf_rows = []
    for a in algs:
        h = np.concatenate(hit_frac[a]) if hit_frac[a] else np.array([])
        hs = np.sort(h)
        for f in fr:
            ecdf_rows.append((a, float(f), float(np.searchsorted(hs, f, side="right") / max(h.size, 1))))
    ecdf = pd.DataFrame(ecdf_rows, columns=["algorithm", "fraction", "ecdf"])
    art = pd.DataFrame(art_rows, columns=["algorithm", "map", "target_index", "delta", "target", "runs",
                                          "successes", "aRT", "aRT_fraction"])
    aocc = pd.DataFrame(aocc_rows, columns=["algorithm", "map", "run", "aocc"])
    med = aocc.groupby(["map", "algorithm"])["aocc"].median().unstack("algorithm")
    med = med.reindex(index=map_order(med.index), columns=[a for a in algs if a in med.columns])
    return AnytimeResult(ecdf, art, aocc, med, ref.reindex(med.index), dl, notes)
