"""Grey Wolf Optimizer (GWO), Mirjalili, Mirjalili & Lewis 2014.

S. Mirjalili, S. M. Mirjalili, A. Lewis, "Grey Wolf Optimizer", Advances in
Engineering Software 69, 46-61 (2014).

The pack is led by alpha, beta and delta, the three best solutions found so
far (Sec. 3.2.3). Every wolf X moves to the mean of three positions
(Eqs. 3.5-3.7)::

    D_k = |C_k * X_k - X|,  X'_k = X_k - A_k * D_k,  X <- (X'_alpha + X'_beta + X'_delta) / 3

with A = 2 a r1 - a, C = 2 r2 (Eqs. 3.3-3.4), r1, r2 ~ U(0, 1) drawn afresh
for every wolf, leader and coordinate, and a falling linearly from 2 to 0.
With an evaluation budget, t / T = FEs used / MaxFEs when the move is made
(so a = 2 (1 - fes / max_fes)). New positions are clipped to the box, as in
the authors' reference code.

The draws and the leaders' ranking (numpy's stable argsort) are numpy's;
the leader update, Eqs. (3.3)-(3.7) and the clip run in one numba kernel
performing the same floating-point operations in the same order as the
numpy expressions (sums over the three leaders from 0.0, as numpy's
reduction), so seeded runs give the same numbers.
"""
from __future__ import annotations

import numpy as np

from rp2b.compiled import njit
from rp2b.planner import AskTellPlanner
from rp2b.problem import Problem
from rp2b.registry import register

from ._common import clip_value, linear_schedule, stacked_rows, uniform_population

__all__ = ["GWO"]


@njit
def _hunt(leaders, leader_f, X, pool_f, order, W, R, a, lb, ub):
    """New alpha, beta, delta (the first three of ``order``, the stable argsort
    of ``pool_f`` = old leaders' then the wolves' X costs) and the wolves W moved
    by Eqs. (3.3)-(3.7) with r1 = R[0:3], r2 = R[3:6], clipped to the box like
    ``_common.clip`` (NaN goes to the lower bound)."""
    P, D = W.shape
    L, Lf = stacked_rows(leaders, X, pool_f, order, 3)
    ls = np.empty(D)
    for d in range(D):
        acc = 0.0
        for k in range(3):
            acc += L[k, d]
        ls[d] = acc
    two_a = 2.0 * a
    Y = np.empty((P, D))
    for i in range(P):
        for d in range(D):
            w = W[i, d]
            acc = 0.0
            for k in range(3):
                A = R[k, i, d] * two_a - a                  # Eq. (3.3)
                C = R[3 + k, i, d] * 2.0                    # Eq. (3.4)
                acc += abs(C * L[k, d] - w) * A             # A_k D_k, Eq. (3.5)
            y = (ls[d] - acc) / 3.0                         # Eqs. (3.6)-(3.7)
            Y[i, d] = clip_value(y, lb[d], ub[d])   # as _common.clip
    return L, Lf, Y


@register
class GWO(AskTellPlanner):
    """Grey Wolf Optimizer; ``a_start`` -> ``a_end`` linearly over the evaluation budget."""

    name = "GWO"
    family = "metaheuristic"
    reference = ("S. Mirjalili, S. M. Mirjalili, A. Lewis, Grey Wolf Optimizer, "
                 "Advances in Engineering Software 69:46-61, 2014")
    kind = "waypoint"
    defaults = {
        "pop_size": 30,   # wolves (population 30, Reda et al. 2025 Table 1)
        "a_start": 2.0,   # convergence parameter a at t = 0 (Eq. 3.3)
        "a_end": 0.0,     # ... and at t = T
    }

    def setup(self, problem: Problem, rng: np.random.Generator) -> None:
        if self.settings["pop_size"] < 3:
            raise ValueError("GWO needs pop_size >= 3 (alpha, beta and delta)")
        self.problem = problem
        self.lb, self.ub = problem.lb, problem.ub
        self.n = int(self.settings["pop_size"])
        self.X = uniform_population(rng, self.lb, self.ub, self.n)
        self.leaders = np.empty((0, problem.dim))   # alpha, beta, delta (best first)
        self.leader_f = np.empty(0)
        self.a: float | None = None

    def ask(self) -> np.ndarray:
        return self.X

    def tell(self, X: np.ndarray, f: np.ndarray) -> None:
        # the three best solutions obtained so far (stable: older leaders win ties)
        pool_f = np.concatenate([self.leader_f, f])
        order = np.argsort(pool_f, kind="stable")
        p = self.problem
        self.a = a = linear_schedule(self.settings["a_start"], self.settings["a_end"], p.fes, p.max_fes)
        R = self.rng.random((6,) + self.X.shape)          # r1 (leaders 0-2) and r2 (3-5)
        self.leaders, self.leader_f, self.X = _hunt(self.leaders, self.leader_f, X, pool_f, order,
                                                    self.X, R, a, self.lb, self.ub)
        self.info["final_a"] = a
