"""The Q-learning part of QSMODE (Reda et al. 2025, Sections 5.3.1-5.3.7).

States are the cells of the occupancy grid ``rp2b.grid.rasterize(map, res)``
(134 x 134 for [-10, 10]^2 at 0.15), cell of a point = round((p - origin)/res).
Actions are the n_a headings theta_i = i * 360 / n_a (Eq. 15), applied as one
cell step (round(cos theta), round(sin theta)): the 8-neighbourhood for
n_a = 8, the 4-neighbourhood for n_a = 4.

Reward (Eq. 16-18): r(s, a) = -(d(s', goal) + c(s -> s')), c the path cost of
the two-point path between the cell centres (a reward query through
``problem.segment_costs``, batched); +``goal_reward`` on reaching the goal
cell; ``refused_reward`` for leaving the grid or entering an occupied cell
(the move is refused, s' = s); clipped below at ``reward_floor``.

:class:`GridWorld` holds the grid and the transition rules,
:class:`QTable` the Q-learning rule (Eq. 19). The sequential parts (the Q
updates along a rollout, which depend on each other, and the greedy rollout
of Algorithm 3) are numba-compiled loops; the reward queries of a whole RL
phase are one ``segment_costs`` call.
"""
from __future__ import annotations

import numba
import numpy as np

from rp2b.grid import rasterize, round_half_away_scalar
from rp2b.maps import Map

__all__ = ["GridWorld", "QTable", "q_updates", "step", "greedy_rollout", "greedy_rollout_fresh", "greedy_rollout_net", "encode_point", "action_steps", "resample_cells",
           "path_pairs", "fill_rewards", "gather_cached", "scatter_rows", "valid_transitions"]


def action_steps(n_actions: int) -> tuple[np.ndarray, np.ndarray]:
    """(angles, integer cell steps) of the n_a actions theta_i = i*360/n_a, i = 1..n_a."""
    theta = np.arange(1, n_actions + 1) * (2 * np.pi / n_actions)
    steps = np.stack([np.rint(np.cos(theta)), np.rint(np.sin(theta))], axis=1).astype(np.int64)
    if np.any(np.all(steps == 0, axis=1)):
        raise ValueError(f"n_actions={n_actions}: some action rounds to a zero cell step")
    return theta, steps


@numba.njit(cache=True)
def q_updates(Q, s, a, r, s2, done, alpha, gamma):  # pragma: no cover - compiled
    """Eq. (19) applied sequentially to the transitions (s, a, r, s2, done).

    Q has shape (ny, nx, n_a); s, s2 are (n, 2) cells (ix, iy). A terminal
    transition (goal reached) has no bootstrap term.
    """
    na = Q.shape[2]
    for t in range(s.shape[0]):
        ix, iy = s[t, 0], s[t, 1]
        jx, jy = s2[t, 0], s2[t, 1]
        fut = 0.0
        if not done[t]:
            fut = Q[jy, jx, 0]
            for b in range(1, na):
                if Q[jy, jx, b] > fut:
                    fut = Q[jy, jx, b]
        q = Q[iy, ix, a[t]]
        Q[iy, ix, a[t]] = q + alpha * (r[t] + gamma * fut - q)


#: outcome of one cell step (:func:`step`)
MOVED, REFUSED, AT_GOAL = 0, 1, 2


@numba.njit(cache=True)
def step(cx, cy, a, steps, goal, occ):  # pragma: no cover - compiled
    """One step of action ``a`` from cell (cx, cy): the new cell and the outcome.

    Reaching the goal cell is AT_GOAL; leaving the grid or entering an
    occupied cell is REFUSED and leaves the cell unchanged; anything else is
    MOVED.
    """
    ny, nx = occ.shape
    jx = cx + steps[a, 0]
    jy = cy + steps[a, 1]
    if jx == goal[0] and jy == goal[1]:
        return jx, jy, AT_GOAL
    if jx < 0 or jx >= nx or jy < 0 or jy >= ny or occ[jy, jx]:
        return cx, cy, REFUSED
    return jx, jy, MOVED


@numba.njit(cache=True)
def greedy_rollout(Q, occ, start, goal, steps, max_steps):  # pragma: no cover - compiled
    """Algorithm 3: argmax-Q moves from ``start`` for at most ``max_steps`` steps.

    A refused move (off the grid or into an occupied cell) leaves the state
    unchanged. Returns (cells visited after the start, excluding the goal;
    count; reached goal).
    """
    na = Q.shape[2]
    out = np.empty((max_steps, 2), np.int64)
    cx, cy = start[0], start[1]
    n = 0
    for _ in range(max_steps):
        best = 0
        bv = Q[cy, cx, 0]
        for b in range(1, na):
            if Q[cy, cx, b] > bv:
                bv = Q[cy, cx, b]
                best = b
        cx, cy, outcome = step(cx, cy, best, steps, goal, occ)
        if outcome == AT_GOAL:
            return out, n, True
        if outcome == REFUSED:
            continue
        out[n, 0] = cx
        out[n, 1] = cy
        n += 1
    return out, n, False


@numba.njit(cache=True)
def _fresh_action(q, cx, cy, steps, goal, blocked, seen, stamp):  # pragma: no cover - compiled
    """The best-valued action from (cx, cy) whose cell is on the grid, not blocked and not seen
    in this rollout (``seen[iy, ix] == stamp``); -1 when there is none. Ties go to the lowest index."""
    ny, nx = blocked.shape
    na = q.shape[0]
    best = -1
    bv = 0.0
    for b in range(na):
        jx = cx + steps[b, 0]
        jy = cy + steps[b, 1]
        if jx < 0 or jx >= nx or jy < 0 or jy >= ny:
            continue
        if not (jx == goal[0] and jy == goal[1]):
            if blocked[jy, jx] or seen[jy, jx] == stamp:
                continue
        if best < 0 or q[b] > bv:
            best = b
            bv = q[b]
    return best


@numba.njit(cache=True)
def greedy_rollout_fresh(Q, blocked, start, goal, steps, max_steps, seen, stamp):  # pragma: no cover
    """Algorithm 3 without re-entering a visited cell: at every step the best-valued action
    whose cell is free and new; the rollout fails when no such action is left (or after
    ``max_steps`` steps). ``seen`` (ny, nx) int64 is scratch marked with ``stamp``, which the
    caller makes new for every rollout. Same return contract as :func:`greedy_rollout`."""
    out = np.empty((max_steps, 2), np.int64)
    cx, cy = start[0], start[1]
    seen[cy, cx] = stamp
    n = 0
    for _ in range(max_steps):
        b = _fresh_action(Q[cy, cx], cx, cy, steps, goal, blocked, seen, stamp)
        if b < 0:
            return out, n, False
        cx += steps[b, 0]
        cy += steps[b, 1]
        if cx == goal[0] and cy == goal[1]:
            return out, n, True
        seen[cy, cx] = stamp
        out[n, 0] = cx
        out[n, 1] = cy
        n += 1
    return out, n, False


@numba.njit(cache=True)
def encode_point(x0, x1, n_freq, out):  # pragma: no cover - compiled
    """Network input of a point scaled to [-1, 1]^2: (x0, x1) followed, for k = 1..n_freq, by
    sin(pi k x0), cos(pi k x0), sin(pi k x1), cos(pi k x1) (the ``fourier`` encoding)."""
    out[0] = x0
    out[1] = x1
    for k in range(1, n_freq + 1):
        j = 2 + 4 * (k - 1)
        out[j] = np.sin(np.pi * k * x0)
        out[j + 1] = np.cos(np.pi * k * x0)
        out[j + 2] = np.sin(np.pi * k * x1)
        out[j + 3] = np.cos(np.pi * k * x1)


@numba.njit(cache=True, inline="always")
def dense_skip(WT, b, x, out):  # pragma: no cover - compiled
    """out = b + W x for a dense layer given as its transpose WT (inputs x outputs): each output
    adds its inputs in index order, the inner loop running over the outputs; inputs equal to 0
    (inactive ReLU units) are skipped, since their +-0 terms leave every nonzero sum unchanged.
    The same bits as the row-major dot products."""
    for j in range(out.size):
        out[j] = float(b[j])
    for i in range(x.size):
        xi = x[i]
        if xi != 0.0:
            for j in range(out.size):
                out[j] += xi * WT[i, j]


@numba.njit(cache=True, inline="always")
def relu(v):  # pragma: no cover - compiled
    """max(v, 0) in place (NaN and -0.0 become +0.0)."""
    for j in range(v.size):
        if not v[j] > 0.0:
            v[j] = 0.0


@numba.njit(cache=True)
def greedy_rollout_net(W1, b1, W2, b2, W3, b3, lo, span, origin, res, blocked, start, goal, steps,
                       max_steps, n_freq, cell_input, fresh, seen, stamp, known, q_untried, base):  # pragma: no cover
    """Algorithm 3 on a two-hidden-layer ReLU network, evaluated at the visited cells.

    Input: with ``cell_input`` the cell itself (one-hot: the first layer is the row
    ``W1[iy * nx + ix]`` of a per-cell table of shape (ny * nx, NH1)); otherwise the
    cell centre scaled to [-1, 1] with ``n_freq`` Fourier frequencies
    (:func:`encode_point`; 0 = the plain (x, y) input) and W1 of shape (NH1, inputs).
    With ``fresh`` the rollout never re-enters a cell (:func:`greedy_rollout_fresh`);
    otherwise a refused move keeps the state (:func:`greedy_rollout`). ``known`` (ny * nx, n_a),
    if it has rows, marks the actions taken from each cell in training: the others are valued
    ``q_untried`` (the pessimistic start) instead of the network's output. ``base`` (ny * nx, n_a),
    if it has rows, is added to the outputs (the network's baseline). Same return contract.
    """
    na = W3.shape[0]
    nx = blocked.shape[1]
    use_known = known.shape[0] > 0
    use_base = base.shape[0] > 0
    nh1 = b1.shape[0]
    nh2 = W2.shape[0]
    W2T = np.ascontiguousarray(W2.T).astype(np.float64)   # exact: float32 -> float64
    W3T = np.ascontiguousarray(W3.T).astype(np.float64)
    out = np.empty((max_steps, 2), np.int64)
    cx, cy = start[0], start[1]
    inp = np.empty(2 + 4 * n_freq)
    h1 = np.empty(nh1)
    h2 = np.empty(nh2)
    q = np.empty(na)
    if fresh:
        seen[cy, cx] = stamp
    n = 0
    for _ in range(max_steps):
        row = cy * nx + cx
        any_known = not use_known
        if use_known:
            for b in range(na):
                if known[row, b]:
                    any_known = True
                    break
        if not any_known:          # every action untried: all valued q_untried, no forward pass
            for b in range(na):
                q[b] = q_untried
        else:
            if cell_input:
                for j in range(nh1):
                    v = float(W1[row, j]) + float(b1[j])
                    h1[j] = v if v > 0.0 else 0.0
            else:
                encode_point(2.0 * (origin[0] + cx * res - lo[0]) / span[0] - 1.0,
                             2.0 * (origin[1] + cy * res - lo[1]) / span[1] - 1.0, n_freq, inp)
                for j in range(nh1):
                    v = float(b1[j])
                    for i in range(W1.shape[1]):
                        v += inp[i] * float(W1[j, i])
                    h1[j] = v if v > 0.0 else 0.0
            dense_skip(W2T, b2, h1, h2)
            relu(h2)
            dense_skip(W3T, b3, h2, q)
            if use_base:
                for b in range(na):
                    q[b] += base[row, b]
            if use_known:
                for b in range(na):
                    if not known[row, b]:
                        q[b] = q_untried
        if fresh:
            b = _fresh_action(q, cx, cy, steps, goal, blocked, seen, stamp)
            if b < 0:
                return out, n, False
            cx += steps[b, 0]
            cy += steps[b, 1]
            if cx == goal[0] and cy == goal[1]:
                return out, n, True
            seen[cy, cx] = stamp
        else:
            best = 0
            for b in range(1, na):
                if q[b] > q[best]:
                    best = b
            cx, cy, outcome = step(cx, cy, best, steps, goal, blocked)
            if outcome == AT_GOAL:
                return out, n, True
            if outcome == REFUSED:
                continue
        out[n, 0] = cx
        out[n, 1] = cy
        n += 1
    return out, n, False


@numba.njit(cache=True)
def random_walk(occ, start, goal, steps, actions):  # pragma: no cover - compiled
    """Mode 1 transitions: from ``start`` take the given actions (one per step).

    Returns s, s2 (n, 2), kind (n,) with 0 = a normal move, 1 = refused,
    2 = goal reached (the walk stops there), and the number n of steps taken.
    The walk does not depend on Q, so it is computed before any update and
    the rewards of all its moves are queried in one batch.
    """
    m = actions.shape[0]
    s = np.empty((m, 2), np.int64)
    s2 = np.empty((m, 2), np.int64)
    kind = np.zeros(m, np.int64)
    cx, cy = start[0], start[1]
    for t in range(m):
        s[t, 0] = cx
        s[t, 1] = cy
        cx, cy, outcome = step(cx, cy, actions[t], steps, goal, occ)
        s2[t, 0] = cx
        s2[t, 1] = cy
        kind[t] = outcome
        if outcome == AT_GOAL:
            return s, s2, kind, t + 1
    return s, s2, kind, m


# ---------------------------------------------------------------------- Mode 2 kernels
#: columns of a packed Mode-2 transition row (float64; cells and flags are exact small integers)
T_SX, T_SY, T_A, T_R, T_S2X, T_S2Y, T_DONE, T_VALID = range(8)
T_COLS = 8


@numba.njit(cache=True)
def _cell(p, o, res, n):  # pragma: no cover - compiled
    """Cell index of coordinate p: MATLAB round((p - o) / res), clipped to [0, n - 1]."""
    c = int(round_half_away_scalar((p - o) / res))
    if c < 0:
        c = 0
    elif c > n - 1:
        c = n - 1
    return c


@numba.njit(cache=True)
def path_pairs(X, origin, res, nx, ny, start, goal, occ):  # pragma: no cover - compiled
    """Consecutive cell pairs of the paths [start, w_1..w_nd, goal], rows of X = (x1, y1, ...).

    Returns T (P, K, 8) packed rows with the cells s, s' (s' = s for a refused
    move), done and valid filled in (action and reward left for the caller),
    D (P*K, 2) the centre differences c(s') - c(s) before refusal (for the
    heading of Eq. 23), kind (P*K,) 0 = move, 1 = refused (occupied s' other
    than the goal), 2 = goal, and the flat indices of the valid moves (the
    reward queries), in row order.
    """
    P = X.shape[0]
    nd = X.shape[1] // 2
    K = nd + 1
    T = np.zeros((P, K, T_COLS))
    D = np.empty((P * K, 2))
    kind = np.empty(P * K, np.int64)
    moves = np.empty(P * K, np.int64)
    n_moves = 0
    for p in range(P):
        cx, cy = start[0], start[1]
        for k in range(K):
            if k < nd:
                jx = _cell(X[p, 2 * k], origin[0], res, nx)
                jy = _cell(X[p, 2 * k + 1], origin[1], res, ny)
            else:
                jx, jy = goal[0], goal[1]
            t = p * K + k
            D[t, 0] = (origin[0] + jx * res) - (origin[0] + cx * res)
            D[t, 1] = (origin[1] + jy * res) - (origin[1] + cy * res)
            valid = jx != cx or jy != cy
            at_goal = jx == goal[0] and jy == goal[1]
            occupied = occ[jy, jx] and not at_goal
            kd = 2 if at_goal else (1 if occupied else 0)
            kind[t] = kd
            T[p, k, T_SX] = cx
            T[p, k, T_SY] = cy
            if occupied:
                T[p, k, T_S2X] = cx
                T[p, k, T_S2Y] = cy
            else:
                T[p, k, T_S2X] = jx
                T[p, k, T_S2Y] = jy
            T[p, k, T_DONE] = 1.0 if at_goal else 0.0
            T[p, k, T_VALID] = 1.0 if valid else 0.0
            if valid and kd == 0:
                moves[n_moves] = t
                n_moves += 1
            cx, cy = jx, jy
    return T, D, kind, moves[:n_moves]


@numba.njit(cache=True)
def fill_rewards(T, kind, actions, moves, seg, origin, res, goal_xy, goal_reward, refused,
                 floor):  # pragma: no cover - compiled
    """Actions and rewards into the packed rows T (P, K, 8) (Eqs. 16-18).

    A valid move gets max(-(|c(s') - goal| + seg), floor), seg its reward
    query; a refused move max(refused, floor); reaching the goal
    ``goal_reward``; a pair within one cell (not a transition) 0.
    """
    P, K = T.shape[0], T.shape[1]
    r_ref = refused if refused > floor else floor
    for t in range(P * K):
        p, k = t // K, t % K
        T[p, k, T_A] = actions[t]
        if T[p, k, T_VALID] == 0.0:
            T[p, k, T_R] = 0.0
        elif kind[t] == 1:
            T[p, k, T_R] = r_ref
        elif kind[t] == 2:
            T[p, k, T_R] = goal_reward
    for m in range(moves.size):
        t = moves[m]
        p, k = t // K, t % K
        bx = origin[0] + T[p, k, T_S2X] * res - goal_xy[0]
        by = origin[1] + T[p, k, T_S2Y] * res - goal_xy[1]
        r = -(np.sqrt(bx * bx + by * by) + seg[m])
        T[p, k, T_R] = r if r > floor or r != r else floor


@numba.njit(cache=True)
def gather_cached(ids, cache_ids, cache_T, K):  # pragma: no cover - compiled
    """Rows of the cache (ids sorted ascending) for the individuals ``ids``.

    Returns T (P, K, 8) with the cached rows filled in and the positions of
    the individuals not in the cache (to be computed).
    """
    P = ids.size
    T = np.zeros((P, K, T_COLS))
    miss = np.empty(P, np.int64)
    n_miss = 0
    C = cache_ids.size
    for i in range(P):
        j = np.searchsorted(cache_ids, ids[i])
        if j < C and cache_ids[j] == ids[i]:
            for k in range(K):
                for c in range(T_COLS):
                    T[i, k, c] = cache_T[j, k, c]
        else:
            miss[n_miss] = i
            n_miss += 1
    return T, miss[:n_miss]


@numba.njit(cache=True)
def scatter_rows(T, rows, new):  # pragma: no cover - compiled
    """T[rows[i]] = new[i]."""
    K = T.shape[1]
    for i in range(rows.size):
        for k in range(K):
            for c in range(T_COLS):
                T[rows[i], k, c] = new[i, k, c]


@numba.njit(cache=True)
def valid_transitions(T):  # pragma: no cover - compiled
    """The valid transitions of the packed rows, in population then pair order:
    s (n, 2), a (n,), r (n,), s' (n, 2), done (n,)."""
    P, K = T.shape[0], T.shape[1]
    n = 0
    for p in range(P):
        for k in range(K):
            if T[p, k, T_VALID] != 0.0:
                n += 1
    s = np.empty((n, 2), np.int64)
    s2 = np.empty((n, 2), np.int64)
    a = np.empty(n, np.int64)
    r = np.empty(n)
    done = np.empty(n, np.bool_)
    i = 0
    for p in range(P):
        for k in range(K):
            if T[p, k, T_VALID] != 0.0:
                s[i, 0] = int(T[p, k, T_SX])
                s[i, 1] = int(T[p, k, T_SY])
                a[i] = int(T[p, k, T_A])
                r[i] = T[p, k, T_R]
                s2[i, 0] = int(T[p, k, T_S2X])
                s2[i, 1] = int(T[p, k, T_S2Y])
                done[i] = T[p, k, T_DONE] != 0.0
                i += 1
    return s, a, r, s2, done


@numba.njit(cache=True)
def _interp_cells(cells, n, origin, res, u):  # pragma: no cover - compiled
    """Centres of cells[:n] interpolated at the visit positions u (np.interp's arithmetic on the
    grid 0..n-1: slope (p[j+1] - p[j]) / 1, value slope * (u - j) + p[j], the last point exact)."""
    out = np.empty((u.size, 2))
    for i in range(u.size):
        x = u[i]
        if x >= n - 1:
            for c in range(2):
                out[i, c] = origin[c] + cells[n - 1, c] * res
            continue
        j = int(np.floor(x))
        for c in range(2):
            p0 = origin[c] + cells[j, c] * res
            p1 = origin[c] + cells[j + 1, c] * res
            out[i, c] = (p1 - p0) / 1.0 * (x - j) + p0
    return out


@numba.njit(cache=True)
def _visit_positions(n, nd):  # pragma: no cover - compiled
    """np.linspace(0.0, n - 1, nd), the same arithmetic: k * ((n - 1) / (nd - 1)) + 0.0, the last
    value exactly n - 1 (nd = 1: [0.0]); n >= 2."""
    u = np.empty(nd)
    if nd == 1:
        u[0] = 0.0
        return u
    stop = float(n - 1)
    step = stop / (nd - 1)
    for k in range(nd):
        u[k] = float(k) * step + 0.0
    u[nd - 1] = stop
    return u


@numba.njit(cache=True)
def resample_visits(cells, n, origin, res, nd):  # pragma: no cover - compiled
    """nd waypoints along the centres of the n >= 2 visited cells: :func:`resample_cells`'s
    np.linspace and np.interp arithmetic in one compiled call."""
    return _interp_cells(cells, n, origin, res, _visit_positions(n, nd))


def resample_cells(points: np.ndarray, nd: int, fallback: np.ndarray) -> np.ndarray:
    """nd waypoints by linear interpolation along the visit order of ``points`` (K, 2)."""
    K = len(points)
    if K == 0:
        return fallback.copy()
    if K == 1:
        return np.repeat(points, nd, axis=0)
    u = np.linspace(0.0, K - 1, nd)
    k = np.arange(K)
    return np.stack([np.interp(u, k, points[:, 0]), np.interp(u, k, points[:, 1])], axis=1)


class GridWorld:
    """Grid, actions and reward of the RL part on one map (see module docstring)."""

    def __init__(self, m: Map, resolution: float, n_actions: int, goal_reward: float,
                 refused_reward: float, reward_floor: float):
        self.map = m
        self.grid = rasterize(m, resolution)
        self.occ = self.grid.occupied()
        self.ny, self.nx = self.occ.shape
        self.n_actions = int(n_actions)
        self.theta, self.steps = action_steps(self.n_actions)
        self.start = self._clip(self.grid.cell_of(m.start))[0]
        self.goal = self._clip(self.grid.cell_of(m.goal))[0]
        self.origin = np.asarray(self.grid.origin, float)
        self.res = float(self.grid.resolution)
        self.goal_xy = np.asarray(m.goal, float)
        self.goal_reward = float(goal_reward)
        self.refused_reward = float(refused_reward)
        self.reward_floor = float(reward_floor)
        self._problem = None

    def bind(self, problem) -> None:
        """The problem whose ``segment_costs`` answers the reward queries."""
        self._problem = problem

    def _clip(self, cells: np.ndarray) -> np.ndarray:
        c = np.asarray(cells, np.int64).reshape(-1, 2).copy()
        np.clip(c[:, 0], 0, self.nx - 1, out=c[:, 0])
        np.clip(c[:, 1], 0, self.ny - 1, out=c[:, 1])
        return c

    def cells(self, points: np.ndarray) -> np.ndarray:
        return self._clip(self.grid.cell_of(points))

    def centers(self, cells: np.ndarray) -> np.ndarray:
        return self.origin + np.asarray(cells, float) * self.res

    def nearest_action(self, ds: np.ndarray) -> np.ndarray:
        """Action nearest to the heading atan2(dy, dx) of each row of ds (Eq. 23)."""
        ang = np.arctan2(ds[:, 1], ds[:, 0])
        i = np.rint(ang * (self.n_actions / (2 * np.pi))).astype(np.int64)  # theta_i = i * 2pi / n_a
        return (i - 1) % self.n_actions                                      # action index i - 1

    def move_rewards(self, problem, s: np.ndarray, s2: np.ndarray) -> np.ndarray:
        """-(d(s', goal) + c(s -> s')) for normal moves (one batched reward query)."""
        if len(s) == 0:
            return np.empty(0)
        a, b = self.centers(s), self.centers(s2)
        seg = problem.segment_costs(a, b)
        r = -(np.linalg.norm(b - self.goal_xy, axis=1) + seg)
        return np.maximum(r, self.reward_floor)

    def rewards(self, problem, s: np.ndarray, s2: np.ndarray, kind: np.ndarray) -> np.ndarray:
        """Rewards of transitions with kinds 0 (move), 1 (refused), 2 (goal)."""
        r = np.empty(len(s))
        mv = kind == 0
        r[mv] = self.move_rewards(problem, s[mv], s2[mv])
        r[kind == 1] = max(self.refused_reward, self.reward_floor)
        r[kind == 2] = self.goal_reward
        return r

    def mode1(self, problem, rng: np.random.Generator, c1_max: int, blocked: np.ndarray | None = None,
              table=None):
        """Mode 1 transitions (s, a, r, s2, done): C1_max random actions from the start.

        ``blocked`` replaces the occupancy grid as the cells a move may not
        enter; ``table`` (a :class:`~planners._cell_chains.RewardTable`)
        answers the rewards of the moves instead of fresh reward queries.
        """
        acts = rng.integers(self.n_actions, size=int(c1_max))
        s, s2, kind, n = random_walk(self.occ if blocked is None else blocked, self.start, self.goal,
                                     self.steps, acts)
        s, s2, kind, acts = s[:n], s2[:n], kind[:n], acts[:n]
        if table is None:
            r = self.rewards(problem, s, s2, kind)
        else:
            r = np.empty(len(s))
            mv = kind != 1
            r[mv] = table.of(s[mv], acts[mv])
            r[kind == 1] = max(self.refused_reward, self.reward_floor)
        return s, acts, r, s2, kind == 2

    def packed_transitions(self, X: np.ndarray) -> np.ndarray:
        """Mode 2 transitions of the paths X (P, 2*nd) as packed rows T (P, nd + 1, 8).

        For each path [start, w1..wnd, goal] and each pair of consecutive
        points: s = cell(w_i), s' = cell(w_{i+1}), a = the action nearest to
        the heading atan2(dy, dx) (Eq. 23). Pairs within one cell are not
        transitions (``valid`` 0); an occupied s' other than the goal is a
        refused move (s' = s). The rewards of all moves are one batched
        reward query. Columns: see ``T_SX`` .. ``T_VALID``.
        """
        X = np.ascontiguousarray(X, dtype=float)
        T, D, kind, moves = path_pairs(X, self.origin, self.res, self.nx, self.ny, self.start,
                                       self.goal, self.occ)
        actions = self.nearest_action(D)       # arctan2 stays numpy's
        if moves.size:
            flatT = T.reshape(-1, T_COLS)
            A = self.centers(flatT[moves][:, [T_SX, T_SY]])
            B = self.centers(flatT[moves][:, [T_S2X, T_S2Y]])
            seg = np.ascontiguousarray(self._problem.segment_costs(A, B), dtype=float)
        else:
            seg = np.empty(0)
        fill_rewards(T, kind, actions, moves, seg, self.origin, self.res, self.goal_xy,
                     self.goal_reward, self.refused_reward, self.reward_floor)
        return T

    def path_transitions(self, X: np.ndarray):
        """:meth:`packed_transitions` unpacked: s, a, r, s2, done, valid, each (P, nd + 1[, 2])."""
        T = self.packed_transitions(X)
        return (T[..., [T_SX, T_SY]].astype(np.int64), T[..., T_A].astype(np.int64), T[..., T_R].copy(),
                T[..., [T_S2X, T_S2Y]].astype(np.int64), T[..., T_DONE] != 0, T[..., T_VALID] != 0)

    def rollout_waypoints(self, table: np.ndarray, nd: int, c2_max: int, blocked: np.ndarray | None = None,
                          fresh: bool = False) -> tuple[np.ndarray | None, int]:
        """Algorithm 3 on a (ny, nx, n_a) table: nd waypoints, or None if the goal was not reached.

        ``blocked`` replaces the occupancy grid as the cells a move may not
        enter; ``fresh`` never re-enters a visited cell (:func:`greedy_rollout_fresh`).
        """
        occ = self.occ if blocked is None else blocked
        if fresh:
            out, n, ok = greedy_rollout_fresh(table, occ, self.start, self.goal, self.steps, int(c2_max),
                                              *self.fresh_stamp())
        else:
            out, n, ok = greedy_rollout(table, occ, self.start, self.goal, self.steps, int(c2_max))
        return self.waypoints_of(out, n, ok, nd)

    def fresh_stamp(self) -> tuple[np.ndarray, int]:
        """The visited-cell scratch of :func:`greedy_rollout_fresh` and a new stamp for it."""
        if not hasattr(self, "_seen"):
            self._seen = np.zeros((self.ny, self.nx), np.int64)
            self._stamp = 0
        self._stamp += 1
        return self._seen, self._stamp

    def waypoints_of(self, out: np.ndarray, n: int, ok: bool, nd: int) -> tuple[np.ndarray | None, int]:
        """nd waypoints resampled from the n visited cells (:func:`resample_cells`, compiled)."""
        if not ok:
            return None, n
        if n == 0:
            return self.map.straight_line(nd), n
        if n == 1:
            return np.repeat(self.centers(out[:1]), nd, axis=0), n
        return resample_visits(out, n, self.origin, self.res, nd), n


class QTable:
    """The Q-table of QSMODE, shape (ny, nx, n_a), every entry initialised to ``q0`` (default 0)."""

    def __init__(self, world: GridWorld, alpha: float, gamma: float, q0: float = 0.0):
        self.world = world
        self.alpha, self.gamma = float(alpha), float(gamma)
        self.Q = np.full((world.ny, world.nx, world.n_actions), float(q0))
        self.updates = 0

    def update(self, s, a, r, s2, done) -> None:
        if len(s) == 0:
            return
        q_updates(self.Q, np.ascontiguousarray(s, np.int64), np.ascontiguousarray(a, np.int64),
                  np.ascontiguousarray(r, np.float64), np.ascontiguousarray(s2, np.int64),
                  np.ascontiguousarray(done, np.bool_), self.alpha, self.gamma)
        self.updates += len(s)

    def table(self) -> np.ndarray:
        return self.Q

    # warm start ---------------------------------------------------------------
    def save(self, path: str) -> None:
        w = self.world
        with open(path, "wb") as fh:  # keep the exact file name (no added .npz)
            np.savez_compressed(fh, kind=np.array("qtable"), q=self.Q, origin=w.origin,
                                resolution=np.array(w.res), n_actions=np.array(w.n_actions),
                                map_id=np.array(w.map.id))

    def load(self, path: str) -> None:
        d = np.load(path, allow_pickle=False)
        if str(d["kind"]) != "qtable":
            raise ValueError(f"{path}: not a QSMODE Q-table file")
        q = d["q"]
        if q.shape != self.Q.shape:
            raise ValueError(f"{path}: Q-table shape {q.shape} does not match this run's {self.Q.shape}")
        if abs(float(d["resolution"]) - self.world.res) > 1e-12:
            raise ValueError(f"{path}: grid resolution {float(d['resolution'])} != {self.world.res}")
        self.Q[...] = q
