"""Chapter 4 experiments: reward-shaped robotics priors, the State-Net learned online, and DQN on camera + LiDAR.

The chapter's choices the thesis leaves open are fixed here, before any result was seen (reproduction spec
``ch04_ch05.md`` §1.5, its recommended values unless said):

* the task: Env-1 (4 m × 4 m), TurtleBot3, three discrete commands (forward 0.26 m/s, turn ±1.82 rad/s in
  place), a 32×24 camera (60°) and a 40-beam 360° LiDAR, the fixed start of the map and its target 1
  (3.3, 0.7): 2.6 m away, 45° to the right of the start heading; the target is not drawn (it is given to the
  learner only through the reward); 400 steps per episode;
* reward Eq. 4.6 with η1 = 0.18 (the public code's distance multiplier), r_reached = +200, r_crashed = −200,
  d_min = 0.3 m; Eq. 4.7 (Fig. 4.9 only) with η2 = 0.5; a timeout truncates the episode (the learner bootstraps
  through it: the step limit is not part of the task's state). The terminal values are ours (the spec's ±50 made
  crashing at once DQN's optimal policy in Env-4): with them, in every map, reaching along the straight line beats
  staying to the step limit, which beats crashing, each by at least :data:`INCENTIVE_MARGIN` in discounted return
  (:func:`reward_incentives`, :func:`incentive_problems`);
* priors Eq. 4.5 with weights (3, 15, 15, 15) and L2 weight decay 3e-3 (ω5 = 3 × 1e-3); pairs by reward:
  |Δr_t1 − Δr_t2| < 0.05 ("∼") and |r_t1 − r_t2| > 0.5 ("≠"); the original priors of [63] pair equal actions
  (causality also |r| difference > 0.5), weights (1, 1, 5, 5) as in Jonschkowski & Brock's code;
* State-Net of Fig. 4.2 (a CNN for the camera, a 1-D convolution for the LiDAR, an n-dim prediction each, a
  dense mixing layer), n = 10; random initial weights; retrained at episodes 200 and 400 on the latest 30 000
  transitions, 4 epochs, lr 1e-3, batch 256; the replay buffer re-encoded after each update;
* DQN: Q-network 64-64, Adam 1e-3, γ 0.99, batch 64, buffer 50 000, learning from 1000 steps, target network
  copied every 4000 env steps (the spec's 1000 let the SRL learner collapse late on a fixed representation: in our
  probe, seed 0, success 0.85 at episodes 300-400 and 0.00-0.19 from episode 800; every 4000 steps, seeds 0-2, 0.48 /
  0.89 / 0.81 over the last 400 episodes; a lower learning rate or a decaying ε did not help), ε = 0.1 constant over
  training.

Where a run departs from the thesis (the 2-D world and its pybullet twin for Gazebo and the lab, the budgets a
profile cuts) is declared once, in :func:`priorlib.experiments.ch04_profile.deviations`: the notebook's settings
text and the 4.setup row print it. The claim rules live in :mod:`priorlib.experiments.ch04_claims`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import torch as th

from priorlib.experiments.ch04_profile import (BESIDE_CONDITIONS, CONDITIONS, PROFILES, TRANSFER_BUDGET,  # noqa: F401
                                              Ch04Profile, deviations, deviations_text, make_profile)
from priorlib.agents.outcomes import final_share, first_reaching, share, trailing_share
from priorlib.envs.tasks import CH4_REWARD_DISTANCE, CH4_REWARD_ORIENTATION, CH4_TARGET_ID, TASKS
from priorlib.profiles import RunSettings
from priorlib.report.executors import run_units_parallel
from priorlib.report.store import ExperimentRecord, ResultStore, Unit, UnitKey, condition
from priorlib.srl.trainer import PRESETS as SRL_PRESETS

CHAPTER = "ch04"

#: Eq. 4.6 with the spec's constants; Eq. 4.7's variant for Fig. 4.9 (the task registry's).
REWARD_DISTANCE, REWARD_ORIENTATION, TARGET_ID = CH4_REWARD_DISTANCE, CH4_REWARD_ORIENTATION, CH4_TARGET_ID
SENSORS = ("camera", "lidar")

#: The navigation task of every RL condition (Env-1 unless the condition says otherwise): ``envs.tasks``' ch4_srl.
TASK = dict(TASKS["ch4_srl"])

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


def chapter_env(prof: Ch04Profile, map_name: str = "ch4_env1", backend: str = "2d", **overrides: Any) -> Any:
    """One robot of the chapter's task (:func:`task_kwargs`) in the 2-D world or the pybullet twin, the raw Dict
    observation."""
    from priorlib.envs.tasks import make_env

    return make_env("ch4_srl", backend, flatten=False, map=map_name, max_steps=prof.max_steps, **overrides)


#: The learning presets the chapter's DQN starts from, per ``Ch04Profile.dqn``: the thesis's (spec §1.5 item 10: the
#: thesis leaves DQN unspecified; every profile's primary learner) and the learning presets' (full trains it beside).
DQN_PRESETS = {"thesis": "ch4_env1/dqn-thesis", "learner": "ch4_env1/dqn"}
DQN_PRESET = DQN_PRESETS["thesis"]
#: Env steps between copies of the target network (the preset's 1000 let the SRL learner collapse late: module doc)
DQN_TARGET_UPDATE = 4000


def dqn_overrides(prof: Ch04Profile, condition: Condition) -> dict[str, Any]:
    """What the chapter changes in the profile's preset (:data:`DQN_PRESETS`): the profile's replay ratio, the
    thesis's target network copied every :data:`DQN_TARGET_UPDATE` env steps (the learning preset keeps its soft
    updates), and end to end the State-Net as the feature extractor."""
    kw: dict[str, Any] = {"gamma": DQN_GAMMA, "replay_ratio": prof.replay_ratio}
    if prof.dqn == "thesis":
        kw["target_update_interval"] = DQN_TARGET_UPDATE
    if condition.kind == "end_to_end":
        kw.update(features_extractor="state_net", features_kwargs={"state_dim": condition.state_dim,
                                                                    "obs_keys": condition.sensors})
    return kw


def dqn_config(prof: Ch04Profile, condition: Condition):
    """The chapter's DQN: the profile's preset (:data:`DQN_PRESETS`) with :func:`dqn_overrides`."""
    from dataclasses import replace

    from priorlib.agents.nav_presets import preset

    return replace(preset(DQN_PRESETS[prof.dqn]).agent, **dqn_overrides(prof, condition))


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
    settings: RunSettings
    condition_fields = ("condition",)
    reads = ("dqn", "max_steps", "n_envs", "replay_ratio", "srl_batch", "srl_epochs", "srl_memory",
             "srl_update_episodes", "transfer_from", "twin_runs")


def build_learner(prof: Ch04Profile, condition: Condition, seed: int) -> tuple[Any, Any, list[Any]]:
    """(agent config, env, extra callbacks) of one condition: the online State-Net wrapper and its callback, the true
    pose flattened, or the raw Dict observation for the end-to-end State-Net."""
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
    return dqn_config(prof, condition), env, callbacks


def rl_run(spec: RLUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Train one condition for ``spec.episodes`` episodes; per-episode returns, lengths and outcomes (and, for the
    Env-4 policy, its transfer runs)."""
    prof = spec.settings
    from priorlib.agents.training import padded_paths, train_logged

    th.set_num_threads(1)
    cond = CONDITION_SPECS[spec.condition]
    config, env, callbacks = build_learner(prof, cond, spec.seed)
    cap = spec.episodes * prof.max_steps + prof.n_envs          # episodes are the budget; steps only a cap
    model, log = train_logged(config, env, cap, spec.seed, callbacks, episodes=spec.episodes)
    arr = log.arrays()
    online = callbacks[0].updates if callbacks else []
    outcomes = arr["outcomes"][: spec.episodes]
    metrics = {"condition": spec.condition, "seed": spec.seed, "episodes": int(len(outcomes)),
               "env_steps": int(model.num_timesteps), "srl_updates": online,
               "crash_ratio": share(outcomes, "crashed"), "success_ratio": share(outcomes, "reached"),
               "final_success_ratio": final_share(outcomes, "reached", LAST)}
    curves = {"episode_return": arr["returns"][: spec.episodes], "episode_outcome": outcomes,
              "episode_length": arr["lengths"][: spec.episodes],
              "episode_end_step": arr["end_steps"][: spec.episodes]}
    if spec.condition == prof.transfer_from:   # the transfer policy: the same runs in the 2-D world and the twin
        for backend in ("2d", "pybullet"):
            runs = transfer_runs(model, env, prof, spec.seed, backend, cond.map)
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
    settings: RunSettings
    condition_fields = ("case", "map")
    reads = ("analysis_epochs", "analysis_steps", "max_steps", "srl_batch", "tsne_points")


def heading_error(states: np.ndarray, target: np.ndarray) -> np.ndarray:
    """|bearing to the target − heading| in [0, π] for true states (x, y, θ, …)."""
    bearing = np.arctan2(target[..., 1] - states[:, 1], target[..., 0] - states[:, 0])
    return np.abs((bearing - states[:, 2] + np.pi) % (2 * np.pi) - np.pi)


def analysis_data(prof: Ch04Profile, unit: AnalysisUnit):
    """Random-exploration transitions for one analysis unit: random starts (the fixed start would leave most of
    the room unseen), the map's target 1 (targets 1 and 2, drawn per episode, for 'two_targets'), the reward of
    the case; and each transition's target."""
    from priorlib.srl import collect_random

    ids = TWO_TARGETS if unit.case == "two_targets" else (TARGET_ID,)
    reward = REWARD_ORIENTATION if unit.case == "orientation" else REWARD_DISTANCE
    env = chapter_env(prof, unit.map, map_starts=False, map_target_ids=ids, reward=reward)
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

    prof = spec.settings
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


def transfer_runs(model: Any, wrapper: Any, prof: Ch04Profile, seed: int, backend: str,
                  map_name: str = "ch4_env4") -> dict[str, Any]:
    """Run the trained policy unchanged (greedy; the training wrapper's frozen encoder and state scaling) from the
    map's start, ``prof.twin_runs`` times per light mode, in the 2-D world or the pybullet twin; outcome, steps,
    crash step and trajectory of each run."""
    from priorlib.envs.maps import load_map

    start0 = np.asarray(load_map(map_name).starts[0], dtype=float)
    rng = np.random.default_rng(seed + 7919)
    jitter = rng.uniform(-1, 1, (prof.twin_runs, 3)) * np.array([START_JITTER[0], START_JITTER[0], START_JITTER[1]])
    out: dict[str, Any] = {}
    for mode in TRANSFER_MODES:
        sched = LIGHTS_OFF if mode == "lights_off_on" else ()
        env = wrapper.single_env(chapter_env(prof, map_name, backend, light_schedule=sched))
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
    settings: RunSettings
    condition_fields = ("map",)
    reads = ("max_steps", "n_envs", "random_episodes")


def random_run(spec: RandomUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """``prof.random_episodes`` episodes of uniformly random commands: success and crash ratios."""
    prof = spec.settings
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
    cost = {"end_to_end": 3, "transfer_env4": 2, "true_pose": 0.25}   # per episode, measured
    return sorted(units, key=lambda u: -cost.get(u.condition, 1) * u.episodes)


def run_rl(store: ResultStore, prof: Ch04Profile, name: str = "rl") -> ExperimentRecord:
    """All DQN runs of Figs 4.5–4.8 and the transfer policies, in the record ``name``."""
    rec = store.experiment(name, _rl_params(prof), seeds=list(prof.seeds))
    run_units_parallel(store, rec, rl_units(prof), rl_run)
    rec.finish({c: {"crash_ratio": float(np.mean([rec.metrics(UnitKey(c, s))["crash_ratio"] for s in prof.seeds_of(c)])),
                    "final_success_ratio": float(np.mean([rec.metrics(UnitKey(c, s))["final_success_ratio"]
                                                          for s in prof.seeds_of(c)]))}
                for c in prof.conditions})
    return rec


def beside_profile(prof: Ch04Profile, dqn: str) -> Ch04Profile:
    """``prof`` with ``dqn`` as its DQN settings and only :data:`BESIDE_CONDITIONS` (those it runs), every seed."""
    from dataclasses import replace

    return replace(prof, dqn=dqn, dqn_beside=(), conditions=tuple(c for c in BESIDE_CONDITIONS if c in prof.conditions),
                   single_seed=(), two_seeds=())


def beside_name(dqn: str) -> str:
    """The record of the conditions trained beside the primary DQN under ``dqn``."""
    return f"rl_beside_{dqn}"


def run_beside(store: ResultStore, prof: Ch04Profile, dqn: str) -> ExperimentRecord:
    """Fusion and the true pose under the DQN settings ``dqn``, beside the primary ones: same seeds and episodes."""
    return run_rl(store, beside_profile(prof, dqn), beside_name(dqn))


def beside_text(rl: Any, beside: list[Any], prof: Ch04Profile) -> Any:
    """Fusion and the true pose under the primary DQN settings and under each of ``dqn_beside`` (``beside``: their
    records, in that order): the final success ratio (last :data:`LAST` episodes) and the crash ratio per seed."""
    from priorlib.report.text import RichText, text_table

    if not prof.dqn_beside:
        return RichText.of(f"No other DQN settings train beside the primary ({prof.dqn}) at the {prof.name} profile "
                           "(full: the learning presets' settings beside the thesis's).")
    rows = []
    for dqn, rec, sub in [(prof.dqn, rl, prof)] + [(d, r, beside_profile(prof, d))
                                                  for d, r in zip(prof.dqn_beside, beside)]:
        for c in BESIDE_CONDITIONS:
            if c not in prof.conditions:
                continue
            ms = [rec.metrics(UnitKey(c, s)) for s in sub.seeds_of(c)]
            rows.append((c, dqn, ", ".join(f"{m['final_success_ratio']:.2f}" for m in ms),
                         float(np.mean([m["final_success_ratio"] for m in ms])),
                         float(np.mean([m["crash_ratio"] for m in ms]))))
    return text_table(("condition", "DQN settings", f"final success per seed (last {LAST})", "mean", "crash ratio"),
                      sorted(rows), ("", "", "", ".3f", ".3f"))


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
    run_units_parallel(store, rec, analysis_units(prof), analysis_run)
    rec.finish({m: {"uncorrelated_components": [rec.metrics(UnitKey(condition("pca", m), s))["uncorrelated_components"]
                                                for s in prof.seeds]} for m in ANALYSIS_MAPS})
    return rec


# ---- curve bookkeeping the figures, the tables and the claims share ------------------------------------------
WINDOW = 50                 # episodes per window of the training curves
THRESHOLD_SHARE = 0.8       # "converged": the windowed success ratio first reaches 80 % of the reference's final
LAST = 200                  # the final success ratio: over the last 200 training episodes
COLLAPSE = 1e-8             # a State-Net "collapsed" when its held-out states' total variance is at most this


def windowed(outcomes: np.ndarray, outcome: str, window: int = WINDOW) -> np.ndarray:
    """Share of episodes with ``outcome`` (a name of :data:`~priorlib.agents.outcomes.OUTCOME_CODES`) in each
    trailing window (the first window - 1 episodes: so far)."""
    return trailing_share(outcomes, outcome, window)


def episodes_to(outcomes: np.ndarray, threshold: float, window: int = WINDOW) -> int:
    """Episodes until the trailing-window success ratio first reaches ``threshold`` (never: episodes + 1)."""
    at = first_reaching(outcomes, "reached", threshold, window)
    return len(outcomes) + 1 if at is None else at


def _outcomes(rl: Any, cond: str, seed: int, n: int | None = None) -> np.ndarray:
    o = rl.curve(UnitKey(cond, seed), "episode_outcome")
    return o if n is None else o[:n]


def final_success(rl: Any, cond: str, seeds: Any, n: int | None = None) -> np.ndarray:
    """Per seed, the success ratio over the last :data:`LAST` training episodes (of the first ``n``: all)."""
    return np.array([final_share(_outcomes(rl, cond, s, n), "reached", LAST) for s in seeds])


def random_success(rnd: Any, map_name: str = "ch4_env1") -> float:
    return float(np.mean(rnd.per_seed(map_name, "success_ratio")))


def crash_ratios(rl: Any, cond: str, seeds: Any, n: int) -> np.ndarray:
    """Per seed, the crash ratio over the first ``n`` training episodes."""
    return np.array([share(_outcomes(rl, cond, s, n), "crashed") for s in seeds])


def _iqm(x: np.ndarray) -> Any:
    from priorlib.stats import aggregate
    return aggregate(np.asarray(x, dtype=float))


def _common(prof: Ch04Profile, conds: Any) -> int:
    return min(prof.episodes_of(c) for c in conds)


def _dims(prof: Ch04Profile) -> dict[int, str]:
    out = {CONDITION_SPECS[c].state_dim: c for c in prof.conditions
           if c.startswith("srl_dim")}
    out[STATE_DIM] = "srl_fusion"
    return dict(sorted(out.items()))


def dim_seeds(prof: Ch04Profile) -> tuple[int, ...]:
    """The seeds every run of the state-size sweep has (the sweep may run fewer seeds than the main run)."""
    return min((prof.seeds_of(c) for c in _dims(prof).values()), key=len)


def table_4_2(rep: Any, seed: int) -> dict[str, dict[str, float]]:
    """PC × property correlations of the Env-1 State-Net of ``seed`` (PC1..PC4 rows)."""
    corr = rep.metrics(UnitKey(condition("pca", "ch4_env1"), seed))["correlations"]
    props = ("x", "y", "orientation", "distance")
    n = len(corr[props[0]])
    return {f"PC{i + 1}": {p: round(float(corr[p][i]), 2) for p in props} for i in range(n)}


FIGURE_NAMES = {"fig4.5": "fig4.5_sensor_modalities.png", "fig4.6": "fig4.6_new_vs_original_priors.png",
                "fig4.7": "fig4.7_state_dimension.png", "fig4.8": "fig4.8_pose_srl_end_to_end.png",
                "fig4.9": "fig4.9_reward_shaped_tsne.png", "fig4.10": "fig4.10_two_targets.png",
                "fig4.11": "fig4.11_transfer_lights_off.png"}
FIGURE_SOURCES = {"fig4.5": ("rl",), "fig4.6": ("rl",), "fig4.7": ("rl",), "fig4.8": ("rl",),
                  "fig4.9": ("representation",), "fig4.10": ("representation",), "fig4.11": ("rl",)}


# ---- tables for the notebook ----------------------------------------------------------------------------
THESIS_TABLE_4_1 = {"ch4_env1": 4, "ch4_env2": 4, "ch4_env3": 5, "ch4_env4": 4, "ch4_env5": 4}
#: Table 4.2 of the thesis (l. 6124-6129): Pearson correlation of PC1-4 with the true properties in Env-1.
THESIS_TABLE_4_2 = {"PC1": {"x": 0.86, "y": 0.24, "orientation": 0.18, "distance": -0.14},
                    "PC2": {"x": -0.28, "y": 0.68, "orientation": 0.7, "distance": 0.8},
                    "PC3": {"x": -0.32, "y": -0.17, "orientation": -0.37, "distance": 0.22},
                    "PC4": {"x": -0.1, "y": 0.19, "orientation": -0.09, "distance": 0.13}}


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
    last = min([LAST] + [prof.episodes_of(c) for c in prof.conditions])
    return text_table(("condition", "seeds", "episodes", "env steps", "crash ratio",
                       f"success, last {LAST}" if last == LAST else f"success, last min({LAST}, episodes)", "random policy"), rows,
                      ("", "d", "d", "d", ".3f", ".3f", ".3f"))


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
    thesis = THESIS_TABLE_4_2
    ours = table_4_2(rep, prof.seeds[0])
    props = ("x", "y", "orientation", "distance")
    rows = [(pc, *(f"{thesis[pc][p]:+.2f} / {ours[pc][p]:+.2f}" if pc in ours else f"{thesis[pc][p]:+.2f} / -"
                   for p in props)) for pc in thesis]
    return text_table(("PC (thesis / ours)",) + props, rows)


def transfer_seeds(prof: Ch04Profile) -> tuple[int, ...]:
    """The seeds whose policies drive in the twin: every seed of ``prof.transfer_from`` ((), where it does not run)."""
    return prof.seeds_of(prof.transfer_from) if prof.transfer_from in prof.conditions else ()


def transfer_map(prof: Ch04Profile) -> str:
    """The room of the transfer: the map ``prof.transfer_from`` trains in."""
    return CONDITION_SPECS[prof.transfer_from].map


def transfer_text(rl: Any, prof: Ch04Profile) -> str:
    """The transfer policies' runs in the 2-D world and the twin, per seed and light mode."""
    from priorlib.report.text import RichText, text_table
    if not transfer_seeds(prof):
        return RichText.of(f"Fig. 4.11 is not run at the {prof.name} profile: {TRANSFER_BUDGET}")
    rows = []
    for seed in transfer_seeds(prof):
        m = rl.metrics(UnitKey(prof.transfer_from, seed))
        for backend in ("2d", "pybullet"):
            for mode in TRANSFER_MODES:
                s = m[f"transfer_{backend}"][mode]
                rows.append((seed, backend, mode, s["runs"], s["reached"], s["crashed"], s["crashed_in_dark"],
                             s["timeout"], float(np.median(s["steps"]))))
    return text_table(("seed", "world", "lights", "runs", "reached", "crashed", "crashed in the dark", "timeout",
                       "median steps"), rows, ("d", "", "", "d", "d", "d", "d", "d", ".0f")) + \
        f"\n{prof.transfer_from} policies in {transfer_map(prof)}, run unchanged from its start (jittered)"


# ---- what full costs -----------------------------------------------------------------------------------
#: Training rates of one robot at the thesis's one gradient step per env step (``benchmarks/agents.py --part ch04``:
#: env steps / s on this project's 2-core machine, the other core busy).
FULL_RATES = {"srl": 422.7, "pose": 750.1, "end_to_end": 83.1}


def full_estimate(rl: ExperimentRecord, prof: Ch04Profile, full: Ch04Profile | None = None) -> dict[str, Any]:
    """Core-hours of ``full``'s DQN runs (its conditions, and :data:`BESIDE_CONDITIONS` under each of its
    ``dqn_beside``): their episodes × the mean episode length measured in this run (per kind of learner) ÷ the
    one-robot rates of :data:`FULL_RATES` (measured with the thesis's DQN; the learning preset's 256-256 networks are
    costlier per step, so the beside runs' share is a lower bound)."""
    full = full or PROFILES["full"]
    steps = {}
    for c in prof.conditions:
        kind = CONDITION_SPECS[c].kind
        ms = [rl.metrics(UnitKey(c, s)) for s in prof.seeds_of(c)]
        steps.setdefault(kind, []).extend(m["env_steps"] / max(1, m["episodes"]) for m in ms)
    length = {k: float(np.mean(v)) for k, v in steps.items()}
    seconds = 0.0
    runs = [c for c in full.conditions] + [c for d in full.dqn_beside for c in beside_profile(full, d).conditions]
    for c in runs:
        kind = CONDITION_SPECS[c].kind
        rate = FULL_RATES[kind]
        if not rate > 0:
            return {"core_hours": None, "reason": f"no measured one-robot rate for {kind}"}
        seconds += len(full.seeds_of(c)) * full.episodes_of(c) * length.get(kind, length["srl"]) / rate
    return {"core_hours": seconds / 3600, "days_on_2_cores": seconds / 3600 / 2 / 24,
            "hours_on_24_cores": seconds / 3600 / 24, "mean_episode_steps": length, "rates": dict(FULL_RATES)}


#: The least difference, in DQN's discounted return, between reaching and staying, and between staying and crashing
INCENTIVE_MARGIN = 20.0


def incentive_problems(prof: Ch04Profile, maps: tuple[str, ...] = ANALYSIS_MAPS, gamma: float = DQN_GAMMA,
                       margin: float = INCENTIVE_MARGIN) -> list[str]:
    """Where the chapter's constants break the ordering of :func:`reward_incentives` in discounted return: reaching
    along the straight line must beat crashing at once and staying to the step limit, and staying must beat
    crashing, each by ``margin``; one line per broken ordering (none: the constants pay for reaching in every
    map)."""
    out = []
    for m in maps:
        r = reward_incentives(prof, m, gamma)
        reach, stay, crash = r[f"reach, discounted (γ {gamma})"], r[f"stay, discounted (γ {gamma})"], r["crash at once"]
        if reach < crash + margin:
            out.append(f"{m}: reaching ({reach}) does not beat crashing at once ({crash}) by {margin}")
        if reach < stay + margin:
            out.append(f"{m}: reaching ({reach}) does not beat staying to the limit ({stay}) by {margin}")
        if stay < crash + margin:
            out.append(f"{m}: staying to the limit ({stay}) does not beat crashing at once ({crash}) by {margin}")
    return out


def reward_incentives(prof: Ch04Profile, map_name: str = "ch4_env1", gamma: float = DQN_GAMMA) -> dict[str, float]:
    """Returns of three ways to end an episode on ``map_name``'s task under Eq. 4.6 with the chapter's constants,
    undiscounted and discounted by DQN's γ: reach the target along the straight line at full speed (after turning to
    face it; obstacles ignored, so an upper bound), crash at once, or stay at the start until the step limit. A
    learner that cannot find the target must not do better crashing than wandering, and the straight-line reach must
    pay more than both (:func:`incentive_problems` checks every map)."""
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