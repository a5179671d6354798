"""Chapter 6: profiles, environments, smoke representation and agent units, the stored models and the E2 curves (the
claim rules: test_ch06_claims.py)."""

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
