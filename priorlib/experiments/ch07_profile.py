"""Chapter ch07 run profiles (smoke / default / full) and their overrides.

Kept apart from :mod:`priorlib.experiments.ch07` so that the command line checks ``-p`` values against them
without loading torch, gymnasium or the simulators.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from priorlib.agents.config import AgentConfig
from priorlib.profiles import check_counts, check_seeds, override, seeds_override, select_profile


#: PPO as §7.5.4 sets it, with the networks of Figs 7.5-7.7 (the feature extractor is set per observation set).
THESIS_PPO = AgentConfig(
    "ppo",
    net_arch=(128, 64),          # Figs 7.5-7.7: 128-64 tanh branches for the policy and the value function
    activation="tanh",           # Figs 7.5-7.7
    learning_rate=1e-5,          # §7.5.4
    n_steps=1000,                # §7.5.4: train batch 1000 (one env)
    batch_size=300,              # §7.5.4: minibatch 300
    n_epochs=30,                 # §7.5.4 leaves it open; RLlib's PPO default (30 SGD iterations), which the thesis ran
    clip_range=0.2,              # §7.5.4
    gae_lambda=0.99,             # §7.5.4
    ent_coef=0.005,              # §7.5.4
    gamma=0.99,                  # §7.5.4 leaves it open; RLlib's default
    lstm_hidden_size=64,         # §7.5.3 (VISUAL + LSTM) leaves the size open; our choice
)
#: Why ``default``'s PPO departs from §7.5.4 (measured; see DEFAULT_PPO).
DEFAULT_PPO_REASON = (
    "why default's PPO departs from §7.5.4: budgets ~10x smaller than the thesis's, so a 100x larger learning rate, "
    "a rollout of 500 (twice the updates per step), fewer epochs, a Gaussian policy that starts with std e^-1 = 0.37, "
    "and SB3's target_kl 0.03 (an update stops once its KL divergence passes 0.045; RLlib's PPO adapts a KL penalty "
    "towards 0.01); measured on Clamp Drive (visual, "
    "40k steps, seed 0; distance per 200-step episode, first -> last fifth of training): lr 3e-4, rollout 1000, std 1: "
    "-0.03 -> -0.05 m; std 0.37: -0.03 -> 0.17 m; and lr 1e-3: -0.03 -> 0.19 m; and rollout 500: -0.02 -> 0.89 m; "
    "target_kl was added after a skill diverged to NaN (the cause proved to be a non-finite depth pixel, "
    "now read as out of range) and kept")
#: ``default``'s PPO: our choices for budgets ~10x smaller than the thesis's (why: DEFAULT_PPO_REASON, which
#: :func:`deviations` renders into the setup row and the notebook).
DEFAULT_PPO = dataclasses.replace(THESIS_PPO, learning_rate=1e-3, n_steps=500, batch_size=250, n_epochs=10,
                                  log_std_init=-1.0, extra={"target_kl": 0.03})


#: Fig. 7.8's runs (observation set, network) and Fig. 7.9's agents; ``default`` runs a subset of each.
FIG78_RUNS = tuple((o, n) for o in ("kinematic", "visual", "visual_lstm") for n in ("static3", "random3"))
FIG79_AGENTS = ("srl_visual", "hrl_simul", "hrl_visual")


@dataclass(frozen=True)
class Ch07Profile:
    """Budgets of one chapter-7 run (steps are 20 Hz control steps of the robot).

    fig78_steps: training steps of each single-PPO run of Fig. 7.8, for each of ``fig78_runs`` ((observation set,
    network) pairs). skill_steps: pre-training steps of each skill (HRL VISUAL); master_steps:
    low-level steps of the master's training. Every agent of ``fig79_agents`` simulates the same total,
    3·skill_steps + master_steps (HRL SIMUL's skills count the steps they do not see). train_max_steps /
    fig79_max_steps / eval_max_steps: episode caps in Fig. 7.8's training (static and random 3-junction networks:
    the scripted expert needs 400-550 steps), in Fig. 7.9's (random 5-junction: it needs 714-1240) and in the
    evaluation network (1240). option_steps: low-level steps per option (§7.4.1);
    simul_rounds: alternating rounds of HRL SIMUL; master_n_steps: options per master update. baseline_episodes:
    episodes of the no-op and random policies per network (the baselines a learner must beat). ppo: the agent
    config (``THESIS_PPO`` in ``full``, ``DEFAULT_PPO`` in ``default``).
    """

    name: str
    seeds: tuple[int, ...]
    fig78_steps: int
    skill_steps: int
    master_steps: int
    fig78_runs: tuple[tuple[str, str], ...] = FIG78_RUNS
    fig79_agents: tuple[str, ...] = FIG79_AGENTS
    train_max_steps: int = 1000
    fig79_max_steps: int = 1500
    eval_max_steps: int = 3000
    option_steps: int = 30
    simul_rounds: int = 3
    master_n_steps: int = 64
    baseline_episodes: int = 10
    ppo: AgentConfig = DEFAULT_PPO

    def __post_init__(self) -> None:
        check_seeds(self.seeds)
        check_counts(self, ("fig78_steps", "skill_steps", "master_steps", "train_max_steps", "fig79_max_steps",
                            "eval_max_steps", "option_steps", "simul_rounds", "master_n_steps", "baseline_episodes"))
        for name, allowed in (("fig78_runs", FIG78_RUNS), ("fig79_agents", FIG79_AGENTS)):
            chosen = getattr(self, name)
            bad = [c for c in chosen if c not in allowed]
            if bad or not chosen or len(set(chosen)) != len(chosen):
                raise ValueError(f"{name} must be distinct entries of {', '.join(map(str, allowed))}; got {list(chosen)}")
        if self.ppo.algo != "ppo":
            raise ValueError(f"ppo must be a PPO AgentConfig, got algo {self.ppo.algo!r}")
        if not 0 < (self.ppo.learning_rate or 0) < 1:
            raise ValueError(f"ppo.learning_rate must be in (0, 1), got {self.ppo.learning_rate}")

    @property
    def fig79_steps(self) -> int:
        return 3 * self.skill_steps + self.master_steps


PROFILES = {
    "smoke": Ch07Profile("smoke", seeds=(0,), fig78_steps=128, skill_steps=210, master_steps=120, train_max_steps=60,
                         fig79_max_steps=60, eval_max_steps=150, master_n_steps=4, simul_rounds=1,
                         baseline_episodes=2, ppo=dataclasses.replace(DEFAULT_PPO, n_steps=64, batch_size=32, n_epochs=1)),
    "default": Ch07Profile("default", seeds=(0, 1), fig78_steps=60_000, skill_steps=30_000, master_steps=30_000,
                           fig78_runs=(("kinematic", "static3"), ("visual", "static3")),
                           fig79_agents=("srl_visual", "hrl_visual")),
    "full": Ch07Profile("full", seeds=(0, 1, 2, 3), fig78_steps=500_000, skill_steps=200_000, master_steps=300_000,
                        eval_max_steps=4000, ppo=THESIS_PPO),
}


#: What every profile departs from the thesis in (the simulator and the agents' library).
SIMULATOR_DEVIATIONS = (
    "our own pybullet model of PIRATE (dimensions ours, sized for a 0.1 m pipe; 20 Hz control, physics at 1/240 s), "
    "not the thesis's V-REP model, which is not public",
    "smooth bends of 1.5-3 D (no mitre bends or T-junctions): a clamped robot drives through any bend in its V plane, "
    "and the hard manoeuvre is rolling the V plane into the bend plane with J3",
    "Stable-Baselines3 PPO / RecurrentPPO, not RLlib",
    "Table 7.4's human operator is replaced by a scripted expert with privileged knowledge of the network",
)
#: The PPO fields a profile may change, with their names in words.
_PPO_FIELDS = (("learning_rate", "learning rate"), ("n_steps", "rollout (train batch)"), ("batch_size", "minibatch"),
               ("n_epochs", "epochs (RLlib's default 30, which the thesis ran)"), ("clip_range", "clip"),
               ("gae_lambda", "lambda"), ("ent_coef", "entropy coefficient"),
               ("log_std_init", "initial log std of the Gaussian policy"), ("extra", "extra SB3 settings"))
#: Seeds per curve in the thesis (§7.6.1, §7.6.2: four independent experiments).
THESIS_SEEDS = 4


def _value(x: object) -> str:
    if x is None:
        return "the library's default (log std 0: std 1)"
    if isinstance(x, dict):
        return ", ".join(f"{k} {v:g}" for k, v in x.items()) or "none"
    return f"{x:g}" if isinstance(x, float) else str(x)


def deviations(prof: Ch07Profile) -> tuple[str, ...]:
    """The profile's departures from the thesis, once: the simulator's, each PPO field that differs from §7.5.4,
    the seeds, and the runs it leaves out (the setup row, the notebook and the docs render this)."""
    out = list(SIMULATOR_DEVIATIONS)
    ppo = [f"PPO {label} {_value(getattr(prof.ppo, f))} (thesis {_value(getattr(THESIS_PPO, f))})"
           for f, label in _PPO_FIELDS if getattr(prof.ppo, f) != getattr(THESIS_PPO, f)]
    out += ppo + ([DEFAULT_PPO_REASON] if ppo and prof.ppo == DEFAULT_PPO else [])
    if len(prof.seeds) != THESIS_SEEDS:
        out.append(f"{len(prof.seeds)} seeds per condition (thesis: {THESIS_SEEDS})")
    left = [f"{o}/{n}" for o, n in FIG78_RUNS if (o, n) not in prof.fig78_runs]
    if left:
        out.append("Fig. 7.8 runs left out: " + ", ".join(left))
    left = [a for a in FIG79_AGENTS if a not in prof.fig79_agents]
    if left:
        out.append("Fig. 7.9 agents left out: " + ", ".join(left))
    return tuple(out)


def deviations_text(prof: Ch07Profile) -> str:
    """:func:`deviations` as a list, one departure a line."""
    return "\n".join(f"- {d}" for d in deviations(prof))


def make_profile(profile: str, seeds: list[int] | None = None, fig78_steps: int | None = None,
                 skill_steps: int | None = None, master_steps: int | None = None) -> Ch07Profile:
    """The named profile with the notebook's overrides applied (None keeps the profile's value)."""
    base = select_profile(PROFILES, profile)
    return override(base, seeds=seeds_override(seeds), fig78_steps=fig78_steps,
                    skill_steps=skill_steps, master_steps=master_steps)


def training_steps(prof: Ch07Profile) -> int:
    """Control steps the profile's learners simulate in all (Fig. 7.8's runs and Fig. 7.9's agents, every seed)."""
    n = len(prof.seeds)
    return n * (len(prof.fig78_runs) * prof.fig78_steps + len(prof.fig79_agents) * prof.fig79_steps)


#: Control steps per second per core of ``full``'s PPO (the thesis's settings) training on visual observations,
#: one env: ``python benchmarks/pirate.py`` ("ppo_train_static3" -> "visual_thesis_ppo"), measured 2026-12-15 on
#: this 2-core machine.
FULL_PPO_STEPS_PER_S = 140.6


def full_estimate(steps_per_s: float) -> dict[str, float]:
    """``full``'s training cost at ``steps_per_s`` control steps per second per core: core-hours, days on 2 cores,
    and hours on a cluster with a core for each unit (training only: evaluation, baselines and the expert add a few
    per cent)."""
    if not steps_per_s > 0:
        raise ValueError(f"steps_per_s must be > 0, got {steps_per_s}")
    full = PROFILES["full"]
    steps = training_steps(full)
    core_h = steps / steps_per_s / 3600
    widest = len(full.seeds) * max(len(full.fig78_runs), len(full.fig79_agents))
    return {"steps": steps, "core_hours": core_h, "days_on_2_cores": core_h / 2 / 24, "units_at_once": widest,
            # with a core per unit, Fig. 7.8's runs and then Fig. 7.9's all at once: one unit of each, end to end
            "hours_with_a_core_per_unit": (full.fig78_steps + full.fig79_steps) / steps_per_s / 3600}
