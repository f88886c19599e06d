"""Statistics of the rl study (stats/rl_study.py) on hand-made run tables."""
import json

import numpy as np
import pandas as pd
import pytest
from statsmodels.stats.multitest import multipletests

from stats.rl_study import holm, info_column, rl_study, warm_cold
from stats.tidy import normalise_runs


def _trace(final, budget=1000, start=100.0, speed=1.0):
    fes = np.unique(np.round(np.linspace(1, budget, 50)).astype(int))
    best = final + (start - final) * np.exp(-speed * 8 * fes / budget)
    return list(map(int, fes)), list(map(float, best))


def _runs(n_maps=12):
    rows = []
    rng = np.random.default_rng(0)
    for m in range(1, n_maps + 1):
        for run in range(2):
            base = 10.0 + m
            for conf, delta, speed, info in (
                    ("MODE", 0.0, 1.0, {}),
                    ("good", -0.5, 2.0, {"rl_feasible_iterations": 100, "rl_goal_iterations": 90, "rl_paths": 90,
                                         "rl_accepted": 5}),
                    ("bad", +0.5, 0.5, {"rl_feasible_iterations": 100, "rl_goal_iterations": 10 * (m % 2),
                                        "rl_paths": 3, "rl_accepted": 0})):
                final = base + delta + 0.01 * rng.standard_normal()
                fes, best = _trace(final, speed=speed)
                rows.append({"study": "rl", "variant": conf, "planner": "MODE" if conf == "MODE" else "QSMODE",
                             "map": f"M{m}", "category": "maze" if m > 6 else "narrow_passage", "run": run,
                             "cost": final, "budget": 1000, "trace_fes": fes, "trace_best": best,
                             "info": json.dumps(info), "status": "ok", "success": True})
    return normalise_runs(pd.DataFrame(rows))


def test_holm_matches_statsmodels():
    p = np.array([0.01, 0.04, 0.03, 0.2, np.nan, 0.001])
    ok = np.isfinite(p)
    ref = multipletests(p[ok], method="holm")[1]
    got = holm(p)
    assert np.allclose(got[ok], ref) and np.isnan(got[~ok])


def test_info_column_reads_json_and_dicts():
    df = pd.DataFrame({"info": [json.dumps({"a": 2}), {"a": 3.5}, "{}", None, json.dumps({"a": True})]})
    v = info_column(df, "a")
    assert v.iloc[0] == 2 and v.iloc[1] == 3.5 and v.iloc[2:].isna().all()


def test_rl_study_counts_goal_shares_signs_and_page():
    r = rl_study(_runs(), reference="MODE", configurations=["MODE", "good", "bad"])
    t = r.table.set_index("configuration")
    assert np.isnan(t.loc["MODE", "goal_share"])                   # no RL part, no share
    assert t.loc["good", "goal_share"] == pytest.approx(0.9)        # pooled over maps and runs
    assert t.loc["good", "maps_at_80"] == 12 and t.loc["bad", "maps_at_80"] == 0
    assert t.loc["bad", "goal_share"] == pytest.approx(0.05)
    assert t.loc["good", "rl_accepted_per_run"] == 5
    # the configuration's view: "better" counts maps where it is cheaper than MODE
    assert (t.loc["good", "better"], t.loc["good", "worse"]) == (12, 0)
    assert (t.loc["bad", "better"], t.loc["bad", "worse"]) == (0, 12)
    assert t.loc["good", "wilcoxon_p_holm"] < 0.05 and t.loc["bad", "wilcoxon_p_holm"] < 0.05
    assert (r.signs["good"] == "+").all() and (r.signs["bad"] == "-").all()
    assert set(r.per_map["configuration"]) == {"MODE", "good", "bad"}
    # good converges faster than MODE, bad slower: Page's test sees both
    assert t.loc["good", "page_p"] < 0.05 and t.loc["bad", "page_p_decreasing"] < 0.05


def test_rl_study_needs_its_reference():
    with pytest.raises(ValueError, match="reference"):
        rl_study(_runs(), reference="nothing")


def test_warm_cold_budget_fractions_and_time_to_target():
    rows = []
    for v, start, speed in (("cold", 100.0, 1.0), ("warm", 20.0, 4.0)):
        for run in range(3):
            fes, best = _trace(10.0, start=start, speed=speed)
            rows.append({"study": "warm_start", "variant": v, "planner": "DQSMODE", "map": "M3", "category": "x",
                         "run": run, "cost": best[-1], "budget": 1000, "trace_fes": fes, "trace_best": best})
    w = warm_cold(normalise_runs(pd.DataFrame(rows)))
    assert len(w) == 1
    row = w.iloc[0]
    assert row["warm_best_at_1pct"] < row["cold_best_at_1pct"]
    assert row["warm_best_at_10pct"] < row["cold_best_at_10pct"]
    assert row["warm_fes_to_within_1pct"] < row["cold_fes_to_within_1pct"] <= 1000
    # the target: within 1 % of the cold runs' median final cost, reached at the first logged point below it
    fes, best = _trace(10.0, start=100.0, speed=1.0)
    first = next(f for f, b in zip(fes, best) if b <= row["cold_final_median"] * 1.01)
    assert row["cold_fes_to_within_1pct"] == first


def test_an_ablation_on_fewer_maps_and_runs_is_paired_with_the_reference_on_its_own_runs():
    full = _runs()
    # "good" on 8 of the 12 maps and the first run only; "bad" everywhere
    keep = ~((full["variant"] == "good") & ((full["run"] > 0) | full["map"].isin(["M9", "M10", "M11", "M12"])))
    r = rl_study(full[keep], reference="MODE", configurations=["MODE", "good", "bad"])
    t = r.table.set_index("configuration")
    assert t.loc["good", "maps"] == 8 and t.loc["good", "runs"] == 8
    assert t.loc["good", "better"] + t.loc["good", "equal"] + t.loc["good", "worse"] == 8
    # "bad" keeps all 12 maps: another configuration's subset does not shrink its comparison
    assert t.loc["bad", "better"] + t.loc["bad", "equal"] + t.loc["bad", "worse"] == 12
    assert r.signs["good"].notna().sum() == 8 and r.signs["bad"].notna().sum() == 12
    # the paired comparison equals rl_study on exactly the paired runs of MODE
    pairs = full[keep & (full["variant"] == "good")][["map", "run"]].apply(tuple, axis=1)
    ref = full[(full["variant"] == "MODE") & full[["map", "run"]].apply(tuple, axis=1).isin(set(pairs))]
    alone = rl_study(pd.concat([ref, full[keep & (full["variant"] == "good")]]), reference="MODE",
                     configurations=["MODE", "good"]).table.set_index("configuration")
    for col in ("better", "equal", "worse", "wilcoxon_p", "page_p"):
        assert t.loc["good", col] == alone.loc["good", col]
