"""Every-visit Monte Carlo prediction and ε-greedy control from complete episodes (Eqs. 2.18–2.19)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from priorlib.agents.tabular.result import EpisodeLog, TabularResult, Tracker
from priorlib.agents.tabular.schedules import Epsilon, StepSize, as_step_size, epsilon_at, epsilon_greedy
from priorlib.agents.tabular.td import discrete_sizes, sample_action


def _returns(rewards: list[float], gamma: float) -> np.ndarray:
    """Discounted return G_t of every step of an episode."""
    G = np.empty(len(rewards))
    g = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        g = rewards[t] + gamma * g
        G[t] = g
    return G


def mc_prediction(env: gym.Env, policy: np.ndarray, *, episodes: int, gamma: float,
                  alpha: float | StepSize = StepSize(1.0, 1.0), seed: int = 0,
                  track: Tracker | None = None) -> TabularResult:
    """Every-visit MC estimate of V^π (default step size 1/n: the sample average of the returns)."""
    S, A = discrete_sizes(env)
    step = as_step_size(alpha)
    rng = np.random.default_rng(seed)
    cum = np.cumsum(np.asarray(policy, dtype=float), axis=1)
    V, n = np.zeros(S), np.zeros(S, dtype=np.int64)
    log = EpisodeLog(episodes, track)
    for ep in range(episodes):
        s, _ = env.reset(seed=seed if ep == 0 else None)
        states, rewards, done = [], [], False
        while not done:
            s2, r, term, trunc, _ = env.step(sample_action(cum, s, rng))
            states.append(s)
            rewards.append(r)
            s, done = s2, term or trunc
        for st, g in zip(states, _returns(rewards, gamma)):
            n[st] += 1
            V[st] += step(n[st]) * (g - V[st])
        log.end(ep, float(sum(rewards)), len(rewards), V)
    return log.result(V)


def mc_control(env: gym.Env, *, episodes: int, gamma: float, alpha: float | StepSize = StepSize(1.0, 1.0),
               epsilon: Epsilon = 0.1, seed: int = 0, track: Tracker | None = None) -> TabularResult:
    """Every-visit on-policy MC control with an ε-greedy policy improved after every episode."""
    S, A = discrete_sizes(env)
    step = as_step_size(alpha)
    rng = np.random.default_rng(seed)
    Q, n = np.zeros((S, A)), np.zeros((S, A), dtype=np.int64)
    log = EpisodeLog(episodes, track)
    for ep in range(episodes):
        eps = epsilon_at(epsilon, ep, episodes)
        s, _ = env.reset(seed=seed if ep == 0 else None)
        pairs, rewards, done = [], [], False
        while not done:
            a = epsilon_greedy(Q[s], eps, rng)
            s2, r, term, trunc, _ = env.step(a)
            pairs.append((s, a))
            rewards.append(r)
            s, done = s2, term or trunc
        for (st, at), g in zip(pairs, _returns(rewards, gamma)):
            n[st, at] += 1
            Q[st, at] += step(n[st, at]) * (g - Q[st, at])
        log.end(ep, float(sum(rewards)), len(rewards), Q)
    return log.result(Q)
