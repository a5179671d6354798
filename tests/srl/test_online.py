"""The State-Net learned online (Fig. 4.8): the callback fires at the configured episodes, and after each update
every observation the agent stores or sees is the new encoder's output for its raw observation."""

import numpy as np
import pytest
import torch as th

from priorlib.agents.config import AgentConfig
from priorlib.agents.deep import make_agent
from priorlib.envs.vec import BatchedNavVecEnv
from priorlib.srl.encoders import make_encoder
from priorlib.srl.online import OnlineEncoderVecObs, OnlineStateNet
from priorlib.srl.trainer import SRLConfig

KEYS = ("camera", "lidar")


def _setup(memory=10_000, episodes=(4, 10)):
    th.manual_seed(0)
    venv = BatchedNavVecEnv(2, seed=0, map="ch4_env1", map_starts=True, map_target_ids=(0,), camera=True,
                            lidar_beams=40, obs_keys=KEYS + ("target",), max_steps=15, visible_target=False)
    enc = make_encoder(venv.observation_space, KEYS, 4)
    wrapper = OnlineEncoderVecObs(venv, enc, extra_keys=("target",))
    cfg = SRLConfig(method="reward_priors", obs_keys=KEYS, state_dim=4, epochs=1, batch_size=32)
    cb = OnlineStateNet(wrapper, cfg, update_episodes=episodes, memory=memory)
    agent = AgentConfig("dqn", net_arch=(16,), learning_starts=30, batch_size=16, buffer_size=300)
    return wrapper, cb, make_agent(agent, wrapper, seed=0), enc


def test_updates_fire_at_the_episodes_and_leave_no_stale_state():
    wrapper, cb, model, enc = _setup()
    start = [p.clone() for p in enc.parameters()]
    model.learn(400, callback=cb)
    assert [u["episode"] for u in cb.updates] == [4, 10]
    assert all(np.isfinite(u["final_loss"]) for u in cb.updates)
    buf = model.replay_buffer
    assert buf.full                                         # the ring wrapped: old slots were overwritten
    assert not all(th.equal(a, b) for a, b in zip(start, wrapper.encoder.parameters()))
    # every stored observation (and next observation) is the current encoder's state of its raw observation
    slots = cb.stored()
    np.testing.assert_allclose(buf.observations[slots], cb._convert(cb._raw, slots), rtol=1e-4, atol=1e-4)
    np.testing.assert_allclose(buf.next_observations[slots], cb._convert(cb._raw_next, slots), rtol=1e-4, atol=1e-4)
    # and the raw mirror is what the env produced: each stored next observation is the following observation
    # of the same sub-env unless its episode ended there
    nxt, obs = cb._raw_next["lidar"], cb._raw["lidar"]
    order = cb.stored()
    for a, b in zip(order[:-1], order[1:]):
        for e in range(2):
            if not cb._dones[a, e]:
                np.testing.assert_array_equal(nxt[a, e], obs[b, e])
    np.testing.assert_allclose(model._last_obs, wrapper.convert(wrapper.raw_obs), rtol=1e-4, atol=1e-4)


def test_the_stored_states_change_at_an_update():
    wrapper, cb, model, _ = _setup(episodes=(6,))
    seen = {}

    class Peek(OnlineStateNet):
        def update(self, episode, pos):
            seen["before"] = model.replay_buffer.observations[: model.replay_buffer.pos].copy()
            super().update(episode, pos)
            seen["after"] = model.replay_buffer.observations[: model.replay_buffer.pos].copy()

    peek = Peek(wrapper, cb.cfg, update_episodes=(6,))
    model.learn(200, callback=peek)
    assert len(peek.updates) == 1 and seen["before"].shape == seen["after"].shape
    state = slice(0, 4)                                     # the learned state changes, the target entries do not
    assert not np.allclose(seen["before"][..., state], seen["after"][..., state])
    np.testing.assert_array_equal(seen["before"][..., 4:], seen["after"][..., 4:])


def test_bad_online_settings_name_themselves():
    wrapper, cb, _, enc = _setup()
    with pytest.raises(ValueError, match="update_episodes"):
        OnlineStateNet(wrapper, cb.cfg, update_episodes=(400, 200))
    with pytest.raises(ValueError, match="memory"):
        OnlineStateNet(wrapper, cb.cfg, memory=8)
    with pytest.raises(ValueError, match="SRL config reads"):
        OnlineStateNet(wrapper, SRLConfig(method="reward_priors", obs_keys=("lidar",), state_dim=4))
    with pytest.raises(ValueError, match="OnlineEncoderVecObs"):
        OnlineStateNet(wrapper.venv, cb.cfg)
    with pytest.raises(ValueError, match="the new encoder reads"):
        wrapper.set_encoder(make_encoder(wrapper.venv.observation_space, ("lidar",), 4))


def test_the_agent_sees_each_new_state_standardised_over_its_training_data():
    wrapper, cb, model, _ = _setup(episodes=(6,))
    seen = {}

    class Peek(OnlineStateNet):
        def update(self, episode, pos):
            super().update(episode, pos)
            slots = self.stored(pos)
            data = self.transitions(slots[max(0, len(slots) - self.memory // 2):])
            seen["states"] = wrapper.convert({k: data.obs[k] for k in wrapper.raw_keys})[:, :4]

    model.learn(200, callback=Peek(wrapper, cb.cfg, update_episodes=(6,)))
    np.testing.assert_allclose(seen["states"].mean(0), 0.0, atol=1e-3)
    np.testing.assert_allclose(seen["states"].std(0), 1.0, atol=1e-3)
    with pytest.raises(ValueError, match="scale must be > 0"):
        wrapper.set_encoder(wrapper.encoder, np.zeros(4), np.zeros(4))
    unscaled = OnlineStateNet(wrapper, cb.cfg, update_episodes=(6,), standardize=False)
    assert not unscaled.standardize


def test_one_env_sees_the_state_the_batched_wrapper_gives_after_an_update():
    import gymnasium as gym

    import priorlib.envs  # noqa: F401
    wrapper, cb, model, _ = _setup(episodes=(6,))
    model.learn(200, callback=cb)
    assert not np.allclose(wrapper.scale, 1.0)              # the update standardised the state
    env = gym.make("priorlib/NavDiscrete-v0", map="ch4_env1", map_starts=True, map_target_ids=(0,), camera=True,
                   lidar_beams=40, obs_keys=KEYS + ("target",), max_steps=15, visible_target=False)
    single = wrapper.single_env(env)
    raw, _ = env.reset(seed=3)
    np.testing.assert_allclose(single.observation(raw), wrapper.convert({k: raw[k][None] for k in raw})[0],
                               rtol=1e-5, atol=1e-5)
