"""Two versions of the code side by side, run for run, in lockstep (a benchmark, not a test).

A change's speed-up is the ratio of two code versions' times on the same runs, but this shared
host's speed drifts by up to 2x within an hour, so two versions timed one after the other, or in
two processes left to run at their own pace, can be off by more than the change. Here one worker
process imports the code of this checkout and one the code of a baseline checkout (``--baseline
DIR``: another clone or a ``git worktree`` of the commit to compare with). Both get each
(planner, map) run at the same moment, one per core, and the next only when both are done, so every
pair of runs sees the same host; the two workers are pinned to two CPUs and swapped from one run to
the next, so that a slower CPU slows both alike. It prints, per planner, the CPU seconds summed over the maps in
each version, their ratio (this checkout / the baseline), and whether every run's final cost and
evaluation count are identical; exit 1 if any is not.

Run: ``python -m rp2b bench --suite lockstep --baseline DIR [--planners DQSMODE,QSMODE,MODE,DE]
[--maps M1,M2] [--seed 0] [--budget-scale 1] [--baseline-python PY]`` (the default maps: all 50, at
the full budget). ``--baseline-python`` runs the baseline's worker on another interpreter (another
venv's ``python``), so that two Python builds can be compared on the same code.
Each planner first does one short run on M3 in both workers (imports and compiled kernels; a
baseline checkout's numba cache is built on its first use), which is not counted.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

__all__ = ["main", "lockstep", "worker"]

_WARM = ("M3", 1, 0.02)


def worker(stream_in=sys.stdin, stream_out=sys.stdout) -> None:
    """The worker: one JSON line in, [planner, map, seed, budget_scale], one JSON line out, the run's
    CPU seconds, evaluations and final cost."""
    import time

    from rp2b.registry import load_all
    from rp2b.runner import run
    load_all()
    for line in stream_in:
        p, m, seed, scale = json.loads(line)
        t = time.process_time()
        r = run(p, m, seed, budget_scale=scale)
        c = time.process_time() - t
        stream_out.write(json.dumps({"cpu": c, "fes": int(r.fes_used), "cost": repr(float(r.cost)),
                                     "status": r.status}) + "\n")
        stream_out.flush()


def _start(root: Path, python: str | None = None) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(root), OMP_NUM_THREADS="1")
    code = "import sys; sys.path.insert(0, sys.argv[1]); from benchmarks.lockstep import worker; worker()"
    return subprocess.Popen([python or sys.executable, "-c", code, str(root)], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, text=True, env=env, cwd=str(root))


def _pin(a: subprocess.Popen, b: subprocess.Popen, i: int) -> None:
    """The two workers on two different CPUs, swapped from one run to the next, so that a CPU that
    runs slower than the other (a busy sibling thread on the host) slows both versions alike. Where
    the process cannot choose its CPUs (or has one), the scheduler places them."""
    try:
        cpus = sorted(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return
    if len(cpus) < 2:
        return
    first, second = (cpus[0], cpus[1]) if i % 2 == 0 else (cpus[1], cpus[0])
    try:
        os.sched_setaffinity(a.pid, {first})
        os.sched_setaffinity(b.pid, {second})
    except OSError:
        pass


def lockstep(baseline: str | Path, planners, maps, *, seed: int = 0, budget_scale: float = 1.0,
             here: str | Path | None = None, baseline_python: str | None = None, log=print) -> dict:
    """{planner: {"here": CPU s, "baseline": CPU s, "ratio": here / baseline, "identical": bool,
    "runs": n}} of the runs (planner, map, seed) made by both versions in lockstep."""
    here = Path(here) if here is not None else Path(__file__).resolve().parents[1]
    base = Path(baseline).resolve()
    for root in (here, base):
        if not (root / "rp2b" / "runner.py").is_file():
            raise FileNotFoundError(f"{root}: not a checkout of this project (no rp2b/runner.py)")
    if baseline_python is not None and not Path(baseline_python).is_file():
        raise FileNotFoundError(f"{baseline_python}: no such interpreter (--baseline-python)")
    a, b = _start(here), _start(base, baseline_python)
    out = {}
    try:
        for p in planners:
            tasks = [(p, *_WARM)] + [(p, m, int(seed), float(budget_scale)) for m in maps]
            tot = {"here": 0.0, "baseline": 0.0, "identical": True, "runs": 0}
            for i, task in enumerate(tasks):
                _pin(a, b, i)
                for w in (a, b):
                    w.stdin.write(json.dumps(task) + "\n")
                    w.stdin.flush()
                ra, rb = a.stdout.readline(), b.stdout.readline()
                if not ra or not rb:
                    raise RuntimeError(f"a worker stopped at {p} on {task[1]} (run it alone to see why)")
                ra, rb = json.loads(ra), json.loads(rb)
                if i == 0:
                    continue
                tot["here"] += ra["cpu"]
                tot["baseline"] += rb["cpu"]
                tot["runs"] += 1
                tot["identical"] &= (ra["cost"], ra["fes"], ra["status"]) == (rb["cost"], rb["fes"], rb["status"])
            tot["ratio"] = tot["here"] / tot["baseline"] if tot["baseline"] > 0 else float("nan")
            out[p] = tot
            log(f"{p:<16} {tot['runs']:>3} runs  here {tot['here']:8.2f} s  baseline {tot['baseline']:8.2f} s  "
                f"ratio {tot['ratio']:.3f}  results {'identical' if tot['identical'] else 'DIFFER'}")
    finally:
        for w in (a, b):
            if w.stdin and not w.stdin.closed:
                w.stdin.close()
            w.wait(timeout=60)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rp2b bench --suite lockstep", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--baseline", required=True, help="a checkout of the code to compare with")
    ap.add_argument("--planners", default="DQSMODE,QSMODE,MODE,DE")
    ap.add_argument("--maps", default="all", help="comma-separated maps or 'all' (the default: all 50)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--budget-scale", type=float, default=1.0)
    ap.add_argument("--baseline-python", default=None,
                    help="the interpreter of the baseline's worker (default: this one), e.g. another "
                         "venv's python, to compare two Python builds on the same code")
    args = ap.parse_args(argv)
    maps = [m for m in args.maps.split(",") if m and m != "all"] or [f"M{i}" for i in range(1, 51)]
    py = f" ({args.baseline_python} against {sys.executable})" if args.baseline_python else ""
    print(f"lockstep: this checkout against {args.baseline}{py}, {len(maps)} maps, seed {args.seed}, budget "
          f"x{args.budget_scale:g}; ratio = this checkout's CPU / the baseline's", flush=True)
    try:
        res = lockstep(args.baseline, [p for p in args.planners.split(",") if p], maps, seed=args.seed,
                       budget_scale=args.budget_scale, baseline_python=args.baseline_python,
                       log=lambda line: print(line, flush=True))
    except (FileNotFoundError, RuntimeError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0 if all(r["identical"] for r in res.values()) else 1
