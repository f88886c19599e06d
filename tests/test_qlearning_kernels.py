"""The compiled Mode-2 transitions of QSMODE/DQSMODE equal the plain numpy formulation.

``GridWorld.packed_transitions`` builds a generation's Mode-2 transitions
(paper Sect. 5.3.2, Eq. 23 for the action, Eqs. 16-18 for the reward) in
numba kernels. Here the same transitions are written as plain numpy array
expressions, and the two are compared bit for bit on random populations of
several maps, including points outside the map (clipped to the grid).
"""
from __future__ import annotations

import numpy as np
import pytest

from planners.gridworld import GridWorld, valid_transitions
from rp2b.maps import get_map
from rp2b.problem import Problem


def _world(map_id: str) -> tuple[GridWorld, Problem]:
    m = get_map(map_id)
    problem = Problem.for_map(m, max_fes=10)
    w = GridWorld(m, 0.15, 8, 1000.0, -200.0, -1000.0)
    w.bind(problem)
    return w, problem


def _numpy_transitions(w: GridWorld, problem: Problem, X: np.ndarray):
    """Mode-2 transitions as numpy expressions: s, a, r, s2, done, valid of shape (P, K[, 2])."""
    P = X.shape[0]
    cells = w.cells(X.reshape(-1, 2)).reshape(P, -1, 2)
    C = np.concatenate([np.broadcast_to(w.start, (P, 1, 2)), cells,
                        np.broadcast_to(w.goal, (P, 1, 2))], axis=1)
    s = C[:, :-1].reshape(-1, 2)
    s2 = C[:, 1:].reshape(-1, 2)
    K = C.shape[1] - 1
    valid = np.any(s != s2, axis=1)
    a = w.nearest_action(w.centers(s2) - w.centers(s))
    at_goal = np.all(s2 == w.goal, axis=1)
    occupied = w.occ[s2[:, 1], s2[:, 0]] & ~at_goal
    kind = np.where(at_goal, 2, np.where(occupied, 1, 0))
    s2 = np.where(occupied[:, None], s, s2)
    r = np.zeros(len(s))
    move = valid & (kind == 0)
    A, B = w.centers(s[move]), w.centers(s2[move])
    seg = problem.segment_costs(A, B)
    r[move] = np.maximum(-(np.linalg.norm(B - w.goal_xy, axis=1) + seg), w.reward_floor)
    r[valid & (kind == 1)] = max(w.refused_reward, w.reward_floor)
    r[valid & (kind == 2)] = w.goal_reward
    return (s.reshape(P, K, 2), a.reshape(P, K), r.reshape(P, K), s2.reshape(P, K, 2),
            (kind == 2).reshape(P, K), valid.reshape(P, K))


@pytest.mark.parametrize("map_id", ["M1", "M14", "M37", "M50"])
def test_packed_transitions_equal_numpy_formulation(map_id):
    w, problem = _world(map_id)
    rng = np.random.default_rng(3)
    lb, ub = problem.lb, problem.ub
    X = lb + rng.random((60, problem.dim)) * (ub - lb)
    X[:5] *= 1.3                                       # some points off the map: clipped cells
    X[5] = problem.map.straight_line().reshape(-1)     # a path along the straight line
    X[6] = np.repeat(np.asarray(problem.map.goal, float)[None], problem.nd, 0).reshape(-1)  # at the goal
    want = _numpy_transitions(w, problem, X)
    q_before = problem.reward_queries
    got = w.path_transitions(X)
    n_moves = int((want[5] & ~want[4] & np.any(want[0] != want[3], axis=2)).sum())
    assert problem.reward_queries - q_before == n_moves   # one query per move, refused moves excluded
    for x, y in zip(want, got):
        assert x.shape == y.shape
        assert np.array_equal(x, y)
    # the compacted transitions are the valid rows, in population then pair order
    s, a, r, s2, done = valid_transitions(w.packed_transitions(X))
    v = want[5]
    assert np.array_equal(s, want[0][v]) and np.array_equal(a, want[1][v])
    assert np.array_equal(r, want[2][v]) and np.array_equal(s2, want[3][v])
    assert np.array_equal(done, want[4][v])


def test_mode2_cache_gives_the_uncached_transitions():
    from rp2b.registry import get_planner

    problem = Problem.for_map(get_map("M14"), max_fes=3000)
    cached = get_planner("QSMODE")(reward_cache=True)
    fresh = get_planner("QSMODE")(reward_cache=False)
    for algo in (cached, fresh):
        algo._setup(problem, np.random.default_rng(0))
    for gen in range(4):
        tr1 = cached._mode2_transitions()
        fresh.state = cached.state                  # same population, no cache
        tr2 = fresh._mode2_transitions()
        for x, y in zip(tr1, tr2):
            assert np.array_equal(x, y)
        with np.errstate(divide="ignore"):          # as solve() runs generations
            cached._generation()                    # replace some individuals (new ids)
