"""Throughput probes: the update's flop count, the roofline measurement, where training time goes."""

import numpy as np
import pytest

from priorlib.agents.config import AgentConfig
from priorlib.agents.deep import make_agent
from priorlib.envs.tasks import make_train_env
from priorlib.agents.throughput import roofline, time_split, update_flops


def _model(algo, arch=(8, 4), **kw):
    task = "small_room_discrete" if algo == "dqn" else "small_room"
    env = make_train_env(task, 2, seed=0)
    return make_agent(AgentConfig(algo, net_arch=arch, batch_size=16, learning_starts=32, replay_ratio=0.5, **kw),
                      env, seed=0)


def test_update_flops_count_every_linear_layer_of_the_update():
    obs = 20 + 2 + 2                                      # small room: 20 beams, target, previous command
    dqn = _model("dqn")
    q = obs * 8 + 8 * 4 + 4 * 3                           # multiply-adds of one Q forward (3 actions)
    assert update_flops(dqn) == 2 * 16 * (q + 3 * q)      # target forward + forward and backward
    td3 = _model("td3")
    actor = obs * 8 + 8 * 4 + 4 * 2
    head = (obs + 2) * 8 + 8 * 4 + 4 * 1
    critic = 2 * head
    expected = actor + critic + 3 * critic + 3 * (actor + head) / 2      # actor every policy_delay = 2 steps
    assert update_flops(td3) == pytest.approx(2 * 16 * expected)
    ddpg = _model("ddpg")
    assert update_flops(ddpg) == pytest.approx(2 * 16 * (actor + head + 3 * head + 3 * (actor + head)))


@pytest.mark.parametrize("algo, late", [("dqn", 0), ("td3", 0), ("ddpg", 1)])
def test_roofline_times_both_updates_and_refuses_an_empty_buffer(algo, late):
    model = _model(algo, critic_action_layer=late) if late else _model(algo)
    with pytest.raises(ValueError, match="replay buffer holds at least one batch"):
        roofline(model)
    model.learn(64)
    before = model._n_updates
    r = roofline(model, steps=10)
    assert model._n_updates == before + 10 + 10         # warm-up and timed gradient steps of SB3's own train
    assert r["flops_per_step"] == update_flops(model)
    for k in ("sb3_step_s", "plain_step_s", "sb3_gflops", "plain_gflops", "ratio"):
        assert np.isfinite(r[k]) and r[k] > 0, k
    assert r["ratio"] == pytest.approx(r["plain_step_s"] / r["sb3_step_s"])


def test_time_split_accounts_for_the_wall_time_and_keeps_the_env():
    model = _model("td3")
    model.learn(64)
    env = model.get_env()
    s = time_split(model, 40)
    assert model.get_env() is env and model.num_timesteps == 104
    assert s["env_share"] > 0 and s["update_share"] > 0
    assert s["grad_steps_per_s"] == pytest.approx(0.5 * s["env_steps_per_s"], rel=0.1)
    with pytest.raises(ValueError, match="steps must be >= 1"):
        time_split(model, 0)
