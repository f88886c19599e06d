"""A population-parallel scoring kernel: the paths of a block are the SIMD lanes.

:func:`rp2b.kernels.batch_spline_eval_bp` scores a block's paths one after another: each path's
segments go through the broad-phase grid, the box test and then the exact tests of the pairs that
pass, with data-dependent loops and branches. This kernel turns the loops round: for every
obstacle and every segment index it runs over the block's paths (columns of the spline block's
sample-major (ns, 2 B) array, contiguous in memory), so that every inner loop is the same
branch-free arithmetic on adjacent paths and compiles to vector instructions (8 doubles per
instruction with AVX-512).

Each path's own operations are those of :func:`rp2b.kernels._polyline_core`, in its order:
- the length summed segment by segment;
- each obstacle's sum started by the last point's violation and then, segment by segment, the
  contribution of every (segment, obstacle) pair whose boxes meet (the same box test, on the same
  boxes of :func:`rp2b.kernels.broad_phase`); a pair that fails it adds +0.0, which changes no bit
  of a sum that is never -0.0;
- the obstacles' sums divided by the point count and added in obstacle order.
The grid of the broad phase only ever removes pairs that fail the box test (it is conservative),
so leaving it out changes which pairs are tested, not which contribute: the results are bit for
bit the current kernel's, which the tests check on the reference vectors and on random populations
of every map. A segment index at which no path of the block passes the box test is skipped after
the (cheap, vectorised) box test alone.

Compiled, like every kernel, with NumPy's error model (:mod:`rp2b.compiled`): a division by zero
gives inf or NaN instead of a Python exception (the per-division checks would stop vectorisation);
lanes where that can happen (a zero-length segment in the circle test) are masked out exactly as
the scalar test returns early.
No fastmath, as in :mod:`rp2b.kernels`.

The kernel is used by the scoring benchmark (``python -m rp2b bench --suite cost``), which prints
its rate against the current kernel's. Measured over the 50 maps it is slower (0.69 of the current
kernel's rate, 0.33 on M50; faster only on maps of 2-5 obstacles, up to 2x): the current kernel's
broad phase leaves each segment a few candidate obstacles, where this one tests every pair for
every path (docs/speed.md has the table and why). So the planners score with the current kernel.
(Switching them would also change every planner's code fingerprint, :mod:`rp2b.fingerprint`, so
that the archive of the paper run would serve none of their runs until it is made again.)
"""
from __future__ import annotations

import math

import numpy as np

from rp2b import kernels

from .compiled import njit

__all__ = ["batch_spline_eval_lanes", "score_lanes", "evaluate_lanes"]


@njit
def score_lanes(T, pb, circles, rects, boxes, beta, inv_nobst, p0, cost, length, violation,
                L, V, acc, ok):
    """Score the pb paths of a spline block: T (ns, >= 2 pb) holds path q's x samples in column q
    and its y samples in column pb + q; results into cost/length/violation[p0 + q]. ``L``, ``V``,
    ``acc`` (float64) and ``ok`` (int64) are scratch arrays of at least pb elements."""
    ns = T.shape[0]
    m = ns
    g = ns - 1
    nc = circles.shape[0]
    nr = rects.shape[0]
    for q in range(pb):
        L[q] = 0.0
        V[q] = 0.0
    for j in range(ns - 1):
        for q in range(pb):
            dx = T[j + 1, q] - T[j, q]
            dy = T[j + 1, pb + q] - T[j, pb + q]
            L[q] += math.sqrt(dx * dx + dy * dy)
    for b in range(nc + nr):
        X0 = boxes[b, 0]
        X1 = boxes[b, 1]
        Y0 = boxes[b, 2]
        Y1 = boxes[b, 3]
        # the obstacle's sum starts with the last point's violation
        if b < nc:
            cx = circles[b, 0]
            cy = circles[b, 1]
            r = circles[b, 2]
            for q in range(pb):
                ex = T[g, q] - cx
                ey = T[g, pb + q] - cy
                v = 1.0 - math.sqrt(ex * ex + ey * ey) / r
                acc[q] = v if v > 0.0 else 0.0
        else:
            e = b - nc
            x0 = rects[e, 0]
            x1 = rects[e, 1]
            y0 = rects[e, 2]
            y1 = rects[e, 3]
            hw = rects[e, 4]
            hh = rects[e, 5]
            for q in range(pb):
                gx = T[g, q]
                gy = T[g, pb + q]
                inside = (x0 <= gx) & (gx <= x1) & (y0 <= gy) & (gy <= y1)
                depth = min(min(gx - x0, x1 - gx) / hw, min(gy - y0, y1 - gy) / hh)
                acc[q] = depth if inside else 0.0
        # then, segment by segment, the pairs whose boxes meet
        for j in range(ns - 1):
            npass = 0
            for q in range(pb):
                ax = T[j, q]
                ex = T[j + 1, q]
                ay = T[j, pb + q]
                ey = T[j + 1, pb + q]
                t = 1 if ((max(ax, ex) >= X0) & (min(ax, ex) <= X1) & (max(ay, ey) >= Y0)
                          & (min(ay, ey) <= Y1)) else 0
                ok[q] = t
                npass += t
            if npass == 0:
                continue
            if b < nc:
                for q in range(pb):
                    ax = T[j, q]
                    ex = T[j + 1, q]
                    ay = T[j, pb + q]
                    ey = T[j + 1, pb + q]
                    # segment_hits_circle, its early returns as masks
                    rej = ((max(ax, ex) < cx - r) | (min(ax, ex) > cx + r) | (max(ay, ey) < cy - r)
                           | (min(ay, ey) > cy + r))
                    dx = ex - ax
                    dy = ey - ay
                    fx = ax - cx
                    fy = ay - cy
                    a = dx * dx + dy * dy
                    bb = 2.0 * (fx * dx + fy * dy)
                    c = fx * fx + fy * fy - r * r
                    disc = bb * bb - 4.0 * a * c
                    sq = math.sqrt(disc if disc >= 0.0 else 0.0)
                    t1 = (-bb - sq) / (2.0 * a)
                    t2 = (-bb + sq) / (2.0 * a)
                    hit = ((not rej) & (disc >= 0.0) & (a != 0.0)
                           & (((0.0 <= t1) & (t1 <= 1.0)) | ((0.0 <= t2) & (t2 <= 1.0))))
                    v = 1.0 - math.sqrt(fx * fx + fy * fy) / r
                    add = 1.0 if hit else (v if v > 0.0 else 0.0)
                    acc[q] += add if ok[q] != 0 else 0.0
            else:
                for q in range(pb):
                    ax = T[j, q]
                    ex = T[j + 1, q]
                    ay = T[j, pb + q]
                    ey = T[j + 1, pb + q]
                    both = ((x0 < ax) & (ax < x1) & (y0 < ay) & (ay < y1) & (x0 < ex) & (ex < x1)
                            & (y0 < ey) & (ey < y1))
                    dx = ex - ax
                    dy = ey - ay
                    o1 = (x0 - ax) * dy - (y0 - ay) * dx
                    o2 = (x1 - ax) * dy - (y0 - ay) * dx
                    o3 = (x1 - ax) * dy - (y1 - ay) * dx
                    o4 = (x0 - ax) * dy - (y1 - ay) * dx
                    sep = (((o1 > 0) & (o2 > 0) & (o3 > 0) & (o4 > 0))
                           | ((o1 < 0) & (o2 < 0) & (o3 < 0) & (o4 < 0)))
                    hit = not (both | sep)
                    inside = (x0 <= ax) & (ax <= x1) & (y0 <= ay) & (ay <= y1)
                    depth = min(min(ax - x0, x1 - ax) / hw, min(ay - y0, y1 - ay) / hh)
                    add = 1.0 if hit else (depth if inside else 0.0)
                    acc[q] += add if ok[q] != 0 else 0.0
        for q in range(pb):
            V[q] += acc[q] / m
    for q in range(pb):
        Vq = V[q] * inv_nobst
        p = p0 + q
        length[p] = L[q]
        violation[p] = Vq
        cost[p] = L[q] * (1.0 + beta * Vq)


@njit
def batch_spline_eval_lanes(X, start, goal, t, s, seg, loc, circles, rects, geom, boxes, rx, ry,
                            beta, inv_nobst, cost, length, violation):
    """:func:`rp2b.kernels.batch_spline_eval_bp` (same arguments, same results bit for bit) with the
    obstacle tests population-parallel (:func:`score_lanes`). Paths of fewer than 4 points (one or
    no waypoint) go to the current kernel, which scores them one by one."""
    P = X.shape[0]
    k = X.shape[1] + 2
    ns = s.shape[0]
    if k < 4 or ns < 2:
        kernels.batch_spline_eval_bp(X, start, goal, t, s, seg, loc, circles, rects, geom, boxes, rx, ry,
                                     beta, inv_nobst, cost, length, violation)
        return
    dx, w, dia, sup, r0, rn, B, F, dv, R, C0, C1, T, Qs = kernels._spline_setup(t, P, k, ns)
    L = np.empty(B)
    V = np.empty(B)
    acc = np.empty(B)
    ok = np.empty(B, np.int64)
    for p0 in range(0, P, B):
        pb = min(B, P - p0)
        kernels._spline_block(X, p0, pb, start, goal, dx, w, dia, sup, r0, rn, seg, loc, F, dv, R, C0,
                              C1, T, Qs)
        score_lanes(T, pb, circles, rects, boxes, beta, inv_nobst, p0, cost, length, violation,
                    L, V, acc, ok)


def evaluate_lanes(model, X):
    """``model.evaluate(X)`` of a :class:`rp2b.cost.CostModel` with this kernel: the same
    population shapes in, the same (cost, length, violation) out, bit for bit."""
    from rp2b.cost import as_population
    X = as_population(X)
    P = X.shape[0]
    cost, length, viol = np.empty(P), np.empty(P), np.empty(P)
    t, seg, loc = model._grid(X.shape[1] + 2)
    batch_spline_eval_lanes(X, model.start, model.goal, t, model._s, seg, loc, model.circles, model.rects,
                            *model._bp, model.beta, model.inv_nobst, cost, length, viol)
    return cost, length, viol
