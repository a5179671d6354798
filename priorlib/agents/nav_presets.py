"""Agent presets that learn the chapters' navigation tasks inside a default budget, each with its deviations.

A :class:`NavPreset` is one SB3 agent (an :class:`~priorlib.agents.config.AgentConfig`) on one task of
:mod:`priorlib.envs.tasks`, with the number of robots stepped together and the env-step budget a
default profile gives it. ``thesis=True`` marks the thesis's own settings (Table 8.1 for DDPG; for DQN,
which chapter 4 leaves unspecified, the reproduction spec's choices); every other preset lists each
setting it changes and why in ``deviations``. ``full`` profiles keep the thesis presets.

The learning curves that justify each preset are measured by ``benchmarks/learning.py`` and drawn in
``notebooks/00_agents.ipynb``.

Light module: no torch, so chapter profiles can name presets and load in well under a second.
"""

from __future__ import annotations

from dataclasses import dataclass

from priorlib.agents.config import AgentConfig

#: Table 8.1 (and Table 9.1): DDPG as the thesis trained it. Chapter 5's networks are 3 × 512, chapter 8's
#: 256-128; OU noise with dt = 1 (the thesis's x += θ(μ − x) + σ·N, not SB3's default dt = 0.01).
TABLE_8_1 = dict(learning_rate=1e-3, critic_learning_rate=1e-4, critic_l2=1e-2, gamma=0.99, tau=1e-3,
                 action_noise="ou", noise_sigma=0.2, noise_theta=0.15, noise_dt=1.0, batch_size=64,
                 replay_ratio=1.0, learning_starts=1000)

#: What every learning preset shares: 256-256 nets, batch 256 at replay ratio 0.25 over 8 robots, τ = 0.005,
#: Gaussian exploration, multi-tensor Adam (the same arithmetic as SB3's default Adam, faster).
_LEARNER = dict(net_arch=(256, 256), learning_rate=1e-3, batch_size=256, tau=5e-3, replay_ratio=0.25,
                learning_starts=2000, optimizer_foreach=True)
_CONTINUOUS = dict(_LEARNER, action_noise="normal", noise_sigma=0.2)
#: The continuous learning presets' settings, for chapters that build their own DDPG on them (chapter 5).
CONTINUOUS_LEARNER = dict(_CONTINUOUS)
_DISCRETE = dict(_LEARNER, target_update_interval=8, exploration_fraction=0.2, exploration_final_eps=0.05)

#: The deviations of the learning presets, each stated once (the thesis: one robot, one update of 64 per env step).
BATCHED = "8 robots stepped together (BatchedNavVecEnv) instead of one: 8 × more env steps per policy forward"
REPLAY = ("replay ratio 0.25 at batch 256 instead of 1 at 64: the same 64 samples per env step in a quarter of the "
          "updates, each on a larger batch")
WIDTH = "networks 256-256 (instead of 3 × 512 in ch5, 256-128 in ch8, unstated in ch4)"
TAU = "τ = 0.005 instead of 1e-3: the target networks follow within ~200 instead of ~1000 target updates"
SHARED_DEVIATIONS = (BATCHED, REPLAY, WIDTH, TAU)
NOISE_LR = ("Gaussian exploration noise σ = 0.2 instead of OU (σ 0.2, θ 0.15)",
            "one learning rate 1e-3 and no L2 for the critic instead of 1e-4 with L2 1e-2")
TD3_ALGO = "TD3 (twin critics, delayed actor, target smoothing) instead of DDPG"
DDPG_DEVIATIONS = SHARED_DEVIATIONS + NOISE_LR
TD3_DEVIATIONS = DDPG_DEVIATIONS + (TD3_ALGO,)
#: Chapter 8's Env-1 (walls that make local minima) learns faster with twice the updates at half the batch (the
#: same 64 samples per env step); measured on seed 0: 0.70 success on the test pairs at 200k env steps, against
#: 0.46 at 140k (and 0.26 at 80k for both) with 0.25 × 256.
CH8 = dict(batch_size=128, replay_ratio=0.5)
REPLAY_CH8 = ("replay ratio 0.5 at batch 128 instead of 1 at 64: the same 64 samples per env step in half the "
              "updates (on ch8 Env-1 it learnt faster than 0.25 at 256)")
CH8_DDPG_DEVIATIONS = (BATCHED, REPLAY_CH8, WIDTH, TAU) + NOISE_LR
CH8_TD3_DEVIATIONS = CH8_DDPG_DEVIATIONS + (TD3_ALGO,)


@dataclass(frozen=True)
class NavPreset:
    """One agent on one navigation task with its default budget and stated deviations from the thesis; it is
    called ``<group>/<variant>`` (the group is the chapter task it serves, e.g. ``ch8_env1/td3``)."""

    group: str
    variant: str
    task: str
    agent: AgentConfig
    n_envs: int
    env_steps: int                 # the default budget: about 10 minutes of one core (measured; smaller where the
                                   # preset has learnt long before, e.g. ch4 / ch5)
    thesis: bool = False           # True: the thesis's settings, unchanged
    deviations: tuple[str, ...] = ()

    @property
    def name(self) -> str:
        return f"{self.group}/{self.variant}"

    def __post_init__(self):
        # the task's name is checked where the preset is built (envs.tasks.task_kwargs names an unknown one): the
        # registry's package loads the simulator, and profiles name presets without loading it
        for part in (self.group, self.variant):
            if not part or "/" in part:
                raise ValueError(f"preset group and variant must be non-empty and without '/', got {part!r}")
        if self.n_envs < 1 or self.env_steps < self.n_envs:
            raise ValueError(f"preset {self.name!r}: needs n_envs >= 1 and env_steps >= n_envs, "
                             f"got {self.n_envs} and {self.env_steps}")
        if self.thesis and self.deviations:
            raise ValueError(f"preset {self.name!r} is marked thesis=True but lists deviations")
        if not self.thesis and not self.deviations:
            raise ValueError(f"preset {self.name!r} deviates from the thesis but says nothing about how")


def _agent(algo: str, **kw) -> AgentConfig:
    return AgentConfig(algo=algo, buffer_size=kw.pop("buffer_size", 300_000), **kw)


PRESETS: dict[str, NavPreset] = {p.name: p for p in (
    # ---- chapter 4 Env-1: discrete commands, DQN -------------------------------------------------------
    NavPreset("ch4_env1", "dqn-thesis", "ch4_env1",
              _agent("dqn", net_arch=(64, 64), learning_rate=1e-3, batch_size=64, buffer_size=50_000,
                     learning_starts=1000, target_update_interval=1000, replay_ratio=1.0,
                     exploration_fraction=1e-6, exploration_final_eps=0.1, extra={"exploration_initial_eps": 0.1}),
              n_envs=1, env_steps=360_000, thesis=True),
    NavPreset("ch4_env1", "dqn", "ch4_env1", _agent("dqn", **_DISCRETE), n_envs=8, env_steps=160_000,
              deviations=(BATCHED, REPLAY, "networks 256-256 instead of the spec's 64-64") + (
                  "soft target updates (τ = 0.005 after every step of the 8 robots) instead of a hard copy every 1000 steps",
                  "ε falls from 1 to 0.05 over the first 20 % of training instead of a constant 0.1")),
    # ---- chapter 5 Env-1: continuous commands, DDPG (TD3 beside it) ------------------------------------
    NavPreset("ch5_env1", "ddpg-thesis", "ch5_env1", _agent("ddpg", net_arch=(512, 512, 512), critic_action_layer=1,
                                                        **TABLE_8_1),
              n_envs=1, env_steps=30_000, thesis=True),   # ~10 min at the measured 50 env steps/s (with subnormals
                                                          # flushed: deep.flushed_denormals; 6.6/s without)
    NavPreset("ch5_env1", "ddpg", "ch5_env1", _agent("ddpg", **_CONTINUOUS), n_envs=8, env_steps=80_000,
              deviations=DDPG_DEVIATIONS),
    NavPreset("ch5_env1", "td3", "ch5_env1", _agent("td3", **_CONTINUOUS), n_envs=8, env_steps=80_000,
              deviations=TD3_DEVIATIONS),
    # ---- chapter 8 Env-1: Husarion, 100 beams at 3 m, target-driven reward ---------------------------
    NavPreset("ch8_env1", "ddpg-thesis", "ch8_env1", _agent("ddpg", net_arch=(256, 128), **TABLE_8_1),
              n_envs=1, env_steps=140_000, thesis=True),
    NavPreset("ch8_env1", "ddpg", "ch8_env1", _agent("ddpg", **{**_CONTINUOUS, **CH8}), n_envs=8, env_steps=192_000,
              deviations=CH8_DDPG_DEVIATIONS),
    NavPreset("ch8_env1", "td3", "ch8_env1", _agent("td3", **{**_CONTINUOUS, **CH8}), n_envs=8, env_steps=192_000,
              deviations=CH8_TD3_DEVIATIONS),
    # ---- the learning tests' small room ------------------------------------------------------------------
    NavPreset("small_room", "dqn", "small_room_discrete", _agent("dqn", **_DISCRETE), n_envs=8, env_steps=20_000,
              deviations=("the learning tests' preset: chapter 4's DQN learner on a 2 m room",)),
    NavPreset("small_room", "ddpg", "small_room", _agent("ddpg", **_CONTINUOUS), n_envs=8, env_steps=20_000,
              deviations=("the learning tests' preset: chapter 5 / 8's DDPG learner on a 2 m room",)),
    NavPreset("small_room", "td3", "small_room", _agent("td3", **_CONTINUOUS), n_envs=8, env_steps=20_000,
              deviations=("the learning tests' preset: chapter 5 / 8's TD3 learner on a 2 m room",)),
)}


def preset(name: str) -> NavPreset:
    """The preset called ``name``; ValueError lists the available ones."""
    if name not in PRESETS:
        raise ValueError(f"unknown navigation preset {name!r}; available: {', '.join(PRESETS)}")
    return PRESETS[name]
