"""Share of process start-up in the CPU time of the paper experiment, and
the paper experiment's time estimated from measured per-run times.

Start-up S is the CPU time of a ``python -m rp2b run-job`` process that does
(almost) no work (one run with a budget of one evaluation): the imports, the
registry, loading the compiled kernels from numba's on-disk cache.

1. A sample of the paper's real jobs (config/paper.yaml: one planner on one
   map, 30 runs at the full budget; the classical planners one job over all
   50 maps) is run with 3 of its 30 runs; its work is extrapolated to 30 runs
   and the job's start-up share is S / (S + work).
2. The whole experiment: W = the paper's total work, estimated from the
   per-run times of a finished experiment's tidy table, by default the
   full-budget experiment (config/full.yaml: the paper's budget, 3 runs), so
   that each (planner, map) counts 30 runs of its measured mean time and
   nothing is scaled in budget. From an experiment at a fraction of the
   budget (``--from quick``) the waypoint planners' times are scaled by
   1 / budget_scale, which also multiplies the per-run costs that do not
   grow with the budget (set-up, the RL part's table, the final path), so
   that estimate is high. The sensitivity (20 configurations x 8 runs) and
   warm-start (2 x 5 runs) studies are DQSMODE runs, estimated from
   DQSMODE's mean per-run time on each map. W is compared with
   (number of jobs) x S.

Per-run times are wall times of runs made one per core; on a machine shared
with other work they are upper bounds of the CPU time.

    python scripts/measure_startup.py [--from full] [--runs results/full/runs.parquet] [--skip-sample]
"""
from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SAMPLE = [("DE", "M3"), ("DE", "M45"), ("BAS", "M22"), ("MODE", "M3"), ("QSMODE", "M22"),
          ("DQSMODE", "M3"), ("CMAES", "M22"), ("A*", "all")]


def child_cpu(cmd: list[str]) -> float:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   env={**os.environ, "OMP_NUM_THREADS": "1"})
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def job_cmd(planner: str, maps: str, runs: str, budget_scale: float, d: str) -> list[str]:
    return [sys.executable, "-m", "rp2b", "run-job", "--planner", planner, "--map", maps, "--runs", runs,
            "--budget-scale", repr(budget_scale), "--run-dir", d, "--out", os.path.join(d, "job.json")]


def main(argv=None) -> int:
    import pandas as pd
    import yaml

    from rp2b.maps import map_ids
    from rp2b.pipeline import resolve
    from rp2b.registry import REGISTRY

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--from", dest="source", default="full",
                   help="experiment whose per-run times are used (config/NAME.yaml; default full)")
    p.add_argument("--runs", help="its tidy table (default results/NAME/runs.parquet)")
    p.add_argument("--quick", help="same as --from quick --runs QUICK (the former estimate)")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--skip-sample", action="store_true", help="only the whole-experiment estimate")
    args = p.parse_args(argv)
    if args.quick:
        args.source, args.runs = "quick", args.quick
    all_maps = ",".join(map_ids())
    S = startup_cpu(args.repeat)
    print(f"start-up CPU per job process: {S:.2f} s (median of {args.repeat})\n")
    if not args.skip_sample:
        with tempfile.TemporaryDirectory() as d:
            print("sampled paper jobs (3 of 30 runs measured, extrapolated):")
            for planner, maps in SAMPLE:
                cpu = child_cpu(job_cmd(planner, all_maps if maps == "all" else maps, "0-2", 1.0,
                                        os.path.join(d, f"{planner}_{maps}")))
                work = 10 * max(cpu - S, 0.0)
                print(f"  {planner:>8} on {maps:>4}: work {work:8.1f} s CPU, start-up {100 * S / (S + work):5.2f} %",
                      flush=True)

    exp = resolve(yaml.safe_load((ROOT / "config/paper.yaml").read_text()))
    n_jobs = len(exp.jobs)
    cfg_path = ROOT / f"config/{args.source}.yaml"
    if not cfg_path.exists():
        print(f"error: {cfg_path}: no such experiment", file=sys.stderr)
        return 2
    q = Path(args.runs) if args.runs else ROOT / f"results/{args.source}/runs.parquet"
    if not q.exists():
        print(f"\n{q} not found: run `bash scripts/reproduce.sh {args.source}` for the whole-experiment estimate")
        return 0
    est = paper_estimate(pd.read_parquet(q), yaml.safe_load(cfg_path.read_text()), REGISTRY)
    W = est["main"] + est["sensitivity"] + est["warm_start"]
    print(f"\nwhole paper experiment, from the per-run times of {q} ({args.source}: "
          f"{est['source_runs']} runs per planner and map, budget scale {est['source_budget_scale']:g}):")
    print(f"  {n_jobs} jobs x {S:.2f} s start-up = {n_jobs * S / 3600:.2f} CPU h; "
          f"estimated work {W / 3600:.1f} CPU h (main {est['main'] / 3600:.1f}, sensitivity "
          f"{est['sensitivity'] / 3600:.1f}, warm start {est['warm_start'] / 3600:.1f}); start-up share "
          f"{100 * n_jobs * S / (n_jobs * S + W):.2f} %")
    print(f"  estimated wall time on 2 cores: {(W + n_jobs * S) / 2 / 3600:.1f} h")
    return 0


def startup_cpu(repeat: int) -> float:
    with tempfile.TemporaryDirectory() as d:
        child_cpu(job_cmd("DE", "M1", "0", 1e-4, os.path.join(d, "warm")))  # compile cache warm
        starts = sorted(child_cpu(job_cmd("DE", "M1", "0", 1e-4, os.path.join(d, f"s{i}")))
                        for i in range(repeat))
    return starts[len(starts) // 2]


def paper_estimate(runs, source_cfg: dict, registry, paper_runs: int = 30, sens_runs: int = 8,
                   sens_configs: int = 20, warm_runs: int = 5) -> dict:
    """Work (CPU s) of the paper experiment's main study, sensitivity and warm-start runs
    from the mean per-run time of each (planner, map) in ``runs`` (an experiment made with
    ``source_cfg``): 30 runs of that mean, times 1 / budget_scale for the waypoint planners
    when the source ran at a fraction of the budget."""
    main_runs = runs[runs.study == "main"]
    budget_factor = 1.0 / float(source_cfg["budget_scale"])
    classical = {n for n, c in registry.items() if c.family == "classical"}
    per = main_runs.groupby(["planner", "map"]).wall_time.mean().reset_index()
    scale = per.planner.map(lambda n: 1.0 if n in classical else budget_factor)
    w_main = float((per.wall_time * scale).sum() * paper_runs)
    dq = per[per.planner == "DQSMODE"]
    one_each = float(dq.wall_time.sum() * budget_factor)   # one full-budget DQSMODE run per map
    return {"main": w_main, "sensitivity": one_each * sens_runs * sens_configs,
            "warm_start": one_each * warm_runs * 2, "source_runs": int(source_cfg["runs"]),
            "source_budget_scale": float(source_cfg["budget_scale"])}

if __name__ == "__main__":
    sys.exit(main())
