"""How long an experiment takes: its jobs, the runs they hold, and the CPU and wall time expected
from per-run times measured on this machine.

The per-run times are a table of (planner, map) -> mean wall seconds of one run at the full budget
(``rp2b/data/run_times.csv``, made with ``python -m rp2b estimate --write-times`` from a finished
experiment's runs; its header says which experiment, commit and machine). An experiment's expected
work is, over its jobs, the sum of (runs still to do) x (that time), scaled by the budget for
the waypoint planners (a run's work grows with its evaluations; the classical planners' does not),
plus a process start-up per job. A configuration of a planner (the rl study's, the sensitivity
study's settings) counts at its planner's time, a fidelity reading at its own where the table has
it; a warm-start pair at twice it. A (planner, map)
the table lacks counts at the median time of the planners it has on that map, and is reported.

A job whose runs are another job's (:attr:`rp2b.pipeline.Job.same_as`: the sensitivity cell at
DQSMODE's defaults, all of whose runs are the main study's; the main study's runs of QSMODE and
DQSMODE that are the warm-start pairs' cold runs) takes their records and counts only the runs
it does not take (and its start-up).

Runs already recorded under the experiment's results (``results/<name>/runs/``) count as done, so
a resumed experiment says what is left.

    python -m rp2b estimate config/paper.yaml [--cores 2] [--times FILE] [--results DIR] [--host-speed]
    python -m rp2b estimate --write-times rp2b/data/run_times.csv --from results/paper/runs.parquet [--cpu-kind KIND]
    python -m rp2b estimate config/paper.yaml --measure-times rp2b/data/run_times.csv [--parallel 2]

``--measure-times`` makes the table on this machine without running the experiment: one run of
every planner the experiment's jobs name on each of its maps, at the full budget, ``--parallel``
processes at a time (two, as the experiment runs on this machine's two cores), nothing else
running (:func:`measure_times`). One run per (planner, map) is 1/30 of the paper experiment's
main study, a few CPU minutes.

The host's speed drifts (on this shared machine by up to 2x within an hour), so a table made in one
hour can be far from the next: ``--host-speed`` times a few of the table's runs first (the three
planners with the most work in the experiment, each on its fastest, median and slowest map:
:func:`sample_for_speed`, :func:`host_speed`; about 15 s) and adds the expected wall time at the
speed they show. Its ratio also takes in any change of the planners' code since the table was made.

The table is timed on one kind of CPU (its header's ``cpu_kind:`` line, :func:`rp2b.fingerprint.cpu_kind`);
on another kind the same runs take a different time (the AVX2 EPYC, ``x86-64-v3``, ran the paper
experiment's runs at 0.57x the speed of the AVX-512 one the table was made on), and the planners'
times change by different factors. So a kind may have its own table, ``rp2b/data/run_times.KIND.csv``
(:func:`times_for`), which the estimate takes on a host of that kind. Where the host's kind is not
the table's, the estimate says so and, from ``rp2b/data/cpu_speeds.csv`` (measured speeds of whole
experiments' runs on each kind against the table's), adds the wall time at that kind's speed, or
says that none is measured.
"""
from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .pipeline import VARIANT_STUDIES, Experiment, Job, _run_range

__all__ = ["RUN_TIMES", "STARTUP_S", "Estimate", "estimate", "load_times", "times_from_runs", "write_times",
           "runs_done", "measure_startup", "measure_times", "load_experiment", "sample_for_speed", "host_speed",
           "CPU_SPEEDS", "table_cpu_kind", "cpu_speed", "times_for"]

#: The committed per-run times.
RUN_TIMES = Path(__file__).parent / "data" / "run_times.csv"
#: Measured speeds of the experiment's runs per CPU kind, against the per-run table's kind.
CPU_SPEEDS = Path(__file__).parent / "data" / "cpu_speeds.csv"
#: CPU seconds of one job process's start-up (imports, registry, compiled kernels from numba's
#: cache), measured with ``python -m rp2b estimate --measure-startup`` (:func:`measure_startup`).
STARTUP_S = 0.9


def _child_cpu(cmd: list[str]) -> float:
    import os
    import resource
    import subprocess
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   env={**os.environ, "OMP_NUM_THREADS": "1"})
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def measure_startup(repeat: int = 3) -> float:
    """CPU seconds of a ``python -m rp2b run-job`` process that does almost no work (one DE run
    with a budget of one evaluation): the imports, the registry and the compiled kernels loaded
    from numba's cache. The median of ``repeat`` processes, after one that warms the cache."""
    import os
    import sys
    import tempfile

    def cmd(d: str) -> list[str]:
        return [sys.executable, "-m", "rp2b", "run-job", "--planner", "DE", "--map", "M1", "--runs", "0",
                "--budget-scale", "1e-4", "--run-dir", d, "--out", os.path.join(d, "job.json")]
    with tempfile.TemporaryDirectory() as d:
        _child_cpu(cmd(os.path.join(d, "warm")))
        starts = sorted(_child_cpu(cmd(os.path.join(d, f"s{i}"))) for i in range(max(1, int(repeat))))
    return starts[len(starts) // 2]


_warmed: set = set()


def _timed_run(task: tuple[str, str, int]) -> tuple[str, str, float, float, str]:
    """One full-budget run of (planner, map, seed): (planner, map, wall s, CPU s, status). The
    planner's first run in a process is preceded by a short one that loads its compiled kernels."""
    import time
    from .runner import run
    planner, map_id, seed = task
    if planner not in _warmed:
        run(planner, "M3", seed=seed, budget_scale=0.02)
        _warmed.add(planner)
    c0 = time.process_time()
    r = run(planner, map_id, seed=seed)
    return planner, map_id, float(r.wall_time), time.process_time() - c0, r.status


def _time_runs(tasks, parallel: int, log) -> list[dict]:
    """The runs ``tasks`` (planner, map, seed) timed by ``parallel`` worker processes, in the order
    they finish: rows planner, map, seconds (the run's wall time), cpu, runs (1)."""
    import multiprocessing as mp
    import time
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    rows, t0 = [], time.perf_counter()
    ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else mp.get_context()
    with ctx.Pool(max(1, int(parallel)), maxtasksperchild=None) as pool:
        for i, (p, m, wall, cpu, status) in enumerate(pool.imap_unordered(_timed_run, tasks, chunksize=1), 1):
            if status != "ok":
                raise RuntimeError(f"measuring run times: {p} on {m} (seed {tasks[0][2]}) ended with status "
                                   f"{status!r}")
            rows.append({"planner": p, "map": m, "seconds": wall, "cpu": cpu, "runs": 1})
            if i % 50 == 0 or i == len(tasks):
                log(f"  {i}/{len(tasks)} runs measured ({time.perf_counter() - t0:.0f} s)")
    return rows


def measure_times(planners, maps, *, parallel: int = 2, seed: int = 0, log=print) -> pd.DataFrame:
    """Seconds of one full-budget run of each planner on each map, measured here: ``parallel``
    worker processes take the (planner, map) pairs, longest planners first, so the machine is
    as loaded as in an experiment with that many jobs at a time. Columns planner, map, seconds
    (the run's wall time, the quantity :func:`times_from_runs` takes from records), cpu, runs (1)."""
    tasks = [(p, m, int(seed)) for p in planners for m in maps]
    # the largest maps first, so the pool's last tasks are short and no worker idles long at the end
    order = {m: i for i, m in enumerate(maps)}
    tasks.sort(key=lambda t: -order[t[1]])
    rows = _time_runs(tasks, parallel, log)
    out = pd.DataFrame(rows)
    out["_p"] = out["planner"].map({p: i for i, p in enumerate(planners)})
    out["_m"] = out["map"].map(order)
    return out.sort_values(["_p", "_m"]).drop(columns=["_p", "_m"]).reset_index(drop=True)


def sample_for_speed(exp: Experiment, times: pd.DataFrame, *, planners: int = 3, maps: int = 3) -> list:
    """The (planner, map) pairs :func:`host_speed` times: the ``planners`` planners with the most
    expected work in ``exp`` (runs x the table's time), each on ``maps`` of its maps spread over
    its table times (for 3: its fastest, its median and its slowest map)."""
    per = {(p, m): s for p, m, s in zip(times["planner"], times["map"], times["seconds"])}
    work: dict[str, float] = {}
    own: dict[str, set] = {}
    for job in exp.jobs:
        lo, hi = (int(x) for x in job.runs.split("-"))
        n = (hi - lo + 1) * (2 if job.warm_start else 1)
        for m in job.maps:
            s = per.get((job.planner, m))
            if s is not None and math.isfinite(s):
                work[job.planner] = work.get(job.planner, 0.0) + n * s
                own.setdefault(job.planner, set()).add(m)
    pairs = []
    for p in sorted(work, key=lambda k: (-work[k], k))[:max(1, int(planners))]:
        ms = sorted(own[p], key=lambda m: (per[(p, m)], m))
        k = min(max(1, int(maps)), len(ms))
        at = sorted({round(i * (len(ms) - 1) / (k - 1)) for i in range(k)}) if k > 1 else [len(ms) // 2]
        pairs += [(p, ms[i]) for i in at]
    return pairs


def host_speed(times: pd.DataFrame, pairs, *, parallel: int = 2, seed: int = 0) -> dict:
    """How fast this machine runs now against the per-run table: the (planner, map) ``pairs``
    timed here at the full budget as :func:`measure_times` times them (``parallel`` at a time, as
    the table was made), and ``speed`` = their seconds in the table / their seconds now (above 1:
    faster than when the table was made, the host's speed or the code's). Also ``runs``,
    ``table_s``, ``measured_s`` and ``cpu_s``."""
    per = {(p, m): s for p, m, s in zip(times["planner"], times["map"], times["seconds"])}
    missing = [pm for pm in pairs if pm not in per]
    if missing:
        raise ValueError(f"host speed: the per-run table has no time for {missing}")
    rows = _time_runs([(p, m, int(seed)) for p, m in pairs], parallel, lambda line: None)
    table = float(sum(per[(r["planner"], r["map"])] for r in rows))
    measured = float(sum(r["seconds"] for r in rows))
    return {"speed": table / measured if measured > 0 else float("nan"), "runs": len(rows), "table_s": table,
            "measured_s": measured, "cpu_s": float(sum(r["cpu"] for r in rows))}


@dataclass
class Estimate:
    jobs: int
    runs: int
    runs_done: int
    runs_archived: int = 0                         # of runs_done: taken from the reference archive
    runs_same: int = 0                             # of runs: another job's runs, taken from its output
    work_s: dict = field(default_factory=dict)     # study -> CPU seconds of the runs still to do
    startup_s: float = 0.0
    missing: list = field(default_factory=list)    # (planner, map) the table lacks

    @property
    def cpu_s(self) -> float:
        return sum(self.work_s.values()) + self.startup_s

    def wall_s(self, cores: int) -> float:
        return self.cpu_s / max(1, int(cores))

    def summary(self, cores: int, source: str = "", speed: dict | None = None, cpu: dict | None = None) -> str:
        studies = ", ".join(f"{k} {v / 3600:.2f}" for k, v in self.work_s.items())
        done = f"; {self.runs_done} of {self.runs} runs already done" if self.runs_done else ""
        if self.runs_archived:
            done += f" ({self.runs_archived} of them from the reference archive)"
        if self.runs_same:
            done += f"; {self.runs_same} runs are other jobs' runs, taken from their outputs (not run again)"
        lines = [f"{self.jobs} jobs, {self.runs} runs{done}",
                 f"estimated work {self.cpu_s / 3600:.1f} CPU h ({studies + '; ' if studies else ''}"
                 f"start-up {self.startup_s / 3600:.2f}): "
                 f"about {_hours(self.wall_s(cores))} wall on {cores} core{'s' if cores != 1 else ''} "
                 f"for the runs (the aggregation, statistics, figures and report after them come on top)"]
        if speed is not None:
            lines.append(f"this machine now runs {speed['runs']} of the table's runs at {speed['speed']:.2f}x the "
                         f"table's speed ({speed['measured_s']:.1f} s against {speed['table_s']:.1f} s): about "
                         f"{_hours(self.wall_s(cores) / speed['speed'])} wall for the runs at that speed")
        if cpu is not None and cpu["here"] != cpu["table"]:
            if cpu.get("speed"):
                lines.append(f"this machine's CPU is {cpu['here']}, the table's runs were timed on {cpu['table']}: "
                             f"{cpu['here']} ran them at {cpu['speed']:.2f}x that speed ({cpu['source']}), so about "
                             f"{_hours(self.wall_s(cores) / cpu['speed'])} wall for the runs here")
            else:
                lines.append(f"this machine's CPU is {cpu['here']}, the table's runs were timed on {cpu['table']}, and "
                             f"no speed of {cpu['here']} against it is measured ({CPU_SPEEDS.name}): the time here "
                             f"may be far from the estimate")
        if source:
            lines.append(f"(per-run times: {source})")
        if self.missing:
            names = sorted({p for p, _ in self.missing})
            lines.append(f"no measured time for {', '.join(names)} ({len(self.missing)} planner-map pairs): "
                         f"counted at the median of the other planners on the map")
        return "\n".join(lines)


def _hours(s: float) -> str:
    h, m = divmod(int(round(s / 60)), 60)
    return f"{h} h {m:02d} min" if h else f"{m} min"


def times_from_runs(runs: pd.DataFrame) -> pd.DataFrame:
    """Mean wall seconds per run at the full budget of each (planner, map) in a tidy run table: the
    main study's runs, the rl study's for planners that run only there (the literal variants), and
    the sensitivity study's for a planner with no other runs yet (a partial experiment); and of each
    (reading, map) of the fidelity study, under the reading's name (``CMAES-step-0.3m-no-restart``:
    a reading's run may take another time than its planner's, this one 0.63x CMAES's);
    times at a fraction of the budget are scaled up to the full budget for the waypoint planners."""
    from .registry import REGISTRY, load_all
    load_all()
    d = runs[(runs["status"] == "ok") & np.isfinite(runs["wall_time"])]
    main = d[d["study"] == "main"]
    have = set(main["planner"])
    extra = d[(d["study"] == "rl") & ~d["planner"].isin(have) & (d["variant"] == d["planner"])]
    # a planner of the sensitivity study (DQSMODE) before its main-study runs exist: its variants' runs
    sens = d[(d["study"] == "sensitivity") & ~d["planner"].isin(have | set(extra["planner"]))]
    readings = d[(d["study"] == "fidelity") & (d["variant"].fillna("") != "") & (d["variant"] != d["planner"])]
    d = pd.concat([main, extra, sens, readings])
    scale = d["budget_scale"].where(d["budget_scale"] > 0, 1.0)
    kind = d["planner"].map(lambda p: REGISTRY[p].kind if p in REGISTRY else "waypoint")
    secs = np.where(kind == "waypoint", d["wall_time"] / scale, d["wall_time"])
    name = np.where(d["study"] == "fidelity", d["variant"], d["planner"])
    t = pd.DataFrame({"planner": name, "map": d["map"], "seconds": secs})
    out = t.groupby(["planner", "map"]).agg(seconds=("seconds", "mean"), runs=("seconds", "size")).reset_index()
    return out


def write_times(times: pd.DataFrame, path: str | Path, source: str) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    head = "".join(f"# {line}\n" for line in source.splitlines())
    path.write_text(head + times.to_csv(index=False, float_format="%.4g"))


def times_for(kind: str) -> Path:
    """The per-run table of CPU kind ``kind`` (``rp2b/data/run_times.KIND.csv``) where there is one,
    else the default table (:data:`RUN_TIMES`, whose header names its kind)."""
    own = RUN_TIMES.with_name(f"run_times.{kind}.csv")
    return own if own.exists() else RUN_TIMES


def _header(path: str | Path) -> tuple[str | None, list[str]]:
    """A per-run table's header: the CPU kind of its ``# cpu_kind: KIND`` line (None without one)
    and its other comment lines, stripped of the ``#``."""
    kind, rest = None, []
    for line in Path(path).read_text().splitlines():
        if not line.startswith("#"):
            continue
        text = line[1:].strip()
        key, _, value = text.partition(":")
        if key.strip() == "cpu_kind":
            kind = value.strip() or None
        else:
            rest.append(text)
    return kind, rest


def table_cpu_kind(path: str | Path = RUN_TIMES) -> str | None:
    """The CPU kind a per-run table was timed on (its header's ``# cpu_kind: KIND`` line), or None."""
    return _header(path)[0]


def cpu_speed(here: str, table: str, path: str | Path = CPU_SPEEDS) -> dict:
    """The measured speed of ``here``'s runs against ``table``'s (rows cpu_kind, against, speed, source
    of ``path``): ``{"here", "table", "speed", "source"}``, speed None where none is measured."""
    out = {"here": here, "table": table, "speed": None, "source": ""}
    path = Path(path)
    if here == table or not path.exists():
        return out
    t = pd.read_csv(path, comment="#")
    missing = {"cpu_kind", "against", "speed", "source"} - set(t.columns)
    if missing:
        raise ValueError(f"{path}: missing column(s) {', '.join(sorted(missing))}; "
                         f"expected cpu_kind, against, speed, source")
    row = t[(t["cpu_kind"] == here) & (t["against"] == table)]
    if len(row):
        try:
            v = float(row["speed"].iloc[0])
        except (TypeError, ValueError):
            v = float("nan")
        if not v > 0:
            raise ValueError(f"{path}: speed of {here} against {table} is {row['speed'].iloc[0]!r}; expected a "
                             f"positive number")
        out.update(speed=v, source=str(row["source"].iloc[0]))
    return out


def load_times(path: str | Path = RUN_TIMES) -> tuple[pd.DataFrame, str]:
    """The per-run time table and its provenance (the header's comment lines)."""
    path = Path(path)
    source = " ".join(_header(path)[1])
    t = pd.read_csv(path, comment="#")
    missing = {"planner", "map", "seconds"} - set(t.columns)
    if missing:
        raise ValueError(f"{path}: missing column(s) {', '.join(sorted(missing))}; expected planner, map, seconds")
    return t, source


def runs_done(job: Job, run_dir: Path) -> int:
    """Run records of ``job`` already written under its run folder (a pipeline job's records are
    ``<run_dir>/<map>/run<i>[_cold|_warm].json``)."""
    n = 0
    lo, hi = (int(x) for x in job.runs.split("-"))
    for m in job.maps:
        d = run_dir / m
        if not d.is_dir():
            continue
        for i in range(lo, hi + 1):
            names = (f"run{i}_cold.json", f"run{i}_warm.json") if job.warm_start else (f"run{i}.json",)
            n += sum((d / f).exists() for f in names)
    return n


def _runs_taken(exp: Experiment, job: Job) -> int:
    """How many of ``job``'s runs it takes from the output of :attr:`Job.same_as` (the runs of the
    maps and run indices both jobs have; of a warm-start job, its cold runs)."""
    if not job.same_as:
        return 0
    src = exp.job(job.same_as)
    runs = set(_run_range(job.runs)) & set(_run_range(src.runs))
    return len(set(job.maps) & set(src.maps)) * len(runs)


def estimate(exp: Experiment, times: pd.DataFrame, *, results: str | Path | None = None,
             startup_s: float = STARTUP_S) -> Estimate:
    from .registry import REGISTRY
    per = {(p, m): s for p, m, s in zip(times["planner"], times["map"], times["seconds"])}
    by_map = times.groupby("map")["seconds"].median().to_dict()
    fallback = float(times["seconds"].median()) if len(times) else 1.0
    est = Estimate(jobs=len(exp.jobs), runs=0, runs_done=0)
    missing = set()
    jobs_left = 0
    for job in exp.jobs:
        lo, hi = (int(x) for x in job.runs.split("-"))
        per_map_runs = (hi - lo + 1) * (2 if job.warm_start else 1)
        total = per_map_runs * len(job.maps)
        done = 0
        if exp.reused(job.key):      # taken from the reference archive: nothing to run
            est.runs += total
            est.runs_done += total
            est.runs_archived += total
            continue
        if results is not None:
            middle = job.variant_slug if job.study in VARIANT_STUDIES else job.slug
            done = runs_done(job, Path(results) / "runs" / job.study / middle)
        est.runs += total
        est.runs_done += done
        if done < total:
            jobs_left += 1
        taken = _runs_taken(exp, job)   # another job's runs, copied from its output
        est.runs_same += taken
        if taken >= total:           # a start-up only
            continue
        waypoint = REGISTRY[job.planner].kind == "waypoint" if job.planner in REGISTRY else True
        scale = exp.budget_scale if waypoint else 1.0
        # the taken runs are each map's first (run indices 0, 1, ...): of the runs done, those beyond them ran
        left = max(0.0, (total - max(done, taken)) / total) if total else 0.0
        w = 0.0
        for m in job.maps:
            # a fidelity reading at its own time where the table has it (times_from_runs)
            s = per.get((job.variant, m)) if job.study == "fidelity" else None
            if s is None:
                s = per.get((job.planner, m))
            if s is None or not math.isfinite(s):
                missing.add((job.planner, m))
                s = by_map.get(m, fallback)
            w += s * scale * per_map_runs
        est.work_s[job.study] = est.work_s.get(job.study, 0.0) + w * left
    est.startup_s = jobs_left * startup_s
    est.missing = sorted(missing)
    return est


def load_experiment(config: str):
    """(experiment, None) or (None, the error message) for a config path."""
    import yaml

    from .pipeline import ConfigError, resolve
    cfg_path = Path(config)
    if not cfg_path.exists():
        return None, f"error: {cfg_path}: no such experiment config"
    try:
        return resolve(yaml.safe_load(cfg_path.read_text()), base_dir=cfg_path.parent.parent), None
    except ConfigError as e:
        return None, f"error: {cfg_path}: {e}"


def _experiment_of(args, missing: str):
    """The experiment of ``args.config``, or None with the error printed (``missing`` when no config
    was given)."""
    if not args.config:
        print(f"error: {missing}")
        return None
    exp, err = load_experiment(args.config)
    if err:
        print(err)
        return None
    return exp


def _measure_main(args) -> int:
    import platform
    import time
    exp = _experiment_of(args, "--measure-times needs the experiment config whose planners and maps to time")
    if exp is None:
        return 2
    planners = sorted({j.planner for j in exp.jobs})
    maps = list(dict.fromkeys(m for j in exp.jobs for m in j.maps))
    from .fingerprint import cpu_kind
    print(f"timing {len(planners)} planners x {len(maps)} maps, one full-budget run each, "
          f"{args.parallel} at a time (nothing else should run)", flush=True)
    t0, c0 = time.perf_counter(), time.process_time()
    t = measure_times(planners, maps, parallel=args.parallel, seed=args.seed,
                      log=lambda line: print(line, flush=True))
    from .runner import software_versions
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    src = (f"cpu_kind: {cpu_kind()}\n"
           f"Wall seconds of one run at the full budget, per (planner, map), measured on {cpu} "
           f"({cpu_kind()}, {os.cpu_count()} cores), {args.parallel} runs at a time, nothing else running\n"
           f"(seed {args.seed}; {len(t)} runs: every planner of {args.config}'s jobs on its {len(maps)} maps; "
           f"{args.note or 'an otherwise idle machine'}).\n"
           f"Made with: python -m rp2b estimate {args.config} --measure-times {args.measure_times} "
           f"--parallel {args.parallel}\n"
           f"Software: {', '.join(f'{k} {v}' for k, v in sorted(software_versions().items()))}")
    write_times(t, args.measure_times, src)
    print(f"{args.measure_times}: {len(t)} planner-map times, {t['cpu'].sum() / 60:.1f} CPU min of runs, "
          f"{(time.perf_counter() - t0) / 60:.1f} min wall")
    return 0


def runs_software(runs: pd.DataFrame) -> dict:
    """The software the runs were made with, from their records' `versions` (JSON per run): one
    version per package, or every version seen, joined by " / ", where the runs were made in parts
    on different set-ups. Records without it (older tables) give this process's versions."""
    from .runner import software_versions
    if "versions" not in runs.columns or runs["versions"].isna().all():
        return software_versions()
    seen: dict = {}
    for text in runs["versions"].dropna().unique():
        for name, version in json.loads(text).items():
            seen.setdefault(name, set()).add(str(version))
    return {name: " / ".join(sorted(vs)) for name, vs in seen.items()}


def main(args) -> int:
    if getattr(args, "measure_startup", False):
        args.startup = measure_startup()
        print(f"start-up CPU per job process: {args.startup:.2f} s (median of 3; the estimate below uses it)")
    if getattr(args, "measure_times", None):
        return _measure_main(args)
    if args.write_times:
        if not args.source:
            print("error: --write-times needs --from RUNS.parquet (a finished experiment's tidy table)")
            return 2
        kind = getattr(args, "cpu_kind", None)
        if kind is not None and not re.fullmatch(r"[a-z0-9][a-z0-9_.-]*", kind):
            print(f"error: --cpu-kind: expected a CPU kind such as x86-64-v3 or x86-64-v4-amd, got {kind!r}")
            return 2
        runs = pd.read_parquet(args.source)
        t = times_from_runs(runs)
        exp = str(runs["experiment"].iloc[0]) if len(runs) else "?"
        from .fingerprint import cpu_kind
        src = (f"cpu_kind: {kind or cpu_kind()}\n"
               f"Mean wall seconds of one run at the full budget, per (planner, map), from {args.source}\n"
               f"(experiment {exp}: {int(t['runs'].sum())} runs; {args.note or 'this machine'}).\n"
               f"Made with: python -m rp2b estimate --write-times {args.write_times} --from {args.source}"
               f"{' --cpu-kind ' + kind if kind else ''}\n"
               f"Software: {', '.join(f'{k} {v}' for k, v in sorted(runs_software(runs).items()))}")
        write_times(t, args.write_times, src)
        print(f"{args.write_times}: {len(t)} planner-map times from {int(t['runs'].sum())} runs")
        return 0
    exp = _experiment_of(args, "give an experiment config (config/NAME.yaml)")
    if exp is None:
        return 2
    from .fingerprint import cpu_kind
    tpath = Path(args.times) if args.times else times_for(cpu_kind())
    if not tpath.exists():
        print(f"{len(exp.jobs)} jobs; no per-run time table ({tpath}) to estimate their time from")
        return 0
    times, source = load_times(tpath)
    results = Path(args.results) if args.results else Path("results") / exp.name
    est = estimate(exp, times, results=results if results.is_dir() else None, startup_s=args.startup)
    speed = None
    if getattr(args, "host_speed", False):
        pairs = sample_for_speed(exp, times)
        print(f"timing {len(pairs)} runs of the table ({', '.join(f'{p} {m}' for p, m in pairs)}), "
              f"{args.parallel} at a time, for this machine's speed now (nothing else should run)", flush=True)
        speed = host_speed(times, pairs, parallel=args.parallel, seed=args.seed)
    kind = table_cpu_kind(tpath)
    cpu = cpu_speed(cpu_kind(), kind) if kind else None
    print(est.summary(args.cores, source, speed, cpu))
    return 0
