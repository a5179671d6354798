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

__all__ = [
    "ACTIONS", "ARROWS", "DPResult", "FiniteMDP", "FiniteMDPEnv", "GRIDWORLD_ID", "GridWorld", "GridWorldEnv", "OneHot",
    "as_stochastic_policy", "bellman_residual", "finite_horizon_evaluation", "greedy_path_length", "shortest_path", "greedy_policy", "open_gridworld", "optimal_action_mask",
    "policy_evaluation", "policy_is_optimal", "policy_iteration", "random_mdp", "thesis_gridworld", "value_iteration",
]
