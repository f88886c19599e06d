"""How much of a planner's time its compiled kernels take (a benchmark, not a test).

A planner's run is compiled kernels (the numba functions of rp2b, planners and baselines, and
SciPy's SLSQP routine) driven by Python: the per-generation glue of NumPy calls, attribute look-ups,
the problem's bookkeeping. Fusing that glue into fewer compiled calls, with every seeded result
kept bit for bit, can remove the Python layer but not the kernels' own arithmetic. So the kernels'
share bounds what any such rewrite can gain: a planner whose kernels take a fraction k of its time
can become at most 1 / k times faster without faster kernels.

Each planner runs once per map at the full budget (seed ``--seed``), twice: once plainly, for its
CPU time, and once under ``cProfile``, whose per-function totals give the time inside each compiled
kernel (a compiled call is one profiled call: its total is its own time, the profiler's overhead
lands on the Python side). The kernels' time includes the cost of entering them from Python
(argument unboxing), part of which a fused rewrite would save too, so the bound is a little
conservative. Printed per planner: evaluations, CPU seconds, the kernels' seconds and share, the
CPU time per evaluation now and with the Python layer gone (the kernels' time per evaluation), and
their ratio, the largest speed-up a bit-identical fusion could give.

With ``--experiment CONFIG`` the shares are applied to the experiment's estimate
(:mod:`rp2b.estimate`, the per-run time table ``rp2b/data/run_times.csv``): its CPU time today and
with the measured planners' Python layer gone, the others' times unchanged (and named). For the
paper experiment that says whether fusing the Python layer alone could bring it within a target.

Run: ``python -m rp2b bench --suite compiled_share [--planners DQSMODE,QSMODE,MODE,DE]
[--maps M1,M2|all] [--seed 0] [--top 8] [--experiment config/paper.yaml] [--cores 2]``.
"""
from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import sys
import time

__all__ = ["main", "kernel_keys", "compiled_share"]

DEFAULT_MAPS = "M10,M22,M30,M40,M50"
#: compiled routines outside this project's numba kernels that a planner calls from Python and
#: that a rewrite would keep (pstats names them by a pseudo file "~" and their repr)
OTHER_KERNELS = ("scipy.optimize._slsqplib.slsqp",)


def kernel_keys() -> dict[tuple[str, int, str], str]:
    """pstats keys (file, first line, name) of every numba dispatcher of the loaded rp2b, planners
    and baselines modules, with a readable name."""
    from numba.core.dispatcher import Dispatcher
    keys = {}
    for modname, mod in list(sys.modules.items()):
        if mod is None or not modname.split(".")[0] in ("rp2b", "planners", "baselines"):
            continue
        for obj in list(vars(mod).values()):
            if isinstance(obj, Dispatcher):
                code = obj.py_func.__code__
                keys[(code.co_filename, code.co_firstlineno, code.co_name)] = \
                    f"{obj.py_func.__module__}.{code.co_name}"
    return keys


def _is_other_kernel(key) -> bool:
    return key[0] == "~" and any(name in key[2] for name in OTHER_KERNELS)


def compiled_share(planner: str, maps, seed: int = 0) -> dict:
    """CPU seconds of one full-budget run of ``planner`` per map (summed), the seconds inside
    compiled kernels (from a profiled repeat of the same runs), the evaluations, and the kernels'
    seconds by name."""
    from rp2b.runner import run
    run(planner, "M3", seed=seed, budget_scale=0.02)      # imports and compiled kernels loaded first
    cpu, fes = 0.0, 0
    for m in maps:
        c0 = time.process_time()
        r = run(planner, m, seed=seed)
        cpu += time.process_time() - c0
        fes += int(r.fes_used)
    prof = cProfile.Profile(time.process_time)
    for m in maps:
        prof.enable()
        run(planner, m, seed=seed)
        prof.disable()
    keys = kernel_keys()
    by_name: dict[str, float] = {}
    profiled = 0.0
    for key, (_cc, _nc, tottime, _ct, _callers) in pstats.Stats(prof).stats.items():
        profiled += tottime
        if key in keys:
            by_name[keys[key]] = by_name.get(keys[key], 0.0) + tottime
        elif _is_other_kernel(key):
            by_name[key[2]] = by_name.get(key[2], 0.0) + tottime
    return {"cpu": cpu, "fes": fes, "kernels": sum(by_name.values()), "profiled": profiled,
            "by_name": dict(sorted(by_name.items(), key=lambda kv: -kv[1]))}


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
                         "layer gone (the per-run time table rp2b/data/run_times.csv)")
    ap.add_argument("--cores", type=int, default=2, help="with --experiment: cores for the wall time (default 2)")
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from rp2b.maps import map_ids
    maps = list(map_ids()) if args.maps == "all" else [m for m in args.maps.split(",") if m]
    names = [s for s in args.planners.split(",") if s]
    print(f"{len(maps)} maps ({', '.join(maps) if len(maps) <= 10 else 'all 50'}), one run each at the full "
          f"budget (seed {args.seed}), one process", flush=True)
    head = (f"{'planner':<11}{'evaluations':>12}{'CPU s':>8}{'kernels s':>11}{'share':>7}"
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
        print(f"{n:<11}{r['fes']:>12}{r['cpu']:>8.1f}{r['kernels']:>11.1f}{share:>7.1%}"
              f"{us:>9.2f}{k_us:>17.2f}{(us / k_us if k_us else float('inf')):>6.2f}x")
    print("share: the compiled kernels' seconds (profiled) over the plain runs' CPU time; kernels us/eval: "
          "the CPU time per evaluation if the Python layer cost nothing; bound: today's time over that, the largest speed-up a "
          "bit-identical fusion of the Python layer could give with today's kernels")
    for n in names:
        r = rows[n]
        top = list(r["by_name"].items())[:max(0, args.top)]
        if top:
            print(f"{n} kernels (share of the CPU time): "
                  + ", ".join(f"{k.rsplit('.', 1)[-1]} {v / r['cpu']:.1%}" for k, v in top))
    if args.experiment:
        print(experiment_floor(args.experiment, {n: rows[n]["kernels"] / rows[n]["cpu"] for n in names
                                                 if rows[n]["cpu"] > 0}, args.cores))
    return 0


def experiment_floor(config: str, shares: dict[str, float], cores: int = 2) -> str:
    """The experiment's estimate with the time table as it is, and with each planner of ``shares``
    at that fraction of its time (its kernels only)."""
    from rp2b.estimate import _load_experiment, estimate, load_times
    exp, err = _load_experiment(config)
    if err:
        raise SystemExit(err)
    times, _ = load_times()
    now = estimate(exp, times, startup_s=0.0)
    floor_t = times.copy()
    factor = floor_t["planner"].map(shares).fillna(1.0)
    floor_t["seconds"] = floor_t["seconds"] * factor
    floor = estimate(exp, floor_t, startup_s=0.0)
    kept = sorted(set(j.planner for j in exp.jobs) - set(shares))
    lines = [f"{config}: the runs' estimated CPU time (rp2b/data/run_times.csv; start-up left out)",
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
