"""The paper-run tables (report/paper_run.py) on a synthetic experiment."""
import json

import numpy as np
import pandas as pd
import pytest

from report.paper import paper_table, ranking_agreement
from report.paper_run import TIE_RULES, write_paper_run
from stats.pipeline import suite_statistics
from stats.suites import CLASSICAL, METAHEURISTICS
from stats.synthetic import synthetic_runs
from stats.tidy import main_runs

MAPS = ["M1", "M3", "M5", "M14", "M16", "M20", "M22", "M24", "M38", "M46", "M49"]


@pytest.fixture(scope="module")
def runs():
    return synthetic_runs(algorithms=list(dict.fromkeys(METAHEURISTICS + CLASSICAL)), maps=MAPS, n_runs=5,
                          sensitivity=False, warm_start=False)


def test_tables_files_and_the_3_run_ranks(runs, tmp_path):
    t = write_paper_run(runs, tmp_path)
    for f in ("tables.md", "table2.csv", "table4.csv", "tau.csv", "table3.csv", "medians.csv", "summary.json"):
        assert (tmp_path / f).exists(), f
    t2 = pd.read_csv(tmp_path / "table2.csv").set_index("algorithm")
    assert len(t2) == 18 and t2["friedman_rank_paper"].notna().all()
    # the 3-run ranks are those of runs 0-2 alone
    early = main_runs(runs)
    early = early[early["run"] < 3]
    r3 = suite_statistics(early, METAHEURISTICS, None)["ranking"].set_index("algorithm")
    assert (t2["friedman_rank_3runs"] == r3["friedman_rank"].reindex(t2.index)).all()
    assert json.loads((tmp_path / "summary.json").read_text())["runs_per_planner_and_map"] == 5
    tau = pd.read_csv(tmp_path / "tau.csv")
    assert len(tau) == 2 * len(TIE_RULES) * 2 * 2         # suites x tie rules x (all, 3 runs) x rankings
    # tau at all runs with the default rule is ranking_agreement's
    ours = suite_statistics(main_runs(runs), METAHEURISTICS, None)["ranking"]
    want = ranking_agreement(ours, paper_table("table2"))["friedman_rank"]["tau"]
    row = tau[(tau.suite == "metaheuristics") & (tau.ranking == "friedman_rank") & (tau.runs == 5)
              & (tau.tie_rule == "1e-8 (default)")]
    assert row["tau"].iloc[0] == pytest.approx(want)
    med = pd.read_csv(tmp_path / "medians.csv")
    assert set(med["map"]) == {"M1", "M16", "M22", "M24", "M49"} and med["ours"].notna().all()


def test_paper_like_variants_take_their_planners_place(runs, tmp_path):
    v = main_runs(runs)
    v = v[v["planner"] == "CMAES"].copy()
    v["cost"] = 0.5 * v["cost"]                             # a variant far better than everything
    t = write_paper_run(runs, tmp_path, paper_like=v)
    tau = t["tau"]
    pl = tau[(tau.settings == "paper-like") & (tau.suite == "metaheuristics")]
    assert len(pl) == len(TIE_RULES) * 2 * 2
    std = tau[(tau.settings == "standard") & (tau.suite == "metaheuristics")]
    # CMAES is last in the paper: moving it to first lowers the agreement
    assert (pl["tau"].to_numpy() < std["tau"].to_numpy()).all()
    assert np.isfinite(pl["tau"]).all()
