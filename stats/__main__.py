"""Command line of the statistics (docs/statistics.md).

    python -m stats all RUNS.parquet [--suites SUITES.json] --out STATS_DIR
    python -m stats check-ranking PRODUCED.csv EXPECTED.csv [--tolerance T] [--columns C,...]
    python -m stats synthetic OUT.parquet [--maps M1,M2] [--runs N] [--seed S]
    python -m stats export-ioh RESULTS_DIR OUT_DIR          # the runs in IOHprofiler's format (stats/ioh.py)
    python -m stats anytime-reference RUNS.parquet [--out stats/data/anytime_reference.csv] [--planners A,B]
"""
from __future__ import annotations

import argparse
import sys


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m stats", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("all", help="every statistic into STATS_DIR (CSV/JSON)")
    a.add_argument("runs", help="tidy results table (runs.parquet)")
    a.add_argument("--suites", default=None, help="SUITES.json (default: the paper's two suites)")
    a.add_argument("--out", required=True, help="output folder")
    c = sub.add_parser("check-ranking", help="compare a produced ranking CSV with an expected one")
    c.add_argument("produced")
    c.add_argument("expected")
    c.add_argument("--tolerance", type=float, default=0.0,
                   help="largest allowed |rank shift| per algorithm and column (default 0)")
    c.add_argument("--columns", default=None, help="comma-separated rank columns (default: friedman_rank,sne_sr_rank)")
    c.add_argument("--allow-missing", action="store_true", help="an expected algorithm may be absent")
    s = sub.add_parser("synthetic", help="write a synthetic tidy table (for tests)")
    s.add_argument("out")
    s.add_argument("--maps", default=None)
    s.add_argument("--runs", type=int, default=5)
    s.add_argument("--seed", type=int, default=0)
    e = sub.add_parser("export-ioh", help="the runs in IOHprofiler's format (IOHanalyzer, iohinspector)")
    e.add_argument("results", help="an experiment's results folder (with runs.parquet) or a tidy table")
    e.add_argument("out")
    r = sub.add_parser("anytime-reference", help="store the per-map reference values of the anytime targets")
    r.add_argument("runs", help="the reference experiment's tidy table (full budget)")
    r.add_argument("--out", default=None, help="default stats/data/anytime_reference.csv")
    r.add_argument("--planners", default=None, help="comma-separated reference set (default: every planner)")
    args = ap.parse_args(argv)

    if args.cmd == "all":
        from .pipeline import run_all
        from .suites import load_suites
        from .tidy import read_runs
        runs = read_runs(args.runs)
        print(f"read {len(runs)} runs from {args.runs}", flush=True)
        run_all(runs, load_suites(args.suites), args.out, log=lambda m: print(m, flush=True))
        return 0
    if args.cmd == "check-ranking":
        from .ranking import check_ranking
        cols = args.columns.split(",") if args.columns else None
        try:
            res = check_ranking(args.produced, args.expected, tolerance=args.tolerance, columns=cols,
                                allow_missing=args.allow_missing)
        except (ValueError, FileNotFoundError) as e:
            print(f"check-ranking: error: {e}", file=sys.stderr)
            return 2
        print(res.report())
        return 0 if res.ok else 1
    if args.cmd == "export-ioh":
        from .ioh import main as ioh_main
        return ioh_main(args)
    if args.cmd == "anytime-reference":
        from .anytime import REFERENCE_FILE, reference_values, write_reference
        from .tidy import read_runs
        runs = read_runs(args.runs)
        planners = args.planners.split(",") if args.planners else None
        ref = reference_values(runs, planners)
        exp = ", ".join(sorted(set(runs["experiment"]))) or "?"
        n = runs[runs["study"] == "main"].groupby(["planner", "map"])["run"].nunique().median()
        out = args.out or REFERENCE_FILE
        write_reference(ref, out, f"Anytime reference values: per map the best final cost of the main-study runs of "
                                  f"{'the planners ' + args.planners if planners else 'every planner'} in {args.runs}\n"
                                  f"(experiment {exp}, {n:g} runs per planner and map). Made with: "
                                  f"python -m stats anytime-reference {args.runs}"
                                  + (f" --planners {args.planners}" if planners else ""))
        print(f"{out}: reference values of {len(ref)} maps")
        return 0
    if args.cmd == "synthetic":
        from .synthetic import write_synthetic
        maps = args.maps.split(",") if args.maps else None
        df = write_synthetic(args.out, maps=maps, n_runs=args.runs, seed=args.seed)
        print(f"wrote {len(df)} synthetic runs to {args.out}")
        return 0
    return 2


if __name__ == "__main__":
    sys.exit(main())
