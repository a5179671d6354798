"""The chapters' experiments, and the registry that ties each chapter to its notebook."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from priorlib.paths import REPO_ROOT


@dataclass(frozen=True)
class ChapterSpec:
    """A chapter of the companion: its notebook and a per-profile notebook timeout in seconds."""

    key: str
    title: str
    notebook: str
    timeout_s: dict[str, int] = field(default_factory=lambda: {"smoke": 600, "default": 3600, "full": 86400})

    @property
    def notebook_path(self) -> Path:
        """Absolute path of the chapter's notebook."""
        return REPO_ROOT / self.notebook

    @property
    def module(self) -> str:
        """The chapter's experiments module (profiles, run functions, claim rules)."""
        return f"priorlib.experiments.{self.key}"


CHAPTERS: dict[str, ChapterSpec] = {
    "worlds": ChapterSpec("worlds", "The navigation world: maps, robot, sensors, the pybullet twin",
                          "notebooks/00_worlds.ipynb", {"smoke": 300, "default": 900, "full": 3600}),
    "ch02": ChapterSpec("ch02", "From MDPs to RL: grid-world, dynamic programming, tabular RL",
                        "notebooks/ch02_mdp_tabular.ipynb",
                        {"smoke": 300, "default": 900, "full": 7200}),
    "ch03": ChapterSpec("ch03", "Deep RL on Stable-Baselines3 and state representation learning",
                        "notebooks/ch03_deep_rl_srl.ipynb", {"smoke": 600, "default": 3600, "full": 86400}),
    "ch07": ChapterSpec("ch07", "PIRATE in pipe networks: single PPO vs hierarchical RL",
                        "notebooks/ch07_pirate_hrl.ipynb", {"smoke": 600, "default": 2700, "full": 172800}),
}


def chapter(key: str) -> ChapterSpec:
    """The ChapterSpec called ``key``; ValueError lists the available chapters."""
    if key not in CHAPTERS:
        raise ValueError(f"unknown chapter {key!r}; available: {', '.join(CHAPTERS)} (or 'all')")
    return CHAPTERS[key]
