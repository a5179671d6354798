"""Chapter ch04 run profiles (smoke / default / full) and their overrides.

Kept apart from :mod:`priorlib.experiments.ch04` so that the command line checks ``-p`` values against them
without loading torch, gymnasium or the simulators.
"""

from __future__ import annotations

from dataclasses import dataclass

from priorlib.profiles import check_beside, check_counts, check_seeds, override, seeds_override, select_profile

#: Every RL condition of the chapter: the State-Net fed by both sensors, one sensor, the original priors, other
#: state sizes, the true pose and the end-to-end DQN (Figs 4.5–4.8), and the Env-4 run the twin transfer uses.
CONDITIONS = ("srl_fusion", "srl_camera", "srl_lidar", "srl_original", "srl_dim2", "srl_dim3", "srl_dim5",
              "srl_dim20", "srl_dim100", "true_pose", "end_to_end", "transfer_env4")


#: The DQN settings a run can train with: the thesis's (``ch4_env1/dqn-thesis``, the chapter's primary learner) or the
#: learning presets' (``ch4_env1/dqn``).
DQN_SETTINGS = ("thesis", "learner")
#: The conditions whose policies Fig. 4.11 may transfer: the thesis's Env-4 policy, or fusion's Env-1 ones.
TRANSFER_FROM = ("transfer_env4", "srl_fusion")
#: The conditions trained beside the primary DQN under each of ``dqn_beside``.
BESIDE_CONDITIONS = ("srl_fusion", "true_pose")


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
    policy that every learning precondition compares with. transfer_from: the condition whose policies (every seed
    it runs) drive in the 2-D world and the pybullet twin of its map for Fig. 4.11 (the thesis: the Env-4 policy,
    ``transfer_env4``). dqn: the DQN settings of every condition (names in
    :data:`DQN_SETTINGS`); dqn_beside: further settings that train fusion and the true pose beside them on the same
    seeds and episodes (full: the learning presets' beside the thesis's), a record of their own.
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
    dqn: str = "thesis"
    dqn_beside: tuple[str, ...] = ()
    transfer_from: str = "transfer_env4"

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
        if self.transfer_from not in TRANSFER_FROM:
            raise ValueError(f"transfer_from must be srl_fusion or transfer_env4 (a State-Net policy with both "
                             f"sensors), got {self.transfer_from!r}")
        check_beside(self.dqn, self.dqn_beside, DQN_SETTINGS, "DQN")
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
    # seeds 106-108, never used before: the first default run (f9e472d) used 0-2, the confirmation runs 100-102
    # (36ae00e, 55 min 37 s) and 103-105 (a1e57ed, 34 min 40 s). Fig. 4.11 at default transfers the Env-1 fusion
    # policies (every seed) to the Env-1 twin, a stated deviation: no Env-4 policy has reached its target here
    # (TRANSFER_BUDGET: 0.00 at 600 episodes; even the true pose reaches 0.39 of its last 100 of 1200 episodes in
    # Env-4, benchmarks/ch04_learning.py, seed 103), while fusion reached 0.83-0.97 late in Env-1 on two of three seeds.
    # Camera / LiDAR / original train 400 episodes (fusion had not learned within 600 in the first confirmation run).
    # Fig. 4.7's sweep (state sizes 2, 3, 100) runs in full only: the first run's spread put its precondition at ~160
    # seeds per condition, beyond any 45-minute default (FIG4_7_BUDGET)
    "default": Ch04Profile("default", seeds=(106, 107, 108),
                           conditions=("srl_fusion", "srl_camera", "srl_lidar", "srl_original", "true_pose",
                                       "end_to_end"),
                           episodes=1200, n_envs=4, replay_ratio=0.25, short_episodes=400,
                           short_conditions=("srl_camera", "srl_lidar", "srl_original", "transfer_env4"),
                           analysis_steps=8000, analysis_epochs=15, transfer_from="srl_fusion"),
    "full": Ch04Profile("full", seeds=(0, 1, 2, 3, 4), conditions=CONDITIONS, episodes=1200, n_envs=1,
                        replay_ratio=1.0, single_seed=(), analysis_steps=30_000, tsne_points=4000,
                        dqn_beside=("learner",)),
}


#: Why Fig. 4.7's sweep is not at default, and what would decide it (the 4.fig4.7 row says so when it does not run)
FIG4_7_BUDGET = ("Fig. 4.7's state-size sweep (n = 2, 3, 100) runs in full only: the first default run (seeds 0-2) "
                 "left its precondition undetermined at ~160 seeds per condition; full runs 5 seeds x 1200 episodes "
                 "per size, one robot, one update per step: ~5 core-hours for the sweep (estimated: 8x the updates of "
                 "the first run's 600-episode units, ~150 s each)")

#: Why the transfer (Fig. 4.11) is not at default, and what would decide it (the 4.transfer row says so when it does
#: not run)
TRANSFER_BUDGET = ("the Env-4 transfer policy (transfer_env4) runs in full only: in the first confirmation run (seeds "
                   "100-102, 600 episodes, 4 robots) it never reached the target in Env-4 (0.00 in every 100-episode "
                   "window; 0 of 10 greedy runs in the 2-D world), so its twin runs could not test the transfer; full "
                   "trains it 1200 episodes on one robot with one update per env step (10-20 core-minutes: 230k-480k env "
                   "steps at the measured 422.7 steps/s), not yet shown to learn Env-4 either")
#: The thesis's budgets the deviations are measured against: 1200 training episodes (Fig. 4.8), one robot and one
#: gradient step per env step (l. 5796-5798: "we normally train the Q-net at each training step"), ten runs with
#: the lights on and ten off then on (Fig. 4.11, l. 6228).
THESIS_EPISODES, THESIS_TWIN_RUNS = 1200, 10

#: Departures from the thesis that every profile makes (the profile's own budget cuts: :func:`deviations`).
DEVIATIONS = (
    "the robot drives in this project's 2-D world (a ray-cast 32 × 24 camera, a 40-beam LiDAR, 10 Hz control), not "
    "ROS/Gazebo, in rooms reconstructed from the thesis's pictures: absolute crash ratios and episode counts differ",
    "the \"real robot\" of Fig. 4.11 is the pybullet twin of the room the policy trained in (its own physics with "
    "wheel slip, its own camera), "
    "not the lab's TurtleBot3; lights off is 5 % light from 2 s to 6 s into the episode",
)


def deviations(prof: Ch04Profile) -> tuple[str, ...]:
    """Every departure of ``prof`` from the thesis: :data:`DEVIATIONS` and the budgets the profile cuts. The one
    declaration the module docstring, the notebook's settings text and the 4.setup row render."""
    out = list(DEVIATIONS)
    out.append(f"Tables 4.1 / 4.2 and Figs 4.9 / 4.10 analyse State-Nets trained on random-exploration data "
               f"({prof.analysis_steps} transitions from random starts, {prof.analysis_epochs} epoch(s)), not on the "
               "agent's own experience")
    if prof.n_envs != 1 or prof.replay_ratio != 1:
        out.append(f"{prof.n_envs} robots stepped together with {prof.replay_ratio:g} gradient steps per env step "
                   f"(the thesis: one robot, one step per env step), so every run gets {prof.replay_ratio:g} of the "
                   "thesis's updates per episode")
    if prof.episodes != THESIS_EPISODES:
        out.append(f"{prof.episodes} training episodes per run (the thesis: {THESIS_EPISODES})")
    short = [c for c in prof.conditions if prof.episodes_of(c) < prof.episodes]
    if short:
        out.append(f"{', '.join(short)} train {prof.short_episodes} episodes, not {prof.episodes}")
    for n, name in ((1, "one seed"), (2, "two seeds")):
        few = [c for c in prof.conditions if len(prof.seeds_of(c)) == n < len(prof.seeds)]
        if few:
            out.append(f"{', '.join(few)} on {name} (the others on {len(prof.seeds)})")
    dims = sorted({10} | {int(c.removeprefix("srl_dim")) for c in prof.conditions if c.startswith("srl_dim")})
    every = sorted({10} | {int(c.removeprefix("srl_dim")) for c in CONDITIONS if c.startswith("srl_dim")})
    if dims != every:
        out.append(f"state sizes {dims} of the sweep {every}")
    missing = [c for c in CONDITIONS if c not in prof.conditions and not c.startswith("srl_dim")]
    if missing:
        out.append(f"not run: {', '.join(missing)}")
    if prof.transfer_from != "transfer_env4":
        out.append(transfer_deviation(prof))
    if prof.twin_runs != THESIS_TWIN_RUNS:
        out.append(f"{prof.twin_runs} twin run(s) per light mode (the thesis: {THESIS_TWIN_RUNS})")
    return tuple(out)


def transfer_deviation(prof: Ch04Profile) -> str:
    """The departure of a profile that transfers another condition's policies than the thesis's Env-4 one."""
    return (f"Fig. 4.11 transfers the {prof.transfer_from} policies of Env-1 (every seed) to the Env-1 twin, not the "
            "Env-4 policy to the Env-4 twin: no Env-4 policy has reached its target here (the first confirmation "
            "run's: 0.00 at 600 episodes)")


def deviations_text(prof: Ch04Profile) -> str:
    """:func:`deviations` as a bulleted list, for the notebook."""
    return "\n".join(f"* {d}" for d in deviations(prof))


def make_profile(profile: str, seeds: list[int] | None = None, episodes: int | None = None) -> Ch04Profile:
    """The named profile with the notebook's overrides (None keeps the profile's value)."""
    return override(select_profile(PROFILES, profile), seeds=seeds_override(seeds), episodes=episodes)
