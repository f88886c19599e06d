"""Whale Optimization Algorithm (WOA), Mirjalili & Lewis 2016.

S. Mirjalili, A. Lewis, "The Whale Optimization Algorithm", Advances in
Engineering Software 95, 51-67 (2016).

Every whale X picks one of three moves with the leader X* (the best
solution found so far):

- p < 0.5 and |A| < 1, encircling (Eqs. 2.1-2.2):
  X <- X* - A |C X* - X|;
- p < 0.5 and |A| >= 1, search for prey (Eqs. 2.7-2.8), X_rand a random
  whale of the current pod: X <- X_rand - A |C X_rand - X|;
- p >= 0.5, bubble-net spiral (Eq. 2.5):
  X <- |X* - X| exp(b l) cos(2 pi l) + X*, l ~ U(-1, 1);

with A = 2 a r1 - a, C = 2 r2 (Eqs. 2.3-2.4) and a falling linearly from 2
to 0. As in the authors' reference code, r1, r2, p and l are one random
number per whale per iteration (so |A| is a plain absolute value). With an
evaluation budget, t / T = FEs used / MaxFEs when the move is made. New
positions are clipped to the box.

The draws are numpy's, and so are exp and cos (its SIMD versions may round
differently from libm); the rest of a move (the coefficients, the choice of
move, the positions and the clip) runs in two numba kernels that perform the
same floating-point operations as the numpy expressions, so seeded runs give
the same numbers.
"""
from __future__ import annotations

import numpy as np

from rp2b.compiled import njit
from rp2b.planner import AskTellPlanner
from rp2b.problem import Problem
from rp2b.registry import register

from ._common import clip_value, linear_schedule, uniform_population

__all__ = ["WOA"]


@njit
def _spiral_args(U, b, two_pi):
    """The spiral's exponents b l and angles 2 pi l, l = 2 U[3] - 1 (Eq. 2.5)."""
    n = U.shape[1]
    bl = np.empty(n)
    cl = np.empty(n)
    for i in range(n):
        l = 2.0 * U[3, i] - 1.0
        bl[i] = b * l
        cl[i] = two_pi * l
    return bl, cl


@njit
def _moves(X, Xs, U, a, E, Cs, p_cut, lb, ub):
    """Every whale's move: the spiral (Eq. 2.5) when U[2] >= p_cut, otherwise
    encircling (Eq. 2.2, |A| < 1) or the search for prey around a random whale
    (Eq. 2.8); A = 2 a U[0] - a, C = 2 U[1] (Eqs. 2.3-2.4), the random whale
    min(floor(U[4] n), n - 1). Clipped to the box like ``_common.clip``
    (NaN goes to the lower bound). E, Cs: exp(b l) and cos(2 pi l)."""
    n, D = X.shape
    two_a = 2.0 * a
    Y = np.empty((n, D))
    for i in range(n):
        spiral = U[2, i] >= p_cut
        A = two_a * U[0, i] - a
        C = 2.0 * U[1, i]
        k = min(int(U[4, i] * n), n - 1)
        explore = abs(A) >= 1.0
        for d in range(D):
            x = X[i, d]
            if spiral:
                y = abs(Xs[d] - x) * E[i] * Cs[i] + Xs[d]
            else:
                ref = X[k, d] if explore else Xs[d]
                y = ref - A * abs(C * ref - x)
            Y[i, d] = clip_value(y, lb[d], ub[d])   # as _common.clip
    return Y


@register
class WOA(AskTellPlanner):
    """Whale Optimization Algorithm; ``a_start`` -> ``a_end`` over the budget."""

    name = "WOA"
    family = "metaheuristic"
    reference = ("S. Mirjalili, A. Lewis, The Whale Optimization Algorithm, "
                 "Advances in Engineering Software 95:51-67, 2016")
    kind = "waypoint"
    defaults = {
        "pop_size": 30,   # whales (population 30, Reda et al. 2025 Table 1)
        "b": 1.0,         # spiral shape constant (Eq. 2.5)
        "a_start": 2.0,   # a of Eq. (2.3) at t = 0 ...
        "a_end": 0.0,     # ... and at t = T
        "p_spiral": 0.5,  # probability of the spiral move (Eq. 2.6)
    }

    def setup(self, problem: Problem, rng: np.random.Generator) -> None:
        if self.settings["pop_size"] < 1:
            raise ValueError("WOA needs pop_size >= 1")
        self.problem = problem
        self.lb, self.ub = problem.lb, problem.ub
        self.n = int(self.settings["pop_size"])
        self.X = uniform_population(rng, self.lb, self.ub, self.n)
        self.leader: np.ndarray | None = None
        self.leader_f = np.inf
        self.a: float | None = None

    def ask(self) -> np.ndarray:
        return self.X

    def tell(self, X: np.ndarray, f: np.ndarray) -> None:
        i = int(np.argmin(f))
        if f[i] < self.leader_f:
            self.leader_f, self.leader = float(f[i]), X[i].copy()
        p, s, rng = self.problem, self.settings, self.rng
        self.a = a = linear_schedule(s["a_start"], s["a_end"], p.fes, p.max_fes)
        U = rng.random((5, self.n))                       # r1, r2, p, l, random whale per whale
        bl, cl = _spiral_args(U, float(s["b"]), 2.0 * np.pi)
        self.X = _moves(self.X, self.leader, U, a, np.exp(bl), np.cos(cl),
                        1.0 - s["p_spiral"], self.lb, self.ub)
