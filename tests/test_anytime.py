"""Anytime measures (stats/anytime.py), the Bayesian signed-rank test (stats/bayesian.py) and the
IOHprofiler export (stats/ioh.py) against hand-computed values and iohinspector."""
import json
import warnings

import numpy as np
import pandas as pd
import pytest

from stats.anytime import anytime, deltas
from stats.bayesian import bayes_signed_rank, bayesian_pairs
from stats.ioh import export_ioh
from stats.tidy import normalise_runs


def _run(planner, m, run, fes, best, budget=100, status="ok"):
    return {"study": "main", "planner": planner, "map": m, "run": run, "status": status,
            "cost": best[-1] if status == "ok" and len(best) else np.nan, "budget": budget, "fes_used": budget,
            "trace_fes": list(fes), "trace_best": list(best), "category": "x", "experiment": "t"}


REF = pd.Series({"M3": 10.0, "M5": 20.0})
OPT = {"delta_min": 1e-2, "delta_max": 1.0, "n_targets": 3}     # targets ref * (2, 1.1, 1.01)


def _table():
    rows = [
        # A on M3: run 0 hits 20 at 10, 11 at 50, 10.1 never; run 1 hits all three at 1
        _run("A", "M3", 0, [1, 10, 50, 100], [30.0, 19.0, 10.5, 10.5]),
        _run("A", "M3", 1, [1, 10, 50, 100], [10.0, 10.0, 10.0, 10.0]),
        # B on M3: never within 2x the reference
        _run("B", "M3", 0, [1, 10, 50, 100], [50.0, 40.0, 30.0, 25.0]),
        _run("B", "M3", 1, [1, 10, 50, 100], [50.0, 40.0, 30.0, 21.0]),
        # A and B on M5 (reference 20): A hits 40 at 50; B hits 40 and 22 at 100
        _run("A", "M5", 0, [1, 50, 100], [90.0, 39.0, 39.0], budget=100),
        _run("B", "M5", 0, [1, 50, 100], [90.0, 41.0, 21.0], budget=100),
        # a failed run and a classical planner without trace are left out
        _run("A", "M5", 1, [], [], status="failed"),
        {**_run("C", "M3", 0, [], []), "cost": 12.0},
    ]
    return normalise_runs(pd.DataFrame(rows))


def test_ecdf_and_art_equal_hand_computed_values():
    r = anytime(_table(), reference=REF, options={**OPT, "n_fractions": 3, "fraction_min": 0.01})
    assert np.allclose(r.deltas, [1.0, 0.1, 0.01])
    e = r.ecdf.set_index(["algorithm", "fraction"])["ecdf"]
    # A: (map, target, run) triples: M3 run0 hits at 0.1, 0.5, never; run1 at 0.01 x3; M5 run0 at 0.5, never, never
    # by 0.01: 3 of 9; by 0.1: 4 of 9; by 1: 6 of 9
    assert e[("A", 0.01)] == pytest.approx(3 / 9) and e[("A", 0.1)] == pytest.approx(4 / 9)
    assert e[("A", 1.0)] == pytest.approx(6 / 9)
    # B: M3 nothing (6 triples); M5 hits 40 and 22 at 1.0, 20.2 never: 2 of 9 by 1, 0 before
    assert e[("B", 0.1)] == 0 and e[("B", 1.0)] == pytest.approx(2 / 9)
    art = r.art.set_index(["algorithm", "map", "target_index"])
    # A, M3, target 20: run0 hits at 10, run1 at 1 -> (10 + 1) / 2
    assert art.loc[("A", "M3", 0), "aRT"] == pytest.approx(5.5)
    # A, M3, target 10.1: only run1 (at 1); run0 spends its 100 -> (100 + 1) / 1
    assert art.loc[("A", "M3", 2), "aRT"] == pytest.approx(101.0) and art.loc[("A", "M3", 2), "successes"] == 1
    assert np.isinf(art.loc[("B", "M3", 0), "aRT"]) and art.loc[("B", "M5", 1), "aRT"] == pytest.approx(100)
    assert any("C" in n for n in r.notes) and any("1 failed" in n for n in r.notes)


def test_aocc_is_zero_at_the_reference_from_the_start_and_grows_with_later_convergence():
    rows = [_run("A", "M3", i, [1, 10, 50, 100], b) for i, b in enumerate([
        [10.0, 10.0, 10.0, 10.0],         # at the reference from the first evaluation
        [20.0, 10.0, 10.0, 10.0],         # there from evaluation 10
        [20.0, 20.0, 10.0, 10.0],         # from 50
        [20.0, 20.0, 20.0, 10.0],         # from 100
        [100.0, 100.0, 100.0, 100.0]])]   # never within delta_max
    r = anytime(normalise_runs(pd.DataFrame(rows)), reference=REF, options=OPT)
    a = r.aocc.sort_values("run")["aocc"].to_numpy()
    assert a[0] == 0.0 and a[-1] == 1.0
    assert np.all(np.diff(a) > 0)
    # delta = 1 (q = 1) over evaluations 1..9, then 0: 9 of 100
    assert a[1] == pytest.approx(9 / 100) and a[2] == pytest.approx(49 / 100) and a[3] == pytest.approx(99 / 100)


def test_aocc_ranking_orders_by_the_median_aocc():
    rows = []
    for m in ("M3", "M5"):
        f = REF[m]
        rows += [_run("early", m, 0, [1, 10, 50, 100], [3 * f, f, f, f]),
                 _run("late", m, 0, [1, 10, 50, 100], [3 * f, 3 * f, 1.5 * f, f]),
                 _run("never", m, 0, [1, 10, 50, 100], [9 * f] * 4)]
    r = anytime(normalise_runs(pd.DataFrame(rows)), reference=REF, options=OPT)
    rk = r.aocc_ranking()
    assert list(rk["algorithm"]) == ["early", "late", "never"] and list(rk["aocc_rank"]) == [1, 2, 3]
    assert rk["aocc_median"].iloc[0] == pytest.approx(0.09) and rk["aocc_median"].iloc[2] == 1.0


def test_deltas_are_checked():
    with pytest.raises(ValueError, match="delta_min < delta_max"):
        deltas(1.0, 0.1, 5)


def test_bayesian_identical_columns_are_practically_equivalent():
    x = np.random.default_rng(0).normal(0.05, 0.02, 50)
    r = bayes_signed_rank(x, x.copy(), rope=0.01, nsamples=5000)
    assert r["p_equivalent"] > 0.99 and r["n"] == 50


def test_bayesian_shift_beyond_the_rope_goes_to_the_right_side():
    rng = np.random.default_rng(1)
    a = rng.normal(0.0, 0.002, 40)
    b = a + 0.05 + rng.normal(0, 0.002, 40)                # b's costs 5 % higher: a is better
    r = bayes_signed_rank(a, b, rope=0.01, nsamples=5000)
    assert r["p_a_better"] > 0.99 and r["p_b_better"] < 0.01
    r2 = bayes_signed_rank(b, a, rope=0.01, nsamples=5000)
    assert r2["p_b_better"] > 0.99                          # the convention follows the argument order
    t = bayesian_pairs(pd.DataFrame({"a": a, "b": b}), [("a", "b")], rope=0.01, nsamples=5000)
    assert t["maps_a_better"].iloc[0] == 40 and t["p_a_better"].iloc[0] > 0.99
    # seeded: the same probabilities twice
    assert bayes_signed_rank(a, b, seed=3, nsamples=2000) == bayes_signed_rank(a, b, seed=3, nsamples=2000)


def test_ioh_export_loads_in_iohinspector_with_every_run_and_the_same_ecdf(tmp_path):
    iohinspector = pytest.importorskip("iohinspector")
    import polars as pl
    from iohinspector.metrics import get_data_ecdf
    from stats.synthetic import synthetic_runs
    runs = synthetic_runs(algorithms=["DE", "DQSMODE", "A*"], maps=["M3", "M14"], n_runs=4,
                          sensitivity=False, warm_start=False)
    written = export_ioh(runs, tmp_path)
    ok = runs[(runs["status"] == "ok") & (runs["planner"] != "A*")]
    assert written == ok.groupby("planner").size().to_dict()
    meta = json.loads((tmp_path / "DE" / "IOHprofiler_f3_M3.json").read_text())
    assert meta["maximization"] is False and meta["function_id"] == 3
    assert meta["scenarios"][0]["dimension"] == 2 and [r["instance"] for r in meta["scenarios"][0]["runs"]] == [0, 1, 2, 3]
    dm = iohinspector.DataManager()
    with warnings.catch_warnings():
        warnings.simplefilter("error")                   # a malformed file is only a warning there
        for p in written:
            dm.add_folder(str(tmp_path / p))
    ov = dm.overview.to_pandas()
    counts = ov.groupby(["algorithm_name", "function_name"]).size().to_dict()
    assert counts == ok.groupby(["planner", "map"]).size().to_dict()
    data = dm.load(monotonic=True, include_meta_data=True)
    assert data.group_by("data_id").agg(pl.col("evaluations").min())["evaluations"].to_list() == [1] * len(ov)
    # ECDF on one map: ours (many targets) against iohinspector's on the normalised precision
    ref = runs[(runs["map"] == "M14") & (runs["status"] == "ok")]["cost"].min()
    opt = {"delta_min": 1e-3, "delta_max": 10.0, "n_targets": 1001}
    ours = anytime(runs[runs["map"] == "M14"], algorithms=["DE"], reference=pd.Series({"M14": ref}),
                   options={**opt, "n_fractions": 7, "fraction_min": 0.01})
    budget = int(runs[runs["map"] == "M14"]["budget"].iloc[0])
    d = data.filter((pl.col("function_name") == "M14") & (pl.col("algorithm_name") == "DE"))
    d = d.with_columns(((pl.col("raw_y") - ref) / ref).clip(lower_bound=0.0).alias("delta")).select(
        ["data_id", "algorithm_name", "evaluations", "delta"])
    evals = [int(np.ceil(f * budget)) for f in ours.ecdf["fraction"]]
    theirs = get_data_ecdf(d, fval_var="delta", f_min=opt["delta_min"], f_max=opt["delta_max"], scale_f_log=True,
                           eval_values=evals)
    theirs = theirs.set_index("evaluations")["eaf"]
    for f, e, v in zip(ours.ecdf["fraction"], evals, ours.ecdf["ecdf"]):
        assert v == pytest.approx(theirs[e], abs=2e-3), (f, e)
