"""Every planner module imports, and the registry lists what the paper compares."""
import json
import subprocess
import sys

import pytest

from rp2b.registry import IMPORT_ERRORS, REGISTRY, load_all


def test_every_planner_module_imports():
    load_all()
    assert IMPORT_ERRORS == {}


def test_cli_lists_the_registry():
    load_all()
    out = subprocess.run([sys.executable, "-m", "rp2b", "planners"], capture_output=True, text=True, check=True).stdout
    for name, cls in REGISTRY.items():
        if not name.startswith("_") and cls.family != "test":
            assert name in out


def test_names_in_any_case_and_ascii_aliases_resolve_to_the_registered_name():
    from rp2b.registry import UnknownPlanner, aliases, canonical_name, get_planner
    load_all()
    for typed, name in [("astar", "A*"), ("a_star", "A*"), ("ASTAR", "A*"), ("A-Star", "A*"), ("a*", "A*"),
                        ("rrtstar", "RRT*"), ("rrt_star", "RRT*"), ("RRT*", "RRT*"), ("rrt", "RRT"),
                        ("de", "DE"), ("dqsmode", "DQSMODE"), ("dijkstra", "Dijkstra")]:
        assert canonical_name(typed) == name
        assert get_planner(typed) is REGISTRY[name]
    assert aliases("A*") == ["astar", "a_star"] and aliases("RRT*") == ["rrtstar", "rrt_star"]
    assert aliases("DE") == []
    # every alias shown resolves back, and no two registered names share a spelling
    for n in REGISTRY:
        assert canonical_name(n) == n and all(canonical_name(a) == n for a in aliases(n))
    with pytest.raises(UnknownPlanner, match=r"unknown planner 'astr'; registered: .*A\* \(astar/a_star\)"):
        canonical_name("astr")


def test_a_name_that_only_differs_in_case_is_refused_at_registration():
    from rp2b.planner import Planner
    from rp2b.registry import register
    load_all()

    class Shadow(Planner):
        name = "de"
    with pytest.raises(ValueError, match="would share its spelling with the registered 'DE'"):
        register(Shadow)
    assert "de" not in REGISTRY


def test_cli_planners_shows_the_aliases():
    out = subprocess.run([sys.executable, "-m", "rp2b", "planners"], capture_output=True, text=True,
                         check=True).stdout
    row = {line.split()[0]: line for line in out.splitlines()}
    assert "astar, a_star" in row["A*"] and "rrtstar, rrt_star" in row["RRT*"]
    rows = json.loads(subprocess.run([sys.executable, "-m", "rp2b", "planners", "--json"], capture_output=True,
                                     text=True, check=True).stdout)
    assert {r["name"]: r["aliases"] for r in rows}["A*"] == ["astar", "a_star"]
