"""Chapter ch09 run profiles (smoke / default / full) and their overrides.

Kept apart from :mod:`priorlib.experiments.ch09` so that the command line checks ``-p`` values against them
without loading torch, gymnasium or the simulators.

``default`` was sized from measured learning curves and rates before its first run (``benchmarks/ch09_learning.py``
and ``benchmarks/agents.py --part ch09``, an AMD EPYC, 2 cores; the numbers are in those scripts' docstrings and in
the notebook).
"""

from __future__ import annotations

from dataclasses import dataclass

from priorlib.profiles import check_counts, check_seeds, override, seeds_override, select_profile

#: The four training rewards of §9.4 (Eqs 9.2–9.6), identical but for the dense term.
REWARDS = ("sparse", "oracle", "infogain", "curiosity")
#: Training start modes: the middle of Env-1's bottom-left room every episode, or one of the map's four starts.
STARTS = ("fixed", "random")
#: The unseen apartments of Table 9.2.
TEST_MAPS = ("ch9_env2", "ch9_env3")
ALGOS = ("td3", "ddpg")
MAPPINGS = ("known_pose", "rbpf")


@dataclass(frozen=True)
class Ch09Profile:
    """Budgets of one chapter-9 run.

    seeds: training seeds of every agent; rewards / starts: the agents trained (names in :data:`REWARDS` /
    :data:`STARTS`); steps: env steps of each agent over ``n_envs`` robots stepped together; width: units of each of
    the three hidden layers of actor and critic (Table 9.1: 512); algo: ``td3`` (the chapter-8 learning preset's
    settings) or ``ddpg`` (Table 9.1's, with Table 8.1's other settings); train_mapping: the training map from the
    true pose at the RBPF's update cadence (``known_pose``) or the RBPF itself (``rbpf``; every test uses the RBPF).
    test_maps: Table 9.2's apartments; test_starts: how many of each map's four starts; test_runs: greedy runs per
    start of the random-start agents (each its own env seed: LiDAR, odometry and RBPF noise; the thesis: 3);
    fixed_test_runs: the same for the fixed-start agents (reported beside them); test_steps: the steps of a test run
    (the thesis's 500; no completion stop at test, the spec's primary protocol). frontier_seeds: frontier-explorer
    runs per start and map; frontier_steps: their step cap (explore_lite stops earlier when no frontier is left);
    random_episodes: episodes of the random policy in Env-1 that every learning precondition compares with.
    """

    name: str
    seeds: tuple[int, ...]
    rewards: tuple[str, ...] = REWARDS
    starts: tuple[str, ...] = STARTS
    steps: int = 20_000
    n_envs: int = 8
    width: int = 256
    algo: str = "td3"
    train_mapping: str = "known_pose"
    max_steps: int = 500
    test_maps: tuple[str, ...] = TEST_MAPS
    test_starts: int = 4
    test_runs: int = 3
    fixed_test_runs: int = 1
    test_steps: int = 500
    frontier_seeds: int = 1
    frontier_steps: int = 3000
    random_episodes: int = 40

    def __post_init__(self) -> None:
        check_seeds(self.seeds)
        check_counts(self, ("steps", "n_envs", "width", "max_steps", "test_starts", "test_runs", "test_steps",
                            "frontier_seeds", "frontier_steps", "random_episodes"))
        bad = [r for r in self.rewards if r not in REWARDS] + [s for s in self.starts if s not in STARTS] + \
            [m for m in self.test_maps if m not in TEST_MAPS]
        if bad or not self.rewards or not self.starts or not self.test_maps:
            raise ValueError(f"unknown chapter-9 reward(s), start mode(s) or test map(s) {bad}; rewards: "
                             f"{', '.join(REWARDS)}; starts: {', '.join(STARTS)}; maps: {', '.join(TEST_MAPS)}")
        if "curiosity" not in self.rewards:
            raise ValueError("rewards must include curiosity (every comparison is against it)")
        if self.algo not in ALGOS:
            raise ValueError(f"unknown chapter-9 algo {self.algo!r}; available: {', '.join(ALGOS)}")
        if self.train_mapping not in MAPPINGS:
            raise ValueError(f"unknown chapter-9 train_mapping {self.train_mapping!r}; available: "
                             f"{', '.join(MAPPINGS)}")
        if self.test_starts > 4:
            raise ValueError(f"test_starts must be at most 4 (each apartment has four starts), got {self.test_starts}")
        if self.test_steps > self.max_steps:
            raise ValueError(f"test_steps ({self.test_steps}) must be at most max_steps ({self.max_steps}): the steps "
                             "left in the state are counted against the training episode")
        if self.fixed_test_runs < 0:
            raise ValueError(f"fixed_test_runs must be >= 0, got {self.fixed_test_runs}")
        if self.steps < 2 * self.n_envs:
            raise ValueError(f"steps ({self.steps}) must be at least two steps of every robot ({self.n_envs})")

    def test_runs_of(self, start: str) -> int:
        """Greedy runs per test start of the agents trained with ``start``."""
        return self.test_runs if start == "random" else self.fixed_test_runs


PROFILES = {
    "smoke": Ch09Profile("smoke", seeds=(0,), steps=400, n_envs=2, width=32, test_starts=1, test_runs=1,
                         test_steps=30, frontier_steps=60, random_episodes=2, max_steps=50),
    # default: sized from the learning probes of the learner with the actor's pre-tanh penalty (benchmarks/
    # ch09_learning.py, ~150 env steps/s with two probes at once): curiosity from the fixed start reached ζ ≈ 0.6 by
    # 10-40k env steps and ≈ 0.7 from 40k on (random policy 0.40); from random starts ≈ 0.57-0.65 at 20-35k, falling
    # back to 0.49 in the last tenth of 40k with 0.6-1.0 of the episodes crashing (one seed each). So
    # every agent trains 40k env steps (~140 episodes from the fixed start, the thesis trains 400), the random-start
    # agents are tested once per start (an RBPF test step costs ~15-30 ms once the robot moves), and Table 9.2's 12
    # frontier runs per apartment are kept (~6.5 min per apartment on one core). The first published default (12k
    # steps, no penalty) learned nothing: every actor had saturated at v = 0
    "default": Ch09Profile("default", seeds=(0,), steps=40_000, test_runs=1, fixed_test_runs=0, frontier_seeds=3),
    # full: Table 9.1's 3 x 512 networks, the RBPF in the training loop, 3 seeds and about the thesis's 400 episodes
    # per agent (400 x ~500 steps); Table 9.2's 12 runs per map and planner: one per training seed and start, three
    # frontier runs per start
    "full": Ch09Profile("full", seeds=(0, 1, 2), steps=200_000, width=512, train_mapping="rbpf", test_runs=1,
                        frontier_seeds=3),
}


def make_profile(profile: str, seeds: list[int] | None = None, steps: int | None = None) -> Ch09Profile:
    """The named profile with the notebook's overrides (None keeps the profile's value)."""
    return override(select_profile(PROFILES, profile), seeds=seeds_override(seeds), steps=steps)
