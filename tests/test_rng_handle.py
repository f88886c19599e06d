"""rp2b.rng_handle: a Generator handed to compiled code as its bit generator's addresses draws
the same numbers, and leaves the Generator in the same state, as the Generator object itself."""
from __future__ import annotations

import numba
import numpy as np
import pytest

from rp2b.rng_handle import HANDLE_FIELDS, choice_without_replacement, generator_of, rng_handle


@numba.njit(cache=True)
def _draws(rng, n, high):
    a = rng.random(n)
    b = rng.integers(0, high, size=n)
    c = np.empty(n)
    for i in range(n):
        c[i] = rng.normal(0.5, 0.1)
    d = rng.standard_normal(n)
    e = rng.uniform(-2.0, 3.0, n)
    return a, b, c, d, e


@numba.njit(cache=True)
def _draws_by_handle(handle, n, high):
    return _draws(generator_of(handle), n, high)


def _same(x, y) -> bool:
    if isinstance(x, dict):
        return x.keys() == y.keys() and all(_same(x[k], y[k]) for k in x)
    return bool(np.array_equal(x, y))


@pytest.mark.parametrize("bitgen", [np.random.PCG64, np.random.Philox, np.random.SFC64, np.random.MT19937])
def test_the_handle_draws_what_the_generator_draws(bitgen):
    for seed in range(20):
        n, high = 1 + seed * 7, 2 + seed * 13
        a, b = np.random.Generator(bitgen(seed)), np.random.Generator(bitgen(seed))
        h = rng_handle(b)
        for _ in range(3):      # the handle stays valid across calls: the state moves on
            want, got = _draws(a, n, high), _draws_by_handle(h, n, high)
            for x, y in zip(want, got):
                assert x.dtype == y.dtype and np.array_equal(x, y)
        assert _same(a.bit_generator.state, b.bit_generator.state)
        assert np.array_equal(a.random(9), b.random(9))   # and Python's draws go on from the same state


def test_the_handle_holds_the_bit_generators_addresses():
    rng = np.random.default_rng(3)
    h = rng_handle(rng)
    assert h.dtype == np.uint64 and h.shape == (len(HANDLE_FIELDS),)
    c = rng.bit_generator.ctypes
    assert int(h[0]) == c.state_address and int(h[1]) == c.state.value
    assert np.array_equal(rng_handle(rng), h)      # the same Generator, the same handle
    assert not np.array_equal(rng_handle(np.random.default_rng(3)), h)


def test_only_a_generator_has_a_handle():
    with pytest.raises(TypeError, match="numpy.random.Generator, got RandomState"):
        rng_handle(np.random.RandomState(0))
    with pytest.raises(TypeError, match="got PCG64"):
        rng_handle(np.random.PCG64(0))


def test_the_mode_core_keeps_its_generator_with_its_handle():
    from planners.mode import MODE
    m = MODE()
    a, b = np.random.default_rng(1), np.random.default_rng(2)
    ha = m._rng_handle(a)
    assert m._rng_handle(a) is ha
    assert m._handle[0] is a
    hb = m._rng_handle(b)             # a new Generator: a new handle, held with it
    assert m._handle[0] is b and np.array_equal(hb, rng_handle(b))


@numba.njit(cache=True)
def _choice_by_handle(handle, pop, size):
    return choice_without_replacement(generator_of(handle), pop, size)


def test_choice_without_replacement_is_numpys():
    """Both of NumPy's paths (Floyd's algorithm; the partial shuffle for more than 10,000 and a
    large share), sizes from 0 to the whole population: the same indices, the same state after."""
    cases = [(1, 0), (1, 1), (2, 2), (1000, 32), (1000, 1000), (17, 5), (10000, 10000), (10001, 201),
             (10001, 200), (25000, 600), (25000, 25000), (4_000_000_000, 3)]
    meta = np.random.default_rng(0)
    cases += [(int(p), int(meta.integers(0, min(p, 70) + 1))) for p in meta.integers(1, 3000, 150)]
    for seed, (pop, size) in enumerate(cases):
        a, b = np.random.default_rng(seed), np.random.default_rng(seed)
        want = a.choice(pop, size=size, replace=False)
        got = _choice_by_handle(rng_handle(b), pop, size)
        assert got.dtype == np.int64 and np.array_equal(want, got), (pop, size)
        assert _same(a.bit_generator.state, b.bit_generator.state), (pop, size)
