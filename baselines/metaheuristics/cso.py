"""CSO: chicken swarm optimisation (Meng, Liu, Gao & Zhang 2014).

The swarm keeps each chicken's best position x_i and cost f_i. Every G
iterations the hierarchy is re-formed: the chickens are ranked by cost, the
best RN are roosters, the next HN hens, the rest chicks; every hen is given
a random rooster as group mate, MN random hens become mothers and every
chick follows a random mother. Each iteration all chickens move at once
(one scoring call for the whole swarm), from their best positions:

- rooster i (Eq. 1-2): x_i (1 + N(0, 1) sigma2) per coordinate, with
  sigma2 = 1 if f_i <= f_k and exp((f_k - f_i) / (|f_i| + eps)) otherwise, k
  a random other rooster; the paper calls sigma2 the standard deviation of
  the Gaussian and it is used as such;
- hen i (Eq. 3-5): x_i + S1 U (x_r1 - x_i) + S2 U (x_r2 - x_i), r1 its
  rooster, r2 a random chicken ranked above the hen (rooster or hen, not
  r1), S1 = exp((f_i - f_r1) / (|f_i| + eps)), S2 = exp(f_r2 - f_i), U
  uniform scalars in [0, 1];
- chick i (Eq. 6): x_i + FL (x_m - x_i), m its mother, FL uniform in
  [FL_min, FL_max].

A move replaces the chicken's best position when it is strictly better.
Coordinates outside the box are clipped.

Settings (paper Table 1): roosters 20 %, hens 60 %, chicks 20 % of the
swarm, mothers 10 % of the hens, G = 10, FL in [0.5, 0.9], population 30.
"""
from __future__ import annotations

import numpy as np

from rp2b.compiled import njit
from rp2b.planner import AskTellPlanner, SettingsError
from rp2b.registry import register

from ._common import clip_rows_inplace, uniform_population

_EPS = np.finfo(float).tiny
_EXP_MAX = 500.0  # keeps exp() and the moves finite; any such factor already throws the move onto the bounds


@njit
def _capped(a, cap):
    """np.minimum(a, cap) for a scalar (NaN stays NaN)."""
    return a if a != a or a <= cap else cap


@njit
def _partners(f, u, v, R, H, mate, rank, order, rooster_pos, eps, cap):
    """Each rooster's rival k and each hen's r2, and the (capped) exponents of
    sigma2 (roosters, Eq. 2), S1 and S2 (hens, Eq. 4-5)."""
    rn, hn = R.size, H.size
    k = np.empty(rn, np.int64)
    aR = np.empty(rn)
    for i in range(rn):
        j = int(u[i] * (rn - 1))
        j = R[j + (1 if j >= rooster_pos[i] else 0)]
        k[i] = j
        fr = f[R[i]]
        aR[i] = _capped((f[j] - fr) / (abs(fr) + eps), cap)
    r2 = np.empty(hn, np.int64)
    a1 = np.empty(hn)
    a2 = np.empty(hn)
    for i in range(hn):
        above = rank[H[i]]                  # chickens ranked above the hen (r1 among them)
        pick = int(v[i] * (above - 1))
        r2[i] = order[pick + (1 if pick >= rank[mate[i]] else 0)]   # skip r1's place
        fh = f[H[i]]
        a1[i] = _capped((fh - f[mate[i]]) / (abs(fh) + eps), cap)
        a2[i] = _capped(f[r2[i]] - fh, cap)
    return k, r2, aR, a1, a2


@njit
def _moves(X, f, R, H, C, mate, mother, k, r2, eR, e1, e2, u, Z, fl_min, fl_max, lb, ub):
    """The swarm's new positions (Eq. 1-6), clipped to the box like ``_common.clip``."""
    Y = X.copy()
    D = X.shape[1]
    rn, hn = R.size, H.size
    for i in range(rn):
        r = R[i]
        sig = 1.0 if f[r] <= f[k[i]] else eR[i]
        for d in range(D):
            Y[r, d] = X[r, d] * (1.0 + sig * Z[i, d])
    for i in range(hn):
        h, m1, m2 = H[i], mate[i], r2[i]
        S1 = e1[i] * u[rn + i]
        S2 = e2[i] * u[rn + hn + i]
        for d in range(D):
            xh = X[h, d]
            Y[h, d] = xh + S1 * (X[m1, d] - xh) + S2 * (X[m2, d] - xh)
    for i in range(C.size):
        c, m = C[i], mother[i]
        FL = fl_min + (fl_max - fl_min) * u[rn + 2 * hn + i]
        for d in range(D):
            Y[c, d] = X[c, d] + FL * (X[m, d] - X[c, d])
    clip_rows_inplace(Y, lb, ub)
    return Y


@register
class CSO(AskTellPlanner):
    name = "CSO"
    family = "metaheuristic"
    reference = ("Meng X, Liu Y, Gao X, Zhang H (2014) A new bio-inspired algorithm: chicken swarm "
                 "optimization. ICSI 2014, LNCS 8794, pp 86-94")
    defaults = {
        "pop_size": 30,
        "rooster_ratio": 0.2,  # RN / N (Table 1)
        "hen_ratio": 0.6,      # HN / N (Table 1)
        "mother_ratio": 0.1,   # MN / HN (Table 1)
        "G": 10,               # hierarchy re-formed every G iterations (Table 1)
        "fl_min": 0.5,         # chick following coefficient range (Table 1)
        "fl_max": 0.9,
    }

    def setup(self, problem, rng):
        s = self.settings
        N = s["pop_size"]
        self.rn = int(round(s["rooster_ratio"] * N))
        self.hn = int(round(s["hen_ratio"] * N))
        self.cn = N - self.rn - self.hn
        self.mn = max(1, int(round(s["mother_ratio"] * self.hn))) if self.hn else 0
        if self.rn < 2 or self.hn < 1 or self.cn < 0 or s["G"] < 1:
            raise SettingsError("CSO needs at least 2 roosters, 1 hen and G >= 1")
        self.lb, self.ub = problem.lb, problem.ub
        self._rooster_pos = np.arange(self.rn)
        self.t = 0
        self.X = None

    def _hierarchy(self):
        rng = self.rng
        order = np.argsort(self.f, kind="stable")
        rn, hn = self.rn, self.hn
        self.roosters = order[:rn]
        self.hens = order[rn:rn + hn]
        self.chicks = order[rn + hn:]
        self.order = order
        self.rank = np.empty_like(order)
        self.rank[order] = np.arange(order.size)
        self.mate = self.roosters[rng.integers(0, rn, hn)]
        mothers = self.hens[rng.permutation(hn)[:self.mn]]
        self.mother = mothers[rng.integers(0, self.mn, self.cn)] if self.cn else np.empty(0, int)

    def ask(self):
        rng, s = self.rng, self.settings
        if self.X is None:
            return uniform_population(rng, self.lb, self.ub, s["pop_size"])
        if self.t % s["G"] == 0:
            self._hierarchy()
        X, f = self.X, self.f
        R, H = self.roosters, self.hens
        rn, hn = R.size, H.size
        u = rng.random(rn + 2 * hn + self.chicks.size)   # every scalar draw of the iteration at once
        Z = rng.standard_normal((rn, X.shape[1]))         # the roosters' Gaussian factors
        v = rng.random(hn)                                # the hens' r2 picks
        k, r2, aR, a1, a2 = _partners(f, u, v, R, H, self.mate, self.rank, self.order,
                                      self._rooster_pos, _EPS, _EXP_MAX)
        # the exponentials stay numpy's (its SIMD exp may round differently from libm)
        return _moves(X, f, R, H, self.chicks, self.mate, self.mother, k, r2, np.exp(aR), np.exp(a1),
                      np.exp(a2), u, Z, float(s["fl_min"]), float(s["fl_max"]), self.lb, self.ub)

    def tell(self, X, f):
        if self.X is None:
            self.X, self.f = X.copy(), f.copy()
            return
        win = f < self.f
        self.X[win], self.f[win] = X[win], f[win]
        self.t += 1
