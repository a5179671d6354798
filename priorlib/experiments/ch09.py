"""Chapter 9 experiments: an agent that steers a robot so that SLAM maps an unknown apartment, trained with one of
four rewards — sparse (Eq. 9.4), oracle completeness gain (Eq. 9.5), information gain (Eq. 9.6) and curiosity (Eqs
9.2–9.3) — from a fixed or a random start (Fig. 9.4), tested in two unseen apartments against frontier exploration
(Table 9.2, Figs 9.5 / 9.6), and the cost of one decision of each planner (claim 9.cost).

The chapter's choices the thesis leaves open are fixed here, before any result was seen (reproduction spec
``ch08_ch09.md`` §2, its recommended values unless said):

* the task (:func:`task_kwargs`): Env-1 (65 m²) for training, Env-2 (68.5 m²) and Env-3 (75 m²) for the tests (our
  reconstructions, keeping the stated areas); the Husarion (the thesis names no robot, A9.1); 80 LiDAR beams over
  360° at 0.2–10 m (Table 9.1); 500 steps; the observation of Eq. 9.1 (80 beams, previous action, the SLAM pose
  estimate, map left 1 − ζ, steps left: 87 values), each scaled to [−1, 1]; the pose estimate **relative to the
  episode's start** (gmapping's map frame, A9.9), bounded by ±15 m in every apartment;
* the crash (A9.3): a LiDAR reading ≤ **0.20 m** (−100, terminal). The spec's 0.25 m was measured before any
  learner ran to be too tight for our reconstructed doors: at 0.25 m even the frontier planner crashes in Env-1
  (49 steps from start 0); at 0.20 m (the sensor's minimum range) it maps 97–99.5 % of Env-1 from three starts
  without one (``benchmarks/ch09_learning.py``'s docstring). Env-1's second start was moved 0.4 m off the box that
  stood 0.206 m from it;
* the end: ζ ≥ C = 0.93 completes the map (+100, terminal) in training; a timeout pays nothing and is terminal for
  the learner (the steps left are in the state). At test the completion stop is off: every run drives 500 steps or
  until a crash (A9.6: the thesis's 99.09 % lies above C);
* the dense terms (A9.4): oracle = 100 · Δζ (ζ in percentage points); information gain = 100 · (H_{t−1} − H_t) /
  (ln 2 · N_interior), the binary map entropy in nats over the whole grid, **signed so that reducing it pays** (Eq.
  9.6 as printed, H_t − H_{t−1}, penalises mapping); both sum to at most ~100 per episode, the order of the +100
  completion. The printed scales differ by ~4 orders of magnitude (Σ Δζ ≤ 1, Σ ΔH ≈ 1.5 · 10⁴ nats in Env-1):
  :func:`scales_text` prints both;
* curiosity (Eq. 9.3, A9.2, :mod:`priorlib.rewards.curiosity`): a position estimate at least k = 1.8 m from every
  stored one is novel and pays α = 1 / m × its mean distance to them (0 otherwise, Algorithm 10's rule); positions
  within 0.5 m of a wall are not novel and are not stored; the buffer (50 entries, random replacement) is emptied at
  every episode and seeded with the start;
* training starts (A9.11): ``fixed`` = the middle of the bottom-left room (2.7, 2.2), ``random`` = one of Env-1's
  four starts; the map during training from the true pose at the RBPF's update cadence (``default``) or by the RBPF
  (``full``); every test maps with the RBPF (30 particles, 5 cm, threshold 0.60);
* the learner (A9.8): Table 9.1's DDPG crashed in 99.7 % of its episodes in our probe, so ``default`` trains TD3
  with the chapter-8 learning preset's settings (8 robots, batch 128 at replay ratio 0.5, τ 0.005, Gaussian noise
  σ 0.2, learning rate 1e-3) with the action entering the critic's second layer; the widths per profile are in
  :data:`~priorlib.experiments.ch09_profile.PROFILES` and the departures below;
* the actor's loss carries a penalty on its pre-tanh activations (w = 1, :data:`ACTOR_PRE_TANH_PENALTY`; not in
  the thesis), **added after the first published default run**, in which no agent learned. The probes after it
  (curiosity, seed 0) showed why: the actor's velocity output saturated within ~4-5k env steps (pre-tanh −18: TD3
  stood still from then on; Table 9.1's DDPG at +28 drove into walls), where tanh's gradient hardly moves it (a
  lower actor learning rate only slowed the saturation down). With the penalty, the curiosity probe from the fixed
  start went from a flat ζ 0.45 to 0.72 in 100k env steps (``benchmarks/ch09_learning.py``'s docstring). Every
  reward's agent trains with it;
* Table 9.2 (A9.7): the random-start agents from each test apartment's starts, ``prof.test_runs`` runs per start
  and seed (env seeds: LiDAR, odometry and RBPF noise; the thesis: 4 starts × 3 runs); the fixed-start agents are
  tested beside them when ``prof.fixed_test_runs`` > 0; the frontier explorer (explore_lite semantics, A* + DWA,
  ``priorlib.planning.frontier``) with the same robot, LiDAR, crash rule and RBPF, stopped when no frontier is left
  or at its step cap; its ζ and path length at its end, at 500 steps and at the first ζ ≥ 0.93 are reported;
* 9.cost (A9.15): the median wall time of one decision, SLAM excluded — the actor's ``predict`` in the test runs
  against ``FrontierExplorer.act`` (frontier search and A* when it replans, DWA every step) in the frontier runs.

The departures from the thesis at ``default`` (rendered from :func:`deviations`, the list the 9.setup row and the
notebook's settings print):
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import torch as th

from priorlib.envs.tasks import CH9_CRASH_RANGE, CH9_LIDAR_BEAMS, CH9_OBS_KEYS, CH9_R_CRASHED
from priorlib.envs.tasks import task_kwargs as registered_task
from priorlib.experiments.ch09_profile import (PROFILES, REWARDS, STARTS, TEST_MAPS, Ch09Profile,  # noqa: F401
                                               make_profile)
from priorlib.profiles import RunSettings
from priorlib.report.executors import run_units_parallel
from priorlib.report.store import ExperimentRecord, ResultStore, Unit, UnitKey

CHAPTER = "ch09"
TRAIN_MAP = "ch9_env1"
FIXED_START = (2.7, 2.2, 0.0)
CRASH_RANGE = CH9_CRASH_RANGE
COMPLETE_AT = 0.93
R_COMPLETE, R_CRASHED = 100.0, CH9_R_CRASHED
#: w of the actor's pre-tanh penalty (w / 2 · its squared pre-tanh activations; not in the thesis). Without it, in the
#: learning probes (curiosity, seed 0), the actor drove v to a bound of its box within ~4-5k env steps and the tanh's
#: vanishing gradient kept it there: TD3 at v = 0 (it stands still), Table 9.1's DDPG at v = 1 (it crashes)
#: (``benchmarks/ch09_learning.py --watch``).
ACTOR_PRE_TANH_PENALTY = 1.0
ORACLE_WEIGHT = 100.0
LIDAR_BEAMS = CH9_LIDAR_BEAMS
OCCUPANCY_THRESHOLD = 0.6
POSE_FRAME = "start"
OBS_KEYS = CH9_OBS_KEYS
SLAM_KEYS = ("slam_pose", "map_left", "steps_left")
LABELS = {"sparse": "Sparse (Eq. 9.4)", "oracle": "Oracle (Eq. 9.5)", "infogain": "Info-gain (Eq. 9.6)",
          "curiosity": "Curiosity (Eqs 9.2–9.3)", "frontier": "Frontier (explore_lite)", "random": "random policy"}
COLOURS = {"sparse": "tab:gray", "oracle": "tab:blue", "infogain": "tab:green", "curiosity": "tab:red",
           "frontier": "black", "random": "tab:olive"}
MAP_LABELS = {"ch9_env1": "Env-1", "ch9_env2": "Env-2", "ch9_env3": "Env-3"}
#: Table 9.2 as printed: (completeness % mean, std), (trajectory length m mean, std) over 12 runs.
THESIS_TABLE_9_2 = {
    "ch9_env2": {"sparse": ((55.86, 17.44), (11.86, 3.35)), "oracle": ((65.28, 18.53), (15.89, 4.4)),
                 "infogain": ((93.48, 8.94), (24.31, 5.87)), "curiosity": ((99.09, 0.65), (17.65, 5.14)),
                 "frontier": ((98.45, 0.366), (15.68, 3.6))},
    "ch9_env3": {"sparse": ((37.08, 7.88), (10.7, 2.25)), "oracle": ((66.83, 11.29), (18.87, 10.33)),
                 "infogain": ((88.03, 6.54), (18.78, 4.04)), "curiosity": ((92.58, 6.69), (25.23, 7.93)),
                 "frontier": ((99.15, 0.29), (25.38, 4.08))},
}


# ---- the task, the rewards, the learner ----------------------------------------------------------------------
def task_kwargs(map_name: str = TRAIN_MAP, **overrides: Any) -> dict[str, Any]:
    """The NavConfig keywords of the chapter's robot in ``map_name`` (``envs.tasks``' ch9_explore): no target, the
    proximity crash, −100 for it, nothing for a timeout (every map term and the completion are added by the SLAM
    wrappers)."""
    return registered_task("ch9_explore", map=map_name, **overrides)


def start_kwargs(start: str) -> dict[str, Any]:
    """The training start mode as NavConfig keywords."""
    if start not in STARTS:
        raise ValueError(f"unknown chapter-9 start mode {start!r}; available: {', '.join(STARTS)}")
    return {"map_starts": True} if start == "random" else {"fixed_start": FIXED_START}


def slam_config(mapping: str) -> dict[str, Any]:
    """The mapper: the true pose at the RBPF's update cadence (``known_pose``) or the RBPF itself."""
    base = {"mode": "rbpf"} if mapping == "rbpf" else {"mode": "known_pose", "rbpf_cadence": True}
    return {**base, "occupancy_threshold": OCCUPANCY_THRESHOLD}


def interior_cells(map_name: str = TRAIN_MAP) -> int:
    """N_interior: the grid cells of ``map_name`` inside its walls (ground truth not OUTSIDE)."""
    from priorlib.envs.maps import load_map
    from priorlib.slam.mapper import Mapper, SlamConfig

    return Mapper(SlamConfig(), load_map(map_name), np.zeros(1), 10.0, 0).grid.interior_cells


def map_reward(reward: str, map_name: str = TRAIN_MAP) -> tuple[str, float]:
    """The SLAM wrapper's map term of ``reward`` and its weight (oracle: 100 · Δζ; information gain: 100 · ΔH /
    (ln 2 · N_interior), positive when the entropy falls)."""
    from priorlib.slam.grid import LN2

    if reward not in REWARDS:
        raise ValueError(f"unknown chapter-9 reward {reward!r}; available: {', '.join(REWARDS)}")
    if reward == "oracle":
        return "completeness_gain", ORACLE_WEIGHT
    if reward == "infogain":
        return "entropy_reduction", 100.0 / (LN2 * interior_cells(map_name))
    return "none", 0.0


def train_env(reward: str, start: str, seed: int, n_envs: int, mapping: str = "known_pose",
              max_steps: int = 500, r_crashed: float = R_CRASHED) -> Any:
    """``n_envs`` Env-1 robots with ``reward`` from ``start``, a mapper per robot, the observation of Eq. 9.1
    flattened and scaled (a timeout is terminal for the learner). ``r_crashed`` is the crash's reward (the chapter:
    −100; another value only for the learning probe's what-ifs)."""
    from priorlib.slam.vec import slam_train_env

    name, weight = map_reward(reward)
    crash = replace(task_kwargs()["reward"], r_crashed=float(r_crashed))
    return slam_train_env(task_kwargs(max_steps=max_steps, reward=crash, **start_kwargs(start)), n_envs, seed,
                          slam_config(mapping), name, weight, map_reward_on_truncation=True, slam_obs_keys=SLAM_KEYS,
                          timeouts_terminal=True, complete_at=COMPLETE_AT, r_complete=R_COMPLETE,
                          curiosity=reward == "curiosity", pose_frame=POSE_FRAME)


def test_env(map_name: str, steps: int, mapping: str = "rbpf", complete_at: float | None = None,
             episode_steps: int | None = None) -> Any:
    """One robot in ``map_name`` with the RBPF (no completion stop unless ``complete_at``) for ``steps`` steps,
    observed as the training robots are (flattened and scaled the same way; the steps left counted against the
    training episode's ``episode_steps``, default ``steps``)."""
    import gymnasium as gym

    from priorlib.envs.tasks import make_env
    from priorlib.envs.wrappers import FlattenObs
    from priorlib.slam.wrapper import SlamWrapper

    env = make_env("ch9_explore", flatten=False, map=map_name, max_steps=episode_steps or steps)
    env = SlamWrapper(env, slam_config(mapping), obs_keys=SLAM_KEYS, complete_at=complete_at, pose_frame=POSE_FRAME)
    if episode_steps is not None and steps < episode_steps:
        env = gym.wrappers.TimeLimit(env, max_episode_steps=steps)
    return FlattenObs(env, keys=OBS_KEYS + SLAM_KEYS, scale=True)


def agent_config(prof: Ch09Profile):
    """The learner: TD3 with the chapter-8 learning preset's settings, or Table 9.1's DDPG (Table 8.1's other
    settings), on 3 × ``prof.width`` heads with the action at the critic's second layer, the actor's loss carrying the
    pre-tanh penalty :data:`ACTOR_PRE_TANH_PENALTY`."""
    from priorlib.agents.nav_presets import preset

    return replace(preset(agent_preset(prof)).agent, **agent_overrides(prof))


def agent_preset(prof: Ch09Profile) -> str:
    """The preset the learner starts from: chapter 8's TD3 learner, or Table 8.1's DDPG (Table 9.1's settings)."""
    return "ch8_env1/ddpg-thesis" if prof.algo == "ddpg" else "ch8_env1/td3"


def agent_overrides(prof: Ch09Profile) -> dict[str, Any]:
    """What the chapter changes in :func:`agent_preset`: 3 × ``prof.width`` heads with the action at the critic's
    second layer, the actor's pre-tanh penalty, and SB3's default replay buffer (10⁶ transitions, as the published
    units were trained; the preset's 3 · 10⁵ holds every transition of these budgets too)."""
    return {"net_arch": (prof.width,) * 3, "critic_action_layer": 1, "actor_pre_tanh_penalty": ACTOR_PRE_TANH_PENALTY,
            "buffer_size": None}


def deviations(prof: Ch09Profile) -> tuple[str, ...]:
    """The chapter's departures from the thesis at ``prof``, declared once: the 9.setup row's untested parts, the
    notebook's settings text and this module's docstring are rendered from them."""
    out = []
    if prof.width != 512:
        out.append(f"3 × {prof.width} hidden units, not Table 9.1's 3 × 512")
    if prof.algo == "td3":
        out.append("TD3 with the chapter-8 learning preset's settings, not Table 9.1's DDPG (which crashed in 99.7 % "
                   "of its episodes in our probe)")
    runs = prof.test_runs * len(prof.seeds)
    if (prof.test_starts, runs, prof.frontier_seeds) != (4, 3, 3):
        out.append(f"{prof.test_starts} starts × {runs} run(s) per learned agent and {prof.frontier_seeds} frontier "
                   "run(s) per start, not 4 × 3")
    if prof.train_mapping != "rbpf":
        out.append("training maps from the true pose at the RBPF's cadence; the tests use the RBPF")
    if ACTOR_PRE_TANH_PENALTY:
        out.append(f"the actor's loss carries a pre-tanh penalty (w = {ACTOR_PRE_TANH_PENALTY:g}; without it the "
                   "actor's velocity saturated at a bound within ~4-5k env steps in our probes)")
    out.append(f"a crash at a reading ≤ {CRASH_RANGE} m (not given; the spec's 0.25 m stops even the frontier planner "
               "in our apartments)")
    return tuple(out)


class TimedPolicy:
    """A policy whose every ``predict`` is timed (seconds, in ``times``): 9.cost's learned-planner decision."""

    def __init__(self, policy: Any):
        self.policy, self.times = policy, []

    def predict(self, obs: Any, deterministic: bool = True) -> Any:
        t0 = time.perf_counter()
        out = self.policy.predict(obs, deterministic=deterministic)
        self.times.append(time.perf_counter() - t0)
        return out


def timing_summary(times: Any) -> dict[str, Any]:
    """Median, mean and count (ms) of decision times in seconds."""
    t = np.asarray(times, dtype=float)
    return {"median_ms": float(np.median(t) * 1e3) if t.size else float("nan"),
            "mean_ms": float(t.mean() * 1e3) if t.size else float("nan"), "calls": int(t.size)}


def exploration_record(run: dict[str, Any]) -> dict[str, Any]:
    """What the results keep of one exploration run (a learned agent's or the frontier's): outcome, steps, ζ and
    path length at its end, at 500 steps and at the first ζ ≥ C."""
    from priorlib.slam.evaluation import exploration_summary

    s = exploration_summary(run["true"], run["completeness_curve"], COMPLETE_AT, cap=500)
    return {"outcome": run["outcome"], **s}


def test_starts(prof: Ch09Profile, map_name: str) -> list[tuple[float, float, float]]:
    """The first ``prof.test_starts`` of the apartment's four starts."""
    from priorlib.envs.maps import load_map

    return [tuple(map(float, s)) for s in load_map(map_name).starts[:prof.test_starts]]


def test_agent(policy: Any, prof: Ch09Profile, map_name: str, runs: int) -> tuple[list[dict[str, Any]], np.ndarray,
                                                                                   list[float]]:
    """``runs`` greedy runs of ``policy`` from each test start of ``map_name`` (run r seeded r): their records,
    their true paths and the policy's decision times."""
    from priorlib.agents.training import pad_paths
    from priorlib.slam.evaluation import exploration_run

    env = test_env(map_name, prof.test_steps, episode_steps=prof.max_steps)
    timed = TimedPolicy(policy)
    records, paths = [], []
    for s in test_starts(prof, map_name):
        for r in range(runs):
            run = exploration_run(timed, env, start=s, seed=r)
            records.append({"start": list(s), "run": r, **exploration_record(run)})
            paths.append(run["true"])
    env.close()
    return records, pad_paths(paths, columns=2, dtype=np.float32), timed.times


# ---- training: E9.1, then E9.2 on the trained agent ----------------------------------------------------------
@dataclass(frozen=True)
class RLUnit(Unit):
    """One reward from one start mode on one seed: trained in Env-1, tested in the unseen apartments."""

    reward: str
    start: str
    seed: int
    settings: RunSettings
    condition_fields = ("reward", "start")
    reads = ("algo", "fixed_test_runs", "max_steps", "n_envs", "steps", "test_maps", "test_runs", "test_starts",
             "test_steps", "train_mapping", "width")


def rl_run(spec: RLUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Train one agent in Env-1 (Fig. 9.4's per-episode ζ, actions and outcome), then test it greedily with the RBPF
    in each test apartment (Table 9.2, Figs 9.5 / 9.6, the decision time of 9.cost)."""
    from priorlib.agents.deep import flushed_denormals
    from priorlib.agents.outcomes import share
    from priorlib.agents.training import EpisodeMapLogger, train_logged

    prof = spec.settings
    th.set_num_threads(1)
    th.manual_seed(spec.seed)
    env = train_env(spec.reward, spec.start, spec.seed, prof.n_envs, prof.train_mapping, prof.max_steps)
    maps = EpisodeMapLogger()
    model, log = train_logged(agent_config(prof), env, prof.steps, spec.seed, [maps])
    train_s = log.train_s
    env.close()
    arr = log.arrays()
    out = arr["outcomes"]
    metrics: dict[str, Any] = {"reward": spec.reward, "start": spec.start, "seed": spec.seed,
                               "env_steps": int(model.num_timesteps), "episodes": int(len(out)),
                               "train_s": round(train_s, 1), "steps_per_s": round(model.num_timesteps / train_s, 1),
                               "completed_ratio": share(out, "map_completed") if len(out) else 0.0,
                               "crashed_ratio": share(out, "crashed") if len(out) else 0.0,
                               "test": {}}
    curves = {"episode_outcome": out, "episode_length": arr["lengths"], "episode_return": arr["returns"],
              "episode_end_step": arr["end_steps"],
              "episode_completeness": np.asarray(maps.completeness, dtype=np.float32)}
    times: list[float] = []
    with flushed_denormals():
        for m in prof.test_maps if prof.test_runs_of(spec.start) else ():
            records, paths, t = test_agent(model, prof, m, prof.test_runs_of(spec.start))
            metrics["test"][m] = records
            curves[f"test_{m}_paths"] = paths
            times += t
    metrics["decision"] = timing_summary(times)
    return metrics, curves


def rl_units(prof: Ch09Profile) -> list[RLUnit]:
    """Every reward from every start mode on every seed; the random-start agents (more test runs) first."""
    units = [RLUnit(r, s, seed, prof) for s in prof.starts for r in prof.rewards for seed in prof.seeds]
    return sorted(units, key=lambda u: -prof.test_runs_of(u.start))


def _rl_params(prof: Ch09Profile) -> dict[str, Any]:
    from priorlib.rewards.curiosity import CuriosityConfig

    task = {k: v for k, v in task_kwargs().items() if k != "reward"}
    return {"task": task, "reward_terminal": {"r_crashed": R_CRASHED, "r_complete": R_COMPLETE,
                                              "complete_at": COMPLETE_AT, "r_timeout": None},
            "map_terms": {r: dict(zip(("term", "weight"), map_reward(r))) for r in prof.rewards},
            "curiosity": vars(CuriosityConfig()), "fixed_start": FIXED_START, "pose_frame": POSE_FRAME,
            "agent": agent_config(prof).record(), "n_envs": prof.n_envs, "steps": prof.steps,
            "train_mapping": slam_config(prof.train_mapping), "test_mapping": slam_config("rbpf"),
            "test": {"maps": list(prof.test_maps), "starts": prof.test_starts, "runs": prof.test_runs,
                     "fixed_runs": prof.fixed_test_runs, "steps": prof.test_steps}}


def run_rl(store: ResultStore, prof: Ch09Profile) -> ExperimentRecord:
    """E9.1 + E9.2: every reward from every start mode, trained and tested."""
    rec = store.experiment("rl", _rl_params(prof), seeds=list(prof.seeds))
    run_units_parallel(store, rec, rl_units(prof), rl_run)
    rec.finish({f"{r}/{s}": {"episodes": rec.mean_over_seeds(f"{r}/{s}", "episodes"),
                             "test_completeness": {m: float(np.mean(test_values(rec, r, s, prof, m, "completeness")))
                                                   for m in prof.test_maps} if prof.test_runs_of(s) else None}
                for s in prof.starts for r in prof.rewards})
    return rec


# ---- baselines: the random policy in training, the frontier explorer at test ---------------------------------
@dataclass(frozen=True)
class BaselineUnit(Unit):
    """The random policy in Env-1's training task from one start mode, or the frontier explorer in one test
    apartment (every start, ``frontier_seeds`` runs each)."""

    baseline: str
    where: str
    seed: int
    settings: RunSettings
    condition_fields = ("baseline", "where")
    reads = ("frontier_seeds", "frontier_steps", "max_steps", "n_envs", "random_episodes", "test_starts",
             "train_mapping")


def random_episodes(prof: Ch09Profile, start: str, seed: int) -> dict[str, np.ndarray]:
    """Env-1 training episodes of uniformly random commands from ``start``, the first ⌈``prof.random_episodes`` /
    n_envs⌉ of every robot (so that short, early-crash episodes are not over-represented): each one's final ζ,
    length and outcome (what every learning precondition compares with)."""
    from priorlib.agents.training import OUTCOME_CODES, RandomPolicy

    env = train_env("sparse", start, seed, prof.n_envs, prof.train_mapping, prof.max_steps)
    policy = RandomPolicy(env.action_space, seed, n=prof.n_envs)
    per = -(-prof.random_episodes // prof.n_envs)
    rows: list[list[tuple[float, int, int]]] = [[] for _ in range(prof.n_envs)]
    obs = env.reset()
    while min(len(r) for r in rows) < per:
        action, _ = policy.predict(obs)
        obs, _, done, infos = env.step(action)
        for i in np.flatnonzero(done):
            if len(rows[i]) < per:
                rows[i].append((infos[i]["slam"]["completeness"], infos[i]["episode"]["l"],
                                OUTCOME_CODES[infos[i].get("outcome", "timeout")]))
    env.close()
    eps = [e for r in rows for e in r]
    return {"episode_completeness": np.array([e[0] for e in eps], np.float32),
            "episode_length": np.array([e[1] for e in eps]), "episode_outcome": np.array([e[2] for e in eps], np.int8)}


def frontier_runs(prof: Ch09Profile, map_name: str, seed: int) -> tuple[list[dict[str, Any]], np.ndarray,
                                                                        list[float]]:
    """The frontier explorer from every test start of ``map_name``, ``prof.frontier_seeds`` runs each (run r seeded
    ``seed + r``), with the RBPF: records, true paths and the time of every ``FrontierExplorer.act``."""
    from priorlib.agents.training import pad_paths
    from priorlib.envs.tasks import make_env
    from priorlib.planning.frontier import FrontierExplorer, explore
    from priorlib.slam.mapper import Mapper, SlamConfig

    env = make_env("ch9_explore", flatten=False, map=map_name, max_steps=prof.frontier_steps)
    base = env.unwrapped
    lidar = base.task.lidar_cfg
    times: list[float] = []
    records, paths = [], []
    for s in test_starts(prof, map_name):
        for r in range(prof.frontier_seeds):
            mapper = Mapper(SlamConfig.from_kwargs(**slam_config("rbpf")), base.task.spec, lidar.angles,
                            lidar.max_range, seed + r)
            explorer = FrontierExplorer(base.task.robot)
            act = explorer.act

            def timed(*a: Any, _act: Any = act, **k: Any) -> Any:
                t0 = time.perf_counter()
                res = _act(*a, **k)
                times.append(time.perf_counter() - t0)
                return res

            explorer.act = timed
            log = explore(env, mapper, explorer, max_steps=prof.frontier_steps, seed=seed + r, start=np.asarray(s))
            records.append({"start": list(s), "run": r, "blacklisted": log["blacklisted"], **exploration_record(log)})
            paths.append(log["true"])
    env.close()
    return records, pad_paths(paths, columns=2, dtype=np.float32), times


def baseline_run(spec: BaselineUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    if spec.baseline == "random":
        curves = random_episodes(spec.settings, spec.where, spec.seed)
        z = curves["episode_completeness"]
        return {"baseline": "random", "start": spec.where, "seed": spec.seed, "episodes": int(len(z)),
                "completeness_mean": float(z.mean())}, curves
    records, paths, times = frontier_runs(spec.settings, spec.where, spec.seed)
    return {"baseline": "frontier", "map": spec.where, "seed": spec.seed, "test": records,
            "decision": timing_summary(times)}, {"paths": paths}


def baseline_units(prof: Ch09Profile) -> list[BaselineUnit]:
    return [BaselineUnit("frontier", m, 0, prof) for m in prof.test_maps] + \
        [BaselineUnit("random", s, seed, prof) for s in prof.starts for seed in prof.seeds]


def run_baselines(store: ResultStore, prof: Ch09Profile) -> ExperimentRecord:
    """E9.3 (the frontier explorer in each test apartment) and the random policy's training episodes."""
    rec = store.experiment("baselines", {"task": {k: v for k, v in task_kwargs().items() if k != "reward"},
                                         "random_episodes": prof.random_episodes, "n_envs": prof.n_envs,
                                         "train_mapping": slam_config(prof.train_mapping),
                                         "frontier": {"seeds": prof.frontier_seeds, "steps": prof.frontier_steps,
                                                      "starts": prof.test_starts, "mapping": slam_config("rbpf")}},
                           seeds=list(prof.seeds))
    run_units_parallel(store, rec, baseline_units(prof), baseline_run)
    rec.finish({"frontier": {m: float(np.mean([r["completeness"] for r in frontier_records(rec, m)]))
                             for m in prof.test_maps},
                "random": {s: float(np.mean([rec.metrics(UnitKey(f"random/{s}", seed))["completeness_mean"]
                                             for seed in prof.seeds])) for s in prof.starts}})
    return rec


# ---- reading the results ---------------------------------------------------------------------------------------
def test_records(rec: Any, reward: str, start: str, prof: Ch09Profile, map_name: str) -> list[dict[str, Any]]:
    """Every test run of the ``reward`` / ``start`` agents in ``map_name``, over the seeds."""
    return [r for seed in prof.seeds for r in rec.metrics(UnitKey(f"{reward}/{start}", seed))["test"][map_name]]


def test_values(rec: Any, reward: str, start: str, prof: Ch09Profile, map_name: str, key: str) -> np.ndarray:
    return np.array([np.nan if r[key] is None else r[key] for r in test_records(rec, reward, start, prof, map_name)],
                    dtype=float)


def frontier_records(base: Any, map_name: str) -> list[dict[str, Any]]:
    return base.metrics(UnitKey(f"frontier/{map_name}", 0))["test"]


def training_curve(rec: Any, reward: str, start: str, seed: int, key: str) -> np.ndarray:
    """One agent's per-episode training series (``completeness``, ``length``, ``outcome``), in the order the episodes
    ended."""
    return np.asarray(rec.curve(UnitKey(f"{reward}/{start}", seed), f"episode_{key}"), dtype=float)


def random_completeness(base: Any, prof: Ch09Profile, start: str) -> np.ndarray:
    return np.concatenate([np.asarray(base.curve(UnitKey(f"random/{start}", s), "episode_completeness"), float)
                           for s in prof.seeds])


FINAL = 50              # Fig. 9.4: the last training episodes that count as "final"
WINDOW = 10             # Fig. 9.4: episodes per window of the curves and of the completion rate


def final_per_seed(rl: Any, prof: Ch09Profile, reward: str, start: str) -> dict[str, np.ndarray]:
    """Per seed, over its last :data:`FINAL` training episodes: mean ζ (``completeness``), the share of episodes
    that completed the map (``completed``) and mean actions (``actions``); the last fifth of its episodes' mean ζ
    (``last_fifth``, what the learning precondition compares with the random policy); episodes trained."""
    from priorlib.agents.outcomes import final_share

    out: dict[str, list[float]] = {"completeness": [], "completed": [], "actions": [], "last_fifth": [],
                                   "episodes": []}
    for s in prof.seeds:
        z = training_curve(rl, reward, start, s, "completeness")
        out["completeness"].append(float(np.mean(z[-FINAL:])) if len(z) else float("nan"))
        outcomes = training_curve(rl, reward, start, s, "outcome")
        out["completed"].append(final_share(outcomes, "map_completed", FINAL))
        length = training_curve(rl, reward, start, s, "length")
        out["actions"].append(float(np.mean(length[-FINAL:])) if len(length) else float("nan"))
        out["last_fifth"].append(float(np.mean(z[-max(1, len(z) // 5):])) if len(z) else float("nan"))
        out["episodes"].append(float(len(z)))
    return {k: np.asarray(v, dtype=float) for k, v in out.items()}


def final_stats(rl: Any, prof: Ch09Profile, reward: str, start: str) -> dict[str, float]:
    """Over the last :data:`FINAL` training episodes (mean over seeds): ζ, completion share, actions."""
    per = final_per_seed(rl, prof, reward, start)
    return {k: float(np.mean(per[k])) for k in ("completeness", "completed", "actions")}


def table_numbers(rl: Any, base: Any, prof: Ch09Profile, start: str = "random"
                  ) -> dict[str, dict[str, dict[str, Any]]]:
    """Table 9.2 per apartment and planner: mean, std and IQM [95 % CI] of the final ζ and path length over the
    runs, the runs' crash count, and the frontier's ζ / path at 500 steps."""
    from priorlib.stats import aggregate

    out: dict[str, dict[str, dict[str, Any]]] = {}
    for m in prof.test_maps:
        out[m] = {}
        rows = {r: test_records(rl, r, start, prof, m) for r in prof.rewards}
        rows["frontier"] = frontier_records(base, m)
        for a, recs in rows.items():
            z = np.array([r["completeness"] for r in recs])
            p = np.array([r["path_length"] for r in recs])
            out[m][a] = {"runs": len(recs), "completeness_mean": float(z.mean()), "completeness_std": float(z.std()),
                         "completeness_iqm": aggregate(z, "iqm").as_dict(), "path_mean": float(p.mean()),
                         "path_std": float(p.std()), "crashed": sum(r["outcome"] == "crashed" for r in recs),
                         "steps_mean": float(np.mean([r["steps"] for r in recs])),
                         "completeness_at_500": float(np.mean([r["completeness_at_cap"] for r in recs])),
                         "path_at_500": float(np.mean([r["path_length_at_cap"] for r in recs])),
                         "reached_c": sum(r["steps_to_complete"] is not None for r in recs)}
    return out


def decision_times(rl: Any, base: Any, prof: Ch09Profile) -> dict[str, dict[str, Any]]:
    """9.cost: the curiosity actors' decision times (every start mode and seed pooled by their medians) and the
    frontier explorer's, per planner: median and mean (ms) and calls."""
    cur = [rl.metrics(UnitKey(f"curiosity/{s}", seed))["decision"] for s in prof.starts for seed in prof.seeds]
    fr = [base.metrics(UnitKey(f"frontier/{m}", 0))["decision"] for m in prof.test_maps]

    def pool(ds: list[dict[str, Any]]) -> dict[str, Any]:
        ds = [d for d in ds if d["calls"]] or ds          # agents without test runs timed nothing
        w = np.array([d["calls"] for d in ds], float)
        return {"median_ms": float(np.median([d["median_ms"] for d in ds])),
                "mean_ms": float(np.sum(w * [d["mean_ms"] for d in ds]) / max(1.0, w.sum())),
                "calls": int(w.sum())}

    return {"curiosity": pool(cur), "frontier": pool(fr)}


FIGURE_NAMES = {"fig9.4": "fig9.4_training_curves.png", "fig9.5": "fig9.5_trajectories_env2.png",
                "fig9.6": "fig9.6_trajectories_env3.png", "table9.2": "table9.2_completeness.png"}
FIGURE_SOURCES = {"fig9.4": ("rl", "baselines"), "fig9.5": ("rl", "baselines"), "fig9.6": ("rl", "baselines"),
                  "table9.2": ("rl", "baselines")}


# ---- text for the notebook -------------------------------------------------------------------------------------
def table_9_2_text(rl: Any, base: Any, prof: Ch09Profile, start: str = "random") -> str:
    """Table 9.2: per apartment and planner the thesis's completeness and length beside ours (mean ± std over the
    runs, the IQM's 95 % CI), our crash count and the ζ / path at 500 steps."""
    from priorlib.report.text import text_table

    nums = table_numbers(rl, base, prof, start)
    rows = []
    for m in prof.test_maps:
        for a in list(prof.rewards) + ["frontier"]:
            (tz, tzs), (tp, tps) = THESIS_TABLE_9_2[m][a]
            n = nums[m][a]
            iqm = n["completeness_iqm"]
            rows.append((MAP_LABELS[m], LABELS[a], f"{tz:.2f} ± {tzs:.2f}",
                         f"{100 * n['completeness_mean']:.2f} ± {100 * n['completeness_std']:.2f}",
                         f"{100 * iqm['point']:.1f} [{100 * iqm['low']:.1f}, {100 * iqm['high']:.1f}]",
                         f"{tp:.2f} ± {tps:.2f}", f"{n['path_mean']:.2f} ± {n['path_std']:.2f}",
                         f"{n['crashed']}/{n['runs']}", f"{n['reached_c']}/{n['runs']}",
                         f"{100 * n['completeness_at_500']:.1f} / {n['path_at_500']:.1f}"))
    return text_table(("apartment", "planner", "ζ % thesis", "ζ % ours", "ζ % IQM [95 % CI]", "path m thesis",
                       "path m ours", "crashed", "reached 93 %", "at 500 steps: ζ % / m"), rows) + \
        f"\nours: the {start}-start agents, {prof.test_starts} starts × {prof.test_runs_of(start)} runs × " \
        f"{len(prof.seeds)} seed(s), {prof.test_steps} steps each, no completion stop, RBPF; the frontier explorer " \
        f"{prof.test_starts} starts × {prof.frontier_seeds} run(s) until no frontier is left (≤ {prof.frontier_steps} " \
        "steps); ± is the std over runs"


def scales_text() -> str:
    """The printed dense terms' scales against ours: what one fully mapped Env-1 episode pays at most."""
    from priorlib.slam.grid import LN2

    n = interior_cells()
    w = map_reward("infogain")[1]
    return (f"Env-1 has {n} interior cells. Printed scales: Eq. 9.5 sums Δζ ≤ 1 per episode; Eq. 9.6 sums ΔH ≤ "
            f"{n * LN2:.0f} nats (every interior cell from unknown, ln 2 each, to certain): about "
            f"{n * LN2:.0f}× apart. Ours: oracle {ORACLE_WEIGHT:g} · Δζ sums to ≤ {ORACLE_WEIGHT:g}; information gain "
            f"{w:.2e} · ΔH sums to ≤ {w * n * LN2:.0f} per episode; completion +{R_COMPLETE:g}; crash {R_CRASHED:g}.")


def _span(counts: Any) -> str:
    """``9`` or ``9–16``: the counts of the runs, as prose gives them."""
    c = sorted(set(int(x) for x in counts))
    return str(c[0]) if len(c) == 1 else f"{c[0]}–{c[-1]}"


def extras_text(rl: Any, base: Any, prof: Ch09Profile) -> str:
    """Training cost and outcome per agent, the random policy's ζ and the decision times, in plain lines."""
    lines = []
    for s in prof.starts:
        rnd = random_completeness(base, prof, s)
        lines.append(f"{s} start — random policy: {len(rnd)} episodes, mean final ζ {rnd.mean():.3f}")
        for r in prof.rewards:
            ms = [rl.metrics(UnitKey(f"{r}/{s}", seed)) for seed in prof.seeds]
            st = final_stats(rl, prof, r, s)
            lines.append(f"    {LABELS[r]}: {np.mean([x['env_steps'] for x in ms]):.0f} env steps, "
                         f"{np.mean([x['episodes'] for x in ms]):.0f} episodes, "
                         f"{np.mean([x['steps_per_s'] for x in ms]):.0f} steps/s; last "
                         f"{_span(min(FINAL, x['episodes']) for x in ms)} episodes: ζ "
                         f"{st['completeness']:.3f}, completed {st['completed']:.2f}, {st['actions']:.0f} actions; "
                         f"crashed in {np.mean([x['crashed_ratio'] for x in ms]):.2f} of all episodes")
    t = decision_times(rl, base, prof)
    lines.append(f"decision time (SLAM excluded): curiosity actor median {t['curiosity']['median_ms']:.3f} ms (mean "
                 f"{t['curiosity']['mean_ms']:.3f}, {t['curiosity']['calls']} calls), frontier explorer median "
                 f"{t['frontier']['median_ms']:.3f} ms (mean {t['frontier']['mean_ms']:.3f}, "
                 f"{t['frontier']['calls']} calls)")
    return "\n".join(lines)


def settings_text(prof: Ch09Profile) -> str:
    """The run's settings in a few lines."""
    cfg = agent_config(prof)
    return "\n".join([
        f"profile {prof.name}: rewards {', '.join(prof.rewards)} from {' and '.join(prof.starts)} starts on seeds "
        f"{list(prof.seeds)}",
        f"training: Env-1, {prof.steps} env steps per agent over {prof.n_envs} robots, {prof.max_steps} steps per "
        f"episode, the map from {'the RBPF' if prof.train_mapping == 'rbpf' else 'the true pose at the RBPF cadence'}",
        f"learner: {cfg.algo.upper()}, actor / critic {'-'.join(map(str, cfg.net_arch))} (action into the critic's "
        f"second layer), batch {cfg.batch_size}, replay ratio {cfg.replay_ratio}, τ {cfg.tau}, {cfg.action_noise} "
        f"noise σ {cfg.noise_sigma}, the actor's pre-tanh penalty w = {cfg.actor_pre_tanh_penalty:g}",
        f"rewards: crash at a reading ≤ {CRASH_RANGE} m {R_CRASHED:+.0f}, ζ ≥ {COMPLETE_AT} {R_COMPLETE:+.0f}, "
        f"timeout 0 (terminal for the learner); oracle {ORACLE_WEIGHT:g} · Δζ; information gain "
        f"{map_reward('infogain')[1]:.2e} · (H_(t−1) − H_t); curiosity k 1.8 m, α 1 / m, 50 entries, none within "
        "0.5 m of a wall, reset every episode",
        f"tests: {', '.join(MAP_LABELS[m] for m in prof.test_maps)}, {prof.test_starts} starts × "
        f"{prof.test_runs} run(s) (random-start agents) / {prof.fixed_test_runs} (fixed-start) per seed, "
        f"{prof.test_steps} steps, RBPF; frontier explorer {prof.frontier_seeds} run(s) per start, ≤ "
        f"{prof.frontier_steps} steps",
        "departures from the thesis (the 9.setup row's untested parts):"] +
        [f"  - {d}" for d in deviations(prof)])


__doc__ = (__doc__ or "") + "\n" + "\n".join(f"* {d};" for d in deviations(PROFILES["default"])) + "\n"
