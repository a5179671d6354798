"""A frozen learned encoder as an observation wrapper (one env, or a batched VecEnv), so any SB3 agent learns on
the learned state."""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv

from priorlib.envs.vec import BoxEntries, DictToVectorVecEnv
from priorlib.srl.encoders import FusionEncoder


def frozen(encoder: FusionEncoder, space: spaces.Space, extra_keys: Sequence[str], wrapper: str) -> FusionEncoder:
    """``encoder`` in eval mode with its parameters frozen, after checking that ``space`` is a Dict holding its
    keys and ``extra_keys`` (ValueError names what is missing)."""
    if not isinstance(space, spaces.Dict):
        raise ValueError(f"{wrapper} needs Dict observations, got {type(space).__name__}")
    missing = [k for k in tuple(encoder.keys) + tuple(extra_keys) if k not in space.spaces]
    if missing:
        raise ValueError(f"observation key(s) {missing} are not in the env's observations ({', '.join(space.spaces)})")
    encoder = encoder.eval()
    for p in encoder.parameters():
        p.requires_grad_(False)
    return encoder


class FrozenEncoderObs(gym.ObservationWrapper, gym.utils.RecordConstructorArgs):
    """Replace the Dict observation by the encoder's state, optionally followed by raw entries (e.g. chapter 5's
    target (x, y) and previous action): a float32 Box of size state_dim + Σ extras."""

    def __init__(self, env: gym.Env, encoder: FusionEncoder, extra_keys: Sequence[str] = ()):
        gym.utils.RecordConstructorArgs.__init__(self, encoder=encoder, extra_keys=tuple(extra_keys))
        gym.ObservationWrapper.__init__(self, env)
        self.encoder = frozen(encoder, env.observation_space, extra_keys, "FrozenEncoderObs")
        self.extra_keys = tuple(extra_keys)
        lows = [np.full(encoder.state_dim, -np.inf, np.float32)]
        highs = [np.full(encoder.state_dim, np.inf, np.float32)]
        for k in self.extra_keys:
            sp = env.observation_space[k]
            lows.append(np.broadcast_to(sp.low, sp.shape).astype(np.float32).ravel())
            highs.append(np.broadcast_to(sp.high, sp.shape).astype(np.float32).ravel())
        self.observation_space = spaces.Box(np.concatenate(lows), np.concatenate(highs), dtype=np.float32)

    def observation(self, observation):
        with th.no_grad():
            s = self.encoder({k: th.as_tensor(np.asarray(observation[k])[None]) for k in self.encoder.keys})[0].numpy()
        parts = [s.astype(np.float32)] + [np.asarray(observation[k], np.float32).ravel() for k in self.extra_keys]
        return np.concatenate(parts)


class FrozenEncoderVecObs(DictToVectorVecEnv):
    """:class:`FrozenEncoderObs` for a VecEnv with Dict observations (e.g. ``BatchedNavVecEnv``): one encoder
    forward for all envs per step; the ``terminal_observation`` of a finished episode is encoded too.

    ``extra_keys`` follow the state raw, or scaled from their Box bounds to [-1, 1] with ``scale_extras``."""

    def __init__(self, venv: VecEnv, encoder: FusionEncoder, extra_keys: Sequence[str] = (), scale_extras: bool = False):
        space = venv.observation_space
        self.encoder = frozen(encoder, space, extra_keys, "FrozenEncoderVecObs")
        self.extra_keys = tuple(extra_keys)
        self.extras = BoxEntries(space, self.extra_keys, scale_extras)
        inf = np.full(encoder.state_dim, np.inf, np.float32)
        super().__init__(venv, np.concatenate([-inf, self.extras.low]), np.concatenate([inf, self.extras.high]))

    def convert(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        """(n, state_dim + Σ extras) float32 for a batch of Dict observations."""
        with th.no_grad():
            s = self.encoder({k: th.as_tensor(np.asarray(obs[k])) for k in self.encoder.keys}).numpy()
        return np.concatenate([s.astype(np.float32), self.extras(obs, len(s))], axis=1)
