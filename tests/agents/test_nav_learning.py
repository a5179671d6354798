"""Navigation learners: batched off-policy training, fixed test sets, presets that learn, throughput probes."""

import numpy as np
import pytest

from priorlib.agents.config import AgentConfig
from priorlib.agents.deep import flushed_denormals, make_agent, replay_schedule
from priorlib.agents.nav_learning import build, learning_curve
from priorlib.agents.nav_presets import PRESETS, NavPreset, preset
from priorlib.agents.pair_tests import success_on_pairs
from priorlib.envs.tasks import TASKS, fixed_pairs, make_train_env, timeout_is_terminal


class Wait:
    """Sends the zero command to every env (a batched baseline that neither reaches nor crashes)."""

    def predict(self, obs, deterministic=True):
        return np.zeros((len(obs), 2), np.float32), None


class GoToTarget:
    """A scripted controller: turn towards the target (robot-frame angle from the scaled observation), then drive."""

    def __init__(self, env):
        self.env = env
        self.rel = slice(TASKS["small_room"]["lidar_beams"], TASKS["small_room"]["lidar_beams"] + 2)

    def predict(self, obs, deterministic=True):
        rel = obs[:, self.rel]
        angle = np.arctan2(rel[:, 1], rel[:, 0])
        v = np.where(np.abs(angle) < 0.3, 1.0, 0.0)
        return np.column_stack([v, np.clip(2 * angle, -1, 1)]).astype(np.float32), None


# ---- schedules and configs ---------------------------------------------------------------------------
def test_replay_ratio_becomes_a_whole_train_schedule():
    assert replay_schedule(0.25, 8) == (1, 2)          # 2 gradient steps after every step of 8 envs
    assert replay_schedule(0.25, 1) == (4, 1)          # 1 gradient step every 4 steps of one env
    assert replay_schedule(1.0, 1) == (1, 1)
    assert replay_schedule(2.0, 4) == (1, 8)
    assert replay_schedule(0.3, 8) == (5, 12)          # 12 gradient steps every 5 steps of 8 envs
    assert replay_schedule(1.5, 1) == (2, 3)
    with pytest.raises(ValueError, match="replay_ratio 0.001 with 1 envs has no whole schedule"):
        replay_schedule(0.001, 1)


def test_replay_ratio_reaches_the_sb3_model_and_is_checked():
    env = make_train_env("small_room", 8, seed=0)
    model = make_agent(AgentConfig("td3", net_arch=(8,), replay_ratio=0.25, learning_starts=16), env, seed=0)
    assert model.train_freq.frequency == 1 and model.gradient_steps == 2
    model.learn(160)
    assert model._n_updates == pytest.approx(0.25 * (160 - 16), abs=2)
    with pytest.raises(ValueError, match="replay_ratio or train_freq"):
        AgentConfig("td3", replay_ratio=0.5, gradient_steps=2)
    with pytest.raises(ValueError, match="replay_ratio applies to DQN, DDPG and TD3"):
        AgentConfig("ppo", replay_ratio=0.5)
    with pytest.raises(ValueError, match="replay_ratio must be > 0"):
        AgentConfig("dqn", replay_ratio=0.0)


def test_ou_noise_dt_and_foreach_adam_are_passed_to_sb3():
    env = make_train_env("small_room", 1, seed=0)
    model = make_agent(AgentConfig("ddpg", net_arch=(8,), action_noise="ou", noise_dt=1.0, optimizer_foreach=True,
                                   critic_l2=1e-2), env, seed=0)
    assert model.action_noise._dt == 1.0
    assert model.actor.optimizer.defaults["foreach"] is True and model.critic.optimizer.defaults["foreach"] is True
    plain = make_agent(AgentConfig("ddpg", net_arch=(8,), action_noise="ou"), env, seed=0)
    assert plain.action_noise._dt == 0.01 and not plain.actor.optimizer.defaults["foreach"]


def _subnormal_survives() -> bool:
    import torch as th

    return float(th.tensor(1e-30) * th.tensor(1e-10)) != 0.0     # 1e-40 is subnormal in float32


def test_subnormals_are_flushed_while_a_preset_trains_and_only_then(monkeypatch):
    import priorlib.agents.nav_learning as nl

    assert _subnormal_survives()
    with flushed_denormals():
        flushing = not _subnormal_survives()
    assert flushing, "torch could not switch flush-to-zero on (every x86 CPU with SSE3 can)"
    assert _subnormal_survives()                       # torch's default is back after the block
    seen = []
    real = nl.success_on_pairs
    monkeypatch.setattr(nl, "success_on_pairs", lambda *a, **k: (seen.append(_subnormal_survives()), real(*a, **k))[1])
    from dataclasses import replace
    learning_curve(replace(preset("small_room/td3"), env_steps=64), seed=0, checkpoints=(0.5, 1.0),
                   pairs=fixed_pairs("small_room", n=2))
    assert seen == [False, False] and _subnormal_survives()
    with pytest.raises(RuntimeError, match="boom"):    # an error inside still switches flushing off
        with flushed_denormals():
            raise RuntimeError("boom")
    assert _subnormal_survives()


# ---- tasks, test sets, batched tests -----------------------------------------------------------------
def test_fixed_pairs_are_one_set_per_seed_and_respect_the_task():
    a, b = fixed_pairs("small_room"), fixed_pairs("small_room")
    assert a == b and len(a) == 50 and fixed_pairs("small_room", seed=1) != a
    for p in a:
        d = np.hypot(p["start"][0] - p["target"][0], p["start"][1] - p["target"][1])
        assert 0.5 <= d <= 1.2
    assert len({p["target"] for p in fixed_pairs("ch8_env1", n=20)}) == 20
    with pytest.raises(ValueError, match="unknown navigation task 'nowhere'"):
        fixed_pairs("nowhere")


def test_success_on_pairs_tells_a_controller_that_reaches_from_one_that_waits():
    pairs = fixed_pairs("small_room", n=20)
    env = make_train_env("small_room", 1, seed=0)
    wait = success_on_pairs(Wait(), "small_room", pairs)
    assert wait["timeout_ratio"] == 1.0 and wait["success"] == 0.0
    assert set(wait["lengths"]) == {TASKS["small_room"]["max_steps"]}
    go = success_on_pairs(GoToTarget(env), "small_room", pairs)
    assert go["success"] >= 0.9 and max(go["lengths"]) < TASKS["small_room"]["max_steps"]
    assert go["reached_ratio"] + go["crashed_ratio"] + go["timeout_ratio"] == pytest.approx(1.0)


def test_timeouts_are_terminal_where_the_reward_pays_them():
    assert timeout_is_terminal("ch5_env1") and timeout_is_terminal("ch8_env1") and timeout_is_terminal("small_room")
    assert not timeout_is_terminal("ch4_env1")
    assert build(preset("ch5_env1/td3"), seed=0).replay_buffer.handle_timeout_termination is False
    assert build(preset("ch4_env1/dqn"), seed=0).replay_buffer.handle_timeout_termination is True
    assert preset("ch5_env1/td3").agent.extra == {}          # the frozen config is not changed by SB3
    n_step = preset("ch8_env1/td3").agent
    from dataclasses import replace
    model = make_agent(replace(n_step, n_step_return=3), make_train_env("ch8_env1", 8, seed=0), seed=0)
    assert type(model.replay_buffer).__name__ == "NStepReplayBuffer" and model.replay_buffer.n_steps == 3
    assert model.replay_buffer.handle_timeout_termination is False
    from priorlib.envs.vec import BatchedNavVecEnv
    with pytest.raises(ValueError, match="n_step_return > 1 needs flat observations"):
        make_agent(replace(n_step, n_step_return=3), BatchedNavVecEnv(2, seed=0, actions="continuous"), seed=0)


# ---- presets -------------------------------------------------------------------------------------------
def test_presets_state_their_deviations_and_build():
    for task in ("ch4_env1", "ch5_env1", "ch8_env1"):
        assert any(p.task == task and p.thesis for p in PRESETS.values()), task
        assert any(p.task == task and not p.thesis for p in PRESETS.values()), task
    model = build(preset("ch8_env1/ddpg-thesis"), seed=0)
    assert model.tau == 1e-3 and model.batch_size == 64 and model.critic.optimizer.defaults["weight_decay"] == 1e-2
    with pytest.raises(ValueError, match="unknown navigation preset 'x'"):
        preset("x")
    agent = AgentConfig("td3")
    with pytest.raises(ValueError, match="says nothing about how"):
        NavPreset("g", "p", "small_room", agent, 1, 10)
    with pytest.raises(ValueError, match="thesis=True but lists deviations"):
        NavPreset("g", "p", "small_room", agent, 1, 10, thesis=True, deviations=("x",))
    with pytest.raises(ValueError, match="unknown navigation task 'nowhere'"):     # named where it is built
        build(NavPreset("g", "p", "nowhere", agent, 1, 10, thesis=True), seed=0)
    assert {p.task for p in PRESETS.values()} <= set(TASKS)


def test_checkpoints_do_not_change_what_is_learnt_and_a_seed_repeats():
    """One learn call with tests inside it: the final policy and the training episodes are the same whatever the
    checkpoints (DQN's ε schedule runs over the whole budget), and the same seed gives the same curve."""
    from dataclasses import replace

    p = replace(preset("small_room/dqn"), env_steps=3200)
    pairs = fixed_pairs(p.task, n=10)
    _, a = learning_curve(p, seed=1, checkpoints=(0.25, 0.5, 1.0), pairs=pairs)
    model, b = learning_curve(p, seed=1, checkpoints=(1.0,), pairs=pairs)
    assert a["checkpoints"][-1]["outcomes"] == b["checkpoints"][-1]["outcomes"]
    np.testing.assert_array_equal(a["episodes"]["returns"], b["episodes"]["returns"])
    assert [c["env_steps"] for c in a["checkpoints"]] == [800, 1600, 3200]
    assert model.exploration_rate == pytest.approx(0.05)              # ε reached its final value once
    _, c = learning_curve(p, seed=1, checkpoints=(0.25, 0.5, 1.0), pairs=pairs)
    assert [x["outcomes"] for x in c["checkpoints"]] == [x["outcomes"] for x in a["checkpoints"]]


@pytest.mark.parametrize("name", ["small_room/dqn", "small_room/ddpg", "small_room/td3"])
def test_each_learner_preset_learns_to_reach_near_targets(name):
    """Learning, not only steps: ≥ 80 % of the 50 fixed (start, target) pairs reached after the preset's budget
    (about 20–40 s on one core), from a policy that reaches almost none before training."""
    p = preset(name)
    pairs = fixed_pairs(p.task)
    before = success_on_pairs(build(p, seed=0), p.task, pairs)["success"]
    model, curve = learning_curve(p, seed=0, checkpoints=(0.5, 1.0), pairs=pairs)
    final = curve["checkpoints"][-1]
    assert final["env_steps"] >= p.env_steps and final["grad_steps"] > 0
    assert before <= 0.3, before
    assert final["success"] >= 0.8, curve["checkpoints"]


def test_straight_line_clear_tells_pairs_behind_a_wall():
    from priorlib.envs.tasks import straight_line_clear

    assert all(straight_line_clear("small_room", fixed_pairs("small_room", n=10)))
    through_wall = {"start": (2.0, 1.5, 0.0), "target": (2.0, 2.5)}      # ch8 Env-1's wall runs along y = 2
    beside_box = {"start": (0.4, 0.4, 0.0), "target": (0.4, 3.5)}         # the box spans x 0.75-1.25
    assert straight_line_clear("ch8_env1", [through_wall, beside_box]) == [False, True]
    mixed = straight_line_clear("ch8_env1", fixed_pairs("ch8_env1"))
    assert 0 < sum(mixed) < len(mixed)
