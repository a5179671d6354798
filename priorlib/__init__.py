"""priorlib: the executable companion to 'Robotics Deep Reinforcement Learning with Loose Prior Knowledge'."""

__version__ = "0.1.0"
