"""Agents: tabular RL (chapter 2) and, later, thin glue over Stable-Baselines3."""
