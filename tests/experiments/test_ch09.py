"""Chapter 9: the profile, the task and rewards, the training / test envs, and the claim rules on synthetic
records (the smoke run's units are run by the notebook test)."""

from dataclasses import replace

import numpy as np
import pytest

from priorlib.agents.training import OUTCOME_CODES
from priorlib.experiments import ch09
from priorlib.report.store import UnitKey
from stored_records import StoredRecord

DONE, CRASH, TIMEOUT = OUTCOME_CODES["map_completed"], OUTCOME_CODES["crashed"], OUTCOME_CODES["timeout"]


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


def test_every_setup_check_holds_at_default_and_the_deviations_are_stated():
    checks = ch09.setup_checks(ch09.PROFILES["default"])
    assert all(checks.values()), [k for k, v in checks.items() if not v]
    claim = ch09.claim_setup(ch09.PROFILES["default"])
    assert claim.verdict == "partial" and "3 × 256" in claim.reason and "TD3" in claim.reason
    assert "pre-tanh penalty (w = 1" in claim.reason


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


# ---- the claim rules on synthetic records ------------------------------------------------------------------
PROF = replace(ch09.PROFILES["default"], seeds=(0,))


def _run(z, outcome="timeout", steps=500):
    return {"outcome": outcome, "steps": steps, "completeness": z, "path_length": 20 * z, "cap": 500,
            "completeness_at_cap": z, "path_length_at_cap": 20 * z,
            "steps_to_complete": 100 if z >= 0.93 else None, "path_to_complete": 5.0 if z >= 0.93 else None}


def fake_records(final_z, test_z, frontier_z=0.98, n=200, completes=(), random_z=0.3, lengths=None,
                 actor_ms=0.3, frontier_ms=5.0):
    """final_z: (reward, start) -> the ζ every training episode ends at; test_z: reward -> every test run's ζ."""
    m, c = {}, {}
    for s in PROF.starts:
        for r in PROF.rewards:
            z = np.full(n, final_z[(r, s)])
            out = np.full(n, DONE if (r, s) in completes else TIMEOUT)
            length = np.asarray(lengths[(r, s)] if lengths and (r, s) in lengths else np.full(n, 300.0))
            m[(f"{r}/{s}", 0)] = {"episodes": n, "decision": {"median_ms": actor_ms, "mean_ms": actor_ms,
                                                              "calls": 1000},
                                  "test": {mp: [_run(test_z[r])] * 12 for mp in PROF.test_maps}}
            c[(f"{r}/{s}", 0)] = {"episode_completeness": z, "episode_outcome": out, "episode_length": length}
    base_m, base_c = {}, {}
    for mp in PROF.test_maps:
        base_m[(f"frontier/{mp}", 0)] = {"test": [_run(frontier_z, "complete", 1500)] * 4,
                                        "decision": {"median_ms": frontier_ms, "mean_ms": frontier_ms, "calls": 3000}}
    rng = np.random.default_rng(0)
    for s in PROF.starts:
        base_c[(f"random/{s}", 0)] = {"episode_completeness": random_z + 0.01 * rng.standard_normal(40)}
    return StoredRecord(m, c), StoredRecord(base_m, base_c)


def _z(fixed, random):
    return {**{(r, "fixed"): v for r, v in fixed.items()}, **{(r, "random"): v for r, v in random.items()}}


THESIS_Z = _z({"sparse": 0.4, "oracle": 0.6, "infogain": 0.7, "curiosity": 0.95},
              {"sparse": 0.4, "oracle": 0.9, "infogain": 0.92, "curiosity": 0.93})
THESIS_TEST = {"sparse": 0.5, "oracle": 0.65, "infogain": 0.9, "curiosity": 0.97}


def test_table_9_2_reproduces_on_the_thesis_ordering_and_breaks_without_it():
    rl, base = fake_records(THESIS_Z, THESIS_TEST)
    claim = ch09.claim_table9_2(rl, base, PROF, "x")
    assert claim.verdict == "reproduced", claim.reason
    rl, base = fake_records(THESIS_Z, {"sparse": 0.5, "oracle": 0.95, "infogain": 0.9, "curiosity": 0.7})
    claim = ch09.claim_table9_2(rl, base, PROF, "x")
    assert claim.verdict == "partial" and "frontier" in claim.reason


def test_the_learning_claims_are_inconclusive_when_curiosity_maps_no_more_than_random():
    flat = {k: 0.32 for k in THESIS_Z}
    rl, base = fake_records(flat, THESIS_TEST)
    for judge in (ch09.claim_table9_2, ch09.claim_fig9_4):
        claim = judge(rl, base, PROF, "x")
        assert claim.verdict == "inconclusive" and "random policy" in claim.reason


def test_fig_9_4_judges_each_start_mode_and_the_negative_sparse_check():
    lengths = {(r, "random"): np.linspace(450, 450 - d, 200) for r, d in
               (("sparse", 0), ("oracle", 100), ("infogain", 150), ("curiosity", 300))}
    completes = {(r, s) for r in ("oracle", "infogain", "curiosity") for s in ("fixed", "random")}
    rl, base = fake_records(THESIS_Z, THESIS_TEST, completes=completes, lengths=lengths)
    claim = ch09.claim_fig9_4(rl, base, PROF, "x")
    checks = claim.ours["checks"]
    assert any("sparse completes 0.00 < 0.2" in k for k in checks)          # the negative check was counted
    assert all(checks.values()), [k for k, v in checks.items() if not v]
    assert claim.verdict == "partial" and "400 episodes" in claim.reason     # 200 episodes: '~150 / 400' untested
    # sparse that completes every episode breaks the negative check; curiosity below oracle breaks (a)
    rl, base = fake_records({**THESIS_Z, ("oracle", "fixed"): 0.97}, THESIS_TEST, completes=completes | {
        ("sparse", "random")}, lengths=lengths)
    checks = ch09.claim_fig9_4(rl, base, PROF, "x").ours["checks"]
    assert not checks[next(k for k in checks if k.startswith("fixed: curiosity final"))]
    assert not checks[next(k for k in checks if "sparse completes" in k)]


def test_a_start_mode_whose_curiosity_did_not_learn_leaves_its_checks_untested():
    rl, base = fake_records({**THESIS_Z, ("curiosity", "fixed"): 0.31}, THESIS_TEST)
    claim = ch09.claim_fig9_4(rl, base, PROF, "x")
    assert claim.verdict != "inconclusive" and "fixed-start checks" in claim.reason
    assert not any(k.startswith("fixed:") for k in claim.ours["checks"])


def test_the_cost_claim_compares_median_decisions():
    rl, base = fake_records(THESIS_Z, THESIS_TEST)
    assert ch09.claim_cost(rl, base, PROF, "x").verdict == "reproduced"
    rl, base = fake_records(THESIS_Z, THESIS_TEST, actor_ms=8.0)
    assert ch09.claim_cost(rl, base, PROF, "x").verdict == "not_reproduced"


def test_the_first_completion_window_and_the_action_slope():
    rl, _ = fake_records(THESIS_Z, THESIS_TEST)
    out = np.array([TIMEOUT] * 30 + [DONE] * 20)
    rl._c[("curiosity/fixed", 0)]["episode_outcome"] = out
    rl._c[("curiosity/fixed", 0)]["episode_length"] = np.arange(50, 0, -1, dtype=float)
    # windows of 10: the rate first reaches 0.8 in the window ending at episode 38 (8 of episodes 29-38 done)
    assert ch09.first_completion_window(rl, PROF, "curiosity", "fixed") == 38
    assert ch09.first_completion_window(rl, PROF, "sparse", "fixed") is None
    assert ch09.action_slope(rl, PROF, "curiosity", "fixed") == pytest.approx(-1.0)


def test_the_negative_sparse_check_needs_an_agent_that_completes():
    rl, base = fake_records(THESIS_Z, THESIS_TEST)                # learned (ζ above random) but nobody completes
    claim = ch09.claim_fig9_4(rl, base, PROF, "x")
    assert "negative checks not counted" in claim.reason and "another agent completes" in claim.reason


def test_the_random_baseline_takes_as_many_episodes_from_every_robot():
    prof = replace(ch09.PROFILES["smoke"], random_episodes=4, n_envs=2, max_steps=30)
    out = ch09.random_episodes(prof, "random", seed=0)
    assert len(out["episode_completeness"]) == 4 and np.all(out["episode_length"] <= 30)
    assert np.all((out["episode_completeness"] > 0) & (out["episode_completeness"] <= 1))
