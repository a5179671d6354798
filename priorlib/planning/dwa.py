"""The dynamic window approach with ROS dwa_local_planner semantics, on a map known beforehand (move_base).

A global A* path is planned once on the inflated map. Every control step the planner samples
``vx_samples × vth_samples`` velocities inside the dynamic window (current velocity ± acceleration
limit × control period), simulates each for ``sim_time`` s, and scores it like dwa_local_planner:
``pdist_scale · path_distance + gdist_scale · goal_distance + occdist_scale · max footprint cost``,
plus the alignment and goal-front critics at ``forward_point_distance`` ahead of the endpoint (the
nose is drawn to the path, and to the local goal pushed that distance further along the robot→goal
direction; measured as straight-line cell distances, so a nose over a wall is scored rather than
discarding the trajectory as dwa_local_planner does; scales = resolution × path / goal distance bias; both are dropped within
``forward_point_distance`` of the goal, as dwa_local_planner does). Path and goal distances are cell distances on
grids propagated through traversable cells from the local plan — the next ``local_plan_length`` m
of the global path ahead of the robot (dwa_local_planner prunes the plan to its rolling local
costmap instead; a fixed length ahead avoids a local goal behind a wall) — and from its last point,
the local goal. A trajectory on which the (circular) footprint
comes closer than ``safety_margin`` to an obstacle, that enters unknown space or leaves the grid is
invalid — except that a robot already that close may move on trajectories that do not get closer — and samples slower than
``min_vel_trans`` and ``min_vel_theta`` at once are not generated (so the planner cannot settle on
standing still). With no valid trajectory the robot
turns on the spot towards the path (move_base's rotate recovery).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from priorlib.envs.robots import CONTROL_DT, RobotProfile
from priorlib.planning.astar import plan_path
from priorlib.planning.costmap import LETHAL, SAFETY_MARGIN, Costmap


@dataclass(frozen=True)
class DWAConfig:
    """dwa_local_planner parameters (ROS names); velocity limits come from the robot profile."""

    acc_lim_x: float = 2.5
    acc_lim_theta: float = 3.2
    sim_time: float = 1.7
    sim_granularity: float = 0.025
    angular_sim_granularity: float = 0.1
    vx_samples: int = 6
    min_vel_trans: float = 0.1       # samples slower than this in translation and
    min_vel_theta: float = 0.4       # in rotation are not generated (dwa_local_planner)
    vth_samples: int = 20
    path_distance_bias: float = 32.0
    goal_distance_bias: float = 24.0
    occdist_scale: float = 0.01
    forward_point_distance: float = 0.325
    local_plan_length: float = 1.0   # m of the global plan ahead of the robot that the local critics see
    xy_goal_tolerance: float = 0.1
    goal_tolerance: float = 0.2      # m: navfn default_tolerance, for goals inside the inscribed radius
    safety_margin: float = SAFETY_MARGIN  # m of clearance beyond the footprint radius a trajectory must keep

    def __post_init__(self):
        for name in ("acc_lim_x", "acc_lim_theta", "sim_time", "sim_granularity", "local_plan_length", "xy_goal_tolerance"):
            if not getattr(self, name) > 0:
                raise ValueError(f"DWA parameter {name} must be > 0, got {getattr(self, name)}")
        if self.vx_samples < 1 or self.vth_samples < 1:
            raise ValueError(f"DWA needs vx_samples and vth_samples >= 1, got {self.vx_samples}, {self.vth_samples}")


@numba.njit(cache=True)
def grid_distance(cost, seeds):
    """4-connected cell distance from the (iy, ix) ``seeds`` through cells that are not lethal or unknown (inf elsewhere)."""
    ny, nx = cost.shape
    dist = np.full((ny, nx), np.inf)
    qy = np.empty(ny * nx + seeds.shape[0], dtype=np.int64)
    qx = np.empty(ny * nx + seeds.shape[0], dtype=np.int64)
    head = 0
    tail = 0
    for i in range(seeds.shape[0]):
        y, x = seeds[i, 0], seeds[i, 1]
        if dist[y, x] == np.inf:
            dist[y, x] = 0.0
            qy[tail] = y
            qx[tail] = x
            tail += 1
    while head < tail:
        y = qy[head]
        x = qx[head]
        head += 1
        for d in range(4):
            yy = y + (1 if d == 0 else -1 if d == 1 else 0)
            xx = x + (1 if d == 2 else -1 if d == 3 else 0)
            if yy < 0 or xx < 0 or yy >= ny or xx >= nx:
                continue
            if cost[yy, xx] >= LETHAL or dist[yy, xx] != np.inf:
                continue
            dist[yy, xx] = dist[y, x] + 1.0
            qy[tail] = yy
            qx[tail] = xx
            tail += 1
    return dist


@numba.njit(cache=True)
def _lookup(grid, ox, oy, res, x, y):
    ix = int(np.floor((x - ox) / res))
    iy = int(np.floor((y - oy) / res))
    if ix < 0 or iy < 0 or iy >= grid.shape[0] or ix >= grid.shape[1]:
        return np.inf
    return grid[iy, ix]


@numba.njit(cache=True)
def score_trajectories(cost, clear, min_clear, path_dist, goal_dist, path_pts, front, ox, oy, res, x0, y0, th0, vs,
                       ws, sim_time, granularity, angular_granularity, fwd, fwd_scale, pdist_scale, gdist_scale,
                       occ_scale, out):
    """dwa_local_planner's cost of each (vs[i], ws[i]) trajectory into out[i] (inf when invalid); points are
    ``granularity`` m / ``angular_granularity`` rad apart, whichever gives more. A point is in collision when
    its clearance is below ``min_clear``; a robot already closer than that may only move away. The nose
    critics use the straight-line distance (in cells) from the nose to the nearest local path point and to
    ``front``."""
    c0 = _lookup(clear, ox, oy, res, x0, y0)
    for i in range(vs.shape[0]):
        n_steps = max(1, int(np.ceil(max(abs(vs[i]) * sim_time / granularity,
                                         abs(ws[i]) * sim_time / angular_granularity))))
        dt = sim_time / n_steps
        x, y, th = x0, y0, th0
        worst = 0.0
        valid = True
        for _ in range(n_steps):
            x += vs[i] * np.cos(th) * dt
            y += vs[i] * np.sin(th) * dt
            th += ws[i] * dt
            ix = int(np.floor((x - ox) / res))
            iy = int(np.floor((y - oy) / res))
            if ix < 0 or iy < 0 or iy >= cost.shape[0] or ix >= cost.shape[1]:
                valid = False
                break
            cl = clear[iy, ix]
            if cl < min_clear and cl < c0 - 1e-9:
                valid = False
                break
            c = float(cost[iy, ix])
            if c > LETHAL:      # unknown space
                valid = False
                break
            if c > worst:
                worst = c
        if not valid:
            out[i] = np.inf
            continue
        pd = _lookup(path_dist, ox, oy, res, x, y)
        gd = _lookup(goal_dist, ox, oy, res, x, y)
        if pd == np.inf or gd == np.inf:
            out[i] = np.inf
            continue
        total = pdist_scale * pd + gdist_scale * gd + occ_scale * worst
        if fwd_scale > 0.0:
            fx = x + fwd * np.cos(th)
            fy = y + fwd * np.sin(th)
            ad = np.inf
            for j in range(path_pts.shape[0]):
                d = np.hypot(path_pts[j, 0] - fx, path_pts[j, 1] - fy)
                if d < ad:
                    ad = d
            fd = np.hypot(front[0] - fx, front[1] - fy)
            total += fwd_scale * (pdist_scale * ad + gdist_scale * fd) / res
        out[i] = total


class DWAPlanner:
    """move_base with DWA on a known map: :meth:`set_goal` plans globally, :meth:`act` picks each command."""

    def __init__(self, costmap: Costmap, robot: RobotProfile, cfg: DWAConfig | None = None):
        self.costmap, self.robot, self.cfg = costmap, robot, cfg or DWAConfig()
        self.path = np.zeros((0, 2))
        self.goal = np.zeros(2)
        self.v = 0.0
        self.w = 0.0
        self.recoveries = 0
        self.progress = 0

    def set_goal(self, start_xy: np.ndarray, goal_xy: np.ndarray) -> bool:
        """Plan the global path; False when the goal cannot be reached on the inflated map. A goal inside the
        inscribed radius is moved to the nearest free cell within ``goal_tolerance``."""
        self.path = plan_path(self.costmap, start_xy, goal_xy, goal_tolerance=self.cfg.goal_tolerance,
                              allow_unknown=False)
        self.set_path(self.path if len(self.path) else np.zeros((0, 2)), goal_xy)
        return len(self.path) > 0

    def set_path(self, path: np.ndarray, goal_xy: np.ndarray | None = None) -> None:
        """Follow a global path planned elsewhere (the goal defaults to its last point)."""
        self.path = np.asarray(path, dtype=float).reshape(-1, 2)
        self.goal = self.path[-1].copy() if len(self.path) else np.asarray(goal_xy, dtype=float)
        self.progress = 0

    def act(self, pose: np.ndarray) -> np.ndarray:
        """The command (v/v_max, ω/ω_max) for the next control step."""
        c, cm, rb = self.cfg, self.costmap, self.robot
        if len(self.path) == 0 or np.hypot(*(self.goal - pose[:2])) <= c.xy_goal_tolerance:
            self.v = self.w = 0.0
            return np.zeros(2)
        # progress along the plan is monotone and searched just ahead (a plan can fold back behind a wall)
        step = float(np.mean(np.hypot(*np.diff(self.path, axis=0).T))) if len(self.path) > 1 else cm.resolution
        n_local = max(2, int(np.ceil(c.local_plan_length / max(step, 1e-6))))
        ahead = self.path[self.progress:self.progress + n_local]
        self.progress += int(np.argmin(np.hypot(*(ahead - pose[:2]).T)))
        local = self.path[self.progress:self.progress + n_local]
        path_cells = cm.cell_of(local)
        path_dist = grid_distance(cm.cost, path_cells)
        goal_dist = grid_distance(cm.cost, path_cells[-1:])
        # goal-front critic: the nose is drawn to the local goal pushed forward_point_distance beyond it
        lg = local[-1]
        ang = np.arctan2(lg[1] - pose[1], lg[0] - pose[0])
        front = lg + c.forward_point_distance * np.array([np.cos(ang), np.sin(ang)])
        dv, dw = c.acc_lim_x * CONTROL_DT, c.acc_lim_theta * CONTROL_DT
        vs = np.linspace(max(0.0, self.v - dv), min(rb.v_max, self.v + dv), c.vx_samples)
        ws = np.linspace(max(-rb.w_max, self.w - dw), min(rb.w_max, self.w + dw), c.vth_samples)
        V, W = (a.ravel() for a in np.meshgrid(vs, ws))
        slow = (np.abs(V) < c.min_vel_trans) & (np.abs(W) < c.min_vel_theta)
        V, W = V[~slow], W[~slow]
        out = np.empty(len(V))
        fwd_scale = 1.0 if np.hypot(*(self.goal - pose[:2])) > c.forward_point_distance else 0.0
        score_trajectories(cm.cost, cm.clearance, rb.radius + c.safety_margin, path_dist, goal_dist, np.ascontiguousarray(local), front, cm.origin[0], cm.origin[1], cm.resolution,
                           float(pose[0]), float(pose[1]), float(pose[2]), V, W, c.sim_time, c.sim_granularity,
                           c.angular_sim_granularity, c.forward_point_distance, fwd_scale, cm.resolution * c.path_distance_bias,
                           cm.resolution * c.goal_distance_bias, c.occdist_scale, out)
        best = int(np.argmin(out)) if len(out) else -1
        if best < 0 or not np.isfinite(out[best]):
            self.recoveries += 1
            target = local[min(len(local) - 1, 5)]
            err = (np.arctan2(target[1] - pose[1], target[0] - pose[0]) - pose[2] + np.pi) % (2 * np.pi) - np.pi
            self.v, self.w = 0.0, float(np.sign(err) * min(rb.w_max, abs(self.w) + dw))
        else:
            self.v, self.w = float(V[best]), float(W[best])
        return np.array([self.v / rb.v_max, np.clip(self.w / rb.w_max, -1.0, 1.0)])
