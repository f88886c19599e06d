"""A* on the 8-connected occupancy grid (paper Section 7, Table 1).

Hart, Nilsson and Raphael (1968), "A formal basis for the heuristic
determination of minimum cost paths", IEEE Trans. SSC 4(2):100-107, with the
Euclidean heuristic. Grid resolution 0.15, iteration cap 12000 node
expansions (the paper's trial-run cap). See :class:`GridPlanner`.
"""
from __future__ import annotations

from rp2b.registry import register

from ._gridplanner import GridPlanner
from ._gridsearch import HEURISTICS


@register
class AStar(GridPlanner):
    name = "A*"
    reference = "Hart, Nilsson & Raphael 1968 (IEEE Trans. SSC 4:100); Reda et al. 2025, Table 1"
    choices = {"heuristic": HEURISTICS}
    defaults = {
        "resolution": 0.15,      # grid resolution (Table 1)
        "max_iterations": 12000,  # node expansions (Section 7 trial runs)
        "heuristic": "euclidean",  # admissible: A* returns a shortest path (docs/classical.md: readings)
        "heuristic_weight": 1.0,   # > 1: weighted A*, faster and possibly longer
    }
    h_weight = 1.0
