"""PIRATE in pybullet: pipe networks, the robot, the physics world, the task rules, the Gymnasium env, a scripted
expert.

Importing it registers ``priorlib/Pirate-v0`` (kinematic observations) and ``priorlib/PirateVisual-v0``.
"""

from priorlib.envs.pirate.env import ENV_IDS, PirateConfig, PirateEnv, register_envs
from priorlib.envs.pirate.expert import ScriptedExpert
from priorlib.envs.pirate.pipes import PipeNetwork, bend, evaluation_network, random_network, static_network, straight
from priorlib.envs.pirate.task import OUTCOMES, PirateTask

__all__ = ["ENV_IDS", "OUTCOMES", "PipeNetwork", "PirateConfig", "PirateEnv", "PirateTask", "ScriptedExpert", "bend",
           "evaluation_network", "random_network", "register_envs", "static_network", "straight"]
