"""One MODE generation in two compiled calls, around its one scoring call.

:meth:`planners.mode.MODE._generation` makes a generation from the kernels of
:mod:`planners.mode_kernels` with NumPy's ``tan`` and ``log`` between them (the
Cauchy draws of F, the exponential crossover's lengths), since NumPy's SIMD loops
for them may round differently from the C library's. Where they do not, the
whole generation can run compiled: :func:`generation_trials` (sort, parameter
draws, the redraws of F <= 0, the operator and index draws, mutation and
crossover) before the scoring, :func:`generation_select` (selection, archive,
memories, operator probabilities, population reduction) after it. The same
operations in the same order as the kernels they chain, so the same bits and the
same draws; per generation, about a dozen fewer calls between Python and compiled
code, each of which costs microseconds.

:func:`libm_transcendentals` says whether that holds on this machine: NumPy
dispatches float64 ``tan`` and ``log`` to its own SIMD code only on CPUs with
AVX-512 (``AVX512_SKX``, ``AVX512F``); elsewhere both are the C library's, which
compiled code calls too. Checked besides on a fixed sample of each function's
arguments, bit for bit.
"""
from __future__ import annotations

import math

import numpy as np

from rp2b.compiled import njit
from rp2b.rng_handle import choice_without_replacement, generator_of, rng_handle

from .mode_kernels import (cauchy_arg, cauchy_fill, cauchy_first, draw_generation_counted, make_trials,
                           probs_from_rates, select_and_update, sort_and_draw_parameters, take)

__all__ = ["generation_trials", "generation_select", "libm_transcendentals"]

#: NumPy's CPU features under which its float64 tan / log have SIMD loops of their own
_NUMPY_SIMD_FEATURES = ("AVX512F", "AVX512_SKX")


@njit
def _tan(a):  # pragma: no cover - compiled
    out = np.empty(a.size)
    for i in range(a.size):
        out[i] = math.tan(a[i])
    return out


@njit
def _log(a):  # pragma: no cover - compiled
    """The natural log of each entry, -inf at 0 (as NumPy's, whose warning the core silences)."""
    out = np.empty(a.size)
    for i in range(a.size):
        v = a[i]
        out[i] = -np.inf if v == 0.0 else math.log(v)
    return out


_checked: list[bool] = []


def libm_transcendentals() -> bool:
    """True when NumPy's float64 ``tan`` and ``log`` give the compiled code's bits (see the module's
    docstring); computed once per process."""
    if _checked:
        return _checked[0]
    ok = True
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as feats
    except ImportError:             # pragma: no cover - another NumPy layout: the sample decides
        feats = {}
    if any(feats.get(k, False) for k in _NUMPY_SIMD_FEATURES):
        ok = False
    if ok:
        r = np.random.default_rng(20251218).random(4096)
        r[:4] = (0.0, 0.5, 1e-300, 1.0 - 2.0 ** -53)
        arg = np.pi * (r - 0.5)
        with np.errstate(divide="ignore"):
            want_log = np.log(r)
        ok = (np.array_equal(_tan(arg).view(np.int64), np.tan(arg).view(np.int64))
              and np.array_equal(_log(r).view(np.int64), want_log.view(np.int64)))
    _checked.append(bool(ok))
    return _checked[0]


@njit
def generation_trials(handle, X, f, ids, MF, MCR, cr_sigma, f_gamma, probs, n_phi12, n_phi3, A, lb, ub,
                      brate, nb, bs):  # pragma: no cover - compiled
    """The generation up to its scoring, as :meth:`MODE._generation` makes it: the population
    sorted by cost and the parameter draws (:func:`sort_and_draw_parameters`), F = mu_F + gamma
    tan(...) with the rows F <= 0 redrawn in rounds (``rng.random`` per round, in row order), the
    clip of F, the sort of CR and the operator and index draws (:func:`draw_generation_counted`),
    the trials (:func:`make_trials`). Returns the sorted X, f, ids, the trials U, F, CR, the
    operators and their counts."""
    X2, f2, ids2, CR, muF, arg = sort_and_draw_parameters(handle, X, f, ids, MF, MCR, cr_sigma)
    F, bad = cauchy_first(muF, f_gamma, _tan(arg))
    if bad.size:
        rng = generator_of(handle)
        while bad.size:
            bad = cauchy_fill(F, muF, f_gamma, _tan(cauchy_arg(rng.random(bad.size))), bad)
    F1, op, phi12, phi3, r1, r2, r3, brand, mrand, jrand, start, u, counts = draw_generation_counted(
        handle, F, CR, probs, n_phi12, n_phi3, A.shape[0], nb)
    U = make_trials(X2, A, F1, CR, op, phi12, phi3, r1, r2, r3, lb, ub, brand, brate, mrand, jrand, start,
                    _log(u), _log(CR), bs)
    return X2, f2, ids2, U, F1, CR, op, counts


@njit
def generation_select(handle, X, f, ids, U, fU, F, CR, op, MF, MCR, k, A, cap, next_id, op_succ, update_probs,
                      probs, prob_min, prob_max, n_new, cap_new):  # pragma: no cover - compiled
    """The generation after its scoring: :func:`select_and_update` (in place on X, f, ids, MF,
    MCR, op_succ), the operator probabilities from the rates (in place on ``probs``, with
    ``update_probs``), then the reduction to ``n_new`` individuals (the best, by a stable sort of
    f) with the archive cut to ``cap_new`` rows (``rng.choice(len(A), cap_new, replace=False)``,
    sorted). Returns X, f, ids, the archive and the next id."""
    rates, _, A2, next_id = select_and_update(X, f, ids, U, fU, F, CR, op, MF, MCR, k, A, cap, next_id,
                                              op_succ, probs.size, update_probs)
    if update_probs:
        probs_from_rates(rates, probs, prob_min, prob_max)
    if n_new < X.shape[0]:
        X, f, ids = take(X, f, ids, np.argsort(f, kind="mergesort")[:n_new])
        if A2.shape[0] > cap_new:
            sel = np.sort(choice_without_replacement(generator_of(handle), A2.shape[0], cap_new))
            A3 = np.empty((cap_new, A2.shape[1]))
            for t in range(cap_new):
                A3[t] = A2[sel[t]]
            A2 = A3
    return X, f, ids, A2, next_id


_warm = [False]


def warm_up() -> None:
    """Load (or compile) both kernels once, on tiny inputs of the run-time types, so that neither
    is first loaded inside a run (as :func:`planners.mode_kernels.warm_up` does for the others)."""
    if _warm[0]:
        return
    gen = np.random.default_rng(0)          # kept alive while its handle is used
    h = rng_handle(gen)
    X = np.zeros((4, 2))
    v = np.ones(4)
    i = np.arange(4, dtype=np.int64)
    probs = np.full(3, 1.0 / 3.0)
    X2, f2, ids2, U, F, CR, op, _ = generation_trials(h, X, v.copy(), i.copy(), v.copy(), v * 0.5, 0.1, 0.1, probs,
                                                      1, 2, np.zeros((0, 2)), np.zeros(2), np.ones(2), 0.4, 1, 2)
    generation_select(h, X2, f2, ids2, U, v * 0.5, F, CR, op, v.copy(), v * 0.5, 0, np.zeros((0, 2)), 10, 4,
                      np.zeros(3, np.int64), True, probs.copy(), 0.1, 0.9, 3, 7)
    _warm[0] = True
