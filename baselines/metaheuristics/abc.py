"""ABC: artificial bee colony (Karaboga 2005; Karaboga & Basturk 2007).

P food sources (one employed bee each). One cycle:

1. employed bees: for every source x_i a candidate v_i equals x_i except in
   one random coordinate j, v_ij = x_ij + phi (x_ij - x_kj) with k != i a
   random source and phi uniform in [-a, a] (Karaboga's Eq. 2.2 with the
   acceleration bound a); v_i replaces x_i when strictly better, otherwise
   the source's trial counter grows by one;
2. onlooker bees: ``n_onlookers`` = onlooker_ratio * P bees pick sources by
   roulette on fit_i = 1 / (1 + f_i) (1 + |f_i| for negative costs), the
   probability p_i = fit_i / sum fit (Eq. 2.1), and make the same move from
   the chosen source;
3. scout bee: the source with the most trials is abandoned when its counter
   exceeds limit = round(limit_factor * dim * P) and replaced by a uniformly
   random one (at most one scout per cycle, as in Karaboga's algorithm).

Each phase is scored in one call (the employed and onlooker batches from the
sources as they stand at the start of the phase; when several onlookers pick
the same source its best candidate is the one compared). Coordinates outside
the box are clipped.

The random draws and the onlookers' roulette are numpy calls; the moves,
the greedy replacements and the trial counters run in compiled kernels that
perform the same floating-point operations in the same order as the array
expressions they stand for, so seeded runs give the same numbers as a plain
numpy formulation.

Settings (paper Table 1): onlookers = popSize, abandon limit
0.6 * dimSize * popSize, a = 1, population 30.
"""
from __future__ import annotations

import numpy as np

from rp2b.compiled import njit
from rp2b.planner import Planner, SettingsError
from rp2b.registry import register

from ._common import clip_value, roulette, uniform_population


def abc_fitness(f: np.ndarray) -> np.ndarray:
    """Karaboga's fitness of a cost: 1 / (1 + f) for f >= 0, 1 + |f| otherwise."""
    return np.where(f >= 0, 1.0 / (1.0 + np.abs(f)), 1.0 + np.abs(f))


@njit
def _moves(X, src, u, a, lb, ub):
    """One-coordinate moves from sources ``src``: partner k = int(u0 (P - 1)) shifted past
    the source, coordinate j = int(u1 D), phi = a (2 u2 - 1); rows clipped like ``_common.clip``."""
    P, D = X.shape
    n = src.size
    V = np.empty((n, D))
    for i in range(n):
        s = src[i]
        k = int(u[0, i] * (P - 1))
        if k >= s:                       # partner k != source
            k += 1
        j = int(u[1, i] * D)
        phi = a * (2.0 * u[2, i] - 1.0)
        for d in range(D):
            V[i, d] = X[s, d]
        V[i, j] = V[i, j] + phi * (X[s, j] - X[k, j])
        for d in range(D):
            y = V[i, d]
            V[i, d] = clip_value(y, lb[d], ub[d])   # as _common.clip
    return V


@njit
def _employed(X, f, trials, V, fv):
    """Greedy replacement of the employed phase: a candidate replaces its source when
    strictly better (trial counter reset), else the source's trial counter grows."""
    P, D = X.shape
    for i in range(P):
        if fv[i] < f[i]:
            for d in range(D):
                X[i, d] = V[i, d]
            f[i] = fv[i]
            trials[i] = 0
        else:
            trials[i] += 1


@njit
def _onlookers(X, f, trials, src, V, fv):
    """Each chosen source's best candidate (least cost, the first one among equal costs,
    NaN last) replaces it when strictly better; otherwise its trial counter grows by the
    number of onlookers that chose it. Returns the index of the most tried source."""
    P, D = X.shape
    best = np.full(P, -1, np.int64)
    counts = np.zeros(P, np.int64)
    for i in range(src.size):
        s = src[i]
        counts[s] += 1
        b = best[s]
        if b < 0 or (fv[b] != fv[b] and fv[i] == fv[i]) or fv[i] < fv[b]:
            best[s] = i
    for s in range(P):
        b = best[s]
        if b < 0:
            continue
        if fv[b] < f[s]:
            for d in range(D):
                X[s, d] = V[b, d]
            f[s] = fv[b]
            trials[s] = 0
        else:
            trials[s] += counts[s]
    i_max = 0
    for s in range(1, P):
        if trials[s] > trials[i_max]:
            i_max = s
    return i_max


@register
class ABC(Planner):
    name = "ABC"
    family = "metaheuristic"
    reference = ("Karaboga D (2005) An idea based on honey bee swarm for numerical optimization. "
                 "Tech Rep TR06, Erciyes University; Karaboga D, Basturk B (2007) J Glob Optim 39:459-471")
    defaults = {
        "pop_size": 30,          # food sources = employed bees
        "onlooker_ratio": 1.0,   # onlooker bees = ratio * pop_size (Table 1: popSize)
        "limit_factor": 0.6,     # abandon limit = round(factor * dim * pop_size) (Table 1)
        "a": 1.0,                # phi uniform in [-a, a] (Table 1)
    }

    def solve(self, problem, rng):
        s = self.settings
        P = s["pop_size"]
        if P < 2:
            raise SettingsError("ABC needs pop_size >= 2")
        self.rng = rng
        self.lb, self.ub = problem.lb, problem.ub
        n_onl = max(1, int(round(s["onlooker_ratio"] * P)))
        limit = int(round(s["limit_factor"] * problem.dim * P))
        self.info.update(limit=limit, scouts=0)
        self.X = uniform_population(rng, self.lb, self.ub, P)
        self.f = problem.evaluate(self.X)
        trials = np.zeros(P, dtype=np.int64)
        idx = np.arange(P)
        acc = float(s["a"])
        while True:
            # employed bees
            V = _moves(self.X, idx, rng.random((3, P)), acc, self.lb, self.ub)
            fv = problem.evaluate(V)
            _employed(self.X, self.f, trials, V, fv)
            # onlooker bees: roulette on the fitness (Eq. 2.1)
            src = roulette(rng, abc_fitness(self.f), n_onl)
            V = _moves(self.X, src, rng.random((3, src.size)), acc, self.lb, self.ub)
            fv = problem.evaluate(V)
            i = _onlookers(self.X, self.f, trials, src, V, fv)
            # scout bee
            if trials[i] > limit:
                x = uniform_population(rng, self.lb, self.ub, 1)
                self.X[i] = x[0]
                trials[i] = 0
                self.info["scouts"] += 1
                self.f[i] = problem.evaluate(x)[0]
            self.iterations += 1
