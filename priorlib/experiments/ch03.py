"""Chapter 3 experiments: discretisation (Example 3.1), dense vs sparse rewards (Example 3.3 / Fig. 3.13), SB3's
DQN / PPO / DDPG / TD3 on classic control, and state representation learning on navigation-world data.

Run functions (results store, unit by unit), the notebook's tables and the chapter's departures from the thesis
(:data:`DEVIATIONS`). The profiles live in :mod:`priorlib.experiments.ch03_profile`, the claim rules of
``3.ex3.1``, ``3.ex3.3``, ``3.priors`` and ``3.sb3_vs_zoo`` in :mod:`priorlib.experiments.ch03_claims`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th

import priorlib.envs  # noqa: F401  (registers the navigation ids)
from priorlib.agents.deep import AgentConfig
from priorlib.agents.tabular import q_learning
from priorlib.agents.training import EpisodeLogger, EveryKEpisodes, RandomPolicy, evaluate, train_logged
from priorlib.experiments.contract import ExperimentRecord, Unit, UnitKey, condition, text_table
from priorlib.mdp import FiniteMDP, GridWorld, OneHot, greedy_path_length
from priorlib.mdp import shortest_path as bfs_shortest_path
from priorlib.mdp.env import FiniteMDPEnv
from priorlib.report import ResultStore
from priorlib.report.executors import run_units_parallel
from priorlib.stats import aggregate
from priorlib.srl import SRLConfig, collect_random, encode, gtc, knn_mse, lre, pca_summary, principal_components, train_srl
from priorlib.experiments.ch03_profile import Ch03Profile, PROFILES, make_profile  # noqa: F401  (profiles live there)

CHAPTER = "ch03"
SRL_METHODS = ("ae", "mdp", "priors")


# ---- Example 3.1: discretisation ---------------------------------------------------------------
def discretisation(tiers: int = 25) -> dict[str, Any]:
    """A 2-D navigation area cut into ``tiers`` per dimension, built as a grid-world: its number of states."""
    grid = GridWorld(tiers, tiers, target=(tiers - 1, tiers - 1), success_prob=1.0)
    return {"tiers": tiers, "states": grid.n_states, "actions": 4, "q_entries": grid.n_states * 4}


# ---- Example 3.3: dense vs sparse rewards on a grid-world ------------------------------------------
GRID = GridWorld(6, 6, target=(5, 0), success_prob=1.0, gamma=0.95,
                 obstacles=frozenset({(2, y) for y in range(1, 6)} | {(4, y) for y in range(0, 4)}))
GRID_START = (0, 5)
R_TARGET, R_COLLISION, DENSE_SCALE = 10.0, -1.0, 0.1


def reward_mdp(kind: str) -> FiniteMDP:
    """The grid with a sparse reward (+10 at the target, −1 for a blocked move, 0 otherwise) or the dense one
    (the sparse terms minus 0.1 × the Manhattan distance from the next cell to the target)."""
    if kind not in ("sparse", "dense"):
        raise ValueError(f"unknown reward kind {kind!r}; available: sparse, dense")
    base = GRID.to_mdp(sparse=False)
    P = base.dense_P()
    t = GRID.state_of(GRID.target)
    cells = np.asarray(GRID.cells)
    manhattan = np.abs(cells - np.asarray(GRID.target)).sum(axis=1)
    A, S, _ = P.shape
    R = np.zeros((A, S, S))
    s_idx = np.arange(S)
    R[:, s_idx, t] = R_TARGET
    R[:, s_idx, s_idx] = R_COLLISION
    if kind == "dense":
        R -= DENSE_SCALE * manhattan[None, None, :]
    R[:, t, :] = 0.0
    R = np.where(P > 0, R, 0.0)
    return FiniteMDP(P, R, GRID.gamma, terminal=base.terminal, state_labels=GRID.cells)


def shortest_path() -> list[tuple[int, int]]:
    """(state, action) pairs of a shortest path from the start to the target (breadth-first search)."""
    return bfs_shortest_path(GRID.to_mdp(sparse=False).dense_P(), GRID.state_of(GRID_START), GRID.state_of(GRID.target))


def shortest_path_length() -> int:
    """Moves on the shortest path from the start to the target."""
    return len(shortest_path())


def optimal_path_rewards(kind: str) -> np.ndarray:
    """The reward of each step along a shortest path (Fig. 3.13's curves)."""
    mdp = reward_mdp(kind)
    P = mdp.dense_P()
    R = np.asarray(mdp.transition_reward).reshape(P.shape)
    return np.array([R[a, s, int(np.argmax(P[a, s]))] for s, a in shortest_path()])


def episodes_to_convergence(path_lengths: np.ndarray, optimal: int) -> int | None:
    """The first episode (1-based) from which every later greedy path is a shortest path; None if never."""
    ok = np.asarray(path_lengths) == optimal
    if not ok[-1]:
        return None
    bad = np.flatnonzero(~ok)
    return int(bad[-1] + 2) if bad.size else 1


@dataclass(frozen=True)
class GridUnit(Unit):
    """One Example 3.3 run: a learner ('q_learning' or 'dqn') on a reward ('sparse' or 'dense') for a seed and
    budget (episodes for Q-learning, steps for DQN)."""

    condition_fields = ("learner", "reward")

    learner: str
    reward: str
    seed: int
    budget: int


#: Example 3.3's tabular Q-learning (our choice: the thesis gives none): constant step size and ε.
GRID_Q = {"alpha": 0.5, "epsilon": 0.1}
#: Example 3.3's DQN (our choice: the thesis gives none): a small net, every-step updates, ε decaying over 30 %.
GRID_DQN = AgentConfig("dqn", net_arch=(64, 64), learning_rate=1e-3, buffer_size=10_000, learning_starts=200,
                       batch_size=64, train_freq=1, target_update_interval=250, exploration_fraction=0.3,
                       exploration_final_eps=0.05, gamma=GRID.gamma)


def grid_run(spec: GridUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """One learner on one reward for one seed: greedy path length after every episode."""
    learner, kind, seed, budget = spec.learner, spec.reward, spec.seed, spec.budget
    mdp = reward_mdp(kind)
    P = mdp.dense_P()
    start, t = GRID.state_of(GRID_START), GRID.state_of(GRID.target)
    optimal = shortest_path_length()
    env = FiniteMDPEnv(mdp, max_steps=100, start_state=start)
    if learner == "q_learning":
        paths: list[float] = []
        res = q_learning(env, episodes=budget, gamma=GRID.gamma, **GRID_Q, seed=seed,
                         track=lambda Q: greedy_path_length(lambda s: Q[s], P, start, t))
        paths = list(res.tracked)
        returns = res.returns
    else:
        eye = np.eye(mdp.n_states, dtype=np.float32)
        log = EpisodeLogger()
        paths = []

        def probe(m: Any, _episode: int) -> None:
            with th.no_grad():
                q = m.q_net(th.as_tensor(eye)).numpy()
            paths.append(greedy_path_length(lambda s: q[s], P, start, t))

        train_logged(GRID_DQN, OneHot(env), budget, seed, [log, EveryKEpisodes(log, 1, probe)])
        returns = log.arrays()["returns"][:len(paths)]
    paths_arr = np.asarray(paths, dtype=np.float64)
    conv = episodes_to_convergence(paths_arr, optimal) if len(paths_arr) else None
    metrics = {"learner": learner, "reward": kind, "seed": seed, "episodes": int(len(paths_arr)),
               "optimal_path": optimal, "episodes_to_convergence": conv,
               "final_path": float(paths_arr[-1]) if len(paths_arr) else None}
    return metrics, {"path_length": paths_arr, "returns": np.asarray(returns, dtype=np.float64)}


GRID_LEARNERS, GRID_REWARDS = ("q_learning", "dqn"), ("sparse", "dense")


def run_reward_shaping(store: ResultStore, prof: Ch03Profile) -> ExperimentRecord:
    """Q-learning and DQN with the sparse and the dense reward, every seed."""
    rec = store.experiment("ex3.3_reward_shaping", {"grid": "6x6, two walls", "start": GRID_START,
                                                    "target": GRID.target, "q_episodes": prof.grid_episodes,
                                                    "dqn_steps": prof.grid_dqn_steps, "q_learning": GRID_Q,
                                                    "dqn": GRID_DQN.record()}, seeds=list(prof.seeds))
    units = [GridUnit(lr, kind, s, prof.grid_episodes if lr == "q_learning" else prof.grid_dqn_steps)
             for lr in GRID_LEARNERS for kind in GRID_REWARDS for s in prof.seeds]
    run_units_parallel(store, rec, units, grid_run)
    rec.finish({condition(lr, kind): float(np.median(convergence_episodes(rec, lr, kind)))
                for lr in GRID_LEARNERS for kind in GRID_REWARDS})
    return rec


def convergence_episodes(rec: ExperimentRecord, learner: str, kind: str) -> list[float]:
    """Episodes to convergence per seed; a seed that never converged counts as its episode count + 1."""
    conv = rec.per_seed(condition(learner, kind), "episodes_to_convergence")
    episodes = rec.per_seed(condition(learner, kind), "episodes")
    return [float(c) if c is not None else float(n + 1) for c, n in zip(conv, episodes)]


# ---- SB3 on classic control ----------------------------------------------------------------------
#: RL-Zoo's tuned hyperparameters (DLR-RM/rl-baselines3-zoo, hyperparams/{dqn,ppo,td3}.yml; DDPG takes TD3's
#: Pendulum entry, as the zoo's ddpg.yml does), and the number of envs each one trains on.
CONTROL: dict[str, tuple[str, AgentConfig, int]] = {
    "dqn": ("CartPole-v1", AgentConfig("dqn", net_arch=(256, 256), learning_rate=2.3e-3, batch_size=64,
                                       buffer_size=100_000, learning_starts=1000, gamma=0.99,
                                       target_update_interval=10, train_freq=256, gradient_steps=128,
                                       exploration_fraction=0.16, exploration_final_eps=0.04), 1),
    "ppo": ("CartPole-v1", AgentConfig("ppo", learning_rate=1e-3, gamma=0.98, n_steps=32, batch_size=256,
                                       n_epochs=20, ent_coef=0.0, gae_lambda=0.8, clip_range=0.2,
                                       schedule="linear"), 8),
    "ddpg": ("Pendulum-v1", AgentConfig("ddpg", net_arch=(400, 300), learning_rate=1e-3, gamma=0.98,
                                        learning_starts=10_000, buffer_size=200_000, train_freq=1, gradient_steps=1,
                                        action_noise="normal", noise_sigma=0.1), 1),
    "td3": ("Pendulum-v1", AgentConfig("td3", net_arch=(400, 300), learning_rate=1e-3, gamma=0.98,
                                       learning_starts=10_000, buffer_size=200_000, train_freq=1, gradient_steps=1,
                                       action_noise="normal", noise_sigma=0.1), 1),
}
#: RL-Zoo's published scores (benchmark.md, DLR-RM/rl-baselines3-zoo @0088472b): deterministic policy, one
#: trained model, evaluated for 150k steps (300 CartPole / 750 Pendulum episodes); mean ± std over episodes.
ZOO_PUBLISHED = {"dqn": {"env": "CartPole-v1", "mean": 500.0, "std": 0.0, "n_timesteps": 50_000, "episodes": 300},
                 "ppo": {"env": "CartPole-v1", "mean": 500.0, "std": 0.0, "n_timesteps": 100_000, "episodes": 300},
                 "ddpg": {"env": "Pendulum-v1", "mean": -152.099, "std": 94.282, "n_timesteps": 20_000,
                          "episodes": 750},
                 "td3": {"env": "Pendulum-v1", "mean": -151.855, "std": 90.227, "n_timesteps": 20_000,
                         "episodes": 750}}


@dataclass(frozen=True)
class ControlUnit(Unit):
    """One SB3 algorithm on its classic-control task, for a seed, a training budget and evaluation episodes."""

    condition_fields = ("algo",)

    algo: str
    seed: int
    steps: int
    eval_episodes: int


def control_run(spec: ControlUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Train one SB3 algorithm for one seed (the per-episode learning curve), then evaluate its deterministic
    policy and the random policy on the same ``eval_episodes`` seeded episodes (RL-Zoo's benchmark protocol)."""
    from stable_baselines3.common.env_util import make_vec_env

    env_id, cfg, n_envs = CONTROL[spec.algo]
    env = make_vec_env(env_id, n_envs=n_envs, seed=spec.seed) if n_envs > 1 else gym.make(env_id)
    model, episodes = train_logged(cfg, env, spec.steps, spec.seed)
    log = episodes.arrays()
    tail = log["returns"][-10:]
    eval_seed = 10_000 + 1_000 * spec.seed                 # evaluation episodes never seen in training
    ev = evaluate(model, gym.make(env_id), spec.eval_episodes, seed=eval_seed, deterministic=True)
    rnd_env = gym.make(env_id)
    rnd = evaluate(RandomPolicy(rnd_env.action_space, spec.seed), rnd_env, spec.eval_episodes, seed=eval_seed)
    return ({"algo": spec.algo, "env": env_id, "seed": spec.seed, "steps": spec.steps,
             "episodes": int(len(log["returns"])),
             "final_return_mean10": float(tail.mean()) if len(tail) else None,
             "eval_episodes": spec.eval_episodes, "eval_mean_return": ev["mean_return"],
             "eval_std_return": float(np.std(ev["returns"])), "eval_random_mean_return": rnd["mean_return"]},
            {"returns": log["returns"], "end_steps": log["end_steps"]})


def run_control(store: ResultStore, prof: Ch03Profile) -> ExperimentRecord:
    """DQN and PPO on CartPole-v1, DDPG and TD3 on Pendulum-v1, every seed; each evaluated as RL-Zoo does."""
    rec = store.experiment("sb3_classic_control",
                           {a: {"env": e, "config": c.record(), "n_envs": n} for a, (e, c, n) in CONTROL.items()}
                           | {"cartpole_steps": prof.cartpole_steps, "ppo_steps": prof.ppo_steps,
                              "pendulum_steps": prof.pendulum_steps,
                              "eval_episodes": prof.eval_episodes}, seeds=list(prof.seeds))
    budget = {"dqn": prof.cartpole_steps, "ppo": prof.ppo_steps, "ddpg": prof.pendulum_steps,
              "td3": prof.pendulum_steps}
    units = [ControlUnit(a, s, budget[a], prof.eval_episodes) for a in CONTROL for s in prof.seeds]
    run_units_parallel(store, rec, units, control_run)
    rec.finish({a: rec.mean_over_seeds(a, "final_return_mean10") for a in CONTROL})
    return rec


# ---- state representation learning -----------------------------------------------------------------
SRL_ENV = {"map": "ch4_env1", "robot": "turtlebot3_waffle_pi", "actions": "discrete3", "camera": True,
           "obs_keys": ("lidar", "camera", "target", "prev_action"), "max_steps": 200, "reward": "distance_difference"}
SRL_KEYS = ("lidar", "camera")


def srl_env() -> gym.Env:
    """The navigation env the SRL data come from (chapter 4's Env-1, LiDAR and camera)."""
    return gym.make("priorlib/NavDiscrete-v0", **SRL_ENV)


@dataclass(frozen=True)
class SRLUnit(Unit):
    """One SRL objective for a seed: transitions collected, training epochs and the learned state's size."""

    condition_fields = ("method",)

    method: str
    seed: int
    steps: int
    epochs: int
    state_dim: int


def srl_run(spec: SRLUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """One SRL objective on random-policy data (seeded): metrics of the learned state against the true pose."""
    method, seed, steps, epochs, state_dim = spec.method, spec.seed, spec.steps, spec.epochs, spec.state_dim
    env = srl_env()
    data = collect_random(env, steps, seed=seed)
    n_test = max(3, len(data) // 5)
    train_idx, test_idx = np.arange(len(data) - n_test), np.arange(len(data) - n_test, len(data))
    cfg = SRLConfig(method=method, state_dim=state_dim, obs_keys=SRL_KEYS, epochs=epochs,
                    batch_size=min(256, len(train_idx)), seed=seed)
    model, history = train_srl(data.subset(train_idx), env.observation_space, env.action_space, cfg)
    test = data.subset(test_idx)
    s = encode(model, test.obs)
    true_xy, true_pose = test.states[:, :2], test.states[:, :3]
    pca = pca_summary(s)
    metrics = {"method": method, "seed": seed, "transitions": len(data), "state_dim": state_dim,
               "gtc_pose": gtc(s, true_pose), "gtc_xy": gtc(s, true_xy), "knn_mse_xy": knn_mse(s, true_xy, k=5),
               "lre_xy": lre(s, true_xy, seed=seed), "uncorrelated_components": pca["uncorrelated_components"],
               "explained_variance_ratio": pca["explained_variance_ratio"],
               "final_losses": {k: v[-1] for k, v in history.items()}}
    return metrics, {"pc": principal_components(s, 2), "true_states": test.states,
                     "loss_total": np.asarray(history["total"])}


SRL_METRICS = ("gtc_pose", "gtc_xy", "knn_mse_xy", "lre_xy", "uncorrelated_components")


def run_srl(store: ResultStore, prof: Ch03Profile) -> ExperimentRecord:
    """Auto-encoder vs MDP-model losses vs robotics priors, every seed (held-out 20 % for the metrics)."""
    rec = store.experiment("srl_comparison", {"env": {k: list(v) if isinstance(v, tuple) else v
                                                      for k, v in SRL_ENV.items()},
                                              "obs_keys": list(SRL_KEYS), "steps": prof.srl_steps,
                                              "epochs": prof.srl_epochs, "state_dim": prof.srl_state_dim},
                           seeds=list(prof.seeds))
    units = [SRLUnit(m, s, prof.srl_steps, prof.srl_epochs, prof.srl_state_dim) for m in SRL_METHODS
             for s in prof.seeds]
    run_units_parallel(store, rec, units, srl_run)
    rec.finish({m: {k: rec.mean_over_seeds(m, k) for k in SRL_METRICS} for m in SRL_METHODS})
    return rec


def srl_table(rec: ExperimentRecord) -> str:
    """GTC, KNN-MSE, LRE and uncorrelated components of each SRL objective: mean [95 % CI] over seeds."""
    rows = [(m, *(str(aggregate(np.asarray(rec.per_seed(m, k), dtype=float), "mean")) for k in SRL_METRICS))
            for m in SRL_METHODS]
    return text_table(("objective", "GTC (x,y,θ)", "GTC (x,y)", "KNN-MSE (m²)", "LRE (m²)", "uncorr. PCs"), rows) + \
        f"\nmean [95 % Student-t CI] over {len(rec.seeds)} seeds"


def srl_correlations(rec: Any, seed: int) -> str:
    """Table 4.2's layout: correlation of the first two principal components of each learned state with the
    true x, y, orientation and distance to the target (held-out data, one seed)."""
    from priorlib.srl import correlation_table

    rows = []
    for m in SRL_METHODS:
        pc, true = rec.curve(UnitKey(m, seed), "pc"), rec.curve(UnitKey(m, seed), "true_states")
        table = correlation_table(pc, {n: true[:, i] for i, n in enumerate(("x", "y", "theta", "dist"))})
        rows += [(m, j + 1, *(table[n][j] for n in ("x", "y", "theta", "dist"))) for j in range(pc.shape[1])]
    return text_table(("objective", "PC", "x", "y", "theta", "dist"), rows, ("", "d", ".2f", ".2f", ".2f", ".2f"))


# ---- departures from the thesis ------------------------------------------------------------------
#: Where this chapter departs from the thesis, declared once, by the claim each concerns: the notebook's settings
#: text and the rows of ``claims.json`` render from it.
DEVIATIONS: tuple[tuple[str, str], ...] = (
    ("3.ex3.3", "the grid of Fig. 3.13 is not in the text: ours is a 6 x 6 grid with two walls, start and target at "
                "opposite corners 18 moves apart, deterministic moves"),
    ("3.ex3.3", "dense reward: the sparse terms (+10 at the target, -1 for a blocked move) minus 0.1 x the Manhattan "
                "distance from the next cell to the target (the thesis: the negative Manhattan distance)"),
    ("3.ex3.3", "the learners (tabular Q-learning, SB3 DQN), their hyperparameters and budgets are our choices (the "
                "thesis names none); learning speed is measured as episodes until the greedy path is a shortest path "
                "for good"),
    ("3.priors", "SRL data come from our 2-D navigation world (chapter 4's Env-1, LiDAR + camera, random policy) "
                 "instead of Gazebo; its flat-shaded camera has fewer distracting textures, which may favour the "
                 "auto-encoder"),
    ("3.priors", "the priors objective adds Jonschkowski & Brock's repeatability prior to Eq. 3.28's three terms, "
                 "all weighted 1; LRE (held-out MSE of a linear map from the learned state to (x, y)) is our "
                 "definition, the thesis gives none"),
    ("3.sb3_vs_zoo", "a peer check, not a thesis row: RL-Zoo's benchmark protocol with fewer evaluation episodes "
                     "per seed (RL-Zoo evaluates one model for 150k steps)"),
)


def deviations(claim_id: str | None = None) -> list[str]:
    """The departures from the thesis (of one claim, or all)."""
    return [text for cid, text in DEVIATIONS if claim_id is None or cid == claim_id]


def deviations_text() -> str:
    """The chapter's departures from the thesis as a bulleted list, by claim (the notebook prints it)."""
    return "\n".join(f"- {cid}: {text}" for cid, text in DEVIATIONS)


def zoo_rows(control: ExperimentRecord) -> dict[str, dict[str, Any]]:
    """Per algorithm: RL-Zoo's published score beside our IQM [95 % CI], per-seed evaluation and random returns."""
    rows = {}
    for algo, z in ZOO_PUBLISHED.items():
        ev = np.asarray(control.per_seed(algo, "eval_mean_return"), dtype=float)
        iqm = aggregate(ev)
        rows[algo] = {"env": z["env"], "zoo_mean": z["mean"], "zoo_std": z["std"], "zoo_steps": z["n_timesteps"],
                      "our_steps": control.metrics(UnitKey(algo, control.seeds[0]))["steps"],
                      "ours_iqm": iqm, "ours_per_seed": ev.tolist(),
                      "random_per_seed": [float(x) for x in control.per_seed(algo, "eval_random_mean_return")],
                      "random": float(np.mean(control.per_seed(algo, "eval_random_mean_return")))}
    return rows


FIGURE_NAMES = {"shaping": "fig3.13_dense_vs_sparse.png", "control": "sb3_learning_curves.png",
                "srl": "srl_pca_true_xy.png"}
FIGURE_SOURCES = {"shaping": ("ex3.3_reward_shaping",), "control": ("sb3_classic_control",),
                  "srl": ("srl_comparison",)}



def shaping_table(rec: ExperimentRecord) -> str:
    """Episodes to convergence per learner, reward and seed, with the medians and IQMs [95 % CI]."""
    rows = []
    for lr in GRID_LEARNERS:
        for kind in GRID_REWARDS:
            per = rec.per_seed(condition(lr, kind), "episodes_to_convergence")
            rows.append((lr, kind, rec.summary[condition(lr, kind)],
                         str(aggregate(np.asarray(convergence_episodes(rec, lr, kind)))),
                         " ".join("-" if p is None else str(p) for p in per)))
    return text_table(("learner", "reward", "median", "IQM [95% CI]", "per seed (- = not converged)"), rows,
                      ("", "", ".0f", "", ""), align="<<>><")


def control_table(rec: ExperimentRecord) -> str:
    """Per algorithm: final training return (last 10 episodes), deterministic evaluation return beside RL-Zoo's."""
    rows = []
    for algo, r in zoo_rows(rec).items():
        rows.append((algo, r["env"], str(aggregate(np.asarray(rec.per_seed(algo, "final_return_mean10"), dtype=float))),
                     f"{r['our_steps'] // 1000}k",
                     str(r["ours_iqm"]), " ".join(f"{x:.1f}" for x in r["ours_per_seed"]),
                     f"{r['zoo_mean']:.1f} ± {r['zoo_std']:.1f} ({r['zoo_steps'] // 1000}k)", f"{r['random']:.1f}"))
    return text_table(("algo", "env", "train return, IQM [95% CI]", "steps", "eval IQM [95% CI]", "eval per seed",
                       "RL-Zoo published", "random"), rows, align="<<>>>>>>")
