"""GA: real-coded genetic algorithm with the settings of Koohi et al. (2018).

Koohi et al. compare against the real-coded GA of Heris's reference
implementation (Yarpiz YPEA101), which fixes the operators the paper's
one-line settings leave open. One generation:

- crossover: nc = 2 round(P_c P / 2) children from nc/2 parent pairs, each
  parent chosen by tournament selection (``tournament_size`` members drawn
  without replacement, the cheapest wins); arithmetic (blend) crossover
  y1 = a x1 + (1 - a) x2, y2 = a x2 + (1 - a) x1 with a drawn per coordinate
  uniformly in [-gamma, 1 + gamma];
- mutation: nm = round(P_m P) mutants, each of a uniformly chosen member;
  ceil(mu dim) randomly chosen coordinates get Gaussian noise of standard
  deviation sigma_frac (ub - lb);
- survivor selection: parents, children and mutants are merged and the best
  P kept ((mu + lambda) truncation, elitist).

Children and mutants are scored together in one call (33 rows for P = 30).
Coordinates outside the box are clipped.

A generation's random numbers are drawn with numpy first (same calls, same
order as the operators use them), then one numba kernel runs the
tournaments, crossover, mutation and clip with the same floating-point
operations as the numpy expressions; survivor selection ranks with numpy's
stable argsort and gathers in a kernel. Seeded runs give the same numbers.

Settings (paper Table 1): tournament size 3, P_c = 0.8, P_m = 0.3,
mutation rate mu = 0.02, population 30.
"""
from __future__ import annotations

import math

import numpy as np

from rp2b.compiled import njit
from rp2b.planner import AskTellPlanner, SettingsError
from rp2b.registry import register

from ._common import _distinct, clip_rows_inplace, stacked_rows, uniform_population


@njit
def _offspring(X, f, Ut, a, um, Uc, z, half, nm, n_coords, sigma, lb, ub):
    """Children and mutants of one generation, clipped like ``_common.clip``
    (NaN goes to the lower bound).

    Ut (2 half, tournament_size): uniforms of the tournaments (distinct
    members as ``_common.random_indices``; the cheapest wins, the first on
    ties, as ``np.argmin``); a (half, D): blend factors; um (nm,): the mutated
    members; Uc (nm, n_coords): uniforms of the mutated coordinates; z: their
    standard normal steps (row-major)."""
    P, D = X.shape
    Y = np.empty((2 * half + nm, D))
    if half > 0:
        cand = _distinct(Ut, P, False)
        win = np.empty(2 * half, np.int64)
        for i in range(2 * half):
            b = 0
            fb = f[cand[i, 0]]
            for m in range(1, cand.shape[1]):
                if fb != fb:
                    break
                v = f[cand[i, m]]
                if v != v or v < fb:
                    b, fb = m, v
            win[i] = cand[i, b]
        for i in range(half):
            x1, x2 = win[i], win[half + i]
            for d in range(D):
                p1, p2 = X[x1, d], X[x2, d]
                ad = a[i, d] * (p1 - p2)
                Y[i, d] = p2 + ad               # a p1 + (1 - a) p2
                Y[half + i, d] = p1 - ad        # a p2 + (1 - a) p1
    if nm > 0:
        cols = _distinct(Uc, D, False)
        for i in range(nm):
            src = int(um[i] * P)
            r = 2 * half + i
            for d in range(D):
                Y[r, d] = X[src, d]
            for m in range(n_coords):
                c = cols[i, m]
                Y[r, c] = Y[r, c] + sigma[c] * z[i * n_coords + m]
    clip_rows_inplace(Y, lb, ub)
    return Y


@register
class GA(AskTellPlanner):
    name = "GA"
    family = "metaheuristic"
    reference = ("Koohi SZ, Hamid NAWA, Othman M, Ibragimov G (2018) Raccoon optimization algorithm. "
                 "IEEE Access 7:5383-5399 (real-coded GA settings); Holland JH (1975) Adaptation in "
                 "natural and artificial systems")
    defaults = {
        "pop_size": 30,
        "tournament_size": 3,  # Table 1
        "pc": 0.8,             # crossover percentage P_c (Table 1)
        "pm": 0.3,             # mutation percentage P_m (Table 1)
        "mu": 0.02,            # mutation rate: fraction of coordinates mutated (Table 1)
        "gamma": 0.05,         # blend-crossover extension (reference implementation)
        "sigma_frac": 0.1,     # mutation step, fraction of (ub - lb) (reference implementation)
    }

    def setup(self, problem, rng):
        s = self.settings
        P = s["pop_size"]
        if not 1 <= s["tournament_size"] <= P:
            raise SettingsError("GA: tournament_size must be between 1 and pop_size")
        self.lb, self.ub = problem.lb, problem.ub
        self.nc = 2 * int(round(s["pc"] * P / 2))
        self.nm = int(round(s["pm"] * P))
        if self.nc + self.nm == 0:
            raise SettingsError("GA: pc and pm give no offspring")
        self.n_mut_coords = max(1, min(problem.dim, math.ceil(s["mu"] * problem.dim)))
        self.sigma = s["sigma_frac"] * (self.ub - self.lb)
        self.X = None

    def ask(self):
        rng, s = self.rng, self.settings
        if self.X is None:
            return uniform_population(rng, self.lb, self.ub, s["pop_size"])
        P, D = self.X.shape
        half, nm = self.nc // 2, self.nm
        Ut = a = um = Uc = z = None
        if half:
            # tournaments: tournament_size distinct members each (random_indices' draws)
            Ut = rng.random((2 * half, s["tournament_size"]))
            a = rng.uniform(-s["gamma"], 1.0 + s["gamma"], (half, D))
        if nm:
            um = rng.random(nm)
            Uc = rng.random((nm, self.n_mut_coords))
            z = rng.standard_normal(nm * self.n_mut_coords)
        if not half:
            Ut, a = np.empty((0, 1)), np.empty((0, D))
        if not nm:
            um, Uc, z = np.empty(0), np.empty((0, 1)), np.empty(0)
        return _offspring(self.X, self.f, Ut, a, um, Uc, z, half, nm, self.n_mut_coords,
                          self.sigma, self.lb, self.ub)

    def tell(self, X, f):
        if self.X is None:
            self.X, self.f = X.copy(), f.copy()
            return
        allf = np.concatenate([self.f, f])
        keep = np.argsort(allf, kind="stable")
        self.X, self.f = stacked_rows(self.X, X, allf, keep, self.settings["pop_size"])
