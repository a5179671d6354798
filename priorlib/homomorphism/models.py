"""The networks of chapter 6 (§6.4.3, Figs 6.4–6.7): the observation encoder φe, the state-dependent action encoder
ψe, the action decoder δd, the residual latent transition T̄ = s̄ + ΔT̄ and the latent reward R̄, bundled per method.

Choices the thesis leaves open (reproduction spec ``ch06.md`` §11): both convolutions have stride 2 and "same"
padding (D1; stride 1 costs 11× the compute); the hidden layers are ReLU; ψe's latent actions are tanh-bounded
(Ā ⊂ [−1, 1]^5); δd outputs logits (the softmax lives in the cross-entropy and in ``probabilities``).
"""

from __future__ import annotations

from collections.abc import Sequence

import torch as th
from gymnasium import spaces
from torch import nn
from torch.nn import functional as F

from priorlib.srl.encoders import mlp

#: The methods that feed a learned latent action ā = ψe(s̄, a) to T̄ and R̄ (the others feed the one-hot action).
LATENT_ACTION_METHODS = ("ours", "jsae", "jsae_c")


class StateEncoder(nn.Module):
    """φe (Fig. 6.5): (B, H, W, 3) uint8 images under ``key`` → (B, state_dim): Conv c1 @k1 ReLU → Conv c2 @k2 ReLU →
    FC hidden… ReLU → FC state_dim (linear). Has ``keys`` and ``state_dim`` like :class:`priorlib.srl.encoders.
    FusionEncoder`, so ``srl.encode`` and ``FrozenEncoderObs`` take it."""

    def __init__(self, height: int, width: int, key: str = "image", state_dim: int = 10,
                 channels: Sequence[int] = (32, 64), kernels: Sequence[int] = (3, 5), strides: Sequence[int] = (2, 2),
                 hidden: Sequence[int] = (64, 32)):
        super().__init__()
        if not (len(channels) == len(kernels) == len(strides) >= 1):
            raise ValueError(f"channels, kernels and strides need one entry per convolution, got {channels}, "
                             f"{kernels}, {strides}")
        if state_dim < 1 or min(channels) < 1 or min(kernels) < 1 or min(strides) < 1:
            raise ValueError(f"state_dim, channels, kernels and strides must be >= 1, got {state_dim}, {channels}, "
                             f"{kernels}, {strides}")
        convs: list[nn.Module] = []
        last = 3
        for c, k, s in zip(channels, kernels, strides):
            convs += [nn.Conv2d(last, c, k, stride=s, padding=k // 2), nn.ReLU()]
            last = c
        self.conv = nn.Sequential(*convs, nn.Flatten())
        with th.no_grad():
            n = self.conv(th.zeros(1, 3, height, width)).shape[1]
        self.head = mlp(n, state_dim, hidden)
        self.key, self.keys, self.state_dim = key, (key,), state_dim
        self.image_shape = (height, width, 3)

    def forward(self, obs: dict[str, th.Tensor] | th.Tensor) -> th.Tensor:
        x = obs[self.key] if isinstance(obs, dict) else obs
        return self.head(self.conv(x.permute(0, 3, 1, 2).float() / 255.0))


def state_encoder(obs_space: spaces.Dict, key: str = "image", state_dim: int = 10, **kw) -> StateEncoder:
    """φe for the (H, W, 3) image entry ``key`` of a Dict observation space (ValueError names a missing key)."""
    if not isinstance(obs_space, spaces.Dict) or key not in obs_space.spaces:
        have = ", ".join(obs_space.spaces) if isinstance(obs_space, spaces.Dict) else type(obs_space).__name__
        raise ValueError(f"observation key {key!r} is not in the observation space ({have})")
    shape = obs_space[key].shape
    if len(shape) != 3 or shape[2] != 3:
        raise ValueError(f"observation {key!r} must be an (H, W, 3) image, got shape {shape}")
    return StateEncoder(shape[0], shape[1], key, state_dim, **kw)


class ActionEncoder(nn.Module):
    """ψe (Fig. 6.7): [s̄, one-hot a] → hidden ReLU → action_dim tanh: a latent action in [−1, 1]^action_dim that
    depends on the state."""

    def __init__(self, state_dim: int, n_actions: int, action_dim: int = 5, hidden: Sequence[int] = (64, 32)):
        super().__init__()
        self.n_actions = n_actions
        self.net = mlp(state_dim + n_actions, action_dim, hidden)

    def forward(self, s: th.Tensor, a: th.Tensor) -> th.Tensor:
        return th.tanh(self.net(th.cat([s, F.one_hot(a.long().reshape(-1), self.n_actions).float()], dim=1)))


class ActionDecoder(nn.Module):
    """δd (Fig. 6.7): ā → hidden ReLU → one logit per discrete action; ``decode`` takes the argmax."""

    def __init__(self, action_dim: int, n_actions: int, hidden: Sequence[int] = (64, 32)):
        super().__init__()
        self.action_dim, self.n_actions = action_dim, n_actions
        self.net = mlp(action_dim, n_actions, hidden)

    def forward(self, a_bar: th.Tensor) -> th.Tensor:
        return self.net(a_bar)

    def probabilities(self, a_bar: th.Tensor) -> th.Tensor:
        """The softmax over the discrete actions."""
        return F.softmax(self.net(a_bar), dim=-1)

    def decode(self, a_bar: th.Tensor) -> th.Tensor:
        """The discrete action of each latent action (argmax)."""
        return self.net(a_bar).argmax(dim=-1)


class LatentTransition(nn.Module):
    """T̄ (Fig. 6.6): T̄(s̄, ā) = s̄ + ΔT̄([s̄, ā]), a residual on the latent state."""

    def __init__(self, state_dim: int, action_in: int, hidden: Sequence[int] = (64, 32)):
        super().__init__()
        self.net = mlp(state_dim + action_in, state_dim, hidden)

    def delta(self, s: th.Tensor, a_in: th.Tensor) -> th.Tensor:
        """ΔT̄(s̄, ā): the latent state change."""
        return self.net(th.cat([s, a_in], dim=1))

    def forward(self, s: th.Tensor, a_in: th.Tensor) -> th.Tensor:
        return s + self.delta(s, a_in)


class LatentReward(nn.Module):
    """R̄ (Fig. 6.6): [s̄, ā] → hidden ReLU → one reward."""

    def __init__(self, state_dim: int, action_in: int, hidden: Sequence[int] = (64, 32)):
        super().__init__()
        self.net = mlp(state_dim + action_in, 1, hidden)

    def forward(self, s: th.Tensor, a_in: th.Tensor) -> th.Tensor:
        return self.net(th.cat([s, a_in], dim=1)).reshape(-1)


class HomomorphismModel(nn.Module):
    """φe, T̄, R̄ and, for the latent-action methods (:data:`LATENT_ACTION_METHODS`), ψe and δd; ``action_input``
    gives what T̄ and R̄ see: ψe(s̄, a) for those methods, the one-hot action for MDP-H and D-MDP."""

    def __init__(self, method: str, encoder: StateEncoder, n_actions: int, action_dim: int = 5,
                 hidden: Sequence[int] = (64, 32)):
        super().__init__()
        if n_actions < 2:
            raise ValueError(f"n_actions must be >= 2, got {n_actions}")
        self.method, self.n_actions = method, n_actions
        self.latent_actions = method in LATENT_ACTION_METHODS
        self.encoder = encoder
        d = encoder.state_dim
        a_in = action_dim if self.latent_actions else n_actions
        self.action_encoder = ActionEncoder(d, n_actions, action_dim, hidden) if self.latent_actions else None
        self.action_decoder = ActionDecoder(action_dim, n_actions, hidden) if self.latent_actions else None
        self.transition = LatentTransition(d, a_in, hidden)
        self.reward = LatentReward(d, a_in, hidden)

    def action_input(self, s: th.Tensor, a: th.Tensor) -> th.Tensor:
        """What T̄ and R̄ receive for the discrete actions ``a`` in latent states ``s``."""
        if self.latent_actions:
            return self.action_encoder(s, a)
        return F.one_hot(a.long().reshape(-1), self.n_actions).float()
