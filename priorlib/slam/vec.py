"""SLAM for every robot of a batched navigation VecEnv: one mapper per robot, the map reward, SB3 auto-reset.

:class:`SlamVecEnv` is :class:`~priorlib.slam.wrapper.SlamWrapper` for a
:class:`~priorlib.envs.vec.BatchedNavVecEnv`: each robot's mapper gets that robot's odometry pose, raw LiDAR
ranges and true pose every step, ``map_weight`` × the map term (:data:`~priorlib.slam.wrapper.MAP_REWARDS`,
computed by SlamWrapper's own code) is added to its reward on steps that are not terminated (and on truncated
ones only with ``map_reward_on_truncation``), and ``infos[i]["slam"]`` carries its stats. When a robot's
episode ends the step's scan still goes into the old map (the stats and the timeout's map term use it), then
its mapper is reset with the new episode's first scan; the other robots' maps are untouched. As SlamWrapper does,
``obs_keys`` adds the estimate ``slam_pose``, ``map_left`` (1 − ζ) and ``steps_left`` to the observation (a finished
episode's terminal observation carries its last values), and ``complete_at`` ends a robot's episode once ζ ≥ it,
paying ``r_complete`` alone (outcome ``map_completed``; the batched env starts that robot's next episode).
:class:`CuriosityVecEnv` adds chapter 9's curiosity reward on top.

Order: SlamVecEnv goes *inside* :class:`~priorlib.envs.vec.FlattenVecObs`, on the Dict observations, where the
LiDAR is still in metres (FlattenVecObs scales it to [-1, 1]) and the finished episodes' terminal observations
are still Dicts; FlattenVecObs then converts both as for any batched env::

    FlattenVecObs(SlamVecEnv(BatchedNavVecEnv(8, seed=0, **kw), {"mode": "known_pose"},
                             map_reward="entropy_8_13_interior", map_weight=1.0,
                             map_reward_on_truncation=False), keys=kw["obs_keys"])

:func:`slam_train_env` builds exactly that from NavConfig keywords, :func:`make_slam_train_env` for a task of
:mod:`priorlib.envs.tasks`.

With one robot, the same seed and the same actions it gives SlamWrapper(NavigationEnv)'s rewards and stats
(the env draws from one generator in the same order; the tests check it).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvWrapper

from priorlib.slam.mapper import Mapper, SlamConfig
from priorlib.slam.wrapper import MAP_REWARDS, SLAM_OBS_KEYS, SlamWrapper, relative_pose, slam_obs_spaces


class _RobotSlam:
    """One robot's mapper and the previous step's (entropy, ζ): the state SlamWrapper's map-term code reads."""

    # SlamWrapper._map_term and SlamWrapper.slam_info read only ``map_reward``, ``mapper`` and ``_prev``
    map_term = SlamWrapper._map_term
    slam_info = SlamWrapper.slam_info

    def __init__(self, mapper: Mapper, map_reward: str):
        self.mapper, self.map_reward = mapper, map_reward
        self._prev = (0.0, 0.0)
        self.origin = np.zeros(3)

    def start(self, pose: np.ndarray, ranges: np.ndarray, odom_pose: np.ndarray) -> None:
        """A fresh map from an episode's first scan (its pose estimate is the start frame's origin)."""
        self.mapper.reset(pose, ranges, odom_pose=odom_pose)
        self.origin = np.array(self.mapper.pose, dtype=float)
        self._prev = (self.mapper.entropy, self.mapper.completeness)


class SlamVecEnv(VecEnvWrapper):
    """A :class:`~priorlib.slam.mapper.Mapper` (``slam``: a :class:`SlamConfig` or its keywords; default
    known_pose) per robot of a :class:`~priorlib.envs.vec.BatchedNavVecEnv`, with SlamWrapper's map reward.

    ``map_weight`` carries the sign (chapter 8: +λ_H on ``entropy_8_13_interior``); robot ``i``'s mapper is
    seeded ``seed + i`` and, on a seeded reset, ``[env seed of i, seed]`` as SlamWrapper does; ``pose_frame`` /
    ``pose_bound`` as SlamWrapper's."""

    def __init__(self, venv: VecEnv, slam: SlamConfig | dict[str, Any] | None = None, map_reward: str = "none",
                 map_weight: float = 1.0, seed: int = 0, map_reward_on_truncation: bool = True,
                 obs_keys: tuple[str, ...] = (), complete_at: float | None = None, r_complete: float = 100.0,
                 pose_frame: str = "world", pose_bound: float = 15.0):
        task = getattr(venv, "task", None)
        if task is None or not hasattr(task, "lidar_cfg") or not hasattr(task, "odom_pose"):
            raise ValueError(f"SlamVecEnv needs a priorlib.envs.vec.BatchedNavVecEnv (inside FlattenVecObs), "
                             f"got {type(venv).__name__}")
        if not isinstance(venv.observation_space, spaces.Dict):
            raise ValueError(f"SlamVecEnv needs the batched env's Dict observations (put it inside FlattenVecObs), "
                             f"got {type(venv).__name__} with {type(venv.observation_space).__name__} observations")
        if "lidar" not in venv.observation_space.spaces:
            raise ValueError(f"SlamVecEnv maps from the 'lidar' observation; the env observes only "
                             f"{', '.join(venv.observation_space.spaces)}")
        if map_reward not in MAP_REWARDS:
            raise ValueError(f"unknown map_reward {map_reward!r}; available: {', '.join(MAP_REWARDS)}")
        bad = [k for k in obs_keys if k not in SLAM_OBS_KEYS]
        if bad:
            raise ValueError(f"unknown SLAM obs_keys {bad}; available: {', '.join(SLAM_OBS_KEYS)}")
        if complete_at is not None and not 0 < complete_at <= 1:
            raise ValueError(f"complete_at must be in (0, 1], got {complete_at}")
        extra = slam_obs_spaces(task.spec.size, pose_frame, pose_bound)
        self.pose_frame = pose_frame
        super().__init__(venv, observation_space=spaces.Dict({**venv.observation_space.spaces,
                                                              **{k: extra[k] for k in obs_keys}}))
        self.obs_keys, self.complete_at, self.r_complete = tuple(obs_keys), complete_at, float(r_complete)
        self.slam_cfg = slam if isinstance(slam, SlamConfig) else \
            SlamConfig.from_kwargs(**{"mode": "known_pose", **(slam or {})})
        self.map_reward, self.map_weight = map_reward, float(map_weight)
        self.map_reward_on_truncation = bool(map_reward_on_truncation)
        self.mapper_seed = int(seed)
        self._map_return = np.zeros(self.num_envs)       # map reward of each robot's running episode so far
        lid = task.lidar_cfg
        self.robots = [_RobotSlam(Mapper(self.slam_cfg, task.spec, lid.angles, lid.max_range, self.mapper_seed + i),
                                  map_reward) for i in range(self.num_envs)]
        self._task = task

    @property
    def mappers(self) -> list[Mapper]:
        """Robot ``i``'s mapper at index ``i``."""
        return [r.mapper for r in self.robots]

    def slam_info(self, i: int) -> dict[str, Any]:
        """What robot ``i``'s mapper knows now."""
        return self.robots[i].slam_info()

    # ---- VecEnv API -----------------------------------------------------------------------------
    def reset(self):
        seeds = list(getattr(self.venv, "_seeds", [None] * self.num_envs))
        obs = self.venv.reset()
        task = self._task
        for i, robot in enumerate(self.robots):
            if seeds[i] is not None:         # a seeded reset fixes the filter's noise too
                robot.mapper.reseed([int(seeds[i]), self.mapper_seed])
            robot.start(task.world.pose[i], np.asarray(obs["lidar"][i], dtype=float), task.odom_pose[i])
        self._map_return[:] = 0.0
        self.reset_infos = [{"slam": r.slam_info()} for r in self.robots]
        return self._augment(obs)

    def _extras(self, i: int, steps: int | None = None) -> dict[str, np.ndarray]:
        """Robot ``i``'s SLAM observation keys now (its mapper; its episode's step count, or ``steps``)."""
        m, out = self.robots[i].mapper, {}
        steps = self._task.steps[i] if steps is None else steps
        if "slam_pose" in self.obs_keys:
            pose = m.pose if self.pose_frame == "world" else relative_pose(m.pose, self.robots[i].origin)
            out["slam_pose"] = pose.astype(np.float32)
        if "map_left" in self.obs_keys:
            out["map_left"] = np.array([1.0 - m.completeness], np.float32)
        if "steps_left" in self.obs_keys:
            out["steps_left"] = np.array([max(0.0, 1.0 - steps / self.venv.cfg.max_steps)], np.float32)
        return out

    def _augment(self, obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        if not self.obs_keys:
            return obs
        rows = [self._extras(i) for i in range(self.num_envs)]
        return {**obs, **{k: np.stack([r[k] for r in rows]) for k in self.obs_keys}}

    def _complete(self, i: int, obs: dict[str, np.ndarray], info: dict[str, Any], paid: float) -> None:
        """End robot ``i``'s episode at ζ ≥ complete_at: the step pays r_complete alone (``paid``: what the step paid
        before), its info is a finished episode's, and the batched env starts the robot's next episode."""
        base = self.venv
        info.update({"terminal_observation": {k: v[i].copy() for k, v in obs.items()}, "outcome": "map_completed",
                     "TimeLimit.truncated": False, "terminal_pose": self._task.world.pose[i].copy(),
                     "terminal_odom_pose": self._task.odom_pose[i].copy(),
                     "episode": {"r": float(base.episode_returns[i] - paid + self.r_complete + self._map_return[i]),
                                 "l": int(base.episode_lengths[i])}})
        self._task.reset(np.array([i]), base.rng)
        fresh = self._task.observe(base.rng, np.array([i]))
        for k in obs:
            obs[k][i] = fresh[k][0]
        base.episode_returns[i], base.episode_lengths[i] = 0.0, 0

    def step_wait(self):
        obs, reward, done, infos = self.venv.step_wait()
        task = self._task
        # a finished robot is already reset: its step's poses are in its info (BatchedNavVecEnv puts them there)
        pose = np.array([infos[i]["terminal_pose"] if done[i] else task.world.pose[i] for i in range(self.num_envs)])
        odom = np.array([infos[i]["terminal_odom_pose"] if done[i] else task.odom_pose[i]
                         for i in range(self.num_envs)])
        reward = reward.astype(np.float64)
        done = np.array(done, dtype=bool)
        for i, robot in enumerate(self.robots):
            info = infos[i]
            final = info.get("terminal_observation") if done[i] else None
            scan = obs["lidar"][i] if final is None else final["lidar"]
            robot.mapper.step(odom[i], np.asarray(scan, dtype=float), true_pose=pose[i])
            ent, zeta = robot.mapper.entropy, robot.mapper.completeness
            truncated = bool(done[i] and info.get("TimeLimit.truncated", False))
            terminated = bool(done[i]) and not truncated
            term = 0.0
            if not terminated and self.complete_at is not None and zeta >= self.complete_at:
                steps = int(info["episode"]["l"]) if truncated else int(task.steps[i])
                last = self._extras(i, steps) if self.obs_keys else {}
                if truncated:                # the timeout's own reset already ran: the episode simply completed
                    info.update({"outcome": "map_completed", "TimeLimit.truncated": False})
                    info["episode"]["r"] += self.r_complete - float(reward[i]) + self._map_return[i]
                else:
                    self._complete(i, obs, info, float(reward[i]))
                    done[i] = True
                reward[i] = self.r_complete
                robot._prev = (ent, zeta)
                info["slam"] = robot.slam_info()
                info["terminal_observation"] = {**info["terminal_observation"], **last}
                self._map_return[i] = 0.0
                robot.start(task.world.pose[i], np.asarray(obs["lidar"][i], dtype=float), task.odom_pose[i])
                continue
            if not terminated and self.map_reward != "none" and (self.map_reward_on_truncation or not truncated):
                term = self.map_weight * robot.map_term(ent, zeta)
                reward[i] += term
            robot._prev = (ent, zeta)
            info["slam"] = robot.slam_info()
            if done[i] and self.obs_keys:    # the finished episode's last SLAM keys, before the mapper restarts
                info["terminal_observation"] = {**info["terminal_observation"],
                                                **self._extras(i, int(info["episode"]["l"]))}
            if "episode" in info:            # the returned episode return is what the agent was paid
                info["episode"]["r"] += term + self._map_return[i]
                info["episode"]["map_r"] = term + self._map_return[i]
            self._map_return[i] = 0.0 if done[i] else self._map_return[i] + term
            if done[i]:                      # the new episode's first scan starts a fresh map
                robot.start(task.world.pose[i], np.asarray(obs["lidar"][i], dtype=float), task.odom_pose[i])
        return self._augment(obs), reward.astype(np.float32), done, infos


class CuriosityVecEnv(VecEnvWrapper):
    """Chapter 9's curiosity reward (:mod:`priorlib.rewards.curiosity`, Eq. 9.3) for every robot of a
    :class:`SlamVecEnv`: each robot's novelty buffer starts from its SLAM pose estimate at an episode's start, and
    every step that does not end its episode in a crash or a completion adds α × the mean distance of a novel
    estimated position (0 otherwise; a position whose LiDAR minimum is within the near-wall distance is not novel).
    Goes inside :class:`~priorlib.envs.vec.FlattenVecObs`, on the Dict observations (LiDAR in metres)."""

    def __init__(self, venv: SlamVecEnv, cfg: Any = None, seed: int = 0):
        from priorlib.rewards.curiosity import CuriosityConfig, CuriosityReward

        if not isinstance(venv, SlamVecEnv):
            raise ValueError(f"CuriosityVecEnv needs a SlamVecEnv (the pose estimate), got {type(venv).__name__}")
        super().__init__(venv)
        cfg = cfg if cfg is None or isinstance(cfg, CuriosityConfig) else CuriosityConfig(**cfg)
        self.curiosity = [CuriosityReward(cfg, seed + i) for i in range(self.num_envs)]
        self.last_reward = np.zeros(self.num_envs)

    def reset(self):
        obs = self.venv.reset()
        for i, c in enumerate(self.curiosity):
            c.start(self.venv.slam_info(i)["pose"][:2])
        return obs

    def step_wait(self):
        obs, reward, done, infos = self.venv.step_wait()
        reward = reward.astype(np.float64)
        self.last_reward[:] = 0.0
        for i, c in enumerate(self.curiosity):
            info = infos[i]
            if done[i] and not info.get("TimeLimit.truncated", False):
                pass                                    # a crash or a completion pays its terminal value alone
            else:
                final = info.get("terminal_observation") if done[i] else None
                scan = obs["lidar"][i] if final is None else final["lidar"]
                r, novel = c.step(np.asarray(info["slam"]["pose"][:2]), float(np.min(scan)))
                reward[i] += r
                self.last_reward[i] = r
                info["curiosity"] = {"reward": r, "novel": novel, "buffer": len(c.buffer)}
            if done[i]:
                c.start(self.venv.slam_info(i)["pose"][:2])
        return obs, reward.astype(np.float32), done, infos


def slam_train_env(nav_kwargs: dict[str, Any], n_envs: int, seed: int, slam: SlamConfig | dict[str, Any] | None,
                   map_reward: str, map_weight: float, map_reward_on_truncation: bool,
                   slam_obs_keys: tuple[str, ...], timeouts_terminal: bool, complete_at: float | None = None,
                   r_complete: float = 100.0, curiosity: Any = None, pose_frame: str = "world") -> VecEnv:
    """``n_envs`` robots of the NavConfig keywords ``nav_kwargs`` stepped together, a :class:`SlamVecEnv` per robot
    over them, chapter 9's curiosity reward if ``curiosity`` (a :class:`~priorlib.rewards.curiosity.CuriosityConfig`,
    its keywords, or True for the defaults), the task's and the SLAM observation keys flattened and scaled; its
    ``timeouts_terminal`` as given (whether the replay buffer must not bootstrap through timeouts)."""
    from priorlib.envs.vec import BatchedNavVecEnv, FlattenVecObs

    if n_envs < 1:
        raise ValueError(f"n_envs must be >= 1, got {n_envs}")
    inner = SlamVecEnv(BatchedNavVecEnv(n_envs, seed=seed, **nav_kwargs), slam, map_reward=map_reward,
                       map_weight=map_weight, seed=seed, map_reward_on_truncation=map_reward_on_truncation,
                       obs_keys=tuple(slam_obs_keys), complete_at=complete_at, r_complete=r_complete,
                       pose_frame=pose_frame)
    if curiosity is not None and curiosity is not False:
        inner = CuriosityVecEnv(inner, None if curiosity is True else curiosity, seed=seed)
    env = FlattenVecObs(inner, keys=tuple(nav_kwargs["obs_keys"]) + tuple(slam_obs_keys))
    env.timeouts_terminal = bool(timeouts_terminal)
    return env


def make_slam_train_env(task: str, n_envs: int, seed: int, slam: SlamConfig | dict[str, Any] | None = None,
                        map_reward: str = "entropy_8_13_interior", map_weight: float = 1.0,
                        map_reward_on_truncation: bool = False, slam_obs_keys: tuple[str, ...] = (),
                        complete_at: float | None = None, r_complete: float = 100.0, curiosity: Any = None,
                        pose_frame: str = "world", **overrides: Any) -> VecEnv:
    """:func:`~priorlib.envs.tasks.make_train_env` with a :class:`SlamVecEnv` under the flattening
    (defaults: chapter 8's entropy agent, known_pose, +1.0 × r3_int, no map term at a timeout): :func:`slam_train_env`
    for a task of :mod:`priorlib.envs.tasks`; ``slam_obs_keys`` are appended to the task's observation,
    ``complete_at`` ends an episode at that map completeness paying ``r_complete``, and ``curiosity`` adds chapter
    9's curiosity reward (:class:`CuriosityVecEnv`); ``pose_frame`` as :class:`SlamVecEnv`'s."""
    from priorlib.envs.tasks import task_kwargs, timeout_is_terminal

    return slam_train_env(task_kwargs(task, **overrides), n_envs, seed, slam, map_reward, map_weight,
                          map_reward_on_truncation, tuple(slam_obs_keys), timeout_is_terminal(task, **overrides),
                          complete_at=complete_at, r_complete=r_complete, curiosity=curiosity, pose_frame=pose_frame)
