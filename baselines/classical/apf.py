"""Artificial potential field, improved form (Yao et al. 2020; paper Table 1).

Khatib (1986) potential fields with the repulsive potential scaled by the
distance to the goal, the form that Yao et al. (2020), "Path planning method
with improved artificial potential field - a reinforcement learning
perspective", IEEE Access 8:135513, Sect. II, start from (after Ge and Cui
2000, Autonomous Robots 9:207) to remove the goal-unreachable problem:

- attraction U_att = 1/2 k_att rho_g^2, so F_att = k_att (q_g - q), of
  magnitude k_att * rho_g (rho_g the distance to the goal);
- repulsion of each obstacle within the influence range rho <= rho0
  (rho the distance from q to the obstacle's boundary):
  U_rep = 1/2 k_rep (1/rho - 1/rho0)^2 rho_g^n, whose negative gradient is
  F_rep1 = k_rep (1/rho - 1/rho0) rho_g^n / rho^2 (away from the obstacle)
  plus F_rep2 = n/2 k_rep (1/rho - 1/rho0)^2 rho_g^(n-1) (towards the goal).

The path follows the total force with a fixed step: q <- q + dt F/|F|
(dt = 0.005, Table 1). It ends
- at the goal (success) when the goal is within one step (the goal itself is
  the last point);
- in a local minimum: |F| below ``force_tol``, or the best goal distance
  has not improved by ``progress_tol`` within ``progress_window`` steps;
- in an oscillation: the path comes back within ``revisit_radius`` of one of
  its points between ``revisit_lag`` and ``revisit_window`` steps old,
  ``revisit_limit`` times;
- in a collision: the next step would enter or cross an obstacle (exact
  segment test); the path stops before it;
- when the next step would leave the map bounds;
- at the cap of 50000 steps.
Every ending but the first is a recorded failure with the partial path.
Without random walks (the default) the planner is deterministic (the generator
is not used); with ``random_walks`` > 0 a local minimum starts a random walk
(Barraquand & Latombe 1991, IJRR 10(6):628), seeded from the run's generator.
"""
from __future__ import annotations

import math

import numpy as np

from rp2b.compiled import njit
from rp2b.planner import Planner, PolylinePlan
from rp2b.problem import Problem
from rp2b.registry import register

from ._geometry import bounds_array, clearance_gradient, obstacle_arrays, segment_free

STOP_REASONS = ("goal", "iteration_cap", "local_minimum", "oscillation", "collision", "left_map")


@njit
def apf_force(x, y, gx, gy, circles, rects, k_att, k_rep, rho0, n, d, ux, uy):
    """Total force (Fx, Fy) at (x, y); d, ux, uy are scratch arrays (one per obstacle)."""
    ex = gx - x
    ey = gy - y
    rg = math.sqrt(ex * ex + ey * ey)
    fx = k_att * ex
    fy = k_att * ey
    if rg > 0.0:
        tx = ex / rg
        ty = ey / rg
    else:
        tx = 0.0
        ty = 0.0
    clearance_gradient(x, y, circles, rects, d, ux, uy)
    for i in range(d.shape[0]):
        rho = d[i]
        if rho <= rho0:
            rho = max(rho, 1e-9)
            a = 1.0 / rho - 1.0 / rho0
            f1 = k_rep * a * rg ** n / (rho * rho)
            f2 = 0.5 * n * k_rep * a * a * rg ** (n - 1.0)
            fx += f1 * ux[i] + f2 * tx
            fy += f1 * uy[i] + f2 * ty
    return fx, fy


@njit
def _walk(pts, k, it, x, y, circles, rects, bounds, walk_steps, walk_step, max_iter):
    """A random walk of ``walk_steps`` collision-free steps from (x, y), appended to pts."""
    for _ in range(walk_steps):
        if it >= max_iter:
            break
        for _try in range(20):
            a = 2.0 * math.pi * np.random.random()
            nx_ = x + walk_step * math.cos(a)
            ny_ = y + walk_step * math.sin(a)
            if bounds[0] <= nx_ <= bounds[1] and bounds[2] <= ny_ <= bounds[3] \
                    and segment_free(x, y, nx_, ny_, circles, rects):
                x, y = nx_, ny_
                pts[k, 0] = x
                pts[k, 1] = y
                k += 1
                break
        it += 1
    return k, it, x, y


@njit
def apf_run(sx, sy, gx, gy, circles, rects, bounds, step, k_att, k_rep, rho0, n, max_iter,
            force_tol, progress_window, progress_tol, revisit_radius, revisit_lag, revisit_window, revisit_limit,
            max_walks=0, walk_steps=0, walk_step=0.0, seed=0):
    """Follow the field from (sx, sy). Returns (points (k, 2), status, steps, walks)
    with status an index into STOP_REASONS.

    With ``max_walks`` > 0, a local minimum or an oscillation starts a random
    walk instead of ending the run (Barraquand & Latombe 1991): ``walk_steps``
    steps of length ``walk_step`` in uniformly random directions (a step that
    would collide or leave the map is drawn again, up to 20 times, else
    skipped), then the descent resumes; the run fails at the next local
    minimum after ``max_walks`` walks. Walk steps count as iterations. The
    walk directions come from numba's generator seeded with ``seed``."""
    if max_walks > 0:
        np.random.seed(seed)
    walks = 0
    nob = circles.shape[0] + rects.shape[0]
    d = np.empty(nob)
    ux = np.empty(nob)
    uy = np.empty(nob)
    pts = np.empty((max_iter + 2 + max_walks * walk_steps, 2))
    pts[0, 0] = sx
    pts[0, 1] = sy
    k = 1
    x, y = sx, sy
    best = math.sqrt((gx - x) ** 2 + (gy - y) ** 2)
    best_at = 0
    revisits = 0
    status = 1
    rr2 = revisit_radius * revisit_radius
    it = 0
    while it < max_iter:
        rg = math.sqrt((gx - x) ** 2 + (gy - y) ** 2)
        if rg <= step:
            if not segment_free(x, y, gx, gy, circles, rects):
                status = 4
                break
            pts[k, 0] = gx
            pts[k, 1] = gy
            k += 1
            it += 1
            status = 0
            break
        fx, fy = apf_force(x, y, gx, gy, circles, rects, k_att, k_rep, rho0, n, d, ux, uy)
        fn = math.sqrt(fx * fx + fy * fy)
        stuck = 0                       # 2: local minimum, 3: oscillation (STOP_REASONS)
        if fn < force_tol:
            stuck = 2
        else:
            nx_ = x + step * fx / fn
            ny_ = y + step * fy / fn
            if not segment_free(x, y, nx_, ny_, circles, rects):
                status = 4
                break
            if nx_ < bounds[0] or nx_ > bounds[1] or ny_ < bounds[2] or ny_ > bounds[3]:
                status = 5
                break
            x, y = nx_, ny_
            pts[k, 0] = x
            pts[k, 1] = y
            it += 1
            # oscillation: coming back to a point visited a while ago
            lo = max(0, k - revisit_window)
            hi = k - revisit_lag
            for j in range(lo, hi):
                if (pts[j, 0] - x) ** 2 + (pts[j, 1] - y) ** 2 <= rr2:
                    revisits += 1
                    break
            k += 1
            if revisits >= revisit_limit:
                stuck = 3
            else:
                # local minimum: no progress towards the goal over a window
                rg = math.sqrt((gx - x) ** 2 + (gy - y) ** 2)
                if rg < best - progress_tol:
                    best = rg
                    best_at = it
                elif it - best_at >= progress_window:
                    stuck = 2
        if stuck:
            if walks < max_walks:       # escape by a random walk, then descend again
                k, it, x, y = _walk(pts, k, it, x, y, circles, rects, bounds, walk_steps, walk_step, max_iter)
                walks += 1
                best = math.sqrt((gx - x) ** 2 + (gy - y) ** 2)
                best_at = it
                revisits = 0
                continue
            status = stuck
            break
    return pts[:k].copy(), status, it, walks


@register
class APF(Planner):
    name = "APF"
    family = "classical"
    kind = "polyline"
    reference = ("Yao et al. 2020 (IEEE Access 8:135513), improved APF after Ge & Cui 2000; "
                 "Khatib 1986; Reda et al. 2025, Table 1")
    defaults = {
        "step": 0.005,            # step size dt (Table 1)
        "k_att": 1.0,             # attractive coefficient (Table 1)
        "k_rep": 20.0,            # repulsive coefficient (Table 1)
        "rho0": 3.0,              # influence range of the repulsion (Table 1)
        "goal_exponent": 2.0,     # n of the goal-distance factor rho_g^n (Ge & Cui 2000; open, our choice)
        "max_iterations": 50000,  # steps (Section 7 trial runs)
        "force_tol": 1e-9,        # |F| below this: local minimum
        "progress_window": 2000,  # steps (10 length units) allowed without getting closer to the goal
        "progress_tol": 0.005,    # "closer" means by at least one step
        "revisit_radius": 0.0025,  # half a step
        "revisit_lag": 10,        # a point must be this many steps old to count as a revisit
        "revisit_window": 500,    # ... and at most this old
        "revisit_limit": 20,      # revisits that make an oscillation
        # randomized escape from local minima (Barraquand & Latombe 1991), off by default (docs/classical.md)
        "random_walks": 0,        # walks allowed per run (0: deterministic APF, a local minimum ends the run)
        "walk_steps": 200,        # steps per walk
        "walk_step": 0.05,        # m: length of a walk step
    }

    def solve(self, problem: Problem, rng: np.random.Generator) -> PolylinePlan:
        m = problem.map
        s = self.settings
        circles, rects = obstacle_arrays(m)
        bounds = bounds_array(m)
        pts, status, steps, walks = apf_run(float(m.start[0]), float(m.start[1]), float(m.goal[0]), float(m.goal[1]),
                                     circles, rects, bounds, s["step"], s["k_att"], s["k_rep"], s["rho0"],
                                     s["goal_exponent"], s["max_iterations"], s["force_tol"],
                                     s["progress_window"], s["progress_tol"], s["revisit_radius"],
                                     s["revisit_lag"], s["revisit_window"], s["revisit_limit"],
                                     s["random_walks"], s["walk_steps"], s["walk_step"],
                                     int(rng.integers(0, 2**31 - 1)) if s["random_walks"] > 0 else 0)
        self.iterations = int(steps)
        reason = STOP_REASONS[status]
        last = pts[-1]
        info = {"stop_reason": reason, "random_walks": int(walks),
                "final_goal_distance": float(math.hypot(m.goal[0] - last[0], m.goal[1] - last[1]))}
        self.info.update(info)
        return PolylinePlan(pts, status == 0, int(steps), info)
