"""Per-algorithm rank differences from the paper, with their explanations.

For each suite compared with a published table, every algorithm's Friedman
and SNE-SR ranks, ours and the paper's, and the one-line explanation of a
difference of :data:`EXPLAINED_SHIFT` places or more from
``report/data/fidelity_explanations.csv`` (the summaries of
docs/fidelity.md, where each cause is tested). The Kendall's tau measured
with the paper-like settings of docs/fidelity.md (``python -m report fidelity
rank``) is read from ``report/data/fidelity_tau.csv``, which names the
experiment it was measured on.
"""
from __future__ import annotations

import html as _html
from importlib import resources

import pandas as pd

from stats.suites import name_key

__all__ = ["EXPLAINED_SHIFT", "DOC", "explanations", "recorded_tau", "rank_differences", "fidelity_readings_table",
           "fidelity_html"]

#: A Friedman rank this many places or more from the paper's is explained in docs/fidelity.md.
EXPLAINED_SHIFT = 3
#: docs/fidelity.md from results/<experiment>/report.html.
DOC = "../../docs/fidelity.md"


def _read(name: str) -> pd.DataFrame:
    with resources.files("report").joinpath("data", name).open("r") as fh:
        return pd.read_csv(fh, comment="#")


def explanations() -> pd.DataFrame:
    """suite, algorithm, anchor (of docs/fidelity.md), summary."""
    return _read("fidelity_explanations.csv")


def recorded_tau() -> pd.DataFrame:
    """suite, ranking, settings (standard / paper-like), tau, experiment, source."""
    return _read("fidelity_tau.csv")


def rank_differences(summary: pd.DataFrame, paper: pd.DataFrame, suite: str,
                     notes: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per algorithm in both tables: Friedman rank ours / paper and the
    shift (ours - paper), SNE-SR rank ours / paper, and the explanation: the
    summary of docs/fidelity.md for the algorithm, "within 2 places" for a
    smaller shift, or "not explained" when a shift of 3 or more has none."""
    notes = explanations() if notes is None else notes
    notes = notes[notes["suite"] == suite].assign(_key=lambda d: d["algorithm"].map(name_key))
    o = summary.assign(_key=summary["algorithm"].map(name_key))
    p = paper.assign(_key=paper["algorithm"].map(name_key))
    m = o.merge(p, on="_key", suffixes=("_ours", "_paper"))
    m = m.merge(notes[["_key", "summary", "anchor"]], on="_key", how="left")
    rows = []
    for _, r in m.iterrows():
        shift = int(r["friedman_rank_ours"] - r["friedman_rank_paper"])
        if isinstance(r["summary"], str):
            text, anchor = r["summary"], r["anchor"]
        elif abs(shift) < EXPLAINED_SHIFT:
            text, anchor = f"within {EXPLAINED_SHIFT - 1} places", ""
        else:
            text, anchor = "not explained", ""
        rows.append({"algorithm": r["algorithm_ours"], "Friedman rank ours": int(r["friedman_rank_ours"]),
                     "Friedman rank paper": int(r["friedman_rank_paper"]), "shift": shift,
                     "SNE-SR rank ours": int(r["sne_sr_rank_ours"]),
                     "SNE-SR rank paper": int(r["sne_sr_rank_paper"]),
                     "explanation": text, "anchor": anchor})
    return pd.DataFrame(rows).sort_values("Friedman rank paper", kind="stable").reset_index(drop=True)


def fidelity_readings_table(rankings: pd.DataFrame, paper: pd.DataFrame, suite: str) -> pd.DataFrame:
    """From the fidelity study's rankings (``fidelity_rankings.csv``, stats/fidelity.py): per setting
    (standard, each reading alone, the paper-like combination) the replaced planner's Friedman and
    SNE-SR ranks, the paper's, and Kendall's tau of the whole ranking against the paper's."""
    from .paper import ranking_agreement
    if "suite" in rankings.columns:
        rankings = rankings[rankings["suite"] == suite]
    rows = []
    for setting, g in rankings.groupby("setting", sort=False):
        ag = ranking_agreement(g, paper, columns=("friedman_rank", "sne_sr_rank"))
        m = ag["table"].set_index("algorithm_ours")
        replaced = [p for p in str(g["replaced"].iloc[0]).split(",") if p and p != "nan"]
        for p in replaced or [""]:
            row = {"suite": suite, "setting": setting, "planner": p}
            if p and p in m.index:
                row.update({"Friedman rank": int(m.at[p, "friedman_rank_ours"]),
                            "Friedman rank paper": int(m.at[p, "friedman_rank_paper"]),
                            "SNE-SR rank": int(m.at[p, "sne_sr_rank_ours"]),
                            "SNE-SR rank paper": int(m.at[p, "sne_sr_rank_paper"])})
            row.update({"tau Friedman": (ag.get("friedman_rank") or {}).get("tau"),
                        "tau SNE-SR": (ag.get("sne_sr_rank") or {}).get("tau")})
            rows.append(row)
    out = pd.DataFrame(rows)
    for c in ("Friedman rank", "Friedman rank paper", "SNE-SR rank", "SNE-SR rank paper"):
        if c in out:
            out[c] = out[c].astype("Int64")
    return out


def _esc(s) -> str:
    return _html.escape(str(s))


def fidelity_html(diffs: dict[str, pd.DataFrame], taus: dict[str, dict], doc: str = DOC,
                  readings: pd.DataFrame | None = None) -> str:
    """The agreement section's block: per suite the rank table with the
    explanations (linked to ``doc``), and Kendall's tau with the standard
    baselines (this experiment) beside the paper-like tau: computed from this
    experiment's fidelity study (``readings``, :func:`fidelity_readings_table`)
    where it ran, else the tau recorded in docs/fidelity.md's measurement."""
    parts = [f"<h3>Rank differences and their causes</h3><p>Friedman ranks {EXPLAINED_SHIFT} or more places "
             f"from the paper's are explained in <a href='{doc}'>docs/fidelity.md</a>, each cause tested with "
             f"a setting of the algorithm.</p>"]
    rec = recorded_tau()
    for suite, d in diffs.items():
        head = ("<tr>" + "".join(f"<th>{_esc(c)}</th>" for c in d.columns if c != "anchor") + "</tr>")
        body = []
        for _, r in d.iterrows():
            cells = []
            for c in d.columns:
                if c == "anchor":
                    continue
                v = r[c]
                if c == "explanation" and r["anchor"]:
                    cells.append(f"<td><a href='{doc}#{_esc(r['anchor'])}'>{_esc(v)}</a></td>")
                else:
                    cls = " style='color:#b00;font-weight:bold'" if c == "shift" and abs(int(v)) >= EXPLAINED_SHIFT else ""
                    cells.append(f"<td{cls}>{_esc(v)}</td>")
            body.append("<tr>" + "".join(cells) + "</tr>")
        parts.append(f"<h4>{_esc(suite)}</h4><table>{head}{''.join(body)}</table>")
        t = taus.get(suite) or {}
        items = [f"<li>{_esc(k)}: Kendall's tau = {v:.3f} with the standard baselines (this experiment)</li>"
                 for k, v in t.items() if v is not None]
        mine = readings[readings["suite"] == suite] if readings is not None and len(readings) else None
        combo = mine[mine["setting"] == "paper-like"] if mine is not None else None
        if combo is not None and len(combo):
            r = combo.iloc[0]
            names = ", ".join(combo["planner"])
            for k, c in (("friedman_rank", "tau Friedman"), ("sne_sr_rank", "tau SNE-SR")):
                if pd.notna(r[c]):
                    items.append(f"<li>{k}: Kendall's tau = {r[c]:.3f} with the paper-like settings of {_esc(names)} "
                                 "(this experiment's fidelity study)</li>")
        else:
            for _, r in rec[(rec["suite"] == suite) & (rec["settings"] == "paper-like")].iterrows():
                items.append(f"<li>{_esc(r['ranking'])}: Kendall's tau = {r['tau']:.3f} with the paper-like settings "
                             f"(measured on the {_esc(r['experiment'])} experiment, {_esc(r['source'])}; this "
                             "experiment ran no fidelity study)</li>")
        if items:
            parts.append("<ul>" + "".join(items) + "</ul>")
        if mine is not None and len(mine):
            shown = mine.drop(columns=["suite"]).astype(object)
            for c in ("tau Friedman", "tau SNE-SR"):
                shown[c] = [f"{v:.3f}" if pd.notna(v) else "" for v in mine[c]]
            head2 = "<tr>" + "".join(f"<th>{_esc(c)}</th>" for c in shown.columns) + "</tr>"
            rows2 = "".join("<tr>" + "".join(f"<td>{_esc('' if pd.isna(v) else v)}</td>" for v in r) + "</tr>"
                            for r in shown.itertuples(index=False))
            parts.append("<details><summary>Each fidelity reading in its planner's place (this experiment)"
                         f"</summary><table>{head2}{rows2}</table></details>")
    return "".join(parts)
