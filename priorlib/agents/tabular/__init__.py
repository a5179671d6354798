"""Tabular RL that only sees experience (chapter 2): MC, TD(0), SARSA, Q-learning, REINFORCE, actor-critic."""

from priorlib.agents.tabular.monte_carlo import mc_control, mc_prediction
from priorlib.agents.tabular.policy_gradient import actor_critic, reinforce, softmax_policy
from priorlib.agents.tabular.result import TabularResult
from priorlib.agents.tabular.schedules import LinearDecay, StepSize, epsilon_greedy
from priorlib.agents.tabular.td import q_learning, sarsa, td0_prediction

__all__ = [
    "LinearDecay", "StepSize", "TabularResult", "actor_critic", "epsilon_greedy", "mc_control", "mc_prediction",
    "q_learning", "reinforce", "sarsa", "softmax_policy", "td0_prediction",
]
