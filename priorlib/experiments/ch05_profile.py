"""Chapter ch05 run profiles (smoke / default / full) and their overrides.

Kept apart from :mod:`priorlib.experiments.ch05` so that the command line checks ``-p`` values against them
without loading torch, gymnasium or the simulators.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

from priorlib.profiles import check_beside, check_counts, check_seeds, override, seeds_override, select_profile

#: The state representation methods of Table 5.1: ours (Eqs 5.1–5.5), the adaptation of [63] with continuous-action
#: similarity, the reward-shaped priors of [12] (chapter 4) and the auto-encoder. [83]'s prior set is not in the
#: thesis (the sentence that describes it is cut in our text), so its row is reported as not run.
METHODS = ("ours", "priors63", "priors12", "ae")
#: The DDPG agents of Fig. 5.6: one on each learned state, and one on the true pose.
RL_AGENTS = METHODS + ("true_pose",)
RL_MAPS = ("ch4_env1", "ch4_env2", "ch4_env3")
#: The maps with a labelled target sequence (Fig. 5.7): the thesis's Env-2 and Env-3, and Env-1 (ours: default
#: follows a sequence with the policy Fig. 5.6 trained there).
SEQUENCE_MAPS = ("ch4_env1", "ch4_env2", "ch4_env3")
THESIS_SEQUENCE_MAPS = ("ch4_env2", "ch4_env3")
#: The maps a transfer policy may train in: the thesis's Env-4 (the lab-like room), or one of Fig. 5.6's.
TRANSFER_MAPS = ("ch4_env4",) + RL_MAPS
#: The DDPG settings a run can train with: Table 8.1's, or the learning presets' (nav_presets).
DDPG_SETTINGS = ("table8.1", "learner")
#: The agents trained beside the primary DDPG under each of ``ddpg_beside``.
BESIDE_AGENTS = ("ours", "true_pose")


@dataclass(frozen=True)
class Ch05Profile:
    """Budgets of one chapter-5 run.

    seeds: seeds of Table 5.1's representations; methods: the SRL methods trained (names in :data:`METHODS`);
    srl_steps: random-trajectory transitions of each data set (the thesis does not say; the public code's SRL memory
    holds 30 000); srl_epochs: epochs of every prior-based method (the thesis: 20); ae_epochs / ae_dim: the
    auto-encoder's epochs and latent size (the thesis: 200 and 20); srl_batch: batch size of every method; knn_k:
    neighbours of the KNN-MSE (Table 5.1: 20).

    Fig. 5.6's DDPG runs: rl_agents on rl_maps for rl_seeds; rl_steps env steps each (over all robots), n_envs robots
    stepped together, replay_ratio gradient steps per env step, net_arch the actor's and the critic's hidden
    layers (the thesis: 3 × 512); rl_srl_steps: the random trajectories each map's representations are trained on;
    eval_pairs: fixed (start, target) pairs of the final greedy test. sequence_maps: Fig. 5.7's maps (of
    :data:`SEQUENCE_MAPS`) where ours alone trains on the first RL seed when rl_maps does not run them (ours follows
    the sequence of every map of rl_maps that has one, on every RL seed). ddpg_beside: further DDPG settings that
    train ours and the true pose beside the primary ``ddpg`` on the same maps and seeds (full: the learning preset
    beside Table 8.1's), a record of their own. transfer: also run ours' policy trained in
    transfer_map (first RL seed; the Fig. 5.6 unit itself when transfer_map is one of rl_maps) unchanged in the 2-D
    world and the pybullet twin, nominal, with the lights dimmed mid-episode and with a box appearing across its
    path, transfer_episodes fixed pairs each.
    """

    name: str
    seeds: tuple[int, ...]
    methods: tuple[str, ...] = METHODS
    srl_steps: int = 10_000
    srl_epochs: int = 20
    ae_epochs: int = 200
    ae_dim: int = 20
    srl_batch: int = 256
    knn_k: int = 20
    rl_agents: tuple[str, ...] = RL_AGENTS
    rl_maps: tuple[str, ...] = ("ch4_env1",)
    rl_seeds: tuple[int, ...] = (0, 1, 2)
    rl_steps: int = 100_000
    n_envs: int = 4
    replay_ratio: float = 0.25
    net_arch: tuple[int, ...] = (256, 256)
    ddpg: str = "table8.1"        # "table8.1": the thesis's DDPG; "learner": nav_presets' learning settings (τ 0.005,
    #                               batch 256, Gaussian noise σ 0.2, one learning rate 1e-3, no critic L2)
    ddpg_beside: tuple[str, ...] = ()
    rl_srl_steps: int = 10_000
    eval_pairs: int = 50
    sequence_maps: tuple[str, ...] = SEQUENCE_MAPS
    transfer: bool = True
    transfer_map: str = "ch4_env4"
    transfer_episodes: int = 20

    def __post_init__(self) -> None:
        check_seeds(self.seeds)
        check_counts(self, ("srl_steps", "srl_epochs", "ae_epochs", "ae_dim", "srl_batch", "knn_k"))
        bad = [m for m in self.methods if m not in METHODS]
        if bad or not self.methods:
            raise ValueError(f"unknown chapter-5 method(s) {bad}; available: {', '.join(METHODS)}")
        if "ours" not in self.methods:
            raise ValueError("methods must include ours (every comparison is against it)")
        check_seeds(self.rl_seeds)
        check_counts(self, ("rl_steps", "n_envs", "rl_srl_steps", "eval_pairs", "transfer_episodes"))
        bad = [a for a in self.rl_agents if a not in RL_AGENTS] + [m for m in self.rl_maps if m not in RL_MAPS]
        if bad or not self.rl_agents or not self.rl_maps:
            raise ValueError(f"unknown chapter-5 agent(s) or map(s) {bad}; agents: {', '.join(RL_AGENTS)}; "
                             f"maps: {', '.join(RL_MAPS)}")
        bad = [m for m in self.sequence_maps if m not in SEQUENCE_MAPS]
        if bad:
            raise ValueError(f"unknown chapter-5 sequence map(s) {bad}; available: {', '.join(SEQUENCE_MAPS)}")
        if self.transfer_map not in TRANSFER_MAPS:
            raise ValueError(f"unknown chapter-5 transfer map {self.transfer_map!r}; available: "
                             f"{', '.join(TRANSFER_MAPS)}")
        check_beside(self.ddpg, self.ddpg_beside, DDPG_SETTINGS, "ddpg")
        if not self.replay_ratio > 0:
            raise ValueError(f"replay_ratio must be > 0, got {self.replay_ratio}")
        if len(self.net_arch) < 2 or min(self.net_arch) < 1:
            raise ValueError(f"net_arch needs >= 2 hidden layers (the action enters the critic's second), "
                             f"got {self.net_arch}")
        if self.srl_steps < 5 * self.srl_batch // 4:
            raise ValueError(f"srl_steps ({self.srl_steps}) must leave a training split of at least one batch "
                             f"({self.srl_batch}) after the held-out fifth")


PROFILES = {
    "smoke": Ch05Profile("smoke", seeds=(0,), srl_steps=400, srl_epochs=1, ae_epochs=2, srl_batch=64, knn_k=5,
                         rl_seeds=(0,), rl_steps=600, n_envs=2, replay_ratio=0.5, net_arch=(16, 16), rl_srl_steps=400,
                         eval_pairs=4, transfer_episodes=2),
    # default's DDPG: Table 8.1's did not learn the task in 60k env steps even on the true pose (success 0.09, 0, 0.14,
    # 0, 0, 0 per 10k steps; greedy test 0 of 50), the learning presets' settings did (true pose: 0.96 in the last
    # 10k, test 0.76; ours: 0.83, test 0.78) — benchmarks/ch05_learning.py, seed 0, 256-256, 4 robots, ratio 0.25
    # Sized on an AMD EPYC (2 cores) from benchmarks/ch05_learning.py, seed 0 unless said, both cores busy:
    # * ours, Env-1, 40k steps at 128-128: test 0.74 (seed 1: 0.64), success per 10k 0.32 / 0.66 / 0.73 / 0.93, 237
    #   steps/s; at 256-256 and 60k: test 0.78 (seed 1: 0.66) at 165-200 steps/s: 128-128 learns as well, 1.45x faster;
    # * Fig. 5.7's maps: ours at 40k (256-256) did not learn Env-2 (test 0.04) and barely Env-3 (0.26): not run here
    #   (the sequence claim is inconclusive at default; full trains every agent there);
    # * the transfer: ours at 40k did not learn Env-4 (6 × 5 m, tables and columns; test 0.06, twin nominal 1/20):
    #   default transfers ours' Env-1 policy (seed 0, the Fig. 5.6 unit) to the Env-1 twin, a stated deviation;
    # * the AE's 200 epochs cost ~340 s a unit; default trains it 100 (Table 5.1 and Fig. 5.6 alike).
    # the confirmation run (rules version 3 committed first): fresh seeds never used by chapter 5 (the first default
    # run used 0-2 and 0-1), five data sets for Table 5.1 and three seeds for Fig. 5.6 (graded checks need >= 3);
    # ours follows Env-1's target sequence on each (Fig. 5.7 at default, Env-2 / Env-3 in full)
    "default": Ch05Profile("default", seeds=(100, 101, 102, 103, 104), ae_epochs=100, rl_seeds=(100, 101, 102),
                           rl_steps=40_000, net_arch=(128, 128), ddpg="learner", sequence_maps=(),
                           transfer_map="ch4_env1"),
    # full: the thesis's networks and DDPG (Table 8.1) as the primary agents, ours and the true pose with the learning
    # presets' settings beside them; 3 × 512 trains at 14.3 env steps/s on one AMD EPYC core (benchmarks/agents.py
    # --part ch05), so its 46 primary runs and 18 beside of 300k steps are ~373 core-hours: ~7.8 days on 2 cores, and
    # about one run's ~5.8 h with --backend ray on >= 64 CPUs (one CPU per unit)
    "full": Ch05Profile("full", seeds=(0, 1, 2, 3, 4), srl_steps=30_000, rl_maps=RL_MAPS, rl_seeds=(0, 1, 2),
                        rl_steps=300_000, n_envs=1, replay_ratio=1.0, net_arch=(512, 512, 512), rl_srl_steps=30_000,
                        eval_pairs=100, ddpg_beside=("learner",)),
}


def make_profile(profile: str, seeds: list[int] | None = None) -> Ch05Profile:
    """The named profile with the notebook's overrides (None keeps the profile's value)."""
    return override(select_profile(PROFILES, profile), seeds=seeds_override(seeds))


def sequence_maps(prof: Ch05Profile) -> list[str]:
    """The maps where ours' policy follows Fig. 5.7's sequence: those of rl_maps (when ours is one of its agents) and
    the profile's sequence_maps."""
    return [m for m in SEQUENCE_MAPS if (m in prof.rl_maps and "ours" in prof.rl_agents) or m in prof.sequence_maps]


# ---- the chapter's departures from the thesis, stated once ---------------------------------------------------
class Deviation(NamedTuple):
    """One departure from the thesis: what differs (and why), and the claim rows whose part it leaves untested
    (none: stated only, the claims judge what ran)."""

    text: str
    claims: tuple[str, ...] = ()


_ENV = {"ch4_env1": "Env-1", "ch4_env2": "Env-2", "ch4_env3": "Env-3", "ch4_env4": "Env-4"}
#: Departures at every profile.
DEVIATIONS = (
    Deviation("[83]'s priors are not run: the thesis names the method without its priors (the sentence that "
              "describes it is cut in our text) and no faithful version can be written from the chapter; its Table 5.1 "
              "row is printed from the thesis only", ("5.table5.1", "5.fig5.6")),
    Deviation("the robot lives in our 2-D world (32 × 24 camera, 40-beam LiDAR, 10 Hz) instead of ROS-Gazebo, in "
              "reconstructed rooms, so absolute GTC / KNN / LRE values and success ratios differ from the thesis's: "
              "the claims are orderings"),
    Deviation("the 'real robot' of the transfer is the pybullet twin of the training room (its own physics and "
              "renderer), not a TurtleBot3; the lights and the moving box are the twin's"),
)


def deviations(prof: Ch05Profile) -> tuple[Deviation, ...]:
    """Every departure from the thesis at ``prof``: :data:`DEVIATIONS`, then the profile's own (budgets, maps, the
    DDPG settings), each with the measurement that made it necessary where one did."""
    out = list(DEVIATIONS)
    if tuple(prof.net_arch) != (512, 512, 512):
        out.append(Deviation(f"actor / critic {'-'.join(map(str, prof.net_arch))} at this profile instead of 3 × 512 "
                             "(default: ours in Env-1 at 128-128 and 40k steps learned as well as at 256-256, 1.45x "
                             "faster; full keeps 3 × 512)", ("5.setup",)))
    if (prof.srl_epochs, prof.ae_epochs) != (20, 200):
        out.append(Deviation(f"SRL {prof.srl_epochs} epochs, the AE {prof.ae_epochs}, instead of 20 and 200 (the AE's "
                             "200 epochs cost ~340 s a unit)", ("5.setup",)))
    if prof.ddpg != "table8.1":
        out.append(Deviation("DDPG with the learning presets' settings (τ 0.005, batch 256, Gaussian noise σ 0.2, one "
                             "learning rate 1e-3, no critic L2) instead of Table 8.1's, which did not learn the task in "
                             "60k env steps even on the true pose (greedy test 0 of 50 pairs)", ("5.setup",)))
    if (prof.n_envs, prof.replay_ratio) != (1, 1.0):
        out.append(Deviation(f"{prof.n_envs} robots step together, {prof.replay_ratio:g} gradient steps per env step, "
                             "instead of one robot and one gradient step per env step (Table 8.1), to fit the budget",
                             ("5.setup",)))
    out += [Deviation(f"{m}: not run at this profile (Table 5.1)", ("5.table5.1",))
            for m in METHODS if m not in prof.methods]
    missing = [m for m in RL_MAPS if m not in prof.rl_maps]
    if missing:
        out.append(Deviation(f"Fig. 5.6 in {', '.join(_ENV[m] for m in prof.rl_maps)} only: "
                             f"{', '.join(_ENV[m] for m in missing)} not run at this profile", ("5.fig5.6",)))
    out += [Deviation(f"{a}: not run at this profile (Fig. 5.6)", ("5.fig5.6",))
            for a in RL_AGENTS if a not in prof.rl_agents]
    seq = sequence_maps(prof)
    if not seq:
        out.append(Deviation("Fig. 5.7 is not run: no map with a target sequence is trained at this profile",
                             ("5.fig5.7",)))
    elif not set(seq) & set(THESIS_SEQUENCE_MAPS):
        out.append(Deviation(f"Fig. 5.7 in {', '.join(_ENV[m] for m in seq)} (ours' sequence there, 5 targets around "
                             "the room), not the thesis's Env-2 and Env-3: they are not trained at this profile "
                             "(default: ours at 40k steps did not learn Env-2, test 0.04, and barely Env-3, 0.26)",
                             ("5.fig5.7",)))
    else:
        out += [Deviation(f"Fig. 5.7 in {_ENV[m]}: not run at this profile", ("5.fig5.7",))
                for m in THESIS_SEQUENCE_MAPS if m not in seq]
    if not prof.transfer:
        out.append(Deviation("the transfer is not run at this profile", ("5.transfer",)))
    elif prof.transfer_map != "ch4_env4":
        out.append(Deviation(f"the transfer policy is ours' {_ENV[prof.transfer_map]} policy (first RL seed), run in "
                             f"the {_ENV[prof.transfer_map]} twin, not the thesis's Env-4 policy (default: ours at 40k "
                             "steps did not learn Env-4, 6 × 5 m with tables and columns: test 0.06, twin nominal 1 of "
                             "20)", ("5.transfer",)))
    return tuple(out)


def deviations_for(prof: Ch05Profile, claim: str) -> list[str]:
    """The departures at ``prof`` that leave part of ``claim`` untested."""
    return [d.text for d in deviations(prof) if claim in d.claims]


def deviations_text(prof: Ch05Profile) -> str:
    """The departures at ``prof`` as a list, each with the claim rows it leaves partly untested."""
    return "\n".join(f"* {d.text}" + (f" [{', '.join(d.claims)}]" if d.claims else "") for d in deviations(prof))
