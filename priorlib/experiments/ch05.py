"""Chapter 5 experiments: robotics priors for continuous actions (Eqs 5.1–5.5), Table 5.1 against three baselines.

The chapter's choices the thesis leaves open are fixed here, before any result was seen (reproduction spec
``ch04_ch05.md`` §2.6, its recommended values unless said):

* the task: chapter 4's Env-1 (4 m × 4 m), TurtleBot3, continuous (v, ω) with v ∈ [0, 1] and ω ∈ [−1, 1] of the
  robot's limits (v through SB3's squashing: forward only), a 32×24 camera (60°) and a 40-beam 360° LiDAR; reward
  Eq. 5.6 with ζ = 10, r_reached = +10, r_crashed = −10, a timeout paid and ended like a crash, d_min = 0.4 m, 600
  steps (the public chapter-5 code's values; the same task as ``envs.tasks.TASKS["ch5_env1"]``); the target is not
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
* the auto-encoder: latent 20, 200 epochs, a decoder per modality;
* every method: the State-Net of Fig. 5.2 (chapter 4's: a CNN for the camera, a 1-D convolution for the LiDAR, a
  mixing layer) with state dimension 5 (the AE 20), Adam 5e-4, batch 256, 20 epochs, L2 1e-3 (ω5 = 1);
* Table 5.1's metrics on the held-out states against the true (x, y) in metres: mean GTC, KNN-MSE with k = 20
  (m²), LRE (held-out linear-regression MSE, m²; the thesis does not define it); (x, y, θ) GTC beside them.

The chapter's departures from the thesis ([83] not run, our simulator and twin, and each profile's budgets) are data,
stated once: :func:`priorlib.experiments.ch05_profile.deviations`. The claim rules live in
:mod:`priorlib.experiments.ch05_claims`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import torch as th

from priorlib.agents.outcomes import final_share, share
from priorlib.envs.tasks import CH5_REWARD, TASKS
from priorlib.experiments.ch05_profile import (BESIDE_AGENTS, METHODS, PROFILES, RL_AGENTS, RL_MAPS,  # noqa: F401
                                               SEQUENCE_MAPS, THESIS_SEQUENCE_MAPS, Ch05Profile, deviations,
                                               deviations_text, make_profile, sequence_maps)
from priorlib.profiles import RunSettings
from priorlib.report.executors import run_units_parallel
from priorlib.report.store import ExperimentRecord, ResultStore, Unit, UnitKey, condition
from priorlib.srl.trainer import PRESETS as SRL_PRESETS

CHAPTER = "ch05"

#: Eq. 5.6 with the public chapter-5 code's constants (a timeout pays and ends like a crash).
REWARD = CH5_REWARD
SENSORS = ("camera", "lidar")
STATE_DIM = 5
#: The navigation task of every run (``envs.tasks``' ch5_srl): random starts and targets unless a run fixes them.
TASK = dict(TASKS["ch5_srl"])
#: Table 5.1's fixed target: Env-1's bottom-left corner (Fig. 5.5's caption).
BOTTOM_LEFT = (0.7, 0.7)
#: The random trajectories' Ornstein–Uhlenbeck drift (per step, in the action box's normalised coordinates).
OU_THETA, OU_SIGMA = 0.15, 0.3

#: The SRL methods as the trainer runs them; ``weights`` are Eq. 5.5's ω1..ω4 (ω5 is the weight decay).
ALPHA, BETA = 2.0, 10.0
#: The scale the kernels read the actions at: the public code of the thesis's chapter-5 paper (Botteghi et al., IROS
#: 2021) applies α and β to the robot's commands in m/s and rad/s, clipped to v ∈ [0, 0.5] and ω ∈ [−0.5, 0.5], half
#: our fractions of the limits (v ∈ [0, 1], ω ∈ [−1, 1]); read at our scale β‖Δa‖² was 4× theirs and weighed most
#: random pairs by less than 0.1 (:func:`kernel_weight_table`). Fixed before the confirmation run (rules version 3).
KERNEL_ACTION_SCALE = 0.5
KERNEL_BAR = 0.1           # the kernel-weight table's "acts on the pair": a weight above this
SRL_LR, SRL_L2 = 5e-4, 1e-3
METHOD_SPECS: dict[str, dict[str, Any]] = {
    "ours": dict(method="action_priors", alpha=ALPHA, beta=BETA, kernel_action_scale=KERNEL_ACTION_SCALE, l2=SRL_L2),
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
    from priorlib.envs.tasks import make_env
    from priorlib.srl import collect_random
    from priorlib.srl.data import OUActions

    env = make_env("ch5_srl", flatten=False, **task)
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
    settings: RunSettings
    condition_fields = ("method",)
    reads = ("ae_dim", "ae_epochs", "knn_k", "srl_batch", "srl_epochs", "srl_steps")


def srl_run(spec: SRLUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Train one method on 80 % of the seed's data (a held-out step ends its episode there, so reward changes never
    skip it) and score the held-out states against the true pose."""
    from priorlib.srl import encode, gtc, knn_mse, lre, pca_summary, principal_components, train_srl
    from priorlib.srl.data import held_out_split

    prof = spec.settings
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


def kernel_weights(actions: np.ndarray, scale: float, pairs: int, seed: int) -> dict[str, np.ndarray]:
    """Eq. 5.1's weight e^{−α‖a_t‖} of every transition and Eqs 5.2–5.4's e^{−β‖a_t1 − a_t2‖²} of ``pairs`` random
    pairs (seeded), the actions read at ``scale``."""
    from priorlib.srl import losses as L

    a = th.as_tensor(np.asarray(actions, np.float32) * scale)
    idx = th.as_tensor(np.random.default_rng(seed).integers(0, len(a), (pairs, 2)))
    return {"temporal": th.exp(-ALPHA * a.norm(dim=1)).numpy(), "pair": L.action_kernel(a, idx, BETA).numpy()}


def kernel_weight_table(actions: np.ndarray, seed: int = 0, pairs: int = 256 * 20) -> Any:
    """How many transitions and random pairs the kernels act on, at our action scale (1, the first runs) and at the
    public code's (:data:`KERNEL_ACTION_SCALE`): the share of weights above :data:`KERNEL_BAR` and the median."""
    from priorlib.report.text import text_table

    rows = []
    for scale, what in ((1.0, "fractions of the limits (the first runs)"),
                        (KERNEL_ACTION_SCALE, "m/s and rad/s (the public code; now)")):
        w = kernel_weights(actions, scale, pairs, seed)
        rows.append((f"{scale:g} · a, {what}", float((w["temporal"] > KERNEL_BAR).mean()),
                     float(np.median(w["temporal"])), float((w["pair"] > KERNEL_BAR).mean()),
                     float(np.median(w["pair"]))))
    return text_table(("actions read as", f"Eq. 5.1: share > {KERNEL_BAR:g}", "median",
                       f"Eqs 5.2–5.4: share of pairs > {KERNEL_BAR:g}", "median"), rows,
                      ("", ".3f", ".3f", ".3f", ".3f")) + \
        f"\n{len(actions)} transitions of random trajectories, {pairs} random pairs of them (pairs drawn with seed " \
        f"{seed}); α = {ALPHA:g}, β = {BETA:g}"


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
    run_units_parallel(store, rec, units, srl_run)
    rec.finish({m: {k: rec.mean_over_seeds(m, k) for k in TABLE_METRICS} for m in prof.methods})
    return rec


# ---- Fig. 5.6: DDPG on each learned state and on the true pose ----------------------------------------------
EXTRAS = ("target", "prev_action")      # the RL state: [learned state, target (x, y), previous action]


def ddpg_preset(prof: Ch05Profile) -> str:
    """The learning preset the chapter's DDPG starts from: Table 8.1's (``ch5_env1/ddpg-thesis``) or the learning
    preset's settings (``ch5_env1/ddpg``)."""
    return "ch5_env1/ddpg-thesis" if prof.ddpg == "table8.1" else "ch5_env1/ddpg"


def ddpg_overrides(prof: Ch05Profile) -> dict[str, Any]:
    """What the chapter changes in :func:`ddpg_preset`: the profile's networks and replay ratio, the action entering
    the critic's second layer (Fig. 5.3), learning after 20 batches of 64 (the public code), and SB3's default
    replay buffer (10⁶ transitions, as the published units were trained; the preset's 3 · 10⁵ holds every
    transition of these budgets too)."""
    return {"net_arch": tuple(prof.net_arch), "critic_action_layer": 1, "replay_ratio": prof.replay_ratio,
            "learning_starts": 20 * 64, "buffer_size": None}


def ddpg_config(prof: Ch05Profile):
    """The chapter's DDPG: :func:`ddpg_preset` with :func:`ddpg_overrides`."""
    from priorlib.agents.nav_presets import preset

    return replace(preset(ddpg_preset(prof)).agent, **ddpg_overrides(prof))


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


def eval_pairs(prof: Ch05Profile, map_name: str, n: int | None = None) -> list[dict[str, Any]]:
    """The fixed (start, target) pairs every agent of a map is tested on: ``prof.eval_pairs`` of them, or the first
    ``n`` of the same draw."""
    from priorlib.envs.tasks import TEST_SEED, fixed_pairs

    return fixed_pairs("ch5_env1", prof.eval_pairs if n is None else n, seed=TEST_SEED, map=map_name)


#: Fig. 5.7's labelled target sequences (ours; the thesis's are only in its figure): from the map's start, around
#: Env-2's dividing wall and Env-3's central box, and Env-1's four corners and centre (the default's, Env-1 being the
#: map it trains); the robot is not reset between targets.
SEQUENCES: dict[str, tuple[tuple[float, float, float], tuple[tuple[float, float], ...]]] = {
    "ch4_env1": ((0.7, 0.7, np.pi / 4), ((3.3, 3.3), (3.3, 0.7), (0.7, 3.3), (2.0, 2.0), (0.7, 0.7))),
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
    from priorlib.envs.tasks import make_env
    from priorlib.srl.wrapper import FrozenEncoderObs

    if agent == "true_pose":
        return make_env("ch5_srl", backend, **{"map": map_name, "camera": False, "obs_keys": ("pose",) + EXTRAS, **kw})
    env = make_env("ch5_srl", backend, flatten=False, **{"map": map_name, "obs_keys": SENSORS + EXTRAS, **kw})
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
    pairs = eval_pairs(prof, prof.transfer_map, n=prof.transfer_episodes)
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
    from priorlib.planning.sequence import follow_targets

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
    settings: RunSettings
    condition_fields = ("agent", "map")
    reads = ("ae_dim", "ae_epochs", "ddpg", "eval_pairs", "n_envs", "net_arch", "replay_ratio", "rl_seeds",
             "rl_srl_steps", "rl_steps", "srl_batch", "srl_epochs", "transfer", "transfer_episodes", "transfer_map")


def is_transfer_unit(spec: RLUnit) -> bool:
    """Whether this unit's policy is the one the profile transfers (ours, the transfer map, the first RL seed)."""
    p = spec.settings
    return p.transfer and (spec.agent, spec.map, spec.seed) == ("ours", p.transfer_map, p.rl_seeds[0])


def rl_run(spec: RLUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Pre-train the representation (frozen afterwards), train DDPG for ``rl_steps`` env steps, then test it
    greedily on the map's fixed pairs; per-episode outcomes over training."""
    from priorlib.agents.pair_tests import greedy_on_pairs
    from priorlib.agents.training import padded_paths, train_logged

    prof = spec.settings
    th.set_num_threads(1)
    th.manual_seed(spec.seed)
    enc = (None, None, None) if spec.agent == "true_pose" else learned_state(prof, spec.agent, spec.map, spec.seed)
    env = rl_env(prof, spec.agent, spec.map, spec.seed, prof.n_envs, *enc)
    model, log = train_logged(ddpg_config(prof), env, prof.rl_steps, spec.seed)
    env.close()
    arr = log.arrays()
    pairs = eval_pairs(prof, spec.map)
    test_env = rl_env(prof, spec.agent, spec.map, spec.seed, len(pairs), *enc)
    test = greedy_on_pairs(model, test_env, pairs)
    test_env.close()
    outcomes = arr["outcomes"]
    metrics = {"agent": spec.agent, "map": spec.map, "seed": spec.seed, "env_steps": int(model.num_timesteps),
               "episodes": int(len(outcomes)), "success_ratio": share(outcomes, "reached"),
               "final_success_ratio": final_share(outcomes, "reached", max(1, len(outcomes) // 5)),
               "crash_ratio": share(outcomes, "crashed"),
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


def seeds_on(prof: Ch05Profile, map_name: str) -> tuple[int, ...]:
    """The RL seeds an agent runs on ``map_name``: every RL seed on rl_maps, the first elsewhere (Fig. 5.7's
    ours-only maps, the transfer map)."""
    return tuple(prof.rl_seeds) if map_name in prof.rl_maps else (prof.rl_seeds[0],)


def trained_maps(prof: Ch05Profile) -> list[str]:
    """The maps any agent trains on: rl_maps, then Fig. 5.7's other maps (ours alone)."""
    return list(prof.rl_maps) + [m for m in sequence_maps(prof) if m not in prof.rl_maps]


def baseline_maps(prof: Ch05Profile) -> list[str]:
    """The maps the random policy is tested on: every trained map, and the transfer map (its policy's "learned"
    bar)."""
    maps = trained_maps(prof)
    return maps + [prof.transfer_map] if prof.transfer and prof.transfer_map not in maps else maps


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


def run_rl(store: ResultStore, prof: Ch05Profile, name: str = "rl") -> ExperimentRecord:
    """Fig. 5.6: every agent on every map and seed, in the record ``name``."""
    rec = store.experiment(name, _rl_params(prof), seeds=list(prof.rl_seeds))
    run_units_parallel(store, rec, rl_units(prof), rl_run)
    rec.finish({condition(a, m): {k: rec.mean_over_seeds(condition(a, m), k)
                                  for k in ("final_success_ratio", "test_success", "crash_ratio")}
                for a, m in agent_maps(prof)})
    return rec


def beside_profile(prof: Ch05Profile, ddpg: str) -> Ch05Profile:
    """``prof`` with ``ddpg`` as its DDPG, ours and the true pose on rl_maps only, no transfer."""
    return replace(prof, ddpg=ddpg, ddpg_beside=(), rl_agents=tuple(a for a in BESIDE_AGENTS if a in prof.rl_agents),
                   sequence_maps=(), transfer=False)


def beside_name(ddpg: str) -> str:
    """The record of the agents trained beside the primary DDPG under ``ddpg``."""
    return f"rl_beside_{ddpg.replace('.', '')}"


def run_beside(store: ResultStore, prof: Ch05Profile, ddpg: str) -> ExperimentRecord:
    """Ours and the true pose under the DDPG settings ``ddpg``, beside the primary ones: same maps, seeds, budgets."""
    return run_rl(store, beside_profile(prof, ddpg), beside_name(ddpg))


@dataclass(frozen=True)
class RandomUnit(Unit):
    """The random policy on one map's fixed test pairs."""

    map: str
    seed: int
    settings: RunSettings
    condition_fields = ("map",)
    reads = ("eval_pairs",)


def random_run(spec: RandomUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    from priorlib.agents.pair_tests import greedy_on_pairs
    from priorlib.agents.training import RandomPolicy

    pairs = eval_pairs(spec.settings, spec.map)
    env = rl_env(spec.settings, "true_pose", spec.map, spec.seed, len(pairs))
    res = greedy_on_pairs(RandomPolicy(env.action_space, spec.seed, n=len(pairs)), env, pairs)
    env.close()
    return {"map": spec.map, "seed": spec.seed, "test_success": res["success"],
            "test_crashed": res["crashed_ratio"]}, {}


def run_random(store: ResultStore, prof: Ch05Profile) -> ExperimentRecord:
    rec = store.experiment("random_policy", {"task": TASK, "eval_pairs": prof.eval_pairs},
                           seeds=list(prof.rl_seeds))
    maps = baseline_maps(prof)
    store.run_units(rec, [RandomUnit(m, s, prof) for m in maps for s in seeds_on(prof, m)], random_run)
    rec.finish({m: {"test_success": rec.mean_over_seeds(m, "test_success")} for m in maps})
    return rec


def beside_text(rl: Any, beside: list[Any], prof: Ch05Profile) -> Any:
    """Ours and the true pose under the primary DDPG settings and under each of ``ddpg_beside`` (``beside``: their
    records, in that order): greedy test success and final training success per seed."""
    from priorlib.report.text import RichText, text_table

    if not prof.ddpg_beside:
        return RichText.of(f"No other DDPG settings train beside the primary ({prof.ddpg}) at the {prof.name} "
                           "profile (full: the learning presets' settings beside Table 8.1's).")
    rows = []
    for ddpg, rec, sub in [(prof.ddpg, rl, prof)] + [(d, r, beside_profile(prof, d))
                                                    for d, r in zip(prof.ddpg_beside, beside)]:
        for a, m in agent_maps(sub):
            if a not in BESIDE_AGENTS or m not in prof.rl_maps:
                continue
            ms = [rec.metrics(UnitKey(condition(a, m), s)) for s in prof.rl_seeds]
            rows.append((m, a, ddpg, ", ".join(f"{x['test_success']:.2f}" for x in ms),
                         float(np.mean([x["test_success"] for x in ms])),
                         float(np.mean([x["final_success_ratio"] for x in ms]))))
    return text_table(("map", "agent", "DDPG settings", "test success per seed", "mean", "final training success"),
                      sorted(rows), ("", "", "", "", ".3f", ".3f"))


def per_seed(rec: Any, method: str, key: str, seeds: Any) -> np.ndarray:
    """``key`` of ``method``'s units over ``seeds``, as floats."""
    return np.array([rec.metrics(UnitKey(method, s))[key] for s in seeds], dtype=float)


def table_5_1_text(rec: Any, prof: Ch05Profile) -> str:
    """Table 5.1, ours (mean [95 % CI] over seeds) beside the thesis's single numbers."""
    from priorlib.report.text import text_table
    from priorlib.stats import aggregate

    rows = []
    for m in list(prof.methods) + ["priors83"]:
        thesis = THESIS_TABLE_5_1[m]
        if m in prof.methods:
            ours = [str(aggregate(per_seed(rec, m, k, prof.seeds), "mean")) for k in ("gtc_xy", "knn_mse_xy", "lre_xy")]
        else:
            ours = ["not run"] * 3
        rows.append((LABELS[m], f"{thesis[0]:.4f}", ours[0], f"{thesis[1]:.4f}", ours[1], f"{thesis[2]:.4f}", ours[2]))
    return text_table(("approach", "GTC thesis", "GTC ours ↑", "KNN thesis", f"KNN-MSE ours (k={prof.knn_k}, m²) ↓",
                       "LRE thesis", "LRE ours (m²) ↓"), rows) + \
        f"\nours: mean [95 % Student-t CI] over {len(prof.seeds)} seeds, held-out states vs the true (x, y); the " \
        "thesis's rooms and simulator differ, so compare orderings, not magnitudes"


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
