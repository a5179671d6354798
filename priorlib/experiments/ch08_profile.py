"""Chapter ch08 run profiles (smoke / default / full) and their overrides.

Kept apart from :mod:`priorlib.experiments.ch08` so that the command line checks ``-p`` values against them
without loading torch, gymnasium or the simulators.

``default`` was sized from measured learning curves before its first run (``benchmarks/ch08_learning.py``, an AMD
EPYC, 2 cores, two probes at once; the numbers are in that script's docstring): Table 8.1's DDPG and the DDPG
learning preset did not learn Env-1 greedily in 192k env steps (greedy test 0.04–0.06), TD3 with the same settings
did (TD 0.32, entropy 0.64 at 192k; entropy 0.24 at 48k and 0.48 at 96k). Default therefore trains TD3 (a stated
deviation) for as many steps as 3 rewards × 3 seeds fit in ~30 minutes.
"""

from __future__ import annotations

from dataclasses import dataclass

from priorlib.profiles import check_counts, check_seeds, override, seeds_override, select_profile

#: The three agents of §8.5 (Eqs 8.11, 8.12, 8.14), identical but for the reward.
REWARDS = ("td", "oa_td", "entropy")
#: Entropy-agent variants run beside them: the RBPF in the loop (the fidelity check) and Eq. 8.14's literal sign.
VARIANTS = ("entropy_rbpf", "entropy_literal")
AGENTS = REWARDS + VARIANTS
#: The test rooms of Table 8.3 / Fig. 8.7: Env-1 (trained in), Env-2 and Env-3 (unseen).
TEST_MAPS = ("ch8_env1", "ch8_env2", "ch8_env3")
ALGOS = ("td3", "ddpg")


@dataclass(frozen=True)
class Ch08Profile:
    """Budgets of one chapter-8 run.

    seeds: seeds of every agent; rewards: the agents trained on every seed (names in :data:`REWARDS`); variants:
    entropy-agent variants (:data:`VARIANTS`) trained on the first ``variant_seeds`` seeds, each ``variant_steps`` env
    steps (0: the agents' steps); algo: ``td3`` (the ``ch8_env1/td3`` preset's settings) or ``ddpg`` (Table 8.1's); steps: env
    steps of each agent, over ``n_envs`` robots stepped together; conv: the Fig. 8.2 LiDAR convolutions (else SB3's
    MLP on the flat observation); test_pairs: fixed (start, target) pairs per test map (the thesis: 100);
    sequence: Fig. 8.8's learned-vs-move_base drive; replay_episodes: trained-policy episodes replayed through both
    mappers (E8.5); transfer_episodes: fixed pairs the entropy policy drives in the 2-D world and in the pybullet
    twin (0: no transfer).
    """

    name: str
    seeds: tuple[int, ...]
    rewards: tuple[str, ...] = REWARDS
    variants: tuple[str, ...] = ()
    variant_steps: int = 0
    variant_seeds: int = 1
    algo: str = "td3"
    steps: int = 72_000
    n_envs: int = 8
    conv: bool = True
    test_pairs: int = 100
    test_maps: tuple[str, ...] = TEST_MAPS
    sequence: bool = True
    replay_episodes: int = 10
    transfer_episodes: int = 10

    def __post_init__(self) -> None:
        check_seeds(self.seeds)
        check_counts(self, ("steps", "n_envs", "test_pairs"))
        bad = [r for r in self.rewards if r not in REWARDS] + [v for v in self.variants if v not in VARIANTS] + \
            [m for m in self.test_maps if m not in TEST_MAPS]
        if bad or not self.rewards or not self.test_maps:
            raise ValueError(f"unknown chapter-8 reward(s), variant(s) or test map(s) {bad}; rewards: "
                             f"{', '.join(REWARDS)}; variants: {', '.join(VARIANTS)}; maps: {', '.join(TEST_MAPS)}")
        if self.variants and "entropy" not in self.rewards:
            raise ValueError("the entropy variants are compared with the entropy agent: rewards must include entropy")
        if "ch8_env1" not in self.test_maps:
            raise ValueError("test_maps must include ch8_env1 (the training room)")
        if self.algo not in ALGOS:
            raise ValueError(f"unknown chapter-8 algo {self.algo!r}; available: {', '.join(ALGOS)}")
        if not 1 <= self.variant_seeds <= len(self.seeds):
            raise ValueError(f"variant_seeds must lie in 1..{len(self.seeds)} (the number of seeds), got "
                             f"{self.variant_seeds}")
        for name in ("variant_steps", "replay_episodes", "transfer_episodes"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        if self.steps < 2 * self.n_envs:
            raise ValueError(f"steps ({self.steps}) must be at least two steps of every robot ({self.n_envs})")


PROFILES = {
    "smoke": Ch08Profile("smoke", seeds=(0,), variants=VARIANTS, variant_steps=400, steps=800, n_envs=4,
                         test_pairs=4, replay_episodes=1, transfer_episodes=1),
    "default": Ch08Profile("default", seeds=(0, 1, 2)),
    # full: thesis-scale budgets (~3000 episodes of 100-odd steps), 5 seeds, the RBPF in the loop and the literal
    # sign beside the primary agent on every seed
    "full": Ch08Profile("full", seeds=(0, 1, 2, 3, 4), variants=VARIANTS, variant_seeds=5, steps=300_000,
                        replay_episodes=50, transfer_episodes=30),
}


def make_profile(profile: str, seeds: list[int] | None = None) -> Ch08Profile:
    """The named profile with the notebook's overrides (None keeps the profile's value)."""
    return override(select_profile(PROFILES, profile), seeds=seeds_override(seeds))
