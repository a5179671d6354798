"""The State-Net of Fig. 4.2 as an SB3 features extractor: end-to-end DQN on a 24×32 camera and a 40-beam LiDAR."""

import gymnasium as gym
import numpy as np
import pytest
import torch as th

import priorlib.envs  # noqa: F401 - registers the navigation envs
from priorlib.agents.config import AgentConfig
from priorlib.agents.deep import make_agent
from priorlib.agents.extractors import StateNetExtractor


def _env():
    return gym.make("priorlib/NavDiscrete-v0", map="ch4_env1", camera=True, lidar_beams=40,
                    obs_keys=("camera", "lidar"), max_steps=50)


def test_end_to_end_dqn_sees_the_raw_image_once_scaled():
    env = _env()
    cfg = AgentConfig("dqn", net_arch=(32,), learning_starts=20, batch_size=16, buffer_size=500,
                      features_extractor="state_net", features_kwargs={"state_dim": 6})
    model = make_agent(cfg, env, seed=0)
    model.learn(60)
    ext = model.q_net.features_extractor
    assert isinstance(ext, StateNetExtractor) and ext.features_dim == 6
    assert ext.transposed == ("camera",)                      # SB3 hands the image over channel-first
    obs, _ = env.reset(seed=1)
    obs_t, _ = model.policy.obs_to_tensor(obs)               # exactly what the Q-network receives
    with th.no_grad():
        via_policy = ext(obs_t)
        direct = ext.encoder({"camera": th.as_tensor(obs["camera"][None]), "lidar": th.as_tensor(obs["lidar"][None])})
    np.testing.assert_allclose(via_policy.numpy(), direct.numpy(), rtol=1e-5, atol=1e-6)
    # and the TD loss trains the encoder: its weights moved from their initial values
    fresh = make_agent(cfg, _env(), seed=0).q_net.features_extractor
    moved = [not th.equal(a, b) for a, b in zip(ext.encoder.parameters(), fresh.encoder.parameters())]
    assert any(moved)


def test_state_net_extractor_needs_dict_observations_and_known_keys():
    with pytest.raises(ValueError, match="Dict observations"):
        StateNetExtractor(gym.spaces.Box(0, 1, (3,)))
    with pytest.raises(ValueError, match="features_kwargs needs a features_extractor"):
        AgentConfig("dqn", features_kwargs={"state_dim": 3})
    with pytest.raises(ValueError, match="unknown observation key"):
        StateNetExtractor(_env().observation_space, obs_keys=("sonar",))
