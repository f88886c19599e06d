"""Harris Hawks Optimization (HHO), Heidari et al. 2019.

A. A. Heidari, S. Mirjalili, H. Faris, I. Aljarah, M. Mafarja, H. Chen,
"Harris hawks optimization: Algorithm and applications", Future Generation
Computer Systems 97, 849-872 (2019).

The rabbit X_r is the best solution found so far. Each iteration every hawk
draws its escaping energy E = 2 E0 (1 - t/T), E0 ~ U(-1, 1) (Eq. 3), so
E in [-2, 2] with |E| <= 2 (1 - t/T), and moves by one of six rules
(J = 2 (1 - U(0, 1)) is the rabbit's jump strength, X_m the pod's mean):

- |E| >= 1, exploration (Eq. 1): with q >= 0.5,
  X <- X_rand - r1 |X_rand - 2 r2 X|; with q < 0.5,
  X <- (X_r - X_m) - r3 (lb + r4 (ub - lb));
- |E| < 1 and r >= 0.5: soft besiege if |E| >= 0.5 (Eq. 4),
  X <- (X_r - X) - E |J X_r - X|; hard besiege otherwise (Eq. 6),
  X <- X_r - E |X_r - X|;
- |E| < 1 and r < 0.5, besieges with progressive rapid dives: the hawk
  tries Y = X_r - E |J X_r - Z0| (Z0 = X if |E| >= 0.5, Eq. 7, else X_m,
  Eq. 12) and keeps it if F(Y) < F(X); otherwise it tries the Levy dive
  Z = Y + S * LF(D) (Eq. 8), S ~ U(0, 1)^D, and keeps Z if F(Z) < F(X);
  else it stays (Eq. 10).

LF (Eq. 9) is 0.01 u sigma / |v|^(1/beta), u, v ~ N(0, 1), beta = 1.5.
All scalar random numbers are drawn per hawk, as in the authors' reference
code. All hawks move together (``moves="together"``, the default): every
hawk moves from the pod as it was at the iteration's start (X_m and the
random hawk included); one iteration scores the moved hawks, then the dive
candidates Y, then the Levy candidates Z of the hawks whose Y failed, so
each iteration is up to three batches. A hawk
whose position did not change is not re-scored (the cost is deterministic).
The per-hawk rules run in one compiled kernel over the pod (:func:`_hho_moves`,
one :func:`_hawk_move` per hawk, with the pod's mean summed in numpy's order
and the moved hawks applied in the same pass), and the greedy dive
replacements are a kernel too; the random
draws and the Levy steps of Eq. (9) stay numpy's calls, and the kernels
perform the same floating-point operations in the same order as the array
expressions they stand for, so seeded runs give the same numbers as a plain
numpy formulation.

``moves="sequential"`` moves the hawks one after another in the order of the
authors' reference code (HHO.m): hawk i takes X_m and the random hawk from
the pod as it is when its turn comes (hawks 0 .. i-1 already moved this
iteration), and a diving hawk's Y (then, if Y failed, its Z) is asked alone,
scored and decided before hawk i+1 moves, so a dive test is a batch of one
row (two with ``accounting="reference"``). The rabbit is still updated only
at an iteration's start, when the moved hawks are scored. The iteration's
uniforms U are drawn at its start as in the default; the Levy step of a
failed Y is drawn when that hawk's Z is made. The hawks between two dives
move in one compiled call (:func:`_hho_advance`, X_m recomputed for every
hawk). The moved hawks are clipped at once, as in the default (HHO.m clips
them at the next iteration's start, so its later hawks see the unclipped
positions in X_m and as the random hawk).
t / T = FEs used / MaxFEs when the energies are drawn (``schedule="fes"``,
the default). All candidates, including Y and Z, are clipped to the box.

Two settings give the other readings of the schedule (docs/fidelity.md):
``schedule="iterations"`` counts t in iterations against T = MaxFEs /
pop_size, the iteration count of the authors' loop for a budget of N·T
evaluations; since the dives spend more than N evaluations per iteration,
the budget runs out before t reaches T and the energy never decays to 0.
``energy_decay=False`` draws E uniformly from [-energy, energy] throughout
(Table 1 of Reda et al. 2025 read literally: "escaping energy randomly
varies between [-2, 2]").

Two settings give the evaluation accounting of the authors' reference code
(HHO.m) under an FE budget that charges every call of the cost function:
``accounting="reference"`` scores every hawk at the start of each iteration,
moved or not, and asks each dive comparison F(candidate) < F(X) for the
hawk's own cost again, so a dive batch is the pairs (candidate, own
position); the hawk takes the cost just returned (equal to the known one, the
cost being deterministic), and every such row is charged to the budget like
any other. ``info["reevaluations"]`` counts the repeated rows of the
completed batches. ``clip_dives=False`` scores the dive candidates Y and Z
as computed, outside the box if they fall there (the cost model scores any
coordinates), and applies the box to the positions at the start of the next
iteration only; a hawk moved by clipping is scored again. The run's result
is still the problem's best over every scored row, which may then lie
outside the box. The defaults (``"distinct"``, ``True``) are the forms
described above. Every setting combines with ``moves="sequential"`` with
the same meaning.
"""
from __future__ import annotations

import math

import numpy as np

from planners.mode_kernels import column_mean
from rp2b.compiled import njit
from rp2b.planner import AskTellPlanner
from rp2b.problem import Problem
from rp2b.registry import register

from ._common import clip, uniform_population

__all__ = ["HHO", "levy_flight"]


def levy_flight(rng: np.random.Generator, shape, beta: float = 1.5, scale: float = 0.01) -> np.ndarray:
    """Levy-flight steps of HHO Eq. (9) (Mantegna's algorithm), array of ``shape``."""
    sigma = (math.gamma(1 + beta) * math.sin(math.pi * beta / 2)
             / (math.gamma((1 + beta) / 2) * beta * 2 ** ((beta - 1) / 2))) ** (1 / beta)
    u = rng.standard_normal(shape) * sigma
    v = rng.standard_normal(shape)
    return scale * u / np.abs(v) ** (1 / beta)


@njit
def _hawk_move(X, i, Xr, Xm, U, limit, lb, ub, clip_dives, out):
    """The move of hawk ``i`` from the pod X with the pod's mean Xm, given its uniforms
    U[:, i] (E0, J, q, r, r1, r2, r3, r4, the random hawk), written to ``out``: the clipped new
    position, or for a diving hawk its candidate Y (clipped only if ``clip_dives``).
    Returns (E, dive)."""
    n, d = X.shape
    e = limit * (2.0 * U[0, i] - 1.0)                      # Eq. (3), E0 ~ U(-1, 1)
    J = 2.0 * (1.0 - U[1, i])                              # jump strength
    ae = abs(e)
    dive = False
    if ae >= 1.0:                                          # exploration, Eq. (1)
        if U[2, i] >= 0.5:
            k = min(int(U[8, i] * n), n - 1)
            r1, r2 = U[4, i], U[5, i]
            for j in range(d):
                out[j] = X[k, j] - r1 * abs(X[k, j] - 2.0 * r2 * X[i, j])
        else:
            r3, r4 = U[6, i], U[7, i]
            for j in range(d):
                out[j] = (Xr[j] - Xm[j]) - r3 * (lb[j] + r4 * (ub[j] - lb[j]))
    elif U[3, i] >= 0.5:
        if ae >= 0.5:                                      # soft besiege, Eq. (4)
            for j in range(d):
                out[j] = (Xr[j] - X[i, j]) - e * abs(J * Xr[j] - X[i, j])
        else:                                              # hard besiege, Eq. (6)
            for j in range(d):
                out[j] = Xr[j] - e * abs(Xr[j] - X[i, j])
    else:                                                  # rapid dives: candidate Y
        dive = True
        if ae >= 0.5:                                      # Eq. (7)
            for j in range(d):
                out[j] = Xr[j] - e * abs(J * Xr[j] - X[i, j])
        else:                                              # Eq. (12)
            for j in range(d):
                out[j] = Xr[j] - e * abs(J * Xr[j] - Xm[j])
        if not clip_dives:
            return e, dive
    for j in range(d):
        v = out[j]
        if not v >= lb[j]:          # also catches NaN
            v = lb[j]
        elif v > ub[j]:
            v = ub[j]
        out[j] = v
    return e, dive


@njit
def _hho_moves(X, Xr, Xm, U, limit, lb, ub, clip_dives=True):
    """One HHO move for every hawk from the same pod X (:func:`_hawk_move`), given the
    per-hawk uniforms U (9, n): E0, J, q, r, r1, r2, r3, r4 and the random hawk. Returns the
    clipped new positions (for dive hawks: their candidate Y, clipped only if ``clip_dives``),
    the dive mask and E."""
    n, d = X.shape
    new = np.empty_like(X)
    dive = np.zeros(n, dtype=np.bool_)
    E = np.empty(n)
    for i in range(n):
        E[i], dive[i] = _hawk_move(X, i, Xr, Xm, U, limit, lb, ub, clip_dives, new[i])
    return new, dive, E


@njit
def _hho_advance(X, stale, Xr, U, E, limit, lb, ub, clip_dives, start, y):
    """Sequential moves (HHO.m's order): hawks ``start``, ``start + 1``, ... move one after
    another, each from the pod as it is at that moment (X_m = X.mean(axis=0) in numpy's
    summation order, recomputed for every hawk, and the random hawk read from the current X),
    and each hawk that does not dive takes its new position in X at once (and becomes stale).
    Stops at the first diving hawk: returns its index, with its candidate Y in ``y``, or n
    when every hawk has moved. E[i] receives each hawk's escaping energy."""
    n = X.shape[0]
    for i in range(start, n):
        e, dive = _hawk_move(X, i, Xr, column_mean(X), U, limit, lb, ub, clip_dives, y)
        E[i] = e
        if dive:
            return i
        X[i, :] = y
        stale[i] = True
    return n


@njit
def _hho_step(X, stale, Xr, U, limit, lb, ub, clip_dives=True):
    """:func:`_hho_moves` with X_m = X.mean(axis=0) (numpy's summation order), then every
    hawk that is not diving takes its new position (and becomes stale); returns E, the
    diving hawks and their candidates Y."""
    new, dive, E = _hho_moves(X, Xr, column_mean(X), U, limit, lb, ub, clip_dives)
    n, d = X.shape
    nd = 0
    for i in range(n):
        if dive[i]:
            nd += 1
    idx = np.empty(nd, np.int64)
    Y = np.empty((nd, d))
    m = 0
    for i in range(n):
        if dive[i]:
            idx[m] = i
            for j in range(d):
                Y[m, j] = new[i, j]
            m += 1
        else:
            for j in range(d):
                X[i, j] = new[i, j]
            stale[i] = True
    return E, idx, Y


@njit
def _keep_better(X, f, dive, Xb, fb):
    """Each diving hawk takes its candidate if strictly better (Eq. 10); returns the
    hawks whose candidate failed and those candidates."""
    d = X.shape[1]
    nf = 0
    for m in range(dive.size):
        if not fb[m] < f[dive[m]]:
            nf += 1
    idx = np.empty(nf, np.int64)
    Y = np.empty((nf, d))
    q = 0
    for m in range(dive.size):
        h = dive[m]
        if fb[m] < f[h]:
            for j in range(d):
                X[h, j] = Xb[m, j]
            f[h] = fb[m]
        else:
            idx[q] = h
            for j in range(d):
                Y[q, j] = Xb[m, j]
            q += 1
    return idx, Y


@register
class HHO(AskTellPlanner):
    """Harris Hawks Optimization; ``self.iterations`` counts complete iterations."""

    name = "HHO"
    family = "metaheuristic"
    reference = ("A. A. Heidari, S. Mirjalili, H. Faris, I. Aljarah, M. Mafarja, H. Chen, "
                 "Harris hawks optimization: Algorithm and applications, "
                 "Future Generation Computer Systems 97:849-872, 2019")
    kind = "waypoint"
    defaults = {
        "pop_size": 30,     # hawks (population 30, Reda et al. 2025 Table 1)
        "energy": 2.0,      # E = energy * E0 * (1 - t/T), E0 ~ U(-1, 1)  (Eq. 3)
        "levy_beta": 1.5,   # beta of the Levy flight (Eq. 9)
        "levy_scale": 0.01,  # the constant 0.01 of Eq. (9)
        "schedule": "fes",   # t / T = FEs used / MaxFEs; "iterations": t iterations of T = MaxFEs / pop_size
        "energy_decay": True,  # False: E ~ U(-energy, energy) without the factor (1 - t/T)
        "accounting": "distinct",  # "reference": also charge the re-evaluations of HHO.m (every hawk
                                   # each iteration, the hawk's own cost in every dive comparison)
        "clip_dives": True,  # False: the dive candidates Y, Z are scored unclipped (box applied next iteration)
        "moves": "together",  # "sequential": hawk after hawk within an iteration, each from the pod as it
                              # is then and a diving hawk decided before the next moves (HHO.m's order)
    }
    choices = {"schedule": ("fes", "iterations"), "accounting": ("distinct", "reference"),
               "moves": ("together", "sequential")}

    def setup(self, problem: Problem, rng: np.random.Generator) -> None:
        if self.settings["pop_size"] < 1:
            raise ValueError("HHO needs pop_size >= 1")
        self.problem = problem
        self.lb, self.ub = problem.lb, problem.ub
        self.n = int(self.settings["pop_size"])
        self.X = uniform_population(rng, self.lb, self.ub, self.n)
        self.f = np.full(self.n, np.inf)
        self.stale = np.ones(self.n, dtype=bool)    # positions whose cost is not known yet
        self.rabbit: np.ndarray | None = None
        self.rabbit_f = np.inf
        self._stage = "move"
        self._rows = np.arange(self.n)
        self._generation = 0
        self.last_energy: np.ndarray | None = None
        self.last_limit: float | None = None
        self._reference = self.settings["accounting"] == "reference"
        self._clip_dives = bool(self.settings["clip_dives"])
        self._sequential = self.settings["moves"] == "sequential"

    # ------------------------------------------------------------ one iteration
    def _update_rabbit(self) -> None:
        i = int(np.argmin(self.f))
        if self.f[i] < self.rabbit_f:
            self.rabbit_f, self.rabbit = float(self.f[i]), self.X[i].copy()

    def _move(self) -> None:
        """Start an iteration: update the rabbit, draw the energies and move every hawk
        (Eqs. 1-12), or with ``moves="sequential"`` the hawks up to the first diving one;
        prepares the dive candidates Y."""
        self._update_rabbit()
        p, s, n = self.problem, self.settings, self.n
        if not s["energy_decay"]:
            limit = float(s["energy"])
        elif s["schedule"] == "iterations":
            limit = s["energy"] * max(0.0, 1.0 - self._generation / max(p.max_fes // n, 1))
        else:
            limit = s["energy"] * max(0.0, 1.0 - p.fes / p.max_fes)
        U = self.rng.random((9, n))        # E0, J, q, r, r1, r2, r3, r4, random hawk
        if self._sequential:
            self._U, self._next, self._y = U, 0, np.empty(p.dim)
            self.last_energy, self.last_limit = np.full(n, np.nan), limit
            self._generation += 1
            self._advance()
            return
        if self._clip_dives:
            E, self._dive, self._Y = _hho_step(self.X, self.stale, self.rabbit, U, limit, self.lb, self.ub)
        else:
            E, self._dive, self._Y = _hho_step(self.X, self.stale, self.rabbit, U, limit, self.lb, self.ub,
                                               False)
        self.last_energy, self.last_limit = E, limit
        self._stage = "dive_y" if self._dive.size else "move"
        self._generation += 1
        self.info["dives"] = self.info.get("dives", 0) + int(self._dive.size)

    def _advance(self) -> None:
        """moves="sequential": move the hawks from ``self._next`` on, one after another, up to
        the next diving hawk, whose candidate Y is then asked alone (stage "dive_y"); when
        every hawk has moved, the next iteration starts with the scores of the moved hawks."""
        i = _hho_advance(self.X, self.stale, self.rabbit, self._U, self.last_energy, self.last_limit,
                         self.lb, self.ub, self._clip_dives, self._next, self._y)
        if i == self.n:
            self._stage = "move"
            return
        self._next = i + 1
        self._dive, self._Y = np.array([i]), self._y[None, :].copy()
        self._stage = "dive_y"
        self.info["dives"] = self.info.get("dives", 0) + 1

    def _dives_done(self) -> None:
        if self._sequential:
            self._advance()
        else:
            self._stage = "move"

    def _with_own_costs(self, C: np.ndarray, hawks: np.ndarray) -> np.ndarray:
        """accounting="reference": each candidate row followed by its hawk's current position,
        (C_1, X_h1, C_2, X_h2, ...), the order of HHO.m's comparisons F(C) < F(X)."""
        B = np.empty((2 * C.shape[0], C.shape[1]))
        B[0::2] = C
        B[1::2] = self.X[hawks]
        return B

    def _own_costs(self, X: np.ndarray, f: np.ndarray, hawks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Split a batch of :meth:`_with_own_costs`: the hawks take the costs just returned for
        their positions (equal to the stored ones, the cost being deterministic); returns the
        candidates and their costs."""
        self.f[hawks] = f[1::2]
        self.info["reevaluations"] = self.info.get("reevaluations", 0) + int(hawks.size)
        return np.ascontiguousarray(X[0::2]), np.ascontiguousarray(f[0::2])

    def ask(self) -> np.ndarray:
        while True:
            if self._stage == "move":
                if not self._clip_dives:   # the box is applied to the positions at an iteration's start
                    inside = clip(self.X, self.lb, self.ub)
                    self.stale |= np.any(inside != self.X, axis=1)
                    self.X[:] = inside
                if self._reference:        # HHO.m scores every hawk at an iteration's start
                    self._repeats = int(self.n - np.count_nonzero(self.stale))
                    self.stale[:] = True
                self._rows = np.flatnonzero(self.stale)
                if self._rows.size:
                    return self.X[self._rows]
                self._move()             # every hawk's cost is known: next iteration
            elif self._stage == "dive_y":
                return self._with_own_costs(self._Y, self._dive) if self._reference else self._Y
            else:                         # "dive_z"
                return self._with_own_costs(self._Z, self._dive) if self._reference else self._Z

    def tell(self, X: np.ndarray, f: np.ndarray) -> None:
        if self._stage == "move":
            if self._reference:
                self.info["reevaluations"] = self.info.get("reevaluations", 0) + self._repeats
            self.f[self._rows] = f
            self.stale[self._rows] = False
            self._move()
        elif self._stage == "dive_y":
            if self._reference:
                X, f = self._own_costs(X, f, self._dive)
            failed, Y = _keep_better(self.X, self.f, self._dive, X, f)
            if failed.size:              # Eq. (8): Levy dive from Y for the hawks whose Y failed
                self._dive = failed
                S = self.rng.random(Y.shape)
                LF = levy_flight(self.rng, Y.shape, self.settings["levy_beta"], self.settings["levy_scale"])
                self._Z = clip(Y + S * LF, self.lb, self.ub) if self._clip_dives else Y + S * LF
                self._stage = "dive_z"
            else:
                self._dives_done()
        else:
            if self._reference:
                X, f = self._own_costs(X, f, self._dive)
            _keep_better(self.X, self.f, self._dive, X, f)
            self._dives_done()

    def solve(self, problem: Problem, rng: np.random.Generator) -> None:
        self._generation = 0
        try:
            super().solve(problem, rng)
        finally:  # one iteration = the moves of all hawks (one to three batches; sequential: one per dive test)
            self.info["batches"] = self.iterations
            self.iterations = self._generation
