"""Compiled (numba) kernels of the polyline cost of ``cost.md``.

These are the hot path of every waypoint planner: a whole population of
waypoint vectors is smoothed and scored in one call. They are compiled once
and cached on disk, with NumPy's error model (:mod:`rp2b.compiled`: no zero
test before a division), so a new process loads them instead of recompiling. :mod:`rp2b.cost` holds the readable scalar reference that these
kernels are tested against.

Obstacle arrays:
- ``circles``: (nc, 3) rows cx, cy, r;
- ``rects``: (nr, 6) rows x0, x1, y0, y1, w/2, h/2.
Obstacle b < nc is circle b, the others rectangle b - nc; the violation sums
them in that order (circles first, then rectangles, each in definition order).

How the batch evaluator is organised (``docs/cost.md``):
- Spline: the splines of a block of up to :data:`PATH_BLOCK` paths are
  computed together, the x and y curves of all paths side by side as the
  columns of (k, 2P) arrays, so that every step of the tridiagonal solve is a
  loop over independent columns (SIMD, no dependency chain through the
  divisions). The elimination factors of the not-a-knot system depend on the
  parameter grid only and are computed once (:func:`spline_factors`). Every
  floating-point operation is the one :func:`spline_samples` performs on one
  curve, in the same order, so the samples are bit for bit the same.
- Obstacles: a per-map broad phase (:func:`broad_phase`) divides the joint
  bounding box of the obstacles into :data:`GRID_CELLS` columns and rows and
  tabulates, for every range of columns (rows), the bit set of obstacles whose
  box meets it. A segment's candidates are the AND of the two table entries of
  its box's cell ranges, so each segment meets only the obstacles near it.
  The (segment, obstacle) pairs that pass the box test are listed first
  (appended without branches), then the exact tests run over the list, the
  rectangle test written branch-free. On maps of up to :data:`FLAT_OBSTACLES`
  obstacles the grid costs more than it saves: there every segment's box is
  tested against each obstacle's in a branch-free loop over the segments, and
  the exact tests follow for the segments that pass. Per-obstacle sums are
  accumulated in the same order as a plain loop over all points, so skipping
  the far pairs (whose points have zero violation) changes no bit of the result.
No kernel uses fastmath: reassociation or contraction to FMA would change the
rounding that the reference vectors pin down. No divisor in the scoring can be
zero for finite waypoints (the spline's parameter grid has distinct knots, every
obstacle has a positive radius or size, the violation divides by the sample
count).
"""
from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic

from .compiled import njit

__all__ = ["polyline_eval", "spline_samples", "sample_intervals", "spline_factors", "broad_phase",
           "batch_spline_eval", "batch_polyline_eval", "batch_spline_eval_bp", "batch_polyline_eval_bp",
           "batch_spline_samples", "segment_hits_circle", "segment_hits_rect", "path_length",
           "PATH_BLOCK", "GRID_CELLS", "FLAT_OBSTACLES"]

#: Paths whose splines are solved together (columns of the (k, 2P) arrays).
PATH_BLOCK = 32
#: Columns and rows of the broad-phase grid over the obstacles' bounding box.
GRID_CELLS = 32
#: Up to this many obstacles a polyline's segments are box-tested against every obstacle
#: (:func:`_polyline_flat`); above it the grid finds each segment's candidates
#: (:func:`_polyline_grid`). Measured on x86-64-v3 (docs/speed.md): on the 50 maps (at most 20
#: obstacles) the flat pass is 1.05-3.6x as fast as the grid; on maps of 20-64 random obstacles
#: crossed by paths close to a straight line it falls to 0.93-0.58x.
FLAT_OBSTACLES = 20


@intrinsic
def _trailing_zeros(typingctx, x):
    """Index of the lowest set bit of a non-zero unsigned 64-bit integer."""
    if not isinstance(x, types.Integer):
        return None

    def codegen(context, builder, signature, args):
        return builder.cttz(args[0], ir.Constant(ir.IntType(1), 0))

    return types.int64(x), codegen


@njit(inline="always")
def _orient(ax, ay, bx, by, px, py):
    return (px - ax) * (by - ay) - (py - ay) * (bx - ax)


@njit(inline="always")
def _on_segment(ax, ay, bx, by, px, py):
    return (min(ax, bx) <= px <= max(ax, bx)) and (min(ay, by) <= py <= max(ay, by))


@njit
def _segments_intersect(p1x, p1y, p2x, p2y, p3x, p3y, p4x, p4y):
    d1 = _orient(p3x, p3y, p4x, p4y, p1x, p1y)
    d2 = _orient(p3x, p3y, p4x, p4y, p2x, p2y)
    d3 = _orient(p1x, p1y, p2x, p2y, p3x, p3y)
    d4 = _orient(p1x, p1y, p2x, p2y, p4x, p4y)
    if ((d1 > 0 and d2 < 0) or (d1 < 0 and d2 > 0)) and ((d3 > 0 and d4 < 0) or (d3 < 0 and d4 > 0)):
        return True
    if d1 == 0 and _on_segment(p3x, p3y, p4x, p4y, p1x, p1y):
        return True
    if d2 == 0 and _on_segment(p3x, p3y, p4x, p4y, p2x, p2y):
        return True
    if d3 == 0 and _on_segment(p1x, p1y, p2x, p2y, p3x, p3y):
        return True
    if d4 == 0 and _on_segment(p1x, p1y, p2x, p2y, p4x, p4y):
        return True
    return False


@njit
def segment_hits_circle(ax, ay, bx, by, cx, cy, r):
    if max(ax, bx) < cx - r or min(ax, bx) > cx + r or max(ay, by) < cy - r or min(ay, by) > cy + r:
        return False
    dx = bx - ax
    dy = by - ay
    fx = ax - cx
    fy = ay - cy
    a = dx * dx + dy * dy
    b = 2.0 * (fx * dx + fy * dy)
    c = fx * fx + fy * fy - r * r
    disc = b * b - 4.0 * a * c
    if disc < 0 or a == 0.0:
        return False
    sq = math.sqrt(disc)
    t1 = (-b - sq) / (2.0 * a)
    t2 = (-b + sq) / (2.0 * a)
    return (0.0 <= t1 <= 1.0) or (0.0 <= t2 <= 1.0)


@njit
def segment_hits_rect(ax, ay, bx, by, x0, x1, y0, y1):
    if max(ax, bx) < x0 or min(ax, bx) > x1 or max(ay, by) < y0 or min(ay, by) > y1:
        return False
    if _segments_intersect(ax, ay, bx, by, x0, y0, x1, y0):
        return True
    if _segments_intersect(ax, ay, bx, by, x1, y0, x1, y1):
        return True
    if _segments_intersect(ax, ay, bx, by, x1, y1, x0, y1):
        return True
    if _segments_intersect(ax, ay, bx, by, x0, y1, x0, y0):
        return True
    return False


@njit(inline="always")
def _segment_hits_rect_boundary(ax, ay, bx, by, x0, x1, y0, y1):
    """The closed segment meets an edge of the rectangle.

    Equivalent to the reference's four edge tests: it meets an edge iff it
    meets the closed rectangle (separating axes: the two coordinate axes by
    comparison, the segment's normal by the orientation of the four corners,
    the same products the reference computes) and is not wholly inside the
    open rectangle. The caller has already done the bounding-box reject.
    """
    if x0 < ax < x1 and y0 < ay < y1 and x0 < bx < x1 and y0 < by < y1:
        return False
    dx = bx - ax
    dy = by - ay
    o1 = (x0 - ax) * dy - (y0 - ay) * dx
    o2 = (x1 - ax) * dy - (y0 - ay) * dx
    o3 = (x1 - ax) * dy - (y1 - ay) * dx
    o4 = (x0 - ax) * dy - (y1 - ay) * dx
    if o1 > 0 and o2 > 0 and o3 > 0 and o4 > 0:
        return False
    if o1 < 0 and o2 < 0 and o3 < 0 and o4 < 0:
        return False
    return True


@njit(inline="always")
def _cell(v, g0, inv, n):
    """Grid column/row of coordinate v, clamped to [0, n-1] (NaN -> 0).

    Monotone non-decreasing in v, so cell ranges of two overlapping intervals
    overlap: the broad phase can only add candidates, never lose one.
    """
    u = (v - g0) * inv
    if u >= 0.0:
        if u < n:
            return int(u)
        return n - 1
    return 0


@njit
def broad_phase(circles, rects, cells=GRID_CELLS):
    """Per-map broad-phase tables ``(geom, boxes, rx, ry)``.

    ``boxes`` (nb, 4): x0, x1, y0, y1 of every obstacle: for a rectangle its
    own closed box (the reference's bounding-box reject, exact); for a circle
    the box of the circle widened by a relative 1e-9, so that no point whose
    rounded violation 1 - d/r is positive lies outside it (the widened
    candidates then go through the reference's own tests, box reject
    included). ``geom`` = (gx0, gy0, sx, sy, n): origin and scale of the
    n x n grid (n = ``cells``) over the union of the boxes. ``rx[w, i0, i1]`` is word w of the
    bit set of obstacles whose box meets columns i0..i1 (``ry`` for rows).
    """
    nc = circles.shape[0]
    nb = nc + rects.shape[0]
    nw = max((nb + 63) // 64, 1)
    n = max(int(cells), 1)
    boxes = np.empty((nb, 4))
    for b in range(nc):
        cx = circles[b, 0]
        cy = circles[b, 1]
        r = circles[b, 2]
        mg = 1e-9 * (abs(cx) + abs(cy) + r + 1.0)
        boxes[b, 0] = cx - r - mg
        boxes[b, 1] = cx + r + mg
        boxes[b, 2] = cy - r - mg
        boxes[b, 3] = cy + r + mg
    for b in range(rects.shape[0]):
        for e in range(4):
            boxes[nc + b, e] = rects[b, e]
    gx0, gx1, gy0, gy1 = 0.0, 1.0, 0.0, 1.0
    if nb:
        gx0 = boxes[:, 0].min()
        gx1 = boxes[:, 1].max()
        gy0 = boxes[:, 2].min()
        gy1 = boxes[:, 3].max()
    sx = n / (gx1 - gx0) if gx1 > gx0 else 1.0
    sy = n / (gy1 - gy0) if gy1 > gy0 else 1.0
    geom = np.array([gx0, gy0, sx, sy, float(n)])
    colx = np.zeros((nw, n), dtype=np.uint64)
    coly = np.zeros((nw, n), dtype=np.uint64)
    for b in range(nb):
        w = b // 64
        bit = np.uint64(1) << np.uint64(b % 64)
        for i in range(_cell(boxes[b, 0], gx0, sx, n), _cell(boxes[b, 1], gx0, sx, n) + 1):
            colx[w, i] |= bit
        for i in range(_cell(boxes[b, 2], gy0, sy, n), _cell(boxes[b, 3], gy0, sy, n) + 1):
            coly[w, i] |= bit
    rx = np.zeros((nw, n, n), dtype=np.uint64)
    ry = np.zeros((nw, n, n), dtype=np.uint64)
    for w in range(nw):
        for i0 in range(n):
            ax = np.uint64(0)
            ay = np.uint64(0)
            for i1 in range(i0, n):
                ax |= colx[w, i1]
                ay |= coly[w, i1]
                rx[w, i0, i1] = ax
                ry[w, i0, i1] = ay
    return geom, boxes, rx, ry


@njit
def _pair_scratch(m, nb):
    """Scratch for the candidate pairs of a polyline of m points and nb obstacles."""
    n = max(m - 1, 1) * max(nb, 1)
    return np.empty(n, np.int64), np.empty(n, np.int64)


@njit(inline="always")
def path_length(Q, p):
    """Length of the polyline Q[p] of a (P, m, 2) array, summed segment by segment in the order
    of :func:`_polyline_core`, so the same points give the same bits."""
    L = 0.0
    for j in range(Q.shape[1] - 1):
        dx = Q[p, j + 1, 0] - Q[p, j, 0]
        dy = Q[p, j + 1, 1] - Q[p, j, 1]
        L += math.sqrt(dx * dx + dy * dy)
    return L


@njit(inline="always")
def _length(qx, qy, d):
    """Length of the polyline (qx, qy): the segments' lengths first (a loop without a dependency,
    so its square roots run on vector instructions), then their sum in segment order, as in the
    reference. ``d``: scratch of at least m - 1 entries. IEEE square roots round the same in
    vector and scalar form, and the sum's order is the reference's, so the bits are the same."""
    ns = qx.shape[0] - 1
    for j in range(ns):
        dx = qx[j + 1] - qx[j]
        dy = qy[j + 1] - qy[j]
        d[j] = math.sqrt(dx * dx + dy * dy)
    L = 0.0
    for j in range(ns):
        L += d[j]
    return L


@njit(inline="always")
def _circle_depth(px, py, cx, cy, r):
    """The violation of the point (px, py) for the circle (cx, cy, r): 1 - distance / r inside it,
    else 0."""
    fx = px - cx
    fy = py - cy
    v = 1.0 - math.sqrt(fx * fx + fy * fy) / r
    return v if v > 0.0 else 0.0


@njit(inline="always")
def _rect_depth(px, py, x0, x1, y0, y1, hw, hh):
    """The depth of a point inside the rectangle [x0, x1] x [y0, y1] of half-sizes (hw, hh): its
    distance to the nearest side over that side's half-size (the caller tests that it lies
    inside)."""
    return min(min(px - x0, x1 - px) / hw, min(py - y0, y1 - py) / hh)


@njit(inline="always")
def _end_point(gx, gy, circles, rects, acc):
    """Start every obstacle's sum in ``acc`` with the violation of the polyline's last point (gx, gy),
    which has no outgoing segment."""
    nc = circles.shape[0]
    for b in range(nc):
        acc[b] = _circle_depth(gx, gy, circles[b, 0], circles[b, 1], circles[b, 2])
    for b in range(rects.shape[0]):
        x0 = rects[b, 0]
        x1 = rects[b, 1]
        y0 = rects[b, 2]
        y1 = rects[b, 3]
        v = 0.0
        if x0 <= gx <= x1 and y0 <= gy <= y1:
            v = _rect_depth(gx, gy, x0, x1, y0, y1, rects[b, 4], rects[b, 5])
        acc[nc + b] = v


@njit(inline="always")
def _circle_pair(ax, ay, ex, ey, cx, cy, r):
    """What the segment (a, e) adds to a circle's sum: 1 if it meets the circle, else the depth of
    its first point if that lies inside, else 0 (adding 0 to a sum that is never negative leaves its
    bits as skipping would)."""
    if segment_hits_circle(ax, ay, ex, ey, cx, cy, r):
        return 1.0
    return _circle_depth(ax, ay, cx, cy, r)


@njit(inline="always")
def _violation_sum(acc, nb, m):
    """The violation of a polyline of m points: the obstacles' sums ``acc[:nb]``, each divided by
    m, added in obstacle order."""
    V = 0.0
    for b in range(nb):
        V += acc[b] / m
    return V


@njit(inline="always")
def _rect_pair(ax, ay, ex, ey, x0, x1, y0, y1, hw, hh):
    """What the segment (a, e) adds to a rectangle's sum: 1 if it meets the rectangle's boundary
    (segment_hits_rect's test written branch-free: the same products, so the same decisions), else
    the depth of its first point if that lies inside, else 0 (half-sizes are positive: maps
    validate them)."""
    both = (x0 < ax) & (ax < x1) & (y0 < ay) & (ay < y1) & (x0 < ex) & (ex < x1) & (y0 < ey) & (ey < y1)
    dx = ex - ax
    dy = ey - ay
    o1 = (x0 - ax) * dy - (y0 - ay) * dx
    o2 = (x1 - ax) * dy - (y0 - ay) * dx
    o3 = (x1 - ax) * dy - (y1 - ay) * dx
    o4 = (x0 - ax) * dy - (y1 - ay) * dx
    sep = ((o1 > 0) & (o2 > 0) & (o3 > 0) & (o4 > 0)) | ((o1 < 0) & (o2 < 0) & (o3 < 0) & (o4 < 0))
    hit = not (both | sep)
    inside = (x0 <= ax) & (ax <= x1) & (y0 <= ay) & (ay <= y1)
    depth = _rect_depth(ax, ay, x0, x1, y0, y1, hw, hh)
    return 1.0 if hit else (depth if inside else 0.0)


@njit
def _polyline_flat(qx, qy, circles, rects, boxes, flags, acc, sb):
    """:func:`_polyline_core` without the grid: the segments' boxes once, then for each obstacle in
    turn the box test against every segment (a loop without branches, on vector instructions), and
    the exact tests of the segments that pass, in segment order. For maps of up to
    :data:`FLAT_OBSTACLES` obstacles, where testing every box costs less than finding the few
    candidates through the grid. ``flags`` (m,) int64 and ``sb`` (4, m) are scratch.

    The pairs that reach the exact tests are the grid version's (its grid only narrows the box test
    and never drops a pair that passes it), and each obstacle's sum runs over its pairs in segment
    order there too, so the two give the same bits."""
    m = qx.shape[0]
    ns = m - 1
    nc = circles.shape[0]
    nb = boxes.shape[0]
    L = _length(qx, qy, sb[0])
    if nb == 0:
        return L, 0.0
    _end_point(qx[m - 1], qy[m - 1], circles, rects, acc)
    bx0 = sb[0]
    bx1 = sb[1]
    by0 = sb[2]
    by1 = sb[3]
    for j in range(ns):
        ax = qx[j]
        ex = qx[j + 1]
        ay = qy[j]
        ey = qy[j + 1]
        bx0[j] = min(ax, ex)
        bx1[j] = max(ax, ex)
        by0[j] = min(ay, ey)
        by1[j] = max(ay, ey)
    for b in range(nb):
        B0 = boxes[b, 0]
        B1 = boxes[b, 1]
        B2 = boxes[b, 2]
        B3 = boxes[b, 3]
        count = 0
        for j in range(ns):
            f = (bx1[j] >= B0) & (bx0[j] <= B1) & (by1[j] >= B2) & (by0[j] <= B3)
            flags[j] = f
            count += f
        if count == 0:
            continue
        a = acc[b]
        if b < nc:
            cx = circles[b, 0]
            cy = circles[b, 1]
            r = circles[b, 2]
            for j in range(ns):
                if flags[j]:
                    a += _circle_pair(qx[j], qy[j], qx[j + 1], qy[j + 1], cx, cy, r)
        else:
            e = b - nc
            x0 = rects[e, 0]
            x1 = rects[e, 1]
            y0 = rects[e, 2]
            y1 = rects[e, 3]
            hw = rects[e, 4]
            hh = rects[e, 5]
            for j in range(ns):
                if flags[j]:
                    a += _rect_pair(qx[j], qy[j], qx[j + 1], qy[j + 1], x0, x1, y0, y1, hw, hh)
        acc[b] = a
    return L, _violation_sum(acc, nb, m)


@njit
def _polyline_core(qx, qy, circles, rects, geom, boxes, rx, ry, ix, iy, pair_j, pair_b, acc, sb):
    """(length, violation summed over obstacles) of the polyline (qx, qy).

    ``geom, boxes, rx, ry`` from :func:`broad_phase`; scratch arrays: ``ix``,
    ``iy`` (m,) int64 (the points' broad-phase columns and rows),
    ``pair_j``, ``pair_b`` (at least (m - 1) nb) int64 (candidate pairs),
    ``acc`` (nb,) (per-obstacle sums) and ``sb`` (4, m).

    A point inside an obstacle lies in the box of its outgoing segment, so the
    points of segments whose box misses the obstacle's box have zero
    violation and are skipped; the last point, which has no segment, is
    tested on its own and starts each obstacle's sum, which then runs over
    the segments in order, as in the reference. Up to :data:`FLAT_OBSTACLES`
    obstacles every segment's box is tested against every obstacle's
    (:func:`_polyline_flat`), above that the grid finds each segment's
    candidates (:func:`_polyline_grid`); the two give the same bits.
    """
    if boxes.shape[0] <= FLAT_OBSTACLES:
        return _polyline_flat(qx, qy, circles, rects, boxes, ix, acc, sb)
    return _polyline_grid(qx, qy, circles, rects, geom, boxes, rx, ry, ix, iy, pair_j, pair_b, acc, sb)


@njit
def _polyline_grid(qx, qy, circles, rects, geom, boxes, rx, ry, ix, iy, pair_j, pair_b, acc, sb):
    """:func:`_polyline_core` with the grid broad phase: each segment's candidate obstacles from the
    grid's bit sets, then the box test; the pairs listed in the order (segment, obstacle), then the
    exact tests pair by pair. For maps of more than :data:`FLAT_OBSTACLES` obstacles."""
    m = qx.shape[0]
    ns = m - 1
    nc = circles.shape[0]
    nb = boxes.shape[0]
    L = _length(qx, qy, sb[0])
    if nb == 0:
        return L, 0.0
    _end_point(qx[m - 1], qy[m - 1], circles, rects, acc)
    g0x = geom[0]
    g0y = geom[1]
    sx = geom[2]
    sy = geom[3]
    n = int(geom[4])
    for j in range(m):
        ix[j] = _cell(qx[j], g0x, sx, n)
        iy[j] = _cell(qy[j], g0y, sy, n)
    # 1. candidate pairs (segment j, obstacle b) in the order j, then b: the
    #    grid's bit set, then the box test, appended without a branch
    nw = rx.shape[0]
    one = np.uint64(1)
    npair = 0
    for j in range(ns):
        i0 = min(ix[j], ix[j + 1])
        i1 = max(ix[j], ix[j + 1])
        k0 = min(iy[j], iy[j + 1])
        k1 = max(iy[j], iy[j + 1])
        ax = qx[j]
        ay = qy[j]
        ex = qx[j + 1]
        ey = qy[j + 1]
        bx0 = min(ax, ex)
        bx1 = max(ax, ex)
        by0 = min(ay, ey)
        by1 = max(ay, ey)
        for w in range(nw):
            mask = rx[w, i0, i1] & ry[w, k0, k1]
            while mask != 0:
                b = w * 64 + _trailing_zeros(mask)
                mask &= mask - one
                pair_j[npair] = j
                pair_b[npair] = b
                npair += (bx1 >= boxes[b, 0]) & (bx0 <= boxes[b, 1]) & (by1 >= boxes[b, 2]) & (by0 <= boxes[b, 3])
    # 2. the exact tests, pair by pair (each obstacle's pairs in segment order)
    for t in range(npair):
        j = pair_j[t]
        b = pair_b[t]
        ax = qx[j]
        ay = qy[j]
        ex = qx[j + 1]
        ey = qy[j + 1]
        if b < nc:
            cx = circles[b, 0]
            cy = circles[b, 1]
            r = circles[b, 2]
            acc[b] += _circle_pair(ax, ay, ex, ey, cx, cy, r)
        else:
            e = b - nc
            acc[b] += _rect_pair(ax, ay, ex, ey, rects[e, 0], rects[e, 1], rects[e, 2], rects[e, 3],
                                 rects[e, 4], rects[e, 5])
    return L, _violation_sum(acc, nb, m)


@njit
def polyline_eval(Q, circles, rects):
    """(length, violation summed over obstacles) of one polyline Q (m, 2)."""
    m = Q.shape[0]
    qx = np.empty(m)
    qy = np.empty(m)
    for j in range(m):
        qx[j] = Q[j, 0]
        qy[j] = Q[j, 1]
    geom, boxes, rx, ry = broad_phase(circles, rects)
    pair_j, pair_b = _pair_scratch(m, boxes.shape[0])
    return _polyline_core(qx, qy, circles, rects, geom, boxes, rx, ry, np.empty(m, np.int64),
                          np.empty(m, np.int64), pair_j, pair_b, np.empty(boxes.shape[0]), np.empty((4, m)))


@njit
def sample_intervals(t, s):
    """For each sample s_j, its interval i (t_i <= s_j < t_i+1, the last sample
    in the last interval, as ``ppval``) and local coordinate s_j - t_i."""
    n = t.shape[0]
    seg = np.empty(s.shape[0], dtype=np.int64)
    loc = np.empty(s.shape[0])
    i = 0
    for j in range(s.shape[0]):
        while i < n - 2 and s[j] >= t[i + 1]:
            i += 1
        seg[j] = i
        loc[j] = s[j] - t[i]
    return seg, loc


@njit
def spline_samples(P, t, s, seg, loc, Q, coef, work):
    """Not-a-knot spline through P (k, 2) at parameters t, sampled at s, into Q (ns, 2).

    ``seg``, ``loc``: the samples' intervals and local coordinates
    (:func:`sample_intervals`).

    MATLAB ``spline`` formulas: slopes from the not-a-knot tridiagonal system
    (solved by the Thomas algorithm; the parameter grid is uniform, so the
    system is well conditioned), Hermite coefficients as ``pwch``, evaluation
    in local coordinates of each interval as ``ppval``. ``coef`` (k-1, 4) and
    ``work`` (6, k) are scratch arrays.
    """
    k = P.shape[0]
    ns = s.shape[0]
    for dim in range(2):
        if k == 2:
            dd = (P[1, dim] - P[0, dim]) / (t[1] - t[0])
            for j in range(ns):
                Q[j, dim] = dd * (s[j] - t[0]) + P[0, dim]
            continue
        if k == 3:
            dd1 = (P[1, dim] - P[0, dim]) / (t[1] - t[0])
            dd2 = (P[2, dim] - P[1, dim]) / (t[2] - t[1])
            c2 = (dd2 - dd1) / (t[2] - t[0])
            c1 = dd1 - c2 * (t[1] - t[0])
            for j in range(ns):
                x = s[j] - t[0]
                Q[j, dim] = (c2 * x + c1) * x + P[0, dim]
            continue
        n = k
        dx = work[0]
        dv = work[1]
        sub = work[2]
        dia = work[3]
        sup = work[4]
        rhs = work[5]
        for i in range(n - 1):
            dx[i] = t[i + 1] - t[i]
            dv[i] = (P[i + 1, dim] - P[i, dim]) / dx[i]
        x31 = t[2] - t[0]
        xn = t[n - 1] - t[n - 3]
        dia[0] = dx[1]
        sup[0] = x31
        rhs[0] = ((dx[0] + 2.0 * x31) * dx[1] * dv[0] + dx[0] * dx[0] * dv[1]) / x31
        for i in range(1, n - 1):
            sub[i] = dx[i]
            dia[i] = 2.0 * (dx[i] + dx[i - 1])
            sup[i] = dx[i - 1]
            rhs[i] = 3.0 * (dx[i] * dv[i - 1] + dx[i - 1] * dv[i])
        sub[n - 1] = xn
        dia[n - 1] = dx[n - 3]
        rhs[n - 1] = (dx[n - 2] * dx[n - 2] * dv[n - 3] + (2.0 * xn + dx[n - 2]) * dx[n - 3] * dv[n - 2]) / xn
        # Thomas algorithm (forward sweep, back substitution); slopes end in rhs.
        for i in range(1, n):
            w = sub[i] / dia[i - 1]
            dia[i] -= w * sup[i - 1]
            rhs[i] -= w * rhs[i - 1]
        rhs[n - 1] /= dia[n - 1]
        for i in range(n - 2, -1, -1):
            rhs[i] = (rhs[i] - sup[i] * rhs[i + 1]) / dia[i]
        for i in range(n - 1):
            dzzdx = (dv[i] - rhs[i]) / dx[i]
            dzdxdx = (rhs[i + 1] - dv[i]) / dx[i]
            coef[i, 0] = (dzdxdx - dzzdx) / dx[i]
            coef[i, 1] = 2.0 * dzzdx - dzdxdx
            coef[i, 2] = rhs[i]
            coef[i, 3] = P[i, dim]
        for j in range(ns):
            i = seg[j]
            x = loc[j]
            Q[j, dim] = ((coef[i, 0] * x + coef[i, 1]) * x + coef[i, 2]) * x + coef[i, 3]


@njit
def spline_factors(t):
    """Elimination factors of the not-a-knot slope system on the grid t (k >= 4).

    Returns ``(dx, w, dia, sup, r0, rn)``: the interval widths, the Thomas
    multipliers w_i = sub_i / dia_{i-1}, the eliminated diagonal, the upper
    diagonal, and the end rows' constant factors r0 = (x31, (dx0 + 2 x31) dx1,
    dx0 dx0), rn = (xn, dx_{n-2} dx_{n-2}, (2 xn + dx_{n-2}) dx_{n-3}). They
    depend on t only; each is computed with exactly the operations of
    :func:`spline_samples`, so using them changes no bit of the result.
    """
    n = t.shape[0]
    dx = np.empty(n - 1)
    for i in range(n - 1):
        dx[i] = t[i + 1] - t[i]
    x31 = t[2] - t[0]
    xn = t[n - 1] - t[n - 3]
    sub = np.empty(n)
    dia = np.empty(n)
    sup = np.zeros(n)
    w = np.zeros(n)
    dia[0] = dx[1]
    sup[0] = x31
    for i in range(1, n - 1):
        sub[i] = dx[i]
        dia[i] = 2.0 * (dx[i] + dx[i - 1])
        sup[i] = dx[i - 1]
    sub[n - 1] = xn
    dia[n - 1] = dx[n - 3]
    for i in range(1, n):
        w[i] = sub[i] / dia[i - 1]
        dia[i] -= w[i] * sup[i - 1]
    r0 = np.array([x31, (dx[0] + 2.0 * x31) * dx[1], dx[0] * dx[0]])
    rn = np.array([xn, dx[n - 2] * dx[n - 2], (2.0 * xn + dx[n - 3 + 1]) * dx[n - 3]])
    return dx, w, dia, sup, r0, rn


@njit
def _block_scratch(P, k, ns):
    """Block size (paths per spline block) and the scratch arrays of :func:`_spline_block`."""
    B = max(min(P, PATH_BLOCK), 1)
    D = 2 * B
    return (B, np.empty((k, D)), np.empty((k - 1, D)), np.empty((k, D)), np.empty((k - 1, D)),
            np.empty((k - 1, D)), np.empty((ns, D)), np.empty((B, 2, ns)))


@njit
def _spline_setup(t, P, k, ns):
    """The factors of the spline system at the parameters t (:func:`spline_factors`) and the block
    size and scratch (:func:`_block_scratch`): what a block loop over P paths of k points needs."""
    dx, w, dia, sup, r0, rn = spline_factors(t)
    B, F, dv, R, C0, C1, T, Qs = _block_scratch(P, k, ns)
    return dx, w, dia, sup, r0, rn, B, F, dv, R, C0, C1, T, Qs


@njit
def _spline_block(X, p0, pb, start, goal, dx, w, dia, sup, r0, rn, seg, loc, F, dv, R, C0, C1, T, Qs):
    """Spline samples of paths p0 .. p0+pb-1 of X into Qs[q, dim, j] (k >= 4).

    Columns q and pb + q of the (k, 2 pb) work arrays are the x and y curves
    of path p0 + q; the operations on each column are those of
    :func:`spline_samples`. The
    samples are evaluated sample-major into T (ns, 2 pb), a loop over
    columns with the interval's coefficients in contiguous rows (SIMD), and
    then transposed into Qs.
    """
    nd = X.shape[1]
    k = nd + 2
    n = k
    D = 2 * pb
    ns = seg.shape[0]
    for q in range(pb):
        F[0, q] = start[0]
        F[0, pb + q] = start[1]
        F[k - 1, q] = goal[0]
        F[k - 1, pb + q] = goal[1]
    for q in range(pb):
        for i in range(nd):
            F[i + 1, q] = X[p0 + q, i, 0]
            F[i + 1, pb + q] = X[p0 + q, i, 1]
    for i in range(n - 1):
        h = dx[i]
        for c in range(D):
            dv[i, c] = (F[i + 1, c] - F[i, c]) / h
    x31 = r0[0]
    a0 = r0[1]
    b0 = r0[2]
    xn = rn[0]
    an = rn[1]
    bn = rn[2]
    for c in range(D):
        R[0, c] = (a0 * dv[0, c] + b0 * dv[1, c]) / x31
    for i in range(1, n - 1):
        h1 = dx[i]
        h0 = dx[i - 1]
        for c in range(D):
            R[i, c] = 3.0 * (h1 * dv[i - 1, c] + h0 * dv[i, c])
    for c in range(D):
        R[n - 1, c] = (an * dv[n - 3, c] + bn * dv[n - 2, c]) / xn
    for i in range(1, n):
        wi = w[i]
        for c in range(D):
            R[i, c] -= wi * R[i - 1, c]
    dl = dia[n - 1]
    for c in range(D):
        R[n - 1, c] /= dl
    for i in range(n - 2, -1, -1):
        u = sup[i]
        di = dia[i]
        for c in range(D):
            R[i, c] = (R[i, c] - u * R[i + 1, c]) / di
    for i in range(n - 1):
        h = dx[i]
        for c in range(D):
            dzzdx = (dv[i, c] - R[i, c]) / h
            dzdxdx = (R[i + 1, c] - dv[i, c]) / h
            C0[i, c] = (dzdxdx - dzzdx) / h
            C1[i, c] = 2.0 * dzzdx - dzdxdx
    for j in range(ns):
        i = seg[j]
        x = loc[j]
        for c in range(D):
            T[j, c] = ((C0[i, c] * x + C1[i, c]) * x + R[i, c]) * x + F[i, c]
    for q in range(pb):
        for j in range(ns):
            Qs[q, 0, j] = T[j, q]
        for j in range(ns):
            Qs[q, 1, j] = T[j, pb + q]


@njit
def _short_path_scratch(k, start, goal):
    """Point array (k, 2) with the start and goal in place, and the work arrays of
    :func:`spline_samples`, for paths of k < 4 points (scored one by one)."""
    Pf = np.empty((k, 2))
    Pf[0, 0] = start[0]
    Pf[0, 1] = start[1]
    Pf[k - 1, 0] = goal[0]
    Pf[k - 1, 1] = goal[1]
    return Pf, np.empty((k - 1, 4)), np.empty((6, k))


@njit
def _load_waypoints(Pf, X, p):
    """Path p's waypoints X[p] (nd, 2) into the interior rows of Pf."""
    for i in range(X.shape[1]):
        Pf[i + 1, 0] = X[p, i, 0]
        Pf[i + 1, 1] = X[p, i, 1]


@njit
def batch_spline_eval_bp(X, start, goal, t, s, seg, loc, circles, rects, geom, boxes, rx, ry,
                         beta, inv_nobst, cost, length, violation):
    """:func:`batch_spline_eval` with the map's :func:`broad_phase` tables given."""
    P = X.shape[0]
    nd = X.shape[1]
    k = nd + 2
    ns = s.shape[0]
    ix = np.empty(ns, np.int64)
    iy = np.empty(ns, np.int64)
    pair_j, pair_b = _pair_scratch(ns, boxes.shape[0])
    acc = np.empty(boxes.shape[0])
    sb = np.empty((4, ns))
    if k < 4:
        Pf, coef, work = _short_path_scratch(k, start, goal)
        Q = np.empty((ns, 2))
        qx = np.empty(ns)
        qy = np.empty(ns)
        for p in range(P):
            _load_waypoints(Pf, X, p)
            spline_samples(Pf, t, s, seg, loc, Q, coef, work)
            for j in range(ns):
                qx[j] = Q[j, 0]
                qy[j] = Q[j, 1]
            L, V = _polyline_core(qx, qy, circles, rects, geom, boxes, rx, ry, ix, iy, pair_j, pair_b, acc, sb)
            V *= inv_nobst
            length[p] = L
            violation[p] = V
            cost[p] = L * (1.0 + beta * V)
        return
    dx, w, dia, sup, r0, rn, B, F, dv, R, C0, C1, T, Qs = _spline_setup(t, P, k, ns)
    for p0 in range(0, P, B):
        pb = min(B, P - p0)
        _spline_block(X, p0, pb, start, goal, dx, w, dia, sup, r0, rn, seg, loc, F, dv, R, C0, C1, T, Qs)
        for q in range(pb):
            L, V = _polyline_core(Qs[q, 0], Qs[q, 1], circles, rects, geom, boxes, rx, ry, ix, iy,
                                  pair_j, pair_b, acc, sb)
            V *= inv_nobst
            p = p0 + q
            length[p] = L
            violation[p] = V
            cost[p] = L * (1.0 + beta * V)


@njit
def batch_spline_eval(X, start, goal, t, s, seg, loc, circles, rects, beta, inv_nobst, cost, length, violation):
    """Score a population X (P, nd, 2) of interior waypoints in place.

    t = linspace(0, 1, nd + 2) and s = linspace(0, 1, ns) are the spline's
    parameter grids, ``seg``/``loc`` from :func:`sample_intervals`;
    ``inv_nobst`` is 1 for the reference sum over obstacles, 1/B for the
    paper's Eq. (4) mean. Results are bit for bit those of
    :func:`spline_samples` followed by :func:`polyline_eval` per path. Builds
    the broad phase on every call; :class:`rp2b.cost.CostModel` keeps it per
    map and calls :func:`batch_spline_eval_bp`.
    """
    geom, boxes, rx, ry = broad_phase(circles, rects)
    batch_spline_eval_bp(X, start, goal, t, s, seg, loc, circles, rects, geom, boxes, rx, ry,
                         beta, inv_nobst, cost, length, violation)


@njit
def batch_polyline_eval_bp(Q, circles, rects, geom, boxes, rx, ry, beta, inv_nobst, cost, length, violation):
    """:func:`batch_polyline_eval` with the map's :func:`broad_phase` tables given."""
    m = Q.shape[1]
    qx = np.empty(m)
    qy = np.empty(m)
    ix = np.empty(m, np.int64)
    iy = np.empty(m, np.int64)
    pair_j, pair_b = _pair_scratch(m, boxes.shape[0])
    acc = np.empty(boxes.shape[0])
    sb = np.empty((4, m))
    for p in range(Q.shape[0]):
        for j in range(m):
            qx[j] = Q[p, j, 0]
            qy[j] = Q[p, j, 1]
        L, V = _polyline_core(qx, qy, circles, rects, geom, boxes, rx, ry, ix, iy, pair_j, pair_b, acc, sb)
        V *= inv_nobst
        length[p] = L
        violation[p] = V
        cost[p] = L * (1.0 + beta * V)


@njit
def batch_polyline_eval(Q, circles, rects, beta, inv_nobst, cost, length, violation):
    """Score P polylines of equal length, Q (P, m, 2), in place."""
    geom, boxes, rx, ry = broad_phase(circles, rects)
    batch_polyline_eval_bp(Q, circles, rects, geom, boxes, rx, ry, beta, inv_nobst, cost, length, violation)


@njit
def batch_spline_samples(X, start, goal, t, s, seg, loc, out):
    """The ns spline samples of every path of X (P, nd, 2) into out (P, ns, 2).

    The same blocked solve as :func:`batch_spline_eval` (bit for bit
    :func:`spline_samples` per path), for cost models that score the samples
    themselves (the occupancy-grid cost).
    """
    P = X.shape[0]
    nd = X.shape[1]
    k = nd + 2
    ns = s.shape[0]
    if k < 4:
        Pf, coef, work = _short_path_scratch(k, start, goal)
        for p in range(P):
            _load_waypoints(Pf, X, p)
            spline_samples(Pf, t, s, seg, loc, out[p], coef, work)
        return
    dx, w, dia, sup, r0, rn, B, F, dv, R, C0, C1, T, Qs = _spline_setup(t, P, k, ns)
    for p0 in range(0, P, B):
        pb = min(B, P - p0)
        _spline_block(X, p0, pb, start, goal, dx, w, dia, sup, r0, rn, seg, loc, F, dv, R, C0, C1, T, Qs)
        for q in range(pb):
            for j in range(ns):
                out[p0 + q, j, 0] = Qs[q, 0, j]
                out[p0 + q, j, 1] = Qs[q, 1, j]


@njit
def record_batch(cost, best_at, fes, best):
    """The problem's best-so-far record of a batch's costs (:meth:`rp2b.problem.Problem._record`):
    ``best_at[fes + k]`` = the running minimum of ``best`` and cost[0..k] with ``np.minimum``'s
    semantics (a NaN propagates); returns the index of the batch's best cost (``np.argmin``'s: the
    first NaN if any, else the first minimum) when it is below ``best``, else -1. One candidate is
    recorded as the problem's one-candidate case does (``best if best <= v else v``)."""
    P = cost.shape[0]
    if P == 1:
        v = cost[0]
        best_at[fes] = best if best <= v else v
        return 0 if v < best else -1
    run = best
    i = 0
    m = cost[0]
    for k in range(P):
        v = cost[k]
        if not np.isnan(run):
            if np.isnan(v) or v < run:
                run = v
        best_at[fes + k] = run
        if k > 0 and not np.isnan(m) and (np.isnan(v) or v < m):
            i, m = k, v
    return i if cost[i] < best else -1


@njit
def score_and_record(X, start, goal, t, s, seg, loc, circles, rects, geom, boxes, rx, ry, beta, inv_nobst,
                     cost, best_at, fes, best):
    """:func:`batch_spline_eval_bp` of the population X (P, nd, 2) into ``cost``, then
    :func:`record_batch` of those P evaluations: what the map problem's evaluate does in Python,
    in one compiled call."""
    P = X.shape[0]
    length = np.empty(P)
    violation = np.empty(P)
    batch_spline_eval_bp(X, start, goal, t, s, seg, loc, circles, rects, geom, boxes, rx, ry, beta, inv_nobst,
                         cost, length, violation)
    return record_batch(cost, best_at, fes, best)
