"""FA: firefly algorithm (Yang 2009) in the form used by Koohi et al. (2018).

Every firefly i moves toward every brighter (cheaper) firefly j:
    x_ij' = x_i + beta0 exp(-gamma r_ij^m) U (x_j - x_i) + alpha e,
with r_ij = ||x_i - x_j|| / dmax (dmax = ||ub - lb||, so that gamma = 1 is
meaningful on any box), U uniform in [0, 1] and e uniform in
[-delta, delta] per coordinate (delta = delta_frac (ub - lb), the "uniform
mutation range"); each move is clipped and scored. All moves of an
iteration (one per pair i, j with f_j < f_i, at most N (N - 1) / 2) are
scored in one call; firefly i's best move joins the population, and the
best N of old and new fireflies survive. alpha <- alpha_damp * alpha after
every iteration. This is the attraction of Yang's Eq. (2)-(3) with the
distance normalisation, the evaluated per-pair moves and the elitist merge
of the reference implementation behind Koohi et al.'s settings. If no
firefly is brighter than another (all costs equal), every firefly makes
the random move x_i + alpha e instead, so the search never stalls.

``distance="raw"`` uses r_ij = ||x_i - x_j|| without the normalisation
(Yang 2009's form; with gamma = 1 on boxes several units wide the
attraction then vanishes beyond about one unit), see docs/fidelity.md.

Settings (paper Table 1): gamma = 1, beta0 = 2, alpha = 0.2 with damping
ratio 0.98, exponent m = 2, uniform mutation range 0.05 (ub - lb),
population 30.
"""
from __future__ import annotations

import numpy as np

from rp2b.planner import AskTellPlanner
from rp2b.registry import register

from ._common import clip, uniform_population


@register
class FA(AskTellPlanner):
    name = "FA"
    family = "metaheuristic"
    reference = ("Yang XS (2009) Firefly algorithms for multimodal optimization. SAGA 2009, LNCS 5792, "
                 "pp 169-178; settings of Koohi et al. (2018) IEEE Access 7:5383-5399")
    defaults = {
        "pop_size": 30,
        "gamma": 1.0,        # light absorption coefficient (Table 1)
        "beta0": 2.0,        # attractiveness at r = 0 (Table 1)
        "alpha": 0.2,        # randomisation weight, initial (Table 1)
        "alpha_damp": 0.98,  # alpha reduction per iteration (Table 1)
        "m": 2.0,            # distance exponent (Table 1)
        "delta_frac": 0.05,  # uniform mutation range, fraction of (ub - lb) (Table 1)
        "distance": "normalised",  # r_ij / ||ub - lb|| (reference implementation); "raw": Yang's r_ij
    }
    choices = {"distance": ("normalised", "raw")}

    def setup(self, problem, rng):
        self.lb, self.ub = problem.lb, problem.ub
        self.delta = self.settings["delta_frac"] * (self.ub - self.lb)
        self.dmax = float(np.linalg.norm(self.ub - self.lb)) if self.settings["distance"] == "normalised" else 1.0
        self.alpha = self.settings["alpha"]
        self.X = None

    def ask(self):
        rng, s = self.rng, self.settings
        if self.X is None:
            return uniform_population(rng, self.lb, self.ub, s["pop_size"])
        X, f = self.X, self.f
        N, D = X.shape
        I, J = np.nonzero(f[None, :] < f[:, None])   # pairs: j brighter than i (I sorted)
        if I.size == 0:
            I = np.arange(N)
            J = I
        diff = X[J] - X[I]
        r = np.sqrt(np.einsum("ij,ij->i", diff, diff)) / self.dmax
        beta = s["beta0"] * np.exp(-s["gamma"] * r ** s["m"])
        e = self.delta * rng.uniform(-1.0, 1.0, (I.size, D))
        Y = X[I] + beta[:, None] * rng.random((I.size, D)) * diff + self.alpha * e
        self.movers = I
        return clip(Y, self.lb, self.ub)

    def tell(self, X, f):
        if self.X is None:
            self.X, self.f = X.copy(), f.copy()
            return
        I = self.movers
        order = np.lexsort((f, I))                 # by mover, then cost
        first = np.ones(order.size, dtype=bool)
        first[1:] = I[order][1:] != I[order][:-1]
        best = order[first]                        # each mover's best move
        allX = np.vstack([self.X, X[best]])
        allf = np.concatenate([self.f, f[best]])
        keep = np.argsort(allf, kind="stable")[: self.settings["pop_size"]]
        self.X, self.f = allX[keep], allf[keep]
        self.alpha *= self.settings["alpha_damp"]
