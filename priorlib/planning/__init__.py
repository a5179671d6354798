"""Classical planners for the navigation world: costmaps, A*, a path follower, DWA (move_base), frontier exploration,
and a runner that drives a planner or a policy through a sequence of targets (Fig. 8.8)."""

from priorlib.planning.astar import plan_cells, plan_path
from priorlib.planning.costmap import Costmap, CostmapConfig, known_map_costmap
from priorlib.planning.dwa import DWAConfig, DWAPlanner
from priorlib.planning.follower import FollowerConfig, PathFollower
from priorlib.planning.sequence import SequenceRecord, run_dwa_sequence, run_policy_sequence

__all__ = ["Costmap", "CostmapConfig", "DWAConfig", "DWAPlanner", "FollowerConfig", "PathFollower",
           "SequenceRecord", "known_map_costmap", "plan_cells", "plan_path", "run_dwa_sequence", "run_policy_sequence"]
