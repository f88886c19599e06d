"""SA: population simulated annealing (Kirkpatrick et al. 1983; population
variant of Heris 2015).

Every member of the population proposes ``n_move`` neighbours: each
coordinate is perturbed with probability mu by Gaussian noise of standard
deviation sigma (sigma = sigma_frac (ub - lb) initially) and clipped to the
box. All P * n_move neighbours are scored in one call and sorted by cost; the
k-th best neighbour competes with member k: it replaces it when not worse,
otherwise with the Metropolis probability exp(-Delta / T) where
Delta = (f_new - f_k) / |f_k| is the relative worsening. After
``max_sub_iter`` such sub-iterations at a fixed temperature, T <- alpha T
and sigma <- sigma_damp sigma (the schedule of the reference implementation).

``delta="absolute"`` uses Delta = f_new - f_k, the Metropolis rule of
Kirkpatrick et al. on the cost itself (docs/fidelity.md); with T0 = 0.1 and
path costs of 5 to 50 it accepts almost no worsening.

Settings (paper Table 1): T0 = 0.1, alpha = 0.99, mu = 0.5, 5 neighbours per
individual, 20 sub-iterations per temperature, population 30.
"""
from __future__ import annotations

import numpy as np

from rp2b.planner import AskTellPlanner
from rp2b.registry import register

from ._common import clip, uniform_population

_TINY = 1e-300


@register
class SA(AskTellPlanner):
    name = "SA"
    family = "metaheuristic"
    reference = ("Kirkpatrick S, Gelatt CD, Vecchi MP (1983) Optimization by simulated annealing. "
                 "Science 220:671-680; Heris MK (2015) Simulated annealing in MATLAB (YPEA105), "
                 "population variant")
    defaults = {
        "pop_size": 30,
        "T0": 0.1,            # initial temperature (Table 1)
        "alpha": 0.99,        # temperature reduction rate (Table 1)
        "mu": 0.5,            # probability that a coordinate is perturbed (Table 1)
        "n_move": 5,          # neighbours per individual (Table 1)
        "max_sub_iter": 20,   # sub-iterations per temperature (Table 1)
        "sigma_frac": 0.1,    # initial mutation std, fraction of (ub - lb) (reference implementation)
        "sigma_damp": 0.98,   # mutation std reduction per temperature step (reference implementation)
        "delta": "relative",  # Metropolis on (f_new - f) / |f| (reference implementation); "absolute": f_new - f
    }
    choices = {"delta": ("relative", "absolute")}

    def setup(self, problem, rng):
        s = self.settings
        self.lb, self.ub = problem.lb, problem.ub
        self.T = s["T0"]
        self.sigma = s["sigma_frac"] * (self.ub - self.lb)
        self.sub_iter = 0
        self.X = None
        self.info["temperature_steps"] = 0

    def ask(self):
        rng, s = self.rng, self.settings
        if self.X is None:
            return uniform_population(rng, self.lb, self.ub, s["pop_size"])
        Y = np.repeat(self.X, s["n_move"], axis=0)
        mask = rng.random(Y.shape) <= s["mu"]
        Y = Y + mask * (self.sigma * rng.standard_normal(Y.shape))
        return clip(Y, self.lb, self.ub)

    def tell(self, X, f):
        if self.X is None:
            self.X, self.f = X.copy(), f.copy()
            return
        P = self.X.shape[0]
        order = np.argsort(f, kind="stable")[:P]
        Xn, fn = X[order], f[order]
        if self.settings["delta"] == "relative":
            delta = (fn - self.f) / np.maximum(np.abs(self.f), _TINY)
        else:
            delta = fn - self.f
        with np.errstate(over="ignore"):
            p_acc = np.exp(-np.maximum(delta, 0.0) / self.T)
        accept = (fn <= self.f) | (self.rng.random(P) <= p_acc)
        self.X[accept] = Xn[accept]
        self.f[accept] = fn[accept]
        self.sub_iter += 1
        if self.sub_iter == self.settings["max_sub_iter"]:
            self.sub_iter = 0
            self.T *= self.settings["alpha"]
            self.sigma = self.sigma * self.settings["sigma_damp"]
            self.info["temperature_steps"] += 1
