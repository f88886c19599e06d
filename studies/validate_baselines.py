"""Compare our metaheuristics with independent implementations (not part of CI).

For each of PSO, DE, GWO, WOA, TLBO, ABC, FA, HHO, MFO that is registered,
run ours and mealpy's (and niapy's for PSO and DE) with the same settings
(paper Table 1, population 30) and the same evaluation budget on standard
test functions (10-D) and on a few RP2B-24 maps, several seeds each, and
print a Markdown report: the median best cost and the range over seeds,
plus the evaluations the library actually used (mealpy checks its budget
once per generation and may overshoot; ours stops exactly).

    python studies/validate_baselines.py [--seeds 3] [--fes 5000]
        [--maps M4,M14,M22] [--map-scale 0.1] [--out docs/validation_run.md]

mealpy and niapy are optional: pip install mealpy==3.0.3 niapy==2.7.1
(with --no-deps if the environment's pins must stay untouched; they need
opfunu for mealpy). An algorithm without an installed counterpart is
reported with ours only.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault("OMP_NUM_THREADS", "1")

from rp2b.maps import get_map  # noqa: E402
from rp2b.problem import BudgetExhausted, Problem  # noqa: E402
from rp2b.registry import get_planner, planner_names  # noqa: E402

CANDIDATES = ["PSO", "DE", "GWO", "WOA", "TLBO", "ABC", "FA", "HHO", "MFO"]


# ----------------------------------------------------------------------------- test functions
def sphere(X):
    return (X ** 2).sum(1)


def rastrigin(X):
    return 10 * X.shape[1] + (X ** 2 - 10 * np.cos(2 * np.pi * X)).sum(1)


def rosenbrock(X):
    return (100 * (X[:, 1:] - X[:, :-1] ** 2) ** 2 + (1 - X[:, :-1]) ** 2).sum(1)


def ackley(X):
    n = X.shape[1]
    return (-20 * np.exp(-0.2 * np.sqrt((X ** 2).sum(1) / n))
            - np.exp(np.cos(2 * np.pi * X).sum(1) / n) + 20 + np.e)


FUNCTIONS = {"sphere": (sphere, 10.0), "rastrigin": (rastrigin, 5.12),
             "rosenbrock": (rosenbrock, 5.0), "ackley": (ackley, 32.768)}


# ----------------------------------------------------------------------------- runners
class Counted:
    """Batch objective that counts evaluations (for the libraries' overshoot)."""

    def __init__(self, f):
        self.f, self.n = f, 0

    def __call__(self, X):
        X = np.atleast_2d(X)
        self.n += len(X)
        return self.f(X)


def run_ours(name, f, lb, ub, fes, seed):
    p = Problem.from_function(f, lb, ub, fes)
    try:
        get_planner(name)().solve(p, np.random.default_rng(seed))
    except BudgetExhausted:
        pass
    return p.best_cost, p.fes


def mealpy_model(name, dim):
    import mealpy
    P = 30
    table = {
        "PSO": lambda: mealpy.PSO.OriginalPSO(pop_size=P, c1=1.0, c2=1.0, w=0.3),
        "DE": lambda: mealpy.DE.OriginalDE(pop_size=P, wf=0.5, cr=0.5, strategy=0),
        "GWO": lambda: mealpy.GWO.OriginalGWO(pop_size=P),
        "WOA": lambda: mealpy.WOA.OriginalWOA(pop_size=P),
        "TLBO": lambda: mealpy.TLO.OriginalTLO(pop_size=P),
        "ABC": lambda: mealpy.ABC.OriginalABC(pop_size=P, n_limits=int(round(0.6 * dim * P))),
        "FA": lambda: mealpy.FFA.OriginalFFA(pop_size=P, gamma=0.999, beta_base=2.0, alpha=0.2,
                                             alpha_damp=0.98, delta=0.05, exponent=2),
        "HHO": lambda: mealpy.HHO.OriginalHHO(pop_size=P),
        "MFO": lambda: mealpy.MFO.OriginalMFO(pop_size=P),
    }
    return table[name]() if name in table else None


def run_mealpy(name, f, lb, ub, fes, seed):
    from mealpy import FloatVar
    model = mealpy_model(name, len(lb))
    cf = Counted(f)
    problem = {"obj_func": lambda x: float(cf(x)[0]), "bounds": FloatVar(lb=list(lb), ub=list(ub)),
               "minmax": "min", "log_to": None}
    g = model.solve(problem, termination={"max_fe": fes}, seed=seed)
    return float(g.target.fitness), cf.n


def run_niapy(name, f, lb, ub, fes, seed):
    from niapy.algorithms.basic import DifferentialEvolution, ParticleSwarmAlgorithm
    from niapy.problems import Problem as NProblem
    from niapy.task import Task
    cf = Counted(f)

    class Prob(NProblem):
        def __init__(self):
            super().__init__(dimension=len(lb), lower=np.asarray(lb), upper=np.asarray(ub))

        def _evaluate(self, x):
            return float(cf(x)[0])

    vmax = 0.1 * (np.asarray(ub) - np.asarray(lb))
    if name == "PSO":
        algo = ParticleSwarmAlgorithm(population_size=30, c1=1.0, c2=1.0, w=0.3,
                                      min_velocity=-vmax, max_velocity=vmax, seed=seed)
    elif name == "DE":
        algo = DifferentialEvolution(population_size=30, differential_weight=0.5,
                                     crossover_probability=0.5, seed=seed)
    else:
        return None
    task = Task(problem=Prob(), max_evals=fes)
    _, best = algo.run(task)
    return float(best), cf.n


def available(module):
    try:
        __import__(module)
        return True
    except Exception:  # noqa: BLE001
        return False


# ----------------------------------------------------------------------------- report
def summary(vals):
    v = np.asarray(vals, dtype=float)
    return f"{np.median(v):.4g} [{v.min():.3g}, {v.max():.3g}]"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--fes", type=int, default=5000, help="budget on the test functions")
    ap.add_argument("--dim", type=int, default=10)
    ap.add_argument("--maps", default="M4,M14,M22")
    ap.add_argument("--map-scale", type=float, default=0.1, help="fraction of MaxFEs on the maps")
    ap.add_argument("--algorithms", help="subset, comma separated")
    ap.add_argument("--out", help="also write the report here")
    args = ap.parse_args(argv)

    registered = set(planner_names(family="metaheuristic"))
    names = [n for n in (args.algorithms.split(",") if args.algorithms else CANDIDATES) if n in registered]
    missing = [n for n in CANDIDATES if n not in registered]
    libs = {"mealpy": available("mealpy"), "niapy": available("niapy")}
    versions = {}
    for lib in libs:
        if libs[lib]:
            versions[lib] = getattr(sys.modules[lib], "__version__", "?")

    problems = []
    for fname, (f, b) in FUNCTIONS.items():
        problems.append((f"{fname}-{args.dim}D", f, -b * np.ones(args.dim), b * np.ones(args.dim), args.fes))
    for mid in [m for m in args.maps.split(",") if m]:
        m = get_map(mid)
        base = Problem.for_map(m, budget_scale=args.map_scale)
        problems.append((f"{mid} (dim {base.dim})", base.cost_model.cost, base.lb, base.ub, base.max_fes))

    lines = [f"Seeds 0..{args.seeds - 1}; population 30; Table 1 settings. "
             f"Libraries: " + (", ".join(f"{k} {v}" for k, v in versions.items()) or "none installed") + ".",
             f"Not registered when run (skipped): {', '.join(missing) or 'none'}.", "",
             "Cells: median best cost [min, max] over seeds; `fes` = evaluations used by the library "
             "(median), ours always uses exactly the budget.", ""]
    t_start = time.perf_counter()
    for name in names:
        lines += [f"### {name}", "", "| problem | budget | ours | mealpy | mealpy fes | niapy | niapy fes |",
                  "|---|---|---|---|---|---|---|"]
        for label, f, lb, ub, fes in problems:
            ours = [run_ours(name, f, lb, ub, fes, s)[0] for s in range(args.seeds)]
            cells = [label, str(fes), summary(ours)]
            for lib, runner in (("mealpy", run_mealpy), ("niapy", run_niapy)):
                res = None
                if libs[lib] and (lib == "mealpy" or name in ("PSO", "DE")):
                    try:
                        res = [runner(name, f, lb, ub, fes, s) for s in range(args.seeds)]
                    except Exception as e:  # noqa: BLE001 - a library failure is reported, not fatal
                        cells += [f"error: {type(e).__name__}", "-"]
                        continue
                if res is None:
                    cells += ["-", "-"]
                else:
                    cells += [summary([r[0] for r in res]), str(int(np.median([r[1] for r in res])))]
            lines.append("| " + " | ".join(cells) + " |")
            print(f"  {name} {label} done ({time.perf_counter() - t_start:.0f} s)", file=sys.stderr)
        lines.append("")
    lines.append(f"Total time {time.perf_counter() - t_start:.0f} s (shared machine, timings noisy).")
    report = "\n".join(lines)
    print(report)
    if args.out:
        Path(args.out).write_text(report + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
