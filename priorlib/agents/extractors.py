"""SB3 feature extractors for the thesis's networks (the shared first layer of Figs 7.5–7.7)."""

from __future__ import annotations

import gymnasium as gym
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


#: Feature extractors by the name an :class:`~priorlib.agents.deep.AgentConfig` gives.
EXTRACTORS: dict[str, type[BaseFeaturesExtractor]] = {"shared_tanh": SharedTanhLayer,
                                                       "depth_and_kinematics": DepthAndKinematics}
