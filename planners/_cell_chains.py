"""Cell chains of candidate paths and the cell-grain reward table (the learning RL part).

A candidate path is scored on its ns spline points q_0 = start .. q_{ns-1} =
goal (cost.md). Its *cell chain* is the sequence of grid cells that the
polyline through those points passes, from the start cell on, one cell step
at a time:

- consecutive spline points whose cells are more than one step apart are
  joined by the cells of Bresenham's line between the two cells (an
  8-connected sequence); with 4 actions a diagonal step is split into its x
  step and then its y step;
- the chain follows the path only while the path is collision free: it stops
  before the first spline segment [q_j, q_{j+1}] that meets an obstacle (q_{j+1}
  inside an obstacle, or the segment crossing one, the tests of the cost
  model), so a chain never leads through an obstacle, however conservative the
  occupancy grid is near it;
- it ends at the goal cell the first time it enters it (``reached``).

Every cell of a chain is a cell that a collision-free piece of a scored path
passes through. The rollout's free cells are the grid's free cells together
with these *witnessed* cells (:class:`ChainCache` clears them in its mask), so the rollout may
move wherever a chain has moved.
"""
from __future__ import annotations

import math

import numpy as np

from rp2b.compiled import njit
from rp2b.cost import CostModel
from rp2b.grid import bresenham_moves, bresenham_start
from rp2b.kernels import (batch_polyline_eval_bp, batch_spline_samples, path_length, segment_hits_circle,
                          segment_hits_rect)

from rp2b.spline import as_population

from .gridworld import cell_index as _cell

#: columns of a packed chain transition row: sx, sy, a, s2x, s2y, done, r, G (return to the goal)
N_COLS = 8

__all__ = ["ChainCache", "update_chains", "unstored_ids", "chain_returns", "polyline_lengths", "RewardTable",
           "gather_rows", "q_updates_pool", "path_chains", "pack_chains", "action_index"]


@njit
def _segment_collides(ax, ay, bx, by, circles, rects):  # pragma: no cover - compiled
    """The segment a -> b meets an obstacle: b strictly inside one, or the segment crosses one."""
    for i in range(circles.shape[0]):
        cx, cy, r = circles[i, 0], circles[i, 1], circles[i, 2]
        dx, dy = bx - cx, by - cy
        if dx * dx + dy * dy < r * r:
            return True
        if segment_hits_circle(ax, ay, bx, by, cx, cy, r):
            return True
    for i in range(rects.shape[0]):
        x0, x1, y0, y1 = rects[i, 0], rects[i, 1], rects[i, 2], rects[i, 3]
        if x0 < bx < x1 and y0 < by < y1:
            return True
        if segment_hits_rect(ax, ay, bx, by, x0, x1, y0, y1):
            return True
    return False


@njit
def path_chains(Q, origin, res, nx, ny, goal, circles, rects, four, known_free):  # pragma: no cover - compiled
    """Cell chains of the spline-sampled paths Q (P, ns, 2) (see the module docstring).

    Returns cells (total, 2) int64 (the chains one after another), offsets
    (P + 1,) (chain p is cells[offsets[p]:offsets[p + 1]], starting with the
    start cell), reached (P,) (the chain ends in the goal cell) and
    collision_free (P,) (no spline segment meets an obstacle; paths with
    ``known_free[p]`` set, e.g. from their violation 0, skip the collision
    tests). Between the cells of consecutive spline points the chain follows
    Bresenham's line (4-connected when ``four``: a diagonal step becomes its
    x step, then its y step).

    Two passes: the points' cells, where each chain stops and a bound on its
    length, then the cells themselves into one buffer.
    """
    P, m = Q.shape[0], Q.shape[1]
    px = np.empty((P, m), np.int64)
    py = np.empty((P, m), np.int64)
    last = np.empty(P, np.int64)       # the chain follows the points 0..last[p]
    free = np.zeros(P, np.bool_)
    bound = 0
    for p in range(P):
        for j in range(m):
            px[p, j] = _cell(Q[p, j, 0], origin[0], res, nx)
            py[p, j] = _cell(Q[p, j, 1], origin[1], res, ny)
        jl = m - 1
        ok = True
        if not known_free[p]:
            for j in range(m - 1):
                if _segment_collides(Q[p, j, 0], Q[p, j, 1], Q[p, j + 1, 0], Q[p, j + 1, 1], circles, rects):
                    ok = False
                    jl = j
                    break
        last[p] = jl
        free[p] = ok
        bound += 1
        for j in range(jl):
            bound += abs(px[p, j + 1] - px[p, j]) + abs(py[p, j + 1] - py[p, j])
    buf = np.empty((bound, 2), np.int64)
    offsets = np.zeros(P + 1, np.int64)
    reached = np.zeros(P, np.bool_)
    n = 0
    gx, gy = goal[0], goal[1]
    for p in range(P):
        cx, cy = px[p, 0], py[p, 0]
        buf[n, 0] = cx
        buf[n, 1] = cy
        n += 1
        hit = cx == gx and cy == gy
        j = 0
        while j < last[p] and not hit:
            tx, ty = px[p, j + 1], py[p, j + 1]
            dx, dy, sx, sy, err = bresenham_start(cx, cy, tx, ty)
            while (cx != tx or cy != ty) and not hit:
                mx, my, err = bresenham_moves(err, dx, dy)
                if mx and my and four:       # 4-connected: the diagonal step's x step, then its y step
                    cx += sx
                    buf[n, 0] = cx
                    buf[n, 1] = cy
                    n += 1
                    if cx == gx and cy == gy:
                        hit = True
                        break
                    cy += sy
                else:
                    if mx:
                        cx += sx
                    if my:
                        cy += sy
                buf[n, 0] = cx
                buf[n, 1] = cy
                n += 1
                if cx == gx and cy == gy:
                    hit = True
            j += 1
        offsets[p + 1] = n
        reached[p] = hit
    return buf[:n].copy(), offsets, reached, free


@njit
def polyline_lengths(Q):  # pragma: no cover - compiled
    """Length of each polyline Q[p] (P, m, 2), summed segment by segment as the cost kernel does
    (rp2b.kernels._polyline_core), so the same points give the same bits."""
    out = np.empty(Q.shape[0])
    for p in range(Q.shape[0]):
        out[p] = path_length(Q, p)
    return out


@njit
def action_index(steps):  # pragma: no cover - compiled
    """(3, 3) table: action of the cell step (dx, dy) at [dx + 1, dy + 1], -1 if none."""
    t = -np.ones((3, 3), np.int64)
    for a in range(steps.shape[0]):
        t[steps[a, 0] + 1, steps[a, 1] + 1] = a
    return t


@njit
def pack_chains(cells, offsets, act, goal, backward, blocked, clear):  # pragma: no cover - compiled
    """Packed transition rows (n, 8) of all the chains (columns sx, sy, a, s2x, s2y, done, then r
    and G left NaN), each chain in path order or (``backward``) from the goal end, chains in
    order; with ``clear``, the chains' cells are also cleared in the ``blocked`` mask. The same
    transition per cell step, the action that step's (``act`` from :func:`action_index`)."""
    P = offsets.size - 1
    n = 0
    for p in range(P):
        n += max(offsets[p + 1] - offsets[p] - 1, 0)
    T = np.empty((n, 8))
    t = 0
    for p in range(P):
        lo, hi = offsets[p], offsets[p + 1]
        k = hi - lo - 1
        for j in range(k):
            u = lo + (k - 1 - j if backward else j)
            T[t, 0] = cells[u, 0]
            T[t, 1] = cells[u, 1]
            T[t, 2] = act[cells[u + 1, 0] - cells[u, 0] + 1, cells[u + 1, 1] - cells[u, 1] + 1]
            T[t, 3] = cells[u + 1, 0]
            T[t, 4] = cells[u + 1, 1]
            T[t, 5] = 1.0 if (cells[u + 1, 0] == goal[0] and cells[u + 1, 1] == goal[1]) else 0.0
            T[t, 6] = np.nan
            T[t, 7] = np.nan
            t += 1
    if clear:
        for u in range(cells.shape[0]):
            blocked[cells[u, 1], cells[u, 0]] = False
    return T


@njit
def lookup_rewards_packed(R, T):  # pragma: no cover - compiled
    """Column 6 of the packed rows from the table R (ny, nx, n_a); the pairs not yet known, each
    once, as rows (ix, iy, a) (their entries are marked pending, +inf)."""
    n = T.shape[0]
    miss = np.empty((n, 3), np.int64)
    k = 0
    for t in range(n):
        ix, iy, a = int(T[t, 0]), int(T[t, 1]), int(T[t, 2])
        v = R[iy, ix, a]
        if v != v:
            miss[k, 0] = ix
            miss[k, 1] = iy
            miss[k, 2] = a
            k += 1
            R[iy, ix, a] = np.inf
        T[t, 6] = v
    return miss[:k]


@njit
def store_rewards_packed(R, miss, values, T):  # pragma: no cover - compiled
    """Write the queried rewards into R, then fill the unknown entries of column 6 from R."""
    for k in range(miss.shape[0]):
        R[miss[k, 1], miss[k, 0], miss[k, 2]] = values[k]
    for t in range(T.shape[0]):
        v = T[t, 6]
        if not (v == v) or v == np.inf:
            T[t, 6] = R[int(T[t, 1]), int(T[t, 0]), int(T[t, 2])]


@njit
def new_chains(X, f, start, goal, t, s, seg, loc, origin, res, nx, ny, goal_cell, circles, rects, four,
               free_only, act, backward, blocked, clear, R, tabulate):  # pragma: no cover - compiled
    """The first half of :meth:`ChainCache.update` in one call, for the new individuals X (P, nd, 2)
    with costs f: their spline points (the cost model's :func:`batch_spline_samples`), the
    collision-free flags (cost equals length, :func:`polyline_lengths`), the chains of the
    selected paths (the free ones, or all without ``free_only``; :func:`path_chains`), their
    packed rows (:func:`pack_chains`, clearing ``blocked`` along them with ``clear``) and, with
    ``tabulate``, the rewards known to the table R with the pairs still to query
    (:func:`lookup_rewards_packed`). Returns ok (P,), sel, T, offsets, reached, miss."""
    P = X.shape[0]
    Q = np.empty((P, s.shape[0], 2))
    batch_spline_samples(X, start, goal, t, s, seg, loc, Q)
    L = polyline_lengths(Q)
    ok = np.empty(P, np.bool_)
    n = 0
    for p in range(P):
        ok[p] = L[p] == f[p]
        if ok[p] or not free_only:
            n += 1
    sel = np.empty(n, np.int64)
    k = 0
    for p in range(P):
        if ok[p] or not free_only:
            sel[k] = p
            k += 1
    if n == 0:
        return ok, sel, np.empty((0, N_COLS)), np.zeros(1, np.int64), np.zeros(0, np.bool_), np.empty((0, 3), np.int64)
    Qs = Q if n == P else Q[sel]
    cells, offsets, reached, _ = path_chains(Qs, origin, res, nx, ny, goal_cell, circles, rects, four, ok[sel])
    T = pack_chains(cells, offsets, act, goal_cell, backward, blocked, clear)
    if tabulate:
        miss = lookup_rewards_packed(R, T)
    else:
        miss = np.empty((0, 3), np.int64)
    return ok, sel, T, offsets, reached, miss


@njit
def update_chains(X, f, ids, known, free, count, start, goal, t, s, seg, loc, origin, res, nx, ny, goal_cell,
                  circles, rects, four, free_only, act, backward, blocked, clear, R, tabulate):  # pragma: no cover
    """The individuals of the population (X flat (N, 2 nd) or (N, nd, 2), costs f, ids) not in the
    cache yet (``known``), through :func:`new_chains`; their flags set (known, free, count 0).
    Returns their ids and new_chains' sel, T, offsets, reached, miss (empty when none is new)."""
    N = ids.size
    n = 0
    for i in range(N):
        if not known[ids[i]]:
            n += 1
    nd = X.shape[1] // 2 if X.ndim == 2 else X.shape[1]
    Xn = np.empty((n, nd, 2))
    fn = np.empty(n)
    nid = np.empty(n, np.int64)
    k = 0
    flat = X.reshape(N, 2 * nd)
    for i in range(N):
        if not known[ids[i]]:
            for j in range(2 * nd):
                Xn[k, j // 2, j % 2] = flat[i, j]
            fn[k] = f[i]
            nid[k] = ids[i]
            k += 1
    if n == 0:
        return (nid, np.empty(0, np.int64), np.empty((0, N_COLS)), np.zeros(1, np.int64), np.zeros(0, np.bool_),
                np.empty((0, 3), np.int64))
    ok, sel, T, offsets, reached, miss = new_chains(Xn, fn, start, goal, t, s, seg, loc, origin, res, nx, ny,
                                                    goal_cell, circles, rects, four, free_only, act, backward,
                                                    blocked, clear, R, tabulate)
    for k in range(n):
        free[nid[k]] = ok[k]
        known[nid[k]] = True
        count[nid[k]] = 0
    return nid, sel, T, offsets, reached, miss


@njit
def unstored_ids(ids, stored, stored_at, written, capacity, held):  # pragma: no cover - compiled
    """The ids whose chains go into the replay memory now, in population order: those never
    stored, and (``held``) those stored more than ``capacity`` writes before ``written``; each
    marked stored at ``written``. (The test is made for every id before any is marked.)"""
    go = np.empty(ids.size, np.bool_)
    n = 0
    for i in range(ids.size):
        k = ids[i]
        go[i] = (not stored[k]) or (held and written - stored_at[k] > capacity)
        if go[i]:
            n += 1
    new = np.empty(n, np.int64)
    j = 0
    for i in range(ids.size):
        if go[i]:
            new[j] = ids[i]
            j += 1
    for k in new:
        stored[k] = True
        stored_at[k] = written
    return new


@njit
def store_chains(T, offsets, reached, gamma, backward, pool, at, sid, start, count):  # pragma: no cover
    """The second half of :meth:`ChainCache.update`: the returns of the packed rows T
    (:func:`chain_returns`), the rows copied into ``pool`` from row ``at`` on, and the start and
    count of each chain's individual ``sid[p]``."""
    P = offsets.size - 1
    counts = np.empty(P, np.int64)
    for p in range(P):
        counts[p] = max(offsets[p + 1] - offsets[p] - 1, 0)
    chain_returns(T, counts, reached, gamma, backward)
    for u in range(T.shape[0]):
        for c in range(T.shape[1]):
            pool[at + u, c] = T[u, c]
    pos = at
    for p in range(P):
        start[sid[p]] = pos
        count[sid[p]] = counts[p]
        pos += counts[p]


@njit
def compact_pool(pool, live, start, count, out):  # pragma: no cover - compiled
    """The rows of the individuals ``live`` into ``out``, one after another, their starts updated;
    returns the rows used."""
    pos = 0
    for i in live:
        c = count[i]
        s0 = start[i]
        for u in range(c):
            for k in range(pool.shape[1]):
                out[pos + u, k] = pool[s0 + u, k]
        start[i] = pos
        pos += c
    return pos


@njit
def known_free_state(known, free, ids):  # pragma: no cover - compiled
    """-1 if an id lies beyond the cache's arrays; else 1 if an id already in the cache has a
    collision-free path, 0 if every id is in the cache and none has, -1 otherwise."""
    for i in ids:
        if i >= known.size:
            return -1
    all_known = True
    for i in ids:
        if known[i]:
            if free[i]:
                return 1
        else:
            all_known = False
    return 0 if all_known else -1


class ChainCache:
    """Cell-grain transitions of the population, kept per individual id (the learning RL part).

    For every individual that is new since the last call, :meth:`update`
    finds whether its path is collision free (its cost equals its length),
    computes its spline points and cell chain (:func:`path_chains`),
    the chain's transitions in the configured order (:func:`pack_chains`)
    and their rewards from the per-map reward table (:class:`RewardTable`),
    and widens the rollout's free cells by the chain's cells (every chain
    cell lies on a collision-free piece of a scored path). With
    ``free_only`` (the default) only collision-free paths give chains;
    otherwise a colliding path gives the chain of its collision-free prefix
    too.

    Storage: ids are the MODE core's increasing integers, so the per-id
    start, count and flag live in arrays indexed by id, and the transition
    rows (sx, sy, a, s2x, s2y, done, r, G: the return to the goal) in one append-only pool that is
    compacted when it holds mostly dead rows.
    """

    def __init__(self, world, cost_model, rewards, backward: bool, free_only: bool = True, gamma: float = 0.9):
        self.world = world
        self.cost_model = cost_model
        self.rewards = rewards
        self.backward = bool(backward)
        self.free_only = bool(free_only)
        self.gamma = float(gamma)
        self.four = world.n_actions == 4
        if world.n_actions not in (4, 8):
            raise ValueError(f"cell transitions need 4 or 8 actions (one cell step each), got {world.n_actions}")
        self.act = action_index(world.steps)
        self._no_mask = np.zeros((1, 1), np.bool_)
        self._circles = np.ascontiguousarray(cost_model.circles)
        self._rects = np.ascontiguousarray(cost_model.rects)
        self.known = np.zeros(1024, bool)
        self.free = np.zeros(1024, bool)
        self.start = np.zeros(1024, np.int64)
        self.count = np.zeros(1024, np.int64)
        self.pool = np.empty((4096, N_COLS))
        self.used = 0
        self.chains_built = 0

    def _grow_ids(self, top: int) -> None:
        n = len(self.known)
        if top < n:
            return
        m = max(2 * n, top + 1)
        for name in ("known", "free", "start", "count"):
            a = getattr(self, name)
            b = np.zeros(m, a.dtype)
            b[:n] = a
            setattr(self, name, b)

    def _reserve(self, k: int, ids: np.ndarray) -> int:
        """Room for ``k`` rows at the end of the pool, compacting it to the live ``ids`` when full
        (with room for several more updates, so that compactions stay rare); returns the first row."""
        if self.used + k > len(self.pool):
            live = ids[self.known[ids]]
            need = int(self.count[live].sum()) + k
            pool = np.empty((max(8 * need, 4096), N_COLS))
            self.used = int(compact_pool(self.pool, live, self.start, self.count, pool))
            self.known[:] = False
            self.known[live] = True
            self.pool = pool
        at = self.used
        self.used += k
        return at

    def update(self, X: np.ndarray, ids: np.ndarray, f: np.ndarray, blocked: np.ndarray | None) -> None:
        """Bring the cache to the population (X, ids) with costs f; clear ``blocked`` along new chains.

        A path is collision free when its cost equals its length (cost = L (1 + beta V), cost.md):
        the spline points are the ones its evaluation scored, and their length is summed in the
        cost kernel's order, so the test is exact (up to a violation so small that beta V does not
        change 1 + beta V in double precision, below about 1e-18). Two compiled calls
        (:func:`update_chains`, :func:`store_chains`) around the reward queries of pairs not yet in
        the table."""
        ids = np.asarray(ids, np.int64)
        if int(ids.max()) >= len(self.known):
            self._grow_ids(int(ids.max()))
        cm, w, rw = self.cost_model, self.world, self.rewards
        t, seg, loc = cm._grid(X.shape[1] // 2 + 2 if X.ndim == 2 else X.shape[1] + 2)
        nid, sel, packed, offsets, reached, miss = update_chains(
            np.ascontiguousarray(X, dtype=np.float64), np.asarray(f, float), ids, self.known, self.free, self.count,
            cm.start, cm.goal, t, cm._s, seg, loc, w.origin, w.res, w.nx, w.ny, w.goal, self._circles, self._rects,
            self.four, self.free_only, self.act, self.backward, blocked if blocked is not None else self._no_mask,
            blocked is not None, rw.R, rw.tabulate)
        if not sel.size:
            return
        rw.complete(packed, miss)
        at = self._reserve(len(packed), ids)
        store_chains(packed, offsets, reached, self.gamma, self.backward, self.pool, at, nid[sel],
                     self.start, self.count)
        self.chains_built += len(sel)

    def any_free(self, X: np.ndarray, ids: np.ndarray, f: np.ndarray, blocked: np.ndarray | None) -> bool:
        """Does the population (X, ids, costs f) hold a collision-free path? New individuals are
        brought into the cache only when the ones already known hold none."""
        ids = np.asarray(ids, np.int64)
        state = known_free_state(self.known, self.free, ids)
        if state >= 0:
            return bool(state)
        self.update(X, ids, f, blocked)
        return bool(self.free[ids].any())

    def q_updates(self, Q: np.ndarray, ids: np.ndarray, alpha: float, gamma: float) -> int:
        """Eq. (19) along the chains of ``ids`` in population order, on the table Q; returns the count."""
        return int(q_updates_pool(Q, self.pool, self.start[ids], self.count[ids], alpha, gamma))

    def gathered(self, ids: np.ndarray) -> np.ndarray:
        """The transition rows of the chains of ``ids``, in population order, (n, 7)."""
        return gather_rows(self.pool, self.start[ids], self.count[ids])

    def transitions(self, ids: np.ndarray, returns: bool = False):
        """(s, a, r, s2, done) of the chains of ``ids``, in population order; with ``returns`` also
        the discounted return from each transition to the goal along its chain (NaN for a chain
        that does not reach the goal)."""
        T = self.gathered(np.asarray(ids, np.int64))
        ii = T[:, :5].astype(np.int64)
        out = (ii[:, 0:2], ii[:, 2], T[:, 6].copy(), ii[:, 3:5], T[:, 5] != 0.0)
        return out + (T[:, 7].copy(),) if returns else out


@njit
def chain_returns(T, counts, reached, gamma, backward):  # pragma: no cover - compiled
    """Column 7 of the packed rows T: G_t = r_t + gamma * G_{t+1} along each chain, G = r at the
    transition into the goal (terminal); NaN for the chains that do not reach the goal.
    ``counts`` are the chains' transition counts, their rows in T one chain after another, in path
    order or (``backward``) from the goal end."""
    lo = 0
    for p in range(counts.size):
        k = counts[p]
        if not reached[p]:
            for j in range(k):
                T[lo + j, 7] = np.nan
        else:
            g = 0.0
            for j in range(k):
                u = lo + j if backward else lo + k - 1 - j     # from the goal end back to the start
                g = T[u, 6] + gamma * g if j > 0 else T[u, 6]
                T[u, 7] = g
        lo += k


@njit
def gather_rows(pool, start, count):  # pragma: no cover - compiled
    """pool[start[i]:start[i] + count[i]] for every i, one after another."""
    n = 0
    for i in range(start.size):
        n += count[i]
    out = np.empty((n, pool.shape[1]))
    t = 0
    for i in range(start.size):
        for u in range(start[i], start[i] + count[i]):
            for c in range(pool.shape[1]):
                out[t, c] = pool[u, c]
            t += 1
    return out


@njit
def q_updates_pool(Q, pool, start, count, alpha, gamma):  # pragma: no cover - compiled
    """Eq. (19) applied in order to the packed transition rows pool[start[i]:start[i] + count[i]]
    (sx, sy, a, s2x, s2y, done, r, G), i in order, read in place: the arithmetic of
    :func:`planners.qtable.q_updates`."""
    na = Q.shape[2]
    n = 0
    for i in range(start.size):
        for t in range(start[i], start[i] + count[i]):
            ix, iy, a = int(pool[t, 0]), int(pool[t, 1]), int(pool[t, 2])
            jx, jy = int(pool[t, 3]), int(pool[t, 4])
            fut = 0.0
            if pool[t, 5] == 0.0:
                fut = Q[jy, jx, 0]
                for b in range(1, na):
                    if Q[jy, jx, b] > fut:
                        fut = Q[jy, jx, b]
            q = Q[iy, ix, a]
            Q[iy, ix, a] = q + alpha * (pool[t, 6] + gamma * fut - q)
            n += 1
    return n


@njit
def pair_rewards(miss, steps, goal, origin, res, goal_xy, goal_reward, floor, circles, rects, geom, boxes, rx, ry,
                 beta, inv_nobst):  # pragma: no cover - compiled
    """:meth:`RewardTable._values` in one call, for a map problem's :class:`~rp2b.cost.CostModel`
    without charged queries: the rewards of the pairs ``miss`` (rows ix, iy, a) and the number of
    reward queries among them (the moves not into the goal cell). The same arithmetic in the same
    order: the cell centres origin + cell * res, the two-point segments scored by the cost
    model's :func:`~rp2b.kernels.batch_polyline_eval_bp`, -(|B - goal| + cost) (the norm's sum of
    squares, then its root) and the floor (a NaN stays NaN, as with ``np.maximum``)."""
    n = miss.shape[0]
    vals = np.full(n, goal_reward)
    mv = np.empty(n, np.int64)
    Q = np.empty((n, 2, 2))
    k = 0
    for i in range(n):
        cx = miss[i, 0] + steps[miss[i, 2], 0]
        cy = miss[i, 1] + steps[miss[i, 2], 1]
        if cx == goal[0] and cy == goal[1]:
            continue
        mv[k] = i
        Q[k, 0, 0] = origin[0] + float(miss[i, 0]) * res
        Q[k, 0, 1] = origin[1] + float(miss[i, 1]) * res
        Q[k, 1, 0] = origin[0] + float(cx) * res
        Q[k, 1, 1] = origin[1] + float(cy) * res
        k += 1
    if k == 0:
        return vals, 0
    cost = np.empty(k)
    length = np.empty(k)
    viol = np.empty(k)
    batch_polyline_eval_bp(Q[:k], circles, rects, geom, boxes, rx, ry, beta, inv_nobst, cost, length, viol)
    for j in range(k):
        dx = Q[j, 1, 0] - goal_xy[0]
        dy = Q[j, 1, 1] - goal_xy[1]
        v = -(math.sqrt(dx * dx + dy * dy) + cost[j])
        vals[mv[j]] = floor if v < floor else v
    return vals, k


class RewardTable:
    """Rewards of one-cell moves, tabulated per map: r(s, a) depends only on the cell and the action.

    r = max(-(|c(s') - goal| + c(s -> s')), floor) with c(s -> s') the path
    cost between the two cell centres (a reward query), ``goal_reward`` for
    a move into the goal cell. A (cell, action) pair is queried, and counted
    as a reward query, the first time it is used; later uses read the table.
    """

    def __init__(self, world, problem, tabulate: bool = True):
        self.world = world
        self.problem = problem
        self.tabulate = bool(tabulate)
        self.R = np.full((world.ny, world.nx, world.n_actions), np.nan)
        self.queried = 0

    def of(self, s, a) -> np.ndarray:
        """Rewards of the moves (cells s (n, 2), actions a (n,)); see :meth:`fill_packed`."""
        T = np.empty((len(a), 8))
        T[:, 0:2] = s
        T[:, 2] = a
        self.fill_packed(T)
        return T[:, 6].copy()

    def fill_packed(self, T: np.ndarray) -> None:
        """Column 6 (the reward) of packed transition rows (see :func:`pack_chains`; columns 0-2,
        the cell and the action, are read). Without ``tabulate`` every move is a reward query
        (as the literal reading's queries) and nothing is kept."""
        self.complete(T, lookup_rewards_packed(self.R, T) if self.tabulate else None)

    def complete(self, T: np.ndarray, miss) -> None:
        """The second half of :meth:`fill_packed`, after :func:`lookup_rewards_packed` has filled
        the known rewards and returned the pairs ``miss`` to query (None without ``tabulate``:
        every move is queried)."""
        if not self.tabulate:
            T[:, 6] = self._values(T[:, :3].astype(np.int64))
        elif len(miss):
            store_rewards_packed(self.R, miss, self._values(miss), T)

    def _values(self, miss) -> np.ndarray:
        """Rewards of the pairs ``miss`` (rows ix, iy, a): goal moves, or one reward query each
        (one compiled call, :func:`pair_rewards`, on a map problem whose queries are not charged)."""
        w = self.world
        p = self.problem
        if not p.charge_reward_queries and type(p.cost_model) is CostModel:
            cm = p.cost_model
            vals, k = pair_rewards(np.ascontiguousarray(miss, np.int64), w.steps, w.goal, w.origin, w.res,
                                   w.goal_xy, w.goal_reward, w.reward_floor, cm.circles, cm.rects, *cm._bp,
                                   cm.beta, cm.inv_nobst)
            p.reward_queries += k
            self.queried += k
            return vals
        return self._values_numpy(miss)

    def _values_numpy(self, miss) -> np.ndarray:
        """:meth:`_values` through the problem's ``segment_costs`` (any cost model; charged queries
        consume the budget and may end it part way)."""
        w = self.world
        c0 = miss[:, :2]
        c1 = c0 + w.steps[miss[:, 2]]
        at_goal = (c1[:, 0] == w.goal[0]) & (c1[:, 1] == w.goal[1])
        vals = np.full(len(miss), w.goal_reward)
        mv = ~at_goal
        if mv.any():
            A, B = w.centers(c0[mv]), w.centers(c1[mv])
            before = self.problem.reward_queries
            try:
                seg = self.problem.segment_costs(A, B)
            finally:   # a charged query may run out of budget part way: count what was charged
                self.queried += self.problem.reward_queries - before
            vals[mv] = np.maximum(-(np.linalg.norm(B - w.goal_xy, axis=1) + seg), w.reward_floor)
        return vals
