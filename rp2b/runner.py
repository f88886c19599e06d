"""Run one planner on one map with one seed and get its :class:`RunResult`.

The runner builds the problem (exact budget, cost options), seeds a numpy
Generator from the run's seed (planners derive every other random stream,
torch or OMPL, from it), calls ``solve`` and turns the outcome into the
common record. A planner that raises gives a ``failed`` record carrying the
error and whatever best path it had found; nothing is lost.
"""
from __future__ import annotations

import hashlib
import math
import numbers
import platform
import sys
import time
import traceback
from typing import Any

import numpy as np
from threadpoolctl import ThreadpoolController

from .cost import DEFAULT_BETA, DEFAULT_SPLINE_POINTS
from .maps import Map, get_map
from .planner import PolylinePlan
from .problem import BudgetExhausted, Problem
from .registry import get_planner
from .result import RunResult, settings_digest

__all__ = ["run", "derive_seed", "software_versions"]


def derive_seed(base_seed: int, planner: str, map_id: str, run_index: int) -> int:
    """Deterministic seed of run ``run_index`` of (planner, map) (pipeline.md)."""
    h = hashlib.sha256(f"{int(base_seed)}|{planner}|{map_id}|{int(run_index)}".encode()).digest()
    return int.from_bytes(h[:4], "little")


def software_versions() -> dict[str, str]:
    from . import __version__
    v = {"rp2b": __version__, "python": platform.python_version()}
    for mod in ("numpy", "scipy", "numba", "torch", "ompl", "cma"):
        m = sys.modules.get(mod)
        if m is not None:
            v[mod] = str(getattr(m, "__version__", "unknown"))
    return v


_controller: ThreadpoolController | None = None
_modules_seen = -1


def _one_blas_thread():
    """``threadpool_limits(limits=1)`` as a context manager, from a controller of the process's
    thread-pool libraries made once (and again whenever modules were imported since, which may
    have loaded one): making it scans every loaded shared library, several milliseconds a run."""
    global _controller, _modules_seen
    if _controller is None or len(sys.modules) != _modules_seen:
        _controller = ThreadpoolController()
        _modules_seen = len(sys.modules)
    return _controller.limit(limits=1)


def run(planner: str, map_: str | Map, seed: int, *, budget_scale: float = 1.0,
        settings: dict[str, Any] | None = None, spline_points: int = DEFAULT_SPLINE_POINTS,
        beta: float = DEFAULT_BETA, violation_mode: str = "sum",
        charge_reward_queries: bool = False, planner_obj=None) -> RunResult:
    """Run ``planner`` once on ``map_`` (an id or a :class:`Map`).

    Unknown planners, maps or settings raise before anything runs; errors
    inside the planner's search become a failed record.
    """
    if isinstance(budget_scale, bool) or not isinstance(budget_scale, numbers.Real) \
            or not math.isfinite(budget_scale) or budget_scale <= 0:
        raise ValueError(f"budget_scale: expected a finite number > 0, got {budget_scale!r}")
    m = get_map(map_)
    cls = get_planner(planner) if planner_obj is None else type(planner_obj)
    algo = planner_obj if planner_obj is not None else cls(**(settings or {}))
    problem = Problem.for_map(m, budget_scale=budget_scale, spline_points=spline_points, beta=beta,
                              violation_mode=violation_mode, charge_reward_queries=charge_reward_queries)
    rng = np.random.default_rng(int(seed))
    cost_options = {"spline_points": spline_points, "beta": beta, "violation_mode": violation_mode,
                    "charge_reward_queries": charge_reward_queries}
    rec = RunResult(planner=cls.name, family=cls.family, kind=cls.kind, map=m.id, category=m.category,
                    seed=int(seed), settings=dict(algo.settings),
                    settings_digest=settings_digest({"planner": algo.settings, "cost": cost_options,
                                                     "budget_scale": budget_scale}),
                    budget=problem.max_fes, budget_scale=float(budget_scale), cost_options=cost_options)
    plan: PolylinePlan | None = None
    t0 = time.perf_counter()
    try:
        # One BLAS thread: scipy's SLSQP (the MODE core's local search) calls
        # BLAS/LAPACK, whose results with several threads differ in the last
        # bits, so a seeded run would depend on the machine's cores.
        with _one_blas_thread():
            plan = algo.solve(problem, rng)
    except BudgetExhausted:
        pass
    except Exception as e:  # a failing planner is a recorded failure, not a crash
        rec.status = "failed"
        rec.error = f"{type(e).__name__}: {e}"
        rec.info["traceback"] = traceback.format_exc(limit=8)
    rec.wall_time = time.perf_counter() - t0
    rec.iterations = int(algo.iterations)
    rec.reward_queries = int(problem.reward_queries)
    rec.info.update(algo.info)
    cm = problem.cost_model
    if cls.kind == "polyline":
        if plan is not None and len(plan.points):
            pts = np.asarray(plan.points, dtype=float).reshape(-1, 2)
            scored = pts
            if not plan.reached_goal:
                # A planner that stopped short is scored on its partial path
                # closed by a straight segment to the goal, so that every
                # scored path joins start and goal and a short failure cannot
                # outrank a complete path (docs/statistics.md).
                scored = np.vstack([pts, np.asarray(m.goal, dtype=float)[None]])
                rec.info["scored_with_goal_segment"] = True
            s = cm.score_polyline(scored) if len(scored) >= 2 else cm.score_polyline(np.vstack([scored, scored]))
            rec.cost, rec.length, rec.violation = s.cost, s.length, s.violation
            rec.path = pts
            rec.n_path_points = len(pts)
            rec.n_waypoints = max(len(pts) - 2, 0)
            rec.reached_goal = bool(plan.reached_goal)
            rec.iterations = int(plan.iterations)
            rec.info.update(plan.info)
            rec.fes_used = 1
    else:
        rec.fes_used = problem.fes
        if problem.best_x is not None:
            s = cm.score(problem.best_x)
            rec.cost, rec.length, rec.violation = s.cost, s.length, s.violation
            rec.best_x = problem.best_x
            rec.path = cm.path(problem.best_x)
            rec.n_path_points = cm.spline_points
            rec.n_waypoints = m.nd
            rec.reached_goal = True
        g, b = problem.trace()
        rec.trace_fes, rec.trace_best = g, b
    rec.collision_free = rec.violation is not None and rec.violation == 0.0
    rec.success = bool(rec.reached_goal and rec.collision_free and rec.status == "ok")
    rec.versions = software_versions()
    return rec
