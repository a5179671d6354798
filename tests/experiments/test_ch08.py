"""Chapter 8: profiles, the reward terms, the test records, the replay check and a smoke unit (the claim rules:
``test_ch08_claims.py``)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from priorlib.experiments import ch08

SMOKE = ch08.PROFILES["smoke"]


def test_profiles_check_their_fields():
    with pytest.raises(ValueError, match="unknown chapter-8 reward"):
        replace(SMOKE, rewards=("td", "curiosity"))
    with pytest.raises(ValueError, match="unknown chapter-8 reward.*variant"):
        replace(SMOKE, variants=("entropy_fast",))
    with pytest.raises(ValueError, match="must include entropy"):
        replace(SMOKE, rewards=("td",), variants=("entropy_rbpf",))
    with pytest.raises(ValueError, match="ch8_env1"):
        replace(SMOKE, test_maps=("ch8_env2",))
    with pytest.raises(ValueError, match="unknown chapter-8 algo"):
        replace(SMOKE, algo="sac")
    with pytest.raises(ValueError, match="replay_episodes"):
        replace(SMOKE, replay_episodes=-1)
    with pytest.raises(ValueError, match="variant_seeds"):
        replace(SMOKE, variant_seeds=2)
    full, default = ch08.PROFILES["full"], ch08.PROFILES["default"]
    assert len(full.seeds) >= 5 and set(full.variants) == set(ch08.VARIANTS) and full.steps >= 300_000
    assert len(default.seeds) >= 3 and default.rewards == ch08.REWARDS and default.test_pairs == 100
    assert ch08.make_profile("default", seeds=[4]).seeds == (4,)


def test_every_setup_check_holds_at_default():
    from priorlib.experiments.ch08_claims import setup_checks

    checks = setup_checks(ch08.PROFILES["default"])
    assert all(c.holds for c in checks), [c.key for c in checks if not c.holds]
    assert all(c.method.startswith("point: ") and "deterministic" in c.method for c in checks)
    assert not {c.key: c.holds for c in setup_checks(SMOKE)}["setup.test_pairs"]


def test_the_agents_differ_only_in_their_reward():
    from priorlib.rewards.navigation import RewardInputs

    f = np.array([False, False, False])
    inp = RewardInputs(d=np.full(3, 1.0), d_prev=np.full(3, 1.05), heading=np.zeros(3),
                       min_range=np.array([0.2, 0.6, 0.61]), reached=f, crashed=f, timeout=f)
    td, oa = ch08.reward("td").shaping(inp), ch08.reward("oa_td").shaping(inp)
    assert np.allclose(td, 0.5)
    assert np.allclose(oa, [0.5 - 0.05 / 0.04, 0.5 - 0.05 / 0.36, 0.5])       # 1/d² only within 0.6 m
    assert np.allclose(ch08.reward("entropy").shaping(inp), oa)
    r = ch08.reward("td")
    assert (r.r_reached, r.r_crashed, r.r_timeout) == (100.0, -100.0, -100.0)
    assert [ch08.map_weight(a) for a in ch08.AGENTS] == [0.0, 0.0, 1.0, 1.0, -1.0]
    assert ch08.slam_config("entropy") == {"mode": "known_pose", "rbpf_cadence": True}
    assert ch08.slam_config("entropy_rbpf")["mode"] == "rbpf"
    with pytest.raises(ValueError, match="unknown chapter-8 agent 'curious'"):
        ch08.reward("curious")


def test_the_learner_uses_the_fig_8_2_convolutions():
    from priorlib.agents.deep import make_agent
    from priorlib.agents.extractors import LidarConvExtractor

    cfg = ch08.agent_config(SMOKE)
    assert cfg.algo == "td3" and cfg.features_extractor == "lidar_conv"
    env = ch08.train_env("td", 0, 2)
    model = make_agent(cfg, env, seed=0)
    ext = model.policy.actor.features_extractor
    assert isinstance(ext, LidarConvExtractor) and ext.features_dim == 92 and ext.conv_lengths == (100, 48, 23, 11)
    assert model.policy.critic.features_extractor is not ext            # each its own copy
    env.close()
    assert ch08.agent_config(replace(SMOKE, conv=False)).features_extractor is None
    assert ch08.agent_config(replace(SMOKE, algo="ddpg")).algo == "ddpg"


def test_the_entropy_agent_trains_on_a_mapper_per_robot():
    from priorlib.slam.vec import SlamVecEnv

    env = ch08.train_env("entropy", 0, 2)
    inner = env.venv
    assert isinstance(inner, SlamVecEnv) and inner.map_weight == 1.0 and not inner.map_reward_on_truncation
    env.reset()
    _, _, _, infos = env.step(np.zeros((2, 2), np.float32))
    assert all(-0.5 * np.log(2) - 1e-9 <= i["slam"]["entropy_8_13_interior"] <= 0 for i in infos)
    env.close()
    plain = ch08.train_env("td", 0, 2)
    assert not isinstance(plain.venv, SlamVecEnv)
    plain.close()


class Forward:
    """A scripted policy: full speed straight ahead for every robot."""

    def predict(self, obs, deterministic=True):
        n = len(obs)
        return np.tile(np.array([1.0, 0.0], np.float32), (n, 1)), None


def test_the_test_records_give_outcomes_steps_and_true_path_lengths():
    pairs = [{"start": (0.5, 0.35, 0.0), "target": (2.0, 0.35)}, {"start": (0.5, 3.5, np.pi), "target": (2.0, 3.5)}]
    res = ch08.test_on_pairs(Forward(), pairs, "ch8_env1")
    assert res["outcomes"][0] == "reached"          # straight on to the target, 1.5 m away, d_min 0.3
    assert res["outcomes"][1] == "crashed"          # straight into the left wall
    v = 1.0 * 0.1                                   # the Husarion's v_max × 10 Hz
    assert res["path_lengths"][0] == pytest.approx(res["lengths"][0] * v, rel=0.05)
    assert 1.2 - v <= res["path_lengths"][0] <= 1.2 + v
    # the crashing robot is reset and drives on until the other ends: none of that counts
    assert res["lengths"][1] < res["lengths"][0]
    assert (res["lengths"][1] - 1) * v - 1e-9 <= res["path_lengths"][1] <= res["lengths"][1] * v + 1e-9
    assert res["path_lengths"][1] == pytest.approx(0.5 - 0.16 - 0.04, abs=v)      # x = 0.5 to the wall at r = 0.16
    s = ch08.episode_summary(res)
    assert (s["reached_ratio"], s["crashed_ratio"], s["timeout_ratio"], s["successes"]) == (0.5, 0.5, 0.0, 1)
    assert s["steps_success_mean"] == res["lengths"][0] and s["steps_success_std"] == 0.0
    assert s["steps_all_mean"] == pytest.approx(np.mean(res["lengths"]))
    none = ch08.episode_summary({"outcomes": ["crashed"], "lengths": [3], "path_lengths": [0.3]})
    assert np.isnan(none["steps_success_mean"]) and none["steps_all_mean"] == 3


def test_the_test_pairs_are_fixed_and_shared():
    a, b = ch08.test_pairs(SMOKE, "ch8_env2"), ch08.test_pairs(SMOKE, "ch8_env2")
    assert a == b and len(a) == SMOKE.test_pairs
    assert a != ch08.test_pairs(SMOKE, "ch8_env3")


def test_the_replay_compares_the_two_mappers_on_the_same_drive():
    logs = ch08.drive_logs(Forward1(), [{"start": (0.5, 0.35, 0.0), "target": (3.8, 0.35)}])
    assert logs[0]["outcome"] == "reached" and logs[0]["true"].shape == (logs[0]["steps"] + 1, 3)
    assert logs[0]["scans"].shape == (logs[0]["steps"] + 1, 100)
    rep = ch08.map_reward_replay(logs + logs, window=5)
    n = logs[0]["steps"]
    a, b = rep["series"]["known_pose"], rep["series"]["rbpf"]
    assert len(a) == len(b) == 2 * n and rep["steps"] == len(a) and rep["episode_steps"] == [n, n]
    assert np.all(a <= 0) and np.all(a >= -0.5 * np.log(2)) and np.all(b <= 0)
    assert a[n - 1] > a[0] - 1e-12                  # driving uncovers the room: less entropy left
    assert np.allclose(a[:n], a[n:])                # the known-pose map of the same drive is the same
    assert rep["map_updates"]["known_pose"] >= 2 and rep["map_updates"]["rbpf"] >= 2
    assert rep["per_step"]["mean_abs_diff"] == pytest.approx(np.mean(np.abs(a - b)))
    assert rep["per_window"]["windows"] == 2 * (n // 5)
    d = rep["series"]["delta_r3_known_pose"]
    assert np.allclose(d[1:n], np.diff(a[:n])) and d[n] != pytest.approx(a[n] - a[n - 1])   # no jump over the reset
    z = rep["series"]["zeta_known_pose"]
    assert np.all((0 <= z) & (z <= 1)) and z[n - 1] >= z[0]
    assert set(rep["quantities"]) == {"r3_int", "delta_r3", "zeta"}
    assert rep["quantities"]["r3_int"]["per_step"] == rep["per_step"]
    again = ch08.drive_logs(Forward1(), [{"start": (0.5, 0.35, 0.0), "target": (3.8, 0.35)}])
    assert np.array_equal(again[0]["odom"], logs[0]["odom"])          # the noise is seeded: the same drive again
    assert ch08.map_reward_replay(again, window=5)["per_step"] == ch08.map_reward_replay(logs, window=5)["per_step"]


class Forward1(Forward):
    """The scripted policy for one robot (a single env's flat observation)."""

    def predict(self, obs, deterministic=True):
        return np.array([1.0, 0.0], np.float32), None


def test_collision_windows_and_the_first_episode_below_the_bar():
    from priorlib.agents.outcomes import OUTCOME_CODES, sliding_share
    from priorlib.experiments.ch08_claims import first_below, tail_peak

    out = np.array([OUTCOME_CODES["crashed"]] * 10 + [OUTCOME_CODES["reached"]] * 20)
    w = sliding_share(out, "crashed", 10)
    assert len(w) == 21 and w[0] == 1.0 and w[-1] == 0.0
    assert first_below(w, 0.2, window=10) == 10 + 9     # windows ending at episode 19 onward hold < 2 crashes
    assert first_below(np.array([0.5, 0.1, 0.3]), 0.2, window=1) is None
    assert len(sliding_share(out[:5], "crashed", 10)) == 0
    # the highest window among those ending in the last fifth (episodes 24..30 of 30): crash-free
    assert tail_peak(out, window=10) == 0.0 and tail_peak(out, window=10, fraction=0.4) == pytest.approx(0.2)
    assert np.isnan(tail_peak(out[:5], window=10))


def test_a_smoke_showcase_unit_runs_every_part(tmp_path):
    spec = ch08.RLUnit("entropy", 0, SMOKE)
    met, curves = ch08.rl_run(spec)
    assert met["env_steps"] == SMOKE.steps and met["map_term_mean"] <= 0
    for m in SMOKE.test_maps:
        assert len(curves[f"test_{m}_outcome"]) == SMOKE.test_pairs
        assert met["test"][m]["episodes"] == SMOKE.test_pairs
    assert met["sequence"]["n_targets"] == len(ch08.SEQUENCE) and curves["sequence_trajectory"].shape[1] == 3
    assert met["replay"]["episodes"] == SMOKE.replay_episodes
    assert len(curves["replay_known_pose"]) == met["replay"]["steps"]
    assert set(met["transfer"]) >= {"2d", "pybullet"} and len(met["transfer"]["gap_mean_m"]) == 1
    units = ch08.rl_units(SMOKE)
    assert units[0].agent == "entropy_rbpf" and len(units) == len(SMOKE.rewards) * len(SMOKE.seeds) + 2
    full = ch08.rl_units(ch08.PROFILES["full"])
    assert sum(u.agent == "entropy_rbpf" for u in full) == 5 and sum(u.agent == "entropy" for u in full) == 5


def test_figures_of_experiments_the_profile_skips_say_so(tmp_path):
    from priorlib.experiments import ch08_figures as figs

    prof = replace(SMOKE, transfer_episodes=0, replay_episodes=0, sequence=False)
    for name, draw in (("fig8.9", figs.fig8_9), ("replay", figs.fig_replay)):
        fig = draw(tmp_path / f"{name}.png", None, prof)
        assert (tmp_path / f"{name}.png").exists() and "not run" in fig.axes[0].get_title()
    fig = figs.fig8_8(tmp_path / "fig8.8.png", None, None, prof)
    assert "not run" in fig.axes[0].get_title()
