"""RRT through OMPL (paper Section 7, Table 1).

LaValle (1998), "Rapidly-exploring random trees: a new tool for path
planning", TR 98-11, Iowa State; OMPL's ``geometric::RRT`` (Sucan, Moll and
Kavraki 2012, IEEE RAM 19(4):72). Step size (OMPL range) 0.15, OMPL's goal
bias 0.05, exact motion checks, iteration cap 12000. RRT ends at its first
solution: it never revises a path, so the convergence rule (100 iterations
without improvement) can only end it at that point. See :mod:`._ompl`.
"""
from __future__ import annotations

import numpy as np

from rp2b.planner import Planner, PolylinePlan
from rp2b.problem import Problem
from rp2b.registry import register

from ._ompl import SIMPLIFIERS, plan_rrt


@register
class RRT(Planner):
    name = "RRT"
    family = "classical"
    kind = "polyline"
    reference = "LaValle 1998 (TR 98-11); OMPL geometric::RRT (Sucan et al. 2012); Reda et al. 2025, Table 1"
    choices = {"simplifier": tuple(SIMPLIFIERS)}
    defaults = {
        "range": 0.15,            # step size (Table 1)
        "goal_bias": 0.05,        # OMPL default: probability of sampling the goal
        "goal_tolerance": 1e-9,   # the path must end at the goal itself (reached by goal-biased steps)
        "max_iterations": 12000,  # planner iterations (Section 7 trial runs)
        "simplify": True,         # OMPL's simplifySolution (docs/classical.md: chosen from Table 3)
        "simplifier": "max",      # all of it (simplifyMax), or one step: _ompl.SIMPLIFIERS
        "patience": 100,          # convergence rule; RRT stops at its first solution anyway
    }

    def solve(self, problem: Problem, rng: np.random.Generator) -> PolylinePlan:
        plan, info = plan_rrt(problem.map, self.settings, rng, star=False)
        self.iterations = plan.iterations
        self.info.update(info)
        return plan
