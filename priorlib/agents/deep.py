"""Thin glue over Stable-Baselines3: DQN, DDPG, TD3 and PPO from one config that can express the thesis's networks.

The thesis's DDPG (§5.3.3, §9.3.3, Table 8.1) differs from SB3's defaults in three ways, all
expressible here:

* the actor's linear-velocity output is a sigmoid and its angular one a tanh. SB3 squashes every
  output with tanh and maps it to the action box, so for v ∈ [0, 1] it outputs (tanh(x) + 1) / 2 =
  sigmoid(2x): the same function family, so SB3's actor *is* the thesis's actor up to a factor 2 in
  the last layer's weights;
* the critic takes the action at its second layer (``critic_action_layer=1``; SB3 feeds it at the
  input, ``critic_action_layer=0``);
* the actor and critic have their own learning rates (``learning_rate`` / ``critic_learning_rate``)
  and the critic an L2 regularisation (``critic_l2``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3 import DDPG, DQN, PPO, TD3
from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise
from stable_baselines3.common.policies import ContinuousCritic
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.td3.policies import TD3Policy
from torch import nn

from priorlib.config import as_tuples, check_keywords

ALGORITHMS = ("dqn", "ddpg", "td3", "ppo")
ACTIVATIONS = {"relu": nn.ReLU, "tanh": nn.Tanh, "elu": nn.ELU}
NOISES = ("none", "normal", "ou")
SCHEDULES = ("constant", "linear")


@dataclass(frozen=True)
class AgentConfig:
    """One SB3 agent: algorithm, networks, optimiser and exploration (SB3's defaults where a field is None)."""

    algo: str
    net_arch: tuple[int, ...] = (64, 64)
    critic_arch: tuple[int, ...] | None = None     # DDPG / TD3 critic (None: net_arch)
    activation: str = "relu"
    learning_rate: float | None = None             # the actor's (or the only) learning rate
    critic_learning_rate: float | None = None      # DDPG / TD3 only
    critic_l2: float = 0.0                         # DDPG / TD3: weight decay of the critic's optimiser
    critic_action_layer: int = 0                   # DDPG / TD3: hidden layer whose input gets the action
    gamma: float = 0.99
    batch_size: int | None = None
    buffer_size: int | None = None
    learning_starts: int | None = None
    tau: float | None = None
    train_freq: int | None = None
    gradient_steps: int | None = None
    target_update_interval: int | None = None      # DQN
    exploration_fraction: float | None = None      # DQN
    exploration_final_eps: float | None = None     # DQN
    action_noise: str = "normal"                   # DDPG / TD3: none | normal | ou
    noise_sigma: float = 0.1
    noise_theta: float = 0.15                      # OU only
    n_steps: int | None = None                     # PPO: steps per env between updates
    n_epochs: int | None = None                    # PPO
    ent_coef: float | None = None                  # PPO
    clip_range: float | None = None                # PPO
    gae_lambda: float | None = None                # PPO
    schedule: str = "constant"                     # "linear": learning rate (PPO: and clip range) fall to 0 (RL-Zoo's lin_)
    features_extractor: str | None = None          # a name in priorlib.agents.extractors.EXTRACTORS (None: SB3's)
    recurrent: bool = False                        # PPO: sb3-contrib's RecurrentPPO (one LSTM layer)
    lstm_hidden_size: int = 64                     # RecurrentPPO's LSTM width
    extra: dict[str, Any] = field(default_factory=dict)   # any other SB3 keyword

    def __post_init__(self):
        if self.algo not in ALGORITHMS:
            raise ValueError(f"unknown algorithm {self.algo!r}; available: {', '.join(ALGORITHMS)}")
        if self.activation not in ACTIVATIONS:
            raise ValueError(f"unknown activation {self.activation!r}; available: {', '.join(ACTIVATIONS)}")
        if self.action_noise not in NOISES:
            raise ValueError(f"unknown action_noise {self.action_noise!r}; available: {', '.join(NOISES)}")
        if self.schedule not in SCHEDULES:
            raise ValueError(f"unknown schedule {self.schedule!r}; available: {', '.join(SCHEDULES)}")
        if self.schedule == "linear" and self.learning_rate is None:
            raise ValueError("schedule='linear' needs a learning_rate to start from")
        if self.features_extractor is not None:
            from priorlib.agents.extractors import EXTRACTORS
            if self.features_extractor not in EXTRACTORS:
                raise ValueError(f"unknown features_extractor {self.features_extractor!r}; "
                                 f"available: {', '.join(EXTRACTORS)}")
        if self.algo != "ppo":
            for name in ("clip_range", "gae_lambda"):
                if getattr(self, name) is not None:
                    raise ValueError(f"{name} applies to PPO only, not {self.algo}")
            if self.recurrent:
                raise ValueError(f"recurrent applies to PPO only, not {self.algo}")
        if not self.net_arch or min(self.net_arch) < 1:
            raise ValueError(f"net_arch needs positive layer sizes, got {self.net_arch}")
        arch = self.critic_arch or self.net_arch
        if not 0 <= self.critic_action_layer < len(arch):
            raise ValueError(f"critic_action_layer must be in [0, {len(arch)}) for critic layers {arch}, "
                             f"got {self.critic_action_layer}")
        if not 0 <= self.gamma <= 1:
            raise ValueError(f"gamma must be in [0, 1], got {self.gamma}")
        if self.algo not in ("ddpg", "td3"):
            for name in ("critic_learning_rate", "critic_arch"):
                if getattr(self, name) is not None:
                    raise ValueError(f"{name} applies to DDPG and TD3 only, not {self.algo}")
            if self.critic_action_layer or self.critic_l2:
                raise ValueError(f"critic_action_layer / critic_l2 apply to DDPG and TD3 only, not {self.algo}")

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> AgentConfig:
        """A config from keywords; ValueError names unknown ones."""
        check_keywords(cls, kwargs, "agent")
        return cls(**as_tuples(kwargs, ("net_arch", "critic_arch")))


class LateActionQ(nn.Module):
    """Q(s, a) whose action enters at hidden layer ``action_layer`` (0: at the input)."""

    def __init__(self, features_dim: int, action_dim: int, net_arch: tuple[int, ...], activation_fn: type[nn.Module],
                 action_layer: int):
        super().__init__()
        head, tail = list(net_arch[:action_layer]), list(net_arch[action_layer:])
        layers: list[nn.Module] = []
        last = features_dim
        for width in head:
            layers += [nn.Linear(last, width), activation_fn()]
            last = width
        self.state_net = nn.Sequential(*layers)
        layers, last = [], last + action_dim
        for width in tail:
            layers += [nn.Linear(last, width), activation_fn()]
            last = width
        layers.append(nn.Linear(last, 1))
        self.joint_net = nn.Sequential(*layers)

    def forward(self, features: th.Tensor, actions: th.Tensor) -> th.Tensor:
        return self.joint_net(th.cat([self.state_net(features), actions], dim=1))


class LateActionCritic(ContinuousCritic):
    """SB3's continuous critic with the action fed at a chosen hidden layer."""

    def __init__(self, observation_space: gym.Space, action_space: gym.spaces.Box, net_arch: list[int],
                 features_extractor: Any, features_dim: int, activation_fn: type[nn.Module] = nn.ReLU,
                 normalize_images: bool = True, n_critics: int = 2, share_features_extractor: bool = True,
                 action_layer: int = 1):
        super().__init__(observation_space, action_space, net_arch, features_extractor, features_dim, activation_fn,
                         normalize_images, n_critics, share_features_extractor)
        action_dim = int(np.prod(action_space.shape))
        self.q_networks = []
        for idx in range(n_critics):
            q = LateActionQ(features_dim, action_dim, tuple(net_arch), activation_fn, action_layer)
            self.add_module(f"qf{idx}", q)       # replaces SB3's input-concatenating network of the same name
            self.q_networks.append(q)

    def forward(self, obs: th.Tensor, actions: th.Tensor) -> tuple[th.Tensor, ...]:
        with th.set_grad_enabled(not self.share_features_extractor):
            features = self.extract_features(obs, self.features_extractor)
        return tuple(q(features, actions) for q in self.q_networks)

    def q1_forward(self, obs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        with th.no_grad():
            features = self.extract_features(obs, self.features_extractor)
        return self.q_networks[0](features, actions)


class ThesisTD3Policy(TD3Policy):
    """TD3 / DDPG policy whose critic can take the action at a hidden layer (``critic_action_layer``)."""

    def __init__(self, *args: Any, critic_action_layer: int = 0, **kwargs: Any):
        self.critic_action_layer = critic_action_layer
        super().__init__(*args, **kwargs)

    def make_critic(self, features_extractor=None) -> ContinuousCritic:
        if self.critic_action_layer == 0:
            return super().make_critic(features_extractor)
        kw = self._update_features_extractor(self.critic_kwargs, features_extractor)
        return LateActionCritic(action_layer=self.critic_action_layer, **kw).to(self.device)


class _TwoRates:
    """Mixin: the critic follows ``critic_learning_rate`` (constant) instead of the actor's schedule."""

    critic_learning_rate: float | None = None

    def _update_learning_rate(self, optimizers):  # type: ignore[override]
        if self.critic_learning_rate is None:
            return super()._update_learning_rate(optimizers)
        super()._update_learning_rate([self.actor.optimizer])
        for group in self.critic.optimizer.param_groups:
            group["lr"] = self.critic_learning_rate


class ThesisDDPG(_TwoRates, DDPG):
    """SB3 DDPG with a separate critic learning rate."""


class ThesisTD3(_TwoRates, TD3):
    """SB3 TD3 with a separate critic learning rate."""


def _set_if(kw: dict[str, Any], cfg: AgentConfig, names: tuple[str, ...]) -> None:
    for n in names:
        v = getattr(cfg, n)
        if v is not None:
            kw[n] = v


def _linear(start: float) -> Any:
    """RL-Zoo's ``lin_<start>``: a value that falls linearly from ``start`` to 0 over training."""
    return lambda progress_remaining: progress_remaining * start


def _policy_kwargs(cfg: AgentConfig) -> dict[str, Any]:
    kw: dict[str, Any] = {"net_arch": list(cfg.net_arch), "activation_fn": ACTIVATIONS[cfg.activation]}
    if cfg.features_extractor is not None:
        from priorlib.agents.extractors import EXTRACTORS
        kw["features_extractor_class"] = EXTRACTORS[cfg.features_extractor]
    return kw


def make_agent(cfg: AgentConfig, env: gym.Env | Any, seed: int = 0, verbose: int = 0) -> Any:
    """The SB3 model for ``cfg`` on ``env``; one ``seed`` seeds Python, NumPy, torch, the env and SB3."""
    set_random_seed(seed)
    th.set_num_threads(1)
    act = ACTIVATIONS[cfg.activation]
    kw: dict[str, Any] = {"gamma": cfg.gamma, "seed": seed, "verbose": verbose, "device": "cpu"}
    _set_if(kw, cfg, ("learning_rate", "batch_size"))
    if cfg.schedule == "linear":
        kw["learning_rate"] = _linear(cfg.learning_rate)
    dict_obs = isinstance(env.observation_space, gym.spaces.Dict)
    if cfg.algo == "ppo":
        _set_if(kw, cfg, ("n_steps", "n_epochs", "ent_coef", "clip_range", "gae_lambda"))
        if cfg.schedule == "linear":
            kw["clip_range"] = _linear(cfg.clip_range if cfg.clip_range is not None else 0.2)
        kw["policy_kwargs"] = _policy_kwargs(cfg)
        if cfg.recurrent:
            from sb3_contrib import RecurrentPPO
            kw["policy_kwargs"].update(lstm_hidden_size=cfg.lstm_hidden_size, n_lstm_layers=1)
            model = RecurrentPPO("MultiInputLstmPolicy" if dict_obs else "MlpLstmPolicy", env, **kw, **cfg.extra)
        else:
            model = PPO("MultiInputPolicy" if dict_obs else "MlpPolicy", env, **kw, **cfg.extra)
    elif cfg.algo == "dqn":
        _set_if(kw, cfg, ("buffer_size", "learning_starts", "tau", "train_freq", "gradient_steps",
                          "target_update_interval", "exploration_fraction", "exploration_final_eps"))
        kw["policy_kwargs"] = _policy_kwargs(cfg)
        model = DQN("MultiInputPolicy" if dict_obs else "MlpPolicy", env, **kw, **cfg.extra)
    else:
        _set_if(kw, cfg, ("buffer_size", "learning_starts", "tau", "train_freq", "gradient_steps"))
        n = int(np.prod(env.action_space.shape))
        if cfg.action_noise == "normal":
            kw["action_noise"] = NormalActionNoise(np.zeros(n), cfg.noise_sigma * np.ones(n))
        elif cfg.action_noise == "ou":
            kw["action_noise"] = OrnsteinUhlenbeckActionNoise(np.zeros(n), cfg.noise_sigma * np.ones(n),
                                                              theta=cfg.noise_theta)
        kw["policy_kwargs"] = {"net_arch": {"pi": list(cfg.net_arch), "qf": list(cfg.critic_arch or cfg.net_arch)},
                               "activation_fn": act, "critic_action_layer": cfg.critic_action_layer}
        cls = ThesisDDPG if cfg.algo == "ddpg" else ThesisTD3
        model = cls(ThesisTD3Policy, env, **kw, **cfg.extra)
        model.critic_learning_rate = cfg.critic_learning_rate
        if cfg.critic_l2 or cfg.critic_learning_rate is not None:
            lr = cfg.critic_learning_rate if cfg.critic_learning_rate is not None else model.lr_schedule(1.0)
            model.critic.optimizer = th.optim.Adam(model.critic.parameters(), lr=lr, weight_decay=cfg.critic_l2)
    return model

