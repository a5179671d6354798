"""NavConfig.crash_range (a LiDAR reading at or below it ends the episode as a crash: chapter 9's z_min) and NavConfig.fixed_start."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import priorlib.envs  # noqa: F401 - registers the ids

KW = dict(map="ch8_env1", robot="husarion", actions="continuous", lidar_beams=80, lidar_max_range=10.0,
          target_terminates=False, obs_keys=("lidar", "prev_action"), max_steps=50)
AHEAD = np.array([1.0, 0.0], np.float32)


def steps_to_crash(**kw):
    env = gym.make("priorlib/NavContinuous-v0", **{**KW, **kw})
    obs, _ = env.reset(seed=0, options={"start": (0.6, 2.5, np.pi)})       # 0.6 m from the left wall, facing it
    for t in range(1, 20):
        obs, r, term, trunc, info = env.step(AHEAD)
        if term or trunc:
            env.close()
            return t, info["outcome"], float(obs["lidar"].min())
    env.close()
    return None, None, None


def test_a_close_reading_is_a_crash_before_the_footprint_touches():
    t_contact, outcome, _ = steps_to_crash()
    t_range, outcome_range, last = steps_to_crash(crash_range=0.25)
    assert outcome == outcome_range == "crashed"
    assert t_range < t_contact                       # 0.25 m from the wall before the 0.16 m footprint meets it
    assert last <= 0.25
    assert steps_to_crash(crash_range=0.45)[0] < t_range


def test_crash_range_must_be_positive():
    from priorlib.envs.task import NavConfig

    with pytest.raises(ValueError, match="crash_range"):
        NavConfig.from_kwargs(**KW, crash_range=0.0)


def test_a_fixed_start_begins_every_episode_unless_a_reset_option_gives_one():
    from priorlib.envs.vec import BatchedNavVecEnv

    env = BatchedNavVecEnv(3, seed=0, **{**KW, "fixed_start": (2.0, 1.0, 0.5), "max_steps": 3})
    env.reset()
    np.testing.assert_allclose(env.task.world.pose, [[2.0, 1.0, 0.5]] * 3)
    for _ in range(3):                                  # the timeout's auto-reset starts there again
        env.step(np.zeros((3, 2), np.float32))
    np.testing.assert_allclose(env.task.world.pose, [[2.0, 1.0, 0.5]] * 3)
    env.set_options([{"start": (3.8, 1.0, 0.0)}, {}, {}])
    env.reset()
    np.testing.assert_allclose(env.task.world.pose[0], [3.8, 1.0, 0.0])
    np.testing.assert_allclose(env.task.world.pose[1], [2.0, 1.0, 0.5])
    with pytest.raises(ValueError, match="start pose"):
        BatchedNavVecEnv(1, **{**KW, "fixed_start": (3.0, 2.0, 0.0)})      # on Env-1's internal wall
