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


def exploration_summary(true: np.ndarray, completeness: np.ndarray, complete_at: float = 0.93,
                        cap: int | None = None) -> dict[str, Any]:
    """Table 9.2's numbers of one exploration run: the final map completeness ζ and true path length (m), the same at
    ``cap`` steps (None: the whole run), and the first step (and path length) at which ζ reaches ``complete_at``
    (None if it never does). ``true``: (T + 1, ≥ 2) true poses, row 0 the start; ``completeness``: ζ after each row
    (a learned agent's :func:`exploration_run` and :func:`priorlib.planning.frontier.explore`'s log both give them)."""
    true, zeta = np.asarray(true, dtype=float), np.asarray(completeness, dtype=float)
    if true.ndim != 2 or len(true) != len(zeta) or len(true) < 1:
        raise ValueError(f"true poses (T + 1, >= 2) and completeness (T + 1,) must match, got {true.shape} and "
                         f"{zeta.shape}")
    travelled = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(true[:, :2], axis=0).T))])
    steps = len(true) - 1
    at = steps if cap is None else min(int(cap), steps)
    hit = np.flatnonzero(zeta >= complete_at)
    first = int(hit[0]) if hit.size else None
    return {"steps": steps, "completeness": float(zeta[-1]), "path_length": float(travelled[-1]),
            "cap": at, "completeness_at_cap": float(zeta[at]), "path_length_at_cap": float(travelled[at]),
            "steps_to_complete": first, "path_to_complete": None if first is None else float(travelled[first])}


def exploration_run(policy: Any, env: Any, start: Any = None, seed: int | None = None) -> dict[str, Any]:
    """One greedy exploration episode of an SB3 ``policy`` in ``env`` (a :class:`~priorlib.slam.wrapper.SlamWrapper`
    env, possibly flattened, as the policy was trained to see it) from ``start`` (None: the env's own): the outcome,
    the true poses and ζ of every step (``info["slam"]``), and :func:`exploration_summary` of them."""
    base = env.unwrapped
    obs, info = env.reset(seed=seed, options=None if start is None else {"start": start})
    true, zeta = [base.pose.copy()], [float(info["slam"]["completeness"])]
    done, info = False, {}
    while not done:
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, term, trunc, info = env.step(action)
        true.append(base.pose.copy())
        zeta.append(float(info["slam"]["completeness"]))
        done = term or trunc
    true_arr, zeta_arr = np.asarray(true), np.asarray(zeta)
    return {"outcome": info.get("outcome", "timeout"), "true": true_arr, "completeness_curve": zeta_arr,
            **exploration_summary(true_arr, zeta_arr)}
