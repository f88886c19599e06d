"""Compiled kernels of the MODE core (:mod:`planners.mode`) and IMODEII.

They do the random draws and the arithmetic of one generation. The draws
go through numba's support for ``numpy.random.Generator``: a kernel that
takes the run's Generator and calls ``integers``, ``random`` and ``normal``
on it uses numpy's own algorithms on the same bit generator, so it yields
the same numbers as the same calls made from Python, in the same order, and
leaves the Generator in the same state (``tests/test_mode_kernels.py``
checks this against the plain numpy calls). ``choice`` with probabilities is
written out as numpy does it (the cumulative sum normalised by its last
entry, searched with side="right" for uniform draws). Every arithmetic
kernel performs the same floating-point operations in the same order as the
numpy expressions they replace (no fastmath, so no reassociation and no
fused multiply-add), and the sums use :func:`pairwise_sum`, the summation
order of numpy's ``add.reduce`` over a contiguous 1-d array (blocks of up
to 128 with eight partial sums, recursive halving above). Transcendental
functions (log, tan) are left to numpy, whose SIMD implementations may
round differently from libm; this is why a generation makes two draw calls
(before and after the tangent of the Cauchy draws of F). Together this
keeps the results of a seeded run bit-identical to the plain numpy
formulation.
"""
from __future__ import annotations

import numpy as np

from rp2b.compiled import njit
from rp2b.rng_handle import generator_of, rng_handle

__all__ = ["pairwise_sum", "clashes", "clip_cr", "bad_f", "make_trials", "select_and_update",
           "diversity", "centroid_diversity", "column_mean", "cauchy_arg", "cauchy_fill", "take",
           "draw_parameters", "draw_distinct", "draw_generation", "clip_box", "fd_rows", "warm_up",
           "sort_and_draw_parameters", "cauchy_first", "draw_generation_counted", "probs_from_rates"]

_PW_BLOCK = 128


@njit
def _pw_block(a, lo, n):
    """numpy's pairwise_sum for n <= 128: sequential below 8, else eight partial sums."""
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r0 = a[lo]
    r1 = a[lo + 1]
    r2 = a[lo + 2]
    r3 = a[lo + 3]
    r4 = a[lo + 4]
    r5 = a[lo + 5]
    r6 = a[lo + 6]
    r7 = a[lo + 7]
    m = n - (n % 8)
    i = 8
    while i < m:
        j = lo + i
        r0 += a[j]
        r1 += a[j + 1]
        r2 += a[j + 2]
        r3 += a[j + 3]
        r4 += a[j + 4]
        r5 += a[j + 5]
        r6 += a[j + 6]
        r7 += a[j + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit
def pairwise_sum(a):
    """``a.sum()`` of a 1-d float64 array, in numpy's order (identity 0.0, then pairwise).

    Above 128 elements numpy splits n into n2 = n // 2 rounded down to a
    multiple of 8 and n - n2 and adds the two halves' sums; the recursion is
    unrolled here with an explicit stack (cached numba code must not recurse).
    """
    n = a.size
    if n <= _PW_BLOCK:
        return 0.0 + _pw_block(a, 0, n)
    los = np.empty(64, np.int64)
    ns = np.empty(64, np.int64)
    phase = np.empty(64, np.int64)
    vals = np.empty(64)
    sp = 0
    vp = 0
    los[0] = 0
    ns[0] = n
    phase[0] = 0
    sp = 1
    while sp > 0:
        t = sp - 1
        lo = los[t]
        m = ns[t]
        if m <= _PW_BLOCK:
            vals[vp] = _pw_block(a, lo, m)
            vp += 1
            sp -= 1
            continue
        n2 = m // 2
        n2 -= n2 % 8
        if phase[t] == 0:
            phase[t] = 1
            los[sp] = lo
            ns[sp] = n2
            phase[sp] = 0
            sp += 1
        elif phase[t] == 1:
            phase[t] = 2
            los[sp] = lo + n2
            ns[sp] = m - n2
            phase[sp] = 0
            sp += 1
        else:
            vals[vp - 2] = vals[vp - 2] + vals[vp - 1]
            vp -= 1
            sp -= 1
    return 0.0 + vals[0]


@njit
def _pmax(a, b):
    """Python's ``max(a, b)`` (a unless b > a)."""
    return b if b > a else a


@njit
def _npmax(a, b):
    """``np.maximum(a, b)`` for scalars (NaN propagates)."""
    if a != a:
        return a
    if b != b:
        return b
    return a if a >= b else b


@njit
def clashes(r, a1, a2, n_avoid):
    """Rows i where r[i] == i, or (n_avoid >= 2) r[i] == a1[i], or (n_avoid >= 3) r[i] == a2[i]."""
    n = r.size
    out = np.empty(n, np.int64)
    c = 0
    for i in range(n):
        v = r[i]
        if v == i or (n_avoid >= 2 and v == a1[i]) or (n_avoid >= 3 and v == a2[i]):
            out[c] = i
            c += 1
    return out[:c]


@njit
def clip_cr(draw, mcr):
    """``np.clip(draw, 0, 1)``, then 0 where the memory slot is terminal (mcr == -1)."""
    n = draw.size
    out = np.empty(n)
    for i in range(n):
        if mcr[i] == -1:
            out[i] = 0.0
        else:
            v = draw[i]
            if v < 0.0:
                v = 0.0
            elif v > 1.0:
                v = 1.0
            out[i] = v
    return out


@njit
def bad_f(F):
    """Rows with F <= 0 (to be redrawn)."""
    n = F.size
    out = np.empty(n, np.int64)
    c = 0
    for i in range(n):
        if F[i] <= 0:
            out[c] = i
            c += 1
    return out[:c]


@njit
def make_trials(X, A, F, CR, op, phi12, phi3, r1, r2, r3, lb, ub, brand, brate,
                mrand, jrand, start, log_u, log_cr, bs):
    """Mutation, bound repair and block crossover of one generation; returns the trials U.

    Operators (rows of X sorted by cost, XU = X stacked on the archive A):
    0: x + F (x_phi12 - x + x_r1 - xu_r2); 1: x + F (x_phi12 - x + x_r1 - x_r3);
    2: F x_r1 + F (x_phi3 - x_r3). Repair: below lb -> (x + lb) / 2, then above
    ub -> (x + ub) / 2. Crossover per block (bs coordinates): binomial when
    brand < brate (mrand <= CR, block jrand forced), else exponential (L
    consecutive blocks from ``start``, L = min(1 + floor(log u / log CR), nb)).
    """
    N, D = X.shape
    nX = N
    nb = mrand.shape[1]
    U = np.empty((N, D))
    mask = np.empty(nb, np.bool_)
    cm = np.empty(D, np.bool_)
    for i in range(N):
        cr = CR[i]
        if brand[i] < brate:
            for j in range(nb):
                mask[j] = mrand[i, j] <= cr
            mask[jrand[i]] = True
        else:
            if cr <= 0:
                e = 0.0
            elif cr >= 1:
                e = float(nb)
            else:
                e = np.floor(log_u[i] / log_cr[i])
            if e != e:
                e = 0.0
            elif e == np.inf:
                e = float(nb)
            elif e == -np.inf:
                e = -1.7976931348623157e308
            t = 1.0 + e
            if t > nb:
                t = float(nb)
            s0 = start[i]
            for j in range(nb):
                d = j - s0
                if d < 0:
                    d += nb
                mask[j] = d < t
        for j in range(nb):
            for c in range(bs):
                cm[j * bs + c] = mask[j]
        o = op[i]
        Fi = F[i]
        i1 = r1[i]
        ip = phi3[i] if o == 2 else phi12[i]
        src = X
        idd = r3[i]
        if o == 0:
            idd = r2[i]
            if idd >= nX:
                src = A
                idd -= nX
        for col in range(D):
            x = X[i, col]
            if o == 2:
                v = Fi * X[i1, col] + Fi * (X[ip, col] - X[idd, col])
            elif o == 0:
                v = x + Fi * (((X[ip, col] - x) + X[i1, col]) - src[idd, col])
            else:
                v = x + Fi * (((X[ip, col] - x) + X[i1, col]) - X[idd, col])
            if v < lb[col]:
                v = (x + lb[col]) / 2.0
            if v > ub[col]:
                v = (x + ub[col]) / 2.0
            U[i, col] = v if cm[col] else x
    return U


@njit
def select_and_update(X, f, ids, U, fU, F, CR, op, MF, MCR, k, A, cap, next_id,
                      op_succ, n_ops, do_rates):
    """Rates, memory update, selection and archive of one generation (in place where noted).

    Returns (rates, n_better, archive, next_id). ``rates`` (if do_rates) are the
    operators' mean relative improvements max(0, f - fU) / max(|f|, 1e-300).
    MF[k], MCR[k] get the weighted Lehmer means of the successful F, CR
    (weights |f - fU| normalised; 0.5 if nothing improved; MCR -1 is terminal).
    Strictly better trials replace their parents in X, f, ids (new ids from
    next_id), the replaced parents go to the end of the archive, which keeps
    its last ``cap`` rows (left untouched if nothing improved). op_succ[o] +=
    successes of operator o.
    """
    N, D = X.shape
    rates = np.zeros(n_ops)
    if do_rates:
        buf = np.empty(N)
        for o in range(n_ops):
            c = 0
            for i in range(N):
                if op[i] == o:
                    d = f[i] - fU[i]
                    buf[c] = _npmax(0.0, d) / _npmax(np.abs(f[i]), 1e-300)
                    c += 1
            if c > 0:
                rates[o] = pairwise_sum(buf[:c]) / c
    nbt = 0
    for i in range(N):
        if fU[i] < f[i]:
            nbt += 1
    if nbt > 0:
        w = np.empty(nbt)
        sf = np.empty(nbt)
        scr = np.empty(nbt)
        c = 0
        scr_max = -np.inf
        for i in range(N):
            if fU[i] < f[i]:
                w[c] = np.abs(f[i] - fU[i])
                sf[c] = F[i]
                scr[c] = CR[i]
                c += 1
        ws = pairwise_sum(w)
        if ws > 0:
            for c in range(nbt):
                w[c] = w[c] / ws
        else:
            for c in range(nbt):
                w[c] = 1.0 / nbt
        tmp = np.empty(nbt)
        for c in range(nbt):
            tmp[c] = w[c] * (sf[c] * sf[c])
        num = pairwise_sum(tmp)
        for c in range(nbt):
            tmp[c] = w[c] * sf[c]
        MF[k] = num / _pmax(pairwise_sum(tmp), 1e-300)
        for c in range(nbt):
            if c == 0 or scr[c] > scr_max or scr[c] != scr[c]:
                scr_max = scr[c]
        if MCR[k] == -1 or scr_max == 0:
            MCR[k] = -1
        else:
            for c in range(nbt):
                tmp[c] = w[c] * (scr[c] * scr[c])
            num = pairwise_sum(tmp)
            for c in range(nbt):
                tmp[c] = w[c] * scr[c]
            MCR[k] = num / _pmax(pairwise_sum(tmp), 1e-300)
    else:
        MF[k] = 0.5
        MCR[k] = 0.5
    if nbt == 0:
        return rates, nbt, A, next_id
    na = A.shape[0]
    total = na + nbt
    keep = min(total, cap) if cap > 0 else 0
    first = total - keep
    newA = np.empty((keep, D))
    r = 0
    for t in range(first, na):
        newA[r] = A[t]
        r += 1
    t = na
    for i in range(N):
        if fU[i] < f[i]:
            if t >= first:
                newA[r] = X[i]
                r += 1
            t += 1
            X[i] = U[i]
            f[i] = fU[i]
            ids[i] = next_id
            next_id += 1
            op_succ[op[i]] += 1
    return rates, nbt, newA, next_id


@njit
def centroid_diversity(X, diag):
    """:func:`diversity` around the centroid ``X.mean(axis=0)``."""
    return diversity(X, column_mean(X), diag)


@njit
def column_mean(X):
    """``X.mean(axis=0)``: numpy reduces a C-contiguous array over axis 0 row by row
    (sequential sums per column), then divides by the row count; a single column
    is a contiguous 1-d reduction, summed pairwise."""
    N, D = X.shape
    out = np.zeros(D)
    if D == 1:
        out[0] = pairwise_sum(X[:, 0]) / N
        return out
    for i in range(N):
        for j in range(D):
            out[j] += X[i, j]
    for j in range(D):
        out[j] = out[j] / N
    return out


@njit
def diversity(X, centre, diag):
    """mean_i ||X_i - centre|| / diag, with numpy's norm (row sums pairwise) and mean."""
    N, D = X.shape
    row = np.empty(D)
    norms = np.empty(N)
    for i in range(N):
        for j in range(D):
            d = X[i, j] - centre[j]
            row[j] = d * d
        norms[i] = np.sqrt(pairwise_sum(row))
    return pairwise_sum(norms) / N / diag


@njit
def probs_from_rates(rates, probs, lo, hi):  # pragma: no cover - compiled
    """The operator probabilities from the operators' improvement rates, in place on ``probs``:
    p = clip(rates / sum(rates), lo, hi), normalised; equal probabilities when a rate is 0 or the
    sum is not positive. Python's float arithmetic in NumPy's order (its sum of fewer than eight
    numbers adds them left to right), and Python's ``max`` and ``min`` (the first argument unless
    the second is larger / smaller)."""
    n = rates.size
    tot = 0.0
    zero = False
    for i in range(n):
        tot += rates[i]
        if rates[i] == 0.0:
            zero = True
    if zero or tot <= 0:
        for i in range(n):
            probs[i] = 1.0 / n
        return
    p = np.empty(n)
    for i in range(n):
        v = rates[i] / tot
        v = lo if lo > v else v
        p[i] = hi if hi < v else v
    tot = 0.0
    for i in range(n):
        tot += p[i]
    for i in range(n):
        probs[i] = p[i] / tot


_warm = [False]


def warm_up() -> None:
    """Compile (or load from the cache) every kernel once, on tiny inputs of the run-time types.

    Called from the core's set-up so that no kernel is first loaded in the
    middle of a run (select_and_update, for instance, is not reached before
    the first generation's scoring).
    """
    if _warm[0]:
        return
    X = np.zeros((2, 2))
    v = np.zeros(2)
    i = np.zeros(2, np.int64)
    pairwise_sum(v)
    clashes(i, i, i, 3)
    clip_cr(v, v)
    bad_f(v)
    make_trials(X, X, v, v, i, i, i, i, i, i, v, v, v, 0.5, X, i, i, v, v, 1)
    select_and_update(X, v, i, X, v, v, v, i, v, v, 0, X, 1, 0, np.zeros(3, np.int64), 3, True)
    diversity(X, v, 1.0)
    column_mean(X)
    centroid_diversity(X, 1.0)
    cauchy_fill(v, v, 0.1, cauchy_arg(v), i)
    take(X, v, i, i)
    clip_box(v, v, v)
    fd_rows(v, v, 1e-8)
    gen = np.random.default_rng(0)      # kept alive while its handle is used
    g = rng_handle(gen)
    draw_parameters(g, 2, v, v, 0.1)
    draw_generation(g, 4, np.full(3, 1.0 / 3.0), 1, 2, 0, 1)   # N >= 3: r1, r3 need 3 distinct rows
    sort_and_draw_parameters(g, X, v, i, v, v, 0.1)
    cauchy_first(v, 0.1, v)
    probs_from_rates(np.ones(3), np.full(3, 1.0 / 3.0), 0.1, 0.9)
    draw_generation_counted(g, np.ones(4), np.ones(4), np.full(3, 1.0 / 3.0), 1, 2, 0, 1)
    _warm[0] = True


@njit
def cauchy_arg(r):
    """np.pi * (r - 0.5), the argument of the Cauchy draw's tangent."""
    out = np.empty(r.size)
    for i in range(r.size):
        out[i] = np.pi * (r[i] - 0.5)
    return out


@njit
def cauchy_fill(F, muF, gamma, tan_v, rows):
    """F[rows[j]] = muF[rows[j]] + gamma * tan_v[j] ; returns rows with F <= 0."""
    n = tan_v.size
    for j in range(n):
        i = rows[j]
        F[i] = muF[i] + gamma * tan_v[j]
    return bad_f(F)


@njit
def take(X, f, ids, rows):
    """(X[rows], f[rows], ids[rows]) for an index array rows."""
    n = rows.size
    D = X.shape[1]
    X2 = np.empty((n, D))
    f2 = np.empty(n)
    ids2 = np.empty(n, ids.dtype)
    for t in range(n):
        i = rows[t]
        for j in range(D):
            X2[t, j] = X[i, j]
        f2[t] = f[i]
        ids2[t] = ids[i]
    return X2, f2, ids2


@njit
def draw_parameters(handle, N, MF, MCR, cr_sigma):
    """The first draws of a generation: memory slots, CR and the Cauchy uniforms of F.

    ``handle``: the run's Generator as :func:`rp2b.rng_handle.rng_handle` (the same draws as
    with the object, without its cost per call). Same numbers and order as
    ``r = rng.integers(H, size=N)``, ``rng.normal(MCR[r], cr_sigma)``, ``rng.random(N)``.
    Returns CR (clipped, see :func:`clip_cr`), mu_F = MF[r] and pi * (u - 0.5), the argument
    of the tangent (left to numpy).
    """
    rng = generator_of(handle)
    r = rng.integers(0, MF.size, size=N)
    mcr = np.empty(N)
    muF = np.empty(N)
    for i in range(N):
        mcr[i] = MCR[r[i]]
        muF[i] = MF[r[i]]
    draw = np.empty(N)
    for i in range(N):
        draw[i] = rng.normal(mcr[i], cr_sigma)
    return clip_cr(draw, mcr), muF, cauchy_arg(rng.random(N))


@njit
def draw_distinct(rng, N, high, a1, a2, n_avoid):
    """Indices in [0, high), one per row i, different from i and (n_avoid >= 2) a1[i],
    (n_avoid >= 3) a2[i]; clashing rows are redrawn together, one ``integers`` call
    per round, rows in order."""
    r = rng.integers(0, high, size=N)
    bad = clashes(r, a1, a2, n_avoid)
    while bad.size:
        new = rng.integers(0, high, size=bad.size)
        for j in range(bad.size):
            r[bad[j]] = new[j]
        bad = clashes(r, a1, a2, n_avoid)
    return r


@njit
def draw_generation(handle, N, probs, n_phi12, n_phi3, n_archive, nb):
    """The remaining draws of a generation (``handle`` as in :func:`draw_parameters`), in this
    order: the operator of every
    individual (``rng.choice(len(probs), size=N, p=probs)``), the phi indices of
    operators 1-2 (best ``n_phi12``) and 3 (best ``n_phi3``), r1, r3 and r2 (r2
    from population + archive), and the crossover draws (binomial-or-exponential
    uniforms, binomial mask uniforms (N, nb), j_rand, exponential start, and the
    uniforms of the exponential length).
    """
    rng = generator_of(handle)
    cdf = np.cumsum(probs)
    cdf = cdf / cdf[-1]
    op = np.searchsorted(cdf, rng.random(N), side="right")
    phi12 = rng.integers(0, n_phi12, size=N)
    phi3 = rng.integers(0, n_phi3, size=N)
    r1 = draw_distinct(rng, N, N, phi12, phi12, 1)
    r3 = draw_distinct(rng, N, N, r1, r1, 2)
    r2 = draw_distinct(rng, N, N + n_archive, r1, r3, 3)
    brand = rng.random(N)
    mrand = rng.random((N, nb))
    jrand = rng.integers(0, nb, size=N)
    start = rng.integers(0, nb, size=N)
    u = rng.random(N)
    return op, phi12, phi3, r1, r2, r3, brand, mrand, jrand, start, u


@njit
def clip_box(x, lb, ub):
    """``np.clip(x, lb, ub)`` for 1-d arrays (NaN stays NaN)."""
    out = np.empty(x.size)
    for i in range(x.size):
        v = x[i]
        if v < lb[i]:
            v = lb[i]
        if v > ub[i]:
            v = ub[i]
        out[i] = v
    return out


@njit
def fd_rows(x, ub, step):
    """Forward-difference points of the local search: h = step * max(1, |x|), negated
    where x + h would pass ub, and rows = x[None, :] + diag(h) (as numpy adds them)."""
    n = x.size
    h = np.empty(n)
    for i in range(n):
        a = abs(x[i])
        hi = step * (a if a > 1.0 else 1.0)
        h[i] = -hi if x[i] + hi > ub[i] else hi
    rows = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            rows[i, j] = x[j] + (h[i] if i == j else 0.0)
    return h, rows


@njit
def sort_and_draw_parameters(handle, X, f, ids, MF, MCR, cr_sigma):
    """A generation's first compiled call: the population sorted by cost (``take`` of the stable
    argsort, as ``np.argsort(f, kind="stable")``: ties keep their order) and then
    :func:`draw_parameters` on it, the same draws in the same order."""
    X2, f2, ids2 = take(X, f, ids, np.argsort(f, kind="mergesort"))
    CR, muF, arg = draw_parameters(handle, f2.size, MF, MCR, cr_sigma)
    return X2, f2, ids2, CR, muF, arg


@njit
def cauchy_first(muF, gamma, tan_v):
    """F = muF + gamma * tan_v (:func:`cauchy_fill` on every row of a new array) and its rows with
    F <= 0."""
    F = np.empty(muF.size)
    return F, cauchy_fill(F, muF, gamma, tan_v, np.arange(muF.size))


@njit
def draw_generation_counted(handle, F, CR, probs, n_phi12, n_phi3, n_archive, nb):
    """The generation's second compiled call: ``np.minimum(F, 1.0)``, CR sorted in place (as
    ``CR.sort()``), :func:`draw_generation` and the operators' counts (``np.bincount(op,
    minlength=len(probs))``). Sorting draws nothing, so the draws are those of
    :func:`draw_generation` alone."""
    N = F.size
    F1 = np.empty(N)
    for i in range(N):
        v = F[i]
        F1[i] = v if (v <= 1.0 or v != v) else 1.0     # np.minimum: NaN propagates
    CR.sort()
    op, phi12, phi3, r1, r2, r3, brand, mrand, jrand, start, u = draw_generation(
        handle, N, probs, n_phi12, n_phi3, n_archive, nb)
    counts = np.zeros(probs.size, np.int64)
    for i in range(N):
        counts[op[i]] += 1
    return F1, op, phi12, phi3, r1, r2, r3, brand, mrand, jrand, start, u, counts
