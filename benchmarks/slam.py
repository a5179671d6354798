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

``--part curiosity`` measures only chapter 9's curiosity reward per step against the known-pose SlamWrapper step it
rides on (goal ≤ 5 %).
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


def curiosity_cost(steps: int = 3000) -> dict:
    """Chapter 9's curiosity reward (Eq. 9.3) per step against the known-pose ``SlamWrapper`` step it rides on (the
    env's step with Table 9.1's 80 beams at 10 m, plus the mapper at the RBPF cadence), in the Env-1 apartment under
    random commands (a new episode after each crash); both timed per call in the same run. Goal: ≤ 5 %."""
    from priorlib.rewards.curiosity import CuriosityReward
    from priorlib.slam import SlamWrapper

    env = SlamWrapper(gym.make("priorlib/NavContinuous-v0", map="ch9_env1", robot="husarion", actions="continuous",
                               max_steps=500, target_terminates=False, lidar_beams=80, lidar_min_range=0.2,
                               lidar_max_range=10.0, lidar_noise=0.01, obs_keys=("lidar",), map_starts=True),
                      {"mode": "known_pose", "rbpf_cadence": True, "occupancy_threshold": 0.6})
    rng = np.random.default_rng(0)
    cur = CuriosityReward()
    obs, info = env.reset(seed=0)
    cur.start(info["slam"]["pose"][:2])
    t_env, t_cur, novel = [], [], 0
    for _ in range(steps):
        a = np.array([rng.uniform(0.3, 1.0), rng.uniform(-0.5, 0.5)], np.float32)
        t0 = time.perf_counter()
        obs, _, term, trunc, info = env.step(a)
        t1 = time.perf_counter()
        _, is_new = cur.step(info["slam"]["pose"][:2], float(np.min(obs["lidar"])))
        t2 = time.perf_counter()
        t_env.append(t1 - t0)
        t_cur.append(t2 - t1)
        novel += is_new
        if term or trunc:
            obs, info = env.reset()
            cur.start(info["slam"]["pose"][:2])
    env.close()
    share = float(np.sum(t_cur) / np.sum(t_env))
    return {"steps": steps, "slam_wrapper_step_us": round(1e6 * float(np.mean(t_env)), 2),
            "curiosity_step_us": round(1e6 * float(np.mean(t_cur)), 2), "curiosity_share": round(share, 4),
            "novel_positions": int(novel), "goal_share_max": 0.05, "goal_met": share <= 0.05}


def main() -> None:
    import sys

    if "--part" in sys.argv and sys.argv[sys.argv.index("--part") + 1] == "curiosity":
        warm_up()
        print(json.dumps({"benchmark": "slam", "part": "curiosity",
                          "baseline": "the known-pose SlamWrapper step it rides on, same run", **curiosity_cost()}))
        return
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
