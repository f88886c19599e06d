"""The occupancy-grid cost (paper Eqs. 5-8, :class:`GridCostModel`).

p_i = M(cell_i)/100 for every path point, p_line,j = the mean of M/100 over
the cells Bresenham's line algorithm visits from cell_j to cell_{j+1} (both
included, :func:`rp2b.grid.bresenham_start`), p^T = sum_i p_i + sum_j
p_line,j and cost = L (1 + beta p^T). Cells outside the grid have the value
``outside_value`` (default 100: the space beyond a map is not known to be
free). A point's cell is Eq. (5)'s (:meth:`rp2b.grid.OccupancyGrid.cell_of`).
"""
from __future__ import annotations

import numpy as np

from .compiled import njit
from .grid import (DEFAULT_OUTSIDE_VALUE, DEFAULT_RESOLUTION, OccupancyGrid, bresenham_moves, bresenham_start,
                   rasterize, round_half_away_scalar)
from .kernels import path_length
from .maps import Map
from .spline import as_population

__all__ = ["grid_polyline_cost", "GridCostModel"]


@njit(inline="always")
def _value(pen, ix, iy, outside):
    if 0 <= ix < pen.shape[1] and 0 <= iy < pen.shape[0]:
        return pen[iy, ix]
    return outside


@njit
def _line_mean(pen, x0, y0, x1, y1, outside):
    """Mean of pen over the Bresenham cells from (x0, y0) to (x1, y1) (Eq. 7)."""
    dx, dy, sx, sy, err = bresenham_start(x0, y0, x1, y1)
    x = x0
    y = y0
    n = 0
    s = 0.0
    while True:
        s += _value(pen, x, y, outside)
        n += 1
        if x == x1 and y == y1:
            return s / n
        mx, my, err = bresenham_moves(err, dx, dy)
        if mx:
            x += sx
        if my:
            y += sy


@njit
def _grid_batch(Q, ox, oy, res, pen, outside, beta, cost, length, penalty):
    """Eqs. (5)-(8) for P polylines Q (P, m, 2) on the penalty grid pen = M/100, in place."""
    P = Q.shape[0]
    m = Q.shape[1]
    cx = np.empty(m, np.int64)
    cy = np.empty(m, np.int64)
    # any index off the grid has the outside value: clamp far-away (and NaN)
    # coordinates before the integer conversion
    lim = 4.0 * (pen.shape[0] + pen.shape[1]) + 4.0
    for p in range(P):
        L = path_length(Q, p)
        pt = 0.0
        for j in range(m):
            u = round_half_away_scalar((Q[p, j, 0] - ox) / res)
            v = round_half_away_scalar((Q[p, j, 1] - oy) / res)
            u = min(max(u, -lim), lim) if u == u else lim
            v = min(max(v, -lim), lim) if v == v else lim
            cx[j] = int(u)
            cy[j] = int(v)
            pt += _value(pen, cx[j], cy[j], outside)
        for j in range(m - 1):
            pt += _line_mean(pen, cx[j], cy[j], cx[j + 1], cy[j + 1], outside)
        length[p] = L
        penalty[p] = pt
        cost[p] = L * (1.0 + beta * pt)


def _penalty_grid(grid: OccupancyGrid) -> np.ndarray:
    d = np.asarray(grid.data)
    if d.ndim != 2 or d.size == 0:
        raise ValueError(f"grid data must be a non-empty 2-D array, got shape {d.shape}")
    if d.min() < 0 or d.max() > 100:
        raise ValueError(f"grid values must lie in [0, 100], got [{d.min()}, {d.max()}]")
    return np.ascontiguousarray(d, dtype=np.float64) / 100.0


def grid_polyline_cost(grid: OccupancyGrid, points, beta: float = 100.0,
                       outside_value: float = DEFAULT_OUTSIDE_VALUE):
    """(cost, length, p^T) of one polyline on ``grid`` (Eqs. 5-8)."""
    Q = np.ascontiguousarray(np.asarray(points, dtype=float).reshape(1, -1, 2))
    c, L, p = np.empty(1), np.empty(1), np.empty(1)
    _grid_batch(Q, float(grid.origin[0]), float(grid.origin[1]), float(grid.resolution), _penalty_grid(grid),
                float(outside_value) / 100.0, float(beta), c, L, p)
    return float(c[0]), float(L[0]), float(p[0])


class GridCostModel:
    """The occupancy-grid cost of paper Eqs. (5)-(8), for populations.

    ``GridCostModel(grid, start, goal)`` or ``GridCostModel.for_map(map,
    resolution)`` (the map rasterised, its start and goal). The same call
    shapes as :class:`rp2b.cost.CostModel`: ``evaluate(X)`` smooths interior
    waypoints X (P, nd, 2) or (P, 2 nd) with the not-a-knot spline through
    start and goal (the same compiled spline, ns samples) and returns the
    arrays (cost, length, penalty p^T); ``evaluate_polylines(Q)`` scores
    polylines (P, m, 2) as they are; ``score`` and ``score_polyline`` return a
    :class:`rp2b.cost.PathScore` whose ``violation`` is p^T.
    """

    def __init__(self, grid: OccupancyGrid, start=None, goal=None, spline_points: int = 100,
                 beta: float = 100.0, outside_value: float = DEFAULT_OUTSIDE_VALUE):
        if spline_points < 2:
            raise ValueError(f"spline_points must be at least 2, got {spline_points}")
        if not 0 <= outside_value <= 100:
            raise ValueError(f"outside_value must lie in [0, 100], got {outside_value}")
        self.grid = grid
        self.start = None if start is None else np.asarray(start, dtype=float).reshape(2)
        self.goal = None if goal is None else np.asarray(goal, dtype=float).reshape(2)
        self.spline_points = int(spline_points)
        self.beta = float(beta)
        self.outside_value = float(outside_value)
        self._pen = _penalty_grid(grid)
        self._s = np.linspace(0.0, 1.0, self.spline_points)
        self._grids: dict[int, tuple] = {}

    @classmethod
    def for_map(cls, m: Map, resolution: float = DEFAULT_RESOLUTION, **kw) -> "GridCostModel":
        return cls(rasterize(m, resolution), m.start, m.goal, **kw)

    def _samples(self, X) -> np.ndarray:
        from . import kernels
        if self.start is None or self.goal is None:
            raise ValueError("waypoint evaluation needs the start and goal (GridCostModel(grid, start, goal))")
        X = as_population(X)
        k = X.shape[1] + 2
        g = self._grids.get(k)
        if g is None:
            t = np.linspace(0.0, 1.0, k)
            g = self._grids[k] = (t, *kernels.sample_intervals(t, self._s))
        t, seg, loc = g
        Q = np.empty((X.shape[0], self.spline_points, 2))
        kernels.batch_spline_samples(X, self.start, self.goal, t, self._s, seg, loc, Q)
        return Q

    def path(self, waypoints) -> np.ndarray:
        """The ns spline points of the path through ``waypoints``."""
        return self._samples(np.asarray(waypoints, dtype=float).reshape(1, -1, 2))[0]

    def evaluate_polylines(self, Q):
        Q = np.asarray(Q, dtype=np.float64)
        if Q.ndim == 2:
            Q = Q[None]
        if Q.ndim != 3 or Q.shape[2] != 2 or Q.shape[1] < 1:
            raise ValueError(f"expected polylines of shape (P, m, 2), got {Q.shape}")
        Q = np.ascontiguousarray(Q)
        P = Q.shape[0]
        cost, length, pen = np.empty(P), np.empty(P), np.empty(P)
        g = self.grid
        _grid_batch(Q, float(g.origin[0]), float(g.origin[1]), float(g.resolution), self._pen,
                    self.outside_value / 100.0, self.beta, cost, length, pen)
        return cost, length, pen

    def evaluate(self, X):
        return self.evaluate_polylines(self._samples(X))

    def cost(self, X) -> np.ndarray:
        return self.evaluate(X)[0]

    def score(self, waypoints):
        from .cost import PathScore
        c, L, p = self.evaluate(np.asarray(waypoints, dtype=float).reshape(1, -1, 2))
        return PathScore(float(c[0]), float(L[0]), float(p[0]))

    def score_polyline(self, points):
        from .cost import PathScore
        c, L, p = self.evaluate_polylines(np.asarray(points, dtype=float).reshape(1, -1, 2))
        return PathScore(float(c[0]), float(L[0]), float(p[0]))
