"""Rank differences from the paper, one setting at a time (docs/fidelity.md): ``python -m report
fidelity``. The experiments' fidelity study (config ``studies.fidelity``) runs the registered
readings in the pipeline; these commands measure any setting, or any set of stored runs, by hand.

``run`` runs one planner with one set of settings on the maps and seeds of a
finished experiment (default: config/full.yaml, all 50 maps, 3 runs, the full
budget; the seeds are the experiment's, ``derive_seed(base_seed, planner,
map, run)``), and stores its runs as ``results/fidelity/<label>.parquet``.
``rank`` puts each stored variant in place of its planner among the
experiment's other algorithms and recomputes the metaheuristics suite
(Friedman on per-map medians, SNE-SR) against the paper's Table 2: the
planner's rank, the paper's and Kendall's tau, for each variant and for the
experiment as run.

    python -m report fidelity run CMAES restart=false --label CMAES-no-restart
    python -m report fidelity rank [--out docs/fidelity_variants.csv]
    python -m report fidelity rank --variants CMAES-no-restart,HHO-no-decay
    python -m report fidelity rank --base-records results/full/runs/main --common-maps

``--combine A,B`` (with ``rank``) puts several variants in at once (the
paper-like settings of every algorithm together). ``bootstrap`` redraws
each map's runs with replacement and reports how far the ranks move.

    python -m report fidelity bootstrap -n 500
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from rp2b.aggregate import finished_records, records_to_frame
from rp2b.batch import parse_runs, run_job
from rp2b.maps import get_map, map_ids
from stats.fidelity import resampled_ranks

#: Where ``run`` stores a variant's runs (relative to the working directory, the repository's root).
ROOT = Path(".")
STORE = ROOT / "results/fidelity"


def _value(text: str):
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def _config(path: str) -> dict:
    p = Path(path)
    if not p.exists():
        raise SystemExit(f"error: {p}: no such experiment config")
    return yaml.safe_load(p.read_text())


def cmd_run(args) -> int:
    cfg = _config(args.config)
    settings = {}
    for item in args.settings:
        if "=" not in item:
            raise SystemExit(f"error: setting {item!r}: expected key=value")
        k, v = item.split("=", 1)
        settings[k.strip()] = _value(v.strip())
    maps = map_ids() if cfg.get("maps", "all") == "all" else list(cfg["maps"])
    runs = parse_runs(args.runs) if args.runs else list(range(int(cfg["runs"])))
    label = args.label or args.planner + "".join(f"-{k}={v}" for k, v in settings.items())
    STORE.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"fidelity-{label}-") as d:
        print(f"run records in {d} (`collect {label} {d}` stores them if the run is interrupted)", flush=True)
        recs = run_job(args.planner, [get_map(m) for m in maps], runs, base_seed=int(cfg.get("base_seed", 0)),
                       budget_scale=float(cfg["budget_scale"]), settings=settings,
                       cost_options=dict(cfg.get("cost") or {}), experiment=str(cfg["experiment"]),
                       study="main", variant=label, run_dir=d, out=Path(d) / "job.json",
                       log=open(Path(d) / "log.txt", "w"))
    df = records_to_frame(recs)
    out = STORE / f"{label}.parquet"
    df.to_parquet(out, index=False)
    failed = int((df["status"] != "ok").sum())
    print(f"{out}: {len(df)} runs ({failed} failed), {df['wall_time'].sum():.0f} s of runs, "
          f"settings {json.dumps(settings, sort_keys=True)}")
    return 0


def records_frame(d: Path) -> pd.DataFrame:
    """The tidy rows of every finished run record under ``d`` (``**/run*.json``)."""
    df = finished_records(d)
    if df.empty:
        raise SystemExit(f"error: {d}: no run records")
    return df


def cmd_collect(args) -> int:
    df = records_frame(Path(args.records))
    df["variant"] = args.label
    STORE.mkdir(parents=True, exist_ok=True)
    out = STORE / f"{args.label}.parquet"
    df.to_parquet(out, index=False)
    print(f"{out}: {len(df)} finished runs of {df['planner'].iloc[0]} on {df['map'].nunique()} maps")
    return 0


def cmd_compare(args) -> int:
    """Per variant: its per-map median cost against its planner's as run, on the maps
    where both have all their runs (better / equal within the tie tolerance / worse)."""
    from stats.suites import options as suite_options
    cfg = _config(args.config)
    tol = float(suite_options(cfg.get("suites") or {})["tie_tolerance"])
    n_runs = int(cfg["runs"])
    base = records_frame(Path(args.base_records)) if args.base_records else \
        pd.read_parquet(ROOT / f"results/{cfg['experiment']}/runs.parquet")
    rows = []
    for p in sorted(STORE.glob("*.parquet")):
        v = pd.read_parquet(p)
        planner = v["planner"].iloc[0]
        b = base[(base["planner"] == planner) & (base["study"] == "main")]
        med = {}
        for name, d in (("standard", b), ("variant", v)):
            g = d.groupby("map")
            ok = g["run"].nunique() >= n_runs
            med[name] = g["cost"].median()[ok]
        both = med["standard"].index.intersection(med["variant"].index)
        dlt = med["variant"][both] - med["standard"][both]
        rel = dlt / med["standard"][both]
        rows.append({"variant": p.stem, "planner": planner, "maps": len(both),
                     "variant better": int((dlt < -tol).sum()), "equal": int((dlt.abs() <= tol).sum()),
                     "variant worse": int((dlt > tol).sum()),
                     "median relative change %": round(100 * float(rel.median()), 3) if len(both) else None,
                     "mean relative change %": round(100 * float(rel.mean()), 2) if len(both) else None})
    out = pd.DataFrame(rows)
    print(out.to_string(index=False))
    if args.out:
        out.to_csv(args.out, index=False)
    return 0


def _suite(cfg: dict) -> dict:
    s = (cfg.get("suites") or {}).get("metaheuristics")
    if not s:
        raise SystemExit("error: the experiment config has no suites.metaheuristics")
    return s


def ranks_with(base: pd.DataFrame, variants: list[pd.DataFrame], suite: dict, options: dict) -> pd.DataFrame:
    """The suite's ranking with each variant's runs in place of its planner's."""
    from stats.pipeline import suite_statistics
    runs = base
    for v in variants:
        planner = v["planner"].iloc[0]
        runs = pd.concat([runs[runs["planner"] != planner], v.assign(variant="")], ignore_index=True)
    st = suite_statistics(runs, suite["algorithms"], reference=suite.get("reference"), **options)
    return st["ranking"]


def agreement(ranking: pd.DataFrame, table: str) -> dict:
    from report.paper import paper_table, ranking_agreement
    ag = ranking_agreement(ranking, paper_table(table), columns=("friedman_rank", "sne_sr_rank"))
    return {c: ag[c]["tau"] for c in ("friedman_rank", "sne_sr_rank")} | {"table": ag["table"]}


def cmd_rank(args) -> int:
    from stats.suites import options as suite_options
    cfg = _config(args.config)
    suite = _suite(cfg)
    options = suite_options(cfg.get("suites") or {})
    if args.tie_tolerance is not None:
        options["tie_tolerance"] = args.tie_tolerance
    if args.tie_decimals is not None:
        options["tie_decimals"] = args.tie_decimals
    if args.base_records:
        base = records_frame(Path(args.base_records))
    else:
        base_path = Path(args.base or ROOT / f"results/{cfg['experiment']}/runs.parquet")
        if not base_path.exists():
            raise SystemExit(f"error: {base_path}: run the experiment first (bash scripts/reproduce.sh "
                             f"{cfg['experiment']}), or rank on its finished runs with --base-records")
        base = pd.read_parquet(base_path)
    base = base[base["study"] == "main"]
    if args.variants == "-":
        names = []
    elif args.variants:
        names = [v for v in args.variants.split(",") if v]
    else:
        names = sorted(p.stem for p in STORE.glob("*.parquet"))
    stored = {}
    for n in names:
        p = STORE / f"{n}.parquet"
        if not p.exists():
            raise SystemExit(f"error: {p}: no such variant (run `python -m report fidelity run` first)")
        stored[n] = pd.read_parquet(p)
    groups = [("as run", [])] + [(n, [n]) for n in names]
    if args.combine:
        for combo in args.combine:
            parts = [c for c in combo.split(",") if c]
            for c in parts:
                if c not in stored:
                    stored[c] = pd.read_parquet(STORE / f"{c}.parquet")
            groups.append(("+".join(parts), parts))
    table = suite.get("paper_table", "table2")
    if args.common_maps:
        n_runs = int(cfg["runs"])
        frames = [base[base["planner"].isin(suite["algorithms"])]] + list(stored.values())
        keep = set(base["map"])
        for f in frames:
            for _, g in f.groupby("planner"):
                done = g.groupby("map")["run"].nunique()
                keep &= set(done[done >= n_runs].index)
            missing = set(suite["algorithms"]) - set(f["planner"]) if f is frames[0] else set()
            if missing:
                raise SystemExit(f"error: no runs at all of {sorted(missing)}")
        if not keep:
            raise SystemExit("error: no map has all runs of every algorithm and variant")
        base = base[base["map"].isin(keep)]
        stored = {k: v[v["map"].isin(keep)] for k, v in stored.items()}
        print(f"common maps ({len(keep)}): {', '.join(sorted(keep, key=lambda m: int(m[1:])))}")
    rows = []
    for label, parts in groups:
        r = ranks_with(base, [stored[p] for p in parts], suite, options)
        ag = agreement(r, table)
        m = ag["table"].set_index("algorithm_ours")
        planners = [stored[p]["planner"].iloc[0] for p in parts] or [""]
        for pl in planners:
            row = {"variant": label, "planner": pl}
            if pl:
                row.update({"friedman_rank": int(m.at[pl, "friedman_rank_ours"]),
                            "paper_friedman_rank": int(m.at[pl, "friedman_rank_paper"]),
                            "sne_sr_rank": int(m.at[pl, "sne_sr_rank_ours"]),
                            "paper_sne_sr_rank": int(m.at[pl, "sne_sr_rank_paper"]),
                            "settings": stored[parts[planners.index(pl)]]["settings"].iloc[0]})
            row.update({"tau_friedman": round(ag["friedman_rank"], 3), "tau_sne_sr": round(ag["sne_sr_rank"], 3)})
            rows.append(row)
        if args.show_ranks and label == "as run":
            print(m[["friedman_rank_ours", "friedman_rank_paper", "sne_sr_rank_ours",
                     "sne_sr_rank_paper"]].sort_values("friedman_rank_paper").to_string())
    out = pd.DataFrame(rows)
    print(out.drop(columns=["settings"], errors="ignore").to_string(index=False))
    if args.out:
        out.to_csv(args.out, index=False)
        print(f"wrote {args.out}")
    return 0


def cmd_bootstrap(args) -> int:
    """How far the ranks move when each map's runs are drawn again (with replacement): per
    algorithm, the rank as run, the 5-95 % range of the resampled ranks and the share of
    resamples within 2 places of the paper's rank, for the Friedman and the SNE-SR ranking."""
    from report.paper import paper_table
    from stats.suites import name_key
    from stats.suites import options as suite_options
    cfg = _config(args.config)
    suite = _suite(cfg)
    options = suite_options(cfg.get("suites") or {})
    base = pd.read_parquet(Path(args.base or ROOT / f"results/{cfg['experiment']}/runs.parquet"))
    base = base[base["study"] == "main"]
    r = resampled_ranks(base, suite["algorithms"], options, args.n, args.seed)
    paper = paper_table(suite.get("paper_table", "table2")).assign(_k=lambda t: t["algorithm"].map(name_key))
    as_run = ranks_with(base, [], suite, options).set_index("algorithm")
    rows = []
    for a, g in r.groupby("algorithm", sort=False):
        pr = paper.set_index("_k").loc[name_key(a)]
        row = {"algorithm": a}
        for c in ("friedman_rank", "sne_sr_rank"):
            x = g[c].to_numpy(float)
            row[f"{c} as run"] = int(as_run.at[a, c])
            row[f"{c} 5-95 %"] = f"{int(np.percentile(x, 5))}-{int(np.percentile(x, 95))}"
            row[f"{c} paper"] = int(pr[c])
            row[f"{c} within 2 of paper %"] = round(100 * float(np.mean(np.abs(x - pr[c]) <= 2)), 1)
        rows.append(row)
    out = pd.DataFrame(rows).sort_values("friedman_rank paper")
    print(f"{args.n} resamples of the runs of each (algorithm, map), seed {args.seed}")
    print(out.to_string(index=False))
    if args.out:
        out.to_csv(args.out, index=False)
        print(f"wrote {args.out}")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m report fidelity", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default="config/full.yaml", help="the experiment (default: config/full.yaml)")
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run one planner variant on the experiment's maps and seeds")
    r.add_argument("planner")
    r.add_argument("settings", nargs="*", help="key=value (JSON values: false, 30, \"waypoints\")")
    r.add_argument("--label", help="name of the stored variant (default: planner and settings)")
    r.add_argument("--runs", help="run indices (default: the experiment's runs)")
    c = sub.add_parser("collect", help="store the finished runs of an interrupted `run` (its --run-dir)")
    c.add_argument("label")
    c.add_argument("records", help="folder of run records (MAP/runI.json)")
    q = sub.add_parser("compare", help="each stored variant's per-map medians against its planner's")
    q.add_argument("--base-records", help="finished run records of the experiment (instead of its tidy table)")
    q.add_argument("--out", help="write the table as CSV")
    k = sub.add_parser("rank", help="ranks and Kendall's tau with each variant in place of its planner")
    k.add_argument("--base", help="the experiment's tidy table (default: results/<experiment>/runs.parquet)")
    k.add_argument("--base-records", help="rank on the finished run records under this folder "
                   "(results/<experiment>/runs/main) instead of the tidy table")
    k.add_argument("--common-maps", action="store_true",
                   help="only the maps on which every algorithm and variant has all its runs")
    k.add_argument("--variants", help="comma-separated stored variants (default: every stored one; - for none)")
    k.add_argument("--combine", action="append", help="comma-separated variants to put in together")
    k.add_argument("--tie-tolerance", type=float, help="override options.tie_tolerance")
    k.add_argument("--tie-decimals", type=int, help="override options.tie_decimals")
    k.add_argument("--show-ranks", action="store_true", help="print the full ranking of the experiment as run")
    k.add_argument("--out", help="write the table as CSV")
    bt = sub.add_parser("bootstrap", help="the ranks' spread when each map's runs are drawn again")
    bt.add_argument("--base", help="the experiment's tidy table (default: results/<experiment>/runs.parquet)")
    bt.add_argument("-n", type=int, default=500, help="resamples (default 500)")
    bt.add_argument("--seed", type=int, default=0)
    bt.add_argument("--out", help="write the table as CSV")
    args = ap.parse_args(argv)
    return {"run": cmd_run, "collect": cmd_collect, "compare": cmd_compare, "rank": cmd_rank,
            "bootstrap": cmd_bootstrap}[args.cmd](args)


if __name__ == "__main__":
    sys.exit(main())
