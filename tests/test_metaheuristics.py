"""Properties every metaheuristic baseline must have, checked for every planner
registered with family "metaheuristic" (so a new module in
baselines/metaheuristics/ is covered without editing this file).

- exact budget: the objective receives exactly max_fes rows, never more, also
  for budgets that are not a multiple of the population (or below it);
- repeatable seeds: the same seed gives the same best point, another seed a
  different one;
- bounds: every row the objective receives lies in the box;
- progress: on the 10-D sphere and on map M14 the best cost ends below the
  best of the first scored batch (the initial population), and for the
  algorithms listed in SPHERE_TARGET below a fixed target.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from rp2b.maps import get_map
from rp2b.problem import BudgetExhausted, Problem
from rp2b.registry import get_planner, planner_names
from rp2b.runner import run

#: every metaheuristic implementation (a registered variant is one of these with some settings changed,
#: a reading of docs/fidelity.md, and is checked by its own records: tests/test_named_configurations.py)
NAMES = [n for n in planner_names(family="metaheuristic") if not get_planner(n).variant_of]
OURS = ["GA", "DE", "SA", "PSO", "ABC", "CSO", "CSOA", "FA"]
DOCS = Path(__file__).resolve().parents[1] / "docs" / "baselines.md"

#: Expected result on the 10-D sphere (bounds [-10, 10], 20,000 evaluations).
#: Every algorithm must end below its initial population's best; the ones
#: listed with a number must also end below that number. Notes say where an
#: algorithm's own settings limit it (the algorithm is not loosened for the test).
SPHERE_TARGET: dict[str, float] = {"CMAES": 1e-6, "CMAES-cma": 1e-6, "DE": 1e-6, "TLBO": 1e-6, "GWO": 1e-6, "IMODEII": 1e-6}
SPHERE_NOTES: dict[str, str] = {
    "PSO": ("Table 1's w = 0.3, c1 = c2 = 1 make the swarm contract onto its best point before it "
            "reaches the optimum (best values 0.2-4 over seeds; mealpy's OriginalPSO with the same "
            "settings also stalls, see studies/validation.md). Held to 'below the initial best'; "
            "test_pso_converges_with_standard_coefficients shows the implementation converges with "
            "the usual constriction-equivalent coefficients."),
    "BAS": "the step and antenna length decay geometrically (eta = 0.95), which freezes the search early.",
    "SA": "sigma shrinks by 0.98 and T by 0.99 only every 20 sub-iterations of 150 evaluations: "
          "20,000 evaluations are 6.7 temperature steps, so it is still exploring.",
    "FA": "N(N-1)/2 evaluated moves per iteration leave only ~46 iterations in 20,000 evaluations.",
}


class Recorder:
    """Batch objective wrapper that keeps every row it is asked to score."""

    def __init__(self, f):
        self.f = f
        self.batches: list[np.ndarray] = []

    def __call__(self, X):
        self.batches.append(np.array(X, copy=True))
        return self.f(X)

    @property
    def rows(self) -> np.ndarray:
        return np.vstack(self.batches)

    def first_batch_best(self) -> float:
        return float(np.min(self.f(self.batches[0])))


def sphere(X):
    return np.einsum("ij,ij->i", X, X)


def solve(name: str, problem: Problem, seed: int, **settings):
    algo = get_planner(name)(**settings)
    try:
        algo.solve(problem, np.random.default_rng(seed))
    except BudgetExhausted:
        pass
    return algo


def test_registry_has_our_algorithms():
    assert set(OURS) <= set(NAMES)
    for n in OURS:
        cls = get_planner(n)
        assert cls.family == "metaheuristic" and cls.kind == "waypoint" and cls.reference
        assert cls.defaults["pop_size"] == 30


@pytest.mark.parametrize("name", OURS)
def test_documented(name):
    text = DOCS.read_text()
    assert re.search(rf"^## {re.escape(name)}\b", text, re.M), f"docs/baselines.md lacks a '## {name}' section"


@pytest.mark.parametrize("max_fes", [7, 1237])
@pytest.mark.parametrize("name", NAMES)
def test_exact_budget(name, max_fes):
    rec = Recorder(sphere)
    p = Problem.from_function(rec, -5 * np.ones(6), 5 * np.ones(6), max_fes)
    solve(name, p, seed=11)
    assert p.fes == max_fes
    assert sum(len(b) for b in rec.batches) == max_fes
    assert len(p.best_so_far()) == max_fes


@pytest.mark.parametrize("name", NAMES)
def test_exact_budget_through_runner(name):
    r = run(name, "M4", seed=5, budget_scale=0.0311)   # 622 evaluations, not a multiple of 30
    assert r.status == "ok", r.error
    assert r.budget == 622 and r.fes_used == r.budget
    assert r.family == "metaheuristic" and r.cost is not None and r.iterations > 0


@pytest.mark.parametrize("name", NAMES)
def test_seeds(name):
    def best(seed):
        p = Problem.from_function(sphere, -10 * np.ones(5), 10 * np.ones(5), 1500)
        solve(name, p, seed)
        return p.best_cost, p.best_x
    c1, x1 = best(3)
    c2, x2 = best(3)
    c3, x3 = best(4)
    assert c1 == c2 and np.array_equal(x1, x2)
    assert not np.array_equal(x1, x3)


@pytest.mark.parametrize("name", NAMES)
def test_every_point_in_bounds(name):
    lb = np.array([-3.0, 0.0, -1.0, 2.0, -5.0, 1.0])
    ub = np.array([1.0, 4.0, 5.0, 3.0, -2.0, 9.0])
    # optimum outside the box on every coordinate: the search presses against the bounds
    c = np.where(np.arange(6) % 2 == 0, ub + 2.0, lb - 2.0)
    rec = Recorder(lambda X: ((X - c) ** 2).sum(1))
    p = Problem.from_function(rec, lb, ub, 3000)
    solve(name, p, seed=2)
    R = rec.rows
    assert len(R) == 3000
    assert np.isfinite(R).all()
    assert (R >= lb).all() and (R <= ub).all()


@pytest.mark.parametrize("name", NAMES)
def test_sphere_progress(name):
    rec = Recorder(sphere)
    p = Problem.from_function(rec, -10 * np.ones(10), 10 * np.ones(10), 20000)
    solve(name, p, seed=0)
    initial = rec.first_batch_best()
    assert p.fes == 20000
    assert p.best_cost < initial, f"{name}: no progress from {initial}"
    if name in SPHERE_TARGET:
        assert p.best_cost < SPHERE_TARGET[name], f"{name}: {p.best_cost:.3g} >= {SPHERE_TARGET[name]}"


def test_pso_converges_with_standard_coefficients():
    """The stall of PSO at Table 1's coefficients is the settings', not the code's."""
    p = Problem.from_function(sphere, -10 * np.ones(10), 10 * np.ones(10), 20000)
    solve("PSO", p, seed=0, w=0.7298, c1=1.49618, c2=1.49618)
    assert p.best_cost < 1e-6


@pytest.mark.parametrize("name", NAMES)
def test_map_progress(name):
    m = get_map("M14")
    base = Problem.for_map(m, max_fes=4000)
    rec = Recorder(base.cost_model.cost)
    p = Problem(rec, base.lb, base.ub, 4000, map=m, cost_model=base.cost_model)
    solve(name, p, seed=1)
    assert p.fes == 4000
    assert p.best_cost < rec.first_batch_best()
