"""Chapter 5 experiments: robotics priors for continuous actions (Eqs 5.1–5.5), Table 5.1 against three baselines.

The chapter's choices the thesis leaves open are fixed here, before any result was seen (reproduction spec
``ch04_ch05.md`` §2.6, its recommended values unless said):

* the task: chapter 4's Env-1 (4 m × 4 m), TurtleBot3, continuous (v, ω) with v ∈ [0, 1] and ω ∈ [−1, 1] of the
  robot's limits (v through SB3's squashing: forward only), a 32×24 camera (60°) and a 40-beam 360° LiDAR; reward
  Eq. 5.6 with ζ = 10, r_reached = +10, r_crashed = −10, a timeout paid and ended like a crash, d_min = 0.4 m, 600
  steps (the public chapter-5 code's values; the same task as ``nav_tasks.TASKS["ch5_env1"]``); the target is not
  drawn;
* Table 5.1's data set: random trajectories in Env-1 with the target fixed in the bottom-left corner (0.7, 0.7)
  (Fig. 5.5's caption) and random starts, the actions an Ornstein–Uhlenbeck drift (θ 0.15, σ 0.3, dt = 1; i.i.d.
  actions would make Eq. 5.1's action weight nearly the same for every transition); a random fifth of the
  transitions is held out for the metrics;
* ours: Eqs 5.1–5.5 with weights (1, 1, 1, 2), α = 2, β = 10 (the public code's), Eq. 5.1 as printed (the weight
  inside the square), the actions in the kernels as the agent emits them; random pairs, one per sample;
* [63] adapted: Jonschkowski & Brock's four priors (weights 1, 1, 5, 5), two actions "the same" when
  ‖a_t1 − a_t2‖ < 0.05 (every pair of a batch compared), causality also |r_t1 − r_t2| > 0.5;
* [12]: chapter 4's reward-shaped priors (3, 15, 15, 15; |Δr| similarity 0.05, reward difference 0.5) on Eq. 5.6's
  rewards, L2 3e-3 (ω5 = 3);
* [83]: not run — the thesis names it without its priors (the sentence describing it is cut in our text) and no
  faithful version can be written from the chapter; its Table 5.1 row is printed from the thesis only;
* the auto-encoder: latent 20, 200 epochs, a decoder per modality;
* every method: the State-Net of Fig. 5.2 (chapter 4's: a CNN for the camera, a 1-D convolution for the LiDAR, a
  mixing layer) with state dimension 5 (the AE 20), Adam 5e-4, batch 256, 20 epochs, L2 1e-3 (ω5 = 1);
* Table 5.1's metrics on the held-out states against the true (x, y) in metres: mean GTC, KNN-MSE with k = 20
  (m²), LRE (held-out linear-regression MSE, m²; the thesis does not define it); (x, y, θ) GTC beside them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import torch as th

from priorlib.experiments.ch05_profile import (METHODS, PROFILES, RL_AGENTS, RL_MAPS, SEQUENCE_MAPS,  # noqa: F401
                                               Ch05Profile, make_profile)
from priorlib.report.claims import ClaimRule
from priorlib.report.store import ExperimentRecord, ResultStore, Unit, UnitKey, condition
from priorlib.srl.trainer import PRESETS as SRL_PRESETS

CHAPTER = "ch05"

#: Eq. 5.6 with the public chapter-5 code's constants (a timeout pays and ends like a crash).
REWARD = dict(name="distance_difference", zeta=10.0, r_reached=10.0, r_crashed=-10.0, r_timeout=-10.0)
SENSORS = ("camera", "lidar")
STATE_DIM = 5
#: The navigation task of every run: random starts and targets unless a run fixes them.
TASK = dict(map="ch4_env1", robot="turtlebot3_waffle_pi", actions="continuous", camera=True, lidar_beams=40,
            visible_target=False, d_min=0.4, max_steps=600, reward=REWARD,
            obs_keys=("camera", "lidar", "pose", "target", "prev_action"))
#: Table 5.1's fixed target: Env-1's bottom-left corner (Fig. 5.5's caption).
BOTTOM_LEFT = (0.7, 0.7)
#: The random trajectories' Ornstein–Uhlenbeck drift (per step, in the action box's normalised coordinates).
OU_THETA, OU_SIGMA = 0.15, 0.3

#: The SRL methods as the trainer runs them; ``weights`` are Eq. 5.5's ω1..ω4 (ω5 is the weight decay).
ALPHA, BETA = 2.0, 10.0
SRL_LR, SRL_L2 = 5e-4, 1e-3
METHOD_SPECS: dict[str, dict[str, Any]] = {
    "ours": dict(method="action_priors", alpha=ALPHA, beta=BETA, l2=SRL_L2),
    "priors63": dict(method="priors", weights=dict(SRL_PRESETS["jonschkowski"]), pairing="action_distance",
                     action_similarity=0.05, reward_difference=0.5, l2=SRL_L2),
    "priors12": dict(method="reward_priors", reward_change_tolerance=0.05, reward_difference=0.5, l2=3e-3),
    "ae": dict(method="ae", l2=SRL_L2),
}
assert set(METHOD_SPECS) == set(METHODS)
LABELS = {"ours": "ours (Eqs 5.1–5.4)", "priors63": "priors [63], adapted", "priors12": "priors [12]",
          "priors83": "priors [83]", "ae": "auto-encoder"}
#: Table 5.1 as printed: (mean GTC ↑, mean KNN k = 20 ↓, mean LRE ↓).
THESIS_TABLE_5_1 = {"ours": (0.7318, 1.8207, 1.6289), "priors63": (0.6971, 1.8029, 1.7032),
                    "priors12": (0.7002, 1.8305, 1.7022), "priors83": (0.6508, 1.8283, 1.6405),
                    "ae": (0.6266, 1.7862, 1.6415)}


def srl_config(method: str, prof: Ch05Profile, seed: int, batch: int | None = None):
    """The trainer's config of one Table 5.1 method at the profile's budget."""
    from priorlib.srl import SRLConfig

    if method not in METHOD_SPECS:
        raise ValueError(f"unknown chapter-5 method {method!r}; available: {', '.join(METHOD_SPECS)}")
    ae = method == "ae"
    return SRLConfig(**METHOD_SPECS[method], state_dim=prof.ae_dim if ae else STATE_DIM, obs_keys=SENSORS,
                     epochs=prof.ae_epochs if ae else prof.srl_epochs, batch_size=batch or prof.srl_batch,
                     pairs_per_batch=batch or prof.srl_batch, learning_rate=SRL_LR, seed=seed)


def table_map():
    """Env-1 with the bottom-left corner as its only target."""
    from priorlib.envs.maps import load_map

    spec = load_map(TASK["map"])
    return replace(spec, name=f"{spec.name}_bottom_left", targets=(BOTTOM_LEFT,))


def random_trajectories(steps: int, seed: int, **task: Any):
    """``steps`` transitions of OU-drifting random actions (:data:`OU_THETA`, :data:`OU_SIGMA`) on the chapter's task
    with ``task`` overrides; and the env's spaces."""
    import gymnasium as gym

    import priorlib.envs  # noqa: F401 - registers the ids
    from priorlib.srl import collect_random
    from priorlib.srl.data import OUActions

    env = gym.make("priorlib/NavContinuous-v0", **{**TASK, **task})
    policy = OUActions(env.action_space, theta=OU_THETA, sigma=OU_SIGMA, seed=seed)
    data = collect_random(env, steps, seed=seed, policy=policy)
    spaces = env.observation_space, env.action_space
    env.close()
    return data, spaces


def table_data(prof: Ch05Profile, seed: int):
    """Table 5.1's data set: ``prof.srl_steps`` random-trajectory transitions in Env-1, random starts, the bottom-left
    target."""
    return random_trajectories(prof.srl_steps, seed, map=table_map(), map_targets=True)


@dataclass(frozen=True)
class SRLUnit(Unit):
    """One Table 5.1 method trained on one seed's data set."""

    method: str
    seed: int
    prof: Ch05Profile
    condition_fields = ("method",)


def srl_run(spec: SRLUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Train one method on 80 % of the seed's data (a held-out step ends its episode there, so reward changes never
    skip it) and score the held-out states against the true pose."""
    from priorlib.srl import encode, gtc, knn_mse, lre, pca_summary, principal_components, train_srl
    from priorlib.srl.data import held_out_split

    prof = spec.prof
    th.set_num_threads(1)
    th.manual_seed(spec.seed)
    data, (obs_space, act_space) = table_data(prof, spec.seed)
    train_idx, test_idx = held_out_split(len(data), spec.seed)
    train = data.subset(train_idx)
    train.dones = train.dones | np.append(np.diff(train_idx) != 1, True)
    cfg = srl_config(spec.method, prof, spec.seed, batch=min(prof.srl_batch, len(train_idx)))
    model, history = train_srl(train, obs_space, act_space, cfg)
    test = data.subset(test_idx)
    s = encode(model, test.obs)
    xy, pose = test.states[:, :2], test.states[:, :3]
    pca = pca_summary(s)
    metrics = {"method": spec.method, "seed": spec.seed, "transitions": len(data), "state_dim": cfg.state_dim,
               "epochs": cfg.epochs, "gtc_xy": gtc(s, xy), "gtc_pose": gtc(s, pose),
               "knn_mse_xy": knn_mse(s, xy, k=prof.knn_k), "lre_xy": lre(s, xy, seed=spec.seed),
               "uncorrelated_components": pca["uncorrelated_components"],
               "total_variance": float(s.var(axis=0).sum()),
               "final_losses": {k: float(v[-1]) for k, v in history.items()}}
    crashed = crash_transitions(test)
    curves = {"pc": principal_components(s, 2), "true_states": test.states, "crashed": crashed.astype(np.int8),
              "loss_total": np.asarray(history["total"])}
    return metrics, curves


TABLE_METRICS = ("gtc_xy", "knn_mse_xy", "lre_xy", "gtc_pose")


def crash_transitions(data: Any) -> np.ndarray:
    """Transitions that ended their episode in a collision: terminal, paid r_crashed, and the next LiDAR scan within
    5 cm of the footprint (Eq. 5.6 pays a timeout the same, so the reward alone cannot tell them apart)."""
    from priorlib.envs.robots import robot_profile

    near = np.asarray(data.next_obs["lidar"]).min(axis=1) < robot_profile(TASK["robot"]).radius + 0.05
    return np.asarray(data.dones, bool) & (np.asarray(data.rewards) <= REWARD["r_crashed"]) & near


def _table_params(prof: Ch05Profile) -> dict[str, Any]:
    return {"task": TASK, "target": BOTTOM_LEFT, "ou": {"theta": OU_THETA, "sigma": OU_SIGMA}, "steps": prof.srl_steps,
            "epochs": prof.srl_epochs, "ae": {"epochs": prof.ae_epochs, "dim": prof.ae_dim}, "batch": prof.srl_batch,
            "state_dim": STATE_DIM, "lr": SRL_LR, "knn_k": prof.knn_k,
            "methods": {m: METHOD_SPECS[m] for m in prof.methods}}


def run_table(store: ResultStore, prof: Ch05Profile) -> ExperimentRecord:
    """Table 5.1: every method on every seed's data set."""
    rec = store.experiment("table5.1", _table_params(prof), seeds=list(prof.seeds))
    cost = {"ae": prof.ae_epochs / prof.srl_epochs}         # the costliest first, so two workers end together
    units = sorted((SRLUnit(m, s, prof) for m in prof.methods for s in prof.seeds),
                   key=lambda u: -cost.get(u.method, 1.0))
    store.run_units_parallel(rec, units, srl_run)
    rec.finish({m: {k: rec.mean_over_seeds(m, k) for k in TABLE_METRICS} for m in prof.methods})
    return rec


# ---- Fig. 5.6: DDPG on each learned state and on the true pose ----------------------------------------------
EXTRAS = ("target", "prev_action")      # the RL state: [learned state, target (x, y), previous action]


def ddpg_config(prof: Ch05Profile):
    """Table 8.1's DDPG with the action entering the critic's second layer (Fig. 5.3), OU noise with dt = 1, learning
    after 20 batches of 64 (the public code), at the profile's networks and replay ratio."""
    from priorlib.agents.config import AgentConfig
    from priorlib.agents.nav_presets import CONTINUOUS_LEARNER, TABLE_8_1

    base = TABLE_8_1 if prof.ddpg == "table8.1" else CONTINUOUS_LEARNER
    return AgentConfig("ddpg", **{**base, "net_arch": tuple(prof.net_arch), "critic_action_layer": 1,
                                  "replay_ratio": prof.replay_ratio, "learning_starts": 20 * 64})


def rl_data(prof: Ch05Profile, map_name: str, seed: int):
    """A map's random trajectories for Fig. 5.6's representations: random starts and targets."""
    return random_trajectories(prof.rl_srl_steps, seed, map=map_name)


def learned_state(prof: Ch05Profile, method: str, map_name: str, seed: int):
    """(frozen encoder, shift, scale): ``method`` trained on the map's random trajectories; shift / scale are the
    mean and standard deviation of its states on those data (the DDPG sees the state standardised, as chapter 4's
    DQN does)."""
    from priorlib.srl import encode, train_srl
    from priorlib.srl.wrapper import standardisation

    data, (obs_space, act_space) = rl_data(prof, map_name, seed)
    cfg = srl_config(method, prof, seed, batch=min(prof.srl_batch, len(data)))
    model, _ = train_srl(data, obs_space, act_space, cfg)
    return (model.encoder, *standardisation(encode(model, data.obs)))


def rl_env(prof: Ch05Profile, agent: str, map_name: str, seed: int, n_envs: int, encoder: Any = None,
           shift: Any = None, scale: Any = None) -> Any:
    """``n_envs`` robots on the map seen as ``agent`` sees them: the frozen encoder's standardised state with the
    target and previous action scaled to [−1, 1], or the true pose, target and previous action scaled to [−1, 1]."""
    from priorlib.envs.vec import BatchedNavVecEnv, FlattenVecObs
    from priorlib.srl.wrapper import FrozenEncoderVecObs

    if agent == "true_pose":
        keys = ("pose",) + EXTRAS
        env = FlattenVecObs(BatchedNavVecEnv(n_envs, seed=seed, **{**TASK, "map": map_name, "camera": False,
                                                                    "obs_keys": keys}), keys=keys)
    else:
        venv = BatchedNavVecEnv(n_envs, seed=seed, **{**TASK, "map": map_name, "obs_keys": SENSORS + EXTRAS})
        env = FrozenEncoderVecObs(venv, encoder, extra_keys=EXTRAS, scale_extras=True, shift=shift, scale=scale)
    env.timeouts_terminal = True          # Eq. 5.6 pays a timeout like a crash: no bootstrapping through it
    return env


def eval_pairs(prof: Ch05Profile, map_name: str) -> list[dict[str, Any]]:
    """The fixed (start, target) pairs every agent of a map is tested on."""
    from priorlib.agents.nav_tasks import TEST_SEED, fixed_pairs

    return fixed_pairs("ch5_env1", prof.eval_pairs, seed=TEST_SEED, map=map_name)


#: Fig. 5.7's labelled target sequences (ours; the thesis's are only in its figure): from the map's start, around
#: Env-2's dividing wall and Env-3's central box; the robot is not reset between targets.
SEQUENCES: dict[str, tuple[tuple[float, float, float], tuple[tuple[float, float], ...]]] = {
    "ch4_env2": ((1.2, 1.0, np.pi / 2), ((1.2, 3.2), (3.7, 3.3), (4.0, 1.0), (1.5, 3.0), (1.2, 1.2))),
    "ch4_env3": ((0.7, 2.0, 0.0), ((3.3, 3.3), (3.3, 0.7), (0.7, 0.7), (0.7, 3.3), (3.3, 2.0))),
}
SEQUENCE_ATTEMPTS = 5
assert tuple(SEQUENCES) == SEQUENCE_MAPS
START_JITTER = (0.05, np.deg2rad(5.0))     # each attempt's start perturbed (m, rad), seeded


def single_env(agent: str, map_name: str, encoder: Any = None, shift: Any = None, scale: Any = None,
               backend: str = "2d", **kw: Any):
    """One robot on the map (in the 2-D world or the pybullet twin) seen exactly as ``agent``'s training robots see
    theirs (:func:`rl_env`); ``kw`` are further NavConfig knobs (a light schedule, a moving obstacle)."""
    import gymnasium as gym

    import priorlib.envs  # noqa: F401 - registers the ids
    from priorlib.envs.wrappers import FlattenObs
    from priorlib.srl.wrapper import FrozenEncoderObs

    env_id = "priorlib/NavContinuousBullet-v0" if backend == "pybullet" else "priorlib/NavContinuous-v0"
    if agent == "true_pose":
        keys = ("pose",) + EXTRAS
        env = gym.make(env_id, **{**TASK, "map": map_name, "camera": False, "obs_keys": keys, **kw})
        return FlattenObs(env, keys=keys, scale=True)
    env = gym.make(env_id, **{**TASK, "map": map_name, "obs_keys": SENSORS + EXTRAS, **kw})
    return FrozenEncoderObs(env, encoder, EXTRAS, shift, scale, scale_extras=True)


#: Chapter 5's transfer: ours trained in the profile's transfer map (the thesis's Env-4 in full) runs unchanged in
#: the pybullet twin, nominal, with the lights dimmed to 0.3 from 3 s to 8 s into the episode, and with a box
#: appearing across the path at 3 s (the 2-D world runs the first two as the control; it has no moving obstacles).
TRANSFER_MAP = "ch4_env4"
TRANSFER_MODES: dict[str, dict[str, Any]] = {
    "nominal": {}, "lights": {"light_schedule": ((30, 80, 0.3),)},
    "obstacle": {"moving_obstacle": True, "obstacle_on_path_at": 30}}


def transfer_runs(model: Any, prof: Ch05Profile, encoder: Any, shift: Any, scale: Any) -> dict[str, Any]:
    """Greedy runs of the transfer policy on ``prof.transfer_episodes`` fixed pairs of ``prof.transfer_map`` per
    backend and mode: outcome,
    steps and path of each."""
    pairs = eval_pairs(replace(prof, eval_pairs=prof.transfer_episodes), prof.transfer_map)
    out: dict[str, Any] = {}
    for backend in ("2d", "pybullet"):
        for mode, knobs in TRANSFER_MODES.items():
            if backend == "2d" and knobs.get("moving_obstacle"):
                continue
            env = single_env("ours", prof.transfer_map, encoder, shift, scale, backend=backend, **knobs)
            runs = []
            for p in pairs:
                obs, _ = env.reset(options=p)
                path, done, info, n = [env.unwrapped.pose[:2].copy()], False, {}, 0
                while not done:
                    action, _ = model.predict(obs, deterministic=True)
                    obs, _, term, trunc, info = env.step(action)
                    path.append(env.unwrapped.pose[:2].copy())
                    n, done = n + 1, term or trunc
                runs.append({"outcome": info.get("outcome", "truncated"), "steps": n, "path": np.asarray(path)})
            env.close()
            out[f"{backend}/{mode}"] = runs
    return out


def target_sequences(model: Any, map_name: str, seed: int, attempts: int, encoder: Any = None, shift: Any = None,
                     scale: Any = None) -> list[dict[str, Any]]:
    """Fig. 5.7: ``attempts`` runs of the policy through the map's target sequence, each from the start perturbed
    by a seeded :data:`START_JITTER`."""
    from priorlib.agents.training import follow_targets

    start, targets = SEQUENCES[map_name]
    rng = np.random.default_rng(seed)
    env = single_env("ours", map_name, encoder, shift, scale)
    runs = []
    for _ in range(attempts):
        d, a = rng.uniform(-1, 1, 2) * START_JITTER
        ang = rng.uniform(0, 2 * np.pi)
        s0 = (start[0] + d * np.cos(ang), start[1] + d * np.sin(ang), start[2] + a)
        runs.append(follow_targets(model, env, s0, list(targets)))
    env.close()
    return runs


@dataclass(frozen=True)
class RLUnit(Unit):
    """One DDPG agent of Fig. 5.6 on one map and seed."""

    agent: str
    map: str
    seed: int
    prof: Ch05Profile
    condition_fields = ("agent", "map")


def is_transfer_unit(spec: RLUnit) -> bool:
    """Whether this unit's policy is the one the profile transfers (ours, the transfer map, the first RL seed)."""
    p = spec.prof
    return p.transfer and (spec.agent, spec.map, spec.seed) == ("ours", p.transfer_map, p.rl_seeds[0])


def rl_run(spec: RLUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Pre-train the representation (frozen afterwards), train DDPG for ``rl_steps`` env steps, then test it
    greedily on the map's fixed pairs; per-episode outcomes over training."""
    from priorlib.agents.deep import make_agent
    from priorlib.agents.nav_tasks import greedy_on_pairs
    from priorlib.agents.training import EpisodeLogger, padded_paths

    prof = spec.prof
    th.set_num_threads(1)
    th.manual_seed(spec.seed)
    enc = (None, None, None) if spec.agent == "true_pose" else learned_state(prof, spec.agent, spec.map, spec.seed)
    env = rl_env(prof, spec.agent, spec.map, spec.seed, prof.n_envs, *enc)
    model = make_agent(ddpg_config(prof), env, seed=spec.seed)
    log = EpisodeLogger()
    model.learn(prof.rl_steps, callback=log)
    env.close()
    arr = log.arrays()
    pairs = eval_pairs(prof, spec.map)
    test_env = rl_env(prof, spec.agent, spec.map, spec.seed, len(pairs), *enc)
    test = greedy_on_pairs(model, test_env, pairs)
    test_env.close()
    outcomes = arr["outcomes"]
    last = outcomes[-max(1, len(outcomes) // 5):]
    metrics = {"agent": spec.agent, "map": spec.map, "seed": spec.seed, "env_steps": int(model.num_timesteps),
               "episodes": int(len(outcomes)), "success_ratio": float(np.mean(outcomes == 0)),
               "final_success_ratio": float(np.mean(last == 0)), "crash_ratio": float(np.mean(outcomes == 1)),
               "test_success": test["success"], "test_crashed": test["crashed_ratio"],
               "test_timeout": test["timeout_ratio"]}
    curves = {"episode_outcome": outcomes, "episode_return": arr["returns"], "episode_length": arr["lengths"],
              "episode_end_step": arr["end_steps"]}
    if is_transfer_unit(spec):                                 # the transfer policy: 2-D world and twin
        runs = transfer_runs(model, prof, *enc)
        metrics["transfer"] = {k: {o: sum(r["outcome"] == o for r in rs) for o in ("reached", "crashed", "timeout")}
                               | {"runs": len(rs)} for k, rs in runs.items()}
        for k, rs in runs.items():
            curves[f"path_{k.replace('/', '_')}"] = padded_paths(rs)
    if spec.agent == "ours" and spec.map in SEQUENCES:         # Fig. 5.7: the trained policy through the sequence
        runs = target_sequences(model, spec.map, spec.seed, SEQUENCE_ATTEMPTS, *enc)
        metrics["sequence"] = {"reached": [r["reached"] for r in runs], "completed": [r["completed"] for r in runs],
                               "outcomes": [r["outcomes"] for r in runs], "targets": len(SEQUENCES[spec.map][1])}
        curves["sequence_paths"] = padded_paths(runs)
    return metrics, curves


def _rl_params(prof: Ch05Profile) -> dict[str, Any]:
    return {"task": TASK, "ddpg": ddpg_config(prof).record(), "n_envs": prof.n_envs, "steps": prof.rl_steps,
            "srl": {"steps": prof.rl_srl_steps, "epochs": prof.srl_epochs, "ae_epochs": prof.ae_epochs,
                    "ou": {"theta": OU_THETA, "sigma": OU_SIGMA}}, "eval_pairs": prof.eval_pairs,
            "sequences": {m: SEQUENCES[m] for m in sequence_maps(prof)},
            "transfer": {"map": prof.transfer_map, "episodes": prof.transfer_episodes, "modes": TRANSFER_MODES}
            if prof.transfer else None}


def sequence_maps(prof: Ch05Profile) -> list[str]:
    """The maps where ours' policy follows Fig. 5.7's sequence: those of rl_maps (when ours is one of its agents) and
    the profile's sequence_maps."""
    return [m for m in SEQUENCES if (m in prof.rl_maps and "ours" in prof.rl_agents) or m in prof.sequence_maps]


def seeds_on(prof: Ch05Profile, map_name: str) -> tuple[int, ...]:
    """The RL seeds an agent runs on ``map_name``: every RL seed on rl_maps, the first elsewhere (Fig. 5.7's
    ours-only maps, the transfer map)."""
    return tuple(prof.rl_seeds) if map_name in prof.rl_maps else (prof.rl_seeds[0],)


def trained_maps(prof: Ch05Profile) -> list[str]:
    """The maps any agent trains on: rl_maps, then Fig. 5.7's other maps (ours alone)."""
    return list(prof.rl_maps) + [m for m in sequence_maps(prof) if m not in prof.rl_maps]


def agent_maps(prof: Ch05Profile) -> list[tuple[str, str]]:
    """Every (agent, map) that trains: each agent on each of rl_maps, then ours on Fig. 5.7's other maps."""
    return [(a, m) for a in prof.rl_agents for m in prof.rl_maps] + \
        [("ours", m) for m in trained_maps(prof) if m not in prof.rl_maps]


def rl_units(prof: Ch05Profile) -> list[RLUnit]:
    """Every (agent, map, seed) DDPG run, the costliest first (the AE's 200 epochs, then the camera agents)."""
    cost = {"ae": 3.0, "true_pose": 0.5}
    units = [RLUnit(a, m, s, prof) for a, m in agent_maps(prof) for s in seeds_on(prof, m)]
    if prof.transfer and prof.transfer_map not in prof.rl_maps:
        units.append(RLUnit("ours", prof.transfer_map, prof.rl_seeds[0], prof))
    return sorted(units, key=lambda u: -cost.get(u.agent, 1.0))


def run_rl(store: ResultStore, prof: Ch05Profile) -> ExperimentRecord:
    """Fig. 5.6: every agent on every map and seed."""
    rec = store.experiment("rl", _rl_params(prof), seeds=list(prof.rl_seeds))
    store.run_units_parallel(rec, rl_units(prof), rl_run)
    rec.finish({condition(a, m): {k: rec.mean_over_seeds(condition(a, m), k)
                                  for k in ("final_success_ratio", "test_success", "crash_ratio")}
                for a, m in agent_maps(prof)})
    return rec


@dataclass(frozen=True)
class RandomUnit(Unit):
    """The random policy on one map's fixed test pairs."""

    map: str
    seed: int
    prof: Ch05Profile
    condition_fields = ("map",)


def random_run(spec: RandomUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    from priorlib.agents.nav_tasks import greedy_on_pairs
    from priorlib.agents.training import RandomPolicy

    pairs = eval_pairs(spec.prof, spec.map)
    env = rl_env(spec.prof, "true_pose", spec.map, spec.seed, len(pairs))
    res = greedy_on_pairs(RandomPolicy(env.action_space, spec.seed, n=len(pairs)), env, pairs)
    env.close()
    return {"map": spec.map, "seed": spec.seed, "test_success": res["success"],
            "test_crashed": res["crashed_ratio"]}, {}


def run_random(store: ResultStore, prof: Ch05Profile) -> ExperimentRecord:
    rec = store.experiment("random_policy", {"task": TASK, "eval_pairs": prof.eval_pairs},
                           seeds=list(prof.rl_seeds))
    maps = trained_maps(prof)
    store.run_units(rec, [RandomUnit(m, s, prof) for m in maps for s in seeds_on(prof, m)], random_run)
    rec.finish({m: {"test_success": rec.mean_over_seeds(m, "test_success")} for m in maps})
    return rec


# ---- claims: rules written before the first default run ---------------------------------------------------
COLLAPSE = 1e-8
LEARN_MARGIN = 0.2      # an agent "learned" when its greedy test success beats the random policy's by this
CLOSE_TO_POSE = 0.1     # "close to the true pose": final success within this of the true-pose agent's

CLAIM_RULES = {r.id: r for r in (
    ClaimRule("5.setup", "setup", "camera 32x24x3, LiDAR 40 points / 360°; reward 5.6; priors 5.1–5.4 with weights 1, "
              "1, 1, 2 and L2 1; state dimension 5; SRL 20 epochs on random trajectories (AE: 20-D, 200 epochs); RL "
              "state [learned state, target (x, y), previous action]; actor / critic 3 × 512", "setup",
              "every prior loss equals its hand-computed value; the weights, reward, sensors, state sizes, epochs and "
              "RL state are the thesis's; the networks are 3 × 512 and the DDPG Table 8.1's in full (a smaller network or "
              "other DDPG settings at default are stated deviations: partial)"),
    ClaimRule("5.table5.1", "result", "Env-1: ours has the highest mean GTC and the lowest mean LRE, and the third "
              "best KNN (Table 5.1)", {m: dict(zip(("GTC", "KNN", "LRE"), v)) for m, v in THESIS_TABLE_5_1.items()},
              "on the held-out states against the true (x, y), mean over seeds: (a) ours' mean GTC above every "
              "baseline run ([63] adapted, [12], AE); (b) ours' mean LRE below every baseline's; reproduced if both, "
              "partial if one; the KNN order is reported, not judged; [83] not run",
              precondition="every representation varies on the held-out data (a collapsed state scores nothing)"),
    ClaimRule("5.fig5.6", "result", "success ratio over training in Env-1..3: ours above all baselines, close to (or "
              "above) the true-pose agent (Fig. 5.6)", "ours above every baseline; about the true pose",
              "per map run: ours' final training success ratio (last 20 % of its episodes, mean over seeds) >= every "
              "learned-state baseline's ([63] adapted, [12], AE); reproduced if it holds on every map run, partial on "
              "some (and when Env-2 / Env-3 were not run); 'close to the true pose' (within 0.1) is reported, not "
              "judged",
              precondition=f"on each map, at least one learned-state agent learned (greedy test success beats the "
                           f"random policy's by {LEARN_MARGIN}): with none, there is no order to judge"),
    ClaimRule("5.fig5.7", "result", "the trained agent reaches a labelled sequence of targets in Env-2 and Env-3 "
              "without collisions (Fig. 5.7)", "every target of the sequence reached, no collision",
              "ours' policy trained in each map follows that map's fixed sequence of targets from 5 seeded starts "
              "(follow_targets: no reset of the robot between targets); reproduced if >= 4 of 5 reach the whole "
              "sequence without a collision in both maps, partial if in one",
              precondition="the map's ours agent learned (greedy test success beats random by 0.2)"),
    ClaimRule("5.transfer", "result", "transfer to the 'real' robot works with lighting changes and a suddenly "
              "appearing moving obstacle", "robust transfer (video only)",
              "ours' Env-4 policy in the pybullet twin, 20 seeded episodes each: nominal, lights dimmed to 0.3 mid-"
              "episode and back, and a box appearing across the path (obstacle_on_path_at); reproduced if the success "
              "under each disturbance is >= 70 % of the nominal success, partial if under one (and at best partial "
              "when the profile's policy trains in another map than Env-4)",
              precondition="the nominal twin success is >= 0.5 (a policy that does not transfer has nothing to "
                           "disturb)"),
)}


def _per_seed(rec: Any, method: str, key: str, seeds: Any) -> np.ndarray:
    return np.array([rec.metrics(UnitKey(method, s))[key] for s in seeds], dtype=float)


def claim_table5_1(rec: Any, prof: Ch05Profile, evidence: str) -> Any:
    rule = CLAIM_RULES["5.table5.1"]
    base = [m for m in prof.methods if m != "ours"]
    mean = {m: {k: float(np.mean(_per_seed(rec, m, k, prof.seeds))) for k in TABLE_METRICS} for m in prof.methods}
    pre = {}
    for m in prof.methods:
        v = _per_seed(rec, m, "total_variance", prof.seeds)
        pre[f"{m}: held-out states vary (smallest total variance {v.min():.3g} > {COLLAPSE:g})"] = v.min() > COLLAPSE
    checks = {}
    if base:
        best_gtc = max(base, key=lambda m: mean[m]["gtc_xy"])
        best_lre = min(base, key=lambda m: mean[m]["lre_xy"])
        checks[f"ours' GTC {mean['ours']['gtc_xy']:.3f} > best baseline's ({best_gtc}: "
               f"{mean[best_gtc]['gtc_xy']:.3f})"] = mean["ours"]["gtc_xy"] > mean[best_gtc]["gtc_xy"]
        checks[f"ours' LRE {mean['ours']['lre_xy']:.3f} m² < best baseline's ({best_lre}: "
               f"{mean[best_lre]['lre_xy']:.3f} m²)"] = mean["ours"]["lre_xy"] < mean[best_lre]["lre_xy"]
    knn_order = sorted(prof.methods, key=lambda m: mean[m]["knn_mse_xy"])
    ours = {"mean over seeds": mean, "KNN order (best first)": knn_order,
            "per seed": {m: {k: _per_seed(rec, m, k, prof.seeds).tolist() for k in TABLE_METRICS} for m in prof.methods}}
    untested = ["[83]: its priors are not in the thesis"] + [f"{m}: not run at this profile"
                                                            for m in METHODS if m not in prof.methods]
    return rule.judge(ours, checks, evidence, prof.name, prof.seeds, preconditions=pre, untested=untested)


def table_5_1_text(rec: Any, prof: Ch05Profile) -> str:
    """Table 5.1, ours (mean [95 % CI] over seeds) beside the thesis's single numbers."""
    from priorlib.report.text import text_table
    from priorlib.stats import aggregate

    rows = []
    for m in list(prof.methods) + ["priors83"]:
        thesis = THESIS_TABLE_5_1[m]
        if m in prof.methods:
            ours = [str(aggregate(_per_seed(rec, m, k, prof.seeds), "mean")) for k in ("gtc_xy", "knn_mse_xy", "lre_xy")]
        else:
            ours = ["not run"] * 3
        rows.append((LABELS[m], f"{thesis[0]:.4f}", ours[0], f"{thesis[1]:.4f}", ours[1], f"{thesis[2]:.4f}", ours[2]))
    return text_table(("approach", "GTC thesis", "GTC ours ↑", "KNN thesis", f"KNN-MSE ours (k={prof.knn_k}, m²) ↓",
                       "LRE thesis", "LRE ours (m²) ↓"), rows) + \
        f"\nours: mean [95 % Student-t CI] over {len(prof.seeds)} seeds, held-out states vs the true (x, y); the " \
        "thesis's rooms and simulator differ, so compare orderings, not magnitudes"


def learned_on(rl: Any, rnd: Any, agent: str, map_name: str, seeds: Any) -> tuple[bool, str]:
    """Whether ``agent`` learned ``map_name``: its greedy test success (mean over seeds) beats the random policy's by
    :data:`LEARN_MARGIN`."""
    ours = float(np.mean([rl.metrics(UnitKey(condition(agent, map_name), s))["test_success"] for s in seeds]))
    bar = float(np.mean([rnd.metrics(UnitKey(map_name, s))["test_success"] for s in seeds]))
    return ours >= bar + LEARN_MARGIN, f"{agent} in {map_name}: test success {ours:.2f} vs random {bar:.2f} + {LEARN_MARGIN}"


def claim_fig5_6(rl: Any, rnd: Any, prof: Ch05Profile, evidence: str) -> Any:
    rule = CLAIM_RULES["5.fig5.6"]
    seeds = prof.rl_seeds
    final = {a: {m: float(np.mean([rl.metrics(UnitKey(condition(a, m), s))["final_success_ratio"] for s in seeds]))
                 for m in prof.rl_maps} for a in prof.rl_agents}
    pre, checks = {}, {}
    for m in prof.rl_maps:
        ok = [learned_on(rl, rnd, a, m, seeds) for a in prof.rl_agents if a != "true_pose"]
        pre[" or ".join(w for _, w in ok)] = any(o for o, _ in ok)
        base = [a for a in prof.rl_agents if a not in ("ours", "true_pose")]
        if base:                # one check per map, as the rule reads: ours at or above every baseline there
            others = ", ".join(f"{a} {final[a][m]:.2f}" for a in base)
            checks[f"{m}: ours {final['ours'][m]:.2f} >= every baseline ({others})"] = \
                all(final["ours"][m] >= final[a][m] for a in base)
    close = {m: abs(final["ours"][m] - final["true_pose"][m]) <= CLOSE_TO_POSE
             for m in prof.rl_maps} if "true_pose" in prof.rl_agents else {}
    ours = {"final success ratio (mean over seeds)": final, "within 0.1 of the true pose": close,
            "greedy test success": {a: {m: float(np.mean([rl.metrics(UnitKey(condition(a, m), s))["test_success"]
                                                          for s in seeds])) for m in prof.rl_maps}
                                    for a in prof.rl_agents}}
    untested = [f"{m}: not run at this profile" for m in RL_MAPS if m not in prof.rl_maps] + \
        [f"{a}: not run at this profile" for a in RL_AGENTS if a not in prof.rl_agents] + \
        ["[83]: its priors are not in the thesis"]
    return rule.judge(ours, checks, evidence, prof.name, seeds, preconditions=pre, untested=untested)


def claim_fig5_7(rl: Any, rnd: Any, prof: Ch05Profile, evidence: str) -> Any:
    rule = CLAIM_RULES["5.fig5.7"]
    seed = prof.rl_seeds[0]
    maps = sequence_maps(prof)
    pre, checks, ours = {}, {}, {}
    need = int(np.ceil(0.8 * SEQUENCE_ATTEMPTS))
    for m in maps:
        ok, why = learned_on(rl, rnd, "ours", m, seeds_on(prof, m))
        pre[why] = ok
        seq = rl.metrics(UnitKey(condition("ours", m), seed))["sequence"]
        whole = sum(seq["completed"])
        checks[f"{m}: {whole} of {SEQUENCE_ATTEMPTS} attempts reach all {seq['targets']} targets (>= {need})"] = \
            whole >= need
        ours[m] = seq
    if not maps:
        pre["ours trained in Env-2 / Env-3 at this profile (its sequence maps)"] = False
    untested = [f"{m}: not run at this profile" for m in SEQUENCES if m not in maps]
    return rule.judge(ours, checks, evidence, prof.name, [seed], preconditions=pre, untested=untested)


def claim_transfer(rl: Any, prof: Ch05Profile, evidence: str) -> Any:
    rule = CLAIM_RULES["5.transfer"]
    seed = prof.rl_seeds[0]
    if not prof.transfer:
        return rule.judge("not run", {}, evidence, prof.name, [], preconditions={"the transfer unit ran": False})
    tr = rl.metrics(UnitKey(condition("ours", prof.transfer_map), seed))["transfer"]
    share = {k: v["reached"] / v["runs"] for k, v in tr.items()}
    nominal = share["pybullet/nominal"]
    pre = {f"twin nominal success {nominal:.2f} >= 0.5": nominal >= 0.5}
    checks = {f"twin, {mode}: success {share[f'pybullet/{mode}']:.2f} >= 0.7 × nominal ({0.7 * nominal:.2f})":
              share[f"pybullet/{mode}"] >= 0.7 * nominal for mode in ("lights", "obstacle")}
    untested = [] if prof.transfer_map == TRANSFER_MAP else \
        [f"the thesis's Env-4 policy: this profile's is trained in {prof.transfer_map} and run in its twin"]
    return rule.judge({"success share": share, "counts": tr, "seed": seed, "map": prof.transfer_map}, checks,
                      evidence, prof.name, [seed], preconditions=pre, untested=untested)


def setup_checks(prof: Ch05Profile) -> dict[str, bool]:
    """The 5.setup row: Eqs 5.1–5.4 on a hand-computed batch, the weights, the RL state, the sensors, the networks."""
    from priorlib.envs.task import NavConfig
    from priorlib.rewards.navigation import RewardInputs, make_reward
    from priorlib.srl import losses as L

    s = th.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0]])
    s2 = th.tensor([[0.0, 1.0], [1.0, 2.0], [0.0, 2.0]])
    a = th.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 0.5]])
    pairs = th.tensor([[0, 1], [1, 2]])
    k = np.exp(-np.array([1.0, 1.25]))                     # β = 1
    cfg = NavConfig.from_kwargs(**TASK)
    f = np.array([False])
    inp = RewardInputs(d=np.array([2.0]), d_prev=np.array([2.1]), heading=np.array([0.5]),
                       min_range=np.array([np.inf]), reached=f, crashed=f, timeout=f)
    ours = srl_config("ours", prof, 0)
    ddpg = ddpg_config(prof)
    full = ddpg_config(PROFILES["full"])
    return {
        "temporal coherence (5.1) = (1 + 4 e^-4) / 3 at α = 2": bool(np.isclose(
            float(L.kernel_temporal_coherence(s, s2, a, 2.0)), (1 + 4 * np.exp(-4)) / 3)),
        "proportionality (5.2) = (e^-1 + 4 e^-1.25) / 2 at β = 1": bool(np.isclose(
            float(L.kernel_proportionality(s, s2, a, pairs, 1.0)), (k[0] + 4 * k[1]) / 2)),
        "repeatability (5.3) = (e^-1 e^-1 + 4 e^-5 e^-1.25) / 2": bool(np.isclose(
            float(L.kernel_repeatability(s, s2, a, pairs, 1.0)), (np.exp(-1) * k[0] + 4 * np.exp(-5) * k[1]) / 2)),
        "causality (5.4) = (e^-1 e^-1 + e^-5 e^-1.25) / 2": bool(np.isclose(
            float(L.kernel_causality(s, a, pairs, 1.0)), (np.exp(-1) * k[0] + np.exp(-5) * k[1]) / 2)),
        "weights 1, 1, 1, 2 and L2 1 (x 1e-3)": ours.loss_weights == {"temporal": 1.0, "proportionality": 1.0,
                                                                   "repeatability": 1.0, "causality": 2.0}
        and ours.l2 == 1e-3,
        "reward 5.6 = −ζ (d_t − d_t−1), ζ = 10": bool(np.isclose(make_reward(REWARD).shaping(inp)[0], 1.0)),
        "camera 32 × 24 × 3, LiDAR 40 beams over 360°": (cfg.camera_width, cfg.camera_height, cfg.lidar_beams,
                                                         cfg.lidar_fov_deg) == (32, 24, 40, 360.0),
        "state dimension 5 (AE 20); SRL 20 epochs (AE 200) in full": ours.state_dim == 5 and (
            PROFILES["full"].srl_epochs, PROFILES["full"].ae_dim, PROFILES["full"].ae_epochs) == (20, 20, 200),
        "RL state = [learned state, target (x, y), previous action] (9-D)": STATE_DIM + 2 + 2 == 9
        and EXTRAS == ("target", "prev_action"),
        "actor / critic 3 × 512 in full, the action at the critic's second layer": full.net_arch == (512, 512, 512)
        and full.critic_action_layer == ddpg.critic_action_layer == 1,
    }


def claim_setup(prof: Ch05Profile) -> Any:
    checks = setup_checks(prof)
    deviation = [] if tuple(prof.net_arch) == (512, 512, 512) else \
        [f"actor / critic {'-'.join(map(str, prof.net_arch))} at this profile instead of 3 × 512"]
    if (prof.srl_epochs, prof.ae_epochs) != (20, 200):
        deviation.append(f"SRL {prof.srl_epochs} epochs, the AE {prof.ae_epochs}, instead of 20 and 200")
    if prof.ddpg != "table8.1":
        deviation.append("DDPG with the learning presets' settings (τ 0.005, batch 256, Gaussian noise, one learning "
                         "rate, no critic L2) instead of Table 8.1's, which did not learn the task in 60k steps")
    return CLAIM_RULES["5.setup"].judge({"checks": checks, "networks": list(prof.net_arch)}, checks,
                                        "priorlib/experiments/ch05.py (setup_checks)", prof.name, prof.seeds,
                                        untested=deviation)


def evaluate_claims(store: Any, prof: Ch05Profile, table: Any, rl: Any, rnd: Any, evidence: dict[str, str]) -> list:
    """The chapter's five claims, into ``claims.json``."""
    claims = [claim_setup(prof), claim_table5_1(table, prof, evidence["table5.1"]),
              claim_fig5_6(rl, rnd, prof, evidence["fig5.6"]), claim_fig5_7(rl, rnd, prof, evidence["fig5.7"]),
              claim_transfer(rl, prof, evidence["transfer"])]
    store.write_claims(claims)
    return claims


FIGURE_NAMES = {"fig5.5": "fig5.5_learned_states_pca.png", "fig5.6": "fig5.6_success_over_training.png",
                "fig5.7": "fig5.7_target_sequences.png", "transfer": "fig5.transfer_twin.png"}
FIGURE_SOURCES = {"fig5.5": ("table5.1",), "fig5.6": ("rl",), "fig5.7": ("rl",), "transfer": ("rl",)}


def rl_text(rl: Any, rnd: Any, prof: Ch05Profile) -> str:
    """Per agent and map: seeds, episodes, final training success, crash ratio over training, greedy test success
    (mean over seeds), and the random policy's test success on the same pairs."""
    from priorlib.report.text import text_table

    rows = []
    maps = trained_maps(prof)
    for a, m in sorted(agent_maps(prof), key=lambda p: maps.index(p[1])):      # map by map, agents in order
        seeds = seeds_on(prof, m)
        bar = float(np.mean([rnd.metrics(UnitKey(m, s))["test_success"] for s in seeds]))
        ms = [rl.metrics(UnitKey(condition(a, m), s)) for s in seeds]
        rows.append((m, a, len(ms), int(np.mean([x["episodes"] for x in ms])),
                     float(np.mean([x["final_success_ratio"] for x in ms])),
                     float(np.mean([x["crash_ratio"] for x in ms])), float(np.mean([x["test_success"] for x in ms])),
                     bar))
    return text_table(("map", "agent", "seeds", "episodes", "success, last 20 %", "crash ratio", "test success",
                       "random policy"), rows, ("", "", "d", "d", ".3f", ".3f", ".3f", ".3f"))
