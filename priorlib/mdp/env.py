"""A Gymnasium environment that samples any FiniteMDP, and the registered grid-world ids."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from priorlib.mdp.finite import FiniteMDP
from priorlib.mdp.gridworld import GridWorld, thesis_gridworld


class FiniteMDPEnv(gym.Env):
    """Episodes of a FiniteMDP: Discrete states and actions, terminal states end an episode.

    The reward is the per-transition reward r(s, a, s') when the MDP has one, else R(s, a).
    Episodes start in ``options["state"]`` if given, else in ``start_state``, else uniformly in a
    non-terminal state. ``max_steps`` truncates an episode.
    """

    metadata = {"render_modes": []}

    def __init__(self, mdp: FiniteMDP, max_steps: int = 100, start_state: int | None = None):
        if max_steps < 1:
            raise ValueError(f"max_steps must be >= 1, got {max_steps}")
        self.mdp = mdp
        self.max_steps = int(max_steps)
        self.observation_space = gym.spaces.Discrete(mdp.n_states)
        self.action_space = gym.spaces.Discrete(mdp.n_actions)
        self._starts = np.flatnonzero(~mdp.terminal)
        if self._starts.size == 0:
            raise ValueError("the MDP has no non-terminal state to start in")
        self.start_state = None if start_state is None else self._check_state(start_state, "start_state")
        self._build_tables()
        self.state = int(self._starts[0])
        self.steps = 0

    def _check_state(self, state: Any, name: str) -> int:
        if not (isinstance(state, (int, np.integer)) and 0 <= state < self.mdp.n_states):
            raise ValueError(f"{name} must be a state index in [0, {self.mdp.n_states}), got {state!r}")
        if self.mdp.terminal[state]:
            raise ValueError(f"{name} {state} is a terminal state")
        return int(state)

    def _build_tables(self) -> None:
        """Per (a, s) successor lists with cumulative probabilities and rewards, for O(k) sampling."""
        import scipy.sparse as sp

        stack = self.mdp.stack if self.mdp.sparse else sp.csr_array(self.mdp.stack)
        stack = sp.csr_array(stack)
        stack.eliminate_zeros()
        self._indptr, self._succ = stack.indptr, stack.indices
        self._cum = np.empty_like(stack.data)
        for i in range(stack.shape[0]):
            lo, hi = stack.indptr[i], stack.indptr[i + 1]
            self._cum[lo:hi] = np.cumsum(stack.data[lo:hi])
            self._cum[hi - 1] = 1.0 + 1e-12
        tr = self.mdp.transition_reward
        if tr is None:
            rows = np.repeat(np.arange(stack.shape[0]), np.diff(stack.indptr))
            a, s = np.divmod(rows, self.mdp.n_states)
            self._rew = self.mdp.reward[s, a]
        else:
            trs = sp.csr_array(tr)
            self._rew = np.asarray(trs[np.repeat(np.arange(stack.shape[0]), np.diff(stack.indptr)), stack.indices]).ravel()

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[int, dict]:
        """Start an episode; ``options={"state": s}`` fixes the start state."""
        super().reset(seed=seed)
        options = options or {}
        unknown = set(options) - {"state"}
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; allowed: ['state']")
        if "state" in options:
            self.state = self._check_state(options["state"], "options['state']")
        elif self.start_state is not None:
            self.state = self.start_state
        else:
            self.state = int(self.np_random.choice(self._starts))
        self.steps = 0
        return self.state, {}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict]:
        """Sample s' ~ P[action, s, :] and return (s', r, terminated, truncated, info)."""
        if not (isinstance(action, (int, np.integer)) and 0 <= action < self.mdp.n_actions):
            raise ValueError(f"action must be an integer in [0, {self.mdp.n_actions}), got {action!r}")
        i = int(action) * self.mdp.n_states + self.state
        lo, hi = self._indptr[i], self._indptr[i + 1]
        k = lo + int(np.searchsorted(self._cum[lo:hi], self.np_random.random(), side="right"))
        reward = float(self._rew[k])
        self.state = int(self._succ[k])
        self.steps += 1
        terminated = bool(self.mdp.terminal[self.state])
        truncated = not terminated and self.steps >= self.max_steps
        return self.state, reward, terminated, truncated, {}


class GridWorldEnv(FiniteMDPEnv):
    """A grid-world as a Gymnasium environment (``priorlib/GridWorld-v0``); defaults to the thesis's 3×3 grid."""

    def __init__(self, grid: GridWorld | None = None, max_steps: int = 100, start: tuple[int, int] | None = None,
                 **grid_kwargs: Any):
        if grid is None:
            grid = thesis_gridworld(**grid_kwargs) if grid_kwargs.keys() <= {"success_prob", "gamma", "failure"} \
                else GridWorld(**grid_kwargs)
        elif grid_kwargs:
            raise ValueError(f"pass either grid or grid keyword arguments, not both: {sorted(grid_kwargs)}")
        self.grid = grid
        start_state = None if start is None else grid.state_of(start)
        super().__init__(grid.to_mdp(), max_steps=max_steps, start_state=start_state)


GRIDWORLD_ID = "priorlib/GridWorld-v0"
if GRIDWORLD_ID not in gym.registry:
    gym.register(id=GRIDWORLD_ID, entry_point="priorlib.mdp.env:GridWorldEnv")


class OneHot(gym.ObservationWrapper):
    """A Discrete-state env's state as a one-hot float32 vector (the input of a deep learner on a finite MDP)."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        if not isinstance(env.observation_space, gym.spaces.Discrete):
            raise TypeError(f"OneHot needs a Discrete observation space, got {env.observation_space}")
        self.n = int(env.observation_space.n)
        self.observation_space = gym.spaces.Box(0.0, 1.0, (self.n,), np.float32)

    def observation(self, observation: Any) -> np.ndarray:
        v = np.zeros(self.n, np.float32)
        v[int(observation)] = 1.0
        return v
