"""CMA-ES, Hansen & Ostermeier 2001, compiled.

N. Hansen, A. Ostermeier, "Completely Derandomized Self-Adaptation in
Evolution Strategies", Evolutionary Computation 9(2), 159-195 (2001).

The (mu_W, lambda)-CMA-ES of the 2001 paper: weighted recombination of the
mu = lambda/2 best of lambda = 4 + floor(3 ln n) offspring, cumulative
step-size adaptation (c_sigma, d_sigma = 1/c_sigma + 1) and the rank-one
covariance update through the evolution path (c_c = 4/(n + 4),
c_cov = 2/(n + sqrt 2)^2), n the search dimension. The strategy is the one
``CMAES-cma`` (module ``cmaes_cma``) runs through the ``cma`` package, with
the same parameters (:func:`cmaes_parameters`), the same start, the same box
map and the same restart rule, written as two compiled (numba) kernels, one
per ``ask`` and one per ``tell``. ``cma``'s ask/tell costs about 20 times the
scoring of its 8-15 offspring per generation on these maps; the kernels cost
less than the scoring (``python -m rp2b bench --suite metaheuristics``).

One generation, in the coordinates u = x / (ub - lb) (cma's ``CMA_stds``
scaling, so that the initial covariance is the identity):

- sample z_k ~ N(0, I) from the run's Generator, y_k = B D z_k,
  u_k = m + sigma y_k (k = 1..lambda);
- map u_k (ub - lb) into the box with :class:`LinQuadBox` (cma's
  ``BoundTransform``) and score it; the strategy learns from the unmapped u_k;
- weights w_i = ln((lambda + 1)/2) - ln i for the mu best, normalised to sum
  1, mu_eff = 1 / sum w_i^2; m <- m + sigma y_w with y_w = sum w_i y_(i);
- p_sigma <- (1 - c_sigma) p_sigma + sqrt(c_sigma (2 - c_sigma) mu_eff) B D^-1 B^T y_w;
- h_sigma = 1 if |p_sigma| / sqrt(1 - (1 - c_sigma)^(2 (g + 1))) / chi_n < 1.4 + 2/(n + 1);
- p_c <- (1 - c_c) p_c + h_sigma sqrt(c_c (2 - c_c) mu_eff) y_w;
- C <- (1 - c_cov + (1 - h_sigma) c_cov c_c (2 - c_c)) C + c_cov p_c p_c^T (rank one only);
- sigma <- sigma exp(min(1, (c_sigma / d_sigma) (|p_sigma| / chi_n - 1))), chi_n =
  sqrt(n) (1 - 1/(4n) + 1/(21 n^2)) (the cap at e^1 per generation is cma's);
- B, D from the eigendecomposition of C, lazily as cma does: after
  0.5 / (n c_cov) generations at the earliest.

Restart rule: the ES is restarted from a new uniform mean with the same
settings (``restart=True``, the default) when one of these criteria fires,
cma's default ones with cma's default thresholds; ``info["restarts"]``
counts the restarts and ``info["stops"]`` the criteria that caused them:

- ``tolfun``: the range of the current f-values and of the best f-values of
  the last 10 + ceil(30 n / lambda) generations below 1e-11;
- ``tolfunhist``: that history full and its range below 1e-12;
- ``tolx``: sigma p_c and sigma sqrt(diag C) below 1e-11 in every coordinate;
- ``tolupsigma``: sigma sqrt(max eig C) above 1e20 sigma_0;
- ``conditioncov``: the condition number of C above 1e14;
- ``noeffectaxis``: m + 0.1 sigma D_i b_i equals m, axis i = g mod n;
- ``noeffectcoord``: m_j + 0.2 sigma sqrt(C_jj) equals m_j for some j;
- ``tolstagnation``: after 100 + 100 n^1.5 / lambda generations, the median of
  the most recent 20 % of the per-generation best and median f-values no
  better than that of the oldest 20 % of that window;
- ``tolflatfitness``: the best and the ceil(lambda / 4)-th best f-value equal
  in two generations in a row.

These are the criteria as cma's documentation defines them; the details of
cma's bookkeeping (which generation a history starts at, its exact window
lengths) are not reproduced, so a restart may come a few generations earlier
or later than under cma. ``restart=False`` ends the run at the first stop.
The implementation differs from ``CMAES-cma`` in its random stream (one
(lambda, n) block of normals per generation) and its floating-point order,
so the two give different runs of the same strategy; docs/baselines.md
compares their final costs on the 50 maps at the full budget (Wilcoxon test
over the maps).

Start: mean uniform in the box (or its centre, ``x0="centre"``), sigma0 = 0.3
(ub - lb) per coordinate. The budget is enforced by the problem.
"""

from __future__ import annotations

import math

import numpy as np

from rp2b.compiled import njit
from rp2b.planner import AskTellPlanner
from rp2b.problem import Problem
from rp2b.registry import register

from ._common import clip

__all__ = ["CMAES", "CMAES_DEFAULTS", "LinQuadBox", "cmaes_parameters", "STOP_NAMES"]


class LinQuadBox:
    """cma's periodic linear-quadratic box map over a whole population at once.

    The map of ``cma.transformations.BoxConstraintsLinQuadTransformation``
    (cma 4.6.0, default margin widths), coordinate-wise for finite bounds
    lb < ub, with w = ub - lb, al = min(w/2, max(1, |lb|)/20) and
    au = min(w/2, max(1, |ub|)/20), applied in this order:

    1. shift by whole periods r = 2 (w + al + au) into [s, s + r),
       s = lb - 2 al - w/2, where y < s or y > ub + 2 au + w/2;
    2. mirror at ub + au where y > ub + au;
    3. mirror at lb - al where y < lb - al;
    4. y = lb + (y - (lb - al))^2 / (4 al) where y < lb + al;
    5. y = ub - (y - (ub + au))^2 / (4 au) where y > ub - au;

    the identity elsewhere. Each step is written with the same operations as
    cma's, and the constants are computed with cma's expressions, so the
    result equals cma's bit for bit. Calling it maps genotypes of shape
    (..., n) (an array or a list of rows; a new array is returned, the input
    is not modified). The constants are computed once per box; the map runs
    in one compiled pass over the population (cma's own version makes about
    25 masked numpy calls per population, which cost more than the
    arithmetic at lambda x n = 15 x 40).

    >>> box = LinQuadBox(np.array([0.0]), np.array([10.0]))
    >>> box.al.tolist(), box.au.tolist(), box.period.tolist()
    ([0.05], [0.5], [21.1])
    >>> box(np.array([[5.0], [-0.05], [10.5], [-0.5], [5.0 + 21.1]])).ravel().tolist()
    [5.0, 0.0, 10.0, 0.4, 5.0]
    """

    def __init__(self, lb: np.ndarray, ub: np.ndarray) -> None:
        lb = np.array(lb, dtype=float).ravel()
        ub = np.array(ub, dtype=float).ravel()
        if lb.shape != ub.shape or not (np.all(np.isfinite(lb)) and np.all(np.isfinite(ub))):
            raise ValueError("LinQuadBox needs finite bounds lb, ub of the same length")
        if np.any(lb >= ub):
            raise ValueError("LinQuadBox needs lb < ub in every coordinate")
        w = ub - lb
        al = np.minimum(w / 2, np.maximum(1.0, np.abs(lb)) / 20)   # cma's margin_width2
        au = np.minimum(w / 2, np.maximum(1.0, np.abs(ub)) / 20)
        self.lb, self.ub, self.al, self.au = lb, ub, al, au
        self.far_lo = lb - 2 * al - w / 2.0        # = the start s of a period
        self.far_hi = ub + 2 * au + w / 2.0
        self.period = 2 * (ub - lb + al + au)
        self.mirror_lo = lb - al                   # the quadratic's vertex below lb
        self.mirror_hi = ub + au
        self.lin_lo = lb + al                      # the identity on [lin_lo, lin_hi]
        self.lin_hi = ub - au

        # one row per constant, so the kernel reads them column by column
        self._consts = np.ascontiguousarray(np.stack([
            self.far_lo, self.far_hi, self.period, self.mirror_lo, self.mirror_hi,
            self.lin_lo, self.lin_hi, lb, ub, al, au]))

    def __call__(self, G) -> np.ndarray:
        y = np.array(G, dtype=float, order="C")    # a copy, mapped in place
        if y.shape[-1] != self.lb.size:
            raise ValueError(f"LinQuadBox for n = {self.lb.size} got shape {y.shape}")
        _linquad_inplace(y.reshape(-1, self.lb.size), self._consts)
        return y


@njit
def _linquad_inplace(Y: np.ndarray, C: np.ndarray) -> None:
    """Steps 1-5 of :class:`LinQuadBox` on every entry of Y (rows x n), in place;
    C holds the per-coordinate constants (see ``LinQuadBox.__init__``). The
    scalar operations are cma's, in cma's order (no fastmath, so no
    reassociation or fused multiply-add)."""
    rows, n = Y.shape
    for j in range(n):
        far_lo, far_hi, r = C[0, j], C[1, j], C[2, j]
        mirror_lo, mirror_hi, lin_lo, lin_hi = C[3, j], C[4, j], C[5, j], C[6, j]
        lb, ub, al, au = C[7, j], C[8, j], C[9, j], C[10, j]
        for i in range(rows):
            y = Y[i, j]
            if y < far_lo or y > far_hi:
                y -= r * ((y - far_lo) // r)        # whole periods
            if y > mirror_hi:
                y -= 2 * (y - ub - au)
            if y < mirror_lo:
                y += 2 * (mirror_lo - y)
            if y < lin_lo:
                d = y - mirror_lo
                y = lb + d * d / 4 / al
            if y > lin_hi:
                d = y - mirror_hi
                y = ub - d * d / 4 / au
            Y[i, j] = y


def cmaes_parameters(n: int, settings: dict) -> dict:
    """Resolved strategy parameters for search dimension ``n``.

    ``None`` in ``settings`` means the formula of Hansen & Ostermeier (2001):
    lambda = 4 + floor(3 ln n), mu = floor(lambda / 2), c_c = 4/(n + 4),
    c_cov = 2/(n + sqrt 2)^2, c_sigma = 4/(n + 4), d_sigma = 1/c_sigma + 1.

    ``settings["popsize_factor"]`` multiplies the default lambda (ignored when
    ``popsize`` is given): 10 is the population of Heris's (Yarpiz) CMA-ES,
    lambda = 10 (4 + round(3 ln n)) (here with floor, as the default: the two
    differ by 10 where the fraction of 3 ln n is 0.5 or more), the
    implementation family of the paper's Heris-style baselines
    (docs/fidelity.md).

    ``settings["rate_dimension"] == "waypoints"`` puts nd = n / 2 (the number
    of waypoints) for n in c_c and c_cov, as Table 1 of Reda et al. (2025)
    writes them; the default "search" uses the search dimension n = 2 nd.

    >>> p = cmaes_parameters(10, CMAES_DEFAULTS)
    >>> p["popsize"], p["mu"], round(p["cc"], 4), round(p["c_cov"], 5), round(p["damps"], 2)
    (10, 5, 0.2857, 0.01535, 4.5)
    >>> q = cmaes_parameters(10, {**CMAES_DEFAULTS, "rate_dimension": "waypoints"})
    >>> round(q["cc"], 4), round(q["c_cov"], 5), q["popsize"]
    (0.4444, 0.04861, 10)
    >>> cmaes_parameters(10, {**CMAES_DEFAULTS, "popsize_factor": 10})["popsize"]
    100
    """
    if settings["popsize"] is not None:
        lam = settings["popsize"]
    else:
        lam = int(settings.get("popsize_factor", 1)) * (4 + int(math.floor(3 * math.log(n))))
    mu = settings["mu"] if settings["mu"] is not None else lam // 2
    nr = n / 2.0 if settings.get("rate_dimension", "search") == "waypoints" else float(n)
    cc = settings["cc"] if settings["cc"] is not None else 4.0 / (nr + 4.0)
    c_cov = settings["c_cov"] if settings["c_cov"] is not None else 2.0 / (nr + math.sqrt(2.0)) ** 2
    cs = settings["cs"] if settings["cs"] is not None else 4.0 / (n + 4.0)
    damps = settings["damps"] if settings["damps"] is not None else 1.0 / cs + 1.0
    lam, mu = int(lam), int(mu)
    if lam < 2 or not 1 <= mu <= lam:
        raise ValueError(f"CMAES needs popsize >= 2 and 1 <= mu <= popsize, got {lam}, {mu}")
    return {"popsize": lam, "mu": mu, "cc": float(cc), "c_cov": float(c_cov),
            "cs": float(cs), "damps": float(damps)}




#: The settings shared by both implementations (this module's and ``CMAES-cma``).
CMAES_DEFAULTS = {
    "popsize": None,    # lambda; None = popsize_factor * (4 + floor(3 ln n))
    "popsize_factor": 1,  # 10: the population of Heris's (Yarpiz) CMA-ES
    "mu": None,         # parents; None = lambda // 2
    "cc": None,         # None = 4 / (n + 4)
    "c_cov": None,      # rank-one learning rate; None = 2 / (n + sqrt 2)^2
    "cs": None,         # step-size cumulation; None = 4 / (n + 4)
    "damps": None,      # d_sigma; None = 1 / c_sigma + 1
    "sigma0": 0.3,      # initial step size as a fraction of (ub - lb)
    "x0": "uniform",    # initial mean: uniform in the box or its centre
    "restart": True,    # restart on the termination criteria while budget remains
    "rate_dimension": "search",  # n in c_c, c_cov: the search dimension; "waypoints": nd = n / 2 (Table 1)
}
CMAES_CHOICES = {"x0": ("uniform", "centre"), "rate_dimension": ("search", "waypoints")}

#: The termination criteria, in the order they are tested; a stop code k > 0 is STOP_NAMES[k - 1].
STOP_NAMES = ("tolfun", "tolfunhist", "tolx", "tolupsigma", "conditioncov", "noeffectaxis",
              "noeffectcoord", "tolstagnation", "tolflatfitness")
TOLFUN, TOLFUNHIST, TOLX, TOLUPSIGMA, MAXCONDITION = 1e-11, 1e-12, 1e-11, 1e20, 1e14


@njit
def _sample(m: np.ndarray, sigma: float, BDT: np.ndarray, Z: np.ndarray, Y: np.ndarray, U: np.ndarray,
            scale: np.ndarray, box: np.ndarray, X: np.ndarray) -> None:
    """For every offspring k, in place: Y[k] = B D Z[k] (``BDT`` holds (B D)^T), U[k] = m + sigma Y[k]
    (the genotype), and X[k] its point in the box: U[k] (ub - lb) mapped by :class:`LinQuadBox`
    (constants ``box``), then clipped (a guard against NaN and round-off, as :func:`clip`)."""
    lam, n = Z.shape
    for k in range(lam):
        for i in range(n):
            Y[k, i] = 0.0
        for j in range(n):
            z = Z[k, j]
            for i in range(n):                 # contiguous in i: vectorised
                Y[k, i] += BDT[j, i] * z
        for i in range(n):
            U[k, i] = m[i] + sigma * Y[k, i]
            X[k, i] = U[k, i] * scale[i]
    _linquad_inplace(X, box)
    for k in range(lam):
        for i in range(n):
            lo, hi = box[7, i], box[8, i]
            x = X[k, i]
            if not x >= lo:                    # NaN too
                x = lo
            elif x > hi:
                x = hi
            X[k, i] = x


@njit
def _ring_range(h: np.ndarray, filled: int) -> float:
    lo, hi = np.inf, -np.inf
    for i in range(filled):
        lo = min(lo, h[i])
        hi = max(hi, h[i])
    return hi - lo


@njit
def _ring_median(h: np.ndarray, start: int, count: int) -> float:
    L = h.size
    t = np.empty(count)
    for i in range(count):
        t[i] = h[(start + i) % L]
    return np.median(t)


@njit
def _tell(f, Y, w, m, ps, pc, C, B, D, BDT, p, s, hist, stag_best, stag_med) -> int:
    """One generation's update from the costs ``f`` of the offspring ``Y`` (the module
    docstring), in place; returns 0 or the code of the termination criterion that fired.

    p = (c_c, c_cov, c_sigma, d_sigma, mu_eff, chi_n, eigen gap in generations, sigma_0);
    s = (sigma, generation, generation of the last eigendecomposition, flat-fitness count)."""
    lam, n = Y.shape
    mu = w.size
    cc, c1, cs, damps, mueff, chin, gap, sigma0 = p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7]
    sigma = s[0]
    g = int(s[1])
    order = np.argsort(f, kind="mergesort")
    yw = np.zeros(n)
    for i in range(mu):
        k = order[i]
        for j in range(n):
            yw[j] += w[i] * Y[k, j]
    for j in range(n):
        m[j] += sigma * yw[j]
    # C^(-1/2) y_w = B D^-1 B^T y_w
    t = np.zeros(n)
    for a in range(n):
        acc = 0.0
        for j in range(n):
            acc += B[j, a] * yw[j]
        t[a] = acc / D[a]
    a_s = math.sqrt(cs * (2.0 - cs) * mueff)
    nps2 = 0.0
    for i in range(n):
        acc = 0.0
        for a in range(n):
            acc += B[i, a] * t[a]
        ps[i] = (1.0 - cs) * ps[i] + a_s * acc
        nps2 += ps[i] * ps[i]
    nps = math.sqrt(nps2)
    hsig = 1.0 if nps / math.sqrt(1.0 - (1.0 - cs) ** (2 * (g + 1))) / chin < 1.4 + 2.0 / (n + 1) else 0.0
    a_c = hsig * math.sqrt(cc * (2.0 - cc) * mueff)
    for i in range(n):
        pc[i] = (1.0 - cc) * pc[i] + a_c * yw[i]
    keep = 1.0 - c1 * (1.0 - (1.0 - hsig) * cc * (2.0 - cc))
    for i in range(n):
        for j in range(n):
            C[i, j] = keep * C[i, j] + c1 * pc[i] * pc[j]
    sigma *= math.exp(min(1.0, cs / damps * (nps / chin - 1.0)))
    g += 1
    s[0] = sigma
    s[1] = g
    if g - s[2] >= gap:
        for i in range(n):
            for j in range(i + 1, n):
                v = 0.5 * (C[i, j] + C[j, i])
                C[i, j] = v
                C[j, i] = v
        vals, vecs = np.linalg.eigh(C)
        if vals[0] <= 0.0:
            return 5                                   # conditioncov: C lost definiteness
        for a in range(n):
            D[a] = math.sqrt(vals[a])
            for i in range(n):
                B[i, a] = vecs[i, a]
                BDT[a, i] = vecs[i, a] * D[a]
        s[2] = g

    # histories: best f per generation (tolfun), best and median over the stagnation window
    fbest = f[order[0]]
    Lf = hist.size
    hist[(g - 1) % Lf] = fbest
    filled = min(g, Lf)
    Ls = stag_best.size
    stag_best[(g - 1) % Ls] = fbest
    stag_med[(g - 1) % Ls] = np.median(f)
    hrange = _ring_range(hist, filled)
    if f[order[lam - 1]] - fbest < TOLFUN and hrange < TOLFUN:
        return 1
    if filled > 9 and hrange < TOLFUNHIST:
        return 2
    small = True
    for i in range(n):
        if sigma * abs(pc[i]) >= TOLX or sigma * math.sqrt(C[i, i]) >= TOLX:
            small = False
            break
    if small:
        return 3
    dmax, dmin = D.max(), D.min()
    if sigma / sigma0 > TOLUPSIGMA * dmax:
        return 4
    if dmax > math.sqrt(MAXCONDITION) * dmin:
        return 5
    ax = g % n
    same = True
    for i in range(n):
        if m[i] + 0.1 * sigma * BDT[ax, i] != m[i]:
            same = False
            break
    if same:
        return 6
    for i in range(n):
        if m[i] + 0.2 * sigma * math.sqrt(C[i, i]) == m[i]:
            return 7
    if g > Ls and g % max(1, Ls // 100) == 0:
        k = max(1, int(0.2 * Ls))
        new_b = _ring_median(stag_best, g - k, k)
        old_b = _ring_median(stag_best, g - Ls, k)
        new_m = _ring_median(stag_med, g - k, k)
        old_m = _ring_median(stag_med, g - Ls, k)
        if new_b >= old_b and new_m >= old_m:
            return 8
    if fbest == f[order[min(lam - 1, int(0.1 + lam / 4))]]:
        s[3] += 1
        if s[3] > 1:
            return 9
    else:
        s[3] = 0
    return 0


#: The run's state lives in one float64 workspace, so that a generation costs two compiled calls
#: of three arguments each (numba's dispatch costs about 1 us per array argument here, as much as
#: the sampling itself). Its blocks, in order, with their sizes (n, lam, mu, Lf, Ls from ``L``):
WORKSPACE = (("m", "n"), ("ps", "n"), ("pc", "n"), ("D", "n"), ("scale", "n"), ("C", "nn"), ("B", "nn"),
             ("BDT", "nn"), ("Z", "ln"), ("Y", "ln"), ("U", "ln"), ("X", "ln"), ("f", "l"), ("w", "mu"),
             ("p", "8"), ("s", "4"), ("hist", "Lf"), ("stag_best", "Ls"), ("stag_med", "Ls"))


@njit
def _views(W: np.ndarray, L: np.ndarray):
    """The blocks of the workspace ``W`` (:data:`WORKSPACE`) as views; L = (n, lam, mu, Lf, Ls)."""
    n, lam, mu, lf, ls = L[0], L[1], L[2], L[3], L[4]
    o = 0
    m = W[o:o + n]
    o += n
    ps = W[o:o + n]
    o += n
    pc = W[o:o + n]
    o += n
    D = W[o:o + n]
    o += n
    scale = W[o:o + n]
    o += n
    C = W[o:o + n * n].reshape((n, n))
    o += n * n
    B = W[o:o + n * n].reshape((n, n))
    o += n * n
    BDT = W[o:o + n * n].reshape((n, n))
    o += n * n
    Z = W[o:o + lam * n].reshape((lam, n))
    o += lam * n
    Y = W[o:o + lam * n].reshape((lam, n))
    o += lam * n
    U = W[o:o + lam * n].reshape((lam, n))
    o += lam * n
    X = W[o:o + lam * n].reshape((lam, n))
    o += lam * n
    f = W[o:o + lam]
    o += lam
    w = W[o:o + mu]
    o += mu
    p = W[o:o + 8]
    o += 8
    s = W[o:o + 4]
    o += 4
    hist = W[o:o + lf]
    o += lf
    stag_best = W[o:o + ls]
    o += ls
    stag_med = W[o:o + ls]
    return m, ps, pc, D, scale, C, B, BDT, Z, Y, U, X, f, w, p, s, hist, stag_best, stag_med


def workspace_size(n: int, lam: int, mu: int, lf: int, ls: int) -> int:
    size = {"n": n, "nn": n * n, "ln": lam * n, "l": lam, "mu": mu, "8": 8, "4": 4, "Lf": lf, "Ls": ls}
    return sum(size[k] for _, k in WORKSPACE)


@njit
def _ask_ws(W: np.ndarray, L: np.ndarray, box: np.ndarray) -> None:
    """:func:`_sample` on the workspace (the normals already in its block Z)."""
    m, ps, pc, D, scale, C, B, BDT, Z, Y, U, X, f, w, p, s, hist, sb, sm = _views(W, L)
    _sample(m, s[0], BDT, Z, Y, U, scale, box, X)


@njit
def _tell_ws(W: np.ndarray, L: np.ndarray, cost: np.ndarray) -> int:
    """:func:`_tell` on the workspace with the offspring's costs ``cost``."""
    m, ps, pc, D, scale, C, B, BDT, Z, Y, U, X, f, w, p, s, hist, sb, sm = _views(W, L)
    for k in range(f.size):
        f[k] = cost[k]
    return _tell(f, Y, w, m, ps, pc, C, B, D, BDT, p, s, hist, sb, sm)


def restart_or_finish(planner) -> None:
    """After a stop criterion: a fresh strategy with the same settings (counted in ``info``) when the
    ``restart`` setting allows, else the end of the run. Shared with CMAES-cma."""
    if not planner.settings["restart"]:
        planner.done = True
        return
    planner.restarts += 1
    planner.info["restarts"] = planner.restarts
    planner._new_es()


@register
class CMAES(AskTellPlanner):
    """CMA-ES (Hansen & Ostermeier 2001), compiled (the module docstring); ``None`` settings
    take the formulas of :func:`cmaes_parameters`. ``CMAES-cma`` runs the same strategy
    through the ``cma`` package."""

    name = "CMAES"
    family = "metaheuristic"
    reference = ("N. Hansen, A. Ostermeier, Completely Derandomized Self-Adaptation in "
                 "Evolution Strategies, Evolutionary Computation 9(2):159-195, 2001")
    kind = "waypoint"
    defaults = dict(CMAES_DEFAULTS)
    choices = dict(CMAES_CHOICES)

    def setup(self, problem: Problem, rng: np.random.Generator) -> None:
        self.problem = problem
        self.lb, self.ub = problem.lb, problem.ub
        self.n = problem.dim
        self.params = cmaes_parameters(self.n, self.settings)
        self._box = LinQuadBox(self.lb, self.ub)
        self._scale = self.ub - self.lb
        self.restarts = 0
        self.info["restarts"] = 0
        self.info["stops"] = {}
        self.info.update({k: v for k, v in self.params.items()})
        self._new_es()

    def _new_es(self) -> None:
        s, p, n = self.settings, self.params, self.n
        if s["x0"] == "centre":
            x0 = 0.5 * (self.lb + self.ub)
        else:
            x0 = self.lb + self.rng.random(n) * (self.ub - self.lb)
        lam, mu = p["popsize"], p["mu"]
        w = math.log((lam + 1) / 2.0) - np.log(np.arange(1, mu + 1))
        w = w / w.sum()
        mueff = 1.0 / float(np.sum(w * w))
        chin = math.sqrt(n) * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n))
        sigma0 = float(s["sigma0"])
        lf = 10 + int(math.ceil(30.0 * n / lam))              # tolfun's history of best values
        ls = int(100 + 100 * n ** 1.5 / lam)                  # tolstagnation's window
        self._L = np.array([n, lam, mu, lf, ls], dtype=np.int64)
        self._W = np.zeros(workspace_size(n, lam, mu, lf, ls))
        (self._m, _, _, D, scale, C, B, BDT, self._Z, _, _, self._X, _, wv, pv, sv, _, _, _) = \
            _views(self._W, self._L)
        self._m[:] = x0 / self._scale
        D[:] = 1.0
        scale[:] = self._scale
        C[:], B[:], BDT[:] = np.eye(n), np.eye(n), np.eye(n)
        wv[:] = w
        pv[:] = [p["cc"], p["c_cov"], p["cs"], p["damps"], mueff, chin, 0.5 / (n * p["c_cov"]), sigma0]
        sv[:] = [sigma0, 0.0, 0.0, 0.0]
        self._C, self._s = C, sv

    @property
    def sigma(self) -> float:
        return float(self._s[0])

    @property
    def mean(self) -> np.ndarray:
        """The distribution's mean in the box's coordinates."""
        return self._m * self._scale

    @property
    def covariance(self) -> np.ndarray:
        """sigma^2 C in the box's coordinates."""
        return self.sigma ** 2 * self._C * np.outer(self._scale, self._scale)

    def to_box(self, G) -> np.ndarray:
        """Genotypes (lambda, n) in the box's coordinates -> points in the box (cma's map)."""
        return clip(self._box(G), self.lb, self.ub)   # the clip only guards against NaN / round-off

    def ask(self) -> np.ndarray:
        self.rng.standard_normal(out=self._Z)      # the generation's (lambda, n) normals
        _ask_ws(self._W, self._L, self._box._consts)
        return self._X

    def tell(self, X: np.ndarray, f: np.ndarray) -> None:
        code = _tell_ws(self._W, self._L, np.asarray(f, dtype=float))
        if code:
            reason = STOP_NAMES[code - 1]
            self.info["stops"][reason] = self.info["stops"].get(reason, 0) + 1
            self.stop_reason = reason
            restart_or_finish(self)
