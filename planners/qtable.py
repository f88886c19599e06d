"""The Q-table of QSMODE: Eq. (19)'s update along a batch of transitions (compiled, in order,
since each update may read the one before) and the greedy rollout of the learned values.
"""
from __future__ import annotations

import numpy as np

from rp2b.compiled import njit

from .gridworld import GridWorld
from .npzfile import save_npz

__all__ = ["QTable", "q_updates"]


@njit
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
        save_npz(path, {"kind": np.array("qtable"), "q": self.Q, "origin": w.origin,
                        "resolution": np.array(w.res), "n_actions": np.array(w.n_actions),
                        "map_id": np.array(w.map.id)})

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
