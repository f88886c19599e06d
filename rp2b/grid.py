"""Occupancy grids: rasterising a map, cell indexing (paper Eqs. 5-8).

A grid has an origin (x_og, y_og), a resolution and cell values M in [0, 100]
(0 free, 100 occupied) stored as ``data[iy, ix]``. A point maps to the cell
(round((x - x_og)/res), round((y - y_og)/res)) (cost.md), so cell (ix, iy) is
centred at (x_og + ix*res, y_og + iy*res). Rasterising [-10, 10]^2 at 0.15
gives 134 x 134 cells (qsmode.md).

A cell is occupied when its square (centre +- res/2) overlaps an obstacle
with positive area. Testing cell centres only would lose the RP2B-24 maze
walls, which are 0.1 thick, thinner than a 0.15 cell.

Eq. (5)'s ``round`` is MATLAB's: halves round away from zero
(:func:`round_half_away`), so a point exactly between two cells goes to the
one farther from the origin's cell on the positive side.

The occupancy-grid cost of Eqs. 5-8 is :mod:`rp2b.grid_cost`; ROS map_server
files are read and written by :mod:`rp2b.rosmap`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .compiled import njit
from .maps import Circle, Map

__all__ = ["OccupancyGrid", "rasterize", "DEFAULT_RESOLUTION", "DEFAULT_OUTSIDE_VALUE", "round_half_away",
           "round_half_away_scalar", "bresenham_start", "bresenham_moves", "bresenham"]

DEFAULT_RESOLUTION = 0.15


@dataclass
class OccupancyGrid:
    origin: tuple[float, float]
    resolution: float
    data: np.ndarray  # (ny, nx) uint8 in [0, 100]

    @property
    def shape(self) -> tuple[int, int]:
        return self.data.shape

    @property
    def nx(self) -> int:
        return self.data.shape[1]

    @property
    def ny(self) -> int:
        return self.data.shape[0]

    def cell_of(self, points) -> np.ndarray:
        """(n, 2) integer cells (ix, iy) of (n, 2) points (not clipped), Eq. (5)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        return round_half_away((p - np.asarray(self.origin)) / self.resolution).astype(np.int64)

    def center_of(self, cells) -> np.ndarray:
        c = np.asarray(cells, dtype=float).reshape(-1, 2)
        return np.asarray(self.origin) + c * self.resolution

    def inside(self, cells) -> np.ndarray:
        c = np.asarray(cells).reshape(-1, 2)
        return (c[:, 0] >= 0) & (c[:, 0] < self.nx) & (c[:, 1] >= 0) & (c[:, 1] < self.ny)

    def occupied(self, threshold: int = 50) -> np.ndarray:
        """Boolean (ny, nx) mask of cells with value >= threshold."""
        return self.data >= threshold

    def values(self, cells, outside_value: int = 100) -> np.ndarray:
        """Cell values M of (n, 2) cells (ix, iy); cells off the grid get ``outside_value``."""
        c = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
        ok = self.inside(c)
        out = np.full(len(c), outside_value, dtype=np.int64)
        out[ok] = self.data[c[ok, 1], c[ok, 0]]
        return out

    def __eq__(self, other) -> bool:
        if not isinstance(other, OccupancyGrid):
            return NotImplemented
        return (tuple(map(float, self.origin)) == tuple(map(float, other.origin))
                and float(self.resolution) == float(other.resolution)
                and self.data.shape == other.data.shape and bool(np.array_equal(self.data, other.data)))


def rasterize(m: Map, resolution: float = DEFAULT_RESOLUTION) -> OccupancyGrid:
    """The map's obstacles on a grid over its bounds (occupied = 100)."""
    if resolution <= 0:
        raise ValueError(f"resolution must be positive, got {resolution}")
    b = m.bounds
    nx = int(round(b.width / resolution)) + 1
    ny = int(round(b.height / resolution)) + 1
    xs = b.xmin + np.arange(nx) * resolution
    ys = b.ymin + np.arange(ny) * resolution
    h = resolution / 2
    occ = np.zeros((ny, nx), dtype=bool)
    for o in m.obstacles:
        if isinstance(o, Circle):
            cx, cy = o.center
            # distance from the centre to the nearest point of each cell square
            dx = np.maximum(np.abs(xs - cx) - h, 0.0)
            dy = np.maximum(np.abs(ys - cy) - h, 0.0)
            occ |= (dy[:, None] ** 2 + dx[None, :] ** 2) < o.radius ** 2
        else:
            ox = (xs - h < o.x1) & (xs + h > o.x0)
            oy = (ys - h < o.y1) & (ys + h > o.y0)
            occ |= oy[:, None] & ox[None, :]
    return OccupancyGrid((b.xmin, b.ymin), float(resolution), (occ * 100).astype(np.uint8))


DEFAULT_OUTSIDE_VALUE = 100


def round_half_away(u) -> np.ndarray:
    """MATLAB ``round``: nearest integer, halves away from zero (exact for |u| < 2**52)."""
    u = np.asarray(u, dtype=float)
    a = np.abs(u)
    r = np.floor(a)
    r = r + ((a - r) >= 0.5)
    return np.copysign(r, u)


# ----------------------------------------------------------------------------- Bresenham's line

@njit(inline="always")
def round_half_away_scalar(u):
    """:func:`round_half_away` of one number, compiled (for the kernels)."""
    a = abs(u)
    r = math.floor(a)
    if a - r >= 0.5:
        r += 1.0
    return -r if u < 0 else r


@njit(inline="always")
def bresenham_start(x0, y0, x1, y1):
    """The state of Bresenham's line from cell (x0, y0) to (x1, y1): (dx, dy, sx, sy, err).

    The all-octant integer form (error term e = dx + dy with dy <= 0): a step
    in x when 2e >= dy, a step in y when 2e <= dx (:func:`bresenham_moves`), so
    exactly max(|x1 - x0|, |y1 - y0|) + 1 cells, each 8-connected to the next.
    The one stepping rule of the project: the grid cost's lines (Eq. 7) and the
    RL part's cell chains (planners/_cell_chains.py) step with it.
    """
    dx = abs(x1 - x0)
    dy = -abs(y1 - y0)
    return dx, dy, (1 if x0 < x1 else -1), (1 if y0 < y1 else -1), dx + dy


@njit(inline="always")
def bresenham_moves(err, dx, dy):
    """One step of Bresenham's line: whether it moves in x, whether in y, and the error term after it."""
    e2 = 2 * err
    mx = e2 >= dy
    my = e2 <= dx
    if mx:
        err += dy
    if my:
        err += dx
    return mx, my, err


@njit
def _bresenham_into(x0, y0, x1, y1, out):
    """Cells of Bresenham's line from (x0, y0) to (x1, y1), both included, into out; returns the count."""
    dx, dy, sx, sy, err = bresenham_start(x0, y0, x1, y1)
    x = x0
    y = y0
    n = 0
    while True:
        out[n, 0] = x
        out[n, 1] = y
        n += 1
        if x == x1 and y == y1:
            return n
        mx, my, err = bresenham_moves(err, dx, dy)
        if mx:
            x += sx
        if my:
            y += sy


def bresenham(c0, c1) -> np.ndarray:
    """(n, 2) integer cells of Bresenham's line from cell c0 to cell c1, both included."""
    x0, y0 = (int(v) for v in c0)
    x1, y1 = (int(v) for v in c1)
    out = np.empty((max(abs(x1 - x0), abs(y1 - y0)) + 1, 2), dtype=np.int64)
    n = _bresenham_into(x0, y0, x1, y1, out)
    return out[:n]
