"""Grid-world MDPs (Example 2.1): cells, obstacles, a terminal target, and moves that may fail.

Coordinates are ``(x, y)``: ``x`` is the column counted from the left, ``y`` the row counted from
the top, so *move-up* decreases ``y``. A move into the border or an obstacle leaves the robot where it
is. A move succeeds with probability ``success_prob``; when it fails the robot either stays where it
is (``failure="stay"``, the default) or slips into one of the three other directions, chosen
uniformly (``failure="slip"``). Rewards follow Eq. 2.2: ``target_reward`` (+10) for the transition
that reaches the target, ``step_reward`` (−1) for every other action. The target is terminal.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from priorlib.mdp.finite import FiniteMDP

#: The thesis's action order: move-up, move-down, move-left, move-right.
ACTIONS = ("up", "down", "left", "right")
ARROWS = ("↑", "↓", "←", "→")
MOVES = np.array([(0, -1), (0, 1), (-1, 0), (1, 0)])
FAILURE_MODES = ("stay", "slip")

#: Above this many states a grid-world builds a sparse P.
SPARSE_ABOVE = 2_000


@dataclass(frozen=True)
class GridWorld:
    """A rectangular grid-world; ``to_mdp()`` turns it into a FiniteMDP over its free cells."""

    width: int
    height: int
    target: tuple[int, int]
    obstacles: frozenset[tuple[int, int]] = frozenset()
    success_prob: float = 0.9
    failure: str = "stay"
    step_reward: float = -1.0
    target_reward: float = 10.0
    gamma: float = 0.9
    cells: tuple[tuple[int, int], ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if int(self.width) != self.width or int(self.height) != self.height or self.width < 1 or self.height < 1:
            raise ValueError(f"grid size must be positive integers, got width={self.width}, height={self.height}")
        object.__setattr__(self, "obstacles", frozenset(tuple(map(int, o)) for o in self.obstacles))
        object.__setattr__(self, "target", tuple(map(int, self.target)))
        for name, cell in [("target", self.target), *(("obstacle", o) for o in sorted(self.obstacles))]:
            if not self.inside(cell):
                raise ValueError(f"{name} {cell} lies outside the {self.width}x{self.height} grid")
        if self.target in self.obstacles:
            raise ValueError(f"target {self.target} lies inside an obstacle")
        if not 0.0 <= self.success_prob <= 1.0:
            raise ValueError(f"success_prob must lie in [0, 1], got {self.success_prob}")
        if self.failure not in FAILURE_MODES:
            raise ValueError(f"unknown failure mode {self.failure!r}; allowed: {', '.join(FAILURE_MODES)}")
        cells = tuple((x, y) for y in range(self.height) for x in range(self.width) if (x, y) not in self.obstacles)
        object.__setattr__(self, "cells", cells)

    # ------------------------------------------------------------------ geometry
    def inside(self, cell: tuple[int, int]) -> bool:
        """True when ``cell`` lies on the grid."""
        return 0 <= cell[0] < self.width and 0 <= cell[1] < self.height

    @property
    def n_states(self) -> int:
        """Number of free cells (the MDP's states, target included)."""
        return len(self.cells)

    def state_of(self, cell: tuple[int, int]) -> int:
        """State index of a free cell; ValueError names a cell that is not free."""
        try:
            return self._index()[tuple(cell)]
        except KeyError:
            raise ValueError(f"cell {tuple(cell)} is not a free cell of the grid") from None

    def _index(self) -> dict[tuple[int, int], int]:
        cache = self.__dict__.get("_index_cache")
        if cache is None:
            cache = {c: i for i, c in enumerate(self.cells)}
            object.__setattr__(self, "_index_cache", cache)
        return cache

    def _successors(self) -> np.ndarray:
        """(A, S) index of the cell each deterministic move leads to (blocked moves stay)."""
        xy = np.array(self.cells)
        grid = -np.ones((self.height, self.width), dtype=np.int64)
        grid[xy[:, 1], xy[:, 0]] = np.arange(len(xy))
        succ = np.empty((len(MOVES), len(xy)), dtype=np.int64)
        for a, (dx, dy) in enumerate(MOVES):
            nx, ny = xy[:, 0] + dx, xy[:, 1] + dy
            ok = (nx >= 0) & (nx < self.width) & (ny >= 0) & (ny < self.height)
            target_idx = np.full(len(xy), -1)
            target_idx[ok] = grid[ny[ok], nx[ok]]
            succ[a] = np.where(target_idx >= 0, target_idx, np.arange(len(xy)))
        return succ

    # ------------------------------------------------------------------ MDP
    def to_mdp(self, sparse: bool | None = None) -> FiniteMDP:
        """The grid-world as a FiniteMDP (sparse P above SPARSE_ABOVE states unless told otherwise)."""
        S, A = self.n_states, len(ACTIONS)
        sparse = S > SPARSE_ABOVE if sparse is None else sparse
        succ = self._successors()
        t = self.state_of(self.target)
        p, q = self.success_prob, 1.0 - self.success_prob
        rows, cols, probs = [], [], []
        states = np.arange(S)
        for a in range(A):
            outcomes = [(succ[a], p)]
            if self.failure == "stay":
                outcomes.append((states, q))
            else:
                outcomes += [(succ[b], q / 3.0) for b in range(A) if b != a]
            for nxt, prob in outcomes:
                nxt = np.where(states == t, t, nxt)  # the target is absorbing
                rows.append(a * S + states)
                cols.append(nxt)
                probs.append(np.full(S, prob))
        rows_, cols_, probs_ = map(np.concatenate, (rows, cols, probs))
        keep = probs_ > 0
        rows_, cols_, probs_ = rows_[keep], cols_[keep], probs_[keep]
        stack = sp.csr_array((probs_, (rows_, cols_)), shape=(A * S, S))
        stack.sum_duplicates()
        r = sp.csr_array(stack, copy=True)
        entering = (r.indices == t) & (np.repeat(np.arange(A * S), np.diff(r.indptr)) % S != t)
        r.data = np.where(entering, self.target_reward, self.step_reward).astype(float)
        from_target = np.repeat(np.arange(A * S), np.diff(r.indptr)) % S == t
        r.data[from_target] = 0.0
        terminal = states == t
        if sparse:
            P = [stack[a * S : (a + 1) * S] for a in range(A)]
            Rt = [r[a * S : (a + 1) * S] for a in range(A)]
        else:
            P = stack.toarray().reshape(A, S, S)
            Rt = r.toarray().reshape(A, S, S)
        return FiniteMDP(P, Rt, self.gamma, terminal=terminal, state_labels=self.cells)

    # ------------------------------------------------------------------ display
    def as_grid(self, values: np.ndarray, fill: float = np.nan) -> np.ndarray:
        """Place per-state ``values`` into a (height, width) array; obstacles get ``fill``."""
        out = np.full((self.height, self.width), fill, dtype=float)
        for (x, y), v in zip(self.cells, np.asarray(values, dtype=float)):
            out[y, x] = v
        return out

    def policy_text(self, action_mask: np.ndarray) -> str:
        """Text grid of the actions in an (S, A) mask (several arrows where actions tie); ■ obstacle, ★ target."""
        width = max(int(action_mask.sum(axis=1).max()), 1)
        lines = []
        for y in range(self.height):
            row = []
            for x in range(self.width):
                if (x, y) in self.obstacles:
                    row.append("■".center(width))
                elif (x, y) == self.target:
                    row.append("★".center(width))
                else:
                    s = self.state_of((x, y))
                    row.append("".join(ARROWS[a] for a in np.flatnonzero(action_mask[s])).center(width))
            lines.append(" ".join(row))
        return "\n".join(lines)


def thesis_gridworld(success_prob: float = 0.9, gamma: float = 0.9, failure: str = "stay") -> GridWorld:
    """Our reconstruction of the 3×3 grid-world of Examples 2.1/2.2 (Figs 2.2/2.3 are not in our text).

    Obstacle in the centre cell (1, 1), target in the top-middle cell (1, 0): a layout in which
    the text's optimal policy — move-up in (0, 2) and (0, 1), move-right in (0, 0) — holds with a
    unique best action, and which matches the reward labels of Fig. 2.2 as they survive in the
    extracted text (−1, +10, −1 on the first row; two cells on the second).
    """
    return GridWorld(3, 3, target=(1, 0), obstacles=frozenset({(1, 1)}), success_prob=success_prob,
                     gamma=gamma, failure=failure)


def open_gridworld(size: int, success_prob: float = 0.9, gamma: float = 0.95, failure: str = "stay") -> GridWorld:
    """A size×size grid with the target in the bottom-right corner and no obstacles (benchmarks)."""
    return GridWorld(size, size, target=(size - 1, size - 1), success_prob=success_prob, gamma=gamma, failure=failure)
