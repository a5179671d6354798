"""Datasets of transitions (o, a, r, o′, done) for state representation learning, with the true states beside them."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import gymnasium as gym
import numpy as np

TRUE_STATE_NAMES = ("x", "y", "theta", "target_distance")


@dataclass
class Transitions:
    """N transitions: observation dicts at t and t+1, actions, rewards, episode ends, and true states at t and t+1."""

    obs: dict[str, np.ndarray]
    next_obs: dict[str, np.ndarray]
    actions: np.ndarray
    rewards: np.ndarray
    dones: np.ndarray
    states: np.ndarray
    next_states: np.ndarray
    state_names: tuple[str, ...] = TRUE_STATE_NAMES

    def __len__(self) -> int:
        return len(self.actions)

    def subset(self, idx: np.ndarray) -> Transitions:
        """The transitions at ``idx``."""
        return Transitions({k: v[idx] for k, v in self.obs.items()}, {k: v[idx] for k, v in self.next_obs.items()},
                           self.actions[idx], self.rewards[idx], self.dones[idx], self.states[idx],
                           self.next_states[idx], self.state_names)


def navigation_state(env: gym.Env) -> np.ndarray:
    """The navigation world's true state: pose (x, y, θ) and distance to the target."""
    base = env.unwrapped
    pose, target = base.pose, base.target
    return np.array([pose[0], pose[1], pose[2], np.hypot(*(pose[:2] - target))])


class OUActions:
    """Random continuous actions that drift like a robot's: an Ornstein–Uhlenbeck process x ← (1 − θ) x + σ ε per step
    (dt = 1) in the box's normalised coordinates, clipped to [−1, 1] and mapped onto the box (0 is its middle).

    A policy for :func:`collect_random` (chapter 5's "randomly generated trajectories": i.i.d. uniform actions change
    every step, so the action-magnitude weight of Eq. 5.1 would be nearly the same for every transition)."""

    def __init__(self, space: gym.spaces.Box, theta: float = 0.15, sigma: float = 0.3, seed: int = 0):
        if not isinstance(space, gym.spaces.Box) or not (np.isfinite(space.low).all() and np.isfinite(space.high).all()):
            raise ValueError(f"OUActions needs a bounded Box action space, got {space}")
        if not (0 < theta <= 1 and sigma > 0):
            raise ValueError(f"OUActions needs 0 < theta <= 1 and sigma > 0, got theta={theta}, sigma={sigma}")
        self.low, self.high = space.low.astype(np.float64), space.high.astype(np.float64)
        self.dtype = space.dtype
        self.theta, self.sigma = theta, sigma
        self.rng = np.random.default_rng(seed)
        self.x = np.zeros(space.shape)

    def __call__(self, obs: Any = None) -> np.ndarray:
        self.x = (1 - self.theta) * self.x + self.sigma * self.rng.standard_normal(self.x.shape)
        u = np.clip(self.x, -1.0, 1.0)
        return (self.low + (u + 1.0) / 2.0 * (self.high - self.low)).astype(self.dtype)


def collect_random(env: gym.Env, steps: int, seed: int = 0, policy: Callable[[Any], Any] | None = None,
                   true_state: Callable[[gym.Env], np.ndarray] = navigation_state) -> Transitions:
    """``steps`` transitions of a random (or given) policy in an env with Dict observations, resetting at episode ends."""
    if steps < 2:
        raise ValueError(f"steps must be >= 2, got {steps}")
    if not isinstance(env.observation_space, gym.spaces.Dict):
        raise ValueError("collect_random needs Dict observations (the navigation world's)")
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    keys = list(obs)
    o, o2 = {k: [] for k in keys}, {k: [] for k in keys}
    acts, rews, dones, st, st2 = [], [], [], [], []
    for _ in range(steps):
        s = true_state(env)
        a = env.action_space.sample() if policy is None else policy(obs)
        nxt, r, term, trunc, _ = env.step(a)
        for k in keys:
            o[k].append(obs[k])
            o2[k].append(nxt[k])
        acts.append(a)
        rews.append(r)
        dones.append(term or trunc)
        st.append(s)
        st2.append(true_state(env))
        obs = env.reset()[0] if (term or trunc) else nxt
    return Transitions({k: np.asarray(v) for k, v in o.items()}, {k: np.asarray(v) for k, v in o2.items()},
                       np.asarray(acts), np.asarray(rews, dtype=np.float64), np.asarray(dones), np.asarray(st),
                       np.asarray(st2))


def held_out_split(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(train, test) indices of ``n`` transitions: a random fifth (at least 20) held out, both in time order."""
    n_test = max(20, n // 5)
    if n_test >= n:
        raise ValueError(f"{n} transitions leave nothing to train on after holding out {n_test}")
    order = np.random.default_rng(seed).permutation(n)
    return np.sort(order[n_test:]), np.sort(order[:n_test])
