"""Moth-Flame Optimization (MFO), Mirjalili 2015.

S. Mirjalili, "Moth-flame optimization algorithm: A novel nature-inspired
heuristic paradigm", Knowledge-Based Systems 89, 228-249 (2015).

Flames are the best N positions found so far, sorted by cost (Sec. 3.2:
after every iteration the moths and the previous flames are merged and the
best N kept). Moth i flies a logarithmic spiral around its flame
(Eqs. 3.12-3.13)::

    M_i <- D_i * exp(b t) * cos(2 pi t) + F_j,   D_i = |F_j - M_i|,

with t = (a - 1) * U(0, 1) + 1 per moth and coordinate (t in [a, 1]) and
a falling linearly from -1 to -2. The number of flames falls linearly
(Eq. 3.14), flame_no = round(N - l (N - 1) / T); moth i uses flame
j = min(i, flame_no) (1-based), so the moths beyond flame_no all circle the
last remaining flame. With an evaluation budget, l / T = FEs used / MaxFEs
when the move is made. New positions are clipped to the box.

The flame merge (numpy's stable argsort) and the draws are numpy's; the
gathers, the spiral arithmetic and the clip run in two numba kernels, with
exp and cos left to numpy between them (its SIMD versions may round
differently from libm), so the numbers are those of the plain numpy
expressions.
"""
from __future__ import annotations

import math

import numpy as np

from rp2b.compiled import njit
from rp2b.planner import AskTellPlanner
from rp2b.problem import Problem
from rp2b.registry import register

from ._common import clip_value, linear_schedule, stacked_rows, uniform_population

__all__ = ["MFO"]


@njit
def _flames_and_exponents(flames, flame_f, X, pool_f, order, n, r, a, b, two_pi):
    """The n best of flames + moths (``order`` = stable argsort of ``pool_f``),
    and the spiral's exponents b t and angles 2 pi t, t = (a - 1) r + 1."""
    D = X.shape[1]
    F, Ff = stacked_rows(flames, X, pool_f, order, min(n, order.size))
    P = r.shape[0]
    bt = np.empty((P, D))
    ct = np.empty((P, D))
    am1 = a - 1.0
    for i in range(P):
        for d in range(D):
            t = am1 * r[i, d] + 1.0
            bt[i, d] = b * t
            ct[i, d] = two_pi * t
    return F, Ff, bt, ct


@njit
def _spiral(M, F, flame_no, E, C, lb, ub):
    """Eq. (3.12): |F_j - M_i| exp(b t) cos(2 pi t) + F_j, j = min(i, flame_no - 1),
    clipped to the box like ``_common.clip`` (NaN goes to the lower bound)."""
    P, D = M.shape
    Y = np.empty((P, D))
    for i in range(P):
        j = min(i, flame_no - 1)
        for d in range(D):
            fj = F[j, d]
            y = abs(fj - M[i, d]) * E[i, d] * C[i, d] + fj
            Y[i, d] = clip_value(y, lb[d], ub[d])   # as _common.clip
    return Y


@register
class MFO(AskTellPlanner):
    """Moth-Flame Optimization with the flame-merging of Sec. 3.2."""

    name = "MFO"
    family = "metaheuristic"
    reference = ("S. Mirjalili, Moth-flame optimization algorithm: A novel nature-inspired "
                 "heuristic paradigm, Knowledge-Based Systems 89:228-249, 2015")
    kind = "waypoint"
    defaults = {
        "pop_size": 30,    # moths (population 30, Reda et al. 2025 Table 1)
        "b": 1.0,          # spiral shape constant (Eq. 3.12)
        "a_start": -1.0,   # t is drawn from [a, 1]; a goes linearly from -1 ...
        "a_end": -2.0,     # ... to -2 over the run
    }

    def setup(self, problem: Problem, rng: np.random.Generator) -> None:
        if self.settings["pop_size"] < 1:
            raise ValueError("MFO needs pop_size >= 1")
        self.problem = problem
        self.lb, self.ub = problem.lb, problem.ub
        self.n = int(self.settings["pop_size"])
        self.M = uniform_population(rng, self.lb, self.ub, self.n)
        self.flames = np.empty((0, problem.dim))
        self.flame_f = np.empty(0)
        self.flame_no: int | None = None
        self.a: float | None = None

    def ask(self) -> np.ndarray:
        return self.M

    def tell(self, X: np.ndarray, f: np.ndarray) -> None:
        n = self.n
        pool_f = np.concatenate([self.flame_f, f])
        order = np.argsort(pool_f, kind="stable")      # older flames win ties
        p, s = self.problem, self.settings
        frac_fes, T = p.fes, p.max_fes
        # Eq. (3.14), rounded half up as MATLAB's round
        flame_no = int(math.floor(n - min(frac_fes / T, 1.0) * (n - 1) + 0.5))
        flame_no = max(1, min(flame_no, n, pool_f.size))
        self.flame_no = flame_no
        self.a = a = linear_schedule(s["a_start"], s["a_end"], frac_fes, T)
        r = self.rng.random(self.M.shape)
        self.flames, self.flame_f, bt, ct = _flames_and_exponents(
            self.flames, self.flame_f, X, pool_f, order, n, r, a, float(s["b"]), 2.0 * np.pi)
        self.M = _spiral(self.M, self.flames, flame_no, np.exp(bt), np.cos(ct), self.lb, self.ub)
        self.info["final_flame_no"] = flame_no
