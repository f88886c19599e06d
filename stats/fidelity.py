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

import pandas as pd

__all__ = ["COMBINATION", "substituted_rankings"]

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
