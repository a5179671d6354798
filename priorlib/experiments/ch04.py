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
from priorlib.report.claims import ClaimRule
from priorlib.report.store import ExperimentRecord, ResultStore, Unit, UnitKey, condition
from priorlib.srl.trainer import PRESETS as SRL_PRESETS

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
NEW_PRIORS = dict(SRL_PRESETS["reward_priors"])
ORIGINAL_PRIORS = dict(SRL_PRESETS["jonschkowski"])
L2 = 3e-3
STATE_DIM = 10
DQN_GAMMA = 0.99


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
    return AgentConfig("dqn", net_arch=(64, 64), learning_rate=1e-3, gamma=DQN_GAMMA, batch_size=64, buffer_size=50_000,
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
    prof: Ch04Profile
    condition_fields = ("condition",)


def build_learner(prof: Ch04Profile, condition: Condition, seed: int) -> tuple[Any, Any, list[Any]]:
    """(model, env, extra callbacks) of one condition: the online State-Net wrapper and its callback, the true
    pose flattened, or the raw Dict observation for the end-to-end State-Net."""
    from priorlib.agents.deep import make_agent
    from priorlib.envs.vec import BatchedNavVecEnv, FlattenVecObs
    from priorlib.srl.encoders import make_encoder
    from priorlib.srl.online import OnlineEncoderVecObs, OnlineStateNet

    th.manual_seed(seed)
    keys = ("pose",) if condition.kind == "pose" else condition.sensors      # render only what the learner reads
    venv = BatchedNavVecEnv(prof.n_envs, seed=seed, **task_kwargs(prof, condition.map, obs_keys=keys,
                                                                  camera="camera" in keys))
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


def rl_run(spec: RLUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Train one condition for ``spec.episodes`` episodes; per-episode returns, lengths and outcomes (and, for the
    Env-4 policy, its transfer runs)."""
    prof = spec.prof
    from priorlib.agents.training import EpisodeLogger, StopAfterEpisodes, padded_paths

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
            runs = transfer_runs(model, env, prof, spec.seed, backend)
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
    prof: Ch04Profile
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


def analysis_run(spec: AnalysisUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Train the State-Net (new priors, n = 10) on 80 % of the data (transitions kept in time order, so reward
    changes stay inside episodes: a removed transition ends its sequence there); PCA, correlations, KNN-MSE and
    t-SNE of the held-out 20 %, drawn at random from the whole run."""
    from priorlib.srl import correlation_table, encode, knn_mse, pca_summary, principal_components, train_srl
    from priorlib.srl import tsne_embedding

    prof = spec.prof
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
               "final_loss": float(history["total"][-1]), "total_variance": float(s.var(axis=0).sum())}
    curves = {"pc": pcs[:, :2], "distance": states[:, 3], "heading_error": heading, "reward": test.rewards}
    if spec.case == "two_targets":
        from sklearn.linear_model import LogisticRegression
        choices = _map_targets(spec.map)[list(TWO_TARGETS)]           # label k: the episode's target TWO_TARGETS[k]
        label = np.argmin(np.abs(tgt[:, None, :] - choices[None]).sum(-1), axis=1)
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


def transfer_runs(model: Any, wrapper: Any, prof: Ch04Profile, seed: int, backend: str) -> dict[str, Any]:
    """Run the trained policy unchanged (greedy; the training wrapper's frozen encoder and state scaling) from the
    Env-4 start, ``prof.twin_runs`` times per light mode, in the 2-D world or the pybullet twin; outcome, steps,
    crash step and trajectory of each run."""
    import gymnasium as gym

    import priorlib.envs  # noqa: F401
    from priorlib.envs.maps import load_map

    env_id = "priorlib/NavDiscreteBullet-v0" if backend == "pybullet" else "priorlib/NavDiscrete-v0"
    start0 = np.asarray(load_map("ch4_env4").starts[0], dtype=float)
    rng = np.random.default_rng(seed + 7919)
    jitter = rng.uniform(-1, 1, (prof.twin_runs, 3)) * np.array([START_JITTER[0], START_JITTER[0], START_JITTER[1]])
    out: dict[str, Any] = {}
    for mode in TRANSFER_MODES:
        sched = LIGHTS_OFF if mode == "lights_off_on" else ()
        env = wrapper.single_env(gym.make(env_id, **task_kwargs(prof, "ch4_env4", backend=backend,
                                                                light_schedule=sched)))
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


# ---- the random policy every learning precondition compares with ------------------------------------------
@dataclass(frozen=True)
class RandomUnit(Unit):
    """The uniform random policy on a map's task (training episodes' rules), one seed."""

    map: str
    seed: int
    prof: Ch04Profile
    condition_fields = ("map",)


def random_run(spec: RandomUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """``prof.random_episodes`` episodes of uniformly random commands: success and crash ratios."""
    prof = spec.prof
    from priorlib.envs.vec import BatchedNavVecEnv

    venv = BatchedNavVecEnv(prof.n_envs, seed=spec.seed, **task_kwargs(prof, spec.map, obs_keys=("lidar",),
                                                                       camera=False))
    venv.reset()
    rng = np.random.default_rng(spec.seed)
    outcomes: list[str] = []
    while len(outcomes) < prof.random_episodes:
        _, _, done, infos = venv.step(rng.integers(0, 3, prof.n_envs))
        outcomes += [infos[i]["outcome"] for i in np.flatnonzero(done)]
    o = np.asarray(outcomes[: prof.random_episodes])
    venv.close()
    return {"map": spec.map, "seed": spec.seed, "episodes": len(o), "success_ratio": float(np.mean(o == "reached")),
            "crash_ratio": float(np.mean(o == "crashed"))}, None


# ---- runs ---------------------------------------------------------------------------------------------
def _rl_params(prof: Ch04Profile) -> dict[str, Any]:
    from dataclasses import asdict
    return {"task": TASK, "max_steps": prof.max_steps, "n_envs": prof.n_envs, "replay_ratio": prof.replay_ratio,
            "dqn": dqn_config(prof, CONDITION_SPECS["srl_fusion"]).record(),
            "new_priors": NEW_PRIORS, "original_priors": ORIGINAL_PRIORS, "l2": L2,
            "srl": {"update_episodes": list(prof.srl_update_episodes), "epochs": prof.srl_epochs,
                    "memory": prof.srl_memory, "batch": prof.srl_batch},
            "conditions": {c: asdict(CONDITION_SPECS[c]) | {"episodes": prof.episodes_of(c),
                                                             "seeds": list(prof.seeds_of(c))}
                           for c in prof.conditions},
            "lights_off": [list(x) for x in LIGHTS_OFF], "twin_runs": prof.twin_runs, "start_jitter": START_JITTER}


def rl_units(prof: Ch04Profile) -> list[RLUnit]:
    """Every (condition, seed) DQN run of the profile, the costliest first (so two workers end together)."""
    units = [RLUnit(c, s, prof.episodes_of(c), prof) for c in prof.conditions for s in prof.seeds_of(c)]
    cost = {"end_to_end": 3, "transfer_env4": 2}
    return sorted(units, key=lambda u: -cost.get(u.condition, 1) * u.episodes)


def run_rl(store: ResultStore, prof: Ch04Profile) -> ExperimentRecord:
    """All DQN runs of Figs 4.5–4.8 and the Env-4 transfer policy."""
    rec = store.experiment("rl", _rl_params(prof), seeds=list(prof.seeds))
    store.run_units_parallel(rec, rl_units(prof), rl_run)
    rec.finish({c: {"crash_ratio": float(np.mean([rec.metrics(UnitKey(c, s))["crash_ratio"] for s in prof.seeds_of(c)])),
                    "final_success_ratio": float(np.mean([rec.metrics(UnitKey(c, s))["final_success_ratio"]
                                                          for s in prof.seeds_of(c)]))}
                for c in prof.conditions})
    return rec


def run_random(store: ResultStore, prof: Ch04Profile) -> ExperimentRecord:
    """The random policy on Env-1 and Env-4's tasks, every seed."""
    rec = store.experiment("random_policy", {"task": TASK, "max_steps": prof.max_steps, "n_envs": prof.n_envs,
                                             "episodes": prof.random_episodes}, seeds=list(prof.seeds))
    store.run_units(rec, [RandomUnit(m, s, prof) for m in ("ch4_env1", "ch4_env4") for s in prof.seeds], random_run)
    rec.finish({m: {"success_ratio": rec.mean_over_seeds(m, "success_ratio"),
                    "crash_ratio": rec.mean_over_seeds(m, "crash_ratio")} for m in ("ch4_env1", "ch4_env4")})
    return rec


def analysis_units(prof: Ch04Profile) -> list[AnalysisUnit]:
    """Table 4.1's five maps, Fig. 4.9's orientation reward and Fig. 4.10's two targets, every seed."""
    cases = [("pca", m) for m in ANALYSIS_MAPS] + [("orientation", "ch4_env1"), ("two_targets", "ch4_env1")]
    return [AnalysisUnit(c, m, s, prof) for c, m in cases for s in prof.seeds]


def run_analysis(store: ResultStore, prof: Ch04Profile) -> ExperimentRecord:
    """State-Nets on random-exploration data, analysed (Tables 4.1 / 4.2, Figs 4.9 / 4.10)."""
    rec = store.experiment("representation", {"task": TASK, "steps": prof.analysis_steps,
                                              "epochs": prof.analysis_epochs, "state_dim": STATE_DIM,
                                              "priors": NEW_PRIORS, "l2": L2, "batch": prof.srl_batch,
                                              "tsne_points": prof.tsne_points,
                                              "orientation_reward": REWARD_ORIENTATION},
                           seeds=list(prof.seeds))
    store.run_units_parallel(rec, analysis_units(prof), analysis_run)
    rec.finish({m: {"uncorrelated_components": [rec.metrics(UnitKey(condition("pca", m), s))["uncorrelated_components"]
                                                for s in prof.seeds]} for m in ANALYSIS_MAPS})
    return rec




# ---- claims ---------------------------------------------------------------------------------------------

LEARN_MARGIN = 0.2          # a learner "learned" when its last-200-episode success ratio beats random's by this
WINDOW = 50                 # episodes per window of the training curves
THRESHOLD_SHARE = 0.8       # "converged": the windowed success ratio first reaches 80 % of the reference's final
LAST = 200                  # the final success ratio: over the last 200 training episodes

CLAIM_RULES = {r.id: r for r in (
    ClaimRule("4.setup", "setup", "TurtleBot3 Waffle Pi, camera FOV 60°, 2-D LiDAR 360°; 3 actions; rewards 4.6 and "
              "4.7; priors 4.1–4.4 with weights 3, 15, 15, 15 and L2 3; State-Net updated at episodes 200 and 400; "
              "constant ε", "setup",
              "every prior loss equals its hand-computed value; pairs obey the Δr / r thresholds without an action "
              "condition; rewards 4.6 / 4.7 equal their formulas; the sensors, actions and weights are the thesis's; "
              "ε is constant; the main run's State-Net was retrained at exactly the configured episodes"),
    ClaimRule("4.fig4.5", "result", "camera + LiDAR gives a lower crash ratio and faster convergence than camera only "
              "or LiDAR only (Fig. 4.5)", "fusion: lower crash ratio and faster convergence",
              "over the episodes every run trained (the shorter window), for fusion vs camera and fusion vs LiDAR: (a) "
              "IQM over seeds of the crash ratio lower, (b) IQM of the episodes until the 50-episode success ratio "
              "first reaches 80 % of the best condition's final success ratio (never: window + 1) lower; reproduced if "
              "all four hold, partial if some",
              precondition=f"SRL+DQN with both sensors learned: its last-{LAST}-episode success ratio beats the random "
                           f"policy's by {LEARN_MARGIN}"),
    ClaimRule("4.fig4.6", "result", "the new (reward-shaped) priors give a lower crash ratio and lower variance than "
              "the original priors [63] (Fig. 4.6)", "new priors: lower mean crash ratio and variance",
              "over the common window: (a) IQM over seeds of the crash ratio lower for the new priors; (b) the "
              "across-seed standard deviation of the 50-episode crash ratio, averaged over windows, lower; reproduced "
              "if both, partial if one",
              precondition=f"SRL+DQN with the new priors learned (success beats random by {LEARN_MARGIN})"),
    ClaimRule("4.fig4.7", "result", "crash ratio vs state dimension: 2 and 3 too small, 100 too large (slower), an "
              "intermediate size best (Fig. 4.7)", "dims 2, 3 too small; 100 too large",
              "(a) the crash ratio over training of n = 2 and of n = 3 each above that of the best intermediate n "
              "(the run sizes between 3 and 100; 10 at default); (b) n = 100 slower than the best intermediate: more "
              "episodes to the 80 % threshold, or a higher crash ratio; reproduced if all three hold, partial if some",
              precondition=f"the best intermediate size learned (success beats random by {LEARN_MARGIN})"),
    ClaimRule("4.fig4.8", "result", "DQN on the true pose converges fastest; SRL+DQN converges at a similar rate after "
              "the State-Net updates; end-to-end DQN does not converge within 1200 episodes (Fig. 4.8)",
              "true pose fastest; SRL similar after updates; end-to-end not converged in 1200 episodes",
              "(a) the true pose reaches 80 % of its final success ratio in fewer episodes (IQM over seeds) than "
              "SRL+DQN and end-to-end; (b) SRL+DQN's final success ratio is at least the true pose's − 0.1; (c, "
              "negative) end-to-end's final success ratio is below half of SRL+DQN's — counted only if SRL+DQN "
              "learned (positive control)",
              precondition=f"DQN on the true pose learned (success beats random by {LEARN_MARGIN})"),
    ClaimRule("4.table4.1", "result", "PCA of a 10-D learned state: 4 uncorrelated components in Env-1, 2, 4, 5; 5 in "
              "Env-3 (obstacle on the optimal path) (Table 4.1)", {"Env-1": 4, "Env-2": 4, "Env-3": 5, "Env-4": 4,
                                                                    "Env-5": 4},
              "components for 95 % of the variance (our rule; the thesis does not define its count), median over "
              "seeds: Env-3's count above the median of the other four, and the other four within ±1 of each other; "
              "reproduced if both, partial if one; the absolute counts are reported",
              precondition="no State-Net collapsed: every held-out state set varies (total variance > 1e-8)"),
    ClaimRule("4.table4.2", "result", "correlation of principal components with true properties in Env-1: PC1–x "
              "0.86; PC2–y 0.68, PC2–orientation 0.7, PC2–distance 0.8 (Table 4.2)",
              {"PC1": {"x": 0.86, "y": 0.24, "orientation": 0.18, "distance": -0.14},
               "PC2": {"x": -0.28, "y": 0.68, "orientation": 0.7, "distance": 0.8},
               "PC3": {"x": -0.32, "y": -0.17, "orientation": -0.37, "distance": 0.22},
               "PC4": {"x": -0.1, "y": 0.19, "orientation": -0.09, "distance": 0.13}},
              "the pattern, on |corr| (PC signs are arbitrary), per seed: the PC most correlated with x differs from "
              "the PC most correlated with the distance, and that distance PC also has |corr| >= 0.5 with y or the "
              "orientation; reproduced if it holds on the majority of seeds, partial if on some",
              precondition="the Env-1 State-Net did not collapse (total variance > 1e-8)"),
    ClaimRule("4.fig4.9", "result", "t-SNE: with the distance reward states cluster by distance to the target; with "
              "the orientation reward, by orientation (Fig. 4.9)", "distance reward → distance; orientation reward → "
              "orientation",
              "in the learned space (not the t-SNE map, which is drawn), the KNN error (k = 20) of the standardised "
              "property, mean over seeds: (a) under reward 4.6 distance's error is below the heading error's; (b) the "
              "heading error's KNN error is lower under reward 4.7 than under 4.6; reproduced if both, partial if one",
              precondition="neither State-Net collapsed (total variance > 1e-8)"),
    ClaimRule("4.fig4.10", "result", "two-target task: the learned states separate by target (Fig. 4.10)",
              "states separate by target",
              "a logistic regression from the learned state to the episode's target, fitted on half of the held-out "
              "states, classifies the other half with accuracy >= 0.9 on every seed (the target enters the State-Net's "
              "last layer, so separation is expected by construction unless the net learns to ignore it)",
              precondition="the two-target State-Net did not collapse (total variance > 1e-8)"),
    ClaimRule("4.transfer", "result", "policy and representation trained in simulation drive the robot to the target; "
              "with the lights off it searches without crashing and reaches the target once they are back (Fig. 4.11)",
              "10 real-robot runs reach the target; lights off: searching without crashing, then reaching",
              "the Env-4 policy run unchanged in the pybullet twin from jittered starts: lights on, >= 7 of 10 runs "
              "reach the target; lights off for 4 s then on: >= 8 of 10 do not crash while dark and >= 7 of 10 reach "
              "the target; reproduced if all three hold, partial if some",
              precondition="the policy reaches the target in >= 7 of the same 10 runs in the 2-D world it was trained "
                           "in (otherwise there is nothing to transfer)"),
)}


def windowed(outcomes: np.ndarray, code: int, window: int = WINDOW) -> np.ndarray:
    """Share of episodes with outcome ``code`` in each trailing window (the first window - 1 episodes: so far)."""
    from priorlib.plotting import smooth
    return smooth((np.asarray(outcomes) == code).astype(float), window)


def episodes_to(outcomes: np.ndarray, threshold: float, window: int = WINDOW) -> int:
    """Episodes until the trailing-window success ratio first reaches ``threshold`` (never: episodes + 1)."""
    w = windowed(outcomes, 0, window)
    idx = np.flatnonzero((w >= threshold) & (np.arange(len(w)) >= window - 1))
    return int(idx[0] + 1) if len(idx) else len(w) + 1


def _outcomes(rl: Any, cond: str, seed: int, n: int | None = None) -> np.ndarray:
    o = rl.curve(UnitKey(cond, seed), "episode_outcome")
    return o if n is None else o[:n]


def final_success(rl: Any, cond: str, seeds: Any) -> np.ndarray:
    """Per seed, the success ratio over the last :data:`LAST` training episodes."""
    return np.array([float(np.mean(_outcomes(rl, cond, s)[-LAST:] == 0)) for s in seeds])


def random_success(rnd: Any, map_name: str = "ch4_env1") -> float:
    return float(np.mean(rnd.per_seed(map_name, "success_ratio")))


def learned(rl: Any, rnd: Any, cond: str, seeds: Any, map_name: str = "ch4_env1") -> tuple[bool, str]:
    """Whether ``cond`` beat the random policy by :data:`LEARN_MARGIN`, and the sentence saying so."""
    fin = float(np.mean(final_success(rl, cond, seeds)))
    r = random_success(rnd, map_name)
    return fin >= r + LEARN_MARGIN, f"{cond} learned: final success {fin:.2f} >= random {r:.2f} + {LEARN_MARGIN}"


def crash_ratios(rl: Any, cond: str, seeds: Any, n: int) -> np.ndarray:
    return np.array([float(np.mean(_outcomes(rl, cond, s, n) == 1)) for s in seeds])


def _iqm(x: np.ndarray) -> Any:
    from priorlib.stats import aggregate
    return aggregate(np.asarray(x, dtype=float))


def _common(prof: Ch04Profile, conds: Any) -> int:
    return min(prof.episodes_of(c) for c in conds)


def claim_fig4_5(rl: Any, rnd: Any, prof: Ch04Profile, evidence: str) -> Any:
    rule = CLAIM_RULES["4.fig4.5"]
    conds = [c for c in ("srl_fusion", "srl_camera", "srl_lidar") if c in prof.conditions]
    seeds = prof.seeds
    ok, why = learned(rl, rnd, "srl_fusion", seeds)
    missing = [c for c in ("srl_camera", "srl_lidar") if c not in conds]
    n = _common(prof, conds)
    best = max(float(np.mean([np.mean(_outcomes(rl, c, s, n)[-LAST:] == 0) for s in seeds])) for c in conds)
    thr = THRESHOLD_SHARE * best
    crash = {c: crash_ratios(rl, c, seeds, n) for c in conds}
    speed = {c: np.array([episodes_to(_outcomes(rl, c, s, n), thr) for s in seeds], float) for c in conds}
    checks = {}
    for c in conds[1:]:
        checks[f"crash ratio: fusion {_iqm(crash['srl_fusion']).point:.3f} < {c} {_iqm(crash[c]).point:.3f}"] = \
            _iqm(crash["srl_fusion"]).point < _iqm(crash[c]).point
        checks[f"episodes to {thr:.2f} success: fusion {_iqm(speed['srl_fusion']).point:.0f} < {c} "
               f"{_iqm(speed[c]).point:.0f}"] = _iqm(speed["srl_fusion"]).point < _iqm(speed[c]).point
    ours = {"window_episodes": n, "threshold": round(thr, 3),
            "crash_ratio IQM [95% CI]": {c: str(_iqm(crash[c])) for c in conds},
            "episodes_to_threshold IQM [95% CI]": {c: str(_iqm(speed[c])) for c in conds},
            "per seed": {c: {"crash": crash[c].round(3).tolist(), "episodes": speed[c].tolist()} for c in conds}}
    return rule.judge(ours, checks, evidence, prof.name, seeds, preconditions={why: ok}, untested=missing)


def claim_fig4_6(rl: Any, rnd: Any, prof: Ch04Profile, evidence: str) -> Any:
    rule = CLAIM_RULES["4.fig4.6"]
    seeds = prof.seeds
    ok, why = learned(rl, rnd, "srl_fusion", seeds)
    if "srl_original" not in prof.conditions:
        return rule.judge("not run", {}, evidence, prof.name, seeds, preconditions={why: ok},
                          untested=["the original priors (srl_original) did not run at this profile"])
    n = _common(prof, ("srl_fusion", "srl_original"))
    crash = {c: crash_ratios(rl, c, seeds, n) for c in ("srl_fusion", "srl_original")}
    spread = {c: float(np.mean(np.std([windowed(_outcomes(rl, c, s, n), 1) for s in seeds], axis=0)))
              for c in crash}
    checks = {f"crash ratio IQM: new {_iqm(crash['srl_fusion']).point:.3f} < original "
              f"{_iqm(crash['srl_original']).point:.3f}": _iqm(crash["srl_fusion"]).point < _iqm(crash["srl_original"]).point,
              f"across-seed std of the windowed crash ratio: new {spread['srl_fusion']:.3f} < original "
              f"{spread['srl_original']:.3f}": spread["srl_fusion"] < spread["srl_original"]}
    ours = {"window_episodes": n, "crash_ratio IQM [95% CI]": {c: str(_iqm(v)) for c, v in crash.items()},
            "windowed crash-ratio std across seeds": {c: round(v, 4) for c, v in spread.items()},
            "per seed crash ratio": {c: v.round(3).tolist() for c, v in crash.items()}}
    return rule.judge(ours, checks, evidence, prof.name, seeds, preconditions={why: ok})


def _dims(prof: Ch04Profile) -> dict[int, str]:
    out = {CONDITION_SPECS[c].state_dim: c for c in prof.conditions
           if c.startswith("srl_dim")}
    out[STATE_DIM] = "srl_fusion"
    return dict(sorted(out.items()))


def dim_seeds(prof: Ch04Profile) -> tuple[int, ...]:
    """The seeds every run of the state-size sweep has (the sweep may run fewer seeds than the main run)."""
    return min((prof.seeds_of(c) for c in _dims(prof).values()), key=len)


def claim_fig4_7(rl: Any, rnd: Any, prof: Ch04Profile, evidence: str) -> Any:
    rule = CLAIM_RULES["4.fig4.7"]
    dims = _dims(prof)
    seeds = dim_seeds(prof)
    inter = {d: c for d, c in dims.items() if 3 < d < 100}
    n = _common(prof, dims.values())
    crash = {d: crash_ratios(rl, c, seeds, n) for d, c in dims.items()}
    fin = {d: float(np.mean([np.mean(_outcomes(rl, c, s, n)[-LAST:] == 0) for s in seeds])) for d, c in dims.items()}
    best = min(inter, key=lambda d: _iqm(crash[d]).point)
    ok, why = learned(rl, rnd, inter[best], seeds)
    thr = THRESHOLD_SHARE * max(fin.values())
    speed = {d: np.array([episodes_to(_outcomes(rl, c, s, n), thr) for s in seeds], float) for d, c in dims.items()}
    checks, untested = {}, []
    for d in (2, 3):
        if d in dims:
            checks[f"n={d} crash {_iqm(crash[d]).point:.3f} > best intermediate n={best} "
                   f"{_iqm(crash[best]).point:.3f}"] = _iqm(crash[d]).point > _iqm(crash[best]).point
        else:
            untested.append(f"n={d} not run")
    if 100 in dims:
        slower = _iqm(speed[100]).point > _iqm(speed[best]).point or _iqm(crash[100]).point > _iqm(crash[best]).point
        checks[f"n=100 slower than n={best}: episodes {_iqm(speed[100]).point:.0f} vs {_iqm(speed[best]).point:.0f}, "
               f"crash {_iqm(crash[100]).point:.3f} vs {_iqm(crash[best]).point:.3f}"] = bool(slower)
    else:
        untested.append("n=100 not run")
    ours = {"window_episodes": n, "best_intermediate": best,
            "crash_ratio IQM [95% CI]": {str(d): str(_iqm(v)) for d, v in crash.items()},
            "episodes_to_threshold IQM": {str(d): float(_iqm(v).point) for d, v in speed.items()},
            "final_success": {str(d): round(v, 3) for d, v in fin.items()}}
    return rule.judge(ours, checks, evidence, prof.name, seeds, preconditions={why: ok}, untested=untested)


def claim_fig4_8(rl: Any, rnd: Any, prof: Ch04Profile, evidence: str) -> Any:
    rule = CLAIM_RULES["4.fig4.8"]
    seeds = prof.seeds
    ok, why = learned(rl, rnd, "true_pose", seeds)
    conds = [c for c in ("true_pose", "srl_fusion", "end_to_end") if c in prof.conditions]
    fin = {c: final_success(rl, c, prof.seeds_of(c)) for c in conds}
    thr = THRESHOLD_SHARE * float(np.mean(fin["true_pose"]))
    speed = {c: np.array([episodes_to(_outcomes(rl, c, s), thr) for s in prof.seeds_of(c)], float) for c in conds}
    checks = {}
    others = [c for c in conds if c != "true_pose"]
    checks[f"true pose first to {thr:.2f} success: {_iqm(speed['true_pose']).point:.0f} episodes vs " +
           ", ".join(f"{c} {_iqm(speed[c]).point:.0f}" for c in others)] = \
        all(_iqm(speed["true_pose"]).point < _iqm(speed[c]).point for c in others)
    checks[f"SRL final success {np.mean(fin['srl_fusion']):.2f} >= true pose {np.mean(fin['true_pose']):.2f} - 0.1"] = \
        bool(np.mean(fin["srl_fusion"]) >= np.mean(fin["true_pose"]) - 0.1)
    negative, untested = {}, []
    srl_ok, srl_why = learned(rl, rnd, "srl_fusion", seeds)
    if "end_to_end" in conds:
        negative[f"end-to-end final success {np.mean(fin['end_to_end']):.2f} < half of SRL's "
                 f"{np.mean(fin['srl_fusion']):.2f}"] = bool(np.mean(fin["end_to_end"]) < 0.5 * np.mean(fin["srl_fusion"]))
    else:
        untested.append("end_to_end not run")
    ours = {"threshold": round(thr, 3), "final_success per seed": {c: v.round(3).tolist() for c, v in fin.items()},
            "episodes_to_threshold per seed": {c: v.tolist() for c, v in speed.items()},
            "episodes": {c: prof.episodes_of(c) for c in conds},
            "end_to_end seeds": list(prof.seeds_of("end_to_end"))}
    return rule.judge(ours, checks, evidence, prof.name, seeds, preconditions={why: ok}, negative=negative,
                      controls={srl_why: srl_ok}, untested=untested)


COLLAPSE = 1e-8


def _varies(rep: Any, cond: str, seeds: Any) -> tuple[bool, str]:
    v = [rep.metrics(UnitKey(cond, s))["total_variance"] for s in seeds]
    return min(v) > COLLAPSE, f"{cond}: held-out states vary (smallest total variance {min(v):.3g} > {COLLAPSE:g})"


def claim_table4_1(rep: Any, prof: Ch04Profile, evidence: str) -> Any:
    rule = CLAIM_RULES["4.table4.1"]
    counts = {m: int(np.median([rep.metrics(UnitKey(condition("pca", m), s))["uncorrelated_components"] for s in prof.seeds]))
              for m in ANALYSIS_MAPS}
    pre = {why: ok for ok, why in (_varies(rep, condition("pca", m), prof.seeds) for m in ANALYSIS_MAPS)}
    others = [counts[m] for m in ANALYSIS_MAPS if m != "ch4_env3"]
    checks = {f"Env-3's {counts['ch4_env3']} > median of the others {np.median(others):g}":
              counts["ch4_env3"] > np.median(others),
              f"the others {others} within ±1 of each other": max(others) - min(others) <= 2}
    ours = {"components (median over seeds)": {m.replace("ch4_env", "Env-"): c for m, c in counts.items()},
            "per seed": {m: [rep.metrics(UnitKey(condition("pca", m), s))["uncorrelated_components"] for s in prof.seeds]
                         for m in ANALYSIS_MAPS}}
    return rule.judge(ours, checks, evidence, prof.name, prof.seeds, preconditions=pre)


def table_4_2(rep: Any, seed: int) -> dict[str, dict[str, float]]:
    """PC × property correlations of the Env-1 State-Net of ``seed`` (PC1..PC4 rows)."""
    corr = rep.metrics(UnitKey(condition("pca", "ch4_env1"), seed))["correlations"]
    props = ("x", "y", "orientation", "distance")
    n = len(corr[props[0]])
    return {f"PC{i + 1}": {p: round(float(corr[p][i]), 2) for p in props} for i in range(n)}


def pattern_holds(table: dict[str, dict[str, float]]) -> bool:
    """Table 4.2's pattern on |corr|: x and distance peak on different PCs, and the distance PC also follows y or
    the orientation (|corr| >= 0.5)."""
    pcs = list(table)
    best_x = max(pcs, key=lambda p: abs(table[p]["x"]))
    best_d = max(pcs, key=lambda p: abs(table[p]["distance"]))
    return best_x != best_d and max(abs(table[best_d]["y"]), abs(table[best_d]["orientation"])) >= 0.5


def claim_table4_2(rep: Any, prof: Ch04Profile, evidence: str) -> Any:
    rule = CLAIM_RULES["4.table4.2"]
    ok, why = _varies(rep, condition("pca", "ch4_env1"), prof.seeds)
    tables = {s: table_4_2(rep, s) for s in prof.seeds}
    held = [pattern_holds(t) for t in tables.values()]
    checks = {f"pattern holds on {sum(held)} of {len(held)} seeds (majority)": sum(held) > len(held) / 2}
    if 0 < sum(held) <= len(held) / 2:          # some seeds but not most: partial
        checks["pattern holds on some seed"] = True
    ours = {"seed tables": {str(s): t for s, t in tables.items()}, "pattern per seed": held}
    return rule.judge(ours, checks, evidence, prof.name, prof.seeds, preconditions={why: ok})


def claim_fig4_9(rep: Any, prof: Ch04Profile, evidence: str) -> Any:
    rule = CLAIM_RULES["4.fig4.9"]
    pre = dict((why, ok) for ok, why in (_varies(rep, condition("pca", "ch4_env1"), prof.seeds),
                                         _varies(rep, condition("orientation", "ch4_env1"), prof.seeds)))
    m = lambda c, k: float(np.mean(rep.per_seed(c, k)))  # noqa: E731
    dist_d, dist_o = m(condition("pca", "ch4_env1"), "knn_distance"), m(condition("pca", "ch4_env1"), "knn_orientation")
    ori_o = m(condition("orientation", "ch4_env1"), "knn_orientation")
    checks = {f"reward 4.6: distance KNN error {dist_d:.3f} < orientation's {dist_o:.3f}": dist_d < dist_o,
              f"orientation KNN error under 4.7 {ori_o:.3f} < under 4.6 {dist_o:.3f}": ori_o < dist_o}
    ours = {"knn (k=20, standardised) under reward 4.6": {"distance": round(dist_d, 4), "orientation": round(dist_o, 4)},
            "knn under reward 4.7": {"distance": round(m(condition("orientation", "ch4_env1"), "knn_distance"), 4),
                                     "orientation": round(ori_o, 4)}}
    return rule.judge(ours, checks, evidence, prof.name, prof.seeds, preconditions=pre)


def claim_fig4_10(rep: Any, prof: Ch04Profile, evidence: str) -> Any:
    rule = CLAIM_RULES["4.fig4.10"]
    ok, why = _varies(rep, condition("two_targets", "ch4_env1"), prof.seeds)
    acc = rep.per_seed(condition("two_targets", "ch4_env1"), "target_accuracy")
    checks = {f"held-out target accuracy >= 0.9 on every seed: {acc}": all(a is not None and a >= 0.9 for a in acc)}
    return rule.judge({"target_accuracy per seed": acc}, checks, evidence, prof.name, prof.seeds,
                      preconditions={why: ok})


def claim_transfer(rl: Any, rnd: Any, prof: Ch04Profile, evidence: str) -> Any:
    rule = CLAIM_RULES["4.transfer"]
    seed = prof.seeds_of("transfer_env4")[0]
    if "transfer_env4" not in prof.conditions:
        return rule.judge("not run", {}, evidence, prof.name, [], preconditions={"transfer_env4 ran": False})
    m = rl.metrics(UnitKey("transfer_env4", seed))
    flat, twin = m["transfer_2d"], m["transfer_pybullet"]
    n = prof.twin_runs
    need = int(np.ceil(0.7 * n))
    pre = {f"2-D world, lights on: {flat['lights_on']['reached']} of {n} reach (>= {need})":
           flat["lights_on"]["reached"] >= need}
    on, off = twin["lights_on"], twin["lights_off_on"]
    safe = n - off["crashed_in_dark"]
    checks = {f"twin, lights on: {on['reached']} of {n} reach (>= {need})": on["reached"] >= need,
              f"twin, lights off then on: {safe} of {n} do not crash in the dark (>= {int(np.ceil(0.8 * n))})":
                  safe >= int(np.ceil(0.8 * n)),
              f"twin, lights off then on: {off['reached']} of {n} reach (>= {need})": off["reached"] >= need}
    ours = {"2-D world": flat, "pybullet twin": twin, "seed": seed,
            "training final success": m["final_success_ratio"],
            "Env-4 incentives (Eq. 4.6)": reward_incentives(prof, "ch4_env4")}
    return rule.judge(ours, checks, evidence, prof.name, [seed], preconditions=pre)


def setup_checks(rl: Any, prof: Ch04Profile) -> dict[str, bool]:
    """The 4.setup row: losses on a hand-computed batch, pair rules, rewards, sensors, weights, ε, update episodes."""
    from priorlib.envs.task import ACTION_SETS, NavConfig
    from priorlib.rewards.navigation import RewardInputs, make_reward
    from priorlib.srl import losses as L

    s = th.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0]])
    s2 = th.tensor([[0.0, 1.0], [1.0, 2.0], [0.0, 2.0]])
    rng = np.random.default_rng(0)
    similar = th.as_tensor(L.threshold_pairs(np.array([0.0, 0.01, 1.0]), 50, rng, 0.05, similar=True))
    differ = th.as_tensor(L.threshold_pairs(np.array([0.0, 0.1, 1.0]), 50, rng, 0.5, similar=False))
    caus = {(0, 2): np.exp(-4), (2, 0): np.exp(-4), (1, 2): np.exp(-5), (2, 1): np.exp(-5)}
    v = rng.normal(0, 0.1, 300)
    p_sim, p_dif = L.threshold_pairs(v, 200, rng, 0.05), L.threshold_pairs(v, 200, rng, 0.05, similar=False)
    cfg = NavConfig.from_kwargs(**task_kwargs(prof))
    f = np.array([False])
    inp = RewardInputs(d=np.array([2.0]), d_prev=np.array([2.1]), heading=np.array([0.5]),
                       min_range=np.array([np.inf]), reached=f, crashed=f, timeout=f)
    r46 = make_reward(REWARD_DISTANCE).shaping(inp)[0]
    r47 = make_reward(REWARD_ORIENTATION).shaping(inp)[0]
    dqn = dqn_config(prof, CONDITION_SPECS["srl_fusion"])
    updates = [[u["episode"] for u in rl.metrics(UnitKey("srl_fusion", sd))["srl_updates"] if not u.get("skipped")]
               for sd in prof.seeds]
    return {
        "temporal coherence (4.1) = 5/3": bool(np.isclose(float(L.temporal_coherence(s, s2)), 5 / 3)),
        "reward proportionality (4.2) on the Δr-similar pair = 1": bool(np.isclose(float(L.proportionality(s, s2, similar)), 1.0)),
        "causality (4.3) over r-different pairs = mean of e^-4 / e^-5": bool(np.isclose(
            float(L.causality(s, differ)), np.mean([caus[tuple(p)] for p in differ.tolist()]))),
        "reward repeatability (4.4) = e^-1": bool(np.isclose(float(L.repeatability(s, s2, similar)), np.exp(-1))),
        "pairs obey |Δr| < 0.05 / |r| > 0.05": bool((np.abs(v[p_sim[:, 0]] - v[p_sim[:, 1]]) < 0.05).all()
                                                    and (np.abs(v[p_dif[:, 0]] - v[p_dif[:, 1]]) > 0.05).all()),
        "reward pairs need no equal action (3 different actions still pair)": len(similar) > 0,
        "reward 4.6 = 1 − e^(0.18 d)": bool(np.isclose(r46, 1 - np.exp(0.18 * 2.0))),
        "reward 4.7 = 1 − e^(0.5 θ)": bool(np.isclose(r47, 1 - np.exp(0.5 * 0.5))),
        "camera FOV 60°, LiDAR 360°, TurtleBot3 Waffle Pi": cfg.camera_fov_deg == 60 and cfg.lidar_fov_deg == 360
        and cfg.robot == "turtlebot3_waffle_pi",
        "3 actions: forward, turn left, turn right": ACTION_SETS[cfg.actions].tolist() == [[1, 0], [0, 1], [0, -1]],
        "weights 3, 15, 15, 15 and L2 3 (x 1e-3)": NEW_PRIORS == {"temporal": 3.0, "proportionality": 15.0,
                                                             "causality": 15.0, "repeatability": 15.0} and L2 == 3e-3,
        "ε constant (0.1 from the first step to the last)": dqn.extra.get("exploration_initial_eps") ==
        dqn.exploration_final_eps == 0.1,
        f"State-Net retrained at episodes {list(prof.srl_update_episodes)} on every seed": all(
            u == list(prof.srl_update_episodes) for u in updates),
    }


def claim_setup(rl: Any, prof: Ch04Profile) -> Any:
    checks = setup_checks(rl, prof)
    return CLAIM_RULES["4.setup"].judge({"checks": checks}, checks, "priorlib/experiments/ch04.py (setup_checks)",
                                        prof.name, prof.seeds)


def evaluate_claims(store: Any, prof: Ch04Profile, rl: Any, rnd: Any, rep: Any, evidence: dict[str, str]) -> list:
    """The chapter's ten claims, into ``claims.json``."""
    claims = [claim_setup(rl, prof), claim_fig4_5(rl, rnd, prof, evidence["fig4.5"]),
              claim_fig4_6(rl, rnd, prof, evidence["fig4.6"]), claim_fig4_7(rl, rnd, prof, evidence["fig4.7"]),
              claim_fig4_8(rl, rnd, prof, evidence["fig4.8"]), claim_table4_1(rep, prof, evidence["table4.1"]),
              claim_table4_2(rep, prof, evidence["table4.2"]), claim_fig4_9(rep, prof, evidence["fig4.9"]),
              claim_fig4_10(rep, prof, evidence["fig4.10"]), claim_transfer(rl, rnd, prof, evidence["fig4.11"])]
    store.write_claims(claims)
    return claims


FIGURE_NAMES = {"fig4.5": "fig4.5_sensor_modalities.png", "fig4.6": "fig4.6_new_vs_original_priors.png",
                "fig4.7": "fig4.7_state_dimension.png", "fig4.8": "fig4.8_pose_srl_end_to_end.png",
                "fig4.9": "fig4.9_reward_shaped_tsne.png", "fig4.10": "fig4.10_two_targets.png",
                "fig4.11": "fig4.11_transfer_lights_off.png"}
FIGURE_SOURCES = {"fig4.5": ("rl",), "fig4.6": ("rl",), "fig4.7": ("rl",), "fig4.8": ("rl",),
                  "fig4.9": ("representation",), "fig4.10": ("representation",), "fig4.11": ("rl",)}


# ---- tables for the notebook ----------------------------------------------------------------------------
THESIS_TABLE_4_1 = {"ch4_env1": 4, "ch4_env2": 4, "ch4_env3": 5, "ch4_env4": 4, "ch4_env5": 4}


def training_text(rl: Any, rnd: Any, prof: Ch04Profile) -> str:
    """Per condition: episodes, env steps, crash ratio over training, final success ratio (mean over seeds) and the
    random policy's success ratio on the same task."""
    from priorlib.report.text import text_table
    rows = []
    for c in prof.conditions:
        seeds = prof.seeds_of(c)
        ms = [rl.metrics(UnitKey(c, s)) for s in seeds]
        rmap = CONDITION_SPECS[c].map
        rows.append((c, len(seeds), prof.episodes_of(c), int(np.mean([m["env_steps"] for m in ms])),
                     float(np.mean([m["crash_ratio"] for m in ms])), float(np.mean([m["final_success_ratio"] for m in ms])),
                     random_success(rnd, rmap)))
    return text_table(("condition", "seeds", "episodes", "env steps", "crash ratio", f"success, last {LAST}",
                       "random policy"), rows, ("", "d", "d", "d", ".3f", ".3f", ".3f"))


def table_4_1_text(rep: Any, prof: Ch04Profile) -> str:
    """Table 4.1 beside ours: components for 95 % of the variance (median and per seed) and the first ratios."""
    from priorlib.report.text import text_table
    rows = []
    for m in ANALYSIS_MAPS:
        per = [rep.metrics(UnitKey(condition("pca", m), s))["uncorrelated_components"] for s in prof.seeds]
        evr = rep.metrics(UnitKey(condition("pca", m), prof.seeds[0]))["explained_variance_ratio"][:5]
        rows.append((m.replace("ch4_env", "Env-"), STATE_DIM, THESIS_TABLE_4_1[m], int(np.median(per)), str(per),
                     " ".join(f"{v:.2f}" for v in evr)))
    return text_table(("map", "state dim", "thesis", "ours (median)", "per seed", "explained variance, PC1-5 (seed 0)"),
                      rows, ("", "d", "d", "d", "", ""))


def table_4_2_text(rep: Any, prof: Ch04Profile) -> str:
    """Table 4.2 beside ours (seed 0): Pearson correlation of PC1-4 with x, y, orientation, distance."""
    from priorlib.report.text import text_table
    thesis = CLAIM_RULES["4.table4.2"].thesis
    ours = table_4_2(rep, prof.seeds[0])
    props = ("x", "y", "orientation", "distance")
    rows = [(pc, *(f"{thesis[pc][p]:+.2f} / {ours[pc][p]:+.2f}" if pc in ours else f"{thesis[pc][p]:+.2f} / -"
                   for p in props)) for pc in thesis]
    return text_table(("PC (thesis / ours)",) + props, rows)


def transfer_text(rl: Any, prof: Ch04Profile) -> str:
    """The Env-4 policy's runs in the 2-D world and the twin, per light mode."""
    from priorlib.report.text import text_table
    m = rl.metrics(UnitKey("transfer_env4", prof.seeds_of("transfer_env4")[0]))
    rows = []
    for backend in ("2d", "pybullet"):
        for mode in TRANSFER_MODES:
            s = m[f"transfer_{backend}"][mode]
            rows.append((backend, mode, s["runs"], s["reached"], s["crashed"], s["crashed_in_dark"], s["timeout"],
                         float(np.median(s["steps"]))))
    return text_table(("world", "lights", "runs", "reached", "crashed", "crashed in the dark", "timeout",
                       "median steps"), rows, ("", "", "d", "d", "d", "d", "d", ".0f"))


# ---- what full costs -----------------------------------------------------------------------------------
#: Training rates of one robot at the thesis's one gradient step per env step (``benchmarks/agents.py --part ch04``:
#: env steps / s on this project's 2-core machine, the other core busy).
FULL_RATES = {"srl": 422.7, "pose": 750.1, "end_to_end": 83.1}


def full_estimate(rl: ExperimentRecord, prof: Ch04Profile, full: Ch04Profile | None = None) -> dict[str, Any]:
    """Core-hours of ``full``'s DQN runs: its episodes × the mean episode length measured in this run (per kind of
    learner) ÷ the one-robot rates of :data:`FULL_RATES`."""
    full = full or PROFILES["full"]
    steps = {}
    for c in prof.conditions:
        kind = CONDITION_SPECS[c].kind
        ms = [rl.metrics(UnitKey(c, s)) for s in prof.seeds_of(c)]
        steps.setdefault(kind, []).extend(m["env_steps"] / max(1, m["episodes"]) for m in ms)
    length = {k: float(np.mean(v)) for k, v in steps.items()}
    seconds = 0.0
    for c in full.conditions:
        kind = CONDITION_SPECS[c].kind
        rate = FULL_RATES[kind]
        if not rate > 0:
            return {"core_hours": None, "reason": f"no measured one-robot rate for {kind}"}
        seconds += len(full.seeds_of(c)) * full.episodes_of(c) * length.get(kind, length["srl"]) / rate
    return {"core_hours": seconds / 3600, "days_on_2_cores": seconds / 3600 / 2 / 24,
            "hours_on_24_cores": seconds / 3600 / 24, "mean_episode_steps": length, "rates": dict(FULL_RATES)}


def reward_incentives(prof: Ch04Profile, map_name: str = "ch4_env1", gamma: float = DQN_GAMMA) -> dict[str, float]:
    """Returns of three ways to end an episode on ``map_name``'s task under Eq. 4.6 with the chapter's constants,
    undiscounted and discounted by DQN's γ: reach the target along the straight line at full speed (after turning to
    face it; obstacles ignored, so an upper bound), crash at once, or stay at the start until the step limit. A
    learner that cannot find the target does better crashing than wandering; where even the straight-line reach
    pays less than crashing at once (Env-4's 4.6 m), the constants make crashing the optimal policy."""
    from priorlib.envs.maps import load_map
    from priorlib.envs.robots import robot_profile

    spec, robot = load_map(map_name), robot_profile(TASK["robot"])
    start, target = np.asarray(spec.starts[0], float), np.asarray(spec.targets[TARGET_ID], float)
    d0 = float(np.hypot(*(target - start[:2])))
    eta, dt = REWARD_DISTANCE["eta"], 0.1
    shaping = lambda d: 1.0 - np.exp(eta * d)  # noqa: E731
    bearing = np.arctan2(*(target - start[:2])[::-1]) - start[2]
    turns = int(np.ceil(abs((bearing + np.pi) % (2 * np.pi) - np.pi) / (robot.w_max * dt)))
    d = np.arange(d0 - robot.v_max * dt, TASK["d_min"], -robot.v_max * dt)
    path = np.concatenate([np.full(turns, shaping(d0)), shaping(d)])       # the shaping paid on the way
    steps = len(path) + 1
    reach = float(np.sum(path)) + REWARD_DISTANCE["r_reached"]
    reach_g = float(np.sum(path * gamma ** np.arange(len(path)))) + gamma ** len(path) * REWARD_DISTANCE["r_reached"]
    stay_g = float(shaping(d0) * np.sum(gamma ** np.arange(prof.max_steps)))
    return {"map": map_name, "start distance (m)": round(d0, 2), "reach along the straight line": round(reach, 1),
            "steps to reach": steps, "crash at once": float(REWARD_DISTANCE["r_crashed"]),
            f"stay until the {prof.max_steps}-step limit": round(float(prof.max_steps * shaping(d0)), 1),
            f"reach, discounted (γ {gamma})": round(reach_g, 1),
            f"stay, discounted (γ {gamma})": round(stay_g, 1)}