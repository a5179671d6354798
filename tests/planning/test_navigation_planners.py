"""DWA (move_base on a known map), the pure-pursuit follower, and frontier exploration in the navigation world."""

import gymnasium as gym
import numpy as np
import pytest

import priorlib.envs  # noqa: F401
from priorlib.envs.maps import FREE
from priorlib.planning import DWAConfig, DWAPlanner, PathFollower, known_map_costmap, plan_path
from priorlib.planning.frontier import ExploreConfig, FrontierExplorer, explore, find_frontiers
from priorlib.slam import Mapper, SlamConfig
from priorlib.slam.grid import UNKNOWN


def nav(map_name="square", **kw):
    return gym.make("priorlib/NavContinuous-v0", map=map_name, robot="husarion", max_steps=kw.pop("max_steps", 600),
                    lidar_max_range=3.0, **kw).unwrapped


def run(env, act):
    while True:
        _, _, term, trunc, info = env.step(act(env.pose).astype(np.float32))
        if term or trunc:
            return info["outcome"]


@pytest.mark.parametrize("seed", range(6))
def test_dwa_reaches_targets_in_square_without_collision(seed):
    env = nav()
    env.reset(seed=seed)
    planner = DWAPlanner(known_map_costmap(env.task.spec, env.task.robot.radius), env.task.robot)
    assert planner.set_goal(env.pose[:2], env.target)
    assert run(env, planner.act) == "reached"


def test_dwa_reaches_targets_behind_walls():
    env = nav("ch8_env2")
    cm = known_map_costmap(env.task.spec, env.task.robot.radius)
    outcomes = []
    for seed in range(8):
        env.reset(seed=seed)
        planner = DWAPlanner(cm, env.task.robot)
        planner.set_goal(env.pose[:2], env.target)
        outcomes.append(run(env, planner.act))
    assert outcomes.count("reached") == 8, outcomes


def test_dwa_keeps_the_dynamic_window():
    env = nav()
    env.reset(seed=0)
    cfg = DWAConfig()
    planner = DWAPlanner(known_map_costmap(env.task.spec, env.task.robot.radius), env.task.robot, cfg)
    planner.set_goal(env.pose[:2], env.target)
    v_prev = w_prev = 0.0
    for _ in range(20):
        env.step(planner.act(env.pose).astype(np.float32))
        assert abs(planner.v - v_prev) <= cfg.acc_lim_x * 0.1 + 1e-9
        assert abs(planner.w - w_prev) <= cfg.acc_lim_theta * 0.1 + 1e-9
        assert not (abs(planner.v) < cfg.min_vel_trans and abs(planner.w) < cfg.min_vel_theta)
        v_prev, w_prev = planner.v, planner.w


def test_astar_and_pure_pursuit_reach_a_target():
    env = nav()
    env.reset(seed=2)
    path = plan_path(known_map_costmap(env.task.spec, env.task.robot.radius), env.pose[:2], env.target,
                     goal_tolerance=0.2)
    follower = PathFollower(path)
    assert run(env, follower.command) == "reached"


def test_frontiers_of_a_known_square_in_unknown_space():
    cls = np.full((40, 40), UNKNOWN, dtype=np.int8)
    cls[10:20, 10:30] = FREE                                  # a 10 x 20 cell known block
    fr = find_frontiers(cls, (0.0, 0.0), 0.1, np.array([1.5, 1.5]), min_frontier_size=0.5)
    assert len(fr) == 1                                       # the ring around it is one 8-connected frontier
    assert fr[0].size == 2 * 10 + 2 * 20                      # 4-neighbours of the block's edge cells
    assert fr[0].centroid == pytest.approx((2.0, 1.5))
    assert find_frontiers(cls, (0.0, 0.0), 0.1, np.array([1.5, 1.5]), min_frontier_size=7.0) == []


def test_frontier_exploration_completes_square_and_stops():
    env = nav(target_terminates=False, max_steps=3000, obs_keys=("lidar", "pose"))
    mapper = Mapper(SlamConfig(mode="known_pose"), env.task.spec, env.task.lidar_cfg.angles, 3.0)
    explorer = FrontierExplorer(env.task.robot, ExploreConfig())
    log = explore(env, mapper, explorer, max_steps=3000, seed=0, start=(0.5, 0.5, 0.0))
    assert log["outcome"] == "complete"
    assert log["completeness"] >= 0.95
    assert log["steps"] < 3000 and explorer.done
    assert np.all(np.diff(log["completeness_curve"]) >= 0)


def test_exploration_needs_a_continuous_env_that_does_not_end_at_the_target():
    mapper_env = nav()
    mapper = Mapper(SlamConfig(mode="known_pose"), mapper_env.task.spec, mapper_env.task.lidar_cfg.angles, 3.0)
    with pytest.raises(ValueError, match="target_terminates=False"):
        explore(mapper_env, mapper)
    with pytest.raises(ValueError, match="continuous-action"):
        explore(gym.make("priorlib/NavDiscrete-v0", target_terminates=False).unwrapped, mapper)
