"""The worked example of docs/adding_a_baseline.md, used as a plugin.

The guide's code block is saved as a module in a temporary directory (under
a name of its own so it cannot clash with a real planner), loaded through
``rp2b.registry.load_all(extra=...)`` and through ``RP2B_PLUGINS``, and
must then be listed and run through the same runner and command line as
every other planner, with the exact budget.
"""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rp2b import registry
from rp2b.planner import SettingsError
from rp2b.problem import BudgetExhausted, Problem
from rp2b.runner import run

ROOT = Path(__file__).resolve().parents[1]
GUIDE = ROOT / "docs" / "adding_a_baseline.md"
NAME = "ES1L_TST"
MODULE = "rp2b_test_es1l_plugin"


def example_source() -> str:
    text = GUIDE.read_text()
    m = re.search(r"<!-- example-module[^>]*-->\s*```python\n(.*?)```", text, re.S)
    assert m, "docs/adding_a_baseline.md lost its example-module code block"
    src = m.group(1)
    assert 'name = "ES1L"' in src
    return src.replace('name = "ES1L"', f'name = "{NAME}"')


@pytest.fixture()
def plugin_dir(tmp_path, monkeypatch):
    (tmp_path / f"{MODULE}.py").write_text(example_source())
    monkeypatch.syspath_prepend(str(tmp_path))
    yield tmp_path
    registry.REGISTRY.pop(NAME, None)
    sys.modules.pop(MODULE, None)


@pytest.mark.slow
def test_plugin_registers_and_runs_through_the_runner(plugin_dir):
    assert NAME not in registry.planner_names()
    registry.load_all(extra=[MODULE])
    assert NAME in registry.planner_names()
    assert NAME in registry.planner_names(family="metaheuristic")
    cls = registry.get_planner(NAME)
    assert cls.describe()["kind"] == "waypoint"

    r = run(NAME, "M4", seed=3, budget_scale=0.0311)          # 622 evaluations, 30 per batch
    assert r.status == "ok", r.error
    assert r.planner == NAME and r.family == "metaheuristic"
    assert r.fes_used == r.budget == 622
    assert r.settings == cls.defaults
    assert r.cost is not None and np.isfinite(r.cost)
    # the first trace point is the first evaluation; the search must improve on it
    assert r.trace_best[-1] < r.trace_best[0]

    r2 = run(NAME, "M4", seed=3, budget_scale=0.0311, settings={"lam": "12"})
    assert r2.settings["lam"] == 12 and r2.fes_used == 622
    with pytest.raises(SettingsError):
        run(NAME, "M4", seed=3, budget_scale=0.01, settings={"no_such_setting": 1})


def test_plugin_optimizes(plugin_dir):
    registry.load_all(extra=[MODULE])
    p = Problem.from_function(lambda X: (X ** 2).sum(1), -10 * np.ones(10), 10 * np.ones(10), 5000)
    algo = registry.get_planner(NAME)()
    try:
        algo.solve(p, np.random.default_rng(0))
    except BudgetExhausted:
        pass
    assert p.fes == 5000
    assert p.best_cost < 1e-2 * p.best_so_far()[29]      # two orders of magnitude below the first batch


def _cli(commands, plugin_dir):
    """Run ``python -m rp2b`` commands (through its ``main``, in one fresh interpreter
    to pay the start-up once) with the plugin named only in RP2B_PLUGINS."""
    env = dict(os.environ, RP2B_PLUGINS=MODULE, OMP_NUM_THREADS="1",
               PYTHONPATH=os.pathsep.join([str(plugin_dir), str(ROOT), os.environ.get("PYTHONPATH", "")]))
    code = ("import sys\nfrom rp2b.cli import main\n"
            f"for argv in {commands!r}:\n"
            "    print('@@', flush=True)\n"
            "    rc = main(argv)\n"
            "    sys.stdout.flush()\n"
            "    if rc: sys.exit(rc)\n")
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=ROOT,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return out.stdout.split("@@\n")[1:]


def test_plugin_through_environment_and_cli(plugin_dir):
    listing, ran = _cli([["planners"],
                         ["run", NAME, "M4", "--seed", "1", "--budget-scale", "0.0311", "--set", "lam=7"]],
                        plugin_dir)
    assert re.search(rf"^{NAME}\s+metaheuristic\s+waypoint", listing, re.M), listing
    rec = json.loads(ran.strip().splitlines()[-1])
    assert rec["planner"] == NAME and rec["status"] == "ok"
    assert rec["fes_used"] == rec["budget"] == 622


def test_a_new_baseline_joins_its_suite_and_leaves_the_agreement_with_the_paper_unchanged(plugin_dir, tmp_path,
                                                                                           monkeypatch):
    """The guide's planner, loaded as a plugin in the smoke experiment, is in the metaheuristics suite
    with no config edited: in its statistics, tables and figures; the agreement with the paper (Kendall's
    tau) is computed over the paper's algorithms and stays what it is without the new planner."""
    import pandas as pd
    import yaml

    import report.figures as figures
    from rp2b.aggregate import records_to_frame
    from rp2b.pipeline import resolve
    from report.paper import paper_table, ranking_agreement
    from report.tables import build_tables
    from stats.pipeline import run_all
    from stats.suites import METAHEURISTICS
    from stats.synthetic import synthetic_runs

    cfg = yaml.safe_load((ROOT / "config" / "smoke.yaml").read_text())
    cfg["plugins"] = [MODULE]
    exp = resolve(cfg)
    suite = exp.suites["metaheuristics"]
    assert NAME in exp.planners and suite["algorithms"] == METAHEURISTICS + [NAME]
    assert suite["paper_algorithms"] == METAHEURISTICS
    assert NAME not in exp.suites["classical"]["algorithms"]
    without = {**exp.suites, "metaheuristics": {k: v for k, v in suite.items() if k != "paper_algorithms"}}
    without["metaheuristics"]["algorithms"] = METAHEURISTICS

    maps = exp.maps
    others = synthetic_runs(algorithms=list(dict.fromkeys(METAHEURISTICS + ["MODE"])), maps=maps, n_runs=2,
                            sensitivity=False, warm_start=False, experiment="smoke")
    recs = [run(NAME, m, seed=s, budget_scale=0.02).to_dict() for m in maps for s in (1, 2)]
    new = records_to_frame(recs).assign(experiment="smoke", study="main", variant="",
                                        run=[0, 1] * len(maps))
    runs = pd.concat([others, new[others.columns]], ignore_index=True)
    a, b = tmp_path / "with", tmp_path / "without"
    run_all(runs, exp.suites, a, log=lambda *x: None)
    run_all(others, without, b, log=lambda *x: None)
    summ = pd.read_csv(a / "metaheuristics_summary.csv")
    assert NAME in set(summ["algorithm"])
    # the agreement with the paper: on the paper's algorithms alone, the same as without the new one
    assert (a / "metaheuristics_paper_summary.csv").read_bytes() == (b / "metaheuristics_summary.csv").read_bytes()
    paper = paper_table("table2")
    tau = {k: ranking_agreement(pd.read_csv(d / f), paper)["friedman_rank"]["tau"]
           for k, d, f in (("with", a, "metaheuristics_paper_summary.csv"), ("without", b, "metaheuristics_summary.csv"))}
    assert tau["with"] == tau["without"]
    # tables
    build_tables(a, tmp_path / "tables", log=lambda *x: None)
    assert NAME in set(pd.read_csv(tmp_path / "tables" / "metaheuristics_table.csv")["Alg."])
    # figures: every per-map figure of the suite draws the new planner (the drawing itself is stubbed)
    drawn = {}
    for fig in ("violin", "paths"):
        monkeypatch.setattr(figures, fig, lambda runs, m, algs, path, *x, _f=fig, **k: drawn.setdefault(_f, []).append(
            (path.name, list(algs))))
    monkeypatch.setattr(figures, "map_gallery", lambda *x, **k: None)
    figures.build_figures(runs, a, tmp_path / "figures", log=lambda *x: None)
    for fig in ("violin", "paths"):
        mh = [algs for name, algs in drawn[fig] if "metaheuristics" in name]
        assert len(mh) == len(maps) and all(NAME in algs for algs in mh), fig
