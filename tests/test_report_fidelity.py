"""The agreement section's per-algorithm rank differences and explanations."""
from __future__ import annotations

import pandas as pd

from report.fidelity import EXPLAINED_SHIFT, explanations, fidelity_html, rank_differences, recorded_tau


def _tables():
    ours = pd.DataFrame({"algorithm": ["A", "B", "C", "D"], "friedman_rank": [1, 2, 3, 4],
                         "sne_sr_rank": [1, 3, 2, 4]})
    paper = pd.DataFrame({"algorithm": ["A", "B", "C", "D"], "friedman_rank": [4, 1, 2, 3],
                          "sne_sr_rank": [4, 1, 2, 3]})
    notes = pd.DataFrame({"suite": ["s", "t"], "algorithm": ["A", "B"], "anchor": ["a-cause", "x"],
                          "summary": ["restarts", "other suite"]})
    return ours, paper, notes


def test_shifts_and_explanations():
    ours, paper, notes = _tables()
    d = rank_differences(ours, paper, "s", notes).set_index("algorithm")
    assert d.loc["A", "shift"] == -3 and d.loc["A", "explanation"] == "restarts"
    assert d.loc["B", "shift"] == 1 and d.loc["B", "explanation"] == f"within {EXPLAINED_SHIFT - 1} places"
    assert list(d.index) == ["B", "C", "D", "A"]        # in the paper's order


def test_an_unexplained_large_shift_is_flagged():
    ours, paper, _ = _tables()
    empty = pd.DataFrame(columns=["suite", "algorithm", "anchor", "summary"])
    d = rank_differences(ours, paper, "s", empty).set_index("algorithm")
    assert d.loc["A", "explanation"] == "not explained"


def test_html_links_the_explanations():
    ours, paper, notes = _tables()
    h = fidelity_html({"s": rank_differences(ours, paper, "s", notes)}, {"s": {"friedman_rank": 0.5}})
    assert "docs/fidelity.md#a-cause" in h and "restarts" in h and "0.500" in h


def test_shipped_explanations_name_a_section_of_the_doc():
    from pathlib import Path
    doc = (Path(__file__).resolve().parents[1] / "docs" / "fidelity.md").read_text()
    ex = explanations()
    assert len(ex) and set(ex.columns) >= {"suite", "algorithm", "anchor", "summary"}
    for a in ex["anchor"]:
        assert f'<a id="{a}"></a>' in doc, a
    t = recorded_tau()
    assert set(t["settings"]) <= {"standard", "paper-like"}
