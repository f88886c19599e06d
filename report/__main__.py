"""Command line of the report (docs/statistics.md).

    python -m report tables STATS_DIR --out TABLES_DIR
    python -m report figures RUNS.parquet STATS_DIR [--suites SUITES.json] --out FIG_DIR [--maps M1,M2]
                                                               [--highlight P1,P2] [--jobs N]
    python -m report html RUNS.parquet STATS_DIR TABLES_DIR FIG_DIR --out REPORT.html [--link]
    python -m report paper-run RUNS.parquet --out docs/paper_run [--paper-like V.parquet ...]
    python -m report fidelity {run,collect,compare,rank,bootstrap} ...   (docs/fidelity.md)
"""
from __future__ import annotations

import argparse
import sys


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["fidelity"]:          # its own sub-commands (report/fidelity_readings.py)
        from .fidelity_readings import main as fidelity_main
        return fidelity_main(argv[1:])
    ap = argparse.ArgumentParser(prog="python -m report", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("tables", help="CSV, Markdown and LaTeX tables")
    t.add_argument("stats_dir")
    t.add_argument("--out", required=True)
    f = sub.add_parser("figures", help="every figure as PNG")
    f.add_argument("runs")
    f.add_argument("stats_dir")
    f.add_argument("--suites", default=None, help="SUITES.json (default: the one recorded by `stats all`)")
    f.add_argument("--out", required=True)
    f.add_argument("--maps", default=None, help="comma-separated maps for the per-map figures (default: all)")
    f.add_argument("--highlight", default="",
                   help="comma-separated planners drawn in every per-map figure of their suites, whatever their "
                        "rank (the convergence plots otherwise draw the top ones) and violin_exclude (the pipeline "
                        "passes the planners it ranks against a reference archive)")
    f.add_argument("--jobs", type=int, default=1, help="draw the figures in N worker processes (the same files)")
    h = sub.add_parser("html", help="one HTML report")
    h.add_argument("runs")
    h.add_argument("stats_dir")
    h.add_argument("tables_dir")
    h.add_argument("fig_dir")
    h.add_argument("--out", required=True)
    h.add_argument("--link", action="store_true", help="reference the PNGs by relative path instead of embedding")
    sub.add_parser("fidelity", help="rank differences from the paper, one setting at a time (docs/fidelity.md)")
    pr = sub.add_parser("paper-run", help="the paper experiment's tables beside the paper's (docs/paper_run/)")
    from .paper_run import add_arguments as paper_run_arguments
    paper_run_arguments(pr)
    args = ap.parse_args(argv)
    log = lambda m: print(m, flush=True)  # noqa: E731
    if args.cmd == "tables":
        from .tables import build_tables
        build_tables(args.stats_dir, args.out, log=log)
        return 0
    if args.cmd == "paper-run":
        from .paper_run import main as paper_run_main
        return paper_run_main(args)
    from stats.tidy import read_runs
    runs = read_runs(args.runs)
    if args.cmd == "figures":
        from stats.suites import load_suites
        from .figures import build_figures
        cfg = load_suites(args.suites) if args.suites else None
        build_figures(runs, args.stats_dir, args.out, cfg=cfg,
                      maps=args.maps.split(",") if args.maps else None, log=log,
                      highlight=[s for s in args.highlight.split(",") if s], jobs=args.jobs)
        return 0
    if args.cmd == "html":
        from .html import build_html
        build_html(runs, args.stats_dir, args.tables_dir, args.fig_dir, args.out, link=args.link, log=log)
        return 0
    return 2


if __name__ == "__main__":
    sys.exit(main())
