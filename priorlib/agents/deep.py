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

Not from the thesis: ``actor_pre_tanh_penalty`` adds a penalty on the actor's pre-tanh activations to its loss
(:class:`PreTanhPenalty`). Without it chapter 9's actor drives its velocity to a bound of the action box within a
few thousand steps, where the tanh's gradient vanishes, and never leaves it (``benchmarks/ch09_learning.py``).
"""

from __future__ import annotations

import contextlib
import copy
from fractions import Fraction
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

from priorlib.agents.config import ACTIVATIONS, ALGORITHMS, NOISES, SCHEDULES, AgentConfig  # noqa: F401  (re-exported)

ACTIVATION_MODULES = {"relu": nn.ReLU, "tanh": nn.Tanh, "elu": nn.ELU}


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


class PreTanhPenalty(nn.Module):
    """The identity in the forward pass; in the backward pass it adds ``weight`` · x / batch to x's gradient, i.e. the
    gradient of weight / 2 · (the batch mean of Σ x²). Placed between the actor's last layer and its tanh, it adds that
    penalty on the pre-tanh activations to the actor's loss without touching SB3's training loop (a gradient hook);
    the target actor, evaluated without gradients, is unaffected."""

    def __init__(self, weight: float):
        super().__init__()
        self.weight = float(weight)

    def forward(self, x: th.Tensor) -> th.Tensor:
        if self.weight and x.requires_grad and th.is_grad_enabled():
            held = x.detach()
            x.register_hook(lambda g: g + self.weight * held / held.shape[0])
        return x

    def extra_repr(self) -> str:
        return f"weight={self.weight}"


def penalise_pre_tanh(model: Any, weight: float) -> None:
    """Put a :class:`PreTanhPenalty` of ``weight`` before the tanh of a DDPG / TD3 model's actor and target actor
    (parameter names and values unchanged). A model saved and loaded through SB3 comes back without it."""
    for actor in (model.actor, model.actor_target):
        layers = list(actor.mu)
        if not isinstance(layers[-1], nn.Tanh):
            raise ValueError(f"the actor's last layer is {layers[-1]!r}, not a tanh: no pre-tanh activation to penalise")
        if any(isinstance(m, PreTanhPenalty) for m in layers):
            raise ValueError("the actor already carries a pre-tanh penalty")
        actor.mu = nn.Sequential(*layers[:-1], PreTanhPenalty(weight), layers[-1])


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


def _extractor_kwargs(cfg: AgentConfig) -> dict[str, Any]:
    """The policy keywords of ``cfg.features_extractor`` (none when it is None: SB3's own extractor)."""
    kw: dict[str, Any] = {}
    if cfg.features_extractor is not None:
        from priorlib.agents.extractors import EXTRACTORS
        kw["features_extractor_class"] = EXTRACTORS[cfg.features_extractor]
        if cfg.features_kwargs:
            kw["features_extractor_kwargs"] = dict(cfg.features_kwargs)
        if cfg.features_extractor == "state_net":
            kw["normalize_images"] = False        # the State-Net scales its camera input itself
    return kw


def _policy_kwargs(cfg: AgentConfig) -> dict[str, Any]:
    kw: dict[str, Any] = {"net_arch": list(cfg.net_arch), "activation_fn": ACTIVATION_MODULES[cfg.activation]}
    if cfg.optimizer_foreach:
        kw["optimizer_kwargs"] = {"foreach": True}
    kw.update(_extractor_kwargs(cfg))
    return kw


@contextlib.contextmanager
def flushed_denormals():
    """Inside the block, torch flushes subnormal floats to zero on this thread (``torch.set_flush_denormal``); on
    leaving it, torch's default (no flushing) is back.

    Why: a critic with L2 regularisation (Table 8.1's 1e-2) decays the weights of dead ReLU units towards zero,
    through the subnormal range, where every multiply is many times slower on x86. Measured on the thesis's
    3 × 512 DDPG without flushing: 9,658 subnormal critic weights by 3,000 steps, and 44 → 28 env steps/s. The
    values that flushing changes are below 1.2e-38, far under any weight that matters, but they are changes:
    a run with flushing is not bit-identical to one without."""
    if not th.set_flush_denormal(True):
        yield            # a CPU without FTZ/DAZ: nothing to switch
        return
    try:
        yield
    finally:
        th.set_flush_denormal(False)


def replay_schedule(replay_ratio: float, n_envs: int) -> tuple[int, int]:
    """SB3's (train_freq, gradient_steps) for ``replay_ratio`` gradient steps per env step with ``n_envs`` envs
    stepped together: ``gradient_steps`` updates every ``train_freq`` vector steps, the smallest whole pair (up to
    64 vector steps) within 1 % of the ratio. ValueError names the ratio when there is none."""
    per_vec_step = Fraction(replay_ratio * n_envs).limit_denominator(64)
    grad, freq = per_vec_step.numerator, per_vec_step.denominator
    achieved = grad / (freq * n_envs)
    if grad < 1 or abs(achieved - replay_ratio) > 0.01 * replay_ratio:
        raise ValueError(f"replay_ratio {replay_ratio} with {n_envs} envs has no whole schedule of at most 64 vector "
                         f"steps per update round")
    return freq, grad


def make_agent(cfg: AgentConfig, env: gym.Env | Any, seed: int = 0, verbose: int = 0) -> Any:
    """The SB3 model for ``cfg`` on ``env``; one ``seed`` seeds Python, NumPy, torch, the env and SB3."""
    set_random_seed(seed)
    th.set_num_threads(1)
    extra = copy.deepcopy(cfg.extra)            # SB3 updates replay_buffer_kwargs in place; the config stays frozen
    if cfg.algo != "ppo" and getattr(env, "timeouts_terminal", False):
        rb = extra.setdefault("replay_buffer_kwargs", {})
        rb.setdefault("handle_timeout_termination", False)     # the reward ends timeouts like crashes (Eq. 5.6, 8.14)
    act = ACTIVATION_MODULES[cfg.activation]
    kw: dict[str, Any] = {"gamma": cfg.gamma, "seed": seed, "verbose": verbose, "device": "cpu"}
    _set_if(kw, cfg, ("learning_rate", "batch_size"))
    if cfg.replay_ratio is not None:
        kw["train_freq"], kw["gradient_steps"] = replay_schedule(cfg.replay_ratio, getattr(env, "num_envs", 1))
    if cfg.n_step_return > 1:
        if isinstance(env.observation_space, gym.spaces.Dict):
            raise ValueError("n_step_return > 1 needs flat observations (SB3's n-step buffer has no Dict version); "
                             "flatten them, e.g. with priorlib.envs.vec.FlattenVecObs")
        kw["n_steps"] = cfg.n_step_return
    if cfg.schedule == "linear":
        kw["learning_rate"] = _linear(cfg.learning_rate)
    dict_obs = isinstance(env.observation_space, gym.spaces.Dict)
    if cfg.algo == "ppo":
        _set_if(kw, cfg, ("n_steps", "n_epochs", "ent_coef", "clip_range", "gae_lambda"))
        if cfg.schedule == "linear":
            kw["clip_range"] = _linear(cfg.clip_range if cfg.clip_range is not None else 0.2)
        kw["policy_kwargs"] = _policy_kwargs(cfg)
        if cfg.log_std_init is not None:
            kw["policy_kwargs"]["log_std_init"] = cfg.log_std_init
        if cfg.recurrent:
            from sb3_contrib import RecurrentPPO
            kw["policy_kwargs"].update(lstm_hidden_size=cfg.lstm_hidden_size, n_lstm_layers=1)
            model = RecurrentPPO("MultiInputLstmPolicy" if dict_obs else "MlpLstmPolicy", env, **kw, **extra)
        else:
            model = PPO("MultiInputPolicy" if dict_obs else "MlpPolicy", env, **kw, **extra)
    elif cfg.algo == "dqn":
        _set_if(kw, cfg, ("buffer_size", "learning_starts", "tau", "train_freq", "gradient_steps",
                          "target_update_interval", "exploration_fraction", "exploration_final_eps"))
        kw["policy_kwargs"] = _policy_kwargs(cfg)
        model = DQN("MultiInputPolicy" if dict_obs else "MlpPolicy", env, **kw, **extra)
    else:
        _set_if(kw, cfg, ("buffer_size", "learning_starts", "tau", "train_freq", "gradient_steps"))
        n = int(np.prod(env.action_space.shape))
        if cfg.action_noise == "normal":
            kw["action_noise"] = NormalActionNoise(np.zeros(n), cfg.noise_sigma * np.ones(n))
        elif cfg.action_noise == "ou":
            kw["action_noise"] = OrnsteinUhlenbeckActionNoise(np.zeros(n), cfg.noise_sigma * np.ones(n),
                                                              theta=cfg.noise_theta, dt=cfg.noise_dt)
        kw["policy_kwargs"] = {"net_arch": {"pi": list(cfg.net_arch), "qf": list(cfg.critic_arch or cfg.net_arch)},
                               "activation_fn": act, "critic_action_layer": cfg.critic_action_layer}
        if cfg.optimizer_foreach:
            kw["policy_kwargs"]["optimizer_kwargs"] = {"foreach": True}
        kw["policy_kwargs"].update(_extractor_kwargs(cfg))     # actor and critic each build one (SB3's default)
        cls = ThesisDDPG if cfg.algo == "ddpg" else ThesisTD3
        model = cls(ThesisTD3Policy, env, **kw, **extra)
        model.critic_learning_rate = cfg.critic_learning_rate
        if cfg.critic_l2 or cfg.critic_learning_rate is not None:
            lr = cfg.critic_learning_rate if cfg.critic_learning_rate is not None else model.lr_schedule(1.0)
            model.critic.optimizer = th.optim.Adam(model.critic.parameters(), lr=lr, weight_decay=cfg.critic_l2,
                                                   foreach=cfg.optimizer_foreach or None)
        if cfg.actor_pre_tanh_penalty:
            penalise_pre_tanh(model, cfg.actor_pre_tanh_penalty)
    return model

