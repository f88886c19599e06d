"""One HTML report: every table and figure, the paper's published values
beside ours, and the agreement measured.

``python -m report html RUNS.parquet STATS_DIR TABLES_DIR FIG_DIR --out REPORT.html [--link]``

Images are embedded as base64 data URIs by default, so the file is
self-contained; with ``--link`` they are referenced by paths relative to
the HTML file instead.
"""
from __future__ import annotations

import base64
import datetime as _dt
import html as _html
import json
import os
from importlib import resources
from pathlib import Path
from string import Template

import numpy as np
import pandas as pd

from stats.tidy import main_runs, map_order

from .fidelity import fidelity_html, fidelity_readings_table, rank_differences
from .paper import CITATION, median_agreement, paper_table, ranking_agreement, success_agreement
from .tables import format_value

__all__ = ["build_html"]


def _esc(s) -> str:
    return _html.escape(str(s))


def _table(df: pd.DataFrame, max_rows: int | None = None) -> str:
    d = df if max_rows is None else df.head(max_rows)
    head = "".join(f"<th>{_esc(c)}</th>" for c in d.columns)
    body = "".join("<tr>" + "".join(f"<td>{_esc(format_value(v, str(c)))}</td>" for c, v in zip(d.columns, r))
                   + "</tr>" for r in d.itertuples(index=False))
    more = f"<p class='note'>{len(df) - len(d)} more rows in the CSV.</p>" if len(d) < len(df) else ""
    return f"<div class='scroll'><table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table></div>{more}"


class _Images:
    def __init__(self, fig_dir: Path, out: Path, link: bool, captions: dict):
        self.fig_dir, self.out, self.link, self.captions = fig_dir, out, link, captions

    def __call__(self, name: str, width: str = "100%") -> str:
        p = self.fig_dir / name
        if not p.exists():
            return ""
        if self.link:
            src = os.path.relpath(p, self.out.parent)
        else:
            src = "data:image/png;base64," + base64.b64encode(p.read_bytes()).decode()
        cap = self.captions.get(name, "")
        return (f"<figure><img src='{_esc(src)}' style='max-width:{width}' alt='{_esc(name)}'>"
                f"<figcaption>{_esc(name)}: {_esc(cap)}</figcaption></figure>")


def _tau_text(ag: dict, col: str) -> str:
    r = ag.get(col)
    if not r or r.get("tau") is None:
        return f"{col}: not enough common algorithms"
    return f"{col}: Kendall's tau = {r['tau']:.3f} (p = {r['pvalue']:.3g}, {r['n']} algorithms)"


def _anytime_section(sd: Path, img, manifest: dict) -> str:
    at = manifest.get("anytime") or {}
    if not at:
        return ""
    o = at.get("options", {})
    body = [f"<p>Beside the paper's fixed-budget tests, the anytime view of COCO (Hansen et al., IEEE TEVC "
            f"26(6), 2022) and IOHprofiler: per map, targets f_ref (1 + delta) with delta log-spaced from "
            f"{o.get('delta_min', 1e-4):g} to {o.get('delta_max', 10):g} ({o.get('n_targets', 51)} targets), "
            f"f_ref the best cost of the reference experiment (stored for {at.get('reference_maps_stored', 0)} "
            f"maps; the others take the best cost in this table). The runtime ECDF gives the share of (map, "
            f"target, run) triples reached by each budget fraction; the AOCC of a run is the mean over the "
            f"budget of its normalised log precision (0: at the reference from the start; smaller is better). "
            f"The Bayesian signed-rank test (Benavoli et al., JMLR 18, 2017; baycomp) compares per-map "
            f"normalised median costs (median - f_ref) / f_ref with a rope of +-{100 * o.get('rope', 0.01):g} % "
            f"of the reference: it can say that two planners are practically equivalent, which most maps show "
            f"for the good planners (docs/statistics.md). Planners without a convergence trace (the classical "
            f"ones) have no ECDF or AOCC.</p>"]
    for name in (at.get("suites") or {}):
        body.append(f"<h3>Suite {_esc(name)}</h3>")
        body.append(img(f"ecdf_{name}.png"))
        p = sd / f"{name}_aocc_ranking.csv"
        if p.exists():
            body.append("<p>Friedman ranking on per-map median AOCC:</p>" + _table(pd.read_csv(p)))
    if (sd / "bayes.csv").exists():
        b = pd.read_csv(sd / "bayes.csv")
        for g, gt in b.groupby("group", sort=False):
            if g == "rl study":
                continue                                  # shown in 'What the RL part adds'
            body.append(f"<h3>Bayesian signed-rank test: {_esc(g)}</h3>")
            safe_g = "".join(ch if ch.isalnum() or ch in "_.-" else "_" for ch in g)
            body.append(img(f"bayes_{safe_g}.png", "80%"))
            body.append("<details><summary>Table</summary>" + _table(gt) + "</details>")
    return "".join(body)


def _rl_section(sd: Path, td: Path, img, manifest: dict) -> str:
    body = []
    if (sd / "rl_study.csv").exists():
        t = pd.read_csv(sd / "rl_study.csv")
        ref = manifest.get("studies", {}).get("rl", {}).get("reference", "MODE")
        body.append(f"<p>Every configuration ran on the same maps and seeds (common random numbers). "
                    f"<b>goal_share</b>: of the iterations in which the population held a collision-free path, the "
                    f"share whose greedy rollout reached the goal (pooled over maps and runs); <b>maps_at_80</b>: maps "
                    f"where that share is at least 80 %; <b>rl_accepted_per_run</b>: RL paths that replaced the worst "
                    f"individual; <b>better/equal/worse</b>: maps where the configuration's median final cost is "
                    f"below / within 1e-4 of / above {_esc(ref)}'s, Wilcoxon p Holm-corrected over the "
                    f"configurations; <b>page</b>: Page's test of configuration - {_esc(ref)} on the median "
                    f"best-so-far at 10 cut points (studies/study_rl.md).</p>")
        body.append(_table(t))
        body.append(img("rl_goal_share.png", "70%"))
        pm = sd / "rl_study_per_map.csv"
        if pm.exists():
            body.append("<details><summary>Per map</summary>" + _table(pd.read_csv(pm)) + "</details>")
    body.append(img("rl_convergence.png"))
    if (sd / "rl_study_ecdf.csv").exists() or (sd / "bayes.csv").exists():
        body.append("<h3>Anytime and practical equivalence</h3><p>Which configuration converges faster is read "
                    "from the runtime ECDF (targets as in 'Anytime performance'); whether a configuration is "
                    "really better than the reference, from the Bayesian signed-rank test on the paired runs' "
                    "per-map medians. Page's test (the paper's) stays in the table above; it also \"finds\" faster "
                    "convergence for the literal QSMODE, whose RL part produced nothing (studies/study_rl.md), so "
                    "these two are the evidence.</p>")
        body.append(img("ecdf_rl_study.png"))
        if (sd / "bayes.csv").exists():
            b = pd.read_csv(sd / "bayes.csv")
            rb = b[b["group"] == "rl study"]
            if len(rb):
                body.append(img("bayes_rl_study.png", "80%") + _table(rb))
    if (sd / "rl_warm_cold.csv").exists():
        wc = pd.read_csv(sd / "rl_warm_cold.csv")
        if len(wc):
            share = ""
            if {"warm_best_at_1pct", "cold_final_median"} <= set(wc.columns):
                ok = wc["warm_best_at_1pct"] <= 1.01 * wc["cold_final_median"]
                share = " Maps whose warm runs (median) are within 1 % of the cold runs' final median by 1 % of " \
                        "the budget: " + "; ".join(f"{p} {int(ok[wc['planner'] == p].sum())} of {int((wc['planner'] == p).sum())}"
                                                     for p in wc["planner"].unique()) + "."
            body.append("<h3>Warm against cold start</h3><p>Median best-so-far at 0.1 %, 1 %, 5 % and 10 % of the "
                        "budget, and the evaluations needed to come within 1 % of the cold runs' median final cost "
                        "(logged resolution: 1 % of the budget)." + _esc(share) + "</p>" + _table(wc))
    return "".join(body) if len(body) > 1 or (sd / "rl_study.csv").exists() else ""


def build_html(runs: pd.DataFrame, stats_dir, tables_dir, fig_dir, out, *, link: bool = False, log=print) -> Path:
    sd, td, fd, out = Path(stats_dir), Path(tables_dir), Path(fig_dir), Path(out)
    manifest = json.loads((sd / "manifest.json").read_text())
    captions = json.loads((fd / "figures.json").read_text()) if (fd / "figures.json").exists() else {}
    img = _Images(fd, out, link, captions)
    main = main_runs(runs)
    parts: list[str] = []
    toc: list[tuple[str, str]] = []

    def section(anchor: str, title: str, body: str):
        toc.append((anchor, title))
        parts.append(f"<section id='{anchor}'><h2>{_esc(title)}</h2>{body}</section>")

    # overview
    n_fail = int((main["status"] != "ok").sum())
    n_uns = int((~main["success"]).sum())
    ov = [f"<p>{len(runs)} runs in the table ({len(main)} in the main study) of {main['planner'].nunique()} "
          f"planners on {main['map'].nunique()} maps; {n_fail} failed runs (the planner raised; no cost, left out "
          f"of the cost statistics) and {n_uns} unsuccessful runs (no collision-free path to the goal; scored with "
          f"the cost of what they returned).</p>"]
    fails = main[main["status"] != "ok"].groupby("planner").size()
    if len(fails):
        ov.append("<p>Failed runs per planner: " + ", ".join(f"{_esc(k)} {v}" for k, v in fails.items()) + "</p>")
    o = manifest.get("options", {})
    ov.append("<p>Options: " + ", ".join(f"{_esc(k)} = {_esc(v)}" for k, v in o.items()) + ".</p>")
    if manifest.get("notes"):
        ov.append("<ul class='notes'>" + "".join(f"<li>{_esc(n)}</li>" for n in manifest["notes"]) + "</ul>")
    ov.append(f"<p class='note'>Published values: {_esc(CITATION)}.</p>")
    rl_conf = manifest.get("rl_configuration") or {}
    if rl_conf:
        ov.append("<p>RL part of QSMODE and DQSMODE in every table and figure of the main study: "
                  + ", ".join(f"{_esc(k)} the {_esc(v)} configuration" for k, v in rl_conf.items())
                  + " (docs/qsmode.md; the literal reading is QSMODE-literal / DQSMODE-literal, compared in "
                    "'What the RL part adds').</p>")
    ov.append(img("map_gallery.png"))
    section("overview", "Overview", "".join(ov))

    desc = pd.read_csv(sd / "descriptive.csv") if (sd / "descriptive.csv").exists() else None
    agreement_rows = []
    fidelity_diffs, fidelity_taus = {}, {}
    for name, info in manifest.get("suites", {}).items():
        if not info.get("computed"):
            continue
        body = []
        summ = pd.read_csv(sd / f"{name}_summary.csv")
        fj = info.get("friedman", {})
        body.append(f"<p>{info['n_maps']} maps, {len(info['algorithms'])} algorithms. Friedman on per-map "
                    f"medians: chi2 = {fj.get('statistic', float('nan')):.4g}, p = {fj.get('pvalue', float('nan')):.3g} "
                    f"({'tie-corrected' if fj.get('tie_correction') else 'no tie correction'}; uncorrected "
                    f"p = {fj.get('pvalue_uncorrected', float('nan')):.3g}).</p>")
        if info.get("missing"):
            body.append(f"<p class='note'>Absent from the table: {_esc(', '.join(info['missing']))}.</p>")
        tpath = td / f"{name}_table.csv"
        body.append("<h3>Ours</h3>" + _table(pd.read_csv(tpath) if tpath.exists() else summ))
        pt = info.get("paper_table")
        if pt:
            paper = paper_table(pt)
            # over the paper's algorithms alone when the suite holds others too (stats/pipeline.py)
            psumm = pd.read_csv(sd / info["paper_summary"]) if info.get("paper_summary") else summ
            if info.get("paper_summary"):
                extra = [a for a in info["algorithms"] if a not in info.get("paper_algorithms", [])]
                body.append(f"<p class='note'>Not in the paper: {_esc(', '.join(extra))}. The agreement "
                            "with the paper below is computed on the ranking of the paper's algorithms "
                            "alone.</p>")
            ag = ranking_agreement(psumm, paper)
            fidelity_diffs[name] = rank_differences(psumm, paper, name)
            fidelity_taus[name] = {c: (ag.get(c) or {}).get("tau") for c in ("friedman_rank", "sne_sr_rank")}
            m = ag["table"]
            cmp_ = pd.DataFrame({
                "algorithm": m["algorithm_ours"],
                "meanR ours": m["friedman_mean_rank_ours"], "meanR paper": m["friedman_mean_rank_paper"],
                "rank ours": m["friedman_rank_ours"], "rank paper": m["friedman_rank_paper"],
                "Score ours": m["sne_sr_score_ours"], "Score paper": m["sne_sr_score_paper"],
                "SNE-SR rank ours": m["sne_sr_rank_ours"], "SNE-SR rank paper": m["sne_sr_rank_paper"],
                "+/=/- ours": [f"+{a:g}/={b:g}/-{c:g}" if pd.notna(a) else "" for a, b, c in
                               zip(m["wilcoxon_plus_ours"], m["wilcoxon_equal_ours"], m["wilcoxon_minus_ours"])],
                "+/=/- paper": [f"+{a:g}/={b:g}/-{c:g}" if pd.notna(a) else "" for a, b, c in
                                zip(m["wilcoxon_plus_paper"], m["wilcoxon_equal_paper"], m["wilcoxon_minus_paper"])],
                "p ours": m["wilcoxon_p_ours"], "p paper": m["wilcoxon_p_paper"]})
            body.append(f"<h3>Against the paper ({_esc(pt)})</h3>" + _table(cmp_))
            body.append("<ul>" + "".join(f"<li>{_esc(_tau_text(ag, c))}</li>" for c in
                                         ("friedman_mean_rank", "friedman_rank", "sne_sr_score", "sne_sr_rank"))
                        + "</ul>")
            for c in ("friedman_rank", "sne_sr_rank"):
                r = ag.get(c) or {}
                agreement_rows.append({"suite": name, "paper table": pt, "ranking": c, "algorithms": r.get("n"),
                                       "Kendall tau": r.get("tau"), "pvalue": r.get("pvalue")})
        for fn in (f"wilcoxon_{name}_algorithms.png", f"wilcoxon_{name}_categories.png", f"cd_{name}.png"):
            body.append(img(fn))
        cp = td / f"{name}_wilcoxon_categories.csv"
        if cp.exists():
            body.append("<details><summary>Wilcoxon per category</summary>" + _table(pd.read_csv(cp)) + "</details>")
        php = td / f"{name}_posthoc.csv"
        if php.exists():
            body.append("<details><summary>Post-hoc p-values</summary>" + _table(pd.read_csv(php)) + "</details>")
        dp = td / f"{name}_descriptive.csv"
        if dp.exists():
            body.append("<details><summary>Per-map descriptive statistics</summary>"
                        + _table(pd.read_csv(dp)) + "</details>")
        per_map = []
        for mp in map_order(main["map"]):
            figs = "".join(img(f"{k}_{name}_{mp}.png".replace("*", "star"), "32%")
                           for k in ("violin", "convergence", "paths"))
            if figs:
                per_map.append(f"<details><summary>{_esc(mp)}</summary><div class='row'>{figs}</div></details>")
        body.append("<h3>Per map</h3>" + "".join(per_map))
        section(f"suite-{name}", f"Suite {name}", "".join(body))

    # agreement section
    ag_body = []
    if agreement_rows:
        ag_body.append("<h3>Rankings</h3>" + _table(pd.DataFrame(agreement_rows)))
    if fidelity_diffs:
        fstudy = manifest.get("studies", {}).get("fidelity")
        readings = None
        if fstudy and (sd / "fidelity_rankings.csv").exists():
            fr = pd.read_csv(sd / "fidelity_rankings.csv")
            per_suite = [fidelity_readings_table(fr, paper_table(f["paper_table"]), sname)
                         for sname, f in (fstudy.get("suites") or {}).items() if f.get("paper_table")]
            readings = pd.concat(per_suite, ignore_index=True) if per_suite else None
        ag_body.append(fidelity_html(fidelity_diffs, fidelity_taus, readings=readings))
    if desc is not None:
        ma = median_agreement(desc)
        have = ma["ours"].notna()
        txt = (f"{int(have.sum())} of {len(ma)} medians quoted in the paper have a counterpart here"
               + (f"; median |relative difference| = {np.nanmedian(np.abs(ma.loc[have, 'relative_difference_pct'])):.2f} %"
                  if have.any() else "") + ".")
        ag_body.append(f"<h3>Per-map medians</h3><p>{_esc(txt)}</p>" + _table(ma))
    if (sd / "success_waypoints.csv").exists():
        sa = success_agreement(pd.read_csv(sd / "success_waypoints.csv"))
        if len(sa):
            ag_body.append("<h3>Success rates and waypoints (Table 3)</h3>" + _table(sa))
        if (td / "table3.csv").exists():
            ag_body.append("<details><summary>Table 3 (ours)</summary>" + _table(pd.read_csv(td / "table3.csv"))
                           + "</details>")
    section("agreement", "Agreement with the paper", "".join(ag_body) or "<p>Nothing to compare.</p>")

    # studies
    st = []
    if (sd / "page.json").exists():
        pj = json.loads((sd / "page.json").read_text())
        st.append(f"<h3>Page test</h3><p>{_esc(pj['a'])} against {_esc(pj['b'])} on {pj['n_maps']} maps at "
                  f"{pj['n_cut_points']} cut points: L = {pj['L']:.1f}, p = {pj['pvalue']:.3g} "
                  f"({_esc(pj['method'])}); {_esc(pj['direction'])}.</p>" + img("page_trend.png"))
    if (sd / "sensitivity.json").exists():
        sj = json.loads((sd / "sensitivity.json").read_text())
        fr = sj["friedman"]
        st.append(f"<h3>Sensitivity</h3><p>{sj['n_variants']} configurations of {_esc(sj['planner'])}; best "
                  f"{_esc(sj['best_variant'])} (the paper: p_rl_init = 0.5, p_rl_min = 0). Friedman p = "
                  f"{fr['pvalue']:.3g}.</p>" + img("sensitivity_heatmap.png", "60%") + img("sensitivity_bars.png"))
        if (td / "sensitivity.csv").exists():
            st.append("<details><summary>Table</summary>" + _table(pd.read_csv(td / "sensitivity.csv")) + "</details>")
    if (sd / "warm_start_tests.csv").exists():
        ws = pd.read_csv(sd / "warm_start_tests.csv")
        st.append("<h3>Cold against warm start</h3>" + (_table(ws) if len(ws) else "") + img("warm_start.png"))
    section("studies", "Convergence, sensitivity and warm start", "".join(st) or "<p>No study in the table.</p>")

    # anytime performance and practical equivalence
    at_body = _anytime_section(sd, img, manifest)
    if at_body:
        section("anytime", "Anytime performance and practical equivalence", at_body)

    # what the RL part adds
    rl_body = _rl_section(sd, td, img, manifest)
    if rl_body:
        section("rl", "What the RL part adds", rl_body)

    nav = "<nav><ul>" + "".join(f"<li><a href='#{a}'>{_esc(t)}</a></li>" for a, t in toc) + "</ul></nav>"
    tpl = Template(resources.files("report").joinpath("templates", "report.html").read_text())
    page = tpl.substitute(title="RP2B-24 benchmark report",
                          generated=_dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
                          images="embedded" if not link else "linked (relative paths)",
                          nav=nav, body="\n".join(parts))
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(page)
    log(f"report: {out} ({out.stat().st_size / 1e6:.1f} MB, images {'linked' if link else 'embedded'})")
    return out
