"""Rank differences from the paper, one setting at a time (docs/fidelity.md).

A fidelity reading is a registered variant of one algorithm (baselines/metaheuristics/readings.py)
that tests one likely cause of its rank difference from the paper. The fidelity study runs each on
the main study's maps and with its planner's seeds; here each is put in its planner's place, alone
and then all together (the paper-like combination), and the suite's ranking is recomputed over the
paper's algorithms, exactly as the suite's own (Friedman on per-map medians, SNE-SR, the same
options). The report compares every ranking with the paper's (Kendall's tau).

>>> import pandas as pd
>>> main = pd.DataFrame({"study": "main", "variant": "", "planner": ["A", "A", "B", "B", "C", "C"],
...                      "map": ["M1", "M2"] * 3, "run": 0, "cost": [3.0, 3.0, 2.0, 2.0, 1.0, 1.0]})
>>> reading = main[main["planner"] == "C"].assign(study="fidelity", variant="C-worse", cost=9.0)
>>> r = substituted_rankings(main, pd.concat([main, reading]), ["A", "B", "C"], {"C-worse": "C"},
...                          combination=[])
>>> r.set_index(["setting", "algorithm"]).loc["C-worse", "friedman_rank"].tolist()
[2, 1, 3]
"""
from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["COMBINATION", "substituted_rankings", "resampled_ranks"]

#: The setting label of every reading of the combination put in together.
COMBINATION = "paper-like"


def _with(main: pd.DataFrame, runs: pd.DataFrame, readings: dict[str, str], names: list[str]) -> pd.DataFrame:
    out = main
    for n in names:
        v = runs[(runs["study"] == "fidelity") & (runs["variant"] == n)]
        out = pd.concat([out[out["planner"] != readings[n]], v.assign(study="main", variant="")],
                        ignore_index=True)
    return out


def substituted_rankings(main: pd.DataFrame, runs: pd.DataFrame, algorithms: list[str],
                         readings: dict[str, str], combination: list[str], reference: str | None = None,
                         **options) -> pd.DataFrame:
    """The suite's ranking over ``algorithms`` as run (setting ``standard``), with each reading's runs
    in place of its planner's, and with every reading of ``combination`` in place at once (setting
    :data:`COMBINATION`). One row per (setting, algorithm): the reading (or "") and the planner it
    replaced, Friedman mean rank and rank, SNE-SR score and rank. Maps are those where every
    algorithm and reading has runs; a reading with no runs is left out."""
    from .pipeline import suite_statistics
    have = set(runs.loc[runs["study"] == "fidelity", "variant"])
    readings = {n: p for n, p in readings.items() if n in have and p in algorithms}
    combination = [n for n in combination if n in readings]
    maps = set(main.loc[main["planner"].isin(algorithms), "map"])
    for n in readings:
        maps &= set(runs.loc[(runs["study"] == "fidelity") & (runs["variant"] == n), "map"])
    main = main[main["map"].isin(maps)]
    settings = [("standard", [])] + [(n, [n]) for n in readings]
    if len(combination) > 1:
        settings.append((COMBINATION, combination))
    rows = []
    for label, names in settings:
        st = suite_statistics(_with(main, runs, readings, names), algorithms, reference, **options)
        rk = st["ranking"].assign(setting=label, reading=",".join(names),
                                  replaced=",".join(readings[n] for n in names))
        rows.append(rk)
    cols = ["setting", "reading", "replaced", "algorithm", "friedman_mean_rank", "friedman_rank", "sne_sr_score",
            "sne_sr_rank"]
    return pd.concat(rows, ignore_index=True)[cols]


def resampled_ranks(runs: pd.DataFrame, algorithms, options: dict, n_boot: int, seed: int) -> pd.DataFrame:
    """Friedman and SNE-SR ranks of the suite on ``n_boot`` resamples of the runs: in every
    replicate each (algorithm, map) cell draws its runs with replacement from its own runs, and
    the per-map median, mean and best are recomputed from the draw. Returns one row per
    (replicate, algorithm) with its ``friedman_rank`` and ``sne_sr_rank``."""
    from .nonparametric import friedman
    from .ranking import sne_sr
    from .tidy import map_order
    d = runs[runs["planner"].isin(list(algorithms)) & np.isfinite(runs["cost"])]
    maps = map_order(d["map"])
    algos = list(algorithms)
    n_runs = int(d.groupby(["map", "planner"])["run"].nunique().max())
    C = np.full((len(maps), len(algos), n_runs), np.nan)
    for (m, a), g in d.groupby(["map", "planner"]):
        c = g.sort_values("run")["cost"].to_numpy(float)
        C[maps.index(m), algos.index(a), :len(c)] = c
    counts = np.sum(np.isfinite(C), axis=2)
    if (counts == 0).any():
        raise ValueError("an algorithm has no finished run on some map; resampling needs every cell")
    ties = {"tie_tolerance": float(options["tie_tolerance"]), "tie_decimals": options["tie_decimals"]}
    rng = np.random.default_rng(seed)
    out = []
    for b in range(n_boot):
        pick = (rng.random(C.shape) * counts[:, :, None]).astype(np.int64)   # runs of each cell, with replacement
        R = np.take_along_axis(C, pick, axis=2)
        frame = lambda x: pd.DataFrame(x, index=maps, columns=algos)   # noqa: E731
        fr = friedman(frame(np.median(R, axis=2)), tie_correction=options["tie_correction"], **ties)
        sv = np.mean(R, axis=2) if options["sr_on"] == "mean" else np.median(R, axis=2)
        sn = sne_sr(frame(np.min(R, axis=2)), frame(sv), sr_on=options["sr_on"], **ties)
        out.append(pd.DataFrame({"replicate": b, "algorithm": algos, "friedman_rank": np.asarray(fr.rank),
                                 "sne_sr_rank": sn.table["rank"].reindex(algos).to_numpy()}))
    return pd.concat(out, ignore_index=True)
