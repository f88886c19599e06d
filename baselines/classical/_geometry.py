"""Exact collision geometry shared by the classical planners.

Everything here agrees with the polyline cost of ``cost.md``
(:mod:`rp2b.cost`): a point is in collision when it lies strictly inside an
obstacle (positive point violation), a straight motion is in collision when
either endpoint is, or when the closed segment meets the obstacle's boundary
(the cost's segment override, the same numba tests as
:mod:`rp2b.kernels`). A polyline whose every segment passes
:func:`segment_free` therefore has violation 0 under the cost.

Obstacle arrays (:func:`obstacle_arrays`):
- ``circles``: (nc, 3) rows cx, cy, r;
- ``rects``: (nr, 4) rows x0, x1, y0, y1.
"""
from __future__ import annotations

import math

import numpy as np

from rp2b.compiled import njit
from rp2b.kernels import segment_hits_circle, segment_hits_rect
from rp2b.maps import Map, Rectangle

__all__ = ["obstacle_arrays", "point_free", "segment_free", "clearance", "clearance_gradient"]


def obstacle_arrays(m: Map) -> tuple[np.ndarray, np.ndarray]:
    """(circles (nc, 3), rects (nr, 4)) float arrays of the map's obstacles."""
    circles = np.ascontiguousarray(m.circles, dtype=np.float64).reshape(-1, 3)
    r = [(o.x0, o.x1, o.y0, o.y1) for o in m.obstacles if isinstance(o, Rectangle)]
    rects = np.ascontiguousarray(np.array(r, dtype=np.float64).reshape(-1, 4))
    return circles, rects


def bounds_array(m: Map) -> np.ndarray:
    """The map's bounds as the float array (xmin, xmax, ymin, ymax) the compiled loops take."""
    b = m.bounds
    return np.array([b.xmin, b.xmax, b.ymin, b.ymax], dtype=float)


@njit
def point_free(x, y, circles, rects):
    """The point is not strictly inside any obstacle (zero point violation)."""
    for i in range(circles.shape[0]):
        dx = x - circles[i, 0]
        dy = y - circles[i, 1]
        if math.sqrt(dx * dx + dy * dy) < circles[i, 2]:
            return False
    for i in range(rects.shape[0]):
        if rects[i, 0] < x < rects[i, 1] and rects[i, 2] < y < rects[i, 3]:
            return False
    return True


@njit
def segment_free(ax, ay, bx, by, circles, rects):
    """The straight motion a -> b has zero violation under the polyline cost:
    both endpoints free and the closed segment meets no obstacle."""
    if not point_free(ax, ay, circles, rects) or not point_free(bx, by, circles, rects):
        return False
    for i in range(circles.shape[0]):
        if segment_hits_circle(ax, ay, bx, by, circles[i, 0], circles[i, 1], circles[i, 2]):
            return False
    for i in range(rects.shape[0]):
        if segment_hits_rect(ax, ay, bx, by, rects[i, 0], rects[i, 1], rects[i, 2], rects[i, 3]):
            return False
    return True


@njit
def clearance(x, y, circles, rects):
    """Distance from the point to the nearest obstacle boundary (0 inside or
    on an obstacle; +inf without obstacles)."""
    best = np.inf
    for i in range(circles.shape[0]):
        dx = x - circles[i, 0]
        dy = y - circles[i, 1]
        d = math.sqrt(dx * dx + dy * dy) - circles[i, 2]
        if d < best:
            best = d
    for i in range(rects.shape[0]):
        dx = max(rects[i, 0] - x, 0.0, x - rects[i, 1])
        dy = max(rects[i, 2] - y, 0.0, y - rects[i, 3])
        d = math.sqrt(dx * dx + dy * dy)
        if d < best:
            best = d
    return max(best, 0.0)


@njit
def clearance_gradient(x, y, circles, rects, out_d, out_gx, out_gy):
    """Per obstacle: distance d from the point to the obstacle and the unit
    vector pointing from the obstacle's nearest point to the point (the
    direction in which d grows). Written to out_d, out_gx, out_gy (circles
    first, then rectangles). Inside an obstacle d = 0 and the direction is
    the outward one through the nearest boundary."""
    k = 0
    for i in range(circles.shape[0]):
        dx = x - circles[i, 0]
        dy = y - circles[i, 1]
        n = math.sqrt(dx * dx + dy * dy)
        out_d[k] = max(n - circles[i, 2], 0.0)
        if n > 0.0:
            out_gx[k] = dx / n
            out_gy[k] = dy / n
        else:
            out_gx[k] = 1.0
            out_gy[k] = 0.0
        k += 1
    for i in range(rects.shape[0]):
        x0, x1, y0, y1 = rects[i, 0], rects[i, 1], rects[i, 2], rects[i, 3]
        px = min(max(x, x0), x1)
        py = min(max(y, y0), y1)
        dx = x - px
        dy = y - py
        n = math.sqrt(dx * dx + dy * dy)
        if n > 0.0:
            out_d[k] = n
            out_gx[k] = dx / n
            out_gy[k] = dy / n
        else:  # inside or on the boundary: leave through the nearest edge
            out_d[k] = 0.0
            e = np.array([x - x0, x1 - x, y - y0, y1 - y])
            j = np.argmin(e)
            out_gx[k] = -1.0 if j == 0 else (1.0 if j == 1 else 0.0)
            out_gy[k] = -1.0 if j == 2 else (1.0 if j == 3 else 0.0)
        k += 1
