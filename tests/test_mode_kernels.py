"""The compiled draw kernels of the MODE core give the numbers of the plain numpy calls.

planners.mode draws a generation's random numbers inside numba kernels that
take the run's Generator. The claim that seeded runs stay bit-identical to
the plain numpy formulation rests on these kernels producing the same
numbers, in the same order, and leaving the Generator in the same state as
the sequence of numpy calls they replace; this file checks exactly that over
many random population sizes, memories, probabilities and archive sizes.
"""
from __future__ import annotations

import numpy as np
import pytest

from planners import mode_kernels as _k
from rp2b.rng_handle import rng_handle


def _distinct_numpy(rng, N, high, a1=None, a2=None):
    r = rng.integers(high, size=N)
    n_avoid = 1 + (a1 is not None) + (a2 is not None)
    a1 = r if a1 is None else a1
    a2 = r if a2 is None else a2
    bad = _k.clashes(r, a1, a2, n_avoid)
    while bad.size:
        r[bad] = rng.integers(high, size=bad.size)
        bad = _k.clashes(r, a1, a2, n_avoid)
    return r


def _numpy_sequence(rng, N, MF, MCR, sigma, probs, n12, n3, n_arch, nb):
    """The generation's draws written as plain numpy Generator calls."""
    r = rng.integers(MF.size, size=N)
    mcr = MCR[r]
    CR = _k.clip_cr(rng.normal(mcr, sigma), mcr)
    first = (CR, MF[r], np.pi * (rng.random(N) - 0.5))
    op = rng.choice(len(probs), size=N, p=probs)
    phi12 = rng.integers(n12, size=N)
    phi3 = rng.integers(n3, size=N)
    r1 = _distinct_numpy(rng, N, N)
    r3 = _distinct_numpy(rng, N, N, r1)
    r2 = _distinct_numpy(rng, N, N + n_arch, r1, r3)
    rest = (op, phi12, phi3, r1, r2, r3, rng.random(N), rng.random((N, nb)),
            rng.integers(nb, size=N), rng.integers(nb, size=N), rng.random(N))
    return first, rest


@pytest.mark.parametrize("block", range(4))
def test_draw_kernels_match_numpy_calls(block):
    meta = np.random.default_rng(1000 + block)
    for trial in range(150):
        N = int(meta.integers(4, 260))
        H = int(meta.integers(1, 420))
        nb = int(meta.integers(1, 25))
        MF = meta.random(H)
        MCR = meta.random(H)
        MCR[meta.random(H) < 0.1] = -1.0          # terminal memory slots
        probs = meta.random(3) + 0.01
        probs /= probs.sum()
        if trial % 4 == 0:
            probs = np.array([0.8, 0.1, 0.1])      # IMODEII's lead-operator probabilities
        n12 = max(int(round(0.25 * N)), 1)
        n3 = max(int(round(0.5 * N)), 2)
        n_arch = int(meta.integers(0, 3 * N))
        seed = int(meta.integers(1 << 62))
        a, b = np.random.default_rng(seed), np.random.default_rng(seed)
        first, rest = _numpy_sequence(a, N, MF, MCR, 0.1, probs, n12, n3, n_arch, nb)
        hb = rng_handle(b)
        got_first = _k.draw_parameters(hb, N, MF, MCR, 0.1)
        got_rest = _k.draw_generation(hb, N, probs, n12, n3, n_arch, nb)
        for want, got in zip(first + rest, got_first + got_rest):
            assert want.shape == got.shape
            assert np.array_equal(want, got), (trial, N, H, nb)
        # the Generator is left in the same state
        assert a.bit_generator.state == b.bit_generator.state


def test_distinct_indices_avoid_their_row_and_partners():
    rng = np.random.default_rng(5)
    N = 7
    r1 = _k.draw_distinct(rng, N, N, np.zeros(N, np.int64), np.zeros(N, np.int64), 1)
    r3 = _k.draw_distinct(rng, N, N, r1, r1, 2)
    r2 = _k.draw_distinct(rng, N, N + 3, r1, r3, 3)
    rows = np.arange(N)
    assert np.all(r1 != rows) and np.all(r3 != rows) and np.all(r3 != r1)
    assert np.all(r2 != rows) and np.all(r2 != r1) and np.all(r2 != r3)
    assert r2.max() < N + 3 and r1.min() >= 0


def test_column_mean_is_numpy_mean_bit_for_bit():
    rng = np.random.default_rng(11)
    for _ in range(200):
        N, D = int(rng.integers(1, 300)), int(rng.integers(1, 60))
        X = rng.uniform(-1e3, 1e3, size=(N, D)) * rng.random((N, 1)) ** 3
        assert np.array_equal(_k.column_mean(X), X.mean(axis=0))
    for N in (17, 37, 200, 513):      # one column: numpy sums it pairwise
        X = rng.uniform(-1e3, 1e3, size=(N, 1))
        assert np.array_equal(_k.column_mean(X), X.mean(axis=0))


def test_local_search_helpers_match_numpy():
    rng = np.random.default_rng(2)
    for _ in range(100):
        n = int(rng.integers(1, 50))
        lb, ub = -rng.random(n) * 5, rng.random(n) * 5
        x = rng.normal(0, 4, n)
        x[rng.random(n) < 0.1] = -0.0
        assert np.array_equal(_k.clip_box(x, lb, ub), np.clip(x, lb, ub))
        xc = np.clip(x, lb, ub)
        at = rng.random(n) < 0.2
        xc[at] = ub[at]                                  # some at the upper bound: h flips sign
        step = 1.4901161193847656e-08
        h = step * np.maximum(1.0, np.abs(xc))
        h = np.where(xc + h > ub, -h, h)
        rows = xc[None, :] + np.diag(h)
        got_h, got_rows = _k.fd_rows(xc, ub, step)
        assert np.array_equal(got_h, h) and np.array_equal(got_rows, rows)


@pytest.mark.parametrize("block", range(2))
def test_the_fused_generation_kernels_match_the_numpy_steps(block):
    """sort_and_draw_parameters, cauchy_first and draw_generation_counted against the steps they
    replace: the stable sort and take, draw_parameters, cauchy_fill on every row, np.minimum(F, 1),
    CR.sort(), draw_generation and np.bincount; with tied costs (a stable sort keeps their order)."""
    meta = np.random.default_rng(2000 + block)
    for trial in range(120):
        N = int(meta.integers(4, 200))
        H = int(meta.integers(1, 300))
        D = int(meta.integers(1, 30))
        nb = int(meta.integers(1, 25))
        X = meta.random((N, D))
        f = np.round(meta.random(N) * (3 if trial % 3 == 0 else 1e6)) / 7.0   # ties when trial % 3 == 0
        ids = meta.permutation(N).astype(np.int64) + 100
        MF, MCR = meta.random(H), meta.random(H)
        MCR[meta.random(H) < 0.1] = -1.0
        probs = meta.random(3) + 0.01
        probs /= probs.sum()
        n12, n3 = max(int(round(0.25 * N)), 1), max(int(round(0.5 * N)), 2)
        n_arch = int(meta.integers(0, 3 * N))
        seed = int(meta.integers(1 << 62))
        a, b = np.random.default_rng(seed), np.random.default_rng(seed)
        ha, hb = rng_handle(a), rng_handle(b)
        order = np.argsort(f, kind="stable")
        want_pop = _k.take(X, f, ids, order)
        CR, muF, arg = _k.draw_parameters(ha, N, MF, MCR, 0.1)
        tan_v = np.tan(arg) * (5.0 if trial % 2 else 1.0)     # some F <= 0 and some F > 1
        F = np.empty(N)
        bad = _k.cauchy_fill(F, muF, 0.1, tan_v, np.arange(N))
        CR.sort()
        want_rest = _k.draw_generation(ha, N, probs, n12, n3, n_arch, nb)
        want_counts = np.bincount(want_rest[0], minlength=3)
        X2, f2, ids2, CR2, muF2, arg2 = _k.sort_and_draw_parameters(hb, X, f, ids, MF, MCR, 0.1)
        for w, g in zip(want_pop, (X2, f2, ids2)):
            assert np.array_equal(w, g) and w.dtype == g.dtype
        assert np.array_equal(muF, muF2) and np.array_equal(arg, arg2)
        F2, bad2 = _k.cauchy_first(muF2, 0.1, tan_v)
        assert np.array_equal(F, F2) and np.array_equal(bad, bad2)
        got = _k.draw_generation_counted(hb, F2, CR2, probs, n12, n3, n_arch, nb)
        assert np.array_equal(got[0], np.minimum(F, 1.0))
        assert np.array_equal(CR2, CR)                          # sorted in place
        for w, g in zip(want_rest, got[1:12]):
            assert np.array_equal(w, g)
        assert np.array_equal(got[12], want_counts) and got[12].dtype == want_counts.dtype
        assert a.bit_generator.state == b.bit_generator.state


def _probs_numpy(rates, lo, hi):
    """The operator probabilities as NumPy computes them: clip(rates / sum, lo, hi) / its sum, or
    equal probabilities when a rate is 0 or the sum is not positive."""
    r = np.asarray(rates, float)
    tot = r.sum()
    if (r == 0.0).any() or tot <= 0:
        return np.full(r.size, 1.0 / r.size)
    p = np.clip(r / tot, lo, hi)
    return p / p.sum()


def test_probs_from_rates_is_numpy_clip_and_normalise_bit_for_bit():
    """The MODE core's operator probabilities (split and fused generation alike) against NumPy's
    clip and sums (three numbers: NumPy adds them left to right), with rates of zero, equal rates,
    a rate far above the others (the clip at prob_max) and tiny ones (the clip at prob_min)."""
    g = np.random.default_rng(11)
    cases = [np.array([0.0, 0.3, 0.2]), np.array([0.2, 0.2, 0.2]), np.array([0.9, 1e-9, 1e-9]),
             np.array([-0.0, 0.5, 0.5]), np.array([1e-300, 1e-300, 2e-300])]
    cases += [g.random(3) * 10.0 ** g.integers(-8, 3) for _ in range(2000)]
    for rates in cases:
        for lo, hi in ((0.1, 0.9), (0.05, 0.6), (0.0, 1.0)):
            probs = np.full(3, -1.0)
            _k.probs_from_rates(rates, probs, lo, hi)
            want = _probs_numpy(rates, lo, hi)
            assert np.array_equal(probs.view(np.int64), want.view(np.int64)), (rates, lo, hi)
