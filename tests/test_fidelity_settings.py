"""The settings that test the rank differences from the paper (docs/fidelity.md):
each one changes what its docstring says it changes, and the default keeps
the standard form."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rp2b.problem import BudgetExhausted, Problem
from rp2b.registry import get_planner


def sphere(X):
    return np.einsum("ij,ij->i", X, X)


def start(name, dim=6, max_fes=3000, lo=-10.0, hi=10.0, seed=0, **settings):
    p = Problem.from_function(sphere, lo * np.ones(dim), hi * np.ones(dim), max_fes)
    algo = get_planner(name)(**settings)
    algo.problem, algo.rng = p, np.random.default_rng(seed)
    algo.setup(p, algo.rng)
    return algo, p


def drive(algo, p, on_tell=None):
    try:
        while True:
            X = algo.ask()
            stage = getattr(algo, "_stage", None)
            algo.tell(X, p.evaluate(X))
            if on_tell is not None:
                on_tell(stage)
    except BudgetExhausted:
        pass


@pytest.mark.parametrize("name, setting, standard", [
    ("CMAES", "restart", True), ("CMAES", "rate_dimension", "search"), ("CMAES-cma", "restart", True), ("HHO", "schedule", "fes"),
    ("HHO", "energy_decay", True), ("HHO", "accounting", "distinct"), ("HHO", "clip_dives", True),
    ("HHO", "moves", "together"), ("FA", "distance", "normalised"), ("SA", "delta", "relative")])
def test_standard_form_is_the_default(name, setting, standard):
    assert get_planner(name).defaults[setting] == standard


@pytest.mark.parametrize("name, setting", [("HHO", "schedule"), ("HHO", "accounting"), ("HHO", "moves"),
                                           ("FA", "distance"),
                                           ("SA", "delta"), ("CMAES", "rate_dimension")])
def test_unknown_reading_is_refused(name, setting):
    from rp2b.planner import SettingsError
    with pytest.raises(SettingsError, match=setting):
        get_planner(name)(**{setting: "neither"})


# ---------------------------------------------------------------------- HHO
def _limits(**settings):
    algo, p = start("HHO", max_fes=4000, **settings)
    seen = []
    drive(algo, p, lambda stage: seen.append((p.fes, algo.last_limit)) if stage == "move" else None)
    return algo, p, seen


def test_hho_energy_without_decay_spans_the_whole_range():
    algo, p, seen = _limits(energy_decay=False)
    assert {lim for _, lim in seen} == {2.0}
    assert np.max(np.abs(algo.last_energy)) > 1.0      # exploration still happens at the end


def test_hho_iteration_schedule_never_reaches_zero_energy():
    algo, p, seen = _limits(schedule="iterations")
    T = 4000 // 30
    for t, (_, lim) in enumerate(seen):             # draw t + 1 follows t completed iterations (t from 0)
        assert lim == pytest.approx(2.0 * (1.0 - t / T))
    assert algo.iterations < T                     # the dives spend more than N evaluations an iteration
    assert seen[-1][1] > 0.1
    _, _, fes_seen = _limits()
    assert fes_seen[-1][1] < seen[-1][1]           # the FE schedule decays further


def _recorded(max_fes=3000, seed=0, **settings):
    """An HHO run on the sphere whose objective records every scored batch with the stage
    that asked for it: a list of (stage, rows, costs)."""
    batches, stage = [], ["setup"]

    def objective(X):
        f = sphere(X)
        batches.append((stage[0], X.copy(), f.copy()))
        return f
    p = Problem.from_function(objective, -10 * np.ones(6), 10 * np.ones(6), max_fes)
    algo = get_planner("HHO")(**settings)
    algo.problem, algo.rng = p, np.random.default_rng(seed)
    algo.setup(p, algo.rng)
    try:
        while True:
            X = algo.ask()
            stage[0] = algo._stage
            algo.tell(X, p.evaluate(X))
    except BudgetExhausted:
        pass
    return algo, p, batches


def test_hho_default_runs_match_the_records_made_before_the_accounting_settings():
    """Seeded default runs (5 % budget, seed 0) are those of the implementation before
    ``accounting`` and ``clip_dives`` existed (tests/data/hho_default_records.json)."""
    import json
    from pathlib import Path

    from rp2b.runner import run
    recs = json.loads((Path(__file__).parent / "data" / "hho_default_records.json").read_text())
    for m, want in recs.items():
        d = run("HHO", m, 0, budget_scale=0.05).comparable()
        assert {k: d[k] for k in want} == want, m


@pytest.mark.parametrize("max_fes", [1, 29, 31, 1237, 3000])
def test_hho_reference_accounting_spends_the_budget_exactly(max_fes):
    algo, p, batches = _recorded(max_fes, accounting="reference")
    assert p.fes == max_fes == sum(len(f) for _, _, f in batches)
    if max_fes > 100:
        assert algo.info["reevaluations"] > 0


def test_hho_reference_accounting_charges_the_repeated_scores():
    algo, _, batches = _recorded(3000, accounting="reference")
    moves = [X for stage, X, _ in batches if stage == "move"]
    assert all(len(X) == 30 for X in moves[:-1])        # every hawk scored each iteration
    dives = [(X, f) for stage, X, f in batches if stage in ("dive_y", "dive_z")]
    assert dives
    seen = {}
    for stage, X, f in batches:
        for x, c in zip(X, f):
            seen.setdefault(x.tobytes(), c)
    for X, f in dives:                                  # (candidate, own position) pairs
        if len(X) % 2 == 0:
            own = X[1::2]
            assert all(x.tobytes() in seen for x in own)
            assert np.array_equal(f[1::2], sphere(own))
    repeats = sum(len(f) for _, _, f in batches) - len(seen)
    assert repeats >= algo.info["reevaluations"] > 0
    dist, _, distinct = _recorded(3000)
    rows = np.concatenate([X for _, X, _ in distinct])
    assert "reevaluations" not in dist.info             # the default scores only new positions
    assert len(rows) - len(np.unique(rows, axis=0)) < repeats / 10   # (hawks clipped onto one corner aside)


@pytest.mark.parametrize("schedule", ["fes", "iterations"])
def test_hho_reference_accounting_runs_fewer_iterations(schedule):
    ref, p_ref, _ = _recorded(3000, accounting="reference", schedule=schedule)
    dist, p_dist, _ = _recorded(3000, schedule=schedule)
    assert p_ref.fes == p_dist.fes == 3000
    assert ref._generation < dist._generation
    if schedule == "iterations":                        # the budget ends with |E| still large
        assert ref.last_limit > dist.last_limit


def test_hho_dives_leave_the_box_only_when_unclipped():
    lb, ub = -10.0, 10.0
    for clip_dives in (True, False):
        for accounting in ("distinct", "reference"):
            _, p, batches = _recorded(3000, accounting=accounting, clip_dives=clip_dives)
            assert p.fes == 3000
            outside = {stage: any(np.any((X < lb) | (X > ub)) for s, X, _ in batches if s == stage)
                       for stage in ("move", "dive_y", "dive_z")}
            assert not outside["move"]                  # positions are clipped at each iteration's start
            assert (outside["dive_y"] or outside["dive_z"]) == (not clip_dives)


def _plain_sequential_iteration(P, F, rabbit, rng, limit, lb, ub, clip_dives, pod_mean_at_start=False):
    """One iteration of HHO.m's loop in plain numpy: hawk after hawk, X_m and the random hawk
    from the pod as it is at that moment (or, with ``pod_mean_at_start``, X_m from the pod at
    the iteration's start), a diving hawk's Y and Z decided before the next hawk moves, the
    rabbit fixed. The draws are those of the planner: U (9, n) first, then S and the Levy
    step of each failed Y. Returns the pod, its costs, the dive candidates Y in order and each
    hawk's candidate computed from X_m ({hawk: candidate})."""
    from baselines.metaheuristics.hho import levy_flight
    P, F = P.copy(), F.copy()
    n, d = P.shape
    U = rng.random((9, n))
    mean0 = P.mean(axis=0)
    used_mean, Ys = {}, []
    for i in range(n):
        Xm = mean0 if pod_mean_at_start else P.mean(axis=0)
        E, J = limit * (2 * U[0, i] - 1), 2 * (1 - U[1, i])
        q, r, r1, r2, r3, r4 = U[2:8, i]
        if abs(E) >= 1:
            if q >= 0.5:
                Xrand = P[min(int(U[8, i] * n), n - 1)]
                P[i] = np.clip(Xrand - r1 * np.abs(Xrand - 2 * r2 * P[i]), lb, ub)
            else:
                P[i] = np.clip((rabbit - Xm) - r3 * (lb + r4 * (ub - lb)), lb, ub)
                used_mean[i] = P[i].copy()
        elif r >= 0.5:
            P[i] = np.clip((rabbit - P[i]) - E * np.abs(J * rabbit - P[i]) if abs(E) >= 0.5
                           else rabbit - E * np.abs(rabbit - P[i]), lb, ub)
        else:
            y = rabbit - E * np.abs(J * rabbit - (P[i] if abs(E) >= 0.5 else Xm))
            y = np.clip(y, lb, ub) if clip_dives else y
            Ys.append(y)
            if abs(E) < 0.5:
                used_mean[i] = y
            if sphere(y[None])[0] < F[i]:
                P[i], F[i] = y, sphere(y[None])[0]
                continue
            z = y + rng.random((1, d)) * levy_flight(rng, (1, d))
            z = np.clip(z, lb, ub) if clip_dives else z
            if sphere(z)[0] < F[i]:
                P[i], F[i] = z[0], sphere(z)[0]
    return P, F, Ys, used_mean


@pytest.mark.parametrize("at_fes, accounting, clip_dives", [
    (0, "distinct", True), (3000, "distinct", True), (3000, "reference", True), (3000, "distinct", False)])
def test_hho_sequential_moves_use_the_partly_updated_pod(at_fes, accounting, clip_dives):
    """moves="sequential": one iteration (the first one, |E| up to 2, or one with |E| < 0.5,
    where the hard dives of Eq. 12 aim at X_m) equals a plain numpy loop over the hawks with
    the same random stream; X_m taken from the pod at the iteration's start gives other moves."""
    import copy
    algo, p = start("HHO", max_fes=4000, moves="sequential", accounting=accounting, clip_dives=clip_dives)
    while True:                                     # up to the scores that start an iteration
        X = algo.ask()
        if algo._stage == "move" and p.fes >= at_fes:
            break
        algo.tell(X, p.evaluate(X))
    f = p.evaluate(X)
    F = algo.f.copy()
    F[algo._rows] = f
    best = int(np.argmin(F))
    rabbit = algo.X[best].copy() if F[best] < algo.rabbit_f else algo.rabbit.copy()
    P0, rng = np.clip(algo.X, p.lb, p.ub), copy.deepcopy(algo.rng)
    limit = 2.0 * (1.0 - p.fes / p.max_fes)
    algo.tell(X, f)                                 # draws the iteration's numbers, moves up to a dive
    assert algo.last_limit == limit
    sizes, asked_Y = [], []
    while algo._stage != "move":                    # each dive test is asked alone
        X = algo.ask()
        sizes.append(len(X))
        if algo._stage == "dive_y":
            asked_Y.append(X[0].copy())
        assert np.array_equal(algo.rabbit, rabbit)  # the rabbit is updated at the iteration's top only
        algo.tell(X, p.evaluate(X))
    assert sizes and set(sizes) == {2 if accounting == "reference" else 1}
    want_X, want_F, want_Y, used_mean = _plain_sequential_iteration(P0, F, rabbit, copy.deepcopy(rng), limit,
                                                            p.lb, p.ub, clip_dives)
    assert np.array_equal(algo.X, want_X)           # the same operations in the same order
    known = ~algo.stale                             # hawks that dove keep the cost just decided
    assert np.array_equal(algo.f[known], want_F[known])
    assert len(asked_Y) == len(want_Y) and all(np.array_equal(a, b) for a, b in zip(asked_Y, want_Y))
    assert len(used_mean) > 3
    *_, at_start = _plain_sequential_iteration(P0, F, rabbit, copy.deepcopy(rng), limit, p.lb, p.ub,
                                               clip_dives, pod_mean_at_start=True)
    moved = np.any(want_X != P0, axis=1)            # hawks whose position changed this iteration
    first = next(i for i in sorted(used_mean) if moved[:i].any())
    gap, scale = np.abs(at_start[first] - used_mean[first]).max(), np.abs(used_mean[first]).max()
    assert gap > 1e-6 * scale                       # the mean of the partly updated pod differs


@pytest.mark.parametrize("accounting", ["distinct", "reference"])
@pytest.mark.parametrize("max_fes", [1, 29, 31, 1237, 3000])
def test_hho_sequential_moves_spend_the_budget_exactly(max_fes, accounting):
    algo, p, batches = _recorded(max_fes, moves="sequential", accounting=accounting)
    assert p.fes == max_fes == sum(len(f) for _, _, f in batches)
    if max_fes > 100:
        assert algo.info["dives"] > 0
        assert max(len(f) for s, _, f in batches if s != "move") == (2 if accounting == "reference" else 1)


def test_hho_sequential_moves_are_repeatable_and_combine_with_the_other_settings():
    from rp2b.runner import run
    for settings in ({"moves": "sequential"},
                     {"moves": "sequential", "accounting": "reference", "schedule": "iterations"},
                     {"moves": "sequential", "energy_decay": False, "clip_dives": False}):
        a, b = (run("HHO", "M5", 3, budget_scale=0.05, settings=settings).comparable() for _ in range(2))
        assert a == b and a["status"] == "ok" and a["fes_used"] == a["budget"]
        other = run("HHO", "M5", 4, budget_scale=0.05, settings=settings).comparable()
        assert other["cost"] != a["cost"]
    together = run("HHO", "M5", 3, budget_scale=0.05).comparable()
    assert together["cost"] != run("HHO", "M5", 3, budget_scale=0.05,
                                   settings={"moves": "sequential"}).comparable()["cost"]


# ---------------------------------------------------------------------- FA
def test_fa_raw_distance_weakens_attraction_on_a_wide_box():
    norm, _ = start("FA", lo=-10, hi=10)
    raw, _ = start("FA", lo=-10, hi=10, distance="raw")
    assert norm.dmax == pytest.approx(math.sqrt(6) * 20) and raw.dmax == 1.0
    # two fireflies 5 units apart: beta0 exp(-gamma r^2)
    r = 5.0
    assert 2.0 * math.exp(-(r / norm.dmax) ** 2) > 1.9 and 2.0 * math.exp(-(r / raw.dmax) ** 2) < 1e-10


def test_fa_raw_distance_moves_follow_yangs_attraction():
    algo, p = start("FA", dim=2, lo=-10, hi=10, distance="raw", alpha=0.0)
    X0 = algo.ask()
    algo.tell(X0, p.evaluate(X0))
    Y = algo.ask()
    I = algo.movers
    j_best = int(np.argmin(algo.f))
    # every move of a firefly far (> 10) from the brightest one barely changes it
    far = [k for k, i in enumerate(I) if np.linalg.norm(algo.X[i] - algo.X[j_best]) > 10]
    assert far
    moves = Y[far] - algo.X[I[far]]
    assert np.all(np.abs(moves) < 2.0)


# ---------------------------------------------------------------------- SA
@pytest.mark.parametrize("delta, expected", [("relative", math.exp(-0.01 / 0.1)), ("absolute", math.exp(-1 / 0.1))])
def test_sa_metropolis_on_relative_or_absolute_worsening(delta, expected):
    P = 4000
    algo, _ = start("SA", dim=2, pop_size=P, delta=delta)
    algo.X, algo.f = np.zeros((P, 2)), np.full(P, 100.0)
    algo.T = 0.1
    worse = np.full(P * algo.settings["n_move"], 101.0)       # every neighbour 1 % (1 unit) worse
    algo.tell(np.ones((worse.size, 2)), worse)
    accepted = float(np.mean(algo.f == 101.0))
    assert accepted == pytest.approx(expected, abs=4 * math.sqrt(expected * (1 - expected) / P) + 1e-3)


# ---------------------------------------------------------------------- CMAES
def test_cmaes_cma_without_restarts_stops_at_cmas_first_stop():
    p = Problem.from_function(sphere, -1 * np.ones(2), np.ones(2), 3000)
    algo = get_planner("CMAES-cma")(restart=False)
    algo.solve(p, np.random.default_rng(0))        # returns: no BudgetExhausted
    assert algo.info["restarts"] == 0 and p.fes < 3000 and algo.es.stop()


def test_cmaes_cma_rates_in_waypoints_use_half_the_search_dimension():
    algo, p = start("CMAES-cma", dim=14, rate_dimension="waypoints")
    nd = 7
    assert algo.es.cc_dynamic == pytest.approx(4 / (nd + 4))
    assert algo.es.c1_dynamic == pytest.approx(2 / (nd + math.sqrt(2)) ** 2)
    assert algo.es.adapt_sigma.cs == pytest.approx(4 / (14 + 4))   # Table 1 gives no c_sigma: unchanged
    assert algo.es.popsize == 4 + int(math.floor(3 * math.log(14)))



def test_cmaes_cma_popsize_factor_multiplies_the_default_population():
    algo, p = start("CMAES-cma", dim=14, popsize_factor=10)
    lam = 10 * (4 + int(math.floor(3 * math.log(14))))
    assert algo.es.popsize == lam and algo.params["mu"] == lam // 2
    X = algo.ask()
    assert X.shape == (lam, 14)
    fixed, _ = start("CMAES-cma", dim=14, popsize=30, popsize_factor=10)   # an explicit popsize wins
    assert fixed.es.popsize == 30
