"""A seeded run does not depend on how many BLAS threads the process may use.

scipy's SLSQP, the MODE core's local search, calls BLAS/LAPACK; with several
OpenBLAS threads its floating-point results differ in the last bits, which
changed whole MODE runs. The runner limits BLAS to one thread, so the same
seed gives the same record under any OMP_NUM_THREADS / OPENBLAS_NUM_THREADS.
"""
from __future__ import annotations

import os
import subprocess
import sys

CODE = ("import rp2b.registry as r; r.load_all(); from rp2b.runner import run; "
        "x = run('MODE', 'M50', 0, budget_scale=0.3); print(x.cost.hex(), x.info['ls_runs'])")


def _run_with_threads(n: int) -> str:
    env = {**os.environ, "OMP_NUM_THREADS": str(n), "OPENBLAS_NUM_THREADS": str(n)}
    out = subprocess.run([sys.executable, "-c", CODE], env=env, capture_output=True, text=True,
                         check=True, timeout=600)
    return out.stdout.strip()


def test_seeded_run_is_the_same_with_one_or_two_blas_threads():
    one, two = _run_with_threads(1), _run_with_threads(2)
    assert int(one.split()[1]) > 0          # the run reached the local search (SLSQP)
    assert one == two


def test_during_a_run_blas_has_one_thread_and_afterwards_its_own_again():
    from threadpoolctl import threadpool_info

    from rp2b import registry, runner
    from rp2b.planner import AskTellPlanner

    def blas_threads():
        return {i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"}

    seen = []

    class ThreadProbe(AskTellPlanner):
        name = "ThreadProbe"
        family = "test"
        reference = "records the BLAS threads while it runs (test double)"
        kind = "waypoint"
        defaults = {}

        def setup(self, problem, rng):
            self.problem, self.rng = problem, rng

        def ask(self):
            seen.append(blas_threads())
            p = self.problem
            return self.rng.uniform(p.lb, p.ub, size=(4, p.dim))

        def tell(self, X, f):
            pass

    registry.register(ThreadProbe)
    try:
        before = blas_threads()
        runner.run("ThreadProbe", "M1", 0, budget_scale=0.01)
        controller = runner._controller
        runner.run("ThreadProbe", "M1", 1, budget_scale=0.01)
        assert runner._controller is controller          # the libraries are scanned once, not per run
        assert blas_threads() == before                  # restored after each run
    finally:
        registry.REGISTRY.pop("ThreadProbe", None)
    assert seen and all(s == {1} for s in seen)
