"""The common part of the grid planners (A*, Dijkstra)."""
from __future__ import annotations

import numpy as np

from rp2b.grid import rasterize
from rp2b.planner import Planner, PolylinePlan
from rp2b.problem import Problem

from ._gridsearch import search_grid

__all__ = ["GridPlanner"]


class GridPlanner(Planner):
    """Shortest path on the 8-connected occupancy grid rasterised from the map.

    ``solve`` rasterises the map (:func:`rp2b.grid.rasterize`, a cell is
    occupied when its square overlaps an obstacle), searches from the start
    cell to the goal cell and returns the polyline [start, cell centres
    (start cell to goal cell), goal]. The run ends when the goal cell is
    expanded; ``iterations`` counts node expansions, capped at
    ``max_iterations`` (a failure, with the path to the expanded cell closest
    to the goal). Deterministic: the generator is not used.
    """

    family = "classical"
    kind = "polyline"
    #: heuristic weight: 1 for A*, 0 for Dijkstra
    h_weight: float = 1.0

    def solve(self, problem: Problem, rng: np.random.Generator) -> PolylinePlan:
        m = problem.map
        grid = rasterize(m, self.settings["resolution"])
        r = search_grid(grid, m.start, m.goal, self.h_weight * self.settings.get("heuristic_weight", 1.0),
                        self.settings["max_iterations"], heuristic=self.settings.get("heuristic", "euclidean"))
        self.iterations = r.expansions
        info = {"expansions": r.expansions, "grid_cells": int(grid.nx * grid.ny),
                "free_cells": int((~grid.occupied()).sum()), "path_cells": int(len(r.cells)),
                "start_cell_occupied": bool(r.start_cell_occupied),
                "goal_cell_occupied": bool(r.goal_cell_occupied),
                "stop_reason": "goal" if r.reached else "iteration_cap"}
        self.info.update(info)
        return PolylinePlan(r.points, r.reached, r.expansions, info)
