"""DQSMODE's cell-network settings beyond the first learning configuration: which actions count as
tried (ever taken, or held by the replay memory), a memory of distinct pairs, the untried-action
treatment, the distance baseline and the scale of the table's start."""
import numpy as np
import pytest

from rp2b.maps import get_map
from rp2b.runner import run

from planners._cell_dqn import CellDQN, distance_baseline, forward_cells, train_kernel
from planners.gridworld import GridWorld
from planners.rollout import greedy_rollout_fresh

NA = 8


def _world(map_id="M14"):
    return GridWorld(get_map(map_id), 0.15, NA, 1000.0, -200.0, -1000.0)


def _agent(w, **kw):
    return CellDQN(w, np.random.default_rng(0), 0.9, kw.pop("memory", 50), 16, 5, 3e-3, (8, 8), 100.0, -10000.0,
                   True, **kw)


def _moves(w, rng, n, n_cells=None):
    """n random moves (cells s, actions, rewards, s', done, returns) over the first n_cells cells."""
    k = n_cells or w.nx * w.ny
    flat = rng.integers(0, k, n)
    s = np.stack([flat % w.nx, flat // w.nx], 1)
    return s, rng.integers(0, NA, n), -rng.random(n), s[::-1].copy(), rng.random(n) < 0.1, -100 * rng.random(n)


def _held_by_memory(ag):
    want = np.zeros_like(ag.held)
    np.add.at(want, (ag.S[:ag.size], ag.A[:ag.size]), 1)
    return want


def test_held_counts_follow_the_ring_memory_through_evictions():
    w = _world()
    ag = _agent(w, memory=50, known="replay")
    rng = np.random.default_rng(1)
    for n in (10, 30, 25, 120, 7):                 # fills, wraps, and one call longer than the memory
        ag.remember(*_moves(w, rng, n, n_cells=40)[:5], returns=_moves(w, rng, n, n_cells=40)[5])
        assert np.array_equal(ag.held, _held_by_memory(ag))
        assert ag.held.sum() == ag.size
    assert ag.size == 50
    # evicted pairs stay experienced but are no longer held, and only held ones count as tried
    assert (ag.experienced & (ag.held == 0)).any()
    assert ag._known is ag.held
    default = _agent(w)
    assert default._known is default.experienced


def test_distinct_memory_holds_each_pair_once_with_its_latest_move():
    w = _world()
    ag = _agent(w, memory=30, known="replay", memory_kind="distinct")
    rng = np.random.default_rng(2)
    latest = {}
    for n in (20, 40, 15):
        s, a, r, s2, d, g = _moves(w, rng, n, n_cells=12)
        ag.remember(s, a, r, s2, d, returns=g)
        for i in range(n):
            latest[(int(s[i, 1] * w.nx + s[i, 0]), int(a[i]))] = g[i]
        pairs = list(zip(ag.S[:ag.size].tolist(), ag.A[:ag.size].tolist()))
        assert len(set(pairs)) == len(pairs)                      # no pair twice
        assert np.array_equal(ag.held, _held_by_memory(ag)) and ag.held.max() <= 1
        for k, (row, act) in enumerate(pairs):
            assert ag.G[k] == latest[(row, act)]                  # the latest return of the pair
    assert ag.size == 30


@pytest.mark.slow
def test_rollout_with_replay_known_equals_the_masked_table_rollout():
    w = _world("M3")
    ag = _agent(w, memory=300, known="replay")
    rng = np.random.default_rng(3)
    for _ in range(4):
        ag.remember(*_moves(w, rng, 200)[:5], returns=_moves(w, rng, 200)[5])
        ag.train(rng, 3)
    assert (ag.experienced & (ag.held == 0)).any()
    Q = ag.table().reshape(-1, NA)
    Q[ag.held.reshape(-1, NA) == 0] = ag.q0s * ag.value_scale
    seen, stamp = w.fresh_stamp()
    out, n, ok = greedy_rollout_fresh(Q.reshape(w.ny, w.nx, NA), w.occ, w.start, w.goal, w.steps, 500, seen, stamp)
    got = ag.rollout_waypoints(12, 500, fresh=True)
    want = w.waypoints_of(out, n, ok, 12)
    assert got[1] == want[1]
    assert (got[0] is None) == (want[0] is None)
    if got[0] is not None:
        assert np.array_equal(got[0], want[0])


def _loss_reference(P, T, rows, a, r, rows2, done, G, untried, q0s, gamma, scale, base, known2):
    """The loss of one step written out with numpy (Eqs. 20-21 with the baseline and the mask)."""
    q = forward_cells(*P, rows) + (base[rows] if base.shape[0] else 0.0)
    tq = forward_cells(*T, rows2) + (base[rows2] if base.shape[0] else 0.0)
    if known2.shape[0]:
        fut = np.where(known2, tq, -np.inf).max(1)
        fut = np.maximum(fut, q0s)
    else:
        fut = tq.max(1)
    y = np.where(np.isnan(G), r / scale + gamma * np.where(done, 0.0, fut), G / scale)
    B = rows.size
    e = q[np.arange(B), a] - y
    other = untried & (np.arange(q.shape[1])[None, :] != a[:, None])
    return (np.sum(e ** 2) + np.sum(np.where(other, q - q0s, 0.0) ** 2)) / B


@pytest.mark.parametrize("with_base", [False, True])
@pytest.mark.parametrize("with_known", [False, True])
def test_training_loss_with_baseline_and_bootstrap_mask(with_base, with_known):
    rng = np.random.default_rng(5)
    nc, h1, h2, B = 30, 6, 5, 20
    P = [rng.standard_normal((nc, h1)), rng.standard_normal(h1) * 0.1, rng.standard_normal((h2, h1)) * 0.4,
         rng.standard_normal(h2) * 0.1, rng.standard_normal((NA, h2)) * 0.4, rng.standard_normal(NA) * 0.1]
    T = [p + 0.05 * rng.standard_normal(p.shape) for p in P]
    rows, rows2 = rng.integers(0, nc, B), rng.integers(0, nc, B)
    a, r, done = rng.integers(0, NA, B), rng.standard_normal(B), rng.random(B) < 0.2
    G = np.where(rng.random(B) < 0.5, rng.standard_normal(B) * 5, np.nan)
    untried = rng.random((B, NA)) < 0.4
    base = rng.standard_normal((nc, NA)) if with_base else np.zeros((0, NA))
    known2 = rng.random((B, NA)) < 0.3 if with_known else np.zeros((0, NA), bool)
    args = (rows, a, r, rows2, done, G, untried, -1.5, 0.9, 10.0)
    want = _loss_reference(P, T, *args, base, known2)
    got = train_kernel(tuple(p.copy() for p in P), tuple(T), tuple(np.zeros_like(p) for p in P),
                       tuple(np.zeros_like(p) for p in P), *args, 0.01, 1, base, known2)
    assert got == pytest.approx(want, rel=1e-12)


def test_baseline_is_training_on_the_residual():
    """With known returns and no untried targets, a step with the baseline b is the step without it
    on the targets G - b * scale: the network learns what the baseline leaves over."""
    rng = np.random.default_rng(6)
    nc, h1, h2, B, scale = 25, 6, 5, 16, 10.0
    P = [rng.standard_normal((nc, h1)), rng.standard_normal(h1) * 0.1, rng.standard_normal((h2, h1)) * 0.4,
         rng.standard_normal(h2) * 0.1, rng.standard_normal((NA, h2)) * 0.4, rng.standard_normal(NA) * 0.1]
    rows, a, rows2 = rng.integers(0, nc, B), rng.integers(0, NA, B), rng.integers(0, nc, B)
    r, done, G = rng.standard_normal(B), np.zeros(B, bool), rng.standard_normal(B) * 5
    none = np.zeros((B, NA), bool)
    base = rng.standard_normal((nc, NA))
    out = []
    for b, g in ((base, G), (np.zeros((0, NA)), G - base[rows, a] * scale)):
        mine = [p.copy() for p in P]
        loss = train_kernel(tuple(mine), tuple(P), tuple(np.zeros_like(p) for p in P),
                            tuple(np.zeros_like(p) for p in P), rows, a, r, rows2, done, g, none, -1.0, 0.9, scale,
                            0.01, 1, b, np.zeros((0, NA), bool))
        out.append((loss, mine))
    assert out[0][0] == pytest.approx(out[1][0], rel=1e-12)
    for x, y in zip(out[0][1], out[1][1]):
        assert np.allclose(x, y, rtol=1e-9, atol=1e-12)


def test_distance_baseline_values():
    w = _world("M3")
    b = distance_baseline(w, 0.9)
    assert b.shape == (w.ny * w.nx, NA)
    iy, ix = 20, 30
    row = iy * w.nx + ix
    for k in range(NA):
        c = w.origin + (np.array([ix, iy]) + w.steps[k]) * w.res
        assert b[row, k] == pytest.approx(-np.hypot(*(c - w.goal_xy)) / 0.1)
    # an action off the grid is valued at the cell itself
    off = [k for k in range(NA) if w.steps[k, 0] < 0]
    assert np.all(b[0 * w.nx + 0, off] == pytest.approx(-np.hypot(*(w.origin - w.goal_xy)) / 0.1))


def test_embedding_start_is_scaled_from_the_same_draws():
    w = _world("M3")
    a, b = _agent(w), _agent(w, embed_std=0.01)
    assert np.array_equal(b.P[0], a.P[0] * 0.01)
    assert all(np.array_equal(x, y) for x, y in zip(a.P[1:], b.P[1:]))


def test_bad_settings_are_refused():
    """The allowed values have one source, DQSMODE's choices and check(): refused when it is built."""
    from rp2b.planner import SettingsError
    for kw, name in (({"dqn_baseline": "potential"}, "dqn_baseline"), ({"dqn_untried": "zero"}, "dqn_untried"),
                     ({"dqn_known": "all"}, "dqn_known"), ({"dqn_memory": "heap"}, "dqn_memory"),
                     ({"dqn_embed_std": 0.0}, "dqn_embed_std"), ({"dqn_input": "pixels"}, "dqn_input")):
        with pytest.raises(SettingsError, match=name):
            run("DQSMODE", "M1", 1, budget_scale=0.01, settings=kw)
    with pytest.raises(SettingsError, match=r"'dqn_baseline' = 'distance' applies to the cell network only"):
        run("DQSMODE", "M1", 1, budget_scale=0.01,
            settings={"dqn_input": "xy", "dqn_known": "experienced", "dqn_chain_store": "once",
                      "dqn_baseline": "distance"})


def test_warm_start_checks_the_baseline_and_rebuilds_the_held_counts(tmp_path):
    w = _world("M3")
    ag = _agent(w, memory=40, known="replay", baseline="distance")
    rng = np.random.default_rng(7)
    ag.remember(*_moves(w, rng, 90, n_cells=30)[:5], returns=_moves(w, rng, 90, n_cells=30)[5])
    f = tmp_path / "net.npz"
    ag.save(str(f))
    warm = _agent(w, memory=40, known="replay", baseline="distance")
    warm.load(str(f))
    assert np.array_equal(warm.held, ag.held)
    with pytest.raises(ValueError, match="dqn_baseline"):
        _agent(w, memory=40, known="replay").load(str(f))


SETTINGS = [{"dqn_known": "replay"}, {"dqn_known": "replay", "dqn_chain_store": "held"}, {"dqn_memory": "distinct", "dqn_known": "replay"},
            {"dqn_untried": "mask"}, {"dqn_baseline": "distance"}, {"dqn_embed_std": 0.01}]


@pytest.mark.slow
@pytest.mark.parametrize("settings", SETTINGS, ids=lambda s: ",".join(f"{k}={v}" for k, v in s.items()))
def test_each_setting_runs_within_the_exact_budget_and_repeats(settings):
    a = run("DQSMODE", "M8", 3, budget_scale=0.02, settings=settings)
    b = run("DQSMODE", "M8", 3, budget_scale=0.02, settings=settings)
    assert a.status == "ok", a.error
    assert a.fes_used == a.budget
    assert a.cost == b.cost and a.info["rl_goal_iterations"] == b.info["rl_goal_iterations"]
    assert a.info["gradient_steps"] > 0


@pytest.mark.parametrize("store", ["once", "held"])
def test_held_chain_store_keeps_the_population_chains_in_memory(store, monkeypatch):
    """With ``dqn_chain_store = held`` a chain stored more than `capacity` writes ago is stored
    again, so once the population has settled its chains stay in the replay memory; with ``once``
    the random walks of Mode 1 push them out (M3: the population settles within the budget)."""
    import planners.qsmode as qs
    stale = []
    orig = qs.DQSMODE._learn_chains

    def spy(self, ids):
        n = orig(self, ids)
        stale.append(int(np.sum(self.agent.written - self._stored_at[ids] > self.agent.capacity)))
        return n
    monkeypatch.setattr(qs.DQSMODE, "_learn_chains", spy)
    r = run("DQSMODE", "M3", 1, budget_scale=1.0,
            settings={"dqn_known": "replay", "replay_memory": 1000, "batch_size": 32, "dqn_chain_store": store})
    assert r.status == "ok", r.error
    assert len(stale) > 100
    last = stale[-50:]
    if store == "held":
        assert max(last) == 0
    else:
        assert min(last) > 0


def test_first_learning_configuration_is_the_earlier_default_bit_for_bit():
    """DQSMODE-first-learning (every action ever taken counted as tried, chains stored once, a
    memory of 20 000 and batches of 128) reproduces the records the learning DQSMODE wrote before
    its default changed (tests/data/dqsmode_first_learning_records.json), every field but timing."""
    import json
    from pathlib import Path
    from conftest import records_file
    cases = json.loads(records_file("dqsmode_first_learning_records").read_text())
    assert len(cases) == 3
    for case in cases:
        r = run("DQSMODE-first-learning", case["map"], case["seed"], budget_scale=case["budget_scale"])
        d = r.comparable()
        for k in ("settings", "settings_digest", "versions", "planner"):
            d.pop(k, None)
        assert d == case["record"], case["map"]


def test_a_bad_combination_fails_when_the_planner_is_built_and_before_any_job():
    """DQSMODE checks its settings together when it is built (Planner.check): a setting of the cell
    network with the xy network, or a bad hidden-layer list, is refused naming the setting, so an
    experiment that configures one stops before any job starts."""
    import yaml
    from pathlib import Path

    from rp2b.pipeline import ConfigError, resolve
    from rp2b.planner import SettingsError
    from rp2b.registry import get_planner
    dq = get_planner("DQSMODE")
    with pytest.raises(SettingsError, match=r"'dqn_known' = 'replay' applies to the cell network only"):
        dq(dqn_input="xy")
    with pytest.raises(SettingsError, match="dqn_hidden"):
        dq(dqn_hidden=[16])
    dq(dqn_input="xy", **dq.CELL_ONLY)                      # the xy network with the neutral values: fine
    get_planner("DQSMODE-literal")()                          # and the literal reading is one such
    cfg = yaml.safe_load((Path(__file__).resolve().parents[1] / "config" / "smoke.yaml").read_text())
    cfg["planner_settings"] = {"DQSMODE": {"dqn_input": "xy"}}
    with pytest.raises(ConfigError, match=r"planner_settings\.DQSMODE.*dqn_known"):
        resolve(cfg)
