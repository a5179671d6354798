"""The navigation world's showcase: the maps, the sensors, and how far the pybullet twin is from the 2-D world.

Profiles, run functions (results store, unit by unit) and text helpers for ``notebooks/00_worlds.ipynb``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

import priorlib.envs  # noqa: F401  (registers the ids)
from priorlib.envs.maps import available_maps, load_map
from priorlib.report import ExperimentRecord, ResultStore
from priorlib.report.store import Unit, UnitKey
from priorlib.report.text import text_table
from priorlib.experiments.worlds_profile import PROFILES, WorldsProfile, make_profile  # noqa: F401  (profiles live there)

CHAPTER = "worlds"
ALL_KEYS = ("lidar", "camera", "pose", "target", "target_rel", "prev_action")
FIGURE_GROUPS = {
    "fig4.4": ("ch4_env1", "ch4_env2", "ch4_env3", "ch4_env4", "ch4_env5"),
    "fig6.9": ("ch6_arena",),
    "fig8.3": ("ch8_env1", "ch8_env2", "ch8_env3"),
    "fig8.5": ("ch8_env4",),
    "fig9.3": ("ch9_env1", "ch9_env2", "ch9_env3"),
}


FIGURE_NAMES = {"fig4.4": "fig4.4_envs.png", "fig5.4": "fig5.4_envs_camera.png", "fig6.9": "fig6.9_arena_target.png",
                "fig8.3": "fig8.3_envs.png", "fig8.5": "fig8.5_env4_transfer.png", "fig9.3": "fig9.3_apartments.png",
                "procedural": "procedural_maps.png", "sensors": "sensors_lidar_camera.png",
                "lights": "camera_lights_distractors.png", "twin": "twin_vs_2d.png",
                "slam": "slam_rbpf_vs_dead_reckoning.png", "explore": "frontier_exploration.png"}
#: What each figure is drawn from: the map files (and the renderers) or the experiments of the store.
FIGURE_SOURCES = {"fig4.4": tuple(f"data/maps/{m}.json" for m in FIGURE_GROUPS["fig4.4"]),
                  "fig5.4": tuple(f"data/maps/{m}.json" for m in FIGURE_GROUPS["fig4.4"]),
                  "fig6.9": ("data/maps/ch6_arena.json",),
                  "fig8.3": tuple(f"data/maps/{m}.json" for m in FIGURE_GROUPS["fig8.3"]),
                  "fig8.5": ("data/maps/ch8_env4.json",),
                  "fig9.3": tuple(f"data/maps/{m}.json" for m in FIGURE_GROUPS["fig9.3"]),
                  "procedural": ("priorlib/envs/procedural.py",), "sensors": ("data/maps/ch4_env4.json",),
                  "lights": ("data/maps/ch4_env1.json",), "twin": ("twin_gap",), "slam": ("slam_drives",),
                  "explore": ("frontier_exploration",)}
#: The navigation world makes no claim of its own; the chapters that use it do.
CLAIM_RULES: dict[str, Any] = {}



# ---- maps ----------------------------------------------------------------------------------------
def run_maps(store: ResultStore, prof: WorldsProfile) -> ExperimentRecord:
    """Size, areas and contents of every shipped map (ground-truth raster at 5 cm), one unit per map."""
    names = available_maps()
    rec = store.experiment("maps", {"resolution_m": 0.05}, seeds=[])

    def unit(name: str) -> tuple[dict[str, Any], None]:
        m = load_map(name)
        return {"title": m.title, "source": m.source, "reconstruction": m.reconstruction, "size_m": list(m.size),
                "interior_area_m2": round(m.interior_area, 3), "free_area_m2": round(m.free_area(0.05), 3),
                "walls": len(m.walls), "boxes": len(m.boxes), "cylinders": len(m.cylinders),
                "starts": len(m.starts), "targets": len(m.targets), "robot": m.meta.get("robot", "")}, None

    store.run_units(rec, {UnitKey(n): n for n in names}, unit)
    rec.finish({"maps": len(names)})
    return rec


def maps_table(maps: ExperimentRecord) -> str:
    """A fixed-width table of the maps, by name (whatever order a resumed store holds them in)."""
    rows = [(name, f"{m['size_m'][0]:.1f} x {m['size_m'][1]:.1f}", m["interior_area_m2"], m["free_area_m2"], m["walls"],
             m["boxes"] + m["cylinders"], m["source"] + (" (reconstruction)" if m["reconstruction"] else ""))
            for name, m in sorted(maps.units.items())]
    return text_table(("map", "size (m)", "area m²", "free m²", "walls", "obst", "source"), rows,
                      ("", "", ".1f", ".2f", "d", "d", ""), align="<>>>>><")


# ---- the pybullet twin beside the 2-D world -----------------------------------------------------
TWIN_MAP, TWIN_START, TWIN_TARGET = "ch4_env4", (0.7, 0.7, 0.3), (5.2, 4.3)


def _open_loop_actions(seed: int, steps: int) -> np.ndarray:
    """A smooth random (v, ω) sequence: forward speed in [0.5, 1], turn rate a slow random walk in [-0.6, 0.6]."""
    rng = np.random.default_rng(seed)
    v = rng.uniform(0.5, 1.0, steps)
    w = np.clip(np.cumsum(rng.normal(0, 0.05, steps)), -0.6, 0.6)
    return np.column_stack([v, w]).astype(np.float32)


@dataclass(frozen=True)
class TwinUnit(Unit):
    """One open-loop drive in both worlds: a seed (of the commands) and its length in control steps."""

    seed: int
    steps: int


def twin_drive(seed: int, steps: int) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Drive the same open-loop commands in the 2-D world and in the twin; compare paths and sensors.

    Sensors are compared at the 2-D world's poses (the twin robot is placed there), so the sensor gap
    is the rendering / geometry gap and the path gap is the dynamics gap.
    """
    actions = _open_loop_actions(seed, steps)
    kw = {"map": TWIN_MAP, "max_steps": steps + 1, "camera": True, "obs_keys": ALL_KEYS}
    envs = {b: gym.make(i, **kw).unwrapped for b, i in (("2d", "priorlib/NavContinuous-v0"),
                                                        ("pybullet", "priorlib/NavContinuousBullet-v0"))}
    paths: dict[str, list[np.ndarray]] = {b: [] for b in envs}
    ends: dict[str, int] = {}
    for b, env in envs.items():
        env.reset(seed=seed, options={"start": TWIN_START, "target": TWIN_TARGET})
        paths[b].append(env.pose)
        for k, a in enumerate(actions):
            _, _, te, tr, _ = env.step(a)
            paths[b].append(env.pose)
            if te or tr:
                ends[b] = k + 1
                break
        else:
            ends[b] = steps
    n = min(len(p) for p in paths.values())
    p2, pb_ = np.array(paths["2d"][:n]), np.array(paths["pybullet"][:n])
    gap = np.hypot(*(p2[:, :2] - pb_[:, :2]).T)
    # sensors at matched poses: put the twin robot where the 2-D robot was
    lidar_err, cam_err = [], []
    for k in range(0, n, max(1, n // 10)):
        pose = tuple(float(v) for v in p2[k])
        try:
            o2, _ = envs["2d"].reset(seed=seed, options={"start": pose, "target": TWIN_TARGET})
            ob, _ = envs["pybullet"].reset(seed=seed, options={"start": pose, "target": TWIN_TARGET})
        except ValueError:
            continue
        lidar_err.append(float(np.sqrt(np.mean((o2["lidar"] - ob["lidar"]) ** 2))))
        cam_err.append(float(np.mean(np.abs(o2["camera"].astype(float) - ob["camera"].astype(float)))))
    for env in envs.values():
        env.close()
    metrics = {"steps_2d": ends["2d"], "steps_twin": ends["pybullet"],
               "final_gap_m": float(gap[-1]), "max_gap_m": float(gap.max()),
               "path_length_2d_m": float(np.sum(np.hypot(*np.diff(p2[:, :2], axis=0).T))),
               "path_length_twin_m": float(np.sum(np.hypot(*np.diff(pb_[:, :2], axis=0).T))),
               "lidar_rmse_median_m": float(np.median(lidar_err)), "lidar_rmse_max_m": float(np.max(lidar_err)),
               "camera_mean_abs_diff": float(np.mean(cam_err)), "sensor_probes": len(lidar_err)}
    return metrics, {"path_2d": p2, "path_twin": pb_}


def run_twin(store: ResultStore, prof: WorldsProfile) -> ExperimentRecord:
    """One open-loop drive per seed in both worlds."""
    rec = store.experiment("twin_gap", {"map": TWIN_MAP, "start": TWIN_START, "steps": prof.twin_steps,
                                        "robot": "turtlebot3_waffle_pi"}, seeds=list(prof.seeds))
    store.run_units(rec, [TwinUnit(s, prof.twin_steps) for s in prof.seeds], lambda u: twin_drive(u.seed, u.steps))
    keys = ("final_gap_m", "max_gap_m", "lidar_rmse_median_m", "camera_mean_abs_diff")
    rec.finish({k: rec.mean_over_seeds("", k) for k in keys})
    return rec


def twin_table(rec: ExperimentRecord) -> str:
    """Per-seed path and sensor gaps between the 2-D world and the twin."""
    rows = []
    for s in rec.seeds:
        m = rec.metrics(UnitKey("", s))
        rows.append((s, f"{m['steps_2d']}/{m['steps_twin']}", m["path_length_2d_m"], m["path_length_twin_m"],
                     m["final_gap_m"], f"{m['lidar_rmse_median_m']:.4f}/{m['lidar_rmse_max_m']:.3f}",
                     m["camera_mean_abs_diff"]))
    return text_table(("seed", "steps 2d/twin", "path 2d (m)", "path twin (m)", "final gap (m)",
                       "LiDAR RMSE median/max (m)", "camera |diff|"), rows, ("", "", ".2f", ".2f", ".3f", "", ".1f"),
                      align=">>>>>>>")

