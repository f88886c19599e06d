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

The occupancy-grid cost (paper Eqs. 5-8, :class:`GridCostModel`):
p_i = M(cell_i)/100 for every path point, p_line,j = the mean of M/100 over
the cells Bresenham's line algorithm visits from cell_j to cell_{j+1} (both
included), p^T = sum_i p_i + sum_j p_line,j and cost = L (1 + beta p^T).
Cells outside the grid have the value ``outside_value`` (default 100: the
space beyond a map is not known to be free).

ROS map_server maps (YAML + PGM) are read by :func:`read_ros_map` and
written by :func:`write_ros_map`; see their docstrings for the conventions.
The PGM images themselves are read and written by Pillow (P5 and P2 in,
P5 out, as map_saver writes them).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from .kernels import path_length
from .maps import Circle, Map
from .spline import as_population

__all__ = ["OccupancyGrid", "rasterize", "DEFAULT_RESOLUTION", "DEFAULT_OUTSIDE_VALUE", "round_half_away",
           "round_half_away_scalar",
           "bresenham", "grid_polyline_cost", "GridCostModel", "RosMapError", "read_ros_map", "write_ros_map",
           "read_pgm", "write_pgm"]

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


# ----------------------------------------------------------------------------- Bresenham and the grid cost

@njit(cache=True, inline="always")
def round_half_away_scalar(u):
    """:func:`round_half_away` of one number, compiled (for the kernels)."""
    a = abs(u)
    r = math.floor(a)
    if a - r >= 0.5:
        r += 1.0
    return -r if u < 0 else r


@njit(cache=True)
def _bresenham_into(x0, y0, x1, y1, out):
    """Cells of Bresenham's line from (x0, y0) to (x1, y1), both included, into out; returns the count.

    The all-octant integer form (error term e = dx + dy with dy <= 0): a step
    in x when 2e >= dy, a step in y when 2e <= dx, so exactly
    max(|x1 - x0|, |y1 - y0|) + 1 cells, each 8-connected to the next.
    """
    dx = abs(x1 - x0)
    dy = -abs(y1 - y0)
    sx = 1 if x0 < x1 else -1
    sy = 1 if y0 < y1 else -1
    err = dx + dy
    x = x0
    y = y0
    n = 0
    while True:
        out[n, 0] = x
        out[n, 1] = y
        n += 1
        if x == x1 and y == y1:
            return n
        e2 = 2 * err
        if e2 >= dy:
            err += dy
            x += sx
        if e2 <= dx:
            err += dx
            y += sy


@njit(cache=True, inline="always")
def _value(pen, ix, iy, outside):
    if 0 <= ix < pen.shape[1] and 0 <= iy < pen.shape[0]:
        return pen[iy, ix]
    return outside


@njit(cache=True)
def _line_mean(pen, x0, y0, x1, y1, outside):
    """Mean of pen over the Bresenham cells from (x0, y0) to (x1, y1) (Eq. 7)."""
    dx = abs(x1 - x0)
    dy = -abs(y1 - y0)
    sx = 1 if x0 < x1 else -1
    sy = 1 if y0 < y1 else -1
    err = dx + dy
    x = x0
    y = y0
    n = 0
    s = 0.0
    while True:
        s += _value(pen, x, y, outside)
        n += 1
        if x == x1 and y == y1:
            return s / n
        e2 = 2 * err
        if e2 >= dy:
            err += dy
            x += sx
        if e2 <= dx:
            err += dx
            y += sy


@njit(cache=True)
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


def bresenham(c0, c1) -> np.ndarray:
    """(n, 2) integer cells of Bresenham's line from cell c0 to cell c1, both included."""
    x0, y0 = (int(v) for v in c0)
    x1, y1 = (int(v) for v in c1)
    out = np.empty((max(abs(x1 - x0), abs(y1 - y0)) + 1, 2), dtype=np.int64)
    n = _bresenham_into(x0, y0, x1, y1, out)
    return out[:n]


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


# ----------------------------------------------------------------------------- ROS map_server I/O

class RosMapError(ValueError):
    """Invalid ROS map input; the message names the file and the field."""


ROS_MODES = ("trinary", "scale", "raw")


def _pgm_error(path, e: Exception, stage: str) -> RosMapError:
    """A clear message for Pillow's error while reading a PGM ``stage`` ("header" or "data")."""
    text = str(e)
    if stage == "header":
        if "EOF" in text:
            return RosMapError(f"{path}: truncated PGM header (expected magic, width, height, maxval)")
        if "invalid literal" in text or "Non-decimal" in text:
            return RosMapError(f"{path}: PGM header width/height/maxval must be integers ({text})")
        return RosMapError(f"{path}: malformed PGM header ({text})")
    if "truncated" in text or "not enough image data" in text:
        return RosMapError(f"{path}: PGM pixel data truncated ({text})")
    if "too large" in text:
        return RosMapError(f"{path}: a pixel value exceeds the header's maxval ({text})")
    if "invalid literal" in text:
        return RosMapError(f"{path}: P2 pixel values must be integers ({text})")
    return RosMapError(f"{path}: malformed PGM pixel data ({text})")


def read_pgm(path) -> np.ndarray:
    """Read a PGM image (P5 binary or P2 ASCII, 8 or 16 bit; ``#`` comments in the header) with Pillow.

    Returns an (h, w) int64 array of values scaled to 0..255 (Pillow scales
    a maxval other than 255 to 255, or to 65535 above 255; the latter is
    rounded here to 0..255), row 0 the top row.
    """
    from PIL import Image, UnidentifiedImageError
    path = Path(path)
    try:
        f = open(path, "rb")
    except OSError as e:
        raise RosMapError(f"{path}: cannot read the image ({e.strerror or e})") from None
    with f:
        magic = f.read(2)
        if magic not in (b"P5", b"P2"):
            raise RosMapError(f"{path}: not a PGM image (magic {magic!r}; expected b'P5' or b'P2')")
        f.seek(0)
        try:
            im = Image.open(f, formats=["PPM"])
        except (ValueError, SyntaxError, UnidentifiedImageError, OSError) as e:
            raise _pgm_error(path, e, "header") from None
        try:
            im.load()
        except (ValueError, SyntaxError, OSError) as e:
            raise _pgm_error(path, e, "data") from None
        if im.mode not in ("L", "I", "I;16", "I;16B"):
            raise RosMapError(f"{path}: not a grey-scale PGM image (Pillow mode {im.mode})")
        img = np.asarray(im).astype(np.int64)
        if im.mode != "L":
            img = np.rint(img * (255.0 / 65535.0)).astype(np.int64)
    return img


def write_pgm(path, img) -> None:
    """Write an (h, w) uint8 image as binary PGM (P5, maxval 255, map_saver's format) with Pillow, row 0 on top."""
    from PIL import Image
    img = np.asarray(img)
    if img.ndim != 2 or img.size == 0 or img.min() < 0 or img.max() > 255:
        raise ValueError(f"a PGM image must be a non-empty 2-D array of values 0..255, got shape {img.shape}")
    Image.fromarray(np.ascontiguousarray(img, dtype=np.uint8), mode="L").save(path, format="PPM")


def _field(meta: dict, key: str, path, kind, required=True, default=None):
    if key not in meta:
        if required:
            raise RosMapError(f"{path}, field {key!r}: missing")
        return default
    v = meta[key]
    if kind == "number":
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise RosMapError(f"{path}, field {key!r}: expected a finite number, got {v!r}")
        return float(v)
    if kind == "flag":
        if isinstance(v, bool) or v in (0, 1):
            return int(v)
        raise RosMapError(f"{path}, field {key!r}: expected 0 or 1, got {v!r}")
    if kind == "string":
        if not isinstance(v, str) or not v:
            raise RosMapError(f"{path}, field {key!r}: expected a non-empty string, got {v!r}")
        return v
    raise AssertionError(kind)


def read_ros_map(yaml_path, unknown_value: int = 100) -> OccupancyGrid:
    """Read a ROS map_server map (YAML + PGM) as an :class:`OccupancyGrid`.

    YAML fields: ``image`` (a PGM file, P5 or P2, relative to the YAML file
    unless absolute), ``resolution`` (> 0), ``origin`` [x, y, yaw] (the lower
    left corner of the lower left pixel; yaw must be 0, rotated maps are not
    supported), ``negate`` (0/1), ``occupied_thresh`` and ``free_thresh`` (in
    [0, 1], free < occupied), optional ``mode`` (``trinary`` default,
    ``scale``, ``raw``). As map_server does: a pixel p (scaled to 0..255) has
    occupancy probability occ = (255 - p)/255 (p/255 with negate); occ >
    occupied_thresh -> 100, occ < free_thresh -> 0, otherwise unknown
    (trinary) or 1 + 98 (occ - free)/(occ_th - free), truncated (scale); raw
    mode takes the (negated) pixel value itself, values above 100 unknown.
    Unknown cells get ``unknown_value`` (default 100, i.e. not traversable).
    Image row 0 is the top of the map (largest y): grid row iy = h - 1 - row.
    The grid origin is the centre of cell (0, 0): YAML origin + resolution/2.
    """
    import yaml

    yaml_path = Path(yaml_path)
    if not 0 <= unknown_value <= 100:
        raise ValueError(f"unknown_value must lie in [0, 100], got {unknown_value}")
    try:
        meta = yaml.safe_load(yaml_path.read_text())
    except OSError as e:
        raise RosMapError(f"{yaml_path}: cannot read the map file ({e.strerror or e})") from None
    except yaml.YAMLError as e:
        raise RosMapError(f"{yaml_path}: not valid YAML ({e})") from None
    if not isinstance(meta, dict):
        raise RosMapError(f"{yaml_path}: expected a mapping of map fields, got {type(meta).__name__}")
    image = _field(meta, "image", yaml_path, "string")
    res = _field(meta, "resolution", yaml_path, "number")
    if res <= 0:
        raise RosMapError(f"{yaml_path}, field 'resolution': expected a positive number, got {res!r}")
    origin = meta.get("origin")
    if origin is None:
        raise RosMapError(f"{yaml_path}, field 'origin': missing")
    if (not isinstance(origin, (list, tuple)) or len(origin) != 3
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) for v in origin)):
        raise RosMapError(f"{yaml_path}, field 'origin': expected [x, y, yaw] of finite numbers, got {origin!r}")
    if origin[2] != 0:
        raise RosMapError(f"{yaml_path}, field 'origin': yaw {origin[2]!r} is not supported (only 0)")
    negate = _field(meta, "negate", yaml_path, "flag")
    occ_th = _field(meta, "occupied_thresh", yaml_path, "number")
    free_th = _field(meta, "free_thresh", yaml_path, "number")
    for key, v in (("occupied_thresh", occ_th), ("free_thresh", free_th)):
        if not 0 <= v <= 1:
            raise RosMapError(f"{yaml_path}, field {key!r}: expected a number in [0, 1], got {v!r}")
    if free_th >= occ_th:
        raise RosMapError(f"{yaml_path}, field 'free_thresh': {free_th!r} must be below occupied_thresh {occ_th!r}")
    mode = _field(meta, "mode", yaml_path, "string", required=False, default="trinary")
    if mode not in ROS_MODES:
        raise RosMapError(f"{yaml_path}, field 'mode': expected one of {ROS_MODES}, got {mode!r}")
    img_path = Path(image) if os.path.isabs(image) else yaml_path.parent / image
    if not img_path.is_file():
        raise RosMapError(f"{yaml_path}, field 'image': file {str(img_path)!r} not found")
    if img_path.suffix.lower() not in (".pgm", ".pnm", ""):
        raise RosMapError(f"{yaml_path}, field 'image': only PGM images are supported, got {image!r}")
    px = read_pgm(img_path)
    if negate:
        px = 255 - px
    unknown = np.zeros(px.shape, dtype=bool)
    if mode == "raw":
        val = px.copy()
        unknown = val > 100
    else:
        occ = (255 - px) / 255.0
        val = np.zeros(px.shape, dtype=np.int64)
        val[occ > occ_th] = 100
        mid = ~(occ > occ_th) & ~(occ < free_th)
        if mode == "trinary":
            unknown = mid
        else:
            val[mid] = (1 + 98 * (occ[mid] - free_th) / (occ_th - free_th)).astype(np.int64)
    val[unknown] = unknown_value
    data = np.ascontiguousarray(val[::-1].astype(np.uint8))
    return OccupancyGrid((float(origin[0]) + res / 2, float(origin[1]) + res / 2), float(res), data)


def write_ros_map(grid: OccupancyGrid, yaml_path, image: str | None = None, mode: str = "trinary",
                  occupied_thresh: float = 0.65, free_thresh: float = 0.196) -> Path:
    """Write ``grid`` as a ROS map_server map: ``yaml_path`` and a P5 PGM beside it.

    ``trinary`` (map_saver's format): value >= 65 -> 0 (black, occupied),
    value <= 25 -> 254 (white, free), others 205 (unknown), with negate 0 and
    the given thresholds; exact for 0/100 grids such as :func:`rasterize`
    output. ``raw``: the pixel is the value itself (any 0..100 grid round
    trips). Returns the image path.
    """
    if mode not in ("trinary", "raw"):
        raise ValueError(f"mode must be 'trinary' or 'raw' for writing, got {mode!r}")
    if not 0 <= free_thresh < occupied_thresh <= 1:
        raise ValueError(f"need 0 <= free_thresh < occupied_thresh <= 1, got {free_thresh}, {occupied_thresh}")
    yaml_path = Path(yaml_path)
    d = np.asarray(grid.data)
    if d.ndim != 2 or d.size == 0 or d.min() < 0 or d.max() > 100:
        raise ValueError("grid data must be a non-empty 2-D array of values in [0, 100]")
    image = image or yaml_path.with_suffix(".pgm").name
    img_path = yaml_path.parent / image
    if mode == "raw":
        img = d.astype(np.uint8)
    else:
        img = np.full(d.shape, 205, dtype=np.uint8)
        img[d >= 65] = 0
        img[d <= 25] = 254
    write_pgm(img_path, img[::-1])
    res = float(grid.resolution)
    ox = float(grid.origin[0]) - res / 2
    oy = float(grid.origin[1]) - res / 2
    lines = [f"image: {image}", f"resolution: {res!r}", f"origin: [{ox!r}, {oy!r}, 0.0]", "negate: 0",
             f"occupied_thresh: {float(occupied_thresh)!r}", f"free_thresh: {float(free_thresh)!r}"]
    if mode != "trinary":
        lines.append(f"mode: {mode}")
    yaml_path.write_text("\n".join(lines) + "\n")
    return img_path
