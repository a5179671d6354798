"""Chapter 5 experiments: profiles, the methods as the trainer runs them, the data set, the RL units, the figures on
hand-made records, and smoke units end to end (the claim rules: test_ch05_claims.py)."""

from dataclasses import replace

import numpy as np
import pytest

from priorlib.experiments import ch05
from priorlib.report import ResultStore
from priorlib.report.store import UnitKey

SMOKE = ch05.PROFILES["smoke"]


def test_profiles_refuse_unknown_methods_and_need_ours():
    with pytest.raises(ValueError, match="unknown chapter-5 method"):
        replace(SMOKE, methods=("ours", "priors83"))
    with pytest.raises(ValueError, match="must include ours"):
        replace(SMOKE, methods=("ae",))
    with pytest.raises(ValueError, match="training split"):
        replace(SMOKE, srl_steps=60)
    with pytest.raises(ValueError, match="knn_k must be >= 1"):
        replace(SMOKE, knn_k=0)
    f, d = ch05.PROFILES["full"], ch05.PROFILES["default"]
    assert (f.srl_epochs, f.ae_epochs, f.ae_dim, f.knn_k) == (20, 200, 20, 20)      # the thesis's
    assert (d.srl_epochs, d.ae_dim, d.knn_k) == (20, 20, 20) and len(d.seeds) >= 3
    assert ch05.make_profile("default", seeds=[4]).seeds == (4,)


def test_each_method_is_the_trainer_config_the_chapter_fixes():
    d = ch05.PROFILES["default"]
    ours = ch05.srl_config("ours", d, 0)
    assert ours.loss_weights == {"temporal": 1.0, "proportionality": 1.0, "repeatability": 1.0, "causality": 2.0}
    assert (ours.pairs_by, ours.alpha, ours.beta, ours.l2, ours.state_dim, ours.epochs) == ("kernel", 2.0, 10.0, 1e-3,
                                                                                               5, 20)
    j = ch05.srl_config("priors63", d, 0)
    assert j.pairs_by == "action_distance" and j.action_similarity == 0.05 and j.causality_threshold == 0.5
    assert j.loss_weights == {"temporal": 1.0, "causality": 1.0, "proportionality": 5.0, "repeatability": 5.0}
    r = ch05.srl_config("priors12", d, 0)
    assert r.pairs_by == "reward" and r.l2 == 3e-3
    assert r.loss_weights == {"temporal": 3.0, "proportionality": 15.0, "causality": 15.0, "repeatability": 15.0}
    ae = ch05.srl_config("ae", d, 0)
    assert (ae.state_dim, ae.epochs, list(ae.loss_weights)) == (20, d.ae_epochs, ["reconstruction"])
    assert {c.obs_keys for c in (ours, j, r, ae)} == {("camera", "lidar")}
    with pytest.raises(ValueError, match="unknown chapter-5 method"):
        ch05.srl_config("priors83", d, 0)


def test_the_table_data_drift_with_ou_actions_towards_the_bottom_left_target():
    data, (obs_space, act_space) = ch05.table_data(replace(SMOKE, srl_steps=300), seed=0)
    assert len(data) == 300 and set(data.obs) >= {"camera", "lidar"}
    np.testing.assert_allclose(np.unique(data.obs["target"], axis=0), [ch05.BOTTOM_LEFT])
    a = data.actions
    assert (a[:, 0] >= 0).all() and (a[:, 0] <= 1).all() and (np.abs(a[:, 1]) <= 1).all()
    step = np.abs(np.diff(a, axis=0)).mean()
    assert step < 0.2                                       # OU drift: i.i.d. uniform actions jump ~0.33 / ~0.67
    again, _ = ch05.table_data(replace(SMOKE, srl_steps=300), seed=0)
    np.testing.assert_array_equal(again.actions, a)
    from priorlib.srl.data import held_out_split

    train, test = held_out_split(300, 0)
    assert len(test) == 60 and not set(train) & set(test) and (np.diff(train) > 0).all()
    with pytest.raises(ValueError, match="nothing to train on"):
        held_out_split(20, 0)


def _record(tmp_path, values: dict[str, tuple[float, float, float]], variance: float = 1.0):
    store = ResultStore("ch05", "smoke", root=tmp_path)
    rec = store.experiment("table5.1", {}, seeds=[0, 1])
    for m, (g, k, lr) in values.items():
        for s in (0, 1):
            rec.add(UnitKey(m, s), {"gtc_xy": g + 0.01 * s, "knn_mse_xy": k, "lre_xy": lr, "gtc_pose": g,
                                    "total_variance": variance})
    return rec


PROF2 = replace(ch05.PROFILES["default"], seeds=(0, 1))


def test_table_text_prints_the_thesis_beside_ours(tmp_path):
    rec = _record(tmp_path, {m: (0.5, 0.3, 0.2) for m in ch05.METHODS})
    text = ch05.table_5_1_text(rec, PROF2)
    assert "0.7318" in text and "1.6405" in text and "not run" in text
    assert text.count("\n") >= 6


def test_one_smoke_unit_scores_its_held_out_states():
    met, curves = ch05.srl_run(ch05.SRLUnit("ours", 0, SMOKE))
    assert met["transitions"] == SMOKE.srl_steps and met["state_dim"] == 5
    assert 0 <= met["gtc_xy"] <= 1 and met["knn_mse_xy"] >= 0 and met["lre_xy"] >= 0
    assert curves["pc"].shape == (80, 2) and curves["true_states"].shape == (80, 4)


def test_rl_profile_fields_are_checked():
    with pytest.raises(ValueError, match="unknown chapter-5 agent"):
        replace(SMOKE, rl_agents=("ours", "sonar"))
    with pytest.raises(ValueError, match="unknown chapter-5 agent"):
        replace(SMOKE, rl_maps=("ch4_env4",))
    with pytest.raises(ValueError, match="2 hidden layers"):
        replace(SMOKE, net_arch=(64,))
    with pytest.raises(ValueError, match="replay_ratio"):
        replace(SMOKE, replay_ratio=0.0)
    full = ch05.PROFILES["full"]
    assert full.net_arch == (512, 512, 512) and full.rl_maps == ch05.RL_MAPS and full.replay_ratio == 1.0


def test_the_ddpg_is_table_8_1s_with_the_action_at_the_critics_second_layer():
    cfg = ch05.ddpg_config(ch05.PROFILES["full"])
    assert (cfg.algo, cfg.net_arch, cfg.critic_action_layer, cfg.learning_starts) == ("ddpg", (512, 512, 512), 1, 1280)
    assert (cfg.learning_rate, cfg.critic_learning_rate, cfg.critic_l2, cfg.tau, cfg.gamma) == (1e-3, 1e-4, 1e-2,
                                                                                                 1e-3, 0.99)
    assert (cfg.action_noise, cfg.noise_sigma, cfg.noise_theta, cfg.noise_dt, cfg.batch_size) == ("ou", 0.2, 0.15,
                                                                                                  1.0, 64)


def test_the_rl_state_is_the_learned_state_target_and_previous_action():
    from priorlib.srl.encoders import make_encoder

    pose = ch05.rl_env(SMOKE, "true_pose", "ch4_env1", 0, 2)
    assert pose.observation_space.shape == (7,) and pose.timeouts_terminal      # (x, y, θ), target, prev action
    obs = pose.reset()
    assert np.abs(obs).max() <= 1.0
    pose.close()
    from priorlib.envs.vec import BatchedNavVecEnv
    space = BatchedNavVecEnv(1, seed=0, **{**ch05.TASK, "obs_keys": ch05.SENSORS + ch05.EXTRAS}).observation_space
    enc = make_encoder(space, ch05.SENSORS, ch05.STATE_DIM)
    learned = ch05.rl_env(SMOKE, "ours", "ch4_env1", 0, 2, enc, np.zeros(5), np.ones(5))
    assert learned.observation_space.shape == (9,)                               # the public code's state_size 9
    obs = learned.reset()
    assert obs.shape == (2, 9) and np.abs(obs[:, 5:]).max() <= 1.0               # extras scaled to [-1, 1]
    learned.close()


def test_one_smoke_rl_unit_trains_and_tests_on_the_fixed_pairs():
    met, curves = ch05.rl_run(ch05.RLUnit("ours", "ch4_env1", 0, SMOKE))
    assert met["env_steps"] >= SMOKE.rl_steps and met["episodes"] == len(curves["episode_outcome"]) >= 1
    assert met["test_success"] + met["test_crashed"] + met["test_timeout"] == pytest.approx(1.0)
    assert len(ch05.eval_pairs(SMOKE, "ch4_env1")) == SMOKE.eval_pairs


def test_success_on_a_grid_of_env_steps():
    from priorlib.experiments.ch05_figures import WINDOW, success_on_grid

    outcomes = np.array([1] * WINDOW + [0] * WINDOW)             # 50 crashes, then 50 successes
    end = np.arange(1, 2 * WINDOW + 1) * 10                      # every episode 10 steps long
    got = success_on_grid(outcomes, end, np.array([100.0, 500.0, 1000.0]))
    assert np.isnan(got[0])                                      # before the first full window
    np.testing.assert_allclose(got[1:], [0.0, 1.0])
    assert np.isnan(success_on_grid(outcomes[:10], end[:10], np.array([50.0]))).all()


RL_PROF = replace(ch05.PROFILES["default"], rl_seeds=(0, 1))


def _rl_records(tmp_path, final: dict[str, float], test: dict[str, float], random_success: float = 0.0):
    from priorlib.report.store import condition

    store = ResultStore("ch05", "smoke", root=tmp_path)
    rl = store.experiment("rl", {}, seeds=[0, 1])
    rnd = store.experiment("random_policy", {}, seeds=[0, 1])
    for s in (0, 1):
        rnd.add(UnitKey("ch4_env1", s), {"test_success": random_success})
        for a in ch05.RL_AGENTS:
            o = np.r_[np.ones(60, int), np.zeros(60, int)]
            rl.add(UnitKey(condition(a, "ch4_env1"), s), {"final_success_ratio": final[a], "test_success": test[a]},
                   {"episode_outcome": o, "episode_end_step": np.arange(1, 121) * 800})
    return rl, rnd


def test_the_figures_draw_from_hand_made_records(tmp_path):
    from priorlib.experiments import ch05_figures as figs

    rl, _ = _rl_records(tmp_path, {a: 0.5 for a in ch05.RL_AGENTS}, {a: 0.5 for a in ch05.RL_AGENTS})
    prof = replace(RL_PROF, rl_steps=96_000)
    figs.fig5_6(tmp_path / "fig5.6.png", rl, prof)
    store = ResultStore("ch05", "smoke", root=tmp_path / "t")
    rec = store.experiment("table5.1", {}, seeds=[0])
    rng = np.random.default_rng(0)
    for m in ch05.METHODS:
        rec.add(UnitKey(m, 0), {"gtc_xy": 0.5}, {"pc": rng.normal(size=(30, 2)), "true_states": rng.uniform(0, 4, (30, 4)),
                                                 "crashed": (np.arange(30) % 7 == 0).astype(np.int8)})
    figs.fig5_5(tmp_path / "fig5.5.png", rec, replace(SMOKE, seeds=(0,)))
    assert (tmp_path / "fig5.6.png").stat().st_size > 10_000 and (tmp_path / "fig5.5.png").stat().st_size > 10_000


def test_the_single_env_sees_what_the_training_robots_see():
    pose = ch05.rl_env(SMOKE, "true_pose", "ch4_env1", 0, 1)
    one = ch05.single_env("true_pose", "ch4_env1")
    assert one.observation_space.shape == pose.observation_space.shape == (7,)
    obs, _ = one.reset(options={"start": (1.0, 1.0, 0.0), "target": (3.0, 3.0)})
    pose.set_options([{"start": (1.0, 1.0, 0.0), "target": (3.0, 3.0)}])
    np.testing.assert_allclose(obs, pose.reset()[0], atol=1e-6)
    pose.close()
    one.close()


def test_the_sequences_lie_in_free_space_and_a_smoke_unit_follows_them():
    from priorlib.envs.maps import load_map

    for m, (start, targets) in ch05.SEQUENCES.items():
        points = np.array(targets + (start[:2],))
        assert len(targets) >= 4 and (load_map(m).geometry.clearance(points) >= 0.4).all()   # robot + margin
    prof = replace(SMOKE, rl_maps=("ch4_env2",))
    met, curves = ch05.rl_run(ch05.RLUnit("ours", "ch4_env2", 0, prof))
    seq = met["sequence"]
    assert len(seq["reached"]) == ch05.SEQUENCE_ATTEMPTS and seq["targets"] == 5
    assert curves["sequence_paths"].shape[0] == ch05.SEQUENCE_ATTEMPTS and curves["sequence_paths"].shape[2] == 3


def test_a_smoke_transfer_unit_runs_in_both_worlds_and_every_mode():
    met, curves = ch05.rl_run(ch05.RLUnit("ours", ch05.TRANSFER_MAP, 0, SMOKE))
    tr = met["transfer"]
    assert set(tr) == {"2d/nominal", "2d/lights", "pybullet/nominal", "pybullet/lights", "pybullet/obstacle"}
    assert all(v["runs"] == SMOKE.transfer_episodes == v["reached"] + v["crashed"] + v["timeout"] for v in tr.values())
    assert curves["path_pybullet_obstacle"].shape[0] == SMOKE.transfer_episodes
    assert [u.map for u in ch05.rl_units(SMOKE)].count(ch05.TRANSFER_MAP) == 1


def test_ours_alone_runs_the_sequence_maps_on_the_first_seed():
    prof = replace(ch05.PROFILES["default"], rl_seeds=(3, 4), sequence_maps=ch05.THESIS_SEQUENCE_MAPS)
    units = ch05.rl_units(prof)
    seq = sorted((u.agent, u.map, u.seed) for u in units if u.map in ch05.THESIS_SEQUENCE_MAPS)
    assert seq == [("ours", "ch4_env2", 3), ("ours", "ch4_env3", 3)]
    assert sum(u.map == "ch4_env1" for u in units) == len(prof.rl_agents) * 2
    assert ch05.seeds_on(prof, "ch4_env1") == (3, 4) and ch05.seeds_on(prof, "ch4_env2") == (3,)
    full = ch05.PROFILES["full"]                   # full runs every agent there: no extra ours-only unit
    assert len(ch05.rl_units(full)) == len(full.rl_agents) * len(full.rl_maps) * len(full.rl_seeds) + 1
    # Env-1's sequence runs wherever ours trains there (the default's Fig. 5.7), on every seed
    assert ch05.sequence_maps(replace(prof, sequence_maps=())) == ["ch4_env1"] == ch05.sequence_maps(ch05.PROFILES["default"])
    assert ch05.sequence_maps(replace(prof, sequence_maps=(), rl_agents=("true_pose",))) == []
    # the default transfers its Fig. 5.6 policy (ours, Env-1, first seed): no extra unit, only that one transfers
    d = ch05.PROFILES["default"]
    assert d.transfer_map in d.rl_maps and len(ch05.rl_units(d)) == len(d.rl_agents) * len(d.rl_seeds)
    assert [u.key for u in ch05.rl_units(d) if ch05.is_transfer_unit(u)] == [UnitKey("ours/ch4_env1", d.rl_seeds[0])]
    with pytest.raises(ValueError, match="unknown chapter-5 transfer map"):
        replace(prof, transfer_map="ch4_env5")
    with pytest.raises(ValueError, match="unknown chapter-5 sequence map"):
        replace(prof, sequence_maps=("ch4_env4",))


def test_the_random_policy_also_runs_in_the_transfer_room():
    full, d = ch05.PROFILES["full"], ch05.PROFILES["default"]
    assert ch05.baseline_maps(full) == ch05.trained_maps(full) + [ch05.TRANSFER_MAP]     # Env-4's "learned" bar
    assert ch05.baseline_maps(d) == ch05.trained_maps(d) == ["ch4_env1"]               # the default's units as they were
    assert ch05.baseline_maps(replace(full, transfer=False)) == ch05.trained_maps(full)


def test_the_training_shares_count_outcomes_by_name():
    from priorlib.agents.outcomes import OUTCOME_CODES

    o = np.array([OUTCOME_CODES[n] for n in ["crashed"] * 6 + ["reached"] * 3 + ["timeout"] + ["reached"] * 2])
    from priorlib.agents.outcomes import final_share, share

    assert share(o, "reached") == 5 / 12 and share(o, "crashed") == 0.5
    assert final_share(o, "reached", max(1, len(o) // 5)) == 1.0                      # the last 2 episodes


def test_the_sequence_and_transfer_figures_draw_from_smoke_units(tmp_path):
    from priorlib.experiments import ch05_figures as figs

    prof = replace(SMOKE, rl_maps=("ch4_env2",), sequence_maps=())
    store = ResultStore("ch05", "smoke", root=tmp_path)
    rl = store.experiment("rl", {}, seeds=[0])
    for unit in (ch05.RLUnit("ours", "ch4_env2", 0, prof), ch05.RLUnit("ours", ch05.TRANSFER_MAP, 0, prof)):
        met, curves = ch05.rl_run(unit)
        rl.add(unit.key, met, curves)
    figs.fig5_7(tmp_path / "f7.png", rl, prof)
    f = figs.fig5_7(tmp_path / "f7_none.png", rl, replace(prof, rl_agents=("true_pose",)))   # ours trained nowhere
    assert "not run" in f.axes[0].texts[0].get_text()
    figs.fig_transfer(tmp_path / "ft.png", rl, prof)
    assert (tmp_path / "f7.png").stat().st_size > 10_000 and (tmp_path / "ft.png").stat().st_size > 10_000
    assert set(figs.FIGURES) == set(ch05.FIGURE_NAMES) == set(ch05.FIGURE_SOURCES)


def test_the_learner_ddpg_swaps_table_8_1_for_the_learning_presets_settings():
    cfg = ch05.ddpg_config(replace(ch05.PROFILES["default"], ddpg="learner"))
    assert (cfg.tau, cfg.batch_size, cfg.action_noise, cfg.critic_l2, cfg.critic_action_layer) == (5e-3, 256, "normal",
                                                                                                  0.0, 1)
    assert cfg.net_arch == ch05.PROFILES["default"].net_arch and cfg.learning_starts == 1280
    with pytest.raises(ValueError, match="unknown ddpg settings"):
        replace(SMOKE, ddpg="td3")


def test_ours_reads_the_actions_at_the_public_codes_scale_and_the_kernel_table_shows_the_change():
    assert ch05.srl_config("ours", SMOKE, 0).kernel_action_scale == ch05.KERNEL_ACTION_SCALE == 0.5
    assert all(ch05.srl_config(m, SMOKE, 0).kernel_action_scale == 1.0 for m in ("priors63", "priors12", "ae"))
    rng = np.random.default_rng(0)
    a = np.column_stack([rng.uniform(0, 1, 400), rng.uniform(-1, 1, 400)])
    w1, w5 = ch05.kernel_weights(a, 1.0, 300, 0), ch05.kernel_weights(a, 0.5, 300, 0)
    np.testing.assert_allclose(w5["pair"], w1["pair"] ** 0.25, rtol=1e-5)          # β c² with c = 1/2
    np.testing.assert_allclose(w5["temporal"], w1["temporal"] ** 0.5, rtol=1e-5)    # α c
    text = str(ch05.kernel_weight_table(a, pairs=300))
    rows = [line.split() for line in text.splitlines()[1:3]]
    old, new = float(rows[0][-2]), float(rows[1][-2])          # share of pairs above the bar, old and new scale
    assert 0 <= old < new <= 1 and "0.5 · a" in text and "400 transitions" in text and "seed 0" in text


def test_full_trains_ours_and_the_pose_under_the_learning_preset_beside_table_8_1(tmp_path):
    full = ch05.PROFILES["full"]
    assert full.ddpg == "table8.1" and full.ddpg_beside == ("learner",) and ch05.PROFILES["default"].ddpg_beside == ()
    sub = ch05.beside_profile(full, "learner")
    assert sub.rl_agents == ("ours", "true_pose") and not sub.transfer and sub.rl_maps == full.rl_maps
    assert ch05.ddpg_preset(sub) == "ch5_env1/ddpg" and ch05.ddpg_preset(full) == "ch5_env1/ddpg-thesis"
    with pytest.raises(ValueError, match="beside repeat the primary"):
        replace(full, ddpg_beside=("table8.1",))
    prof = replace(SMOKE, ddpg_beside=("learner",), rl_agents=("true_pose",), transfer=False)
    store = ResultStore("ch05", "smoke", root=tmp_path)
    rec = ch05.run_beside(store, prof, "learner")
    assert rec.path.name == "rl_beside_learner.json" and rec.done(UnitKey("true_pose/ch4_env1", 0))
    rl = store.experiment("rl", {}, seeds=[0])
    rl.add(UnitKey("true_pose/ch4_env1", 0), rec.metrics(UnitKey("true_pose/ch4_env1", 0)))
    text = str(ch05.beside_text(rl, [rec], prof))
    assert "learner" in text and "table8.1" in text and text.count("true_pose") == 2
    assert "No other DDPG settings" in str(ch05.beside_text(rl, [], SMOKE))
