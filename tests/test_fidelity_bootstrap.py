"""The fidelity readings' resampling of the runs (``python -m report fidelity bootstrap``): ranks
recomputed from runs drawn again per map (stats.fidelity.resampled_ranks)."""
import numpy as np
import pandas as pd

from stats.fidelity import resampled_ranks

OPTIONS = {"tie_tolerance": 1e-8, "tie_decimals": None, "tie_correction": True, "sr_on": "mean"}


def _runs(costs: dict) -> pd.DataFrame:
    """costs: algorithm -> (maps, runs) array."""
    rows = []
    for a, c in costs.items():
        for i, row in enumerate(np.asarray(c, float)):
            for r, v in enumerate(row):
                rows.append({"planner": a, "map": f"M{i + 1}", "run": r, "cost": v, "study": "main"})
    return pd.DataFrame(rows)


def test_separated_algorithms_keep_their_ranks_in_every_resample():
    maps = 6
    runs = _runs({"A": np.full((maps, 3), 1.0) + np.arange(3) * 0.01, "B": np.full((maps, 3), 2.0),
                  "C": np.full((maps, 3), 3.0) + np.arange(3) * 0.01})
    r = resampled_ranks(runs, ["A", "B", "C"], OPTIONS, 40, 1)
    assert len(r) == 40 * 3
    for a, want in (("A", 1), ("B", 2), ("C", 3)):
        g = r[r["algorithm"] == a]
        assert (g["friedman_rank"] == want).all() and (g["sne_sr_rank"] == want).all()


def test_overlapping_algorithms_swap_ranks_across_resamples():
    rng = np.random.default_rng(0)
    maps = 8
    runs = _runs({"A": 1.0 + rng.random((maps, 3)), "B": 1.0 + rng.random((maps, 3)),
                  "C": 5.0 + rng.random((maps, 3))})
    r = resampled_ranks(runs, ["A", "B", "C"], OPTIONS, 200, 2)
    a = r[r["algorithm"] == "A"]["friedman_rank"]
    assert set(a) == {1, 2}                                  # A and B trade places ...
    assert (r[r["algorithm"] == "C"]["friedman_rank"] == 3).all()   # ... C never moves
    again = resampled_ranks(runs, ["A", "B", "C"], OPTIONS, 200, 2)
    assert again.equals(r)                                   # seeded


def test_the_command_is_a_subcommand_of_the_report_cli():
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-m", "report", "fidelity", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "bootstrap" in r.stdout and "rank" in r.stdout
