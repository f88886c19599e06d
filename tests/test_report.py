"""Tests of report/: the whole chain on a synthetic table with failed runs and ties."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from report.figures import build_figures, convergence_planners, safe
from report.html import build_html
from report.paper import median_agreement, paper_medians, paper_table, paper_table3, ranking_agreement
from report.tables import build_tables, format_value, to_latex, to_markdown
from stats import load_suites, run_all
from stats.synthetic import synthetic_runs
from stats.tidy import normalise_runs

MAPS = ["M1", "M22", "M24"]


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = tmp_path_factory.mktemp("rep")
    df = synthetic_runs(maps=MAPS, n_runs=3, sensitivity_runs=1, seed=4)
    # more ties: two algorithms with identical runs on M22
    a = df[(df["planner"] == "DE") & (df["map"] == "M22") & (df["study"] == "main")]
    df.loc[(df["planner"] == "FA") & (df["map"] == "M22") & (df["study"] == "main"), "cost"] = a["cost"].to_numpy()
    df.to_parquet(root / "runs.parquet")
    runs = normalise_runs(df)
    cfg = load_suites(None)
    run_all(runs, cfg, root / "stats", log=lambda m: None)
    build_tables(root / "stats", root / "tables", log=lambda m: None)
    caps = build_figures(runs, root / "stats", root / "figs", cfg=cfg, log=lambda m: None)
    html = build_html(runs, root / "stats", root / "tables", root / "figs", root / "report.html", log=lambda m: None)
    return {"root": root, "runs": runs, "captions": caps, "html": html}


@pytest.mark.slow
def test_every_figure_produced_and_non_empty(built):
    figs = built["root"] / "figs"
    expected = ["map_gallery.png", "page_trend.png", "sensitivity_heatmap.png", "sensitivity_bars.png",
                "warm_start.png", "warm_start_convergence.png"]
    for s in ("metaheuristics", "classical"):
        expected += [f"wilcoxon_{s}_algorithms.png", f"wilcoxon_{s}_categories.png", f"cd_{s}.png"]
        expected += [f"{k}_{s}_{m}.png" for k in ("violin", "convergence", "paths") for m in MAPS]
    for name in expected:
        p = figs / name
        assert p.exists(), name
        assert p.stat().st_size > 2000, name
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    caps = json.loads((figs / "figures.json").read_text())
    assert set(expected) <= set(caps) and all(caps[n] for n in expected)


@pytest.mark.slow
def test_figures_drawn_by_two_workers_are_the_serial_ones(built, tmp_path):
    """--jobs 2: every file byte for byte the serial drawing's (the workers are forked, so they share
    the hash seed that orders scikit-posthocs' CD-diagram bars), the captions in the same order,
    and the progress lines in the same order."""
    figs = built["root"] / "figs"
    lines = []
    caps = build_figures(built["runs"], built["root"] / "stats", tmp_path, cfg=load_suites(None), log=lines.append,
                         jobs=2)
    assert list(caps.items()) == list(built["captions"].items())
    assert list(json.loads((tmp_path / "figures.json").read_text())) == list(built["captions"])
    for name in caps:
        assert (tmp_path / name).read_bytes() == (figs / name).read_bytes(), name
    serial = []
    build_figures(built["runs"], built["root"] / "stats", tmp_path / "serial", cfg=load_suites(None),
                  log=serial.append, maps=MAPS[:1])
    two = []
    build_figures(built["runs"], built["root"] / "stats", tmp_path / "two", cfg=load_suites(None),
                  log=two.append, maps=MAPS[:1], jobs=2)
    assert [x.replace(str(tmp_path / "two"), "D") for x in two] == \
        [x.replace(str(tmp_path / "serial"), "D") for x in serial]
    assert any("suite metaheuristics: 1/1 maps" in x for x in two)


def test_a_failing_figure_stops_the_workers_with_its_error(tmp_path):
    from report.figures import _Plan

    def fail(path):
        raise ValueError(f"cannot draw {path}")
    plan = _Plan(lambda m: None)
    plan.done(plan.later(fail, "x.png"), "x")
    plan.done(plan.later(fail, "y.png"), "y")
    with pytest.raises(ValueError, match="cannot draw x.png"):
        plan.draw(jobs=2)


def test_convergence_draws_the_top_planners_and_the_highlighted_ones(tmp_path):
    pd.DataFrame({"algorithm": ["A", "B", "C", "D", "E"], "mean_rank": [3.0, 1.0, 2.0, 5.0, 4.0]}).to_csv(
        tmp_path / "s_friedman.csv", index=False)
    algs, traces = ["A", "B", "C", "D", "E"], {"A", "B", "C", "D"}
    assert convergence_planners(tmp_path, "s", algs, 2, traces) == (["B", "C"], [])
    # a highlighted planner joins the top ones once, after them; one without traces or outside the
    # suite cannot be drawn
    assert convergence_planners(tmp_path, "s", algs, 2, traces, ["D", "C", "E", "Z"]) == (["B", "C", "D"], ["D"])


def test_highlighted_planners_are_in_every_per_map_figure(built, tmp_path):
    runs = built["runs"]
    cfg = load_suites(None)
    suite = "metaheuristics"
    main = runs[(runs["study"] == "main") & runs["planner"].isin(cfg[suite]["algorithms"])]
    worst = main.groupby("planner")["cost"].mean().idxmax()      # the last by rank, with traces
    assert len(main.loc[main["planner"] == worst, "trace_fes"].iloc[0])
    cfg["convergence_top"] = 1
    cfg["violin_exclude"] = [worst]
    caps = build_figures(runs, built["root"] / "stats", tmp_path, cfg=cfg, maps=["M22"], log=lambda m: None,
                         highlight=[worst])
    assert caps[f"convergence_{suite}_M22.png"].count(worst) == 1
    assert "left out" not in caps[f"violin_{suite}_M22.png"]
    plain = build_figures(runs, built["root"] / "stats", tmp_path / "plain", cfg=cfg, maps=["M22"],
                          log=lambda m: None)
    assert worst not in plain[f"convergence_{suite}_M22.png"]
    assert worst in plain[f"violin_{suite}_M22.png"]       # named as left out


def test_tables_in_three_formats(built):
    t = built["root"] / "tables"
    for name in ("metaheuristics_table", "classical_table", "table3", "metaheuristics_descriptive",
                 "classical_descriptive", "sensitivity", "page", "warm_start"):
        for ext in ("csv", "md", "tex"):
            assert (t / f"{name}.{ext}").stat().st_size > 0, f"{name}.{ext}"
    tab = pd.read_csv(t / "metaheuristics_table.csv")
    assert len(tab) == 18 and tab["Sign test"].dropna().str.match(r"\+\d+/=\d+/-\d+").all()
    tex = (t / "classical_table.tex").read_text()
    assert "\\begin{tabular}" in tex and "A*" in tex and "Alg." in tex and "\\bottomrule" in tex
    desc = pd.read_csv(t / "metaheuristics_descriptive.csv")
    assert set(desc["statistic"]) == {"best", "worst", "mean", "median", "std", "failed runs"}
    assert desc[desc["statistic"] == "failed runs"].iloc[:, 2:].to_numpy(dtype=float).sum() >= 1


def test_html_self_contained_with_paper_values(built):
    text = built["html"].read_text()
    assert text.count("data:image/png;base64,") >= 20
    assert "Kendall" in text and "Agreement with the paper" in text
    assert "10.1007/s10462-025-11129-6" in text
    assert "99.2877" in text  # DQSMODE's published Score in Table 2
    assert "failed runs" in text


def test_html_linked_images(built, tmp_path):
    root = built["root"]
    out = root / "linked" / "r.html"
    build_html(built["runs"], root / "stats", root / "tables", root / "figs", out, link=True, log=lambda m: None)
    text = out.read_text()
    assert "data:image/png" not in text and "../figs/map_gallery.png" in text


def test_paper_data_packaged():
    t2, t4, t3, pm = paper_table("table2"), paper_table("table4"), paper_table3(), paper_medians()
    assert len(t2) == 18 and len(t4) == 8 and len(t3) == 50
    assert t2.set_index("algorithm").loc["DQSMODE", "sne_sr_score"] == pytest.approx(99.2877)
    assert pm.set_index(["map", "algorithm"]).loc[("M24", "DQSMODE"), "median"] == pytest.approx(5.6842)


def test_agreement_measures():
    t4 = paper_table("table4")
    same = ranking_agreement(t4, t4)
    assert same["friedman_rank"]["tau"] == pytest.approx(1.0)
    rev = t4.assign(friedman_rank=t4["friedman_rank"].max() + 1 - t4["friedman_rank"])
    assert ranking_agreement(rev, t4)["friedman_rank"]["tau"] == pytest.approx(-1.0)
    # names matched loosely: AStar == A*
    renamed = t4.assign(algorithm=t4["algorithm"].str.replace("*", "star", regex=False))
    assert ranking_agreement(renamed, t4)["n_common"] == 8
    desc = pd.DataFrame({"algorithm": ["DQSMODE"], "map": ["M24"], "median": [5.7842], "n_runs": [30]})
    ma = median_agreement(desc).set_index(["map", "algorithm"])
    assert ma.loc[("M24", "DQSMODE"), "difference"] == pytest.approx(0.1)
    assert np.isnan(ma.loc[("M1", "QSMODE"), "ours"])


def test_formatting():
    assert format_value(2.22e-01, "wilcoxon_p") == "0.222"
    assert format_value(7.56e-10, "p-value") == "7.56e-10"
    assert format_value(43.56913, "Score2") == "43.5691"
    assert format_value(3.0, "rank") == "3"
    assert format_value(np.nan, "x") == ""
    df = pd.DataFrame({"a|b": ["x_y"], "v": [1.5]})
    assert "a\\|b" in to_markdown(df) and "x\\_y" in to_latex(df)
    assert safe("RRT*") == "RRTstar"


@pytest.mark.slow
def test_report_cli(tmp_path):
    df = synthetic_runs(maps=["M1", "M2"], n_runs=2, sensitivity=False, warm_start=False,
                        algorithms=["A*", "DWA", "QSMODE", "DQSMODE"], page_pair=None)
    df.to_parquet(tmp_path / "runs.parquet")
    py = sys.executable
    run = lambda *a: subprocess.run([py, *a], capture_output=True, text=True, cwd=tmp_path)  # noqa: E731
    r = run("-m", "stats", "all", "runs.parquet", "--out", "st")
    assert r.returncode == 0, r.stderr
    r = run("-m", "report", "tables", "st", "--out", "tb")
    assert r.returncode == 0, r.stderr
    r = run("-m", "report", "figures", "runs.parquet", "st", "--out", "fg")
    assert r.returncode == 0, r.stderr
    assert "figures:" in r.stdout
    assert (tmp_path / "fg" / "paths_classical_M2.png").stat().st_size > 0
    assert not (tmp_path / "fg" / "sensitivity_heatmap.png").exists()
    r = run("-m", "report", "html", "runs.parquet", "st", "tb", "fg", "--out", "report.html")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "report.html").stat().st_size > 10000
