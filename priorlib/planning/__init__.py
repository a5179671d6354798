"""Classical planners for the navigation world: costmaps, A*, a path follower, DWA (move_base) and frontier exploration."""

from priorlib.planning.astar import plan_cells, plan_path
from priorlib.planning.costmap import Costmap, CostmapConfig, known_map_costmap
from priorlib.planning.dwa import DWAConfig, DWAPlanner
from priorlib.planning.follower import FollowerConfig, PathFollower

__all__ = ["Costmap", "CostmapConfig", "DWAConfig", "DWAPlanner", "FollowerConfig", "PathFollower",
           "known_map_costmap", "plan_cells", "plan_path"]
