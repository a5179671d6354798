"""Chapter 3 experiments: discretisation (Example 3.1), dense vs sparse rewards (Example 3.3 / Fig. 3.13), SB3's
DQN / PPO / DDPG / TD3 on classic control, and state representation learning on navigation-world data.

Profiles, run functions (results store, unit by unit) and the claim rules of ``3.ex3.1``, ``3.ex3.3``
and ``3.priors``, fixed here before any result was seen.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th

import priorlib.envs  # noqa: F401  (registers the navigation ids)
from priorlib.agents.deep import AgentConfig, make_agent
from priorlib.agents.tabular import q_learning
from priorlib.agents.training import EpisodeLogger, EveryKEpisodes, train
from priorlib.mdp import FiniteMDP, GridWorld
from priorlib.mdp.env import FiniteMDPEnv
from priorlib.paths import figure_files, repo_relative
from priorlib.profiles import check_counts, check_seeds, override, seeds_override, select_profile
from priorlib.report import Claim, ResultStore, verdict_from_checks, write_claims
from priorlib.srl import SRLConfig, collect_random, encode, gtc, knn_mse, lre, pca_summary, principal_components, train_srl
from priorlib.srl import losses as L

CHAPTER = "ch03"
SRL_METHODS = ("ae", "mdp", "priors")


@dataclass(frozen=True)
class Ch03Profile:
    """Budgets of one chapter-3 run.

    seeds: one run per seed for every learner. grid_episodes / grid_dqn_steps: Q-learning episodes and DQN
    steps per reward on the Example 3.3 grid. cartpole_steps / pendulum_steps: SB3 training steps of
    DQN and PPO on CartPole-v1 and of DDPG and TD3 on Pendulum-v1. srl_steps: random-policy transitions
    collected in the navigation world; srl_epochs: training epochs of each SRL objective.
    """

    name: str
    seeds: tuple[int, ...]
    grid_episodes: int
    grid_dqn_steps: int
    cartpole_steps: int
    pendulum_steps: int
    srl_steps: int
    srl_epochs: int
    srl_state_dim: int = 5
    workers: int = 2

    def __post_init__(self) -> None:
        check_seeds(self.seeds)
        check_counts(self, ("grid_episodes", "grid_dqn_steps", "cartpole_steps", "pendulum_steps", "srl_steps",
                            "srl_epochs", "srl_state_dim", "workers"))


PROFILES = {
    "smoke": Ch03Profile("smoke", seeds=(0,), grid_episodes=20, grid_dqn_steps=400, cartpole_steps=400,
                         pendulum_steps=300, srl_steps=600, srl_epochs=1, workers=1),
    "default": Ch03Profile("default", seeds=(0, 1, 2), grid_episodes=300, grid_dqn_steps=15_000,
                           cartpole_steps=50_000, pendulum_steps=15_000, srl_steps=10_000, srl_epochs=20),
    "full": Ch03Profile("full", seeds=tuple(range(10)), grid_episodes=1000, grid_dqn_steps=50_000,
                        cartpole_steps=100_000, pendulum_steps=30_000, srl_steps=50_000, srl_epochs=50),
}


def make_profile(profile: str, seeds: list[int] | None = None, srl_steps: int | None = None) -> Ch03Profile:
    """The named profile with the notebook's overrides (None keeps the profile's value)."""
    return override(select_profile(PROFILES, profile), seeds=seeds_override(seeds), srl_steps=srl_steps)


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
    P = GRID.to_mdp(sparse=False).dense_P()
    start, t = GRID.state_of(GRID_START), GRID.state_of(GRID.target)
    parent: dict[int, tuple[int, int] | None] = {start: None}
    frontier = [start]
    while frontier and t not in parent:
        nxt = []
        for s in frontier:
            for a in range(P.shape[0]):
                s2 = int(np.argmax(P[a, s]))
                if s2 not in parent:
                    parent[s2] = (s, a)
                    nxt.append(s2)
        frontier = nxt
    steps, s = [], t
    while parent[s] is not None:
        steps.append(parent[s])
        s = parent[s][0]
    return steps[::-1]


def shortest_path_length() -> int:
    """Moves on the shortest path from the start to the target."""
    return len(shortest_path())


def optimal_path_rewards(kind: str) -> np.ndarray:
    """The reward of each step along a shortest path (Fig. 3.13's curves)."""
    mdp = reward_mdp(kind)
    P = mdp.dense_P()
    R = np.asarray(mdp.transition_reward).reshape(P.shape)
    return np.array([R[a, s, int(np.argmax(P[a, s]))] for s, a in shortest_path()])


def greedy_path_length(q_of_state: Any, P: np.ndarray, start: int, target: int, limit: int = 100) -> float:
    """Moves the greedy policy takes from ``start`` to ``target`` on the deterministic grid (inf if it never arrives)."""
    s, seen = start, set()
    for n in range(limit):
        if s == target:
            return float(n)
        if s in seen:
            return float("inf")
        seen.add(s)
        s = int(np.argmax(P[int(np.argmax(q_of_state(s))), s]))
    return float("inf")


def episodes_to_convergence(path_lengths: np.ndarray, optimal: int) -> int | None:
    """The first episode (1-based) from which every later greedy path is a shortest path; None if never."""
    ok = np.asarray(path_lengths) == optimal
    if not ok[-1]:
        return None
    bad = np.flatnonzero(~ok)
    return int(bad[-1] + 2) if bad.size else 1


class OneHot(gym.ObservationWrapper):
    """A Discrete-state env's state as a one-hot float32 vector (DQN's input on the grid)."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self.n = env.observation_space.n
        self.observation_space = gym.spaces.Box(0.0, 1.0, (self.n,), np.float32)

    def observation(self, observation):
        v = np.zeros(self.n, np.float32)
        v[int(observation)] = 1.0
        return v


def grid_run(spec: tuple[str, str, int, int]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """One learner ('q_learning' or 'dqn') on one reward for one seed: greedy path length after every episode."""
    learner, kind, seed, budget = spec
    mdp = reward_mdp(kind)
    P = mdp.dense_P()
    start, t = GRID.state_of(GRID_START), GRID.state_of(GRID.target)
    optimal = shortest_path_length()
    env = FiniteMDPEnv(mdp, max_steps=100, start_state=start)
    if learner == "q_learning":
        paths: list[float] = []
        res = q_learning(env, episodes=budget, gamma=GRID.gamma, alpha=0.5, epsilon=0.1, seed=seed,
                         track=lambda Q: greedy_path_length(lambda s: Q[s], P, start, t))
        paths = list(res.tracked)
        returns = res.returns
    else:
        eye = np.eye(mdp.n_states, dtype=np.float32)
        cfg = AgentConfig("dqn", net_arch=(64, 64), learning_rate=1e-3, buffer_size=10_000, learning_starts=200,
                          batch_size=64, train_freq=1, target_update_interval=250, exploration_fraction=0.3,
                          exploration_final_eps=0.05, gamma=GRID.gamma)
        model = make_agent(cfg, OneHot(env), seed=seed)
        log = EpisodeLogger()
        paths = []

        def probe(m: Any, _episode: int) -> None:
            with th.no_grad():
                q = m.q_net(th.as_tensor(eye)).numpy()
            paths.append(greedy_path_length(lambda s: q[s], P, start, t))

        train(model, budget, [log, EveryKEpisodes(log, 1, probe)])
        returns = log.arrays()["returns"][:len(paths)]
    paths_arr = np.asarray(paths, dtype=np.float64)
    conv = episodes_to_convergence(paths_arr, optimal) if len(paths_arr) else None
    metrics = {"learner": learner, "reward": kind, "seed": seed, "episodes": int(len(paths_arr)),
               "optimal_path": optimal, "episodes_to_convergence": conv,
               "final_path": float(paths_arr[-1]) if len(paths_arr) else None}
    return metrics, {"path_length": paths_arr, "returns": np.asarray(returns, dtype=np.float64)}


def run_reward_shaping(store: ResultStore, prof: Ch03Profile) -> Any:
    """Q-learning and DQN with the sparse and the dense reward, every seed."""
    rec = store.experiment("ex3.3_reward_shaping", {"grid": "6x6, two walls", "start": GRID_START,
                                                    "target": GRID.target, "q_episodes": prof.grid_episodes,
                                                    "dqn_steps": prof.grid_dqn_steps}, seeds=list(prof.seeds))
    units = {f"{lr}/{kind}/seed{s}": (lr, kind, s, prof.grid_episodes if lr == "q_learning" else prof.grid_dqn_steps)
             for lr in ("q_learning", "dqn") for kind in ("sparse", "dense") for s in prof.seeds}
    store.run_units_parallel(rec, units, grid_run, workers=prof.workers)
    rec.finish({f"{lr}/{kind}": _median_conv(rec, lr, kind, prof.seeds)
                for lr in ("q_learning", "dqn") for kind in ("sparse", "dense")})
    return rec


def _median_conv(rec: Any, learner: str, kind: str, seeds: tuple[int, ...]) -> float | None:
    """Median episodes to convergence over seeds (a seed that never converged counts as its episode budget + 1)."""
    vals = []
    for s in seeds:
        m = rec.metrics(f"{learner}/{kind}/seed{s}")
        vals.append(m["episodes_to_convergence"] if m["episodes_to_convergence"] is not None else m["episodes"] + 1)
    return float(np.median(vals)) if vals else None


# ---- SB3 on classic control ----------------------------------------------------------------------
CONTROL = {
    "dqn": ("CartPole-v1", AgentConfig("dqn", net_arch=(256, 256), learning_rate=2.3e-3, batch_size=64,
                                       buffer_size=100_000, learning_starts=1000, gamma=0.99,
                                       target_update_interval=10, train_freq=256, gradient_steps=128,
                                       exploration_fraction=0.16, exploration_final_eps=0.04)),
    "ppo": ("CartPole-v1", AgentConfig("ppo", net_arch=(64, 64), activation="tanh", learning_rate=1e-3, gamma=0.98,
                                       n_steps=256, batch_size=64, n_epochs=10, ent_coef=0.0,
                                       extra={"gae_lambda": 0.8})),
    "ddpg": ("Pendulum-v1", AgentConfig("ddpg", net_arch=(64, 64), learning_rate=1e-3, gamma=0.98,
                                        learning_starts=1000, buffer_size=200_000, action_noise="normal",
                                        noise_sigma=0.1)),
    "td3": ("Pendulum-v1", AgentConfig("td3", net_arch=(64, 64), learning_rate=1e-3, gamma=0.98,
                                       learning_starts=1000, buffer_size=200_000, action_noise="normal",
                                       noise_sigma=0.1)),
}


def control_run(spec: tuple[str, int, int]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """One SB3 algorithm on its classic-control task for one seed: the per-episode learning curve."""
    algo, seed, steps = spec
    env_id, cfg = CONTROL[algo]
    model = make_agent(cfg, gym.make(env_id), seed=seed)
    log = train(model, steps).arrays()
    tail = log["returns"][-10:]
    return ({"algo": algo, "env": env_id, "seed": seed, "steps": steps, "episodes": int(len(log["returns"])),
             "final_return_mean10": float(tail.mean()) if len(tail) else None},
            {"returns": log["returns"], "end_steps": log["end_steps"]})


def run_control(store: ResultStore, prof: Ch03Profile) -> Any:
    """DQN and PPO on CartPole-v1, DDPG and TD3 on Pendulum-v1, every seed."""
    rec = store.experiment("sb3_classic_control", {a: {"env": e, "config": repr(c)} for a, (e, c) in CONTROL.items()}
                           | {"cartpole_steps": prof.cartpole_steps, "pendulum_steps": prof.pendulum_steps},
                           seeds=list(prof.seeds))
    units = {f"{a}/seed{s}": (a, s, prof.cartpole_steps if CONTROL[a][0].startswith("CartPole") else prof.pendulum_steps)
             for a in CONTROL for s in prof.seeds}
    store.run_units_parallel(rec, units, control_run, workers=prof.workers)
    rec.finish({a: float(np.mean([rec.metrics(f"{a}/seed{s}")["final_return_mean10"] for s in prof.seeds]))
                for a in CONTROL})
    return rec


# ---- state representation learning -----------------------------------------------------------------
SRL_ENV = {"map": "ch4_env1", "robot": "turtlebot3_waffle_pi", "actions": "discrete3", "camera": True,
           "obs_keys": ("lidar", "camera", "target", "prev_action"), "max_steps": 200, "reward": "distance_difference"}
SRL_KEYS = ("lidar", "camera")


def srl_env() -> gym.Env:
    """The navigation env the SRL data come from (chapter 4's Env-1, LiDAR and camera)."""
    return gym.make("priorlib/NavDiscrete-v0", **SRL_ENV)


def srl_run(spec: tuple[str, int, int, int, int]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """One SRL objective on random-policy data (seeded): metrics of the learned state against the true pose."""
    method, seed, steps, epochs, state_dim = spec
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


def run_srl(store: ResultStore, prof: Ch03Profile) -> Any:
    """Auto-encoder vs MDP-model losses vs robotics priors, every seed (held-out 20 % for the metrics)."""
    rec = store.experiment("srl_comparison", {"env": {k: list(v) if isinstance(v, tuple) else v
                                                      for k, v in SRL_ENV.items()},
                                              "obs_keys": list(SRL_KEYS), "steps": prof.srl_steps,
                                              "epochs": prof.srl_epochs, "state_dim": prof.srl_state_dim},
                           seeds=list(prof.seeds))
    units = {f"{m}/seed{s}": (m, s, prof.srl_steps, prof.srl_epochs, prof.srl_state_dim)
             for m in SRL_METHODS for s in prof.seeds}
    store.run_units_parallel(rec, units, srl_run, workers=prof.workers)
    rec.finish({m: {k: float(np.mean([rec.metrics(f"{m}/seed{s}")[k] for s in prof.seeds]))
                    for k in ("gtc_pose", "gtc_xy", "knn_mse_xy", "lre_xy", "uncorrelated_components")}
                for m in SRL_METHODS})
    return rec


def srl_table(rec: Any) -> str:
    """Mean (over seeds) GTC, KNN-MSE and LRE of each SRL objective."""
    lines = [f"{'objective':<10} {'GTC (x,y,θ)':>11} {'GTC (x,y)':>9} {'KNN-MSE (m²)':>12} {'LRE (m²)':>9} "
             f"{'uncorr. PCs':>11}"]
    for m, v in rec.summary.items():
        lines.append(f"{m:<10} {v['gtc_pose']:>11.3f} {v['gtc_xy']:>9.3f} {v['knn_mse_xy']:>12.3f} "
                     f"{v['lre_xy']:>9.3f} {v['uncorrelated_components']:>11.1f}")
    return "\n".join(lines)


def srl_correlations(rec: Any, seed: int) -> str:
    """Table 4.2's layout: correlation of the first two principal components of each learned state with the
    true x, y, orientation and distance to the target (held-out data, one seed)."""
    from priorlib.srl import correlation_table

    lines = [f"{'objective':<10} {'PC':>3} {'x':>6} {'y':>6} {'theta':>6} {'dist':>6}"]
    for m in SRL_METHODS:
        pc, true = rec.curve(f"{m}/seed{seed}", "pc"), rec.curve(f"{m}/seed{seed}", "true_states")
        table = correlation_table(pc, {n: true[:, i] for i, n in enumerate(("x", "y", "theta", "dist"))})
        for j in range(pc.shape[1]):
            lines.append(f"{m:<10} {j + 1:>3} " + " ".join(f"{table[n][j]:>6.2f}" for n in ("x", "y", "theta", "dist")))
    return "\n".join(lines)


# ---- claims --------------------------------------------------------------------------------------
def prior_checks() -> dict[str, bool]:
    """Each prior and MDP loss against a value computed by hand on a two-sample batch (the 3.priors setup row)."""
    s = th.tensor([[0.0, 0.0], [1.0, 0.0]])
    s2 = th.tensor([[0.0, 1.0], [1.0, 2.0]])
    pairs = th.tensor([[0, 1]])
    return {
        "temporal coherence (3.25)": bool(np.isclose(float(L.temporal_coherence(s, s2)), (1.0 + 4.0) / 2)),
        "causality (3.26)": bool(np.isclose(float(L.causality(s, pairs)), np.exp(-1.0))),
        "proportionality (3.27)": bool(np.isclose(float(L.proportionality(s, s2, pairs)), (1.0 - 2.0) ** 2)),
        "repeatability": bool(np.isclose(float(L.repeatability(s, s2, pairs)), np.exp(-1.0) * 1.0)),
        "auto-encoder (3.20)": bool(np.isclose(float(L.reconstruction(s, s2)), 2.5)),
        "forward model (3.21)": bool(np.isclose(float(L.forward_model(s2, s)), 2.5)),
        "reward model (3.23)": bool(np.isclose(float(L.reward_model(th.tensor([1.0, 0.0]), th.tensor([0.0, 0.0]))),
                                               0.5)),
        "pair rules (same action, causality: different reward)": _pair_rules_hold(),
    }


def _pair_rules_hold() -> bool:
    rng = np.random.default_rng(0)
    groups = np.array([0, 0, 1, 1, 0, 2])
    rewards = np.array([1.0, 1.0, 0.0, 2.0, 3.0, 5.0])
    p = L.sample_pairs(groups, rewards, 200, rng)
    c = L.sample_pairs(groups, rewards, 200, rng, different_reward=True)
    return bool(len(p) and len(c) and (groups[p[:, 0]] == groups[p[:, 1]]).all() and (p[:, 0] != p[:, 1]).all()
                and (rewards[c[:, 0]] != rewards[c[:, 1]]).all() and (groups[c[:, 0]] == groups[c[:, 1]]).all())


def evaluate_claims(store: ResultStore, prof: Ch03Profile, ex31: dict[str, Any], shaping: Any, srl: Any,
                    evidence: dict[str, str]) -> list[Claim]:
    """The chapter's three claims, into ``claims.json``."""
    med = {k: v for k, v in shaping.summary.items()}
    checks_33 = {f"{lr}: dense converges in fewer episodes than sparse (median over seeds)":
                 med[f"{lr}/dense"] is not None and med[f"{lr}/sparse"] is not None
                 and med[f"{lr}/dense"] < med[f"{lr}/sparse"] for lr in ("q_learning", "dqn")}
    pc = prior_checks()
    claims = [
        Claim("3.ex3.1", "a 2-D navigation task discretised into 25 tiers per dimension has 625 states", 625,
              ex31["states"], "reproduced" if ex31["states"] == 625 else "not_reproduced",
              "priorlib/experiments/ch03.py (discretisation)", prof.name, [],
              rule="the 25 x 25 grid-world we build has exactly 625 states"),
        Claim("3.ex3.3", "on a grid-world, a dense reward (negative Manhattan distance to the target) learns faster "
              "than a sparse reward (Fig. 3.13)", "dense learns faster (qualitative)",
              {"median episodes to convergence": med, "checks": checks_33}, verdict_from_checks(checks_33),
              evidence["shaping"], prof.name, list(prof.seeds),
              rule="reproduced if the dense reward's median episodes-to-convergence (greedy path optimal from then "
                   "on) is lower than the sparse reward's for both tabular Q-learning and DQN; partial if for one"),
        Claim("3.priors", "robotics priors of Jonschkowski & Brock: temporal coherence (3.25), causality (3.26), "
              "proportionality (3.27), combined (3.28); AE (3.20); forward/inverse/reward model losses (3.21-3.24)",
              "setup", {"checks": pc, "srl_metrics": srl.summary}, verdict_from_checks(pc), evidence["srl"],
              prof.name, list(prof.seeds),
              rule="every loss equals its hand-computed value on a two-sample batch and pairs obey the rules; the "
                   "metrics table is reported beside it, not judged (the thesis gives no numbers here)"),
    ]
    write_claims(CHAPTER, prof.name, claims, root=store.dir.parent.parent)
    return claims


FIGURE_NAMES = {"shaping": "fig3.13_dense_vs_sparse.png", "control": "sb3_learning_curves.png",
                "srl": "srl_pca_true_xy.png"}


def figure_paths(profile: str) -> dict[str, Path]:
    """Where each chapter-3 figure goes for ``profile``."""
    return figure_files(CHAPTER, profile, FIGURE_NAMES)


relative = repo_relative


def claims_text(claims: list[Claim]) -> str:
    """id and verdict per claim."""
    return "\n".join(f"{c.id:<9} {c.verdict}" for c in claims)


def shaping_table(rec: Any, seeds: tuple[int, ...]) -> str:
    """Episodes to convergence per learner, reward and seed, with the medians."""
    lines = [f"{'learner':<11} {'reward':<7} {'median':>7}  per seed (- = not converged)"]
    for key, med in rec.summary.items():
        learner, kind = key.split("/")
        per = [rec.metrics(f"{key}/seed{s}")["episodes_to_convergence"] for s in seeds]
        lines.append(f"{learner:<11} {kind:<7} {med:>7.0f}  " + " ".join("-" if p is None else str(p) for p in per))
    return "\n".join(lines)


def control_table(rec: Any, seeds: tuple[int, ...]) -> str:
    """Mean return of the last 10 training episodes, per algorithm (mean over seeds) and per seed."""
    lines = [f"{'algo':<5} {'env':<12} {'final return':>12}  per seed"]
    for algo, (env_id, _) in CONTROL.items():
        per = [rec.metrics(f"{algo}/seed{s}")["final_return_mean10"] for s in seeds]
        lines.append(f"{algo:<5} {env_id:<12} {np.mean(per):>12.1f}  " + " ".join(f"{p:.1f}" for p in per))
    return "\n".join(lines)
