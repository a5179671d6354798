"""Chapter 6, part E1: profiles, environments, smoke representation units and the stored models."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import torch as th

from priorlib.experiments import ch06
from priorlib.report import ResultStore

SMOKE = ch06.PROFILES["smoke"]


def test_profiles_check_their_fields():
    with pytest.raises(ValueError, match="unknown chapter-6 environment"):
        replace(SMOKE, envs=("g7",))
    with pytest.raises(ValueError, match="channels"):
        replace(SMOKE, channels=(8,))
    with pytest.raises(ValueError, match="training split"):
        replace(SMOKE, srl_steps=50)
    full = ch06.PROFILES["full"]
    assert (full.srl_epochs, full.srl_batch, full.channels, len(full.seeds)) == (100, 256, (32, 64), 3)  # Table 6.1
    assert ch06.make_profile("default", seeds=[5]).seeds == (5,)
    with pytest.raises(ValueError, match="rl_envs"):
        replace(SMOKE, envs=("g6",))                         # its agents would need g14's representations too
    with pytest.raises(ValueError, match="srl_epochs_by_env"):
        replace(SMOKE, srl_epochs_by_env=(("g7", 3),))
    default = ch06.PROFILES["default"]
    assert [default.epochs_for(e) for e in ("g6", "g14", "arena3")] == [25, 50, 15]
    assert ch06.srl_config(default, "ours", "g14", 0).epochs == 50


def test_the_environments_are_the_chapters():
    for name, shape, n in (("g6", (50, 50, 3), 4), ("g14", (50, 50, 3), 8), ("g5d", (50, 50, 3), 4),
                           ("arena3", (48, 48, 3), 3), ("arena8", (48, 48, 3), 8)):
        env = ch06.make_env(name)
        assert env.observation_space[ch06.obs_key(name)].shape == shape and env.action_space.n == n, name
        env.close()
    assert ch06.make_env("g5d").unwrapped.cfg.distractors == 3 and ch06.make_env("g5d", 0).unwrapped.cfg.distractors == 0
    with pytest.raises(ValueError, match="unknown chapter-6 environment 'g7'"):
        ch06.obs_key("g7")


def test_crashing_at_once_pays_less_than_driving_to_the_target():
    inc = ch06.nav_incentives()
    assert inc["steps_to_reach"] > 20 and inc["crash_return"] < inc["drive_return"] < 0


@pytest.mark.parametrize("env_name", ["g6", "arena3"])
def test_a_smoke_unit_scores_its_held_out_states_and_stores_its_model(env_name, tmp_path):
    unit = ch06.SRLUnit("ours", env_name, 0, SMOKE)
    met, curves = ch06.srl_run(unit)
    assert met["transitions"] == SMOKE.srl_steps and met["epochs"] == 1
    assert curves["pc"].shape == (60, 2 if env_name == "g6" else 3) and len(curves["reward"]) == 60
    if env_name == "g6":
        assert 0 <= met["trustworthiness"] <= 1 and -1 <= met["rank_correlation"] <= 1
        assert 0 <= met["decoder_accuracy"] <= 1 and curves["cells"].shape == (36, 2)
        assert curves["delta"].shape == (36 * 4, 10) and curves["latent_action"].shape == (36 * 4, 5)
    else:
        assert met["knn_mse_xy"] >= 0 and len(met["pc_ranges"]) == 3
    assert curves["state.shift"].shape == (10,) and (curves["state.scale"] > 0).all()
    store = ResultStore("ch06", "smoke", root=tmp_path)
    rec = store.experiment("representations", {}, seeds=[0])
    rec.add(unit.key, met, curves)
    model = ch06.load_model(rec, "ours", env_name, 0, SMOKE)
    for k, v in model.state_dict().items():
        np.testing.assert_array_equal(v.numpy(), curves[f"param.{k}"])
    env = ch06.make_env(env_name)
    obs, _ = env.reset(seed=1)
    with th.no_grad():
        s = model.encoder({k: th.as_tensor(obs[k][None]) for k in model.encoder.keys})
    assert s.shape == (1, 10)


def test_units_cover_each_environments_methods():
    units = ch06.srl_units(ch06.PROFILES["full"])
    assert {u.env for u in ch06.srl_units(ch06.PROFILES["default"])} == {"g6", "g14", "g5d", "arena3"}
    per_env = {e: sorted({u.method for u in units if u.env == e}) for e in ch06.ENVS}
    assert per_env["g14"] == sorted(ch06.METHODS) and per_env["g5d"] == ["mdp_h", "ours"]
    assert len(units) == 3 * (5 + 5 + 2 + 5 + 2) and not ch06.is_grid(units[0].env)   # the camera units first


def test_e2_agents_are_table_6_2s_and_act_in_the_right_spaces():
    from priorlib.homomorphism import HomConfig, make_model

    td3, dqn = ch06.agent_config("td3_latent"), ch06.agent_config("dqn_mdph")
    assert (td3.algo, td3.net_arch, td3.learning_rate, td3.critic_learning_rate, td3.batch_size, td3.noise_sigma) == \
        ("td3", (256, 256), 5e-4, 5e-4, 64, 0.35)
    assert (dqn.algo, dqn.learning_rate, dqn.batch_size, dqn.exploration_final_eps,
            dqn.extra["exploration_initial_eps"]) == ("dqn", 5e-4, 64, 0.25, 0.25)
    space = ch06.make_env("g6").observation_space
    ours = make_model(HomConfig(method="ours", channels=(4, 8)), space, 4)
    mdph = make_model(HomConfig(method="mdp_h", channels=(4, 8)), space, 4)
    env = ch06.rl_env("td3_latent", "g6", ours)
    assert env.action_space.shape == (5,) and env.observation_space.shape == (10,)
    raw, _ = env.reset(seed=0)
    shift, scale = np.full(10, 0.5), np.full(10, 2.0)
    std, _ = ch06.rl_env("td3_latent", "g6", ours, shift=shift, scale=scale).reset(seed=0)
    np.testing.assert_allclose(std, (raw - 0.5) / 2.0, rtol=1e-5, atol=1e-6)     # the agents see (s̄ − shift) / scale
    obs, _ = env.reset(seed=0)
    _, _, _, _, info = env.step(env.action_space.sample())
    assert info["discrete_action"] in range(4) and obs.shape == (10,)
    assert ch06.rl_env("dqn_mdph", "g6", mdph).action_space.n == 4
    assert ch06.rl_env("dqn_mdph", "g5d", mdph).unwrapped.cfg.distractors == 3       # E2 sees the distractors
    with pytest.raises(ValueError, match="latent actions"):
        ch06.rl_env("td3_latent", "g6", mdph)
    with pytest.raises(ValueError, match="unknown chapter-6 agent"):
        ch06.agent_config("ppo")


def _e1_record(tmp_path, scores: dict[str, tuple[float, float]], action: dict[str, float] | None = None,
               spread: float = 0.5):
    from priorlib.report.store import UnitKey, condition

    rec = ResultStore("ch06", "smoke", root=tmp_path).experiment("representations", {}, seeds=[0, 1])
    for m, (t, rho) in scores.items():
        for s in (0, 1):
            met = {"trustworthiness": t, "rank_correlation": rho, "spread": spread}
            if m == "ours":
                met |= action or {"decoder_accuracy": 1.0, "silhouette_actions": 0.8, "silhouette_transitions": 0.6,
                                  "procrustes_disparity": 0.05}
            rec.add(UnitKey(condition(m, "g14"), s), met)
    return rec


THESIS_LIKE = {"ours": (0.97, 0.9), "mdp_h": (0.95, 0.85), "d_mdp": (0.9, 0.6), "jsae": (0.6, 0.2),
               "jsae_c": (0.7, 0.4)}


def test_fig_6_10_rule_on_synthetic_records(tmp_path):
    prof = replace(ch06.PROFILES["default"], seeds=(0, 1))
    assert ch06.claim_fig6_10(_e1_record(tmp_path / "a", THESIS_LIKE), prof, "f").verdict == "reproduced"
    jsae_ok = dict(THESIS_LIKE, jsae=(0.95, 0.9))
    c = ch06.claim_fig6_10(_e1_record(tmp_path / "b", jsae_ok), prof, "f")
    assert c.verdict == "partial" and "JSAE does not recover" in c.reason
    nobody = {m: (0.6, 0.3) for m in THESIS_LIKE}            # no positive control: the negative checks do not count
    c = ch06.claim_fig6_10(_e1_record(tmp_path / "c", nobody), prof, "f")
    assert c.verdict == "not_reproduced" and "negative checks not counted" in c.reason
    c = ch06.claim_fig6_10(_e1_record(tmp_path / "d", THESIS_LIKE, spread=0.0), prof, "f")
    assert c.verdict == "inconclusive" and "collapsed" in c.reason
    assert ch06.claim_fig6_10(None, replace(prof, envs=("g6",), rl_envs=("g6",)), "f").verdict == "inconclusive"


def test_fig_6_11_rule_on_synthetic_records(tmp_path):
    prof = replace(ch06.PROFILES["default"], seeds=(0, 1))
    assert ch06.claim_fig6_11(_e1_record(tmp_path / "a", THESIS_LIKE), prof, "f").verdict == "reproduced"
    weak = {"decoder_accuracy": 1.0, "silhouette_actions": 0.8, "silhouette_transitions": 0.3,
            "procrustes_disparity": 0.4}
    c = ch06.claim_fig6_11(_e1_record(tmp_path / "b", THESIS_LIKE, weak), prof, "f")
    assert c.verdict == "partial" and "procrustes_disparity 0.400 <= 0.1" in c.reason


def test_binned_curves_auc_and_best_k():
    lengths = np.array([100.0, 80.0, 10.0, 5.0])
    end = np.array([100, 180, 190, 400])
    got = ch06.binned_curve(lengths, end, 400, bins=4)
    np.testing.assert_allclose(got, [100.0, 45.0, 5.0, 5.0])     # steps 201-300 lie inside the episode ending at 400
    np.testing.assert_allclose(ch06.auc(got[None]), [38.75])
    np.testing.assert_allclose(ch06.binned_curve([7.0], [30], 400, bins=4), [7.0] * 4)   # after the last end: its value
    assert np.isnan(ch06.binned_curve([], [], 400, bins=4)).all()
    spanning = ch06.binned_curve([50.0, 300.0, 10.0], [50, 350, 360], 400, bins=4)
    np.testing.assert_allclose(spanning, [50.0, 300.0, 300.0, 155.0])   # the 300-step episode spans bins 1 and 2
    assert list(ch06.best_k(np.array([3.0, 1.0, 2.0, 5.0]), 2, lower_is_better=True)) == [1, 2]
    assert list(ch06.best_k(np.array([3.0, 1.0, 2.0, 5.0]), 2, lower_is_better=False)) == [3, 0]
    with pytest.raises(ValueError, match="differ in length"):
        ch06.binned_curve(lengths, end[:3], 400)


def test_smoke_policies_train_on_the_stored_representations(tmp_path):
    prof = replace(SMOKE, envs=("g6",), rl_envs=("g6",), rl_seeds=(0, 1))
    store = ResultStore("ch06", "smoke", root=tmp_path)
    srl = store.experiment("representations", {}, seeds=[0])
    for m in ("ours", "mdp_h"):
        u = ch06.SRLUnit(m, "g6", 0, prof)
        srl.add(u.key, *ch06.srl_run(u))
    units = ch06.rl_units(prof, srl)
    assert sorted((u.algo, u.seed) for u in units) == [("dqn_mdph", 0), ("dqn_mdph", 1), ("td3_latent", 0),
                                                       ("td3_latent", 1)]
    assert all(u.params and all(k.startswith("param.") for k in u.params) for u in units)
    assert all(u.params[ch06.NORM_SHIFT].shape == (10,) and (u.params[ch06.NORM_SCALE] > 0).all() for u in units)
    met, curves = ch06.rl_run(units[0])
    assert met["env_steps"] == prof.steps_for("g6") and 0 <= met["test_success"] <= 1
    assert len(curves["episode_length"]) == met["episodes"] == len(curves["episode_end_step"])
    assert met["representation_seed"] == 0 and ch06.representation_seed(SMOKE, 1) == 0
    rmet, _ = ch06.random_run(ch06.RandomUnit("g6", 0, prof))
    assert 0 <= rmet["test_success"] <= 1 and rmet["test_mean_steps"] <= 100


def _rl_records(tmp_path, auc_by: dict[str, dict[str, float]], success: float = 1.0, robust: bool = True):
    """Synthetic E2 records: every seed's training episodes all of length (grids) / reach share (arena) = its AUC."""
    from priorlib.report.store import UnitKey, condition

    store = ResultStore("ch06", "smoke", root=tmp_path)
    rl = store.experiment("policies", {}, seeds=[0, 1, 2, 3])
    rnd = store.experiment("random_policy", {}, seeds=[0])
    for env_name, per_algo in auc_by.items():
        rnd.add(UnitKey(env_name, 0), {"test_success": 0.1})
        for algo, value in per_algo.items():
            for s in range(4):
                v = value + s                                          # seed s is s worse / better
                end = np.arange(1, 51) * 200
                if ch06.is_grid(env_name):
                    curves = {"episode_length": np.full(50, v), "episode_outcome": np.zeros(50, int),
                              "episode_end_step": end}
                else:
                    share = min(1.0, v / 10)
                    outcome = (np.arange(50) >= share * 50).astype(int)   # the first share * 50 episodes reach
                    curves = {"episode_length": np.full(50, 20.0), "episode_outcome": outcome, "episode_end_step": end}
                met = {"test_success": success, "test_mean_steps": 4.5 if robust else 9.0}
                rl.add(UnitKey(condition(algo, env_name), s), met, curves)
    return rl, rnd


E2_PROF = replace(ch06.PROFILES["default"], envs=ch06.ENVS, rl_envs=ch06.ENVS, rl_seeds=(0, 1, 2, 3),
                  rl_steps=tuple((e, 10_000) for e in ch06.ENVS))


def test_fig_6_12_rule_on_synthetic_records(tmp_path):
    grids = {"g6": {"td3_latent": 10, "dqn_mdph": 8}, "g14": {"td3_latent": 12, "dqn_mdph": 20},
             "g5d": {"td3_latent": 6, "dqn_mdph": 7}}
    rl, rnd = _rl_records(tmp_path / "a", grids)
    c = ch06.claim_fig6_12(rl, rnd, E2_PROF, "f")
    assert c.verdict == "reproduced", c.reason
    assert c.ours["auc"]["g14"]["td3_latent"]["best_seeds"] == [0, 1, 2]   # the lowest AUCs (shortest episodes)
    slower = dict(grids, g14={"td3_latent": 25, "dqn_mdph": 20})
    c = ch06.claim_fig6_12(*_rl_records(tmp_path / "b", slower), E2_PROF, "f")
    assert c.verdict == "partial" and "G14 best-3 AUC" in c.reason
    c = ch06.claim_fig6_12(*_rl_records(tmp_path / "c", grids, robust=False), E2_PROF, "f")
    assert c.verdict == "partial" and "0 of TD3's best 3 seeds robust" in c.reason
    c = ch06.claim_fig6_12(*_rl_records(tmp_path / "d", grids, success=0.2), E2_PROF, "f")
    assert c.verdict == "inconclusive" and "random" in c.reason


def test_fig_6_14_rule_on_synthetic_records(tmp_path):
    arenas = {"arena3": {"td3_latent": 6, "dqn_mdph": 3}, "arena8": {"td3_latent": 5, "dqn_mdph": 2}}
    rl, rnd = _rl_records(tmp_path / "a", arenas)
    c = ch06.claim_fig6_14(rl, rnd, E2_PROF, "f")
    assert c.verdict == "reproduced", c.reason
    assert c.ours["auc"]["arena3"]["td3_latent"]["best_seeds"] == [3, 2, 1]   # the highest reach shares
    worse = dict(arenas, arena8={"td3_latent": 2, "dqn_mdph": 5})
    c = ch06.claim_fig6_14(*_rl_records(tmp_path / "b", worse), E2_PROF, "f")
    assert c.verdict == "partial" and "arena8" in c.reason
    c = ch06.claim_fig6_14(None, None, replace(E2_PROF, rl_envs=("g6",)), "f")
    assert c.verdict == "inconclusive" and "arena3, arena8" in c.reason


def test_setup_checks_hold_and_fewer_epochs_are_a_stated_deviation():
    checks = ch06.setup_checks(ch06.PROFILES["default"])
    assert all(checks.values()), [k for k, v in checks.items() if not v]
    assert ch06.claim_setup(ch06.PROFILES["full"]).verdict == "reproduced"
    c = ch06.claim_setup(ch06.PROFILES["default"])
    assert c.verdict == "partial" and "representation epochs g6 25, g14 50" in c.reason
    assert "agents in g6, g14, g5d only" in c.reason


def _arena_record(tmp_path, knn: dict[str, float], spread: dict[str, float], gtc: dict[str, float]):
    from priorlib.report.store import UnitKey, condition

    rec = ResultStore("ch06", "smoke", root=tmp_path).experiment("representations", {}, seeds=[0, 1])
    xy = np.random.default_rng(0).uniform(0, 5, size=(200, 3))
    for m in ch06.METHODS:
        for s in (0, 1):
            met = {"knn_mse_xy": knn[m], "spread": spread.get(m, 1.0), "gtc_pose": gtc.get(m, 0.5),
                   "pc_ranges": [[-1.0, 1.0]] * 3}
            rec.add(UnitKey(condition(m, "arena3"), s), met, {"true_states": xy})
    return rec


def test_fig_6_13_rule_on_synthetic_records(tmp_path):
    prof = replace(ch06.PROFILES["default"], seeds=(0, 1))
    knn = {"ours": 1.0, "mdp_h": 1.5, "jsae_c": 2.0, "d_mdp": 3.0, "jsae": 4.0}
    c = ch06.claim_fig6_13(_arena_record(tmp_path / "a", knn, {"jsae": 0.01}, {"ours": 0.8, "d_mdp": 0.4}), prof, "f")
    assert c.verdict == "reproduced", c.reason
    assert c.ours["thesis_pc_ranges"]["jsae"][0] == [-0.06, 0.08]
    assert 2 * 2 * 25 / 12 * 0.8 < c.ours["knn_mse_chance_m2"] < 2 * 2 * 25 / 12 * 1.2   # 2 Σ var of U(0, 5)²
    c = ch06.claim_fig6_13(_arena_record(tmp_path / "b", knn, {"jsae": 0.5}, {"ours": 0.8, "d_mdp": 0.4}), prof, "f")
    assert c.verdict == "partial" and "JSAE near-collapsed" in c.reason
    swapped = dict(knn, ours=5.0, mdp_h=5.0, jsae_c=5.0)
    c = ch06.claim_fig6_13(_arena_record(tmp_path / "c", swapped, {"jsae": 0.5}, {"ours": 0.3, "d_mdp": 0.4}), prof,
                           "f")
    assert c.verdict == "not_reproduced"
    c = ch06.claim_fig6_13(_arena_record(tmp_path / "d", knn, {"ours": 0.0}, {}), prof, "f")
    assert c.verdict == "inconclusive" and "collapsed" in c.reason
    assert ch06.claim_fig6_13(None, replace(prof, envs=("g6",), rl_envs=("g6",)), "f").verdict == "inconclusive"


def test_only_the_agents_representations_keep_their_parameters_and_missing_ones_are_retrained(tmp_path):
    prof = replace(SMOKE, envs=("g6", "arena3"), rl_envs=("g6",), rl_seeds=(0,), seeds=(0,))
    assert ch06.serves_agents(prof, "ours", "g6") and not ch06.serves_agents(prof, "jsae", "g6")
    assert not ch06.serves_agents(prof, "ours", "arena3")
    _, curves = ch06.srl_run(ch06.SRLUnit("jsae", "g6", 0, prof))
    assert not any(k.startswith("param.") for k in curves) and "state.shift" in curves
    store = ResultStore("ch06", "smoke", root=tmp_path)
    pending = ch06.pending_policy_representations(store, prof)
    assert [str(k) for k in pending] == [str(ch06._e1_key("mdp_h", "g6", 0)), str(ch06._e1_key("ours", "g6", 0))]
    g6 = replace(prof, envs=("g6",))
    srl = ch06.run_srl(store, g6)
    units = ch06.rl_units(g6, srl)
    assert all(ch06.NORM_SHIFT in u.params for u in units)
    published = {k: dict(v) for k, v in srl.units.items()}
    srl.unpublished_path.unlink()                                      # a fresh checkout of the published results
    fresh = store.experiment("representations", srl.parameters, seeds=[0], unpublished=ch06.UNPUBLISHED)
    assert fresh.done(ch06._e1_key("ours", "g6", 0)) and not ch06.has_model(fresh, ch06._e1_key("ours", "g6", 0))
    with pytest.raises(KeyError, match="not stored"):
        ch06.rl_units(g6, fresh)
    again = ch06.run_srl(store, g6)                                    # E2 unfinished: its two models are retrained
    assert all(ch06.NORM_SHIFT in u.params for u in ch06.rl_units(g6, again))
    assert again.units == published                                   # the published metrics stay as they were
    done = store.experiment("policies", ch06.rl_parameters(g6), seeds=[0])
    for u in ch06.rl_unit_specs(g6):
        done.add(u.key, {"test_success": 1.0})
    srl.unpublished_path.unlink()
    assert ch06.pending_policy_representations(store, g6) == []      # every agent finished: nothing to retrain
    ch06.run_srl(store, g6)
    assert not srl.unpublished_path.exists()
