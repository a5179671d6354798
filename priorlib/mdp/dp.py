"""Dynamic programming on a known FiniteMDP: policy evaluation, value iteration, policy iteration (vectorised)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from priorlib.mdp.finite import FiniteMDP
from priorlib.mdp.kernels import optimality_sweep

#: Two action values closer than this count as tied (an optimal action set may hold several actions).
TIE_TOL = 1e-9


@dataclass(frozen=True)
class DPResult:
    """Values, action values, a greedy policy, and how many sweeps/iterations produced them."""

    V: np.ndarray
    Q: np.ndarray
    policy: np.ndarray
    iterations: int
    residual: float


def bellman_residual(mdp: FiniteMDP, V: np.ndarray) -> float:
    """Sup-norm Bellman-optimality residual max_s |max_a Q(s, a) − V(s)| of a value function."""
    return float(np.max(np.abs(mdp.backup(V).max(axis=1) - V)))


def greedy_policy(Q: np.ndarray) -> np.ndarray:
    """Greedy deterministic policy argmax_a Q(s, a) (lowest index among ties)."""
    return np.asarray(Q).argmax(axis=1)


def optimal_action_mask(Q: np.ndarray, tol: float = TIE_TOL) -> np.ndarray:
    """Boolean (S, A) mask of the actions within ``tol`` of the best action value in each state."""
    Q = np.asarray(Q)
    return Q >= Q.max(axis=1, keepdims=True) - tol


def policy_is_optimal(policy: np.ndarray, Q_star: np.ndarray, states: np.ndarray | None = None) -> bool:
    """True when each chosen action of a deterministic policy lies in the optimal action set of Q*."""
    mask = optimal_action_mask(Q_star)
    idx = np.arange(len(policy)) if states is None else np.asarray(states)
    return bool(np.all(mask[idx, np.asarray(policy)[idx]]))


def policy_evaluation(
    mdp: FiniteMDP, policy: np.ndarray, *, method: str = "exact", tol: float = 1e-12, max_sweeps: int = 1_000_000
) -> np.ndarray:
    """V^π of a deterministic (S,) or stochastic (S, A) policy, by a linear solve or by iterative sweeps."""
    if method not in ("exact", "iterative"):
        raise ValueError(f"unknown method {method!r}; allowed: 'exact', 'iterative'")
    P_pi, r_pi = mdp.policy_matrix(policy)
    S = mdp.n_states
    if method == "iterative":
        V = np.zeros(S)
        for _ in range(max_sweeps):
            V_new = r_pi + mdp.gamma * (P_pi @ V)
            if np.max(np.abs(V_new - V)) < tol:
                return V_new
            V = V_new
        raise RuntimeError(f"iterative policy evaluation did not reach tol={tol} in {max_sweeps} sweeps")
    # exact: (I − γ P_π) V = R_π, with V = 0 pinned on terminal states (needed when γ = 1)
    keep = ~mdp.terminal
    if sp.issparse(P_pi):
        M = sp.identity(S, format="csr") - mdp.gamma * sp.csr_array(P_pi)
        M = sp.csr_array(M[keep][:, keep])
        V_keep = spla.spsolve(M.tocsc(), r_pi[keep])
    else:
        M = np.eye(S) - mdp.gamma * P_pi
        V_keep = np.linalg.solve(M[np.ix_(keep, keep)], r_pi[keep])
    V = np.zeros(S)
    V[keep] = V_keep
    return V


def finite_horizon_evaluation(mdp: FiniteMDP, policy: np.ndarray, horizon: int) -> np.ndarray:
    """Expected (γ-discounted) return of a policy over at most ``horizon`` steps from each state (0 on terminal
    states): an episode truncated at ``horizon``."""
    if not isinstance(horizon, (int, np.integer)) or horizon < 0:
        raise ValueError(f"horizon must be an integer >= 0, got {horizon!r}")
    P_pi, r_pi = mdp.policy_matrix(policy)
    live = ~mdp.terminal
    V = np.zeros(mdp.n_states)
    for _ in range(horizon):
        V = np.where(live, r_pi + mdp.gamma * (P_pi @ V), 0.0)
    return V


def value_iteration(
    mdp: FiniteMDP, *, tol: float = 1e-10, max_sweeps: int = 1_000_000, V0: np.ndarray | None = None
) -> DPResult:
    """Value iteration until the sup-norm change of V (the Bellman residual) falls below ``tol``.

    Each sweep is one compiled pass over a state-major CSR copy of P (``priorlib.mdp.kernels``).
    """
    if tol <= 0:
        raise ValueError(f"tol must be > 0, got {tol}")
    V = np.zeros(mdp.n_states) if V0 is None else np.asarray(V0, dtype=float).copy()
    if V.shape != (mdp.n_states,):
        raise ValueError(f"V0 must have shape ({mdp.n_states},), got {V.shape}")
    csr, reward = mdp.state_major()
    indptr, indices, data = csr.indptr, csr.indices, csr.data
    V_new = np.empty_like(V)
    for sweep in range(1, max_sweeps + 1):
        delta = optimality_sweep(indptr, indices, data, reward, float(mdp.gamma), mdp.n_actions, V, V_new)
        V, V_new = V_new, V
        if delta < tol:
            Q = mdp.backup(V)
            return DPResult(V.copy(), Q, greedy_policy(Q), sweep, bellman_residual(mdp, V))
    raise RuntimeError(f"value iteration did not converge to tol={tol} in {max_sweeps} sweeps (last change {delta:.3g})")


def policy_iteration(mdp: FiniteMDP, *, max_iterations: int = 10_000, policy0: np.ndarray | None = None) -> DPResult:
    """Howard's policy iteration with exact evaluation; the incumbent action is kept on ties (no cycling)."""
    S = mdp.n_states
    policy = np.zeros(S, dtype=int) if policy0 is None else np.asarray(policy0, dtype=int).copy()
    for it in range(1, max_iterations + 1):
        V = policy_evaluation(mdp, policy, method="exact")
        Q = mdp.backup(V)
        best = Q.max(axis=1)
        incumbent = Q[np.arange(S), policy]
        improve = incumbent < best - TIE_TOL
        if not improve.any():
            return DPResult(V, Q, policy, it, bellman_residual(mdp, V))
        policy = np.where(improve, Q.argmax(axis=1), policy)
    raise RuntimeError(f"policy iteration did not stabilise in {max_iterations} iterations")
