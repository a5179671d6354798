"""Evaluating SLAM on a logged drive: replay odometry and scans through a mapper, trajectory error, timing."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from priorlib.slam.mapper import Mapper


def ate_rmse(true: np.ndarray, estimate: np.ndarray) -> float:
    """Absolute trajectory error: RMSE (m) of the position estimates. Both trajectories start at the true start
    pose in the world frame, so no alignment is applied."""
    true, estimate = np.asarray(true), np.asarray(estimate)
    if true.shape != estimate.shape or true.ndim != 2 or true.shape[1] < 2:
        raise ValueError(f"trajectories must have the same (T, >=2) shape, got {true.shape} and {estimate.shape}")
    return float(np.sqrt(np.mean(np.sum((true[:, :2] - estimate[:, :2]) ** 2, axis=1))))


def replay(log: dict[str, np.ndarray], mapper: Mapper) -> dict[str, Any]:
    """Feed a drive log (arrays 'true', 'odom', 'scans', one row per step, row 0 the start) through ``mapper``;
    returns the estimated trajectory, its ATE, dead reckoning's ATE, the map's cell accuracy, and the
    number and rate of filter updates."""
    for key in ("true", "odom", "scans"):
        if key not in log:
            raise ValueError(f"drive log lacks {key!r}; it needs 'true', 'odom' and 'scans'")
    true, odom, scans = (np.asarray(log[k]) for k in ("true", "odom", "scans"))
    if not len(true) == len(odom) == len(scans):
        raise ValueError(f"drive log arrays differ in length: true {len(true)}, odom {len(odom)}, scans {len(scans)}")
    mapper.reset(true[0], scans[0], odom_pose=odom[0])
    est = np.empty_like(true)
    est[0] = mapper.pose
    update_time, updates = 0.0, 0
    for t in range(1, len(true)):
        t0 = time.perf_counter()
        changed = mapper.step(odom[t], scans[t], true_pose=true[t])
        if changed:
            update_time += time.perf_counter() - t0
            updates += 1
        est[t] = mapper.pose
    return {
        "estimate": est,
        "ate": ate_rmse(true, est),
        "ate_dead_reckoning": ate_rmse(true, odom),
        "accuracy": mapper.accuracy(),
        "completeness": mapper.completeness,
        "updates": updates,
        "updates_per_s": updates / update_time if update_time > 0 else float("nan"),
    }
