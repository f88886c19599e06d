"""CMA-ES, Hansen & Ostermeier 2001, run through the ``cma`` package.

N. Hansen, A. Ostermeier, "Completely Derandomized Self-Adaptation in
Evolution Strategies", Evolutionary Computation 9(2), 159-195 (2001).

The (mu_W, lambda)-CMA-ES of the 2001 paper: weighted recombination of the
mu = lambda/2 best of lambda = 4 + floor(3 ln n) offspring, cumulative
step-size adaptation (c_sigma, d_sigma = 1/c_sigma + 1) and the rank-one
covariance update through the evolution path (c_c = 4/(n + 4),
c_cov = 2/(n + sqrt 2)^2), n the search dimension. These are mapped onto
``cma.CMAEvolutionStrategy`` (ask/tell over whole populations):

- lambda: ``popsize`` option (cma's default is the same formula);
- mu: ``CMA_mu`` option (cma's default is lambda // 2), weights cma's default
  w_i ~ ln((lambda + 1)/2) - ln i for i <= mu;
- c_c and c_cov: the ES attributes ``cc_dynamic`` and ``c1_dynamic`` (cma's
  hooks for user-given learning rates); rank-mu update off
  (``CMA_rankmu = 0``) and active/negative update off (``CMA_active =
  False``), so the covariance learns from p_c only, as in 2001;
- c_sigma = 4/(n + 4) and d_sigma = 1/c_sigma + 1: the attributes ``cs`` and
  ``damps`` of cma's CSA step-size adaptation object (``es.adapt_sigma``).

Bounds: the ES searches an unbounded genotype space and every candidate is
mapped into the box by :class:`LinQuadBox`, our implementation of cma's
periodic linear-quadratic box map (the map of
``cma.transformations.BoxConstraintsLinQuadTransformation``, behind cma's
``BoundTransform`` boundary handler, with cma's default margin widths
``margin_width2``): the identity on [lb + al, ub - au], quadratic on
[lb - al, lb + al] and [ub - au, ub + au] with al = min((ub - lb)/2,
max(1, |lb|)/20) and au likewise with ub, mirrored at lb - al and ub + au
and periodic beyond (period 2 (ub - lb + al + au)). It does the
same floating-point operations in the same order as cma's transformation,
so the points are bit-identical to cma's (the tests compare the two, far
outside the box too); it maps the (lambda, n) population in one compiled
(numba) pass with per-coordinate constants computed once in ``setup``, and
the run never calls cma's transformation. The mapped points are
scored and cma is told the genotypes it produced (the very arrays of its
``ask``) with those costs.

Start: mean uniform in the box, sigma0 = 0.3 (ub - lb) per coordinate
(``CMA_stds``). Random numbers come from the run's Generator (cma's ``randn``
option; cma's own seeding is switched off). The budget is enforced by the
problem, not by cma. When one of cma's termination criteria fires (e.g.
tolfun, tolx, stagnation) before the budget is spent, the ES is restarted
from a new uniform mean with the same settings; the number of restarts is
recorded in ``info["restarts"]``. ``restart=False`` ends the run at the
first stop instead, as the 2001 algorithm does (no restarts); the budget
left is then not used. docs/fidelity.md measures both, and the settings
``rate_dimension="waypoints"`` (Table 1's c_c and c_cov in nd),
``popsize``, ``popsize_factor`` and ``sigma0`` against the paper's ranking.
"""
from __future__ import annotations

import math
import warnings

import numpy as np
from numba import njit

from rp2b.planner import AskTellPlanner
from rp2b.problem import Problem
from rp2b.registry import register

from ._common import clip

__all__ = ["CMAES", "LinQuadBox", "cmaes_parameters"]


class LinQuadBox:
    """cma's periodic linear-quadratic box map over a whole population at once.

    The map of ``cma.transformations.BoxConstraintsLinQuadTransformation``
    (cma 4.6.0, default margin widths), coordinate-wise for finite bounds
    lb < ub, with w = ub - lb, al = min(w/2, max(1, |lb|)/20) and
    au = min(w/2, max(1, |ub|)/20), applied in this order:

    1. shift by whole periods r = 2 (w + al + au) into [s, s + r),
       s = lb - 2 al - w/2, where y < s or y > ub + 2 au + w/2;
    2. mirror at ub + au where y > ub + au;
    3. mirror at lb - al where y < lb - al;
    4. y = lb + (y - (lb - al))^2 / (4 al) where y < lb + al;
    5. y = ub - (y - (ub + au))^2 / (4 au) where y > ub - au;

    the identity elsewhere. Each step is written with the same operations as
    cma's, and the constants are computed with cma's expressions, so the
    result equals cma's bit for bit. Calling it maps genotypes of shape
    (..., n) (an array or a list of rows; a new array is returned, the input
    is not modified). The constants are computed once per box; the map runs
    in one compiled pass over the population (cma's own version makes about
    25 masked numpy calls per population, which cost more than the
    arithmetic at lambda x n = 15 x 40).

    >>> box = LinQuadBox(np.array([0.0]), np.array([10.0]))
    >>> box.al.tolist(), box.au.tolist(), box.period.tolist()
    ([0.05], [0.5], [21.1])
    >>> box(np.array([[5.0], [-0.05], [10.5], [-0.5], [5.0 + 21.1]])).ravel().tolist()
    [5.0, 0.0, 10.0, 0.4, 5.0]
    """

    def __init__(self, lb: np.ndarray, ub: np.ndarray) -> None:
        lb = np.array(lb, dtype=float).ravel()
        ub = np.array(ub, dtype=float).ravel()
        if lb.shape != ub.shape or not (np.all(np.isfinite(lb)) and np.all(np.isfinite(ub))):
            raise ValueError("LinQuadBox needs finite bounds lb, ub of the same length")
        if np.any(lb >= ub):
            raise ValueError("LinQuadBox needs lb < ub in every coordinate")
        w = ub - lb
        al = np.minimum(w / 2, np.maximum(1.0, np.abs(lb)) / 20)   # cma's margin_width2
        au = np.minimum(w / 2, np.maximum(1.0, np.abs(ub)) / 20)
        self.lb, self.ub, self.al, self.au = lb, ub, al, au
        self.far_lo = lb - 2 * al - w / 2.0        # = the start s of a period
        self.far_hi = ub + 2 * au + w / 2.0
        self.period = 2 * (ub - lb + al + au)
        self.mirror_lo = lb - al                   # the quadratic's vertex below lb
        self.mirror_hi = ub + au
        self.lin_lo = lb + al                      # the identity on [lin_lo, lin_hi]
        self.lin_hi = ub - au

        # one row per constant, so the kernel reads them column by column
        self._consts = np.ascontiguousarray(np.stack([
            self.far_lo, self.far_hi, self.period, self.mirror_lo, self.mirror_hi,
            self.lin_lo, self.lin_hi, lb, ub, al, au]))

    def __call__(self, G) -> np.ndarray:
        y = np.array(G, dtype=float, order="C")    # a copy, mapped in place
        if y.shape[-1] != self.lb.size:
            raise ValueError(f"LinQuadBox for n = {self.lb.size} got shape {y.shape}")
        _linquad_inplace(y.reshape(-1, self.lb.size), self._consts)
        return y


@njit(cache=True)
def _linquad_inplace(Y: np.ndarray, C: np.ndarray) -> None:
    """Steps 1-5 of :class:`LinQuadBox` on every entry of Y (rows x n), in place;
    C holds the per-coordinate constants (see ``LinQuadBox.__init__``). The
    scalar operations are cma's, in cma's order (no fastmath, so no
    reassociation or fused multiply-add)."""
    rows, n = Y.shape
    for j in range(n):
        far_lo, far_hi, r = C[0, j], C[1, j], C[2, j]
        mirror_lo, mirror_hi, lin_lo, lin_hi = C[3, j], C[4, j], C[5, j], C[6, j]
        lb, ub, al, au = C[7, j], C[8, j], C[9, j], C[10, j]
        for i in range(rows):
            y = Y[i, j]
            if y < far_lo or y > far_hi:
                y -= r * ((y - far_lo) // r)        # whole periods
            if y > mirror_hi:
                y -= 2 * (y - ub - au)
            if y < mirror_lo:
                y += 2 * (mirror_lo - y)
            if y < lin_lo:
                d = y - mirror_lo
                y = lb + d * d / 4 / al
            if y > lin_hi:
                d = y - mirror_hi
                y = ub - d * d / 4 / au
            Y[i, j] = y


def cmaes_parameters(n: int, settings: dict) -> dict:
    """Resolved strategy parameters for search dimension ``n``.

    ``None`` in ``settings`` means the formula of Hansen & Ostermeier (2001):
    lambda = 4 + floor(3 ln n), mu = floor(lambda / 2), c_c = 4/(n + 4),
    c_cov = 2/(n + sqrt 2)^2, c_sigma = 4/(n + 4), d_sigma = 1/c_sigma + 1.

    ``settings["popsize_factor"]`` multiplies the default lambda (ignored when
    ``popsize`` is given): 10 is the population of Heris's (Yarpiz) CMA-ES,
    lambda = 10 (4 + round(3 ln n)) (here with floor, as the default: the two
    differ by 10 where the fraction of 3 ln n is 0.5 or more), the
    implementation family of the paper's Heris-style baselines
    (docs/fidelity.md).

    ``settings["rate_dimension"] == "waypoints"`` puts nd = n / 2 (the number
    of waypoints) for n in c_c and c_cov, as Table 1 of Reda et al. (2025)
    writes them; the default "search" uses the search dimension n = 2 nd.

    >>> p = cmaes_parameters(10, CMAES.defaults)
    >>> p["popsize"], p["mu"], round(p["cc"], 4), round(p["c_cov"], 5), round(p["damps"], 2)
    (10, 5, 0.2857, 0.01535, 4.5)
    >>> q = cmaes_parameters(10, {**CMAES.defaults, "rate_dimension": "waypoints"})
    >>> round(q["cc"], 4), round(q["c_cov"], 5), q["popsize"]
    (0.4444, 0.04861, 10)
    >>> cmaes_parameters(10, {**CMAES.defaults, "popsize_factor": 10})["popsize"]
    100
    """
    if settings["popsize"] is not None:
        lam = settings["popsize"]
    else:
        lam = int(settings.get("popsize_factor", 1)) * (4 + int(math.floor(3 * math.log(n))))
    mu = settings["mu"] if settings["mu"] is not None else lam // 2
    nr = n / 2.0 if settings.get("rate_dimension", "search") == "waypoints" else float(n)
    cc = settings["cc"] if settings["cc"] is not None else 4.0 / (nr + 4.0)
    c_cov = settings["c_cov"] if settings["c_cov"] is not None else 2.0 / (nr + math.sqrt(2.0)) ** 2
    cs = settings["cs"] if settings["cs"] is not None else 4.0 / (n + 4.0)
    damps = settings["damps"] if settings["damps"] is not None else 1.0 / cs + 1.0
    lam, mu = int(lam), int(mu)
    if lam < 2 or not 1 <= mu <= lam:
        raise ValueError(f"CMAES needs popsize >= 2 and 1 <= mu <= popsize, got {lam}, {mu}")
    return {"popsize": lam, "mu": mu, "cc": float(cc), "c_cov": float(c_cov),
            "cs": float(cs), "damps": float(damps)}


@register
class CMAES(AskTellPlanner):
    """CMA-ES (Hansen & Ostermeier 2001) on ``cma``; ``None`` settings take the
    formulas of :func:`cmaes_parameters`."""

    name = "CMAES"
    family = "metaheuristic"
    reference = ("N. Hansen, A. Ostermeier, Completely Derandomized Self-Adaptation in "
                 "Evolution Strategies, Evolutionary Computation 9(2):159-195, 2001")
    kind = "waypoint"
    defaults = {
        "popsize": None,    # lambda; None = popsize_factor * (4 + floor(3 ln n))
        "popsize_factor": 1,  # 10: the population of Heris's (Yarpiz) CMA-ES
        "mu": None,         # parents; None = lambda // 2
        "cc": None,         # None = 4 / (n + 4)
        "c_cov": None,      # rank-one learning rate; None = 2 / (n + sqrt 2)^2
        "cs": None,         # step-size cumulation; None = 4 / (n + 4)
        "damps": None,      # d_sigma; None = 1 / c_sigma + 1
        "rank_mu": False,   # add cma's rank-mu update (not in the 2001 algorithm)
        "active": False,    # add cma's active (negative) update (not in the 2001 algorithm)
        "sigma0": 0.3,      # initial step size as a fraction of (ub - lb)
        "x0": "uniform",    # initial mean: uniform in the box or its centre
        "restart": True,    # restart on cma's termination criteria while budget remains
        "rate_dimension": "search",  # n in c_c, c_cov: the search dimension; "waypoints": nd = n / 2 (Table 1)
    }
    choices = {"x0": ("uniform", "centre"), "rate_dimension": ("search", "waypoints")}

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
            if not self.settings["restart"]:
                self.done = True
                return
            self.restarts += 1
            self.info["restarts"] = self.restarts
            self._new_es()
