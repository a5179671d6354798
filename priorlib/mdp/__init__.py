"""Finite MDPs, grid-worlds, dynamic programming, and a Gymnasium environment for them."""

from priorlib.mdp.dp import (
    DPResult,
    bellman_residual,
    finite_horizon_evaluation,
    greedy_policy,
    optimal_action_mask,
    policy_evaluation,
    policy_is_optimal,
    policy_iteration,
    value_iteration,
)
from priorlib.mdp.env import GRIDWORLD_ID, FiniteMDPEnv, GridWorldEnv, OneHot
from priorlib.mdp.finite import FiniteMDP, as_stochastic_policy, random_mdp
from priorlib.mdp.gridworld import ACTIONS, ARROWS, GridWorld, open_gridworld, thesis_gridworld
from priorlib.mdp.paths import greedy_path_length, shortest_path
from priorlib.mdp.pixel_grid import (
    ACTIONS8,
    GRID_STATE_NAMES,
    GRIDS,
    PIXEL_GRID_ID,
    PixelGridConfig,
    PixelGridEnv,
    grid_config,
    grid_true_state,
)

__all__ = [
    "ACTIONS", "ACTIONS8", "ARROWS", "DPResult", "FiniteMDP", "FiniteMDPEnv", "GRIDS", "GRIDWORLD_ID", "GRID_STATE_NAMES",
    "GridWorld", "GridWorldEnv", "OneHot", "PIXEL_GRID_ID", "PixelGridConfig", "PixelGridEnv",
    "as_stochastic_policy", "bellman_residual", "finite_horizon_evaluation", "grid_config", "grid_true_state", "greedy_path_length", "shortest_path", "greedy_policy", "open_gridworld", "optimal_action_mask",
    "policy_evaluation", "policy_is_optimal", "policy_iteration", "random_mdp", "thesis_gridworld", "value_iteration",
]
