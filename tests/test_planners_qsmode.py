"""QSMODE, DQSMODE and MODE (planners/): budget, repeatability, M1, Q-learning, DQN, warm start."""
import numpy as np
import pytest

torch = pytest.importorskip("torch", reason="torch is not installed (RP2B_NO_TORCH=1 set-up): "
                                                  "DQSMODE-literal's network needs it")

from rp2b.maps import Bounds, Map, get_map
from rp2b.problem import BudgetExhausted, Problem
from rp2b.registry import get_planner, planner_names
from rp2b.runner import run

from planners._dqn import DQNAgent
from planners.gridworld import GridWorld
from planners.qtable import QTable


def test_registered_names_and_settings():
    assert {"QSMODE", "DQSMODE", "MODE"} <= set(planner_names("rl-de"))
    assert get_planner("IMODEII").family == "metaheuristic"
    for name in ("QSMODE", "DQSMODE"):
        d = get_planner(name).defaults
        assert d["p_rl_init"] == 0.5 and d["p_rl_min"] == 0.0 and d["n_actions"] == 8
        assert d["c1_max"] == 20 and d["c2_max"] == 500 and d["grid_resolution"] == 0.15
        assert "warm_start_path" in d and "save_model_path" in d
    d = get_planner("DQSMODE-literal").defaults      # Table 1 (the learning DQSMODE: docs/qsmode.md)
    assert (d["replay_memory"], d["batch_size"], d["n_freq"]) == (1000, 32, 5)


@pytest.mark.parametrize("name", ["MODE", "QSMODE", "DQSMODE"])
@pytest.mark.parametrize("charge", [False, True])
def test_budget_is_exact(name, charge):
    r = run(name, "M22", 3, budget_scale=0.03, charge_reward_queries=charge)
    assert r.status == "ok", r.error
    assert r.fes_used == r.budget == 1200
    if name != "MODE":
        assert r.reward_queries > 0
        assert r.info["mode1"] + r.info["mode2"] >= r.iterations


@pytest.mark.parametrize("name", ["QSMODE", "DQSMODE"])
def test_same_seed_same_result_different_seeds_differ(name):
    a = run(name, "M24", 11, budget_scale=0.03)
    b = run(name, "M24", 11, budget_scale=0.03)
    c = run(name, "M24", 12, budget_scale=0.03)
    assert a.comparable() == b.comparable()
    assert not np.array_equal(a.best_x, c.best_x) and a.cost != c.cost


@pytest.mark.parametrize("name", ["QSMODE", "DQSMODE"])
def test_m1_straight_line(name):
    r = run(name, "M1", 5)
    assert r.fes_used == 10000
    assert abs(r.cost - 20.0250) < 1e-3
    assert r.collision_free


def _open_map():
    return Map("open", "open_field", (-1.0, -1.0), (1.2, 0.3), (), Bounds(-1.5, 1.5, -1.5, 1.5))


def test_q_learning_alone_reaches_goal_on_open_map():
    m = _open_map()
    problem = Problem.for_map(m, max_fes=10)
    w = GridWorld(m, 0.15, 8, 1000.0, -200.0, -1000.0)
    w.bind(problem)
    q = QTable(w, alpha=0.6, gamma=0.9)
    assert w.rollout_waypoints(q.table(), m.nd, 500)[0] is None  # untrained: no path
    rng = np.random.default_rng(0)
    for _ in range(1000):  # Mode-1 episodes from the start cell
        q.update(*w.mode1(problem, rng, 200))
    wp, n = w.rollout_waypoints(q.table(), m.nd, 500)
    assert wp is not None
    assert n < 20  # the goal is 15 cells (8-neighbourhood moves) away
    assert problem.reward_queries > 0 and problem.fes == 0


def test_dqn_step_lowers_loss_and_target_syncs():
    m = get_map("M22")
    problem = Problem.for_map(m, max_fes=10)
    w = GridWorld(m, 0.15, 8, 1000.0, -200.0, -1000.0)
    w.bind(problem)
    rng = np.random.default_rng(1)
    ag = DQNAgent(w, rng, gamma=0.9, memory=1000, batch=32, n_freq=5, lr=1e-2)
    for _ in range(5):
        ag.remember(*w.mode1(problem, rng, 20))
    idx = np.arange(32)
    # freeze the target so the objective on the fixed batch is fixed
    ag.n_freq = 10 ** 9
    before = float(ag.loss_on(idx).detach())
    for _ in range(30):
        ag.train_step(idx)
    assert float(ag.loss_on(idx).detach()) < before
    ag.n_freq = 5
    ag.train_steps = 0
    same = lambda: all(torch.equal(a, b) for a, b in zip(ag.main.parameters(), ag.target.parameters()))
    for k in range(1, 11):
        ag.train_step(idx)
        assert same() == (k % 5 == 0)


@pytest.mark.parametrize("name", ["QSMODE", "DQSMODE"])
def test_warm_start_loads_saved_model(name, tmp_path):
    path = str(tmp_path / ("model.npz" if name == "QSMODE" else "model.pt"))
    cls = get_planner(name)
    r = run(name, "M22", 2, budget_scale=0.03, settings={"save_model_path": path})
    assert r.status == "ok"
    first = cls(save_model_path=path)
    # rerun to get the trained agent object as saved
    run(name, "M22", 2, budget_scale=0.03, planner_obj=first)
    saved = first.agent.table().copy()
    warm = cls(warm_start_path=path)
    problem = Problem.for_map(get_map("M22"), max_fes=1)  # stops at the initial population
    with pytest.raises(BudgetExhausted):
        warm.solve(problem, np.random.default_rng(9))
    assert warm.info["warm_started"]
    np.testing.assert_array_equal(warm.agent.table(), saved)
    cold = cls()
    with pytest.raises(BudgetExhausted):
        cold.solve(Problem.for_map(get_map("M22"), max_fes=1), np.random.default_rng(9))
    assert not np.array_equal(cold.agent.table(), saved)


def test_public_code_options_run():
    r = run("QSMODE", "M22", 4, budget_scale=0.02,
            settings={"n_actions": 4, "c2_max": 10, "update_op_probs": False})
    assert r.status == "ok" and r.fes_used == r.budget
    assert r.info["op_probs"] == [1 / 3] * 3


@pytest.mark.parametrize("name", ["QSMODE", "DQSMODE"])
def test_a_saved_model_carries_its_map_experience_and_a_warm_run_can_load_it(name, tmp_path):
    """docs/qsmode.md, "Warm start": beside the model, <model>.experience.npz holds the cells the
    chains proved free and the reward table; ``warm_experience`` loads them, and refuses another
    map's."""
    from planners.qsmode import EXPERIENCE_SUFFIX
    path = str(tmp_path / "model")
    first = get_planner(name)(save_model_path=path)
    run(name, "M30", 1, budget_scale=0.05, planner_obj=first)
    d = np.load(path + EXPERIENCE_SUFFIX)
    assert str(d["kind"]) == "rl_experience" and str(d["map_id"]) == "M30"
    free = first.world.occ & ~first.blocked
    assert d["free"].shape == first.world.occ.shape and np.array_equal(d["free"], free) and free.any()
    assert d["rewards"].shape == (first.world.ny, first.world.nx, first.world.n_actions)
    np.testing.assert_array_equal(d["rewards"], first.table.R)
    warm = get_planner(name)(warm_start_path=path, warm_experience=True)
    with pytest.raises(BudgetExhausted):
        warm.solve(Problem.for_map(get_map("M30"), max_fes=1), np.random.default_rng(3))
    assert warm.info["warm_free_cells"] == int(free.sum())
    assert not (warm.blocked & free).any()                     # the proved cells are open to the rollout
    known = ~np.isnan(d["rewards"])
    np.testing.assert_array_equal(warm.table.R[known], d["rewards"][known])
    # without warm_experience the run starts with the grid's cells and an empty table, as before
    plain = get_planner(name)(warm_start_path=path)
    with pytest.raises(BudgetExhausted):
        plain.solve(Problem.for_map(get_map("M30"), max_fes=1), np.random.default_rng(3))
    assert np.array_equal(plain.blocked, plain.world.occ) and np.isnan(plain.table.R).all()
    # another map's experience is refused, naming the file
    other = get_planner(name)(warm_start_path=path, warm_experience=True)
    with pytest.raises(Exception, match="experience"):
        other.solve(Problem.for_map(get_map("M22"), max_fes=1), np.random.default_rng(3))


@pytest.mark.parametrize("name", ["QSMODE", "DQSMODE"])
def test_a_warm_run_with_polish_starts_from_its_learned_route_refined(name, tmp_path):
    path = str(tmp_path / "model")
    run(name, "M8", 1, settings={"save_model_path": path})
    # DQSMODE's greedy rollout reaches the goal only through the cells its chains proved free
    # (docs/qsmode.md, "Warm start"): its warm run needs the experience for a route
    extra = {"warm_experience": True} if name == "DQSMODE" else {}
    r = run(name, "M8", 2, budget_scale=0.1, settings={"warm_start_path": path, "warm_polish": 0.004, **extra})
    assert r.status == "ok" and r.fes_used == r.budget                   # the budget stays exact
    assert r.info["warm_route"] and r.info["warm_polished_cost"] <= r.info["warm_route_cost"]
    assert r.info["ls_fes"] >= 1 and r.cost <= r.info["warm_polished_cost"]
    again = run(name, "M8", 2, budget_scale=0.1, settings={"warm_start_path": path, "warm_polish": 0.004, **extra})
    assert again.cost == r.cost and np.array_equal(again.trace_best, r.trace_best)    # repeatable
    # a cold run ignores both settings
    c1 = run(name, "M30", 2, budget_scale=0.02)
    c2 = run(name, "M30", 2, budget_scale=0.02, settings={"warm_polish": 0.004, "warm_experience": True})
    assert c1.cost == c2.cost and np.array_equal(c1.trace_best, c2.trace_best)
