"""The six classical planners: A*, Dijkstra, RRT, RRT*, APF, DWA (and the plan-less DWA-noplan)."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from rp2b.cost import CostModel, segment_hits_circle, segment_hits_rectangle
from rp2b.grid import rasterize
from rp2b.maps import Bounds, Circle, Map, Rectangle, get_map, map_ids
from rp2b.registry import get_planner, planner_names
from rp2b.runner import run

CLASSICAL = ("A*", "Dijkstra", "RRT", "RRT*", "APF", "DWA")
BOUNDS = Bounds(-10, 10, -10, 10)


def own_violation(r, m) -> float:
    """Violation of the planner's own polyline (the runner scores an
    unfinished one with a closing segment to the goal)."""
    pts = r.path if len(r.path) >= 2 else np.vstack([r.path, r.path])
    return CostModel(get_map(m)).score_polyline(pts).violation


def test_registered_as_classical_polyline_planners():
    names = planner_names("classical")
    for n in CLASSICAL:
        assert n in names
        cls = get_planner(n)
        assert cls.kind == "polyline" and cls.family == "classical"


@pytest.mark.parametrize("name", CLASSICAL)
def test_all_six_reach_the_goal_on_m1(name):
    r = run(name, "M1", 3)
    assert r.status == "ok", r.error
    assert r.success and r.reached_goal and r.violation == 0.0
    assert np.allclose(r.path[0], get_map("M1").start) and np.allclose(r.path[-1], get_map("M1").goal)
    assert r.n_waypoints == len(r.path) - 2 and r.iterations > 0


@pytest.mark.parametrize("name", ["A*", "Dijkstra"])
def test_grid_paths_on_m1_are_near_the_straight_line(name):
    m = get_map("M1")
    straight = math.dist(m.start, m.goal)
    r = run(name, "M1", 0)
    assert r.length <= 1.03 * straight


def test_grid_planners_succeed_on_all_maps_and_agree_on_length():
    for mid in map_ids():
        a, d = run("A*", mid, 0), run("Dijkstra", mid, 0)
        for r in (a, d):
            assert r.reached_goal and r.violation == 0.0 and r.success, (r.planner, mid)
        # both are optimal on the same graph (consistent heuristic)
        assert a.length == pytest.approx(d.length, rel=1e-9, abs=1e-9), mid
        assert a.iterations <= d.iterations


def _grid_shortest_length(m):
    """Shortest path length on the grid graph, independently, with scipy."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra
    g = rasterize(m)
    free = ~g.occupied()
    (sx, sy), (gx, gy) = g.cell_of([m.start, m.goal])
    free[sy, sx] = free[gy, gx] = True
    ny, nx = free.shape
    idx = np.arange(nx * ny).reshape(ny, nx)
    rows, cols, w = [], [], []
    for dx, dy in [(1, 0), (0, 1), (1, 1), (1, -1)]:
        ys, xs = np.nonzero(free)
        jx, jy = xs + dx, ys + dy
        ok = (jx >= 0) & (jx < nx) & (jy >= 0) & (jy < ny)
        xs, ys, jx, jy = xs[ok], ys[ok], jx[ok], jy[ok]
        ok = free[jy, jx]
        if dx and dy:
            ok &= free[ys, jx] & free[jy, xs]
        rows.append(idx[ys[ok], xs[ok]])
        cols.append(idx[jy[ok], jx[ok]])
        w.append(np.full(ok.sum(), g.resolution * math.hypot(dx, dy)))
    G = coo_matrix((np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))), shape=(nx * ny,) * 2)
    dist = dijkstra(G.tocsr(), directed=False, indices=idx[sy, sx])
    return dist[idx[gy, gx]], g.center_of([[sx, sy], [gx, gy]])


@pytest.mark.parametrize("mid", ["M7", "M24", "M45"])
def test_grid_path_is_the_shortest_cell_path(mid):
    m = get_map(mid)
    best, (cs, cg) = _grid_shortest_length(m)
    r = run("A*", mid, 0)
    cells_len = r.length - math.dist(m.start, cs) - math.dist(cg, m.goal)
    assert cells_len == pytest.approx(best, rel=1e-9)


def test_grid_cap_is_a_recorded_failure_with_a_partial_path():
    m = get_map("M45")
    r = run("A*", m, 0, settings={"max_iterations": 200})
    assert r.status == "ok" and not r.success and not r.reached_goal
    assert r.iterations == 200 and r.info["stop_reason"] == "iteration_cap"
    assert np.allclose(r.path[0], m.start) and len(r.path) >= 2
    # the partial path ends at a cell centre, closer to the goal than the start is
    assert math.dist(r.path[-1], m.goal) < math.dist(m.start, m.goal)


def test_grid_allows_start_and_goal_cells_that_touch_obstacles():
    # the start is free but its cell overlaps the wall, which starts 0.03 to its right
    m = Map("T", "maze", (0.0, 0.0), (0.0, 5.0),
            (Rectangle((1.03, 2.0), 2.0, 0.1), Rectangle((0.03 + 0.05, -1.0), 0.1, 2.0)), BOUNDS)
    g = rasterize(m)
    (sx, sy), = g.cell_of([m.start])
    assert g.occupied()[sy, sx]
    r = run("A*", m, 0)
    assert r.info["start_cell_occupied"] and r.reached_goal and r.violation == 0.0


def test_motion_check_is_exact_against_the_cost_segment_tests():
    from baselines.classical._geometry import obstacle_arrays, point_free, segment_free
    rng = np.random.default_rng(5)
    for mid in ("M16", "M40", "M50"):
        m = get_map(mid)
        circles, rects = obstacle_arrays(m)
        A = rng.uniform(-10, 10, (400, 2))
        B = A + rng.normal(0, 0.3, (400, 2))
        for a, b in zip(A, B):
            ref = (not m.in_collision(a) and not m.in_collision(b) and not any(
                (segment_hits_circle(a, b, o) if isinstance(o, Circle) else segment_hits_rectangle(a, b, o))
                for o in m.obstacles))
            assert segment_free(a[0], a[1], b[0], b[1], circles, rects) == ref
            assert point_free(a[0], a[1], circles, rects) == (not m.in_collision(a))
    # a long step across a 0.1-thick wall between two free points is refused
    wall = Map("W", "maze", (-1.0, 0.0), (1.0, 0.0), (Rectangle((0.0, 0.0), 0.1, 4.0),), BOUNDS)
    c, r = obstacle_arrays(wall)
    assert not segment_free(-0.06, 0.0, 0.06, 0.0, c, r)


def test_sampling_planners_collision_free_on_all_maps():
    for name in ("RRT", "RRT*"):
        reached = 0
        for mid in map_ids():
            r = run(name, mid, 11, settings={"simplify": False})
            assert r.status == "ok", r.error
            # every tree path is collision free, whether it reached the goal or not
            assert own_violation(r, mid) == 0.0, (name, mid)
            assert r.success == r.reached_goal
            if r.reached_goal:
                assert r.violation == 0.0
            assert r.iterations <= 12000
            steps = np.linalg.norm(np.diff(r.path, axis=0), axis=1)
            assert steps.max() <= 0.15 + 1e-9
            reached += r.reached_goal
        # the 0.1-wide passages (M19) can defeat a run within the cap; most maps are solved
        assert reached >= 45, (name, reached)


@pytest.mark.parametrize("name", ["RRT", "RRT*"])
def test_seeded_sampling_planners_are_repeatable(name):
    a, b, c = run(name, "M40", 123), run(name, "M40", 123), run(name, "M40", 124)
    assert a.path.shape == b.path.shape and np.array_equal(a.path, b.path)
    assert a.iterations == b.iterations and a.cost == b.cost
    assert a.path.shape != c.path.shape or not np.array_equal(a.path, c.path)


def test_rrtstar_stops_on_convergence_and_rrt_at_first_solution():
    r = run("RRT*", "M2", 1)
    assert r.info["stop_reason"] == "converged"
    assert r.iterations >= r.info["first_solution_iteration"] + 100
    q = run("RRT", "M2", 1)
    assert q.info["stop_reason"] == "goal" and q.iterations == q.info["first_solution_iteration"]


def test_apf_local_minimum_is_a_recorded_failure():
    # goal straight behind a wide wall: attraction and repulsion cancel on the axis
    m = Map("LM", "single_obstacle", (0.0, -5.0), (0.0, 5.0), (Rectangle((0.0, 0.0), 8.0, 1.0),), BOUNDS)
    r = run("APF", m, 0)
    assert r.status == "ok" and r.error is None
    assert not r.success and not r.reached_goal
    assert r.info["stop_reason"] in ("local_minimum", "oscillation")
    assert own_violation(r, m) == 0.0 and len(r.path) > 1 and r.iterations < 50000
    # it stopped below the wall, on the axis
    assert abs(r.path[-1][0]) < 1e-9 and r.path[-1][1] < -0.5


def test_apf_reaches_a_goal_without_obstacles_in_straight_steps():
    r = run("APF", "M1", 0)
    assert r.success
    steps = np.linalg.norm(np.diff(r.path, axis=0), axis=1)
    assert steps.max() <= 0.005 + 1e-12
    assert r.length == pytest.approx(math.dist(get_map("M1").start, get_map("M1").goal), rel=1e-6)


@pytest.mark.parametrize("name", ["DWA", "DWA-noplan"])
def test_dwa_at_its_cap_is_a_recorded_failure(name):
    r = run(name, "M1", 0, settings={"max_iterations": 5})
    assert r.status == "ok" and not r.success and r.iterations == 5
    assert r.info["stop_reason"] == "iteration_cap" and len(r.path) == 6


def test_dwa_noplan_without_admissible_velocity_is_a_recorded_failure():
    # the start sits in a slot 0.06 wide between two long walls: every point
    # the robot can reach in one step is within the 0.05 margin of a wall
    walls = (Rectangle((0.0, 0.08), 6.0, 0.1), Rectangle((0.0, -0.08), 6.0, 0.1))
    m = Map("NA", "narrow_passage", (0.0, 0.0), (0.0, 5.0), walls, BOUNDS)
    r = run("DWA-noplan", m, 0)
    assert r.status == "ok" and not r.success
    assert r.info["stop_reason"] == "no_admissible_velocity"
    assert r.iterations == 0 and len(r.path) == 1 and own_violation(r, m) == 0.0


def test_dwa_noplan_is_registered_and_stops_at_the_first_obstacle_where_dwa_follows_its_plan():
    assert get_planner("DWA-noplan").family == "classical" and "DWA-noplan" in planner_names("classical")
    # M2: one circle on the start-goal line
    lone, planned = run("DWA-noplan", "M2", 0), run("DWA", "M2", 0)
    assert not lone.success and planned.success and planned.violation == 0.0
    assert planned.info["stop_reason"] == "goal" and np.allclose(planned.path[-1], get_map("M2").goal)


def test_dwa_paths_are_collision_free_on_all_maps():
    from baselines.classical.dwa import STOP_REASONS
    reached = 0
    for mid in map_ids():
        r = run("DWA", mid, 0)
        assert r.status == "ok", (mid, r.error)
        assert own_violation(r, mid) == 0.0, mid
        assert r.info["stop_reason"] in STOP_REASONS and r.success == (r.info["stop_reason"] == "goal")
        steps = np.linalg.norm(np.diff(r.path, axis=0), axis=1)
        assert (steps <= 0.1 + 1e-9).all(), mid  # v_max dt
        reached += r.success
    assert reached >= 40


def _corridor_map(width):
    """Start and goal on either side of a wall with one gap of the given width at x = 0."""
    half = width / 2
    walls = (Rectangle((-5.0 - half, 0.0), 10.0, 0.4), Rectangle((5.0 + half, 0.0), 10.0, 0.4))
    return Map(f"gap{width}", "narrow_passage", (0.0, -3.0), (0.0, 3.0), walls, BOUNDS)


def test_dwa_passes_a_gap_wider_than_its_diameter_and_not_a_narrower_one():
    wide, narrow = _corridor_map(1.0), _corridor_map(0.5)  # robot radius 0.3: diameter 0.6
    r = run("DWA", wide, 0)
    assert r.success and own_violation(r, wide) == 0.0
    q = run("DWA", narrow, 0)
    assert not q.success and q.status == "ok" and own_violation(q, narrow) == 0.0
    # the inflated global grid has no plan through the gap, or the local planner finds no valid trajectory
    assert q.info["stop_reason"] in ("no_global_plan", "no_valid_trajectory")
    # a smaller robot fits through the same gap
    assert run("DWA", narrow, 0, settings={"robot_radius": 0.15, "plan_clearance": 0.15}).success


def test_dwa_rejects_a_radius_that_cannot_guarantee_collision_free_steps():
    from rp2b.planner import SettingsError
    with pytest.raises(SettingsError, match="robot_radius"):
        run("DWA", "M2", 0, settings={"robot_radius": 0.04})


def test_dwa_wavefront_is_the_4_connected_cell_distance_around_obstacles():
    from baselines.classical._dwa_local import wavefront
    obstacle = np.zeros((7, 9), dtype=bool)
    obstacle[1:6, 4] = True  # a wall at column 4, open at rows 0 and 6
    d = wavefront(obstacle, 0, 0, 9, 7, np.array([[0, 3]], dtype=np.int64))
    assert d[3, 0] == 0 and d[3, 3] == 3
    # around the wall through row 0: (0,3) -> (0,0) 3 steps, -> (8,0) 8 steps, -> (8,3) 3 steps
    assert d[3, 8] == 14 and d[0, 4] == 7
    assert (d[1:6, 4] == -1).all()
    # a window: the same distances, shifted
    w = wavefront(obstacle, 2, 0, 7, 7, np.array([[2, 3]], dtype=np.int64))
    assert w[3, 0] == 0 and w[3, 6] == 12


def test_dwa_is_deterministic():
    a, b = run("DWA", "M16", 0), run("DWA", "M16", 5)
    assert np.array_equal(a.path, b.path) and a.cost == b.cost


def test_apf_random_walk_escapes_the_local_minimum_of_m2_and_is_seeded():
    # M2: the circle sits on the start-goal line; the deterministic field stops in front of it
    assert not run("APF", "M2", 0).success
    a = run("APF", "M2", 1, settings={"random_walks": 5})
    assert a.success and a.violation == 0.0 and a.info["random_walks"] >= 1
    b = run("APF", "M2", 1, settings={"random_walks": 5})
    assert np.array_equal(a.path, b.path)
    c = run("APF", "M2", 2, settings={"random_walks": 5})
    assert not np.array_equal(a.path, c.path)
    # walk steps have the walk length, descent steps the field step
    steps = np.linalg.norm(np.diff(a.path, axis=0), axis=1)
    assert steps.max() <= 0.05 + 1e-12 and np.isclose(steps, 0.05).sum() >= 1


def test_apf_random_walks_are_bounded_by_their_number():
    m = Map("LM", "single_obstacle", (0.0, -5.0), (0.0, 5.0), (Rectangle((0.0, 0.0), 19.0, 1.0),), BOUNDS)
    r = run("APF", m, 0, settings={"random_walks": 3, "walk_steps": 50})
    assert not r.success and r.info["random_walks"] == 3 and own_violation(r, m) == 0.0


@pytest.mark.parametrize("name", ["RRT", "RRT*"])
def test_simplified_sampling_paths_are_shorter_with_fewer_waypoints(name):
    for mid in ("M16", "M40", "M47"):
        raw = run(name, mid, 7, settings={"simplify": False})
        simple = run(name, mid, 7)  # the default simplifies
        assert simple.settings["simplify"] and simple.info["simplified"]
        assert raw.success and simple.success and simple.violation == 0.0
        assert simple.n_waypoints < raw.n_waypoints
        assert simple.length <= raw.length + 1e-9
        # the same tree: simplification starts from the raw path
        assert simple.info["tree_path_states"] == raw.info["tree_path_states"]


def test_grid_search_cell_costs_steer_the_path_and_unit_costs_change_nothing():
    from baselines.classical._gridsearch import grid_search
    free = np.ones((21, 21), dtype=bool)
    cost = np.ones((21, 21))
    cost[3:, 10] = 50.0  # an expensive (not blocked) column, cheap only in rows 0-2
    plain = grid_search(free, 0, 10, 20, 10, 0.15, 1.0, 10 ** 6, np.ones((21, 21)))
    cells, reached, _ = plain
    assert reached and len(cells) == 21 and (cells[:, 1] == 10).all()  # the straight row
    weighted, reached, _ = grid_search(free, 0, 10, 20, 10, 0.15, 1.0, 10 ** 6, cost)
    assert reached and (cost[weighted[:, 1], weighted[:, 0]] == 1.0).all()  # round the expensive cells
    # search_grid without costs is the unit-cost search
    g = rasterize(get_map("M45"), 0.15)
    from baselines.classical._gridsearch import search_grid
    a = search_grid(g, get_map("M45").start, get_map("M45").goal, 1.0, 10 ** 6)
    b = search_grid(g, get_map("M45").start, get_map("M45").goal, 1.0, 10 ** 6, np.ones(g.shape))
    assert np.array_equal(a.cells, b.cells) and a.expansions == b.expansions


def test_dwa_any_point_cell_test_blocks_only_cells_no_pose_of_which_clears_the_radius():
    from baselines.classical._dwa_local import clearance_grid
    from baselines.classical._geometry import clearance, obstacle_arrays
    from baselines.classical.dwa import blocked_below
    m = get_map("M47")
    circles, rects = obstacle_arrays(m)
    res, r = 0.05, 0.3
    x0, y0, nx, ny = -1.8, -0.8, 16, 16  # the diagonal gap between (-1.5, -0.05) and (-1.05, -0.5)
    clear = clearance_grid(circles, rects, x0, y0, res, nx, ny)
    assert blocked_below(r, res, "centre") == r and blocked_below(r, res, "any_point") == pytest.approx(r - res / 2 ** 0.5)
    rng = np.random.default_rng(0)
    blocked = np.argwhere(clear < blocked_below(r, res, "any_point"))
    assert len(blocked) > 0
    for j, i in blocked:
        for u, v in rng.random((20, 2)):
            assert clearance(x0 + (i + u) * res, y0 + (j + v) * res, circles, rects) < r
    # the centre test closes cells that hold poses clearing the radius (the gap's clearance is 0.318)
    assert (clear < blocked_below(r, res, "centre")).sum() > len(blocked)


def test_dwa_passes_m47s_gap_that_the_centre_test_on_the_015_grid_closes():
    r = run("DWA", "M47", 0)
    assert r.success and own_violation(r, "M47") == 0.0
    old = run("DWA", "M47", 0, settings={"plan_resolution": 0.15, "cell_test": "centre", "plan_to_inflated_goal": True})
    assert not old.success and old.info["stop_reason"] == "no_global_plan"


def test_dwa_makes_no_plan_to_a_goal_inside_its_inflation_unless_told_to():
    # the goal lies 0.25 below a wall, inside the robot's 0.3
    m = Map("G25", "narrow_passage", (0.0, -3.0), (0.0, 3.0), (Rectangle((0.0, 3.5), 4.0, 0.5),), BOUNDS)
    r = run("DWA", m, 0)
    assert not r.success and r.info["stop_reason"] == "no_global_plan" and r.iterations == 0
    told = run("DWA", m, 0, settings={"plan_to_inflated_goal": True})
    assert told.info["stop_reason"] != "no_global_plan" and own_violation(told, m) == 0.0


def test_dwa_local_plan_stays_inside_the_window_on_an_axis_aligned_plan():
    # a straight plan along x = 0 puts a plan point exactly half a window ahead, in the first cell beyond it
    m = Map("AX", "simple", (0.0, -3.0), (0.0, 2.0), (Rectangle((0.0, 3.5), 4.0, 0.5),), BOUNDS)
    r = run("DWA", m, 0)
    assert r.success and r.info["stop_reason"] == "goal" and own_violation(r, m) == 0.0


def test_dwa_coarse_plan_is_the_earlier_default_bit_for_bit():
    """DWA-coarse-plan (the 0.15 grid plan, cell-centre test, unweighted cells, plans to an
    inflated goal) reproduces the records of the implementation before the move_base-like
    global costmap became the default (tests/data/dwa_coarse_plan_records.json)."""
    recs = json.loads((Path(__file__).parent / "data" / "dwa_coarse_plan_records.json").read_text())
    assert get_planner("DWA-coarse-plan").family == "classical"
    for m, want in recs.items():
        r = run("DWA-coarse-plan", m, 0)
        got = {"cost": r.cost, "success": r.success, "status": r.status, "n_path_points": r.n_path_points,
               "path": [list(map(float, q)) for q in r.path], "stop_reason": r.info.get("stop_reason")}
        assert got == want, m


@pytest.mark.parametrize("name", ["RRT", "RRT*"])
def test_each_simplification_step_alone_keeps_the_path_exact_and_lies_between_raw_and_full(name):
    """The ``simplifier`` readings (baselines/classical/readings.py): one step of OMPL's
    simplifySolution, every new motion checked exactly; from the same tree as the raw path."""
    for mid in ("M7", "M40"):
        raw = run(name, mid, 3, settings={"simplify": False})
        full = run(name, mid, 3)
        for step in ("rope_shortcut", "partial_shortcut", "reduce_vertices"):
            r = run(name, mid, 3, settings={"simplifier": step})
            assert r.success and r.violation == 0.0 and np.array_equal(r.path[-1], get_map(mid).goal)
            assert r.info["tree_path_states"] == raw.info["tree_path_states"]
            assert r.length <= raw.length + 1e-9 and r.n_waypoints < raw.n_waypoints
            again = run(name, mid, 3, settings={"simplifier": step})
            assert np.array_equal(r.path, again.path)
        # the shortcut steps alone keep more vertices than the whole simplification
        assert run(name, mid, 3, settings={"simplifier": "rope_shortcut"}).n_waypoints > full.n_waypoints
    with pytest.raises(Exception, match="simplifier"):
        get_planner(name)(simplifier="smooth")


def test_a_star_heuristics_admissible_ones_give_the_shortest_path_the_others_not_shorter():
    for mid in ("M22", "M35", "M41"):
        best = run("Dijkstra", mid, 0)
        for settings in ({}, {"heuristic": "octile"}):
            r = run("A*", mid, 0, settings=settings)
            assert r.success and math.isclose(r.length, best.length, rel_tol=1e-12)
        for settings in ({"heuristic": "manhattan"}, {"heuristic_weight": 2.0}):
            r = run("A*", mid, 0, settings=settings)
            assert r.success and r.violation == 0.0 and r.length >= best.length - 1e-9
    # weighted A* expands fewer cells than A*
    assert run("A*", "M35", 0, settings={"heuristic_weight": 2.0}).iterations < run("A*", "M35", 0).iterations
    with pytest.raises(Exception, match="heuristic"):
        get_planner("A*")(heuristic="chebyshev")
