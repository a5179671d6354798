"""Chapter 9: the profile, the task and rewards, the training / test envs and the deviations (the claim rules on
synthetic records: ``test_ch09_claims.py``; the smoke run's units are run by the notebook test)."""

from dataclasses import replace

import numpy as np
import pytest

from priorlib.experiments import ch09


def test_profiles_check_their_fields():
    with pytest.raises(ValueError, match="unknown chapter-9 reward"):
        replace(ch09.PROFILES["default"], rewards=("curiosity", "nope"))
    with pytest.raises(ValueError, match="must include curiosity"):
        replace(ch09.PROFILES["default"], rewards=("sparse",))
    with pytest.raises(ValueError, match="train_mapping"):
        replace(ch09.PROFILES["default"], train_mapping="gps")
    with pytest.raises(ValueError, match="test_starts"):
        replace(ch09.PROFILES["default"], test_starts=5)
    with pytest.raises(ValueError, match="steps"):
        ch09.make_profile("default", steps=3)
    with pytest.raises(ValueError, match="unknown profile"):
        ch09.make_profile("huge")
    with pytest.raises(ValueError, match="test_steps"):
        replace(ch09.PROFILES["default"], test_steps=600)
    assert ch09.make_profile("default", steps=1000).steps == 1000
    full = ch09.PROFILES["full"]
    assert full.width == 512 and full.train_mapping == "rbpf" and len(full.seeds) * full.test_runs == 3


def test_the_deviations_are_declared_once_and_rendered_in_the_docstring_and_the_settings():
    devs = ch09.deviations(ch09.PROFILES["default"])
    assert any("3 × 256" in d for d in devs) and any("TD3" in d for d in devs)
    assert any("pre-tanh penalty (w = 1" in d for d in devs)
    assert any("4 starts × 1 run(s) per learned agent" in d for d in devs)
    text = ch09.settings_text(ch09.PROFILES["default"])
    assert all(d in text for d in devs) and all(d in ch09.__doc__ for d in devs)
    # the settings say what default runs: 1 run per start of the random-start agents, none of the fixed-start ones
    assert "4 starts × 1 run(s) (random-start agents) / 0 (fixed-start)" in text
    # full keeps Table 9.1's widths and the RBPF in training: those two departures disappear
    full = ch09.deviations(ch09.PROFILES["full"])
    assert not any("hidden units" in d for d in full) and not any("true pose" in d for d in full)


def test_every_learner_of_the_chapter_carries_the_pre_tanh_penalty():
    for name in ("default", "full"):
        assert ch09.agent_config(ch09.PROFILES[name]).actor_pre_tanh_penalty == ch09.ACTOR_PRE_TANH_PENALTY == 1.0
    assert ch09.agent_config(replace(ch09.PROFILES["default"], algo="ddpg")).actor_pre_tanh_penalty == 1.0


def test_the_rewards_pay_their_terms_with_the_intended_signs():
    assert ch09.map_reward("sparse") == ("none", 0.0) and ch09.map_reward("curiosity") == ("none", 0.0)
    assert ch09.map_reward("oracle") == ("completeness_gain", 100.0)
    name, w = ch09.map_reward("infogain")
    from priorlib.slam.grid import LN2
    assert name == "entropy_reduction" and np.isclose(w * LN2 * ch09.interior_cells(), 100.0)
    with pytest.raises(ValueError, match="unknown chapter-9 reward"):
        ch09.map_reward("greed")
    with pytest.raises(ValueError, match="start mode"):
        ch09.start_kwargs("anywhere")


def test_the_training_env_observes_eq_9_1_and_ends_at_a_crash_or_completion():
    env = ch09.train_env("curiosity", "fixed", seed=0, n_envs=2)
    obs = env.reset()
    assert obs.shape == (2, 87) and np.all(np.abs(obs) <= 1 + 1e-6)
    assert env.timeouts_terminal
    base = env.venv.venv.venv                      # FlattenVecObs > CuriosityVecEnv > SlamVecEnv > batched env
    assert np.allclose(base.task.world.pose[:, :2], ch09.FIXED_START[:2])
    # the start-frame pose: the first observation of the pose is the origin (scaled: 0 within ±15 m is 0)
    i = 80 + 2
    assert np.allclose(obs[:, i:i + 3], 0.0, atol=1e-6)
    done = np.zeros(2, bool)
    for _ in range(300):                             # full speed ahead hits a wall: a crash, −100
        obs, r, d, infos = env.step(np.array([[1.0, 0.0], [1.0, 0.0]], np.float32))
        if d.any():
            j = int(np.flatnonzero(d)[0])
            assert infos[j]["outcome"] == "crashed" and r[j] == pytest.approx(ch09.R_CRASHED)
            done[j] = True
            break
    assert done.any()
    env.close()


def test_the_probe_s_crash_reward_replaces_the_chapter_s():
    env = ch09.train_env("sparse", "fixed", seed=0, n_envs=1, r_crashed=-10.0)
    env.reset()
    for _ in range(300):                             # full speed ahead into the wall
        _, r, d, infos = env.step(np.array([[1.0, 0.0]], np.float32))
        if d[0]:
            break
    assert d[0] and infos[0]["outcome"] == "crashed" and r[0] == pytest.approx(-10.0)
    env.close()


def test_the_test_env_observes_as_training_does():
    venv = ch09.train_env("sparse", "random", seed=0, n_envs=1)
    env = ch09.test_env("ch9_env2", 20)
    assert env.observation_space.shape == venv.observation_space.shape == (87,)
    o, _ = env.reset(seed=0, options={"start": (5.0, 3.0, 0.0)})
    assert np.all(np.abs(o) <= 1 + 1e-6) and np.allclose(o[82:85], 0.0, atol=1e-6)
    assert env.unwrapped.cfg.max_steps == 20 and env.env.complete_at is None
    assert np.array_equal(venv.observation_space.low, env.observation_space.low)
    assert np.array_equal(venv.observation_space.high, env.observation_space.high)
    # a test shorter than the training episode still counts the steps left against the training episode
    short = ch09.test_env("ch9_env2", 20, episode_steps=500)
    o, _ = short.reset(seed=0, options={"start": (5.0, 3.0, 0.0)})
    for _ in range(20):
        o, _, term, trunc, _ = short.step(np.zeros(2, np.float32))
    assert trunc and not term and o[-1] == pytest.approx(2 * (1 - 20 / 500) - 1, abs=1e-5)
    short.close()
    venv.close()
    env.close()


def test_a_scripted_test_run_records_its_completeness_path_and_times():
    class Spin:
        def predict(self, obs, deterministic=True):
            return np.array([0.0, 1.0], np.float32), None

    prof = replace(ch09.PROFILES["smoke"], test_steps=15, test_starts=2)
    records, paths, times = ch09.test_agent(Spin(), prof, "ch9_env2", runs=2)
    assert len(records) == 4 and paths.shape[:2] == (4, 16) and len(times) == 4 * 15
    for r in records:
        assert r["steps"] == 15 and r["outcome"] == "timeout" and 0 < r["completeness"] <= 1
        assert r["path_length"] < 0.05               # turning on the spot travels (almost) nothing
    assert records[0]["start"] != records[2]["start"]


def test_the_random_baseline_takes_as_many_episodes_from_every_robot():
    prof = replace(ch09.PROFILES["smoke"], random_episodes=4, n_envs=2, max_steps=30)
    out = ch09.random_episodes(prof, "random", seed=0)
    assert len(out["episode_completeness"]) == 4 and np.all(out["episode_length"] <= 30)
    assert np.all((out["episode_completeness"] > 0) & (out["episode_completeness"] <= 1))
