"""CSOA: cat swarm optimisation (Chu, Tsai & Pan 2006), inertia form of Thomas et al. (2018).

Every iteration round(MR * N) randomly chosen cats are in tracing mode and
the others in seeking mode (MR is Chu et al.'s mixture ratio, the share of
tracing cats). All moves of an iteration are scored in one call.

- Seeking mode (Chu et al., Sec. 3.1): with SPC (self-position considering)
  the cat's own position is one of SMP candidates and SMP - 1 copies are
  made; in each copy round(CDC * dim) random coordinates are changed by
  plus or minus SRD times their present value (sign at random), then
  clipped. With FS_max / FS_min the largest / smallest candidate cost, a
  candidate is chosen by roulette with P_j = (FS_max - FS_j) / (FS_max -
  FS_min) (all P_j = 1 if the costs are equal) and the cat moves there.
- Tracing mode (Sec. 3.2): v <- w v + r c (x_best - x), r uniform in [0, 1]
  per coordinate, v clamped to +-vmax, x <- x + v, clipped; x_best is the
  best position found so far. The inertia w decreases linearly from w_max
  to w_min over the run's expected number of iterations (from the budget).

Initial velocities are uniform in +-vmax with vmax = v0_frac * (ub - lb).

The random draws are numpy's Generator calls; the copies, moves, clipping
and the seeking cats' roulette run in compiled kernels (:func:`_ask_moves`,
:func:`_tell_update`) that perform the same floating-point operations in
the same order as the array expressions they stand for, so seeded runs give
the same numbers as a plain numpy formulation.

Settings (paper Table 1): c = 2.05, w from 0.9 to 0.4, MR = 0.8, SMP = 15,
CDC = 0.8, SRD = 0.1, initial velocity 25 % of the bounds range,
population 30.
"""
from __future__ import annotations

import math

import numpy as np

from rp2b.compiled import njit
from rp2b.planner import AskTellPlanner, SettingsError
from rp2b.registry import register

from ._common import clip_value, linear_schedule, random_indices, uniform_population


@njit
def _ask_moves(X, V, seek, trace, nc, cols, sgn, R, w, c, f_lo, f_hi, best_x, vmax, lb, ub):
    """One iteration's candidates: the seeking cats' copies (rows a * nc .. a * nc + nc - 1
    for seeking cat a) with coordinates ``cols`` scaled by ``f_lo`` (sign draw < 0.5) or
    ``f_hi``, then the tracing cats' moves; the tracing cats' velocities are updated in
    ``V``. Every candidate is clipped to the box."""
    D = X.shape[1]
    ns, nt = seek.size, trace.size
    k = cols.shape[1]
    out = np.empty((ns * nc + nt, D))
    for a in range(ns):
        s = seek[a]
        for b in range(nc):
            row = a * nc + b
            for d in range(D):
                out[row, d] = X[s, d]
            for m in range(k):
                col = cols[row, m]
                out[row, col] = out[row, col] * (f_lo if sgn[row * k + m] < 0.5 else f_hi)
            for d in range(D):
                out[row, d] = clip_value(out[row, d], lb[d], ub[d])
    base = ns * nc
    for i in range(nt):
        t = trace[i]
        for d in range(D):
            v = w * V[t, d] + R[i, d] * c * (best_x[d] - X[t, d])
            if v != v:                 # np.clip keeps NaN
                pass
            elif v < -vmax[d]:
                v = -vmax[d]
            elif v > vmax[d]:
                v = vmax[d]
            V[t, d] = v
            out[base + i, d] = clip_value(X[t, d] + v, lb[d], ub[d])
    return out


@njit
def _tell_update(X, f, Xb, fb, seek, trace, nc, spc, U):
    """Tracing cats take their new positions; each seeking cat moves to one of its
    candidates (its copies, plus its own position with SPC) chosen by roulette on
    P_j = (FS_max - FS_j) / (FS_max - FS_min) with the uniform ``U[a]``."""
    ns, nt = seek.size, trace.size
    D = X.shape[1]
    base = ns * nc
    for i in range(nt):
        t = trace[i]
        for d in range(D):
            X[t, d] = Xb[base + i, d]
        f[t] = fb[base + i]
    m = nc + 1 if spc else nc
    Cf = np.empty(m)
    cum = np.empty(m)
    for a in range(ns):
        s = seek[a]
        for b in range(nc):
            Cf[b] = fb[a * nc + b]
        if spc:
            Cf[nc] = f[s]
        hi = Cf[0]
        lo = Cf[0]
        for b in range(1, m):          # max / min propagating NaN, as numpy's
            v = Cf[b]
            if hi == hi and (v != v or v > hi):
                hi = v
            if lo == lo and (v != v or v < lo):
                lo = v
        span = hi - lo
        acc = 0.0
        for b in range(m):
            p = (hi - Cf[b]) / span if span > 0 else 1.0
            acc = p if b == 0 else acc + p
            cum[b] = acc
        u = U[a, 0] * cum[m - 1]
        cnt = 0
        for b in range(m):
            if cum[b] <= u:
                cnt += 1
        choice = min(cnt, m - 1)
        if choice < nc:
            r = a * nc + choice
            for d in range(D):
                X[s, d] = Xb[r, d]
            f[s] = fb[r]
        # else: the cat keeps its own position (and cost)


@register
class CSOA(AskTellPlanner):
    name = "CSOA"
    family = "metaheuristic"
    reference = ("Chu SC, Tsai PW, Pan JS (2006) Cat swarm optimization. PRICAI 2006, LNAI 4099, "
                 "pp 854-858; settings of Thomas et al. (2018) Eng Anal Bound Elem 91:60-72")
    defaults = {
        "pop_size": 30,
        "c": 2.05,       # tracing-mode acceleration constant (Table 1)
        "w_max": 0.9,    # inertia weight, start (Table 1)
        "w_min": 0.4,    # inertia weight, end (Table 1)
        "MR": 0.8,       # mixture ratio: share of cats in tracing mode (Table 1)
        "SMP": 15,       # seeking memory pool (Table 1)
        "CDC": 0.8,      # counts of dimension to change, share of coordinates (Table 1)
        "SRD": 0.1,      # seeking range of the selected dimension (Table 1)
        "v0_frac": 0.25, # initial / maximum velocity, fraction of (ub - lb) (Table 1)
        "SPC": True,     # self-position considering (Chu et al.)
    }

    def setup(self, problem, rng):
        s = self.settings
        N = s["pop_size"]
        if s["SMP"] < 2:
            raise SettingsError("CSOA needs SMP >= 2")
        self.lb, self.ub = problem.lb, problem.ub
        self.n_trace = int(round(s["MR"] * N))
        self.n_seek = N - self.n_trace
        self.n_copies = s["SMP"] - 1 if s["SPC"] else s["SMP"]
        self.n_change = max(1, min(problem.dim, int(round(s["CDC"] * problem.dim))))
        self.vmax = s["v0_frac"] * (self.ub - self.lb)
        per_iter = self.n_seek * self.n_copies + self.n_trace
        self.T = max(1, math.ceil((problem.max_fes - N) / per_iter))
        self.t = 0
        self.X = None
        self._no_cols = np.empty((0, self.n_change), dtype=np.int64)
        self._no_draws = np.empty(0)

    def ask(self):
        rng, s = self.rng, self.settings
        if self.X is None:
            return uniform_population(rng, self.lb, self.ub, s["pop_size"])
        N, D = self.X.shape
        perm = rng.permutation(N)
        self.trace_idx = perm[:self.n_trace]
        self.seek_idx = perm[self.n_trace:]
        # seeking: copies of each seeking cat, round(CDC*dim) coordinates scaled by (1 +- SRD)
        n_rows = self.seek_idx.size * self.n_copies
        if n_rows:
            cols = random_indices(rng, n_rows, D, self.n_change)
            sgn = rng.random(n_rows * self.n_change)
        else:
            cols, sgn = self._no_cols, self._no_draws
        # tracing
        w = linear_schedule(s["w_max"], s["w_min"], self.t, self.T)
        R = rng.random((self.trace_idx.size, D))
        return _ask_moves(self.X, self.V, self.seek_idx, self.trace_idx, self.n_copies, cols, sgn, R,
                          w, float(s["c"]), 1.0 - s["SRD"], 1.0 + s["SRD"], self.best_x, self.vmax,
                          self.lb, self.ub)

    def tell(self, X, f):
        if self.X is None:
            self.X, self.f = X.copy(), f.copy()
            self.V = self.rng.uniform(-1.0, 1.0, X.shape) * self.vmax
        else:
            ns = self.seek_idx.size
            U = self.rng.random((ns, 1)) if ns else self._no_draws.reshape(0, 1)
            _tell_update(self.X, self.f, X, f, self.seek_idx, self.trace_idx, self.n_copies,
                         bool(self.settings["SPC"]), U)
            self.t += 1
        i = int(np.argmin(f))
        if self.t == 0 or f[i] < self.best_f:
            self.best_f, self.best_x = float(f[i]), X[i].copy()
