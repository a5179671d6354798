"""Chapter agents run profiles (smoke / default / full) and their overrides.

Kept apart from :mod:`priorlib.experiments.agents` so that the command line checks ``-p`` values against them
without loading torch, gymnasium or the simulators.
"""

from __future__ import annotations

from dataclasses import dataclass

from priorlib.agents.nav_presets import PRESETS
from priorlib.profiles import check_counts, check_seeds, override, seeds_override, select_profile


@dataclass(frozen=True)
class AgentsProfile:
    """Which navigation presets learn, for how long, and how they are tested.

    presets: the learning presets (every seed of ``seeds``); thesis_presets: the thesis's settings on the same
    tasks (the first ``thesis_seeds`` seeds). budget_scale / thesis_scale: multiples of each preset's own
    env-step budget (1: the ~10-minute budget of :mod:`priorlib.agents.nav_presets`). checkpoints: the budget
    fractions after which the greedy policy is tested on the task's ``test_pairs`` fixed (start, target) pairs.
    """

    name: str
    seeds: tuple[int, ...]
    presets: tuple[str, ...]
    thesis_presets: tuple[str, ...]
    thesis_seeds: int = 1
    budget_scale: float = 1.0
    thesis_scale: float = 1.0
    checkpoints: tuple[float, ...] = (0.125, 0.25, 0.5, 0.75, 1.0)
    test_pairs: int = 50

    def __post_init__(self) -> None:
        check_seeds(self.seeds)
        check_counts(self, ("thesis_seeds", "test_pairs"))
        for name in self.presets + self.thesis_presets:
            if name not in PRESETS:
                raise ValueError(f"unknown navigation preset {name!r}; available: {', '.join(PRESETS)}")
        bad = [n for n in self.presets if PRESETS[n].thesis] + [n for n in self.thesis_presets if not PRESETS[n].thesis]
        if bad:
            raise ValueError(f"preset(s) {bad} are in the wrong list: thesis presets go in thesis_presets")
        if not self.presets:
            raise ValueError("a profile needs at least one learning preset")
        if self.thesis_seeds > len(self.seeds):
            raise ValueError(f"thesis_seeds ({self.thesis_seeds}) exceeds the number of seeds ({len(self.seeds)})")
        for name in ("budget_scale", "thesis_scale"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        cp = self.checkpoints
        if not cp or any(not 0 < c <= 1 for c in cp) or list(cp) != sorted(set(cp)) or cp[-1] != 1.0:
            raise ValueError(f"checkpoints must be increasing fractions in (0, 1] ending at 1, got {cp}")


#: default: the learners of each chapter task (chapter 5 has DDPG, its algorithm, and TD3 beside it: one of two
#: DDPG seeds fell from 1.0 to 0.1 success between 40k and 80k env steps in a first default run); chapter 8's DDPG
#: learner is in full only (two more seeds of ~10 minutes each would take the default run past 30 minutes)
#: The thesis presets get half their ~10-minute budget at default (one seed, ~5 minutes each), which keeps the
#: default run near 30 minutes on 2 cores; full gives them five times their budget on three seeds.
LEARNING = ("ch4_env1/dqn", "ch5_env1/ddpg", "ch5_env1/td3", "ch8_env1/td3")
MORE_LEARNERS = ("ch8_env1/ddpg",)
THESIS = ("ch4_env1/dqn-thesis", "ch5_env1/ddpg-thesis", "ch8_env1/ddpg-thesis")

PROFILES = {
    "smoke": AgentsProfile("smoke", seeds=(0,), presets=("small_room/td3",), thesis_presets=("ch8_env1/ddpg-thesis",),
                           budget_scale=0.15, thesis_scale=0.02, checkpoints=(0.5, 1.0), test_pairs=10),
    "default": AgentsProfile("default", seeds=(0, 1), presets=LEARNING, thesis_presets=THESIS, thesis_scale=0.5),
    "full": AgentsProfile("full", seeds=(0, 1, 2, 3, 4), presets=LEARNING + MORE_LEARNERS, thesis_presets=THESIS,
                          thesis_seeds=3, thesis_scale=5.0),
}


def make_profile(profile: str, seeds: list[int] | None = None, presets: list[str] | None = None,
                 budget_scale: float | None = None) -> AgentsProfile:
    """The named profile with the notebook's overrides applied (None keeps the profile's value)."""
    return override(select_profile(PROFILES, profile), seeds=seeds_override(seeds),
                    presets=tuple(presets) if presets is not None else None, budget_scale=budget_scale)
