"""Tests of stats/: known values from the paper, scipy agreement, hand-computed examples."""
from __future__ import annotations

import itertools
import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from scipy import stats as st

from report.paper import paper_table
from stats import (check_ranking, friedman, friedman_from_rank_sums, page_convergence, page_trend, posthoc,
                   relative_score, run_all, signed_rank, sne_sr, wilcoxon_categories, wilcoxon_vs_reference)
from stats.descriptive import describe, success_waypoints
from stats.nonparametric import signed_rank_exact_pvalue
from stats.suites import load_suites, name_key, resolve_names
from stats.synthetic import COLUMNS, synthetic_runs
from stats.tidy import best_at, cost_matrix, normalise_runs, trace_at


# ----------------------------------------------------------------------------- paper's numbers

@pytest.mark.parametrize("which", ["table2", "table4"])
def test_score2_from_paper_rank_sums(which):
    t = paper_table(which)
    s2 = relative_score(t["friedman_sum_rank"].to_numpy())
    np.testing.assert_array_equal(np.round(s2, 4), t["sne_sr_score2"].to_numpy())


@pytest.mark.parametrize("which,expected,paper", [("table2", 2.6e-114, 2.12e-114), ("table4", 1.3e-36, 1.06e-36)])
def test_friedman_p_from_paper_rank_sums(which, expected, paper):
    t = paper_table(which)
    r = friedman_from_rank_sums(t["friedman_sum_rank"].to_numpy(), n=50)
    assert r.k == len(t) and r.df == len(t) - 1
    assert not r.tie_correction
    assert r.pvalue == pytest.approx(expected, rel=0.02)
    # a tie correction (factor < 1) raises chi2 and lowers p towards the printed value
    rc = friedman_from_rank_sums(t["friedman_sum_rank"].to_numpy(), n=50, correction_factor=0.999)
    assert rc.pvalue < r.pvalue and rc.pvalue_uncorrected == r.pvalue
    assert paper < r.pvalue
    # mean ranks and ranks as printed
    np.testing.assert_allclose(r.mean_ranks.to_numpy(), t["friedman_mean_rank"].to_numpy(), atol=0.006)
    np.testing.assert_array_equal(r.rank.to_numpy(), t["friedman_rank"].to_numpy())


def test_wilcoxon_all_better_matlab_value():
    r = signed_rank(np.zeros(50), np.linspace(1, 2, 50))
    assert (r.plus, r.equal, r.minus) == (50, 0, 0)
    assert r.r_plus == 1275 and r.r_minus == 0
    assert f"{r.pvalue:.3g}" == "7.56e-10"
    assert r.significant
    # mirror image: reference worse on every map
    r2 = signed_rank(np.linspace(1, 2, 50), np.zeros(50))
    assert (r2.minus, r2.r_minus) == (50, 1275) and r2.pvalue == pytest.approx(r.pvalue)


# ----------------------------------------------------------------------------- Friedman

def test_friedman_agrees_with_scipy_tie_corrected():
    rng = np.random.default_rng(1)
    x = np.round(rng.normal(size=(12, 5)), 1)  # rounding makes ties
    r = friedman(x, tie_correction=True)
    ref = st.friedmanchisquare(*x.T)
    assert r.statistic == pytest.approx(ref.statistic, rel=1e-12)
    assert r.pvalue == pytest.approx(ref.pvalue, rel=1e-10)
    assert r.correction_factor < 1
    ru = friedman(x, tie_correction=False)
    assert ru.statistic == pytest.approx(r.statistic_uncorrected) and ru.statistic < r.statistic
    assert not ru.tie_correction and r.tie_correction


def test_friedman_hand_example_and_missing():
    x = pd.DataFrame({"A": [1, 1, 1, 2], "B": [2, 3, 2, 1], "C": [3, 2, 3, 3]}, dtype=float)
    r = friedman(x, tie_correction=False)
    assert r.sum_ranks.tolist() == [5, 8, 11]
    # chi2 = 12/(4*3*4) * (25+64+121) - 3*4*4 = 4.5
    assert r.statistic == pytest.approx(4.5)
    assert r.rank.tolist() == [1, 2, 3]
    # a NaN ranks last
    x.loc[0, "A"] = np.nan
    r2 = friedman(x)
    assert r2.ranks.loc[0, "A"] == 3


# ----------------------------------------------------------------------------- SNE-SR

def test_sne_sr_hand_3x3():
    best = pd.DataFrame({"A": [1.0, 3.0, 2.0], "B": [2.0, 3.0, 1.0], "C": [4.0, 6.0, 2.0]})
    mean = pd.DataFrame({"A": [1.5, 3.5, 2.5], "B": [2.5, 3.5, 1.5], "C": [4.5, 6.0, 3.0]})
    t = sne_sr(best, mean).table
    # ne: M1 .25 .5 1; M2 .5 .5 1; M3 1 .5 1 -> SNE .875 .75 1.5
    np.testing.assert_allclose(t["sne"], [0.875, 0.75, 1.5])
    np.testing.assert_allclose(t["score1"], [50 * 0.75 / 0.875, 50.0, 25.0])
    # ranks by mean: M1 1 2 3; M2 1.5 1.5 3; M3 2 1 3 -> SR 2.25 2.25 4.5
    np.testing.assert_allclose(t["sr"], [2.25, 2.25, 4.5])
    np.testing.assert_allclose(t["score2"], [50.0, 50.0, 25.0])
    np.testing.assert_allclose(t["score"], [50 * 0.75 / 0.875 + 50, 100.0, 50.0])
    assert t["rank"].tolist() == [2, 1, 3]


# ----------------------------------------------------------------------------- Wilcoxon

@pytest.mark.parametrize("seed", range(5))
def test_wilcoxon_exact_agrees_with_scipy(seed):
    rng = np.random.default_rng(seed)
    n = 6 + seed
    x = rng.normal(size=n)
    y = x + rng.normal(0.3, 1.0, size=n)
    r = signed_rank(x, y, method="exact", tolerance=0.0)
    ref = st.wilcoxon(y, x, method="exact")
    ranks = st.rankdata(np.abs(y - x))
    assert r.r_plus == pytest.approx(ranks[(y - x) > 0].sum())
    assert r.pvalue == pytest.approx(ref.pvalue, rel=1e-12)


def test_wilcoxon_exact_with_ties_by_enumeration():
    d = np.array([1, 1, 2, 3, 3, 3, -4, 5, -5, 6], dtype=float)
    ranks = st.rankdata(np.abs(d))
    rp = ranks[d > 0].sum()
    sums = np.array([sum(r for r, s in zip(ranks, signs) if s) for signs in itertools.product([0, 1], repeat=d.size)])
    p_enum = min(1.0, 2 * min(np.mean(sums <= rp + 1e-9), np.mean(sums >= rp - 1e-9)))
    assert signed_rank_exact_pvalue(ranks, rp) == pytest.approx(p_enum, rel=1e-12)
    r = signed_rank(np.zeros(d.size), d, method="exact", tolerance=0.0)
    assert r.pvalue == pytest.approx(p_enum, rel=1e-12)


def test_wilcoxon_approx_agrees_with_scipy_no_correction():
    rng = np.random.default_rng(7)
    x = rng.normal(size=40)
    y = np.round(x + rng.normal(0.2, 1.0, size=40), 1)  # ties in |d|
    x = np.round(x, 1)
    r = signed_rank(x, y, tolerance=0.0, drop_equal=False)
    ref = st.wilcoxon(y, x, method="approx", correction=False, zero_method="wilcox")
    assert r.pvalue == pytest.approx(ref.pvalue, rel=1e-9)


def test_wilcoxon_tolerance_and_counts():
    ref = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    oth = np.array([1.00005, 2.5, 2.0, 4.0, np.nan])
    r = signed_rank(ref, oth, tolerance=1e-4)
    assert (r.plus, r.equal, r.minus) == (1, 2, 1)
    assert r.n_used == 2  # equal pairs dropped, NaN pair left out
    r0 = signed_rank(ref, oth, tolerance=0.0)
    assert (r0.plus, r0.equal, r0.minus) == (2, 1, 1)


def test_wilcoxon_table_holm_and_categories():
    rng = np.random.default_rng(3)
    m = pd.DataFrame({"REF": rng.normal(10, 1, 30)})
    m["X"] = m["REF"] + 1 + rng.normal(0, 0.1, 30)
    m["Y"] = m["REF"] + rng.normal(0, 1, 30)
    m["Z"] = m["REF"]
    w = wilcoxon_vs_reference(m, "REF")
    t = w.table
    assert t.loc["X", "plus"] == 30 and t.loc["X", "significant"]
    assert t.loc["Z", "equal"] == 30 and t.loc["Z", "pvalue"] == 1.0
    # Holm: adjusted >= raw, monotone in the raw order
    assert (t["pvalue_holm"] >= t["pvalue"] - 1e-15).all()
    cats = pd.Series(["a"] * 10 + ["b"] * 20, index=m.index)
    c = wilcoxon_categories(w.signs, cats)
    x = c[c["algorithm"] == "X"].set_index("category")
    assert x.loc["a", "plus"] == 10 and x.loc["b", "plus"] == 20
    assert (c["plus"] + c["equal"] + c["minus"] == c["n"]).all()


# ----------------------------------------------------------------------------- Page

def test_page_hand_example():
    x = np.array([[1.0, 2.0, 3.0], [1.0, 3.0, 2.0], [2.0, 1.0, 3.0]])
    r = page_trend(x, method="asymptotic")
    # column rank sums 4, 6, 8 -> L = 1*4 + 2*6 + 3*8 = 40
    np.testing.assert_array_equal(r.column_rank_sums, [4, 6, 8])
    assert r.statistic == 40
    # E[L] = 3*3*16/4 = 36, Var = 3*9*4*8/144 = 6
    z = (40 - 36) / np.sqrt(6)
    assert r.pvalue == pytest.approx(st.norm.sf(z))


@pytest.mark.parametrize("shape,method", [((10, 19), "asymptotic"), ((4, 3), "exact"), ((6, 5), "auto")])
def test_page_agrees_with_scipy(shape, method):
    rng = np.random.default_rng(sum(shape))
    x = rng.normal(size=shape) + np.linspace(0, 1.0, shape[1])
    r = page_trend(x, method=method)
    ref = st.page_trend_test(x, method=method)
    assert r.statistic == pytest.approx(ref.statistic)
    assert r.pvalue == pytest.approx(ref.pvalue, rel=1e-9)


def test_page_direction_reading():
    rng = np.random.default_rng(0)
    inc = np.linspace(-5, 0, 19) + rng.normal(0, 0.05, (10, 19))  # A - B grows towards 0: A ahead early
    r = page_trend(inc, labels=("DQSMODE", "MODE"))
    assert r.pvalue < 0.05 and "DQSMODE converges faster" in r.direction
    r2 = page_trend(inc[:, ::-1], labels=("DQSMODE", "MODE"))
    assert r2.pvalue_decreasing < 0.05 and "MODE converges faster" in r2.direction
    assert "DQSMODE converges" not in r2.direction
    flat = np.tile(np.array([0.0, 1.0, -1.0, 2.0, -2.0]), (6, 1))  # the same shuffled order in every row,
    flat = np.concatenate([flat, flat[:, ::-1]])                    # and its reverse: no trend at all
    r3 = page_trend(flat)
    assert r3.statistic == r3.statistic_decreasing and r3.direction == "no significant trend"


def test_page_convergence_on_traces():
    df = normalise_runs(synthetic_runs(algorithms=["DQSMODE", "MODE"], maps=["M2", "M5", "M14", "M38"],
                                       n_runs=3, sensitivity=False, warm_start=False, failed_rate=0.0))
    pc = page_convergence(df, "DQSMODE", "MODE")
    assert pc.differences.shape[1] == 19 and pc.result.n_cols == 19
    assert pc.result.pvalue < 0.05 and "DQSMODE converges faster" in pc.result.direction
    pc2 = page_convergence(df, "MODE", "DQSMODE")
    assert "DQSMODE converges faster" in pc2.result.direction  # B faster when the roles swap


def test_trace_at_step_function():
    v = trace_at([1, 10, 20], [5.0, 3.0, 2.0], np.array([0, 1, 9, 10, 15, 25]))
    np.testing.assert_array_equal(v, [5, 5, 5, 3, 3, 2])
    assert np.isnan(trace_at([], [], np.array([1]))).all()


def test_best_at_logged_value_and_nan_before_the_first():
    fes, best = [10, 20, 40], [5.0, 3.0, 2.0]
    assert [best_at(fes, best, a) for a in (10, 19, 20, 39, 40, 1000)] == [5, 5, 3, 3, 2, 2]
    assert np.isnan(best_at(fes, best, 9))       # trace_at would give the first value here
    assert np.isnan(best_at([], [], 5))


# ----------------------------------------------------------------------------- post-hoc

def test_posthoc_nemenyi_critical_difference():
    rng = np.random.default_rng(2)
    x = rng.normal(size=(30, 4)) + np.array([0, 0.2, 1.0, 2.0])
    ph = posthoc(x, method="nemenyi")
    # Demsar (2006) Table 5a: q_0.05 = 2.569 for k = 4
    assert ph.critical_difference == pytest.approx(2.569 * np.sqrt(4 * 5 / (6 * 30)), rel=1e-3)
    p = ph.pvalues.to_numpy()
    np.testing.assert_allclose(p, p.T)
    assert p[0, 3] < 0.05
    phc = posthoc(x, method="conover")
    assert phc.pvalues.shape == (4, 4) and phc.p_adjust == "holm"


# ----------------------------------------------------------------------------- ranking check

def test_check_ranking(tmp_path):
    exp = pd.DataFrame({"algorithm": ["A", "B", "C"], "friedman_rank": [1, 2, 3], "sne_sr_rank": [1, 2, 3]})
    prod = pd.DataFrame({"algorithm": ["A", "B", "C"], "friedman_rank": [2, 1, 3], "sne_sr_rank": [1, 2, 3]})
    assert not check_ranking(prod, exp).ok
    assert check_ranking(prod, exp, tolerance=1).ok
    assert not check_ranking(prod.iloc[:2], exp, tolerance=1).ok
    assert check_ranking(prod.iloc[:2], exp, tolerance=1, allow_missing=True).ok
    exp.to_csv(tmp_path / "e.csv", index=False)
    prod.to_csv(tmp_path / "p.csv", index=False)
    cmd = [sys.executable, "-m", "stats", "check-ranking", str(tmp_path / "p.csv"), str(tmp_path / "e.csv")]
    bad = subprocess.run(cmd, capture_output=True, text=True)
    assert bad.returncode == 1 and "REGRESSION" in bad.stdout and "regressed" in bad.stdout
    good = subprocess.run(cmd + ["--tolerance", "1"], capture_output=True, text=True)
    assert good.returncode == 0 and "OK" in good.stdout


# ----------------------------------------------------------------------------- tables and the pipeline

def test_names_and_suites(tmp_path):
    assert name_key("A*") == name_key("AStar") == "astar"
    assert resolve_names(["RRT*", "X"], ["RRTstar", "DE"]) == (["RRTstar"], ["X"])
    p = tmp_path / "s.json"
    p.write_text(json.dumps({"options": {"bogus": 1}}))
    with pytest.raises(ValueError):
        load_suites(p)


def test_synthetic_schema_and_descriptive():
    df = synthetic_runs(maps=["M1", "M22"], n_runs=3, sensitivity_runs=1)
    assert list(df.columns) == COLUMNS
    assert (df["status"] == "failed").any() and (~df["success"] & df["cost"].notna()).any()
    assert {"main", "sensitivity", "warm_start"} <= set(df["study"])
    d = describe(normalise_runs(df[df["study"] == "main"]))
    assert (d["n_runs"] == 3).all()
    failed = d[d["n_failed"] > 0]
    assert len(failed) and (failed["n_no_cost"] >= 1).all()
    ok = failed[failed["n_no_cost"] < failed["n_runs"]]
    assert np.isfinite(ok["median"]).all()  # the remaining runs still give statistics
    sw = success_waypoints(normalise_runs(df[df["study"] == "main"]), ["DQSMODE"])
    # waypoint planners: nd interior + start + goal, M1 has nd = 1
    assert sw.set_index("map").loc["M1", "best_waypoints"] == 3
    # open field: exact ties of the straight line among the good algorithms
    med = cost_matrix(normalise_runs(df[df["study"] == "main"]), "median", algorithms=["DQSMODE", "QSMODE"])
    assert med.loc["M1", "DQSMODE"] == med.loc["M1", "QSMODE"]


def test_run_all_full_and_partial(tmp_path):
    df = normalise_runs(synthetic_runs(maps=["M1", "M2", "M24", "M38"], n_runs=3, sensitivity_runs=2))
    man = run_all(df, load_suites(None), tmp_path / "full", log=lambda m: None)
    assert man["suites"]["metaheuristics"]["computed"] and man["suites"]["classical"]["computed"]
    for f in ("descriptive.csv", "table3.csv", "metaheuristics_summary.csv", "classical_ranking.csv",
              "metaheuristics_wilcoxon_categories.csv", "page.json", "sensitivity.csv", "warm_start_tests.csv",
              "classical_posthoc.csv", "manifest.json"):
        assert (tmp_path / "full" / f).stat().st_size > 0, f
    s = pd.read_csv(tmp_path / "full" / "metaheuristics_summary.csv")
    assert list(s.columns[:15]) == list(paper_table("table2").columns)
    # the produced ranking passes its own check
    rk = tmp_path / "full" / "metaheuristics_ranking.csv"
    assert check_ranking(rk, rk).ok
    # partial table: a few algorithms, no studies, no reference of one suite
    part = df[(df["study"] == "main") & df["planner"].isin(["DE", "GA", "A*"])]
    man2 = run_all(part, load_suites(None), tmp_path / "part", log=lambda m: None)
    assert man2["suites"]["metaheuristics"]["computed"]
    assert not man2["suites"]["classical"]["computed"]
    notes = " ".join(man2["notes"])
    assert "sensitivity" in notes and "warm_start" in notes and "page" in notes and "reference" in notes
    assert not (tmp_path / "part" / "metaheuristics_wilcoxon.csv").exists()


def test_cli_all(tmp_path):
    df = synthetic_runs(algorithms=["DE", "QSMODE", "DQSMODE"], maps=["M1", "M2", "M5"], n_runs=2,
                        sensitivity=False, warm_start=False, page_pair=None)
    df.to_parquet(tmp_path / "runs.parquet")
    (tmp_path / "suites.json").write_text(json.dumps({"mine": {"algorithms": ["DE", "QSMODE", "DQSMODE"],
                                                               "reference": "DQSMODE"}}))
    r = subprocess.run([sys.executable, "-m", "stats", "all", str(tmp_path / "runs.parquet"), "--suites",
                        str(tmp_path / "suites.json"), "--out", str(tmp_path / "st")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "suite mine" in r.stdout
    w = pd.read_csv(tmp_path / "st" / "mine_wilcoxon.csv")
    assert set(w["algorithm"]) == {"DE", "QSMODE"}
