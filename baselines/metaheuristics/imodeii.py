"""IMODEII: IMODE with Q-learning choosing the mutation operator.

Sallam, Elsayed, Chakrabortty & Ryan, "Multi-operator differential evolution
with reinforcement learning" (IMODEII), 2022; settings of the paper's
Table 1 (docs/qsmode.md): N_init = 10 * nd, N_min = 4,
CR_init = F_init = 0.2, archive rate A = 1.4, memory H = 18 * nd,
P_ls = 0.1; RL gamma = 0.85, alpha = 0.25.

The DE machinery is the MODE core of :mod:`planners.mode` (the three IMODE
operators, F/CR memory, archive, linear population reduction, SQP local
search). What IMODEII changes is how the operator probabilities are set:
instead of IMODE's improvement-rate rule, a Q-learning agent picks, once per
generation, which operator leads. The original's state/action/reward
definitions are not public; ours (documented in docs/qsmode.md, section
IMODEII) are:

- state: 2 x 2 = 4 states from (did the previous generation improve the
  population's best? yes/no) x (is the population diversity, the mean
  distance to the centroid over the bounds' diagonal, above half of its
  initial value? yes/no);
- action: the lead operator k in {1, 2, 3}; the generation then uses
  p_k = ``lead_prob`` and (1 - lead_prob)/2 for the other two operators;
- reward: the generation's improvement rate, mean over all children of
  max(0, f_parent - f_child) / |f_parent|;
- policy: epsilon-greedy with ``epsilon``; update Q(s,a) += alpha (r +
  gamma max Q(s',a') - Q(s,a)) once the next state is known.
"""
from __future__ import annotations

import numpy as np

from planners import mode_kernels as _k
from planners.mode import MODE, N_OPS
from rp2b.registry import register

__all__ = ["IMODEII"]


@register
class IMODEII(MODE):
    """IMODE with a Q-learning operator selector (Sallam et al. 2022; our state/action/reward design)."""

    name = "IMODEII"
    family = "metaheuristic"
    reference = "Sallam et al. 2022 (IMODEII); settings of Reda et al. 2025, Table 1"
    defaults = {
        **MODE.defaults,
        "n_init_factor": 10,        # N_init = 10 * nd
        "n_min": 4,                 # N_min
        "archive_rate": 1.4,        # A
        "memory_factor": 18,        # H = 18 * nd
        "f_init": 0.2,
        "cr_init": 0.2,
        "p_ls": 0.1,                # P_ls
        "straight_line_init": False,  # uniform initial population, like the other metaheuristics
        "rl_gamma": 0.85,           # discount factor
        "rl_alpha": 0.25,           # learning rate
        "epsilon": 0.1,             # exploration rate of the operator choice (our choice)
        "lead_prob": 0.8,           # probability of the chosen operator (our choice)
        "diversity_ratio": 0.5,     # diversity state threshold, relative to the initial diversity
    }

    def _diversity(self) -> float:
        """Mean distance of the population to its centroid over the bounds' diagonal."""
        X = self.state.X
        return float(_k.centroid_diversity(X, self._diag))

    def _rl_state(self, improved: bool) -> int:
        d = self._diversity()
        return 2 * int(improved) + int(d > self._div_threshold)

    def _setup(self, problem, rng) -> None:
        super()._setup(problem, rng)
        s = self.settings
        self._diag = float(np.linalg.norm(problem.ub - problem.lb))
        self._Q = np.zeros((4, N_OPS))
        self._div0 = max(self._diversity(), 1e-300)
        self._div_threshold = s["diversity_ratio"] * self._div0
        self._s = self._rl_state(False)
        self._a = 0
        self._best_before = float(np.min(self.state.f))
        self._pending_rates = np.zeros(N_OPS)
        self.info["lead_counts"] = [0] * N_OPS
        # the operator probabilities when operator a leads
        self._lead_probs = []
        for a in range(N_OPS):
            p = np.full(N_OPS, (1.0 - s["lead_prob"]) / (N_OPS - 1))
            p[a] = s["lead_prob"]
            self._lead_probs.append(p)

    def _operator_probabilities(self) -> np.ndarray:
        rng = self.rng
        if rng.random() < self.settings["epsilon"]:
            a = int(rng.integers(N_OPS))
        else:
            q = self._Q[self._s].tolist()
            m = max(q)
            best = [i for i, v in enumerate(q) if v == m]
            # = rng.choice(best), a uniform tie-break (no draw when there is no tie)
            a = best[int(rng.integers(len(best)))] if len(best) > 1 else best[0]
        self._a = a
        self.info["lead_counts"][a] += 1
        return self._lead_probs[a]

    def _update_probs(self, rates: np.ndarray) -> None:
        """Called by the core with the operators' improvement rates (after selection)."""
        self._pending_rates = rates

    def _generation(self) -> None:
        st = self.state
        f_before_min = float(st.f.min())
        super()._generation()
        # reward: the generation's improvement rate over all children (core passes per-op rates)
        rates, counts = self._pending_rates.tolist(), self._last_op_counts.tolist()
        r = sum(x * c for x, c in zip(rates, counts)) / max(float(sum(counts)), 1.0)
        best = float(st.f.min())
        improved = best < min(self._best_before, f_before_min)
        self._best_before = best
        s2 = self._rl_state(improved)
        sa = self.settings
        Q = self._Q
        q = Q[self._s, self._a]
        Q[self._s, self._a] = q + sa["rl_alpha"] * (r + sa["rl_gamma"] * Q[s2].max() - q)
        self._s = s2
