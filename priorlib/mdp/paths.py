"""Paths on deterministic finite MDPs: a shortest path by breadth-first search, and the greedy policy's path."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def _check_deterministic(P: np.ndarray) -> None:
    if P.ndim != 3 or P.shape[1] != P.shape[2]:
        raise ValueError(f"P must have shape (actions, states, states), got {P.shape}")
    if not np.allclose(P.max(axis=2), 1.0):
        raise ValueError("the MDP is not deterministic: some P[a, s] has no next state with probability 1")


def shortest_path(P: np.ndarray, start: int, target: int) -> list[tuple[int, int]]:
    """(state, action) pairs of a shortest path from ``start`` to ``target`` on a deterministic dense P(a, s, s')
    (breadth-first search, actions tried in index order); ValueError if the target is unreachable."""
    P = np.asarray(P)
    _check_deterministic(P)
    parent: dict[int, tuple[int, int] | None] = {start: None}
    frontier = [start]
    while frontier and target not in parent:
        nxt = []
        for s in frontier:
            for a in range(P.shape[0]):
                s2 = int(np.argmax(P[a, s]))
                if s2 not in parent:
                    parent[s2] = (s, a)
                    nxt.append(s2)
        frontier = nxt
    if target not in parent:
        raise ValueError(f"state {target} cannot be reached from state {start}")
    steps, s = [], target
    while parent[s] is not None:
        steps.append(parent[s])
        s = parent[s][0]
    return steps[::-1]


def greedy_path_length(q_of_state: Callable[[int], np.ndarray], P: np.ndarray, start: int, target: int,
                       limit: int = 100) -> float:
    """Moves the greedy policy of ``q_of_state`` takes from ``start`` to ``target`` on a deterministic P
    (inf if it loops or needs more than ``limit`` moves)."""
    s, seen = start, set()
    for n in range(limit):
        if s == target:
            return float(n)
        if s in seen:
            return float("inf")
        seen.add(s)
        s = int(np.argmax(P[int(np.argmax(q_of_state(s))), s]))
    return float("inf")
