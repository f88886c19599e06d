"""The tie tolerance of the rankings (Friedman, SNE-SR): medians that differ
by floating-point noise tie; real differences keep their order."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from stats.nonparametric import friedman, rank_within_rows, tie_values
from stats.ranking import sne_sr
from stats.suites import DEFAULT_OPTIONS, load_suites

ROOT = Path(__file__).resolve().parents[1]


def test_groups_are_anchored_at_their_smallest_value():
    # a chain of steps below the tolerance does not merge values further apart than it
    v = tie_values([0.0, 0.6e-8, 1.2e-8, 1.7e-8, 5.0], tolerance=1e-8)
    assert v.tolist() == [0.0, 0.0, 1.2e-8, 1.2e-8, 5.0]


def test_rounding_and_non_finite_values():
    v = tie_values([[np.inf, 2.00004, 1.99996, np.nan]], decimals=4)
    assert v[0, 1] == v[0, 2] == 2.0 and np.isinf(v[0, 0]) and np.isnan(v[0, 3])
    with pytest.raises(ValueError, match="tolerance"):
        tie_values([1.0], tolerance=-1.0)


def _noisy_straight_line(k=18, seed=0):
    """One map where every algorithm found the straight line: medians equal up to 1e-11."""
    rng = np.random.default_rng(seed)
    return 20.0249843945 + rng.uniform(-1e-11, 1e-11, k)


def test_noise_ties_and_real_differences_do_not():
    row = _noisy_straight_line()
    exact = rank_within_rows([row]).to_numpy()[0]
    assert sorted(exact.tolist()) == list(range(1, 19))          # decided by noise
    tied = rank_within_rows([row], tie_tolerance=1e-8).to_numpy()[0]
    assert np.all(tied == 9.5)
    row2 = row.copy()
    row2[3] += 1e-4                                               # a real difference stays
    r = rank_within_rows([row2], tie_tolerance=1e-8).to_numpy()[0]
    assert r[3] == 18 and np.all(np.delete(r, 3) == 9.0)


def test_friedman_counts_the_tolerance_ties_in_its_correction():
    rng = np.random.default_rng(1)
    m = pd.DataFrame(rng.uniform(5, 50, (10, 18)))
    m.iloc[0] = _noisy_straight_line()
    exact = friedman(m)
    tol = friedman(m, tie_tolerance=1e-8)
    assert exact.correction_factor == 1.0 and tol.correction_factor < 1.0
    assert tol.ranks.iloc[0].nunique() == 1 and exact.ranks.iloc[0].nunique() == 18
    pd.testing.assert_frame_equal(tol.ranks.iloc[1:], exact.ranks.iloc[1:])


def test_sne_sr_ranks_mean_costs_with_the_tolerance():
    best = pd.DataFrame({"A": [1.0, 2.0], "B": [1.0 + 1e-12, 3.0]})
    mean = best.copy()
    r0 = sne_sr(best, mean)
    r1 = sne_sr(best, mean, tie_tolerance=1e-8)
    assert r0.sr_ranks.iloc[0].tolist() == [1.0, 2.0]
    assert r1.sr_ranks.iloc[0].tolist() == [1.5, 1.5]
    assert r1.table.at["A", "sr"] == 0.5 * (1.5 + 1) and r1.table.at["B", "sr"] == 0.5 * (1.5 + 2)


def test_default_is_the_cec_tolerance():
    assert DEFAULT_OPTIONS["tie_tolerance"] == 1e-8 and DEFAULT_OPTIONS["tie_decimals"] is None


@pytest.mark.parametrize("opts, pattern", [({"tie_tolerance": -1}, "options.tie_tolerance must be a finite number"),
                                           ({"tie_tolerance": "small"}, "options.tie_tolerance"),
                                           ({"tie_decimals": 2.5}, "options.tie_decimals must be null or an integer")])
def test_bad_tie_options_are_refused_naming_file_and_field(tmp_path, opts, pattern):
    p = tmp_path / "suites.json"
    p.write_text(json.dumps({"options": opts}))
    with pytest.raises(ValueError, match=f"{p}.*{pattern}"):
        load_suites(p)
    # the experiment's config: refused by its schema before any job (the core does not import stats)
    from snakemake.exceptions import WorkflowError
    from snakemake.utils import validate
    cfg = yaml.safe_load((ROOT / "config" / "smoke.yaml").read_text())
    cfg["suites"]["options"] = opts
    with pytest.raises(WorkflowError, match=opts and list(opts)[0]):
        validate(cfg, str(ROOT / "workflow/schemas/config.schema.yaml"))
