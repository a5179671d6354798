"""The SLAM pose observation in the start frame (gmapping's map frame): the transform, and the single and batched
wrappers agreeing on it."""

import gymnasium as gym
import numpy as np
import pytest

import priorlib.envs  # noqa: F401
from priorlib.envs.vec import BatchedNavVecEnv
from priorlib.slam.vec import SlamVecEnv
from priorlib.slam.wrapper import SlamWrapper, relative_pose, slam_obs_spaces

KW = dict(map="square", robot="husarion", actions="continuous", lidar_beams=24, max_steps=40,
          target_terminates=False, obs_keys=("lidar",))


def test_relative_pose_rotates_into_the_start_heading():
    origin = np.array([1.0, 2.0, np.pi / 2])
    assert np.allclose(relative_pose(origin, origin), 0.0)
    # one metre further along the start heading (+y in the world) is +x in the start frame
    assert np.allclose(relative_pose(np.array([1.0, 3.0, np.pi / 2]), origin), [1.0, 0.0, 0.0])
    # one metre to the world's +x is to the robot's right: −y in the start frame; the heading wraps to [−π, π)
    assert np.allclose(relative_pose(np.array([2.0, 2.0, -np.pi]), origin), [0.0, -1.0, np.pi / 2])


def test_the_start_frame_box_is_the_same_in_every_map_and_bad_frames_name_themselves():
    a, b = slam_obs_spaces((4, 4), "start"), slam_obs_spaces((10, 6.5), "start")
    assert np.array_equal(a["slam_pose"].high, b["slam_pose"].high) and a["slam_pose"].high[0] == 15.0
    assert slam_obs_spaces((4, 4))["slam_pose"].high[0] == 8.0           # world frame: twice the map's size
    with pytest.raises(ValueError, match="pose_frame"):
        slam_obs_spaces((4, 4), "robot")
    with pytest.raises(ValueError, match="pose_bound"):
        slam_obs_spaces((4, 4), "start", 0.0)


def test_single_and_batched_wrappers_give_the_same_start_frame_pose():
    single = SlamWrapper(gym.make("priorlib/NavContinuous-v0", **KW), {"mode": "known_pose"}, obs_keys=("slam_pose",),
                         pose_frame="start")
    batched = SlamVecEnv(BatchedNavVecEnv(1, seed=3, **KW), {"mode": "known_pose"}, obs_keys=("slam_pose",),
                         pose_frame="start", seed=0)
    o1, _ = single.reset(seed=3)
    o2 = batched.reset()
    assert np.allclose(o1["slam_pose"], 0.0) and np.allclose(o2["slam_pose"][0], 0.0)
    action = np.array([0.5, 0.3], np.float32)
    for _ in range(10):
        o1, *_ = single.step(action)
        batched.step_async(action[None])
        o2, *_ = batched.step_wait()
        assert np.allclose(o1["slam_pose"], o2["slam_pose"][0], atol=1e-5)
    assert np.linalg.norm(o1["slam_pose"][:2]) > 0.1                    # it moved away from the origin
    single.close()
    batched.close()
