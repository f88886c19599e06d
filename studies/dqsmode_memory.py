"""What the learning DQSMODE's network knows at the end of a run, against its replay memory.

For each map: one DQSMODE run (``--budget-scale``, ``--seed``, settings as
key=value), then from its final state
- the rollout-success share of the run (``rl_goal_share``);
- the (cell, action) pairs ever taken and those the replay memory holds
  (with a known return);
- whether a greedy no-revisit rollout reaches the goal on the network's
  values with either set of pairs as the tried ones, and on the table of the
  memory's mean returns (the same memory, no network);
- at the cells where the memory holds two or more actions, how often the
  network's best action is the memory's best (mean return), and the median
  gap between the memory's best and second-best returns.

    OMP_NUM_THREADS=1 python studies/dqsmode_memory.py --maps M3 M8 M11 M12 M14 M30 M45 \\
        --budget-scale 0.3 dqn_known=experienced replay_memory=20000 batch_size=128 dqn_chain_store=once
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import planners.qsmode as qs  # noqa: E402
from planners.rollout import greedy_rollout_fresh  # noqa: E402
from rp2b.planner import parse_setting  # noqa: E402
from rp2b.runner import run  # noqa: E402


def inspect(map_id: str, seed: int, budget_scale: float, settings: dict) -> dict:
    holder = {}
    orig = qs.DQSMODE._finish

    def keep(self):
        holder["p"] = self
        orig(self)
    qs.DQSMODE._finish = keep
    try:
        r = run("DQSMODE", map_id, seed, budget_scale=budget_scale, settings=settings)
    finally:
        qs.DQSMODE._finish = orig
    if r.status != "ok":
        raise SystemExit(f"{map_id}: run failed: {r.error}")
    p = holder["p"]
    ag, w = p.agent, p.world
    na, nc = w.n_actions, w.ny * w.nx
    n = ag.size
    S, A, G = ag.S[:n], ag.A[:n], ag.G[:n]
    ok = ~np.isnan(G)
    key = S[ok] * na + A[ok]
    cnt = np.bincount(key, None, nc * na).reshape(nc, na)
    sums = np.bincount(key, G[ok], nc * na).reshape(nc, na)
    q0 = ag.q0s * ag.value_scale
    mean = np.where(cnt > 0, sums / np.maximum(cnt, 1), q0)
    net = ag.table().reshape(nc, na)

    def reaches(Q):
        seen, stamp = w.fresh_stamp()
        _, _, good = greedy_rollout_fresh(Q.reshape(w.ny, w.nx, na), p.blocked, w.start, w.goal, w.steps,
                                          int(p.settings["c2_max"]), seen, stamp)
        return bool(good)
    held = cnt > 0
    multi = held.sum(1) >= 2
    best_net = np.where(held, net, -np.inf)[multi].argmax(1)
    best_mem = np.where(held, mean, -np.inf)[multi]
    srt = np.sort(best_mem, 1)
    return {
        "map": map_id, "goal_share": r.info["rl_goal_share"],
        "pairs_taken": int(ag.experienced.sum()), "pairs_held": int(held.sum()),
        "net_rollout_tried_taken": reaches(np.where(ag.experienced, net, q0)),
        "net_rollout_tried_held": reaches(np.where(held, net, q0)),
        "memory_mean_rollout": reaches(mean),
        "cells_with_2_held": int(multi.sum()),
        "best_action_agreement": float((best_net == best_mem.argmax(1)).mean()) if multi.any() else None,
        "median_gap": float(np.median(srt[:, -1] - srt[:, -2])) if multi.any() else None,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("settings", nargs="*", help="DQSMODE settings, key=value")
    ap.add_argument("--maps", nargs="+", default=["M3", "M8", "M11", "M12", "M14", "M30", "M45"])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--budget-scale", type=float, default=0.3)
    a = ap.parse_args(argv)
    settings = {}
    for item in a.settings:
        if "=" not in item:
            raise SystemExit(f"error: setting {item!r}: expected key=value")
        k, v = item.split("=", 1)
        settings[k] = parse_setting(v)
    for m in a.maps:
        print(json.dumps(inspect(m, a.seed, a.budget_scale, settings)), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
