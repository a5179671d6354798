"""Temporal-difference learning from experience: TD(0) prediction, SARSA and Q-learning (Eqs. 2.20–2.22)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from priorlib.agents.tabular.result import EpisodeLog, TabularResult, Tracker
from priorlib.agents.tabular.schedules import Epsilon, StepSize, as_step_size, epsilon_at, epsilon_greedy


def discrete_sizes(env: gym.Env) -> tuple[int, int]:
    """(number of states, number of actions) of an env with Discrete spaces; TypeError otherwise."""
    obs, act = env.observation_space, env.action_space
    if not isinstance(obs, gym.spaces.Discrete) or not isinstance(act, gym.spaces.Discrete):
        raise TypeError(f"tabular agents need Discrete observation and action spaces, got {obs} and {act}")
    return int(obs.n), int(act.n)


def sample_action(cum_policy: np.ndarray, state: int, rng: np.random.Generator) -> int:
    """Draw an action from row ``state`` of a cumulative (S, A) policy table."""
    return int(np.searchsorted(cum_policy[state], rng.random() * cum_policy[state, -1], side="right"))


def td0_prediction(env: gym.Env, policy: np.ndarray, *, episodes: int, gamma: float, alpha: float | StepSize = 0.1,
                   seed: int = 0, track: Tracker | None = None) -> TabularResult:
    """Estimate V^π of a stochastic (S, A) policy with TD(0) (Eq. 2.20)."""
    S, A = discrete_sizes(env)
    step = as_step_size(alpha)
    rng = np.random.default_rng(seed)
    cum = np.cumsum(np.asarray(policy, dtype=float), axis=1)
    V, n = np.zeros(S), np.zeros(S, dtype=np.int64)
    log = EpisodeLog(episodes, track)
    for ep in range(episodes):
        s, _ = env.reset(seed=seed if ep == 0 else None)
        ret, t, done = 0.0, 0, False
        while not done:
            s2, r, term, trunc, _ = env.step(sample_action(cum, s, rng))
            n[s] += 1
            V[s] += step(n[s]) * (r + (0.0 if term else gamma * V[s2]) - V[s])
            ret, t, s, done = ret + r, t + 1, s2, term or trunc
        log.end(ep, ret, t, V)
    return log.result(V)


def _td_control(env: gym.Env, *, episodes: int, gamma: float, alpha: float | StepSize, epsilon: Epsilon, seed: int,
                track: Tracker | None, off_policy: bool) -> TabularResult:
    S, A = discrete_sizes(env)
    step = as_step_size(alpha)
    rng = np.random.default_rng(seed)
    Q, n = np.zeros((S, A)), np.zeros((S, A), dtype=np.int64)
    log = EpisodeLog(episodes, track)
    for ep in range(episodes):
        eps = epsilon_at(epsilon, ep, episodes)
        s, _ = env.reset(seed=seed if ep == 0 else None)
        a = epsilon_greedy(Q[s], eps, rng)
        ret, t, done = 0.0, 0, False
        while not done:
            s2, r, term, trunc, _ = env.step(a)
            a2 = epsilon_greedy(Q[s2], eps, rng)
            if term:
                target = r
            elif off_policy:
                target = r + gamma * Q[s2].max()
            else:
                target = r + gamma * Q[s2, a2]
            n[s, a] += 1
            Q[s, a] += step(n[s, a]) * (target - Q[s, a])
            ret, t, s, a, done = ret + r, t + 1, s2, a2, term or trunc
        log.end(ep, ret, t, Q)
    return log.result(Q)


def sarsa(env: gym.Env, *, episodes: int, gamma: float, alpha: float | StepSize = 0.1, epsilon: Epsilon = 0.1,
          seed: int = 0, track: Tracker | None = None) -> TabularResult:
    """On-policy TD control with an ε-greedy policy (Eq. 2.21)."""
    return _td_control(env, episodes=episodes, gamma=gamma, alpha=alpha, epsilon=epsilon, seed=seed, track=track,
                       off_policy=False)


def q_learning(env: gym.Env, *, episodes: int, gamma: float, alpha: float | StepSize = 0.1, epsilon: Epsilon = 0.1,
               seed: int = 0, track: Tracker | None = None) -> TabularResult:
    """Off-policy TD control: ε-greedy behaviour, greedy target max_a' Q(s', a')."""
    return _td_control(env, episodes=episodes, gamma=gamma, alpha=alpha, epsilon=epsilon, seed=seed, track=track,
                       off_policy=True)
