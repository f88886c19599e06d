"""The deep Q-network of DQSMODE (Reda et al. 2025, Sections 5.3.3-5.3.5, Algorithm 1).

Network (Fig. 7): input the state's (x, y), scaled to [-1, 1] over the map
bounds; hidden layers NH1 = round(2/3 * 2 + n_a) and NH2 = ceil(NH1 / 2),
ReLU; output the n_a Q-values. Training (Eq. 20-21): a replay memory of n_m
transitions (s, a, r, s', done), mini-batches of n_b drawn uniformly without
replacement, target y = r + gamma * max_a' Q_target(s', a') (no bootstrap on
the terminal goal transition), MSE on the taken action, Adam; the target
network is copied from the main network every N_freq training steps.

torch runs single-threaded; the weights are initialised from a torch seed
drawn from the run's numpy Generator, and mini-batches are drawn with that
Generator, so a run is repeatable.
"""
from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from rp2b.compiled import njit

from .gridworld import GridWorld

__all__ = ["QNetwork", "ReplayMemory", "DQNAgent", "hidden_sizes"]


def hidden_sizes(n_actions: int, n_inputs: int = 2) -> tuple[int, int]:
    """(NH1, NH2) of the paper: NH1 = round(2/3 * inputs + n_a), NH2 about NH1 / 2."""
    nh1 = int(round(2.0 / 3.0 * n_inputs + n_actions))
    return nh1, max(1, int(math.ceil(nh1 / 2)))


class QNetwork(nn.Module):
    def __init__(self, n_actions: int, nh1: int, nh2: int, n_inputs: int = 2):
        super().__init__()
        self.net = nn.Sequential(nn.Linear(n_inputs, nh1), nn.ReLU(), nn.Linear(nh1, nh2), nn.ReLU(),
                                 nn.Linear(nh2, n_actions))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        # the layers of self.net applied as functions (the same operations, without
        # the per-module call overhead of nn.Sequential)
        l1, l2, l3 = self.net[0], self.net[2], self.net[4]
        h = torch.relu(F.linear(x, l1.weight, l1.bias))
        h = torch.relu(F.linear(h, l2.weight, l2.bias))
        return F.linear(h, l3.weight, l3.bias)


#: Inputs of this (torch) Q-network: the paper's scaled (x, y), or with Fourier features. The cell
#: input (``dqn_input = "cell"``) is :class:`planners._cell_dqn.CellDQN`.


@njit
def push_scaled(S, A, R, S2, D, pos, s, a, r, s2, done, origin, res, lo, span):  # pragma: no cover
    """Write transitions into the ring buffers from ``pos`` on (wrapping around).

    The cell centres origin + cell * res are scaled to [-1, 1] as
    ``2 (p - lo) / span - 1`` in float64 and stored as float32, the same
    operations as :meth:`DQNAgent.scale`.
    """
    cap = S.shape[0]
    for t in range(a.size):
        i = (pos + t) % cap
        for c in range(2):
            p = origin[c] + s[t, c] * res
            S[i, c] = np.float32(2.0 * (p - lo[c]) / span[c] - 1.0)
            q = origin[c] + s2[t, c] * res
            S2[i, c] = np.float32(2.0 * (q - lo[c]) / span[c] - 1.0)
        A[i] = a[t]
        R[i] = np.float32(r[t])
        D[i] = np.float32(1.0) if done[t] else np.float32(0.0)


class ReplayMemory:
    """Ring buffer of transitions (scaled s, a, r, scaled s', done)."""

    def __init__(self, capacity: int):
        self.capacity = int(capacity)
        self.S = np.zeros((self.capacity, 2), np.float32)
        self.A = np.zeros(self.capacity, np.int64)
        self.R = np.zeros(self.capacity, np.float32)
        self.S2 = np.zeros((self.capacity, 2), np.float32)
        self.D = np.zeros(self.capacity, np.float32)
        self.size = 0
        self.pos = 0

    def push(self, s, a, r, s2, done, origin, res, lo, span) -> None:
        """Append transitions with cells s, s2 (n, 2); their centres origin + cell * res are
        stored scaled to [-1, 1] over the box lo + [0, span] (as :meth:`DQNAgent.scale`)."""
        n = len(a)
        if n == 0:
            return
        k = min(n, self.capacity)          # only the newest transitions survive anyway
        push_scaled(self.S, self.A, self.R, self.S2, self.D, self.pos,
                    np.ascontiguousarray(s[-k:], np.int64), np.ascontiguousarray(a[-k:], np.int64),
                    np.ascontiguousarray(r[-k:], np.float64), np.ascontiguousarray(s2[-k:], np.int64),
                    np.ascontiguousarray(done[-k:], np.bool_), origin, res, lo, span)
        self.pos = int((self.pos + k) % self.capacity)
        self.size = min(self.size + k, self.capacity)

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return rng.choice(self.size, size=min(n, self.size), replace=False)

    def state(self) -> dict:
        return {"S": torch.from_numpy(self.S.copy()), "A": torch.from_numpy(self.A.copy()),
                "R": torch.from_numpy(self.R.copy()), "S2": torch.from_numpy(self.S2.copy()),
                "D": torch.from_numpy(self.D.copy()), "size": self.size, "pos": self.pos}

    def load(self, d: dict) -> None:
        if d["S"].shape[0] != self.capacity:
            raise ValueError(f"replay memory capacity {d['S'].shape[0]} != {self.capacity}")
        self.S[...] = d["S"].numpy()
        self.A[...] = d["A"].numpy()
        self.R[...] = d["R"].numpy()
        self.S2[...] = d["S2"].numpy()
        self.D[...] = d["D"].numpy()
        self.size, self.pos = int(d["size"]), int(d["pos"])


class DQNAgent:
    """Main and target Q-networks, replay memory and the training step of Algorithm 1."""

    def __init__(self, world: GridWorld, rng: np.random.Generator, gamma: float, memory: int,
                 batch: int, n_freq: int, lr: float, hidden: tuple[int, int] | None = None,
                 value_scale: float = 1.0, q0: float = 0.0, untried_target: bool = False):
        """``hidden`` (NH1, NH2) (None: the paper's :func:`hidden_sizes`); the input is the scaled
        cell centre (x, y) in [-1, 1]^2 (the paper's); the network predicts
        Q / ``value_scale``; ``q0`` != 0 starts the output layer's biases at q0 / value_scale
        (the pessimistic start). ``untried_target``: every training step also pulls the outputs of the
        actions never taken from a batch state towards q0 / value_scale (the network form of a
        pessimistic table start, which a network would otherwise forget as soon as it generalises;
        the rollout then values those actions at q0 too)."""
        torch.set_num_threads(1)
        self.world = world
        self.gamma = float(gamma)
        self.batch = int(batch)
        self.n_freq = int(n_freq)
        self.value_scale = float(value_scale)
        b = world.map.bounds
        self._lo = np.array([b.xmin, b.ymin])
        self._span = np.array([b.width, b.height])
        nh1, nh2 = hidden_sizes(world.n_actions) if not hidden else (int(hidden[0]), int(hidden[1]))
        self.hidden = (nh1, nh2)
        n_in = 2
        seed = int(rng.integers(0, 2 ** 62))
        gen_state = torch.random.get_rng_state()
        torch.manual_seed(seed)
        self.main = QNetwork(world.n_actions, nh1, nh2, n_in)
        self.target = QNetwork(world.n_actions, nh1, nh2, n_in)
        torch.random.set_rng_state(gen_state)
        if q0 != 0.0:
            with torch.no_grad():
                self.main.net[4].bias.fill_(q0 / self.value_scale)
        self.sync_target()
        self.untried_target = bool(untried_target)
        self._q0s = float(q0) / self.value_scale
        if self.untried_target:
            self.experienced = np.zeros((world.ny, world.nx, world.n_actions), bool)
        if self.untried_target:
            self._cells = np.zeros((int(memory), 2), np.int64)
        self.opt = torch.optim.Adam(self.main.parameters(), lr=float(lr), fused=True)
        self.memory = ReplayMemory(memory)
        self.train_steps = 0
        self.syncs = 0
        self.last_loss = float("nan")
        centers = world.centers(np.stack(np.meshgrid(np.arange(world.nx), np.arange(world.ny)),
                                         axis=-1).reshape(-1, 2))
        self._grid_in = torch.from_numpy(self.scale(centers))

    def scale(self, points: np.ndarray) -> np.ndarray:
        return (2.0 * (np.asarray(points, float) - self._lo) / self._span - 1.0).astype(np.float32)

    def sync_target(self) -> None:
        with torch.no_grad():
            for pt, pm in zip(self.target.parameters(), self.main.parameters()):
                pt.copy_(pm)

    def remember(self, s, a, r, s2, done, returns=None) -> None:
        """Store transitions; ``returns`` (n,) the discounted return to the goal of each one (NaN
        where unknown): when given, training regresses on it instead of the TD target."""
        w = self.world
        if returns is not None or hasattr(self, "_G"):
            if not hasattr(self, "_G"):
                self._G = np.full(self.memory.capacity, np.nan)
            k = min(len(a), self.memory.capacity)
            if k:
                pos = (self.memory.pos + np.arange(k)) % self.memory.capacity
                self._G[pos] = np.nan if returns is None else np.asarray(returns, float)[-k:]
        if self.untried_target and len(a):
            s_i = np.asarray(s, np.int64)
            self.experienced[s_i[:, 1], s_i[:, 0], np.asarray(a, np.int64)] = True
            k = min(len(a), self.memory.capacity)
            pos = (self.memory.pos + np.arange(k)) % self.memory.capacity
            self._cells[pos] = s_i[-k:]
        self.memory.push(s, a, r, s2, done, w.origin, w.res, self._lo, self._span)

    def loss_on(self, idx: np.ndarray) -> torch.Tensor:
        m = self.memory
        s = torch.from_numpy(m.S[idx])
        s2 = torch.from_numpy(m.S2[idx])
        a = torch.from_numpy(m.A[idx])
        r = torch.from_numpy(m.R[idx])
        if self.value_scale != 1.0:
            r = r / self.value_scale
        d = torch.from_numpy(m.D[idx])
        with torch.no_grad():
            y = r + self.gamma * (1.0 - d) * self.target(s2).max(dim=1).values
            if hasattr(self, "_G"):
                g = self._G[idx]
                known = np.isfinite(g)
                if known.any():
                    y = torch.where(torch.from_numpy(known),
                                    torch.from_numpy(np.where(known, g, 0.0) / self.value_scale).to(y.dtype), y)
        out = self.main(s)
        q = out.gather(1, a[:, None]).squeeze(1)
        if not self.untried_target:
            return torch.mean((q - y) ** 2)
        c = self._cells[idx]
        untried = torch.from_numpy(~self.experienced[c[:, 1], c[:, 0]])
        pull = torch.where(untried, (out - self._q0s) ** 2, torch.zeros_like(out))
        return (torch.sum((q - y) ** 2) + torch.sum(pull)) / len(idx)

    def train_step(self, idx: np.ndarray) -> float:
        """One Adam step on the transitions ``idx`` of the memory (Eq. 20-21)."""
        loss = self.loss_on(idx)
        self.opt.zero_grad(set_to_none=True)
        loss.backward()
        self.opt.step()
        self.train_steps += 1
        if self.train_steps % self.n_freq == 0:
            self.sync_target()
            self.syncs += 1
        self.last_loss = float(loss.detach())
        return self.last_loss

    def train(self, rng: np.random.Generator, n_steps: int) -> None:
        if self.memory.size == 0:
            return
        for _ in range(int(n_steps)):
            self.train_step(self.memory.sample(rng, self.batch))

    def rollout_waypoints(self, nd: int, c2_max: int, blocked: np.ndarray | None = None, fresh: bool = False):
        """Algorithm 3 with the main network (compiled; the network is evaluated at the
        visited cells only, which gives the same moves as a rollout on :meth:`table`).

        ``blocked`` replaces the occupancy grid as the cells a move may not enter; ``fresh``
        never re-enters a visited cell (see :meth:`GridWorld.rollout_waypoints`)."""
        from .rollout import greedy_rollout_net
        w = self.world
        lin = [m for m in self.main.net if isinstance(m, nn.Linear)]
        P = [t for l in lin for t in (l.weight.detach().numpy(), l.bias.detach().numpy())]  # float32 views
        seen, stamp = w.fresh_stamp()
        known = (self.experienced.reshape(-1, w.n_actions) if self.untried_target
                 else np.zeros((0, w.n_actions), np.bool_))
        out, n, ok = greedy_rollout_net(*P, self._lo, self._span, w.origin, w.res,
                                        w.occ if blocked is None else blocked, w.start, w.goal, w.steps,
                                        int(c2_max), False, bool(fresh), seen, stamp,
                                        known, self._q0s)
        return w.waypoints_of(out, n, ok, nd)

    def table(self) -> np.ndarray:
        """Q-values of every grid cell, shape (ny, nx, n_a), from one batched forward pass."""
        with torch.no_grad():
            q = self.main(self._grid_in).numpy().astype(np.float64)
        if self.value_scale != 1.0:
            q = q * self.value_scale
        return q.reshape(self.world.ny, self.world.nx, self.world.n_actions)

    # warm start ---------------------------------------------------------------
    def save(self, path: str) -> None:
        w = self.world
        torch.save({"kind": "qnetwork", "n_actions": w.n_actions, "hidden": list(self.hidden),
                    "encoding": "xy", "value_scale": self.value_scale,
                    "untried_target": self.untried_target,
                    **({"experienced": torch.from_numpy(self.experienced), "cells": torch.from_numpy(self._cells)}
                       if hasattr(self, "_cells") else {}),
                    "map_id": w.map.id, "bounds": [float(x) for x in (*self._lo, *self._span)],
                    "main": self.main.state_dict(), "target": self.target.state_dict(),
                    "optimizer": self.opt.state_dict(), "memory": self.memory.state(),
                    "train_steps": self.train_steps}, path)

    def load(self, path: str) -> None:
        d = torch.load(path, weights_only=True)
        if d.get("kind") != "qnetwork":
            raise ValueError(f"{path}: not a DQSMODE Q-network file")
        if str(d.get("encoding", "xy")) != "xy" or int(d.get("fourier", 0)):     # a file of an earlier version
            raise ValueError(f"{path}: network input {d.get('encoding')!r} with {d.get('fourier', 0)} Fourier "
                             "frequencies, which this version no longer has (the input is the cell centre, 'xy')")
        if int(d["n_actions"]) != self.world.n_actions or tuple(d["hidden"]) != self.hidden:
            raise ValueError(f"{path}: network ({d['n_actions']} actions, hidden {d['hidden']}) does not "
                             f"match this run ({self.world.n_actions} actions, hidden {self.hidden})")
        self.main.load_state_dict(d["main"])
        self.target.load_state_dict(d["target"])
        self.opt.load_state_dict(d["optimizer"])
        self.memory.load(d["memory"])
        if hasattr(self, "_cells") and "cells" in d and d["cells"].shape[0] == self._cells.shape[0]:
            self._cells[...] = d["cells"].numpy()
        if self.untried_target and "experienced" in d and tuple(d["experienced"].shape) == self.experienced.shape:
            self.experienced[...] = d["experienced"].numpy()
        self.train_steps = int(d["train_steps"])
