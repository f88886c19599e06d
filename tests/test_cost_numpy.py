"""The plain NumPy cost (rp2b.cost_numpy) against the reference vectors and the other implementations."""
import numpy as np
import pytest

from rp2b.cost import CostModel, polyline_cost_reference
from rp2b.cost_numpy import NumpyCostModel, polylines_cost, population_cost
from rp2b.maps import builtin_maps, get_map

TOL = 1e-9


def _rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.where(b == 0, np.abs(a), np.abs(a - b) / np.where(b == 0, 1.0, np.abs(b)))


def test_reference_vectors(cost_vectors):
    maps = builtin_maps()
    groups = {}
    for i, v in enumerate(cost_vectors):
        if not v.get("degenerate"):
            groups.setdefault((v["map"], len(v["waypoints"])), []).append(i)
    checked = 0
    for (mid, nd), ids in groups.items():
        X = np.array([cost_vectors[i]["waypoints"] for i in ids], float).reshape(len(ids), nd, 2)
        got = dict(zip(("cost", "length", "violation"), NumpyCostModel(maps[mid]).evaluate(X)))
        for name, arr in got.items():
            ref = [cost_vectors[i][name] for i in ids]
            worst = _rel(arr, ref).max()
            assert worst <= TOL, (mid, name, worst)
        checked += len(ids)
    assert checked >= 1300
    # the vectors include colliding paths, so the violation term is exercised
    assert sum(v["violation"] > 0 for v in cost_vectors) > 100


@pytest.mark.parametrize("mid", ["M1", "M3", "M9", "M25", "M44"])
@pytest.mark.parametrize("mode", ["sum", "mean"])
def test_matches_numba_any_settings(mid, mode):
    m = get_map(mid)
    rng = np.random.default_rng(7)
    for nd, ns, beta in ((m.nd, 100, 100.0), (0, 17, 3.0), (1, 40, 10.0), (2, 64, 100.0), (6, 250, 0.5)):
        X = rng.uniform(-10, 10, (25, nd, 2))
        a = NumpyCostModel(m, spline_points=ns, beta=beta, violation_mode=mode).evaluate(X)
        b = CostModel(m, spline_points=ns, beta=beta, violation_mode=mode).evaluate(X)
        for x, y in zip(a, b):
            assert _rel(x, y).max() <= TOL
    # flat (P, 2 nd) input is accepted as (P, nd, 2)
    X = rng.uniform(-10, 10, (4, m.nd, 2))
    np.testing.assert_array_equal(population_cost(m, X.reshape(4, -1))[0], population_cost(m, X)[0])


def test_polylines_match_reference():
    rng = np.random.default_rng(3)
    for mid in ("M2", "M12", "M30", "M47"):
        m = get_map(mid)
        Q = rng.uniform(-10, 10, (6, 9, 2))
        c, L, V = polylines_cost(Q, m.obstacles)
        for p in range(len(Q)):
            ref = polyline_cost_reference(Q[p], m.obstacles)
            assert _rel(c[p], ref.cost) <= TOL and _rel(L[p], ref.length) <= TOL
            assert _rel(V[p], ref.violation) <= TOL
        assert (V > 0).any()


def test_bad_input():
    m = get_map("M2")
    with pytest.raises(ValueError):
        population_cost(m, np.zeros((3, 3)))
    with pytest.raises(ValueError):
        NumpyCostModel(m, violation_mode="max")


@pytest.mark.parametrize("P", [0, 1, 33, 70])
def test_population_sizes_and_blocks(P):
    """Populations of any size (the compiled evaluator solves the splines in blocks of paths):
    each path's result does not depend on the others, bit for bit, and equals the NumPy cost."""
    m = get_map("M41")
    X = np.random.default_rng(P).uniform(-10, 10, (P, m.nd, 2))
    cm = CostModel(m)
    c, L, V = cm.evaluate(X)
    assert c.shape == (P,)
    for i in range(P):
        s = cm.score(X[i])
        assert (s.cost, s.length, s.violation) == (c[i], L[i], V[i])
        np.testing.assert_array_equal(cm.evaluate_polylines(cm.path(X[i])[None])[0], c[i])
    a = NumpyCostModel(m).evaluate(X)
    for x, y in zip(a, (c, L, V)):
        assert x.shape == (P,) and (P == 0 or _rel(x, y).max() <= TOL)


def test_many_obstacles_map():
    """More than 64 obstacles (several words of the compiled broad phase's bit sets)."""
    from conftest import many_obstacles_map
    rng = np.random.default_rng(11)
    m = many_obstacles_map(rng)
    X = rng.uniform(-10, 10, (40, 12, 2))
    a = NumpyCostModel(m).evaluate(X)
    cm = CostModel(m)
    b = cm.evaluate(X)
    for x, y in zip(a, b):
        assert _rel(x, y).max() <= TOL
    assert (b[2] > 0).all()
    for i in range(0, 40, 13):
        ref = polyline_cost_reference(cm.path(X[i]), m.obstacles)
        assert _rel(b[0][i], ref.cost) <= TOL and _rel(b[2][i], ref.violation) <= TOL
