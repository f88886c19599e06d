"""Defaults come from one place: a config that leaves a key out gets the value of
rp2b/data/experiment_defaults.yaml, never another experiment's; the defaults file holds only defaults."""
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from rp2b.pipeline import ConfigError, defaults, resolve, with_defaults

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
MINIMAL = {"experiment": "mini", "planners": ["DE"], "maps": ["M1"], "runs": 1, "budget_scale": 0.01}


def _schema_paths(node, prefix=()):
    """Every key path the schema declares (objects' properties, recursively)."""
    for k, v in (node.get("properties") or {}).items():
        yield prefix + (k,)
        if isinstance(v, dict):
            yield from _schema_paths(v, prefix + (k,))


def _paths(d, prefix=()):
    for k, v in d.items():
        yield prefix + (k,)
        if isinstance(v, dict) and prefix + (k,) not in {("suites",), ("planner_settings",)}:
            yield from _paths(v, prefix + (k,))


def test_defaults_file_holds_only_defaults_of_keys_the_schema_declares():
    d = defaults()
    declared = set(_schema_paths(SCHEMA))
    undeclared = [p for p in _paths(d) if p[0] != "suites" and p not in declared]
    assert not undeclared, undeclared
    # what names one experiment is not a default
    assert not {"experiment", "runs", "budget_scale"} & set(d)
    # and the defaults are valid
    resolve({**d, **MINIMAL})


def test_a_config_that_leaves_studies_and_suites_out_gets_the_defaults():
    exp = resolve(MINIMAL)
    assert {j.study for j in exp.jobs} == {"main"}                     # every study is off by default
    d = defaults()
    for name in ("metaheuristics", "classical", "table3", "page"):
        want = {k: v for k, v in d["suites"][name].items() if k != "families"}
        got = {k: v for k, v in exp.suites[name].items() if k != "paper_algorithms"}
        assert got["algorithms" if "algorithms" in want else "a"] == want["algorithms" if "algorithms" in want else "a"]
        assert set(got) == set(want), name
    assert exp.suites["violin_exclude"] == d["report"]["violin_exclude"]
    assert exp.cost == d["cost"] and exp.base_seed == d["base_seed"]
    # a study switched on without its sizes takes the documented ones
    on = resolve({**MINIMAL, "studies": {"sensitivity": {"enabled": True, "maps": ["M1"]}}})
    sens = [j for j in on.jobs if j.study == "sensitivity"]
    grid = d["studies"]["sensitivity"]
    assert len({j.variant for j in sens}) == len(grid["p_rl_init"]) * len(grid["p_rl_min"])
    assert all(j.runs == f"0-{grid['runs'] - 1}" for j in sens)


def test_a_config_key_merges_into_the_defaults_and_null_removes_one():
    c = with_defaults({"suites": {"page": {"maps": ["M1"]}, "table3": None}, "studies": {"rl": {"enabled": True}}})
    assert c["suites"]["page"] == {**defaults()["suites"]["page"], "maps": ["M1"]}
    assert "table3" not in c["suites"] and "metaheuristics" in c["suites"]
    assert c["studies"]["rl"]["enabled"] and c["studies"]["rl"]["configurations"]
    assert not c["studies"]["sensitivity"]["enabled"]
    # lists replace
    assert with_defaults({"report": {"violin_exclude": []}})["report"]["violin_exclude"] == []
    with pytest.raises(ConfigError, match="families"):
        resolve({**MINIMAL, "suites": {"x": {"algorithms": ["DE", "GA"], "families": ["birds"]}}})


def test_every_experiment_config_is_validated_alone_by_snakemake():
    """The Snakefile names no configfile beside the user's: `--configfile config/full.yaml` loads that
    file alone (before, config/quick.yaml was merged under every experiment); without one, the quick
    reproduction runs."""
    env = {**os.environ, "PATH": os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")])}
    r = subprocess.run([SNAKEMAKE, "-n", "--configfile", "config/full.yaml"], cwd=ROOT,
                       env=env, capture_output=True, text=True, check=True)
    files = [line for line in (r.stdout + r.stderr).splitlines() if "Config file(s)" in line]
    assert files and "full.yaml" in files[0] and "quick.yaml" not in files[0], files
    r = subprocess.run([SNAKEMAKE, "-n", "--quiet", "rules"], cwd=ROOT, env=env, capture_output=True, text=True,
                       check=True)
    assert "run_job" in r.stdout
    full = resolve(yaml.safe_load((ROOT / "config/full.yaml").read_text()))
    assert {j.study for j in full.jobs} == {"main", "fidelity"}      # the other studies: off by default


def test_null_removes_a_mapping_not_a_value():
    with pytest.raises(ConfigError, match=r"'studies\.rl\.runs': null removes a mapping"):
        resolve({**MINIMAL, "studies": {"rl": {"enabled": True, "runs": None}}})
