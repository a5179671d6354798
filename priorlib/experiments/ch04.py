"""Chapter 4 experiments: reward-shaped robotics priors, the State-Net learned online, and DQN on camera + LiDAR.

The chapter's choices the thesis leaves open are fixed here, before any result was seen (reproduction spec
``ch04_ch05.md`` §1.5, its recommended values unless said):

* the task: Env-1 (4 m × 4 m), TurtleBot3, three discrete commands (forward 0.26 m/s, turn ±1.82 rad/s in
  place), a 32×24 camera (60°) and a 40-beam 360° LiDAR, the fixed start of the map and its target 1
  (3.3, 0.7): 2.6 m away, 45° to the right of the start heading; the target is not drawn (it is given to the
  learner only through the reward); 400 steps per episode;
* reward Eq. 4.6 with η1 = 0.18 (the public code's distance multiplier), r_reached = +50, r_crashed = −50,
  d_min = 0.3 m; Eq. 4.7 (Fig. 4.9 only) with η2 = 0.5;
* priors Eq. 4.5 with weights (3, 15, 15, 15) and L2 weight decay 3e-3 (ω5 = 3 × 1e-3); pairs by reward:
  |Δr_t1 − Δr_t2| < 0.05 ("∼") and |r_t1 − r_t2| > 0.5 ("≠"); the original priors of [63] pair equal actions
  (causality also |r| difference > 0.5), weights (1, 1, 5, 5) as in Jonschkowski & Brock's code;
* State-Net of Fig. 4.2 (a CNN for the camera, a 1-D convolution for the LiDAR, an n-dim prediction each, a
  dense mixing layer), n = 10; random initial weights; retrained at episodes 200 and 400 on the latest 30 000
  transitions, 4 epochs, lr 1e-3, batch 256; the replay buffer re-encoded after each update;
* DQN: Q-network 64-64, Adam 1e-3, γ 0.99, batch 64, buffer 50 000, learning from 1000 steps, target network
  copied every 1000 steps, ε = 0.1 constant over training.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import torch as th

from priorlib.experiments.ch04_profile import CONDITIONS, Ch04Profile, PROFILES, make_profile  # noqa: F401
from priorlib.report.store import Unit

CHAPTER = "ch04"

#: Eq. 4.6 with the spec's constants; Eq. 4.7's variant for Fig. 4.9.
REWARD_DISTANCE = dict(name="distance_exp", eta=0.18, r_reached=50.0, r_crashed=-50.0)
REWARD_ORIENTATION = dict(name="orientation_exp", eta=0.5, r_reached=50.0, r_crashed=-50.0)
TARGET_ID = 1
SENSORS = ("camera", "lidar")

#: The navigation task of every RL condition (Env-1 unless the condition says otherwise).
TASK = dict(map="ch4_env1", robot="turtlebot3_waffle_pi", actions="discrete3", camera=True, lidar_beams=40,
            visible_target=False, map_starts=True, map_target_ids=(TARGET_ID,), d_min=0.3,
            obs_keys=("camera", "lidar", "pose", "target"), reward=REWARD_DISTANCE)

#: Eq. 4.5's weights (ω1..ω4; ω5 is the weight decay) and [63]'s, as the trainer names the terms.
NEW_PRIORS = {"temporal": 3.0, "proportionality": 15.0, "causality": 15.0, "repeatability": 15.0}
ORIGINAL_PRIORS = {"temporal": 1.0, "causality": 1.0, "proportionality": 5.0, "repeatability": 5.0}
L2 = 3e-3
STATE_DIM = 10


@dataclass(frozen=True)
class Condition:
    """One RL condition: what the DQN sees (``kind``: the online State-Net, the true pose, or raw sensors end to
    end), which sensors, which priors and state size, and the map."""

    name: str
    kind: str = "srl"
    sensors: tuple[str, ...] = SENSORS
    priors: str = "new"
    state_dim: int = STATE_DIM
    map: str = "ch4_env1"


CONDITION_SPECS: dict[str, Condition] = {c.name: c for c in (
    Condition("srl_fusion"),
    Condition("srl_camera", sensors=("camera",)),
    Condition("srl_lidar", sensors=("lidar",)),
    Condition("srl_original", priors="original"),
    *(Condition(f"srl_dim{n}", state_dim=n) for n in (2, 3, 5, 20, 100)),
    Condition("true_pose", kind="pose"),
    Condition("end_to_end", kind="end_to_end"),
    Condition("transfer_env4", map="ch4_env4"),
)}
assert set(CONDITION_SPECS) == set(CONDITIONS)


def task_kwargs(prof: Ch04Profile, map_name: str = "ch4_env1", **overrides: Any) -> dict[str, Any]:
    """NavConfig keywords of the chapter's task on ``map_name`` (target 1 of the map, its fixed start)."""
    return {**TASK, "map": map_name, "max_steps": prof.max_steps, **overrides}


def dqn_config(prof: Ch04Profile, condition: Condition):
    """The chapter's DQN (spec §1.5 item 10) at the profile's replay ratio; end to end, the State-Net is its
    feature extractor."""
    from priorlib.agents.config import AgentConfig
    kw: dict[str, Any] = {}
    if condition.kind == "end_to_end":
        kw = dict(features_extractor="state_net", features_kwargs={"state_dim": condition.state_dim,
                                                                    "obs_keys": condition.sensors})
    return AgentConfig("dqn", net_arch=(64, 64), learning_rate=1e-3, gamma=0.99, batch_size=64, buffer_size=50_000,
                       learning_starts=1000, target_update_interval=1000, replay_ratio=prof.replay_ratio,
                       exploration_fraction=1e-6, exploration_final_eps=0.1,
                       extra={"exploration_initial_eps": 0.1}, **kw)


def srl_config(condition: Condition, epochs: int, seed: int, reward_keys: tuple[str, ...] = (), batch: int = 256):
    """The State-Net's SRL objective: the new reward-shaped priors or the original ones."""
    from priorlib.srl import SRLConfig
    weights = NEW_PRIORS if condition.priors == "new" else ORIGINAL_PRIORS
    return SRLConfig(method="reward_priors" if condition.priors == "new" else "priors", weights=dict(weights),
                     pairing="reward" if condition.priors == "new" else "action", reward_difference=0.5,
                     state_dim=condition.state_dim, obs_keys=condition.sensors, passthrough_keys=reward_keys,
                     epochs=epochs, batch_size=batch, learning_rate=1e-3, l2=L2, seed=seed)


@dataclass(frozen=True)
class RLUnit(Unit):
    """One DQN run of a condition and seed."""

    condition: str
    seed: int
    episodes: int
    condition_fields = ("condition",)


def build_learner(prof: Ch04Profile, condition: Condition, seed: int) -> tuple[Any, Any, list[Any]]:
    """(model, env, extra callbacks) of one condition: the online State-Net wrapper and its callback, the true
    pose flattened, or the raw Dict observation for the end-to-end State-Net."""
    from priorlib.agents.deep import make_agent
    from priorlib.envs.vec import BatchedNavVecEnv, FlattenVecObs
    from priorlib.srl.encoders import make_encoder
    from priorlib.srl.online import OnlineEncoderVecObs, OnlineStateNet

    th.manual_seed(seed)
    venv = BatchedNavVecEnv(prof.n_envs, seed=seed, **task_kwargs(prof, condition.map))
    callbacks: list[Any] = []
    if condition.kind == "srl":
        enc = make_encoder(venv.observation_space, condition.sensors, condition.state_dim)
        env = OnlineEncoderVecObs(venv, enc)
        callbacks.append(OnlineStateNet(env, srl_config(condition, prof.srl_epochs, seed, batch=prof.srl_batch), prof.srl_update_episodes,
                                        prof.srl_memory))
    elif condition.kind == "pose":
        env = FlattenVecObs(venv, keys=("pose",))
    else:
        env = venv                      # Dict observations; the State-Net extractor reads the sensors
    model = make_agent(dqn_config(prof, condition), env, seed=seed)
    return model, env, callbacks


def rl_run(spec: RLUnit, prof: Ch04Profile) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Train one condition for ``spec.episodes`` episodes; per-episode returns, lengths and outcomes."""
    from priorlib.agents.training import EpisodeLogger, StopAfterEpisodes

    th.set_num_threads(1)
    cond = CONDITION_SPECS[spec.condition]
    model, env, callbacks = build_learner(prof, cond, spec.seed)
    log = EpisodeLogger()
    max_steps = spec.episodes * prof.max_steps + prof.n_envs
    model.learn(max_steps, callback=[log, *callbacks, StopAfterEpisodes(spec.episodes)])
    arr = log.arrays()
    online = callbacks[0].updates if callbacks else []
    outcomes = arr["outcomes"][: spec.episodes]
    metrics = {"condition": spec.condition, "seed": spec.seed, "episodes": int(len(outcomes)),
               "env_steps": int(model.num_timesteps), "srl_updates": online,
               "crash_ratio": float(np.mean(outcomes == 1)), "success_ratio": float(np.mean(outcomes == 0)),
               "final_success_ratio": float(np.mean(outcomes[-200:] == 0))}
    curves = {"episode_return": arr["returns"][: spec.episodes], "episode_outcome": outcomes,
              "episode_length": arr["lengths"][: spec.episodes],
              "episode_end_step": arr["end_steps"][: spec.episodes]}
    if cond.map == "ch4_env4":                  # the transfer policy: the same runs in the 2-D world and the twin
        for backend in ("2d", "pybullet"):
            runs = transfer_runs(model, env.encoder, prof, spec.seed, backend)
            metrics[f"transfer_{backend}"] = transfer_summary(runs)
            for mode, rs in runs.items():
                curves[f"path_{backend}_{mode}"] = padded_paths(rs)
    env.close()
    return metrics, curves


# ---- the learned state itself: Tables 4.1 / 4.2, Figs 4.9 / 4.10 ------------------------------------------
ANALYSIS_MAPS = ("ch4_env1", "ch4_env2", "ch4_env3", "ch4_env4", "ch4_env5")
TWO_TARGETS = (1, 2)


@dataclass(frozen=True)
class AnalysisUnit(Unit):
    """One State-Net trained on random-exploration data and analysed on a held-out fifth: ``case`` is 'pca' (a map
    of Table 4.1; Env-1 also gives Table 4.2 and Fig. 4.9a/b), 'orientation' (Eq. 4.7's reward, Fig. 4.9c/d) or
    'two_targets' (Fig. 4.10)."""

    case: str
    map: str
    seed: int
    condition_fields = ("case", "map")


def heading_error(states: np.ndarray, target: np.ndarray) -> np.ndarray:
    """|bearing to the target − heading| in [0, π] for true states (x, y, θ, …)."""
    bearing = np.arctan2(target[..., 1] - states[:, 1], target[..., 0] - states[:, 0])
    return np.abs((bearing - states[:, 2] + np.pi) % (2 * np.pi) - np.pi)


def analysis_data(prof: Ch04Profile, unit: AnalysisUnit):
    """Random-exploration transitions for one analysis unit: random starts (the fixed start would leave most of
    the room unseen), the map's target 1 (targets 1 and 2, drawn per episode, for 'two_targets'), the reward of
    the case; and each transition's target."""
    import gymnasium as gym

    import priorlib.envs  # noqa: F401 - registers the ids
    from priorlib.srl import collect_random

    ids = TWO_TARGETS if unit.case == "two_targets" else (TARGET_ID,)
    reward = REWARD_ORIENTATION if unit.case == "orientation" else REWARD_DISTANCE
    env = gym.make("priorlib/NavDiscrete-v0", **task_kwargs(prof, unit.map, map_starts=False, map_target_ids=ids,
                                                           reward=reward))
    data = collect_random(env, prof.analysis_steps, seed=unit.seed)
    targets = np.asarray(data.obs["target"], dtype=float)
    env.close()
    return data, targets, env.observation_space, env.action_space


def analysis_run(spec: AnalysisUnit, prof: Ch04Profile) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Train the State-Net (new priors, n = 10) on 80 % of the data (transitions kept in time order, so reward
    changes stay inside episodes: a removed transition ends its sequence there); PCA, correlations, KNN-MSE and
    t-SNE of the held-out 20 %, drawn at random from the whole run."""
    from priorlib.srl import correlation_table, encode, knn_mse, pca_summary, principal_components, train_srl
    from priorlib.srl import tsne_embedding

    th.set_num_threads(1)
    th.manual_seed(spec.seed)
    data, targets, obs_space, act_space = analysis_data(prof, spec)
    n_test = max(20, len(data) // 5)
    order = np.random.default_rng(spec.seed).permutation(len(data))   # held-out transitions from every episode
    train_idx, test_idx = np.sort(order[n_test:]), np.sort(order[:n_test])
    passthrough = ("target",) if spec.case == "two_targets" else ()
    cfg = srl_config(Condition("analysis"), prof.analysis_epochs, spec.seed, reward_keys=passthrough,
                     batch=min(prof.srl_batch, len(train_idx)))
    train = data.subset(train_idx)
    train.dones = train.dones | np.append(np.diff(train_idx) != 1, True)   # Δr never skips a held-out step
    model, history = train_srl(train, obs_space, act_space, cfg)
    test = data.subset(test_idx)
    s = encode(model, test.obs)
    states, tgt = test.states, targets[test_idx]
    props = {"x": states[:, 0], "y": states[:, 1], "orientation": states[:, 2], "distance": states[:, 3]}
    heading = heading_error(states, tgt)
    pca = pca_summary(s)
    pcs = principal_components(s, 4)
    z = lambda v: (v - v.mean()) / max(v.std(), 1e-12)  # noqa: E731 - knn error in units of the property's std
    metrics = {"case": spec.case, "map": spec.map, "seed": spec.seed, "transitions": len(data),
               "uncorrelated_components": pca["uncorrelated_components"],
               "explained_variance_ratio": pca["explained_variance_ratio"],
               "correlations": correlation_table(pcs, props),
               "knn_distance": knn_mse(s, z(states[:, 3])[:, None], k=20),
               "knn_orientation": knn_mse(s, z(heading)[:, None], k=20),
               "final_loss": float(history["total"][-1])}
    curves = {"pc": pcs[:, :2], "distance": states[:, 3], "heading_error": heading, "reward": test.rewards}
    if spec.case == "two_targets":
        from sklearn.linear_model import LogisticRegression
        label = np.argmin(np.abs(tgt[:, None, :] - _map_targets(spec.map)[None]).sum(-1), axis=1)
        half = len(s) // 2
        clf = LogisticRegression(max_iter=1000).fit(s[:half], label[:half])
        metrics["target_accuracy"] = float(clf.score(s[half:], label[half:])) if len(set(label[half:])) > 1 else None
        curves["target_label"] = label
    if spec.case in ("orientation", "two_targets") or spec.map == "ch4_env1":
        pts = min(prof.tsne_points, len(s))
        curves["tsne"] = tsne_embedding(s[:pts], seed=spec.seed, perplexity=min(30.0, (pts - 1) / 3))
    return metrics, curves


def _map_targets(map_name: str) -> np.ndarray:
    from priorlib.envs.maps import load_map
    return np.asarray(load_map(map_name).targets, dtype=float)


# ---- transfer: the Env-4 policy in the pybullet twin, lights on and lights off then on (Fig. 4.11) ---------
#: Lights off (5 % light) for 4 s, from 2 s into the episode, then on again (the thesis: "after few seconds").
LIGHTS_OFF = ((20, 60, 0.05),)
TRANSFER_MODES = ("lights_on", "lights_off_on")
START_JITTER = (0.05, np.deg2rad(5.0))     # seeded start perturbation of each run (m, rad): the lab's runs differ


def transfer_runs(model: Any, encoder: Any, prof: Ch04Profile, seed: int, backend: str) -> dict[str, Any]:
    """Run the trained policy unchanged (greedy, encoder frozen) from the Env-4 start, ``prof.twin_runs`` times per
    light mode, in the 2-D world or the pybullet twin; outcome, steps, crash step and trajectory of each run."""
    import gymnasium as gym

    import priorlib.envs  # noqa: F401
    from priorlib.envs.maps import load_map
    from priorlib.srl.wrapper import FrozenEncoderObs

    env_id = "priorlib/NavDiscreteBullet-v0" if backend == "pybullet" else "priorlib/NavDiscrete-v0"
    start0 = np.asarray(load_map("ch4_env4").starts[0], dtype=float)
    rng = np.random.default_rng(seed + 7919)
    jitter = rng.uniform(-1, 1, (prof.twin_runs, 3)) * np.array([START_JITTER[0], START_JITTER[0], START_JITTER[1]])
    out: dict[str, Any] = {}
    for mode in TRANSFER_MODES:
        sched = LIGHTS_OFF if mode == "lights_off_on" else ()
        env = FrozenEncoderObs(gym.make(env_id, **task_kwargs(prof, "ch4_env4", backend=backend,
                                                              light_schedule=sched)), encoder)
        runs = []
        for k in range(prof.twin_runs):
            obs, _ = env.reset(seed=seed * 1000 + k, options={"start": tuple(start0 + jitter[k])})
            path, outcome, t = [env.unwrapped.pose[:2].copy()], "running", 0
            while outcome == "running":
                action, _ = model.predict(obs, deterministic=True)
                obs, _, term, trunc, info = env.step(int(action))
                t += 1
                path.append(env.unwrapped.pose[:2].copy())
                if term or trunc:
                    outcome = info["outcome"]
            dark = [(t0, t1) for t0, t1, _ in sched]
            runs.append({"outcome": outcome, "steps": t,
                         "crashed_in_dark": bool(outcome == "crashed" and any(a <= t < b for a, b in dark)),
                         "path": np.asarray(path)})
        env.close()
        out[mode] = runs
    return out


def transfer_summary(runs: dict[str, Any]) -> dict[str, Any]:
    """Counts per light mode: reached, crashed, crashed while dark, timed out."""
    return {mode: {"runs": len(rs), "reached": sum(r["outcome"] == "reached" for r in rs),
                   "crashed": sum(r["outcome"] == "crashed" for r in rs),
                   "crashed_in_dark": sum(r["crashed_in_dark"] for r in rs),
                   "timeout": sum(r["outcome"] == "timeout" for r in rs),
                   "steps": [r["steps"] for r in rs]} for mode, rs in runs.items()}


def padded_paths(runs: list[dict[str, Any]]) -> np.ndarray:
    """(runs, longest, 2) trajectories, NaN after each run's end."""
    n = max(len(r["path"]) for r in runs)
    out = np.full((len(runs), n, 2), np.nan)
    for i, r in enumerate(runs):
        out[i, :len(r["path"])] = r["path"]
    return out
