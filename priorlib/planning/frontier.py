"""Frontier-based exploration with explore_lite semantics, driving a robot in the navigation world until the map is done.

Frontier search (explore_lite's ``FrontierSearch``): a breadth-first search over known free cells
from the robot; an unknown cell with a free 4-neighbour is a frontier cell, and frontier cells
joined 8-connectedly form one frontier with its size (cells), centroid and minimum straight-line
distance to the robot. Frontiers shorter than ``min_frontier_size`` m are dropped. A frontier
costs ``potential_scale · min_distance · res − gain_scale · size · res``; the cheapest one whose
centroid is not within ``blacklist_radius`` of a blacklisted goal becomes the goal. Goals are
blacklisted when no path reaches them, when the robot makes no progress towards them for
``progress_timeout`` s, or when the robot arrives and the frontier is still there. Exploration
ends when no frontier is left (explore_lite's termination). The goal is reached as move_base
would: A* on the inflated current map (unknown space passable), replanned at
``planner_frequency``, followed by the DWA local planner on the same map (unknown space free).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np

from priorlib.envs.maps import FREE, OCCUPIED
from priorlib.envs.robots import CONTROL_DT
from priorlib.envs.robots import RobotProfile
from priorlib.planning.astar import plan_path
from priorlib.planning.costmap import Costmap, CostmapConfig, inscribed_radius
from priorlib.planning.dwa import DWAConfig, DWAPlanner
from priorlib.slam.grid import UNKNOWN


@dataclass(frozen=True)
class ExploreConfig:
    """explore_lite parameters (ROS names) plus the follower's; defaults: explore_lite's example launch file."""

    potential_scale: float = 3.0
    gain_scale: float = 1.0
    min_frontier_size: float = 0.5     # m
    progress_timeout: float = 30.0     # s
    planner_frequency: float = 1.0     # Hz: frontier search + replanning (explore_lite example: 0.33)
    blacklist_radius: float = 0.25     # m (explore_lite: 5 cells)
    arrive_distance: float = 0.3       # m: a goal this close counts as reached
    inflation_radius: float = 0.5      # m
    dwa: DWAConfig = field(default_factory=DWAConfig)

    def __post_init__(self):
        for name in ("min_frontier_size", "progress_timeout", "planner_frequency", "arrive_distance"):
            if not getattr(self, name) > 0:
                raise ValueError(f"exploration parameter {name} must be > 0, got {getattr(self, name)}")


@dataclass(frozen=True)
class Frontier:
    """One frontier: its size in cells, centroid (x, y), and straight-line distance from the robot."""

    size: int
    centroid: tuple[float, float]
    min_distance: float
    cells: np.ndarray


@numba.njit(cache=True)
def _frontier_labels(classes, sy, sx):
    """Label frontier cells reachable from (sy, sx) through free cells: labels (ny, nx) int32, 0 = none."""
    ny, nx = classes.shape
    labels = np.zeros((ny, nx), dtype=np.int32)
    seen = np.zeros((ny, nx), dtype=np.bool_)
    q = np.empty((ny * nx, 2), dtype=np.int64)
    fq = np.empty((ny * nx, 2), dtype=np.int64)
    head, tail = 0, 0
    q[tail, 0] = sy
    q[tail, 1] = sx
    tail += 1
    seen[sy, sx] = True
    n_label = 0
    d4y = np.array([1, -1, 0, 0])
    d4x = np.array([0, 0, 1, -1])
    while head < tail:
        y, x = q[head, 0], q[head, 1]
        head += 1
        for m in range(4):
            yy, xx = y + d4y[m], x + d4x[m]
            if yy < 0 or xx < 0 or yy >= ny or xx >= nx:
                continue
            if classes[yy, xx] == 0 and not seen[yy, xx]:
                seen[yy, xx] = True
                q[tail, 0] = yy
                q[tail, 1] = xx
                tail += 1
            elif classes[yy, xx] == -1 and labels[yy, xx] == 0 and _is_frontier(classes, yy, xx):
                n_label += 1
                labels[yy, xx] = n_label
                fh, ft = 0, 0
                fq[ft, 0] = yy
                fq[ft, 1] = xx
                ft += 1
                while fh < ft:
                    cy, cx = fq[fh, 0], fq[fh, 1]
                    fh += 1
                    for dy in range(-1, 2):
                        for dx in range(-1, 2):
                            ey, ex = cy + dy, cx + dx
                            if ey < 0 or ex < 0 or ey >= ny or ex >= nx:
                                continue
                            if classes[ey, ex] == -1 and labels[ey, ex] == 0 and _is_frontier(classes, ey, ex):
                                labels[ey, ex] = n_label
                                fq[ft, 0] = ey
                                fq[ft, 1] = ex
                                ft += 1
    return labels, n_label


@numba.njit(cache=True, inline="always")
def _is_frontier(classes, y, x):
    ny, nx = classes.shape
    if y > 0 and classes[y - 1, x] == 0:
        return True
    if y < ny - 1 and classes[y + 1, x] == 0:
        return True
    if x > 0 and classes[y, x - 1] == 0:
        return True
    if x < nx - 1 and classes[y, x + 1] == 0:
        return True
    return False


def find_frontiers(classes: np.ndarray, origin: tuple[float, float], resolution: float, robot_xy: np.ndarray,
                   min_frontier_size: float = 0.5) -> list[Frontier]:
    """Frontiers reachable from the robot through known free space, at least ``min_frontier_size`` m long."""
    classes = np.ascontiguousarray(classes, dtype=np.int8)
    free = np.argwhere(classes == FREE)
    if len(free) == 0:
        return []
    centres = np.column_stack([origin[0] + (free[:, 1] + 0.5) * resolution, origin[1] + (free[:, 0] + 0.5) * resolution])
    start = free[int(np.argmin(np.hypot(*(centres - robot_xy[:2]).T)))]
    labels, n = _frontier_labels(classes, int(start[0]), int(start[1]))
    out = []
    for k in range(1, n + 1):
        cells = np.argwhere(labels == k)
        if len(cells) * resolution < min_frontier_size:
            continue
        xy = np.column_stack([origin[0] + (cells[:, 1] + 0.5) * resolution, origin[1] + (cells[:, 0] + 0.5) * resolution])
        out.append(Frontier(len(cells), tuple(xy.mean(axis=0)), float(np.hypot(*(xy - robot_xy[:2]).T).min()), cells))
    return out


def mark_obstacles(classes: np.ndarray, origin: tuple[float, float], resolution: float,
                   obstacles: np.ndarray | None) -> np.ndarray:
    """A copy of ``classes`` with the cells under (x, y) ``obstacles`` set OCCUPIED (off-grid points ignored)."""
    if obstacles is None or len(obstacles) == 0:
        return classes
    out = classes.copy()
    ix = np.floor((obstacles[:, 0] - origin[0]) / resolution).astype(int)
    iy = np.floor((obstacles[:, 1] - origin[1]) / resolution).astype(int)
    ok = (ix >= 0) & (iy >= 0) & (ix < out.shape[1]) & (iy < out.shape[0])
    out[iy[ok], ix[ok]] = OCCUPIED
    return out


def _local_costmap(classes: np.ndarray, origin: tuple[float, float], resolution: float, radius: float,
                   inflation: float) -> Costmap:
    inscribed = inscribed_radius(radius, resolution)
    return Costmap.from_classes(classes, origin, resolution,
                                CostmapConfig(inscribed, max(inscribed, inflation))).without_unknown()


def scan_endpoints(pose: np.ndarray, ranges: np.ndarray, angles: np.ndarray, max_range: float) -> np.ndarray:
    """(x, y) of the beams that returned (range below max_range), seen from ``pose``."""
    hit = ranges < max_range - 1e-6
    a = pose[2] + angles[hit]
    return np.column_stack([pose[0] + ranges[hit] * np.cos(a), pose[1] + ranges[hit] * np.sin(a)])


class FrontierExplorer:
    """explore_lite's goal selection and blacklisting, plus a path to the goal; :meth:`act` returns a command or None."""

    def __init__(self, robot: RobotProfile, cfg: ExploreConfig | None = None):
        self.cfg = cfg or ExploreConfig()
        self.robot = robot
        self.blacklist: list[np.ndarray] = []
        self.goal: np.ndarray | None = None
        self.local: DWAPlanner | None = None
        self.frontiers: list[Frontier] = []
        self.done = False
        self._since_plan = 10 ** 9
        self._best_dist = np.inf
        self._stall = 0

    def _blacklisted(self, xy: np.ndarray) -> bool:
        return any(np.hypot(*(b - xy)) <= self.cfg.blacklist_radius for b in self.blacklist)

    def _blacklist_goal(self) -> None:
        if self.goal is not None:
            self.blacklist.append(self.goal.copy())
        self.goal, self.local = None, None

    def plan(self, classes: np.ndarray, origin: tuple[float, float], resolution: float, pose: np.ndarray,
             obstacles: np.ndarray | None = None) -> None:
        """Search frontiers, pick the cheapest non-blacklisted reachable one and plan a path to it; ``obstacles``
        (x, y) are marked occupied on top of the map (the costmap's obstacle layer from recent scans)."""
        c = self.cfg
        self.frontiers = find_frontiers(classes, origin, resolution, pose, c.min_frontier_size)
        classes = mark_obstacles(classes, origin, resolution, obstacles)
        inscribed = inscribed_radius(self.robot.radius, resolution)
        costmap = Costmap.from_classes(classes, origin, resolution,
                                       CostmapConfig(inscribed, max(inscribed, c.inflation_radius)))
        ranked = sorted(self.frontiers, key=lambda f: c.potential_scale * f.min_distance * resolution
                        - c.gain_scale * f.size * resolution)
        for f in ranked:
            goal = np.asarray(f.centroid)
            if self._blacklisted(goal):
                continue
            path = plan_path(costmap, pose[:2], goal, goal_tolerance=0.6)
            if len(path) == 0:
                self.blacklist.append(goal)
                continue
            if self.goal is None or np.hypot(*(goal - self.goal)) > c.blacklist_radius:
                self._best_dist, self._stall = np.inf, 0
            self.goal = goal
            local_map = _local_costmap(classes, origin, resolution, self.robot.radius, c.inflation_radius)
            previous = self.local
            self.local = DWAPlanner(local_map, self.robot, c.dwa)
            self.local.set_path(path)
            if previous is not None:        # keep the current velocity across replans
                self.local.v, self.local.w = previous.v, previous.w
            return
        self.goal, self.local = None, None
        self.done = True

    def act(self, classes: np.ndarray, origin: tuple[float, float], resolution: float, pose: np.ndarray,
            obstacles: np.ndarray | None = None) -> np.ndarray | None:
        """The next command (v/v_max, ω/ω_max), or None when exploration is over."""
        c = self.cfg
        self._since_plan += 1
        if self.local is None or self._since_plan * CONTROL_DT >= 1.0 / c.planner_frequency:
            self._since_plan = 0
            self.plan(classes, origin, resolution, pose, obstacles)
        elif obstacles is not None and len(obstacles):   # the local costmap sees every scan
            self.local.costmap = _local_costmap(mark_obstacles(classes, origin, resolution, obstacles), origin,
                                                resolution, self.robot.radius, c.inflation_radius)
        if self.done:
            return None
        d = float(np.hypot(*(self.goal - pose[:2])))
        if d < self._best_dist - 0.05:
            self._best_dist, self._stall = d, 0
        else:
            self._stall += 1
        if self._stall * CONTROL_DT >= c.progress_timeout:
            self._blacklist_goal()
            return np.zeros(2)
        if d <= c.arrive_distance:    # arrived and the frontier is still there: never pick it again
            self._blacklist_goal()
            self._since_plan = 10 ** 9
            return np.zeros(2)
        return self.local.act(pose)


def explore(env: Any, mapper: Any, explorer: FrontierExplorer | None = None, max_steps: int = 5000,
            seed: int | None = None, start: np.ndarray | None = None, obstacle_memory: int = 5) -> dict[str, Any]:
    """Run frontier exploration in a continuous-action navigation env (whose target never ends the episode),
    mapping with ``mapper`` (the endpoints of the last ``obstacle_memory`` scans are marked as obstacles on
    top of the map, as move_base's obstacle layer does); returns the log: true / estimated / odometry poses, scans, completeness per
    step, path length, the outcome ('complete', 'crashed', 'timeout') and the final map classes."""
    base = env.unwrapped
    if base.cfg.actions != "continuous":
        raise ValueError(f"frontier exploration drives a continuous-action env, got actions={base.cfg.actions!r}")
    if base.cfg.target_terminates:
        raise ValueError("frontier exploration needs target_terminates=False (the target must not end the episode)")
    explorer = explorer or FrontierExplorer(base.task.robot)
    options = None if start is None else {"start": start}
    obs, _ = env.reset(seed=seed, options=options)
    lidar = base.task.lidar_cfg
    scan = base.lidar_ranges(obs)
    mapper.reset(base.pose, scan, odom_pose=base.task.odom_pose[0])
    log: dict[str, list] = {"true": [base.pose], "estimate": [mapper.pose], "odom": [base.task.odom_pose[0].copy()],
                            "scans": [scan], "completeness": [mapper.completeness]}
    outcome = "timeout"
    g = mapper.grid
    recent: list[np.ndarray] = []
    for _ in range(max_steps):
        recent = (recent + [scan_endpoints(mapper.pose, scan, lidar.angles, lidar.max_range)])[-obstacle_memory:]
        cmd = explorer.act(mapper.classes(), g.origin, g.resolution, mapper.pose, np.concatenate(recent))
        if cmd is None:
            outcome = "complete"
            break
        obs, _, terminated, truncated, info = env.step(np.clip(cmd, [0, -1], [1, 1]).astype(np.float32))
        scan = base.lidar_ranges(obs)
        mapper.step(info["odom_pose"], scan, true_pose=base.pose)
        log["true"].append(base.pose)
        log["estimate"].append(mapper.pose)
        log["odom"].append(info["odom_pose"])
        log["scans"].append(scan)
        log["completeness"].append(mapper.completeness)
        if terminated or truncated:
            outcome = info.get("outcome", "timeout")
            break
    true = np.asarray(log["true"])
    return {
        "outcome": outcome, "steps": len(true) - 1,
        "path_length": float(np.hypot(*np.diff(true[:, :2], axis=0).T).sum()),
        "completeness": float(log["completeness"][-1]), "blacklisted": len(explorer.blacklist),
        "true": true, "estimate": np.asarray(log["estimate"]), "odom": np.asarray(log["odom"]),
        "scans": np.asarray(log["scans"]), "completeness_curve": np.asarray(log["completeness"]),
        "classes": mapper.classes(),
    }
