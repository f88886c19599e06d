"""DQSMODE's Q-network on the cell itself, trained by compiled kernels (the learning configuration).

The network (``dqn_input = "cell"``): the input is the cell (one-hot over the
ny * nx grid cells), so the first layer is a table E of NH1 pre-activations
per cell (an embedding); then ReLU, NH1 -> NH2, ReLU, NH2 -> n_a, the shape of
the paper's network (Fig. 7) with a per-cell first layer instead of (x, y).
It predicts Q / ``value_scale``.

Training (Algorithm 1 with two choices of the learning configuration,
docs/qsmode.md): a replay memory of transitions (s, a, r, s', done, G) where
G is the discounted return to the goal along the transition's cell chain
(NaN when unknown, e.g. for Mode-1 moves); mini-batches drawn with the run's
Generator without replacement; target y = G / scale where G is known, else
r / scale + gamma * max_a' Q_target(s', a') (Eq. 20, no bootstrap on the
terminal goal move); loss (Eq. 21) the squared error on the taken action plus
the squared distance to q0 / scale of the outputs of the batch state's
untried actions (``untried_target``; the rollout then values those actions
at q0 too, as a pessimistic table start does), summed and divided by the
batch size. Untried are the actions never taken from the state
(``known = "experienced"``) or those of which the replay memory holds no
move (``"replay"``: counted in ``held`` as moves enter and leave the ring).
Adam (beta 0.9, 0.999, eps 1e-8) on the dense layers and sparse Adam
(torch's ``SparseAdam``: moments of the batch's rows only) on E; the target
network copied every N_freq steps. The forward pass, the gradients and both
Adam updates are one numba kernel in float64: the same arithmetic as torch's
autograd and optimizers, without the per-call overhead of a framework, which
would exceed the rest of an iteration by an order of magnitude
(``tests/test_rl_configurations.py`` compares a step with torch's).
"""
from __future__ import annotations

import math

import numpy as np

from rp2b.compiled import njit
from rp2b.rng_handle import choice_without_replacement, generator_of, rng_handle

from .npzfile import save_npz
from .rollout import dense_skip, greedy_rollout_net, relu

__all__ = ["CellDQN", "train_kernel", "train_batch", "forward_cells"]

BETA1, BETA2, EPS = 0.9, 0.999, 1e-8
BLOCK = 32     # batch entries per block of the backward pass
_ZERO2, _ONE2 = np.zeros(2), np.ones(2)   # the (unused) input scaling of the cell input


@njit(inline="always")
def _forward(E, b1, W2T, b2, W3T, b3, row, h1, h2, q):  # pragma: no cover - compiled
    """One cell's forward pass; ``W2T``, ``W3T`` are the transposed (input-major) weights
    (:func:`planners.rollout.dense_skip`)."""
    for j in range(b1.size):
        v = E[row, j] + b1[j]
        h1[j] = v if v > 0.0 else 0.0
    dense_skip(W2T, b2, h1, h2)
    relu(h2)
    dense_skip(W3T, b3, h2, q)


@njit
def forward_cells(E, b1, W2, b2, W3, b3, rows):  # pragma: no cover - compiled
    """Q / scale of the cells ``rows`` (flat indices iy * nx + ix), shape (n, n_a)."""
    out = np.empty((rows.size, b3.size))
    h1 = np.empty(b1.size)
    h2 = np.empty(b2.size)
    q = np.empty(b3.size)
    W2T = np.ascontiguousarray(W2.T)
    W3T = np.ascontiguousarray(W3.T)
    for t in range(rows.size):
        _forward(E, b1, W2T, b2, W3T, b3, rows[t], h1, h2, q)
        out[t] = q
    return out


@njit
def _adam(p, g, m, v, lr, bc1, bc2):  # pragma: no cover - compiled
    """torch.optim.Adam's update of one flat parameter array (no weight decay, no amsgrad).
    Compiled with NumPy's error model, as every kernel is (rp2b.compiled), so that the loop's
    divisions carry no zero check and the loop runs on vector instructions (about 3.5x faster; IEEE
    division and square root round the same either way). No division here can be by zero: each divisor is at least EPS, or 1 - BETA ** step
    with step >= 1."""
    for i in range(p.size):
        m[i] = BETA1 * m[i] + (1.0 - BETA1) * g[i]
        v[i] = BETA2 * v[i] + (1.0 - BETA2) * g[i] * g[i]
        denom = math.sqrt(v[i]) / math.sqrt(bc2) + EPS
        p[i] -= (lr / bc1) * m[i] / denom


@njit
def _sparse_adam(p, g, m, v, lr, bc1, bc2):  # pragma: no cover - compiled
    """torch.optim.SparseAdam's update of the rows that have a gradient (its eps placement); the
    error model and the divisors as in :func:`_adam`."""
    step_size = lr * math.sqrt(bc2) / bc1
    for i in range(p.size):
        m[i] = m[i] + (g[i] - m[i]) * (1.0 - BETA1)
        v[i] = v[i] + (g[i] * g[i] - v[i]) * (1.0 - BETA2)
        p[i] -= step_size * m[i] / (math.sqrt(v[i]) + EPS)


@njit
def _distinct(rows):  # pragma: no cover - compiled
    """The distinct values of ``rows`` in order of first appearance, each entry's index into
    them, and their number (open addressing on a table of at least twice the batch size)."""
    B = rows.size
    size = 16
    while size < 2 * B:
        size *= 2
    table = np.full(size, -1, np.int64)       # index into uniq, or -1
    uniq = np.empty(B, np.int64)
    slot = np.empty(B, np.int64)
    nu = 0
    for i in range(B):
        v = rows[i]
        h = (v * 0x9E3779B1) & (size - 1)
        while True:
            t = table[h]
            if t < 0:
                table[h] = nu
                uniq[nu] = v
                slot[i] = nu
                nu += 1
                break
            if uniq[t] == v:
                slot[i] = t
                break
            h = (h + 1) & (size - 1)
    return uniq, slot, nu


@njit
def _dense_rows(WT, b, X, out):  # pragma: no cover - compiled
    """out[u] = b + W X[u] for every row u, W given as its transpose WT: each output adds its
    nonzero inputs in index order, as :func:`planners.rollout.dense_skip` does row by row (the
    same bits); the loop over the rows is inside the one over the inputs, so the updates of one
    row's sums are interleaved with the other rows' instead of waiting on each other."""
    for u in range(X.shape[0]):
        for j in range(b.size):
            out[u, j] = float(b[j])
    for i in range(X.shape[1]):
        for u in range(X.shape[0]):
            xi = X[u, i]
            if xi != 0.0:
                for j in range(b.size):
                    out[u, j] += xi * WT[i, j]


@njit
def _forward_rows(E, b1, W2, b2, W3, b3, rows):  # pragma: no cover - compiled
    """The activations h1, h2 and the outputs q of the table rows ``rows`` (the batch's distinct
    cells), the same bits as :func:`_forward` row by row, and the transposed weights W2T, W3T."""
    n = rows.size
    h1 = np.empty((n, b1.size))
    h2 = np.empty((n, b2.size))
    q = np.empty((n, b3.size))
    W2T = np.ascontiguousarray(W2.T)
    W3T = np.ascontiguousarray(W3.T)
    for u in range(n):
        for j in range(b1.size):
            v = E[rows[u], j] + b1[j]
            h1[u, j] = v if v > 0.0 else 0.0
    _dense_rows(W2T, b2, h1, h2)
    for u in range(n):
        relu(h2[u])
    _dense_rows(W3T, b3, h2, q)
    return h1, h2, q, W2T, W3T


@njit
def _weight_grads(D, X, slot, gW, gb):  # pragma: no cover - compiled
    """Back through a dense layer y = W x + b, the weights' part: gb += D[i] and
    gW += D[i] X[slot[i]]^T over the batch entries i in order (D the output gradients, X the
    layer's inputs by distinct row), each sum started at +0 and zero entries of D skipped (their
    +-0 products would leave the sums unchanged)."""
    for i in range(D.shape[0]):
        x = X[slot[i]]
        for k in range(D.shape[1]):
            g = D[i, k]
            gb[k] += g
            if g != 0.0:
                for j in range(x.size):
                    gW[k, j] += g * x[j]


@njit
def _input_grads(D, W, DX):  # pragma: no cover - compiled
    """Back through a dense layer, the inputs' part: DX[i] = W^T D[i] for every batch entry i,
    each sum over the outputs k in order, started at +0, zero entries skipped; the loop over the
    entries is inside the one over k, so that one entry's sums do not wait on each other."""
    for i in range(DX.shape[0]):
        for j in range(DX.shape[1]):
            DX[i, j] = 0.0
    for k in range(D.shape[1]):
        for i in range(D.shape[0]):
            g = D[i, k]
            if g != 0.0:
                for j in range(DX.shape[1]):
                    DX[i, j] += W[k, j] * g


@njit(inline="always")
def relu_mask(dh, h):  # pragma: no cover - compiled
    """The ReLU's backward step: dh = 0 where the unit was inactive (h <= 0)."""
    for j in range(dh.size):
        if not h[j] > 0.0:
            dh[j] = 0.0


@njit
def train_kernel(P, T, M, V, rows, a, r, rows2, done, G, untried, q0s, gamma, scale, lr, step):
    """One training step on a batch; returns the loss. ``P`` (E, b1, W2, b2, W3, b3) main network,
    ``T`` the target network, ``M``, ``V`` Adam's moments (shaped like ``P``); ``untried`` (B, n_a)
    marks the actions never taken from each batch state; ``step`` the 1-based step count."""  # pragma: no cover
    E, b1, W2, b2, W3, b3 = P
    TE, Tb1, TW2, Tb2, TW3, Tb3 = T
    B = rows.size
    if B == 0:
        return 0.0
    H1, H2, A = b1.size, b2.size, b3.size
    # the batch's distinct rows in order of first appearance (a replay batch repeats cells):
    # one forward pass and one sparse Adam update each
    uniq, slot, nu = _distinct(rows)
    h1, h2, q, W2T, W3T = _forward_rows(E, b1, W2, b2, W3, b3, uniq[:nu])
    t1 = np.empty(H1)
    t2 = np.empty(H2)
    tq = np.empty(A)
    y = np.empty(B)
    TW2T, TW3T = W2T, W3T
    have_t = False
    for i in range(B):
        if G[i] == G[i]:
            y[i] = G[i] / scale
        else:
            fut = 0.0
            if not done[i]:
                if not have_t:     # the target's transposes, once per step and only when needed
                    have_t = True
                    TW2T = np.ascontiguousarray(TW2.T)
                    TW3T = np.ascontiguousarray(TW3.T)
                _forward(TE, Tb1, TW2T, Tb2, TW3T, Tb3, rows2[i], t1, t2, tq)
                fut = tq[0]
                for k in range(1, A):
                    if tq[k] > fut:
                        fut = tq[k]
            y[i] = r[i] / scale + gamma * fut
    # loss and its gradient with respect to the outputs
    dq = np.zeros((B, A))
    loss = 0.0
    for i in range(B):
        u = slot[i]
        e = q[u, a[i]] - y[i]
        loss += e * e
        dq[i, a[i]] = 2.0 * e / B
        for k in range(A):
            if untried[i, k] and k != a[i]:
                e2 = q[u, k] - q0s
                loss += e2 * e2
                dq[i, k] = 2.0 * e2 / B
    loss /= B
    # backward
    gW3 = np.zeros((A, H2))
    gb3 = np.zeros(A)
    gW2 = np.zeros((H2, H1))
    gb2 = np.zeros(H2)
    gb1 = np.zeros(H1)
    gE = np.zeros((nu, H1))
    # every gradient sum takes its terms in the order of a backward pass entry by entry (the
    # earlier form of this kernel: the same bits), in loops ordered for independent updates, over
    # blocks of BLOCK entries in order (small scratch arrays that stay in the cache)
    dh2 = np.empty((min(B, BLOCK), H2))
    dh1 = np.empty((min(B, BLOCK), H1))
    for i0 in range(0, B, BLOCK):
        i1 = min(i0 + BLOCK, B)
        n = i1 - i0
        d2, d1, sl, dqb = dh2[:n], dh1[:n], slot[i0:i1], dq[i0:i1]
        _weight_grads(dqb, h2, sl, gW3, gb3)
        _input_grads(dqb, W3, d2)
        for i in range(n):
            relu_mask(d2[i], h2[sl[i]])
        _weight_grads(d2, h1, sl, gW2, gb2)
        _input_grads(d2, W2, d1)
        for i in range(n):
            relu_mask(d1[i], h1[sl[i]])
            for l in range(H1):
                gb1[l] += d1[i, l]
                gE[sl[i], l] += d1[i, l]
    bc1 = 1.0 - BETA1 ** step
    bc2 = 1.0 - BETA2 ** step
    mE, mb1, mW2, mb2, mW3, mb3 = M
    vE, vb1, vW2, vb2, vW3, vb3 = V
    _adam(b1, gb1, mb1, vb1, lr, bc1, bc2)
    _adam(W2.reshape(-1), gW2.reshape(-1), mW2.reshape(-1), vW2.reshape(-1), lr, bc1, bc2)
    _adam(b2, gb2, mb2, vb2, lr, bc1, bc2)
    _adam(W3.reshape(-1), gW3.reshape(-1), mW3.reshape(-1), vW3.reshape(-1), lr, bc1, bc2)
    _adam(b3, gb3, mb3, vb3, lr, bc1, bc2)
    # sparse Adam: the rows in the batch only
    for u in range(nu):
        _sparse_adam(E[uniq[u]], gE[u], mE[uniq[u]], vE[uniq[u]], lr, bc1, bc2)
    return loss


@njit
def train_step(P, T, M, V, idx, S, A, R, S2, D, G, experienced, untried_target, q0s, gamma, scale, lr, step,
               sync, dirty, dirty_rows, n_dirty):  # pragma: no cover - compiled
    """One training step on the replay entries ``idx``: the batch gathered, the untried-action
    mask from ``experienced`` (all False without ``untried_target``), :func:`train_kernel`; the
    batch's table rows are marked in ``dirty`` / ``dirty_rows`` (``n_dirty[0]`` of them, or
    ``n_dirty[0] < 0``: every row, after a warm start) and, with ``sync``, the target network
    becomes a copy of the main one (the dirty table rows and the dense layers). Returns the loss."""
    B = idx.size
    na = experienced.shape[1]
    rows = np.empty(B, np.int64)
    a = np.empty(B, np.int64)
    r = np.empty(B)
    rows2 = np.empty(B, np.int64)
    done = np.empty(B, np.bool_)
    g = np.empty(B)
    untried = np.zeros((B, na), np.bool_)
    for i in range(B):
        k = idx[i]
        rows[i], a[i], r[i], rows2[i], done[i], g[i] = S[k], A[k], R[k], S2[k], D[k], G[k]
        if untried_target:
            for b in range(na):
                untried[i, b] = not experienced[rows[i], b]
    loss = train_kernel(P, T, M, V, rows, a, r, rows2, done, g, untried, q0s, gamma, scale, lr, step)
    E, TE = P[0], T[0]
    if n_dirty[0] >= 0:
        for i in range(B):
            if not dirty[rows[i]]:
                dirty[rows[i]] = True
                dirty_rows[n_dirty[0]] = rows[i]
                n_dirty[0] += 1
    if sync:
        if n_dirty[0] < 0:
            TE[...] = E
        else:
            for t in range(n_dirty[0]):
                u = dirty_rows[t]
                for j in range(E.shape[1]):
                    TE[u, j] = E[u, j]
                dirty[u] = False
        n_dirty[0] = 0
        for t_, p_ in ((T[1], P[1]), (T[3], P[3]), (T[5], P[5])):
            t_[...] = p_
        for t_, p_ in ((T[2], P[2]), (T[4], P[4])):
            t_[...] = p_
    return loss


@njit
def train_batch(handle, size, batch, P, T, M, V, S, A, R, S2, D, G, experienced, untried_target, q0s, gamma, scale,
                lr, step, sync, dirty, dirty_rows, n_dirty):  # pragma: no cover - compiled
    """:func:`train_step` on a batch of ``min(batch, size)`` replay entries drawn without
    replacement by the run's Generator (``handle``: :func:`rp2b.rng_handle.rng_handle`), as
    ``rng.choice(size, size=min(batch, size), replace=False)`` draws them."""
    idx = choice_without_replacement(generator_of(handle), size, min(batch, size))
    return train_step(P, T, M, V, idx, S, A, R, S2, D, G, experienced, untried_target, q0s, gamma, scale, lr, step,
                      sync, dirty, dirty_rows, n_dirty)


@njit(inline="always")
def _write_move(pool, u, nx, returns, w, row, a, S, A, R, S2, D, G):  # pragma: no cover - compiled
    """Slot ``w`` of the replay memory := the chain row pool[u] (cell ``row``, action ``a``)."""
    S[w] = row
    A[w] = a
    R[w] = pool[u, 6]
    S2[w] = int(pool[u, 4]) * nx + int(pool[u, 3])
    D[w] = pool[u, 5] != 0.0
    G[w] = pool[u, 7] if returns else np.nan


@njit
def remember_pool(pool, start, count, nx, returns, S, A, R, S2, D, G, experienced, pos, held, size,
                  mark=True):  # pragma: no cover - compiled
    """:meth:`CellDQN.remember` of the chain rows pool[start[i]:start[i] + count[i]] (columns sx,
    sy, a, s2x, s2y, done, r, G), i in order, without gathering them first: every move is marked
    experienced (with ``mark``), the last ``capacity`` of them are written from ``pos`` on (ring
    buffer); the return G is stored with ``returns``, else NaN. ``held`` (ny * nx, n_a) counts the
    memory's entries per (cell, action): an overwritten entry (slot below ``size``, the number
    held before the call) is taken off, a written one added. Without ``mark`` the moves that are
    not written are not visited at all (the writes are the same). Returns the number of moves."""
    cap = S.size
    n = 0
    for i in range(start.size):
        n += count[i]
    skip = n - cap if n > cap else 0
    t = 0
    k = 0
    for i in range(start.size):
        c = count[i]
        if not mark and t + c <= skip:      # a chain wholly before the written tail
            t += c
            continue
        for u in range(start[i], start[i] + c):
            if mark or t >= skip:
                row = int(pool[u, 1]) * nx + int(pool[u, 0])
                a = int(pool[u, 2])
                if mark:
                    experienced[row, a] = True
                if t >= skip:
                    w = (pos + k) % cap
                    if w < size:
                        held[S[w], A[w]] -= 1
                    held[row, a] += 1
                    _write_move(pool, u, nx, returns, w, row, a, S, A, R, S2, D, G)
                    k += 1
            t += 1
    return n


class CellDQN:
    """Main and target networks, replay memory and training of the cell-input Q-network
    (the interface of :class:`planners._dqn.DQNAgent`)."""

    def __init__(self, world, rng: np.random.Generator, gamma: float, memory: int, batch: int, n_freq: int,
                 lr: float, hidden: tuple[int, int], value_scale: float, q0: float, untried_target: bool,
                 known: str = "experienced", track_experienced: bool = True):
        # the values are DQSMODE's settings, checked there (choices and check()): one source
        self.world = world
        self.known = known
        # the (cell, action) pairs ever taken are kept where they count as the tried actions
        # (known = "experienced") or go into a saved model; otherwise nothing reads them, and
        # they are not kept (storing a chain then visits only the moves the memory takes)
        self.track_experienced = bool(track_experienced) or known == "experienced"
        self.gamma, self.batch, self.n_freq, self.lr = float(gamma), int(batch), int(n_freq), float(lr)
        self.value_scale = float(value_scale)
        self.q0s = float(q0) / self.value_scale
        # untried actions trained towards q0, and valued q0 in the rollout
        self.untried_target = bool(untried_target)
        self.hidden = (int(hidden[0]), int(hidden[1]))
        self.encoding = "cell"
        h1, h2 = self.hidden
        na, nc = world.n_actions, world.ny * world.nx
        # torch's default initialisations: N(0, 1) embedding, U(+-1/sqrt(fan_in)) linear layers
        u2, u3 = 1.0 / math.sqrt(h1), 1.0 / math.sqrt(h2)
        E0 = rng.standard_normal((nc, h1))
        self.P = [E0, np.zeros(h1), rng.uniform(-u2, u2, (h2, h1)),
                  rng.uniform(-u2, u2, h2), rng.uniform(-u3, u3, (na, h2)), rng.uniform(-u3, u3, na)]
        if q0 != 0.0:
            self.P[5][:] = self.q0s            # the pessimistic start
        self.T = [p.copy() for p in self.P]
        # the table rows trained since the last target copy (_n_dirty[0] = -1: every row, after a warm start)
        self._dirty = np.zeros(nc, np.bool_)
        self._dirty_rows = np.zeros(nc, np.int64)
        self._n_dirty = np.zeros(1, np.int64)
        self.M = [np.zeros_like(p) for p in self.P]
        self.V = [np.zeros_like(p) for p in self.P]
        cap = int(memory)
        self.capacity, self.size, self.pos = cap, 0, 0
        self.written = 0          # entries written since the start (the ring's write counter)
        self.S = np.zeros(cap, np.int64)
        self.A = np.zeros(cap, np.int64)
        self.R = np.zeros(cap)
        self.S2 = np.zeros(cap, np.int64)
        self.D = np.zeros(cap, np.bool_)
        self.G = np.full(cap, np.nan)
        self.experienced = np.zeros((nc, na), np.bool_)
        self.held = np.zeros((nc, na), np.int32)      # replay entries per (cell, action)
        # the actions that count as tried: ever taken ("experienced") or held by the replay memory
        self._known = self.experienced if known == "experienced" else self.held
        self._no_known = np.zeros((0, na), np.bool_)
        self.train_steps = 0
        self.syncs = 0
        self.last_loss = float("nan")

    def remember(self, s, a, r, s2, done, returns=None) -> None:
        """Store the transitions (cells s, actions a, rewards r, cells s2, done flags, and the
        returns G or None) in the replay memory, as the rows of :meth:`remember_chains`."""
        n = len(a)
        if n == 0:
            return
        rows = np.empty((n, 8))
        rows[:, 0:2] = np.asarray(s).reshape(-1, 2)
        rows[:, 2] = a
        rows[:, 3:5] = np.asarray(s2).reshape(-1, 2)
        rows[:, 5] = np.asarray(done, bool)
        rows[:, 6] = r
        rows[:, 7] = np.nan if returns is None else returns
        self.remember_chains(rows, np.zeros(1, np.int64), np.array([n], np.int64), returns is not None)

    def remember_chains(self, pool, start, count, returns: bool) -> int:
        """:meth:`remember` of the chain rows of a :class:`~planners._cell_chains.ChainCache` pool
        (the rows of individual i at pool[start[i]:start[i] + count[i]]), in one compiled pass."""
        n = int(remember_pool(pool, start, count, self.world.nx, bool(returns), self.S, self.A, self.R, self.S2,
                              self.D, self.G, self.experienced, self.pos, self.held, self.size,
                              self.track_experienced))
        k = min(n, self.capacity)
        self.written += k
        self.pos = int((self.pos + k) % self.capacity)
        self.size = min(self.size + k, self.capacity)
        return n

    def train(self, rng: np.random.Generator, n_steps: int) -> None:
        """``n_steps`` training steps, each on a batch drawn from the replay memory with the run's
        Generator (without replacement); the target network is copied every N_freq steps. Sparse
        Adam changes only the table rows that were in a batch, so the copy takes those rows
        (since the last copy) and the dense layers: the result is the full copy's."""
        if self.size == 0:
            return
        if not hasattr(self, "_tuples"):      # the arrays are updated in place: one tuple each
            self._tuples = (tuple(self.P), tuple(self.T), tuple(self.M), tuple(self.V))
        P, T, M, V = self._tuples
        h = self.__dict__.get("_handle")
        if h is None or h[0] is not rng:        # the Generator is held with its handle
            h = self._handle = (rng, rng_handle(rng))
        for _ in range(int(n_steps)):
            self.train_steps += 1
            sync = self.train_steps % self.n_freq == 0
            self.last_loss = float(train_batch(h[1], self.size, self.batch, P, T, M, V, self.S, self.A, self.R,
                                               self.S2, self.D, self.G, self._known, self.untried_target, self.q0s,
                                               self.gamma, self.value_scale, self.lr, self.train_steps, sync,
                                               self._dirty, self._dirty_rows, self._n_dirty))
            if sync:
                self.syncs += 1

    def rollout_waypoints(self, nd: int, c2_max: int, blocked=None, fresh: bool = False):
        w = self.world
        E, b1, W2, b2, W3, b3 = self.P
        seen, stamp = w.fresh_stamp()
        out, n, ok = greedy_rollout_net(E, b1, W2, b2, W3, b3, _ZERO2, _ONE2, w.origin, w.res,
                                        w.occ if blocked is None else blocked, w.start, w.goal, w.steps,
                                        int(c2_max), True, bool(fresh), seen, stamp,
                                        self._known if self.untried_target else self._no_known, self.q0s)
        return w.waypoints_of(out, n, ok, nd)

    def table(self) -> np.ndarray:
        w = self.world
        q = forward_cells(*self.P, np.arange(w.ny * w.nx, dtype=np.int64))
        q = q * self.value_scale
        return q.reshape(w.ny, w.nx, w.n_actions)

    # warm start ---------------------------------------------------------------
    _ARRAYS = ("S", "A", "R", "S2", "D", "G", "experienced")

    def save(self, path: str) -> None:
        w = self.world
        d = {"kind": np.array("cell_qnetwork"), "n_actions": np.array(w.n_actions), "hidden": np.array(self.hidden),
             "map_id": np.array(w.map.id), "value_scale": np.array(self.value_scale),
             "train_steps": np.array(self.train_steps), "size": np.array(self.size), "pos": np.array(self.pos)}
        for name, group in (("P", self.P), ("T", self.T), ("M", self.M), ("V", self.V)):
            for i, x in enumerate(group):
                d[f"{name}{i}"] = x
        for k in self._ARRAYS:
            d[k] = getattr(self, k)
        save_npz(path, d)

    def load(self, path: str) -> None:
        d = np.load(path, allow_pickle=False)
        if str(d["kind"]) != "cell_qnetwork":
            raise ValueError(f"{path}: not a DQSMODE cell Q-network file (dqn_input = 'cell')")
        if int(d["n_actions"]) != self.world.n_actions or tuple(int(h) for h in d["hidden"]) != self.hidden:
            raise ValueError(f"{path}: network ({int(d['n_actions'])} actions, hidden {list(d['hidden'])}) does not "
                             f"match this run ({self.world.n_actions} actions, hidden {list(self.hidden)})")
        if "baseline" in d.files and str(d["baseline"]) != "none":      # a file of an earlier version
            raise ValueError(f"{path}: network trained with dqn_baseline = {str(d['baseline'])!r}, a setting this "
                             "version no longer has (studies/study_rl.md)")
        if d["P0"].shape != self.P[0].shape:
            raise ValueError(f"{path}: grid of {d['P0'].shape[0]} cells, this map has {self.P[0].shape[0]}")
        if d["S"].shape[0] != self.capacity:
            raise ValueError(f"{path}: replay memory capacity {d['S'].shape[0]} != {self.capacity}")
        for name, group in (("P", self.P), ("T", self.T), ("M", self.M), ("V", self.V)):
            for i, x in enumerate(group):
                x[...] = d[f"{name}{i}"]
        for k in self._ARRAYS:
            getattr(self, k)[...] = d[k]
        self.train_steps, self.size, self.pos = int(d["train_steps"]), int(d["size"]), int(d["pos"])
        self.held[...] = 0
        np.add.at(self.held, (self.S[:self.size], self.A[:self.size]), 1)
        self._dirty[:] = False
        self._n_dirty[0] = -1
