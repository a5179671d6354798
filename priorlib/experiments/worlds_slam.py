"""SLAM and exploration in the navigation world, for the SLAM section of ``notebooks/00_worlds.ipynb``.

Two experiments: a logged drive (move_base through random goals, noisy odometry) replayed through
RBPF SLAM and through dead reckoning, per map and seed; and frontier exploration with RBPF mapping
per apartment and start. Speed figures live in ``benchmarks/slam.py``, not here, so that the
stored results are the same on every rerun.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

import priorlib.envs  # noqa: F401  (registers the ids)
from priorlib.envs.maps import load_map
from priorlib.planning.frontier import explore
from priorlib.planning.tour import tour
from priorlib.report import ExperimentRecord, ResultStore
from priorlib.report.executors import run_units_parallel
from priorlib.report.store import Unit, UnitKey, condition
from priorlib.report.text import text_table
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


@dataclass(frozen=True)
class DriveUnit(Unit):
    """One logged drive: a map, a seed, its length in control steps and the RBPF's particles."""

    condition_fields = ("map",)

    map: str
    seed: int
    steps: int
    particles: int


@dataclass(frozen=True)
class ExplorationUnit:
    """One frontier exploration: a map, the index of its fixed start, a step limit and the RBPF's particles."""

    map: str
    start: int
    steps: int
    particles: int

    @property
    def key(self) -> UnitKey:
        return UnitKey(condition(self.map, f"start{self.start}"))


def slam_drive(spec: DriveUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """One logged drive replayed through RBPF SLAM and dead reckoning."""
    map_name, seed, steps, particles = spec.map, spec.seed, spec.steps, spec.particles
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


def exploration_run(spec: ExplorationUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Frontier exploration with RBPF mapping from one of the map's fixed starts."""
    map_name, k, steps, particles = spec.map, spec.start, spec.steps, spec.particles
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


def drive_units(prof: Any) -> list[DriveUnit]:
    """The logged drives of a worlds profile: one per (map, seed)."""
    return [DriveUnit(m, s, prof.slam_steps, prof.particles) for m in prof.slam_maps for s in prof.seeds]


def exploration_units(prof: Any) -> list[ExplorationUnit]:
    """The explorations of a worlds profile: one per (map, fixed start), up to ``explore_starts`` per map."""
    return [ExplorationUnit(m, k, prof.explore_steps, prof.particles) for m in prof.explore_maps
            for k in range(min(prof.explore_starts, max(1, len(load_map(m).starts))))]


def run_slam(store: ResultStore, prof: Any) -> ExperimentRecord:
    """The logged-drive experiment: one unit per (map, seed)."""
    rec = store.experiment("slam_drives", {"maps": list(prof.slam_maps), "steps": prof.slam_steps,
                                           "particles": prof.particles, "robot": ROBOT, "lidar_beams": LIDAR_BEAMS},
                           seeds=list(prof.seeds))
    units = drive_units(prof)
    run_units_parallel(store, rec, units, slam_drive)
    ratios = [rec.metrics(u.key)["ate_ratio"] for u in units]
    rec.finish({"ate_ratio_mean": float(np.mean(ratios)), "ate_ratio_max": float(np.max(ratios))})
    return rec


def run_exploration(store: ResultStore, prof: Any) -> ExperimentRecord:
    """The exploration experiment: one unit per (map, start)."""
    rec = store.experiment("frontier_exploration", {"maps": list(prof.explore_maps), "starts": prof.explore_starts,
                                                    "max_steps": prof.explore_steps, "particles": prof.particles,
                                                    "robot": ROBOT}, seeds=[])
    units = exploration_units(prof)
    run_units_parallel(store, rec, units, exploration_run)
    comp = [rec.metrics(u.key)["completeness"] for u in units]
    rec.finish({"completeness_min": float(np.min(comp)), "completeness_mean": float(np.mean(comp))})
    return rec


def slam_table(rec: ExperimentRecord) -> str:
    """Per drive: length, ATE of RBPF and dead reckoning, their ratio, and map accuracy."""
    rows = [(key, m["drive_m"], m["ate_rbpf_m"], m["ate_odometry_m"], m["ate_ratio"],
             f"{m['cell_accuracy_rbpf']:.3f} / {m['cell_accuracy_odometry']:.3f}") for key, m in rec.units.items()]
    return text_table(("drive", "length (m)", "ATE RBPF (m)", "ATE dead reck. (m)", "ratio", "cell acc. RBPF / DR"),
                      rows, ("", ".1f", ".3f", ".3f", ".2f", ""))


def exploration_table(rec: ExperimentRecord) -> str:
    """Per run: outcome, completeness, path length, steps."""
    rows = [(key, m["outcome"], f"{100 * m['completeness']:.2f}%", m["path_m"], m["steps"], m["ate_m"])
            for key, m in rec.units.items()]
    return text_table(("run", "outcome", "completeness", "path (m)", "steps", "ATE (m)"), rows,
                      ("", "", "", ".1f", "d", ".3f"))
