"""Observation wrappers: pick modalities out of the Dict observation, and flatten them into one vector."""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class BoxEntries:
    """Entries ``keys`` of a Dict space flattened side by side, raw or scaled from their Box bounds to [-1, 1]."""

    def __init__(self, space: spaces.Dict, keys: Sequence[str], scale: bool):
        bad = [k for k in keys if k not in space.spaces]
        if bad:
            raise ValueError(f"unknown observation key(s) {bad}; available: {', '.join(space.spaces)}")
        not_box = [k for k in keys if not isinstance(space[k], spaces.Box)]
        if not_box:
            raise ValueError(f"observation entries {not_box} are not Boxes; only Box entries can be flattened")
        self.keys, self.scale = tuple(keys), scale
        self.lo, self.span, lows, highs = [], [], [], []
        for k in self.keys:
            sp = space[k]
            lo = np.broadcast_to(sp.low, sp.shape).astype(np.float64).ravel()
            hi = np.broadcast_to(sp.high, sp.shape).astype(np.float64).ravel()
            if scale and not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
                raise ValueError(f"observation {k!r} has unbounded or empty bounds, so it cannot be scaled to [-1, 1]; "
                                 f"keep it raw")
            self.lo.append(lo.astype(np.float32))
            self.span.append(((hi - lo) / 2).astype(np.float32))
            lows.append(np.full(lo.shape, -1, np.float32) if scale else lo.astype(np.float32))
            highs.append(np.full(hi.shape, 1, np.float32) if scale else hi.astype(np.float32))
        self.low = np.concatenate(lows) if lows else np.zeros(0, np.float32)
        self.high = np.concatenate(highs) if highs else np.zeros(0, np.float32)

    def __call__(self, obs: dict[str, np.ndarray], n: int) -> np.ndarray:
        """(n, Σ sizes) float32 from a batch of ``n`` Dict observations."""
        parts = [np.zeros((n, 0), np.float32)]
        for k, lo, span in zip(self.keys, self.lo, self.span):
            x = np.asarray(obs[k], dtype=np.float32).reshape(n, -1)
            parts.append((x - lo) / span - 1 if self.scale else x)
        return np.concatenate(parts, axis=1)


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
    """Concatenate the Dict entries named in ``keys`` into one float32 Box (images scaled to [0, 1]); with
    ``scale=True`` every entry is scaled from its Box bounds to [-1, 1] instead, exactly as
    :class:`priorlib.envs.vec.FlattenVecObs` does (a policy trained on the batched env runs on one env, e.g. the
    pybullet twin, through this)."""

    def __init__(self, env: gym.Env, keys: Sequence[str] | None = None, scale: bool = False):
        gym.utils.RecordConstructorArgs.__init__(self, keys=keys, scale=scale)
        gym.ObservationWrapper.__init__(self, env)
        available = list(env.observation_space.spaces)
        self.keys = tuple(keys) if keys is not None else tuple(available)
        bad = [k for k in self.keys if k not in available]
        if bad or not self.keys:
            raise ValueError(f"unknown observation key(s) {bad}; available: {', '.join(available)}")
        self.entries = BoxEntries(env.observation_space, self.keys, True) if scale else None
        if self.entries is not None:
            self.observation_space = spaces.Box(self.entries.low, self.entries.high, dtype=np.float32)
            return
        lows, highs, self._scale = [], [], []
        for k in self.keys:
            sp = env.observation_space[k]
            scale = 1 / 255.0 if sp.dtype == np.uint8 else 1.0
            lows.append(sp.low.ravel().astype(np.float32) * scale)
            highs.append(sp.high.ravel().astype(np.float32) * scale)
            self._scale.append(scale)
        self.observation_space = spaces.Box(np.concatenate(lows), np.concatenate(highs), dtype=np.float32)

    def observation(self, observation):
        if self.entries is not None:
            return self.entries({k: np.asarray(observation[k])[None] for k in self.keys}, 1)[0]
        return np.concatenate([np.asarray(observation[k], dtype=np.float32).ravel() * s if s != 1.0
                               else np.asarray(observation[k], dtype=np.float32).ravel()
                               for k, s in zip(self.keys, self._scale)])
