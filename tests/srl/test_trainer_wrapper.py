"""The SRL trainer learns something, the frozen-encoder wrapper passes check_env, and SB3 DQN trains on it."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import priorlib.envs  # noqa: F401
from priorlib.agents.deep import AgentConfig, make_agent
from priorlib.srl import FrozenEncoderObs, SRLConfig, collect_random, encode, knn_mse, make_encoder, train_srl


def nav_env(**kw):
    return gym.make("priorlib/NavDiscrete-v0", map="ch4_env1", max_steps=100,
                    obs_keys=("lidar", "target", "prev_action"), **kw)


@pytest.fixture(scope="module")
def data():
    return collect_random(nav_env(), 1500, seed=0)


def test_collected_transitions_line_up(data):
    assert len(data) == 1500 and data.states.shape == (1500, 4)
    cont = ~data.dones[:-1]
    np.testing.assert_allclose(data.next_states[:-1][cont], data.states[1:][cont])
    np.testing.assert_allclose(data.next_obs["lidar"][:-1][cont], data.obs["lidar"][1:][cont])


@pytest.mark.parametrize("method", ["ae", "mdp", "priors"])
def test_each_objective_lowers_its_loss(data, method):
    env = nav_env()
    cfg = SRLConfig(method=method, state_dim=3, obs_keys=("lidar",), epochs=4, batch_size=128, seed=0)
    model, hist = train_srl(data, env.observation_space, env.action_space, cfg)
    assert hist["total"][-1] < hist["total"][0]
    assert encode(model, data.obs).shape == (1500, 3)


def test_training_is_deterministic(data):
    env = nav_env()
    cfg = SRLConfig(method="priors", state_dim=2, obs_keys=("lidar",), epochs=1, batch_size=128, seed=3)
    a = encode(train_srl(data, env.observation_space, env.action_space, cfg)[0], data.obs)
    b = encode(train_srl(data, env.observation_space, env.action_space, cfg)[0], data.obs)
    np.testing.assert_array_equal(a, b)


@pytest.mark.filterwarnings("ignore:.*different from the unwrapped")
@pytest.mark.filterwarnings("ignore:.*Box observation space (minimum|maximum) value")
def test_frozen_encoder_wrapper_passes_check_env_and_dqn_trains_on_it():
    env = nav_env()
    enc = make_encoder(env.observation_space, ("lidar",), 4)
    wrapped = FrozenEncoderObs(env, enc, extra_keys=("target", "prev_action"))
    assert wrapped.observation_space.shape == (4 + 2 + 2,)
    check_env(wrapped, skip_render_check=True)
    model = make_agent(AgentConfig("dqn", learning_starts=50, buffer_size=1000), wrapped, seed=0)
    model.learn(300)
    assert model.num_timesteps == 300


def test_bad_srl_input_is_refused(data):
    with pytest.raises(ValueError, match="unknown SRL method"):
        SRLConfig(method="vae")
    with pytest.raises(ValueError, match="unknown SRL loss"):
        SRLConfig(weights={"temporal": 1.0, "slowness": 1.0})
    with pytest.raises(ValueError, match="unknown observation key"):
        make_encoder(nav_env().observation_space, ("camera",), 3)
    with pytest.raises(ValueError, match="not in the env's observations"):
        cam = gym.make("priorlib/NavDiscrete-v0", camera=True, obs_keys=("camera", "lidar"))
        FrozenEncoderObs(nav_env(), make_encoder(cam.observation_space, ("camera",), 3))


def test_frozen_encoder_on_a_batched_env_matches_the_single_env_wrapper():
    from priorlib.envs.vec import BatchedNavVecEnv
    from priorlib.srl import FrozenEncoderVecObs

    kw = dict(map="ch4_env1", max_steps=15, obs_keys=("lidar", "target", "prev_action"))
    venv = BatchedNavVecEnv(4, seed=0, **kw)
    enc = make_encoder(venv.observation_space, ("lidar",), 4)
    wrapped = FrozenEncoderVecObs(venv, enc, extra_keys=("target", "prev_action"))
    single = FrozenEncoderObs(nav_env(), enc, extra_keys=("target", "prev_action"))
    assert wrapped.observation_space == single.observation_space
    raw = venv.task.observe(venv.rng)
    obs = wrapped.reset()
    assert obs.shape == (4, 8)
    for i in range(4):                                   # the batch encodes row by row as the single wrapper does
        row = single.observation({k: v[i] for k, v in venv.task.observe(venv.rng).items()})
        np.testing.assert_allclose(obs[i], row, rtol=1e-5, atol=1e-6)
    del raw
    ends = 0
    for _ in range(20):
        obs, _, done, infos = wrapped.step(np.zeros(4, dtype=np.int64))
        for i in np.flatnonzero(done):
            ends += 1
            assert infos[i]["terminal_observation"].shape == (8,)
    assert ends >= 4
    model = make_agent(AgentConfig("dqn", net_arch=(8,), learning_starts=20, buffer_size=500, replay_ratio=0.25),
                       wrapped, seed=0)
    model.learn(80)
    assert model.num_timesteps == 80 and model._n_updates > 0
    scaled = FrozenEncoderVecObs(BatchedNavVecEnv(2, seed=0, **kw), enc, extra_keys=("target",), scale_extras=True)
    assert np.all(np.abs(scaled.reset()[:, 4:]) <= 1)


def test_the_single_env_wrapper_scales_extras_as_the_batched_one_does():
    from priorlib.envs.vec import BatchedNavVecEnv
    from priorlib.srl import FrozenEncoderVecObs

    kw = dict(map="ch4_env1", max_steps=15, obs_keys=("lidar", "target", "prev_action"))
    venv = BatchedNavVecEnv(1, seed=0, **kw)
    enc = make_encoder(venv.observation_space, ("lidar",), 4)
    batched = FrozenEncoderVecObs(venv, enc, extra_keys=("target", "prev_action"), scale_extras=True,
                                  shift=np.full(4, 0.1), scale=np.full(4, 2.0))
    single = batched.single_env(nav_env())
    assert single.observation_space == batched.observation_space
    raw = {k: v[0] for k, v in venv.task.observe(venv.rng).items()}
    np.testing.assert_allclose(single.observation(raw), batched.convert({k: v[None] for k, v in raw.items()})[0],
                               rtol=1e-5, atol=1e-6)
    assert np.abs(single.observation(raw)[4:]).max() <= 1.0
