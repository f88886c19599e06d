"""Every figure of the report as an individual PNG with a stable name.

``python -m report figures RUNS.parquet STATS_DIR --suites SUITES.json --out FIG_DIR``

Names (``<s>`` = suite, ``<m>`` = map id; algorithm names made file-safe,
``*`` -> ``star``):

- ``map_gallery.png``                   every map (paper Fig. 4)
- ``violin_<s>_<m>.png``                cost per algorithm, mean black, median dashed red (Figs. 11, 12)
- ``convergence_<s>_<m>.png``           log median best-so-far vs log FEs, top algorithms (Fig. 15)
- ``paths_<s>_<m>.png``                 each algorithm's median-cost path (Figs. 16, 20)
- ``wilcoxon_<s>_algorithms.png``       +/=/- per algorithm (Figs. 13, 19)
- ``wilcoxon_<s>_categories.png``       +/=/- per map category (Figs. 14, 18)
- ``cd_<s>.png``                        critical-difference diagram of the post-hoc test
- ``page_trend.png``                    Page test trend (Fig. 10)
- ``sensitivity_heatmap.png``, ``sensitivity_bars.png``   P_rl sensitivity (Fig. 9)
- ``warm_start.png``                    cold against warm start (final median costs)
- ``warm_start_convergence.png``        cold against warm start (convergence per map)
- ``rl_convergence.png``, ``rl_goal_share.png``  what the RL part adds (rl study)
- ``figures.json``                      file -> caption (for ``snakemake --report``)
"""
from __future__ import annotations

import json
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from rp2b.aggregate import median_run as _median_run  # noqa: E402
from stats.suites import load_suites, resolve_names, suite_definitions  # noqa: E402
from stats.tidy import main_runs, map_order, trace_at  # noqa: E402

__all__ = ["safe", "build_figures", "map_gallery", "violin", "convergence", "paths", "wilcoxon_bars",
           "cd_diagram", "page_figure", "sensitivity_figures", "warm_start_figure",
           "warm_start_convergence", "rl_convergence", "rl_goal_share", "ecdf_figure", "bayes_figure"]

DPI = 110
_CMAP = plt.get_cmap("tab20")


def safe(name: str) -> str:
    """File-safe form of a name: ``RRT*`` -> ``RRTstar``."""
    return re.sub(r"[^A-Za-z0-9_.-]", "_", str(name).replace("*", "star"))


def _colors(algorithms) -> dict:
    return {a: _CMAP(i % 20) for i, a in enumerate(algorithms)}


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return path


def _get_map(map_id: str):
    try:
        from rp2b.maps import get_map
        return get_map(map_id)
    except Exception:  # a user map not among the built-in ones
        return None


def _draw_map(ax, m):
    try:
        from rp2b.plotting import draw_map
        return draw_map(ax, m, markersize=7, fontsize=10)
    except ImportError:  # pragma: no cover - fallback without the core's plotting module
        from matplotlib.patches import Circle as CP, Rectangle as RP
        for o in m.obstacles:
            if o.shape == "circle":
                ax.add_patch(CP(o.center, o.radius, facecolor="#1f4e9c"))
            else:
                ax.add_patch(RP((o.x0, o.y0), o.width, o.height, facecolor="#1f4e9c"))
        ax.plot(*m.start, "o", color="gold", markeredgecolor="black")
        ax.plot(*m.goal, "s", color="limegreen", markeredgecolor="black")
        ax.set_xlim(m.bounds.xmin, m.bounds.xmax)
        ax.set_ylim(m.bounds.ymin, m.bounds.ymax)
        ax.set_aspect("equal")
        ax.set_title(m.id)


# ----------------------------------------------------------------------------- figures

def map_gallery(map_ids, path: Path) -> Path | None:
    ms = [m for m in (_get_map(x) for x in map_order(map_ids)) if m is not None]
    if not ms:
        return None
    try:
        from rp2b.plotting import gallery
        return Path(gallery(ms, path, ncols=min(10, len(ms))))
    except ImportError:  # pragma: no cover
        ncols = min(10, len(ms))
        nrows = int(np.ceil(len(ms) / ncols))
        fig, axes = plt.subplots(nrows, ncols, figsize=(2 * ncols, 2.1 * nrows), squeeze=False)
        for ax, m in zip(axes.flat, ms):
            _draw_map(ax, m)
            ax.set_xticks([]), ax.set_yticks([])
        for ax in list(axes.flat)[len(ms):]:
            ax.axis("off")
        return _save(fig, path)


def violin(runs: pd.DataFrame, map_id: str, algorithms, path: Path, exclude=()) -> Path | None:
    """Violin of the run costs of each algorithm on one map; mean black solid,
    median red dashed. Runs without a cost are left out and counted in the
    x label; an algorithm with a single distinct value is drawn as a line."""
    algs = [a for a in algorithms if a not in set(exclude)]
    d = runs[(runs["map"] == map_id) & runs["planner"].isin(algs)]
    data, labels, nfail = [], [], []
    for a in algs:
        c = d.loc[d["planner"] == a, "cost"].to_numpy(dtype=float)
        if not len(c):
            continue
        ok = c[np.isfinite(c)]
        labels.append(a)
        data.append(ok)
        nfail.append(int(len(c) - ok.size))
    if not labels:
        return None
    fig, ax = plt.subplots(figsize=(max(6, 0.55 * len(labels) + 2), 4.2))
    pos = np.arange(1, len(labels) + 1)
    kde_idx = [i for i, v in enumerate(data) if v.size >= 2 and np.ptp(v) > 0]
    if kde_idx:
        parts = ax.violinplot([data[i] for i in kde_idx], positions=pos[kde_idx], widths=0.8,
                              showextrema=False, showmeans=False, showmedians=False)
        for b in parts["bodies"]:
            b.set_facecolor("#8fb3de")
            b.set_edgecolor("#2a4d7a")
            b.set_alpha(0.8)
    for i, v in enumerate(data):
        if not v.size:
            continue
        ax.scatter(np.full(v.size, pos[i]) + np.random.default_rng(i).uniform(-0.08, 0.08, v.size), v,
                   s=6, color="#2a4d7a", alpha=0.5, zorder=3)
        ax.hlines(v.mean(), pos[i] - 0.35, pos[i] + 0.35, color="black", linewidth=1.6, zorder=4,
                  label="mean" if i == 0 else None)
        ax.hlines(np.median(v), pos[i] - 0.35, pos[i] + 0.35, color="red", linestyles="--", linewidth=1.6,
                  zorder=5, label="median" if i == 0 else None)
    ticks = [f"{a}\n({n} failed)" if n else a for a, n in zip(labels, nfail)]
    ax.set_xticks(pos, ticks, rotation=60, ha="right", fontsize=8)
    ax.set_ylabel("cost")
    ttl = f"{map_id}: cost over runs"
    if exclude:
        ex = [a for a in exclude if a in set(algorithms)]
        if ex:
            ttl += f" (left out: {', '.join(ex)})"
    ax.set_title(ttl, fontsize=10)
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    return _save(fig, path)


def _median_curve(g: pd.DataFrame, grid: np.ndarray) -> np.ndarray:
    vals = np.vstack([trace_at(tf, tb, grid) for tf, tb in zip(g["trace_fes"], g["trace_best"])])
    with np.errstate(all="ignore"):
        return np.nanmedian(np.where(np.isfinite(vals), vals, np.nan), axis=0)


def _has_trace(v) -> bool:
    return v is not None and len(v) > 0


def convergence(runs: pd.DataFrame, map_id: str, algorithms, path: Path) -> Path | None:
    """Log median best-so-far cost against log FEs (algorithms with traces only)."""
    d = runs[(runs["map"] == map_id) & runs["planner"].isin(list(algorithms))]
    d = d[d["trace_fes"].map(_has_trace)]
    if not len(d):
        return None
    budget = int(max(d["budget"].max(), max(max(t) for t in d["trace_fes"])))
    grid = np.unique(np.round(np.logspace(0, np.log10(max(budget, 1)), 80)))
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    col = _colors(algorithms)
    drawn = 0
    for a in algorithms:
        g = d[d["planner"] == a]
        if not len(g):
            continue
        y = _median_curve(g, grid)
        ok = np.isfinite(y) & (y > 0)
        if ok.any():
            ax.plot(grid[ok], y[ok], label=a, color=col[a], linewidth=1.6)
            drawn += 1
    if not drawn:
        plt.close(fig)
        return None
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("function evaluations")
    ax.set_ylabel("median best-so-far cost")
    ax.set_title(f"{map_id}: convergence", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    return _save(fig, path)


def paths(runs: pd.DataFrame, map_id: str, algorithms, path: Path) -> Path | None:
    """Each algorithm's median-cost run's path (the lower median for an even count) on the map."""
    m = _get_map(map_id)
    d = runs[(runs["map"] == map_id) & runs["planner"].isin(list(algorithms))]
    if m is None or not len(d):
        return None
    fig, ax = plt.subplots(figsize=(6.8, 6))
    _draw_map(ax, m)
    col = _colors(algorithms)
    n = 0
    for a in algorithms:
        r = _median_run(d[d["planner"] == a])
        if r is None:
            continue
        pts = np.column_stack([np.asarray(r["path_x"], float), np.asarray(r["path_y"], float)])
        lbl = f"{a} ({r['cost']:.4f}{'' if r['success'] else ', failed'})"
        try:
            from rp2b.plotting import draw_path
            draw_path(ax, pts, color=col[a], label=lbl, linewidth=1.4, zorder=4)
        except ImportError:  # pragma: no cover
            ax.plot(pts[:, 0], pts[:, 1], color=col[a], label=lbl, linewidth=1.4)
        n += 1
    if not n:
        plt.close(fig)
        return None
    ax.set_title(f"{map_id}: median-cost path of each algorithm", fontsize=10)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.02, 0.5))
    return _save(fig, path)


_SIGN_COLORS = {"plus": "#2e8b57", "equal": "#bdbdbd", "minus": "#c0392b"}


def wilcoxon_bars(cats: pd.DataFrame, reference: str, path_alg: Path, path_cat: Path) -> list[Path]:
    """Stacked +/=/- bars: per algorithm (all maps) and per category."""
    out = []
    tot = cats.groupby("algorithm", sort=False)[["plus", "equal", "minus"]].sum()
    fig, ax = plt.subplots(figsize=(7, 0.35 * len(tot) + 1.5))
    left = np.zeros(len(tot))
    for k, lbl in (("plus", f"{reference} better (+)"), ("equal", "equal (=)"), ("minus", f"{reference} worse (-)")):
        ax.barh(tot.index, tot[k], left=left, color=_SIGN_COLORS[k], label=lbl)
        left += tot[k].to_numpy()
    ax.invert_yaxis()
    ax.set_xlabel("maps")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_title(f"Wilcoxon signs: {reference} against each algorithm", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    out.append(_save(fig, path_alg))
    cs = list(pd.unique(cats["category"]))
    fig, axes = plt.subplots(1, len(cs), figsize=(3.2 * len(cs), 0.33 * len(tot) + 1.8), sharey=True, squeeze=False)
    for ax, c in zip(axes[0], cs):
        g = cats[cats["category"] == c].set_index("algorithm").reindex(tot.index)
        left = np.zeros(len(g))
        for k in ("plus", "equal", "minus"):
            ax.barh(g.index, g[k], left=left, color=_SIGN_COLORS[k], label=k)
            left += g[k].fillna(0).to_numpy()
        ax.set_title(str(c).replace("_", " "), fontsize=9)
        ax.set_xlabel("maps")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    axes[0][0].invert_yaxis()
    axes[0][-1].legend(["+", "=", "-"], fontsize=8, loc="lower right")
    fig.suptitle(f"Wilcoxon signs per map category (reference {reference})", fontsize=10)
    out.append(_save(fig, path_cat))
    return out


def cd_diagram(mean_ranks: pd.Series, pvalues: pd.DataFrame, cd: float, alpha: float, method: str,
               path: Path) -> Path | None:
    import scikit_posthocs as sp
    if len(mean_ranks) < 2:
        return None
    fig, ax = plt.subplots(figsize=(8, 0.25 * len(mean_ranks) + 2))
    sp.critical_difference_diagram(mean_ranks, pvalues, ax=ax, alpha=alpha)
    ax.set_title(f"Critical-difference diagram ({method}, alpha = {alpha:g}, CD = {cd:.3f})", fontsize=10)
    return _save(fig, path)


def page_figure(page: dict, diffs: pd.DataFrame, path: Path) -> Path:
    """Left: A - B of median best-so-far per map across cut points. Right: the
    column rank sums against the cut points (an increasing line = A converges faster)."""
    from scipy.stats import rankdata
    fr = np.array([float(c) for c in diffs.columns])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for m, row in diffs.iterrows():
        a1.plot(100 * fr, row.to_numpy(float), marker=".", linewidth=1, label=m)
    a1.axhline(0, color="black", linewidth=0.8)
    a1.set_xlabel("cut point (% of the budget)")
    a1.set_ylabel(f"median {page['a']} - median {page['b']}")
    a1.set_title("differences per map", fontsize=10)
    a1.legend(fontsize=7, ncol=2)
    r = rankdata(diffs.to_numpy(float), axis=1)
    a2.plot(100 * fr, r.sum(axis=0), marker="o", color="#2a4d7a")
    a2.set_xlabel("cut point (% of the budget)")
    a2.set_ylabel("rank sum over maps")
    a2.set_title(f"Page test: L = {page['L']:.0f}, p = {page['pvalue']:.3g}\n{page['direction']}", fontsize=9)
    a2.grid(True, alpha=0.3)
    return _save(fig, path)


def sensitivity_figures(sens: pd.DataFrame, params, path_heat: Path, path_bars: Path) -> list[Path]:
    out = []
    if len(params) >= 2:
        p1, p2 = params[0], params[1]
        h = sens.pivot_table(index=p1, columns=p2, values="mean_rank")
        fig, ax = plt.subplots(figsize=(1.2 * h.shape[1] + 2.5, 0.8 * h.shape[0] + 1.8))
        im = ax.imshow(h.to_numpy(float), cmap="viridis_r", aspect="auto")
        ax.set_xticks(range(h.shape[1]), [f"{c:g}" if isinstance(c, float) else c for c in h.columns])
        ax.set_yticks(range(h.shape[0]), [f"{c:g}" if isinstance(c, float) else c for c in h.index])
        ax.set_xlabel(p2)
        ax.set_ylabel(p1)
        for i in range(h.shape[0]):
            for j in range(h.shape[1]):
                v = h.iat[i, j]
                if np.isfinite(v):
                    ax.text(j, i, f"{v:.2f}", ha="center", va="center", color="white", fontsize=8)
        fig.colorbar(im, ax=ax, label="Friedman mean rank")
        ax.set_title("Sensitivity: mean rank (lower is better)", fontsize=10)
        out.append(_save(fig, path_heat))
    s = sens.sort_values("mean_rank")
    fig, ax = plt.subplots(figsize=(max(6, 0.35 * len(s) + 2), 4))
    ax.bar(range(len(s)), s["mean_rank"], color="#4c72b0")
    ax.set_xticks(range(len(s)), s["variant"], rotation=70, ha="right", fontsize=7)
    ax.set_ylabel("Friedman mean rank")
    ax.set_title("Sensitivity: configurations by mean rank", fontsize=10)
    ax.grid(True, axis="y", alpha=0.3)
    out.append(_save(fig, path_bars))
    return out


def warm_start_figure(ws: pd.DataFrame, path: Path) -> Path | None:
    piv = ws.pivot_table(index=["planner", "map"], columns="variant", values="median")
    if not {"cold", "warm"} <= set(piv.columns):
        return None
    piv = piv.dropna(subset=["cold", "warm"])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.4))
    for p, g in piv.groupby(level="planner"):
        a1.scatter(g["cold"], g["warm"], label=p, s=18)
    lo, hi = float(np.nanmin(piv.to_numpy())), float(np.nanmax(piv.to_numpy()))
    a1.plot([lo, hi], [lo, hi], color="black", linewidth=0.8)
    a1.set_xlabel("median cost, cold start")
    a1.set_ylabel("median cost, warm start")
    a1.set_title("per map (below the diagonal: warm better)", fontsize=10)
    a1.legend(fontsize=8)
    rel = 100 * (piv["cold"] - piv["warm"]) / piv["cold"]
    labels = [f"{m}" if piv.index.get_level_values(0).nunique() == 1 else f"{p}:{m}" for p, m in rel.index]
    order = np.argsort([map_order(labels).index(x) for x in labels])
    a2.bar(range(len(rel)), rel.to_numpy()[order], color=np.where(rel.to_numpy()[order] >= 0, "#2e8b57", "#c0392b"))
    a2.set_xticks(range(len(rel)), np.asarray(labels)[order], rotation=70, ha="right", fontsize=7)
    a2.axhline(0, color="black", linewidth=0.8)
    a2.set_ylabel("median cost reduction by warm start (%)")
    a2.set_title("cold vs warm start", fontsize=10)
    return _save(fig, path)


# ----------------------------------------------------------------------------- driver

def _convergence_panels(d: pd.DataFrame, maps, series, title, suptitle: str, path: Path,
                        legend_size: int = 7) -> Path:
    """One log-log panel per map of median best-so-far curves. ``series(g)`` yields (label, colour,
    runs) for the runs ``g`` of a map; ``title(m, g)`` is the panel's title."""
    ncols = min(len(maps), 4)
    nrows = int(np.ceil(len(maps) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.6 * ncols, 3.0 * nrows), squeeze=False)
    for ax, m in zip(axes.flat, maps):
        g = d[d["map"] == m]
        budget = int(max(max(t) for t in g["trace_fes"]))
        grid = np.unique(np.round(np.logspace(0, np.log10(max(budget, 1)), 60)))
        for label, color, gv in series(g):
            if len(gv):
                y = _median_curve(gv, grid)
                ok = np.isfinite(y) & (y > 0)
                ax.plot(grid[ok], y[ok], color=color, label=label, linewidth=1.6)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(title(m, g), fontsize=9)
        ax.set_xlabel("function evaluations", fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=legend_size)
    for ax in list(axes.flat)[len(maps):]:
        ax.axis("off")
    axes[0, 0].set_ylabel("median best-so-far cost")
    fig.suptitle(suptitle, fontsize=10, y=1.0)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return _save(fig, path)


def warm_start_convergence(runs: pd.DataFrame, path: Path) -> Path | None:
    """Median best-so-far of the cold and the warm runs against FEs, one panel per map."""
    d = runs[(runs["study"] == "warm_start") & runs["variant"].isin(["cold", "warm"])]
    d = d[d["trace_fes"].map(_has_trace)]
    if not len(d):
        return None

    def series(g):
        for variant, color in (("cold", "tab:blue"), ("warm", "tab:orange")):
            gv = g[g["variant"] == variant]
            yield f"{variant} ({len(gv)} runs)", color, gv
    return _convergence_panels(d, list(dict.fromkeys(d["map"])), series,
                               lambda m, g: f"{m}: {', '.join(sorted(set(g['planner'])))}",
                               "cold against warm start: convergence", path)


def rl_convergence(runs: pd.DataFrame, maps, path: Path, curves=(("rl", "MODE", "MODE", "tab:gray"),
                   ("rl", "QSMODE", "QSMODE", "tab:green"), ("rl", "DQSMODE", "DQSMODE", "tab:blue"),
                   ("warm_start", "warm", "DQSMODE warm start", "tab:orange"))) -> Path | None:
    """What the RL part adds: median best-so-far against FEs of MODE, the learning QSMODE/DQSMODE
    (rl study, common seeds) and the warm-started DQSMODE (warm_start study), one panel per map.
    ``curves``: (study, variant, label, colour)."""
    d = runs[runs["trace_fes"].map(_has_trace)] if "trace_fes" in runs else runs.iloc[:0]
    maps = [m for m in maps if ((d["study"] == "rl") & (d["map"] == m)).any()]
    if not maps:
        return None

    def series(g):
        for study, variant, label, color in curves:
            gv = g[(g["study"] == study) & (g["variant"] == variant)]
            yield f"{label} ({len(gv)})", color, gv
    return _convergence_panels(d, maps, series, lambda m, g: f"{m} ({g['category'].iloc[0]})",
                               "what the RL part adds: convergence (runs in brackets)", path, legend_size=6)


def rl_goal_share(table: pd.DataFrame, path: Path) -> Path | None:
    """Bar chart: share of iterations whose rollout reached the goal, per configuration."""
    t = table[np.isfinite(pd.to_numeric(table.get("goal_share"), errors="coerce"))]
    if not len(t):
        return None
    fig, ax = plt.subplots(figsize=(max(5.0, 0.45 * len(t) + 2), 3.6))
    x = np.arange(len(t))
    ax.bar(x, 100 * t["goal_share"].astype(float), color="tab:blue")
    ax.axhline(80, color="tab:red", linestyle="--", linewidth=1, label="80 %")
    ax.set_xticks(x)
    ax.set_xticklabels(t["configuration"], rotation=60, ha="right", fontsize=7)
    ax.set_ylabel("rollouts that reached the goal (%)")
    ax.set_ylim(0, 100)
    ax.set_title("iterations with a collision-free path in the population", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    return _save(fig, path)



def ecdf_figure(ecdf: pd.DataFrame, title: str, path: Path) -> Path | None:
    """Runtime ECDF per algorithm against the budget fraction (log axis)."""
    if not len(ecdf):
        return None
    final = ecdf.groupby("algorithm")["ecdf"].last().sort_values(ascending=False)
    algs = list(final.index)
    col = _colors(algs)
    fig, ax = plt.subplots(figsize=(8.5, 5.2))
    styles = ["-", "--", "-.", ":"]
    for i, a in enumerate(algs):
        g = ecdf[ecdf["algorithm"] == a].sort_values("fraction")
        ax.step(g["fraction"], g["ecdf"], where="post", color=col[a], ls=styles[(i // 10) % 4], lw=1.6,
                label=f"{a} ({final[a]:.2f})")
    ax.set_xscale("log")
    ax.set_ylim(0, 1)
    ax.set_xlabel("evaluations / MaxFEs")
    ax.set_ylabel("share of (map, target, run) reached")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return _save(fig, path)


def bayes_figure(table: pd.DataFrame, title: str, path: Path) -> Path | None:
    """Stacked bars of the Bayesian signed-rank posterior per pair: P(A better), P(practically
    equivalent), P(B better)."""
    if not len(table):
        return None
    t = table.iloc[::-1]
    labels = [f"{a} vs {b}" for a, b in zip(t["a"], t["b"])]
    fig, ax = plt.subplots(figsize=(8, 0.34 * len(t) + 1.4))
    left = np.zeros(len(t))
    for col, name, c in (("p_a_better", "A better", "tab:green"), ("p_equivalent", "practically equivalent",
                                                                    "lightgray"), ("p_b_better", "B better", "tab:red")):
        v = t[col].fillna(0).to_numpy()
        ax.barh(labels, v, left=left, color=c, label=name)
        left += v
    ax.set_xlim(0, 1)
    ax.set_xlabel(f"posterior probability (rope +-{100 * float(t['rope'].iloc[0]):g} % of the reference)")
    ax.set_title(title)
    ax.legend(fontsize=8, ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.5 / (0.34 * len(t) + 1.4) - 0.06))
    ax.tick_params(axis="y", labelsize=8)
    return _save(fig, path)

def convergence_planners(stats_dir: Path, suite: str, algs, k: int, with_traces: set,
                         highlight=()) -> tuple[list, list]:
    """The planners a suite's convergence plots draw: the ``k`` best by the suite's Friedman mean rank
    among those with traces, then each planner of ``highlight`` in the suite (with traces) that is
    not among them. Returns (planners, the highlighted ones added)."""
    p = stats_dir / f"{suite}_friedman.csv"
    cand = [a for a in algs if a in with_traces]
    if p.exists():
        fr = pd.read_csv(p).sort_values("mean_rank")
        cand = [a for a in fr["algorithm"] if a in cand]
    top = cand[:k]
    added = [a for a in highlight if a in algs and a in with_traces and a not in top]
    return top + added, added


# ----------------------------------------------------------------------------- drawing in order

_TASKS: list = []     # the plan being drawn, inherited by forked workers


def _draw_task(i: int):
    fn, args, kwargs = _TASKS[i]
    return fn(*args, **kwargs)


class _Plan:
    """The figures of :func:`build_figures`, collected in order, then drawn: one after the other
    in this process, or by ``jobs`` forked worker processes (which inherit the data, so nothing
    large is copied to them). The results are taken in the order of the plan either way, so the
    captions (``figures.json``) and the progress lines come in the same order, and every figure
    is drawn by the same function from the same data: the same files. (The critical-difference
    diagrams of scikit-posthocs depend on the process's string-hash seed; forked workers share it.)"""

    def __init__(self, log):
        self._log = log
        self.tasks: list = []     # (function, args, kwargs), one per figure call
        self.entries: list = []   # (task, caption(s), line to log after it) or (None, None, line)

    def later(self, fn, *args, **kwargs) -> int:
        """A figure call to make; returns its place in the plan (for :meth:`done`)."""
        self.tasks.append((fn, args, kwargs))
        return len(self.tasks) - 1

    def done(self, task: int, caption, logged: str | None = None) -> None:
        """The caption of the file(s) the call ``task`` returns (a path, None: no figure, or a list
        of paths: ``caption`` a list with one per path, or one caption for all)."""
        self.entries.append((task, caption, logged))

    def log(self, line: str) -> None:
        """A progress line, printed when the figures planned before it are drawn."""
        self.entries.append((None, None, line))

    def draw(self, jobs: int = 1) -> dict:
        """Draw the plan; returns {file name: caption} in the plan's order."""
        global _TASKS
        pool = None
        if jobs > 1 and len(self.tasks) > 1:
            import multiprocessing
            _TASKS = self.tasks
            pool = multiprocessing.get_context("fork").Pool(min(int(jobs), len(self.tasks)))
            results = pool.imap(_draw_task, range(len(self.tasks)), chunksize=1)
        else:
            results = (fn(*args, **kwargs) for fn, args, kwargs in self.tasks)
        captions: dict[str, str] = {}
        ok = False
        try:
            for task, caption, logged in self.entries:
                if task is not None:
                    got = next(results)
                    paths = got if isinstance(got, (list, tuple)) else [got]
                    caps = caption if isinstance(caption, list) else [caption] * len(paths)
                    for p, c in zip(paths, caps):
                        if p is not None:
                            captions[Path(p).name] = c
                    if got is None:
                        continue
                if logged:
                    self._log(logged)
            ok = True
        finally:
            if pool is not None:
                if ok:
                    pool.close()
                else:
                    pool.terminate()
                pool.join()
            _TASKS = []
        return captions


def build_figures(runs: pd.DataFrame, stats_dir: str | Path, out: str | Path, cfg: dict | None = None,
                  maps=None, log=print, highlight=(), jobs: int = 1) -> dict:
    """Write every figure the data supports; returns {file name: caption}
    (also written as ``figures.json``). ``highlight``: planners drawn in every per-map figure of
    their suites (the convergence plots add them to the top ones; ``violin_exclude`` does not apply
    to them), for a planner ranked against an archive. ``jobs`` > 1 draws the figures in that many
    worker processes (:class:`_Plan`); the files and the captions are the same."""
    sd, od = Path(stats_dir), Path(out)
    od.mkdir(parents=True, exist_ok=True)
    manifest = json.loads((sd / "manifest.json").read_text()) if (sd / "manifest.json").exists() else {}
    if cfg is None:
        cfg = manifest.get("config") or load_suites(None)
    plan = _Plan(log)
    done, later = plan.done, plan.later

    main = main_runs(runs)
    all_maps = map_order(main["map"]) if maps is None else list(maps)
    rl = manifest.get("rl_configuration") or {}
    rl_note = (" RL part: " + ", ".join(f"{k} {v}" for k, v in rl.items()) + " configuration.") if rl else ""
    planners = sorted(main["planner"].unique())
    done(later(map_gallery, all_maps, od / "map_gallery.png"),
         "The maps (obstacles blue, start yellow circle, goal green square).")
    plan.log(f"figures: map gallery ({len(all_maps)} maps)")
    with_traces = set(main.loc[main["trace_fes"].map(_has_trace), "planner"]) if "trace_fes" in main else set()
    exclude = cfg.get("violin_exclude", [])
    top_k = int(cfg.get("convergence_top", 7))
    for name, sdef in suite_definitions(cfg).items():
        algs, _ = resolve_names(sdef["algorithms"], planners)
        if len(algs) < 2:
            plan.log(f"figures: suite {name} skipped (fewer than 2 algorithms in the table)")
            continue
        ex, _ = resolve_names(exclude, algs)
        ex = [a for a in ex if a not in highlight]
        top, added = convergence_planners(sd, name, algs, top_k, with_traces, highlight)
        also = f", and {', '.join(added)}" if added else ""
        for i, m in enumerate(all_maps, 1):
            done(later(violin, main, m, algs, od / f"violin_{safe(name)}_{safe(m)}.png", exclude=ex),
                 f"{m}: cost of every run of the {name} suite; black line mean, red dashed median"
                 + (f"; left out: {', '.join(ex)}" if ex else "") + "." + rl_note)
            if top:
                done(later(convergence, main, m, top, od / f"convergence_{safe(name)}_{safe(m)}.png"),
                     f"{m}: median best-so-far cost against evaluations (log-log), top {len(top) - len(added)} "
                     f"of the {name} suite by Friedman rank among those with traces{also}." + rl_note)
            done(later(paths, main, m, algs, od / f"paths_{safe(name)}_{safe(m)}.png"),
                 f"{m}: the median-cost path of each algorithm of the {name} suite (cost in the legend)."
                 + rl_note)
            if i % 10 == 0 or i == len(all_maps):
                plan.log(f"figures: suite {name}: {i}/{len(all_maps)} maps")
        cp = sd / f"{name}_wilcoxon_categories.csv"
        info = manifest.get("suites", {}).get(name, {})
        if cp.exists():
            ps = later(wilcoxon_bars, pd.read_csv(cp), info.get("reference") or sdef.get("reference", "reference"),
                       od / f"wilcoxon_{safe(name)}_algorithms.png", od / f"wilcoxon_{safe(name)}_categories.png")
            done(ps, [f"Wilcoxon signs over all maps, {name} suite (+: the reference is better).",
                      f"Wilcoxon signs per map category, {name} suite."])
        pp = sd / f"{name}_posthoc.csv"
        if pp.exists():
            meta = json.loads((sd / f"{name}_posthoc.json").read_text())
            pv = pd.read_csv(pp, index_col=0)
            done(later(cd_diagram, pd.Series(meta["mean_ranks"]), pv, meta["critical_difference"], meta["alpha"],
                       meta["method"], od / f"cd_{safe(name)}.png"),
                 f"Critical-difference diagram, {name} suite ({meta['method']}); linked algorithms are not "
                 f"significantly different.")
        ep = sd / f"{name}_ecdf.csv"
        if ep.exists():
            done(later(ecdf_figure, pd.read_csv(ep), f"Runtime ECDF, {name} suite", od / f"ecdf_{safe(name)}.png"),
                 f"Runtime ECDF of the {name} suite: the share of (map, target, run) triples reached by each "
                 f"budget fraction; targets f_ref (1 + delta), delta log-spaced from 1e-4 to 10 (in the legend: "
                 f"the share at the full budget). Planners without a convergence trace are left out.")
        plan.log(f"figures: suite {name} done")
    if (sd / "page.json").exists():
        pj = json.loads((sd / "page.json").read_text())
        diffs = pd.read_csv(sd / "page_differences.csv", index_col=0)
        done(later(page_figure, pj, diffs, od / "page_trend.png"),
             f"Page test: {pj['a']} - {pj['b']} of median best-so-far at {pj['n_cut_points']} cut points on "
             f"{pj['n_maps']} maps; {pj['direction']}.")
        plan.log("figures: page trend")
    if (sd / "sensitivity.csv").exists():
        sj = json.loads((sd / "sensitivity.json").read_text())
        done(later(sensitivity_figures, pd.read_csv(sd / "sensitivity.csv"), sj.get("params", []),
                   od / "sensitivity_heatmap.png", od / "sensitivity_bars.png"),
             f"Sensitivity of {sj['planner']}: Friedman mean rank of each configuration "
             f"(best {sj['best_variant']}).")
        plan.log("figures: sensitivity")
    if (sd / "warm_start.csv").exists():
        done(later(warm_start_figure, pd.read_csv(sd / "warm_start.csv"), od / "warm_start.png"),
             "Cold against warm start: per-map median cost.")
        plan.log("figures: warm start")
    if "study" in runs.columns:
        done(later(warm_start_convergence, runs, od / "warm_start_convergence.png"),
             "Cold against warm start: median best-so-far cost against evaluations, per map "
             "(the warm runs start from the Q-table / Q-network a cold run saved).",
             logged="figures: warm start convergence")
    rl = manifest.get("studies", {}).get("rl")
    if rl and "study" in runs.columns:
        fm = rl.get("figure_maps") or map_order(runs.loc[runs["study"] == "rl", "map"])[:8]
        done(later(rl_convergence, runs, fm, od / "rl_convergence.png"),
             "What the RL part adds: median best-so-far cost against evaluations of MODE, the learning "
             "QSMODE and DQSMODE (rl study, the same seeds) and the warm-started DQSMODE (warm_start study).")
        if (sd / "rl_study.csv").exists():
            done(later(rl_goal_share, pd.read_csv(sd / "rl_study.csv"), od / "rl_goal_share.png"),
                 "Share of the iterations (with a collision-free path in the population) whose greedy rollout "
                 "reached the goal, per configuration of the rl study.")
        plan.log("figures: rl study")
    if (sd / "bayes.csv").exists():
        bt = pd.read_csv(sd / "bayes.csv")
        for g, gt in bt.groupby("group", sort=False):
            done(later(bayes_figure, gt, f"Bayesian signed-rank test: {g}", od / f"bayes_{safe(g)}.png"),
                 f"Bayesian signed-rank test ({g}) on per-map normalised median costs: posterior "
                 f"probability that A is better, that the two are practically equivalent (within the rope), "
                 f"that B is better.")
        plan.log("figures: bayesian tests")
    if (sd / "rl_study_ecdf.csv").exists():
        done(later(ecdf_figure, pd.read_csv(sd / "rl_study_ecdf.csv"), "Runtime ECDF, rl study configurations",
                   od / "ecdf_rl_study.png"),
             "Runtime ECDF of the rl study's configurations (common seeds; the ablations on their own maps).")
    captions = plan.draw(jobs)
    (od / "figures.json").write_text(json.dumps(captions, indent=2) + "\n")
    log(f"figures: {len(captions)} files in {od}")
    return captions
