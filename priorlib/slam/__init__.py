"""SLAM for the navigation world: gmapping-style occupancy grids, RBPF SLAM, and a SLAM wrapper for any env."""

from priorlib.slam.grid import (UNKNOWN, OccupancyGrid, cell_accuracy, completeness, entropy_eq_8_13,
                                entropy_eq_8_13_interior, ground_truth, map_entropy)
from priorlib.slam.mapper import MODES, Mapper, SlamConfig
from priorlib.slam.rbpf import RBPF, RBPFConfig
from priorlib.slam.wrapper import MAP_REWARDS, SLAM_OBS_KEYS, SlamWrapper

__all__ = ["MAP_REWARDS", "MODES", "Mapper", "SLAM_OBS_KEYS", "SlamWrapper", "OccupancyGrid", "RBPF", "RBPFConfig", "SlamConfig", "UNKNOWN", "cell_accuracy",
           "completeness", "entropy_eq_8_13", "entropy_eq_8_13_interior", "ground_truth", "map_entropy"]
