"""SB3 glue: each config trains, the thesis's DDPG networks, seeds, learning curves into the results store."""

import gymnasium as gym
import numpy as np
import pytest
import torch as th

import priorlib.envs  # noqa: F401
from priorlib.agents.deep import AgentConfig, LateActionCritic, make_agent
from priorlib.agents.training import EpisodeLogger, EveryKEpisodes, RandomPolicy, evaluate, train_logged, window_curves
from priorlib.report import ResultStore


@pytest.mark.parametrize("algo, env_id", [("dqn", "CartPole-v1"), ("ppo", "CartPole-v1"), ("ddpg", "Pendulum-v1"),
                                          ("td3", "Pendulum-v1")])
def test_each_configs_training_curve_lands_in_the_store(tmp_path, algo, env_id):
    """Steps and the store only; that DQN, DDPG and TD3 *learn* is asserted on the navigation presets
    (tests/agents/test_nav_learning.py) and PPO's below."""
    cfg = AgentConfig(algo, net_arch=(16, 16), learning_starts=100 if algo != "ppo" else None,
                      n_steps=128 if algo == "ppo" else None)
    model, log = train_logged(cfg, gym.make(env_id), 600, seed=7)
    assert model.num_timesteps >= 600 and log.episodes >= 2
    store = ResultStore("chtest", "smoke", root=tmp_path)
    rec = store.experiment("curves", {"algo": algo}, seeds=[7])
    arr = log.arrays()
    rec.add(f"{algo}/seed7", {"seed": 7, "episodes": log.episodes}, {"returns": arr["returns"]})
    again = store.experiment("curves", {"algo": algo}, seeds=[7])
    assert again.done(f"{algo}/seed7") and again.metrics(f"{algo}/seed7")["seed"] == 7
    np.testing.assert_array_equal(again.curve(f"{algo}/seed7", "returns"), arr["returns"])


def test_ppo_learns_cartpole_within_seconds():
    """Learning, not only steps: the greedy policy's return on 10 seeded episodes after 5k, 10k, 15k steps of PPO
    on 4 CartPole envs, against the random policy's on the same episodes."""
    from stable_baselines3.common.env_util import make_vec_env

    model = make_agent(AgentConfig("ppo", net_arch=(32, 32), n_steps=128, batch_size=128, n_epochs=4,
                                   learning_rate=3e-3), make_vec_env("CartPole-v1", n_envs=4, seed=0), seed=0)
    returns = []
    for _ in range(3):
        model.learn(5000, reset_num_timesteps=False)
        returns.append(evaluate(model, gym.make("CartPole-v1"), 10, seed=1000)["mean_return"])
    env = gym.make("CartPole-v1")
    random = evaluate(RandomPolicy(env.action_space, 0), env, 10, seed=1000)["mean_return"]
    assert random < 40 and max(returns) >= 150 and min(returns) > 3 * random, (returns, random)


def test_one_seed_gives_the_same_learning_curve():
    curves = []
    for _ in range(2):
        _, log = train_logged(AgentConfig("dqn", net_arch=(16,), learning_starts=50), gym.make("CartPole-v1"), 500, 3)
        curves.append(log.arrays()["returns"])
    np.testing.assert_array_equal(*curves)


def test_thesis_ddpg_networks():
    cfg = AgentConfig("ddpg", net_arch=(32, 32, 32), critic_action_layer=1, learning_rate=1e-3,
                      critic_learning_rate=1e-4, critic_l2=1e-2, action_noise="ou", noise_sigma=0.2,
                      learning_starts=50)
    env = gym.make("priorlib/NavContinuous-v0", obs_keys=("lidar", "target_rel", "prev_action"))
    model = make_agent(cfg, gym.wrappers.FlattenObservation(env), seed=0)
    q = model.critic.q_networks[0]
    assert isinstance(model.critic, LateActionCritic)
    assert q.state_net[0].in_features == env.observation_space["lidar"].shape[0] + 4      # obs only
    assert q.joint_net[0].in_features == 32 + 2                                              # action at layer 2
    model.learn(120)
    assert model.critic.optimizer.param_groups[0]["lr"] == 1e-4
    assert model.actor.optimizer.param_groups[0]["lr"] == 1e-3
    assert model.critic.optimizer.param_groups[0]["weight_decay"] == 1e-2
    obs = th.as_tensor(np.zeros((1,) + model.observation_space.shape, np.float32))
    a = model.predict(obs.numpy())[0]
    assert 0.0 <= a[0, 0] <= 1.0 and -1.0 <= a[0, 1] <= 1.0     # v in [0, 1] (sigmoid-like), ω in [-1, 1] (tanh)


def test_schedule_callback_runs_every_k_episodes():
    log = EpisodeLogger()
    calls = []
    sched = EveryKEpisodes(log, 5, lambda m, ep: calls.append(ep))
    _, same = train_logged(AgentConfig("dqn", net_arch=(8,), learning_starts=10), gym.make("CartPole-v1"), 800, 0,
                           [log, sched])
    assert same is log and log.train_s > 0
    assert calls == list(range(5, log.episodes + 1, 5)) and len(calls) >= 2


def test_window_curves_and_outcome_ratios_on_the_navigation_world():
    env = gym.make("priorlib/NavDiscrete-v0", max_steps=30, obs_keys=("lidar", "target_rel"))
    env = gym.wrappers.FlattenObservation(env)
    model, episodes = train_logged(AgentConfig("dqn", net_arch=(16,), learning_starts=50), env, 900, seed=0)
    log = episodes.arrays()
    curves = window_curves(log, 5)
    ratios = [v for k, v in curves.items() if k.endswith("_ratio")]
    assert len(curves["episode"]) == len(log["returns"]) // 5
    np.testing.assert_allclose(np.sum(ratios, axis=0), 1.0)
    fixed = [{"start": (1.0, 1.0, 0.0), "target": (3.0, 3.0)}, {"start": (3.0, 1.0, 1.5), "target": (1.0, 3.0)}]
    ev = evaluate(model, env, fixed)
    assert ev["episodes"] == 2 and abs(sum(v for k, v in ev.items() if k.endswith("_ratio")) - 1.0) < 1e-9


def test_bad_agent_configs_are_refused():
    with pytest.raises(ValueError, match="unknown algorithm 'sac'"):
        AgentConfig("sac")
    with pytest.raises(ValueError, match="critic_learning_rate applies to DDPG and TD3 only"):
        AgentConfig("dqn", critic_learning_rate=1e-4)
    with pytest.raises(ValueError, match="critic_action_layer"):
        AgentConfig("td3", net_arch=(8, 8), critic_action_layer=2)
    with pytest.raises(ValueError, match="unknown agent parameter"):
        AgentConfig.from_kwargs(algo="ppo", lr=1e-3)


def test_ppo_options_schedules_extractors_and_recurrence():
    import gymnasium as gym
    from sb3_contrib import RecurrentPPO

    from priorlib.agents.extractors import SharedTanhLayer
    from priorlib.agents.training import evaluate

    env = gym.make("CartPole-v1")
    lin = make_agent(AgentConfig("ppo", learning_rate=1e-3, clip_range=0.2, schedule="linear", n_steps=64,
                                 batch_size=32, features_extractor="shared_tanh"), env, seed=0)
    assert lin.lr_schedule(1.0) == pytest.approx(1e-3) and lin.lr_schedule(0.25) == pytest.approx(2.5e-4)
    assert lin.clip_range(0.5) == pytest.approx(0.1)
    assert isinstance(lin.policy.features_extractor, SharedTanhLayer)
    rec = make_agent(AgentConfig("ppo", recurrent=True, lstm_hidden_size=16, n_steps=32, batch_size=32), env, seed=0)
    assert isinstance(rec, RecurrentPPO) and rec.policy.lstm_actor.hidden_size == 16
    ev = evaluate(rec, env, 2, seed=3, info_keys=())
    assert ev["episodes"] == 2 and len(ev["outcomes"]) == 2 and len(ev["lengths"]) == 2
    with pytest.raises(KeyError, match="no 'distance'"):
        evaluate(rec, env, 1, info_keys=("distance",))
    with pytest.raises(ValueError, match="unknown features_extractor 'resnet'"):
        AgentConfig("ppo", features_extractor="resnet")
    with pytest.raises(ValueError, match="clip_range applies to PPO only"):
        AgentConfig("dqn", clip_range=0.2)
    with pytest.raises(ValueError, match="unknown schedule 'cosine'"):
        AgentConfig("ppo", schedule="cosine")


def test_ppo_starts_from_the_configured_log_std_and_other_algorithms_refuse_it():
    env = gym.make("Pendulum-v1")
    model = make_agent(AgentConfig("ppo", n_steps=64, batch_size=32, log_std_init=-1.0), env, seed=0)
    assert np.allclose(model.policy.log_std.detach().numpy(), -1.0)
    assert np.allclose(make_agent(AgentConfig("ppo", n_steps=64, batch_size=32), env, seed=0)
                       .policy.log_std.detach().numpy(), 0.0)                   # SB3's default
    for value in (0.0, -1.0):
        with pytest.raises(ValueError, match="log_std_init applies to PPO only"):
            AgentConfig("td3", log_std_init=value)
    env.close()


def test_a_config_records_its_algorithm_and_only_the_fields_off_their_defaults():
    cfg = AgentConfig("dqn", learning_rate=1e-3, net_arch=(64, 64), batch_size=32)
    rec = cfg.record()
    assert rec["algo"] == "dqn" and rec["learning_rate"] == 1e-3 and rec["batch_size"] == 32
    assert "net_arch" not in rec and "features_kwargs" not in rec     # (64, 64) and {} are the defaults
    assert AgentConfig("dqn", net_arch=(32,)).record()["net_arch"] == (32,)
    assert AgentConfig("ppo").record() == {"algo": "ppo"}


def test_train_logged_keeps_one_budget_rule_and_stops_after_episodes():
    """Whole steps of the robots stepped together, rounded down (never more than asked), at least one; an episode
    budget stops training once that many episodes have ended, the step budget then a cap."""
    from stable_baselines3.common.env_util import make_vec_env

    from priorlib.agents.training import whole_vector_steps

    assert whole_vector_steps(1003, 4) == 1000 and whole_vector_steps(3, 4) == 4 and whole_vector_steps(8, 1) == 8
    with pytest.raises(ValueError, match="env_steps and n_envs must be >= 1"):
        whole_vector_steps(0, 4)
    cfg = AgentConfig("dqn", net_arch=(8,), learning_starts=10)
    model, _ = train_logged(cfg, make_vec_env("CartPole-v1", n_envs=4, seed=0), 1003, seed=0)
    assert model._total_timesteps == 1000          # what learn was asked for (SB3 then collects in train_freq chunks)
    model, log = train_logged(cfg, gym.make("CartPole-v1"), 100_000, seed=0, episodes=3)
    assert log.episodes == 3 and model.num_timesteps == sum(log.lengths) < 100_000
