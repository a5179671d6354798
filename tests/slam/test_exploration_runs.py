"""Chapter 9's exploration records: Table 9.2's numbers from a run's true poses and map completeness, and a greedy
exploration episode through a SLAM env."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import priorlib.envs  # noqa: F401 - registers the ids
from priorlib.envs.wrappers import FlattenObs
from priorlib.slam.evaluation import exploration_run, exploration_summary
from priorlib.slam.wrapper import SlamWrapper


def test_the_summary_reads_completeness_and_path_at_the_end_the_cap_and_the_completion():
    true = np.array([[0, 0], [1, 0], [2, 0], [2, 2], [2, 3]], dtype=float)      # steps of 1, 1, 2, 1 m
    zeta = np.array([0.2, 0.5, 0.8, 0.95, 0.97])
    s = exploration_summary(true, zeta, complete_at=0.93, cap=2)
    assert (s["steps"], s["completeness"], s["path_length"]) == (4, 0.97, 5.0)
    assert (s["cap"], s["completeness_at_cap"], s["path_length_at_cap"]) == (2, 0.8, 2.0)
    assert (s["steps_to_complete"], s["path_to_complete"]) == (3, 4.0)
    never = exploration_summary(true, zeta * 0.5)
    assert never["steps_to_complete"] is None and never["path_to_complete"] is None and never["cap"] == 4
    with pytest.raises(ValueError, match="must match"):
        exploration_summary(true, zeta[:3])


class Spin:
    """A scripted policy: turn on the spot (the map grows from the first scans, the robot never moves)."""

    def predict(self, obs, deterministic=True):
        return np.array([0.0, 1.0], np.float32), None


def test_a_greedy_exploration_episode_records_every_step():
    kw = dict(map="small_room", robot="husarion", actions="continuous", lidar_beams=40, lidar_max_range=2.0,
              max_steps=25, target_terminates=False, obs_keys=("lidar", "prev_action"))
    keys = ("slam_pose", "map_left", "steps_left")
    env = FlattenObs(SlamWrapper(gym.make("priorlib/NavContinuous-v0", **kw), {"mode": "rbpf", "particles": 5},
                                 obs_keys=keys), keys=kw["obs_keys"] + keys, scale=True)
    run = exploration_run(Spin(), env, start=(1.0, 1.0, 0.0), seed=0)
    assert run["outcome"] == "timeout" and run["steps"] == 25 and run["true"].shape == (26, 3)
    assert run["path_length"] == pytest.approx(0.0, abs=1e-9)                   # it only turned
    assert np.all(np.diff(run["completeness_curve"]) >= -0.05) and 0 < run["completeness"] <= 1
    again = exploration_run(Spin(), env, start=(1.0, 1.0, 0.0), seed=0)
    np.testing.assert_array_equal(again["completeness_curve"], run["completeness_curve"])   # seeded: the same run
