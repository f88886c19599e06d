"""Compiled parts of the plan-following DWA (:mod:`.dwa`).

The local planner of ROS's ``dwa_local_planner`` (base_local_planner's
``MapGridCostFunction`` and ``ObstacleCostFunction``) works on a rolling
window of the costmap around the robot:

- :func:`clearance_grid`: the exact distance from every cell centre of a
  grid to the nearest obstacle (the costmap, before inflation);
- :func:`wavefront`: the distance, in cells, from a set of target cells to
  every cell of the window, propagated through the 4 neighbours of each
  cell and never through an obstacle cell (a cell that cannot hold the
  robot's centre, by the caller's test), as ``MapGrid::computeTargetDistance``
  does; cells it cannot reach and obstacle cells are -1;
- :func:`score_samples`: simulates every velocity sample over the horizon
  and scores it with the critics of ``DWAPlanner`` (obstacle, path
  distance, goal distance, alignment and goal-front of the forward point,
  oscillation); a rejected sample scores negative (the code says why).

All distances are exact point-to-shape distances
(:func:`._geometry.clearance`), so a trajectory point is rejected exactly
when it is closer than the inscribed radius to an obstacle; which cells
the wavefronts treat as obstacles is the caller's choice (:mod:`.dwa`,
``cell_test``).
"""
from __future__ import annotations

import math

import numpy as np

from rp2b.compiled import njit

from ._geometry import clearance

__all__ = ["clearance_grid", "wavefront", "score_samples", "REJECT", "TABLE1", "lattice"]

#: DWA's settings in the paper's Table 1 (both DWA planners), and the control-step cap
TABLE1 = {
    "v_max": 1.0,               # m/s (Table 1)
    "v_min": -0.5,              # m/s (Table 1)
    "v_resolution": 0.01,       # (Table 1)
    "omega_max": math.pi / 4,   # rad/s (Table 1); omega_min = -omega_max
    "omega_resolution": 0.1,    # (Table 1)
    "dt": 0.1,                  # s: control period and simulation step (Table 1)
    "max_iterations": 1000,     # control steps (Section 7 trial runs)
}

def lattice(lo: float, hi: float, res: float) -> np.ndarray:
    """The multiples of ``res`` in [lo, hi] (a velocity window's samples; 1e-9 absorbs rounding)."""
    k0 = math.ceil(lo / res - 1e-9)
    k1 = math.floor(hi / res + 1e-9)
    return np.arange(k0, k1 + 1) * res


#: score of a rejected trajectory
REJECT = -1.0


@njit
def clearance_grid(circles, rects, x0, y0, res, nx, ny):
    """(ny, nx) distances from the cell centres (x0 + (i + 0.5) res, y0 + (j + 0.5) res) to the nearest obstacle."""
    out = np.empty((ny, nx))
    for j in range(ny):
        cy = y0 + (j + 0.5) * res
        for i in range(nx):
            out[j, i] = clearance(x0 + (i + 0.5) * res, cy, circles, rects)
    return out


@njit
def wavefront(obstacle, i0, j0, nxw, nyw, targets):
    """Cell distance from the target cells over the window [i0, i0 + nxw) x [j0, j0 + nyw) of ``obstacle``.

    ``targets`` (k, 2) int64 rows (i, j) of global cells; those inside the
    window are the sources (distance 0) even when they are obstacle cells
    (a plan can touch the inflated zone); propagation is to the 4
    neighbours, +1 per step, first visit wins (a breadth-first wavefront),
    and stops at obstacle cells. Returns (nyw, nxw) int32, -1 where
    unreachable or obstacle.
    """
    dist = np.full((nyw, nxw), -1, dtype=np.int32)
    qi = np.empty(nxw * nyw, dtype=np.int64)
    qj = np.empty(nxw * nyw, dtype=np.int64)
    head = 0
    tail = 0
    for t in range(targets.shape[0]):
        li = targets[t, 0] - i0
        lj = targets[t, 1] - j0
        if 0 <= li < nxw and 0 <= lj < nyw and dist[lj, li] < 0:
            dist[lj, li] = 0
            qi[tail] = li
            qj[tail] = lj
            tail += 1
    seen = np.zeros((nyw, nxw), dtype=np.bool_)
    for t in range(tail):
        seen[qj[t], qi[t]] = True
    while head < tail:
        ci = qi[head]
        cj = qj[head]
        head += 1
        d = dist[cj, ci] + 1
        for k in range(4):
            ni = ci + (1 if k == 0 else (-1 if k == 1 else 0))
            nj = cj + (1 if k == 2 else (-1 if k == 3 else 0))
            if ni < 0 or ni >= nxw or nj < 0 or nj >= nyw or seen[nj, ni]:
                continue
            seen[nj, ni] = True
            if obstacle[j0 + nj, i0 + ni]:
                continue  # obstacle cells stay -1 and are not expanded
            dist[nj, ni] = d
            qi[tail] = ni
            qj[tail] = nj
            tail += 1
    return dist


@njit(inline="always")
def _lookup(grid, x, y, gx0, gy0, res, i0, j0):
    i = int(math.floor((x - gx0) / res)) - i0
    j = int(math.floor((y - gy0) / res)) - j0
    if i < 0 or j < 0 or j >= grid.shape[0] or i >= grid.shape[1]:
        return -1
    return grid[j, i]


@njit
def score_samples(x, y, th, V, W, horizon, dt, circles, rects, bounds, inscribed, inflation, cost_scaling,
                  path_grid, goal_grid, front_grid, gx0, gy0, res, i0, j0, forward_point,
                  path_scale, goal_scale, occ_scale, align_scale, osc_flags):
    """Score of every sample (V[s], W[s]); negative for a rejected one: -1 collision (or leaving the
    map), -2 endpoint on an obstacle or unreachable cell of the path or goal wavefront, -3 the same for the
    goal-front point, -4 for the alignment point, -5 against an oscillation flag.

    Each sample is simulated with Euler steps of ``dt`` (heading after step
    k: th + W k dt) for ``horizon`` steps. Critics (the lower the better):
    - obstacle: every simulated point inside the map and at least
      ``inscribed`` from every obstacle, else rejected; cost = the largest
      inflation cost along the trajectory, 252 exp(-cost_scaling (d -
      inscribed)) for d <= ``inflation``, 0 beyond (costmap_2d's inflation);
      scale ``occ_scale``;
    - path distance: ``path_grid`` at the last point, scale ``path_scale``;
    - goal distance: ``goal_grid`` at the last point, scale ``goal_scale``;
    - alignment: ``path_grid`` at the forward point (``forward_point`` ahead
      of the last pose), scale ``align_scale`` (0 switches it off);
    - goal front: ``front_grid`` at the forward point, scale ``goal_scale``;
    a grid value of -1 (obstacle or unreachable) rejects the sample;
    - oscillation: ``osc_flags`` = (forward only, backward only, positive
      turns only, negative turns only) rejects samples against a set flag.
    """
    ns = V.shape[0]
    out = np.empty(ns)
    for s in range(ns):
        v = V[s]
        w = W[s]
        if (osc_flags[0] and v < 0.0) or (osc_flags[1] and v > 0.0) or (osc_flags[2] and w < 0.0) \
                or (osc_flags[3] and w > 0.0):
            out[s] = -5.0
            continue
        px = x
        py = y
        ph = th
        worst = 0.0
        ok = True
        for k in range(horizon):
            px += v * math.cos(ph) * dt
            py += v * math.sin(ph) * dt
            ph += w * dt
            if px < bounds[0] or px > bounds[1] or py < bounds[2] or py > bounds[3]:
                ok = False
                break
            d = clearance(px, py, circles, rects)
            if d < inscribed:
                ok = False
                break
            if d <= inflation:
                c = 252.0 * math.exp(-cost_scaling * (d - inscribed))
                if c > worst:
                    worst = c
        if not ok:
            out[s] = REJECT
            continue
        pd = _lookup(path_grid, px, py, gx0, gy0, res, i0, j0)
        gd = _lookup(goal_grid, px, py, gx0, gy0, res, i0, j0)
        if pd < 0 or gd < 0:
            out[s] = -2.0
            continue
        total = occ_scale * worst + path_scale * pd + goal_scale * gd
        # the forward point, kept inside the map (the maps' starts and goals lie on the edge)
        fx = min(max(px + forward_point * math.cos(ph), bounds[0]), bounds[1] - 1e-9)
        fy = min(max(py + forward_point * math.sin(ph), bounds[2]), bounds[3] - 1e-9)
        fd = _lookup(front_grid, fx, fy, gx0, gy0, res, i0, j0)
        if fd < 0:
            out[s] = -3.0
            continue
        total += goal_scale * fd
        if align_scale != 0.0:
            ad = _lookup(path_grid, fx, fy, gx0, gy0, res, i0, j0)
            if ad < 0:
                out[s] = -4.0
                continue
            total += align_scale * ad
        out[s] = total
    return out
