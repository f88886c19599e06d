"""``python -m stats all``: every statistic of the report into one folder.

Files written into STATS_DIR (docs/statistics.md lists their columns):

- ``descriptive.csv``           per (algorithm, map) of the main study
- ``success_waypoints.csv``     Table 3 long form, every planner
- ``table3.csv``                Table 3 wide form for the ``table3`` algorithms
- ``<suite>_median.csv``, ``<suite>_mean.csv``, ``<suite>_best.csv``  maps x algorithms
- ``<suite>_friedman.csv`` / ``.json``, ``<suite>_sne_sr.csv``
- ``<suite>_wilcoxon.csv``, ``<suite>_wilcoxon_signs.csv``, ``<suite>_wilcoxon_categories.csv``
- ``<suite>_summary.csv``       Table 2 / 4 (the paper's columns, plus Holm)
- ``<suite>_paper_summary.csv`` the same over the paper's algorithms alone, when the suite also
                                holds others (the agreement with the paper is computed on it)
- ``<suite>_ranking.csv``       algorithm, friedman_mean_rank, friedman_rank, sne_sr_score, sne_sr_rank
- ``<suite>_posthoc.csv`` / ``.json``
- ``page.json``, ``page_differences.csv``
- ``sensitivity.csv``, ``sensitivity.json``
- ``warm_start.csv``, ``warm_start_tests.csv``
- ``rl_study.csv``, ``rl_study_per_map.csv``, ``rl_study_signs.csv``, ``rl_warm_cold.csv``  what the RL part adds
- ``manifest.json``             what was computed, what was skipped and why, options
"""
from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd

from .descriptive import describe, success_waypoints, success_waypoints_wide
from .fidelity import substituted_rankings
from .nonparametric import friedman, posthoc, wilcoxon_categories, wilcoxon_vs_reference
from .ranking import sne_sr
from .rl_study import rl_configurations, rl_study, warm_cold
from .studies import PAGE_FRACTIONS, page_convergence, sensitivity, warm_start
from .suites import options as suite_options
from .suites import resolve_names, suite_definitions
from .tidy import cost_matrix, main_runs, map_categories

__all__ = ["SUMMARY_COLUMNS", "suite_statistics", "run_all"]

#: Columns of ``<suite>_summary.csv``; the first 15 are those of the paper's Table 2 / 4 CSV.
SUMMARY_COLUMNS = ["algorithm", "friedman_sum_rank", "friedman_mean_rank", "friedman_rank",
                   "sne_sr_score1", "sne_sr_score2", "sne_sr_score", "sne_sr_rank",
                   "wilcoxon_plus", "wilcoxon_equal", "wilcoxon_minus", "wilcoxon_r_plus",
                   "wilcoxon_r_minus", "wilcoxon_p", "wilcoxon_significant",
                   "wilcoxon_p_holm", "wilcoxon_significant_holm"]


def _json_default(o):
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, np.bool_):
        return bool(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o).__name__)


def _clean(o):
    if isinstance(o, float) and not math.isfinite(o):
        return None
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    return o


def write_json(path: Path, obj) -> None:
    path.write_text(json.dumps(_clean(json.loads(json.dumps(obj, default=_json_default))), indent=2) + "\n")


def suite_statistics(runs: pd.DataFrame, algorithms, reference: str | None = None, **opt) -> dict:
    """All statistics of one suite from the main-study runs of its algorithms.

    Returns a dict of DataFrames and result objects: ``median``, ``mean``,
    ``best`` matrices, ``friedman``, ``sne_sr``, ``wilcoxon`` (None without
    reference), ``categories``, ``posthoc``, ``summary``, ``ranking``.
    """
    o = {**suite_options({}), **opt}
    d = runs[runs["planner"].isin(list(algorithms))]
    med = cost_matrix(d, "median", algorithms=algorithms)
    mean = cost_matrix(d, "mean", algorithms=algorithms)
    best = cost_matrix(d, "best", algorithms=algorithms)
    ties = {"tie_tolerance": float(o["tie_tolerance"]), "tie_decimals": o["tie_decimals"]}
    fr = friedman(med, tie_correction=o["tie_correction"], **ties)
    srv = mean if o["sr_on"] == "mean" else med
    sn = sne_sr(best, srv, sr_on=o["sr_on"], **ties)
    out = {"median": med, "mean": mean, "best": best, "friedman": fr, "sne_sr": sn,
           "wilcoxon": None, "categories": None, "posthoc": None}
    summ = pd.DataFrame(index=pd.Index(list(algorithms), name="algorithm"))
    summ["friedman_sum_rank"] = fr.sum_ranks
    summ["friedman_mean_rank"] = fr.mean_ranks
    summ["friedman_rank"] = fr.rank
    summ["sne_sr_score1"] = sn.table["score1"]
    summ["sne_sr_score2"] = sn.table["score2"]
    summ["sne_sr_score"] = sn.table["score"]
    summ["sne_sr_rank"] = sn.table["rank"]
    if reference is not None and reference in algorithms:
        w = wilcoxon_vs_reference(mean, reference, tolerance=o["wilcoxon_tolerance"],
                                  method=o["wilcoxon_method"], alpha=o["alpha"])
        out["wilcoxon"] = w
        out["categories"] = wilcoxon_categories(w.signs, map_categories(d))
        t = w.table
        for src, dst in [("plus", "wilcoxon_plus"), ("equal", "wilcoxon_equal"), ("minus", "wilcoxon_minus"),
                         ("r_plus", "wilcoxon_r_plus"), ("r_minus", "wilcoxon_r_minus"), ("pvalue", "wilcoxon_p"),
                         ("significant", "wilcoxon_significant"), ("pvalue_holm", "wilcoxon_p_holm"),
                         ("significant_holm", "wilcoxon_significant_holm")]:
            summ[dst] = t[src] if src in t.columns else np.nan
    else:
        for c in SUMMARY_COLUMNS[8:]:
            summ[c] = np.nan
    if len(algorithms) >= 3 and med.shape[0] >= 2:
        out["posthoc"] = posthoc(med, method=o["posthoc"], alpha=o["alpha"])
    for c in ("wilcoxon_plus", "wilcoxon_equal", "wilcoxon_minus"):
        summ[c] = summ[c].astype("Int64")
    for c in ("wilcoxon_significant", "wilcoxon_significant_holm"):
        summ[c] = summ[c].astype("boolean")
    out["summary"] = summ.reset_index()[SUMMARY_COLUMNS]
    out["ranking"] = summ.reset_index()[["algorithm", "friedman_mean_rank", "friedman_rank",
                                         "sne_sr_score", "sne_sr_rank"]]
    return out


def _anytime_options(o: dict) -> dict:
    return {"delta_min": float(o["anytime_delta_min"]), "delta_max": float(o["anytime_delta_max"]),
            "n_targets": int(o["anytime_targets"])}


def _anytime_and_bayes(runs, main, manifest, cfg, o, save_csv, notes, log) -> dict:
    """ECDF, aRT, AOCC (and its ranking) per computed suite; the Bayesian signed-rank test of each
    suite's reference against every other algorithm and of QSMODE and DQSMODE against MODE; the same
    views of the rl study's configurations against its reference."""
    from .anytime import anytime, load_reference, reference_for
    from .bayesian import bayesian_pairs, normalised_scores
    aopt = _anytime_options(o)
    stored = load_reference()
    ref = reference_for(main, stored)
    kw = {"rope": float(o["rope"]), "nsamples": int(o["bayes_samples"])}
    out: dict = {"options": {**aopt, **kw}, "suites": {}, "reference_maps_stored": int(stored.index.isin(ref.index).sum())}
    bayes = []
    for name, entry in manifest["suites"].items():
        if not entry.get("computed"):
            continue
        algs = entry["algorithms"]
        try:
            at = anytime(main, algs, reference=ref, options=aopt)
        except ValueError as e:
            notes.append(f"anytime {name}: skipped ({e})")
            continue
        save_csv(at.ecdf, f"{name}_ecdf.csv")
        save_csv(at.art, f"{name}_art.csv")
        save_csv(at.aocc, f"{name}_aocc.csv")
        rk = at.aocc_ranking(tie_tolerance=float(o["tie_tolerance"]))
        save_csv(rk, f"{name}_aocc_ranking.csv")
        notes.extend(f"anytime {name}: {n}" for n in at.notes)
        scores = normalised_scores(main, ref, algs)
        r = entry.get("reference")
        if r:
            bayes.append(bayesian_pairs(scores, [(r, a) for a in algs if a != r], group=name, **kw))
        out["suites"][name] = {"algorithms_with_traces": list(at.aocc_median.columns), "maps": int(len(at.aocc_median))}
        log(f"anytime {name}: {at.aocc_median.shape[1]} algorithms with traces, {len(at.aocc_median)} maps")
    planners = set(main["planner"])
    rl_pairs = [(p, "MODE") for p in ("QSMODE", "DQSMODE") if p in planners and "MODE" in planners]
    if rl_pairs:
        scores = normalised_scores(main, ref, ["MODE"] + [p for p, _ in rl_pairs])
        bayes.append(bayesian_pairs(scores, rl_pairs, group="rl part (main study)", **kw))
    rl = runs[runs["study"] == "rl"]
    if len(rl):
        cfg_ref = (cfg.get("rl_study") or {}).get("reference", "MODE")
        d = rl.assign(planner=rl["variant"], study="main")
        confs = list(dict.fromkeys(d["planner"]))
        try:
            at = anytime(d, confs, reference=ref, options=aopt)
            save_csv(at.ecdf, "rl_study_ecdf.csv")
            save_csv(at.aocc_ranking(tie_tolerance=float(o["tie_tolerance"])), "rl_study_aocc_ranking.csv")
        except ValueError as e:
            notes.append(f"anytime rl study: skipped ({e})")
        if cfg_ref in confs:
            rows = []
            base = d[d["planner"] == cfg_ref]
            for c in confs:
                if c == cfg_ref:
                    continue
                dc = d[d["planner"] == c]
                keys = set(zip(dc["map"], dc["run"]))
                bc = base[[k in keys for k in zip(base["map"], base["run"])]]
                sc = normalised_scores(pd.concat([bc, dc]), ref, [c, cfg_ref])
                rows.append(bayesian_pairs(sc, [(c, cfg_ref)], group="rl study", **kw))
            if rows:
                bayes.append(pd.concat(rows, ignore_index=True))
    if bayes:
        save_csv(pd.concat(bayes, ignore_index=True), "bayes.csv")
    return out


def run_all(runs: pd.DataFrame, cfg: dict, out: str | Path, log=print) -> dict:
    """Compute everything configured in ``cfg`` (see :mod:`stats.suites`) and
    write it into ``out``. Returns the manifest (also ``manifest.json``)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    o = suite_options(cfg)
    notes: list[str] = []
    files: list[str] = []
    manifest = {"options": o, "config": cfg, "suites": {}, "studies": {}, "notes": notes, "files": files}

    def save_csv(df: pd.DataFrame, name: str, index: bool = False):
        df.to_csv(out / name, index=index)
        files.append(name)

    def save_json(obj, name: str):
        write_json(out / name, obj)
        files.append(name)

    main = main_runs(runs)
    planners = sorted(main["planner"].unique())
    manifest["n_runs"] = int(len(runs))
    manifest["n_main_runs"] = int(len(main))
    manifest["n_failed_runs"] = int((main["status"] != "ok").sum())
    manifest["n_unsuccessful_runs"] = int((~main["success"]).sum())
    manifest["planners"] = planners
    manifest["rl_configuration"] = rl_configurations(runs)
    manifest["maps"] = list(map_categories(main).index) if len(main) else []

    if len(main):
        desc = describe(main)
        save_csv(desc, "descriptive.csv")
        sw = success_waypoints(main)
        save_csv(sw, "success_waypoints.csv")
        t3 = cfg.get("table3", {}).get("algorithms")
        t3_algs, t3_missing = resolve_names(t3, planners) if t3 else (planners, [])
        if t3_missing:
            notes.append(f"table3: algorithms absent from the table: {', '.join(t3_missing)}")
        if t3_algs:
            save_csv(success_waypoints_wide(sw, t3_algs), "table3.csv")
        log(f"descriptive statistics: {len(desc)} (algorithm, map) cells")
    else:
        notes.append("no main-study runs: descriptive statistics and suites skipped")

    for name, sdef in suite_definitions(cfg).items():
        algs, missing = resolve_names(sdef["algorithms"], planners)
        entry = {"algorithms": algs, "missing": missing, "computed": False}
        manifest["suites"][name] = entry
        if missing:
            notes.append(f"suite {name}: algorithms absent from the table: {', '.join(missing)}")
        if len(algs) < 2:
            notes.append(f"suite {name}: skipped, fewer than 2 of its algorithms are in the table")
            continue
        ref_w = sdef.get("reference")
        ref = None
        if ref_w is not None:
            found, _ = resolve_names([ref_w], algs)
            ref = found[0] if found else None
            if ref is None:
                notes.append(f"suite {name}: reference {ref_w} absent, Wilcoxon skipped")
        s = suite_statistics(main, algs, ref, **o)
        pre = f"{name}_"
        for k in ("median", "mean", "best"):
            save_csv(s[k], f"{pre}{k}.csv", index=True)
        save_csv(s["friedman"].table().reset_index(), f"{pre}friedman.csv")
        save_json(s["friedman"].summary(), f"{pre}friedman.json")
        save_csv(s["sne_sr"].table.reset_index(), f"{pre}sne_sr.csv")
        if s["wilcoxon"] is not None:
            w = s["wilcoxon"]
            save_csv(w.table.reset_index(), f"{pre}wilcoxon.csv")
            save_csv(w.signs, f"{pre}wilcoxon_signs.csv", index=True)
            save_csv(s["categories"], f"{pre}wilcoxon_categories.csv")
        if s["posthoc"] is not None:
            ph = s["posthoc"]
            save_csv(ph.pvalues, f"{pre}posthoc.csv", index=True)
            save_json({"method": ph.method, "alpha": ph.alpha, "critical_difference": ph.critical_difference,
                       "n": ph.n, "k": ph.k, "p_adjust": ph.p_adjust,
                       "mean_ranks": ph.mean_ranks.to_dict()}, f"{pre}posthoc.json")
        save_csv(s["summary"], f"{pre}summary.csv")
        save_csv(s["ranking"], f"{pre}ranking.csv")
        entry.update({"computed": True, "reference": ref, "paper_table": sdef.get("paper_table"),
                      "n_maps": int(s["median"].shape[0]),
                      "friedman": s["friedman"].summary()})
        # a suite that also holds planners the paper has not (its families' new members): the
        # agreement with the paper is computed on the ranking of the paper's algorithms alone, so
        # that adding a planner does not move it
        if sdef.get("paper_algorithms"):
            palgs, _ = resolve_names(sdef["paper_algorithms"], algs)
            if len(palgs) >= 2 and set(palgs) != set(algs):
                sp = suite_statistics(main, palgs, ref if ref in palgs else None, **o)
                save_csv(sp["summary"], f"{pre}paper_summary.csv")
                entry.update({"paper_algorithms": palgs, "paper_summary": f"{pre}paper_summary.csv"})
        log(f"suite {name}: {len(algs)} algorithms, {s['median'].shape[0]} maps, "
            f"Friedman p = {s['friedman'].pvalue:.3g}")

    # anytime performance and practical equivalence (stats/anytime.py, stats/bayesian.py)
    if len(main):
        t0 = time.perf_counter()
        manifest["anytime"] = _anytime_and_bayes(runs, main, manifest, cfg, o, save_csv, notes, log)
        # logged, not stored: the statistics folder is the same bytes from run to run (tested)
        log(f"anytime and Bayesian views: {time.perf_counter() - t0:.1f} s")

    # the fidelity readings in their planners' places (stats/fidelity.py), suite by suite
    fcfg = cfg.get("fidelity")
    if fcfg and len(main):
        frames, done = [], {}
        for sname, scfg in (fcfg.get("suites") or {}).items():
            sdef = suite_definitions(cfg).get(sname)
            if sdef is None or not manifest["suites"].get(sname, {}).get("computed"):
                notes.append(f"fidelity: skipped in suite {sname}, not computed")
                continue
            algs, _ = resolve_names(sdef.get("paper_algorithms") or sdef["algorithms"], planners)
            fr = substituted_rankings(main, runs, algs, dict(scfg.get("readings") or {}),
                                      list(scfg.get("combination") or []), None, **o)
            frames.append(fr.assign(suite=sname)[["suite"] + list(fr.columns)])
            done[sname] = {"paper_table": sdef.get("paper_table"), "readings": sorted(set(fr["reading"]) - {""})}
            log(f"fidelity: {fr['setting'].nunique() - 1} setting(s) in the {sname} suite's ranking")
        if frames:
            save_csv(pd.concat(frames, ignore_index=True), "fidelity_rankings.csv")
            manifest["studies"]["fidelity"] = {"suites": done}

    # Page test on convergence traces
    pcfg = cfg.get("page")
    if pcfg:
        found, missing = resolve_names([pcfg.get("a", "DQSMODE"), pcfg.get("b", "MODE")], planners)
        if missing:
            notes.append(f"page: skipped, algorithm(s) absent: {', '.join(missing)}")
        else:
            try:
                pc = page_convergence(main, found[0], found[1], maps=pcfg.get("maps"),
                                      fractions=pcfg.get("fractions", PAGE_FRACTIONS), alpha=o["alpha"])
                save_json(pc.summary(), "page.json")
                save_csv(pc.differences.rename(columns=lambda c: f"{c:g}"), "page_differences.csv", index=True)
                manifest["studies"]["page"] = pc.summary()
                log(f"page test {found[0]} vs {found[1]}: L = {pc.result.statistic:g}, "
                    f"p = {pc.result.pvalue:.3g} ({pc.result.direction})")
            except ValueError as e:
                notes.append(f"page: skipped ({e})")

    # sensitivity study
    if (runs["study"] == "sensitivity").any():
        scfg = cfg.get("sensitivity", {})
        pl = scfg.get("planner")
        sub = runs[runs["study"] == "sensitivity"]
        if pl is not None:
            f, _ = resolve_names([pl], sub["planner"].unique())
            pl = f[0] if f else None
        try:
            sr = sensitivity(runs, planner=pl, params=scfg.get("params"), tie_correction=o["tie_correction"],
                             tie_tolerance=float(o["tie_tolerance"]), tie_decimals=o["tie_decimals"])
            save_csv(sr.table, "sensitivity.csv")
            summ = {"planner": sr.planner, "params": sr.params, "best_variant": sr.best_variant,
                    "friedman": sr.friedman.summary(), "n_variants": int(len(sr.table))}
            save_json(summ, "sensitivity.json")
            manifest["studies"]["sensitivity"] = summ
            log(f"sensitivity: {len(sr.table)} configurations, best {sr.best_variant}")
        except ValueError as e:
            notes.append(f"sensitivity: skipped ({e})")
    else:
        notes.append("sensitivity: no runs of study 'sensitivity' in the table, skipped")

    # cold vs warm start
    if (runs["study"] == "warm_start").any():
        try:
            ws = warm_start(runs, tolerance=o["wilcoxon_tolerance"], method=o["wilcoxon_method"], alpha=o["alpha"])
            save_csv(ws.table, "warm_start.csv")
            save_csv(ws.tests, "warm_start_tests.csv")
            manifest["studies"]["warm_start"] = ws.tests.to_dict(orient="records")
            log(f"warm start: {ws.table['planner'].nunique()} planner(s)")
        except ValueError as e:
            notes.append(f"warm_start: skipped ({e})")
    else:
        notes.append("warm_start: no runs of study 'warm_start' in the table, skipped")

    # what the RL part adds (the rl study) and warm against cold at fixed budgets
    rcfg = cfg.get("rl_study") or {}
    if (runs["study"] == "rl").any():
        try:
            rs = rl_study(runs, reference=rcfg.get("reference", "MODE"), configurations=rcfg.get("configurations"),
                          tolerance=o["wilcoxon_tolerance"], method=o["wilcoxon_method"], alpha=o["alpha"])
            save_csv(rs.table, "rl_study.csv")
            save_csv(rs.per_map, "rl_study_per_map.csv")
            save_csv(rs.signs, "rl_study_signs.csv", index=True)
            manifest["studies"]["rl"] = {"reference": rs.reference, "configurations": list(rs.table["configuration"]),
                                         "figure_maps": rcfg.get("figure_maps") or []}
            log(f"rl study: {len(rs.table)} configurations against {rs.reference}")
        except ValueError as e:
            notes.append(f"rl study: skipped ({e})")
    if (runs["study"] == "warm_start").any():
        try:
            wc = warm_cold(runs, planner=rcfg.get("warm_planner"))
            save_csv(wc, "rl_warm_cold.csv")
        except ValueError as e:
            notes.append(f"rl warm against cold: skipped ({e})")

    for n in notes:
        log("note: " + n)
    files.append("manifest.json")
    write_json(out / "manifest.json", manifest)
    return manifest
