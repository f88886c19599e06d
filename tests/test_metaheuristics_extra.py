"""Algorithm-specific properties of BAS, TLBO, GWO, MFO, WOA, HHO and CMAES
(the shared properties -- budget, seeds, bounds, progress -- are in
tests/test_metaheuristics.py).

The planners are driven step by step through their ask/tell interface, so
each test sees the state the algorithm's equations act on.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from rp2b.problem import BudgetExhausted, Problem
from rp2b.registry import get_planner

MINE = ["BAS", "TLBO", "GWO", "MFO", "WOA", "HHO", "CMAES", "CMAES-cma"]
DOCS = Path(__file__).resolve().parents[1] / "docs" / "baselines.md"


def sphere(X):
    return np.einsum("ij,ij->i", X, X)


def start(name, dim=6, max_fes=3000, lo=-10.0, hi=10.0, seed=0, f=sphere, **settings):
    """A planner set up on a box problem, ready for ask/tell by hand."""
    p = Problem.from_function(f, lo * np.ones(dim), hi * np.ones(dim), max_fes)
    algo = get_planner(name)(**settings)
    algo.problem, algo.rng = p, np.random.default_rng(seed)
    algo.setup(p, algo.rng)
    return algo, p


def step(algo, p):
    X = algo.ask()
    f = p.evaluate(X)
    algo.tell(X, f)
    return X, f


@pytest.mark.parametrize("name", MINE)
def test_registered_and_documented(name):
    cls = get_planner(name)
    assert cls.name == name and cls.family == "metaheuristic" and cls.kind == "waypoint"
    assert cls.reference
    if not name.startswith("CMAES"):
        assert cls.defaults["pop_size"] == 30
    text = DOCS.read_text()
    assert re.search(rf"^## {name}\b", text, re.M), f"docs/baselines.md lacks '## {name}'"


# ---------------------------------------------------------------------- BAS
def test_bas_step_and_antenna_schedules():
    algo, p = start("BAS", dim=4, max_fes=90 * 40, lo=-1e3, hi=1e3)
    for t in range(30):
        assert algo.step == pytest.approx(0.5 * 0.95 ** t, rel=1e-12)
        # d^t = 0.95 d^{t-1} + 0.01 from d^1 = 2: fixed point 0.01 / 0.05 = 0.2
        assert algo.antenna == pytest.approx(0.2 + (2.0 - 0.2) * 0.95 ** t, rel=1e-12)
        step(algo, p)
    assert algo.antenna > 0.2 and algo.step < 0.5 * 0.95 ** 29


def test_bas_moves_one_step_towards_the_better_antenna():
    # a wide box, so nothing is clipped: each beetle moves by exactly delta along +-b
    algo, p = start("BAS", dim=5, max_fes=10 ** 5, lo=-1e6, hi=1e6,
                    f=lambda X: ((X - 3.0) ** 2).sum(1))
    for _ in range(5):
        x_old, d, step_len = algo.X.copy(), algo.antenna, algo.step
        X, f = step(algo, p)
        n = algo.n
        b = algo._dirs
        assert np.allclose(np.linalg.norm(b, axis=1), 1.0)
        assert np.allclose(X[:n], x_old)
        assert np.allclose(X[n:2 * n], x_old + d * b) and np.allclose(X[2 * n:], x_old - d * b)
        move = algo.X - x_old
        assert np.allclose(np.linalg.norm(move, axis=1), step_len)
        # the move points to the antenna with the lower cost
        towards_right = np.einsum("ij,ij->i", move, b) > 0
        assert np.array_equal(towards_right, f[n:2 * n] < f[2 * n:])


# ---------------------------------------------------------------------- TLBO
def test_tlbo_teaching_factor_and_greedy_acceptance():
    algo, p = start("TLBO", dim=5, max_fes=60 * 30)
    step(algo, p)                               # initial class
    seen = set()
    for k in range(40):
        f_before = algo.f.copy()
        stage = algo._stage
        X, f = step(algo, p)
        if stage == "teacher":
            seen |= set(np.unique(algo.last_tf).tolist())
            assert set(np.unique(algo.last_tf)) <= {1, 2}
        # a learner's cost never rises, and it takes exactly the better of old and new
        assert np.all(algo.f <= f_before)
        assert np.array_equal(algo.f, np.minimum(f_before, f))
    assert seen == {1, 2}


def test_tlbo_teacher_phase_equation():
    algo, p = start("TLBO", dim=3, max_fes=10 ** 4, lo=-1e3, hi=1e3)
    step(algo, p)
    X0, f0 = algo.X.copy(), algo.f.copy()
    state = algo.rng.bit_generator.state
    cand = algo.ask()
    # replay the same random numbers: X + r (T - TF M)
    rng = np.random.default_rng()
    rng.bit_generator.state = state
    tf = rng.integers(1, 3, size=algo.n)
    r = rng.random(X0.shape)
    expected = X0 + r * (X0[np.argmin(f0)] - tf[:, None] * X0.mean(axis=0))
    assert np.allclose(cand, np.clip(expected, p.lb, p.ub))


# ---------------------------------------------------------------------- GWO
def test_gwo_a_schedule_and_leaders():
    max_fes = 30 * 50 + 7
    algo, p = start("GWO", max_fes=max_fes)
    a_values, all_f = [], []
    try:
        while True:
            X, f = step(algo, p)
            all_f.append(f)
            a_values.append(algo.a)
            assert algo.a == pytest.approx(2.0 * (1.0 - p.fes / max_fes))
            # alpha, beta, delta = the three best costs evaluated so far
            assert np.allclose(algo.leader_f, np.sort(np.concatenate(all_f))[:3])
    except BudgetExhausted:
        pass
    a = np.array(a_values)
    assert a[0] == pytest.approx(2.0 * (1 - 30 / max_fes)) and np.all(np.diff(a) < 0)
    assert 0.0 <= a[-1] < 0.05


# ---------------------------------------------------------------------- MFO
def test_mfo_flames_and_flame_number():
    max_fes = 30 * 40
    algo, p = start("MFO", max_fes=max_fes)
    all_x, all_f, counts = [], [], []
    for _ in range(40):
        X, f = step(algo, p)
        all_x.append(X.copy())
        all_f.append(f)
        fs = np.concatenate(all_f)
        # flames: the 30 best positions so far, sorted by cost
        assert np.allclose(algo.flame_f, np.sort(fs)[:30])
        counts.append(algo.flame_no)
        assert algo.flame_no == int(np.floor(30 - (p.fes / max_fes) * 29 + 0.5))
        assert algo.a == pytest.approx(-1.0 - p.fes / max_fes)
    assert counts[0] == 29 and counts[-1] == 1 and np.all(np.diff(counts) <= 0)


# ---------------------------------------------------------------------- WOA
def test_woa_a_schedule_and_leader():
    max_fes = 30 * 30
    algo, p = start("WOA", max_fes=max_fes)
    for _ in range(29):
        step(algo, p)
        assert algo.a == pytest.approx(2.0 * (1 - p.fes / max_fes))
        assert algo.leader_f == p.best_cost          # X* = best solution found so far
    assert algo.a == pytest.approx(2.0 / 30)


# ---------------------------------------------------------------------- HHO
def reference_hho_moves(X, Xr, Xm, U, limit, lb, ub):
    """HHO Eqs. (1), (3), (4), (6), (7), (12), one hawk at a time, plain Python."""
    n, d = X.shape
    new, dive = np.empty_like(X), np.zeros(n, bool)
    for i in range(n):
        E0, J = 2 * U[0, i] - 1, 2 * (1 - U[1, i])
        q, r, r1, r2, r3, r4 = U[2:8, i]
        E = limit * E0
        if abs(E) >= 1:
            if q >= 0.5:
                Xrand = X[min(int(U[8, i] * n), n - 1)]
                y = Xrand - r1 * np.abs(Xrand - 2 * r2 * X[i])
            else:
                y = (Xr - Xm) - r3 * (lb + r4 * (ub - lb))
        elif r >= 0.5 and abs(E) >= 0.5:
            y = (Xr - X[i]) - E * np.abs(J * Xr - X[i])
        elif r >= 0.5:
            y = Xr - E * np.abs(Xr - X[i])
        else:
            dive[i] = True
            y = Xr - E * np.abs(J * Xr - (X[i] if abs(E) >= 0.5 else Xm))
        new[i] = np.clip(y, lb, ub)
    return new, dive


@pytest.mark.parametrize("limit", [1.9, 0.9, 0.4])
def test_hho_kernel_matches_the_equations(limit):
    from baselines.metaheuristics.hho import _hho_moves
    rng = np.random.default_rng(7)
    X = rng.uniform(-5, 5, (30, 4))
    Xr, Xm = X[3].copy(), X.mean(axis=0)
    U = rng.random((9, 30))
    lb, ub = -5 * np.ones(4), 5 * np.ones(4)
    new, dive, E = _hho_moves(X, Xr, Xm, U, limit, lb, ub)
    ref_new, ref_dive = reference_hho_moves(X, Xr, Xm, U, limit, lb, ub)
    assert np.allclose(new, ref_new) and np.array_equal(dive, ref_dive)
    assert np.allclose(E, limit * (2 * U[0] - 1))


def test_hho_escaping_energy_and_dives():
    max_fes = 4000
    algo, p = start("HHO", max_fes=max_fes)
    seen_explore = seen_late_explore = False
    try:
        while True:
            X = algo.ask()
            stage, f_before = algo._stage, algo.f.copy()
            f = p.evaluate(X)
            algo.tell(X, f)
            if stage != "move":
                # a dive replaces a hawk only by a strictly better point
                assert np.all(algo.f <= f_before)
            else:                                  # the tell drew new energies
                E, limit = algo.last_energy, algo.last_limit
                assert limit == pytest.approx(2.0 * (1.0 - p.fes / max_fes))
                assert np.all(np.abs(E) <= limit) and np.all(np.abs(E) <= 2.0)
                if p.fes < 0.2 * max_fes and np.any(np.abs(E) >= 1):
                    seen_explore = True
                if p.fes > 0.5 * max_fes and np.any(np.abs(E) >= 1):
                    seen_late_explore = True
    except BudgetExhausted:
        pass
    assert seen_explore and not seen_late_explore   # |E| >= 1 only while t/T < 1/2
    assert algo.info["dives"] > 0


def test_hho_levy_flight_scale():
    from baselines.metaheuristics.hho import levy_flight
    s = levy_flight(np.random.default_rng(0), (200000,))
    # 0.01 * sigma * u / |v|^(2/3): median of |step| near 0.01 * sigma * 0.6745 / median(|v|^(2/3))
    sigma = (math.gamma(2.5) * math.sin(math.pi * 0.75) / (math.gamma(1.25) * 1.5 * 2 ** 0.25)) ** (1 / 1.5)
    assert sigma == pytest.approx(0.6966, abs=1e-3)
    assert 0.003 < np.median(np.abs(s)) < 0.01


# ---------------------------------------------------------------------- CMAES
def test_cmaes_cma_parameters_follow_hansen_ostermeier_2001():
    algo, p = start("CMAES-cma", dim=14)
    n = 14
    lam = 4 + int(math.floor(3 * math.log(n)))
    es = algo.es
    assert es.popsize == lam == 11 and es.sp.weights.mu == lam // 2
    assert es.cc_dynamic == pytest.approx(4 / (n + 4))
    assert es.c1_dynamic == pytest.approx(2 / (n + math.sqrt(2)) ** 2)
    assert es.adapt_sigma.cs == pytest.approx(4 / (n + 4))
    assert es.adapt_sigma.damps == pytest.approx((n + 4) / 4 + 1)
    assert es.sp.cmu == 0                       # rank-one update only
    assert min(es.sp.weights) >= 0              # no active (negative) update
    for _ in range(3):
        step(algo, p)
    # the settings survive cma's tell (cma does not re-initialise them)
    assert es.adapt_sigma.damps == pytest.approx((n + 4) / 4 + 1)
    assert es.adapt_sigma.cs == pytest.approx(4 / (n + 4))


def test_cmaes_cma_exact_budget_with_its_lambda():
    sizes = []

    def f(X):
        sizes.append(len(X))
        return sphere(X)

    max_fes = 9 * 37 + 4                        # lambda = 9 in 6-D
    p = Problem.from_function(f, -10 * np.ones(6), 10 * np.ones(6), max_fes)
    algo = get_planner("CMAES-cma")()
    state = np.random.get_state()
    with pytest.raises(BudgetExhausted):
        algo.solve(p, np.random.default_rng(3))
    assert p.fes == max_fes and sum(sizes) == max_fes
    assert sizes[:-1] == [9] * 37 and sizes[-1] == 4
    assert algo.iterations == 37
    # cma draws from the run's Generator only: numpy's global stream is untouched
    assert np.array_equal(np.random.get_state()[1], state[1])


def test_cmaes_cma_box_map_is_cmas_bound_transform():
    import cma
    from cma.transformations import BoxConstraintsLinQuadTransformation

    algo, p = start("CMAES-cma", dim=6, lo=-2.0, hi=3.0)
    G = np.random.default_rng(0).normal(0.5, 4.0, (algo.params["popsize"], 6))
    Y = algo.to_box(G)
    bt = cma.BoundTransform([p.lb.tolist(), p.ub.tolist()])
    expected = np.array([bt.repair(g) for g in G])
    assert np.array_equal(Y, expected)
    assert np.all(Y >= p.lb) and np.all(Y <= p.ub)
    inside = np.all((G > -1.5) & (G < 2.5), axis=1)   # identity well inside the box
    assert np.array_equal(Y[inside], G[inside])

    # many dimensions, bounds of all sizes and offsets, points up to
    # thousands of periods away on both sides: the same bits as cma's own
    # transformation (given the flattened population and tiled bounds)
    from baselines.metaheuristics.cmaes import LinQuadBox
    rng = np.random.default_rng(1)
    n, lam = 57, 15
    lb = rng.normal(0.0, 1.0, n) * rng.choice([0.0, 0.3, 1.0, 20.0, 1e4], n)
    ub = lb + rng.choice([1e-6, 0.01, 1.0, 2.0, 30.0, 1e5], n) * rng.uniform(0.5, 2.0, n)
    box = LinQuadBox(lb, ub)
    w, al, au = ub - lb, box.al, box.au
    period = 2 * (w + al + au)
    assert np.array_equal(al, np.minimum(w / 2, np.maximum(1.0, np.abs(lb)) / 20))
    k = rng.integers(-3000, 3000, (lam, n)) * rng.choice([0, 1], (lam, n), p=[0.2, 0.8])
    G = lb + w * rng.uniform(-1.0, 2.0, (lam, n)) + k * period        # shifted by k periods
    G[:3] += rng.normal(0.0, 1e3, (3, n)) * period
    G[3], G[4], G[5], G[6] = lb, ub, lb - al, ub + au                 # seams of the map
    G[7], G[8] = box.far_lo, box.far_hi
    G[9], G[10] = np.nextafter(box.far_lo, -np.inf), np.nextafter(box.far_hi, np.inf)
    G[11], G[12] = lb + al, ub - au
    seam = box.far_lo + rng.integers(-3000, 3000, n) * period      # period seams, where the
    G[13], G[14] = seam, np.nextafter(seam, -np.inf)               # floor is set by round-off
    tf = BoxConstraintsLinQuadTransformation(np.stack([np.tile(lb, lam), np.tile(ub, lam)], 1).tolist())
    expected = np.asarray(tf(G.ravel().copy()), dtype=float).reshape(G.shape)
    G0 = G.copy()
    Y = box(G)
    assert np.array_equal(G, G0)                                       # input not modified
    assert np.array_equal(Y, expected)
    assert np.all(Y >= lb) and np.all(Y <= ub)
    assert np.array_equal(box(list(G)), Y) and np.array_equal(box(G[4]), Y[4])
    # periodic: k whole periods away gives the point itself (up to the shift's round-off)
    assert np.allclose(box(lb + 0.3 * w + 7 * period), box(lb + 0.3 * w), rtol=0, atol=1e-9 * np.max(period))


def test_cmaes_cma_restarts_after_convergence():
    # a tiny sphere converges to tolfun quickly; the remaining budget goes to restarts
    p = Problem.from_function(sphere, -1 * np.ones(2), np.ones(2), 3000)
    algo = get_planner("CMAES-cma")()
    with pytest.raises(BudgetExhausted):
        algo.solve(p, np.random.default_rng(0))
    assert p.fes == 3000 and algo.info["restarts"] >= 1 and p.best_cost < 1e-10


def test_cmaes_run_tells_cma_its_own_genotypes_and_never_calls_cmas_map(monkeypatch):
    from cma.transformations import BoxConstraintsLinQuadTransformation

    def forbidden(self, *args, **kwargs):
        raise AssertionError("cma's box transformation called during the run")

    monkeypatch.setattr(BoxConstraintsLinQuadTransformation, "__call__", forbidden)
    monkeypatch.setattr(BoxConstraintsLinQuadTransformation, "transform", forbidden)
    algo, p = start("CMAES-cma", dim=5, lo=-1.0, hi=1.0, max_fes=10**6)
    asked, told = [], []
    ask, tell = algo.es.ask, algo.es.tell
    algo.es.ask = lambda *a, **k: asked.append(ask(*a, **k)) or asked[-1]
    algo.es.tell = lambda sols, fv, *a, **k: told.append((sols, fv)) or tell(sols, fv, *a, **k)
    for _ in range(20):
        X, f = step(algo, p)
        sols, fv = told[-1]
        assert sols is asked[-1]                   # the very arrays cma produced
        assert np.array_equal(X, algo.to_box(np.array(sols))) and fv == f.tolist()
    assert len(asked) == len(told) == 20


# ---------------------------------------------------------------------- CMAES (compiled)
def _reference_generation(m, sigma, C, ps, pc, g, Y, f, w, par, B, D):
    """One generation of the (mu_W, lambda)-CMA-ES with rank-one update, written from the formulas
    (cmaes.py's docstring) in plain NumPy; B, D: the (lazily updated) eigendecomposition in force."""
    n = m.size
    cc, c1, cs, damps, mueff, chin = par
    order = np.argsort(f, kind="stable")
    yw = w @ Y[order[:w.size]]
    m = m + sigma * yw
    ps = (1 - cs) * ps + math.sqrt(cs * (2 - cs) * mueff) * (B @ ((B.T @ yw) / D))
    nps = np.linalg.norm(ps)
    hsig = nps / math.sqrt(1 - (1 - cs) ** (2 * (g + 1))) / chin < 1.4 + 2 / (n + 1)
    pc = (1 - cc) * pc + hsig * math.sqrt(cc * (2 - cc) * mueff) * yw
    C = (1 - c1 + (1 - hsig) * c1 * cc * (2 - cc)) * C + c1 * np.outer(pc, pc)
    sigma = sigma * math.exp(min(1.0, cs / damps * (nps / chin - 1)))
    return m, sigma, C, ps, pc


def test_cmaes_generations_follow_the_formulas():
    from baselines.metaheuristics.cmaes import _views
    n = 8
    algo, p = start("CMAES", dim=n, max_fes=10**6, f=lambda X: sphere(X - 3.0))
    lam, mu = algo.params["popsize"], algo.params["mu"]
    assert lam == 4 + int(math.floor(3 * math.log(n))) and mu == lam // 2
    views = _views(algo._W, algo._L)
    m0, ps0, pc0, D, scale, C0, B, BDT, Z, Y, U, X, fv, w, par, st = views[:16]
    ref_w = math.log((lam + 1) / 2) - np.log(np.arange(1, mu + 1))
    assert np.allclose(w, ref_w / ref_w.sum(), rtol=1e-15)
    assert par[0] == pytest.approx(4 / (n + 4)) and par[1] == pytest.approx(2 / (n + math.sqrt(2)) ** 2)
    assert par[2] == pytest.approx(4 / (n + 4)) and par[3] == pytest.approx((n + 4) / 4 + 1)
    state = (m0.copy(), float(st[0]), C0.copy(), ps0.copy(), pc0.copy())
    for g in range(60):
        Xb = algo.ask()
        # the offspring: m + sigma B D z, mapped into the box (cma's map, then the guard clip)
        assert np.allclose(U, m0 + st[0] * Z @ BDT, rtol=0, atol=1e-12)
        assert np.array_equal(Xb, np.clip(algo._box(U * scale), p.lb, p.ub))
        f = p.evaluate(Xb)
        expected = _reference_generation(*state, g, Y.copy(), f, w, par[:6], B.copy(), D.copy())
        algo.tell(Xb, f)
        assert algo.info["restarts"] == 0
        got = (m0, float(st[0]), C0, ps0, pc0)
        for a, b in zip(got, expected):
            assert np.allclose(a, b, rtol=1e-9, atol=1e-13)
        state = tuple(np.array(a, copy=True) if isinstance(a, np.ndarray) else a for a in got)
        if st[2] == g + 1:          # an eigendecomposition this generation: B D^2 B^T = C
            assert np.allclose((B * D ** 2) @ B.T, C0, rtol=0, atol=1e-12 * np.abs(C0).max())
            assert np.allclose(BDT, (B * D).T, rtol=0, atol=0)
    assert st[2] > 1                 # the lazy schedule ran at least twice


def test_cmaes_exact_budget_repeatable_and_global_stream_untouched():
    sizes = []

    def f(X):
        sizes.append(len(X))
        return sphere(X)

    max_fes = 9 * 37 + 4                        # lambda = 9 in 6-D
    p = Problem.from_function(f, -10 * np.ones(6), 10 * np.ones(6), max_fes)
    algo = get_planner("CMAES")()
    state = np.random.get_state()
    with pytest.raises(BudgetExhausted):
        algo.solve(p, np.random.default_rng(3))
    assert p.fes == max_fes and sum(sizes) == max_fes
    assert sizes[:-1] == [9] * 37 and sizes[-1] == 4
    assert np.array_equal(np.random.get_state()[1], state[1])
    q = Problem.from_function(sphere, -10 * np.ones(6), 10 * np.ones(6), max_fes)
    with pytest.raises(BudgetExhausted):
        get_planner("CMAES")().solve(q, np.random.default_rng(3))
    assert q.best_cost == p.best_cost and np.array_equal(q.best_x, p.best_x)


def test_cmaes_restarts_on_its_criteria_and_counts_them():
    p = Problem.from_function(sphere, -1 * np.ones(2), np.ones(2), 3000)
    algo = get_planner("CMAES")()
    with pytest.raises(BudgetExhausted):
        algo.solve(p, np.random.default_rng(0))
    assert p.fes == 3000 and algo.info["restarts"] >= 1 and p.best_cost < 1e-10
    assert sum(algo.info["stops"].values()) == algo.info["restarts"]
    assert set(algo.info["stops"]) <= {"tolfun", "tolfunhist", "tolx"}   # a sphere converges, nothing else


def test_cmaes_without_restarts_stops_at_the_first_criterion():
    p = Problem.from_function(sphere, -1 * np.ones(2), np.ones(2), 3000)
    algo = get_planner("CMAES")(restart=False)
    algo.solve(p, np.random.default_rng(0))        # returns: no BudgetExhausted
    assert algo.info["restarts"] == 0 and p.fes < 3000 and algo.stop_reason in algo.info["stops"]


def test_cmaes_flat_fitness_stops():
    # constant: the whole population's range is 0 at once (tolfun, as cma)
    p = Problem.from_function(lambda X: np.ones(len(X)), -1 * np.ones(4), np.ones(4), 10**5)
    algo = get_planner("CMAES")(restart=False)
    algo.solve(p, np.random.default_rng(0))
    assert algo.iterations == 1 and algo.stop_reason == "tolfun"
    # a plateau below x0 = 0.5: the best and the quarter-best equal, the worst not
    p = Problem.from_function(lambda X: np.where(X[:, 0] < 0.5, 0.0, X[:, 0]), -1 * np.ones(4), np.ones(4), 10**5)
    algo = get_planner("CMAES")(restart=False, x0="centre")
    algo.solve(p, np.random.default_rng(0))
    assert algo.stop_reason == "tolflatfitness" and algo.iterations <= 10


def test_cmaes_settings_shared_with_cma_version():
    from baselines.metaheuristics.cmaes import CMAES_DEFAULTS
    assert get_planner("CMAES").defaults == CMAES_DEFAULTS
    assert get_planner("CMAES-cma").defaults == {**CMAES_DEFAULTS, "rank_mu": False, "active": False}
    a, _ = start("CMAES", dim=14, rate_dimension="waypoints", popsize_factor=10)
    b, _ = start("CMAES-cma", dim=14, rate_dimension="waypoints", popsize_factor=10)
    assert a.params == b.params and a.ask().shape == (10 * (4 + int(math.floor(3 * math.log(14)))), 14)


def test_cmaes_cma_reproduces_the_records_of_cmaes_before_the_compiled_default():
    """CMAES-cma is the cma-based CMAES of before, bit for bit: its seeded runs (5 % budget, seed 0)
    equal the records the old CMAES wrote (tests/data/cmaes_cma_records.json)."""
    import json
    from pathlib import Path

    from rp2b.runner import run
    import sys

    from conftest import records_file
    # cma adds Python floats with the built-in sum(), compensated since Python 3.12: one set of records
    # for 3.11 and one for 3.12 and later (tests/data/README.md)
    name = "cmaes_cma_records_py312" if sys.version_info >= (3, 12) else "cmaes_cma_records"
    recs = json.loads(records_file(name).read_text())
    for m, want in recs.items():
        d = run("CMAES-cma", m, 0, budget_scale=0.05).comparable()
        assert {k: d[k] for k in want} == want, m
