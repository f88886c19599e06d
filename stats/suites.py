"""The suites file (SUITES.json): which algorithms are compared, and how.

Layout (every part optional; docs/statistics.md)::

    {
      "metaheuristics": {"algorithms": ["GA", "DE", ...], "reference": "DQSMODE",
                         "paper_table": "table2"},
      "classical":      {"algorithms": ["A*", ...], "reference": "DQSMODE",
                         "paper_table": "table4"},
      "page":           {"a": "DQSMODE", "b": "MODE", "maps": ["M5", ...]},
      "sensitivity":    {"planner": "DQSMODE", "params": ["p_rl_init", "p_rl_min"]},
      "table3":         {"algorithms": ["A*", "Dijkstra", ...]},
      "rl_study":       {"reference": "MODE", "configurations": ["MODE", "QSMODE", ...],
                         "figure_maps": ["M3", ...], "warm_planner": "DQSMODE"},
      "violin_exclude": ["BAS", "CMAES", "PSO"],
      "convergence_top": 7,
      "options":        {"tie_correction": true, "wilcoxon_method": "approx",
                         "wilcoxon_tolerance": 1e-4, "alpha": 0.05,
                         "posthoc": "nemenyi", "sr_on": "mean",
                         "tie_tolerance": 1e-8, "tie_decimals": null}
    }

Every top-level key other than the reserved ones (:data:`RESERVED`) whose
value is an object with ``algorithms`` is a suite. Algorithm names are
matched to the table's planner names loosely (:func:`name_key`: case,
punctuation and ``*`` = ``star`` ignored), so ``A*`` finds ``AStar``.
"""
from __future__ import annotations

import copy
import json
import re
from pathlib import Path

__all__ = ["METAHEURISTICS", "CLASSICAL", "DEFAULT_SUITES", "DEFAULT_OPTIONS", "RESERVED",
           "load_suites", "check_tie_options", "suite_definitions", "options", "name_key", "resolve_names"]

#: Paper Table 2's 18 algorithms (16 metaheuristics, QSMODE, DQSMODE).
METAHEURISTICS = ["GA", "DE", "SA", "PSO", "ABC", "CSO", "CSOA", "FA", "BAS", "TLBO", "GWO", "MFO",
                  "WOA", "HHO", "CMAES", "IMODEII", "QSMODE", "DQSMODE"]
#: Paper Table 4's 8 algorithms.
CLASSICAL = ["A*", "Dijkstra", "RRT", "RRT*", "APF", "DWA", "QSMODE", "DQSMODE"]

DEFAULT_OPTIONS = {
    "tie_correction": True,       # Friedman: divide chi2 by the tie factor (scipy's choice)
    "wilcoxon_method": "approx",  # MATLAB signrank normal approximation; "exact" or "auto"
    "wilcoxon_tolerance": 1e-4,   # |mean difference| <= this counts "=" (the paper prints 4 decimals)
    "alpha": 0.05,
    "posthoc": "nemenyi",         # or "conover"
    "sr_on": "mean",              # SNE-SR's SR ranks per-map mean costs (spec); "median" as the paper's numbers
    "tie_tolerance": 1e-8,        # Friedman and SR ranks: values within this of each other tie (CEC convention)
    "tie_decimals": None,         # or round to this many decimals before ranking (4: the paper's printed precision)
    # anytime measures and the Bayesian test (stats/anytime.py, stats/bayesian.py; docs/statistics.md)
    "anytime_delta_min": 1e-4,    # targets f_ref (1 + delta), delta log-spaced from this ...
    "anytime_delta_max": 10.0,    # ... up to this common upper value
    "anytime_targets": 51,        # number of targets (ten per decade)
    "rope": 0.01,                 # region of practical equivalence: +-1 % of the reference
    "bayes_samples": 10000,       # posterior samples of the Bayesian signed-rank test
}

DEFAULT_SUITES = {
    "metaheuristics": {"algorithms": METAHEURISTICS, "reference": "DQSMODE", "paper_table": "table2"},
    "classical": {"algorithms": CLASSICAL, "reference": "DQSMODE", "paper_table": "table4"},
    "page": {"a": "DQSMODE", "b": "MODE"},
    "sensitivity": {"planner": "DQSMODE", "params": ["p_rl_init", "p_rl_min"]},
    "table3": {"algorithms": CLASSICAL},
    "violin_exclude": ["BAS", "CMAES", "PSO"],
    "convergence_top": 7,
    "options": DEFAULT_OPTIONS,
}

RESERVED = ("page", "sensitivity", "table3", "violin_exclude", "convergence_top", "options", "warm_start",
            "rl_study", "fidelity")


def load_suites(path: str | Path | None) -> dict:
    """Read SUITES.json (``None``: the paper's defaults). Unknown option names
    are refused; missing parts take the defaults of :data:`DEFAULT_SUITES`
    only when the file defines no suite at all."""
    if path is None:
        return copy.deepcopy(DEFAULT_SUITES)
    with open(path) as fh:
        cfg = json.load(fh)
    if not isinstance(cfg, dict):
        raise ValueError(f"{path}: expected a JSON object")
    for k, v in cfg.items():
        if k in RESERVED:
            continue
        if not isinstance(v, dict) or not isinstance(v.get("algorithms"), list):
            raise ValueError(f"{path}: suite {k!r} must be an object with a list 'algorithms'")
    bad = set(cfg.get("options", {})) - set(DEFAULT_OPTIONS)
    if bad:
        raise ValueError(f"{path}: unknown option(s) {sorted(bad)}; valid: {sorted(DEFAULT_OPTIONS)}")
    check_tie_options(cfg.get("options", {}), str(path))
    return cfg


def check_tie_options(opts: dict, where: str = "options") -> None:
    """Refuse a ``tie_tolerance`` that is not a number >= 0 and a
    ``tie_decimals`` that is neither null nor an integer >= 0."""
    if "tie_tolerance" in opts:
        t = opts["tie_tolerance"]
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not t >= 0 or t == float("inf"):
            raise ValueError(f"{where}: options.tie_tolerance must be a finite number >= 0, got {t!r}")
    if "tie_decimals" in opts:
        d = opts["tie_decimals"]
        if d is not None and (isinstance(d, bool) or not isinstance(d, int) or d < 0):
            raise ValueError(f"{where}: options.tie_decimals must be null or an integer >= 0, got {d!r}")


def suite_definitions(cfg: dict) -> dict[str, dict]:
    return {k: v for k, v in cfg.items() if k not in RESERVED and isinstance(v, dict) and "algorithms" in v}


def options(cfg: dict) -> dict:
    o = dict(DEFAULT_OPTIONS)
    o.update(cfg.get("options", {}))
    return o


def name_key(name: str) -> str:
    """Loose key of an algorithm name: ``A*`` == ``AStar`` == ``astar``."""
    return re.sub(r"[^a-z0-9]", "", str(name).lower().replace("*", "star"))


def resolve_names(wanted, available) -> tuple[list[str], list[str]]:
    """Map the wanted names to the available ones (loose match), keeping the
    wanted order. Returns (found names as spelled in ``available``, missing)."""
    avail = {name_key(a): a for a in available}
    found, missing = [], []
    for w in wanted:
        a = avail.get(name_key(w))
        (found.append(a) if a is not None else missing.append(w))
    return found, missing
