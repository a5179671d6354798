"""Figures of the navigation world: the thesis's maps (reconstructed), sensor views, lights off, the twin."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import matplotlib.pyplot as plt
import numpy as np

from priorlib.envs.maps import load_map
from priorlib.envs.render import draw_map
from priorlib.plotting import PALETTE, savefig, use_house_style
from priorlib.report.store import UnitKey

ALL_KEYS = ("lidar", "camera", "pose", "target", "target_rel", "prev_action")


def maps_figure(names: tuple[str, ...], path: Path, title: str, ncols: int | None = None) -> plt.Figure:
    """Top-down drawings of maps side by side, starts as green rectangles and targets as red circles."""
    use_house_style()
    ncols = ncols or len(names)
    nrows = int(np.ceil(len(names) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.4 * ncols, 3.2 * nrows), squeeze=False)
    for ax, name in zip(axes.flat, names):
        m = load_map(name)
        draw_map(ax, m)
        ax.set_title(f"{name}\n{m.size[0]:g} m x {m.size[1]:g} m, {m.interior_area:g} m²", fontsize=8)
        ax.grid(False)
    for ax in list(axes.flat)[len(names):]:
        ax.axis("off")
    fig.suptitle(title, fontsize=9)
    savefig(fig, path)
    return fig


def camera_views(names: tuple[str, ...], path: Path, title: str, width: int, height: int) -> plt.Figure:
    """What the robot's camera sees from each map's first start pose (2-D ray caster)."""
    use_house_style()
    fig, axes = plt.subplots(1, len(names), figsize=(3.0 * len(names), 2.6), squeeze=False)
    for ax, name in zip(axes[0], names):
        m = load_map(name)
        env = gym.make("priorlib/NavDiscrete-v0", map=name, camera=True, camera_width=width, camera_height=height,
                       obs_keys=("camera",)).unwrapped
        start = m.starts[0] if m.starts else None
        target = m.targets[0] if m.targets else None
        obs, _ = env.reset(seed=0, options={"start": start, "target": target})
        ax.imshow(obs["camera"])
        ax.set_title(f"{name} from its start", fontsize=8)
        ax.axis("off")
    fig.suptitle(title, fontsize=9)
    savefig(fig, path)
    return fig


def arena_figure(path: Path, width: int, height: int) -> plt.Figure:
    """Fig. 6.9: the arena with its purple target (top-down) and what the onboard camera sees."""
    use_house_style()
    m = load_map("ch6_arena")
    env = gym.make("priorlib/NavDiscrete-v0", map="ch6_arena", robot="pioneer_p3dx", camera=True,
                   camera_width=width, camera_height=height, obs_keys=("camera", "pose")).unwrapped
    start, target = (1.5, 1.2, 0.9), m.targets[0]
    obs, _ = env.reset(seed=0, options={"start": start, "target": target})
    fig, axes = plt.subplots(1, 2, figsize=(7.4, 3.4))
    draw_map(axes[0], m, targets=False)
    axes[0].add_patch(plt.Circle(target, env.cfg.target_radius, color=env.cfg.target_colour))
    axes[0].add_patch(plt.Circle(start[:2], env.task.robot.radius, color="0.2"))
    axes[0].annotate("", (start[0] + 0.6 * np.cos(start[2]), start[1] + 0.6 * np.sin(start[2])), start[:2],
                     arrowprops={"arrowstyle": "->", "color": "white", "lw": 1.5})
    axes[0].set_title("(a) robot navigation task (Pioneer P3-DX)", fontsize=8)
    axes[0].grid(False)
    axes[1].imshow(obs["camera"])
    axes[1].set_title(f"(b) camera observation ({width}x{height})", fontsize=8)
    axes[1].axis("off")
    fig.suptitle("Fig. 6.9 (reconstruction): reach the purple target from camera images", fontsize=9)
    savefig(fig, path)
    return fig


def sensors_figure(path: Path, map_name: str, start: tuple[float, float, float], width: int, height: int
                   ) -> plt.Figure:
    """Top-down view with the LiDAR rays, the 100 ranges on a polar axis, and the camera image."""
    use_house_style()
    env = gym.make("priorlib/NavDiscrete-v0", map=map_name, camera=True, camera_width=width, camera_height=height,
                   obs_keys=ALL_KEYS, lidar_beams=100, render_mode="rgb_array").unwrapped
    obs, _ = env.reset(seed=0, options={"start": start})
    for _ in range(8):
        obs, *_ = env.step(0)
    fig = plt.figure(figsize=(11, 3.6))
    ax0 = fig.add_subplot(1, 3, 1)
    ax0.imshow(env.render())
    ax0.set_title(f"{map_name}: robot, 100 LiDAR rays, target, path", fontsize=8)
    ax0.axis("off")
    ax1 = fig.add_subplot(1, 3, 2, projection="polar")
    ax1.plot(np.append(env.task.lidar_cfg.angles, 0), np.append(obs["lidar"], obs["lidar"][0]), color=PALETTE[0])
    ax1.set_title("LiDAR ranges (m), 0 = heading", fontsize=8)
    ax2 = fig.add_subplot(1, 3, 3)
    ax2.imshow(obs["camera"])
    ax2.set_title(f"RGB camera, 60° FOV ({width}x{height})", fontsize=8)
    ax2.axis("off")
    savefig(fig, path)
    return fig


def lights_figure(path: Path, map_name: str, start: tuple[float, float, float], width: int, height: int
                  ) -> plt.Figure:
    """The same camera view with lights on, dimmed, off, and with moving distractors."""
    use_house_style()
    cases = [("lights on", {"light": 1.0}), ("dimmed (0.5)", {"light": 0.5}), ("lights off (0.1)", {"light": 0.1}),
             ("3 moving distractors", {"light": 1.0, "distractors": 3})]
    fig, axes = plt.subplots(1, len(cases), figsize=(3.0 * len(cases), 2.6))
    for ax, (label, kw) in zip(axes, cases):
        env = gym.make("priorlib/NavDiscrete-v0", map=map_name, camera=True, camera_width=width,
                       camera_height=height, obs_keys=("camera",), **kw).unwrapped
        obs, _ = env.reset(seed=1, options={"start": start})
        for _ in range(5):
            obs, *_ = env.step(1)
        ax.imshow(obs["camera"])
        ax.set_title(f"{label}: mean {obs['camera'].mean():.0f}", fontsize=8)
        ax.axis("off")
    savefig(fig, path)
    return fig


def twin_figure(path: Path, rec, seeds: tuple[int, ...], map_name: str, start: tuple[float, float, float],
                width: int, height: int) -> plt.Figure:
    """The 2-D world beside its pybullet twin: camera and LiDAR at one pose, and open-loop paths per seed."""
    use_house_style()
    fig = plt.figure(figsize=(12, 3.6))
    obs = {}
    for backend, env_id in (("2-D ray caster", "priorlib/NavDiscrete-v0"),
                            ("pybullet twin", "priorlib/NavDiscreteBullet-v0")):
        env = gym.make(env_id, map=map_name, camera=True, camera_width=width, camera_height=height,
                       obs_keys=ALL_KEYS).unwrapped
        obs[backend], _ = env.reset(seed=0, options={"start": start})
        env.close()
    for i, (backend, o) in enumerate(obs.items()):
        ax = fig.add_subplot(1, 4, i + 1)
        ax.imshow(o["camera"])
        ax.set_title(f"{backend} camera", fontsize=8)
        ax.axis("off")
    ax = fig.add_subplot(1, 4, 3)
    angles = np.rad2deg(np.arange(100) * 2 * np.pi / 100)
    for (backend, o), style in zip(obs.items(), ("-", "--")):
        ax.plot(angles, o["lidar"], style, label=backend)
    ax.set_xlabel("beam angle (deg from heading)")
    ax.set_ylabel("range (m)")
    ax.set_title("LiDAR at the same pose", fontsize=8)
    ax.legend(fontsize=7)
    ax = fig.add_subplot(1, 4, 4)
    draw_map(ax, load_map(map_name), starts=False, targets=False, wall_width=1.5)
    for k, s in enumerate(seeds):
        p2, pb_ = rec.curve(UnitKey("", s), "path_2d"), rec.curve(UnitKey("", s), "path_twin")
        ax.plot(p2[:, 0], p2[:, 1], "-", color=PALETTE[k % len(PALETTE)], lw=1.2, label="2-D" if k == 0 else None)
        ax.plot(pb_[:, 0], pb_[:, 1], "--", color=PALETTE[k % len(PALETTE)], lw=1.2,
                label="twin" if k == 0 else None)
    ax.set_title("same open-loop commands, one colour per seed", fontsize=8)
    ax.legend(fontsize=7)
    ax.grid(False)
    savefig(fig, path)
    return fig


def procedural_figure(path: Path, count: int) -> plt.Figure:
    """Seeded procedural rooms (top row) and apartments (bottom row)."""
    use_house_style()
    fig, axes = plt.subplots(2, count, figsize=(3.4 * count, 6.2), squeeze=False)
    for k in range(count):
        for row, kind in enumerate(("room", "apartment")):
            m = load_map(f"procedural-{kind}-{k}")
            draw_map(axes[row, k], m)
            axes[row, k].set_title(f"{m.name}: {m.interior_area:.1f} m²", fontsize=8)
            axes[row, k].grid(False)
    fig.suptitle("Procedural maps for generalisation tests (seeded)", fontsize=9)
    savefig(fig, path)
    return fig


def _draw_classes(ax, classes: np.ndarray, origin: np.ndarray, resolution: float = 0.05) -> None:
    """An occupancy class raster: unknown grey, free white, occupied black."""
    from matplotlib.colors import ListedColormap

    ny, nx = classes.shape
    extent = (origin[0], origin[0] + nx * resolution, origin[1], origin[1] + ny * resolution)
    ax.imshow(classes, origin="lower", extent=extent, cmap=ListedColormap(["#b8b8b8", "white", "black"]),
              vmin=-1, vmax=1, interpolation="nearest", zorder=0)


def slam_figure(path: Path, rec, key: str, map_name: str) -> plt.Figure:
    """One logged drive: the dead-reckoning map, the RBPF map with its particles, and true / estimated paths."""
    use_house_style()
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.9))
    origin = rec.curve(key, "origin")
    true, est, odom = rec.curve(key, "true"), rec.curve(key, "estimate"), rec.curve(key, "odom")
    m = rec.metrics(key)
    spec = load_map(map_name)
    for ax, mode, title in ((axes[0], "odometry", "map from dead reckoning"), (axes[1], "rbpf", "RBPF SLAM map")):
        _draw_classes(ax, rec.curve(key, f"classes_{mode}"), origin)
        ax.set_title(f"{title}: cell accuracy {m[f'cell_accuracy_{mode}']:.3f}", fontsize=8)
    parts = rec.curve(key, "particles")
    axes[1].plot(parts[:, 0], parts[:, 1], ".", color=PALETTE[1], ms=3, label="particles (end)")
    axes[1].legend(fontsize=7, loc="upper right")
    draw_map(axes[2], spec, starts=False, targets=False, wall_width=1.2)
    axes[2].plot(true[:, 0], true[:, 1], "-", color="black", lw=1.0, label="true")
    axes[2].plot(est[:, 0], est[:, 1], "-", color=PALETTE[0], lw=0.9, label=f"RBPF (ATE {m['ate_rbpf_m']:.3f} m)")
    axes[2].plot(odom[:, 0], odom[:, 1], "--", color=PALETTE[3], lw=0.9,
                 label=f"dead reckoning (ATE {m['ate_odometry_m']:.3f} m)")
    axes[2].legend(fontsize=7, loc="upper right")
    axes[2].set_title(f"{m['drive_m']:.0f} m drive through random goals", fontsize=8)
    w, h = spec.size
    for ax in axes:
        ax.set_xlim(-0.3, w + 0.3)
        ax.set_ylim(-0.3, h + 0.3)
        ax.set_aspect("equal")
        ax.grid(False)
    fig.suptitle(f"{map_name}: RBPF SLAM (gmapping-style) against dead reckoning on the same log", fontsize=9)
    savefig(fig, path)
    return fig


def exploration_figure(path: Path, rec, units: list) -> plt.Figure:
    """Frontier exploration: the final RBPF map and the path of each run (``units``: its ExplorationUnits), and
    completeness against time."""
    use_house_style()
    keys = [u.key for u in units]
    fig, axes = plt.subplots(1, len(keys) + 1, figsize=(3.8 * (len(keys) + 1), 3.6), squeeze=False)
    for k, (ax, key, unit) in enumerate(zip(axes[0], keys, units)):
        m = rec.metrics(key)
        spec = load_map(unit.map)
        _draw_classes(ax, rec.curve(key, "classes"), rec.curve(key, "origin"))
        true = rec.curve(key, "true")
        ax.plot(true[:, 0], true[:, 1], "-", color=PALETTE[k % len(PALETTE)], lw=0.8)
        ax.plot(*true[0, :2], "o", color="#1a9641", ms=5)
        ax.set_title(f"{key}: {100 * m['completeness']:.1f} % in {m['path_m']:.0f} m", fontsize=8)
        w, h = spec.size
        ax.set_xlim(-0.3, w + 0.3)
        ax.set_ylim(-0.3, h + 0.3)
        ax.set_aspect("equal")
        ax.grid(False)
    ax = axes[0][-1]
    for k, key in enumerate(keys):
        c = rec.curve(key, "completeness")
        ax.plot(np.arange(len(c)) / 10.0, 100 * c, color=PALETTE[k % len(PALETTE)], label=key)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("map completeness ζ (%)")
    ax.legend(fontsize=7)
    fig.suptitle("Frontier exploration (explore_lite semantics, move_base with DWA, RBPF SLAM)", fontsize=9)
    savefig(fig, path)
    return fig
