"""scripts/measure_startup.py's estimate of the paper experiment from measured per-run times."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _module():
    spec = importlib.util.spec_from_file_location("measure_startup", ROOT / "scripts/measure_startup.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


class _Cls:
    def __init__(self, family):
        self.family = family


REG = {"DE": _Cls("metaheuristic"), "DQSMODE": _Cls("rl"), "A*": _Cls("classical")}


def _runs(times):
    rows = [{"study": "main", "planner": p, "map": m, "run": i, "wall_time": t}
            for (p, m), ts in times.items() for i, t in enumerate(ts)]
    return pd.DataFrame(rows)


def test_full_budget_times_count_thirty_runs_of_each_mean():
    runs = _runs({("DE", "M1"): [1.0, 2.0, 3.0], ("DQSMODE", "M1"): [4.0, 4.0, 4.0], ("A*", "M1"): [0.5] * 3})
    est = _module().paper_estimate(runs, {"runs": 3, "budget_scale": 1.0}, REG)
    assert est["main"] == pytest.approx(30 * (2.0 + 4.0 + 0.5))
    assert est["sensitivity"] == pytest.approx(4.0 * 8 * 20) and est["warm_start"] == pytest.approx(4.0 * 10)


def test_a_fraction_of_the_budget_scales_the_waypoint_planners_only():
    runs = _runs({("DE", "M1"): [0.2] * 3, ("A*", "M1"): [0.5] * 3})
    est = _module().paper_estimate(runs, {"runs": 3, "budget_scale": 0.1}, REG)
    assert est["main"] == pytest.approx(30 * (2.0 + 0.5))


def test_runs_outside_the_main_study_are_left_out():
    runs = _runs({("DE", "M1"): [1.0] * 3})
    extra = runs.assign(study="sensitivity", wall_time=100.0)
    est = _module().paper_estimate(pd.concat([runs, extra]), {"runs": 3, "budget_scale": 1.0}, REG)
    assert est["main"] == pytest.approx(30.0)
