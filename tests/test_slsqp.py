"""planners.slsqp.minimize_slsqp against scipy.optimize.minimize(method="SLSQP"): the same objective and
gradient calls, point by point, the same result, and the MODE family's runs the same bit for bit."""
import numpy as np
import pytest
from scipy.optimize import minimize

import planners.mode as mode_module
from planners.slsqp import compiled_step_available, minimize_slsqp
from rp2b.runner import run


def _problem(rng, n):
    """A smooth objective with its minimum partly outside the box, a logged objective and gradient."""
    A = rng.normal(size=(n, n))
    H = A @ A.T + 0.1 * np.eye(n)
    c = rng.normal(size=n) * 3.0
    log = []

    def fun(x):
        log.append(("f", x.copy()))
        d = x - c
        return float(0.5 * d @ H @ d + np.sum(np.sin(3.0 * x)))

    def jac(x):
        log.append(("g", x.copy()))
        return H @ (x - c) + 3.0 * np.cos(3.0 * x)

    return fun, jac, log


def _scipy(fun, jac, x0, lb, ub, maxiter, ftol):
    return minimize(fun, x0, jac=jac, method="SLSQP", bounds=list(zip(lb, ub)),
                    options={"maxiter": maxiter, "ftol": ftol}).x


def test_the_compiled_step_of_the_pinned_scipy_is_used():
    assert compiled_step_available()


@pytest.mark.parametrize("seed", range(12))
def test_the_same_calls_in_the_same_order_and_the_same_result(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 25))
    lb = rng.uniform(-2.0, 0.0, n)
    ub = lb + rng.uniform(0.5, 3.0, n)
    x0 = rng.uniform(lb - 0.5, ub + 0.5)           # partly outside the box: both clip it first
    maxiter, ftol = (int(rng.integers(1, 6)), 1e-6) if seed % 3 == 0 else (10 ** 6, 1e-12)
    runs = []
    for solver in (_scipy, lambda *a: minimize_slsqp(*a[:5], maxiter=a[5], ftol=a[6])):
        fun, jac, log = _problem(np.random.default_rng(1000 + seed), n)
        x = solver(fun, jac, x0.copy(), lb, ub, maxiter, ftol)
        runs.append((x, log))
    (xa, la), (xb, lb_) = runs
    assert len(la) == len(lb_) and len(la) > 2
    for (ka, pa), (kb, pb) in zip(la, lb_):
        assert ka == kb and np.array_equal(pa, pb)
    assert np.array_equal(xa, xb)


def test_an_exception_in_the_objective_propagates_after_the_same_calls():
    class Spent(Exception):
        pass

    for solver in ("scipy", "ours"):
        fun, jac, log = _problem(np.random.default_rng(5), 6)
        calls = [0]

        def capped(x):
            calls[0] += 1
            if calls[0] > 4:
                raise Spent
            return fun(x)

        lb, ub = -5.0 * np.ones(6), 5.0 * np.ones(6)
        with pytest.raises(Spent):
            if solver == "scipy":
                _scipy(capped, jac, np.zeros(6), lb, ub, 10 ** 6, 1e-12)
            else:
                minimize_slsqp(capped, jac, np.zeros(6), lb, ub, maxiter=10 ** 6, ftol=1e-12)
        if solver == "scipy":
            first = [(k, p.copy()) for k, p in log]
        else:
            assert len(log) == len(first)
            assert all(ka == kb and np.array_equal(pa, pb) for (ka, pa), (kb, pb) in zip(first, log))


@pytest.mark.parametrize("planner,map_id", [("MODE", "M16"), ("IMODEII", "M8"), ("QSMODE", "M22"), ("DQSMODE", "M30")])
def test_the_mode_family_runs_are_those_of_scipy_minimize(monkeypatch, planner, map_id):
    kw = dict(budget_scale=0.3)
    ours = run(planner, map_id, 11, **kw)
    monkeypatch.setattr(mode_module, "minimize_slsqp",
                        lambda fun, jac, x0, lb, ub, *, maxiter, ftol: _scipy(fun, jac, x0, lb, ub, maxiter, ftol))
    theirs = run(planner, map_id, 11, **kw)
    assert ours.info["ls_runs"] > 0
    assert ours.cost == theirs.cost and np.array_equal(ours.best_x, theirs.best_x)
    assert ours.fes_used == theirs.fes_used and ours.iterations == theirs.iterations
    assert np.array_equal(ours.trace_best, theirs.trace_best)
    assert {k: v for k, v in ours.info.items() if not k.endswith("time")} == \
        {k: v for k, v in theirs.info.items() if not k.endswith("time")}


def test_the_memo_compares_points_as_array_equal_does():
    from planners.slsqp import same_values
    a = np.array([0.0, 1.5, -2.0])
    cases = [a.copy(), np.array([-0.0, 1.5, -2.0]), np.array([0.0, 1.5, -2.0000000000000004]),
             np.array([np.nan, 1.5, -2.0])]
    for b in cases:
        assert same_values(a, b) == np.array_equal(a, b)
        assert same_values(b, b) == np.array_equal(b, b)
