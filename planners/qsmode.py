"""QSMODE and DQSMODE: the MODE core plus Q-learning (Reda et al. 2025, Algorithms 2-4).

Each iteration (Algorithm 4): one MODE generation (mutation, crossover,
optional local search); a greedy rollout of the learned Q-values from the
start cell (Algorithm 3) which, if it reaches the goal cell, is resampled to
nd waypoints, scored (one FE) and replaces the worst individual when better;
then one RL training phase (Algorithm 2): with probability
P_rl(t) = P_min + (P_init - P_min)(1 - FEs/MaxFEs) (Eq. 22) Mode 1 (C1_max
random actions from the start cell), otherwise Mode 2 (the transitions
between consecutive waypoints of every individual). QSMODE applies Eq. (19)
to a Q-table; DQSMODE stores the transitions in a replay memory and trains a
Q-network (Algorithm 1).

Warm start: ``save_model_path`` writes the learned Q-table (QSMODE, ``.npz``)
or Q-network (DQSMODE, ``torch.save`` file) when the run ends;
``warm_start_path`` loads one before the run starts. docs/qsmode.md
describes the file formats and every choice the paper leaves open.
"""
from __future__ import annotations

import time

import numpy as np

from rp2b.problem import Problem
from rp2b.registry import register

from .mode import MODE
from .qlearning import GridWorld, QTable, gather_cached, scatter_rows, valid_transitions

__all__ = ["QSMODE", "DQSMODE"]


@register
class QSMODE(MODE):
    """MODE with a Q-table that learns from random walks and from the population (paper Sect. 5.3)."""

    name = "QSMODE"
    family = "rl-de"
    reference = "Reda et al. 2025, Artif. Intell. Rev. 58:142, Sect. 5.3, Algorithms 2-4, Table 1"
    #: MODE core values plus the paper's Table 1 RL values.
    defaults = {
        **MODE.defaults,
        "n_actions": 8,             # n_a (public code: 4)
        "alpha": 0.6,               # learning rate of Eq. (19)
        "gamma": 0.9,               # discount factor
        "p_rl_init": 0.5,           # P_rl from 0.5 ...
        "p_rl_min": 0.0,            # ... down to 0 (Eq. 22, t/T = FEs/MaxFEs)
        "c1_max": 20,               # Mode-1 random steps
        "c2_max": 500,              # rollout steps (public code: 10)
        "grid_resolution": 0.15,    # x_res = y_res
        "goal_reward": 1000.0,      # reward on reaching the goal cell
        "refused_reward": -200.0,   # leaving the grid / entering an occupied cell
        "reward_floor": -1000.0,    # rewards clipped below
        "reward_cache": True,       # reuse Mode-2 rewards of unchanged individuals
        "warm_start_path": "",      # load a saved model before the run ("" = cold start)
        "save_model_path": "",      # save the learned model after the run ("" = do not save)
    }

    # ------------------------------------------------------------------ RL set-up
    def _make_agent(self, rng: np.random.Generator):
        return QTable(self.world, self.settings["alpha"], self.settings["gamma"])

    def _setup(self, problem: Problem, rng: np.random.Generator) -> None:
        s = self.settings
        if problem.map is None:
            raise TypeError(f"{self.name} needs a map problem (the RL part plans on the map's grid)")
        self.world = GridWorld(problem.map, s["grid_resolution"], s["n_actions"], s["goal_reward"],
                               s["refused_reward"], s["reward_floor"])
        self.world.bind(problem)
        self.agent = self._make_agent(rng)
        self.warm_started = False
        if s["warm_start_path"]:
            self.agent.load(s["warm_start_path"])
            self.warm_started = True
        self._cache = None
        self.info.update({"rl_paths": 0, "rl_accepted": 0, "rl_rollout_failures": 0, "mode1": 0,
                          "mode2": 0, "rl_transitions": 0, "warm_started": self.warm_started,
                          "rl_time": 0.0})
        super()._setup(problem, rng)

    # ------------------------------------------------------------------ one RL phase
    def _p_rl(self) -> float:
        s, p = self.settings, self.problem
        frac = min(p.fes / p.max_fes, 1.0)
        return s["p_rl_min"] + (s["p_rl_init"] - s["p_rl_min"]) * (1.0 - frac)

    def _learn(self, s, a, r, s2, done) -> None:
        self.agent.update(s, a, r, s2, done)

    def _rollout(self):
        return self.world.rollout_waypoints(self.agent.table(), self.problem.nd, self.settings["c2_max"])

    def _mode2_transitions(self):
        """Mode-2 transitions of the whole population, in population order.

        With ``reward_cache`` the packed transition rows of every individual
        are kept by id, so only individuals new since the last Mode-2 phase
        are turned into transitions and reward queries.
        """
        st = self.state
        X, ids = st.X, st.ids
        world = self.world
        c = self._cache
        if not self.settings["reward_cache"] or c is None:
            T = world.packed_transitions(X)
        else:
            T, miss = gather_cached(ids, c[0], c[1], self.problem.nd + 1)
            if miss.size:
                scatter_rows(T, miss, world.packed_transitions(X[miss]))
        if self.settings["reward_cache"]:
            order = np.argsort(ids)
            self._cache = (ids[order], T[order])
        return valid_transitions(T)

    def _after_generation(self) -> None:
        t0 = time.perf_counter()
        problem, st, s = self.problem, self.state, self.settings
        # Algorithm 3 + Algorithm 4 lines 5-9: a candidate path from the learned Q-values
        cand, _ = self._rollout()
        if cand is None:
            self.info["rl_rollout_failures"] += 1
        else:
            self.info["rl_paths"] += 1
            x = cand.reshape(1, -1)
            try:
                fc = float(problem.evaluate(x)[0])
            finally:
                self.info["rl_time"] += time.perf_counter() - t0
            t0 = time.perf_counter()
            w = int(np.argmax(st.f))
            if fc < st.f[w]:
                st.X[w], st.f[w] = x[0], fc
                st.ids[w] = st.new_ids(1)[0]
                self.info["rl_accepted"] += 1
        # Algorithm 2: one training phase
        try:
            if self.rng.random() < self._p_rl():
                self.info["mode1"] += 1
                tr = self.world.mode1(problem, self.rng, s["c1_max"])
            else:
                self.info["mode2"] += 1
                tr = self._mode2_transitions()
            self.info["rl_transitions"] += len(tr[1])
            self._learn(*tr)
        finally:
            self.info["rl_time"] += time.perf_counter() - t0

    def _finish(self) -> None:
        agent = getattr(self, "agent", None)
        if agent is None:
            return
        self._record_agent_info()
        if self.settings["save_model_path"]:
            agent.save(self.settings["save_model_path"])

    def _record_agent_info(self) -> None:
        self.info["q_updates"] = int(self.agent.updates)


@register
class DQSMODE(QSMODE):
    """QSMODE with the Q-table replaced by a deep Q-network (paper Sect. 5.3.3-5.3.5, Algorithm 1)."""

    name = "DQSMODE"
    reference = "Reda et al. 2025, Artif. Intell. Rev. 58:142, Sect. 5.3.3-5.3.5, Algorithm 1, Table 1"
    defaults = {
        **{k: v for k, v in QSMODE.defaults.items() if k != "alpha"},  # Eq. (20) has no alpha
        "replay_memory": 1000,      # n_m
        "batch_size": 32,           # n_b
        "n_freq": 5,                # target network copied every N_freq training steps
        "learning_rate": 1e-3,      # Adam step size (not given in the paper; MATLAB's default)
        "dqn_steps": 1,             # gradient steps per RL phase (-1: one per transition, the paper)
    }

    def _make_agent(self, rng: np.random.Generator):
        from ._dqn import DQNAgent
        s = self.settings
        return DQNAgent(self.world, rng, s["gamma"], s["replay_memory"], s["batch_size"], s["n_freq"],
                        s["learning_rate"])

    def _learn(self, s, a, r, s2, done) -> None:
        self.agent.remember(s, a, r, s2, done)
        n = len(a) if self.settings["dqn_steps"] < 0 else self.settings["dqn_steps"]
        self.agent.train(self.rng, n)

    def _rollout(self):
        return self.agent.rollout_waypoints(self.problem.nd, self.settings["c2_max"])

    def _record_agent_info(self) -> None:
        self.info["gradient_steps"] = int(self.agent.train_steps)
        self.info["target_syncs"] = int(self.agent.syncs)
        self.info["last_loss"] = self.agent.last_loss
