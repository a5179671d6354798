"""State-representation losses: auto-encoder (Eq. 3.20), MDP models (3.21–3.24) and the robotics priors (3.25–3.28).

Priors after Jonschkowski & Brock (2015), on latent states ŝ = φ(o) and their changes Δŝ_t = ŝ_{t+1} − ŝ_t:

* temporal coherence  E‖Δŝ_t‖²                                         (consecutive states, Eq. 3.25)
* causality           E[exp(−‖ŝ_t1 − ŝ_t2‖²) | a_t1 = a_t2, r_t1 ≠ r_t2]  (Eq. 3.26)
* proportionality     E[(‖Δŝ_t1‖ − ‖Δŝ_t2‖)² | a_t1 = a_t2]             (Eq. 3.27)
* repeatability       E[exp(−‖ŝ_t1 − ŝ_t2‖²) ‖Δŝ_t1 − Δŝ_t2‖² | a_t1 = a_t2]

Pairs are drawn by :func:`sample_pairs` under exactly these rules ("same action": equal discrete
actions, or continuous actions within ``action_tolerance`` in every component).

Chapter 4's reward-shaped priors (Eqs 4.2–4.4) keep the same four formulas and change only the pairs: the
action condition is dropped, proportionality and repeatability pair transitions whose reward *changes*
Δr_t = r_{t+1} − r_t are similar (:func:`reward_change`, ``|Δr_t1 − Δr_t2| < ε_Δr``), and causality pairs
transitions whose rewards differ (``|r_t1 − r_t2| > ε_r``); :func:`threshold_pairs` draws both.

Chapter 5's priors for continuous actions (Eqs 5.1–5.4) pair transitions at random and weight each term by an
action kernel instead of selecting pairs: temporal coherence by e^{−α‖a_t‖} (:func:`kernel_temporal_coherence`, the
weight inside the square as printed), proportionality, repeatability and causality by
k_β(a_t1, a_t2) = e^{−β‖a_t1 − a_t2‖²} (:func:`action_kernel`); :func:`random_pairs` draws the pairs. Chapter 5's
adaptation of [63] keeps the pair rules but calls two continuous actions the same when ``‖a_t1 − a_t2‖ < ε_a``
(:func:`similar_action_pairs`, every pair of a batch compared, not a grid of bins).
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
                 different_reward: bool = False, candidates: int = 8, reward_difference: float = 0.0) -> np.ndarray:
    """Up to n index pairs (i, j), i ≠ j, with the same action group (and, for causality, different rewards:
    ``|r_i − r_j| > reward_difference``, so the default 0 means r_i ≠ r_j).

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
        ok &= (rewards[i] != rewards[j]) if reward_difference == 0 else (np.abs(rewards[i] - rewards[j]) > reward_difference)
    pairs = np.column_stack([i[ok], j[ok]])[:n]
    return pairs


def reward_change(rewards: np.ndarray, dones: np.ndarray) -> np.ndarray:
    """Δr_t = r_{t+1} − r_t for transitions stored in order, episode by episode; NaN where transition t+1 does
    not belong to t's episode (t ended an episode, or t is the last transition stored)."""
    r = np.asarray(rewards, dtype=float).reshape(-1)
    done = np.asarray(dones, dtype=bool).reshape(-1)
    if len(r) != len(done):
        raise ValueError(f"rewards and dones differ in length: {len(r)} vs {len(done)}")
    out = np.full(len(r), np.nan)
    out[:-1] = r[1:] - r[:-1]
    out[done] = np.nan
    return out


def threshold_pairs(values: np.ndarray, n: int, rng: np.random.Generator, threshold: float,
                    similar: bool = True, candidates: int = 2) -> np.ndarray:
    """Up to n index pairs (i, j), i ≠ j, of samples with finite values: ``|v_i − v_j| < threshold`` when
    ``similar``, ``|v_i − v_j| > threshold`` otherwise (NaN values never pair).

    Each pair starts from a uniformly drawn valid sample i and draws j uniformly among the samples that obey
    the rule for i (found in the sorted values), so the pairs are exact and cheap; fewer than n come back
    when few samples have a partner."""
    if not threshold >= 0:
        raise ValueError(f"threshold must be >= 0, got {threshold}")
    v = np.asarray(values, dtype=float).reshape(-1)
    valid = np.flatnonzero(np.isfinite(v))
    if len(valid) < 2:
        return np.zeros((0, 2), dtype=np.int64)
    order = valid[np.argsort(v[valid], kind="stable")]
    sv = v[order]
    i = valid[rng.integers(0, len(valid), size=n * candidates)]
    if similar:
        lo = np.searchsorted(sv, v[i] - threshold, side="right")
        size = np.searchsorted(sv, v[i] + threshold, side="left") - lo
        keep = size > 0
        i, lo, size = i[keep], lo[keep], size[keep]
        j = order[lo + (rng.random(len(i)) * size).astype(int)]
        ok = (i != j) & (np.abs(v[i] - v[j]) < threshold)
    else:
        below = np.searchsorted(sv, v[i] - threshold, side="left")       # values < v_i − threshold
        above = np.searchsorted(sv, v[i] + threshold, side="right")      # first value > v_i + threshold
        count = below + (len(sv) - above)
        keep = count > 0
        i, below, above, count = i[keep], below[keep], above[keep], count[keep]
        k = (rng.random(len(i)) * count).astype(int)
        j = order[np.where(k < below, k, above + (k - below))]
        ok = (i != j) & (np.abs(v[i] - v[j]) > threshold)
    return np.column_stack([i[ok], j[ok]])[:n].astype(np.int64)


def random_pairs(size: int, n: int, rng: np.random.Generator) -> np.ndarray:
    """n index pairs (i, j), i ≠ j, drawn uniformly from ``size`` samples (chapter 5: two independent random draws,
    no selection; the action kernels weight them)."""
    if size < 2:
        return np.zeros((0, 2), dtype=np.int64)
    i = rng.integers(0, size, n)
    j = (i + rng.integers(1, size, n)) % size              # uniform over the other size − 1 samples
    return np.column_stack([i, j]).astype(np.int64)


def similar_action_pairs(actions: np.ndarray, n: int, rng: np.random.Generator, tolerance: float,
                         rewards: np.ndarray | None = None, reward_difference: float = 0.0) -> np.ndarray:
    """Up to n pairs (i, j), i ≠ j, of continuous actions with ``‖a_i − a_j‖ < tolerance`` (chapter 5's adaptation of
    [63]'s "same action"); with ``rewards``, also ``|r_i − r_j| > reward_difference`` (its causality pairs).

    Every pair of the batch is compared (n² distances; meant for batches of a few hundred), and n are drawn
    uniformly from the valid ones, so no pair across a bin edge is missed."""
    if not tolerance > 0:
        raise ValueError(f"tolerance must be > 0, got {tolerance}")
    a = np.asarray(actions, dtype=float).reshape(len(actions), -1)
    ok = ((a[:, None, :] - a[None, :, :]) ** 2).sum(-1) < tolerance ** 2
    np.fill_diagonal(ok, False)
    if rewards is not None:
        r = np.asarray(rewards, dtype=float).reshape(-1)
        diff = np.abs(r[:, None] - r[None, :])
        ok &= (diff > reward_difference) if reward_difference > 0 else (diff != 0)
    i, j = np.nonzero(ok)
    if len(i) > n:
        keep = rng.choice(len(i), n, replace=False)
        i, j = i[keep], j[keep]
    return np.column_stack([i, j]).astype(np.int64)


def action_kernel(a: th.Tensor, pairs: th.Tensor, beta: float) -> th.Tensor:
    """k_β = exp(−β ‖a_t1 − a_t2‖²) per pair (Eqs 5.2–5.4)."""
    a = a.float().reshape(len(a), -1)
    return th.exp(-beta * ((a[pairs[:, 0]] - a[pairs[:, 1]]) ** 2).sum(dim=1))


def kernel_temporal_coherence(s: th.Tensor, s_next: th.Tensor, a: th.Tensor, alpha: float) -> th.Tensor:
    """Eq. 5.1 as printed: mean (‖Δŝ_t‖ e^{−α‖a_t‖})² (a large action lets the state move further)."""
    w = th.exp(-alpha * a.float().reshape(len(a), -1).norm(dim=1))
    return (((s_next - s) ** 2).sum(dim=1) * w ** 2).mean()


def kernel_proportionality(s: th.Tensor, s_next: th.Tensor, a: th.Tensor, pairs: th.Tensor, beta: float) -> th.Tensor:
    """Eq. 5.2: mean (‖Δŝ_t2‖ − ‖Δŝ_t1‖)² k_β over random pairs."""
    if len(pairs) == 0:
        return s.new_zeros(())
    n = (s_next - s).norm(dim=1)
    return ((n[pairs[:, 1]] - n[pairs[:, 0]]) ** 2 * action_kernel(a, pairs, beta)).mean()


def kernel_repeatability(s: th.Tensor, s_next: th.Tensor, a: th.Tensor, pairs: th.Tensor, beta: float) -> th.Tensor:
    """Eq. 5.3: mean ‖Δŝ_t2 − Δŝ_t1‖² e^{−‖ŝ_t2 − ŝ_t1‖²} k_β over random pairs."""
    if len(pairs) == 0:
        return s.new_zeros(())
    ds = s_next - s
    near = th.exp(-((s[pairs[:, 1]] - s[pairs[:, 0]]) ** 2).sum(dim=1))
    return (((ds[pairs[:, 1]] - ds[pairs[:, 0]]) ** 2).sum(dim=1) * near * action_kernel(a, pairs, beta)).mean()


def kernel_causality(s: th.Tensor, a: th.Tensor, pairs: th.Tensor, beta: float) -> th.Tensor:
    """Eq. 5.4: mean e^{−‖ŝ_t2 − ŝ_t1‖²} k_β over random pairs (pushes apart states reached by similar actions)."""
    if len(pairs) == 0:
        return s.new_zeros(())
    return (th.exp(-((s[pairs[:, 1]] - s[pairs[:, 0]]) ** 2).sum(dim=1)) * action_kernel(a, pairs, beta)).mean()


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
