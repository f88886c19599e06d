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
from rp2b.registry import register, register_variant

from ._cell_chains import ChainCache, RewardTable, polyline_lengths, unstored_ids
from .mode import MODE
from .gridworld import GridWorld, gather_cached, scatter_rows, valid_transitions
from .npzfile import save_npz
from .qtable import QTable

__all__ = ["QSMODE", "DQSMODE", "RL_LITERAL", "RL_LEARNING", "RL_SETTINGS", "DQN_LITERAL", "DQN_LEARNING",
           "DQN_FIRST_LEARNING"]

#: The RL part as the paper's text reads (the configuration of the first
#: implementation, kept bit for bit): Mode-2 transitions between consecutive
#: waypoints, a zero Q start, updates in path order, a rollout that stays put
#: on a refused move, every reward queried anew.
RL_LITERAL = {"mode2_transitions": "waypoints", "chain_paths": "collision_free", "q_init": "zero",
              "update_order": "forward", "rollout_rule": "stay", "reward_table": False}
#: The RL part that generates paths: Mode-2 transitions along the cell chain
#: of every candidate path, a pessimistic Q start, updates backward from the
#: goal, a rollout that never re-enters a cell, rewards tabulated per
#: (cell, action). Each setting can be switched alone (docs/qsmode.md).
RL_LEARNING = {"mode2_transitions": "cells", "chain_paths": "collision_free", "q_init": "pessimistic",
               "update_order": "backward", "rollout_rule": "no_revisit", "reward_table": True}
RL_SETTINGS = tuple(RL_LITERAL)
#: DQSMODE's network as the paper gives it: (x, y) input, NH1 = round(2/3 * 2 + n_a), NH2 = ceil(NH1 / 2),
#: raw Q values as outputs.
DQN_LITERAL = {"dqn_hidden": [], "dqn_input": "xy", "dqn_value_scale": 1.0,
               "dqn_untried_target": False, "dqn_target": "td", "replay_memory": 1000, "batch_size": 32,
               "learning_rate": 1e-3, "dqn_known": "experienced", "dqn_chain_store": "once"}
#: The learning DQSMODE as first configured: every action ever taken counts as tried, each chain is
#: stored once, a memory of 20 000 moves and batches of 128 (kept by name, bit for bit).
DQN_FIRST_LEARNING = {"dqn_known": "experienced", "dqn_chain_store": "once", "replay_memory": 20000,
                      "batch_size": 128}


#: the file a saved model's map experience goes to, beside the model (``<model><suffix>``)
EXPERIENCE_SUFFIX = ".experience.npz"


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
        # a warm run (docs/qsmode.md, "Warm start"); the defaults load the learned values alone, as
        # the paper's Section 6.2 describes and the first warm-start study ran
        "warm_experience": False,   # also load what the RL part learned of the map: the cells its
                                    # chains proved free and the reward table (<model>.experience.npz)
        "warm_polish": 0.0,         # > 0: a warm run follows its learned route after the initial population:
                                    # the rollout's path, refined by the local search with at most this
                                    # fraction of MaxFEs, replaces the worst member if better (0 = not)
        **RL_LEARNING,              # the RL configuration that reaches the goal (docs/qsmode.md)
    }
    choices = {
        "mode2_transitions": ("cells", "waypoints"),
        "chain_paths": ("collision_free", "all"),
        "q_init": ("pessimistic", "zero"),
        "update_order": ("backward", "forward"),
        "rollout_rule": ("no_revisit", "stay"),
    }

    # ------------------------------------------------------------------ RL set-up
    def _q0(self) -> float:
        """The Q start: 0, or the pessimistic reward_floor / (1 - gamma) (every reward is >= the floor)."""
        s = self.settings
        if s["q_init"] == "zero":
            return 0.0
        return float(s["reward_floor"]) / (1.0 - float(s["gamma"]))

    def _make_agent(self, rng: np.random.Generator):
        return QTable(self.world, self.settings["alpha"], self.settings["gamma"], self._q0())

    def _setup(self, problem: Problem, rng: np.random.Generator) -> None:
        s = self.settings
        if problem.map is None:
            raise TypeError(f"{self.name} needs a map problem (the RL part plans on the map's grid)")
        self.world = GridWorld(problem.map, s["grid_resolution"], s["n_actions"], s["goal_reward"],
                               s["refused_reward"], s["reward_floor"])
        self.world.bind(problem)
        self.cells_mode = s["mode2_transitions"] == "cells"
        # the cells a move may not enter: the occupancy grid, less (cells mode) the cells of the
        # collision-free pieces of scored paths, which the chains witness as passable
        self.blocked = self.world.occ.copy() if self.cells_mode else None
        self.table = RewardTable(self.world, problem) if s["reward_table"] else None
        chain_rewards = self.table if self.table is not None else RewardTable(self.world, problem, False)
        # cells mode: the population's chains (the Mode-2 transitions, and the collision-free flags
        # behind the rollout-success share); waypoint mode keeps only those flags
        self.chains = ChainCache(self.world, problem.cost_model, chain_rewards, s["update_order"] == "backward",
                                 s["chain_paths"] == "collision_free", s["gamma"]) if self.cells_mode else None
        self._free_flags = None if self.cells_mode else _FreeFlags(problem.cost_model)
        # the counters _finish reads, set first: a model or experience that fails to load stops the
        # run with its own error
        self._feasible_iters = 0
        self._goal_iters = 0
        self.agent = self._make_agent(rng)
        self.warm_started = False
        if s["warm_start_path"]:
            self.agent.load(s["warm_start_path"])
            self.warm_started = True
            if s["warm_experience"]:
                self._load_experience(s["warm_start_path"] + EXPERIENCE_SUFFIX)
        self._cache = None
        self.info.update({"rl_paths": 0, "rl_accepted": 0, "rl_rollout_failures": 0, "mode1": 0,
                          "mode2": 0, "rl_transitions": 0, "warm_started": self.warm_started,
                          "rl_time": 0.0})
        super()._setup(problem, rng)
        if self.warm_started and s["warm_polish"] > 0:
            self._follow_route()

    def _follow_route(self) -> None:
        """A warm run with ``warm_polish``, after the initial population: the greedy rollout's path
        along the learned route, scored and refined by the local search (at most ``warm_polish`` of
        MaxFEs), replaces the worst member when it is better."""
        problem, st = self.problem, self.state
        t0 = time.perf_counter()
        try:
            cand, _ = self._rollout()
        finally:
            self.info["rl_time"] += time.perf_counter() - t0
        self.info["warm_route"] = cand is not None
        if cand is None:
            return
        fc = float(problem.evaluate(cand.reshape(1, -1))[0])
        xp, fp = self._local_search(cand.reshape(-1), fc, budget=float(self.settings["warm_polish"]))
        self.info["warm_route_cost"], self.info["warm_polished_cost"] = fc, fp
        w = int(np.argmax(st.f))
        if fp < st.f[w]:
            st.X[w], st.f[w] = xp, fp
            st.ids[w] = st.new_ids(1)[0]

    # ------------------------------------------------------------------ one RL phase
    def _p_rl(self) -> float:
        s, p = self.settings, self.problem
        frac = min(p.fes / p.max_fes, 1.0)
        return s["p_rl_min"] + (s["p_rl_init"] - s["p_rl_min"]) * (1.0 - frac)

    def _learn(self, s, a, r, s2, done) -> None:
        self.agent.update(s, a, r, s2, done)

    def _learn_chains(self, ids: np.ndarray) -> int:
        """Mode 2 in cells mode: Eq. (19) along the chains of the population (one compiled pass)."""
        ag = self.agent
        n = self.chains.q_updates(ag.Q, ids, ag.alpha, ag.gamma)
        ag.updates += n
        return n

    def _rollout(self):
        return self.world.rollout_waypoints(self.agent.table(), self.problem.nd, self.settings["c2_max"],
                                            self.blocked, self.settings["rollout_rule"] == "no_revisit")

    def _population_has_free_path(self) -> bool:
        st = self.state
        if self.chains is not None:
            return self.chains.any_free(st.X, st.ids, st.f, self.blocked)
        return self._free_flags.any_free(st.X, st.ids, st.f)

    def _mode2_transitions(self):
        """Mode-2 transitions (waypoint mode) of the whole population, in population order.

        With ``reward_cache`` the packed transition rows of every individual
        are kept by id, so only individuals new since the last Mode-2 phase
        are turned into transitions and reward queries. (Cells mode learns
        from the chains instead: :meth:`_learn_chains`.)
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
        feasible = self._population_has_free_path()
        # Algorithm 3 + Algorithm 4 lines 5-9: a candidate path from the learned Q-values
        cand, _ = self._rollout()
        if feasible:
            self._feasible_iters += 1
            self._goal_iters += cand is not None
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
                tr = self.world.mode1(problem, self.rng, s["c1_max"], self.blocked, self.table)
            elif self.cells_mode:
                self.info["mode2"] += 1
                self.chains.update(st.X, st.ids, st.f, self.blocked)
                n = self._learn_chains(st.ids)
                self.info["rl_transitions"] += n
                tr = None
            else:
                self.info["mode2"] += 1
                tr = self._mode2_transitions()
            if tr is not None:
                self.info["rl_transitions"] += len(tr[1])
                self._learn(*tr)
        finally:
            self.info["rl_time"] += time.perf_counter() - t0

    def _finish(self) -> None:
        agent = getattr(self, "agent", None)
        if agent is None:
            return
        self._record_agent_info()
        fi = self._feasible_iters
        self.info["rl_feasible_iterations"] = int(fi)
        self.info["rl_goal_iterations"] = int(self._goal_iters)
        # share of the iterations with a collision-free path in the population whose rollout
        # reached the goal (None when no iteration had one)
        self.info["rl_goal_share"] = float(self._goal_iters / fi) if fi else None
        if self.chains is not None:
            self.info["rl_chains"] = int(self.chains.chains_built)
            self.info["rl_witnessed_cells"] = int((self.world.occ & ~self.blocked).sum())
        if self.table is not None:
            self.info["rl_reward_pairs"] = int(self.table.queried)
        if self.settings["save_model_path"]:
            agent.save(self.settings["save_model_path"])
            self._save_experience(self.settings["save_model_path"] + EXPERIENCE_SUFFIX)

    # ------------------------------------------------------------------ the map experience of a model
    def _save_experience(self, path: str) -> None:
        """What the RL part learned of the map beside its values (docs/qsmode.md, "Warm start"): the
        cells its chains proved free (occupied on the conservative grid, crossed by a collision-free
        piece of a scored path) and the reward table (NaN: not queried)."""
        w = self.world
        free = (w.occ & ~self.blocked) if self.blocked is not None else np.zeros_like(w.occ)
        rewards = self.table.R if self.table is not None else np.full((w.ny, w.nx, w.n_actions), np.nan)
        save_npz(path, {"kind": np.array("rl_experience"), "free": free, "rewards": rewards,
                        "resolution": np.array(w.res), "n_actions": np.array(w.n_actions),
                        "map_id": np.array(w.map.id)})

    def _load_experience(self, path: str) -> None:
        w = self.world
        try:
            d = np.load(path, allow_pickle=False)
        except FileNotFoundError:
            raise ValueError(f"{path}: no experience file beside the model (warm_experience needs one: "
                             "the model must be saved by this version)") from None
        if str(d["kind"]) != "rl_experience":
            raise ValueError(f"{path}: not an RL experience file")
        if d["free"].shape != w.occ.shape or d["rewards"].shape != (w.ny, w.nx, w.n_actions) \
                or abs(float(d["resolution"]) - w.res) > 1e-12:
            raise ValueError(f"{path}: grid {d['free'].shape} / actions {d['rewards'].shape[-1]} / resolution "
                             f"{float(d['resolution'])} do not match this run's {w.occ.shape} / {w.n_actions} / {w.res}")
        if str(d["map_id"]) != w.map.id:
            raise ValueError(f"{path}: an experience of map {d['map_id']}, this run is on {w.map.id}")
        if self.blocked is not None:
            self.blocked &= ~d["free"]
        if self.table is not None:
            known = ~np.isnan(d["rewards"])
            self.table.R[known] = d["rewards"][known]
        self.info["warm_free_cells"] = int(d["free"].sum())
        self.info["warm_rewards"] = int((~np.isnan(d["rewards"])).sum())

    def _record_agent_info(self) -> None:
        self.info["q_updates"] = int(self.agent.updates)


@register
class DQSMODE(QSMODE):
    """QSMODE with the Q-table replaced by a deep Q-network (paper Sect. 5.3.3-5.3.5, Algorithm 1)."""

    name = "DQSMODE"
    reference = "Reda et al. 2025, Artif. Intell. Rev. 58:142, Sect. 5.3.3-5.3.5, Algorithm 1, Table 1"
    #: The learning configuration's values, each written once (the literal reading's are
    #: DQN_LITERAL); settings of one network only are grouped under it (see check()).
    defaults = {
        **{k: v for k, v in QSMODE.defaults.items() if k != "alpha"},  # Eq. (20) has no alpha
        # Algorithm 1 and Table 1, both networks
        "replay_memory": 1000,      # n_m
        "batch_size": 32,           # n_b
        "n_freq": 5,                # target network copied every N_freq training steps
        "dqn_steps": 1,             # gradient steps per RL phase (-1: one per transition, the paper)
        # open in the paper; the learning configuration's values (studies/study_rl.md), the literal's in DQN_LITERAL
        "learning_rate": 3e-3,      # Adam step size (literal: 1e-3, MATLAB's default)
        "dqn_input": "cell",        # "cell": a network on a learned table of the cells (planners/_cell_dqn.py);
                                    # "xy": the scaled cell centre, the paper's (planners/_dqn.py)
        "dqn_hidden": [32, 32],     # two hidden sizes; [] = the paper's NH1 = round(2/3 * 2 + n_a), NH2 = ceil(NH1 / 2)
        "dqn_value_scale": 100.0,   # outputs scaled by this (literal: 1, raw Q values; <= 0: automatic)
        "dqn_untried_target": True,  # untried actions trained towards the Q start (literal: false)
        "dqn_target": "chain_return",  # "chain_return": the chain's discounted return; "td": Eq. (20) (literal)
        # the cell network only (dqn_input "cell"); the value each must keep with the xy network: CELL_ONLY
        "dqn_known": "replay",      # tried actions: those the replay memory holds ("experienced": ever taken)
        "dqn_chain_store": "held",  # chains stored again when the memory may have overwritten them ("once")
    }
    #: The cell network's own settings, with the value each must have when the xy network runs.
    CELL_ONLY = {"dqn_known": "experienced", "dqn_chain_store": "once"}

    choices = {**QSMODE.choices, "dqn_input": ("xy", "cell"), "dqn_target": ("td", "chain_return"),
               "dqn_known": ("experienced", "replay"), "dqn_chain_store": ("once", "held")}

    def check(self) -> None:
        from rp2b.planner import SettingsError
        s = self.settings
        hidden = [int(h) for h in s["dqn_hidden"]]
        if hidden and (len(hidden) != 2 or min(hidden) < 1):
            raise SettingsError(f"planner {self.name}: setting 'dqn_hidden' must be [] (the paper's NH1, NH2) or "
                                f"two positive sizes, got {s['dqn_hidden']!r}")
        if s["dqn_input"] != "cell":
            for k, neutral in self.CELL_ONLY.items():
                if s[k] != neutral:
                    raise SettingsError(f"planner {self.name}: setting {k!r} = {s[k]!r} applies to the cell network "
                                        f"only (dqn_input = 'cell'); with dqn_input = {s['dqn_input']!r} it must be "
                                        f"{neutral!r}")

    def _make_agent(self, rng: np.random.Generator):
        s = self.settings
        scale = float(s["dqn_value_scale"])
        if scale <= 0:   # automatic: the size of the pessimistic start, so targets lie in about [-1, 0]
            scale = abs(float(s["reward_floor"]) / (1.0 - float(s["gamma"])))
        hidden = tuple(int(h) for h in s["dqn_hidden"]) or None       # checked in check()
        if s["dqn_input"] == "cell":
            from ._cell_dqn import CellDQN
            return CellDQN(self.world, rng, s["gamma"], s["replay_memory"], s["batch_size"], s["n_freq"],
                           s["learning_rate"], hidden or (32, 32), scale, self._q0(), bool(s["dqn_untried_target"]),
                           known=s["dqn_known"], track_experienced=bool(s["save_model_path"]))
        from ._dqn import DQNAgent
        return DQNAgent(self.world, rng, s["gamma"], s["replay_memory"], s["batch_size"], s["n_freq"],
                        s["learning_rate"], hidden=hidden,
                        value_scale=scale,
                        q0=self._q0(), untried_target=bool(s["dqn_untried_target"]))

    def _learn(self, s, a, r, s2, done) -> None:
        self.agent.remember(s, a, r, s2, done)
        n = len(a) if self.settings["dqn_steps"] < 0 else self.settings["dqn_steps"]
        self.agent.train(self.rng, n)

    def _rollout(self):
        return self.agent.rollout_waypoints(self.problem.nd, self.settings["c2_max"], self.blocked,
                                            self.settings["rollout_rule"] == "no_revisit")

    def _learn_chains(self, ids: np.ndarray) -> int:
        """Mode 2 in cells mode: the chains of the population's individuals not stored before go
        into the replay memory (each candidate's chain once), then the training steps."""
        returns = self.settings["dqn_target"] == "chain_return"
        if not hasattr(self, "_stored"):
            self._stored = np.zeros(0, bool)
            self._stored_at = np.zeros(0, np.int64)
        top = int(ids.max()) + 1
        if top > len(self._stored):
            size = max(2 * len(self._stored), top)
            grown = np.zeros(size, bool)
            grown[:len(self._stored)] = self._stored
            self._stored = grown
            at = np.zeros(size, np.int64)
            at[:len(self._stored_at)] = self._stored_at
            self._stored_at = at
        ag = self.agent
        # a chain is stored again ("held") once the memory may have overwritten its first entry (it
        # was stored more than `capacity` writes ago), so the population's chains stay held
        new = unstored_ids(ids, self._stored, self._stored_at, int(getattr(ag, "written", 0)),
                           int(getattr(ag, "capacity", 0)),
                           self.settings["dqn_chain_store"] == "held")
        c = self.chains
        if hasattr(self.agent, "remember_chains"):      # the cell network: straight from the chain pool
            n = self.agent.remember_chains(c.pool, c.start[new], c.count[new], returns)
        else:
            tr = c.transitions(new, returns=returns)
            self.agent.remember(*tr[:5], returns=tr[5] if returns else None)
            n = len(tr[1])
        self._train()
        return n

    def _train(self) -> None:
        n = self.settings["dqn_steps"]
        self.agent.train(self.rng, n if n >= 0 else 1)

    def _record_agent_info(self) -> None:
        self.info["gradient_steps"] = int(self.agent.train_steps)
        self.info["target_syncs"] = int(self.agent.syncs)
        self.info["last_loss"] = self.agent.last_loss


class _FreeFlags:
    """Collision-free flags of the population's paths by individual id (waypoint-transition mode,
    where no chains are kept; only the rollout-success share uses them). The test is
    :class:`ChainCache`'s: a path is collision free when its cost equals its length."""

    def __init__(self, cost_model):
        self.cost_model = cost_model
        self.flags: dict[int, bool] = {}

    def any_free(self, X: np.ndarray, ids: np.ndarray, f: np.ndarray) -> bool:
        flags = self.flags
        new = [i for i, k in enumerate(ids.tolist()) if k not in flags]
        if len(flags) > 2 * len(ids) + 64:
            keep = set(ids.tolist())
            self.flags = flags = {k: v for k, v in flags.items() if k in keep}
        if new:
            ok = polyline_lengths(self.cost_model.samples(X[new])) == f[new]
            for j, i in enumerate(new):
                flags[int(ids[i])] = bool(ok[j])
        return any(flags[k] for k in ids.tolist())


#: The network of the learning configuration: DQSMODE's defaults of the settings DQN_LITERAL changes
#: (chosen from the measurement in studies/study_rl.md: the tried actions are those the replay memory
#: holds, the population's chains are stored again when the memory may have overwritten them, and the
#: memory and batch are the paper's n_m and n_b).
DQN_LEARNING = {k: DQSMODE.defaults[k] for k in DQN_LITERAL}

register_variant("QSMODE-literal", QSMODE, studies=("rl",),
                 reference=QSMODE.reference + "; the RL part as the text reads (docs/qsmode.md)", **RL_LITERAL)
register_variant("DQSMODE-literal", DQSMODE, studies=("rl",),
                 reference=DQSMODE.reference + "; the RL part as the text reads (docs/qsmode.md)",
                 **RL_LITERAL, **DQN_LITERAL)
register_variant("DQSMODE-first-learning", DQSMODE,
                 reference=DQSMODE.reference + "; the first learning configuration of its network (studies/study_rl.md)",
                 **DQN_FIRST_LEARNING)
