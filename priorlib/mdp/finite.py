"""Finite MDPs as arrays in the pymdptoolbox convention: P of shape (A, S, S), R of shape (S, A).

``P[a, s, s']`` is the probability of reaching ``s'`` when taking ``a`` in ``s``; ``R[s, a]`` is the
expected immediate reward. P may be dense (a numpy array) or sparse (a sequence of A scipy sparse
S×S matrices, as pymdptoolbox accepts). A per-transition reward ``r(s, a, s')`` of the same shape as
P may be given instead of R; the expected reward R is then computed from it, and environments that
sample the MDP emit the per-transition reward. Terminal states are absorbing with zero reward.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

#: Tolerance for "each row of P sums to 1".
ROW_SUM_TOL = 1e-8


def _as_stack(P: np.ndarray | Sequence[sp.spmatrix]) -> tuple[sp.csr_array | np.ndarray, int, int, bool]:
    """Return P as an (A*S, S) matrix (dense array or CSR), plus A, S and whether it is sparse."""
    if isinstance(P, np.ndarray):
        if P.ndim != 3 or P.shape[1] != P.shape[2]:
            raise ValueError(f"P must have shape (A, S, S), got {P.shape}")
        A, S, _ = P.shape
        return np.asarray(P, dtype=float).reshape(A * S, S), A, S, False
    mats = list(P)
    if not mats:
        raise ValueError("P must hold at least one action")
    shapes = {m.shape for m in mats}
    if len(shapes) != 1:
        raise ValueError(f"P's per-action matrices differ in shape: {sorted(shapes)}")
    (S, S2) = shapes.pop()
    if S != S2:
        raise ValueError(f"P's per-action matrices must be square (S, S), got {(S, S2)}")
    stack = sp.csr_array(sp.vstack([sp.csr_array(m, dtype=float) for m in mats], format="csr"))
    stack.sum_duplicates()
    return stack, len(mats), S, True


@dataclass(frozen=True, eq=False)
class FiniteMDP:
    """A validated finite MDP ⟨S, A, T, R, γ⟩ with optional terminal states and state labels."""

    P: np.ndarray | Sequence[sp.spmatrix]
    R: np.ndarray | Sequence[sp.spmatrix]
    gamma: float
    terminal: np.ndarray | None = None
    state_labels: Sequence[object] | None = None
    # derived, filled in __post_init__
    stack: np.ndarray | sp.csr_array = field(init=False, repr=False)
    reward: np.ndarray = field(init=False, repr=False)
    transition_reward: np.ndarray | sp.csr_array | None = field(init=False, repr=False)
    n_states: int = field(init=False)
    n_actions: int = field(init=False)
    sparse: bool = field(init=False)

    def __post_init__(self) -> None:
        stack, A, S, is_sparse = _as_stack(self.P)
        set_ = object.__setattr__
        set_(self, "stack", stack)
        set_(self, "n_actions", A)
        set_(self, "n_states", S)
        set_(self, "sparse", is_sparse)
        self._validate_probabilities()
        reward, transition_reward = self._expected_reward(self.R)
        set_(self, "reward", reward)
        set_(self, "transition_reward", transition_reward)
        if not np.all(np.isfinite(reward)):
            raise ValueError("R contains non-finite values (NaN or inf)")
        terminal = np.zeros(S, dtype=bool) if self.terminal is None else np.asarray(self.terminal, dtype=bool)
        if terminal.shape != (S,):
            raise ValueError(f"terminal must have shape (S,) = ({S},), got {terminal.shape}")
        set_(self, "terminal", terminal)
        self._validate_gamma()
        self._validate_terminals()
        if self.state_labels is not None and len(self.state_labels) != S:
            raise ValueError(f"state_labels has {len(self.state_labels)} entries for {S} states")

    # ------------------------------------------------------------------ validation
    def _validate_probabilities(self) -> None:
        data = self.stack.data if self.sparse else self.stack
        if not np.all(np.isfinite(data)):
            raise ValueError("P contains non-finite values (NaN or inf)")
        if np.any(data < 0):
            rows = np.flatnonzero(np.asarray((self.stack < 0).sum(axis=1)).ravel() > 0)
            a, s = divmod(int(rows[0]), self.n_states)
            raise ValueError(f"P has negative probabilities, first at action {a}, state {s}")
        sums = np.asarray(self.stack.sum(axis=1)).ravel()
        bad = np.flatnonzero(np.abs(sums - 1.0) > ROW_SUM_TOL)
        if bad.size:
            a, s = divmod(int(bad[0]), self.n_states)
            raise ValueError(
                f"P's rows must sum to 1: {bad.size} row(s) do not, first P[{a}, {s}, :] sums to {sums[bad[0]]:.6g}"
            )

    def _validate_gamma(self) -> None:
        g = self.gamma
        if not np.isfinite(g) or g < 0 or g > 1:
            raise ValueError(f"gamma must lie in [0, 1), got {g}")
        if g == 1 and not self.terminal.any():
            raise ValueError("gamma = 1 needs terminal states (an episodic task); infinite-horizon MDPs need 0 <= gamma < 1")

    def _validate_terminals(self) -> None:
        for t in np.flatnonzero(self.terminal):
            for a in range(self.n_actions):
                row = self.row(a, int(t))
                if abs(row[t] - 1.0) > ROW_SUM_TOL:
                    raise ValueError(f"terminal state {t} is not absorbing under action {a}")
            if np.any(self.reward[t] != 0):
                raise ValueError(f"terminal state {t} must have zero reward, got R[{t}] = {self.reward[t]}")

    def _expected_reward(self, R: object) -> tuple[np.ndarray, np.ndarray | sp.csr_array | None]:
        A, S = self.n_actions, self.n_states
        if isinstance(R, np.ndarray) and R.ndim == 2:
            if R.shape != (S, A):
                raise ValueError(f"R must have shape (S, A) = ({S}, {A}), got {R.shape}")
            return np.asarray(R, dtype=float), None
        if isinstance(R, np.ndarray) and R.ndim == 3:
            if R.shape != (A, S, S):
                raise ValueError(f"a per-transition R must have shape (A, S, S) = ({A}, {S}, {S}), got {R.shape}")
            r_stack = np.asarray(R, dtype=float).reshape(A * S, S)
        else:
            r_stack, A2, S2, _ = _as_stack(R)  # type: ignore[arg-type]
            if (A2, S2) != (A, S):
                raise ValueError(f"per-transition R has {A2} actions × {S2} states, P has {A} × {S}")
        weighted = self.stack.multiply(r_stack) if self.sparse else self.stack * np.asarray(
            r_stack.toarray() if sp.issparse(r_stack) else r_stack
        )
        expected = np.asarray(weighted.sum(axis=1)).ravel().reshape(A, S).T
        if self.sparse and not sp.issparse(r_stack):
            r_stack = sp.csr_array(r_stack)
        return np.ascontiguousarray(expected), r_stack

    # ------------------------------------------------------------------ access
    def row(self, action: int, state: int) -> np.ndarray:
        """Dense next-state distribution P[action, state, :]."""
        i = action * self.n_states + state
        if self.sparse:
            return self.stack[[i], :].toarray().ravel()
        return self.stack[i]

    def state_major(self) -> tuple[sp.csr_array, np.ndarray]:
        """P as a CSR with row ``s * A + a`` = P[a, s, :], and R flattened the same way (cached)."""
        cached = self.__dict__.get("_state_major")
        if cached is None:
            S, A = self.n_states, self.n_actions
            stack = self.stack if self.sparse else sp.csr_array(self.stack)
            order = (np.arange(S)[:, None] + S * np.arange(A)[None, :]).ravel()  # row s*A + a <- a*S + s
            csr = sp.csr_array(stack[order])
            csr.sort_indices()
            cached = (csr, np.ascontiguousarray(self.reward.ravel()))
            object.__setattr__(self, "_state_major", cached)
        return cached

    def dense_P(self) -> np.ndarray:
        """P as a dense (A, S, S) array."""
        full = self.stack.toarray() if self.sparse else self.stack
        return full.reshape(self.n_actions, self.n_states, self.n_states)

    def toolbox_arrays(self) -> tuple[list | np.ndarray, np.ndarray]:
        """(P, R) in the form pymdptoolbox accepts: per-action CSR list (or dense array), and R (S, A)."""
        if self.sparse:
            S = self.n_states
            return [sp.csr_matrix(self.stack[a * S : (a + 1) * S]) for a in range(self.n_actions)], self.reward
        return self.dense_P(), self.reward

    def backup(self, V: np.ndarray) -> np.ndarray:
        """One Bellman backup: Q[s, a] = R[s, a] + γ Σ_s' P[a, s, s'] V[s'], shape (S, A)."""
        nxt = self.stack @ V
        return self.reward + self.gamma * nxt.reshape(self.n_actions, self.n_states).T

    def policy_matrix(self, policy: np.ndarray) -> tuple[np.ndarray | sp.csr_array, np.ndarray]:
        """Transition matrix P_π (S, S) and reward vector R_π (S,) of a deterministic (S,) or stochastic (S, A) policy."""
        pi = as_stochastic_policy(policy, self.n_states, self.n_actions)
        S, A = self.n_states, self.n_actions
        r_pi = (pi * self.reward).sum(axis=1)
        if self.sparse:
            weights = sp.diags_array(pi.T.ravel())
            weighted = weights @ self.stack
            P_pi = sp.csr_array(sum(weighted[a * S : (a + 1) * S] for a in range(A)))
        else:
            P_pi = np.einsum("sa,ast->st", pi, self.dense_P())
        return P_pi, r_pi


def as_stochastic_policy(policy: np.ndarray, n_states: int, n_actions: int) -> np.ndarray:
    """Return a policy as an (S, A) probability table; a deterministic (S,) action array is one-hot encoded."""
    policy = np.asarray(policy)
    if policy.shape == (n_states,):
        if not np.issubdtype(policy.dtype, np.integer) or policy.min() < 0 or policy.max() >= n_actions:
            raise ValueError(f"a deterministic policy must hold integer actions in [0, {n_actions}), got {policy}")
        pi = np.zeros((n_states, n_actions))
        pi[np.arange(n_states), policy] = 1.0
        return pi
    if policy.shape != (n_states, n_actions):
        raise ValueError(f"policy must have shape (S,) or (S, A) = ({n_states}, {n_actions}), got {policy.shape}")
    if np.any(policy < 0) or np.any(np.abs(policy.sum(axis=1) - 1) > ROW_SUM_TOL):
        raise ValueError("a stochastic policy's rows must be probability distributions")
    return policy.astype(float)


def random_mdp(n_states: int, n_actions: int, gamma: float, rng: np.random.Generator, branching: int | None = None) -> FiniteMDP:
    """A random dense MDP (each (s, a) reaches ``branching`` successors, all if None) for tests and benchmarks."""
    k = n_states if branching is None else branching
    P = np.zeros((n_actions, n_states, n_states))
    for a in range(n_actions):
        for s in range(n_states):
            succ = rng.choice(n_states, size=k, replace=False)
            P[a, s, succ] = rng.dirichlet(np.ones(k))
    R = rng.normal(size=(n_states, n_actions))
    return FiniteMDP(P, R, gamma)
