"""The chapters' experiments, and the registry that ties each chapter to its notebook."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from priorlib.paths import REPO_ROOT


@dataclass(frozen=True)
class Cost:
    """What one run of a chapter notebook costs on 2 cores: wall minutes and disk (results + figures, MB).
    ``measured`` False marks an estimate (thesis-scale runs not made here)."""

    minutes: float
    disk_mb: float
    measured: bool = True

    def text(self) -> str:
        m = self.minutes
        t = f"{m * 60:.0f} s" if m < 1 else f"{m:.0f} min" if m < 120 else f"{m / 60:.0f} h" if m < 2880 \
            else f"{m / 1440:.1f} days"
        return f"{'~' if self.measured else 'est. ~'}{t}, {self.disk_mb:g} MB"


@dataclass(frozen=True)
class ChapterSpec:
    """A chapter of the companion: its notebook, a per-profile notebook timeout in seconds, and each profile's
    cost (what ``list``, the README and the notebook's first cell tell a reader before Run All)."""

    key: str
    title: str
    notebook: str
    timeout_s: dict[str, int] = field(default_factory=lambda: {"smoke": 600, "default": 3600, "full": 86400})
    cost: dict[str, Cost] = field(default_factory=dict)

    @property
    def notebook_path(self) -> Path:
        """Absolute path of the chapter's notebook."""
        return REPO_ROOT / self.notebook

    @property
    def module(self) -> str:
        """The chapter's experiments module (profiles, run functions, claim rules)."""
        return f"priorlib.experiments.{self.key}"


#: Costs: smoke and default measured on this project's 2-core machine (default: ``make reproduce`` from scratch);
#: full is an estimate scaled from default by its budgets (never run here).
CHAPTERS: dict[str, ChapterSpec] = {
    "worlds": ChapterSpec("worlds", "The navigation world: maps, robot, sensors, the pybullet twin",
                          "notebooks/00_worlds.ipynb", {"smoke": 300, "default": 900, "full": 3600},
                          {"smoke": Cost(8 / 60, 0.6), "default": Cost(1.1, 1.6), "full": Cost(6, 4, measured=False)}),
    "agents": ChapterSpec("agents", "Navigation learners: DQN, DDPG and TD3 presets that learn the chapter tasks",
                          "notebooks/00_agents.ipynb", {"smoke": 600, "default": 7200, "full": 172800},
                          {"smoke": Cost(27 / 60, 0.3), "default": Cost(29, 0.3),
                           "full": Cost(360, 2, measured=False)}),
    "ch02": ChapterSpec("ch02", "From MDPs to RL: grid-world, dynamic programming, tabular RL",
                        "notebooks/ch02_mdp_tabular.ipynb", {"smoke": 300, "default": 900, "full": 7200},
                        {"smoke": Cost(7 / 60, 0.4), "default": Cost(0.5, 1.0), "full": Cost(10, 20, measured=False)}),
    "ch03": ChapterSpec("ch03", "Deep RL on Stable-Baselines3 and state representation learning",
                        "notebooks/ch03_deep_rl_srl.ipynb", {"smoke": 600, "default": 3600, "full": 86400},
                        {"smoke": Cost(35 / 60, 0.4), "default": Cost(13, 1.2), "full": Cost(70, 5, measured=False)}),
    "ch04": ChapterSpec("ch04", "Reward-shaped robotics priors: DQN on camera + LiDAR, the State-Net learned online",
                        "notebooks/ch04_reward_shaped_priors.ipynb", {"smoke": 600, "default": 3600, "full": 172800},
                        {"smoke": Cost(21 / 60, 0.5), "default": Cost(44, 2.9), "full": Cost(500, 16, measured=False)}),
    "ch05": ChapterSpec("ch05", "Robotics priors for continuous actions: DDPG on a learned camera + LiDAR state",
                        "notebooks/ch05_continuous_priors.ipynb", {"smoke": 600, "default": 3600, "full": 172800},
                        {"smoke": Cost(51 / 60, 0.5), "default": Cost(32, 3.6),
                         "full": Cost(11200, 20, measured=False)}),
    "ch06": ChapterSpec("ch06", "MDP-homomorphism state and action representations: latent TD3 vs DQN",
                        "notebooks/ch06_homomorphism.ipynb", {"smoke": 600, "default": 3600, "full": 172800},
                        {"smoke": Cost(41 / 60, 1.8), "default": Cost(23, 3.6),
                         "full": Cost(1500, 20, measured=False)}),
    "ch07": ChapterSpec("ch07", "PIRATE in pipe networks: single PPO vs hierarchical RL",
                        "notebooks/ch07_pirate_hrl.ipynb", {"smoke": 600, "default": 3600, "full": 172800},
                        {"smoke": Cost(46 / 60, 0.3), "default": Cost(38, 0.5), "full": Cost(1350, 2, measured=False)}),
    "ch08": ChapterSpec("ch08", "Map-less navigation with a SLAM-entropy-shaped reward: TD, OA+TD, Entropy+OA+TD",
                        "notebooks/ch08_slam_shaped_navigation.ipynb", {"smoke": 600, "default": 3600, "full": 172800},
                        {"smoke": Cost(17 / 60, 0.4), "default": Cost(27, 0.8),
                         "full": Cost(360, 25, measured=False)}),
    "ch09": ChapterSpec("ch09", "A curiosity-driven agent that maps unknown apartments, against frontier exploration",
                        "notebooks/ch09_curiosity_exploration.ipynb", {"smoke": 600, "default": 3600, "full": 172800},
                        {"smoke": Cost(50 / 60, 0.7), "default": Cost(24, 1.0),
                         "full": Cost(1620, 20, measured=False)}),
}


def chapter(key: str) -> ChapterSpec:
    """The ChapterSpec called ``key``; ValueError lists the available chapters."""
    if key not in CHAPTERS:
        raise ValueError(f"unknown chapter {key!r}; available: {', '.join(CHAPTERS)} (or 'all')")
    return CHAPTERS[key]


def cost_line(spec: ChapterSpec) -> str:
    """One sentence of what Run All costs at each profile (the first cell of a chapter notebook says it)."""
    return "**What Run All costs** on 2 cores (wall time, disk): " + \
        "; ".join(f"`{p}` {spec.cost[p].text()}" for p in ("smoke", "default", "full") if p in spec.cost) + "."


def cost_table() -> str:
    """The README's table of every chapter's cost at each profile (markdown)."""
    lines = ["| chapter | smoke | default | full |", "|---|---|---|---|"]
    for spec in CHAPTERS.values():
        lines.append(f"| {spec.key} | " + " | ".join(spec.cost[p].text() if p in spec.cost else "—"
                                                      for p in ("smoke", "default", "full")) + " |")
    return "\n".join(lines)
