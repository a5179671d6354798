"""A pure-pursuit path follower that turns (x, y) waypoints into unicycle commands (fractions of v_max, ω_max)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FollowerConfig:
    """Look-ahead distance, the heading error beyond which the robot turns on the spot, and gains."""

    lookahead: float = 0.35        # m
    rotate_threshold: float = 0.8  # rad
    k_omega: float = 2.0           # ω / ω_max per rad of heading error
    speed: float = 1.0             # fraction of v_max on straight segments

    def __post_init__(self):
        if not self.lookahead > 0:
            raise ValueError(f"lookahead must be > 0, got {self.lookahead}")
        if not 0 < self.speed <= 1:
            raise ValueError(f"speed must be in (0, 1], got {self.speed}")


class PathFollower:
    """Follows one path; :meth:`command` gives (v, ω) fractions for the current pose, :attr:`done` at its end."""

    def __init__(self, path: np.ndarray, cfg: FollowerConfig | None = None, goal_tolerance: float = 0.1):
        path = np.asarray(path, dtype=float)
        if path.ndim != 2 or path.shape[1] != 2 or len(path) == 0:
            raise ValueError(f"path must be a non-empty (M, 2) array of waypoints, got shape {path.shape}")
        self.path, self.cfg = path, cfg or FollowerConfig()
        self.goal_tolerance = goal_tolerance
        self.index = 0
        self.done = False

    def command(self, pose: np.ndarray) -> np.ndarray:
        """(v/v_max, ω/ω_max) towards the look-ahead point."""
        xy = pose[:2]
        if np.hypot(*(self.path[-1] - xy)) <= self.goal_tolerance:
            self.done = True
            return np.zeros(2)
        window = self.path[self.index:self.index + 60]
        self.index += int(np.argmin(np.hypot(*(window - xy).T)))
        ahead = self.path[self.index:]
        far = np.flatnonzero(np.hypot(*(ahead - xy).T) >= self.cfg.lookahead)
        goal = ahead[far[0]] if far.size else self.path[-1]
        err = (np.arctan2(goal[1] - xy[1], goal[0] - xy[0]) - pose[2] + np.pi) % (2 * np.pi) - np.pi
        w = float(np.clip(self.cfg.k_omega * err, -1.0, 1.0))
        if abs(err) > self.cfg.rotate_threshold:
            return np.array([0.0, w])
        v = self.cfg.speed * (1.0 - abs(err) / self.cfg.rotate_threshold) ** 0.5
        return np.array([max(0.05, v), w])
