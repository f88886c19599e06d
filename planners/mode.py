"""The MODE core: multi-operator differential evolution of the IMODE family.

Sallam, Elsayed, Chakrabortty & Ryan, "Improved multi-operator differential
evolution algorithm for solving unconstrained problems", IEEE CEC 2020
(IMODE), as used inside QSMODE/DQSMODE by Reda et al., Artificial
Intelligence Review 58:142 (2025), Section 5 and Algorithm 4. The exact
rules (population reduction, archive, F/CR memory, the three operators,
bound handling, binomial/exponential crossover, operator probabilities,
SQP local search) are those of the paper and of the authors' public code;
docs/qsmode.md gives each and every choice they leave open.

Everything population-wide works on the whole population at once, in the
compiled kernels of :mod:`planners.mode_kernels`: the random draws over the
population (parameters, operators, indices, crossover; two kernel calls per
generation on the run's ``Generator``, the same numbers as the equivalent
numpy calls) and the arithmetic between them (mutation, bound repair,
crossover masks, selection, archive and memory updates), which repeats the
plain numpy formulation's floating-point operations in the same order, so
seeded runs give bit-identical results. Candidates are scored only through
``problem.evaluate`` (one call per generation), so the budget is exact.

The core works on map problems (a block = one (x, y) waypoint, which always
travels as a unit in crossover) and on plain ``Problem.from_function``
problems (a block = one coordinate). Subclasses hook in after every
generation (:meth:`MODE._after_generation`, used by QSMODE/DQSMODE for the
RL part) and may replace the operator-probability rule
(:meth:`MODE._operator_probabilities`, used by IMODEII).
"""
from __future__ import annotations

import numpy as np

from planners import mode_fused as _fused
from planners import mode_kernels as _k
from planners.slsqp import minimize_slsqp
from rp2b.planner import Planner
from rp2b.problem import BudgetExhausted, Problem
from rp2b.registry import register
from rp2b.rng_handle import rng_handle

__all__ = ["MODE", "ModeState"]

N_OPS = 3


class _LocalBudgetSpent(Exception):
    """The local search used its share of the budget (internal)."""


class ModeState:
    """The population and adaptive memories of one run (plain arrays)."""

    def __init__(self):
        self.X: np.ndarray
        self.f: np.ndarray
        self.ids: np.ndarray          # a unique id per individual (new id when replaced)
        self.archive: np.ndarray
        self.MF: np.ndarray
        self.MCR: np.ndarray
        self.k = 0                    # current memory slot
        self.probs = np.full(N_OPS, 1.0 / N_OPS)
        self.op_successes = np.zeros(N_OPS, np.int64)   # successful trials per operator, so far
        self.p_ls = 0.1
        self.next_id = 0

    def new_ids(self, n: int) -> np.ndarray:
        ids = np.arange(self.next_id, self.next_id + n)
        self.next_id += n
        return ids


@register
class MODE(Planner):
    """Multi-operator DE with cubic-spline paths, the RL part off (the paper's MODE ablation).

    One generation (IMODE): sort by cost; draw (F, CR) per individual from
    the H-slot memory (CR sorted so the best gets the smallest); pick an
    operator per individual with probabilities p1..p3; mutate, repair bounds,
    cross over (binomial with probability ``binomial_rate``, else
    exponential, waypoint-wise); keep children that are strictly better,
    archiving the replaced parents; update the memory (weighted Lehmer mean)
    and the operator probabilities (improvement rates); shrink the
    population linearly in FEs; after ``ls_start`` of the budget run SLSQP
    from the global best with probability P_ls.
    """

    name = "MODE"
    family = "rl-de"
    studies = ("main", "rl")        # QSMODE and DQSMODE too (inherited): the rl study's reference
    reference = ("Reda et al. 2025, Artif. Intell. Rev. 58:142 (MODE core, Sect. 5); "
                 "Sallam et al. 2020, IEEE CEC (IMODE)")
    kind = "waypoint"
    #: The MODE core's numbers (docs/qsmode.md: values of the public QSMODE code / IMODE).
    defaults = {
        "n_init_factor": 12,        # N_init = 12 * nd (nd = waypoints; = dim for plain problems)
        "n_min": 6,                 # N_min, linear reduction in FEs
        "archive_rate": 2.6,        # archive capacity round(2.6 * N)
        "memory_factor": 20,        # H = 20 * nd memory slots
        "f_init": 0.2,              # initial memory value of F
        "cr_init": 0.2,             # initial memory value of CR
        "cr_sigma": 0.1,            # CR ~ Normal(mu_CR, 0.1)
        "f_gamma": 0.1,             # F ~ Cauchy(mu_F, 0.1)
        "phi12_rate": 0.25,         # operators 1, 2 draw phi from the best 25 %
        "phi3_rate": 0.5,           # operator 3 draws phi from the best 50 %
        "binomial_rate": 0.4,       # probability of binomial (else exponential) crossover
        "prob_min": 0.1,            # operator probability clipped to [0.1, 0.9]
        "prob_max": 0.9,
        "update_op_probs": True,    # False: the public QSMODE code (rates never assigned)
        "ls_start": 0.85,           # local search after 85 % of MaxFEs
        "p_ls": 0.1,                # P_ls per iteration
        "p_ls_fail": 0.01,          # P_ls after a failed local search
        "ls_budget": 0.02,          # at most 2 % of MaxFEs per local search
        "ls_fd_step": 1.4901161193847656e-08,  # relative forward-difference step (sqrt(eps))
        "straight_line_init": True, # individual 1 = the straight line (map problems)
    }

    # ------------------------------------------------------------------ helpers
    def _blocks(self, problem: Problem) -> tuple[int, int]:
        """(number of blocks, block size): waypoints on maps, coordinates otherwise."""
        if problem.nd is not None and problem.dim == 2 * problem.nd:
            return problem.nd, 2
        return problem.dim, 1

    def _phi_sizes(self, N: int) -> tuple[int, int]:
        """How many of the best individuals operators 1-2 and operator 3 draw phi from."""
        s = self.settings
        return max(int(round(s["phi12_rate"] * N)), 1), max(int(round(s["phi3_rate"] * N)), 2)

    def _archive_cap(self, N: int) -> int:
        """The archive's capacity for a population of N."""
        return int(round(self.settings["archive_rate"] * N))

    def _target_size(self, problem: Problem) -> int:
        s = self.settings
        frac = min(problem.fes / problem.max_fes, 1.0)
        return int(round(s["n_min"] + (self.n_init - s["n_min"]) * (1.0 - frac)))

    # ------------------------------------------------------------------ set-up
    def _initial_population(self, problem: Problem, rng: np.random.Generator) -> np.ndarray:
        X = rng.uniform(problem.lb, problem.ub, size=(self.n_init, problem.dim))
        if self.settings["straight_line_init"] and problem.map is not None:
            X[0] = problem.map.straight_line().reshape(-1)
        return X

    def _setup(self, problem: Problem, rng: np.random.Generator) -> None:
        s = self.settings
        _k.warm_up()
        self.problem, self.rng = problem, rng
        self.nb, self.bs = self._blocks(problem)
        self.n_init = max(int(s["n_init_factor"]) * self.nb, int(s["n_min"]), 4)
        st = ModeState()
        H = max(int(s["memory_factor"]) * self.nb, 1)
        st.MF = np.full(H, float(s["f_init"]))
        st.MCR = np.full(H, float(s["cr_init"]))
        st.p_ls = float(s["p_ls"])
        st.archive = np.empty((0, problem.dim))
        self.state = st
        self.info.update({"ls_runs": 0, "ls_successes": 0, "ls_fes": 0, "op_successes": [0] * N_OPS})
        X = self._initial_population(problem, rng)
        st.X, st.ids = X, st.new_ids(len(X))
        st.f = problem.evaluate(X)
        # the generation in two compiled calls (planners/mode_fused.py) where NumPy's tan and log are
        # the C library's and no subclass hooks into its steps (IMODEII draws its operator
        # probabilities between them)
        cls = type(self)
        self._fused = (cls._sample_parameters is MODE._sample_parameters
                       and cls._operator_probabilities is MODE._operator_probabilities
                       and cls._update_probs is MODE._update_probs
                       and cls._reduce_population is MODE._reduce_population
                       and _fused.libm_transcendentals())
        if self._fused:
            _fused.warm_up()

    # ------------------------------------------------------------------ sampling
    def _sample_parameters(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Sort the population by cost, then draw the generation's CR and F (before the clip of F
        at 1 and the sort of CR, which :func:`mode_kernels.draw_generation_counted` does)."""
        st, s = self.state, self.settings
        # the population in stable cost order; r ~ U{0..H-1}; CR ~ Normal(MCR[r], sigma) clipped to
        # [0, 1] (0 where MCR[r] == -1)
        st.X, st.f, st.ids, CR, muF, arg = _k.sort_and_draw_parameters(
            self._rng_handle(rng), st.X, st.f, st.ids, st.MF, st.MCR, float(s["cr_sigma"]))
        gamma = s["f_gamma"]
        # F = muF + gamma * tan(pi * (U(0,1) - 0.5)), rows with F <= 0 redrawn (in row order)
        F, bad = _k.cauchy_first(muF, gamma, np.tan(arg))
        while bad.size:
            bad = _k.cauchy_fill(F, muF, gamma, np.tan(_k.cauchy_arg(rng.random(bad.size))), bad)
        return F, CR

    def _rng_handle(self, rng: np.random.Generator) -> np.ndarray:
        """``rng`` for the compiled draws (:mod:`rp2b.rng_handle`), made once per Generator; the
        planner holds the Generator with it, which keeps the addresses valid."""
        h = self.__dict__.get("_handle")
        if h is None or h[0] is not rng:
            h = self._handle = (rng, rng_handle(rng))
        return h[1]

    def _operator_probabilities(self) -> np.ndarray:
        return self.state.probs

    # ------------------------------------------------------------------ one generation
    def _generation(self) -> None:
        if self._fused:
            self._fused_generation()
            return
        problem, rng, st, s = self.problem, self.rng, self.state, self.settings
        F, CR = self._sample_parameters(rng)
        X, f = st.X, st.f
        N = len(X)
        probs = np.asarray(self._operator_probabilities(), dtype=float)
        # F clipped at 1, CR sorted, the generation's other draws and the operators' counts
        F, op, phi12, phi3, r1, r2, r3, brand, mrand, jrand, start, u, self._last_op_counts = \
            _k.draw_generation_counted(self._rng_handle(rng), F, CR, probs,
                                       *self._phi_sizes(N), len(st.archive), self.nb)
        log_u, log_cr = np.log(u), np.log(CR)        # log 0 = -inf (solve() ignores division by zero)
        U = _k.make_trials(X, st.archive, F, CR, op, phi12, phi3, r1, r2, r3, problem.lb, problem.ub,
                           brand, float(s["binomial_rate"]), mrand, jrand, start, log_u, log_cr,
                           self.bs)
        fU = problem.evaluate(U)
        cap = self._archive_cap(N)
        rates, _, st.archive, st.next_id = _k.select_and_update(
            X, f, st.ids, U, fU, F, CR, op, st.MF, st.MCR, st.k, st.archive, cap, st.next_id,
            st.op_successes, N_OPS, bool(s["update_op_probs"]))     # adds this generation's successes
        if s["update_op_probs"]:
            self._update_probs(rates)
        st.k = (st.k + 1) % st.MF.size
        self._reduce_population()

    def _fused_generation(self) -> None:
        """:meth:`_generation` in two compiled calls around the scoring (:mod:`planners.mode_fused`):
        the same draws and the same bits."""
        problem, st, s = self.problem, self.state, self.settings
        h = self._rng_handle(self.rng)
        N = len(st.X)
        st.X, st.f, st.ids, U, F, CR, op, self._last_op_counts = _fused.generation_trials(
            h, st.X, st.f, st.ids, st.MF, st.MCR, float(s["cr_sigma"]), float(s["f_gamma"]), st.probs,
            *self._phi_sizes(N), st.archive,
            problem.lb, problem.ub, float(s["binomial_rate"]), self.nb, self.bs)
        fU = problem.evaluate(U)
        n_new = max(self._target_size(problem), int(s["n_min"]))
        st.X, st.f, st.ids, st.archive, st.next_id = _fused.generation_select(
            h, st.X, st.f, st.ids, U, fU, F, CR, op, st.MF, st.MCR, st.k, st.archive,
            self._archive_cap(N), st.next_id, st.op_successes, bool(s["update_op_probs"]), st.probs,
            float(s["prob_min"]), float(s["prob_max"]), n_new, self._archive_cap(n_new))
        st.k = (st.k + 1) % st.MF.size

    def _update_probs(self, rates: np.ndarray) -> None:
        """The operator probabilities from the rates, in place on ``state.probs``
        (:func:`planners.mode_kernels.probs_from_rates`, the one the fused generation calls)."""
        s = self.settings
        _k.probs_from_rates(rates, self.state.probs, float(s["prob_min"]), float(s["prob_max"]))

    def _reduce_population(self) -> None:
        st = self.state
        n_new = max(self._target_size(self.problem), int(self.settings["n_min"]))
        if n_new < len(st.X):
            st.X, st.f, st.ids = _k.take(st.X, st.f, st.ids, np.argsort(st.f, kind="stable")[:n_new])
            cap = self._archive_cap(n_new)
            if len(st.archive) > cap:
                sel = np.sort(self.rng.choice(len(st.archive), size=cap, replace=False))
                st.archive = st.archive[sel]

    # ------------------------------------------------------------------ local search
    def _maybe_local_search(self) -> None:
        problem, st, s = self.problem, self.state, self.settings
        if problem.fes < s["ls_start"] * problem.max_fes or self.rng.random() >= st.p_ls:
            return
        self.info["ls_runs"] += 1
        x0 = problem.best_x.copy()
        f0 = float(problem.best_cost)
        xb, fb = self._local_search(x0, f0)
        if fb < f0:
            self.info["ls_successes"] += 1
            w = int(np.argmax(st.f))
            st.X[w], st.f[w] = xb, fb
            st.ids[w] = st.new_ids(1)[0]
            st.p_ls = float(s["p_ls"])
        else:
            st.p_ls = float(s["p_ls_fail"])

    def _local_search(self, x0: np.ndarray, f0: float, budget: float | None = None) -> tuple[np.ndarray, float]:
        """Bounded SLSQP from x0 with at most ``budget`` (default ``ls_budget``) * MaxFEs evaluations.

        The objective and a batched forward-difference gradient (one
        ``problem.evaluate`` call of dim rows per gradient) are charged to
        the budget; BudgetExhausted propagates out of scipy.
        """
        problem, s = self.problem, self.settings
        cap = max(int((s["ls_budget"] if budget is None else budget) * problem.max_fes), 1)
        used = [0]
        best = [x0.copy(), f0]
        cache: dict[bytes, float] = {x0.tobytes(): f0}
        lb, ub = problem.lb, problem.ub

        def charge(rows: np.ndarray) -> np.ndarray:
            if used[0] + len(rows) > cap:
                raise _LocalBudgetSpent
            used[0] += len(rows)
            self.info["ls_fes"] += len(rows)
            vals = problem.evaluate(rows)
            i = int(np.argmin(vals)) if len(vals) > 1 else 0
            if vals[i] < best[1]:
                best[0], best[1] = rows[i].copy(), float(vals[i])
            return vals

        def fun(x):
            x = _k.clip_box(x, lb, ub)
            key = x.tobytes()
            if key not in cache:
                cache.clear()
                cache[key] = float(charge(x[None])[0])
            return cache[key]

        def jac(x):
            x = _k.clip_box(x, lb, ub)
            h, rows = _k.fd_rows(x, ub, float(s["ls_fd_step"]))
            f0x = cache.get(x.tobytes())
            if f0x is None:
                vals = charge(np.vstack([x[None], rows]))
                f0x, vals = vals[0], vals[1:]
                cache.clear()
                cache[x.tobytes()] = float(f0x)
            else:
                vals = charge(rows)
            return (vals - f0x) / h

        try:
            minimize_slsqp(fun, jac, x0, lb, ub, maxiter=10 ** 6, ftol=1e-12)
        except _LocalBudgetSpent:
            pass
        return best[0], best[1]

    # ------------------------------------------------------------------ main loop
    def _after_generation(self) -> None:
        """Hook for subclasses (the RL part of QSMODE/DQSMODE)."""

    def _finish(self) -> None:
        """Called once when the run ends (also when the budget ran out)."""

    def solve(self, problem: Problem, rng: np.random.Generator) -> None:
        # division by zero ignored for the run (log 0 of the crossover draws), once, not per generation
        with np.errstate(divide="ignore"):
            try:
                self._setup(problem, rng)
                while True:
                    self._generation()
                    self._maybe_local_search()
                    self._after_generation()
                    self.iterations += 1
            finally:
                st = getattr(self, "state", None)
                if st is not None:
                    self.info["op_successes"] = [int(v) for v in st.op_successes]
                if st is not None and hasattr(st, "f"):
                    self.info["final_population"] = int(len(st.X))
                    self.info["op_probs"] = [float(p) for p in st.probs]
                self._finish()
