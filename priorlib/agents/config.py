"""The configuration of one Stable-Baselines3 agent (algorithm, networks, optimiser, exploration).

Kept apart from :mod:`priorlib.agents.deep` (which builds the agents) so that chapter profiles, which hold
agent configs, load without torch: the command line checks a run's parameters in well under a second.
"""

from __future__ import annotations

import math

from dataclasses import MISSING, dataclass, field, fields
from typing import Any

from priorlib.config import as_tuples, check_keywords

ALGORITHMS = ("dqn", "ddpg", "td3", "ppo")
ACTIVATIONS = ("relu", "tanh", "elu")  # torch modules: priorlib.agents.deep.ACTIVATION_MODULES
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
    actor_pre_tanh_penalty: float = 0.0            # DDPG / TD3: w / 2 · the actor's squared pre-tanh activations
                                                   # (batch mean) added to its loss: keeps the actor off the tanh's
                                                   # saturated ends, where its gradient vanishes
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
    replay_ratio: float | None = None              # DQN / DDPG / TD3: gradient steps per env step over all envs
                                                   # (sets train_freq and gradient_steps from the env count)
    n_step_return: int = 1                         # DQN / DDPG / TD3: SB3's n-step returns (NStepReplayBuffer)
    action_noise: str = "normal"                   # DDPG / TD3: none | normal | ou
    noise_sigma: float = 0.1
    noise_theta: float = 0.15                      # OU only
    noise_dt: float = 1e-2                         # OU only: SB3's default 0.01; DDPG's (and the thesis's) OU is dt = 1
    optimizer_foreach: bool = False                # Adam's multi-tensor (foreach) kernels: the same maths, faster
    n_steps: int | None = None                     # PPO: steps per env between updates
    n_epochs: int | None = None                    # PPO
    ent_coef: float | None = None                  # PPO
    clip_range: float | None = None                # PPO
    gae_lambda: float | None = None                # PPO
    schedule: str = "constant"                     # "linear": learning rate (PPO: and clip range) fall to 0 (RL-Zoo's lin_)
    features_extractor: str | None = None          # a name in priorlib.agents.extractors.EXTRACTORS (None: SB3's)
    features_kwargs: dict[str, Any] = field(default_factory=dict)   # keywords of that extractor
    recurrent: bool = False                        # PPO: sb3-contrib's RecurrentPPO (one LSTM layer)
    log_std_init: float | None = None              # PPO, continuous actions: initial log std of the Gaussian (SB3: 0)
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
        elif self.features_kwargs:
            raise ValueError("features_kwargs needs a features_extractor")
        if self.algo != "ppo":
            for name in ("clip_range", "gae_lambda"):
                if getattr(self, name) is not None:
                    raise ValueError(f"{name} applies to PPO only, not {self.algo}")
            if self.recurrent:
                raise ValueError(f"recurrent applies to PPO only, not {self.algo}")
            if self.log_std_init is not None:
                raise ValueError(f"log_std_init applies to PPO only, not {self.algo}")
        if self.replay_ratio is not None:
            if self.algo == "ppo":
                raise ValueError("replay_ratio applies to DQN, DDPG and TD3, not ppo")
            if not self.replay_ratio > 0:
                raise ValueError(f"replay_ratio must be > 0, got {self.replay_ratio}")
            if self.train_freq is not None or self.gradient_steps is not None:
                raise ValueError("give replay_ratio or train_freq / gradient_steps, not both")
        if self.n_step_return < 1:
            raise ValueError(f"n_step_return must be >= 1, got {self.n_step_return}")
        if self.n_step_return > 1 and self.algo == "ppo":
            raise ValueError("n_step_return applies to DQN, DDPG and TD3, not ppo (PPO's n_steps is its rollout)")
        if not self.noise_dt > 0:
            raise ValueError(f"noise_dt must be > 0, got {self.noise_dt}")
        if not self.net_arch or min(self.net_arch) < 1:
            raise ValueError(f"net_arch needs positive layer sizes, got {self.net_arch}")
        arch = self.critic_arch or self.net_arch
        if not 0 <= self.critic_action_layer < len(arch):
            raise ValueError(f"critic_action_layer must be in [0, {len(arch)}) for critic layers {arch}, "
                             f"got {self.critic_action_layer}")
        if not (math.isfinite(self.actor_pre_tanh_penalty) and self.actor_pre_tanh_penalty >= 0):
            raise ValueError(f"actor_pre_tanh_penalty must be >= 0, got {self.actor_pre_tanh_penalty}")
        if not 0 <= self.gamma <= 1:
            raise ValueError(f"gamma must be in [0, 1], got {self.gamma}")
        if self.algo not in ("ddpg", "td3"):
            for name in ("critic_learning_rate", "critic_arch"):
                if getattr(self, name) is not None:
                    raise ValueError(f"{name} applies to DDPG and TD3 only, not {self.algo}")
            if self.critic_action_layer or self.critic_l2 or self.actor_pre_tanh_penalty:
                raise ValueError(f"critic_action_layer / critic_l2 / actor_pre_tanh_penalty apply to DDPG and TD3 only, "
                                 f"not {self.algo}")

    def record(self) -> dict[str, Any]:
        """The settings a results file records: the algorithm and every field that differs from its default.

        A field added later with a default that keeps the old behaviour leaves the record unchanged, so stored
        results stay current; a changed value changes the record and makes them stale."""
        out: dict[str, Any] = {"algo": self.algo}
        for f in fields(self):
            default = f.default_factory() if f.default_factory is not MISSING else f.default
            value = getattr(self, f.name)
            if f.name != "algo" and value != default:
                out[f.name] = value
        return out

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> AgentConfig:
        """A config from keywords; ValueError names unknown ones."""
        check_keywords(cls, kwargs, "agent")
        return cls(**as_tuples(kwargs, ("net_arch", "critic_arch")))


def config_changes(base: AgentConfig, cfg: AgentConfig) -> dict[str, Any]:
    """The fields in which ``cfg`` differs from ``base`` (name → ``cfg``'s value): what a chapter changed in the
    preset it starts from, for its deviation list and for a test that it changed nothing else."""
    return {f.name: getattr(cfg, f.name) for f in fields(AgentConfig) if getattr(cfg, f.name) != getattr(base, f.name)}
