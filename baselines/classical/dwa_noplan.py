"""Dynamic window approach without a global plan (Fox, Burgard and Thrun 1997), "DWA-noplan".

The plan-less DWA that was the project's "DWA" before the plan-following one
(:mod:`.dwa`, the registered "DWA"): a planner of its own (it shares the
local controller's Table 1 numbers, not its control loop), kept by name only
(``studies = ()``) so its results stay reproducible. It steers towards the goal itself, so it stops in
front of the first obstacle on the start-goal line (docs/classical.md).

Fox, Burgard and Thrun (1997), "The dynamic window approach to collision
avoidance", IEEE Robotics & Automation Magazine 4(1):23-33. A unicycle
robot (x, y, theta, v, omega), a point, starts at the map's start facing
the goal at rest. Every control step (dt = 0.1 s):

1. the dynamic window: the velocities (v, omega) reachable within dt under
   the acceleration limits, intersected with v in [-0.5, 1] and omega in
   [-pi/4, pi/4] (Table 1), sampled on the lattices v = 0.01 k and
   omega = 0.1 k (Table 1's resolutions);
2. each sample's trajectory over the prediction horizon (constant (v, omega),
   Euler steps of dt), all samples at once with numpy;
3. admissible samples (Fox et al. Sect. 4.1): the first step is clear and
   the robot can stop before the first predicted collision,
   |v| <= sqrt(2 dist(v, omega) a_v), with dist the distance travelled to
   the last clear point (or the horizon's length when all of it is clear). A predicted point is clear when its distance to
   every obstacle exceeds ``margin``; with margin = v_max dt / 2 every
   executed straight step between two clear points is exactly collision
   free (each point of a step of length <= v_max dt lies within margin of
   an end);
4. the objective G = alpha heading + beta dist + gamma velocity (Fox et al.
   Eq. 7): heading = 1 - |angle between the final heading and the bearing
   of the goal| / pi at the end of the horizon; dist = Fox's distance to the
   first obstacle on the trajectory (the arc length travelled up to the
   first blocked point, ``clearance_cap`` when the horizon is free), scaled
   by the cap; velocity = v / v_max. ``normalise=True`` scales each term to
   [0, 1] over the admissible samples instead (Fox et al.); the weights and
   the scaling are our choice (docs/classical.md);
5. the best sample's first step is executed; a robot at rest that would
   stay at rest turns in place as fast as the window allows instead
   (recovery rotation).

The run ends at the goal (within ``goal_tolerance``; the goal itself is the
last point), with no admissible velocity (failure), or after 1000 steps
(failure). Deterministic (the generator is not used).
"""
from __future__ import annotations

import math

import numpy as np

from rp2b.planner import Planner, PolylinePlan
from rp2b.problem import Problem
from rp2b.registry import register

from ._dwa_local import TABLE1, lattice
from ._geometry import obstacle_arrays, segment_free


def _min_distance(X: np.ndarray, Y: np.ndarray, circles: np.ndarray, rects: np.ndarray) -> np.ndarray:
    """Smallest distance from each point (X, Y arrays) to an obstacle (0 inside); +inf without obstacles."""
    D = np.full(X.shape, np.inf)
    if len(circles):
        dc = np.hypot(X[..., None] - circles[:, 0], Y[..., None] - circles[:, 1]) - circles[:, 2]
        D = np.minimum(D, dc.min(axis=-1))
    if len(rects):
        dx = np.maximum(np.maximum(rects[:, 0] - X[..., None], X[..., None] - rects[:, 1]), 0.0)
        dy = np.maximum(np.maximum(rects[:, 2] - Y[..., None], Y[..., None] - rects[:, 3]), 0.0)
        D = np.minimum(D, np.hypot(dx, dy).min(axis=-1))
    return np.maximum(D, 0.0)


def _normalise(t: np.ndarray) -> np.ndarray:
    lo, hi = t.min(), t.max()
    return (t - lo) / (hi - lo) if hi > lo else np.zeros_like(t)


@register
class DWANoPlan(Planner):
    name = "DWA-noplan"
    family = "classical"
    studies = ()                    # by name only: no suite compares it
    kind = "polyline"
    reference = ("Fox, Burgard & Thrun 1997 (IEEE RAM 4:23); Kong & Cheng 2023; Chang et al. 2021; "
                 "Reda et al. 2025, Table 1")
    choices = {"clearance_term": ("arc", "min_distance")}
    defaults = {
        **TABLE1,                   # Table 1 velocity limits, resolutions and dt
        # open in the paper, our choices (docs/classical.md)
        "accel_v": 1.0,             # m/s^2: window +-0.1 m/s, 21 speeds
        "accel_omega": 5.0,         # rad/s^2: window +-0.5 rad/s, up to 11 turn rates
        "predict_time": 3.0,        # s: prediction horizon (30 steps)
        "heading_weight": 0.5,      # alpha (Fox et al. 1997 used 2 with normalise=True; see docs)
        "clearance_weight": 0.5,    # beta (Fox: 0.2)
        "velocity_weight": 1.0,     # gamma (Fox: 0.2)
        "clearance_cap": 3.0,       # m: dist of a trajectory free over the horizon (v_max * predict_time)
        "margin": 0.05,             # m: a point is clear beyond this distance (v_max * dt / 2)
        "goal_tolerance": 0.1,      # m: the goal is reached within this distance
        "clearance_term": "arc",    # "arc" (Fox's dist) or "min_distance"
        "normalise": False,         # True: min-max normalise the terms over the window (Fox et al.)
        "stuck_speed": 1e-3,        # m/s: at rest choosing rest -> turn in place (recovery)
    }

    def solve(self, problem: Problem, rng: np.random.Generator) -> PolylinePlan:
        m = problem.map
        s = self.settings
        circles, rects = obstacle_arrays(m)
        dt = s["dt"]
        H = max(int(round(s["predict_time"] / dt)), 1)
        b = m.bounds
        gx, gy = m.goal
        x, y = m.start
        th = math.atan2(gy - y, gx - x)
        v = w = 0.0
        pts = [(x, y)]
        reason = "iteration_cap"
        reached = False
        steps = 0
        kk = np.arange(H)
        n_adm = []
        recoveries = 0
        while steps < s["max_iterations"]:
            if math.hypot(gx - x, gy - y) <= s["goal_tolerance"]:
                if segment_free(x, y, gx, gy, circles, rects):
                    pts.append((gx, gy))
                    reached, reason = True, "goal"
                else:
                    reason = "goal_blocked"
                break
            vs = lattice(max(s["v_min"], v - s["accel_v"] * dt), min(s["v_max"], v + s["accel_v"] * dt),
                          s["v_resolution"])
            ws = lattice(max(-s["omega_max"], w - s["accel_omega"] * dt),
                          min(s["omega_max"], w + s["accel_omega"] * dt), s["omega_resolution"])
            V, W = (a.ravel() for a in np.meshgrid(vs, ws, indexing="ij"))
            # trajectories: heading theta_k = th + W k dt drives step k
            TH = th + W[:, None] * (kk[None, :] * dt)
            X = x + np.cumsum(V[:, None] * np.cos(TH) * dt, axis=1)
            Y = y + np.cumsum(V[:, None] * np.sin(TH) * dt, axis=1)
            D = _min_distance(X, Y, circles, rects)
            inside = (X >= b.xmin) & (X <= b.xmax) & (Y >= b.ymin) & (Y <= b.ymax)
            blocked = (D <= s["margin"]) | ~inside
            hit = blocked.any(axis=1)
            first = np.where(hit, blocked.argmax(axis=1), H)  # index of the first blocked point
            # Fox's dist(v, omega): length of the arc up to the obstacle, a large constant when free
            dist = np.where(hit, np.abs(V) * first * dt, s["clearance_cap"])
            adm = (first > 0) & (np.abs(V) <= np.sqrt(2.0 * dist * s["accel_v"]))
            n_adm.append(int(adm.sum()))
            if not adm.any():
                reason = "no_admissible_velocity"
                break
            ex, ey = gx - X[:, -1], gy - Y[:, -1]
            th_end = TH[:, -1] + W * dt
            ang = np.abs((np.arctan2(ey, ex) - th_end + np.pi) % (2 * np.pi) - np.pi)
            heading = 1.0 - ang / np.pi
            if s["clearance_term"] == "arc":  # Fox's dist: arc length to the first obstacle
                clear = np.minimum(dist, s["clearance_cap"])
            else:  # the trajectory's smallest distance to an obstacle
                clear = np.minimum(D.min(axis=1), s["clearance_cap"])
            idx = np.flatnonzero(adm)
            if s["normalise"]:  # Fox et al.: each term scaled to [0, 1] over the admissible samples
                G = (s["heading_weight"] * _normalise(heading[idx]) + s["clearance_weight"] * _normalise(clear[idx])
                     + s["velocity_weight"] * _normalise(V[idx]))
            else:  # fixed scales: heading in [0, 1], dist / cap, v / v_max
                G = (s["heading_weight"] * heading[idx] + s["clearance_weight"] * clear[idx] / s["clearance_cap"]
                     + s["velocity_weight"] * V[idx] / s["v_max"])
            j = idx[int(np.argmax(G))]
            if abs(V[j]) < s["stuck_speed"] and abs(v) < s["stuck_speed"]:
                # at rest and choosing to stay: turn in place as fast as the window allows
                still = idx[np.abs(V[idx]) < s["stuck_speed"]]
                j = still[int(np.argmax(np.abs(W[still]) + 1e-9 * W[still]))]
                recoveries += 1
            v, w = float(V[j]), float(W[j])
            nx_, ny_ = float(X[j, 0]), float(Y[j, 0])
            if not segment_free(x, y, nx_, ny_, circles, rects):  # cannot happen with margin >= v_max dt / 2
                reason = "collision"
                break
            x, y, th = nx_, ny_, th + w * dt
            pts.append((x, y))
            steps += 1
        self.iterations = steps
        info = {"stop_reason": reason, "horizon_steps": H,
                "min_admissible": int(min(n_adm)) if n_adm else 0, "recoveries": recoveries,
                "final_goal_distance": float(math.hypot(gx - pts[-1][0], gy - pts[-1][1]))}
        self.info.update(info)
        return PolylinePlan(np.array(pts, dtype=float), reached, steps, info)
