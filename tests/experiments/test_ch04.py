"""Chapter 4 experiments: profiles, deviations, curve bookkeeping, the incentives and the cost estimate (the claim
rules on hand-made records: test_ch04_claims.py)."""

from dataclasses import replace

import numpy as np
import pytest

from priorlib.experiments import ch04
from priorlib.experiments.ch04_profile import Ch04Profile
from priorlib.report import ResultStore
from priorlib.report.store import UnitKey

SMOKE = ch04.PROFILES["smoke"]


def test_profiles_refuse_unknown_conditions_and_need_the_main_run():
    with pytest.raises(ValueError, match="unknown chapter-4 condition"):
        replace(SMOKE, conditions=("srl_fusion", "srl_sonar"))
    with pytest.raises(ValueError, match="must include srl_fusion"):
        replace(SMOKE, conditions=("true_pose",))
    with pytest.raises(ValueError, match="srl_update_episodes"):
        replace(SMOKE, srl_update_episodes=(400, 200))
    with pytest.raises(ValueError, match="episodes must be >= 1"):
        ch04.make_profile("smoke", episodes=0)
    d = ch04.PROFILES["default"]
    assert d.episodes_of("srl_fusion") == 1200 and d.episodes_of("srl_camera") == 400
    assert d.seeds_of("end_to_end") == (106,) and d.seeds_of("srl_fusion") == (106, 107, 108)
    assert d.transfer_from == "srl_fusion" and ch04.transfer_seeds(d) == d.seeds and ch04.transfer_map(d) == "ch4_env1"
    assert ch04.PROFILES["full"].transfer_from == "transfer_env4" and ch04.transfer_map(ch04.PROFILES["full"]) == "ch4_env4"
    with pytest.raises(ValueError, match="transfer_from"):
        replace(SMOKE, transfer_from="srl_camera")
    assert "transfer_env4" not in d.conditions and "transfer_env4" in ch04.PROFILES["full"].conditions
    assert not any(c.startswith("srl_dim") for c in d.conditions)        # Fig. 4.7's sweep: full only
    assert ch04.dim_seeds(ch04.PROFILES["full"]) == (0, 1, 2, 3, 4)
    assert ch04.make_profile("default", episodes=300).episodes_of("srl_camera") == 300   # never above the main


def test_windowed_ratios_and_episodes_to_a_threshold():
    o = np.array([1, 1, 0, 0, 0, 2])
    np.testing.assert_allclose(ch04.windowed(o, "reached", window=2), [0, 0, 0.5, 1, 1, 0.5])
    np.testing.assert_allclose(ch04.windowed(o, "crashed", window=3), [1, 1, 2 / 3, 1 / 3, 0, 0])
    assert ch04.episodes_to(o, 1.0, window=2) == 4          # episodes 3 and 4 reached
    assert ch04.episodes_to(o, 1.0, window=4) == len(o) + 1  # never four in a row
    assert ch04.episodes_to(np.array([0, 0]), 0.5, window=5) == 3   # a window never filled does not count


def test_deviations_are_declared_once_and_follow_the_profile():
    from priorlib.experiments.ch04_profile import DEVIATIONS, deviations, deviations_text
    d, full = deviations(ch04.PROFILES["default"]), deviations(ch04.PROFILES["full"])
    assert d[:len(DEVIATIONS)] == DEVIATIONS == full[:len(DEVIATIONS)]
    assert any("0.25 gradient steps per env step" in x for x in d) and not any("gradient steps" in x for x in full)
    assert any("train 400 episodes" in x for x in d) and any("state sizes [10] of the sweep" in x for x in d)
    assert any("not run: transfer_env4" in x for x in d) and not any("not run: transfer" in x for x in full)
    assert deviations_text(ch04.PROFILES["default"]).count("\n* ") == len(d) - 1


def test_heading_error_is_the_absolute_bearing_difference():
    states = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, np.pi / 2], [0.0, 0.0, -3.0]])
    target = np.array([1.0, 0.0])
    np.testing.assert_allclose(ch04.heading_error(states, target), [0.0, np.pi / 2, 3.0])


def test_what_eq_4_6_pays_for_each_ending():
    inc = ch04.reward_incentives(ch04.PROFILES["default"])
    d0 = inc["start distance (m)"]
    assert d0 == pytest.approx(2.6, abs=0.01)               # (0.7, 0.7) to (3.3, 0.7)
    assert inc["stay until the 400-step limit"] == pytest.approx(400 * (1 - np.exp(0.18 * d0)), abs=0.1)
    assert inc["crash at once"] == -200.0
    # 45° of turning at 1.82 rad/s x 0.1 s (5 steps), then 2.3 m at 2.6 cm per step (89 steps)
    assert inc["steps to reach"] == 94
    assert inc["reach along the straight line"] > 0 > inc["crash at once"] > inc["stay until the 400-step limit"]
    assert inc["reach, discounted (γ 0.99)"] > inc["stay, discounted (γ 0.99)"] > inc["crash at once"]
    # with γ = 1 the discounted returns are the undiscounted ones
    flat = ch04.reward_incentives(ch04.PROFILES["default"], gamma=1.0)
    assert flat["reach, discounted (γ 1.0)"] == pytest.approx(inc["reach along the straight line"], abs=0.1)
    assert flat["stay, discounted (γ 1.0)"] == pytest.approx(inc["stay until the 400-step limit"], abs=0.1)
    # discounting: a constant shaping c for 400 steps pays c (1 − γ^400) / (1 − γ)
    c = 1 - np.exp(0.18 * d0)
    assert inc["stay, discounted (γ 0.99)"] == pytest.approx(c * (1 - 0.99 ** 400) / 0.01, abs=0.1)


def test_in_env4_reaching_now_beats_crashing_at_once():
    inc = ch04.reward_incentives(ch04.PROFILES["default"], "ch4_env4")
    assert inc["start distance (m)"] == pytest.approx(4.6, abs=0.01)  # (0.7, 0.7) to (5.3, 0.7), facing it
    assert inc["steps to reach"] == 166                                 # 4.3 m at 2.6 cm per step, no turn
    assert inc["crash at once"] < inc["stay, discounted (γ 0.99)"] < inc["reach, discounted (γ 0.99)"]


def _prof(**kw) -> Ch04Profile:
    return replace(SMOKE, seeds=(0, 1, 2), conditions=("srl_fusion", "true_pose", "end_to_end"), episodes=400,
                   short_conditions=(), single_seed=(), **kw)


def test_full_estimate_scales_measured_episode_lengths_by_the_one_robot_rates(tmp_path):
    prof = _prof()
    store = ResultStore("ch04", "smoke", root=tmp_path)
    rl = store.experiment("rl", {}, seeds=list(prof.seeds))
    for cond, steps in (("srl_fusion", 200), ("true_pose", 100), ("end_to_end", 150)):
        for s in prof.seeds:
            rl.add(UnitKey(cond, s), {"env_steps": steps * 400, "episodes": 400})
    full = replace(ch04.PROFILES["full"], conditions=("srl_fusion", "true_pose", "end_to_end"), seeds=(0, 1))
    est = ch04.full_estimate(rl, prof, full)
    r = ch04.FULL_RATES
    want = 2 * 1200 * (200 / r["srl"] + 100 / r["pose"] + 150 / r["end_to_end"]) / 3600
    beside = 2 * 1200 * (200 / r["srl"] + 100 / r["pose"]) / 3600          # fusion and the pose, learning preset
    assert est["core_hours"] == pytest.approx(want + beside)
    assert ch04.full_estimate(rl, prof, replace(full, dqn_beside=()))["core_hours"] == pytest.approx(want)
    assert est["mean_episode_steps"] == {"srl": 200, "pose": 100, "end_to_end": 150}


@pytest.mark.parametrize("profile", ["default", "full"])
def test_reaching_pays_more_than_staying_and_staying_more_than_crashing_in_every_map(profile):
    prof = ch04.PROFILES[profile]
    assert ch04.incentive_problems(prof) == []
    for m in ch04.ANALYSIS_MAPS:
        r = ch04.reward_incentives(prof, m)
        assert r["reach, discounted (γ 0.99)"] > r["stay, discounted (γ 0.99)"] > r["crash at once"]


def test_the_incentive_check_catches_constants_under_which_crashing_pays(monkeypatch):
    monkeypatch.setitem(ch04.REWARD_DISTANCE, "r_reached", 50.0)       # the spec's ±50: crashing is optimal in Env-4
    monkeypatch.setitem(ch04.REWARD_DISTANCE, "r_crashed", -50.0)
    problems = ch04.incentive_problems(ch04.PROFILES["default"])
    assert "ch4_env4: reaching (-51.6) does not beat crashing at once (-50.0) by 20.0" in problems
    assert any(p.startswith("ch4_env1: staying") for p in problems)


def test_a_profile_without_the_transfer_policy_says_so_in_its_text_and_figure(tmp_path):
    from dataclasses import replace

    import matplotlib.pyplot as plt

    from priorlib.experiments import ch04_figures as figs
    from priorlib.experiments.ch04_profile import TRANSFER_BUDGET
    prof = replace(ch04.PROFILES["smoke"], conditions=("srl_fusion",))
    assert str(ch04.transfer_text(None, prof)).endswith(TRANSFER_BUDGET)     # reads no record
    fig = figs.fig4_11(tmp_path / "f.png", None, prof)
    assert (tmp_path / "f.png").exists() and "not run" in fig.axes[0].get_title()
    plt.close(fig)


def test_full_trains_fusion_and_the_pose_under_the_learning_preset_beside_the_thesis_dqn(tmp_path):
    from dataclasses import replace

    from priorlib.report.store import ResultStore
    full = ch04.PROFILES["full"]
    assert full.dqn == "thesis" and full.dqn_beside == ("learner",) and ch04.PROFILES["default"].dqn_beside == ()
    sub = ch04.beside_profile(full, "learner")
    assert sub.conditions == ("srl_fusion", "true_pose") and sub.seeds_of("srl_fusion") == full.seeds
    thesis = ch04.dqn_config(full, ch04.CONDITION_SPECS["srl_fusion"])
    learner = ch04.dqn_config(sub, ch04.CONDITION_SPECS["srl_fusion"])
    assert thesis.target_update_interval == ch04.DQN_TARGET_UPDATE and thesis.net_arch == (64, 64)
    assert learner.net_arch != thesis.net_arch and learner.target_update_interval != ch04.DQN_TARGET_UPDATE
    with pytest.raises(ValueError, match="unknown DQN settings"):
        replace(full, dqn_beside=("adam",))
    with pytest.raises(ValueError, match="repeat the primary"):
        replace(full, dqn_beside=("thesis",))
    prof = replace(SMOKE, conditions=("srl_fusion", "true_pose"), dqn_beside=("learner",), episodes=3)
    store = ResultStore("ch04", "smoke", root=tmp_path)
    rec = ch04.run_beside(store, prof, "learner")
    assert rec.path.name == "rl_beside_learner.json" and rec.done(UnitKey("true_pose", 0))
    assert 1 <= rec.metrics(UnitKey("srl_fusion", 0))["episodes"] <= 3          # the step cap may end it first
    rl = store.experiment("rl", {}, seeds=[0])
    for c in ("srl_fusion", "true_pose"):
        rl.add(UnitKey(c, 0), rec.metrics(UnitKey(c, 0)))
    text = str(ch04.beside_text(rl, [rec], prof))
    assert "learner" in text and "thesis" in text and text.count("true_pose") == 2
    assert "No other DQN settings" in str(ch04.beside_text(rl, [], SMOKE))


def test_the_fusion_policy_drives_in_its_own_rooms_twin_when_the_profile_transfers_it(tmp_path):
    import matplotlib.pyplot as plt

    from priorlib.experiments import ch04_figures as figs
    prof = replace(SMOKE, conditions=("srl_fusion",), transfer_from="srl_fusion", twin_runs=1)
    spec = ch04.RLUnit("srl_fusion", 0, 2, prof)
    metrics, curves = ch04.rl_run(spec)
    for backend in ("2d", "pybullet"):
        assert {m: metrics[f"transfer_{backend}"][m]["runs"] for m in ch04.TRANSFER_MODES} == \
            {"lights_on": 1, "lights_off_on": 1}
    start = np.asarray(curves["path_pybullet_lights_on"])[0, 0]
    assert np.hypot(*(start - (0.7, 0.7))) < 0.1                         # Env-1's start, not Env-4's
    store = ResultStore("ch04", "smoke", root=tmp_path)
    rl = store.experiment("rl", {}, seeds=[0])
    rl.add(spec.key, metrics, curves)
    assert "srl_fusion policies in ch4_env1" in str(ch04.transfer_text(rl, prof))
    fig = figs.fig4_11(tmp_path / "f.png", rl, prof)
    assert "seed 0 drawn" in fig.axes[0].get_title()
    plt.close(fig)
