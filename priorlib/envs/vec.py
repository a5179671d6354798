"""An SB3 VecEnv that steps N robots of the 2-D world with one set of array operations, and its flattening wrapper."""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvWrapper

from priorlib.envs.task import NavConfig, NavTask
from priorlib.envs.wrappers import BoxEntries  # noqa: F401  (re-exported for the batched wrappers)


class BatchedNavVecEnv(VecEnv):
    """``num_envs`` independent target-reaching episodes in one 2-D world, auto-reset the SB3 way.

    One random generator serves the batch; ``seed(s)`` (or ``reset`` after ``seed``) makes runs repeatable.
    Finished episodes put ``terminal_observation``, ``outcome``, ``TimeLimit.truncated`` and the robot's last true and
    odometry poses (``terminal_pose``, ``terminal_odom_pose``) in their info.
    """

    def __init__(self, num_envs: int, seed: int | None = None, **kwargs: Any):
        cfg = NavConfig.from_kwargs(**kwargs)
        if cfg.backend != "2d":
            raise ValueError("BatchedNavVecEnv steps the 2-D world only; use NavigationEnv for the pybullet twin")
        self.cfg = cfg
        self.task = NavTask(cfg, num_envs)
        self.render_mode = None
        super().__init__(num_envs, self.task.obs_space, self.task.act_space)
        self.rng = np.random.default_rng(seed)
        self._actions: np.ndarray | None = None
        self.episode_returns = np.zeros(num_envs)
        self.episode_lengths = np.zeros(num_envs, dtype=np.int64)

    def reset(self):
        if self._seeds[0] is not None:
            self.rng = np.random.default_rng(self._seeds[0])
        idx = np.arange(self.num_envs)
        for i in idx:
            self.task.reset(np.array([i]), self.rng, self._options[i] or None)
        self._reset_seeds()
        self._reset_options()
        self.episode_returns[:] = 0
        self.episode_lengths[:] = 0
        return self.task.observe(self.rng)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self):
        reward, terminated, truncated, outcomes = self.task.step(self._actions, self.rng)
        obs = self.task.observe(self.rng)
        done = terminated | truncated
        self.episode_returns += reward
        self.episode_lengths += 1
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        idx = np.flatnonzero(done)
        if idx.size:
            for i in idx:
                infos[i] = {"terminal_observation": {k: v[i].copy() for k, v in obs.items()},
                            "outcome": outcomes[i], "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
                            "episode": {"r": float(self.episode_returns[i]), "l": int(self.episode_lengths[i])},
                            "terminal_pose": self.task.world.pose[i].copy(),
                            "terminal_odom_pose": self.task.odom_pose[i].copy()}
                self.task.reset(np.array([i]), self.rng)
            fresh = self.task.observe(self.rng, idx)
            for k in obs:
                obs[k][idx] = fresh[k]
            self.episode_returns[idx] = 0
            self.episode_lengths[idx] = 0
        return obs, reward.astype(np.float32), done, infos

    def close(self) -> None:
        self.task.world.close()

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [getattr(self, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        raise AttributeError(f"BatchedNavVecEnv has no per-env method {method_name!r}")

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices=None) -> list[bool]:
        return [False] * len(self._indices(indices))

    def _indices(self, indices) -> Sequence[int]:
        if indices is None:
            return range(self.num_envs)
        return [indices] if isinstance(indices, int) else list(indices)


class DictToVectorVecEnv(VecEnvWrapper):
    """Base of the wrappers that turn a VecEnv's Dict observations into one float32 vector per env: subclasses
    define :meth:`convert`; the ``terminal_observation`` SB3 auto-reset puts in a finished episode's info is
    converted the same way, so off-policy agents bootstrap from the right state. Subclasses check the Dict space
    (they read its entries before this constructor runs)."""

    def __init__(self, venv: VecEnv, low: np.ndarray, high: np.ndarray):
        super().__init__(venv, observation_space=spaces.Box(low, high, dtype=np.float32))

    @abstractmethod
    def convert(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        """(n, D) float32 from a batch of ``n`` Dict observations."""

    def reset(self) -> np.ndarray:
        return self.convert(self.venv.reset())

    def step_wait(self):
        return self.converted(*self.venv.step_wait())

    def converted(self, obs, reward, done, infos):
        """One step of the wrapped VecEnv with its observations (and terminal observations) converted."""
        for info in infos:
            if "terminal_observation" in info:
                term = info["terminal_observation"]
                info["terminal_observation"] = self.convert({k: np.asarray(v)[None] for k, v in term.items()})[0]
        return self.convert(obs), reward, done, infos


class FlattenVecObs(DictToVectorVecEnv):
    """The Dict observations of a VecEnv as one float32 vector per env, each entry scaled from its Box bounds
    to [-1, 1] (``scale=True``; a camera from [0, 255]) or left as it is (``scale=False``).

    Unlike :class:`priorlib.envs.wrappers.FlattenObs` (raw values, images / 255), it scales by default: a policy
    trained on it needs the same scaling at test time (:func:`priorlib.agents.pair_tests.success_on_pairs` uses it).
    """

    def __init__(self, venv: VecEnv, keys: Sequence[str] | None = None, scale: bool = True):
        space = venv.observation_space
        if not isinstance(space, spaces.Dict):
            raise ValueError(f"FlattenVecObs needs Dict observations, got {type(space).__name__}")
        self.keys = tuple(keys) if keys is not None else tuple(space.spaces)
        if not self.keys:
            raise ValueError(f"unknown observation key(s) []; available: {', '.join(space.spaces)}")
        self.scale = scale
        self.entries = BoxEntries(space, self.keys, scale)
        super().__init__(venv, self.entries.low, self.entries.high)

    def convert(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        """(n, D) float32 from a batch of Dict observations."""
        return self.entries(obs, len(obs[self.keys[0]]))
