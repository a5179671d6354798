import numpy as np
import pytest

from priorlib.envs.vec import BatchedNavVecEnv


def test_batched_env_matches_the_observation_space_and_auto_resets():
    venv = BatchedNavVecEnv(8, seed=0, max_steps=20)
    obs = venv.reset()
    assert obs["lidar"].shape == (8, 100)
    for k in obs:
        assert venv.observation_space[k].contains(obs[k][0])
    dones = 0
    for _ in range(45):
        obs, rew, done, infos = venv.step(np.random.default_rng(0).integers(0, 3, 8))
        for i in np.flatnonzero(done):
            dones += 1
            assert infos[i]["outcome"] in {"reached", "crashed", "timeout"}
            assert "terminal_observation" in infos[i]
            assert venv.task.steps[i] == 0
    assert dones >= 8 and rew.shape == (8,) and rew.dtype == np.float32


def test_batched_env_is_seeded():
    def run(seed):
        venv = BatchedNavVecEnv(4, seed=seed, actions="continuous", lidar_noise=0.02)
        venv.reset()
        rng = np.random.default_rng(1)
        out = []
        for _ in range(30):
            obs, *_ = venv.step(rng.uniform([0, -1], [1, 1], (4, 2)))
            out.append(obs["pose"].copy())
        return np.array(out)
    np.testing.assert_array_equal(run(0), run(0))
    assert not np.array_equal(run(0), run(1))


def test_one_robot_batch_equals_the_single_env_dynamics():
    import gymnasium as gym
    import priorlib.envs  # noqa: F401
    env = gym.make("priorlib/NavContinuous-v0", map="ch4_env4").unwrapped
    env.reset(seed=0, options={"start": (0.7, 0.7, 0.3), "target": (5.2, 4.3)})
    venv = BatchedNavVecEnv(1, actions="continuous", map="ch4_env4")
    venv.reset()
    venv.task.reset(np.array([0]), venv.rng, {"start": (0.7, 0.7, 0.3), "target": (5.2, 4.3)})
    for a in np.random.default_rng(0).uniform([0, -1], [1, 1], (20, 2)):
        o1, r1, *_ = env.step(a)
        o2, r2, *_ = venv.step(a[None])
        np.testing.assert_allclose(o1["pose"], o2["pose"][0])
        np.testing.assert_allclose(o1["lidar"], o2["lidar"][0])
        assert r1 == pytest.approx(float(r2[0]), abs=1e-4)


def test_sb3_ppo_runs_on_the_batched_env():
    """API only; learning on the batched env is asserted in tests/agents/test_nav_learning.py."""
    from stable_baselines3 import PPO
    venv = BatchedNavVecEnv(4, seed=0, lidar_beams=20, max_steps=50)
    model = PPO("MultiInputPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(128)
    assert model.num_timesteps == 128


def test_pybullet_backend_is_refused():
    with pytest.raises(ValueError, match="2-D world only"):
        BatchedNavVecEnv(2, backend="pybullet")


def test_flattened_batch_is_scaled_to_its_bounds_and_flattens_terminal_observations():
    from gymnasium import spaces
    from priorlib.envs.vec import FlattenVecObs

    keys = ("lidar", "target_rel", "prev_action")
    venv = BatchedNavVecEnv(3, seed=0, actions="continuous", max_steps=5, obs_keys=keys)
    flat = FlattenVecObs(venv, keys)
    assert flat.observation_space == spaces.Box(-1, 1, (104,), np.float32)
    obs = flat.reset()
    assert obs.shape == (3, 104) and obs.dtype == np.float32 and np.all(np.abs(obs) <= 1)
    lid = venv.observation_space["lidar"]
    raw = venv.task.world.scan(venv.task.lidar_cfg, venv.rng)
    np.testing.assert_allclose((obs[:, :100] + 1) / 2 * (lid.high - lid.low) + lid.low, raw, rtol=1e-5)
    for _ in range(5):
        obs, _, done, infos = flat.step(np.tile([0.0, 1.0], (3, 1)).astype(np.float32))
    assert done.all()
    for info in infos:
        term = info["terminal_observation"]
        assert term.shape == (104,) and np.all(np.abs(term) <= 1)
    raw_flat = FlattenVecObs(BatchedNavVecEnv(2, seed=0, obs_keys=keys), scale=False)
    assert raw_flat.reset()[:, :100].max() > 1                 # metres, unscaled
    with pytest.raises(ValueError, match="unknown observation key"):
        FlattenVecObs(venv, ("sonar",))


def test_one_env_scaled_flattening_matches_the_batched_one():
    """A policy trained on FlattenVecObs sees the same numbers on one env (e.g. the twin) through FlattenObs(scale=True)."""
    import gymnasium as gym
    import priorlib.envs  # noqa: F401
    from priorlib.envs.vec import FlattenVecObs
    from priorlib.envs.wrappers import FlattenObs

    keys = ("lidar", "target_rel", "prev_action")
    opts = {"start": (0.7, 0.7, 0.3), "target": (3.2, 3.1)}
    single = FlattenObs(gym.make("priorlib/NavContinuous-v0", map="ch4_env1", obs_keys=keys), keys, scale=True)
    batched = FlattenVecObs(BatchedNavVecEnv(1, map="ch4_env1", actions="continuous", obs_keys=keys), keys)
    assert single.observation_space == batched.observation_space
    o1, _ = single.reset(seed=0, options=opts)
    batched.set_options([opts])
    o2 = batched.reset()
    np.testing.assert_allclose(o1, o2[0], rtol=1e-6)
    for a in np.random.default_rng(0).uniform([0, -1], [1, 1], (10, 2)).astype(np.float32):
        o1, *_ = single.step(a)
        o2, *_ = batched.step(a[None])
        np.testing.assert_allclose(o1, o2[0], rtol=1e-5, atol=1e-6)
    with pytest.raises(ValueError, match="not Boxes"):
        from gymnasium import spaces
        from priorlib.envs.wrappers import BoxEntries
        BoxEntries(spaces.Dict({"a": spaces.Discrete(3)}), ("a",), True)
