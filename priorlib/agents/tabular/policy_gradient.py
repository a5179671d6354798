"""Policy-gradient learning with a tabular softmax policy: REINFORCE (Alg. 5) and one-step actor-critic (Eq. 2.34)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from priorlib.agents.tabular.result import EpisodeLog, TabularResult, Tracker
from priorlib.agents.tabular.td import discrete_sizes


def softmax_policy(theta: np.ndarray) -> np.ndarray:
    """π(a|s) = softmax_a θ[s, a] for an (S, A) preference table."""
    z = theta - theta.max(axis=-1, keepdims=True)
    e = np.exp(z)
    return e / e.sum(axis=-1, keepdims=True)


def _sample(probs: np.ndarray, rng: np.random.Generator) -> int:
    return int(np.searchsorted(np.cumsum(probs), rng.random() * probs.sum(), side="right").clip(0, len(probs) - 1))


def reinforce(env: gym.Env, *, episodes: int, gamma: float, alpha: float = 0.1, seed: int = 0,
              track: Tracker | None = None) -> TabularResult:
    """Monte Carlo policy gradient θ ← θ + α γ^t G_t ∇ln π(A_t|S_t; θ), as in the thesis's Algorithm 5 (no baseline)."""
    S, A = discrete_sizes(env)
    if alpha <= 0:
        raise ValueError(f"alpha must be > 0, got {alpha}")
    rng = np.random.default_rng(seed)
    theta = np.zeros((S, A))
    log = EpisodeLog(episodes, track)
    for ep in range(episodes):
        s, _ = env.reset(seed=seed if ep == 0 else None)
        states, actions, rewards, done = [], [], [], False
        while not done:
            a = _sample(softmax_policy(theta[s]), rng)
            s2, r, term, trunc, _ = env.step(a)
            states.append(s)
            actions.append(a)
            rewards.append(r)
            s, done = s2, term or trunc
        g, disc = 0.0, gamma ** np.arange(len(rewards))
        G = np.empty(len(rewards))
        for t in range(len(rewards) - 1, -1, -1):
            g = rewards[t] + gamma * g
            G[t] = g
        for t, (st, at) in enumerate(zip(states, actions)):
            grad = -softmax_policy(theta[st])
            grad[at] += 1.0
            theta[st] += alpha * disc[t] * G[t] * grad
        log.end(ep, float(sum(rewards)), len(rewards), theta)
    return log.result(theta)


def actor_critic(env: gym.Env, *, episodes: int, gamma: float, alpha_actor: float = 0.1, alpha_critic: float = 0.2,
                 seed: int = 0, track: Tracker | None = None) -> TabularResult:
    """One-step actor-critic: TD(0) critic V̂, actor θ ← θ + α δ_t ∇ln π(A_t|S_t; θ) (Eq. 2.34)."""
    S, A = discrete_sizes(env)
    for name, v in (("alpha_actor", alpha_actor), ("alpha_critic", alpha_critic)):
        if v <= 0:
            raise ValueError(f"{name} must be > 0, got {v}")
    rng = np.random.default_rng(seed)
    theta, V = np.zeros((S, A)), np.zeros(S)
    log = EpisodeLog(episodes, track)
    for ep in range(episodes):
        s, _ = env.reset(seed=seed if ep == 0 else None)
        ret, t, done = 0.0, 0, False
        while not done:
            pi = softmax_policy(theta[s])
            a = _sample(pi, rng)
            s2, r, term, trunc, _ = env.step(a)
            delta = r + (0.0 if term else gamma * V[s2]) - V[s]
            V[s] += alpha_critic * delta
            grad = -pi
            grad[a] += 1.0
            theta[s] += alpha_actor * delta * grad
            ret, t, s, done = ret + r, t + 1, s2, term or trunc
        log.end(ep, ret, t, theta)
    return log.result(theta, critic=V)
