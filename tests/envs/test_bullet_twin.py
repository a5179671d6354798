import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import priorlib.envs  # noqa: F401
from priorlib.envs.maps import hex_rgb, load_map
from priorlib.envs.navigation import ENV_IDS
from priorlib.envs.robots import ROBOTS

ALL_KEYS = ("lidar", "camera", "pose", "target", "target_rel", "prev_action")
TWIN_IDS = [i for i, kw in ENV_IDS.items() if kw.get("backend") == "pybullet"]
R = ROBOTS["turtlebot3_waffle_pi"]


def twin(**kw):
    return gym.make("priorlib/NavContinuousBullet-v0", **kw).unwrapped


@pytest.mark.parametrize("env_id", TWIN_IDS)
def test_check_env_on_every_twin_id(env_id):
    env = gym.make(env_id, camera=True, obs_keys=ALL_KEYS).unwrapped
    check_env(env, skip_render_check=True)
    env.close()


def test_twin_has_the_same_spaces_as_the_2d_world():
    for kw in ({}, {"camera": True, "obs_keys": ALL_KEYS, "lidar_beams": 40}):
        a = gym.make("priorlib/NavContinuous-v0", **kw)
        b = gym.make("priorlib/NavContinuousBullet-v0", **kw)
        assert a.observation_space == b.observation_space and a.action_space == b.action_space
        b.close()


def test_twin_lidar_matches_the_square_geometry():
    from tests_helpers import analytic_square
    env = twin(lidar_max_range=10.0)
    obs, _ = env.reset(seed=0, options={"start": (2.0, 2.0, 0.0), "target": (3.0, 3.0)})
    expected = analytic_square(2.0, 2.0, env.task.lidar_cfg.angles + float(obs["pose"][2]))
    np.testing.assert_allclose(obs["lidar"], expected, atol=4e-3)
    env.close()


def test_wheel_speeds_track_the_commanded_twist():
    env = twin()
    env.reset(seed=0, options={"start": (1.0, 2.0, 0.0), "target": (3.5, 3.5)})
    for _ in range(10):
        obs, *_ = env.step(np.array([1.0, 0.0], np.float32))
    assert obs["pose"][0] - 1.0 == pytest.approx(R.v_max * 1.0, rel=0.1)
    assert abs(obs["pose"][1] - 2.0) < 0.01
    for _ in range(5):
        obs, *_ = env.step(np.array([0.0, 1.0], np.float32))
    assert obs["pose"][2] == pytest.approx(R.w_max * 0.5, rel=0.15)
    env.close()


def test_twin_crashes_near_the_step_the_2d_geometry_predicts():
    env = twin(max_steps=1000)
    env.reset(seed=0, options={"start": (2.0, 2.0, 0.0), "target": (0.5, 3.5)})
    predicted = int(np.floor((4.0 - R.radius - 2.0) / (R.v_max * 0.1))) + 1
    for k in range(1, 200):
        _, _, terminated, _, info = env.step(np.array([1.0, 0.0], np.float32))
        if terminated:
            break
    assert info["outcome"] == "crashed" and abs(k - predicted) <= 4
    env.close()


def test_twin_camera_sees_the_wall_colour_and_lights_off_is_darker():
    keys = ("camera", "pose")
    env = twin(camera=True, obs_keys=keys)
    obs, _ = env.reset(seed=0, options={"start": (2.0, 2.0, 0.0), "target": (0.5, 0.5)})
    centre = obs["camera"][12, 16].astype(int)
    green = np.array(hex_rgb(load_map("square").walls[1][1]))
    assert np.argmax(centre) == np.argmax(green) == 1
    dark = twin(camera=True, obs_keys=keys, light=0.1)
    obs_dark, _ = dark.reset(seed=0, options={"start": (2.0, 2.0, 0.0), "target": (0.5, 0.5)})
    assert obs_dark["camera"][6:18].mean() < 0.5 * obs["camera"][6:18].mean()
    env.close()
    dark.close()


def test_twin_is_deterministic_for_a_seed():
    def run():
        env = twin(map="ch4_env4")
        env.reset(seed=2)
        env.action_space.seed(2)
        out = [env.step(env.action_space.sample())[0]["pose"] for _ in range(20)]
        env.close()
        return np.array(out)
    np.testing.assert_array_equal(run(), run())


def test_moving_obstacle_shows_in_the_lidar():
    env = twin(map="ch4_env4", moving_obstacle=True, max_steps=100, lidar_max_range=10.0)
    env.reset(seed=0, options={"start": (0.7, 0.7, 0.0), "target": (5.2, 4.3)})
    scans = [env.step(np.array([0.0, 0.0], np.float32))[0]["lidar"] for _ in range(30)]
    assert np.abs(scans[-1] - scans[0]).max() > 0.05      # robot at rest, the world moved
    env.close()


def test_low_wheel_friction_makes_the_twin_slip():
    moved = {}
    for mu in (0.9, 0.02):
        env = twin(wheel_friction=mu)
        env.reset(seed=0, options={"start": (1.0, 2.0, 0.0), "target": (3.5, 3.5)})
        for _ in range(10):
            obs, *_ = env.step(np.array([1.0, 0.0], np.float32))
        moved[mu] = float(obs["pose"][0] - 1.0)
        env.close()
    assert moved[0.02] < 0.8 * moved[0.9]


def test_a_policy_trained_in_2d_runs_unchanged_in_the_twin():
    from stable_baselines3 import PPO
    kw = {"lidar_beams": 20, "max_steps": 50}
    model = PPO("MultiInputPolicy", gym.make("priorlib/NavContinuous-v0", **kw), n_steps=64, batch_size=32,
                n_epochs=1, seed=0, device="cpu")
    model.learn(64)
    env = gym.make("priorlib/NavContinuousBullet-v0", **kw)
    obs, _ = env.reset(seed=0)
    for _ in range(10):
        action, _ = model.predict(obs, deterministic=True)
        obs, _, te, tr, _ = env.step(action)
        if te or tr:
            obs, _ = env.reset()
    env.close()


def test_an_obstacle_appears_across_the_robots_path_at_the_given_step():
    env = twin(map="ch4_env4", moving_obstacle=True, obstacle_on_path_at=5, max_steps=100, lidar_max_range=10.0)
    start, target = (0.7, 0.7, 0.0), (5.3, 0.7)
    obs, _ = env.reset(seed=0, options={"start": start, "target": target})
    ahead = [float(obs["lidar"][0])]                        # beam 0 looks straight ahead, towards the target
    for _ in range(8):
        obs, *_ = env.step(np.array([0.0, 0.0], np.float32))
        ahead.append(float(obs["lidar"][0]))
    # parked outside the room for 4 steps, then on the path, halfway (2.3 m ahead), sliding across it
    assert max(ahead[:5]) - min(ahead[:5]) < 0.01 and env.task.world.moving_placed is not None
    a, b = env.task.world.moving_placed[:2], env.task.world.moving_placed[2:]
    np.testing.assert_allclose((a + b) / 2, [3.0, 0.7], atol=0.02)     # the robot settles by millimetres
    assert abs(a[0] - b[0]) < 0.01 and abs(a[1] - b[1]) == pytest.approx(1.0, abs=0.01)   # the sweep is across the path
    assert ahead[5] < ahead[0] - 0.5 and ahead[5] == pytest.approx(2.3 - 0.15, abs=0.1)
    env.reset(seed=1, options={"start": start, "target": target})
    assert env.task.world.moving_placed is None                  # parked again for the next episode
    env.close()


def test_the_on_path_obstacle_is_refused_where_the_world_cannot_move_it():
    with pytest.raises(ValueError, match="moving_obstacle=True and the pybullet backend"):
        gym.make("priorlib/NavContinuous-v0", moving_obstacle=True, obstacle_on_path_at=5)
    with pytest.raises(ValueError, match="moving_obstacle=True"):
        twin(obstacle_on_path_at=5)
    with pytest.raises(ValueError, match="obstacle_on_path_at must be >= 1"):
        twin(moving_obstacle=True, obstacle_on_path_at=0)
