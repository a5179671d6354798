"""SB3 feature extractors for the thesis's networks: the shared first layer of Figs 7.5–7.7, the State-Net of
Fig. 4.2 trained end to end by the RL loss (chapter 4's end-to-end baseline; SB3's NatureCNN does not fit
24×32 images), and the LiDAR convolutions of Fig. 8.2 (chapter 8's DDPG)."""

from __future__ import annotations

from typing import Any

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


def conv_lengths(beams: int, kernels: tuple[int, ...], stride: int) -> tuple[int, ...]:
    """The sequence lengths through unpadded 1-D convolutions: ``beams`` first, then one per kernel."""
    lengths = [int(beams)]
    for k in kernels:
        lengths.append((lengths[-1] - k) // stride + 1 if lengths[-1] >= k else 0)
    return tuple(lengths)


def min_beams(kernels: tuple[int, ...], stride: int) -> int:
    """The fewest beams that leave at least one output of every unpadded convolution."""
    n = 1
    for k in reversed(kernels):
        n = (n - 1) * stride + k
    return n


class LidarConvExtractor(BaseFeaturesExtractor):
    """Fig. 8.2: three 1-D convolutions over the LiDAR beams (8 filters each, stride 2, kernels 5, 3, 3, ReLU,
    no padding: 100 → 48 → 23 → 11 positions, so 88 features), concatenated with the previous action and the
    target in the robot frame: [conv, a_{t-1}, g], 92 features for 100 beams (Eq. 8.15's s_t).

    The thesis fixes the layers above; we decided (it says nothing) to divide the LiDAR by its maximum range
    (``max_range``; None: the upper bound of the ``lidar`` space, the env's ``lidar_max_range``, 3 m in chapter 8)
    and to pass the other keys unscaled. The beam count and the kernels are free (the output length is
    computed); ValueError names a missing key or too few beams. Actor and critic each get their own copy
    (``share_features_extractor=False``, SB3's default for DDPG / TD3)."""

    def __init__(self, observation_space: gym.spaces.Space, filters: int = 8, kernels: tuple[int, ...] = (5, 3, 3),
                 stride: int = 2, max_range: float | None = None, lidar_key: str = "lidar",
                 extra_keys: tuple[str, ...] = ("prev_action", "target_rel"), lidar_beams: int | None = None):
        kernels, extra_keys = tuple(int(k) for k in kernels), tuple(extra_keys)
        if isinstance(observation_space, gym.spaces.Box):
            self._init_flat(observation_space, filters, kernels, stride, lidar_beams)
            return
        if not isinstance(observation_space, gym.spaces.Dict):
            raise ValueError(f"LidarConvExtractor needs Dict observations or a flat Box (with lidar_beams), got "
                             f"{type(observation_space).__name__}")
        self.flat_beams = None
        missing = [k for k in (lidar_key, *extra_keys) if k not in observation_space.spaces]
        if missing:
            raise ValueError(f"LidarConvExtractor needs observation keys {[lidar_key, *extra_keys]}; missing "
                             f"{missing}; the observation has {list(observation_space.spaces)}")
        if not kernels or min(kernels) < 1 or stride < 1 or filters < 1:
            raise ValueError(f"LidarConvExtractor needs positive kernels, stride and filters, got kernels={kernels}, "
                             f"stride={stride}, filters={filters}")
        lidar_space = observation_space[lidar_key]
        if len(lidar_space.shape) != 1:
            raise ValueError(f"LidarConvExtractor needs a 1-D {lidar_key!r} (one range per beam), got shape "
                             f"{lidar_space.shape}")
        beams = int(lidar_space.shape[0])
        lengths = conv_lengths(beams, kernels, stride)
        if min(lengths) < 1:
            raise ValueError(f"{lidar_key!r} has {beams} beams, too few for kernels {kernels} with stride {stride}: "
                             f"lengths {lengths}; needs at least {min_beams(kernels, stride)} beams")
        if max_range is None:
            max_range = float(np.max(lidar_space.high))
        if not (np.isfinite(max_range) and max_range > 0):
            raise ValueError(f"LidarConvExtractor needs a finite max_range > 0 to scale {lidar_key!r}, got "
                             f"{max_range} (pass max_range when the space is unbounded)")
        extra_dims = [int(np.prod(observation_space[k].shape)) for k in extra_keys]
        super().__init__(observation_space, filters * lengths[-1] + sum(extra_dims))
        self.lidar_key, self.extra_keys, self.max_range = lidar_key, extra_keys, float(max_range)
        self.conv_lengths = lengths              # beams, then the positions after each convolution
        self.cnn = self._convs(filters, kernels, stride)

    def _init_flat(self, space: gym.spaces.Box, filters: int, kernels: tuple[int, ...], stride: int,
                   beams: int | None) -> None:
        """A flat observation (FlattenVecObs: the LiDAR first, already scaled to [-1, 1], then the other keys)."""
        if beams is None or len(space.shape) != 1 or not 0 < int(beams) < space.shape[0]:
            raise ValueError(f"LidarConvExtractor on a flat Box {space.shape} needs lidar_beams, the number of "
                             f"LiDAR entries at its start (fewer than its length), got {beams}")
        beams = int(beams)
        lengths = conv_lengths(beams, kernels, stride)
        if min(lengths) < 1:
            raise ValueError(f"{beams} beams are too few for kernels {kernels} with stride {stride}: lengths "
                             f"{lengths}; needs at least {min_beams(kernels, stride)} beams")
        super().__init__(space, filters * lengths[-1] + int(space.shape[0]) - beams)
        self.flat_beams, self.conv_lengths = beams, lengths
        self.cnn = self._convs(filters, kernels, stride)

    @staticmethod
    def _convs(filters: int, kernels: tuple[int, ...], stride: int) -> nn.Sequential:
        layers: list[nn.Module] = []
        channels = 1
        for k in kernels:
            layers += [nn.Conv1d(channels, filters, k, stride=stride), nn.ReLU()]
            channels = filters
        return nn.Sequential(*layers, nn.Flatten())

    def forward(self, obs: Any) -> torch.Tensor:
        if self.flat_beams is not None:
            b = self.flat_beams
            return torch.cat([self.cnn(obs[:, :b].unsqueeze(1)), obs[:, b:]], dim=1)
        lidar = obs[self.lidar_key] / self.max_range
        parts = [self.cnn(lidar.unsqueeze(1))] + [obs[k].flatten(1) for k in self.extra_keys]
        return torch.cat(parts, dim=1)


#: Feature extractors by the name an :class:`~priorlib.agents.deep.AgentConfig` gives.
EXTRACTORS: dict[str, type[BaseFeaturesExtractor]] = {"shared_tanh": SharedTanhLayer,
                                                       "depth_and_kinematics": DepthAndKinematics,
                                                       "state_net": StateNetExtractor,
                                                       "lidar_conv": LidarConvExtractor}
