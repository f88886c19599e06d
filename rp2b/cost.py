"""The path cost of RP2B-24 (paper Eqs. 1-4, contract in ``cost.md``).

cost = L * (1 + beta * V), with L the polyline length and V the violation:
for every obstacle, the mean over the m path points of a per-point violation
(1 - d/r inside a circle, the normalised depth inside a rectangle), where a
point whose outgoing segment crosses the obstacle scores 1. V sums the
obstacles (the authors' reference implementation, default) or averages them
(the paper's Eq. 4, ``violation_mode="mean"``).

Two implementations live here:
- :func:`polyline_cost_reference`, a plain readable transcription of the
  contract, the oracle of the tests;
- :class:`CostModel`, the fast path (numba kernels in :mod:`rp2b.kernels`)
  that scores whole populations in one call.

>>> from rp2b.maps import get_map
>>> cm = CostModel(get_map("M1"))
>>> round(float(cm.evaluate(get_map("M1").straight_line()[None])[0][0]), 4)
20.025
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import kernels
from .maps import Circle, Map, Rectangle
from .spline import as_population, full_points, parameter_grid, spline_through

__all__ = ["DEFAULT_BETA", "DEFAULT_SPLINE_POINTS", "VIOLATION_MODES", "PathScore",
           "polyline_cost_reference", "path_cost_reference", "CostModel"]

DEFAULT_BETA = 100.0
DEFAULT_SPLINE_POINTS = 100
VIOLATION_MODES = ("sum", "mean")


@dataclass(frozen=True)
class PathScore:
    cost: float
    length: float
    violation: float

    @property
    def collision_free(self) -> bool:
        return self.violation == 0.0

    def to_dict(self) -> dict:
        return {"cost": self.cost, "length": self.length, "violation": self.violation}


# ----------------------------------------------------------------------------- reference

def _orient(a, b, p) -> float:
    return (p[0] - a[0]) * (b[1] - a[1]) - (p[1] - a[1]) * (b[0] - a[0])


def _in_box(a, b, p) -> bool:
    return min(a[0], b[0]) <= p[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= p[1] <= max(a[1], b[1])


def segments_intersect(p1, p2, p3, p4) -> bool:
    """Closed segments [p1, p2] and [p3, p4] intersect (orientation test)."""
    d1, d2 = _orient(p3, p4, p1), _orient(p3, p4, p2)
    d3, d4 = _orient(p1, p2, p3), _orient(p1, p2, p4)
    if ((d1 > 0 > d2) or (d1 < 0 < d2)) and ((d3 > 0 > d4) or (d3 < 0 < d4)):
        return True
    return ((d1 == 0 and _in_box(p3, p4, p1)) or (d2 == 0 and _in_box(p3, p4, p2))
            or (d3 == 0 and _in_box(p1, p2, p3)) or (d4 == 0 and _in_box(p1, p2, p4)))


def segment_hits_circle(a, b, c: Circle) -> bool:
    (cx, cy), r = c.center, c.radius
    if max(a[0], b[0]) < cx - r or min(a[0], b[0]) > cx + r or max(a[1], b[1]) < cy - r or min(a[1], b[1]) > cy + r:
        return False
    d = (b[0] - a[0], b[1] - a[1])
    f = (a[0] - cx, a[1] - cy)
    qa = d[0] * d[0] + d[1] * d[1]
    qb = 2 * (f[0] * d[0] + f[1] * d[1])
    qc = f[0] * f[0] + f[1] * f[1] - r * r
    disc = qb * qb - 4 * qa * qc
    if disc < 0 or qa == 0:
        return False
    t1 = (-qb - math.sqrt(disc)) / (2 * qa)
    t2 = (-qb + math.sqrt(disc)) / (2 * qa)
    return 0 <= t1 <= 1 or 0 <= t2 <= 1


def segment_hits_rectangle(a, b, rc: Rectangle) -> bool:
    x0, x1, y0, y1 = rc.x0, rc.x1, rc.y0, rc.y1
    if max(a[0], b[0]) < x0 or min(a[0], b[0]) > x1 or max(a[1], b[1]) < y0 or min(a[1], b[1]) > y1:
        return False
    corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    return any(segments_intersect(a, b, corners[i], corners[(i + 1) % 4]) for i in range(4))


def point_violation(p, o) -> float:
    if isinstance(o, Circle):
        return max(1 - math.hypot(p[0] - o.center[0], p[1] - o.center[1]) / o.radius, 0.0)
    if o.x0 <= p[0] <= o.x1 and o.y0 <= p[1] <= o.y1:
        return min(min(p[0] - o.x0, o.x1 - p[0]) / (o.width / 2),
                   min(p[1] - o.y0, o.y1 - p[1]) / (o.height / 2))
    return 0.0


def polyline_cost_reference(points, obstacles, beta: float = DEFAULT_BETA,
                            violation_mode: str = "sum") -> PathScore:
    """Cost of a polyline, transcribed from ``cost.md`` one step at a time."""
    _check_mode(violation_mode)
    q = [tuple(map(float, p)) for p in np.asarray(points, dtype=float).reshape(-1, 2)]
    m = len(q)
    length = sum(math.sqrt((q[j + 1][0] - q[j][0]) ** 2 + (q[j + 1][1] - q[j][1]) ** 2) for j in range(m - 1))
    total = 0.0
    for o in obstacles:
        hits = segment_hits_circle if isinstance(o, Circle) else segment_hits_rectangle
        v = [point_violation(p, o) for p in q]
        for j in range(m - 1):
            if hits(q[j], q[j + 1], o):
                v[j] = 1.0
        total += sum(v) / m
    if violation_mode == "mean" and len(obstacles):
        total /= len(obstacles)
    return PathScore(length * (1 + beta * total), length, total)


def path_cost_reference(m: Map, waypoints, spline_points: int = DEFAULT_SPLINE_POINTS,
                        beta: float = DEFAULT_BETA, violation_mode: str = "sum") -> PathScore:
    """Reference cost of interior waypoints on map ``m`` (spline, then polyline cost)."""
    Q = spline_through(full_points(m.start, waypoints, m.goal), spline_points)
    return polyline_cost_reference(Q, m.obstacles, beta, violation_mode)


def _check_mode(mode: str) -> None:
    if mode not in VIOLATION_MODES:
        raise ValueError(f"violation_mode must be one of {VIOLATION_MODES}, got {mode!r}")


# ----------------------------------------------------------------------------- fast path

class CostModel:
    """Fast cost of one map: whole populations per call (numba, cached).

    ``evaluate(X)`` takes X of shape (P, nd, 2) or (P, 2 * nd) (x1, y1, x2, y2,
    ...) and returns the arrays (cost, length, violation). Any number of
    waypoints, spline points and any beta are accepted.
    """

    def __init__(self, m: Map, spline_points: int = DEFAULT_SPLINE_POINTS,
                 beta: float = DEFAULT_BETA, violation_mode: str = "sum"):
        _check_mode(violation_mode)
        if spline_points < 2:
            raise ValueError(f"spline_points must be at least 2, got {spline_points}")
        self.map = m
        self.spline_points = int(spline_points)
        self.beta = float(beta)
        self.violation_mode = violation_mode
        self.start = np.asarray(m.start, dtype=float)
        self.goal = np.asarray(m.goal, dtype=float)
        r = [(o.x0, o.x1, o.y0, o.y1, o.width / 2, o.height / 2)
             for o in m.obstacles if isinstance(o, Rectangle)]
        self._circles = np.ascontiguousarray(m.circles)
        self._rects = np.array(r, dtype=float).reshape(-1, 6)
        self._bp = kernels.broad_phase(self._circles, self._rects)
        self._s = parameter_grid(self.spline_points)
        self._grids: dict[int, tuple] = {}
        self.inv_nobst = 1.0 / m.nobst if (violation_mode == "mean" and m.nobst) else 1.0

    # The obstacle arrays (circles (nc, 3): cx, cy, r; rects (nr, 6): x0, x1, y0,
    # y1, w/2, h/2). Assigning a new array rebuilds the per-map broad phase.
    @property
    def circles(self) -> np.ndarray:
        return self._circles

    @circles.setter
    def circles(self, value) -> None:
        self._circles = np.ascontiguousarray(np.asarray(value, dtype=np.float64).reshape(-1, 3))
        self._bp = kernels.broad_phase(self._circles, self._rects)

    @property
    def rects(self) -> np.ndarray:
        return self._rects

    @rects.setter
    def rects(self, value) -> None:
        self._rects = np.ascontiguousarray(np.asarray(value, dtype=np.float64).reshape(-1, 6))
        self._bp = kernels.broad_phase(self._circles, self._rects)

    def _grid(self, k: int):
        """Parameter grid of k points and the samples' intervals (cached per k)."""
        g = self._grids.get(k)
        if g is None:
            t = parameter_grid(k)
            g = self._grids[k] = (t, *kernels.sample_intervals(t, self._s))
        return g

    def evaluate(self, X) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        X = as_population(X)
        P, nd = X.shape[0], X.shape[1]
        cost, length, viol = np.empty(P), np.empty(P), np.empty(P)
        t, seg, loc = self._grid(nd + 2)
        kernels.batch_spline_eval_bp(X, self.start, self.goal, t, self._s, seg, loc, self.circles, self.rects,
                                     *self._bp, self.beta, self.inv_nobst, cost, length, viol)
        return cost, length, viol

    def cost(self, X) -> np.ndarray:
        return self.evaluate(X)[0]

    def score(self, waypoints) -> PathScore:
        c, L, v = self.evaluate(np.asarray(waypoints, dtype=float).reshape(1, -1, 2))
        return PathScore(float(c[0]), float(L[0]), float(v[0]))

    def path(self, waypoints) -> np.ndarray:
        """The ns spline points of the path through ``waypoints``."""
        P = full_points(self.start, waypoints, self.goal)
        Q = np.empty((self.spline_points, 2))
        t, seg, loc = self._grid(len(P))
        kernels.spline_samples(P, t, self._s, seg, loc, Q,
                               np.empty((len(P) - 1, 4)), np.empty((6, len(P))))
        return Q

    def samples(self, X) -> np.ndarray:
        """The ns spline points of every path of the population X, shape (P, ns, 2)
        (bit for bit :meth:`path` per row, in one compiled call)."""
        X = as_population(X)
        out = np.empty((X.shape[0], self.spline_points, 2))
        t, seg, loc = self._grid(X.shape[1] + 2)
        kernels.batch_spline_samples(X, self.start, self.goal, t, self._s, seg, loc, out)
        return out

    def evaluate_polylines(self, Q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Score P polylines of equal length, Q (P, m, 2), e.g. two-point segments."""
        Q = np.ascontiguousarray(np.asarray(Q, dtype=np.float64))
        if Q.ndim == 2:
            Q = Q[None]
        if Q.ndim != 3 or Q.shape[2] != 2 or Q.shape[1] < 1:
            raise ValueError(f"expected polylines of shape (P, m, 2) with m >= 1, got {Q.shape}")
        P = Q.shape[0]
        cost, length, viol = np.empty(P), np.empty(P), np.empty(P)
        kernels.batch_polyline_eval_bp(Q, self.circles, self.rects, *self._bp, self.beta, self.inv_nobst,
                                       cost, length, viol)
        return cost, length, viol

    def score_polyline(self, points) -> PathScore:
        c, L, v = self.evaluate_polylines(np.asarray(points, dtype=float).reshape(1, -1, 2))
        return PathScore(float(c[0]), float(L[0]), float(v[0]))
