"""Chapter 9's curiosity reward (Eqs 9.2–9.3, Algorithm 10): episodic novelty of the SLAM pose estimate.

The thesis adapts episodic curiosity (Savinov et al., a per-episode memory with a fixed capacity and random
replacement) to positions: a buffer 𝓔 of capacity E holds past *novel* positions χ^(x,y); a position is novel when
it lies at least k (1.8 m, Table 9.1) from every element; a novel position pays

    r^c_t = α · (1/M) · Σ_{i ∈ 𝓔} ‖χ_t − χ_i‖      (Eq. 9.3 averaged over the M elements held, as the text says)

and joins the buffer (a random element is replaced when it is full); a position that is not novel pays 0
(Algorithm 10, read without its loop bug: it resets its running value inside the loop). Positions near a wall
(minimum LiDAR range below ``wall_distance``) are not novel ("positions close to the walls are not considered
novel"): they pay 0 and are not stored, so an agent cannot park at a wall and collect the reward.

Choices the thesis leaves open, fixed before any run (reproduction spec ``ch08_ch09.md`` §2.2, A9.2): the buffer is
reset every episode and seeded with the start position (``episodic=True``; Algorithm 10's persistent buffer is
``episodic=False``), E = 50, α = 1 per metre, the near-wall distance 0.5 m. There is no forward model, no learned
novelty: the rule is a pose-distance rule.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class CuriosityConfig:
    """Eq. 9.3's constants: k (novelty distance, m), E (buffer capacity), α (reward per metre of mean distance), the
    near-wall distance (m) and whether the buffer starts afresh (from the start position) every episode."""

    k: float = 1.8
    capacity: int = 50
    alpha: float = 1.0
    wall_distance: float = 0.5
    episodic: bool = True

    def __post_init__(self) -> None:
        for name in ("k", "alpha"):
            if not getattr(self, name) > 0:
                raise ValueError(f"curiosity {name} must be > 0, got {getattr(self, name)}")
        if self.capacity < 1:
            raise ValueError(f"curiosity capacity must be >= 1, got {self.capacity}")
        if self.wall_distance < 0:
            raise ValueError(f"curiosity wall_distance must be >= 0, got {self.wall_distance}")


class NoveltyBuffer:
    """The buffer 𝓔 of novel positions: at most ``capacity`` (x, y) points, a random one replaced when full (a Python
    list: with tens of points a step costs about a microsecond, several times less than numpy's per-call overhead)."""

    def __init__(self, capacity: int, rng: np.random.Generator):
        if capacity < 1:
            raise ValueError(f"capacity must be >= 1, got {capacity}")
        self.capacity, self.rng = int(capacity), rng
        self._xy: list[tuple[float, float]] = []

    def __len__(self) -> int:
        return len(self._xy)

    @property
    def points(self) -> np.ndarray:
        """The stored positions, (M, 2)."""
        return np.array(self._xy, dtype=float).reshape(-1, 2)

    def clear(self) -> None:
        self._xy = []

    def distances(self, xy: Any) -> list[float]:
        """Euclidean distance of ``xy`` to every element."""
        x, y = float(xy[0]), float(xy[1])
        return [math.hypot(a - x, b - y) for a, b in self._xy]

    def add(self, xy: Any) -> None:
        """Store ``xy``; when the buffer is full it replaces a uniformly drawn element."""
        p = (float(xy[0]), float(xy[1]))
        if len(self._xy) < self.capacity:
            self._xy.append(p)
        else:
            self._xy[int(self.rng.integers(self.capacity))] = p


class CuriosityReward:
    """Eq. 9.3 per step for one robot: ``start(xy)`` at an episode's start, then ``step(xy, min_range)`` returns the
    step's r^c and whether the position was novel."""

    def __init__(self, cfg: CuriosityConfig | None = None, seed: int = 0):
        self.cfg = cfg or CuriosityConfig()
        self.buffer = NoveltyBuffer(self.cfg.capacity, np.random.default_rng(seed))

    def start(self, xy: np.ndarray) -> None:
        """A new episode from ``xy``: an episodic buffer starts afresh, holding the start position."""
        if self.cfg.episodic or not len(self.buffer):
            self.buffer.clear()
            self.buffer.add(xy)

    def step(self, xy: np.ndarray, min_range: float) -> tuple[float, bool]:
        """(r^c_t, novel) at position ``xy`` with the LiDAR's minimum range ``min_range`` (m)."""
        if min_range < self.cfg.wall_distance:
            return 0.0, False
        d = self.buffer.distances(xy)
        if d and min(d) < self.cfg.k:
            return 0.0, False
        reward = self.cfg.alpha * sum(d) / len(d) if d else 0.0
        self.buffer.add(xy)
        return reward, True
