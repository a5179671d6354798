"""Gymnasium target-reaching environments on the 2-D world or its pybullet twin, and their registered ids."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from priorlib.envs.task import NavConfig, NavTask


class NavigationEnv(gym.Env):
    """Steer a differential-drive robot to a target without touching walls (one robot).

    Keyword arguments are the fields of :class:`~priorlib.envs.task.NavConfig`. ``reset(seed=...,
    options={"start": (x, y, θ), "target": (x, y)})`` fixes an episode; ``info["outcome"]`` is
    'reached', 'crashed' or 'timeout' on the last step of an episode, and ``info["odometry"]`` the
    step's noisy odometry increment (δrot1, δtrans, δrot2).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, render_mode: str | None = None, **kwargs: Any):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"unknown render_mode {render_mode!r}; available: rgb_array")
        self.cfg = NavConfig.from_kwargs(**kwargs)
        self.task = NavTask(self.cfg, 1)
        self.observation_space = self.task.obs_space
        self.action_space = self.task.act_space
        self.render_mode = render_mode
        self.trajectory: list[tuple[float, float]] = []
        self._last_obs: dict[str, np.ndarray] | None = None

    @property
    def pose(self) -> np.ndarray:
        """True pose (x, y, θ) of the robot."""
        return self.task.world.pose[0].copy()

    @property
    def target(self) -> np.ndarray:
        """Target position (x, y)."""
        return self.task.target[0].copy()

    def lidar_ranges(self, obs: dict[str, np.ndarray] | None = None) -> np.ndarray:
        """The LiDAR scan at the current pose: ``obs["lidar"]`` when the observation carries one, else a fresh scan."""
        if obs is not None and "lidar" in obs:
            return np.asarray(obs["lidar"], dtype=float)
        return self.task.world.scan(self.task.lidar_cfg, self.np_random)[0]

    def _obs(self) -> dict[str, np.ndarray]:
        obs = {k: v[0] for k, v in self.task.observe(self.np_random).items()}
        self._last_obs = obs
        return obs

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.task.reset(np.array([0]), self.np_random, options)
        self.trajectory = [tuple(self.pose[:2])]
        return self._obs(), {"pose": self.pose, "target": self.target}

    def step(self, action):
        if self.cfg.actions == "continuous":
            action = np.asarray(action, dtype=float)[None]
        else:
            if isinstance(action, np.ndarray):
                action = action.reshape(())
            action = np.asarray([action])
        reward, terminated, truncated, outcomes = self.task.step(action, self.np_random)
        obs = self._obs()
        pose = self.task.world.pose[0].copy()
        self.trajectory.append((float(pose[0]), float(pose[1])))
        info: dict[str, Any] = {"pose": pose, "odometry": self.task.odom_increment[0].copy(),
                                "odom_pose": self.task.odom_pose[0].copy()}
        if outcomes[0] != "running":
            info["outcome"] = outcomes[0]
        return obs, float(reward[0]), bool(terminated[0]), bool(truncated[0]), info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from priorlib.envs.render import top_down
        scan = self._last_obs.get("lidar") if self._last_obs else None
        return top_down(self.task.spec, self.pose, self.target, self.task.robot.radius,
                        lidar=scan, lidar_angles=self.task.lidar_cfg.angles if scan is not None else None,
                        trajectory=np.asarray(self.trajectory), d_min=self.cfg.d_min)

    def close(self):
        self.task.world.close()


ENV_IDS: dict[str, dict[str, Any]] = {
    "priorlib/NavDiscrete-v0": {"actions": "discrete3"},
    "priorlib/NavDiscrete8-v0": {"actions": "discrete8"},
    "priorlib/NavContinuous-v0": {"actions": "continuous"},
    "priorlib/NavDiscreteBullet-v0": {"actions": "discrete3", "backend": "pybullet"},
    "priorlib/NavDiscrete8Bullet-v0": {"actions": "discrete8", "backend": "pybullet"},
    "priorlib/NavContinuousBullet-v0": {"actions": "continuous", "backend": "pybullet"},
}


def register_envs() -> None:
    """Register the navigation ids with Gymnasium (idempotent)."""
    for env_id, kwargs in ENV_IDS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point="priorlib.envs.navigation:NavigationEnv", kwargs=kwargs)


register_envs()
