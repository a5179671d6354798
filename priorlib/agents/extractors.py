"""SB3 feature extractors for the thesis's networks: the shared first layer of Figs 7.5–7.7, and the State-Net of
Fig. 4.2 trained end to end by the RL loss (chapter 4's end-to-end baseline; SB3's NatureCNN does not fit
24×32 images)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn


class SharedTanhLayer(BaseFeaturesExtractor):
    """Fig. 7.5: one fully connected layer (tanh) shared by the policy and the value function."""

    def __init__(self, observation_space: gym.spaces.Box, features_dim: int = 128):
        super().__init__(observation_space, features_dim)
        self.net = nn.Sequential(nn.Linear(int(observation_space.shape[0]), features_dim), nn.Tanh())

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.net(obs)


class DepthAndKinematics(BaseFeaturesExtractor):
    """Fig. 7.6: the depth image through two 5x5 stride-2 convolutions (5 and 10 filters) and a dense layer,
    concatenated with the kinematic vector, then the shared tanh layer."""

    def __init__(self, observation_space: gym.spaces.Dict, features_dim: int = 128, depth_features: int = 64):
        super().__init__(observation_space, features_dim)
        c, h, w = observation_space["depth"].shape
        self.cnn = nn.Sequential(nn.Conv2d(c, 5, 5, stride=2), nn.ReLU(), nn.Conv2d(5, 10, 5, stride=2), nn.ReLU(),
                                 nn.Flatten())
        with torch.no_grad():
            n = self.cnn(torch.zeros(1, c, h, w)).shape[1]
        self.depth_fc = nn.Sequential(nn.Linear(n, depth_features), nn.ReLU())
        n_kin = int(observation_space["kinematic"].shape[0])
        self.shared = nn.Sequential(nn.Linear(n_kin + depth_features, features_dim), nn.Tanh())

    def forward(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        d = self.depth_fc(self.cnn(obs["depth"]))
        return self.shared(torch.cat([obs["kinematic"], d], dim=1))


class StateNetExtractor(BaseFeaturesExtractor):
    """Fig. 4.2's State-Net (:func:`priorlib.srl.encoders.make_encoder`: a CNN for the camera, a 1-D convolution
    for the LiDAR, an n-dimensional prediction each, mixed by a dense layer) as the agent's features: the
    Q-network on top learns it by the TD loss alone. ``obs_keys`` default to every camera / LiDAR entry."""

    def __init__(self, observation_space: gym.spaces.Dict, state_dim: int = 10,
                 obs_keys: tuple[str, ...] | None = None, passthrough: tuple[str, ...] = ()):
        from priorlib.srl.encoders import make_encoder
        if not isinstance(observation_space, gym.spaces.Dict):
            raise ValueError(f"StateNetExtractor needs Dict observations, got {type(observation_space).__name__}")
        keys = tuple(obs_keys) if obs_keys is not None else tuple(k for k in ("camera", "lidar")
                                                                   if k in observation_space.spaces)
        super().__init__(observation_space, state_dim)
        # SB3 transposes channel-last images to (C, H, W) before the policy sees them: undo it for the encoder
        self.transposed = tuple(k for k, sp in observation_space.spaces.items()
                                if k == "camera" and len(sp.shape) == 3 and sp.shape[0] in (1, 3)
                                and sp.shape[-1] not in (1, 3))
        spaces_hwc = {k: (gym.spaces.Box(0, 255, tuple(sp.shape[1:]) + sp.shape[:1], np.uint8)
                          if k in self.transposed else sp) for k, sp in observation_space.spaces.items()}
        self.encoder = make_encoder(gym.spaces.Dict(spaces_hwc), keys, state_dim, passthrough)

    def forward(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        # the policy must not scale images (normalize_images=False, set by make_agent): the encoder divides the
        # camera by 255 and the LiDAR by its range itself, as it does on a learned-state wrapper's raw input
        obs = {k: (v.permute(0, 2, 3, 1) if k in self.transposed else v) for k, v in obs.items()}
        return self.encoder(obs)


#: Feature extractors by the name an :class:`~priorlib.agents.deep.AgentConfig` gives.
EXTRACTORS: dict[str, type[BaseFeaturesExtractor]] = {"shared_tanh": SharedTanhLayer,
                                                       "depth_and_kinematics": DepthAndKinematics,
                                                       "state_net": StateNetExtractor}
