"""SLAM and exploration in the navigation world, for the SLAM section of ``notebooks/00_worlds.ipynb``.

Two experiments: a logged drive (move_base through random goals, noisy odometry) replayed through
RBPF SLAM and through dead reckoning, per map and seed; and frontier exploration with RBPF mapping
per apartment and start. Speed figures live in ``benchmarks/slam.py``, not here, so that the
stored results are the same on every rerun.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

import priorlib.envs  # noqa: F401  (registers the ids)
from priorlib.envs.maps import load_map
from priorlib.planning.frontier import explore
from priorlib.planning.tour import tour
from priorlib.report import ResultStore
from priorlib.slam import Mapper, RBPFConfig, SlamConfig
from priorlib.slam.evaluation import replay

ROBOT = "husarion"
LIDAR_BEAMS = 100


def lidar_range(map_name: str) -> float:
    """LiDAR max range of the chapter a map belongs to: 10 m in ch9 (Table 9.1), 3 m elsewhere (Table 8.2)."""
    return 10.0 if map_name.startswith("ch9") else 3.0


def occupancy_threshold(map_name: str) -> float:
    """0.60 in ch9 (Table 9.1), 0.65 elsewhere (Table 8.2)."""
    return 0.60 if map_name.startswith("ch9") else 0.65


def make_env(map_name: str) -> gym.Env:
    """A Husarion with a 100-beam LiDAR (σ = 1 cm) and the default noisy odometry; the target never ends an episode."""
    return gym.make("priorlib/NavContinuous-v0", map=map_name, robot=ROBOT, max_steps=10 ** 7, target_terminates=False,
                    lidar_beams=LIDAR_BEAMS, lidar_max_range=lidar_range(map_name), lidar_noise=0.01,
                    obs_keys=("lidar", "pose"))


def slam_config(map_name: str, mode: str, particles: int) -> SlamConfig:
    """gmapping's defaults with the chapter's occupancy threshold."""
    return SlamConfig(mode=mode, occupancy_threshold=occupancy_threshold(map_name), rbpf=RBPFConfig(particles=particles))


def slam_drive(spec: tuple[str, int, int, int]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """One logged drive (map, seed, steps, particles) replayed through RBPF SLAM and dead reckoning."""
    map_name, seed, steps, particles = spec
    env = make_env(map_name)
    base = env.unwrapped
    log = tour(env, steps, seed=seed)
    angles, rng = base.task.lidar_cfg.angles, lidar_range(map_name)
    out: dict[str, Any] = {"drive_m": float(np.hypot(*np.diff(log["true"][:, :2], axis=0).T).sum()),
                           "goals_reached": int(log["goals"])}
    curves = {"true": log["true"], "odom": log["odom"]}
    for mode in ("rbpf", "odometry"):
        mapper = Mapper(slam_config(map_name, mode, particles), base.task.spec, angles, rng, seed=seed)
        r = replay(log, mapper)
        out[f"ate_{mode}_m"] = r["ate"]
        out[f"cell_accuracy_{mode}"] = r["accuracy"]["accuracy"]
        out[f"occupied_precision_{mode}"] = r["accuracy"]["occupied_precision"]
        out[f"completeness_{mode}"] = r["completeness"]
        curves[f"classes_{mode}"] = mapper.classes()
        if mode == "rbpf":
            out["updates"], out["resamples"] = r["updates"], mapper.rbpf.resamples
            curves["estimate"] = r["estimate"]
            curves["particles"] = mapper.rbpf.poses.copy()
            curves["origin"] = np.asarray(mapper.grid.origin)
    out["ate_ratio"] = out["ate_rbpf_m"] / out["ate_odometry_m"]
    return out, curves


def exploration_run(spec: tuple[str, int, int, int]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Frontier exploration with RBPF mapping from one of the map's starts (map, start index, steps, particles)."""
    map_name, k, steps, particles = spec
    env = make_env(map_name)
    base = env.unwrapped
    starts = base.task.spec.starts
    mapper = Mapper(slam_config(map_name, "rbpf", particles), base.task.spec, base.task.lidar_cfg.angles,
                    lidar_range(map_name), seed=k)
    log = explore(env, mapper, max_steps=steps, seed=k, start=starts[k] if starts else None)
    err = np.hypot(*(log["true"][:, :2] - log["estimate"][:, :2]).T)
    metrics = {"outcome": log["outcome"], "completeness": log["completeness"], "path_m": log["path_length"],
               "steps": log["steps"], "blacklisted": log["blacklisted"], "ate_m": float(np.sqrt(np.mean(err ** 2)))}
    curves = {"true": log["true"], "estimate": log["estimate"], "completeness": log["completeness_curve"],
              "classes": log["classes"], "origin": np.asarray(mapper.grid.origin)}
    return metrics, curves


def run_slam(store: ResultStore, maps: tuple[str, ...], seeds: tuple[int, ...], steps: int, particles: int) -> Any:
    """The logged-drive experiment: one unit per (map, seed)."""
    rec = store.experiment("slam_drives", {"maps": list(maps), "steps": steps, "particles": particles,
                                           "robot": ROBOT, "lidar_beams": LIDAR_BEAMS}, seeds=list(seeds))
    units = {f"{m}/seed{s}": (m, s, steps, particles) for m in maps for s in seeds}
    store.run_units_parallel(rec, units, slam_drive, workers=2)
    ratios = [rec.metrics(k)["ate_ratio"] for k in units]
    rec.finish({"ate_ratio_mean": float(np.mean(ratios)), "ate_ratio_max": float(np.max(ratios))})
    return rec


def run_exploration(store: ResultStore, maps: tuple[str, ...], starts: int, steps: int, particles: int) -> Any:
    """The exploration experiment: one unit per (map, start)."""
    rec = store.experiment("frontier_exploration", {"maps": list(maps), "starts": starts, "max_steps": steps,
                                                    "particles": particles, "robot": ROBOT}, seeds=[])
    units = {f"{m}/start{k}": (m, k, steps, particles) for m in maps
             for k in range(min(starts, max(1, len(load_map(m).starts))))}
    store.run_units_parallel(rec, units, exploration_run, workers=2)
    comp = [rec.metrics(k)["completeness"] for k in units]
    rec.finish({"completeness_min": float(np.min(comp)), "completeness_mean": float(np.mean(comp))})
    return rec


def slam_table(rec: Any) -> str:
    """Per drive: length, ATE of RBPF and dead reckoning, their ratio, and map accuracy."""
    lines = [f"{'drive':<16} {'length (m)':>10} {'ATE RBPF (m)':>12} {'ATE dead reck.':>14} {'ratio':>6} "
             f"{'cell acc. RBPF / DR':>19}"]
    for key, m in rec.units.items():
        lines.append(f"{key:<16} {m['drive_m']:>10.1f} {m['ate_rbpf_m']:>12.3f} {m['ate_odometry_m']:>14.3f} "
                     f"{m['ate_ratio']:>6.2f} {m['cell_accuracy_rbpf']:>10.3f} / {m['cell_accuracy_odometry']:.3f}")
    return "\n".join(lines)


def exploration_table(rec: Any) -> str:
    """Per run: outcome, completeness, path length, steps."""
    lines = [f"{'run':<16} {'outcome':>9} {'completeness':>12} {'path (m)':>9} {'steps':>6} {'ATE (m)':>8}"]
    for key, m in rec.units.items():
        lines.append(f"{key:<16} {m['outcome']:>9} {100 * m['completeness']:>11.2f}% {m['path_m']:>9.1f} "
                     f"{m['steps']:>6d} {m['ate_m']:>8.3f}")
    return "\n".join(lines)
