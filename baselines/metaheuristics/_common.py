"""Small helpers shared by the metaheuristic baselines.

The module name starts with an underscore so :func:`rp2b.registry.load_all`
does not treat it as a planner module. Everything here works on whole
populations (arrays of shape (P, dim)) and takes the random stream
explicitly, so an algorithm stays reproducible from the run's seed.

The API is deliberately small and stable:

- :func:`uniform_population` -- P points drawn uniformly in the box;
- :func:`clip` -- project rows onto the box (the bound handling of every
  baseline unless its module says otherwise); :func:`clip_value` and
  :func:`clip_rows_inplace` are the same for one coordinate and, in place,
  for whole rows inside compiled kernels; :func:`stacked_rows` gathers the
  best rows of two stacked sets there;
- :func:`random_indices` -- for each row, k distinct random indices of a
  pool, optionally excluding the row's own index (DE's r1, r2, r3);
- :func:`roulette` -- fitness-proportional picks;
- :func:`linear_schedule` -- a parameter moving linearly from a start to an
  end value over a run.

>>> import numpy as np
>>> rng = np.random.default_rng(0)
>>> X = uniform_population(rng, np.array([0.0, -1.0]), np.array([1.0, 1.0]), 4)
>>> X.shape, bool(np.all((X >= [0, -1]) & (X <= [1, 1])))
((4, 2), True)
>>> clip(np.array([[2.0, -3.0]]), np.array([0.0, -1.0]), np.array([1.0, 1.0])).tolist()
[[1.0, -1.0]]
>>> idx = random_indices(rng, 5, 5, 3, exclude_self=True)
>>> bool(np.all(idx != np.arange(5)[:, None]))
True
"""
from __future__ import annotations

import numpy as np

from rp2b.compiled import njit

__all__ = ["uniform_population", "clip", "clip_value", "clip_rows_inplace", "stacked_rows",
           "random_indices", "roulette", "linear_schedule"]


def uniform_population(rng: np.random.Generator, lb: np.ndarray, ub: np.ndarray, n: int) -> np.ndarray:
    """``n`` points drawn uniformly in the box [lb, ub], shape (n, dim)."""
    lb = np.asarray(lb, dtype=float)
    ub = np.asarray(ub, dtype=float)
    return lb + rng.random((int(n), lb.size)) * (ub - lb)


def clip(X: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> np.ndarray:
    """Rows of ``X`` projected onto the box (a new array; NaN becomes the lower bound)."""
    Y = np.fmax(X, lb)          # fmax: a NaN coordinate is put on the lower bound, never evaluated
    np.minimum(Y, ub, out=Y)
    return Y


@njit
def clip_value(y, lo, hi):
    """One coordinate of :func:`clip`, for compiled kernels: NaN or below ``lo``
    becomes ``lo`` (as ``np.fmax``), above ``hi`` becomes ``hi``."""
    if y != y or y < lo:
        y = lo
    if y > hi:
        y = hi
    return y


@njit
def clip_rows_inplace(Y, lb, ub):
    """:func:`clip` of every row of Y, in place, for compiled kernels."""
    for i in range(Y.shape[0]):
        for d in range(Y.shape[1]):
            Y[i, d] = clip_value(Y[i, d], lb[d], ub[d])


@njit
def stacked_rows(A, B, f, order, k):
    """The rows ``order[:k]`` of the stacked array [A; B] and their costs ``f[order[:k]]``
    (``f`` over the stacked rows), without building the stack: survivor and leader
    selection of compiled kernels after an argsort of ``f``."""
    m, D = A.shape
    Z = np.empty((k, D))
    fz = np.empty(k)
    for i in range(k):
        j = order[i]
        fz[i] = f[j]
        for d in range(D):
            Z[i, d] = A[j, d] if j < m else B[j - m, d]
    return Z, fz


@njit
def _distinct(U: np.ndarray, pool: int, exclude_self: bool) -> np.ndarray:
    """Map uniforms U (n, k) to k distinct indices per row: a partial
    Fisher-Yates shuffle of range(pool) (row i's own index moved out of
    reach first when ``exclude_self``)."""
    n, k = U.shape
    out = np.empty((n, k), dtype=np.int64)
    perm = np.empty(pool, dtype=np.int64)
    for i in range(n):
        for a in range(pool):
            perm[a] = a
        lim = pool
        if exclude_self:
            perm[i] = pool - 1
            perm[pool - 1] = i
            lim = pool - 1
        for m in range(k):
            j = m + int(U[i, m] * (lim - m))
            if j > lim - 1:
                j = lim - 1
            t = perm[m]
            perm[m] = perm[j]
            perm[j] = t
            out[i, m] = perm[m]
    return out


def random_indices(rng: np.random.Generator, n_rows: int, pool: int, k: int,
                   exclude_self: bool = False) -> np.ndarray:
    """For each of ``n_rows`` rows, ``k`` distinct indices drawn uniformly from
    range(pool) in random order, shape (n_rows, k).

    With ``exclude_self`` row i never gets index i (requires n_rows <= pool
    and k <= pool - 1).
    """
    avail = pool - 1 if exclude_self else pool
    if k > avail:
        raise ValueError(f"cannot draw {k} distinct indices from a pool of {avail}")
    if exclude_self and n_rows > pool:
        raise ValueError("exclude_self needs n_rows <= pool")
    return _distinct(rng.random((int(n_rows), int(k))), int(pool), bool(exclude_self))


def roulette(rng: np.random.Generator, weights: np.ndarray, n: int) -> np.ndarray:
    """``n`` indices drawn with replacement with probability proportional to
    the non-negative ``weights`` (uniform if they are all zero or not finite)."""
    w = np.asarray(weights, dtype=float)
    s = w.sum()
    if not np.isfinite(s) or s <= 0:
        return rng.integers(0, w.size, int(n))
    c = np.cumsum(w / s)
    c[-1] = 1.0
    return np.minimum(np.searchsorted(c, rng.random(int(n)), side="right"), w.size - 1)


def linear_schedule(start: float, end: float, t: float, T: float) -> float:
    """Value at iteration ``t`` of a parameter going linearly from ``start``
    (t = 0) to ``end`` (t = T); held at ``end`` beyond T."""
    if T <= 0:
        return float(end)
    frac = min(max(t / T, 0.0), 1.0)
    return float(start + (end - start) * frac)
