"""Chapter 8 experiments: map-less navigation with a SLAM-entropy-shaped reward (Eqs 8.11–8.14) against TD and
OA+TD rewards (Fig. 8.6, Table 8.3, Fig. 8.7), against move_base on a target sequence (Fig. 8.8), and the policy
run unchanged in the pybullet twin (Fig. 8.9's role).

The chapter's choices the thesis leaves open are fixed here, before any result was seen (reproduction spec
``ch08_ch09.md`` §1, its recommended values unless said):

* the task (``envs.tasks.TASKS["ch8_env1"]``): Env-1 (4.5 m × 4 m), the Husarion, 100 LiDAR beams over 360° at 3 m,
  10 Hz, observation [LiDAR, target in the robot frame, previous action] (Eq. 8.15, 104 values), random start and
  target (≥ 1 m apart) every episode, arrival within d_min = 0.3 m;
* the rewards (Eq. 8.14; no coefficient is in the thesis, A8.2): r_reached = +100, r_crashed = −100 also at a
  timeout (a terminal state, no bootstrap), λ_TD = 10 on Eq. 8.11, λ_OA = 0.05 on Eq. 8.12's 1/d² within 0.6 m,
  and for the entropy agent λ_H = 1 on r3_int, Eq. 8.13 summed over the map's interior cells and divided by their
  number; **its sign is the intended one** (a penalty on the entropy still left: Eq. 8.13/8.14 as printed pay a
  bonus that grows with the map's uncertainty, the opposite of what the text says the term does); the literal sign
  is the ``entropy_literal`` variant (``full``). No map term on the terminal step (Eq. 8.14 pays r_reached or
  r_crashed alone there);
* the map: the entropy agent's occupancy grid (5 cm, occupancy threshold 0.65, Table 8.2), reset every episode; no
  agent sees a map, and none is used at test time; the ``entropy_rbpf`` variant maps with the RBPF (30 particles);
* the agent: TD3 or Table 8.1's DDPG (``algo``) with the Fig. 8.2 LiDAR convolutions (3 × Conv1d, 8 filters,
  kernels 5/3/3, stride 2; 88 features + target + previous action) in front of actor and critic (each its own copy);
* the test sets: 100 (start, target) pairs per room, drawn once (``envs.tasks.TEST_SEED``) by the task's own sampler
  and shared by every agent and seed; greedy policy; Table 8.3's steps over the successful episodes (primary, A8.4)
  and over all episodes;
* Fig. 8.8's target sequence :data:`SEQUENCE`, with the same arrival tolerance d_min for both planners; move_base =
  global A* on the known, inflated map + DWA;
* the transfer: the Env-1 entropy policy (first seed) in the pybullet twin of Env-1 on fixed pairs, beside the same
  pairs in the 2-D world.

The departures from the thesis are declared once, in :data:`DEVIATIONS` (and :func:`deviations`, which adds the
profile's); the list below, the notebook's settings text and the 8.setup row's untested parts render from them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import torch as th

from priorlib.experiments.ch08_profile import (AGENTS, PROFILES, REWARDS, TEST_MAPS, VARIANTS,  # noqa: F401
                                               Ch08Profile, make_profile)
from priorlib.profiles import RunSettings
from priorlib.report.executors import run_units_parallel
from priorlib.report.store import ExperimentRecord, ResultStore, Unit, UnitKey

CHAPTER = "ch08"
TASK = "ch8_env1"
LAMBDA_TD, LAMBDA_OA, LAMBDA_H = 10.0, 0.05, 1.0
OA_THRESHOLD = 0.6
R_REACHED, R_CRASHED = 100.0, -100.0
LIDAR_BEAMS = 100
LABELS = {"td": "TD (Eq. 8.11)", "oa_td": "OA+TD (Eq. 8.12)", "entropy": "Entropy+OA+TD (Eq. 8.14)",
          "entropy_rbpf": "Entropy+OA+TD, RBPF in the loop", "entropy_literal": "Entropy+OA+TD, literal sign",
          "random": "random policy", "move_base": "move_base (A* + DWA)"}
MAP_LABELS = {"ch8_env1": "Env-1", "ch8_env2": "Env-2", "ch8_env3": "Env-3"}
#: Fig. 8.8's sequence in Env-1 (ours, fixed before any run): from the bottom-left corner round the box, to the right
#: wall, the top-right corner, the pocket above the L-wall and the top-left corner.
SEQUENCE_START = (0.4, 0.4, 0.0)
SEQUENCE = ((2.0, 1.5), (3.8, 1.0), (3.8, 3.5), (2.0, 2.6), (0.5, 3.5))
MAX_LEG_STEPS = 400

#: Table 8.3 and Fig. 8.7 as printed: success %, actions mean ± std, crash %, timeout % (Entropy in Env-1: crash
#: and timeout together 4 %).
THESIS_TABLE_8_3 = {
    "ch8_env1": {"td": (64, 113.07, 85.43, 32, 4), "oa_td": (76, 84.56, 76.31, 3, 21), "entropy": (96, 59.28, 37.99,
                                                                                              None, None)},
    "ch8_env2": {"td": (58, 140.68, 99.17, 33, 8), "oa_td": (68, 131.34, 86.78, 6, 26),
                 "entropy": (89, 124.07, 74.86, 3, 8)},
    "ch8_env3": {"td": (51, 115.55, 84.38, 36, 13), "oa_td": (62, 76.32, 67.48, 13, 25),
                 "entropy": (84, 57.14, 40.39, 7, 9)},
}
THESIS_SEQUENCE = {"learned": 14.7, "move_base": 16.3}

#: The chapter's departures from the thesis whatever the profile (:func:`deviations` adds the profile's own).
DEVIATIONS = (
    "our 2-D world instead of ROS/Gazebo: exact unicycle motion with noisy odometry, the rooms reconstructed from "
    "Fig. 8.3 (the figure is not in our text)",
    "the Husarion's stock limits (v ≤ 1 m/s forward only, |ω| ≤ 3 rad/s; the thesis's (v, ω) ∈ [0, 1] × [−1, 1] were "
    "probably m/s and rad/s, A8.5); the episode cap 400 steps (the thesis gives none; the spec's 500 cut to the 400 "
    "the learning probes ran)",
    "Fig. 8.8's five targets are ours (the thesis's are only in its figure, A8.10); move_base's DWA runs on the true "
    "pose (the thesis: AMCL on a prebuilt map)",
    "the transfer: the Env-1 entropy policy (first seed) run unchanged in the pybullet twin of Env-1, not a Jackal "
    "trained in Env-4 and driven in the real world",
)


def deviations(prof: Ch08Profile) -> tuple[str, ...]:
    """The departures from the thesis of a run at ``prof``: the learner's, the map's, then :data:`DEVIATIONS`."""
    from priorlib.agents.nav_presets import preset

    out = []
    if prof.algo == "td3":
        out.append("the agents train the ch8_env1/td3 learning preset, not Table 8.1's DDPG (which did not learn "
                   "Env-1 greedily in 192k steps): " + "; ".join(preset("ch8_env1/td3").deviations))
    if not prof.conv:
        out.append("an MLP on the flat observation instead of Fig. 8.2's convolutions")
    out.append("the entropy agent's map from the true pose at the RBPF's update cadence (0.5 m / 0.25 rad), not the "
               "RBPF (E8.5 measures the difference on replayed drives)" + (
                   f"; the RBPF in the loop trains beside it on {prof.variant_seeds} seed(s)"
                   if "entropy_rbpf" in prof.variants else "; no RBPF-in-the-loop run at this profile"))
    return tuple(out) + DEVIATIONS


__doc__ += "\n" + "\n".join(f"* {d};" for d in DEVIATIONS) + "\n"


# ---- the agents ----------------------------------------------------------------------------------------------
def reward(agent: str):
    """Eq. 8.14's task part for ``agent``: λ_TD · Eq. 8.11 (TD), minus λ_OA · Eq. 8.12 (OA+TD and the entropy
    agents), ±100 at the end (a timeout pays −100)."""
    from priorlib.rewards.navigation import ObstacleAwareness, TargetDriven, WeightedSum

    if agent not in AGENTS:
        raise ValueError(f"unknown chapter-8 agent {agent!r}; available: {', '.join(AGENTS)}")
    terms = ((LAMBDA_TD, TargetDriven()),)
    if agent != "td":
        terms += ((-LAMBDA_OA, ObstacleAwareness(threshold=OA_THRESHOLD)),)
    return WeightedSum(terms=terms, r_reached=R_REACHED, r_crashed=R_CRASHED, r_timeout=R_CRASHED)


def map_weight(agent: str) -> float:
    """The weight on r3_int: +λ_H (a penalty on the entropy left), −λ_H for the literal sign, 0 without a map."""
    return {"entropy": LAMBDA_H, "entropy_rbpf": LAMBDA_H, "entropy_literal": -LAMBDA_H}.get(agent, 0.0)


def slam_config(agent: str) -> dict[str, Any]:
    """The entropy agents' mapper: the true pose at the RBPF's update cadence, or the RBPF itself."""
    return {"mode": "rbpf"} if agent == "entropy_rbpf" else {"mode": "known_pose", "rbpf_cadence": True}


def agent_config(prof: Ch08Profile):
    """The learner: the ``ch8_env1/td3`` preset (or Table 8.1's DDPG), with the Fig. 8.2 convolutions if asked."""
    from priorlib.agents.nav_presets import preset
    from priorlib.envs.tasks import task_kwargs

    cfg = preset("ch8_env1/td3" if prof.algo == "td3" else "ch8_env1/ddpg-thesis").agent
    if prof.conv:
        if task_kwargs(TASK)["obs_keys"][0] != "lidar":     # the flat observation must start with the beams
            raise ValueError(f"the Fig. 8.2 convolutions read the LiDAR first; {TASK} observes "
                             f"{task_kwargs(TASK)['obs_keys']}")
        cfg = replace(cfg, features_extractor="lidar_conv", features_kwargs={"lidar_beams": LIDAR_BEAMS})
    return cfg


def train_env(agent: str, seed: int, n_envs: int) -> Any:
    """``n_envs`` Env-1 robots with ``agent``'s reward (and, for the entropy agents, a mapper per robot)."""
    from priorlib.envs.tasks import make_train_env

    if map_weight(agent):
        from priorlib.slam.vec import make_slam_train_env

        return make_slam_train_env(TASK, n_envs, seed=seed, slam=slam_config(agent),
                                   map_reward="entropy_8_13_interior", map_weight=map_weight(agent),
                                   map_reward_on_truncation=False, reward=reward(agent))
    return make_train_env(TASK, n_envs, seed=seed, reward=reward(agent))


def test_pairs(prof: Ch08Profile, map_name: str, n: int | None = None) -> list[dict[str, Any]]:
    """The fixed (start, target) pairs of one test room, shared by every agent and seed: ``prof.test_pairs`` of
    them, or the first ``n`` of the same draw."""
    from priorlib.envs.tasks import TEST_SEED, fixed_pairs

    return fixed_pairs(TASK, prof.test_pairs if n is None else n, seed=TEST_SEED, map=map_name)


def test_on_pairs(policy: Any, pairs: list[dict[str, Any]], map_name: str) -> dict[str, Any]:
    """Greedy episodes from every pair at once in ``map_name``: outcome, steps and true path length of each."""
    from priorlib.agents.pair_tests import greedy_on_pairs
    from priorlib.envs.tasks import make_train_env

    env = make_train_env(TASK, len(pairs), seed=0, map=map_name)
    try:
        return greedy_on_pairs(policy, env, pairs)
    finally:
        env.close()


OUTCOMES = ("reached", "crashed", "timeout")


def episode_summary(res: dict[str, Any]) -> dict[str, Any]:
    """Table 8.3 / Fig. 8.7 numbers of one test: outcome shares, steps mean ± std over successes and over all."""
    out = np.asarray(res["outcomes"])
    steps = np.asarray(res["lengths"], dtype=float)
    path = np.asarray(res["path_lengths"], dtype=float)
    ok = out == "reached"
    summary = {f"{o}_ratio": float(np.mean(out == o)) for o in OUTCOMES}
    summary.update({"episodes": int(len(out)), "successes": int(ok.sum()),
                    "steps_success_mean": float(steps[ok].mean()) if ok.any() else float("nan"),
                    "steps_success_std": float(steps[ok].std()) if ok.any() else float("nan"),
                    "steps_all_mean": float(steps.mean()), "steps_all_std": float(steps.std()),
                    "path_success_mean": float(path[ok].mean()) if ok.any() else float("nan")})
    return summary


def single_env(map_name: str = TASK, backend: str = "2d", dict_obs: bool = False, **kw: Any) -> Any:
    """One robot of the task in ``map_name`` (the 2-D world or the pybullet twin), observed as the training robots
    are (flattened and scaled; ``dict_obs``: the raw Dict, LiDAR in metres)."""
    from priorlib.envs.tasks import make_env

    return make_env(TASK, backend=backend, flatten=not dict_obs, map=map_name, **kw)


class _Flat:
    """A policy on the flattened observation, driven from a Dict env (the drive logs need the raw LiDAR)."""

    def __init__(self, policy: Any, env: Any):
        from priorlib.envs.wrappers import FlattenObs

        self.policy, self.flat = policy, FlattenObs(env, keys=env.unwrapped.cfg.obs_keys, scale=True)

    def act(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        action, _ = self.policy.predict(self.flat.observation(obs), deterministic=True)
        return action


def drive_logs(policy: Any, pairs: list[dict[str, Any]], map_name: str = TASK, backend: str = "2d", seed: int = 0
               ) -> list[dict[str, Any]]:
    """Greedy episodes of ``policy`` from each pair, one robot (its sensor and odometry noise seeded by ``seed``):
    outcome, steps and the per-step true pose, odometry pose and raw LiDAR ranges (row 0 the start; the drive log
    :func:`priorlib.slam.evaluation.replay` reads)."""
    env = single_env(map_name, backend, dict_obs=True)
    pol = _Flat(policy, env)
    base = env.unwrapped
    logs = []
    for i, p in enumerate(pairs):
        obs, _ = env.reset(seed=seed, options=p) if i == 0 else env.reset(options=p)
        true, odom, scans = [base.pose.copy()], [base.task.odom_pose[0].copy()], [obs["lidar"].copy()]
        done, info = False, {}
        while not done:
            obs, _, term, trunc, info = env.step(pol.act(obs))
            true.append(base.pose.copy())
            odom.append(base.task.odom_pose[0].copy())
            scans.append(obs["lidar"].copy())
            done = term or trunc
        logs.append({"outcome": info.get("outcome", "timeout"), "steps": len(true) - 1, "true": np.asarray(true),
                     "odom": np.asarray(odom), "scans": np.asarray(scans)})
    env.close()
    return logs


def _corr(x: np.ndarray, y: np.ndarray) -> float:
    """Pearson's r, NaN when either series is constant or shorter than 2."""
    return float(np.corrcoef(x, y)[0, 1]) if len(x) > 1 and x.std() > 0 and y.std() > 0 else float("nan")


def _agreement(a: list[np.ndarray], b: list[np.ndarray], window: int) -> dict[str, Any]:
    """Per step and summed over ``window`` steps of each episode: Pearson's r and the mean |difference|."""
    x, y = np.concatenate(a), np.concatenate(b)

    def windows(parts: list[np.ndarray]) -> np.ndarray:
        cut = [p[:len(p) // window * window].reshape(-1, window).sum(axis=1) for p in parts]
        return np.concatenate(cut) if cut else np.array([])

    wx, wy = windows(a), windows(b)
    return {"per_step": {"correlation": _corr(x, y), "mean_abs_diff": float(np.mean(np.abs(x - y))),
                         "known_pose_mean": float(x.mean()), "rbpf_mean": float(y.mean())},
            "per_window": {"correlation": _corr(wx, wy),
                           "mean_abs_diff": float(np.mean(np.abs(wx - wy))) if len(wx) else float("nan"),
                           "windows": int(len(wx))}}


def map_reward_replay(logs: list[dict[str, Any]], seed: int = 0, window: int = 10) -> dict[str, Any]:
    """E8.5: along the same drives, the entropy agent's map term from the true pose at the RBPF cadence (what
    ``default`` trains on) and from the RBPF (the thesis's gmapping). For r3_int (the level the reward pays), its
    per-step change Δr3 (the entropy removed by the step; within each episode, the first from the reset scan) and ζ
    (the share of the interior mapped): per step and summed over ``window`` steps, Pearson's r and the mean |difference|
    of the two modes (``per_step`` / ``per_window`` at the top are r3_int's), each episode's steps and the series."""
    from priorlib.slam.mapper import Mapper, SlamConfig

    env = single_env(TASK, dict_obs=True)
    spec, lidar = env.unwrapped.task.spec, env.unwrapped.task.lidar_cfg
    env.close()
    modes = ("known_pose", "rbpf")
    series: dict[str, dict[str, list[np.ndarray]]] = {q: {m: [] for m in modes} for q in ("r3_int", "delta_r3", "zeta")}
    updates = {m: 0 for m in modes}
    for k, log in enumerate(logs):
        for mode in modes:
            slam = SlamConfig.from_kwargs(**slam_config("entropy_rbpf" if mode == "rbpf" else "entropy"))
            mapper = Mapper(slam, spec, lidar.angles, lidar.max_range, seed + k)
            mapper.reset(log["true"][0], log["scans"][0], odom_pose=log["odom"][0])
            n = len(log["true"]) - 1
            r, z = np.empty(n), np.empty(n)
            before = mapper.entropy_8_13_interior
            for t in range(1, n + 1):
                updates[mode] += bool(mapper.step(log["odom"][t], log["scans"][t], true_pose=log["true"][t]))
                r[t - 1], z[t - 1] = mapper.entropy_8_13_interior, mapper.completeness
            series["r3_int"][mode].append(r)
            series["delta_r3"][mode].append(np.diff(np.concatenate([[before], r])))
            series["zeta"][mode].append(z)
    quantities = {q: _agreement(v["known_pose"], v["rbpf"], window) for q, v in series.items()}
    return {"episodes": len(logs), "steps": int(sum(len(r) for r in series["r3_int"]["known_pose"])),
            "window": window, **quantities["r3_int"], "quantities": quantities, "map_updates": updates,
            "episode_steps": [int(len(r)) for r in series["r3_int"]["known_pose"]],
            "series": {f"{q}_{m}" if q != "r3_int" else m: np.concatenate(v[m]) for q, v in series.items()
                       for m in modes}}


def transfer_runs(policy: Any, prof: Ch08Profile, seed: int = 0) -> dict[str, list[dict[str, Any]]]:
    """The policy on ``prof.transfer_episodes`` fixed Env-1 pairs in the 2-D world and, unchanged, in the pybullet
    twin (each env's noise seeded by ``seed``): outcome, steps and true path of each (:func:`drive_logs`)."""
    pairs = test_pairs(prof, TASK, n=prof.transfer_episodes)
    return {backend: [{"outcome": log["outcome"], "steps": log["steps"], "path": log["true"][:, :2]}
                      for log in drive_logs(policy, pairs, TASK, backend, seed)] for backend in ("2d", "pybullet")}


def trajectory_gap(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Mean and max distance (m) between two paths compared step by step over the shorter one's length."""
    n = min(len(a), len(b))
    d = np.hypot(*(np.asarray(a[:n]) - np.asarray(b[:n])).T)
    return float(d.mean()), float(d.max())


def sequence_record(policy: Any | None) -> Any:
    """Fig. 8.8: the policy (None: move_base, A* + DWA on the known map) through :data:`SEQUENCE` in Env-1."""
    from priorlib.planning.sequence import run_dwa_sequence, run_policy_sequence

    env = single_env(TASK)
    try:
        if policy is None:
            return run_dwa_sequence(env, SEQUENCE_START, SEQUENCE, max_leg_steps=MAX_LEG_STEPS, seed=0)
        return run_policy_sequence(env, policy, SEQUENCE_START, SEQUENCE, max_leg_steps=MAX_LEG_STEPS, seed=0)
    finally:
        env.close()


@dataclass(frozen=True)
class RLUnit(Unit):
    """One agent (reward or entropy variant) trained on one seed."""

    agent: str
    seed: int
    settings: RunSettings
    condition_fields = ("agent",)
    reads = ("algo", "conv", "n_envs", "replay_episodes", "seeds", "sequence", "steps", "test_maps", "test_pairs",
             "transfer_episodes", "variant_steps")


def is_showcase(spec: RLUnit) -> bool:
    """The entropy agent of the first seed: the one Fig. 8.8, the replay check and the transfer use."""
    return spec.agent == "entropy" and spec.seed == spec.settings.seeds[0]


def steps_of(prof: Ch08Profile, agent: str) -> int:
    """Env steps of ``agent``: the variants' own budget where the profile sets one."""
    return prof.variant_steps if agent in VARIANTS and prof.variant_steps else prof.steps


def rl_run(spec: RLUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Train one agent in Env-1, then test it greedily on every test room's fixed pairs (and, for the showcase
    entropy agent, drive Fig. 8.8's sequence, replay its drives through both mappers and run it in the twin)."""
    from priorlib.agents.outcomes import OUTCOME_CODES
    from priorlib.agents.training import SlamStatMean, padded_paths, train_logged

    prof = spec.settings
    th.set_num_threads(1)
    th.manual_seed(spec.seed)
    env = train_env(spec.agent, spec.seed, prof.n_envs)
    pen = SlamStatMean("entropy_8_13_interior")         # the map penalty TD / OA+TD do not get
    model, log = train_logged(agent_config(prof), env, steps_of(prof, spec.agent), spec.seed, [pen])
    train_s = log.train_s
    env.close()
    arr = log.arrays()
    metrics: dict[str, Any] = {"agent": spec.agent, "seed": spec.seed, "env_steps": int(model.num_timesteps),
                               "episodes": int(len(arr["outcomes"])), "train_s": round(train_s, 1),
                               "steps_per_s": round(model.num_timesteps / train_s, 1),
                               "map_term_mean": pen.mean * map_weight(spec.agent) if map_weight(spec.agent) else 0.0,
                               "test": {}}
    curves = {"episode_outcome": arr["outcomes"], "episode_length": arr["lengths"],
              "episode_return": arr["returns"], "episode_end_step": arr["end_steps"]}
    for m in prof.test_maps:
        res = test_on_pairs(model, test_pairs(prof, m), m)
        metrics["test"][m] = episode_summary(res)
        curves[f"test_{m}_outcome"] = np.array([OUTCOME_CODES[o] for o in res["outcomes"]], dtype=np.int8)
        curves[f"test_{m}_steps"] = np.asarray(res["lengths"], dtype=np.int32)
        curves[f"test_{m}_path"] = np.asarray(res["path_lengths"], dtype=np.float32)
    if is_showcase(spec):
        if prof.sequence:
            seq = sequence_record(model).as_dict()
            curves["sequence_trajectory"] = seq.pop("trajectory")
            metrics["sequence"] = seq
        if prof.replay_episodes:
            logs = drive_logs(model, test_pairs(prof, TASK, n=prof.replay_episodes))
            rep = map_reward_replay(logs, seed=spec.seed)
            for mode, series in rep.pop("series").items():
                curves[f"replay_{mode}"] = series.astype(np.float32)
            metrics["replay"] = rep
        if prof.transfer_episodes:
            runs = transfer_runs(model, prof)
            metrics["transfer"] = {b: {"outcomes": [r["outcome"] for r in rs], "steps": [r["steps"] for r in rs]}
                                   for b, rs in runs.items()}
            gaps = [trajectory_gap(a["path"], b["path"]) for a, b in zip(runs["2d"], runs["pybullet"])]
            metrics["transfer"]["gap_mean_m"] = [g[0] for g in gaps]
            metrics["transfer"]["gap_max_m"] = [g[1] for g in gaps]
            for b, rs in runs.items():
                curves[f"transfer_{b}_paths"] = padded_paths(rs)
    return metrics, curves


def rl_units(prof: Ch08Profile) -> list[RLUnit]:
    """Every agent on every seed, then the variants on the first seed; the costliest (the RBPF, the showcase) first."""
    units = [RLUnit(a, s, prof) for a in prof.rewards for s in prof.seeds] + \
        [RLUnit(v, s, prof) for v in prof.variants for s in prof.seeds[:prof.variant_seeds]]
    cost = {"entropy_rbpf": 3.0}
    return sorted(units, key=lambda u: -(cost.get(u.agent, 1.0) * steps_of(prof, u.agent) + 0.5 * is_showcase(u)))


def _rl_params(prof: Ch08Profile) -> dict[str, Any]:
    from priorlib.envs.tasks import TEST_SEED, task_kwargs

    task = {k: v for k, v in task_kwargs(TASK).items() if k != "reward"}
    return {"task": task, "agent": agent_config(prof).record(), "n_envs": prof.n_envs, "steps": prof.steps,
            "variant_steps": prof.variant_steps,
            "rewards": {a: {"lambda_td": LAMBDA_TD, "lambda_oa": 0.0 if a == "td" else LAMBDA_OA,
                            "oa_threshold": OA_THRESHOLD, "map_weight": map_weight(a),
                            "slam": slam_config(a) if map_weight(a) else None, "r_reached": R_REACHED,
                            "r_crashed": R_CRASHED, "r_timeout": R_CRASHED}
                        for a in tuple(prof.rewards) + tuple(prof.variants)},
            "test": {"pairs": prof.test_pairs, "seed": TEST_SEED, "maps": list(prof.test_maps)},
            "sequence": {"start": SEQUENCE_START, "targets": SEQUENCE, "max_leg_steps": MAX_LEG_STEPS}
            if prof.sequence else None,
            "replay_episodes": prof.replay_episodes, "transfer_episodes": prof.transfer_episodes}


def run_rl(store: ResultStore, prof: Ch08Profile) -> ExperimentRecord:
    """E8.1 + E8.2 (+ E8.3's learned drive, E8.4, E8.5): every agent on every seed."""
    rec = store.experiment("rl", _rl_params(prof), seeds=list(prof.seeds))
    run_units_parallel(store, rec, rl_units(prof), rl_run)
    rec.finish({"agents": {a: {"episodes": rec.mean_over_seeds(a, "episodes"),
                               "test_success": {m: float(np.mean([_test(rec, a, s, m)["reached_ratio"]
                                                                  for s in prof.seeds])) for m in prof.test_maps}}
                           for a in prof.rewards},
                "test_pairs": {m: test_pairs(prof, m) for m in prof.test_maps}})
    return rec


@dataclass(frozen=True)
class BaselineUnit(Unit):
    """A policy that learns nothing on one test room's pairs (``random``), or move_base on Fig. 8.8's sequence."""

    baseline: str
    map: str
    seed: int
    settings: RunSettings
    condition_fields = ("baseline", "map")
    reads = ("test_pairs",)


def baseline_run(spec: BaselineUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    from priorlib.agents.training import RandomPolicy

    if spec.baseline == "move_base":
        seq = sequence_record(None).as_dict()
        traj = seq.pop("trajectory")
        return {"baseline": "move_base", "map": spec.map, "seed": spec.seed, "sequence": seq}, \
            {"sequence_trajectory": traj}
    pairs = test_pairs(spec.settings, spec.map)
    env = single_env(spec.map)
    policy = RandomPolicy(env.action_space, spec.seed, n=len(pairs))
    env.close()
    res = test_on_pairs(policy, pairs, spec.map)
    return {"baseline": "random", "map": spec.map, "seed": spec.seed, "test": episode_summary(res)}, {}


def run_baselines(store: ResultStore, prof: Ch08Profile) -> ExperimentRecord:
    """The random policy on every test room's pairs (each seed) and move_base on Fig. 8.8's sequence."""
    from priorlib.envs.tasks import TEST_SEED

    rec = store.experiment("baselines", {"test": {"pairs": prof.test_pairs, "seed": TEST_SEED,
                                                  "maps": list(prof.test_maps)},
                                         "sequence": {"start": SEQUENCE_START, "targets": SEQUENCE,
                                                      "max_leg_steps": MAX_LEG_STEPS} if prof.sequence else None},
                           seeds=list(prof.seeds))
    units = [BaselineUnit("random", m, s, prof) for m in prof.test_maps for s in prof.seeds]
    if prof.sequence:
        units.append(BaselineUnit("move_base", TASK, 0, prof))
    store.run_units(rec, units, baseline_run)
    rec.finish({m: {"success": float(np.mean([rec.metrics(UnitKey(f"random/{m}", s))["test"]["reached_ratio"]
                                              for s in prof.seeds]))} for m in prof.test_maps})
    return rec


# ---- test numbers (the claims, in ch08_claims, and the printed tables read them) ----------------------------
COLLISION_BAR = 0.2     # Fig. 8.6: the bar the entropy agent's collision ratio falls below (thesis l. 10540)
WINDOW = 100            # Fig. 8.6: episodes per window of the collision ratio


def _test(rec: Any, agent: str, seed: int, map_name: str) -> dict[str, Any]:
    return rec.metrics(UnitKey(agent, seed))["test"][map_name]


def per_seed(rec: Any, agent: str, prof: Ch08Profile, map_name: str, key: str) -> np.ndarray:
    """One test number of ``agent`` in ``map_name``, one entry per seed (NaN where the store kept None)."""
    return np.array([_test(rec, agent, s, map_name)[key] for s in prof.seeds], dtype=float)


def random_success(base: Any, prof: Ch08Profile, map_name: str) -> float:
    return float(np.mean([base.metrics(UnitKey(f"random/{map_name}", s))["test"]["reached_ratio"]
                          for s in prof.seeds]))


def table_numbers(rl: Any, prof: Ch08Profile) -> dict[str, dict[str, dict[str, float]]]:
    """Table 8.3 / Fig. 8.7 per room and agent: means over seeds of success, crash, timeout and the step
    statistics."""
    keys = ("reached_ratio", "crashed_ratio", "timeout_ratio", "steps_success_mean", "steps_success_std",
            "steps_all_mean", "steps_all_std", "path_success_mean")
    return {m: {a: {k: float(np.nanmean(per_seed(rl, a, prof, m, k))) if not np.isnan(per_seed(rl, a, prof, m, k)).all()
                    else float("nan") for k in keys} for a in prof.rewards} for m in prof.test_maps}


FIGURE_NAMES = {"fig8.6": "fig8.6_collision_ratio.png", "fig8.7": "fig8.7_test_outcomes.png",
                "fig8.8": "fig8.8_learned_vs_move_base.png", "fig8.9": "fig8.9_twin_transfer.png",
                "replay": "fig8.replay_known_pose_vs_rbpf.png"}
FIGURE_SOURCES = {"fig8.6": ("rl",), "fig8.7": ("rl", "baselines"), "fig8.8": ("rl", "baselines"),
                  "fig8.9": ("rl",), "replay": ("rl",)}


def table_8_3_text(rl: Any, base: Any, prof: Ch08Profile) -> str:
    """Table 8.3 and Fig. 8.7: per room and agent, the thesis's success, steps (mean ± std), crash and timeout
    beside ours (mean over seeds; success with its 95 % CI over seeds)."""
    from priorlib.report.text import text_table
    from priorlib.stats import aggregate

    nums = table_numbers(rl, prof)
    rows = []
    for m in prof.test_maps:
        for a in list(prof.rewards) + ["random"]:
            if a == "random":
                rows.append((MAP_LABELS[m], LABELS[a], "—", f"{random_success(base, prof, m):.2f}", "—", "—", "—",
                             "—", "—", "—"))
                continue
            th_ = THESIS_TABLE_8_3[m][a]
            ok = per_seed(rl, a, prof, m, "reached_ratio")
            n = nums[m][a]
            rows.append((MAP_LABELS[m], LABELS[a], f"{th_[0]} %",
                         str(aggregate(ok, "mean")) if len(ok) > 1 else f"{ok[0]:.2f}",
                         f"{th_[1]:.1f} ± {th_[2]:.1f}",
                         f"{n['steps_success_mean']:.1f} ± {n['steps_success_std']:.1f}",
                         f"{n['steps_all_mean']:.1f} ± {n['steps_all_std']:.1f}",
                         "—" if th_[3] is None else f"{th_[3]} / {th_[4]} %",
                         f"{n['crashed_ratio']:.2f} / {n['timeout_ratio']:.2f}",
                         f"{n['path_success_mean']:.2f}"))
    return text_table(("room", "agent", "success thesis", "success ours", "steps thesis", "steps ours (successes)",
                       "steps ours (all)", "crash / timeout thesis", "crash / timeout ours", "path m (successes)"),
                      rows) + \
        f"\nours: {prof.test_pairs} fixed pairs per room, greedy, mean over {len(prof.seeds)} seeds (success: mean " \
        "[95 % Student-t CI]); steps mean ± std over the pooled episodes' per-seed values, averaged over seeds; the " \
        "thesis's Env-1 entropy agent has crash + timeout 4 % together; – : no successful episode to average"


def fmt(value: Any, spec: str = ".3f") -> str:
    """``value`` formatted, or 'n/a' where the store kept None (a NaN: e.g. a correlation of a constant series)."""
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return "n/a"
    return format(value, spec)


def extras_text(rl: Any, base: Any, prof: Ch08Profile) -> str:
    """Training cost and length per agent, the entropy agents' mean map penalty, Fig. 8.8's lengths, the replay
    check and the transfer, in plain lines."""
    lines = []
    for a in list(prof.rewards) + list(prof.variants):
        seeds = prof.seeds if a in prof.rewards else prof.seeds[:prof.variant_seeds]
        ms = [rl.metrics(UnitKey(a, s)) for s in seeds]
        lines.append(f"{LABELS[a]}: {len(ms)} seed(s), {np.mean([x['env_steps'] for x in ms]):.0f} env steps, "
                     f"{np.mean([x['episodes'] for x in ms]):.0f} episodes, {np.mean([x['steps_per_s'] for x in ms]):.0f}"
                     f" env steps/s" + (f", mean map term per step "
                                        f"{fmt(np.mean([np.nan if x['map_term_mean'] is None else x['map_term_mean'] for x in ms]), '+.4f')}"
                                        if map_weight(a) else ""))
        if a in prof.variants:
            t = {k: np.mean([x["test"][TASK][k] for x in ms]) for k in ("reached_ratio", "crashed_ratio",
                                                                        "timeout_ratio")}
            lines.append(f"    Env-1 test: success {t['reached_ratio']:.2f}, crash {t['crashed_ratio']:.2f}, "
                         f"timeout {t['timeout_ratio']:.2f}")
    show = rl.metrics(UnitKey("entropy", prof.seeds[0])) if "entropy" in prof.rewards else {}
    if "sequence" in show:
        dwa = base.metrics(UnitKey(f"move_base/{TASK}", 0))["sequence"]
        for name, s in (("learned", show["sequence"]), ("move_base", dwa)):
            lines.append(f"Fig. 8.8 {name}: {s['n_reached']}/{s['n_targets']} targets, {s['total_length']:.2f} m in "
                         f"{s['total_steps']} steps, mean |Δω| {s['mean_abs_dw']:.3f} rad/s, total turn "
                         f"{s['total_turn']:.1f} rad; legs " + ", ".join(leg["outcome"] for leg in s["legs"]))
    if "replay" in show:
        r = show["replay"]
        lines.append(f"E8.5 replay ({r['episodes']} episodes, {r['steps']} steps; map updates {r['map_updates']}), "
                     "true pose at the RBPF cadence vs RBPF:")
        for q, qv in r.get("quantities", {"r3_int": r}).items():
            ps, pw = qv["per_step"], qv["per_window"]
            lines.append(f"    {q}: per step r = {fmt(ps['correlation'])}, mean |Δ| {fmt(ps['mean_abs_diff'], '.4f')} "
                         f"(means {fmt(ps['known_pose_mean'], '.4f')} vs {fmt(ps['rbpf_mean'], '.4f')}); per "
                         f"{r['window']} steps r = {fmt(pw['correlation'])}, mean |Δ| {fmt(pw['mean_abs_diff'], '.4f')}")
    if "transfer" in show:
        t = show["transfer"]
        lines.append("transfer: " + "; ".join(f"{b} " + ", ".join(f"{o} {t[b]['outcomes'].count(o)}" for o in OUTCOMES)
                                             for b in ("2d", "pybullet")) +
                     f"; path gap 2-D vs twin mean {np.mean(t['gap_mean_m']):.2f} m, max {np.max(t['gap_max_m']):.2f} m")
    return "\n".join(lines)


def settings_text(prof: Ch08Profile) -> str:
    """The run's settings in a few lines: agents, budget, learner, rewards, tests."""
    cfg = agent_config(prof)
    return "\n".join([
        f"profile {prof.name}: agents {', '.join(prof.rewards)} on seeds {list(prof.seeds)}"
        + (f"; variants {', '.join(prof.variants)} on seeds {list(prof.seeds[:prof.variant_seeds])}"
           if prof.variants else ""),
        f"training: Env-1, {prof.steps} env steps per agent over {prof.n_envs} robots"
        + (f" (variants {prof.variant_steps})" if prof.variants and prof.variant_steps else ""),
        f"learner: {cfg.algo.upper()}, heads {'-'.join(map(str, cfg.net_arch))}, "
        f"{'Fig. 8.2 LiDAR convolutions' if prof.conv else 'MLP on the flat observation'}, batch {cfg.batch_size}, "
        f"replay ratio {cfg.replay_ratio}, τ {cfg.tau}, {cfg.action_noise} noise σ {cfg.noise_sigma}",
        f"rewards: λ_TD {LAMBDA_TD}, λ_OA {LAMBDA_OA} within {OA_THRESHOLD} m, λ_H {LAMBDA_H} on r3_int (entropy "
        f"agents: a penalty on the entropy left; literal sign: −{LAMBDA_H}), r_reached {R_REACHED:+.0f}, r_crashed = "
        f"r_timeout {R_CRASHED:+.0f}",
        f"tests: {prof.test_pairs} fixed pairs in each of {', '.join(MAP_LABELS[m] for m in prof.test_maps)}; "
        f"Fig. 8.8 {'on' if prof.sequence else 'off'}; replay {prof.replay_episodes} episodes; transfer "
        f"{prof.transfer_episodes} pairs",
        "departures from the thesis (ch08.deviations):", *(f"  - {d}" for d in deviations(prof))])
