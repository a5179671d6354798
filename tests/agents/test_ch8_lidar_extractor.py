"""Fig. 8.2's LiDAR feature extractor: 3 × Conv1d (8 filters, stride 2, kernels 5, 3, 3) over 100 beams scaled by
1/3 m, concatenated with the previous action and the robot-frame target, inside chapter 8's DDPG."""

import gymnasium as gym
import numpy as np
import pytest
import torch as th

import priorlib.envs  # noqa: F401 - registers the navigation envs
from priorlib.agents.config import AgentConfig
from priorlib.agents.deep import LateActionCritic, make_agent
from priorlib.agents.extractors import EXTRACTORS, LidarConvExtractor, conv_lengths, min_beams

KEYS = ("lidar", "prev_action", "target_rel")


def _space(beams=100, max_range=3.0, keys=KEYS):
    all_spaces = {"lidar": gym.spaces.Box(0.15, max_range, (beams,), np.float32),
                  "prev_action": gym.spaces.Box(np.array([0, -1], np.float32), np.array([1, 1], np.float32)),
                  "target_rel": gym.spaces.Box(-6.0, 6.0, (2,), np.float32)}
    return gym.spaces.Dict({k: all_spaces[k] for k in keys})


def _env():
    """Chapter 8's observation: a 100-beam 360° LiDAR at 3 m, the previous action and the target (Eq. 8.15)."""
    return gym.make("priorlib/NavContinuous-v0", map="ch8_env1", robot="husarion", lidar_beams=100,
                    lidar_fov_deg=360.0, lidar_max_range=3.0, obs_keys=KEYS, max_steps=60)


def test_fig_8_2_lengths_and_92_features():
    ext = LidarConvExtractor(_space())
    assert EXTRACTORS["lidar_conv"] is LidarConvExtractor
    assert ext.conv_lengths == (100, 48, 23, 11) and ext.features_dim == 8 * 11 + 2 + 2 == 92
    convs = [m for m in ext.cnn if isinstance(m, th.nn.Conv1d)]
    assert [(c.out_channels, c.kernel_size[0], c.stride[0], c.padding[0]) for c in convs] == [(8, 5, 2, 0),
                                                                                            (8, 3, 2, 0),
                                                                                            (8, 3, 2, 0)]
    x, seen = th.zeros(4, 1, 100), []
    for m in ext.cnn:
        x = m(x)
        if isinstance(m, th.nn.Conv1d):
            seen.append(x.shape[-1])
    assert seen == [48, 23, 11]                                # the layers' real outputs, not only the formula
    obs = {k: th.as_tensor(sp.sample()[None]).repeat(4, *([1] * len(sp.shape))) for k, sp in _space().items()}
    assert ext(obs).shape == (4, 92)


def test_other_beam_counts_and_kernels_compute_their_length():
    assert conv_lengths(40, (5, 3), 2) == (40, 18, 8)
    ext = LidarConvExtractor(_space(beams=40), kernels=(5, 3), filters=4)
    assert ext.features_dim == 4 * 8 + 4
    assert min_beams((5, 3, 3), 2) == 17 and min(conv_lengths(17, (5, 3, 3), 2)) == 1
    assert LidarConvExtractor(_space(beams=17)).features_dim == 8 * 1 + 4


def test_lidar_is_divided_by_its_max_range_and_the_rest_passes_unscaled():
    """Hand case: conv weights that copy beam 0 of their window to filter 0 make output j of filter 0 equal to
    beam 8j / 3 m; a 1.5 m reading at beam 8 gives 0.5, the 3 m ones 1.0."""
    ext = LidarConvExtractor(_space())
    with th.no_grad():
        for conv in (m for m in ext.cnn if isinstance(m, th.nn.Conv1d)):
            conv.weight.zero_()
            conv.bias.zero_()
            conv.weight[0, 0, 0] = 1.0
    lidar = np.full(100, 3.0, np.float32)
    lidar[8] = 1.5
    obs = {"lidar": th.as_tensor(lidar[None]), "prev_action": th.tensor([[0.25, -0.5]]),
           "target_rel": th.tensor([[2.0, -1.0]])}
    with th.no_grad():
        out = ext(obs)[0].numpy()
    expected = np.ones(11)
    expected[1] = 0.5
    np.testing.assert_allclose(out[:11], expected, rtol=1e-6)
    np.testing.assert_array_equal(out[11:88], 0.0)                 # filters 1..7 have zero weights
    np.testing.assert_allclose(out[88:], [0.25, -0.5, 2.0, -1.0])  # [.., a_{t-1}, g], unscaled
    assert ext.max_range == 3.0                                    # taken from the lidar space's upper bound
    assert LidarConvExtractor(_space(max_range=6.0)).max_range == 6.0
    assert LidarConvExtractor(_space(), max_range=4.0).max_range == 4.0


def test_bad_inputs_name_the_problem():
    with pytest.raises(ValueError, match="Dict observations or a flat Box"):
        LidarConvExtractor(gym.spaces.Discrete(3))
    with pytest.raises(ValueError, match=r"flat Box \(104,\) needs lidar_beams"):
        LidarConvExtractor(gym.spaces.Box(0, 1, (104,)))
    with pytest.raises(ValueError, match="needs lidar_beams"):
        LidarConvExtractor(gym.spaces.Box(0, 1, (104,)), lidar_beams=104)
    with pytest.raises(ValueError, match="16 beams are too few"):
        LidarConvExtractor(gym.spaces.Box(0, 1, (20,)), lidar_beams=16)
    with pytest.raises(ValueError, match=r"missing \['target_rel'\]"):
        LidarConvExtractor(_space(keys=("lidar", "prev_action")))
    with pytest.raises(ValueError, match="16 beams, too few for kernels .5, 3, 3. with stride 2.*at least 17"):
        LidarConvExtractor(_space(beams=16))
    with pytest.raises(ValueError, match="positive kernels"):
        LidarConvExtractor(_space(), kernels=(5, 0))
    unbounded = gym.spaces.Dict({**_space().spaces, "lidar": gym.spaces.Box(0, np.inf, (100,), np.float32)})
    with pytest.raises(ValueError, match="finite max_range"):
        LidarConvExtractor(unbounded)
    with pytest.raises(ValueError, match="unknown features_extractor 'lidar'"):
        AgentConfig("ddpg", features_extractor="lidar")


@pytest.mark.parametrize("critic_action_layer", [0, 1])
def test_ch8_ddpg_builds_actor_and_critic_on_the_extractor_and_learns(critic_action_layer):
    cfg = AgentConfig("ddpg", net_arch=(32, 16), critic_action_layer=critic_action_layer, learning_rate=1e-3,
                      critic_learning_rate=1e-4, critic_l2=1e-2, tau=0.001, batch_size=32, buffer_size=1000,
                      learning_starts=100, action_noise="ou", noise_sigma=0.2, noise_theta=0.15, noise_dt=1.0,
                      features_extractor="lidar_conv")
    model = make_agent(cfg, _env(), seed=0)
    policy = model.policy
    for net in (policy.actor, policy.actor_target, policy.critic, policy.critic_target):
        assert isinstance(net.features_extractor, LidarConvExtractor) and net.features_extractor.features_dim == 92
    assert policy.actor.features_extractor is not policy.critic.features_extractor    # not shared (A8.6)
    assert policy.actor.mu[0].in_features == 92
    if critic_action_layer == 0:
        assert policy.critic.q_networks[0][0].in_features == 92 + 2                  # a_t at the first FC layer
    else:
        assert isinstance(policy.critic, LateActionCritic)
        assert policy.critic.q_networks[0].state_net[0].in_features == 92
    # the critic's optimiser (rebuilt for the L2) covers its own extractor
    critic_params = {id(p) for g in model.critic.optimizer.param_groups for p in g["params"]}
    assert all(id(p) in critic_params for p in policy.critic.features_extractor.parameters())
    before = [p.detach().clone() for p in (*policy.actor.features_extractor.parameters(),
                                           *policy.critic.features_extractor.parameters())]
    model.learn(300)
    after = [*policy.actor.features_extractor.parameters(), *policy.critic.features_extractor.parameters()]
    n_actor = len(list(policy.actor.features_extractor.parameters()))
    assert any(not th.equal(a, b) for a, b in zip(before[:n_actor], after[:n_actor]))     # actor loss trains it
    assert any(not th.equal(a, b) for a, b in zip(before[n_actor:], after[n_actor:]))     # so does the TD loss
    obs, _ = _env().reset(seed=1)
    action, _ = model.predict(obs, deterministic=True)
    assert action.shape == (2,) and 0.0 <= action[0] <= 1.0 and -1.0 <= action[1] <= 1.0


def test_on_a_flat_observation_the_first_beams_go_through_the_convolutions():
    """FlattenVecObs's layout: the LiDAR (already scaled) first, then the other keys, passed through unchanged."""
    ext = LidarConvExtractor(gym.spaces.Box(-1, 1, (104,), np.float32), lidar_beams=100)
    assert ext.features_dim == 92 and ext.conv_lengths == (100, 48, 23, 11)
    obs = th.rand(3, 104) * 2 - 1
    with th.no_grad():
        out = ext(obs)
        expect = th.cat([ext.cnn(obs[:, :100].unsqueeze(1)), obs[:, 100:]], dim=1)
    th.testing.assert_close(out, expect)
    th.testing.assert_close(out[:, 88:], obs[:, 100:])
