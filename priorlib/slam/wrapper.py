"""Run SLAM inside any navigation-world env: the map, pose estimate, entropy and completeness for rewards and observations.

Every step feeds the env's noisy odometry pose (``info["odom_pose"]``) and LiDAR scan to a
:class:`~priorlib.slam.mapper.Mapper`. ``info["slam"]`` then carries the pose estimate, the map's
binary entropy, the Eq. 8.13 sum (whole grid and interior-normalised) and the completeness ζ.
Optional observation keys (Eq. 9.1): ``slam_pose`` (the estimate), ``map_left`` (1 − ζ) and
``steps_left`` (fraction of the episode's steps left). An optional map reward, times
``map_weight``, is added to the env's reward on non-terminal steps (and on truncated ones unless
``map_reward_on_truncation=False``):

* ``entropy_reduction``: H_{t−1} − H_t in nats (the information-gain reward of Eq. 9.6, signed so
  that reducing the map's uncertainty pays);
* ``completeness_gain``: ζ_t − ζ_{t−1} (the oracle reward of Eq. 9.5);
* ``entropy_8_13``: the Eq. 8.13 sum itself over the whole grid (≤ 0);
* ``entropy_8_13_interior``: r3_int, the Eq. 8.13 sum over the map's interior cells (ground truth
  not OUTSIDE) divided by their number: −½ ln 2 while the interior is unknown, 0 once it is certain.

Sign of the Eq. 8.13 terms (spec ch08 §1.2, A8.1). Both terms are ≤ 0, and ``map_weight``
carries the sign. **Primary reading:** ``map_weight = +λ_H``. The reward gains λ_H · r3 ≤ 0, a
penalty on the entropy still left, which rises to 0 as the map is uncovered; this matches the
thesis's text ("positively rewarded if it reduces the uncertainties", L10186–10190). **Literal
ablation:** ``map_weight = −λ_H``, Eq. 8.14 as printed (−λ_H · r3 ≥ 0). That pays a bonus that
*grows* with the map's uncertainty, which contradicts the text.

Eq. 8.14 pays exactly r_crashed at a timeout, so chapter 8 sets ``map_reward_on_truncation=False``
and no map term is added on the truncated step. The default (True) keeps the older behaviour: the
term is added on every step that is not terminated.

With ``complete_at`` = C, an episode ends once ζ ≥ C, paying ``r_complete`` (Eqs 9.2, 9.4–9.6).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from priorlib.slam.mapper import Mapper, SlamConfig

MAP_REWARDS = ("none", "entropy_reduction", "completeness_gain", "entropy_8_13", "entropy_8_13_interior")
SLAM_OBS_KEYS = ("slam_pose", "map_left", "steps_left")
POSE_FRAMES = ("world", "start")


def relative_pose(pose: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """``pose`` (x, y, θ) in the frame of ``origin``: gmapping's map frame, which starts at the robot's first pose
    (x along its first heading), θ wrapped to [−π, π)."""
    c, s = np.cos(origin[2]), np.sin(origin[2])
    dx, dy = pose[0] - origin[0], pose[1] - origin[1]
    return np.array([c * dx + s * dy, -s * dx + c * dy, (pose[2] - origin[2] + np.pi) % (2 * np.pi) - np.pi])


def slam_obs_spaces(size: tuple[float, float], pose_frame: str = "world", pose_bound: float = 15.0
                    ) -> dict[str, spaces.Box]:
    """The Boxes of the SLAM observation keys: the pose estimate in the world frame (bounded by the map's ``size``
    around it) or in the start frame (±``pose_bound`` m, the same in every map, so a policy scaled in one apartment
    sees the same scale in another), the map left and the steps left."""
    if pose_frame not in POSE_FRAMES:
        raise ValueError(f"unknown pose_frame {pose_frame!r}; available: {', '.join(POSE_FRAMES)}")
    if not pose_bound > 0:
        raise ValueError(f"pose_bound must be > 0 (m), got {pose_bound}")
    w, h = size
    lo, hi = ((-w, -h), (2 * w, 2 * h)) if pose_frame == "world" else ((-pose_bound,) * 2, (pose_bound,) * 2)
    return {"slam_pose": spaces.Box(np.array([*lo, -np.pi], np.float32), np.array([*hi, np.pi], np.float32),
                                    dtype=np.float32),
            "map_left": spaces.Box(0.0, 1.0, (1,), np.float32),
            "steps_left": spaces.Box(0.0, 1.0, (1,), np.float32)}


class SlamWrapper(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """SLAM (``slam``: a :class:`SlamConfig` or its keywords) inside a :class:`~priorlib.envs.NavigationEnv`.

    ``map_weight`` multiplies the map reward and carries its sign: on ``entropy_8_13_interior`` use +λ_H
    (primary: a penalty on the entropy left) or −λ_H (Eq. 8.14 as printed: a bonus that grows with the
    uncertainty); see the module docs. ``map_reward_on_truncation=False`` adds no map term on truncated
    (timeout) steps, as on terminated ones. ``pose_frame="start"`` observes the pose estimate relative to the
    episode's first pose (:func:`relative_pose`, bounded by ±``pose_bound`` m)."""

    def __init__(self, env: gym.Env, slam: SlamConfig | dict[str, Any] | None = None,
                 obs_keys: tuple[str, ...] = (), map_reward: str = "none", map_weight: float = 1.0,
                 complete_at: float | None = None, r_complete: float = 100.0, seed: int = 0,
                 map_reward_on_truncation: bool = True, pose_frame: str = "world", pose_bound: float = 15.0):
        gym.utils.RecordConstructorArgs.__init__(self, slam=slam, obs_keys=obs_keys, map_reward=map_reward,
                                                 map_weight=map_weight, complete_at=complete_at,
                                                 r_complete=r_complete, seed=seed,
                                                 map_reward_on_truncation=map_reward_on_truncation,
                                                 pose_frame=pose_frame, pose_bound=pose_bound)
        gym.Wrapper.__init__(self, env)
        base = env.unwrapped
        if not hasattr(base, "task") or not hasattr(base.task, "lidar_cfg"):
            raise ValueError("SlamWrapper needs a navigation-world env (priorlib.envs.NavigationEnv)")
        if not isinstance(env.observation_space, spaces.Dict):
            raise ValueError("SlamWrapper needs the env's Dict observations (wrap it before SelectObs / FlattenObs)")
        self.slam_cfg = slam if isinstance(slam, SlamConfig) else SlamConfig.from_kwargs(**(slam or {}))
        bad = [k for k in obs_keys if k not in SLAM_OBS_KEYS]
        if bad:
            raise ValueError(f"unknown SLAM observation key(s) {bad}; available: {', '.join(SLAM_OBS_KEYS)}")
        if map_reward not in MAP_REWARDS:
            raise ValueError(f"unknown map_reward {map_reward!r}; available: {', '.join(MAP_REWARDS)}")
        if complete_at is not None and not 0 < complete_at <= 1:
            raise ValueError(f"complete_at must be in (0, 1], got {complete_at}")
        self.obs_keys, self.map_reward, self.map_weight = tuple(obs_keys), map_reward, float(map_weight)
        self.complete_at, self.r_complete = complete_at, float(r_complete)
        self.map_reward_on_truncation = bool(map_reward_on_truncation)
        self.seed = int(seed)
        lidar = base.task.lidar_cfg
        self.mapper = Mapper(self.slam_cfg, base.task.spec, lidar.angles, lidar.max_range, seed)
        extra = slam_obs_spaces(base.task.spec.size, pose_frame, pose_bound)
        self.pose_frame = pose_frame
        self._origin = np.zeros(3)
        self.observation_space = spaces.Dict({**env.observation_space.spaces, **{k: extra[k] for k in self.obs_keys}})
        self._prev = (0.0, 0.0)

    # ---- helpers --------------------------------------------------------------------------------
    def _augment(self, obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        out = dict(obs)
        base = self.env.unwrapped
        if "slam_pose" in self.obs_keys:
            pose = self.mapper.pose if self.pose_frame == "world" else relative_pose(self.mapper.pose, self._origin)
            out["slam_pose"] = pose.astype(np.float32)
        if "map_left" in self.obs_keys:
            out["map_left"] = np.array([1.0 - self.mapper.completeness], np.float32)
        if "steps_left" in self.obs_keys:
            left = 1.0 - base.task.steps[0] / base.cfg.max_steps
            out["steps_left"] = np.array([max(0.0, left)], np.float32)
        return out

    def slam_info(self) -> dict[str, Any]:
        """What the mapper knows now."""
        m = self.mapper
        return {"pose": m.pose, "entropy": m.entropy, "entropy_8_13": m.entropy_8_13,
                "entropy_8_13_interior": m.entropy_8_13_interior, "completeness": m.completeness,
                "updated": m.updated}

    def _map_term(self, ent: float, zeta: float) -> float:
        """The chosen map reward of this step, before ``map_weight``."""
        if self.map_reward == "entropy_reduction":
            return self._prev[0] - ent
        if self.map_reward == "completeness_gain":
            return zeta - self._prev[1]
        if self.map_reward == "entropy_8_13":
            return self.mapper.entropy_8_13
        if self.map_reward == "entropy_8_13_interior":
            return self.mapper.entropy_8_13_interior
        return 0.0

    # ---- gym API --------------------------------------------------------------------------------
    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        if kwargs.get("seed") is not None:      # a seeded reset fixes the filter's noise too
            self.mapper.reseed([int(kwargs["seed"]), self.seed])
        base = self.env.unwrapped
        self.mapper.reset(base.pose, base.lidar_ranges(obs), odom_pose=base.task.odom_pose[0])
        self._origin = np.array(self.mapper.pose, dtype=float)
        self._prev = (self.mapper.entropy, self.mapper.completeness)
        info = dict(info, slam=self.slam_info())
        return self._augment(obs), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        base = self.env.unwrapped
        self.mapper.step(info["odom_pose"], base.lidar_ranges(obs), true_pose=base.pose)
        ent, zeta = self.mapper.entropy, self.mapper.completeness
        if not terminated:
            if self.map_reward != "none" and (self.map_reward_on_truncation or not truncated):
                reward += self.map_weight * self._map_term(ent, zeta)
            if self.complete_at is not None and zeta >= self.complete_at:
                terminated, truncated = True, False
                reward = self.r_complete
                info["outcome"] = "map_completed"
        self._prev = (ent, zeta)
        info["slam"] = self.slam_info()
        return self._augment(obs), float(reward), terminated, truncated, info
