"""What a tabular learning run returns."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

#: A function of the current table, recorded after every episode (e.g. max|Q − Q*|).
Tracker = Callable[[np.ndarray], float]


@dataclass
class TabularResult:
    """The learned table (Q, V or policy preferences θ), per-episode returns, lengths and a tracked metric."""

    table: np.ndarray
    returns: np.ndarray
    lengths: np.ndarray
    tracked: np.ndarray | None = None
    critic: np.ndarray | None = None

    def greedy_policy(self) -> np.ndarray:
        """argmax over actions of the (S, A) table."""
        if self.table.ndim != 2:
            raise ValueError("a greedy policy needs an (S, A) table; this run learned state values")
        return self.table.argmax(axis=1)


class EpisodeLog:
    """Collects returns, lengths and tracked values episode by episode."""

    def __init__(self, episodes: int, track: Tracker | None):
        if episodes < 1:
            raise ValueError(f"episodes must be >= 1, got {episodes}")
        self.returns = np.zeros(episodes)
        self.lengths = np.zeros(episodes, dtype=np.int64)
        self.track = track
        self.tracked = np.zeros(episodes) if track is not None else None

    def end(self, episode: int, ret: float, length: int, table: np.ndarray) -> None:
        """Record one finished episode."""
        self.returns[episode] = ret
        self.lengths[episode] = length
        if self.tracked is not None:
            self.tracked[episode] = self.track(table)

    def result(self, table: np.ndarray, critic: np.ndarray | None = None) -> TabularResult:
        """The run's TabularResult."""
        return TabularResult(table, self.returns, self.lengths, self.tracked, critic)
