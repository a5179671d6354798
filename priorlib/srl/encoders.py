"""Observation encoders for state representation learning: a camera CNN, a LiDAR 1-D convolution, vector MLPs,
and the fusion head of Figs 4.2 and 5.2 (each modality predicts an n-dimensional state; the predictions are
concatenated and a dense layer maps them to the final n-dimensional state). All take a dict of tensors.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch as th
from gymnasium import spaces
from torch import nn


class CameraCNN(nn.Module):
    """(B, H, W, 3) uint8 images -> (B, out_dim): two strided 5x5 convolutions, ReLU, and a dense layer."""

    def __init__(self, height: int, width: int, out_dim: int, channels: tuple[int, int] = (16, 32)):
        super().__init__()
        self.conv = nn.Sequential(nn.Conv2d(3, channels[0], 5, stride=2, padding=2), nn.ReLU(),
                                  nn.Conv2d(channels[0], channels[1], 5, stride=2, padding=2), nn.ReLU(), nn.Flatten())
        with th.no_grad():
            n = self.conv(th.zeros(1, 3, height, width)).shape[1]
        self.head = nn.Linear(n, out_dim)

    def forward(self, x: th.Tensor) -> th.Tensor:
        return self.head(self.conv(x.permute(0, 3, 1, 2).float() / 255.0))


class LidarConv1D(nn.Module):
    """(B, beams) ranges -> (B, out_dim): two circular strided 1-D convolutions (a 360° scan wraps), and a dense layer."""

    def __init__(self, beams: int, out_dim: int, max_range: float, channels: tuple[int, int] = (8, 16)):
        super().__init__()
        self.scale = 1.0 / max_range
        self.conv = nn.Sequential(nn.Conv1d(1, channels[0], 5, stride=2, padding=2, padding_mode="circular"), nn.ReLU(),
                                  nn.Conv1d(channels[0], channels[1], 5, stride=2, padding=2, padding_mode="circular"),
                                  nn.ReLU(), nn.Flatten())
        with th.no_grad():
            n = self.conv(th.zeros(1, 1, beams)).shape[1]
        self.head = nn.Linear(n, out_dim)

    def forward(self, x: th.Tensor) -> th.Tensor:
        return self.head(self.conv(x.float()[:, None, :] * self.scale))


def mlp(in_dim: int, out_dim: int, hidden: Sequence[int] = (64,)) -> nn.Sequential:
    """ReLU hidden layers and a linear output layer."""
    layers: list[nn.Module] = []
    last = in_dim
    for h in hidden:
        layers += [nn.Linear(last, h), nn.ReLU()]
        last = h
    layers.append(nn.Linear(last, out_dim))
    return nn.Sequential(*layers)


class VectorMLP(nn.Module):
    """(B, d) vectors -> (B, out_dim) through ReLU hidden layers."""

    def __init__(self, in_dim: int, out_dim: int, hidden: Sequence[int] = (64,)):
        super().__init__()
        self.net = mlp(in_dim, out_dim, hidden)

    def forward(self, x: th.Tensor) -> th.Tensor:
        return self.net(x.float().flatten(1))


class FusionEncoder(nn.Module):
    """Per-modality branches each predicting a ``state_dim`` state; one modality passes straight through, several
    are concatenated and mixed by a dense layer (Figs 4.2 and 5.2).

    ``passthrough`` entries (name -> size) skip the branches and enter the mixing layer directly: Fig. 4.10's
    target (x_g, y_g) "fed into the last dense layer". ``keys`` lists every entry the encoder reads."""

    def __init__(self, branches: dict[str, nn.Module], state_dim: int, passthrough: dict[str, int] | None = None):
        super().__init__()
        if not branches:
            raise ValueError("an encoder needs at least one observation branch")
        passthrough = dict(passthrough or {})
        both = sorted(set(branches) & set(passthrough))
        if both:
            raise ValueError(f"observation key(s) {both} cannot be both a branch and a pass-through input")
        self.branch_keys = tuple(branches)
        self.passthrough = passthrough
        self.keys = self.branch_keys + tuple(passthrough)
        self.branches = nn.ModuleDict(branches)
        self.state_dim = state_dim
        width = state_dim * len(branches) + sum(passthrough.values())
        self.mix = nn.Linear(width, state_dim) if len(branches) > 1 or passthrough else nn.Identity()

    def forward(self, obs: dict[str, th.Tensor]) -> th.Tensor:
        parts = [self.branches[k](obs[k]) for k in self.branch_keys]
        parts += [obs[k].float().flatten(1) for k in self.passthrough]
        return self.mix(th.cat(parts, dim=1))


def make_encoder(obs_space: spaces.Dict, keys: Sequence[str], state_dim: int,
                 passthrough: Sequence[str] = ()) -> FusionEncoder:
    """An encoder of the Dict entries ``keys``: 'camera' gets the CNN, 'lidar' the 1-D convolution, others an MLP;
    ``passthrough`` entries go straight into the mixing layer."""
    if state_dim < 1:
        raise ValueError(f"state_dim must be >= 1, got {state_dim}")
    bad = [k for k in tuple(keys) + tuple(passthrough) if k not in obs_space.spaces]
    if bad or not keys:
        raise ValueError(f"unknown observation key(s) {bad}; available: {', '.join(obs_space.spaces)}")
    branches: dict[str, nn.Module] = {}
    for k in keys:
        sp = obs_space[k]
        if k == "camera":
            branches[k] = CameraCNN(sp.shape[0], sp.shape[1], state_dim)
        elif k == "lidar":
            branches[k] = LidarConv1D(sp.shape[0], state_dim, float(np.max(sp.high)))
        else:
            branches[k] = VectorMLP(int(np.prod(sp.shape)), state_dim)
    return FusionEncoder(branches, state_dim, {k: int(np.prod(obs_space[k].shape)) for k in passthrough})


def image_encoder(height: int, width: int, state_dim: int) -> FusionEncoder:
    """A camera-only encoder (the image-only variant)."""
    return FusionEncoder({"camera": CameraCNN(height, width, state_dim)}, state_dim)
