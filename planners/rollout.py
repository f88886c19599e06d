"""The greedy rollout of Algorithm 3 (Reda et al. 2025), compiled, with the grid world's move
(:func:`step`: one cell step, refused off the grid or into a blocked cell): on a Q-table
(:func:`greedy_rollout`, a refused move keeps the state; :func:`greedy_rollout_fresh`, the
rollout never re-enters a cell) and on a Q-network evaluated at the visited cells
(:func:`greedy_rollout_net`, for both networks of DQSMODE), with the network's small dense layers.
"""
from __future__ import annotations

import numpy as np

from rp2b.compiled import njit

#: outcome of one cell step (:func:`step`)
MOVED, REFUSED, AT_GOAL = 0, 1, 2

__all__ = ["MOVED", "REFUSED", "AT_GOAL", "step", "greedy_rollout", "greedy_rollout_fresh", "greedy_rollout_net", "dense_skip", "relu"]


@njit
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


@njit(inline="always")
def _argmax(q):  # pragma: no cover - compiled
    """The first index of the largest value."""
    best = 0
    for b in range(1, q.shape[0]):
        if q[b] > q[best]:
            best = b
    return best


@njit(inline="always")
def _advance(out, n, cx, cy, a, steps, goal, occ):  # pragma: no cover - compiled
    """Action ``a``'s move (:func:`step`), the new cell appended to ``out`` when the robot moved (not
    when it reached the goal or the move was refused). Returns (cx, cy, n, outcome)."""
    cx, cy, outcome = step(cx, cy, a, steps, goal, occ)
    if outcome == MOVED:
        out[n, 0] = cx
        out[n, 1] = cy
        n += 1
    return cx, cy, n, outcome


@njit(inline="always")
def _fresh_advance(out, n, cx, cy, b, steps, goal, seen, stamp):  # pragma: no cover - compiled
    """Action ``b``'s move in a rollout that never re-enters a cell: the new cell is marked seen and
    appended to ``out``, unless it is the goal. Returns (cx, cy, n, reached the goal)."""
    cx += steps[b, 0]
    cy += steps[b, 1]
    if cx == goal[0] and cy == goal[1]:
        return cx, cy, n, True
    seen[cy, cx] = stamp
    out[n, 0] = cx
    out[n, 1] = cy
    n += 1
    return cx, cy, n, False


@njit
def greedy_rollout(Q, occ, start, goal, steps, max_steps):  # pragma: no cover - compiled
    """Algorithm 3: argmax-Q moves from ``start`` for at most ``max_steps`` steps.

    A refused move (off the grid or into an occupied cell) leaves the state
    unchanged. Returns (cells visited after the start, excluding the goal;
    count; reached goal).
    """
    out = np.empty((max_steps, 2), np.int64)
    cx, cy = start[0], start[1]
    n = 0
    for _ in range(max_steps):
        cx, cy, n, outcome = _advance(out, n, cx, cy, _argmax(Q[cy, cx]), steps, goal, occ)
        if outcome == AT_GOAL:
            return out, n, True
    return out, n, False


@njit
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


@njit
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
        cx, cy, n, hit = _fresh_advance(out, n, cx, cy, b, steps, goal, seen, stamp)
        if hit:
            return out, n, True
    return out, n, False


@njit(inline="always")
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


@njit(inline="always")
def relu(v):  # pragma: no cover - compiled
    """max(v, 0) in place (NaN and -0.0 become +0.0)."""
    for j in range(v.size):
        if not v[j] > 0.0:
            v[j] = 0.0


@njit
def greedy_rollout_net(W1, b1, W2, b2, W3, b3, lo, span, origin, res, blocked, start, goal, steps,
                       max_steps, cell_input, fresh, seen, stamp, known, q_untried):  # pragma: no cover
    """Algorithm 3 on a two-hidden-layer ReLU network, evaluated at the visited cells.

    Input: with ``cell_input`` the cell itself (one-hot: the first layer is the row
    ``W1[iy * nx + ix]`` of a per-cell table of shape (ny * nx, NH1)); otherwise the
    cell centre scaled to [-1, 1] (the paper's (x, y) input) and W1 of shape (NH1, 2).
    With ``fresh`` the rollout never re-enters a cell (:func:`greedy_rollout_fresh`);
    otherwise a refused move keeps the state (:func:`greedy_rollout`). ``known`` (ny * nx, n_a),
    if it has rows, marks the actions taken from each cell in training: the others are valued
    ``q_untried`` (the pessimistic start) instead of the network's output. Same return contract.
    """
    na = W3.shape[0]
    nx = blocked.shape[1]
    use_known = known.shape[0] > 0
    nh1 = b1.shape[0]
    nh2 = W2.shape[0]
    W2T = np.ascontiguousarray(W2.T).astype(np.float64)   # exact: float32 -> float64
    W3T = np.ascontiguousarray(W3.T).astype(np.float64)
    out = np.empty((max_steps, 2), np.int64)
    cx, cy = start[0], start[1]
    inp = np.empty(2)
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
                inp[0] = 2.0 * (origin[0] + cx * res - lo[0]) / span[0] - 1.0
                inp[1] = 2.0 * (origin[1] + cy * res - lo[1]) / span[1] - 1.0
                for j in range(nh1):
                    v = float(b1[j])
                    for i in range(W1.shape[1]):
                        v += inp[i] * float(W1[j, i])
                    h1[j] = v if v > 0.0 else 0.0
            dense_skip(W2T, b2, h1, h2)
            relu(h2)
            dense_skip(W3T, b3, h2, q)
            if use_known:
                for b in range(na):
                    if not known[row, b]:
                        q[b] = q_untried
        if fresh:
            b = _fresh_action(q, cx, cy, steps, goal, blocked, seen, stamp)
            if b < 0:
                return out, n, False
            cx, cy, n, hit = _fresh_advance(out, n, cx, cy, b, steps, goal, seen, stamp)
            if hit:
                return out, n, True
        else:
            cx, cy, n, outcome = _advance(out, n, cx, cy, _argmax(q), steps, goal, blocked)
            if outcome == AT_GOAL:
                return out, n, True
    return out, n, False
