"""A MODE generation in two compiled calls (planners/mode_fused.py) gives the split path's bits.

The split path (mode.py: the kernels of mode_kernels with NumPy's tan and log between them) is
the reference. The fused path runs only where NumPy's float64 tan and log are the C library's;
there whole runs must agree bit for bit, draw for draw. Its second half, which has no
transcendental function, is checked against the core's Python steps on every machine.
"""
from __future__ import annotations

import numpy as np
import pytest

from planners import mode_fused
from planners.mode import MODE
from rp2b.rng_handle import rng_handle
from rp2b.runner import run

MATCHES = mode_fused.libm_transcendentals()


def _runs(planner, maps, fused, seed=5, scale=0.3):
    saved = list(mode_fused._checked)
    mode_fused._checked[:] = [fused]
    try:
        return [run(planner, m, seed, budget_scale=scale) for m in maps]
    finally:
        mode_fused._checked[:] = saved


def _same(a, b):
    return (a.cost == b.cost and a.fes_used == b.fes_used and a.iterations == b.iterations
            and np.array_equal(np.asarray(a.trace_best), np.asarray(b.trace_best), equal_nan=True)
            and a.info["op_probs"] == b.info["op_probs"] and a.info["op_successes"] == b.info["op_successes"]
            and a.info["final_population"] == b.info["final_population"])


def test_the_check_is_stable_and_agrees_with_numpy_on_fresh_values():
    assert mode_fused.libm_transcendentals() is MATCHES
    if not MATCHES:
        pytest.skip("NumPy's tan / log round differently from the C library's here: the split path runs")
    r = np.random.default_rng(3).random(50_000)
    arg = np.pi * (r - 0.5)
    assert np.array_equal(mode_fused._tan(arg), np.tan(arg))
    with np.errstate(divide="ignore"):
        assert np.array_equal(mode_fused._log(np.r_[0.0, r]), np.log(np.r_[0.0, r]))


@pytest.mark.skipif(not MATCHES, reason="the fused path does not run where NumPy's tan / log are its own")
@pytest.mark.parametrize("planner", ["MODE", "QSMODE", "DQSMODE"])
def test_fused_runs_are_the_split_runs_bit_for_bit(planner):
    maps = ["M2", "M7", "M16", "M33", "M50"]
    split, fused = _runs(planner, maps, False), _runs(planner, maps, True)
    for a, b in zip(split, fused):
        assert a.status == b.status == "ok"
        assert _same(a, b), (planner, a.map, a.cost, b.cost)


def test_the_fused_path_is_taken_only_where_it_may_be():
    """MODE, QSMODE, DQSMODE take it where the functions agree; IMODEII, which draws its operator
    probabilities between the generation's steps, never does."""
    from baselines.metaheuristics.imodeii import IMODEII
    from rp2b.maps import get_map
    from rp2b.problem import Problem
    for cls, expect in ((MODE, MATCHES), (IMODEII, False)):
        p = cls()
        p._setup(Problem.for_map(get_map("M3"), budget_scale=0.1), np.random.default_rng(0))
        assert p._fused is expect


@pytest.mark.parametrize("seed", range(6))
def test_generation_select_matches_the_core_steps(seed):
    """The second half against select_and_update, MODE._update_probs and MODE._reduce_population's
    arithmetic, on random generations (with ties, an archive to cut, rates of zero)."""
    from planners import mode_kernels as _k
    g = np.random.default_rng(seed)
    for trial in range(40):
        N, D = int(g.integers(6, 90)), int(g.integers(2, 30))
        X = g.random((N, D))
        f = np.round(g.random(N) * 5, 1)            # ties
        U = g.random((N, D))
        fU = f - (g.random(N) - 0.6)
        ids = np.arange(N, dtype=np.int64)
        F, CR = g.random(N), g.random(N)
        op = g.integers(0, 3, N)
        if trial % 5 == 0:
            op[:] = 1                                # two operators without trials: rates of zero
        H = int(g.integers(1, 50))
        MF, MCR = g.random(H), g.random(H)
        A = g.random((int(g.integers(0, 3 * N)), D))
        cap = int(round(2.6 * N))
        n_new = int(g.integers(4, N + 2))
        cap_new = int(round(2.6 * n_new))
        seed_draws = int(g.integers(1 << 30))
        args = dict(k=int(g.integers(H)), next_id=N)
        # the core's steps
        Xa, fa, ida, MFa, MCRa, succ_a = X.copy(), f.copy(), ids.copy(), MF.copy(), MCR.copy(), np.zeros(3, np.int64)
        rates, _, Aa, nid_a = _k.select_and_update(Xa, fa, ida, U, fU, F, CR, op, MFa, MCRa, args["k"], A, cap,
                                                    args["next_id"], succ_a, 3, True)
        core = MODE()
        core.state = type("S", (), {})()
        core.state.probs = np.full(3, 1 / 3)
        MODE._update_probs(core, rates)
        rng_a = np.random.default_rng(seed_draws)
        if n_new < N:
            Xa, fa, ida = _k.take(Xa, fa, ida, np.argsort(fa, kind="stable")[:n_new])
            if len(Aa) > cap_new:
                Aa = Aa[np.sort(rng_a.choice(len(Aa), size=cap_new, replace=False))]
        # the fused half
        Xb, fb, idb, MFb, MCRb, succ_b = X.copy(), f.copy(), ids.copy(), MF.copy(), MCR.copy(), np.zeros(3, np.int64)
        probs = np.full(3, 1 / 3)
        rng_b = np.random.default_rng(seed_draws)
        Xb, fb, idb, Ab, nid_b = mode_fused.generation_select(
            rng_handle(rng_b), Xb, fb, idb, U, fU, F, CR, op, MFb, MCRb, args["k"], A, cap, args["next_id"], succ_b,
            True, probs, 0.1, 0.9, n_new, cap_new)
        for want, got in ((Xa, Xb), (fa, fb), (ida, idb), (MFa, MFb), (MCRa, MCRb), (succ_a, succ_b), (Aa, Ab),
                          (core.state.probs, probs)):
            assert np.array_equal(want, got)
        assert nid_a == nid_b
        assert rng_a.bit_generator.state == rng_b.bit_generator.state


@pytest.mark.skipif(not MATCHES, reason="the fused path does not run where NumPy's tan / log are its own")
@pytest.mark.parametrize("dim", [2, 7, 30])
def test_fused_runs_on_a_plain_function_are_the_split_runs(dim):
    """A block is one coordinate there (bs = 1): the rotated ellipsoid, bounds [-5, 10]^dim."""
    from rp2b.problem import BudgetExhausted, Problem
    R = np.linalg.qr(np.random.default_rng(dim).standard_normal((dim, dim)))[0]

    def f(X):
        Y = X @ R
        return (Y ** 2 * np.logspace(0, 3, dim)).sum(axis=1)

    out = []
    for fused in (False, True):
        saved = list(mode_fused._checked)
        mode_fused._checked[:] = [fused]
        try:
            p = Problem.from_function(f, np.full(dim, -5.0), np.full(dim, 10.0), 3000 * dim)
            m = MODE()
            try:
                m.solve(p, np.random.default_rng(11))
            except BudgetExhausted:
                pass
            out.append((p.best_cost, p.fes, m.iterations, p.best_so_far(), m._fused))
        finally:
            mode_fused._checked[:] = saved
    (c0, n0, i0, b0, f0), (c1, n1, i1, b1, f1) = out
    assert (f0, f1) == (False, True)
    assert c0 == c1 and n0 == n1 and i0 == i1 and np.array_equal(b0, b1)
