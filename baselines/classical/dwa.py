"""Dynamic window approach behind a global plan, as ROS's move_base runs it (paper Table 1).

Fox, Burgard and Thrun (1997), "The dynamic window approach to collision
avoidance", IEEE Robotics & Automation Magazine 4(1):23-33, used the way
mobile robots run it: a global planner makes a plan and the DWA local
planner follows it (ROS navigation: move_base with dwa_local_planner,
Marder-Eppstein et al. 2010, "The Office Marathon", ICRA). The robot is a
unicycle (x, y, theta, v, omega) of inscribed radius ``robot_radius``, at rest
at the start, facing the goal.

1. Global plan: our A* (:class:`.astar.AStar`'s search, 8-connected) from
   the robot to the goal on the global costmap: the grid of
   ``plan_resolution`` (0.05, costmap_2d's default) inflated by
   ``plan_clearance`` (a cell is an obstacle when no point of it clears
   ``plan_clearance``, ``cell_test``; :func:`blocked_below`), as move_base's
   global costmap carries the robot's inflation; the robot's own cell is
   free (move_base clears it), a goal cell inside the inflation gives no
   plan (navfn without a goal tolerance; ``plan_to_inflated_goal``); each
   cell costs navfn's 50 + ``plan_cost_factor`` (navfn's COST_FACTOR, 3) x
   its inflation cost, at most 253, so the plan keeps off the walls where
   it can (0: unweighted). The plan is densified to the local costmap's
   resolution.
2. Every control step (dt = 0.1 s, Table 1), as dwa_local_planner does:
   - the plan is pruned up to its first point within ``prune_distance`` of
     the robot; the local plan is the pruned plan up to its first point
     farther than half the local window or outside the window's cells; the
     **local goal is the last point of the local plan**, i.e. the furthest
     point of the plan inside the window;
   - three wavefronts over the window (:func:`._dwa_local.wavefront`; a cell
     is an obstacle when no point of it clears the robot radius,
     ``cell_test``): the
     cell distance to the local plan, to the local goal, and to the local
     goal pushed ``forward_point_distance`` further (the goal-front target);
   - the dynamic window: v in [-0.5, 1] and omega in [-pi/4, pi/4]
     (Table 1) within one control step of the current velocity under the
     acceleration limits, on the lattices v = 0.01 k, omega = 0.1 k
     (Table 1's resolutions); samples slower than both ``min_trans_vel`` and
     ``min_rot_vel`` are skipped;
   - each sample is simulated over ``sim_time`` and scored
     (:func:`._dwa_local.score_samples`): cost = path_distance_bias * res *
     (cells from the endpoint to the plan) + goal_distance_bias * res *
     (cells to the local goal) + occdist_scale * (largest inflation cost
     along the trajectory) + the same two distances for the point
     ``forward_point_distance`` ahead (alignment, switched off within that
     distance of the local goal; goal front); a trajectory closer than the
     robot radius to an obstacle, or ending on an unreachable cell, is
     rejected; the oscillation flags of dwa_local_planner forbid reversing
     the direction of motion or of turning until the robot has moved
     ``oscillation_reset_dist``;
   - the cheapest sample's first step is executed (an exact segment test
     confirms it is collision free).
3. When no sample is valid the robot stops and the global plan is made again
   from where it stands (move_base's reaction); when that still leaves no
   valid sample at rest, the run ends (``no_valid_trajectory``): the robot
   cannot move without coming closer than its radius to an obstacle, e.g.
   in a passage narrower than its diameter.

The run ends at the goal (within ``goal_tolerance``; the goal itself is the
last point), with ``no_valid_trajectory`` or after 1000 steps. Deterministic
(the generator is not used). Every number not in Table 1 and the reason for
it: docs/classical.md.
"""
from __future__ import annotations

import math

import numpy as np

from rp2b.grid import OccupancyGrid, rasterize
from rp2b.planner import Planner, PolylinePlan, SettingsError
from rp2b.problem import Problem
from rp2b.registry import register, register_variant

from ._dwa_local import TABLE1, clearance_grid, lattice, score_samples, wavefront
from ._geometry import bounds_array, obstacle_arrays, segment_free
from ._gridsearch import search_grid

STOP_REASONS = ("goal", "goal_blocked", "no_valid_trajectory", "iteration_cap", "collision", "no_global_plan")


def densify(points: np.ndarray, spacing: float) -> np.ndarray:
    """The polyline with points inserted so that consecutive points are at most ``spacing`` apart."""
    out = [points[:1]]
    for a, b in zip(points[:-1], points[1:]):
        n = max(int(math.ceil(float(np.hypot(*(b - a))) / spacing)), 1)
        t = (np.arange(1, n + 1) / n)[:, None]
        out.append(a + (b - a) * t)
    return np.vstack(out)


CELL_TESTS = ("centre", "any_point")


def blocked_below(radius: float, res: float, cell_test: str) -> float:
    """The centre clearance below which a cell of side ``res`` is an obstacle for a robot of ``radius``.

    ``"centre"``: the cell's centre is closer than ``radius``; ``"any_point"``:
    no point of the cell clears ``radius`` (the clearance is 1-Lipschitz, so a
    centre closer than ``radius - res / sqrt(2)`` proves it; such a cell is
    certainly closed to the robot, the others may hold a pose that clears it).
    """
    if cell_test not in CELL_TESTS:
        raise ValueError(f"cell_test must be one of {CELL_TESTS}, got {cell_test!r}")
    return radius - (res / math.sqrt(2.0) if cell_test == "any_point" else 0.0)


def inflate(grid: OccupancyGrid, circles: np.ndarray, rects: np.ndarray, radius: float,
            cell_test: str = "centre", cost_factor: float = 0.0, inflation_radius: float = 0.0,
            cost_scaling: float = 0.0):
    """The grid with every cell closer than ``radius`` to an obstacle occupied (by ``cell_test``,
    :func:`blocked_below`), as move_base's global costmap carries the robot's inflation, and the
    navfn cell costs: (50 + ``cost_factor`` * inflation cost of the centre, at most 253) / 50, 1 in
    open space (the inflation cost as in :mod:`._dwa_local`; ``cost_factor`` 0: all 1)."""
    ny, nx = grid.shape
    res = grid.resolution
    ox, oy = grid.origin
    clear = clearance_grid(circles, rects, ox - res / 2, oy - res / 2, res, nx, ny)
    lethal = clear < blocked_below(radius, res, cell_test)
    out = OccupancyGrid(grid.origin, res, np.where(lethal, np.uint8(100), grid.data).astype(grid.data.dtype))
    infl = np.where(clear <= inflation_radius, 252.0 * np.exp(-cost_scaling * (clear - radius)), 0.0)
    cost = np.minimum(50.0 + cost_factor * infl, 253.0) / 50.0
    return out, cost


@register
class DWA(Planner):
    name = "DWA"
    family = "classical"
    kind = "polyline"
    reference = ("Fox, Burgard & Thrun 1997 (IEEE RAM 4:23); ROS move_base + dwa_local_planner "
                 "(Marder-Eppstein et al. 2010); Kong & Cheng 2023; Chang et al. 2021; Reda et al. 2025, Table 1")
    choices = {"cell_test": CELL_TESTS}
    defaults = {
        **TABLE1,                   # Table 1 velocity limits, resolutions and dt
        # global plan: our A* (Table 1's grid)
        "plan_resolution": 0.05,    # m: the global costmap's resolution (costmap_2d default)
        "plan_clearance": 0.3,      # m: global grid cells closer to an obstacle (by cell_test) are occupied
        "plan_cost_factor": 3.0,    # navfn's COST_FACTOR: cell cost 50 + factor * inflation cost (0: unweighted)
        "plan_to_inflated_goal": False,  # True: plan to a goal cell inside the inflation (A*'s free goal cell)
        "cell_test": "any_point",   # when a costmap cell is an obstacle: "centre" or "any_point" (blocked_below)
        # dwa_local_planner defaults (docs/classical.md cites them)
        "path_distance_bias": 32.0,
        "goal_distance_bias": 24.0,
        "occdist_scale": 0.01,
        "forward_point_distance": 0.325,  # m
        "sim_time": 1.7,            # s: prediction horizon
        "accel_v": 2.5,             # m/s^2 (acc_lim_x)
        "accel_omega": 3.2,         # rad/s^2 (acc_lim_theta)
        "min_trans_vel": 0.1,       # m/s: samples slower than this and than min_rot_vel are skipped
        "min_rot_vel": 0.4,         # rad/s
        "oscillation_reset_dist": 0.05,  # m
        "prune_distance": 1.0,      # m: the plan is pruned up to its first point this close (base_local_planner)
        "goal_tolerance": 0.1,      # m (xy_goal_tolerance)
        # costmap (costmap_2d defaults; the local window of the navigation tutorial)
        "costmap_resolution": 0.05,  # m
        "local_window": 6.0,        # m: side of the rolling window
        "inflation_radius": 0.55,   # m
        "cost_scaling_factor": 10.0,
        # the robot: open in the paper, our choice (docs/classical.md)
        "robot_radius": 0.3,        # m: inscribed radius; no trajectory point may come closer to an obstacle
    }

    def __init__(self, **settings):
        super().__init__(**settings)
        s = self.settings
        if s["robot_radius"] <= max(s["v_max"], -s["v_min"]) * s["dt"] / 2:
            # every point of a step between two points that clear the radius must stay collision free
            raise SettingsError(f"planner {self.name}: setting 'robot_radius' must exceed v_max * dt / 2 = "
                                f"{max(s['v_max'], -s['v_min']) * s['dt'] / 2:g} m, got {s['robot_radius']!r}")

    def _plan(self, grid, cost, x, y, goal, spacing):
        if not self.settings["plan_to_inflated_goal"]:
            gi, gj = np.clip(grid.cell_of([goal])[0], 0, (grid.nx - 1, grid.ny - 1))
            if grid.data[gj, gi]:
                return None  # navfn without a goal tolerance: the goal cell is an obstacle of the global costmap
        r = search_grid(grid, (x, y), goal, 1.0, 10 ** 7, cost)
        if not r.reached:
            return None
        return densify(np.asarray(r.points, dtype=float), spacing)

    def solve(self, problem: Problem, rng: np.random.Generator) -> PolylinePlan:
        m = problem.map
        s = self.settings
        circles, rects = obstacle_arrays(m)
        b = m.bounds
        bounds = bounds_array(m)
        res = s["costmap_resolution"]
        nx = int(math.ceil((b.xmax - b.xmin) / res - 1e-9))
        ny = int(math.ceil((b.ymax - b.ymin) / res - 1e-9))
        obstacle = clearance_grid(circles, rects, b.xmin, b.ymin, res, nx, ny) < blocked_below(
            s["robot_radius"], res, s["cell_test"])
        half = int(round(s["local_window"] / 2 / res))
        grid, cell_cost = inflate(rasterize(m, s["plan_resolution"]), circles, rects, s["plan_clearance"],
                                  s["cell_test"], s["plan_cost_factor"], s["inflation_radius"],
                                  s["cost_scaling_factor"])
        dt = s["dt"]
        H = max(int(round(s["sim_time"] / dt)), 1)
        path_scale = s["path_distance_bias"] * res
        goal_scale = s["goal_distance_bias"] * res
        fpd = s["forward_point_distance"]
        gx, gy = m.goal
        x, y = m.start
        th = math.atan2(gy - y, gx - x)
        v = w = 0.0
        pts = [(x, y)]
        plan = self._plan(grid, cell_cost, x, y, m.goal, res)
        p0 = 0
        replans = 0
        failed_at_rest = False
        osc = np.zeros(4, dtype=np.bool_)  # forward only, backward only, positive turns only, negative only
        prev = np.zeros(4, dtype=np.bool_)  # last command: forward, backward, turning positive, negative
        osc_from = (x, y)
        reason = "iteration_cap" if plan is not None else "no_global_plan"
        steps = 0
        n_valid = []
        while plan is not None and steps < s["max_iterations"]:
            if math.hypot(gx - x, gy - y) <= s["goal_tolerance"]:
                if segment_free(x, y, gx, gy, circles, rects):
                    pts.append((gx, gy))
                    reason = "goal"
                else:
                    reason = "goal_blocked"
                break
            # prune the plan up to its first point within prune_distance; the local plan follows
            d = np.hypot(plan[p0:, 0] - x, plan[p0:, 1] - y)
            near = np.flatnonzero(d < s["prune_distance"])
            scores = None
            if len(near):
                p0 += int(near[0])
                d = d[near[0]:]
                out = np.flatnonzero(d > s["local_window"] / 2)
                local = plan[p0: p0 + (int(out[0]) if len(out) else len(d))]
                cells = np.clip(np.floor((local - (b.xmin, b.ymin)) / res).astype(np.int64), 0, (nx - 1, ny - 1))
                ci = min(int(math.floor((x - b.xmin) / res)), nx - 1)
                cj = min(int(math.floor((y - b.ymin) / res)), ny - 1)
                i0, j0 = max(ci - half, 0), max(cj - half, 0)
                i1, j1 = min(ci + half + 1, nx), min(cj + half + 1, ny)
                # the local plan ends at the window's edge: a point half a window away can fall in the
                # first cell beyond it (on an axis-aligned plan), where no wavefront reaches
                inside = (cells[:, 0] >= i0) & (cells[:, 0] < i1) & (cells[:, 1] >= j0) & (cells[:, 1] < j1)
                k = int(np.argmin(inside)) if not inside.all() else len(cells)
                local, cells = local[: max(k, 1)], cells[: max(k, 1)]
                free = ~obstacle[cells[:, 1], cells[:, 0]]
                if free.any():  # targets on free cells only (the plan may graze the inflated zone)
                    local, cells = local[free], cells[free]
                lgx, lgy = local[-1]
                path_grid = wavefront(obstacle, i0, j0, i1 - i0, j1 - j0, cells)
                goal_grid = wavefront(obstacle, i0, j0, i1 - i0, j1 - j0, cells[-1:])
                a = math.atan2(lgy - y, lgx - x)
                front = np.array([[int((lgx + fpd * math.cos(a) - b.xmin) // res),
                                   int((lgy + fpd * math.sin(a) - b.ymin) // res)]], dtype=np.int64)
                if not (i0 <= front[0, 0] < i1 and j0 <= front[0, 1] < j1) or obstacle[front[0, 1], front[0, 0]]:
                    front = cells[-1:]  # off the window or on an obstacle cell: the local goal itself
                front_grid = wavefront(obstacle, i0, j0, i1 - i0, j1 - j0, front)
                align = path_scale if math.hypot(lgx - x, lgy - y) > fpd else 0.0
                vs = lattice(max(s["v_min"], v - s["accel_v"] * dt), min(s["v_max"], v + s["accel_v"] * dt),
                              s["v_resolution"])
                ws = lattice(max(-s["omega_max"], w - s["accel_omega"] * dt),
                              min(s["omega_max"], w + s["accel_omega"] * dt), s["omega_resolution"])
                V, W = (q.ravel() for q in np.meshgrid(vs, ws, indexing="ij"))
                keep = (np.abs(V) + 1e-4 >= s["min_trans_vel"]) | (np.abs(W) + 1e-4 >= s["min_rot_vel"])
                V, W = V[keep], W[keep]
                scores = score_samples(x, y, th, V, W, H, dt, circles, rects, bounds, s["robot_radius"],
                                       s["inflation_radius"], s["cost_scaling_factor"], path_grid, goal_grid,
                                       front_grid, b.xmin, b.ymin, res, i0, j0, fpd, path_scale, goal_scale,
                                       s["occdist_scale"], align, osc)
            valid = np.flatnonzero(scores >= 0) if scores is not None else np.empty(0, dtype=np.int64)
            n_valid.append(len(valid))
            if not len(valid):
                if failed_at_rest:
                    reason = "no_valid_trajectory"
                    break
                # move_base: stop, make a new global plan from here
                v = w = 0.0
                plan = self._plan(grid, cell_cost, x, y, m.goal, res)
                p0 = 0
                replans += 1
                failed_at_rest = True
                osc[:] = False
                if plan is None:
                    reason = "no_global_plan"
                continue
            failed_at_rest = False
            j = valid[int(np.argmin(scores[valid]))]
            v, w = float(V[j]), float(W[j])
            nx_, ny_ = x + v * math.cos(th) * dt, y + v * math.sin(th) * dt
            if not segment_free(x, y, nx_, ny_, circles, rects):  # cannot happen with robot_radius > v_max dt / 2
                reason = "collision"
                break
            x, y, th = nx_, ny_, th + w * dt
            if v != 0.0:
                pts.append((x, y))
            steps += 1
            # oscillation flags (dwa_local_planner): a reversal of the direction of motion (or, at
            # v = 0, of turning) latches the new direction until the robot has moved
            flagged = False
            if v != 0.0:
                k = 0 if v > 0.0 else 1
                if prev[1 - k]:
                    osc[k] = flagged = True
                prev[0], prev[1] = k == 0, k == 1
            elif w != 0.0:
                k = 2 if w > 0.0 else 3
                if prev[5 - k]:
                    osc[k] = flagged = True
                prev[2], prev[3] = k == 2, k == 3
            if flagged:
                osc_from = (x, y)
            elif osc.any() and math.hypot(x - osc_from[0], y - osc_from[1]) > s["oscillation_reset_dist"]:
                osc[:] = False
        self.iterations = steps
        info = {"stop_reason": reason, "horizon_steps": H, "replans": replans,
                "min_valid_samples": int(min(n_valid)) if n_valid else 0,
                "final_goal_distance": float(math.hypot(gx - pts[-1][0], gy - pts[-1][1]))}
        self.info.update(info)
        return PolylinePlan(np.array(pts, dtype=float), reason == "goal", steps, info)


#: DWA's global costmap before the move_base-like defaults (docs/classical.md): the plan on
#: Table 1's 0.15 grid, a cell blocked when its centre is closer than the radius, unweighted
#: cells, and a plan also to a goal cell inside the inflation. Kept by name, bit for bit
#: (tests/test_classical.py compares its runs with records of the earlier implementation).
COARSE_PLAN = {"plan_resolution": 0.15, "cell_test": "centre", "plan_to_inflated_goal": True,
               "plan_cost_factor": 0.0}
register_variant("DWA-coarse-plan", DWA, reference=DWA.reference + "; the 0.15 grid plan of the first "
                 "plan-following version (docs/classical.md)", **COARSE_PLAN)

