"""The evaluation layer: a problem, its exact budget and its anytime trace.

Every planner scores candidates only through :meth:`Problem.evaluate`. The
problem counts evaluations and never exceeds ``max_fes``: when a batch asks
for more rows than remain, only the remaining rows are scored (and recorded),
then :class:`BudgetExhausted` is raised, so an algorithm never sees more
evaluations than it was given (unlike the per-generation checks of pycma,
pymoo or mealpy). The best-so-far value after every single evaluation is kept,
and :meth:`Problem.trace` samples it at fixed fractions of the budget
(COCO/IOHprofiler-style anytime logging).

A problem is either a RP2B-24 map (:meth:`Problem.for_map`, the path cost of
``cost.md`` over nd interior waypoints) or any batch objective on a box
(:meth:`Problem.from_function`, e.g. the sphere function in the tests).

>>> import numpy as np
>>> p = Problem.from_function(lambda X: (X ** 2).sum(1), [-1, -1], [1, 1], max_fes=5)
>>> p.evaluate(np.zeros((3, 2))).tolist()
[0.0, 0.0, 0.0]
>>> try:
...     p.evaluate(np.ones((4, 2)))
... except BudgetExhausted:
...     print(p.fes, p.remaining)
5 0
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from . import kernels as _kernels
from .cost import DEFAULT_BETA, DEFAULT_SPLINE_POINTS, CostModel, PathScore
from .maps import Map

__all__ = ["BudgetExhausted", "Problem", "trace_grid", "TRACE_FRACTIONS"]

#: Budget fractions at which traces are sampled: every 1 % (plus a log grid
#: from 1 evaluation up, see :func:`trace_grid`).
TRACE_FRACTIONS = np.round(np.arange(1, 101) / 100.0, 2)


class BudgetExhausted(Exception):
    """Raised by :meth:`Problem.evaluate` once the budget is used up."""


def trace_grid(max_fes: int, n_log: int = 25) -> np.ndarray:
    """Evaluation counts at which the best-so-far is sampled.

    Every 1 % of the budget (ceil(f * max_fes)) united with ``n_log`` points
    spaced logarithmically from 1 to max_fes (for log-log convergence plots).
    """
    k = np.arange(1, 101, dtype=np.int64)
    frac = (k * int(max_fes) + 99) // 100  # ceil(k/100 * max_fes) in integers
    logs = np.unique(np.round(np.logspace(0, np.log10(max(max_fes, 1)), n_log)).astype(np.int64))
    g = np.unique(np.concatenate([frac, logs]))
    return g[(g >= 1) & (g <= max_fes)]


class Problem:
    """A box-bounded minimisation problem with an exact evaluation budget.

    Attributes a planner may read: ``dim``, ``lb``, ``ub`` (arrays of length
    dim), ``max_fes``, ``fes``, ``remaining``, ``best_cost``, ``best_x``; for
    map problems also ``map``, ``nd`` and ``cost_model``.
    """

    def __init__(self, objective: Callable[[np.ndarray], np.ndarray], lb, ub, max_fes: int,
                 *, map: Map | None = None, cost_model: CostModel | None = None,
                 charge_reward_queries: bool = False):
        self.lb = np.asarray(lb, dtype=float).copy()
        self.ub = np.asarray(ub, dtype=float).copy()
        if self.lb.shape != self.ub.shape or self.lb.ndim != 1:
            raise ValueError("lb and ub must be 1-D arrays of the same length")
        if np.any(self.lb >= self.ub):
            raise ValueError("every lower bound must be below its upper bound")
        if int(max_fes) < 1:
            raise ValueError(f"max_fes must be at least 1, got {max_fes}")
        self.dim = self.lb.size
        self.max_fes = int(max_fes)
        self.map = map
        self.nd = map.nd if map is not None else None
        self.cost_model = cost_model
        self.charge_reward_queries = bool(charge_reward_queries)
        self._objective = objective
        # map problems score and record a batch in one compiled call (kernels.score_and_record)
        self._fused = cost_model is not None and objective == cost_model.cost
        self.fes = 0
        self.reward_queries = 0
        self.best_cost = np.inf
        self.best_x: np.ndarray | None = None
        self._best_at = np.full(self.max_fes, np.inf)

    # ------------------------------------------------------------------ builders
    @classmethod
    def for_map(cls, m: Map, max_fes: int | None = None, *, budget_scale: float = 1.0,
                spline_points: int = DEFAULT_SPLINE_POINTS, beta: float = DEFAULT_BETA,
                violation_mode: str = "sum", charge_reward_queries: bool = False) -> "Problem":
        """The path problem of map ``m``: 2*nd coordinates (x1, y1, x2, y2, ...)
        within the map bounds, budget ``max_fes`` (default
        round(budget_scale * MaxFEs), at least 1)."""
        cm = CostModel(m, spline_points, beta, violation_mode)
        if max_fes is None:
            max_fes = max(1, int(round(budget_scale * m.max_fes)))
        b = m.bounds
        lb = np.tile([b.xmin, b.ymin], m.nd)
        ub = np.tile([b.xmax, b.ymax], m.nd)
        return cls(cm.cost, lb, ub, max_fes, map=m, cost_model=cm,
                   charge_reward_queries=charge_reward_queries)

    @classmethod
    def from_function(cls, f: Callable[[np.ndarray], np.ndarray], lb, ub, max_fes: int) -> "Problem":
        """A problem from a batch objective f: (P, dim) -> (P,)."""
        return cls(f, lb, ub, max_fes)

    # ------------------------------------------------------------------ budget
    @property
    def remaining(self) -> int:
        return self.max_fes - self.fes

    @property
    def exhausted(self) -> bool:
        return self.fes >= self.max_fes

    def _record(self, X: np.ndarray, f: np.ndarray) -> None:
        n = f.size
        if n == 1:      # one candidate (an RL path, a local-search step): np.minimum's value, directly
            v, b = float(f[0]), self.best_cost
            self._best_at[self.fes] = b if b <= v else v     # a NaN cost stays NaN, as np.minimum
            if v < b:
                self.best_cost = v
                self.best_x = X[0].copy()
            self.fes += 1
            return
        run = np.minimum.accumulate(np.concatenate([[self.best_cost], f]))[1:]
        self._best_at[self.fes:self.fes + n] = run
        i = int(np.argmin(f))
        if f[i] < self.best_cost:
            self.best_cost = float(f[i])
            self.best_x = X[i].copy()
        self.fes += n

    def evaluate(self, X) -> np.ndarray:
        """Costs of the rows of X, shape (P, dim) (map problems also take (P, nd, 2)).

        Scores at most the remaining budget; if X has more rows than remain,
        the remaining rows are scored and recorded and BudgetExhausted is raised.
        """
        X = np.asarray(X, dtype=float)
        X = X.reshape(X.shape[0], -1) if X.ndim == 3 else X
        if X.ndim != 2 or X.shape[1] != self.dim:
            raise ValueError(f"expected candidates of shape (P, {self.dim}), got {np.shape(X)}")
        left = self.max_fes - self.fes
        if left <= 0:
            raise BudgetExhausted
        n = X.shape[0] if X.shape[0] <= left else left
        if self._fused:
            f = self._score_and_record(X[:n] if n < X.shape[0] else X, n)
        else:
            f = np.asarray(self._objective(X[:n]), dtype=float).reshape(n)
            self._record(X[:n], f)
        if n < X.shape[0]:
            raise BudgetExhausted
        return f

    def _score_and_record(self, X: np.ndarray, n: int) -> np.ndarray:
        """The map problem's evaluate of n rows: the cost model's scoring and :meth:`_record` in one
        compiled call (:func:`rp2b.kernels.score_and_record`), with the same results."""
        cm = self.cost_model
        X3 = np.ascontiguousarray(X).reshape(n, -1, 2)
        t, seg, loc = cm._grid(X3.shape[1] + 2)
        f = np.empty(n)
        i = _kernels.score_and_record(X3, cm.start, cm.goal, t, cm._s, seg, loc, cm._circles, cm._rects, *cm._bp,
                                      cm.beta, cm.inv_nobst, f, self._best_at, self.fes, self.best_cost)
        if i >= 0:
            self.best_cost = float(f[i])
            self.best_x = X[i].copy()
        self.fes += n
        return f

    def evaluate_one(self, x) -> float:
        return float(self.evaluate(np.asarray(x, dtype=float).reshape(1, -1))[0])

    # ------------------------------------------------------------------ RL reward queries
    def segment_costs(self, A, B) -> np.ndarray:
        """Path cost of the two-point paths A[i] -> B[i] (reward queries of the RL planners).

        Counted in ``reward_queries``; with ``charge_reward_queries`` they also
        consume the evaluation budget (the best-so-far is unchanged by them),
        and BudgetExhausted is raised when it runs out.
        """
        if self.cost_model is None:
            raise TypeError("segment costs need a map problem")
        A = np.asarray(A, dtype=float).reshape(-1, 2)
        B = np.asarray(B, dtype=float).reshape(-1, 2)
        n = A.shape[0]
        if self.charge_reward_queries:
            if self.remaining <= 0:
                raise BudgetExhausted
            k = min(n, self.remaining)
            self._best_at[self.fes:self.fes + k] = self.best_cost
            self.fes += k
            self.reward_queries += k
            if k < n:
                raise BudgetExhausted
        else:
            self.reward_queries += n
        return self.cost_model.evaluate_polylines(np.stack([A, B], axis=1))[0]

    # ------------------------------------------------------------------ results
    def best_so_far(self) -> np.ndarray:
        """Best-so-far cost after each of the ``fes`` evaluations made."""
        return self._best_at[:self.fes].copy()

    def trace(self) -> tuple[np.ndarray, np.ndarray]:
        """(evaluation counts, best-so-far) on :func:`trace_grid`; after the last
        evaluation made the final best is carried forward."""
        g = trace_grid(self.max_fes)
        best = np.full(g.size, np.nan)
        if self.fes:
            idx = np.minimum(g, self.fes) - 1
            best = self._best_at[idx]
        return g, best

    def best_score(self) -> PathScore | None:
        if self.best_x is None or self.cost_model is None:
            return None
        return self.cost_model.score(self.best_x)
