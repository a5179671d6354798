"""The environments chapter 6's policies act in: TD3 in the 5-D latent action space, decoded by δd into the env's
discrete actions (§6.5.4), on a frozen encoder's state that is computed once per distinct image."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
from gymnasium import spaces

from priorlib.homomorphism.models import ActionDecoder
from priorlib.srl.wrapper import FrozenEncoderObs


class LatentActionEnv(gym.ActionWrapper, gym.utils.RecordConstructorArgs):
    """Box(−1, 1, action_dim) actions ā, each decoded by the frozen δd (argmax) into the wrapped env's discrete
    action; ``info["discrete_action"]`` says which was taken."""

    def __init__(self, env: gym.Env, decoder: ActionDecoder):
        gym.utils.RecordConstructorArgs.__init__(self, decoder=decoder)
        gym.ActionWrapper.__init__(self, env)
        if not isinstance(env.action_space, spaces.Discrete):
            raise ValueError(f"LatentActionEnv needs a Discrete action space, got {env.action_space}")
        if env.action_space.n != decoder.n_actions:
            raise ValueError(f"the decoder has {decoder.n_actions} actions, the env {env.action_space.n}")
        self.decoder = decoder.eval()
        for p in self.decoder.parameters():
            p.requires_grad_(False)
        self.action_space = spaces.Box(-1.0, 1.0, (decoder.action_dim,), np.float32)
        self._last = 0

    def action(self, action: Any) -> int:
        a = np.clip(np.asarray(action, dtype=np.float32).reshape(1, -1), -1.0, 1.0)
        with th.no_grad():
            self._last = int(self.decoder.decode(th.as_tensor(a))[0])
        return self._last

    def step(self, action: Any):
        obs, r, term, trunc, info = super().step(action)
        return obs, r, term, trunc, {**info, "discrete_action": self._last}


class CachedEncoderObs(FrozenEncoderObs):
    """:class:`~priorlib.srl.wrapper.FrozenEncoderObs` that remembers the state of every image it has encoded (keyed
    by the image bytes): a grid-world has a few hundred distinct images, so RL runs no convolution per step."""

    def __init__(self, env: gym.Env, encoder: Any, **kw: Any):
        super().__init__(env, encoder, **kw)
        self.cache: dict[bytes, np.ndarray] = {}

    def observation(self, observation):
        raw = {k: np.asarray(observation[k]) for k in self.encoder.keys}
        key = b"".join(v.tobytes() for v in raw.values())
        s = self.cache.get(key)
        if s is None:
            with th.no_grad():
                s = self.encoder({k: th.as_tensor(v[None]) for k, v in raw.items()})[0].numpy().astype(np.float32)
            self.cache[key] = s
        return np.concatenate([(s - self.shift) / self.scale, self.extras(observation, 1)[0]])
