"""State-representation losses: auto-encoder (Eq. 3.20), MDP models (3.21–3.24) and the robotics priors (3.25–3.28).

Priors after Jonschkowski & Brock (2015), on latent states ŝ = φ(o) and their changes Δŝ_t = ŝ_{t+1} − ŝ_t:

* temporal coherence  E‖Δŝ_t‖²                                         (consecutive states, Eq. 3.25)
* causality           E[exp(−‖ŝ_t1 − ŝ_t2‖²) | a_t1 = a_t2, r_t1 ≠ r_t2]  (Eq. 3.26)
* proportionality     E[(‖Δŝ_t1‖ − ‖Δŝ_t2‖)² | a_t1 = a_t2]             (Eq. 3.27)
* repeatability       E[exp(−‖ŝ_t1 − ŝ_t2‖²) ‖Δŝ_t1 − Δŝ_t2‖² | a_t1 = a_t2]

Pairs are drawn by :func:`sample_pairs` under exactly these rules ("same action": equal discrete
actions, or continuous actions within ``action_tolerance`` in every component).
"""

from __future__ import annotations

import numpy as np
import torch as th

PRIORS = ("temporal", "causality", "proportionality", "repeatability")
MODEL_LOSSES = ("forward", "inverse", "reward")


def action_groups(actions: np.ndarray, action_tolerance: float = 0.0) -> np.ndarray:
    """An integer group per sample: equal for samples whose actions count as the same."""
    a = np.asarray(actions)
    if a.ndim == 1 or (a.ndim == 2 and a.shape[1] == 1 and a.dtype.kind in "iu"):
        return np.unique(a.reshape(len(a)), return_inverse=True)[1]
    a = a.reshape(len(a), -1).astype(float)
    if action_tolerance > 0:
        a = np.round(a / action_tolerance)
    return np.unique(a, axis=0, return_inverse=True)[1].reshape(len(a))


def sample_pairs(groups: np.ndarray, rewards: np.ndarray, n: int, rng: np.random.Generator,
                 different_reward: bool = False, candidates: int = 8) -> np.ndarray:
    """Up to n index pairs (i, j), i ≠ j, with the same action group (and, for causality, different rewards).

    Each pair starts from a uniformly drawn sample i and takes a partner j from i's group; pairs that break
    the rule are discarded, so fewer than n may come back when the data hold few valid pairs."""
    groups = np.asarray(groups)
    rewards = np.asarray(rewards, dtype=float)
    order = np.argsort(groups, kind="stable")
    sorted_g = groups[order]
    starts = np.searchsorted(sorted_g, groups, side="left")
    sizes = np.searchsorted(sorted_g, groups, side="right") - starts
    i = rng.integers(0, len(groups), size=n * candidates)
    i = i[sizes[i] > 1]
    j = order[starts[i] + (rng.random(len(i)) * sizes[i]).astype(int)]
    ok = i != j
    if different_reward:
        ok &= rewards[i] != rewards[j]
    pairs = np.column_stack([i[ok], j[ok]])[:n]
    return pairs


def temporal_coherence(s: th.Tensor, s_next: th.Tensor) -> th.Tensor:
    """Eq. 3.25: mean ‖ŝ_{t+1} − ŝ_t‖²."""
    return ((s_next - s) ** 2).sum(dim=1).mean()


def causality(s: th.Tensor, pairs: th.Tensor) -> th.Tensor:
    """Eq. 3.26 over pairs with the same action and different rewards."""
    if len(pairs) == 0:
        return s.new_zeros(())
    d = s[pairs[:, 0]] - s[pairs[:, 1]]
    return th.exp(-(d ** 2).sum(dim=1)).mean()


def proportionality(s: th.Tensor, s_next: th.Tensor, pairs: th.Tensor) -> th.Tensor:
    """Eq. 3.27 over pairs with the same action."""
    if len(pairs) == 0:
        return s.new_zeros(())
    n = (s_next - s).norm(dim=1)
    return ((n[pairs[:, 0]] - n[pairs[:, 1]]) ** 2).mean()


def repeatability(s: th.Tensor, s_next: th.Tensor, pairs: th.Tensor) -> th.Tensor:
    """Jonschkowski & Brock's repeatability prior over pairs with the same action."""
    if len(pairs) == 0:
        return s.new_zeros(())
    ds = s_next - s
    w = th.exp(-((s[pairs[:, 0]] - s[pairs[:, 1]]) ** 2).sum(dim=1))
    return (w * ((ds[pairs[:, 0]] - ds[pairs[:, 1]]) ** 2).sum(dim=1)).mean()


def reconstruction(x: th.Tensor, x_hat: th.Tensor) -> th.Tensor:
    """Eq. 3.20: mean squared reconstruction error per sample."""
    return ((x - x_hat) ** 2).flatten(1).sum(dim=1).mean()


def forward_model(s_next: th.Tensor, s_pred: th.Tensor) -> th.Tensor:
    """Eq. 3.21: ‖φ(o_{t+1}) − T̄(φ(o_t), a_t)‖² (the target is the encoded next observation)."""
    return ((s_next - s_pred) ** 2).sum(dim=1).mean()


def inverse_model(a: th.Tensor, a_pred: th.Tensor, discrete: bool) -> th.Tensor:
    """Eq. 3.22: squared error for continuous actions; cross-entropy for discrete ones (a one-hot MSE's stand-in)."""
    if discrete:
        return th.nn.functional.cross_entropy(a_pred, a.long().reshape(-1))
    return ((a - a_pred) ** 2).sum(dim=1).mean()


def reward_model(r: th.Tensor, r_pred: th.Tensor) -> th.Tensor:
    """Eq. 3.23: (r_t − R̄(φ(o_t), a_t))²."""
    return ((r.reshape(-1) - r_pred.reshape(-1)) ** 2).mean()
