"""Readings of the classical planners (docs/classical.md, "Readings"), each a registered variant:
one planner with the setting that tests one likely cause of a difference from the paper's Table 3
(waypoints, success) or Table 4 (ranks).

Like the metaheuristics' fidelity readings (baselines/metaheuristics/readings.py) they take part in
the fidelity study (``studies`` holds ``"fidelity"``) and run by name
(``python -m rp2b run RRT-rope-shortcut M7``); ``studies/classical_readings.py`` measures them.
"""
from __future__ import annotations

from rp2b.registry import register_variant

from .astar import AStar
from .dwa import DWA
from .rrt import RRT
from .rrtstar import RRTStar

_READING = ("fidelity",)
#: the set that, together, brings Table 4's ranking closest to the paper's (docs/classical.md,
#: "Readings"); each also answers to ``<planner>-paper-like``
_PAPER_LIKE = ("fidelity", "paper-like")

# RRT, RRT*: Table 3's 12-44 waypoints lie between the simplified paths (2-8, the default: OMPL's
# simplifySolution) and the raw tree paths (about 112); one step of the simplification alone
for _cls in (RRT, RRTStar):
    _n = _cls.name
    register_variant(f"{_n}-rope-shortcut", _cls, studies=_READING, simplifier="rope_shortcut")
    register_variant(f"{_n}-partial-shortcut", _cls, studies=_READING, simplifier="partial_shortcut")
    register_variant(f"{_n}-reduce-vertices", _cls, studies=_PAPER_LIKE, aliases=(f"{_n}-paper-like",),
                     simplifier="reduce_vertices")
    register_variant(f"{_n}-raw", _cls, studies=_READING, simplify=False)
# A*: Table 4 ranks Dijkstra 3rd and A* 5th, and Table 3 gives A* more waypoints than Dijkstra on
# some maps (M35, M40, M41): an A* that is not optimal on the 8-connected grid
register_variant("A*-manhattan", AStar, studies=_PAPER_LIKE, aliases=("A*-paper-like",), heuristic="manhattan")
register_variant("A*-weighted-2", AStar, studies=_READING, heuristic_weight=2.0)
register_variant("A*-octile", AStar, studies=_READING, heuristic="octile")
# DWA: 4th by Friedman in Table 4, 7th here; its scoring weights and the robot's size
register_variant("DWA-goal-bias-48", DWA, studies=_READING, goal_distance_bias=48.0)
register_variant("DWA-path-bias-64", DWA, studies=_READING, path_distance_bias=64.0)
register_variant("DWA-occdist-0.1", DWA, studies=_READING, occdist_scale=0.1)
register_variant("DWA-radius-0.2", DWA, studies=_READING, robot_radius=0.2)
