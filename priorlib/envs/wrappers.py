"""Observation wrappers: pick modalities out of the Dict observation, and flatten them into one vector."""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class SelectObs(gym.ObservationWrapper, gym.utils.RecordConstructorArgs):
    """Keep only the Dict entries named in ``keys`` (in that order)."""

    def __init__(self, env: gym.Env, keys: Sequence[str]):
        gym.utils.RecordConstructorArgs.__init__(self, keys=keys)
        gym.ObservationWrapper.__init__(self, env)
        available = list(env.observation_space.spaces)
        bad = [k for k in keys if k not in available]
        if bad or not keys:
            raise ValueError(f"unknown observation key(s) {bad}; available: {', '.join(available)}")
        self.keys = tuple(keys)
        self.observation_space = spaces.Dict({k: env.observation_space[k] for k in self.keys})

    def observation(self, observation):
        return {k: observation[k] for k in self.keys}


class FlattenObs(gym.ObservationWrapper, gym.utils.RecordConstructorArgs):
    """Concatenate the Dict entries named in ``keys`` into one float32 Box (images scaled to [0, 1])."""

    def __init__(self, env: gym.Env, keys: Sequence[str] | None = None):
        gym.utils.RecordConstructorArgs.__init__(self, keys=keys)
        gym.ObservationWrapper.__init__(self, env)
        available = list(env.observation_space.spaces)
        self.keys = tuple(keys) if keys is not None else tuple(available)
        bad = [k for k in self.keys if k not in available]
        if bad or not self.keys:
            raise ValueError(f"unknown observation key(s) {bad}; available: {', '.join(available)}")
        lows, highs, self._scale = [], [], []
        for k in self.keys:
            sp = env.observation_space[k]
            scale = 1 / 255.0 if sp.dtype == np.uint8 else 1.0
            lows.append(sp.low.ravel().astype(np.float32) * scale)
            highs.append(sp.high.ravel().astype(np.float32) * scale)
            self._scale.append(scale)
        self.observation_space = spaces.Box(np.concatenate(lows), np.concatenate(highs), dtype=np.float32)

    def observation(self, observation):
        return np.concatenate([np.asarray(observation[k], dtype=np.float32).ravel() * s if s != 1.0
                               else np.asarray(observation[k], dtype=np.float32).ravel()
                               for k, s in zip(self.keys, self._scale)])
