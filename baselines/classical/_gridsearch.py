"""Best-first search on an 8-connected occupancy grid (A* and Dijkstra).

One compiled search serves both planners: with heuristic weight 1 it is A*
(Hart, Nilsson and Raphael 1968) with the Euclidean distance, an admissible
and consistent heuristic on the 8-connected grid; with weight 0 it is
Dijkstra (1959). It is a compact binary-heap search with lazy deletion,
compiled with numba: a whole 134 x 134 grid is searched in about a
millisecond, where calling ``scipy.sparse.csgraph.dijkstra`` on the same
grid takes longer just to build the sparse graph and cannot stop after a
given number of expansions (see ``docs/classical.md`` for the timings).

Moves: the 8 neighbours, step cost ``res`` (straight) or ``res * sqrt(2)``
(diagonal). A diagonal move needs both cells it passes between to be free
(no corner cutting), so the straight segment between two cell centres stays
inside free cells and the polyline through the centres is collision free
under the exact cost whenever the cells are.

Ties of f are broken by the smaller h (A*), then by insertion order.

Weighted cells (the DWA's global plan, :mod:`.dwa`): with a cost array
``cost`` (one value >= 1 per cell, 1 in open space) a move between two
cells costs its length times the mean of their two costs, the way navfn's
global plan pays the costmap's inflation cost on top of a neutral cost per
cell; the Euclidean heuristic stays admissible and consistent because no
cell costs less than 1. A* and Dijkstra use unit costs, which give exactly
the unweighted step costs.
"""
from __future__ import annotations

import math

import numpy as np

from rp2b.compiled import njit
from rp2b.grid import OccupancyGrid

__all__ = ["grid_search", "GridSearchResult", "search_grid", "HEURISTICS"]

_DX = np.array([1, -1, 0, 0, 1, 1, -1, -1], dtype=np.int64)
_DY = np.array([0, 0, 1, -1, 1, -1, 1, -1], dtype=np.int64)


@njit(inline="always")
def _less(f1, h1, c1, f2, h2, c2):
    if f1 != f2:
        return f1 < f2
    if h1 != h2:
        return h1 < h2
    return c1 < c2


#: the heuristics of :func:`grid_search` (``h_kind`` is the index): the Euclidean distance
#: (admissible and consistent on this grid), the Manhattan distance (inadmissible on an 8-connected
#: grid: the search may return a longer path) and the octile distance (the exact 8-connected
#: distance without obstacles: admissible, consistent and tighter than the Euclidean)
HEURISTICS = ("euclidean", "manhattan", "octile")


@njit(inline="always")
def _h(dx, dy, h_kind):
    if h_kind == 0:
        return math.sqrt(float(dx ** 2 + dy ** 2))
    ax, ay = abs(dx), abs(dy)
    if h_kind == 1:
        return float(ax + ay)
    return float(max(ax, ay) - min(ax, ay)) + math.sqrt(2.0) * float(min(ax, ay))


@njit
def grid_search(free, sx, sy, gx, gy, res, h_weight, max_expansions, cost, h_kind=0):
    """Search ``free`` ((ny, nx) bool) from cell (sx, sy) to (gx, gy); ``cost``
    ((ny, nx) float, >= 1) weighs each move by the mean cost of its two cells.

    Returns (cells (k, 2) int64 rows (ix, iy) from the start to the last
    cell, reached, expansions). ``expansions`` counts nodes taken off the
    open list and closed; the search ends when the goal is expanded
    (reached) or after ``max_expansions`` expansions, then the path leads
    to the expanded cell closest (Euclidean) to the goal.
    """
    ny, nx = free.shape
    n = nx * ny
    wcell = cost.ravel()
    g = np.full(n, np.inf)
    parent = np.full(n, -1, dtype=np.int64)
    closed = np.zeros(n, dtype=np.bool_)
    cap = 8 * n + 8
    hf = np.empty(cap)
    hh = np.empty(cap)
    hc = np.empty(cap, dtype=np.int64)
    hn = np.empty(cap, dtype=np.int64)
    size = 0
    counter = 0
    diag = res * math.sqrt(2.0)
    s = sy * nx + sx
    goal = gy * nx + gx
    g[s] = 0.0
    h0 = h_weight * res * _h(sx - gx, sy - gy, h_kind)
    hf[0] = h0
    hh[0] = h0
    hc[0] = 0
    hn[0] = s
    size = 1
    counter = 1
    expansions = 0
    reached = False
    best = s
    best_d = np.inf
    while size > 0:
        # pop the root
        node = hn[0]
        size -= 1
        if size > 0:
            lf, lh, lc, ln = hf[size], hh[size], hc[size], hn[size]
            i = 0
            while True:
                c = 2 * i + 1
                if c >= size:
                    break
                if c + 1 < size and _less(hf[c + 1], hh[c + 1], hc[c + 1], hf[c], hh[c], hc[c]):
                    c += 1
                if _less(hf[c], hh[c], hc[c], lf, lh, lc):
                    hf[i], hh[i], hc[i], hn[i] = hf[c], hh[c], hc[c], hn[c]
                    i = c
                else:
                    break
            hf[i], hh[i], hc[i], hn[i] = lf, lh, lc, ln
        if closed[node]:
            continue
        closed[node] = True
        expansions += 1
        ix = node % nx
        iy = node // nx
        d = math.sqrt(float((ix - gx) ** 2 + (iy - gy) ** 2))
        if d < best_d:
            best_d = d
            best = node
        if node == goal:
            reached = True
            break
        if expansions >= max_expansions:
            break
        for k in range(8):
            jx = ix + _DX[k]
            jy = iy + _DY[k]
            if jx < 0 or jx >= nx or jy < 0 or jy >= ny or not free[jy, jx]:
                continue
            if k >= 4 and (not free[iy, jx] or not free[jy, ix]):
                continue
            j = jy * nx + jx
            if closed[j]:
                continue
            ng = g[node] + (diag if k >= 4 else res) * (0.5 * (wcell[node] + wcell[j]))
            if ng < g[j]:
                g[j] = ng
                parent[j] = node
                h = h_weight * res * _h(jx - gx, jy - gy, h_kind)
                f = ng + h
                # push
                i = size
                size += 1
                while i > 0:
                    p = (i - 1) // 2
                    if _less(f, h, counter, hf[p], hh[p], hc[p]):
                        hf[i], hh[i], hc[i], hn[i] = hf[p], hh[p], hc[p], hn[p]
                        i = p
                    else:
                        break
                hf[i], hh[i], hc[i], hn[i] = f, h, counter, j
                counter += 1
    # reconstruct
    last = goal if reached else best
    k = 0
    v = last
    while v != -1:
        k += 1
        v = parent[v]
    cells = np.empty((k, 2), dtype=np.int64)
    v = last
    for i in range(k - 1, -1, -1):
        cells[i, 0] = v % nx
        cells[i, 1] = v // nx
        v = parent[v]
    return cells, reached, expansions


class GridSearchResult:
    __slots__ = ("points", "cells", "reached", "expansions", "start_cell_occupied", "goal_cell_occupied")

    def __init__(self, points, cells, reached, expansions, start_cell_occupied, goal_cell_occupied):
        self.points = points
        self.cells = cells
        self.reached = reached
        self.expansions = expansions
        self.start_cell_occupied = start_cell_occupied
        self.goal_cell_occupied = goal_cell_occupied


def search_grid(grid: OccupancyGrid, start, goal, h_weight: float, max_expansions: int,
                cost: np.ndarray | None = None, heuristic: str = "euclidean") -> GridSearchResult:
    """Plan on ``grid`` from ``start`` to ``goal`` (points in the map frame);
    ``cost``: optional (ny, nx) cell costs >= 1 (default: all 1).

    The start and goal cells are always treated as free (a cell touching an
    obstacle is occupied even when the point in it is free). The returned
    polyline is [start, centres of the cells of the path (start cell first),
    goal]; after a failure it ends at the centre of the expanded cell
    closest to the goal.
    """
    free = ~grid.occupied()
    shape = np.array([grid.nx, grid.ny])
    (sx, sy), (gx, gy) = np.clip(grid.cell_of([start, goal]), 0, shape - 1)
    s_occ, g_occ = not free[sy, sx], not free[gy, gx]
    free[sy, sx] = True
    free[gy, gx] = True
    cells, reached, expansions = grid_search(np.ascontiguousarray(free), int(sx), int(sy), int(gx), int(gy),
                                             float(grid.resolution), float(h_weight), int(max_expansions),
                                             np.ones(free.shape) if cost is None else np.ascontiguousarray(cost, dtype=float),
                                             HEURISTICS.index(heuristic))
    centres = grid.center_of(cells)
    parts = [np.asarray(start, dtype=float)[None], centres]
    if reached:
        parts.append(np.asarray(goal, dtype=float)[None])
    return GridSearchResult(np.vstack(parts), cells, bool(reached), int(expansions), s_occ, g_occ)
