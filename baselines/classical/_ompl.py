"""RRT and RRT* through OMPL's Python bindings (``ompl`` 2.x, nanobind).

API used (``ompl`` 2.0.1):
- ``ompl.base.RealVectorStateSpace(2)`` with ``RealVectorBounds`` = the map
  bounds; states are read and written as ``state[0]``, ``state[1]`` and
  allocated with ``space.allocState()``;
- ``SpaceInformation.setStateValidityChecker(callable)``: a state is valid
  when it is not strictly inside an obstacle;
- ``SpaceInformation.setMotionValidator(v)`` with ``v`` a Python subclass of
  ``ompl.base.MotionValidator`` whose ``checkMotion(s1, s2)`` is the exact
  segment test of the polyline cost (both endpoints free, the closed segment
  meets no circle or rectangle; :func:`._geometry.segment_free`), so a motion
  never crosses the 0.1-thick maze walls whatever its length;
- ``ProblemDefinition.setStartAndGoalStates(start, goal, threshold)``;
- ``ompl.geometric.RRT`` / ``RRTstar`` with ``setRange``, ``setGoalBias``,
  ``setKNearest``, ``setRewireFactor``, ``solve(PlannerTerminationCondition)``
  where the condition is a Python callable evaluated once per planner
  iteration (it is how the iteration cap and the convergence rule are
  applied), ``RRTstar.numIterations()`` and ``RRTstar.bestCost()``;
- ``ompl.util.RNG.setSeed(seed)`` before the planner and its sampler are
  created: every OMPL RNG (the planner's goal-bias RNG, the state sampler's)
  draws its seed from OMPL's global seed generator, so re-seeding it gives a
  repeatable run. OMPL logs an error when the seed is changed after the first
  RNG exists ("will not lead to deterministic sampling"); re-seeding before
  creating new objects is nevertheless deterministic (tested), and OMPL's log
  is silenced during the run.
"""
from __future__ import annotations

import math

import numpy as np

from rp2b.maps import Map
from rp2b.planner import PolylinePlan

from ._geometry import obstacle_arrays, point_free, segment_free

__all__ = ["plan_rrt"]


def _ompl():
    import ompl.base as ob
    import ompl.geometric as og
    import ompl.util as ou
    return ob, og, ou


def _make_motion_validator(ob, si, circles, rects):
    class ExactMotionValidator(ob.MotionValidator):
        """Exact segment-vs-obstacle test (no discretisation)."""

        def __init__(self, si):
            super().__init__(si)
            self.calls = 0

        def checkMotion(self, s1, s2, *last_valid):
            self.calls += 1
            return bool(segment_free(s1[0], s1[1], s2[0], s2[1], circles, rects))

    return ExactMotionValidator(si)


#: the ``simplifier`` setting -> the OMPL PathSimplifier method applied to an exact solution: the
#: whole of simplifySolution ("max"), or one of its steps alone (docs/classical.md: readings)
SIMPLIFIERS = {"max": "simplifyMax", "rope_shortcut": "ropeShortcutPath",
               "partial_shortcut": "partialShortcutPath", "reduce_vertices": "reduceVertices"}


def plan_rrt(m: Map, settings: dict, rng: np.random.Generator, star: bool) -> tuple[PolylinePlan, dict]:
    """One RRT (``star=False``) or RRT* run on map ``m``.

    Settings used: ``range``, ``goal_bias``, ``goal_tolerance``,
    ``max_iterations``, ``patience``, ``simplify``, ``simplifier`` and, for RRT*,
    ``rewire_factor``. With ``simplify`` an exact solution is simplified
    as OMPL's ``SimpleSetup::simplifySolution`` does
    (``PathSimplifier::simplifyMax``: reduceVertices, shortcutting,
    collapseCloseVertices, smoothBSpline), every motion checked exactly.
    Iterations are planner iterations (one sample each). RRT stops at its
    first solution; RRT* stops when the best path cost has not improved for
    ``patience`` successive iterations after the first solution, or at the
    cap.
    """
    ob, og, ou = _ompl()
    circles, rects = obstacle_arrays(m)
    seed = int(rng.integers(1, 2**31 - 1))
    cap = int(settings["max_iterations"])
    patience = int(settings["patience"])
    old_level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        ou.RNG.setSeed(seed)
        space = ob.RealVectorStateSpace(2)
        b = ob.RealVectorBounds(2)
        b.setLow(0, m.bounds.xmin)
        b.setHigh(0, m.bounds.xmax)
        b.setLow(1, m.bounds.ymin)
        b.setHigh(1, m.bounds.ymax)
        space.setBounds(b)
        si = ob.SpaceInformation(space)
        si.setStateValidityChecker(lambda s: bool(point_free(s[0], s[1], circles, rects)))
        mv = _make_motion_validator(ob, si, circles, rects)
        si.setMotionValidator(mv)
        si.setup()
        start, goal = space.allocState(), space.allocState()
        start[0], start[1] = m.start
        goal[0], goal[1] = m.goal
        pdef = ob.ProblemDefinition(si)
        pdef.setStartAndGoalStates(start, goal, float(settings["goal_tolerance"]))
        if star:
            planner = og.RRTstar(si)
            planner.setKNearest(False)  # radius (r-disc) RRT*, Karaman & Frazzoli 2011
            planner.setRewireFactor(float(settings["rewire_factor"]))
        else:
            planner = og.RRT(si)
        planner.setRange(float(settings["range"]))
        planner.setGoalBias(float(settings["goal_bias"]))
        planner.setProblemDefinition(pdef)
        planner.setup()

        state = {"it": 0, "best": math.inf, "since": 0, "first": None, "improvements": 0, "reason": "iteration_cap"}

        if star:
            def done() -> bool:
                it = planner.numIterations()
                state["it"] = it
                c = planner.bestCost().value()
                if math.isfinite(c):
                    if c < state["best"]:
                        if state["first"] is None:
                            state["first"] = it
                        state["best"] = c
                        state["since"] = 0
                        state["improvements"] += 1
                    else:
                        state["since"] += 1
                    if state["since"] >= patience:
                        state["reason"] = "converged"
                        return True
                return it >= cap
        else:
            def done() -> bool:
                # evaluated before each iteration: the count so far
                if state["it"] >= cap:
                    return True
                state["it"] += 1
                return False

        planner.solve(ob.PlannerTerminationCondition(done))
        exact = bool(pdef.hasExactSolution())
        pts = np.empty((0, 2))
        raw_states = 0
        if pdef.hasSolution():
            path = pdef.getSolutionPath()
            raw_states = int(path.getStateCount())
            if exact and settings.get("simplify", False):
                # OMPL's simplifySolution (simplifyMax: vertex reduction, shortcutting, B-spline
                # smoothing), or one of its steps alone (setting ``simplifier``), with every new motion
                # checked by the exact motion validator
                getattr(og.PathSimplifier(si), SIMPLIFIERS[settings.get("simplifier", "max")])(path)
            pts = np.array([[s[0], s[1]] for s in path.getStates()], dtype=float)
        if len(pts) == 0:
            pts = np.asarray(m.start, dtype=float)[None]
        if exact:
            if not star:
                state["reason"] = "goal"
                state["first"] = state["it"]
            if np.any(pts[-1] != np.asarray(m.goal)):
                pts = np.vstack([pts, np.asarray(m.goal, dtype=float)])
        iterations = int(state["it"])
        info = {"stop_reason": state["reason"], "first_solution_iteration": state["first"],
                "motion_checks": int(mv.calls), "ompl_seed": seed,
                "tree_path_states": raw_states, "simplified": bool(exact and settings.get("simplify", False))}
        if star:
            info["improvements"] = int(state["improvements"])
            info["best_tree_cost"] = state["best"] if math.isfinite(state["best"]) else None
        planner.clear()
        del planner, pdef, si, mv
    finally:
        ou.setLogLevel(old_level)
    return PolylinePlan(pts, exact, iterations, info), info
