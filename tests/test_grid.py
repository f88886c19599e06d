"""Occupancy grids: rasterisation, Bresenham, the grid cost (paper Eqs. 5-8) and ROS map_server I/O."""
import numpy as np
import pytest

from rp2b.cost import CostModel
from rp2b.grid import OccupancyGrid, bresenham, rasterize, round_half_away
from rp2b.grid_cost import GridCostModel, grid_polyline_cost
from rp2b.rosmap import RosMapError, read_pgm, read_ros_map, write_pgm, write_ros_map
from rp2b.maps import Bounds, Circle, Map, Rectangle, builtin_maps, get_map


def _interior_points(o, rng, n=200):
    """Random points strictly inside obstacle o."""
    if isinstance(o, Circle):
        a = rng.uniform(0, 2 * np.pi, n)
        r = o.radius * np.sqrt(rng.uniform(0, 0.999, n))
        return np.c_[o.center[0] + r * np.cos(a), o.center[1] + r * np.sin(a)]
    u = rng.uniform(0.001, 0.999, (n, 2))
    return np.c_[o.x0 + u[:, 0] * o.width, o.y0 + u[:, 1] * o.height]


def _distance(p, o):
    if isinstance(o, Circle):
        return max(np.hypot(p[0] - o.center[0], p[1] - o.center[1]) - o.radius, 0.0)
    dx = max(o.x0 - p[0], 0.0, p[0] - o.x1)
    dy = max(o.y0 - p[1], 0.0, p[1] - o.y1)
    return float(np.hypot(dx, dy))


def test_open_field_is_empty():
    g = rasterize(get_map("M1"))
    assert g.shape == (134, 134) and g.data.dtype == np.uint8
    assert not g.data.any()


@pytest.mark.parametrize("mid", ["M3", "M16", "M30", "M38", "M50"])
def test_obstacles_are_occupied_and_far_cells_free(mid):
    m = get_map(mid)
    g = rasterize(m)
    rng = np.random.default_rng(0)
    occ = g.occupied()
    for o in m.obstacles:
        cells = g.cell_of(_interior_points(o, rng))
        assert g.inside(cells).all()
        assert occ[cells[:, 1], cells[:, 0]].all(), o
    # an occupied cell's square meets an obstacle: its centre is within the half diagonal
    iy, ix = np.nonzero(occ)
    centres = g.center_of(np.c_[ix, iy])
    for c in centres[rng.choice(len(centres), min(300, len(centres)), replace=False)]:
        assert min(_distance(c, o) for o in m.obstacles) <= g.resolution * np.sqrt(0.5) + 1e-12
    free_iy, free_ix = np.nonzero(~occ)
    for c in g.center_of(np.c_[free_ix, free_iy])[rng.choice(free_ix.size, 300, replace=False)]:
        # its square misses every obstacle, so the disc of radius res/2 around its centre does
        assert min(_distance(c, o) for o in m.obstacles) >= g.resolution / 2 - 1e-12


def test_thin_maze_walls_leave_no_gap():
    """0.1 thick walls, thinner than a 0.15 cell: every cell along a wall is occupied."""
    for mid in ("M38", "M44", "M50"):
        m = get_map(mid)
        g = rasterize(m)
        thin = [o for o in m.obstacles if isinstance(o, Rectangle) and min(o.width, o.height) <= 0.1 + 1e-12]
        assert thin
        for o in thin:
            t = np.linspace(0.001, 0.999, 400)
            if o.width <= o.height:
                pts = np.c_[np.full_like(t, o.center[0]), o.y0 + t * o.height]
            else:
                pts = np.c_[o.x0 + t * o.width, np.full_like(t, o.center[1])]
            c = g.cell_of(pts)
            assert (g.data[c[:, 1], c[:, 0]] == 100).all()


def test_circle_cells_hand_computed():
    m = Map("T", "single_obstacle", (-1.0, -1.0), (1.0, 1.0), (Circle((0.0, 0.0), 0.3),), Bounds(-1, 1, -1, 1))
    g = rasterize(m, resolution=0.5)
    assert g.shape == (5, 5) and g.origin == (-1, -1)
    expected = np.zeros((5, 5), dtype=np.uint8)
    # the centre cell and its four neighbours (their squares come within 0.25 < 0.3 of the
    # centre); the diagonal cells' nearest corner is 0.354 away
    for ix, iy in ((2, 2), (1, 2), (3, 2), (2, 1), (2, 3)):
        expected[iy, ix] = 100
    np.testing.assert_array_equal(g.data, expected)


def test_round_half_away_and_cell_of():
    np.testing.assert_array_equal(round_half_away([0.5, -0.5, 1.5, 2.5, -2.5, 0.49999999999999994, 2.4]),
                                  [1, -1, 2, 3, -3, 0, 2])
    g = OccupancyGrid((0.0, 0.0), 1.0, np.zeros((4, 4), np.uint8))
    np.testing.assert_array_equal(g.cell_of([[0.5, 2.5], [1.49, -0.5]]), [[1, 3], [1, -1]])


def test_bresenham_hand_computed():
    assert bresenham((0, 0), (5, 2)).tolist() == [[0, 0], [1, 0], [2, 1], [3, 1], [4, 2], [5, 2]]
    assert bresenham((0, 0), (-2, -5)).tolist() == [[0, 0], [0, -1], [-1, -2], [-1, -3], [-2, -4], [-2, -5]]
    assert bresenham((3, 4), (3, 4)).tolist() == [[3, 4]]
    assert bresenham((2, 7), (6, 7)).tolist() == [[2, 7], [3, 7], [4, 7], [5, 7], [6, 7]]
    rng = np.random.default_rng(1)
    for _ in range(200):
        a, b = rng.integers(-30, 30, 2), rng.integers(-30, 30, 2)
        c = bresenham(a, b)
        assert len(c) == np.abs(b - a).max() + 1
        assert (c[0] == a).all() and (c[-1] == b).all()
        assert (np.abs(np.diff(c, axis=0)).max(axis=1) == 1).all()   # 8-connected steps


def _toy_grid():
    d = np.zeros((5, 5), np.uint8)
    d[0, 2] = 100
    d[0, 3] = 50
    return OccupancyGrid((0.0, 0.0), 1.0, d)


def test_grid_cost_eqs_5_to_8_hand_computed():
    g = _toy_grid()
    # two points: p_i = 0 + 0; the line visits (0..4, 0) with M/100 = 0, 0, 1, .5, 0 -> mean .3
    c, L, p = grid_polyline_cost(g, [[0, 0], [4, 0]])
    assert L == 4 and p == pytest.approx(0.3) and c == pytest.approx(4 * (1 + 100 * 0.3))
    # three points: p_i = 0 + 1 + 0; lines (0..2): 1/3, (2..4): (1 + .5)/3
    c, L, p = grid_polyline_cost(g, [[0.2, -0.3], [2.1, 0.4], [3.6, 0.1]], beta=10)
    assert p == pytest.approx(1 + 1 / 3 + 0.5)
    assert L == pytest.approx(np.hypot(1.9, 0.7) + np.hypot(1.5, 0.3))
    assert c == pytest.approx(L * (1 + 10 * p))
    # a point off the grid has the outside value (default 100, penalty 1) on the point and its line
    c, L, p = grid_polyline_cost(g, [[0, 4], [-1, 4]])
    assert p == pytest.approx(1 + 0.5)
    c, L, p = grid_polyline_cost(g, [[0, 4], [-1, 4]], outside_value=0)
    assert p == 0 and c == L == 1


def test_free_path_costs_its_length():
    m = get_map("M1")
    gm = GridCostModel.for_map(m)
    X = np.random.default_rng(2).uniform(-5, 5, (20, 3, 2))
    c, L, p = gm.evaluate(X)
    on_grid = np.array([gm.grid.inside(gm.grid.cell_of(gm.path(x))).all() for x in X])
    assert on_grid.sum() >= 10
    assert (p[on_grid] == 0).all()
    np.testing.assert_array_equal(c[on_grid], L[on_grid])
    # a spline that overshoots the map's edge leaves the grid: outside cells are penalised
    assert (p[~on_grid] > 0).all()
    # the length is the polyline cost's length of the same spline points
    np.testing.assert_allclose(L, CostModel(m).evaluate(X)[1], rtol=1e-12)
    s = gm.score_polyline([m.start, m.goal])
    assert s.cost == s.length == pytest.approx(np.hypot(*np.subtract(m.goal, m.start)))


def test_colliding_path_is_penalised_and_population_is_consistent():
    m = get_map("M2")
    gm = GridCostModel.for_map(m)
    cm = CostModel(m)
    s = gm.score(m.straight_line())
    assert s.violation > 0 and s.cost > s.length * (1 + 100 * 1)
    # whole population = path by path, and the spline is the cost model's
    X = np.random.default_rng(4).uniform(-10, 10, (12, m.nd, 2))
    c, L, p = gm.evaluate(X)
    for i in range(len(X)):
        Q = gm.path(X[i])
        np.testing.assert_array_equal(Q, cm.path(X[i]))
        ref = grid_polyline_cost(gm.grid, Q)
        assert (c[i], L[i], p[i]) == pytest.approx(ref, rel=1e-12)
    # a path with more points inside occupied cells is penalised more
    g = gm.grid
    occupied_pts = g.center_of(np.argwhere(g.occupied())[:, ::-1][:5])
    assert gm.score_polyline(np.vstack([m.start, occupied_pts, m.goal])).violation >= 5


@pytest.mark.parametrize("mid", ["M16", "M50"])
def test_ros_round_trip(tmp_path, mid):
    g = rasterize(get_map(mid))
    img = write_ros_map(g, tmp_path / "map.yaml")
    assert img.name == "map.pgm" and img.read_bytes()[:2] == b"P5"
    h = read_ros_map(tmp_path / "map.yaml")
    assert h.shape == g.shape and h.resolution == g.resolution
    np.testing.assert_allclose(h.origin, g.origin, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(h.data, g.data)
    # raw mode keeps intermediate values
    d = np.random.default_rng(5).integers(0, 101, g.shape).astype(np.uint8)
    write_ros_map(OccupancyGrid(g.origin, g.resolution, d), tmp_path / "raw.yaml", mode="raw")
    np.testing.assert_array_equal(read_ros_map(tmp_path / "raw.yaml").data, d)


def test_ros_ascii_negate_orientation(tmp_path):
    """P2 image, negate, thresholds and row 0 = top (largest y)."""
    (tmp_path / "m.pgm").write_text("P2\n# a comment\n3 2\n255\n0 255 128\n255 10 200\n")
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.5\norigin: [1.0, -2.0, 0.0]\n"
                                     "negate: 1\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    g = read_ros_map(tmp_path / "m.yaml", unknown_value=60)
    # negate: occ = p/255 -> top row 0, 1, .50 ; bottom row 1, .04, .78
    np.testing.assert_array_equal(g.data, [[100, 0, 100], [0, 100, 60]])
    assert g.origin == (1.25, -1.75) and g.resolution == 0.5
    (tmp_path / "s.yaml").write_text("image: m.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n"
                                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: scale\n")
    # no negate: occ = 1 - p/255; 128 -> .498 -> 1 + 98 * (.498 - .196) / (.65 - .196) = 66.2 -> 66
    assert read_ros_map(tmp_path / "s.yaml").data[1, 2] == 66


@pytest.mark.parametrize("text, field", [
    ("image: m.pgm\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n", "resolution"),
    ("image: m.pgm\nresolution: -1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n",
     "resolution"),
    ("image: m.pgm\nresolution: 1\norigin: [0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n", "origin"),
    ("image: m.pgm\nresolution: 1\norigin: [0, 0, 0.5]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n",
     "origin"),
    ("image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 2\noccupied_thresh: 0.65\nfree_thresh: 0.2\n", "negate"),
    ("image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.1\nfree_thresh: 0.2\n",
     "free_thresh"),
    ("image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 1.5\nfree_thresh: 0.2\n",
     "occupied_thresh"),
    ("image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n"
     "mode: fancy\n", "mode"),
    ("image: nothere.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n",
     "image"),
])
def test_ros_bad_yaml_names_file_and_field(tmp_path, text, field):
    write_pgm(tmp_path / "m.pgm", np.zeros((2, 2), np.uint8))
    (tmp_path / "bad.yaml").write_text(text)
    with pytest.raises(RosMapError) as e:
        read_ros_map(tmp_path / "bad.yaml")
    assert "bad.yaml" in str(e.value) and repr(field) in str(e.value)


@pytest.mark.parametrize("content, what", [
    (b"P6\n2 2\n255\n" + bytes(12), "not a PGM"),
    (b"P5\n2 2\n255\n" + bytes(3), "truncated"),
    (b"P5\n2 x\n255\n" + bytes(4), "integers"),
    (b"P2\n2 2\n255\n1 2 3\n", "truncated"),
    (b"P5\n2", "truncated PGM header"),
])
def test_ros_bad_image_names_file(tmp_path, content, what):
    (tmp_path / "m.pgm").write_bytes(content)
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.2\n")
    with pytest.raises(RosMapError) as e:
        read_ros_map(tmp_path / "m.yaml")
    assert "m.pgm" in str(e.value) and what in str(e.value)


def test_pgm_is_written_as_map_saver_writes_it_and_read_back(tmp_path):
    img = np.array([[0, 205, 254], [254, 0, 7]], np.uint8)
    write_pgm(tmp_path / "a.pgm", img)
    assert (tmp_path / "a.pgm").read_bytes() == b"P5\n3 2\n255\n" + img.tobytes()
    np.testing.assert_array_equal(read_pgm(tmp_path / "a.pgm"), img)


def test_pgm_maxval_other_than_255_is_scaled_to_0_255(tmp_path):
    (tmp_path / "m15.pgm").write_bytes(b"P5\n3 1\n15\n" + bytes([0, 15, 7]))
    np.testing.assert_array_equal(read_pgm(tmp_path / "m15.pgm"), [[0, 255, 119]])  # 7 * 255 / 15 = 119
    (tmp_path / "a15.pgm").write_text("P2\n3 1\n15\n0 15 7\n")
    np.testing.assert_array_equal(read_pgm(tmp_path / "a15.pgm"), [[0, 255, 119]])
    (tmp_path / "w16.pgm").write_bytes(b"P5\n3 1\n65535\n" + np.array([0, 65535, 32896], ">u2").tobytes())
    np.testing.assert_array_equal(read_pgm(tmp_path / "w16.pgm"), [[0, 255, 128]])  # 32896 = 128.5 * 256


@pytest.mark.parametrize("content, what", [
    (b"P2\n2 1\n10\n1 20\n", "exceeds the header's maxval"),
    (b"P2\n2 1\n255\n1 a\n", "P2 pixel values must be integers"),
    (b"GIF89a", "not a PGM image"),
])
def test_pgm_bad_pixel_data_names_file(tmp_path, content, what):
    (tmp_path / "m.pgm").write_bytes(content)
    with pytest.raises(RosMapError) as e:
        read_pgm(tmp_path / "m.pgm")
    assert "m.pgm" in str(e.value) and what in str(e.value)
