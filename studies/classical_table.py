"""Success rate and best number of waypoints per map of the six classical
planners over 5 seeds, beside the paper's Table 3, and on how many of the 50
maps each planner's success agrees with Table 3.

    python studies/classical_table.py [--runs 5] [--out studies/classical_table.md] [--no-variants]

Agreement on a map: both succeed in at least one run, or both fail in every
run. After the main table come the same counts for the options measured
against it (``VARIANTS``: APF with random walks, RRT/RRT* with OMPL's path
simplification, the DWA's global-costmap settings, the plan-less DWA), with
the mean best number of waypoints, its mean distance to the paper's, and the mean median cost.

Seeds come from ``rp2b.runner.derive_seed(base_seed, planner, map, run)``.
Writes a Markdown table (ours / paper per cell) and a CSV next to it, and
copies the table into docs/classical.md between the markers
``<!-- classical-table:start -->`` and ``<!-- classical-table:end -->``.
``--insert-only`` copies an existing table without running anything.
"""
from __future__ import annotations

import argparse
import csv
import os
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

CLASSICAL = ("A*", "Dijkstra", "RRT", "RRT*", "APF", "DWA")
#: (label, planner, settings) of the options compared with Table 3 beside the defaults
VARIANTS = (
    ("RRT, simplify=false", "RRT", {"simplify": False}),
    ("RRT*, simplify=false", "RRT*", {"simplify": False}),
    ("APF, random_walks=5", "APF", {"random_walks": 5}),
    ("APF, random_walks=20", "APF", {"random_walks": 20}),
    ("DWA, plan_resolution=0.15, cell_test=centre, plan_to_inflated_goal=true, plan_cost_factor=0", "DWA",
     {"plan_resolution": 0.15, "cell_test": "centre", "plan_to_inflated_goal": True,
      "plan_cost_factor": 0.0}),  # the previous default
    ("DWA, plan_to_inflated_goal=true", "DWA", {"plan_to_inflated_goal": True}),
    ("DWA, plan_cost_factor=0", "DWA", {"plan_cost_factor": 0.0}),
    ("DWA-noplan", "DWA-noplan", {}),
)
ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "report" / "data" / "table3_success_waypoints.csv"  # the paper's Table 3 (report/data/README.md)


START, END = "<!-- classical-table:start -->", "<!-- classical-table:end -->"


def insert_table(doc: Path, table: str) -> bool:
    """Replace the text between the markers of ``doc`` by ``table``."""
    if not doc.exists():
        return False
    text = doc.read_text()
    i, j = text.find(START), text.find(END)
    if i < 0 or j < i:
        return False
    doc.write_text(text[: i + len(START)] + "\n" + table + text[j:])
    return True


def agrees(ours_successes: int, paper_rate: float) -> bool:
    """Both succeed in at least one run, or both fail in every run."""
    return (ours_successes > 0) == (paper_rate > 0)


def summarise(runs_by_map: dict, paper: dict, name: str) -> dict:
    """Agreement count, mean best waypoints, mean |ours - paper| best waypoints, mean median cost."""
    agree, wp, dwp, cost, disagree = 0, [], [], [], []
    for mid, res in runs_by_map.items():
        ok = [r for r in res if r.success]
        p = paper.get(mid, {})
        prate = float(p.get(f"{name}_success_rate", "nan"))
        if agrees(len(ok), prate):
            agree += 1
        else:
            disagree.append(mid)
        if ok:
            best = min(r.n_waypoints for r in ok)
            wp.append(best)
            pw = p.get(f"{name}_best_waypoints")
            if pw not in (None, "") and float(pw) > 0:
                dwp.append(abs(best - float(pw)))
        cost.append(sorted(r.cost for r in res)[len(res) // 2])
    mean = lambda xs: sum(xs) / len(xs) if xs else float("nan")  # noqa: E731
    return {"agree": agree, "disagree": disagree, "mean_wp": mean(wp), "mean_wp_gap": mean(dwp),
            "mean_median_cost": mean(cost)}


def main(argv=None) -> int:
    from rp2b.maps import map_ids
    from rp2b.runner import derive_seed, run

    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--base-seed", type=int, default=2025)
    ap.add_argument("--paper", default=str(PAPER))
    ap.add_argument("--out", default=str(ROOT / "studies" / "classical_table.md"))
    ap.add_argument("--doc", default=str(ROOT / "docs" / "classical.md"))
    ap.add_argument("--insert-only", action="store_true")
    ap.add_argument("--no-variants", action="store_true", help="only the six planners' defaults")
    a = ap.parse_args(argv)
    if a.insert_only:
        print("inserted" if insert_table(Path(a.doc), Path(a.out).read_text()) else "markers not found")
        return 0
    if not Path(a.paper).exists():
        raise SystemExit(f"{a.paper}: the paper's Table 3 (a CSV with map and <planner>_success_rate columns) "
                         "was not found; pass --paper")
    with open(a.paper) as f:
        paper = {row["map"]: row for row in csv.DictReader(f)}
    rows, runs = [], {n: {} for n in CLASSICAL}
    for mid in map_ids():
        row = {"map": mid}
        for name in CLASSICAL:
            res = [run(name, mid, derive_seed(a.base_seed, name, mid, i)) for i in range(a.runs)]
            runs[name][mid] = res
            ok = [r for r in res if r.success]
            row[f"{name}_success_rate"] = 100.0 * len(ok) / len(res)
            row[f"{name}_best_waypoints"] = min(r.n_waypoints for r in ok) if ok else 0
            row[f"{name}_median_cost"] = sorted(r.cost for r in res)[len(res) // 2]
        rows.append(row)
        print(mid, " ".join(f"{n}:{row[f'{n}_success_rate']:.0f}/{row[f'{n}_best_waypoints']}" for n in CLASSICAL),
              flush=True)
    summary = {n: summarise(runs[n], paper, n) for n in CLASSICAL}
    variants = []
    if not a.no_variants:
        for label, name, settings in VARIANTS:
            vr = {mid: [run(name, mid, derive_seed(a.base_seed, name, mid, i), settings=settings)
                        for i in range(a.runs)] for mid in map_ids()}
            base = name if name in CLASSICAL else "DWA"  # the plan-less DWA is compared with the paper's DWA
            variants.append((label, summarise(vr, paper, base)))
            print(label, variants[-1][1], flush=True)
    out = Path(a.out)
    with open(out.with_suffix(".csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    lines = [f"Success rate % over {a.runs} seeds and best number of waypoints (interior polyline vertices "
             "of the best successful run), ours / paper Table 3 (30 runs).", "",
             "| map | " + " | ".join(f"{n} SR" for n in CLASSICAL) + " | " + " | ".join(f"{n} wp" for n in CLASSICAL) + " |",
             "|---|" + "---|" * (2 * len(CLASSICAL))]
    for row in rows:
        p = paper.get(row["map"], {})
        sr = [f"{row[f'{n}_success_rate']:.0f} / {float(p.get(f'{n}_success_rate', 'nan')):.0f}" for n in CLASSICAL]
        wp = [f"{row[f'{n}_best_waypoints']} / {p.get(f'{n}_best_waypoints', '-')}" for n in CLASSICAL]
        lines.append(f"| {row['map']} | " + " | ".join(sr) + " | " + " | ".join(wp) + " |")
    mean = [sum(r[f"{n}_success_rate"] for r in rows) / len(rows) for n in CLASSICAL]
    pmean = [sum(float(paper[r["map"]][f"{n}_success_rate"]) for r in rows) / len(rows) if paper else float("nan")
             for n in CLASSICAL]
    lines.append("| mean | " + " | ".join(f"{x:.1f} / {y:.1f}" for x, y in zip(mean, pmean)) + " |" + " |" * len(CLASSICAL))
    lines += ["", f"Agreement with Table 3 (maps of 50 where both succeed in at least one run or both fail in "
              f"every run; {a.runs} seeds), mean best waypoints of the maps solved, mean |ours - paper| best "
              "waypoints, mean median cost:", "",
              "| planner | settings | agree | disagree on | mean best wp | mean wp gap to paper | mean median cost |",
              "|---|---|---|---|---|---|---|"]
    num = lambda x, f: "-" if x != x else format(x, f)  # noqa: E731 - nan (nothing to average) as "-"
    for label, q in [(n, summary[n]) for n in CLASSICAL] + variants:
        name, _, opt = label.partition(", ")
        lines.append(f"| {name} | {opt or 'default'} | {q['agree']} | {', '.join(q['disagree']) or '-'} "
                     f"| {num(q['mean_wp'], '.1f')} | {num(q['mean_wp_gap'], '.1f')} "
                     f"| {num(q['mean_median_cost'], '.3f')} |")
    for name in CLASSICAL:
        print(f"{name}: agrees with Table 3 on {summary[name]['agree']} of {len(rows)} maps")
    out.write_text("\n".join(lines) + "\n")
    insert_table(Path(a.doc), out.read_text())
    print("wrote", out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
