"""The population-parallel kernel (rp2b.kernels_lanes) gives the current kernel's results bit for bit."""
import numpy as np
import pytest
from conftest import many_obstacles_map

from rp2b.cost import CostModel
from rp2b.kernels_lanes import evaluate_lanes
from rp2b.maps import Rectangle, builtin_maps, get_map


def _both(cm: CostModel, X):
    """(current kernel's, lanes kernel's) (cost, length, violation) of the population X."""
    return cm.evaluate(X), evaluate_lanes(cm, X)


def _assert_bits(a, b):
    for x, y in zip(a, b):
        assert x.shape == y.shape
        np.testing.assert_array_equal(x.view(np.int64), y.view(np.int64))


def test_reference_vectors(cost_vectors):
    maps = builtin_maps()
    groups = {}
    for v in cost_vectors:
        if not v.get("degenerate"):
            groups.setdefault((v["map"], len(v["waypoints"])), []).append(v)
    checked = 0
    for (mid, nd), vs in groups.items():
        cm = CostModel(maps[mid])
        X = np.array([v["waypoints"] for v in vs], dtype=float).reshape(len(vs), nd, 2)
        cur, lanes = _both(cm, X)
        _assert_bits(cur, lanes)
        for k, v in enumerate(vs):
            assert abs(lanes[0][k] - v["cost"]) <= 1e-9 * max(abs(v["cost"]), 1.0)
        checked += len(vs)
    assert checked == 1346


@pytest.mark.parametrize("mode", ["sum", "mean"])
def test_random_populations_of_every_map(mode):
    """Uniform waypoints over the bounds widened by 10 % (paths leave the map and cross every
    obstacle), populations of 1 to 70 paths (one to three spline blocks, partial last blocks)."""
    rng = np.random.default_rng(7)
    for mid, m in builtin_maps().items():
        cm = CostModel(m, violation_mode=mode)
        b = m.bounds
        lo = np.array([b.xmin, b.ymin])
        span = np.array([b.xmax, b.ymax]) - lo
        for P in (1, 9, 33, 70):
            X = lo - 0.1 * span + 1.2 * span * rng.random((P, m.nd, 2))
            cur, lanes = _both(cm, X)
            _assert_bits(cur, lanes)


def test_converged_populations_and_degenerate_paths():
    """Nearly equal paths (a converged population), repeated waypoints (zero-length segments: the
    circle test's a == 0), waypoints on obstacle edges and corners, NaN and infinite waypoints."""
    rng = np.random.default_rng(3)
    for mid in ("M14", "M22", "M37", "M45", "M50"):
        m = get_map(mid)
        cm = CostModel(m, beta=1000.0)
        base = m.straight_line(m.nd)
        X = base[None] + 1e-3 * rng.standard_normal((20, m.nd, 2))
        X[3] = m.start
        X[4] = m.goal
        obs = m.obstacles[0]
        if isinstance(obs, Rectangle):
            X[5, :, 0], X[5, :, 1] = obs.x0, obs.y1
        else:
            X[5, :, 0], X[5, :, 1] = obs.center[0] + obs.radius, obs.center[1]
        X[6, 0] = np.nan
        X[7, -1] = np.inf
        cur, lanes = _both(cm, X)
        _assert_bits(cur, lanes)
        assert np.isnan(lanes[0][6])


def test_short_paths_and_sample_counts():
    """No or one waypoint (the current kernel's one-by-one path) and any sample count."""
    rng = np.random.default_rng(5)
    m = get_map("M30")
    for ns in (2, 3, 57, 250):
        cm = CostModel(m, spline_points=ns)
        for nd in (0, 1, 2, 3, 9):
            X = rng.uniform(-10, 10, (11, nd, 2))
            cur, lanes = _both(cm, X)
            _assert_bits(cur, lanes)


def test_many_obstacles_and_no_obstacles():
    rng = np.random.default_rng(11)
    for obstacles in (True, False):
        m = many_obstacles_map(rng, obstacles)
        cm = CostModel(m)
        X = rng.uniform(-10, 10, (40, 12, 2))
        cur, lanes = _both(cm, X)
        _assert_bits(cur, lanes)
        assert (lanes[2] > 0).all() == bool(obstacles)


def test_the_cost_benchmark_prints_the_lanes_kernel_against_the_current_one(capsys):
    """``bench --suite cost``: the lanes kernel's rate over the current kernel's per map and over all
    the maps named, after checking that both give the same bits."""
    from rp2b.cli import main as cli_main
    assert cli_main(["bench", "--suite", "cost", "--maps", "M3", "M50", "--duration", "0.3",
                     "--rounds", "1"]) == 0
    out = capsys.readouterr().out
    assert "lanes/numba" in out
    rows = {ln.split()[0]: ln.split() for ln in out.splitlines() if ln.split()[:1] in (["M3"], ["M50"], ["all"])}
    assert set(rows) == {"M3", "M50", "all"}
    for r in rows.values():
        assert "same" in r
        assert float(r[r.index("same") - 1]) > 0
