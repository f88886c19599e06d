"""Rank differences from the paper, one setting at a time (docs/fidelity.md).

``run`` runs one planner with one set of settings on the maps and seeds of a
finished experiment (default: config/full.yaml, all 50 maps, 3 runs, the full
budget; the seeds are the experiment's, ``derive_seed(base_seed, planner,
map, run)``), and stores its runs as ``results/fidelity/<label>.parquet``.
``rank`` puts each stored variant in place of its planner among the
experiment's other algorithms and recomputes the metaheuristics suite
(Friedman on per-map medians, SNE-SR) against the paper's Table 2: the
planner's rank, the paper's and Kendall's tau, for each variant and for the
experiment as run.

    python scripts/fidelity.py run CMAES restart=false --label CMAES-no-restart
    python scripts/fidelity.py rank [--out docs/fidelity_variants.csv]
    python scripts/fidelity.py rank --variants CMAES-no-restart,HHO-no-decay

``--combine A,B`` (with ``rank``) puts several variants in at once (the
paper-like settings of every algorithm together).
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import pandas as pd
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from rp2b.aggregate import records_to_frame  # noqa: E402
from rp2b.batch import parse_runs, run_job  # noqa: E402
from rp2b.maps import get_map, map_ids  # noqa: E402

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
    with tempfile.TemporaryDirectory() as d:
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
    base_path = Path(args.base or ROOT / f"results/{cfg['experiment']}/runs.parquet")
    if not base_path.exists():
        raise SystemExit(f"error: {base_path}: run the experiment first (bash scripts/reproduce.sh "
                         f"{cfg['experiment']})")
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
            raise SystemExit(f"error: {p}: no such variant (run `scripts/fidelity.py run` first)")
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default=str(ROOT / "config/full.yaml"), help="the experiment (default: full)")
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run one planner variant on the experiment's maps and seeds")
    r.add_argument("planner")
    r.add_argument("settings", nargs="*", help="key=value (JSON values: false, 30, \"waypoints\")")
    r.add_argument("--label", help="name of the stored variant (default: planner and settings)")
    r.add_argument("--runs", help="run indices (default: the experiment's runs)")
    k = sub.add_parser("rank", help="ranks and Kendall's tau with each variant in place of its planner")
    k.add_argument("--base", help="the experiment's tidy table (default: results/<experiment>/runs.parquet)")
    k.add_argument("--variants", help="comma-separated stored variants (default: every stored one; - for none)")
    k.add_argument("--combine", action="append", help="comma-separated variants to put in together")
    k.add_argument("--tie-tolerance", type=float, help="override options.tie_tolerance")
    k.add_argument("--tie-decimals", type=int, help="override options.tie_decimals")
    k.add_argument("--show-ranks", action="store_true", help="print the full ranking of the experiment as run")
    k.add_argument("--out", help="write the table as CSV")
    args = ap.parse_args(argv)
    return cmd_run(args) if args.cmd == "run" else cmd_rank(args)


if __name__ == "__main__":
    sys.exit(main())
