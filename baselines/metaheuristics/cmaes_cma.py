"""CMA-ES (Hansen & Ostermeier 2001) run through the ``cma`` package: ``CMAES-cma``.

The strategy, its parameters, start, box map and restart rule are those of
``CMAES`` (module ``cmaes``, the compiled implementation, which documents
them); this planner runs them through ``cma.CMAEvolutionStrategy`` (ask/tell
over whole populations), as ``CMAES`` did before the compiled version
replaced it as the default. Kept by name: it is the check that the compiled
version runs the same algorithm (docs/baselines.md compares the two on the 50
maps), and it can switch on ``cma``'s rank-mu and active updates. A record of
``CMAES`` from before the change is reproduced bit for bit by this planner
given the same seed (a test does).

The mapping onto ``cma``:

- lambda: ``popsize`` option (cma's default is the same formula);
- mu: ``CMA_mu`` option (cma's default is lambda // 2), weights cma's default
  w_i ~ ln((lambda + 1)/2) - ln i for i <= mu;
- c_c and c_cov: the ES attributes ``cc_dynamic`` and ``c1_dynamic`` (cma's
  hooks for user-given learning rates); rank-mu update off
  (``CMA_rankmu = 0``) and active/negative update off (``CMA_active =
  False``), so the covariance learns from p_c only, as in 2001;
- c_sigma = 4/(n + 4) and d_sigma = 1/c_sigma + 1: the attributes ``cs`` and
  ``damps`` of cma's CSA step-size adaptation object (``es.adapt_sigma``);
- bounds: every candidate is mapped into the box by :class:`LinQuadBox`
  (bit-identical to cma's ``BoundTransform``) and cma is told the genotypes
  it produced (the very arrays of its ``ask``) with their costs;
- random numbers come from the run's Generator (cma's ``randn`` option; cma's
  own seeding is switched off); the budget is enforced by the problem;
- restarts: when one of cma's own termination criteria fires, the ES is
  restarted from a new uniform mean with the same settings.
"""
from __future__ import annotations

import warnings

import numpy as np

from rp2b.planner import AskTellPlanner
from rp2b.problem import Problem
from rp2b.registry import register

from ._common import clip
from .cmaes import CMAES_CHOICES, CMAES_DEFAULTS, LinQuadBox, cmaes_parameters, restart_or_finish

__all__ = ["CMAESCma"]


@register
class CMAESCma(AskTellPlanner):
    """CMA-ES (Hansen & Ostermeier 2001) on ``cma``; ``None`` settings take the
    formulas of :func:`cmaes_parameters`."""

    name = "CMAES-cma"
    family = "metaheuristic"
    studies = ()                    # by name only: the compiled CMAES is the default
    reference = ("N. Hansen, A. Ostermeier, Completely Derandomized Self-Adaptation in "
                 "Evolution Strategies, Evolutionary Computation 9(2):159-195, 2001")
    kind = "waypoint"
    defaults = {**CMAES_DEFAULTS,
                "rank_mu": False,   # add cma's rank-mu update (not in the 2001 algorithm)
                "active": False}    # add cma's active (negative) update (not in the 2001 algorithm)
    choices = dict(CMAES_CHOICES)

    def setup(self, problem: Problem, rng: np.random.Generator) -> None:
        import cma

        self._cma = cma
        self.problem = problem
        self.lb, self.ub = problem.lb, problem.ub
        self.n = problem.dim
        self.params = cmaes_parameters(self.n, self.settings)
        self._box = LinQuadBox(self.lb, self.ub)   # coordinate-wise, broadcast over the population
        self.restarts = 0
        self.info["restarts"] = 0
        self.info.update({k: v for k, v in self.params.items()})
        self._new_es()

    def _randn(self, *shape) -> np.ndarray:
        return self.rng.standard_normal(shape)

    def _new_es(self) -> None:
        s, p = self.settings, self.params
        if s["x0"] == "centre":
            x0 = 0.5 * (self.lb + self.ub)
        else:
            x0 = self.lb + self.rng.random(self.n) * (self.ub - self.lb)
        opts = {
            "popsize": p["popsize"], "CMA_mu": p["mu"],
            "CMA_rankmu": 1.0 if s["rank_mu"] else 0.0, "CMA_active": bool(s["active"]),
            "CMA_stds": (self.ub - self.lb).tolist(),
            "randn": self._randn, "seed": np.nan,
            "maxfevals": np.inf, "maxiter": np.inf,
            "verbose": -9, "verb_disp": 0, "verb_log": 0,
        }
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            es = self._cma.CMAEvolutionStrategy(x0.tolist(), float(s["sigma0"]), opts)
        es.cc_dynamic = p["cc"]          # c_c
        es.c1_dynamic = p["c_cov"]       # c_cov of the rank-one update
        es.adapt_sigma.cs = p["cs"]      # c_sigma
        es.adapt_sigma.damps = p["damps"]  # d_sigma
        self.es = es

    def to_box(self, G) -> np.ndarray:
        """Genotypes (lambda, n) -> points in the box (cma's linear-quadratic box map)."""
        return clip(self._box(G), self.lb, self.ub)   # the clip only guards against NaN / round-off

    def ask(self) -> np.ndarray:
        self._geno = self.es.ask()        # cma's list of lambda arrays, told back unchanged
        return self.to_box(self._geno)

    def tell(self, X: np.ndarray, f: np.ndarray) -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.es.tell(self._geno, np.asarray(f, dtype=float).tolist())
            stop = self.es.stop()
        if stop:
            restart_or_finish(self)
