"""A logged drive for SLAM evaluation: move_base (A* + DWA on the known map) visiting random goals in turn."""

from __future__ import annotations

from typing import Any

import numpy as np

from priorlib.planning.costmap import known_map_costmap
from priorlib.planning.dwa import DWAConfig, DWAPlanner


def tour(env: Any, steps: int, seed: int = 0, start: np.ndarray | None = None, goal_clearance: float = 0.4,
         cfg: DWAConfig | None = None) -> dict[str, np.ndarray]:
    """Drive ``steps`` control steps through random goals at least 1.5 m apart in a continuous-action navigation
    env whose target does not end episodes; returns the log of true poses, noisy odometry poses and scans
    (row 0 the start) and the number of goals reached."""
    base = env.unwrapped
    if base.cfg.actions != "continuous" or base.cfg.target_terminates:
        raise ValueError("a tour needs a continuous-action env with target_terminates=False")
    if steps < 1:
        raise ValueError(f"steps must be >= 1, got {steps}")
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed, options=None if start is None else {"start": start})
    spec, robot = base.task.spec, base.task.robot

    planner = DWAPlanner(known_map_costmap(spec, robot.radius), robot, cfg)
    true, odom, scans = [base.pose], [base.task.odom_pose[0].copy()], [base.lidar_ranges(obs)]
    reached, stuck = 0, 0
    goal = None
    while len(true) <= steps:
        if goal is None or np.hypot(*(base.pose[:2] - goal)) <= 0.3 or stuck > 150:
            for _ in range(20):
                cand = spec.sample_free(rng, 1, goal_clearance)[0]
                if np.hypot(*(cand - base.pose[:2])) >= 1.5 and planner.set_goal(base.pose[:2], cand):
                    break
            reached += goal is not None and stuck <= 150
            goal, stuck = cand, 0
        obs, _, terminated, truncated, info = env.step(planner.act(base.pose).astype(np.float32))
        stuck = stuck + 1 if planner.v < 0.02 else 0
        true.append(base.pose)
        odom.append(info["odom_pose"])
        scans.append(base.lidar_ranges(obs))
        if terminated or truncated:
            break
    return {"true": np.asarray(true), "odom": np.asarray(odom), "scans": np.asarray(scans), "goals": reached,
            "outcome": info.get("outcome", "running")}
