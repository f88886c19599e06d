"""The grid world of QSMODE's Q-learning (Reda et al. 2025, Sections 5.3.1-5.3.7).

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

:class:`GridWorld` holds the grid and the transition rules: Mode 1's random
walks, Mode 2's transitions between a candidate's waypoints (packed rows, the
compiled kernels below) and their rewards, and the resampling of a rollout's
cells to nd waypoints. The Q-learning rule is :mod:`planners.qtable`, the
greedy rollout (Algorithm 3) :mod:`planners.rollout`.
"""
from __future__ import annotations

import numpy as np

from rp2b.compiled import njit
from rp2b.grid import rasterize, round_half_away_scalar
from rp2b.maps import Map

from .rollout import AT_GOAL, greedy_rollout, greedy_rollout_fresh, step

__all__ = ["GridWorld", "action_steps", "random_walk", "cell_index", "resample_cells", "path_pairs",
           "fill_rewards", "gather_cached", "scatter_rows", "valid_transitions", "T_COLS"]


def action_steps(n_actions: int) -> tuple[np.ndarray, np.ndarray]:
    """(angles, integer cell steps) of the n_a actions theta_i = i*360/n_a, i = 1..n_a."""
    theta = np.arange(1, n_actions + 1) * (2 * np.pi / n_actions)
    steps = np.stack([np.rint(np.cos(theta)), np.rint(np.sin(theta))], axis=1).astype(np.int64)
    if np.any(np.all(steps == 0, axis=1)):
        raise ValueError(f"n_actions={n_actions}: some action rounds to a zero cell step")
    return theta, steps


@njit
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


@njit
def cell_index(p, o, res, n):  # pragma: no cover - compiled
    """Cell index of coordinate p: MATLAB round((p - o) / res), clipped to [0, n - 1]."""
    c = int(round_half_away_scalar((p - o) / res))
    if c < 0:
        c = 0
    elif c > n - 1:
        c = n - 1
    return c


@njit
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
                jx = cell_index(X[p, 2 * k], origin[0], res, nx)
                jy = cell_index(X[p, 2 * k + 1], origin[1], res, ny)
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


@njit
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


@njit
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


@njit
def scatter_rows(T, rows, new):  # pragma: no cover - compiled
    """T[rows[i]] = new[i]."""
    K = T.shape[1]
    for i in range(rows.size):
        for k in range(K):
            for c in range(T_COLS):
                T[rows[i], k, c] = new[i, k, c]


@njit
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


@njit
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


@njit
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


@njit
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
