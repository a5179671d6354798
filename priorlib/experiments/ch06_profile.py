"""Chapter ch06 run profiles (smoke / default / full) and their overrides.

Kept apart from :mod:`priorlib.experiments.ch06` so that the command line checks ``-p`` values against them
without loading torch, gymnasium or the simulators.

Only experiment E1 (the representation comparison of §6.5.3) has budgets so far; the chapter is not registered
until E2 (latent TD3 vs DQN) is built and ``default`` is sized from measured learning curves. The E1 sizes are the
reproduction spec's (``ch06.md`` §10–§11: D9's 2 000 / 10 000 random transitions, 25 / 100 epochs).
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

    E2 (§6.5.4): rl_seeds: the seeds of every agent (the thesis: 10, its figures the best 3); rl_steps: env steps of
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
    rl_seeds: tuple[int, ...] = (0, 1, 2, 3, 4)
    rl_steps: tuple[tuple[str, int], ...] = (("g6", 6000), ("g14", 15_000), ("g5d", 6000), ("arena3", 12_000),
                                             ("arena8", 12_000))
    best_k: int = 3
    eval_starts: int = 50

    def steps_for(self, env: str) -> int:
        """The env steps of each run in ``env``."""
        return dict(self.rl_steps)[env]

    def __post_init__(self) -> None:
        check_seeds(self.seeds)
        check_counts(self, ("srl_steps", "srl_epochs", "srl_batch", "grid_episode_steps", "nav_episode_steps"))
        bad = [e for e in self.envs if e not in ENVS]
        if bad or not self.envs:
            raise ValueError(f"unknown chapter-6 environment(s) {bad}; available: {', '.join(ENVS)}")
        check_seeds(self.rl_seeds)
        check_counts(self, ("best_k", "eval_starts"))
        steps = dict(self.rl_steps)
        missing = [e for e in self.envs if e not in steps]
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
    "default": Ch06Profile("default"),
    "full": Ch06Profile("full", srl_steps=10_000, srl_epochs=100, rl_seeds=tuple(range(10)),
                        rl_steps=(("g6", 30_000), ("g14", 100_000), ("g5d", 30_000), ("arena3", 100_000),
                                  ("arena8", 100_000))),
}


def make_profile(profile: str, seeds: list[int] | None = None) -> Ch06Profile:
    """The named profile with the notebook's overrides (None keeps the profile's value)."""
    return override(select_profile(PROFILES, profile), seeds=seeds_override(seeds))
