"""SlamWrapper: Gymnasium API, observations and map rewards, map-completion termination, bad input."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import priorlib.envs  # noqa: F401
from priorlib.slam import SlamWrapper


def make(mode="known_pose", **kw):
    env = gym.make("priorlib/NavContinuous-v0", map="ch8_env1", robot="husarion", lidar_max_range=3.0,
                   max_steps=kw.pop("max_steps", 200), target_terminates=kw.pop("target_terminates", True))
    return SlamWrapper(env, {"mode": mode, "particles": 6}, **kw)


@pytest.mark.filterwarnings("ignore:.*different from the unwrapped")
@pytest.mark.parametrize("mode", ["known_pose", "odometry", "rbpf"])
def test_wrapper_passes_check_env(mode):
    env = make(mode, obs_keys=("slam_pose", "map_left", "steps_left"), map_reward="entropy_reduction",
               map_weight=0.01)
    check_env(env, skip_render_check=True)


def test_observations_and_info_follow_the_map():
    env = make(obs_keys=("slam_pose", "map_left", "steps_left"))
    obs, info = env.reset(seed=0)
    assert set(obs) >= {"lidar", "slam_pose", "map_left", "steps_left"}
    np.testing.assert_allclose(obs["slam_pose"], env.unwrapped.pose, atol=1e-6)     # known pose mode
    assert obs["map_left"][0] == pytest.approx(1 - info["slam"]["completeness"], abs=1e-6)
    assert obs["steps_left"][0] == 1.0
    zeta = [info["slam"]["completeness"]]
    for _ in range(10):
        obs, _, term, trunc, info = env.step(np.array([0.2, 0.5], np.float32))
        zeta.append(info["slam"]["completeness"])
        if term or trunc:
            break
    assert zeta[-1] >= zeta[0] > 0
    assert obs["steps_left"][0] == pytest.approx(1 - len(zeta[1:]) / 200)


def test_completeness_gain_rewards_sum_to_the_map_gained():
    env = make(map_reward="completeness_gain", map_weight=1.0, target_terminates=False)
    plain = gym.make("priorlib/NavContinuous-v0", map="ch8_env1", robot="husarion", lidar_max_range=3.0,
                     max_steps=200, target_terminates=False)
    _, info = env.reset(seed=1)
    plain.reset(seed=1)
    z0, extra = info["slam"]["completeness"], 0.0
    for _ in range(30):
        a = np.array([0.0, 1.0], np.float32)           # spin on the spot: never crashes
        _, r, term, trunc, info = env.step(a)
        _, r0, *_ = plain.step(a)
        extra += r - r0
    assert extra == pytest.approx(info["slam"]["completeness"] - z0)
    assert extra > 0


def test_map_completion_ends_the_episode():
    env = make(complete_at=0.3, r_complete=50.0, target_terminates=False)
    env.reset(seed=0)
    for _ in range(200):
        _, r, term, trunc, info = env.step(np.array([0.0, 1.0], np.float32))
        if term:
            break
    assert term and info["outcome"] == "map_completed" and r == 50.0
    assert info["slam"]["completeness"] >= 0.3


def test_bad_wrapper_arguments_are_refused():
    with pytest.raises(ValueError, match="unknown SLAM observation key"):
        make(obs_keys=("map",))
    with pytest.raises(ValueError, match="unknown map_reward 'entropy'"):
        make(map_reward="entropy")
    with pytest.raises(ValueError, match="complete_at"):
        make(complete_at=1.5)
    with pytest.raises(ValueError, match="navigation-world env"):
        SlamWrapper(gym.make("CartPole-v1"))


def test_information_gain_pays_the_entropy_removed():
    """Eq. 9.6 with the intended sign: H_{t-1} − H_t, paid while mapping; its sum is the entropy the map lost."""
    env = make(map_reward="entropy_reduction", map_weight=1.0, target_terminates=False)
    plain = gym.make("priorlib/NavContinuous-v0", map="ch8_env1", robot="husarion", lidar_max_range=3.0,
                     max_steps=200, target_terminates=False)
    _, info = env.reset(seed=1)
    plain.reset(seed=1)
    h0, gains = info["slam"]["entropy"], []
    for _ in range(30):
        a = np.array([0.0, 1.0], np.float32)           # spin on the spot: every new bearing uncovers cells
        _, r, term, trunc, info = env.step(a)
        _, r0, *_ = plain.step(a)
        gains.append(r - r0)
    assert sum(gains) == pytest.approx(h0 - info["slam"]["entropy"], rel=1e-6)
    assert sum(gains) > 0 and gains[0] > 0          # a step can add a little (a cell's hits disagree), the sum cannot
