"""The evaluation layer: exact budget, best-so-far, trace, reward queries."""
import numpy as np
import pytest

from rp2b.maps import get_map
from rp2b.planner import AskTellPlanner, Planner, SettingsError
from rp2b.problem import BudgetExhausted, Problem, trace_grid
from rp2b.registry import REGISTRY, register, register_variant
from rp2b.runner import derive_seed, run


def sphere(X):
    return (X ** 2).sum(axis=1)


def test_last_batch_scores_only_the_remaining_rows():
    seen = []
    p = Problem.from_function(lambda X: (seen.append(len(X)), sphere(X))[1], [-1] * 3, [1] * 3, max_fes=10)
    p.evaluate(np.zeros((4, 3)))
    p.evaluate(np.zeros((4, 3)))
    with pytest.raises(BudgetExhausted):
        p.evaluate(np.ones((4, 3)))
    assert seen == [4, 4, 2] and p.fes == 10 and p.remaining == 0
    with pytest.raises(BudgetExhausted):
        p.evaluate(np.ones((1, 3)))
    assert seen == [4, 4, 2]


@pytest.mark.parametrize("max_fes, pop", [(1, 30), (29, 30), (300, 30), (1001, 7)])
def test_budget_never_exceeded_and_trace_monotone(max_fes, pop):
    rng = np.random.default_rng(max_fes)
    p = Problem.for_map(get_map("M16"), max_fes=max_fes)
    with pytest.raises(BudgetExhausted):
        while True:
            p.evaluate(rng.uniform(p.lb, p.ub, (pop, p.dim)))
    assert p.fes == max_fes
    best = p.best_so_far()
    assert best.size == max_fes and np.all(np.diff(best) <= 0)
    g, b = p.trace()
    assert g[-1] == max_fes and np.all(np.diff(g) > 0) and np.all(np.diff(b) <= 0)
    assert b[-1] == p.best_cost == best[-1]
    assert p.cost_model.score(p.best_x).cost == pytest.approx(p.best_cost, rel=1e-12)


def test_trace_grid_every_percent():
    g = trace_grid(10000)
    for k in range(1, 101):
        assert k * 100 in g
    assert g[0] == 1 and g[-1] == 10000
    assert trace_grid(7)[-1] == 7


def test_best_is_strict_improvement():
    p = Problem.from_function(lambda X: np.zeros(len(X)), [-1], [1], max_fes=10)
    p.evaluate(np.array([[0.5], [0.1]]))
    assert p.best_x.tolist() == [0.5]


def test_one_row_at_a_time_records_what_batches_record():
    """A single-row evaluation (its own fast path) leaves the same best-so-far trace, best cost and
    best point as the same rows scored in batches; a NaN cost is recorded as np.minimum records it
    (NaN in the trace at that evaluation, never the best)."""
    rng = np.random.default_rng(2)
    vals = rng.random(40)
    vals[[7, 8, 20]] = vals[[3, 3, 15]]                 # ties with earlier values

    def cost(X):
        return vals[X[:, 0].astype(int)]
    X = np.arange(vals.size, dtype=float)[:, None]
    one = Problem.from_function(cost, [0], [100], max_fes=vals.size)
    for x in X:
        one.evaluate(x[None, :])
    two = Problem.from_function(cost, [0], [100], max_fes=vals.size)
    for k in range(0, vals.size, 2):
        two.evaluate(X[k:k + 2])
    assert np.array_equal(one.best_so_far(), two.best_so_far())
    assert one.best_cost == two.best_cost and np.array_equal(one.best_x, two.best_x) and one.fes == two.fes
    p = Problem.from_function(lambda X: np.where(X[:, 0] > 1, np.nan, X[:, 0]), [0], [3], max_fes=3)
    for x in ([1.0], [2.0], [0.5]):
        p.evaluate(np.array([x]))
    assert np.array_equal(p.best_so_far(), [1.0, np.nan, 0.5], equal_nan=True)
    assert p.best_cost == 0.5 and p.best_x.tolist() == [0.5]


def test_reward_queries_counted_and_optionally_charged():
    m = get_map("M2")
    A, B = np.array([[0.0, 0.0], [1.0, 1.0]]), np.array([[0.5, 0.5], [3.0, 3.0]])
    p = Problem.for_map(m, max_fes=3)
    c = p.segment_costs(A, B)
    assert p.reward_queries == 2 and p.fes == 0
    assert c[0] == pytest.approx(np.hypot(0.5, 0.5))
    assert c[1] > np.hypot(2, 2)  # crosses the circle
    q = Problem.for_map(m, max_fes=3, charge_reward_queries=True)
    q.segment_costs(A, B)
    assert q.fes == 2 and q.reward_queries == 2
    with pytest.raises(BudgetExhausted):
        q.segment_costs(A, B)
    assert q.fes == 3


def test_bad_candidate_shape():
    p = Problem.for_map(get_map("M4"), max_fes=10)
    with pytest.raises(ValueError, match=r"shape \(P, 4\)"):
        p.evaluate(np.zeros((2, 3)))


class _Toy(AskTellPlanner):
    name = "_ToyRandom"
    family = "test"
    defaults = {"pop": 10, "scale": 1.0, "flag": False, "mode": "a"}
    choices = {"mode": ("a", "b")}

    def setup(self, problem, rng):
        self.p = problem

    def ask(self):
        return self.rng.uniform(self.p.lb, self.p.ub, (self.settings["pop"], self.p.dim)) * self.settings["scale"]

    def tell(self, X, f):
        pass


class _Crash(Planner):
    name = "_Crash"
    family = "test"

    def solve(self, problem, rng):
        problem.evaluate(rng.uniform(problem.lb, problem.ub, (5, problem.dim)))
        raise RuntimeError("boom")


register(_Toy)
register(_Crash)


def test_settings_validation():
    assert _Toy(pop="12", scale="0.5", flag="true").settings == {"pop": 12, "scale": 0.5, "flag": True, "mode": "a"}
    with pytest.raises(SettingsError, match=r"unknown setting\(s\) popsize; valid: flag, mode, pop, scale"):
        _Toy(popsize=3)
    with pytest.raises(SettingsError, match="expects an integer"):
        _Toy(pop=2.5)
    with pytest.raises(SettingsError, match="must be one of a, b"):
        _Toy(mode="c")


def test_registry_refuses_clash_and_registers_variants():
    class Other(_Toy):
        name = "_ToyRandom"
    with pytest.raises(ValueError, match="already registered"):
        register(Other)
    V = register_variant("_ToySmall", _Toy, pop=3)
    assert REGISTRY["_ToySmall"] is V and V().settings["pop"] == 3
    with pytest.raises(ValueError, match="no setting"):
        register_variant("_ToyBad", _Toy, nope=1)


def test_runner_record_and_repeatability():
    a = run("_ToyRandom", "M5", 7, budget_scale=0.01)
    b = run("_ToyRandom", "M5", 7, budget_scale=0.01)
    c = run("_ToyRandom", "M5", 8, budget_scale=0.01)
    assert a.status == "ok" and a.fes_used == a.budget == 300 and a.iterations == 30
    assert a.comparable() == b.comparable()
    assert a.cost != c.cost
    assert len(a.path) == 100 and a.n_waypoints == 3 and a.reached_goal
    assert a.trace_best[-1] == pytest.approx(a.cost)


def test_failing_planner_gives_failed_record_with_its_best():
    r = run("_Crash", "M5", 1, budget_scale=0.01)
    assert r.status == "failed" and "RuntimeError: boom" in r.error
    assert r.fes_used == 5 and r.cost is not None and not r.success


def test_derived_seeds_are_stable_and_distinct():
    s = {derive_seed(0, p, m, i) for p in ("DE", "GA") for m in ("M1", "M2") for i in range(5)}
    assert len(s) == 20 and derive_seed(0, "DE", "M1", 3) == derive_seed(0, "DE", "M1", 3)


class _Stuck(Planner):
    name = "_Stuck"
    family = "test"
    kind = "polyline"

    def solve(self, problem, rng):
        from rp2b.planner import PolylinePlan
        m = problem.map
        return PolylinePlan(np.array([m.start, (m.start[0] + 0.5, m.start[1])]), False, 3)


register(_Stuck)


def test_unfinished_polyline_is_scored_with_a_segment_to_the_goal():
    r = run("_Stuck", "M2", 0)
    m = get_map("M2")
    assert not r.reached_goal and not r.success and r.n_waypoints == 0 and len(r.path) == 2
    expect = 0.5 + np.hypot(m.goal[0] - 0.5, m.goal[1])
    assert r.length == pytest.approx(expect)
    assert r.violation > 0  # the closing segment crosses the circle of M2


def _unfused(m, max_fes):
    """The map problem scored through the cost model and the Python record (the plain path)."""
    p = Problem.for_map(m, max_fes)
    p._fused = False
    return p


@pytest.mark.parametrize("map_id", ["M1", "M22", "M50"])
def test_a_map_problem_scores_and_records_in_one_call_as_the_plain_path_does(map_id):
    m = get_map(map_id)
    rng = np.random.default_rng(7)
    fused, plain = Problem.for_map(m, 200), _unfused(m, 200)
    assert fused._fused and not plain._fused
    b = m.bounds
    batches = [rng.uniform([b.xmin, b.ymin] * m.nd, [b.xmax, b.ymax] * m.nd, size=(k, 2 * m.nd))
               for k in (1, 7, 1, 30, 2, 1, 64, 3, 1, 90)]
    batches.insert(3, np.tile(m.straight_line().reshape(1, -1), (2, 1)))   # ties: the first is kept
    batches.insert(6, batches[4][::2])                                      # a non-contiguous batch
    for X in batches:
        outs = []
        for p in (fused, plain):
            try:
                outs.append(("ok", p.evaluate(X).tolist()))
            except BudgetExhausted:
                outs.append(("exhausted", None))
        assert outs[0] == outs[1]
        assert fused.fes == plain.fes and fused.best_cost == plain.best_cost
        assert np.array_equal(fused.best_x, plain.best_x)
        assert np.array_equal(fused.best_so_far(), plain.best_so_far())
    assert fused.fes == 200                                    # the last batch was cut at the budget
    assert np.array_equal(fused.trace()[1], plain.trace()[1])


def test_the_fused_record_keeps_numpys_semantics_nan_and_ties():
    from rp2b.kernels import record_batch
    nan, inf = float("nan"), float("inf")
    cases = [([1.0, nan, 0.5], 2.0), ([nan, 1.0], 2.0), ([1.0, 0.5], nan), ([3.0, 1.0, 1.0], 2.0),
             ([0.5, 0.5], 0.5), ([2.0], 1.0), ([0.5], 1.0), ([nan], 1.0), ([1.0], nan), ([4.0, 3.0, 5.0], inf)]
    for costs, best in cases:
        f = np.array(costs)
        at = np.full(len(f) + 2, -1.0)
        i = record_batch(f, at, 2, best)
        if len(f) == 1:       # the problem's one-candidate case
            want_at, want = [best if best <= f[0] else f[0]], (0 if f[0] < best else -1)
        else:
            want_at = np.minimum.accumulate(np.concatenate([[best], f]))[1:]
            j = int(np.argmin(f))
            want = j if f[j] < best else -1
        assert np.array_equal(at[2:], want_at, equal_nan=True) and i == want, (costs, best)
        assert (at[:2] == -1.0).all()
