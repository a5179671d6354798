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


def state_scaling(state_dim: int, shift: np.ndarray | None, scale: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """(shift, scale) float32 vectors of a learned state read as (φ(o) − shift) / scale (identity when None);
    ValueError for a wrong size or a scale that is not positive."""
    sh = np.zeros(state_dim, np.float32) if shift is None else np.asarray(shift, np.float32).reshape(-1)
    sc = np.ones(state_dim, np.float32) if scale is None else np.asarray(scale, np.float32).reshape(-1)
    if sh.shape != (state_dim,) or sc.shape != (state_dim,):
        raise ValueError(f"shift and scale need {state_dim} entries, got {sh.shape} and {sc.shape}")
    if not np.all(sc > 0):
        raise ValueError(f"scale must be > 0, got {sc}")
    return sh, sc


def standardisation(states: np.ndarray, floor: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """(shift, scale) that standardise ``states`` (N, d): their mean and standard deviation (at least ``floor``)."""
    s = np.asarray(states, dtype=np.float64)
    return s.mean(axis=0), np.maximum(s.std(axis=0), floor)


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
    """Replace the Dict observation by the encoder's state, optionally followed by other entries (e.g. chapter 5's
    target (x, y) and previous action), raw or, with ``scale_extras``, scaled from their Box bounds to [-1, 1]: a
    float32 Box of size state_dim + Σ extras. The state is (φ(o) − shift) / scale (:func:`state_scaling`; the
    identity by default)."""

    def __init__(self, env: gym.Env, encoder: FusionEncoder, extra_keys: Sequence[str] = (),
                 shift: np.ndarray | None = None, scale: np.ndarray | None = None, scale_extras: bool = False):
        gym.utils.RecordConstructorArgs.__init__(self, encoder=encoder, extra_keys=tuple(extra_keys), shift=shift,
                                                 scale=scale, scale_extras=scale_extras)
        gym.ObservationWrapper.__init__(self, env)
        self.encoder = frozen(encoder, env.observation_space, extra_keys, "FrozenEncoderObs")
        self.shift, self.scale = state_scaling(encoder.state_dim, shift, scale)
        self.extra_keys = tuple(extra_keys)
        self.extras = BoxEntries(env.observation_space, self.extra_keys, scale_extras)
        inf = np.full(encoder.state_dim, np.inf, np.float32)
        self.observation_space = spaces.Box(np.concatenate([-inf, self.extras.low]),
                                            np.concatenate([inf, self.extras.high]), dtype=np.float32)

    def observation(self, observation):
        with th.no_grad():
            s = self.encoder({k: th.as_tensor(np.asarray(observation[k])[None]) for k in self.encoder.keys})[0].numpy()
        return np.concatenate([(s.astype(np.float32) - self.shift) / self.scale, self.extras(observation, 1)[0]])


class FrozenEncoderVecObs(DictToVectorVecEnv):
    """:class:`FrozenEncoderObs` for a VecEnv with Dict observations (e.g. ``BatchedNavVecEnv``): one encoder
    forward for all envs per step; the ``terminal_observation`` of a finished episode is encoded too.

    ``extra_keys`` follow the state raw, or scaled from their Box bounds to [-1, 1] with ``scale_extras``; the state
    is (φ(o) − shift) / scale as in :class:`FrozenEncoderObs`."""

    def __init__(self, venv: VecEnv, encoder: FusionEncoder, extra_keys: Sequence[str] = (), scale_extras: bool = False,
                 shift: np.ndarray | None = None, scale: np.ndarray | None = None):
        space = venv.observation_space
        self.encoder = frozen(encoder, space, extra_keys, "FrozenEncoderVecObs")
        self.shift, self.scale = state_scaling(encoder.state_dim, shift, scale)
        self.extra_keys = tuple(extra_keys)
        self.extras = BoxEntries(space, self.extra_keys, scale_extras)
        inf = np.full(encoder.state_dim, np.inf, np.float32)
        super().__init__(venv, np.concatenate([-inf, self.extras.low]), np.concatenate([inf, self.extras.high]))

    def convert(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        """(n, state_dim + Σ extras) float32 for a batch of Dict observations."""
        with th.no_grad():
            s = self.encoder({k: th.as_tensor(np.asarray(obs[k])) for k in self.encoder.keys}).numpy()
        return np.concatenate([(s.astype(np.float32) - self.shift) / self.scale, self.extras(obs, len(s))], axis=1)

    def single_env(self, env: gym.Env) -> FrozenEncoderObs:
        """``env`` (one Gymnasium env with the same Dict observations) seen exactly as this wrapper sees its envs:
        the same encoder, scaling and extras (e.g. to run a policy trained here in another simulator)."""
        return FrozenEncoderObs(env, self.encoder, self.extra_keys, self.shift, self.scale, self.extras.scale)
