"""Chapter ch04 run profiles (smoke / default / full) and their overrides.

Kept apart from :mod:`priorlib.experiments.ch04` so that the command line checks ``-p`` values against them
without loading torch, gymnasium or the simulators.
"""

from __future__ import annotations

from dataclasses import dataclass

from priorlib.profiles import check_counts, check_seeds, override, seeds_override, select_profile

#: Every RL condition of the chapter: the State-Net fed by both sensors, one sensor, the original priors, other
#: state sizes, the true pose and the end-to-end DQN (Figs 4.5–4.8), and the Env-4 run the twin transfer uses.
CONDITIONS = ("srl_fusion", "srl_camera", "srl_lidar", "srl_original", "srl_dim2", "srl_dim3", "srl_dim5",
              "srl_dim20", "srl_dim100", "true_pose", "end_to_end", "transfer_env4")


@dataclass(frozen=True)
class Ch04Profile:
    """Budgets of one chapter-4 run.

    seeds: seeds of the main comparisons; conditions: the RL conditions run (names in :data:`CONDITIONS`);
    single_seed / two_seeds: conditions run on the first seed / the first two seeds only (the costliest, e.g.
    end-to-end DQN, and the state-size sweep).
    episodes: training episodes of every RL condition (the thesis's window is 1200, Fig. 4.8);
    short_episodes / short_conditions: a smaller episode budget for the listed conditions.
    n_envs: robots stepped together; replay_ratio: DQN gradient steps per env step over all robots (the thesis:
    one per env step). srl_update_episodes: the episodes at which the State-Net is retrained on the agent's own
    experience (Fig. 4.8: 200 and 400); srl_epochs / srl_memory / srl_batch: epochs, latest transitions and batch
    size of each update.
    analysis_steps / analysis_epochs: random-exploration transitions and epochs of the State-Nets that Tables
    4.1 / 4.2 and Figs 4.9 / 4.10 analyse; tsne_points: points per t-SNE map. twin_runs: trajectories in the
    pybullet twin, lights on and lights off-then-on (Fig. 4.11: ten each); random_episodes: episodes of the random
    policy that every learning precondition compares with.
    """

    name: str
    seeds: tuple[int, ...]
    conditions: tuple[str, ...]
    episodes: int
    n_envs: int
    replay_ratio: float
    srl_update_episodes: tuple[int, ...] = (200, 400)
    srl_epochs: int = 4
    srl_memory: int = 30_000
    srl_batch: int = 256
    short_episodes: int = 0
    short_conditions: tuple[str, ...] = ()
    single_seed: tuple[str, ...] = ("end_to_end", "transfer_env4")
    two_seeds: tuple[str, ...] = ()     # conditions run on the first two seeds only
    analysis_steps: int = 10_000
    analysis_epochs: int = 20
    tsne_points: int = 2000
    twin_runs: int = 10
    random_episodes: int = 100
    max_steps: int = 400

    def __post_init__(self) -> None:
        check_seeds(self.seeds)
        check_counts(self, ("episodes", "n_envs", "srl_epochs", "srl_memory", "srl_batch", "analysis_steps", "analysis_epochs",
                            "tsne_points", "twin_runs", "random_episodes", "max_steps"))
        bad = [c for c in self.conditions + self.short_conditions + self.single_seed + self.two_seeds
               if c not in CONDITIONS]
        if bad:
            raise ValueError(f"unknown chapter-4 condition(s) {bad}; available: {', '.join(CONDITIONS)}")
        if "srl_fusion" not in self.conditions:
            raise ValueError("conditions must include srl_fusion (every comparison is against it)")
        if not self.replay_ratio > 0:
            raise ValueError(f"replay_ratio must be > 0, got {self.replay_ratio}")
        if list(self.srl_update_episodes) != sorted(set(self.srl_update_episodes)) or \
                any(e < 1 for e in self.srl_update_episodes):
            raise ValueError(f"srl_update_episodes must be increasing positive episode counts, "
                             f"got {self.srl_update_episodes}")
        if self.short_conditions and self.short_episodes < 1:
            raise ValueError(f"short_episodes must be >= 1 when short_conditions are given, got {self.short_episodes}")

    def episodes_of(self, condition: str) -> int:
        """Training episodes of ``condition``."""
        return min(self.short_episodes, self.episodes) if condition in self.short_conditions else self.episodes

    def seeds_of(self, condition: str) -> tuple[int, ...]:
        """The seeds ``condition`` runs."""
        if condition in self.single_seed:
            return self.seeds[:1]
        return self.seeds[:2] if condition in self.two_seeds else self.seeds


PROFILES = {
    "smoke": Ch04Profile("smoke", seeds=(0,), conditions=("srl_fusion", "srl_camera", "srl_lidar", "srl_original",
                                                           "srl_dim2", "true_pose", "end_to_end", "transfer_env4"),
                         episodes=6, n_envs=2, replay_ratio=0.5, srl_update_episodes=(2, 4), srl_epochs=1,
                         srl_memory=2000, srl_batch=32, analysis_steps=600, analysis_epochs=1, tsne_points=200, twin_runs=1,
                         random_episodes=4, max_steps=40),
    "default": Ch04Profile("default", seeds=(0, 1, 2),
                           conditions=("srl_fusion", "srl_camera", "srl_lidar", "srl_original", "srl_dim2",
                                       "srl_dim3", "srl_dim100", "true_pose", "end_to_end", "transfer_env4"),
                           episodes=1200, n_envs=4, replay_ratio=0.25, short_episodes=600,
                           short_conditions=("srl_camera", "srl_lidar", "srl_original", "srl_dim2", "srl_dim3",
                                             "srl_dim100", "transfer_env4"),
                           two_seeds=("srl_dim2", "srl_dim3", "srl_dim100"), analysis_steps=8000, analysis_epochs=15),
    "full": Ch04Profile("full", seeds=(0, 1, 2, 3, 4), conditions=CONDITIONS, episodes=1200, n_envs=1,
                        replay_ratio=1.0, single_seed=(), analysis_steps=30_000, tsne_points=4000),
}


def make_profile(profile: str, seeds: list[int] | None = None, episodes: int | None = None) -> Ch04Profile:
    """The named profile with the notebook's overrides (None keeps the profile's value)."""
    return override(select_profile(PROFILES, profile), seeds=seeds_override(seeds), episodes=episodes)
