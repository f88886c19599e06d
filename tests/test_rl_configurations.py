"""The two RL configurations of QSMODE/DQSMODE: the literal reading kept bit for bit, the learning one
reaching the goal; cell chains, the reward table and the rollout rules."""
import json
from pathlib import Path

import numpy as np
import pytest
from conftest import NO_TORCH, needs_torch, records_file

from rp2b.cost import CostModel
from rp2b.maps import get_map
from rp2b.problem import Problem
from rp2b.registry import get_planner
from rp2b.runner import run

from planners._cell_chains import RewardTable, action_index, path_chains
from planners.gridworld import GridWorld
from planners.qtable import QTable
from planners.rollout import greedy_rollout_fresh
from planners.qsmode import DQN_LEARNING, DQN_LITERAL, RL_LEARNING, RL_LITERAL

DATA = Path(__file__).parent / "data" / "rl_literal_records.json"
#: info keys the literal configuration gained with the rollout-success share (no effect on the search)
NEW_INFO = {"rl_feasible_iterations", "rl_goal_iterations", "rl_goal_share"}


def _strip(d: dict) -> dict:
    d = dict(d)
    for k in ("settings", "settings_digest", "versions", "planner"):
        d.pop(k, None)
    d["info"] = {k: v for k, v in d["info"].items() if k not in NEW_INFO}
    return d


@pytest.mark.parametrize("case", [pytest.param(c, marks=needs_torch) if c["planner"] == "DQSMODE" else c
                                  for c in json.loads(DATA.read_text())], ids=lambda c: f"{c['planner']}-{c['map']}")
def test_literal_configuration_is_bit_identical_to_the_first_implementation(case):
    case = next(c for c in json.loads(records_file("rl_literal_records").read_text())
                if (c["planner"], c["map"]) == (case["planner"], case["map"]))
    """QSMODE-literal / DQSMODE-literal reproduce the records the RL part gave before the learning
    configuration existed (tests/data/rl_literal_records.json), every field but timing."""
    r = run(case["planner"] + "-literal", case["map"], case["seed"], budget_scale=case["budget_scale"])
    assert _strip(r.comparable()) == case["record"]
    assert r.info["rl_paths"] == 0                      # the literal reading never reaches the goal here
    assert r.info["rl_feasible_iterations"] > 0


def test_defaults_are_the_learning_configuration_and_variants_the_literal_one():
    for name in ("QSMODE", "DQSMODE"):
        d = get_planner(name).defaults
        assert {k: d[k] for k in RL_LEARNING} == RL_LEARNING
        lit = get_planner(name + "-literal").defaults
        assert {k: lit[k] for k in RL_LITERAL} == RL_LITERAL
        own = set(RL_LITERAL) | set(DQN_LITERAL)
        assert {k: v for k, v in lit.items() if k not in own} == {k: v for k, v in d.items() if k not in own}
    lit = get_planner("DQSMODE-literal").defaults
    assert {k: lit[k] for k in DQN_LITERAL} == DQN_LITERAL
    assert (lit["replay_memory"], lit["batch_size"], lit["learning_rate"]) == (1000, 32, 1e-3)  # Table 1
    d = get_planner("DQSMODE").defaults
    assert {k: d[k] for k in DQN_LEARNING} == DQN_LEARNING


@pytest.mark.parametrize("map_id", ["M14", "M30", "M45"])   # multiple obstacles, narrow passage, maze
def test_learning_qsmode_rollout_reaches_the_goal(map_id):
    r = run("QSMODE", map_id, 3, budget_scale=0.2)
    assert r.status == "ok", r.error
    i = r.info
    assert i["rl_feasible_iterations"] > 50
    assert i["rl_goal_share"] >= 0.8
    assert i["rl_paths"] >= i["rl_goal_iterations"] > 0
    assert i["rl_accepted"] > 0                          # some RL paths replaced the worst individual


def _chains(m, X, n_actions=8):
    cm = CostModel(m)
    w = GridWorld(m, 0.15, n_actions, 1000.0, -200.0, -1000.0)
    Q = cm.samples(X)
    return w, cm, Q, path_chains(Q, w.origin, w.res, w.nx, w.ny, w.goal, np.ascontiguousarray(cm.circles),
                                 np.ascontiguousarray(cm.rects), n_actions == 4, np.zeros(len(X), bool))


@pytest.mark.parametrize("n_actions", [8, 4])
def test_chains_are_connected_and_follow_the_collision_free_prefix(n_actions):
    m = get_map("M30")
    rng = np.random.default_rng(0)
    X = rng.uniform(-10, 10, size=(40, m.nd * 2))
    X[0] = m.straight_line().reshape(-1)
    w, cm, Q, (cells, off, reached, free) = _chains(m, X, n_actions)
    _, _, viol = cm.evaluate(X)
    assert np.array_equal(free, viol == 0.0)           # the chain's collision test is the cost model's
    assert np.array_equal(cells[off[:-1]], np.repeat(w.start[None], len(X), 0))
    for p in range(len(X)):
        c = cells[off[p]:off[p + 1]]
        d = np.abs(np.diff(c, axis=0))
        if n_actions == 8:
            assert np.all(d.max(axis=1) == 1)          # one 8-neighbour step per transition
        else:
            assert np.all(d.sum(axis=1) == 1)          # one 4-neighbour step
        assert reached[p] == bool(np.all(c[-1] == w.goal))
        if free[p]:
            assert reached[p]                          # a collision-free path's chain ends at the goal
        goal_hits = np.all(c == w.goal, axis=1)
        assert goal_hits.sum() <= 1                   # cut at the first entry into the goal cell


def test_chain_transitions_forward_and_backward():
    from planners._cell_chains import pack_chains
    m = get_map("M14")
    X = m.straight_line().reshape(1, -1)
    w, cm, Q, (cells, off, reached, free) = _chains(m, X)
    act = action_index(w.steps)
    blocked = w.occ.copy()
    T = pack_chains(cells, off, act, w.goal, False, blocked, True)
    s, a, s2, done = T[:, 0:2].astype(int), T[:, 2].astype(int), T[:, 3:5].astype(int), T[:, 5] != 0
    assert len(a) == len(cells) - 1
    assert np.array_equal(s, cells[:-1]) and np.array_equal(s2, cells[1:])
    assert np.array_equal(s2 - s, w.steps[a])
    assert done[-1] == reached[0] and not done[:-1].any()
    assert np.isnan(T[:, 6:]).all()                      # rewards and returns are filled later
    assert not blocked[cells[:, 1], cells[:, 0]].any()   # the chain's cells are passable now
    Tb = pack_chains(cells, off, act, w.goal, True, blocked, False)
    assert np.array_equal(Tb[:, :6], T[::-1, :6])


def test_reward_table_queries_each_pair_once():
    m = get_map("M16")
    p = Problem.for_map(m, budget_scale=0.01)
    w = GridWorld(m, 0.15, 8, 1000.0, -200.0, -1000.0)
    w.bind(p)
    t = RewardTable(w, p)
    s = np.array([[10, 10], [10, 10], [11, 10], [10, 10]])
    a = np.array([0, 0, 3, 5])
    r1 = t.of(s, a)
    assert p.reward_queries == 3 == t.queried
    r2 = t.of(s[::-1], a[::-1])
    assert p.reward_queries == 3                       # already tabulated: no new query
    assert np.array_equal(r1, r2[::-1]) and r1[0] == r1[1]
    # the same formula as a fresh query of the literal reading
    s2 = s + w.steps[a]
    fresh = w.rewards(p, s, s2, np.zeros(len(s), np.int64))
    assert np.allclose(r1, fresh, rtol=0, atol=0)
    # without tabulation every move is a query
    u = RewardTable(w, p, tabulate=False)
    q0 = p.reward_queries
    assert np.array_equal(u.of(s, a), r1) and p.reward_queries == q0 + 4
    assert np.array_equal(u.of(s, a), r1) and p.reward_queries == q0 + 8


def test_charged_reward_queries_are_counted_once_per_pair():
    a = run("QSMODE", "M22", 2, budget_scale=0.03, charge_reward_queries=True)
    assert a.status == "ok" and a.fes_used == a.budget
    assert a.reward_queries == a.info["rl_reward_pairs"]


def test_fresh_rollout_never_revisits_and_fails_when_boxed_in():
    occ = np.zeros((5, 5), bool)
    steps = np.array([[1, 0], [0, 1], [-1, 0], [0, -1]])
    seen = np.zeros((5, 5), np.int64)
    Q = np.zeros((5, 5, 4))
    Q[..., 0] = 1.0                                    # always prefer +x
    out, n, ok = greedy_rollout_fresh(Q, occ, np.array([0, 0]), np.array([4, 0]), steps, 50, seen, 1)
    assert ok and n == 3 and np.array_equal(out[:n], [[1, 0], [2, 0], [3, 0]])
    # goal walled off: the rollout may not step back into visited cells, so it ends
    occ[:, 3] = True
    out, n, ok = greedy_rollout_fresh(Q, occ, np.array([0, 0]), np.array([4, 0]), steps, 500, seen, 2)
    assert not ok and n < 15
    cells = {tuple(c) for c in out[:n]}
    assert len(cells) == n                            # no cell twice


def test_pessimistic_start():
    m = get_map("M3")
    w = GridWorld(m, 0.15, 8, 1000.0, -200.0, -1000.0)
    q = QTable(w, 0.6, 0.9, q0=-1000.0 / (1 - 0.9))
    assert np.all(q.Q == -1000.0 / (1 - 0.9)) and q.Q[0, 0, 0] == pytest.approx(-10000.0)
    assert get_planner("QSMODE")()._q0() == pytest.approx(-10000.0)
    assert get_planner("QSMODE-literal")()._q0() == 0.0


def _random_batch(rng, n_rows, nc, na, B):
    """A replay batch for the cell network's training step: cells in [0, n_rows), actions, rewards,
    next cells, done flags (20 %), known returns (half, else NaN) and untried actions (40 %)."""
    rows = rng.integers(0, n_rows, B)
    a = rng.integers(0, na, B)
    r = rng.standard_normal(B)
    rows2 = rng.integers(0, nc, B)
    done = rng.random(B) < 0.2
    G = np.where(rng.random(B) < 0.5, rng.standard_normal(B) * 5, np.nan)
    untried = rng.random((B, na)) < 0.4
    return rows, a, r, rows2, done, G, untried


def test_cell_network_training_step_equals_torch():
    """One compiled training step of the cell-input Q-network (forward, loss with untried-action
    targets, gradients, Adam on the dense layers, SparseAdam on the cell table) against torch."""
    torch = pytest.importorskip("torch", reason=NO_TORCH)
    from planners._cell_dqn import train_kernel
    rng = np.random.default_rng(4)
    nc, h1, h2, na, B = 50, 6, 5, 8, 12
    P = [rng.standard_normal((nc, h1)), rng.standard_normal(h1) * 0.1, rng.standard_normal((h2, h1)) * 0.4,
         rng.standard_normal(h2) * 0.1, rng.standard_normal((na, h2)) * 0.4, rng.standard_normal(na) * 0.1]
    Tn = [p + 0.01 * rng.standard_normal(p.shape) for p in P]
    rows, a, r, rows2, done, G, untried = _random_batch(rng, nc, nc, na, B)
    rows[3] = rows[0]                                   # a repeated cell
    q0s, gamma, scale, lr = -1.0, 0.9, 10.0, 0.01
    # torch reference, float64
    tp = [torch.tensor(p, requires_grad=True) for p in P]
    tt = [torch.tensor(p) for p in Tn]

    def fwd(w, idx):
        h = torch.relu(w[0][idx] + w[1])
        h = torch.relu(h @ w[2].T + w[3])
        return h @ w[4].T + w[5]
    with torch.no_grad():
        fut = fwd(tt, torch.tensor(rows2)).max(dim=1).values * torch.tensor(~done)
        y = torch.where(torch.tensor(np.isfinite(G)), torch.tensor(np.nan_to_num(G) / scale),
                        torch.tensor(r) / scale + gamma * fut)
    q = fwd(tp, torch.tensor(rows))
    qa = q.gather(1, torch.tensor(a)[:, None]).squeeze(1)
    mask = torch.tensor(untried) & (torch.arange(na)[None, :] != torch.tensor(a)[:, None])
    loss = (torch.sum((qa - y) ** 2) + torch.sum(torch.where(mask, (q - q0s) ** 2, torch.zeros_like(q)))) / B
    loss.backward()
    # torch's optimisers take a sparse gradient for the table, as an embedding with sparse=True gives
    emb = torch.nn.Parameter(tp[0].detach().clone())
    emb.grad = tp[0].grad.to_sparse()
    dense = [torch.nn.Parameter(t.detach().clone()) for t in tp[1:]]
    for d, t in zip(dense, tp[1:]):
        d.grad = t.grad.clone()
    torch.optim.SparseAdam([emb], lr=lr).step()
    torch.optim.Adam(dense, lr=lr).step()
    mine = [p.copy() for p in P]
    M = [np.zeros_like(p) for p in P]
    V = [np.zeros_like(p) for p in P]
    got = train_kernel(tuple(mine), tuple(Tn), tuple(M), tuple(V), rows, a, r, rows2, done, G, untried, q0s, gamma,
                       scale, lr, 1)
    assert got == pytest.approx(float(loss.detach()), rel=1e-12)
    for m_, ref in zip(mine, [emb] + dense):
        assert np.allclose(m_, ref.detach().numpy(), rtol=1e-10, atol=1e-12)
    assert not np.allclose(mine[0], P[0])              # the step moved the table's batch rows ...
    untouched = np.setdiff1d(np.arange(nc), rows)
    assert np.array_equal(mine[0][untouched], P[0][untouched])   # ... and only those


def test_cell_network_target_copy_equals_the_main_network(tmp_path):
    """The target network is copied row-wise (only the table rows trained since the last copy);
    after every copy it equals the main network exactly, also after a warm start."""
    from planners._cell_dqn import CellDQN
    w = GridWorld(get_map("M14"), 0.15, 8, 1000.0, -200.0, -1000.0)
    rng = np.random.default_rng(3)

    def agent():
        return CellDQN(w, np.random.default_rng(0), 0.9, 500, 16, 5, 3e-3, (8, 8), 100.0, -10000.0, True)
    ag = agent()
    n = 400
    s = np.stack([rng.integers(0, w.nx, n), rng.integers(0, w.ny, n)], 1)
    ag.remember(s, rng.integers(0, 8, n), -rng.random(n), s[::-1], rng.random(n) < 0.1,
                returns=np.where(rng.random(n) < 0.5, -100 * rng.random(n), np.nan))
    for _ in range(7):                                     # n_freq = 5: a copy after steps 5, 10, ...
        ag.train(rng, 3)
        assert not np.array_equal(ag.T[0], ag.P[0])        # between copies the two differ
        ag.train(rng, 2)
        assert all(np.array_equal(t, p) for t, p in zip(ag.T, ag.P))
    ag.train(rng, 3)                                       # saved between two copies
    f = tmp_path / "net.npz"
    ag.save(str(f))
    warm = agent()
    warm.load(str(f))
    for x in (ag, warm):
        x.train(np.random.default_rng(9), 2)               # up to the next copy (step 40)
    assert all(np.array_equal(a_, b_) for a_, b_ in zip(ag.T, warm.T))
    assert all(np.array_equal(a_, b_) for a_, b_ in zip(ag.P, warm.P))
    assert all(np.array_equal(t, p) for t, p in zip(warm.T, warm.P))


@pytest.mark.parametrize("map_id", ["M14", "M30", "M45"])   # multiple obstacles, narrow passage, maze
def test_learning_dqsmode_rollout_reaches_the_goal(map_id):
    r = run("DQSMODE", map_id, 4, budget_scale=0.3)
    assert r.status == "ok", r.error
    i = r.info
    assert i["rl_feasible_iterations"] > 50
    assert i["rl_goal_share"] >= 0.8
    assert i["rl_paths"] >= i["rl_goal_iterations"] > 0
    assert i["rl_accepted"] > 0


def test_compiled_resampling_equals_numpy():
    from planners.gridworld import resample_cells
    m = get_map("M22")
    w = GridWorld(m, 0.15, 8, 1000.0, -200.0, -1000.0)
    rng = np.random.default_rng(1)
    for n in (0, 1, 2, 3, 17, 250, 1001):
        cells = rng.integers(0, 134, size=(max(n, 1), 2))
        for nd in (1, 2, 4, 14, 29, 33):
            got, _ = w.waypoints_of(cells, n, True, nd)
            ref = resample_cells(w.centers(cells[:n]), nd, m.straight_line(nd))
            assert np.array_equal(got, ref)


@pytest.mark.parametrize("map_id", ["M1", "M8", "M30", "M45"])
def test_collision_free_test_by_cost_equals_length(map_id):
    """ChainCache tells a collision-free path by cost == length: the chain's samples and length are the
    bits the evaluation used."""
    from planners._cell_chains import polyline_lengths
    m = get_map(map_id)
    cm = CostModel(m)
    rng = np.random.default_rng(3)
    X = rng.uniform(-10, 10, size=(300, m.nd * 2))
    X[0] = m.straight_line().reshape(-1)
    X[1:100] = X[0] + rng.normal(0, 0.05, size=(99, m.nd * 2))     # near the straight line: some free
    cost, length, viol = cm.evaluate(X)
    L = polyline_lengths(cm.samples(X))
    assert np.array_equal(L, length)
    assert np.array_equal(cost == L, viol == 0.0)
    assert (viol == 0.0).any() or map_id != "M1"


def _per_entry_step(P, T, M, V, rows, a, r, rows2, done, G, untried, q0s, gamma, scale, lr, step):
    """A plain-Python training step of the cell network, entry by entry: every sum in the order of
    a row-by-row forward pass and a per-entry backward pass (zero terms skipped), then Adam and
    SparseAdam as torch writes them. Python floats are IEEE doubles, so this fixes the bits."""
    import math
    E, b1, W2, b2, W3, b3 = P
    B, H1, H2, A = len(rows), len(b1), len(b2), len(b3)

    def dense(W, b, x):
        out = [float(v) for v in b]
        for i, xi in enumerate(x):
            if xi != 0.0:
                for j in range(len(out)):
                    out[j] += xi * W[j][i]
        return out

    def relu(v):
        return [x if x > 0.0 else 0.0 for x in v]

    def forward(net, row):
        h1 = relu([net[0][row][j] + net[1][j] for j in range(H1)])
        h2 = relu(dense(net[2], net[3], h1))
        return h1, h2, dense(net[4], net[5], h2)
    acts = [forward(P, int(rows[i])) for i in range(B)]
    loss, dq = 0.0, [[0.0] * A for _ in range(B)]
    for i in range(B):
        if G[i] == G[i]:
            y = G[i] / scale
        else:
            y = r[i] / scale + gamma * (0.0 if done[i] else max(forward(T, int(rows2[i]))[2]))
        e = acts[i][2][a[i]] - y
        loss += e * e
        dq[i][a[i]] = 2.0 * e / B
        for k in range(A):
            if untried[i, k] and k != a[i]:
                e2 = acts[i][2][k] - q0s
                loss += e2 * e2
                dq[i][k] = 2.0 * e2 / B
    loss /= B
    gW3, gb3 = [[0.0] * H2 for _ in range(A)], [0.0] * A
    gW2, gb2 = [[0.0] * H1 for _ in range(H2)], [0.0] * H2
    gb1, gE = [0.0] * H1, {}

    def back(d, x, W, gW, gb):
        dx = [0.0] * len(x)
        for k, g in enumerate(d):
            gb[k] += g
            if g != 0.0:
                for j in range(len(x)):
                    gW[k][j] += g * x[j]
                for j in range(len(x)):
                    dx[j] += W[k][j] * g
        return dx
    for i in range(B):
        h1, h2, _ = acts[i]
        dh2 = [v if h2[j] > 0.0 else 0.0 for j, v in enumerate(back(dq[i], h2, W3, gW3, gb3))]
        dh1 = [v if h1[j] > 0.0 else 0.0 for j, v in enumerate(back(dh2, h1, W2, gW2, gb2))]
        ge = gE.setdefault(int(rows[i]), [0.0] * H1)
        for j in range(H1):
            gb1[j] += dh1[j]
            ge[j] += dh1[j]
    bc1, bc2 = 1.0 - 0.9 ** step, 1.0 - 0.999 ** step
    out = [p.copy() for p in P]
    for n, grad in ((1, gb1), (2, gW2), (3, gb2), (4, gW3), (5, gb3)):
        p, m, v, g = out[n].reshape(-1), M[n].copy().reshape(-1), V[n].copy().reshape(-1), np.ravel(grad)
        for t in range(p.size):
            m[t] = 0.9 * m[t] + (1.0 - 0.9) * g[t]
            v[t] = 0.999 * v[t] + (1.0 - 0.999) * g[t] * g[t]
            p[t] -= (lr / bc1) * m[t] / (math.sqrt(v[t]) / math.sqrt(bc2) + 1e-8)
    step_size = lr * math.sqrt(bc2) / bc1
    for row, g in gE.items():
        p, m, v = out[0][row], M[0][row].copy(), V[0][row].copy()
        for j in range(H1):
            m[j] = m[j] + (g[j] - m[j]) * (1.0 - 0.9)
            v[j] = v[j] + (g[j] * g[j] - v[j]) * (1.0 - 0.999)
            p[j] -= step_size * m[j] / (math.sqrt(v[j]) + 1e-8)
    return loss, out


def test_cell_network_training_step_is_the_per_entry_pass_bit_for_bit():
    """The compiled step (distinct rows forwarded once, batch-major loops) gives exactly the bits of
    the plain per-entry pass: repeated cells, inactive ReLU units, zero gradients, known and
    unknown returns, warm Adam moments."""
    from planners._cell_dqn import train_kernel
    rng = np.random.default_rng(11)
    nc, h1, h2, na, B = 40, 7, 6, 8, 24
    P = [rng.standard_normal((nc, h1)), rng.standard_normal(h1) * 0.3, rng.standard_normal((h2, h1)) * 0.5,
         rng.standard_normal(h2) * 0.3, rng.standard_normal((na, h2)) * 0.5, rng.standard_normal(na) * 0.1]
    Tn = [p + 0.01 * rng.standard_normal(p.shape) for p in P]
    M = [0.01 * rng.standard_normal(p.shape) for p in P]
    V = [0.001 * rng.random(p.shape) for p in P]
    rows, a, r, rows2, done, G, untried = _random_batch(rng, 9, nc, na, B)   # few cells: many repeats
    args = (rows, a, r, rows2, done, G, untried, -1.0, 0.9, 10.0, 0.01, 7)
    want_loss, want = _per_entry_step(P, Tn, M, V, *args)
    mine = [p.copy() for p in P]
    got = train_kernel(tuple(mine), tuple(Tn), tuple(m.copy() for m in M), tuple(v.copy() for v in V), *args)
    assert got == want_loss
    for m_, w_ in zip(mine, want):
        assert np.array_equal(m_, w_)
    assert (P[0][rows] + P[1] <= 0.0).any()            # the batch has inactive first-layer units


@pytest.mark.parametrize("map_id", [f"M{i}" for i in range(1, 51)])
def test_compiled_pair_rewards_equal_the_numpy_queries(map_id):
    """RewardTable._values' compiled form (pair_rewards) gives the NumPy form's rewards bit for bit
    and counts the same reward queries, on every (cell, action) pair of a sample of each map's
    cells, the cells next to the goal (moves into it: no query) and the map's corners included."""
    m = get_map(map_id)
    p = Problem.for_map(m, budget_scale=0.01)
    w = GridWorld(m, 0.15, 8, 1000.0, -200.0, -1000.0)
    w.bind(p)
    rng = np.random.default_rng(int(map_id[1:]))
    cells = rng.integers(0, [w.nx, w.ny], size=(60, 2))
    near_goal = w.goal + np.array([[dx, dy] for dx in (-1, 0, 1) for dy in (-1, 0, 1)])
    corners = np.array([[0, 0], [w.nx - 1, 0], [0, w.ny - 1], [w.nx - 1, w.ny - 1]])
    cells = np.concatenate([cells, near_goal, corners])
    miss = np.array([(cx, cy, a) for cx, cy in cells for a in range(w.n_actions)], np.int64)
    a, b = RewardTable(w, p), RewardTable(w, p)
    q0 = p.reward_queries
    fast = a._values(miss)
    q1 = p.reward_queries
    slow = b._values_numpy(miss)
    q2 = p.reward_queries
    assert np.array_equal(fast, slow) and fast.dtype == slow.dtype
    assert q1 - q0 == q2 - q1 == a.queried == b.queried
    into_goal = np.all(miss[:, :2] + w.steps[miss[:, 2]] == w.goal, axis=1)
    assert into_goal.any() and np.all(fast[into_goal] == w.goal_reward)
    assert a.queried == int((~into_goal).sum())
    assert a._values(miss[:0]).shape == (0,)


def test_adam_updates_equal_their_elementwise_formulas_bit_for_bit():
    """The compiled Adam and SparseAdam updates (vector instructions, NumPy's error model) give the
    bits of the same formulas in NumPy's elementwise arithmetic, over several steps, with zero
    gradients (zero second moments: the divisor is EPS alone) among them."""
    from planners._cell_dqn import BETA1, BETA2, EPS, _adam, _sparse_adam
    rng = np.random.default_rng(7)
    n = 1037                                  # not a multiple of the vector width
    p, m, v = rng.standard_normal(n), np.zeros(n), np.zeros(n)
    ps, ms, vs = p.copy(), m.copy(), v.copy()
    q, mq, vq = p.copy(), m.copy(), v.copy()
    qs, mqs, vqs = p.copy(), m.copy(), v.copy()
    lr = 3e-3
    for step in range(1, 6):
        g = rng.standard_normal(n) * 10.0 ** rng.integers(-6, 3, n)
        g[rng.random(n) < 0.2] = 0.0
        if step == 1:
            g[:50] = 0.0
        bc1, bc2 = 1.0 - BETA1 ** step, 1.0 - BETA2 ** step
        _adam(p, g, m, v, lr, bc1, bc2)
        mq[:] = BETA1 * mq + (1.0 - BETA1) * g
        vq[:] = BETA2 * vq + (1.0 - BETA2) * g * g
        q -= (lr / bc1) * mq / (np.sqrt(vq) / np.sqrt(bc2) + EPS)
        _sparse_adam(ps, g, ms, vs, lr, bc1, bc2)
        mqs[:] = mqs + (g - mqs) * (1.0 - BETA1)
        vqs[:] = vqs + (g * g - vqs) * (1.0 - BETA2)
        qs -= (lr * np.sqrt(bc2) / bc1) * mqs / (np.sqrt(vqs) + EPS)
        assert np.array_equal(p, q) and np.array_equal(m, mq) and np.array_equal(v, vq)
        assert np.array_equal(ps, qs) and np.array_equal(ms, mqs) and np.array_equal(vs, vqs)
