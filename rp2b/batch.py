"""One pipeline job: one planner on one or more maps over several runs (pipeline.md).

Each run's record is written atomically to ``RUN_DIR/<map>/run<i>.json`` as soon as
it finishes, and runs whose file already exists are not redone, so a job
that was killed resumes where it stopped. When every run is there the job
writes its output, a JSON list of all records, atomically. A planner that
raises yields a failed record (status "failed" and the error) and the job
goes on. Seeds come from :func:`rp2b.runner.derive_seed` of (base seed,
planner, map, run index), so any single run can be redone alone; variants of
one planner (the P_rl sensitivity study, cold/warm start) share the seeds of
the default (common random numbers); ``--seed-key NAME`` derives them from
NAME instead of the planner, so that different planners share seeds (the
``rl`` study).

Runs another job already made (``--same-as JOB.json``, the pipeline's
:attr:`rp2b.pipeline.Job.same_as`): a run whose record that job's output holds
for the same planner, map, seed, settings, budget and cost options is not
redone; its record is taken, relabelled with this job's study and variant.
Any run the output lacks (or holds as failed) runs as usual. A warm-start
pair's cold run counts as the run without its ``save_model_path`` (saving the
model changes nothing in the run): its record is taken with this job's
settings and their digest, so that it is the record this job's run writes.

Warm start (``--warm-start``): for each run index, a cold run saves its
learned model to ``RUN_DIR/<map>/model_run<i>`` (``save_model_path``), then a warm
run with the next seed loads it (``warm_start_path``); records carry
variant "cold" and "warm".
"""
from __future__ import annotations

import argparse
import json
import sys
import time
import traceback
from pathlib import Path

from .result import RunResult, write_json_atomic

# rp2b.runner (numba kernels, threadpoolctl) is imported where a run needs it,
# so that building the command line (which adds run-job's arguments) stays light

__all__ = ["add_arguments", "main", "run_job", "run_seed", "parse_runs"]


def parse_runs(text: str) -> list[int]:
    """'0-29' -> [0..29]; '0,3,5' -> [0, 3, 5]; '7' -> [7]."""
    out: list[int] = []
    for part in str(text).split(","):
        part = part.strip()
        if not part:
            continue
        if "-" in part:
            a, b = part.split("-", 1)
            out.extend(range(int(a), int(b) + 1))
        else:
            out.append(int(part))
    if not out:
        raise ValueError(f"no runs in {text!r}")
    return out


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--planner", required=True)
    p.add_argument("--map", required=True, help="a map id, or several separated by commas")
    p.add_argument("--runs", required=True, help="run indices, e.g. 0-29 or 0,1,2")
    p.add_argument("--base-seed", type=int, default=0)
    p.add_argument("--budget-scale", type=float, default=1.0)
    p.add_argument("--settings", default="{}", help="planner settings as a JSON object")
    p.add_argument("--cost-options", default="{}", help="JSON: spline_points, beta, violation_mode, "
                                                          "charge_reward_queries")
    p.add_argument("--experiment", default="")
    p.add_argument("--study", default="main")
    p.add_argument("--variant", default="")
    p.add_argument("--warm-start", action="store_true", help="cold run saving its model, then a warm run loading it")
    p.add_argument("--run-dir", required=True, help="folder for the per-run records")
    p.add_argument("--out", required=True, help="the job's output: JSON list of records")
    p.add_argument("--maps", help="user maps file")
    p.add_argument("--seed-key", default="", help="derive seeds from this name instead of the planner's "
                                                   "(common random numbers across planners)")
    p.add_argument("--same-as", default="", metavar="JOB.json",
                   help="another job's output holding these runs (same planner, settings and seeds): "
                        "their records are taken instead of running them again")


def _failed_record(planner: str, map_id: str, seed: int, err: BaseException) -> dict:
    from .runner import software_versions
    rec = RunResult(planner=planner, family="", kind="", map=map_id, category="", seed=seed,
                    status="failed", error=f"{type(err).__name__}: {err}")
    rec.info["traceback"] = traceback.format_exc(limit=8)
    rec.versions = software_versions()
    return rec.to_dict()


def _one(planner, m, seed, budget_scale, settings, cost_options) -> dict:
    from .runner import run
    try:
        return run(planner, m, seed, budget_scale=budget_scale, settings=settings, **cost_options).to_dict()
    except Exception as e:  # even a set-up error is recorded, the job goes on
        return _failed_record(planner, m.id, seed, e)


def run_seed(base_seed: int, planner: str, map_id: str, run_index: int, *, seed_key: str = "",
             warm: bool = False) -> int:
    """The seed of run ``run_index`` of a job: from ``seed_key`` (or the planner's name) and the base
    seed; a warm-start pair's warm run from the planner's name and the next base seed."""
    from .runner import derive_seed
    if warm:
        return derive_seed(base_seed + 1, planner, map_id, run_index)
    return derive_seed(base_seed, seed_key or planner, map_id, run_index)


def run_job(planner: str, maps, runs: list[int], *, base_seed: int = 0, budget_scale: float = 1.0,
            settings: dict | None = None, cost_options: dict | None = None, experiment: str = "",
            study: str = "main", variant: str = "", warm_start: bool = False,
            run_dir: str | Path, out: str | Path, log=sys.stderr, seed_key: str = "",
            same_as: str | Path = "") -> list[dict]:
    from .registry import UnknownPlanner, canonical_name
    try:
        # an alias ("astar", "rrt_star", "de") runs, seeds and records as the registered name
        planner = canonical_name(planner)
    except UnknownPlanner:
        pass  # every run becomes a failed record naming the error, as for any set-up error
    run_dir = Path(run_dir)
    settings = dict(settings or {})
    cost_options = dict(cost_options or {})
    records: list[dict] = []
    tasks = []
    for m in maps:
        d = run_dir / m.id
        d.mkdir(parents=True, exist_ok=True)
        for i in runs:
            seed = run_seed(base_seed, planner, m.id, i, seed_key=seed_key)
            if warm_start:
                model = str(d / f"model_run{i}")
                tasks.append((m, d / f"run{i}_cold.json", i, "cold", seed, {**settings, "save_model_path": model}))
                tasks.append((m, d / f"run{i}_warm.json", i, "warm", run_seed(base_seed, planner, m.id, i, warm=True),
                              {**settings, "warm_start_path": model}))
            else:
                tasks.append((m, d / f"run{i}.json", i, variant, seed, settings))
    total = len(tasks)
    same = _same_runs(same_as, planner, settings, budget_scale, cost_options) if same_as and not warm_start else {}
    t_job = time.perf_counter()
    for k, (m, f, i, var, seed, s) in enumerate(tasks, 1):
        if f.exists():
            try:
                records.append(json.loads(f.read_text()))
                print(f"[{planner} {m.id}] {k}/{total} run {i} {var} already done", file=log, flush=True)
                continue
            except json.JSONDecodeError:
                pass  # a damaged file is redone
        rec = same.get((m.id, seed))
        if rec is not None:
            print(f"[{planner} {m.id}] {k}/{total} run {i}{(' ' + var) if var else ''} seed {seed}: run "
                  f"{rec.get('run')} of {same_as}, taken (not run again)", file=log, flush=True)
            rec = {**rec, "experiment": experiment, "study": study, "variant": var, "run": i}
            write_json_atomic(f, rec)
            records.append(rec)
            continue
        t0 = time.perf_counter()
        rec = _one(planner, m, seed, budget_scale, s, cost_options)
        rec.update({"experiment": experiment, "study": study, "variant": var, "run": i})
        write_json_atomic(f, rec)
        records.append(rec)
        cost = rec.get("cost")
        cs = f"{cost:.4f}" if isinstance(cost, (int, float)) else "n/a"
        print(f"[{planner} {m.id}] {k}/{total} run {i}{(' ' + var) if var else ''} seed {seed}: "
              f"{rec['status']} cost {cs} ({time.perf_counter() - t0:.1f} s)", file=log, flush=True)
    write_json_atomic(out, records)
    print(f"[{planner}] done: {total} runs in {time.perf_counter() - t_job:.1f} s", file=log, flush=True)
    return records


def _same_runs(path: str | Path, planner: str, settings: dict, budget_scale: float,
               cost_options: dict) -> dict:
    """The records of another job's output ``path`` that are runs of this job: (map, seed) -> record,
    for the records of ``planner`` with status ok whose full settings are this job's (the planner's
    defaults with ``settings`` over them), at the same budget scale and cost options."""
    from inspect import signature

    from .aggregate import read_job_output
    from .registry import get_planner
    from .result import settings_digest
    from .runner import run
    effective = get_planner(planner)(**settings).settings
    effective = json.loads(json.dumps(effective))      # as a record holds them (JSON types)
    defaults = signature(run).parameters                # the runner's cost options, this job's over them
    out = {}
    for rec in read_job_output(path):
        held_settings = rec.get("settings")
        # a warm-start pair's cold run saved its model (save_model_path), which changes nothing in it
        if isinstance(held_settings, dict) and held_settings.get("save_model_path") and "save_model_path" in effective:
            held_settings = {**held_settings, "save_model_path": effective["save_model_path"]}
        if rec.get("planner") != planner or rec.get("status") != "ok" or held_settings != effective:
            continue
        if rec.get("budget_scale") != budget_scale:
            continue
        held = rec.get("cost_options") or {}
        if not set(cost_options) <= set(held) or \
                any(held[k] != cost_options.get(k, defaults[k].default) for k in held if k in defaults):
            continue
        # the record as this job's run writes it: its settings, and their digest (as the runner makes it)
        rec = {**rec, "settings": effective,
               "settings_digest": settings_digest({"planner": effective, "cost": held,
                                                   "budget_scale": rec.get("budget_scale")})}
        out[(rec["map"], int(rec["seed"]))] = rec
    return out


def main(args) -> int:
    from .maps import get_map, load_maps
    extra = load_maps(args.maps) if args.maps else None
    maps = [get_map(i.strip(), extra) for i in args.map.split(",") if i.strip()]
    try:
        settings = json.loads(args.settings)
        cost_options = json.loads(args.cost_options)
    except json.JSONDecodeError as e:
        print(f"error: --settings/--cost-options: malformed JSON: {e}", file=sys.stderr)
        return 2
    run_job(args.planner, maps, parse_runs(args.runs), base_seed=args.base_seed, budget_scale=args.budget_scale,
            settings=settings, cost_options=cost_options, experiment=args.experiment, study=args.study,
            variant=args.variant, warm_start=args.warm_start, run_dir=args.run_dir, out=args.out,
            seed_key=args.seed_key, same_as=args.same_as)
    return 0
