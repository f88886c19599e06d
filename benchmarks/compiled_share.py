"""How much of a planner's time its compiled kernels take (a benchmark, not a test).

A planner's run is compiled kernels (the numba functions of rp2b, planners and baselines, and
SciPy's SLSQP routine) driven by Python: the per-generation glue of NumPy calls, attribute look-ups,
the problem's bookkeeping. Fusing that glue into fewer compiled calls, with every seeded result
kept bit for bit, can remove the Python layer but not the kernels' own arithmetic. So the kernels'
share bounds what any such rewrite can gain: a planner whose kernels take a fraction k of its time
can become at most 1 / k times faster without faster kernels.

Each planner runs once per map at the full budget (seed ``--seed``) with every compiled kernel it
calls from Python wrapped by a timer (the numba dispatchers that the rp2b, planners and baselines
modules hold, and SciPy's SLSQP routine), which sums the time inside each; the run's CPU time and
its kernels' time come from the same runs, so a host whose speed drifts from minute to minute (as
this shared machine's does, by tens of per cent) moves both together. A wrapper (two reads of the
process's CPU clock) costs about a microsecond per call, about 1 % of a run. A plain run on
the first map checks that the timed run's record is the same. A kernel's time includes the cost
of entering it from Python (argument unboxing), part of which a fused rewrite would save too, so
the bound is a little conservative. (A profiler is no use here: its per-call overhead lands partly inside the compiled
calls, and with thousands of short calls per run it inflated QSMODE's kernels past the run's own
time.) Work done by other compiled libraries called from Python (NumPy's functions, torch's
operators) counts as the Python layer, so for a planner whose work is mostly such calls (the
torch network of DQSMODE-literal) the bound overstates what a rewrite could gain. Printed per
planner: evaluations, CPU seconds, the kernels' seconds and share, the CPU time per evaluation now
and with the Python layer gone (the kernels' time per evaluation), and their ratio, the largest
speed-up a bit-identical fusion could give.

With ``--experiment CONFIG`` the shares are applied to the experiment's estimate
(:mod:`rp2b.estimate`, the per-run time table of this machine's CPU kind,
``rp2b/data/run_times.KIND.csv`` where there is one, else ``rp2b/data/run_times.csv``, or the table
``--times`` names): its CPU time today and with the measured planners' Python layer gone, the others'
times unchanged (and named). The shares are measured on this machine, so they belong with its own
kind's table. For the
paper experiment that says whether fusing the Python layer alone could bring it within a target.

With ``--phases N`` it also says where the Python layer is (:func:`python_phases`): the N
methods with the most Python time of their own (their CPU time less that of the methods and
kernels they call), per iteration and as a share of the runs, from the planner's classes, the
helper classes of the planners and baselines modules, and the problem and cost model (a
fusion's worklist; each wrapper's call adds about a microsecond to its caller's own time).

Run: ``python -m rp2b bench --suite compiled_share [--planners DQSMODE,QSMODE,MODE,DE]
[--maps M1,M2|all] [--seed 0] [--top 8] [--experiment config/paper.yaml] [--cores 2]
[--phases 12] [--times TABLE]``.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

__all__ = ["main", "kernels", "timed_kernels", "compiled_share", "experiment_floor", "python_phases",
           "timed_phases"]

DEFAULT_MAPS = "M10,M22,M30,M40,M50"
#: compiled routines outside this project's numba kernels that planners call from Python and that
#: a rewrite would keep: (module, attribute)
OTHER_KERNELS = (("scipy.optimize._slsqp_py", "slsqp"),)


def kernels() -> list[tuple[object, str, object, str]]:
    """(module, attribute, compiled callable, readable name) of every numba dispatcher held by a
    loaded rp2b, planners or baselines module, and of :data:`OTHER_KERNELS`."""
    import importlib

    from numba.core.dispatcher import Dispatcher
    out = []
    for modname, mod in list(sys.modules.items()):
        if mod is None or modname.split(".")[0] not in ("rp2b", "planners", "baselines"):
            continue
        for attr, obj in list(vars(mod).items()):
            if isinstance(obj, Dispatcher):
                out.append((mod, attr, obj, f"{obj.py_func.__module__}.{obj.py_func.__name__}"))
    for modname, attr in OTHER_KERNELS:
        mod = importlib.import_module(modname)
        out.append((mod, attr, getattr(mod, attr), f"{modname}.{attr}"))
    return out


class timed_kernels:
    """Within the block, every kernel of :func:`kernels` called from Python adds its time to
    ``seconds[name]`` (the module attributes are replaced by timing wrappers, then restored).
    Compiled code calling a kernel is unaffected: numba resolved those calls when it compiled."""

    def __init__(self):
        self.seconds: dict[str, float] = {}
        self._saved = []

    def __enter__(self):
        clock = time.process_time      # the runs' own clock: a kernel's share stays <= 1
        for mod, attr, fn, name in kernels():
            self.seconds.setdefault(name, 0.0)

            def wrapper(*a, _fn=fn, _name=name, **k):
                t = clock()
                try:
                    return _fn(*a, **k)
                finally:
                    self.seconds[_name] += clock() - t
            self._saved.append((mod, attr, fn))
            setattr(mod, attr, wrapper)
        return self

    def __exit__(self, *exc):
        for mod, attr, fn in reversed(self._saved):
            setattr(mod, attr, fn)
        self._saved.clear()
        return False


def _methods() -> list[tuple[type, str, object, str]]:
    """(class, attribute, function, readable name) of every plain method (no dunder) of the classes
    defined in the loaded planners and baselines modules and of the problem and cost model."""
    import inspect
    out = []
    for modname, mod in list(sys.modules.items()):
        top = modname.split(".")[0]
        if mod is None or not (top in ("planners", "baselines") or modname in ("rp2b.problem", "rp2b.cost")):
            continue
        for obj in list(vars(mod).values()):
            if not inspect.isclass(obj) or obj.__module__ != modname:
                continue
            for attr, fn in list(vars(obj).items()):
                if inspect.isfunction(fn) and not attr.startswith("__"):
                    out.append((obj, attr, fn, f"{obj.__name__}.{attr}"))
    return out


class timed_phases:
    """Within the block, every method of :func:`_methods` and every kernel of :func:`kernels`
    called from Python adds its CPU time to ``inclusive[name]``, its calls to ``calls[name]`` and
    its time to its caller's ``children``, so ``own(name)`` is the time spent in the method's own
    Python code (kernels are named ``kernel:<name>``)."""

    def __init__(self):
        self.inclusive: dict[str, float] = {}
        self.children: dict[str, float] = {}
        self.calls: dict[str, int] = {}
        self._stack: list[str] = []
        self._saved: list = []

    def _wrap(self, fn, name):
        clock, stack = time.process_time, self._stack
        self.inclusive.setdefault(name, 0.0)
        self.calls.setdefault(name, 0)

        def wrapper(*a, **k):
            stack.append(name)
            t = clock()
            try:
                return fn(*a, **k)
            finally:
                dt = clock() - t
                stack.pop()
                self.inclusive[name] += dt
                self.calls[name] += 1
                if stack:
                    self.children[stack[-1]] = self.children.get(stack[-1], 0.0) + dt
        return wrapper

    def __enter__(self):
        for owner, attr, fn, name in _methods():
            self._saved.append((owner, attr, fn))
            setattr(owner, attr, self._wrap(fn, name))
        for mod, attr, fn, name in kernels():
            self._saved.append((mod, attr, fn))
            setattr(mod, attr, self._wrap(fn, "kernel:" + name.rsplit(".", 1)[-1]))
        return self

    def __exit__(self, *exc):
        for owner, attr, fn in reversed(self._saved):
            setattr(owner, attr, fn)
        self._saved.clear()
        return False

    def own(self, name: str) -> float:
        return self.inclusive[name] - self.children.get(name, 0.0)


def _timed_runs(planner: str, maps, seed: int) -> tuple[float, list]:
    """One full-budget run of ``planner`` per map: the CPU seconds of the runs summed, and their
    records."""
    from rp2b.runner import run
    cpu, records = 0.0, []
    for m in maps:
        c0 = time.process_time()
        records.append(run(planner, m, seed=seed))
        cpu += time.process_time() - c0
    return cpu, records


def python_phases(planner: str, maps, seed: int = 0) -> dict:
    """One full-budget run of ``planner`` per map under :class:`timed_phases`: CPU seconds,
    iterations, and per method its own Python seconds and calls, the largest first."""
    from rp2b.runner import run
    run(planner, "M3", seed=seed, budget_scale=0.02)
    with timed_phases() as tp:
        cpu, records = _timed_runs(planner, maps, seed)
    iters = sum(int(r.iterations) for r in records)
    own = {n: tp.own(n) for n, c in tp.calls.items() if c and not n.startswith("kernel:")}
    kern = sum(v for n, v in tp.inclusive.items() if n.startswith("kernel:"))
    return {"cpu": cpu, "iterations": iters, "kernels": kern,
            "own": dict(sorted(own.items(), key=lambda kv: -kv[1])), "calls": dict(tp.calls)}


def compiled_share(planner: str, maps, seed: int = 0) -> dict:
    """CPU seconds of one full-budget run of ``planner`` per map (summed), the seconds inside its
    compiled kernels in the same runs, the evaluations, and the kernels' seconds by name. Both
    times come from the same runs, so a machine whose speed drifts (a shared host) moves them
    together; a plain run on the first map checks that the timed runs give the same records."""
    from rp2b.runner import run
    run(planner, "M3", seed=seed, budget_scale=0.02)      # imports and compiled kernels loaded first
    plain = json.dumps(run(planner, maps[0], seed=seed).comparable(), sort_keys=True, default=str)
    with timed_kernels() as tk:
        cpu, records = _timed_runs(planner, maps, seed)
    fes = sum(int(r.fes_used) for r in records)
    if json.dumps(records[0].comparable(), sort_keys=True, default=str) != plain:
        raise RuntimeError(f"{planner} on {maps[0]}: the timed run's record differs from the plain run's")
    by_name = {k: v for k, v in sorted(tk.seconds.items(), key=lambda kv: -kv[1]) if v > 0}
    return {"cpu": cpu, "fes": fes, "kernels": sum(by_name.values()), "by_name": by_name}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks compiled_share",
                                 description="the compiled kernels' share of whole runs, and the speed-up "
                                             "bound it sets for a bit-identical fusion of the Python layer")
    ap.add_argument("--planners", default="DQSMODE,QSMODE,MODE,DE", help="comma-separated names")
    ap.add_argument("--maps", default=DEFAULT_MAPS, help=f"comma-separated maps or 'all' (default {DEFAULT_MAPS})")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--top", type=int, default=6, help="kernels listed per planner (default 6)")
    ap.add_argument("--experiment", metavar="CONFIG",
                    help="also the experiment's estimated time today and with the measured planners' Python "
                         "layer gone (the per-run time table of this machine's CPU kind)")
    ap.add_argument("--times", metavar="TABLE", default=None,
                    help="with --experiment: the per-run time table (default: rp2b/data/run_times.KIND.csv for "
                         "this machine's CPU kind where there is one, else rp2b/data/run_times.csv)")
    ap.add_argument("--cores", type=int, default=2, help="with --experiment: cores for the wall time (default 2)")
    ap.add_argument("--phases", type=int, default=0, metavar="N",
                    help="also the N methods with the most Python time of their own, per planner (separate runs)")
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from rp2b.maps import map_ids
    maps = list(map_ids()) if args.maps == "all" else [m for m in args.maps.split(",") if m]
    names = [s for s in args.planners.split(",") if s]
    print(f"{len(maps)} maps ({', '.join(maps) if len(maps) <= 10 else 'all 50'}), one run each at the full "
          f"budget (seed {args.seed}), one process", flush=True)
    head = (f"{'planner':<15}{'evaluations':>12}{'CPU s':>8}{'kernels s':>11}{'share':>7}"
            f"{'us/eval':>9}{'kernels us/eval':>17}{'bound':>7}")
    rows = {}
    for n in names:
        rows[n] = compiled_share(n, maps, args.seed)
    print(head)
    print("-" * len(head))
    for n in names:
        r = rows[n]
        share = r["kernels"] / r["cpu"] if r["cpu"] else float("nan")
        us = r["cpu"] / max(r["fes"], 1) * 1e6
        k_us = share * us
        print(f"{n:<15}{r['fes']:>12}{r['cpu']:>8.1f}{r['kernels']:>11.1f}{share:>7.1%}"
              f"{us:>9.2f}{k_us:>17.2f}{(us / k_us if k_us else float('inf')):>6.2f}x")
    print("share: the compiled kernels' seconds over the runs' CPU time; kernels us/eval: the CPU time per "
          "evaluation if the Python layer cost nothing; bound: today's time over that, the largest speed-up a "
          "bit-identical fusion of the Python layer could give with today's kernels")
    for n in names:
        r = rows[n]
        top = list(r["by_name"].items())[:max(0, args.top)]
        if top:
            print(f"{n} kernels (share of the CPU time): "
                  + ", ".join(f"{k.rsplit('.', 1)[-1]} {v / r['cpu']:.1%}" for k, v in top))
    for n in names if args.phases > 0 else []:
        ph = python_phases(n, maps, args.seed)
        it = max(ph["iterations"], 1)
        print(f"{n}: where the Python layer is ({ph['iterations']} iterations, {ph['cpu'] / it * 1e6:.0f} us "
              f"each, kernels {ph['kernels'] / it * 1e6:.0f} us of it; own Python time per method)")
        for name, sec in list(ph["own"].items())[:args.phases]:
            print(f"  {name:<44}{ph['calls'][name]:>9} calls{sec / it * 1e6:>9.1f} us/iteration"
                  f"{sec / ph['cpu']:>7.1%}")
    if args.experiment:
        print(experiment_floor(args.experiment, {n: rows[n]["kernels"] / rows[n]["cpu"] for n in names
                                                 if rows[n]["cpu"] > 0}, args.cores, args.times))
    return 0


def experiment_floor(config: str, shares: dict[str, float], cores: int = 2, times_path: str | None = None) -> str:
    """The experiment's estimate with the time table as it is, and with each planner of ``shares``
    at that fraction of its time (its kernels only). ``times_path``: the per-run time table (default
    that of this machine's CPU kind, :func:`rp2b.estimate.times_for`)."""
    from rp2b.estimate import load_experiment, estimate, load_times, table_cpu_kind, times_for
    from rp2b.fingerprint import cpu_kind
    exp, err = load_experiment(config)
    if err:
        raise SystemExit(err)
    here = cpu_kind()
    path = times_path or times_for(here)
    times, _ = load_times(path)
    kind = table_cpu_kind(path)
    now = estimate(exp, times, startup_s=0.0)
    floor_t = times.copy()
    factor = floor_t["planner"].map(shares).fillna(1.0)
    floor_t["seconds"] = floor_t["seconds"] * factor
    floor = estimate(exp, floor_t, startup_s=0.0)
    kept = sorted(set(j.planner for j in exp.jobs) - set(shares))
    try:
        shown = os.path.relpath(path)
    except ValueError:      # another drive
        shown = str(path)
    lines = [f"{config}: the runs' estimated CPU time ({shown}, timed on {kind or 'an unnamed kind'}; this "
             f"machine: {here}; start-up left out)",
             f"  today:                                   {now.cpu_s / 3600:5.2f} CPU h, "
             f"{now.wall_s(cores) / 3600:4.2f} h on {cores} cores",
             f"  {', '.join(shares)} at their kernels' time: {floor.cpu_s / 3600:5.2f} CPU h, "
             f"{floor.wall_s(cores) / 3600:4.2f} h on {cores} cores",
             "  by study (today -> floor): " + ", ".join(
                 f"{k} {now.work_s[k] / 3600:.2f} -> {floor.work_s.get(k, 0.0) / 3600:.2f}" for k in now.work_s)]
    if kept:
        lines.append(f"  at today's time: {', '.join(kept)}")
    return "\n".join(lines)


if __name__ == "__main__":     # pragma: no cover
    raise SystemExit(main())
