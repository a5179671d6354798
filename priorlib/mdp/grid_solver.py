"""Value iteration specialised to grid-worlds: a compiled stencil over the grid, no transition matrix.

A grid-world's P is fixed by geometry (move to a neighbour, blocked moves stay, a failed move stays or
slips), so a Bellman sweep needs only V on the grid: with U = r + γV of arriving in each cell (U = +10
for the terminal target), every action's Q follows from the four neighbours' U. Results equal
``value_iteration(grid.to_mdp())`` (tested); this path exists for large grids, where streaming a
sparse P dominates the cost of a sweep.
"""

from __future__ import annotations

import numba
import numpy as np

from priorlib.mdp.dp import DPResult, greedy_policy
from priorlib.mdp.gridworld import GridWorld


@numba.njit(cache=True)
def _arrival_values(V, U, ty, tx, step_r, target_r, gamma):
    """U[y+1, x+1] = step_r + γ V[y, x] for free cells, target_r at the target (padded by one cell)."""
    H, W = V.shape
    for y in range(H):
        for x in range(W):
            U[y + 1, x + 1] = step_r + gamma * V[y, x]
    U[ty + 1, tx + 1] = target_r


@numba.njit(cache=True, inline="always")
def _outcomes(free_pad, U, y, x):
    """Arrival values of moving up, down, left, right from free cell (y, x) (blocked moves stay), and of staying."""
    stay = U[y + 1, x + 1]
    return (U[y, x + 1] if free_pad[y, x + 1] else stay, U[y + 2, x + 1] if free_pad[y + 2, x + 1] else stay,
            U[y + 1, x] if free_pad[y + 1, x] else stay, U[y + 1, x + 2] if free_pad[y + 1, x + 2] else stay, stay)


@numba.njit(cache=True)
def grid_sweep(free_pad, V, V_out, U, ty, tx, p, q, slip, step_r, target_r, gamma):
    """One Bellman-optimality sweep over the grid; returns max |V_out − V| over free cells."""
    H, W = V.shape
    _arrival_values(V, U, ty, tx, step_r, target_r, gamma)
    delta = 0.0
    for y in range(H):
        for x in range(W):
            if not free_pad[y + 1, x + 1] or (y == ty and x == tx):
                V_out[y, x] = 0.0
                continue
            w0, w1, w2, w3, stay = _outcomes(free_pad, U, y, x)
            if slip:
                c = q / 3.0
                total = w0 + w1 + w2 + w3
                hi = max(max(w0, w1), max(w2, w3)) if p >= c else min(min(w0, w1), min(w2, w3))
                best = (p - c) * hi + c * total  # Q_a = (p − c) w_a + c Σ_b w_b
            else:
                best = p * max(max(w0, w1), max(w2, w3)) + q * stay
            d = abs(best - V[y, x])
            if d > delta:
                delta = d
            V_out[y, x] = best
    return delta


@numba.njit(cache=True)
def grid_q(free_pad, V, Q, U, ty, tx, p, q, slip, step_r, target_r, gamma):
    """Q[y, x, a] (actions up, down, left, right) of every free cell; 0 on the target and obstacles."""
    H, W = V.shape
    _arrival_values(V, U, ty, tx, step_r, target_r, gamma)
    for y in range(H):
        for x in range(W):
            Q[y, x, :] = 0.0
            if not free_pad[y + 1, x + 1] or (y == ty and x == tx):
                continue
            w0, w1, w2, w3, stay = _outcomes(free_pad, U, y, x)
            w = (w0, w1, w2, w3)
            total = w0 + w1 + w2 + w3
            for a in range(4):
                Q[y, x, a] = p * w[a] + ((q / 3.0) * (total - w[a]) if slip else q * stay)


def grid_value_iteration(grid: GridWorld, *, tol: float = 1e-10, max_sweeps: int = 1_000_000) -> DPResult:
    """Value iteration on a grid-world by stencil sweeps; V and Q come back in the grid's state order."""
    if tol <= 0:
        raise ValueError(f"tol must be > 0, got {tol}")
    free_pad = np.zeros((grid.height + 2, grid.width + 2), dtype=np.bool_)
    free_pad[1:-1, 1:-1] = True
    for x, y in grid.obstacles:
        free_pad[y + 1, x + 1] = False
    tx, ty = grid.target
    args = (ty, tx, float(grid.success_prob), 1.0 - float(grid.success_prob), grid.failure == "slip",
            float(grid.step_reward), float(grid.target_reward), float(grid.gamma))
    V, V_new = np.zeros((grid.height, grid.width)), np.zeros((grid.height, grid.width))
    U = np.zeros_like(free_pad, dtype=float)
    for sweep in range(1, max_sweeps + 1):
        delta = grid_sweep(free_pad, V, V_new, U, *args)
        V, V_new = V_new, V
        if delta < tol:
            Q = np.zeros((grid.height, grid.width, 4))
            grid_q(free_pad, V, Q, U, *args)
            free = free_pad[1:-1, 1:-1]
            residual = float(np.max(np.abs(Q.max(axis=2) - V)[free]))
            Qs = Q[free]  # row-major over free cells = the grid's state order
            return DPResult(V[free], Qs, greedy_policy(Qs), sweep, residual)
    raise RuntimeError(f"grid value iteration did not converge to tol={tol} in {max_sweeps} sweeps")
