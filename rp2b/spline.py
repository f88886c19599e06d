"""Not-a-knot cubic spline smoothing of a waypoint path (paper Section 4, cost.md).

The point list P = [start, w_1..w_nd, goal] (k = nd + 2 points) gets parameter
values T = linspace(0, 1, k); x(t) and y(t) are interpolated with a not-a-knot
cubic spline (MATLAB ``spline``) and sampled at ns values linspace(0, 1, ns).

The spline is evaluated in piecewise-polynomial form, each sample in local
coordinates of its interval (as MATLAB's ``ppval`` and scipy's ``PPoly`` do),
not as a global linear combination of the points: the two agree to rounding,
but on the many benchmark paths whose samples fall exactly on an obstacle edge
(straight lines through axis-aligned mazes) only the piecewise form reproduces
the reference results. k = 2 gives the straight line, k = 3 the interpolating
parabola (MATLAB's not-a-knot result for three points), k >= 4 the cubic.

This module is the readable reference (scipy); the compiled kernel in
:mod:`rp2b.kernels` implements the same formulas.

>>> spline_points((0, 0), [(1, 1)], (2, 0), ns=3).round(6).tolist()
[[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]
"""
from __future__ import annotations

import numpy as np

__all__ = ["as_population", "full_points", "spline_points", "parameter_grid"]


def parameter_grid(n: int) -> np.ndarray:
    """linspace(0, 1, n) as MATLAB/Octave and numpy compute it (i * (1/(n-1)), last = 1)."""
    return np.linspace(0.0, 1.0, n)


def as_population(X) -> np.ndarray:
    """A population of interior waypoints as a C-contiguous float64 (P, nd, 2) array.

    Accepts (P, nd, 2) or the flat (P, 2*nd) layout x1, y1, x2, y2, ...
    """
    X = np.asarray(X, dtype=np.float64)
    if X.ndim == 2:
        if X.shape[1] % 2:
            raise ValueError(f"a flat population needs an even number of columns (x, y pairs), got {X.shape}")
        X = X.reshape(X.shape[0], -1, 2)
    if X.ndim != 3 or X.shape[2] != 2:
        raise ValueError(f"expected a population of shape (P, nd, 2) or (P, 2*nd), got {X.shape}")
    return np.ascontiguousarray(X)


def full_points(start, waypoints, goal) -> np.ndarray:
    """[start, waypoints..., goal] as a (k, 2) array; waypoints may be (nd, 2) or flat."""
    w = np.asarray(waypoints, dtype=float).reshape(-1, 2)
    return np.vstack([np.asarray(start, float)[None], w, np.asarray(goal, float)[None]])


def spline_through(P, ns: int = 100) -> np.ndarray:
    """ns samples of the not-a-knot spline through the (k, 2) points P.

    P may carry extra trailing axes (k, ..., 2): all curves are fitted at once.
    """
    P = np.asarray(P, dtype=float)
    k = P.shape[0]
    if k < 2:
        raise ValueError(f"a spline needs at least 2 points (start and goal), got {k}")
    if ns < 2:
        raise ValueError(f"spline_points must be at least 2, got {ns}")
    t = parameter_grid(k)
    s = parameter_grid(ns)
    shape = (ns,) + (1,) * (P.ndim - 1)
    if k == 2:
        dd = (P[1] - P[0]) / (t[1] - t[0])
        return P[0] + dd * s.reshape(shape)
    if k == 3:
        # MATLAB spline.m, n == 3: the parabola, from divided differences.
        dd1 = (P[1] - P[0]) / (t[1] - t[0])
        dd2 = (P[2] - P[1]) / (t[2] - t[1])
        c2 = (dd2 - dd1) / (t[2] - t[0])
        c1 = dd1 - c2 * (t[1] - t[0])
        x = (s - t[0]).reshape(shape)
        return (c2 * x + c1) * x + P[0]
    from scipy.interpolate import CubicSpline  # imported here: scipy.interpolate takes 0.25 s to import
    return CubicSpline(t, P, axis=0, bc_type="not-a-knot")(s)


def spline_points(start, waypoints, goal, ns: int = 100) -> np.ndarray:
    """The ns (x, y) samples of the smoothed path through start, waypoints, goal."""
    return spline_through(full_points(start, waypoints, goal), ns)
