"""Compiled Bellman sweeps (numba) over a state-major CSR transition matrix: one pass, no temporaries."""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, fastmath=False)
def optimality_sweep(indptr: np.ndarray, indices: np.ndarray, data: np.ndarray, reward: np.ndarray,
                     gamma: float, n_actions: int, V: np.ndarray, V_out: np.ndarray) -> float:
    """V_out[s] = max_a (R[s, a] + γ Σ_s' P[a, s, s'] V[s']); returns max_s |V_out[s] − V[s]|.

    Row ``s * n_actions + a`` of the CSR holds P[a, s, :]; ``reward`` is R flattened state-major.
    """
    S = V.shape[0]
    delta = 0.0
    for s in range(S):
        best = -np.inf
        for a in range(n_actions):
            row = s * n_actions + a
            acc = 0.0
            for k in range(indptr[row], indptr[row + 1]):
                acc += data[k] * V[indices[k]]
            q = reward[row] + gamma * acc
            if q > best:
                best = q
        d = abs(best - V[s])
        if d > delta:
            delta = d
        V_out[s] = best
    return delta
