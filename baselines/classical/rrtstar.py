"""RRT* through OMPL (paper Section 7, Table 1).

Karaman and Frazzoli (2011), "Sampling-based algorithms for optimal motion
planning", IJRR 30(7):846-894; OMPL's ``geometric::RRTstar`` in its r-disc
form (``setKNearest(False)``). Step size (OMPL range) 0.15, OMPL's goal bias
0.05, exact motion checks, iteration cap 12000; the run stops when the best
path cost has not improved for 100 successive iterations after the first
solution (paper Section 7).

Rewire radius: OMPL uses r = min(range, rewire_factor * r*(log n / n)^(1/2))
with r* the Karaman-Frazzoli constant of the map's free space; for these maps
the second term exceeds the range for any tree the cap allows, so the radius
is the range, 0.15. The paper's 1.5 * step (0.225) cannot be set through
OMPL, which caps the radius at the range; the deviation is documented in
docs/classical.md. See :mod:`._ompl`.
"""
from __future__ import annotations

import numpy as np

from rp2b.planner import Planner, PolylinePlan
from rp2b.problem import Problem
from rp2b.registry import register

from ._ompl import SIMPLIFIERS, plan_rrt


@register
class RRTStar(Planner):
    name = "RRT*"
    family = "classical"
    kind = "polyline"
    reference = ("Karaman & Frazzoli 2011 (IJRR 30:846); OMPL geometric::RRTstar (Sucan et al. 2012); "
                 "Reda et al. 2025, Table 1")
    choices = {"simplifier": tuple(SIMPLIFIERS)}
    defaults = {
        "range": 0.15,            # step size (Table 1)
        "rewire_factor": 1.5,     # OMPL rewire factor (scales r*; the radius is capped at range by OMPL)
        "goal_bias": 0.05,        # OMPL default
        "goal_tolerance": 1e-9,   # the path must end at the goal itself
        "max_iterations": 12000,  # planner iterations (Section 7 trial runs)
        "simplify": True,         # OMPL's simplifySolution (docs/classical.md: chosen from Table 3)
        "simplifier": "max",      # all of it (simplifyMax), or one step: _ompl.SIMPLIFIERS
        "patience": 100,          # stop after this many iterations without improvement (Section 7)
    }

    def solve(self, problem: Problem, rng: np.random.Generator) -> PolylinePlan:
        plan, info = plan_rrt(problem.map, self.settings, rng, star=True)
        self.iterations = plan.iterations
        self.info.update(info)
        return plan
