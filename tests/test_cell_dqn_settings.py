"""DQSMODE's cell-network settings beyond the first learning configuration: which actions count as
tried (ever taken, or held by the replay memory), the untried-action targets and the training step.
(The distinct-pair memory, the masked untried actions, the distance baseline and the scale of the
table's start were measured and rejected, studies/study_rl.md, and have left the planner.)"""
import numpy as np
import pytest

from rp2b.maps import get_map
from rp2b.runner import run

from planners._cell_dqn import CellDQN, forward_cells, train_kernel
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


def _loss_reference(P, T, rows, a, r, rows2, done, G, untried, q0s, gamma, scale):
    """The loss of one step written out with numpy (Eqs. 20-21 with the untried-action targets)."""
    q = forward_cells(*P, rows)
    fut = forward_cells(*T, rows2).max(1)
    y = np.where(np.isnan(G), r / scale + gamma * np.where(done, 0.0, fut), G / scale)
    B = rows.size
    e = q[np.arange(B), a] - y
    other = untried & (np.arange(q.shape[1])[None, :] != a[:, None])
    return (np.sum(e ** 2) + np.sum(np.where(other, q - q0s, 0.0) ** 2)) / B


@pytest.mark.parametrize("with_untried", [False, True])
def test_training_loss_equals_its_numpy_form(with_untried):
    rng = np.random.default_rng(5)
    nc, h1, h2, B = 30, 6, 5, 20
    P = [rng.standard_normal((nc, h1)), rng.standard_normal(h1) * 0.1, rng.standard_normal((h2, h1)) * 0.4,
         rng.standard_normal(h2) * 0.1, rng.standard_normal((NA, h2)) * 0.4, rng.standard_normal(NA) * 0.1]
    T = [p + 0.05 * rng.standard_normal(p.shape) for p in P]
    rows, rows2 = rng.integers(0, nc, B), rng.integers(0, nc, B)
    a, r, done = rng.integers(0, NA, B), rng.standard_normal(B), rng.random(B) < 0.2
    G = np.where(rng.random(B) < 0.5, rng.standard_normal(B) * 5, np.nan)
    untried = rng.random((B, NA)) < 0.4 if with_untried else np.zeros((B, NA), bool)
    args = (rows, a, r, rows2, done, G, untried, -1.5, 0.9, 10.0)
    want = _loss_reference(P, T, *args)
    got = train_kernel(tuple(p.copy() for p in P), tuple(T), tuple(np.zeros_like(p) for p in P),
                       tuple(np.zeros_like(p) for p in P), *args, 0.01, 1)
    assert got == pytest.approx(want, rel=1e-12)


def test_bad_settings_are_refused():
    """The allowed values have one source, DQSMODE's choices and check(): refused when it is built."""
    from rp2b.planner import SettingsError
    for kw, name in (({"dqn_known": "all"}, "dqn_known"), ({"dqn_chain_store": "twice"}, "dqn_chain_store"),
                     ({"dqn_input": "fourier"}, "dqn_input"), ({"dqn_target": "mc"}, "dqn_target")):
        with pytest.raises(SettingsError, match=name):
            run("DQSMODE", "M1", 1, budget_scale=0.01, settings=kw)
    with pytest.raises(SettingsError, match=r"'dqn_chain_store' = 'held' applies to the cell network only"):
        run("DQSMODE", "M1", 1, budget_scale=0.01, settings={"dqn_input": "xy", "dqn_known": "experienced"})
    # the settings measured, rejected and used by no named configuration are gone (studies/study_rl.md)
    for gone in ("dqn_baseline", "dqn_embed_std", "dqn_untried", "dqn_memory", "dqn_fourier"):
        with pytest.raises(SettingsError, match="unknown setting"):
            run("DQSMODE", "M1", 1, budget_scale=0.01, settings={gone: None})


def test_warm_start_rebuilds_the_held_counts_and_refuses_a_removed_baseline(tmp_path):
    w = _world("M3")
    ag = _agent(w, memory=40, known="replay")
    rng = np.random.default_rng(7)
    ag.remember(*_moves(w, rng, 90, n_cells=30)[:5], returns=_moves(w, rng, 90, n_cells=30)[5])
    f = tmp_path / "net.npz"
    ag.save(str(f))
    warm = _agent(w, memory=40, known="replay")
    warm.load(str(f))
    assert np.array_equal(warm.held, ag.held)
    # a file an earlier version wrote with the distance baseline (a setting since removed)
    d = dict(np.load(f))
    d["baseline"] = np.array("distance")
    old = tmp_path / "old.npz"
    with open(old, "wb") as fh:
        np.savez_compressed(fh, **d)
    with pytest.raises(ValueError, match="dqn_baseline"):
        _agent(w, memory=40, known="replay").load(str(old))


SETTINGS = [{"dqn_known": "replay"}, {"dqn_known": "replay", "dqn_chain_store": "held"},
            {"dqn_known": "experienced", "dqn_chain_store": "once"}, {"dqn_untried_target": False}]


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


def test_replay_memory_writes_are_the_same_without_tracking_the_experienced_pairs():
    """With ``track_experienced`` off (known = "replay" and no saved model) storing chains visits
    only the moves the memory takes: the memory, its write position and its held counts are those
    of the tracking agent after every call (calls shorter and longer than the memory, one chain
    wholly before the written tail among them), and the experienced pairs stay unmarked."""
    w = _world()
    a = _agent(w, memory=60, known="replay")
    b = _agent(w, memory=60, known="replay", track_experienced=False)
    assert a.track_experienced and not b.track_experienced
    assert _agent(w, known="experienced", track_experienced=False).track_experienced   # needed there
    rng = np.random.default_rng(5)
    for n_chains in (1, 3, 9, 2, 14, 5):
        counts = rng.integers(1, 40, n_chains)
        pool = np.empty((int(counts.sum()) + 7, 8))
        s, act, r, s2, done, G = _moves(w, rng, len(pool), n_cells=200)
        pool[:, 0:2], pool[:, 2], pool[:, 3:5], pool[:, 5], pool[:, 6], pool[:, 7] = s, act, s2, done, r, G
        start = np.concatenate([[3], 3 + np.cumsum(counts)[:-1]]).astype(np.int64)
        order = rng.permutation(n_chains)                    # chains stored out of pool order
        for ag in (a, b):
            assert ag.remember_chains(pool, start[order], counts[order].astype(np.int64), True) == counts.sum()
        for k in ("S", "A", "R", "S2", "D", "G", "held"):
            assert np.array_equal(getattr(a, k), getattr(b, k), equal_nan=k in ("R", "G")), k
        assert (a.pos, a.size, a.written) == (b.pos, b.size, b.written)
    assert a.experienced.any() and not b.experienced.any()
    assert np.array_equal(a.held, _held_by_memory(a))
