"""Chapter 6 experiments, part E1: the five state / action representations of §6.5.3 on the pixel grids and the
camera arena, scored against the true grid and the true moves (Figs 6.10, 6.11, 6.13, B.1, B.2).

The chapter's choices the thesis leaves open, fixed here before any result was seen (reproduction spec ``ch06.md``
§11, its recommended values):

* the grids (D4–D8): open N × N grids with a fixed target in the top-right cell, uniform random starts, Eq. 6.13
  with r_reached = +1 and η = 1 on the Manhattan distance over 2 (N − 1); 4 actions (6 × 6, 5 × 5) or 8 (14 × 14);
  integer cells of 50 // N px; G5D's three distractors are absent from its representation data;
* the arena (D4, D17): our 5 m × 5 m reconstruction ``ch6_arena`` with its purple target cylinder fixed, the Pioneer
  P3-DX at a random start, a 48 × 48 camera (60°), 3 or 8 discrete actions, Eq. 6.14 with η = 0.05 / m,
  r_reached = +1, r_crashed = −10, d_min 0.3 m, 200 steps (crashing at once pays less than driving to the target
  from the farthest start: :func:`nav_incentives`);
* the data (D9): random-policy transitions, episodes capped at 50 (grids) and 200 (arena) steps, a random fifth
  held out for the metrics;
* the representations (D1–D3, D10–D12): :mod:`priorlib.homomorphism`'s trainer, stride-2 "same" convolutions,
  every ω = 1, hinge ε = 1 with batch-permutation negatives, no stopped gradients, the JSAE rows latent and
  reward-free;
* the agents' state (measured before any default run, ``benchmarks/ch06_learning.py``): the frozen φe's state
  standardised by the mean and standard deviation of its training data's states, for TD3 and DQN alike (the thesis
  does not say; unstandardised, latent TD3's actor ignored the state on G6 and took one move everywhere: greedy 7 of
  50; standardised: 50 of 50 in the optimal number of steps);
* the metrics (spec §7): on the held-out observations, the grid structure (trustworthiness of the cell means
  against the cells with 4 neighbours, Spearman ρ of pairwise distances, spread) and, for the latent-action methods,
  the action structure over every cell × action (decoder accuracy, silhouettes of ψe and ΔT̄ by action, Procrustes
  disparity of the per-action mean ΔT̄ against the true moves); in the arena the KNN-MSE of (x, y) (k = 20), GTC of
  (x, y, θ), spread and the first three principal components' ranges (Fig. 6.13's axes).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch as th

from priorlib.envs.tasks import CH6_REWARD, TASKS
from priorlib.experiments.ch06_profile import (ENV_METHODS, ENVS, GRID_ENVS, METHODS, PROFILES,  # noqa: F401
                                               Ch06Profile, deviations, make_profile)
from priorlib.profiles import RunSettings
from priorlib.report.executors import run_units_parallel
from priorlib.report.store import ExperimentRecord, ResultStore, Unit, UnitKey, condition

CHAPTER = "ch06"

#: Eq. 6.14's constants (spec D4): a crash costs more than the longest drive's accumulated −ηd.
NAV_REWARD = CH6_REWARD
#: The camera arena of §6.5.2 (``envs.tasks``' ch6_arena3 / ch6_arena8 without their action set: 3 or 8 commands).
ARENA = {k: v for k, v in TASKS["ch6_arena3"].items() if k != "actions"}
NAV_ACTIONS = {"arena3": "discrete3", "arena8": "discrete8"}
assert all(TASKS[f"ch6_{e}"]["actions"] == a for e, a in NAV_ACTIONS.items())
#: The discount every agent of the chapter uses (spec D14).
GAMMA = 0.99
KNN_K = 20


def is_grid(env_name: str) -> bool:
    """Whether ``env_name`` is one of the pixel grids."""
    if env_name not in ENVS:
        raise ValueError(f"unknown chapter-6 environment {env_name!r}; available: {', '.join(ENVS)}")
    return env_name in GRID_ENVS


def obs_key(env_name: str) -> str:
    """The image entry of the environment's Dict observation."""
    return "image" if is_grid(env_name) else "camera"


def make_env(env_name: str, distractors: int | None = None, max_steps: int | None = None):
    """One environment of the chapter; ``distractors`` / ``max_steps`` override the grid's or arena's."""
    if is_grid(env_name):
        from priorlib.mdp.pixel_grid import PixelGridEnv, grid_config

        kw = {} if max_steps is None else {"max_steps": max_steps}
        if distractors is not None:
            kw["distractors"] = distractors
        return PixelGridEnv(grid_config(env_name, **kw))
    from priorlib.envs.tasks import make_env as make_task_env

    return make_task_env(f"ch6_{env_name}", flatten=False, **({} if max_steps is None else {"max_steps": max_steps}))


def data_env(prof: Ch06Profile, env_name: str):
    """The environment the random transitions come from: the episode cap of D9, and no distractors (G5D's are
    unseen by the representations)."""
    if is_grid(env_name):
        return make_env(env_name, distractors=0, max_steps=prof.grid_episode_steps)
    return make_env(env_name, max_steps=prof.nav_episode_steps)


def srl_data(prof: Ch06Profile, env_name: str, seed: int):
    """The environment's random-policy transitions (G5D without its distractors), with true states."""
    from priorlib.srl.data import TRUE_STATE_NAMES, collect_random, navigation_state

    if is_grid(env_name):
        from priorlib.mdp.pixel_grid import GRID_STATE_NAMES, grid_true_state

        env = data_env(prof, env_name)
        data = collect_random(env, prof.srl_steps, seed, true_state=grid_true_state)
        data.state_names = GRID_STATE_NAMES
    else:
        env = data_env(prof, env_name)
        data = collect_random(env, prof.srl_steps, seed, true_state=navigation_state)
        data.state_names = TRUE_STATE_NAMES
    env.close()
    return data, env.observation_space, int(env.action_space.n)


def srl_config(prof: Ch06Profile, method: str, env_name: str, seed: int, batch: int | None = None):
    """Table 6.1's settings for ``method`` at the profile's budget."""
    from priorlib.homomorphism import HomConfig

    return HomConfig(method=method, obs_key=obs_key(env_name), channels=tuple(prof.channels),
                     batch_size=batch or prof.srl_batch, epochs=prof.epochs_for(env_name), seed=seed)


@dataclass(frozen=True)
class SRLUnit(Unit):
    """One representation method trained on one environment's data for one seed."""

    method: str
    env: str
    seed: int
    settings: RunSettings
    condition_fields = ("method", "env")
    reads = ("channels", "grid_episode_steps", "nav_episode_steps", "rl_envs", "srl_batch", "srl_epochs",
             "srl_epochs_by_env", "srl_steps")


def grid_moves(env) -> np.ndarray:
    """The (dx, dy) of each of the grid's discrete actions."""
    return np.asarray(env.moves, dtype=float)


def encode_images(model, key: str, images: np.ndarray) -> np.ndarray:
    """φe of a stack of images."""
    from priorlib.srl import encode

    return encode(model.encoder, {key: images})


def grid_scores(model, s: np.ndarray, states: np.ndarray, env_name: str) -> tuple[dict, dict]:
    """The grid-structure metrics of the held-out states ``s`` (true ``states`` beside them) and, for the
    latent-action methods, the action structure over every cell × action; their arrays."""
    from priorlib.homomorphism import action_structure, grid_structure, latent_actions, recovers_grid

    key = obs_key(env_name)
    g = grid_structure(s, states[:, :2].astype(int))
    metrics: dict[str, Any] = {"trustworthiness": g.trustworthiness, "rank_correlation": g.rank_correlation,
                               "spread": g.spread, "cells_scored": g.n_cells, "recovers_grid": recovers_grid(g)}
    env = make_env(env_name, distractors=0)
    all_cells, images = env.cell_images()
    s_cells = encode_images(model, key, images)
    out = latent_actions(model, s_cells)
    curves = {"cells": all_cells, "cell_states": s_cells, "delta": out["delta"], "pair_action": out["action"]}
    if model.latent_actions:
        a = action_structure(out["latent_action"], out["delta"], out["action"], grid_moves(env), out["decoded"])
        metrics |= {"decoder_accuracy": a.decoder_accuracy, "silhouette_actions": a.silhouette_actions,
                    "silhouette_transitions": a.silhouette_transitions,
                    "procrustes_disparity": a.procrustes_disparity}
        curves |= {"latent_action": out["latent_action"], "decoded": out["decoded"]}
    return metrics, curves


def nav_scores(s: np.ndarray, states: np.ndarray) -> tuple[dict, dict]:
    """The arena's metrics of the held-out states ``s``: KNN-MSE of (x, y), GTC of (x, y, θ), spread, the first three
    PCs' ranges."""
    from priorlib.homomorphism import pc_ranges
    from priorlib.srl import gtc, knn_mse

    metrics = {"knn_mse_xy": knn_mse(s, states[:, :2], k=min(KNN_K, len(s) - 1)),
               "gtc_pose": gtc(s, states[:, :3]), "spread": float(s.std(axis=0).mean()),
               "pc_ranges": pc_ranges(s, 3).tolist()}
    return metrics, {"true_states": states}


def srl_run(spec: SRLUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Train one method on 80 % of the environment's random transitions and score the held-out fifth; the curves
    hold the held-out latents' first principal components, their rewards, the per-epoch losses and the model's
    parameters (``param.<name>``: E2's policies reload the frozen encoder and decoder from them)."""
    from priorlib.homomorphism import train_homomorphism
    from priorlib.srl import principal_components
    from priorlib.srl.data import held_out_split
    from priorlib.srl.wrapper import standardisation

    prof = spec.settings
    th.set_num_threads(1)
    data, obs_space, n_actions = srl_data(prof, spec.env, spec.seed)
    train_idx, test_idx = held_out_split(len(data), spec.seed)
    cfg = srl_config(prof, spec.method, spec.env, spec.seed, batch=min(prof.srl_batch, len(train_idx)))
    model, history = train_homomorphism(data.subset(train_idx), obs_space, n_actions, cfg)
    key = obs_key(spec.env)
    s = encode_images(model, key, data.obs[key][test_idx])
    states = data.states[test_idx]
    scores = grid_scores(model, s, states, spec.env) if is_grid(spec.env) else nav_scores(s, states)
    shift, scale = standardisation(encode_images(model, key, data.obs[key][train_idx]))
    metrics = {"method": spec.method, "env": spec.env, "seed": spec.seed, "transitions": len(data),
               "epochs": cfg.epochs, "n_actions": n_actions, **scores[0],
               "final_losses": {k: float(v[-1]) for k, v in history.items()}}
    curves = {"pc": principal_components(s, 2 if is_grid(spec.env) else 3), "reward": data.rewards[test_idx],
              **scores[1], **{f"loss_{k}": np.asarray(v) for k, v in history.items()},
              "state.shift": shift, "state.scale": scale}
    if serves_agents(prof, spec.method, spec.env):
        curves |= {f"param.{k}": v.numpy() for k, v in model.state_dict().items()}
        curves |= {NORM_SHIFT: shift, NORM_SCALE: scale}         # the model's own standardisation, kept beside it
    return metrics, curves


#: The standardisation stored with a model's parameters (the agents read these, so a model and its scaling travel
#: together even when the parameters were computed again on another machine).
NORM_SHIFT, NORM_SCALE = "param.state_shift", "param.state_scale"


def serves_agents(prof: Ch06Profile, method: str, env_name: str) -> bool:
    """Whether E2's agents use this representation (its parameters are then kept, unpublished: 0.7–2.8 MB a model)."""
    return env_name in prof.rl_envs and method in RL_METHOD.values()


def srl_units(prof: Ch06Profile) -> list[SRLUnit]:
    """Every (method, environment, seed) of the profile, the costliest first (the arena's camera images)."""
    units = [SRLUnit(m, e, s, prof) for e in prof.envs for m in ENV_METHODS[e] for s in prof.seeds]
    return sorted(units, key=lambda u: 0 if is_grid(u.env) else -1)


def run_srl(store: ResultStore, prof: Ch06Profile) -> ExperimentRecord:
    """E1: every representation of the profile."""
    from priorlib.homomorphism import HomConfig

    params = {"arena": ARENA, "nav_actions": NAV_ACTIONS, "srl_steps": prof.srl_steps,
              "episode_steps": {"grid": prof.grid_episode_steps, "nav": prof.nav_episode_steps},
              "config": HomConfig(channels=tuple(prof.channels), batch_size=prof.srl_batch,
                                  epochs=prof.srl_epochs).record(),
              "env_methods": {e: list(ENV_METHODS[e]) for e in prof.envs},
              "epochs": {e: prof.epochs_for(e) for e in prof.envs}}
    rec = store.experiment("representations", params, seeds=list(prof.seeds), unpublished=UNPUBLISHED)
    run_units_parallel(store, rec, srl_units(prof), srl_run)
    pending = set(pending_policy_representations(store, prof))
    missing = {u.key: u for u in srl_units(prof) if u.key in pending and not has_model(rec, u.key)}
    if missing:
        retrain_models(store, rec, missing)
    return rec


def has_model(rec: ExperimentRecord, key: Any) -> bool:
    """Whether the unit's model parameters (and their standardisation) are in this checkout."""
    return NORM_SHIFT in rec.curve_names(key)


def retrain_models(store: ResultStore, rec: ExperimentRecord, units: dict[Any, SRLUnit]) -> None:
    """Train again the representations whose parameters unfinished agents need but this checkout lacks (the
    unpublished file is not committed), attaching only their parameters: the published metrics stay as they are.
    Says so when a model comes out different from the published one (training is not bit-identical across CPUs)."""
    import tempfile
    import warnings

    print(f"{rec.chapter}/{rec.name}: {len(units)} representation(s) trained again for the agents: their parameters "
          f"are not in {rec.unpublished_path}", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        scratch = ResultStore(store.chapter, store.profile, root=Path(tmp)).experiment(
            rec.name, rec.parameters, rec.seeds, unpublished=UNPUBLISHED)
        run_units_parallel(store, scratch, list(units.values()), srl_run)
        for key in units:
            gap = float(np.max(np.abs(scratch.curve(key, "state.shift") - rec.curve(key, "state.shift"))))
            if gap > 1e-6:
                warnings.warn(f"representation {key} trained again differs from the published one (state mean max "
                              f"|Δ| {gap:.3g}): its agents use the new model, the published E1 metrics are the old "
                              f"one's", stacklevel=2)
            rec.attach(key, {n: scratch.curve(key, n) for n in scratch.curve_names(key) if n.startswith(UNPUBLISHED)})


#: E1's curves kept out of the published results: the models' parameters (the agents reload them).
UNPUBLISHED = ("param.",)


def pending_policy_representations(store: ResultStore, prof: Ch06Profile) -> list[Any]:
    """The E1 unit keys whose models an unfinished E2 unit needs."""
    rec = store.experiment("policies", rl_parameters(prof), seeds=list(prof.rl_seeds))
    return sorted({_e1_key(RL_METHOD[u.algo], u.env, representation_seed(prof, u.seed)) for u in rl_unit_specs(prof)
                   if not rec.done(u.key)}, key=str)


def model_from_curves(curves: Any, method: str, env_name: str, seed: int, prof: Ch06Profile):
    """A trained (frozen) E1 model rebuilt from its ``param.<name>`` arrays (``curves`` maps a name to its array)."""
    from priorlib.homomorphism import make_model

    env = make_env(env_name, distractors=0)
    model = make_model(srl_config(prof, method, env_name, seed), env.observation_space, int(env.action_space.n))
    env.close()
    model.load_state_dict({k: th.as_tensor(np.asarray(curves(f"param.{k}"))) for k in model.state_dict()})
    return model.eval()


def load_model(rec: ExperimentRecord, method: str, env_name: str, seed: int, prof: Ch06Profile):
    """The trained (frozen) model of one E1 unit of ``rec``, rebuilt from its stored parameters."""
    key = UnitKey(condition(method, env_name), seed)
    return model_from_curves(lambda name: rec.curve(key, name), method, env_name, seed, prof)


def nav_incentives(gamma: float = GAMMA) -> dict[str, float]:
    """Eq. 6.14's returns from the arena's farthest start: crashing at once against driving straight to the target at
    full speed (obstacles ignored), discounted by ``gamma``."""
    from priorlib.envs.maps import load_map
    from priorlib.envs.robots import CONTROL_DT, ROBOTS

    spec = load_map(ARENA["map"])
    target = np.asarray(spec.targets[0], float)
    corners = np.array([[0, 0], [spec.size[0], 0], [0, spec.size[1]], spec.size], float)
    far = corners[np.argmax(np.linalg.norm(corners - target, axis=1))]
    robot = ROBOTS[ARENA["robot"]]
    step = robot.v_max * CONTROL_DT
    d0 = float(np.linalg.norm(far - target)) - robot.radius
    n = int(np.ceil((d0 - ARENA["d_min"]) / step))
    ds = d0 - step * np.arange(1, n)
    drive = float(sum(-NAV_REWARD["eta"] * d * gamma ** t for t, d in enumerate(ds))
                  + NAV_REWARD["r_reached"] * gamma ** (n - 1))
    return {"start_distance_m": d0, "steps_to_reach": n, "drive_return": drive,
            "crash_return": float(NAV_REWARD["r_crashed"])}


# ---- E2's agents (Table 6.2 and spec D14): latent TD3 on ours, DQN on MDP-H ------------------------------------
RL_ALGOS = ("td3_latent", "dqn_mdph")
#: The representation each agent's state comes from (§6.5.4: the DQN baseline runs on [87]'s latent state).
RL_METHOD = {"td3_latent": "ours", "dqn_mdph": "mdp_h"}


def agent_config(algo: str):
    """Table 6.2's settings with spec D14's: 2 × 256 networks, Adam 5e-4, batch 64, γ 0.99, buffer 100k, learning
    after 1000 steps, one gradient step per env step; TD3 with Gaussian σ 0.35 on ā, τ 0.005, policy delay 2; DQN
    with a constant ε of 0.25 and its target updated every 500 steps."""
    from priorlib.agents.config import AgentConfig

    common = dict(net_arch=(256, 256), learning_rate=5e-4, batch_size=64, gamma=GAMMA, buffer_size=100_000,
                  learning_starts=1000, train_freq=1, gradient_steps=1)
    if algo == "td3_latent":
        return AgentConfig("td3", critic_learning_rate=5e-4, tau=0.005, action_noise="normal", noise_sigma=0.35,
                           **common)
    if algo == "dqn_mdph":
        return AgentConfig("dqn", target_update_interval=500, exploration_fraction=1e-6, exploration_final_eps=0.25,
                           extra={"exploration_initial_eps": 0.25}, **common)
    raise ValueError(f"unknown chapter-6 agent {algo!r}; available: {', '.join(RL_ALGOS)}")


def rl_env(algo: str, env_name: str, model, distractors: int | None = None, shift: Any = None, scale: Any = None):
    """The environment ``algo`` learns in: the frozen φe's state, (s̄ − shift) / scale (each distinct grid image
    encoded once), and for TD3 the 5-D latent actions decoded by δd."""
    from priorlib.homomorphism import CachedEncoderObs, LatentActionEnv
    from priorlib.srl.wrapper import FrozenEncoderObs

    if algo not in RL_ALGOS:
        raise ValueError(f"unknown chapter-6 agent {algo!r}; available: {', '.join(RL_ALGOS)}")
    env = make_env(env_name, distractors=distractors)
    env = (CachedEncoderObs if is_grid(env_name) else FrozenEncoderObs)(env, model.encoder, shift=shift, scale=scale)
    if algo == "td3_latent":
        if not model.latent_actions:
            raise ValueError(f"latent TD3 needs a model with latent actions (ours), got {model.method!r}")
        env = LatentActionEnv(env, model.action_decoder)
    return env


# ---- what the claims and the figures share (the rules themselves: ch06_claims) ------------------------------
T_MIN, RHO_MIN = 0.90, 0.80          # "recovers the grid": trustworthiness and rank correlation (spec §7)


def _e1_key(method: str, env_name: str, seed: int) -> Any:
    return UnitKey(condition(method, env_name), seed)


#: Fig. 6.13's axis ranges (PC1, PC2, PC3) per method, read off the thesis's tick labels (spec §6).
THESIS_PC_RANGES = {"ours": ((-30, 30), (-7.5, 12.5), (-3, 4)), "mdp_h": ((-30, 30), (-2, 4), (-4, 4)),
                    "d_mdp": ((-2, 3), (-0.75, 0.75), (-0.6, 0.8)), "jsae": ((-0.06, 0.08), (-0.03, 0.04),
                                                                            (-0.02, 0.02)),
                    "jsae_c": ((-40, 60), (-4, 6), (-2, 4))}
# ---- E2: latent TD3 against DQN (Figs 6.12, 6.14) -------------------------------------------------------------
CURVE_BINS = 50          # env-step bins of the training curves (spec §7)
EVAL_SEED = 10_000       # the final greedy tests' starts: reset(seed=EVAL_SEED + i)


def representation_seed(prof: Ch06Profile, rl_seed: int) -> int:
    """The E1 seed whose representation an RL seed uses (spec D13: RL seed s takes SRL seed s mod their count)."""
    return prof.seeds[rl_seed % len(prof.seeds)]


@dataclass(frozen=True)
class RLUnit(Unit):
    """One agent (latent TD3 or DQN) in one environment for one seed, on the frozen E1 model whose parameters and
    state standardisation it carries (``params``: name → array, not part of its identity)."""

    algo: str
    env: str
    seed: int
    settings: RunSettings
    params: dict = field(default_factory=dict, compare=False, repr=False)
    condition_fields = ("algo", "env")
    reads = ("channels", "eval_starts", "rl_steps", "seeds", "srl_batch", "srl_epochs", "srl_epochs_by_env")


def greedy_test(policy: Any, env: Any, starts: int) -> dict[str, float]:
    """``policy`` (anything with SB3's ``predict``) from ``starts`` seeded random starts: the share reaching the
    target and the mean episode length."""
    from priorlib.agents.training import evaluate

    res = evaluate(policy, env, starts, seed=EVAL_SEED)
    return {"success": res.get("reached_ratio", 0.0), "mean_steps": res["mean_length"]}


def rl_run(spec: RLUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Train the agent on the frozen representation for the environment's budget; per-episode lengths and outcomes
    over training, then the greedy test (G5D with its three distractors, as in training)."""
    from priorlib.agents.training import train_logged

    prof = spec.settings
    th.set_num_threads(1)
    model = model_from_curves(spec.params.__getitem__, RL_METHOD[spec.algo], spec.env,
                              representation_seed(prof, spec.seed), prof)
    norm = {"shift": spec.params[NORM_SHIFT], "scale": spec.params[NORM_SCALE]}
    env = rl_env(spec.algo, spec.env, model, **norm)
    agent, log = train_logged(agent_config(spec.algo), env, prof.steps_for(spec.env), spec.seed)
    arr = log.arrays()
    test = greedy_test(agent, rl_env(spec.algo, spec.env, model, **norm), prof.eval_starts)
    metrics = {"algo": spec.algo, "env": spec.env, "seed": spec.seed,
               "representation_seed": representation_seed(prof, spec.seed), "env_steps": int(agent.num_timesteps),
               "episodes": int(len(arr["lengths"])), "test_success": test["success"],
               "test_mean_steps": test["mean_steps"]}
    curves = {"episode_length": arr["lengths"], "episode_outcome": arr["outcomes"],
              "episode_end_step": arr["end_steps"]}
    return metrics, curves


@dataclass(frozen=True)
class RandomUnit(Unit):
    """The uniform random policy's greedy-test score in one environment (the learners' bar)."""

    env: str
    seed: int
    settings: RunSettings
    condition_fields = ("env",)
    reads = ("eval_starts",)


def random_run(spec: RandomUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    from priorlib.agents.training import RandomPolicy

    env = make_env(spec.env)
    test = greedy_test(RandomPolicy(env.action_space, spec.seed), env, spec.settings.eval_starts)
    env.close()
    return {"env": spec.env, "seed": spec.seed, "test_success": test["success"],
            "test_mean_steps": test["mean_steps"]}, {}


def rl_unit_specs(prof: Ch06Profile) -> list[RLUnit]:
    """Every (agent, environment, RL seed) without its model, the camera arena first, TD3 (the slower) first."""
    units = [RLUnit(algo, e, s, prof) for e in prof.rl_envs for algo in RL_ALGOS for s in prof.rl_seeds]
    return sorted(units, key=lambda u: (0 if is_grid(u.env) else -1, u.algo != "td3_latent"))


def rl_units(prof: Ch06Profile, srl: ExperimentRecord, done: Any = None) -> list[RLUnit]:
    """Every (agent, environment, RL seed), each carrying its E1 model's parameters (not loaded for the units
    ``done(key)`` says have finished)."""
    units = []
    for u in rl_unit_specs(prof):
        if done is not None and done(u.key):
            units.append(u)
            continue
        key = _e1_key(RL_METHOD[u.algo], u.env, representation_seed(prof, u.seed))
        if not has_model(srl, key):
            raise KeyError(f"the parameters of representation {key} are not stored ({srl.unpublished_path}); run "
                           f"run_srl first (it trains again the representations unfinished agents need)")
        units.append(replace(u, params={n: srl.curve(key, n) for n in srl.curve_names(key) if n.startswith("param.")}))
    return units


def run_random(store: ResultStore, prof: Ch06Profile) -> ExperimentRecord:
    rec = store.experiment("random_policy", {"eval_starts": prof.eval_starts, "eval_seed": EVAL_SEED},
                           seeds=[0])
    store.run_units(rec, [RandomUnit(e, 0, prof) for e in prof.rl_envs], random_run)
    return rec


def rl_parameters(prof: Ch06Profile) -> dict[str, Any]:
    """E2's recorded parameters."""
    return {"agents": {a: agent_config(a).record() for a in RL_ALGOS}, "representation": RL_METHOD,
            "steps": {e: prof.steps_for(e) for e in prof.rl_envs}, "eval_starts": prof.eval_starts,
            "eval_seed": EVAL_SEED, "representation_seeds": {s: representation_seed(prof, s) for s in prof.rl_seeds}}


def run_rl(store: ResultStore, prof: Ch06Profile, srl: ExperimentRecord) -> ExperimentRecord:
    """E2: every agent in every environment on every RL seed."""
    rec = store.experiment("policies", rl_parameters(prof), seeds=list(prof.rl_seeds))
    run_units_parallel(store, rec, rl_units(prof, srl, rec.done), rl_run)
    return rec


def binned_curve(values: np.ndarray, end_steps: np.ndarray, total: int, bins: int = CURVE_BINS) -> np.ndarray:
    """The mean of ``values`` (one per training episode) in ``bins`` equal env-step bins by each episode's end step.
    A bin where no episode ended lies inside one episode: it takes that episode's value (the first episode ending
    after the bin; after the last end, the last episode's); NaN only when no episode ended at all."""
    values, end_steps = np.asarray(values, float), np.asarray(end_steps, float)
    if len(values) != len(end_steps):
        raise ValueError(f"values ({len(values)}) and end_steps ({len(end_steps)}) differ in length")
    idx = np.clip(((end_steps - 1) * bins // total).astype(int), 0, bins - 1)
    out = np.full(bins, np.nan)
    for b in range(bins):
        if (idx == b).any():
            out[b] = values[idx == b].mean()
    empty = np.flatnonzero(np.isnan(out))
    if len(values) and len(empty):
        order = np.argsort(idx, kind="stable")
        first_after = np.minimum(np.searchsorted(idx[order], empty, side="right"), len(values) - 1)
        out[empty] = values[order][first_after]
    return out


def seed_curves(rec: Any, algo: str, env_name: str, prof: Ch06Profile) -> np.ndarray:
    """(seeds, bins): mean episode length per bin on the grids, the share of episodes reaching the target in the
    arena (outcome ``"reached"``, :func:`priorlib.agents.outcomes.outcome_mask`)."""
    from priorlib.agents.outcomes import outcome_mask

    rows = []
    for s in prof.rl_seeds:
        key = UnitKey(condition(algo, env_name), s)
        v = rec.curve(key, "episode_length") if is_grid(env_name) else \
            outcome_mask(rec.curve(key, "episode_outcome"), "reached").astype(float)
        rows.append(binned_curve(v, rec.curve(key, "episode_end_step"), prof.steps_for(env_name)))
    return np.array(rows)


def auc(curves: np.ndarray) -> np.ndarray:
    """Each seed's area under its curve: the mean over its bins."""
    return np.nanmean(curves, axis=1)


def best_k(scores: np.ndarray, k: int, lower_is_better: bool) -> np.ndarray:
    """Indices of the ``k`` best seeds by ``scores`` (the thesis's best-3 protocol, spec D15)."""
    order = np.argsort(scores if lower_is_better else -scores, kind="stable")
    return order[:k]


def auc_summary(rl: Any, env_name: str, prof: Ch06Profile) -> dict[str, Any]:
    """Per agent: every seed's AUC, the best-k seeds and their mean, the median over all seeds, the mean (Student-t)
    and the IQM (rliable's stratified bootstrap) with their 95 % intervals; and ``p_td3_better``, rliable's
    probability that a TD3 seed's AUC is better than a DQN seed's, with its interval."""
    from priorlib.stats import aggregate, probability_of_improvement

    lower = is_grid(env_name)
    out: dict[str, Any] = {}
    for algo in RL_ALGOS:
        a = auc(seed_curves(rl, algo, env_name, prof))
        best = best_k(a, prof.best_k, lower)
        out[algo] = {"auc": a.tolist(), "best_seeds": [prof.rl_seeds[i] for i in best],
                     "best_mean": float(a[best].mean()), "median": float(np.median(a)),
                     "mean_ci": str(aggregate(a, "mean")), "iqm_ci": str(aggregate(a, "iqm"))}
    sign = -1.0 if lower else 1.0
    out["p_td3_better"] = str(probability_of_improvement(sign * np.asarray(out["td3_latent"]["auc"]),
                                                         sign * np.asarray(out["dqn_mdph"]["auc"])))
    return out


FIGURE_NAMES = {"fig6.8": "fig6.8_observations.png", "fig6.10": "fig6.10_latent_states_14x14.png",
                "fig6.11": "fig6.11_latent_actions_transitions.png", "fig6.12": "fig6.12_steps_over_training.png",
                "fig6.13": "fig6.13_latent_states_navigation.png", "fig6.14": "fig6.14_success_ratio.png",
                "figB.1": "figB.1_latent_actions_6x6.png", "figB.2": "figB.2_latent_states_6x6.png"}
FIGURE_SOURCES = {"fig6.8": ("priorlib/mdp/pixel_grid.py", "data/maps/ch6_arena.json"),
                  "fig6.10": ("representations",), "fig6.11": ("representations",), "fig6.12": ("policies",),
                  "fig6.13": ("representations",), "fig6.14": ("policies",), "figB.1": ("representations",),
                  "figB.2": ("representations",)}

GRID_COLUMNS = ("trustworthiness", "rank_correlation", "spread", "decoder_accuracy", "silhouette_actions",
                "silhouette_transitions", "procrustes_disparity")
NAV_COLUMNS = ("knn_mse_xy", "gtc_pose", "spread")


def srl_text(srl: Any, prof: Ch06Profile) -> str:
    """E1 per environment and method, mean over the seeds: the grid scores (grids) or the arena's (arena); '—'
    where a method has no latent actions."""
    from priorlib.report.text import join, text_table

    out = []
    for grid, cols in ((True, GRID_COLUMNS), (False, NAV_COLUMNS)):
        rows = []
        for e in [e for e in prof.envs if is_grid(e) == grid]:
            for m in ENV_METHODS[e]:
                ms = [srl.metrics(_e1_key(m, e, s)) for s in prof.seeds]
                rows.append((e, m, *("—" if c not in ms[0] else f"{np.mean([x[c] for x in ms]):.3f}" for c in cols)))
        if rows:
            out.append(text_table(("env", "method", *cols), rows))
    return f"mean over {len(prof.seeds)} seed(s), held-out observations\n" + join("\n\n", out)


def rl_text(rl: Any, rnd: Any, prof: Ch06Profile) -> str:
    """E2 per environment and agent: AUC (best-k mean, median, mean with its 95 % interval), greedy test success and
    steps (mean over seeds), and the random policy's success."""
    from priorlib.report.text import text_table

    rows = []
    summaries = {e: auc_summary(rl, e, prof) for e in prof.rl_envs}
    for e in prof.rl_envs:
        s = summaries[e]
        bar = rnd.metrics(UnitKey(e, 0))["test_success"]
        for a in RL_ALGOS:
            ms = [rl.metrics(UnitKey(condition(a, e), seed)) for seed in prof.rl_seeds]
            rows.append((e, a, f"{s[a]['best_mean']:.3f}", f"{s[a]['median']:.3f}", s[a]["iqm_ci"],
                         f"{np.mean([m['test_success'] for m in ms]):.2f}",
                         f"{np.mean([m['test_mean_steps'] for m in ms]):.1f}", f"{bar:.2f}"))
    better = "\n".join(f"{e}: P(a TD3 seed's AUC is better than a DQN seed's) = {summaries[e]['p_td3_better']}"
                       for e in prof.rl_envs)
    return (f"AUC: grids mean training-episode length (lower is better), arena share of episodes reaching the target "
            f"(higher is better); best {prof.best_k} of {len(prof.rl_seeds)} seeds\n{better}\n" +
            text_table(("env", "agent", f"AUC best {prof.best_k}", "AUC median", "AUC IQM [95 % CI]",
                        "greedy success", "greedy steps", "random success"), rows))


def settings_text(prof: Ch06Profile) -> str:
    """Tables 6.1 and 6.2: the thesis's settings beside this profile's."""
    from priorlib.report.text import text_table

    cfg = srl_config(prof, "ours", "g14", 0)
    epochs = ", ".join(f"{e} {prof.epochs_for(e)}" for e in prof.envs)
    t61 = [("latent state", "10", cfg.state_dim), ("latent action", "5", cfg.action_dim),
           ("learning rate", "5e-4", f"{cfg.learning_rate:g}"), ("batch", "256", prof.srl_batch),
           ("epochs", "100", epochs), ("optimiser", "Adam", "Adam"),
           ("φe convolutions", "32 / 64 (strides not given)", f"{prof.channels[0]} / {prof.channels[1]}, stride 2"),
           ("data", "not given", f"{prof.srl_steps} random transitions, a fifth held out")]
    td3, dqn = agent_config("td3_latent"), agent_config("dqn_mdph")
    t62 = [("TD3 networks", "2 × 256", f"{len(td3.net_arch)} × {td3.net_arch[0]}"),
           ("TD3 lr actor / critic", "5e-4 / 5e-4", f"{td3.learning_rate:g} / {td3.critic_learning_rate:g}"),
           ("TD3 exploration", "Gaussian σ 0.35", f"Gaussian σ {td3.noise_sigma}"),
           ("DQN lr", "5e-4", f"{dqn.learning_rate:g}"), ("DQN ε", "0.25", f"{dqn.exploration_final_eps} throughout"),
           ("batch", "64", f"{td3.batch_size} / {dqn.batch_size}"), ("γ", "not given", GAMMA),
           ("seeds", "10 (figures: best 3)", f"{len(prof.rl_seeds)} (best {prof.best_k} and all)"),
           ("env steps", "not given", ", ".join(f"{e} {prof.steps_for(e)}" for e in prof.rl_envs))]
    dev = deviations(prof)
    dev_text = "\n".join(f"* {d}" for d in dev) if dev else "none: the thesis's scale"
    return ("Table 6.1 (representations)\n" + text_table(("setting", "thesis", "ours"), t61, align="<<<") +
            "\n\nTable 6.2 (agents)\n" + text_table(("setting", "thesis", "ours"), t62, align="<<<") +
            f"\n\nDepartures from the thesis at the {prof.name} profile (ch06_profile.deviations; the 6.setup row "
            f"states the same list)\n" + dev_text)
