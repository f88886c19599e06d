"""Tables 2, 3, 4 and the per-map descriptive tables as CSV, Markdown and LaTeX.

``python -m report tables STATS_DIR --out TABLES_DIR`` reads what
``python -m stats all`` wrote and writes, for every table NAME, NAME.csv
(full precision), NAME.md and NAME.tex (formatted: costs and scores with 4
decimals, p-values with 3 significant digits, the sign test as +a/=b/-c).

Tables: ``<suite>_table`` (paper Tables 2 and 4), ``table3`` (success rate
and best waypoints), ``<suite>_descriptive`` (best, worst, mean, median, std
per map and algorithm; paper Tables S3, S6), ``<suite>_wilcoxon_categories``,
``<suite>_posthoc``, ``sensitivity``, ``page``, ``warm_start``, ``rl_study``, ``rl_warm_cold``.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["format_value", "to_markdown", "to_latex", "write_table", "suite_table", "descriptive_table",
           "build_tables"]


#: Columns that hold counts: printed as integers even when a CSV read them as floats (a NaN elsewhere
#: in the column makes pandas read a float column).
COUNT_SUFFIXES = ("plus", "minus", "equal", "n", "n_runs", "better", "worse", "runs", "maps", "successes",
                  "maps_at_80", "n_used")
COUNT_COLUMNS = ("better", "equal", "worse", "maps", "runs", "maps_at_80", "successes")


def format_value(v, col: str = "") -> str:
    """Text of one cell: ints as ints, p-values 3 significant digits, other floats 4 decimals."""
    if v is None or (isinstance(v, float) and math.isnan(v)) or v is pd.NA:
        return ""
    if isinstance(v, (bool, np.bool_)):
        return "TRUE" if v else "FALSE"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        is_p = col in ("p", "pvalue") or "pvalue" in col or col.startswith("p-value") or col.endswith("_p") \
            or "_p_" in col
        if is_p:
            return f"{v:.3g}" if v >= 1e-3 or v == 0 else f"{v:.2e}"
        if v.is_integer() and ("rank" in col and "mean" not in col or col.endswith(COUNT_SUFFIXES)
                               or col in COUNT_COLUMNS):
            return str(int(v))
        return f"{v:.4f}"
    return str(v)


def _cells(df: pd.DataFrame) -> list[list[str]]:
    return [[format_value(v, str(c)) for c, v in zip(df.columns, row)] for row in df.itertuples(index=False)]


def to_markdown(df: pd.DataFrame) -> str:
    head = [str(c) for c in df.columns]
    rows = _cells(df)
    esc = lambda s: s.replace("|", "\\|")  # noqa: E731
    lines = ["| " + " | ".join(esc(h) for h in head) + " |",
             "|" + "|".join("---" for _ in head) + "|"]
    lines += ["| " + " | ".join(esc(c) for c in r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


_TEX = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
        "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}"}


def _tex(s: str) -> str:
    return "".join(_TEX.get(ch, ch) for ch in s)


def to_latex(df: pd.DataFrame, caption: str = "", label: str = "") -> str:
    """A booktabs ``table`` environment (needs ``\\usepackage{booktabs}``)."""
    align = "l" + "r" * (len(df.columns) - 1)
    out = ["\\begin{table}[htbp]", "\\centering", "\\small"]
    if caption:
        out.append(f"\\caption{{{_tex(caption)}}}")
    if label:
        out.append(f"\\label{{{label}}}")
    out += [f"\\begin{{tabular}}{{{align}}}", "\\toprule",
            " & ".join(_tex(str(c)) for c in df.columns) + " \\\\", "\\midrule"]
    out += [" & ".join(_tex(c) for c in r) + " \\\\" for r in _cells(df)]
    out += ["\\bottomrule", "\\end{tabular}", "\\end{table}"]
    return "\n".join(out) + "\n"


def write_table(df: pd.DataFrame, out_dir: Path, name: str, caption: str = "") -> list[str]:
    out_dir.mkdir(parents=True, exist_ok=True)
    df.to_csv(out_dir / f"{name}.csv", index=False)
    (out_dir / f"{name}.md").write_text((f"**{caption}**\n\n" if caption else "") + to_markdown(df))
    (out_dir / f"{name}.tex").write_text(to_latex(df, caption, f"tab:{name}"))
    return [f"{name}.csv", f"{name}.md", f"{name}.tex"]


def suite_table(summary: pd.DataFrame) -> pd.DataFrame:
    """The paper's Table 2/4 layout from ``<suite>_summary.csv``."""
    s = summary
    t = pd.DataFrame({"Alg.": s["algorithm"], "sumR": s["friedman_sum_rank"], "meanR": s["friedman_mean_rank"],
                      "rank": s["friedman_rank"].astype("Int64"), "Score1": s["sne_sr_score1"],
                      "Score2": s["sne_sr_score2"], "Score": s["sne_sr_score"],
                      "SNE-SR rank": s["sne_sr_rank"].astype("Int64")})
    has_w = s["wilcoxon_plus"].notna()
    sign = [f"+{int(a)}/={int(b)}/-{int(c)}" if ok else "" for a, b, c, ok in
            zip(s["wilcoxon_plus"].fillna(0), s["wilcoxon_equal"].fillna(0), s["wilcoxon_minus"].fillna(0), has_w)]
    t["Sign test"] = sign
    t["R+"] = s["wilcoxon_r_plus"]
    t["R-"] = s["wilcoxon_r_minus"]
    t["p-value"] = s["wilcoxon_p"]
    t["H"] = s["wilcoxon_significant"].astype("boolean")
    t["p-value (Holm)"] = s["wilcoxon_p_holm"]
    return t


def descriptive_table(desc: pd.DataFrame, algorithms) -> pd.DataFrame:
    """Per map, five rows (best, worst, mean, median, std), one column per algorithm."""
    d = desc[desc["algorithm"].isin(list(algorithms))]
    from stats.tidy import map_order
    maps = map_order(d["map"])
    rows = []
    for m in maps:
        g = d[d["map"] == m].set_index("algorithm")
        for stat in ("best", "worst", "mean", "median", "std"):
            row = {"map": m, "statistic": stat}
            for a in algorithms:
                row[a] = g.at[a, stat] if a in g.index else np.nan
            rows.append(row)
        row = {"map": m, "statistic": "failed runs"}
        for a in algorithms:
            row[a] = int(g.at[a, "n_failed"]) if a in g.index else np.nan
        rows.append(row)
    return pd.DataFrame(rows)


def build_tables(stats_dir: str | Path, out: str | Path, log=print) -> list[str]:
    """Write every table that the statistics folder supports; returns the file names."""
    sd, od = Path(stats_dir), Path(out)
    od.mkdir(parents=True, exist_ok=True)
    manifest = json.loads((sd / "manifest.json").read_text())
    files: list[str] = []
    desc = pd.read_csv(sd / "descriptive.csv") if (sd / "descriptive.csv").exists() else None
    rl = manifest.get("rl_configuration") or {}
    rl_note = ("; RL part: " + ", ".join(f"{k} {v}" for k, v in rl.items()) + " configuration") if rl else ""
    for name, info in manifest.get("suites", {}).items():
        if not info.get("computed"):
            continue
        summ = pd.read_csv(sd / f"{name}_summary.csv")
        cap = {"table2": "Table 2", "table4": "Table 4"}.get(info.get("paper_table") or "", name)
        files += write_table(suite_table(summ), od, f"{name}_table",
                             f"{cap}: Friedman, SNE-SR and Wilcoxon (reference {info.get('reference')}) "
                             f"over {info.get('n_maps')} maps{rl_note}")
        if desc is not None:
            files += write_table(descriptive_table(desc, info["algorithms"]), od, f"{name}_descriptive",
                                 f"Per-map cost statistics over the runs ({name})")
        p = sd / f"{name}_wilcoxon_categories.csv"
        if p.exists():
            files += write_table(pd.read_csv(p), od, f"{name}_wilcoxon_categories",
                                 f"Wilcoxon +/=/- per map category ({name})")
        p = sd / f"{name}_posthoc.csv"
        if p.exists():
            ph = pd.read_csv(p)
            ph = ph.rename(columns={ph.columns[0]: "algorithm"})
            meta = json.loads((sd / f"{name}_posthoc.json").read_text())
            files += write_table(ph, od, f"{name}_posthoc",
                                 f"{meta['method'].capitalize()} post-hoc p-values ({name}); "
                                 f"critical difference {meta['critical_difference']:.3f}")
        log(f"tables: suite {name}")
    for name, info in manifest.get("suites", {}).items():
        p = sd / f"{name}_aocc_ranking.csv"
        if p.exists():
            files += write_table(pd.read_csv(p), od, f"{name}_aocc_ranking",
                                 f"Anytime ranking ({name}): Friedman on per-map median AOCC (smaller is better)")
    if (sd / "bayes.csv").exists():
        b = pd.read_csv(sd / "bayes.csv")
        files += write_table(b, od, "bayes", "Bayesian signed-rank test with a rope on normalised per-map median "
                                             "costs: P(A better), P(practically equivalent), P(B better)")
    if (sd / "table3.csv").exists():
        files += write_table(pd.read_csv(sd / "table3.csv"), od, "table3",
                             "Table 3: success rate (%) and best number of waypoints (start and goal included)"
                             + rl_note)
        log("tables: table3")
    if (sd / "sensitivity.csv").exists():
        files += write_table(pd.read_csv(sd / "sensitivity.csv"), od, "sensitivity",
                             "Sensitivity of P_rl: Friedman ranks on per-map medians")
    if (sd / "page.json").exists():
        pj = json.loads((sd / "page.json").read_text())
        t = pd.DataFrame([{"A": pj["a"], "B": pj["b"], "maps": pj["n_maps"], "cut points": pj["n_cut_points"],
                           "L": pj["L"], "p-value": pj["pvalue"], "p-value (decreasing)": pj["pvalue_decreasing"],
                           "method": pj["method"], "reading": pj["direction"]}])
        files += write_table(t, od, "page", "Page test on the convergence traces")
    if (sd / "warm_start_tests.csv").exists():
        ws = pd.read_csv(sd / "warm_start_tests.csv")
        if len(ws):
            files += write_table(ws, od, "warm_start", "Warm against cold start: Wilcoxon on per-map mean costs "
                                                       "(+ = warm better)")
    if (sd / "rl_study.csv").exists():
        files += write_table(pd.read_csv(sd / "rl_study.csv"), od, "rl_study",
                             "What the RL part adds: rollout goal share, accepted RL paths, final cost and "
                             "convergence against the reference, on common seeds")
    if (sd / "rl_warm_cold.csv").exists():
        wc = pd.read_csv(sd / "rl_warm_cold.csv")
        if len(wc):
            files += write_table(wc, od, "rl_warm_cold", "Warm against cold start at 0.1, 1, 5 and 10 % of the budget")
    log(f"tables: {len(files)} files in {od}")
    return files
