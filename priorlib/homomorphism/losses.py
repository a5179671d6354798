"""The losses of chapter 6 (Eqs 6.6–6.11), each a batch mean.

Eq. 6.8's hinge uses the squared Euclidean distance exactly as printed, ε = 1 by default (spec D2); a negative
whose image equals its positive's is masked out rather than counted (``mask``). No gradient is stopped (D10): the
target φe(o′) of Eq. 6.6 carries gradients, as in the thesis and [87].
"""

from __future__ import annotations

from collections.abc import Mapping

import torch as th
from torch.nn import functional as F

#: Every loss term a method may use, in the order of Eq. 6.11.
LOSS_TERMS = ("transition", "reward", "hinge", "action")


def transition_loss(s_next: th.Tensor, s_pred: th.Tensor) -> th.Tensor:
    """Eq. 6.6: E‖φe(o′) − T̄(φe(o), ā)‖² (squared norm summed over the latent dimensions)."""
    return ((s_next - s_pred) ** 2).sum(dim=1).mean()


def reward_loss(r: th.Tensor, r_pred: th.Tensor) -> th.Tensor:
    """Eq. 6.7: E(r − R̄(s̄, ā))²."""
    return ((r.reshape(-1).float() - r_pred.reshape(-1)) ** 2).mean()


def hinge_loss(s_neg: th.Tensor, s_pred: th.Tensor, eps: float = 1.0, mask: th.Tensor | None = None) -> th.Tensor:
    """Eq. 6.8: E max(0, ε − ‖φe(o′_n) − T̄(s̄, ā)‖²) over the negatives o′_n; ``mask`` (bool, per sample) keeps only
    valid negatives (the mean over none is 0)."""
    if eps <= 0:
        raise ValueError(f"the hinge ε must be > 0, got {eps}")
    h = F.relu(eps - ((s_neg - s_pred) ** 2).sum(dim=1))
    if mask is None:
        return h.mean()
    m = mask.float()
    return (h * m).sum() / m.sum().clamp(min=1.0)


def action_loss(a: th.Tensor, logits: th.Tensor) -> th.Tensor:
    """Eq. 6.10: the cross-entropy −Σ_i a_i log δd(ψe(s̄, a))_i of the decoded one-hot action."""
    return F.cross_entropy(logits, a.long().reshape(-1))


def total_loss(parts: Mapping[str, th.Tensor], weights: Mapping[str, float]) -> th.Tensor:
    """Eqs 6.9 / 6.11: Σ ω_term · L_term over the terms in ``parts`` (a missing weight is an error)."""
    missing = [k for k in parts if k not in weights]
    if missing:
        raise ValueError(f"no weight for loss term(s) {missing}; weights: {dict(weights)}")
    return sum(float(weights[k]) * v for k, v in parts.items())
