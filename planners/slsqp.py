"""Bounded SLSQP with a callable gradient, driven without ``scipy.optimize.minimize``'s layers.

The MODE family's local search (:meth:`planners.mode.MODE._local_search`) runs SLSQP dozens of times
per run, each a few hundred objective calls of one path. ``scipy.optimize.minimize(...,
method="SLSQP")`` wraps every call in its ``ScalarFunction`` (a copy of x, ``array_equal``, a
dtype cast) and sets up bounds, constraints and work arrays through several layers per start:
about 4 ms per local search and 40 us per objective call here, 9 % of a DQSMODE run and 14 % of a
MODE run (docs/speed.md). :func:`minimize_slsqp` calls SciPy's own compiled SLSQP step
(``scipy.optimize._slsqplib.slsqp``, the routine ``_minimize_slsqp`` calls) in the same loop, with
the same inputs, for the case the local search needs: box bounds, no constraints, a callable
gradient, no callback. It evaluates the objective and the gradient at the same points in the
same order as ``minimize`` does, since it keeps the same memo: the objective and the gradient are
each evaluated once per distinct x (``np.array_equal``), the objective first at x0 and then the
gradient, both on copies of x. So a seeded run is the same bit for bit (tests/test_slsqp.py
compares the two on random problems, call by call, and the planners' records).

SciPy's private ``_slsqplib`` is used as SciPy 1.17 (pinned) defines it; where it is missing or
its call differs, :func:`minimize_slsqp` falls back to ``scipy.optimize.minimize`` itself, which
gives the same evaluations.
"""
from __future__ import annotations

from functools import cache
from typing import Callable

import numpy as np

from rp2b.compiled import njit

__all__ = ["minimize_slsqp", "compiled_step_available"]


@cache
def _slsqp_step():
    """SciPy's compiled SLSQP step (None where this SciPy has none), imported on the first local
    search: ``scipy.optimize`` takes 0.35-0.6 s to import, which every job process of a planner
    without a local search (most of them) would otherwise pay at start-up, since the registry
    imports every planner's module."""
    try:    # SciPy >= 1.16: the C rewrite of SLSQP with its state in a dict
        from scipy.optimize._slsqplib import slsqp
    except ImportError:     # pragma: no cover - another SciPy
        return None
    return slsqp


def _scalar(fx):
    """The objective's value as scipy's wrapper takes it: a true scalar."""
    return fx if np.isscalar(fx) else np.asarray(fx).item()


@njit
def same_values(a: np.ndarray, b: np.ndarray) -> bool:
    """``np.array_equal(a, b)`` for two 1-D float arrays of one length (NaN equals nothing), in
    under a microsecond instead of about three."""
    for i in range(a.shape[0]):
        if not a[i] == b[i]:
            return False
    return True


def compiled_step_available() -> bool:
    """Whether SciPy's compiled SLSQP step is importable (else :func:`minimize_slsqp` is ``minimize``)."""
    return _slsqp_step() is not None


def minimize_slsqp(fun: Callable[[np.ndarray], float], jac: Callable[[np.ndarray], np.ndarray],
                   x0: np.ndarray, lb: np.ndarray, ub: np.ndarray, *, maxiter: int, ftol: float) -> np.ndarray:
    """``scipy.optimize.minimize(fun, x0, jac=jac, method="SLSQP", bounds=list(zip(lb, ub)),
    options={"maxiter": maxiter, "ftol": ftol})`` for box bounds (no constraints): the same calls of
    ``fun`` and ``jac``, the same result x. Exceptions raised by ``fun`` or ``jac`` propagate."""
    step = _slsqp_step()
    if step is None:     # pragma: no cover - another SciPy
        from scipy.optimize import minimize
        return minimize(fun, x0, jac=jac, method="SLSQP", bounds=list(zip(lb, ub)),
                        options={"maxiter": maxiter, "ftol": ftol}).x
    lo = np.asarray(lb, dtype=np.float64)
    hi = np.asarray(ub, dtype=np.float64)
    x = np.clip(np.asarray(x0, dtype=np.float64).reshape(-1), lo, hi)
    n = len(x)
    # the memo of scipy's ScalarFunction: the point last evaluated, f then g, each once per point
    at = x.copy()
    fx = _scalar(fun(at.copy()))
    g = np.atleast_1d(jac(at.copy()))
    f_fresh = g_fresh = True
    state = {"acc": ftol, "alpha": 0.0, "f0": 0.0, "gs": 0.0, "h1": 0.0, "h2": 0.0, "h3": 0.0, "h4": 0.0,
             "t": 0.0, "t0": 0.0, "tol": 10.0 * ftol, "exact": 0, "inconsistent": 0, "reset": 0, "iter": 0,
             "itermax": int(maxiter), "line": 0, "m": 0, "meq": 0, "mode": 0, "n": n}
    # the work arrays _minimize_slsqp allocates for m = meq = 0 (no constraints)
    indices = np.zeros(max(2 * n + 2, 1), dtype=np.int32)
    buffer = np.zeros(max(n * (n + 1) // 2 + 8 * n * n + 35 * n + 28 + 2 * n * (n + 1), 1), dtype=np.float64)
    mult = np.zeros(max(1, 2 * n + 2), dtype=np.float64)
    C = np.zeros((1, n), dtype=np.float64, order="F")
    d = np.zeros(1, dtype=np.float64)
    xl, xu = lo.copy(), hi.copy()
    xl[~np.isfinite(xl)] = np.nan     # an infinite bound is NaN to the compiled step, as in scipy
    xu[~np.isfinite(xu)] = np.nan
    while True:
        step(state, fx, g, C, d, x, mult, xl, xu, buffer, indices)
        mode = state["mode"]
        if mode == 1 or mode == -1:
            if not same_values(x, at):
                at = x.copy()
                f_fresh = g_fresh = False
            if mode == 1:
                if not f_fresh:
                    fx = _scalar(fun(at.copy()))
                    f_fresh = True
            elif not g_fresh:
                g = np.atleast_1d(jac(at.copy()))
                g_fresh = True
        else:
            return x
