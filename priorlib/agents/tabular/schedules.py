"""Exploration and step-size schedules for tabular agents."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LinearDecay:
    """ε falls linearly from ``start`` to ``end`` over the first ``fraction`` of the episodes, then stays."""

    start: float = 1.0
    end: float = 0.05
    fraction: float = 0.8

    def __post_init__(self) -> None:
        for name in ("start", "end"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"LinearDecay.{name} must lie in [0, 1], got {v}")
        if not 0.0 < self.fraction <= 1.0:
            raise ValueError(f"LinearDecay.fraction must lie in (0, 1], got {self.fraction}")

    def value(self, episode: int, episodes: int) -> float:
        """ε for a 0-based ``episode`` of ``episodes``."""
        span = max(self.fraction * episodes, 1.0)
        w = min(episode / span, 1.0)
        return self.start + w * (self.end - self.start)


Epsilon = float | LinearDecay


def epsilon_at(epsilon: Epsilon, episode: int, episodes: int) -> float:
    """ε of a constant or a LinearDecay schedule at ``episode``."""
    if isinstance(epsilon, LinearDecay):
        return epsilon.value(episode, episodes)
    if not 0.0 <= epsilon <= 1.0:
        raise ValueError(f"epsilon must lie in [0, 1], got {epsilon}")
    return float(epsilon)


@dataclass(frozen=True)
class StepSize:
    """Step size α_n = alpha · n^(−power) for the n-th update of an entry (power 0: constant α).

    ``alpha=1, power=1`` gives sample averages; 0.5 < power ≤ 1 meets the Robbins–Monro conditions.
    """

    alpha: float = 0.1
    power: float = 0.0

    def __post_init__(self) -> None:
        if not 0.0 < self.alpha <= 1.0:
            raise ValueError(f"StepSize.alpha must lie in (0, 1], got {self.alpha}")
        if not 0.0 <= self.power <= 1.0:
            raise ValueError(f"StepSize.power must lie in [0, 1], got {self.power}")

    def __call__(self, n: int | np.ndarray) -> float | np.ndarray:
        """α for the n-th (1-based) update."""
        return self.alpha * np.power(n, -self.power) if self.power else self.alpha


def as_step_size(alpha: float | StepSize) -> StepSize:
    """A StepSize from a float (constant α) or a StepSize."""
    return alpha if isinstance(alpha, StepSize) else StepSize(float(alpha), 0.0)


def epsilon_greedy(q: np.ndarray, epsilon: float, rng: np.random.Generator) -> int:
    """ε-greedy action from one state's action values; ties among the best actions broken at random."""
    if rng.random() < epsilon:
        return int(rng.integers(len(q)))
    best = np.flatnonzero(q == q.max())
    return int(best[0] if best.size == 1 else rng.choice(best))
