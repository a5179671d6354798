"""Chapter ch06 run profiles (smoke / default / full) and their overrides.

Kept apart from :mod:`priorlib.experiments.ch06` so that the command line checks ``-p`` values against them
without loading torch, gymnasium or the simulators.

``default`` was sized from measured learning curves before its first run (``benchmarks/ch06_learning.py`` and
``benchmarks/homomorphism.py``, an AMD EPYC, 2 cores):

* E1 on the reproduction spec's 2 000 random transitions, 25 epochs (Table 6.1: 100), except 14 × 14 at 50 (ours at
  25 epochs: T 0.90, ρ 0.64, decoder 0.63, not the grid; at 50, seeds 1 and 2: T 0.99, ρ 0.85 / 0.89, decoder 1.0,
  55 s a unit) and the 3-action arena at 15 (the spec's; ~60 s a unit at 25);
* the agents in the three grids only, on 5 seeds: in the 3-action arena at 12 000 steps neither agent learned (greedy
  success 0.16 for latent TD3 and for DQN against the random policy's 0.12 on the same 50 starts; ~100 s of TD3 per
  seed), so Fig. 6.14 would test nothing; the 8-action arena (its representations serve only its agents) is
  ``full``'s too.
"""


from __future__ import annotations

from dataclasses import dataclass

from priorlib.profiles import check_counts, check_seeds, override, seeds_override, select_profile

#: The five representations of §6.5.3 (names as :data:`priorlib.homomorphism.METHODS`).
METHODS = ("ours", "mdp_h", "d_mdp", "jsae", "jsae_c")
#: The environments: three pixel grids (Fig. 6.8) and the camera arena with 3 and 8 actions (§6.5.2).
ENVS = ("g6", "g14", "g5d", "arena3", "arena8")
GRID_ENVS = ("g6", "g14", "g5d")
#: Which methods each environment trains: all five where the thesis compares them (Figs 6.10, B.2, 6.13), ours and
#: MDP-H where only the policies need them (G5D, the 8-action arena).
ENV_METHODS = {"g6": METHODS, "g14": METHODS, "g5d": ("ours", "mdp_h"), "arena3": METHODS,
               "arena8": ("ours", "mdp_h")}


@dataclass(frozen=True)
class Ch06Profile:
    """Budgets of one chapter-6 run.

    seeds: seeds of every representation (the thesis: 3); envs: the environments run (names in :data:`ENVS`);
    srl_steps: random transitions of each environment's data set (a fifth held out for the metrics); srl_epochs:
    epochs of every method (Table 6.1: 100); srl_batch: batch size (Table 6.1: 256); channels: φe's two convolutions
    (the thesis: 32 and 64); grid_episode_steps / nav_episode_steps: the random policy's episode cap while collecting
    (spec D9: 50 and 200).

    srl_epochs_by_env: (env, epochs) pairs overriding srl_epochs in those environments.

    E2 (§6.5.4): rl_envs: the environments the agents run in (a subset of envs); rl_seeds: the seeds of every agent (the thesis: 10, its figures the best 3); rl_steps: env steps of
    each environment's runs, as (env, steps) pairs; best_k: how many of the best seeds the thesis view keeps;
    eval_starts: random starts of each final greedy test (G5D with its three distractors).
    """

    name: str
    seeds: tuple[int, ...] = (0, 1, 2)
    envs: tuple[str, ...] = ENVS
    srl_steps: int = 2000
    srl_epochs: int = 25
    srl_batch: int = 256
    channels: tuple[int, int] = (32, 64)
    grid_episode_steps: int = 50
    nav_episode_steps: int = 200
    srl_epochs_by_env: tuple[tuple[str, int], ...] = ()
    rl_envs: tuple[str, ...] = ENVS
    rl_seeds: tuple[int, ...] = (0, 1, 2, 3, 4)
    rl_steps: tuple[tuple[str, int], ...] = (("g6", 6000), ("g14", 15_000), ("g5d", 6000), ("arena3", 12_000),
                                             ("arena8", 12_000))
    best_k: int = 3
    eval_starts: int = 50

    def epochs_for(self, env: str) -> int:
        """The representation epochs of every method in ``env``."""
        return dict(self.srl_epochs_by_env).get(env, self.srl_epochs)

    def steps_for(self, env: str) -> int:
        """The env steps of each run in ``env``."""
        return dict(self.rl_steps)[env]

    def __post_init__(self) -> None:
        check_seeds(self.seeds)
        check_counts(self, ("srl_steps", "srl_epochs", "srl_batch", "grid_episode_steps", "nav_episode_steps"))
        bad = [e for e in self.envs if e not in ENVS]
        if bad or not self.envs:
            raise ValueError(f"unknown chapter-6 environment(s) {bad}; available: {', '.join(ENVS)}")
        by_env = dict(self.srl_epochs_by_env)
        if any(e not in ENVS for e in by_env) or any(v < 1 for v in by_env.values()):
            raise ValueError(f"srl_epochs_by_env needs known environments ({', '.join(ENVS)}) and positive epochs, "
                             f"got {by_env}")
        bad = [e for e in self.rl_envs if e not in self.envs]
        if bad:
            raise ValueError(f"rl_envs {bad} are not among the profile's environments {self.envs} (E2's agents use "
                             f"E1's representations of the same environment)")
        check_seeds(self.rl_seeds)
        check_counts(self, ("best_k", "eval_starts"))
        steps = dict(self.rl_steps)
        missing = [e for e in self.rl_envs if e not in steps]
        if missing or any(v < 1 for v in steps.values()):
            raise ValueError(f"rl_steps needs a positive budget for every environment run; missing or bad: "
                             f"{missing or {k: v for k, v in steps.items() if v < 1}}")
        if self.best_k > len(self.rl_seeds):
            raise ValueError(f"best_k ({self.best_k}) cannot exceed the {len(self.rl_seeds)} RL seeds")
        if len(self.channels) != 2 or min(self.channels) < 1:
            raise ValueError(f"channels needs two positive widths (φe's two convolutions), got {self.channels}")
        if self.srl_steps < 5 * self.srl_batch // 4:
            raise ValueError(f"srl_steps ({self.srl_steps}) must leave a training split of at least one batch "
                             f"({self.srl_batch}) after the held-out fifth")


PROFILES = {
    "smoke": Ch06Profile("smoke", seeds=(0,), srl_steps=300, srl_epochs=1, srl_batch=64, channels=(8, 16),
                         rl_seeds=(0, 1), rl_steps=tuple((e, 300) for e in ENVS), best_k=1, eval_starts=3),
    "default": Ch06Profile("default", envs=("g6", "g14", "g5d", "arena3"),
                           srl_epochs_by_env=(("g14", 50), ("arena3", 15)), rl_envs=GRID_ENVS),
    "full": Ch06Profile("full", srl_steps=10_000, srl_epochs=100, rl_seeds=tuple(range(10)),
                        rl_steps=(("g6", 30_000), ("g14", 100_000), ("g5d", 30_000), ("arena3", 100_000),
                                  ("arena8", 100_000))),
}


#: What the thesis fixes that a profile may cut (Tables 6.1 and 6.2, §6.5): its epochs, φe's convolutions, its
#: environments and its agent seeds.
THESIS_EPOCHS, THESIS_CHANNELS, THESIS_RL_SEEDS = 100, (32, 64), 10


def deviations(prof: Ch06Profile) -> tuple[str, ...]:
    """The profile's departures from the thesis, each stated once: the ``6.setup`` row and the notebook's settings
    text (``ch06.settings_text``) render this list (empty for ``full``, which keeps the thesis's scale)."""
    out = []
    epochs = {e: prof.epochs_for(e) for e in prof.envs}
    if set(epochs.values()) != {THESIS_EPOCHS}:
        out.append("representation epochs " + ", ".join(f"{e} {n}" for e, n in epochs.items()) +
                   f" instead of {THESIS_EPOCHS}")
    if set(prof.envs) != set(ENVS) or set(prof.rl_envs) != set(ENVS):
        out.append(f"representations in {', '.join(prof.envs)} and agents in {', '.join(prof.rl_envs)} only")
    if tuple(prof.channels) != THESIS_CHANNELS:
        out.append(f"φe's convolutions {prof.channels[0]} / {prof.channels[1]} instead of "
                   f"{THESIS_CHANNELS[0]} / {THESIS_CHANNELS[1]}")
    if len(prof.rl_seeds) != THESIS_RL_SEEDS:
        out.append(f"{len(prof.rl_seeds)} agent seeds instead of {THESIS_RL_SEEDS} (best {prof.best_k} of them "
                   f"kept for the thesis's view)")
    return tuple(out)


def make_profile(profile: str, seeds: list[int] | None = None) -> Ch06Profile:
    """The named profile with the notebook's overrides (None keeps the profile's value)."""
    return override(select_profile(PROFILES, profile), seeds=seeds_override(seeds))
