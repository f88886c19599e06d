"""The two obstacle passes of the polyline cost give the same bits: the flat box test of every
segment against every obstacle (rp2b.kernels._polyline_flat, maps of up to FLAT_OBSTACLES obstacles)
and the grid broad phase (rp2b.kernels._polyline_grid, larger maps). Each test runs both on the same
polylines, whichever of them the map would use."""
import numpy as np
import pytest
from conftest import many_obstacles_map

from rp2b import kernels
from rp2b.cost import CostModel, polyline_cost_reference
from rp2b.maps import Circle, Rectangle, builtin_maps, get_map


def _passes(cm: CostModel, Q):
    """[(length, violation) by the flat pass, by the grid pass] of every polyline of Q (P, m, 2)."""
    geom, boxes, rx, ry = cm._bp
    m = Q.shape[1]
    nb = boxes.shape[0]
    ix, iy = np.empty(m, np.int64), np.empty(m, np.int64)
    pair_j, pair_b = kernels._pair_scratch(m, nb)
    acc, sb = np.empty(nb), np.empty((4, m))
    flat, grid = [], []
    for q in Q:
        qx, qy = np.ascontiguousarray(q[:, 0]), np.ascontiguousarray(q[:, 1])
        flat.append(kernels._polyline_flat(qx, qy, cm.circles, cm.rects, boxes, ix, acc, sb))
        grid.append(kernels._polyline_grid(qx, qy, cm.circles, cm.rects, geom, boxes, rx, ry, ix, iy,
                                           pair_j, pair_b, acc, sb))
    return np.array(flat), np.array(grid)


def _assert_same(cm: CostModel, Q):
    flat, grid = _passes(cm, Q)
    np.testing.assert_array_equal(flat.view(np.int64), grid.view(np.int64))
    return flat


def test_the_threshold_picks_the_flat_pass_on_the_benchmark_maps_and_the_grid_on_larger_ones():
    counts = {mid: len(m.obstacles) for mid, m in builtin_maps().items()}
    assert max(counts.values()) <= kernels.FLAT_OBSTACLES < 150     # the 150-obstacle map: the grid


def test_reference_vectors_through_both_passes(cost_vectors):
    """Every reference path's spline points through both passes: the same bits, and the reference
    length and violation."""
    maps = builtin_maps()
    checked = 0
    for v in cost_vectors:
        if v.get("degenerate"):
            continue
        cm = CostModel(maps[v["map"]])
        Q = cm.path(np.asarray(v["waypoints"], float))[None]
        (L, V), = _assert_same(cm, Q)
        assert abs(L - v["length"]) <= 1e-9 * max(v["length"], 1.0)
        assert abs(V - v["violation"]) <= 1e-9 * max(v["violation"], 1.0)
        checked += 1
    assert checked == 1346


@pytest.mark.parametrize("spread", [1.2, 0.05])
def test_random_and_converged_polylines_of_every_map(spread):
    """Uniform waypoints over the bounds widened by 10 % (paths cross every obstacle) and paths
    close to the straight line (a converged population grazing the obstacles near it)."""
    rng = np.random.default_rng(17)
    for mid, m in builtin_maps().items():
        cm = CostModel(m)
        b = m.bounds
        lo = np.array([b.xmin, b.ymin])
        span = np.array([b.xmax, b.ymax]) - lo
        if spread > 1:
            X = lo - 0.1 * span + spread * span * rng.random((12, m.nd, 2))
        else:
            X = m.straight_line(m.nd)[None] + spread * span * rng.standard_normal((12, m.nd, 2))
        _assert_same(cm, cm.samples(X))


def test_degenerate_points_and_any_point_count():
    """Repeated points (zero-length segments), points on edges and corners and on circles, NaN and
    infinite points, and polylines of 1 to 250 points, on a map of circles, one of rectangles, and a
    map of 150 obstacles (several words of the grid's bit sets)."""
    rng = np.random.default_rng(23)
    maps = [get_map("M16"), get_map("M37"), get_map("M50"), many_obstacles_map(rng)]
    for m in maps:
        cm = CostModel(m)
        for npts in (1, 2, 3, 7, 100, 250):
            Q = rng.uniform(-11, 11, (6, npts, 2))
            if npts >= 3:
                Q[1, 1] = Q[1, 0]                       # a zero-length segment
                Q[2, npts // 2] = np.nan
                Q[3, -1] = np.inf
                Q[4, 0] = -np.inf
                o = m.obstacles[0]
                if isinstance(o, Rectangle):
                    Q[5, 0] = (o.x0, o.y1)
                    Q[5, 1] = (o.x1, o.y1)
                    cy = 0.5 * (o.y0 + o.y1)
                    Q[4, 1] = (o.x0 - 1.0, cy)          # a segment ending on the left edge: its box
                    Q[4, 2] = (o.x0, cy)                # meets the rectangle's in one line
                else:
                    Q[5, 0] = (o.center[0] + o.radius, o.center[1])
                    Q[5, 1] = (o.center[0], o.center[1] - o.radius)
            _assert_same(cm, Q)


def test_the_flat_pass_matches_the_scalar_reference_on_hand_made_polylines():
    """Against rp2b.cost's readable reference: a polyline through a circle and a rectangle, one
    touching a corner, one wholly inside, one far from both."""
    from rp2b.maps import Bounds, Map
    m = Map("T2", "multiple_obstacles", (-9.0, -9.0), (9.0, 9.0),
            (Circle((0.0, 0.0), 2.0), Rectangle((5.0, 5.0), 2.0, 4.0)), Bounds(-10, 10, -10, 10))
    cm = CostModel(m)
    polylines = [[(-9, -9), (0, 0.5), (5, 5), (9, 9)], [(4, 7), (6, 7)], [(4.5, 4.5), (5.5, 5.5)],
                 [(-9, 9), (-8, 9)], [(0.1, 0.1), (0.2, 0.2), (0.2, 0.2)]]
    for pts in polylines:
        Q = np.asarray(pts, float)[None]
        (L, V), = _assert_same(cm, Q)
        ref = polyline_cost_reference(Q[0], m.obstacles)
        assert L == pytest.approx(ref.length, rel=1e-12)
        assert V == pytest.approx(ref.violation, rel=1e-12, abs=1e-15)
