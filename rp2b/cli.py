"""Command line of the benchmark core: ``python -m rp2b COMMAND ...``.

Commands:
  maps                    id, category, nobst, nd, MaxFEs of every map
  show MAP --out F.png    picture of a map [--path PATH.json]
  gallery --out F.png     all 50 maps in one figure
  evaluate FILE|-         cost, length, violation of paths (JSON or JSON Lines in, JSON Lines out;
                          .npz/.npy in, a CSV table out) [--format F] [--map M] [--clip]
  planners                every registered planner (name, family, kind, reference)
  run PLANNER MAP --seed N [--budget-scale F] [--set k=v ...] [--out R.json] [--plot P.png]
                          (exit 0: ok; 1: the planner failed, record written; 2: bad input)
  run-job ...             one pipeline job: a planner on maps over several runs
  aggregate OUT JOB...    job outputs -> the tidy results table (Parquet)
  bench [--suite S]       speed benchmarks: cost (default), evaluate, rl, metaheuristics, classical, per_evaluation,
                          compiled_share
  estimate CONFIG         an experiment's jobs, runs and expected time [--cores N] [--host-speed] (rp2b/estimate.py)
                          [--measure-times OUT]: time its planners here first
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .maps import MapError, builtin_maps, get_map, load_maps

EXIT_USAGE = 2


def _fail(msg: str) -> int:
    print(f"error: {msg}", file=sys.stderr)
    return EXIT_USAGE


def _maps_pool(maps_file: str | None):
    return load_maps(maps_file) if maps_file else None


# ----------------------------------------------------------------------------- commands

def cmd_maps(args) -> int:
    pool = _maps_pool(args.maps) or builtin_maps()
    print(f"{'id':<6}{'category':<20}{'nobst':>6}{'nd':>5}{'MaxFEs':>9}")
    for m in pool.values():
        print(f"{m.id:<6}{m.category:<20}{m.nobst:>6}{m.nd:>5}{m.max_fes:>9}")
    return 0


def _read_path_file(path: str):
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise MapError(f"{path}: cannot read a path ({e})") from e
    if isinstance(data, dict):
        for key in ("path", "waypoints", "points"):
            if key in data:
                return data[key], key == "waypoints"
        raise MapError(f"{path}: expected a list of [x, y] points or an object with 'path' or 'waypoints'")
    return data, False


def cmd_show(args) -> int:
    from .plotting import show_map
    m = get_map(args.map, _maps_pool(args.maps))
    path = waypoints = None
    if args.path:
        pts, is_waypoints = _read_path_file(args.path)
        if is_waypoints:
            from .cost import CostModel
            waypoints = pts
            path = CostModel(m).path(pts)
        else:
            path = pts
    out = show_map(m, args.out, path=path, waypoints=waypoints)
    print(out)
    return 0


def cmd_gallery(args) -> int:
    from .plotting import gallery
    pool = _maps_pool(args.maps) or builtin_maps()
    print(gallery(pool.values(), args.out))
    return 0


def cmd_evaluate(args) -> int:
    from .evaluate import EvaluateInputError, evaluate_bytes, evaluate_file
    from .numba_start import skip_blas_probe
    source = "<stdin>" if args.file == "-" else args.file
    try:
        f = None if args.file == "-" else open(args.file, "rb")
        raw = sys.stdin.buffer.read() if f is None else None
    except OSError as e:
        return _fail(f"{source}: cannot read the file ({e.strerror})")
    try:
        opts = dict(fmt=args.format, pool=_maps_pool(args.maps), map_id=args.map,
                    violation_mode=args.violation_mode, clip=args.clip)
        with skip_blas_probe():  # 0.13-0.2 s of the start-up (rp2b/numba_start.py)
            out = evaluate_bytes(raw, source, **opts) if f is None else evaluate_file(f, source, **opts)
    except OSError as e:  # reading f
        return _fail(f"{source}: cannot read the file ({e.strerror})")
    except EvaluateInputError as e:
        return _fail(str(e))
    finally:
        if f is not None:
            f.close()
    sys.stdout.flush()
    sys.stdout.buffer.write(out)
    return 0


def cmd_planners(args) -> int:
    from .registry import IMPORT_ERRORS, REGISTRY, aliases, aliases_of, load_all
    load_all()
    rows = [{**c.describe(), "aliases": aliases(c.name) + aliases_of(c.name)} for c in REGISTRY.values()]
    for mod, err in IMPORT_ERRORS.items():
        print(f"warning: {mod} failed to import: {err}", file=sys.stderr)
    if args.json:
        print(json.dumps(rows, indent=1))
        return 0

    def what(r: dict) -> str:
        if r["variant_of"]:
            changed = " ".join(f"{k}={json.dumps(v)}" for k, v in r["variant_settings"].items())
            return f"{r['variant_of']} with {changed}" if changed else r["variant_of"]
        return r["reference"]
    table = [(r["name"], ", ".join(r["aliases"]), r["family"], r["kind"], ",".join(r["studies"]) or "by name",
              what(r)) for r in rows]
    head = ("name", "aliases", "family", "kind", "studies", "reference, or the variant's planner and settings")
    # columns as wide as their entries, the name column at most 24 (a longer name shifts its row)
    widths = [min(max(len(t[i]) for t in table + [head]), 24 if i == 0 else 99) + 2 for i in range(5)]
    for t in [head] + table:
        print("".join(f"{x:<{w}}" if len(x) < w else f"{x}  " for x, w in zip(t[:5], widths)) + t[5])
    starred = " and ".join(r["name"] for r in rows if "*" in r["name"])
    print("(names are accepted in any case" + (f"; {starred} need quotes in a shell, their aliases do not)"
                                                if starred else ")"))
    print("(studies: where a planner runs without being named; main: the main study of 'planners: all' and "
          "its family's suite; by name: only when named)")
    return 0


def _parse_sets(items) -> dict:
    out = {}
    for item in items or []:
        if "=" not in item:
            raise ValueError(f"--set expects key=value, got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def cmd_run(args) -> int:
    from .planner import SettingsError
    from .registry import UnknownPlanner
    from .result import write_json_atomic
    from .runner import run
    try:
        settings = _parse_sets(args.set)
        m = get_map(args.map, _maps_pool(args.maps))
        rec = run(args.planner, m, args.seed, budget_scale=args.budget_scale, settings=settings,
                  spline_points=args.spline_points, beta=args.beta, violation_mode=args.violation_mode,
                  charge_reward_queries=args.charge_reward_queries)
    except (UnknownPlanner, SettingsError, ValueError) as e:
        return _fail(str(e))
    d = rec.to_dict()
    if args.out:
        write_json_atomic(args.out, d)
    if args.plot:
        from .plotting import show_map
        title = f"{rec.planner} on {rec.map}: cost {rec.cost:.4f}" if rec.cost is not None else None
        show_map(m, args.plot, path=rec.path, title=title, waypoints=rec.best_x)
    summary = {k: d[k] for k in ("planner", "map", "seed", "status", "cost", "length", "violation",
                                 "collision_free", "success", "fes_used", "budget", "reward_queries",
                                 "iterations", "wall_time")}
    if rec.error:
        summary["error"] = rec.error
    print(json.dumps(summary))
    return 0 if rec.status == "ok" else 1


def cmd_run_job(args) -> int:
    from .batch import main as batch_main
    return batch_main(args)


def cmd_aggregate(args) -> int:
    from .aggregate import JobOutputError, aggregate_files
    from .archive import ArchiveError
    try:
        df = aggregate_files(args.jobs, args.out, plan=args.plan)
    except (JobOutputError, ArchiveError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    failed = int((df["status"] != "ok").sum()) if len(df) else 0
    print(f"{args.out}: {len(df)} runs ({failed} failed)")
    return 0


def cmd_archive(args) -> int:
    from .archive import main as archive_main
    return archive_main(args)


def cmd_estimate(args) -> int:
    from .estimate import main as estimate_main
    return estimate_main(args)


#: The speed benchmarks: the ``benchmarks`` package, one module per suite (loaded by name, as the
#: registry loads the planner packages).
BENCH_SUITES = {s: f"benchmarks.{s}"
                for s in ("cost", "evaluate", "rl", "metaheuristics", "classical", "per_evaluation", "compiled_share",
                          "lockstep")}


def cmd_bench(args, rest) -> int:
    import importlib
    try:
        mod = importlib.import_module(BENCH_SUITES[args.suite])
    except ModuleNotFoundError as e:
        return _fail(f"benchmark suite {args.suite!r} is not available ({e})")
    return int(mod.main(rest) or 0)


# ----------------------------------------------------------------------------- parser

def _budget_scale(text: str) -> float:
    """argparse type of --budget-scale: a finite number > 0."""
    import math
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return v


def _archive_arguments(p) -> None:
    """``python -m rp2b archive``'s commands (rp2b/archive.py; defined here, so that building the
    parser imports nothing heavy)."""
    sub = p.add_subparsers(dest="archive_command", required=True)
    m = sub.add_parser("make", help="archive a finished experiment's runs")
    m.add_argument("runs", help="the experiment's runs.parquet (results/NAME/runs.parquet)")
    m.add_argument("config", help="the experiment's config (config/NAME.yaml)")
    m.add_argument("--out", required=True, help="the archive folder (archive/NAME)")
    m.add_argument("--no-check", dest="check", action="store_false",
                   help="do not re-run one archived run of every configuration afterwards to compare it")
    c = sub.add_parser("check", help="re-run a few archived runs and compare them bit for bit (staleness)")
    c.add_argument("archive")
    c.add_argument("--sample", type=int, default=6)
    c.add_argument("--seed", type=int, default=None, help="the draw's seed (default: a fresh one, printed)")
    s = sub.add_parser("show", help="what an archive holds")
    s.add_argument("archive")
    d = sub.add_parser("compare", help="an experiment's runs against an archive's, run by run (a second "
                                       "run of the experiment: which runs' outcomes differ)")
    d.add_argument("runs", help="the experiment's runs.parquet")
    d.add_argument("archive")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m rp2b", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)

    def maps_opt(sp):
        sp.add_argument("--maps", metavar="FILE", help="user maps (JSON or YAML, same schema as the built-in ones)")

    sp = sub.add_parser("maps", help="list the maps")
    maps_opt(sp)
    sp = sub.add_parser("show", help="draw one map")
    sp.add_argument("map")
    sp.add_argument("--out", required=True)
    sp.add_argument("--path", help="JSON: a list of [x, y] points, or {'waypoints': [...]} or a run record")
    maps_opt(sp)
    sp = sub.add_parser("gallery", help="draw all maps in one figure")
    sp.add_argument("--out", required=True)
    maps_opt(sp)
    sp = sub.add_parser("evaluate", help="score paths (JSON, JSON Lines, .npz or .npy; docs/evaluate.md)")
    sp.add_argument("file", help="input file, or - for standard input")
    sp.add_argument("--format", choices=("json", "jsonl", "npz", "npy"),
                    help="input format (default: from the file name, else from the content)")
    sp.add_argument("--map", help="map id of .npz/.npy input (a .npy file holds only the waypoints)")
    sp.add_argument("--clip", action="store_true",
                    help="clip every coordinate to the map bounds before scoring (default: score as given)")
    sp.add_argument("--violation-mode", choices=("sum", "mean"), default="sum")
    maps_opt(sp)
    sp = sub.add_parser("planners", help="list the registered planners")
    sp.add_argument("--json", action="store_true")
    sp = sub.add_parser("run", help="run one planner once")
    sp.add_argument("planner", help="a registered name in any case, or an alias (astar, rrt_star; see planners)")
    sp.add_argument("map")
    sp.add_argument("--seed", type=int, required=True)
    sp.add_argument("--budget-scale", type=_budget_scale, default=1.0,
                    help="fraction of the map's MaxFEs, a finite number > 0 (default 1)")
    sp.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a planner setting")
    sp.add_argument("--out", help="write the result record (JSON)")
    sp.add_argument("--plot", help="draw the path (PNG)")
    sp.add_argument("--spline-points", type=int, default=100)
    sp.add_argument("--beta", type=float, default=100.0)
    sp.add_argument("--violation-mode", choices=("sum", "mean"), default="sum")
    sp.add_argument("--charge-reward-queries", action="store_true")
    maps_opt(sp)
    sp = sub.add_parser("run-job", help="one pipeline job (a planner on a map, several runs)")
    from .batch import add_arguments
    add_arguments(sp)
    sp = sub.add_parser("aggregate", help="job outputs -> one tidy Parquet table")
    sp.add_argument("out")
    sp.add_argument("jobs", nargs="*")
    sp.add_argument("--plan", help="the experiment's reuse plan (reused.json): jobs taken from a reference archive")
    sp = sub.add_parser("archive", help="make, check or show an archive of an experiment's runs")
    _archive_arguments(sp)
    sp = sub.add_parser("estimate", help="an experiment's jobs, runs and expected time on this machine")
    sp.add_argument("config", nargs="?", help="the experiment (config/NAME.yaml)")
    sp.add_argument("--cores", type=int, default=2, help="cores the jobs run on (default 2)")
    sp.add_argument("--times", help="per-run time table (default rp2b/data/run_times.KIND.csv for this "
                                    "CPU kind where it exists, else rp2b/data/run_times.csv)")
    sp.add_argument("--results", help="the experiment's results folder, for the runs already done "
                                      "(default results/<experiment>)")
    sp.add_argument("--startup", type=float, default=0.9, help="CPU seconds per job process (default 0.9)")
    sp.add_argument("--measure-startup", action="store_true",
                    help="measure the CPU seconds of a job process's start-up here and use them")
    sp.add_argument("--write-times", metavar="OUT", help="write a per-run time table instead")
    sp.add_argument("--from", dest="source", metavar="RUNS.parquet", help="with --write-times: the runs")
    sp.add_argument("--cpu-kind", metavar="KIND", help="with --write-times: the CPU kind the runs were made on "
                    "(default this machine's; e.g. x86-64-v4-amd for runs taken from an archive made there)")
    sp.add_argument("--note", help="with --write-times or --measure-times: the machine or circumstances, "
                                   "for the header")
    sp.add_argument("--measure-times", metavar="OUT",
                    help="time one full-budget run of every planner of CONFIG on each of its maps here, "
                         "and write the per-run time table OUT")
    sp.add_argument("--host-speed", action="store_true",
                    help="time a few of the table's runs first and give the expected time at this machine's "
                         "speed now too")
    sp.add_argument("--parallel", type=int, default=2,
                    help="with --measure-times or --host-speed: runs at a time (default 2)")
    sp.add_argument("--seed", type=int, default=0, help="with --measure-times or --host-speed: the runs' seed "
                                                        "(default 0)")
    sp = sub.add_parser("bench", help="speed benchmarks (extra arguments go to the suite)")
    sp.add_argument("--suite", choices=sorted(BENCH_SUITES), default="cost")
    return p


#: Commands after which ``python -m rp2b`` ends without the interpreter's
#: finalisation (:func:`script`): they leave no file open and run no thread.
SHORT_COMMANDS = ("evaluate",)


def _run(argv) -> tuple[str, int]:
    parser = build_parser()
    args, rest = parser.parse_known_args(argv)
    if args.command != "bench" and rest:
        parser.error(f"unrecognised arguments: {' '.join(rest)}")
    handlers = {"maps": cmd_maps, "show": cmd_show, "gallery": cmd_gallery, "evaluate": cmd_evaluate,
                "planners": cmd_planners, "run": cmd_run, "run-job": cmd_run_job,
                "aggregate": cmd_aggregate, "estimate": cmd_estimate, "archive": cmd_archive}
    try:
        if args.command == "bench":
            return args.command, cmd_bench(args, rest)
        return args.command, handlers[args.command](args)
    except MapError as e:
        return args.command, _fail(str(e))


def main(argv=None) -> int:
    """Run one command; its exit status."""
    return _run(list(sys.argv[1:] if argv is None else argv))[1]


def script() -> None:
    """``python -m rp2b``: :func:`main`, then exit.

    After a command of :data:`SHORT_COMMANDS` has returned, the process ends
    with ``os._exit`` once standard output and error are flushed, instead of
    the interpreter's finalisation: with numba loaded, tearing down its
    thousands of modules and objects and the LLVM JIT costs 0.1-0.15 s of
    CPU, as much as scoring 20,000 paths (docs/evaluate.md). Anything else,
    and a flush that fails (a closed pipe), exits the ordinary way.
    """
    command, status = _run(sys.argv[1:])
    if command in SHORT_COMMANDS:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        except (OSError, ValueError):
            sys.exit(status)
        import os
        os._exit(status)
    sys.exit(status)
