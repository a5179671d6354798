"""SLAM and exploration figures, measured in one run; prints one JSON line.

1. A logged drive per map (ch8 Env-1 with the 3 m LiDAR of Table 8.2; the three ch9 apartments with
   the 10 m LiDAR of Table 9.1): a Husarion with 100 beams (σ = 1 cm) and noisy odometry (the
   navigation world's default error model) drives ``TOUR_STEPS`` steps through random goals with
   move_base (A* + DWA, true pose). The log is replayed through RBPF SLAM (30 particles, gmapping's
   defaults) and through dead reckoning (the baseline, same log). Reported: absolute trajectory error
   (RMSE, m) of each, their ratio, the RBPF map's cell accuracy against the ground truth, and RBPF
   updates per second (scan matching + weighting + resampling + map registration, timed per update).
2. Frontier exploration (explore_lite semantics, move_base with DWA, RBPF SLAM mapping) in each ch9
   apartment from its 4 fixed starts: map completeness ζ (known share of the true free area), path
   length and steps until no frontier is left.
"""

from __future__ import annotations

import json
import time

import gymnasium as gym
import numpy as np

from priorlib.experiments.worlds_slam import make_env, slam_config
from priorlib.planning.frontier import explore
from priorlib.planning.tour import tour
from priorlib.slam import Mapper, SlamConfig
from priorlib.slam.evaluation import replay

DRIVE_MAPS = ("ch8_env1", "ch9_env1", "ch9_env2", "ch9_env3")   # LiDAR 3 m in ch8, 10 m in ch9
APARTMENTS = ("ch9_env1", "ch9_env2", "ch9_env3")
TOUR_STEPS = 2000
EXPLORE_STEPS = 8000
GOALS = {"ate_ratio_max": 0.5, "updates_per_s_min": 40.0, "frontier_completeness_min": 0.95}


def drive_figures(map_name: str, seed: int = 0) -> dict:
    """ATE of RBPF and dead reckoning on one logged drive, map accuracy and update rate."""
    env = make_env(map_name)
    log = tour(env, TOUR_STEPS, seed=seed)
    base = env.unwrapped
    lidar = base.task.lidar_cfg
    mapper = Mapper(slam_config(map_name, "rbpf", 30), base.task.spec, lidar.angles, lidar.max_range, seed=seed)
    r = replay(log, mapper)
    dist = float(np.hypot(*np.diff(log["true"][:, :2], axis=0).T).sum())
    return {"drive_m": round(dist, 1), "steps": TOUR_STEPS, "ate_rbpf": round(r["ate"], 4),
            "ate_dead_reckoning": round(r["ate_dead_reckoning"], 4),
            "ate_ratio": round(r["ate"] / r["ate_dead_reckoning"], 3),
            "cell_accuracy": round(r["accuracy"]["accuracy"], 4),
            "free_cell_accuracy": round(r["accuracy"]["free_accuracy"], 4),
            "occupied_cell_precision": round(r["accuracy"]["occupied_precision"], 4),
            "updates": r["updates"], "updates_per_s": round(r["updates_per_s"], 1),
            "resamples": mapper.rbpf.resamples}


def exploration_figures(map_name: str) -> dict:
    """Frontier exploration from each of the apartment's fixed starts."""
    env = make_env(map_name)
    base = env.unwrapped
    lidar = base.task.lidar_cfg
    runs = []
    for k, start in enumerate(base.task.spec.starts):
        mapper = Mapper(slam_config(map_name, "rbpf", 30), base.task.spec, lidar.angles, lidar.max_range, seed=k)
        t0 = time.perf_counter()
        log = explore(env, mapper, max_steps=EXPLORE_STEPS, seed=k, start=start)
        runs.append({"start": k, "outcome": log["outcome"], "completeness": round(log["completeness"], 4),
                     "path_m": round(log["path_length"], 1), "steps": log["steps"],
                     "wall_s": round(time.perf_counter() - t0, 1)})
    return {"runs": runs, "completeness_min": min(r["completeness"] for r in runs),
            "completeness_mean": round(float(np.mean([r["completeness"] for r in runs])), 4),
            "path_m_mean": round(float(np.mean([r["path_m"] for r in runs])), 1)}


def warm_up() -> None:
    """Compile the numba kernels before anything is timed."""
    env = make_env("square")
    log = tour(env, 80, seed=0)
    base = env.unwrapped
    replay(log, Mapper(SlamConfig(), base.task.spec, base.task.lidar_cfg.angles, 3.0))


def main() -> None:
    warm_up()
    t0 = time.perf_counter()
    drives = {m: drive_figures(m) for m in DRIVE_MAPS}
    frontier = {m: exploration_figures(m) for m in APARTMENTS}
    out = {
        "benchmark": "slam", "particles": 30, "lidar_beams": 100, "robot": "husarion",
        "baseline": "dead reckoning on the same logged drive", "goals": GOALS,
        "drives": drives, "frontier": frontier,
        "goals_met": {
            "ate_ratio": all(d["ate_ratio"] <= GOALS["ate_ratio_max"] for d in drives.values()),
            "updates_per_s": all(d["updates_per_s"] >= GOALS["updates_per_s_min"] for d in drives.values()),
            "frontier_completeness": all(f["completeness_min"] >= GOALS["frontier_completeness_min"]
                                         for f in frontier.values()),
        },
        "wall_s": round(time.perf_counter() - t0, 1),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
