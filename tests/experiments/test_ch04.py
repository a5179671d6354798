"""Chapter 4 experiments: profiles, curve bookkeeping, the claim rules on hand-made records, the setup checks."""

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
    assert d.episodes_of("srl_fusion") == 1200 and d.episodes_of("srl_camera") == 600
    assert d.seeds_of("end_to_end") == (0,) and d.seeds_of("srl_fusion") == (0, 1, 2)
    assert d.seeds_of("srl_dim100") == (0, 1) and ch04.dim_seeds(d) == (0, 1)
    assert ch04.make_profile("default", episodes=500).episodes_of("srl_camera") == 500   # never above the main


def test_windowed_ratios_and_episodes_to_a_threshold():
    o = np.array([1, 1, 0, 0, 0, 2])
    np.testing.assert_allclose(ch04.windowed(o, 0, window=2), [0, 0, 0.5, 1, 1, 0.5])
    np.testing.assert_allclose(ch04.windowed(o, 1, window=3), [1, 1, 2 / 3, 1 / 3, 0, 0])
    assert ch04.episodes_to(o, 1.0, window=2) == 4          # episodes 3 and 4 reached
    assert ch04.episodes_to(o, 1.0, window=4) == len(o) + 1  # never four in a row
    assert ch04.episodes_to(np.array([0, 0]), 0.5, window=5) == 3   # a window never filled does not count


def test_table_4_2_pattern():
    good = {"PC1": {"x": 0.86, "y": 0.24, "orientation": 0.18, "distance": -0.14},
            "PC2": {"x": -0.28, "y": 0.68, "orientation": 0.7, "distance": 0.8}}
    assert ch04.pattern_holds(good)
    same_pc = {"PC1": {"x": 0.9, "y": 0.1, "orientation": 0.1, "distance": 0.8},
               "PC2": {"x": 0.1, "y": 0.6, "orientation": 0.2, "distance": 0.1}}
    assert not ch04.pattern_holds(same_pc)
    alone = {"PC1": {"x": 0.9, "y": 0.1, "orientation": 0.1, "distance": 0.1},
             "PC2": {"x": 0.1, "y": 0.3, "orientation": 0.2, "distance": 0.8}}
    assert not ch04.pattern_holds(alone)                    # the distance PC follows neither y nor the orientation


def _prof(**kw) -> Ch04Profile:
    return replace(SMOKE, seeds=(0, 1, 2), conditions=("srl_fusion", "true_pose", "end_to_end"), episodes=400,
                   short_conditions=(), single_seed=(), **kw)


def _outcomes(first_success: int, n: int = 400, rng=None) -> np.ndarray:
    """Crashes until ``first_success``, successes after (a learner that learns at that episode)."""
    o = np.ones(n, dtype=np.int64)
    o[first_success:] = 0
    return o


def _records(tmp_path, learn_at: dict[str, int | None], random_success: float = 0.0):
    store = ResultStore("ch04", "smoke", root=tmp_path)
    prof = _prof()
    rl = store.experiment("rl", {}, seeds=list(prof.seeds))
    for cond, at in learn_at.items():
        for s in prof.seeds:
            o = _outcomes(at + 10 * s if at is not None else 400)
            rl.add(UnitKey(cond, s), {"srl_updates": [{"episode": e} for e in prof.srl_update_episodes]},
                   {"episode_outcome": o})
    rnd = store.experiment("random_policy", {}, seeds=list(prof.seeds))
    for s in prof.seeds:
        rnd.add(UnitKey("ch4_env1", s), {"success_ratio": random_success})
    return prof, rl, rnd


def test_fig4_8_reproduced_when_pose_is_fastest_srl_close_and_end_to_end_fails(tmp_path):
    prof, rl, rnd = _records(tmp_path, {"true_pose": 20, "srl_fusion": 60, "end_to_end": None})
    claim = ch04.claim_fig4_8(rl, rnd, prof, "x")
    assert claim.verdict == "reproduced", claim.reason


def test_fig4_8_inconclusive_when_the_true_pose_does_not_beat_random(tmp_path):
    prof, rl, rnd = _records(tmp_path, {"true_pose": None, "srl_fusion": 60, "end_to_end": None})
    claim = ch04.claim_fig4_8(rl, rnd, prof, "x")
    assert claim.verdict == "inconclusive" and "true_pose learned" in claim.reason


def test_fig4_8_end_to_end_failing_counts_only_when_srl_learned(tmp_path):
    prof, rl, rnd = _records(tmp_path, {"true_pose": 20, "srl_fusion": None, "end_to_end": None})
    claim = ch04.claim_fig4_8(rl, rnd, prof, "x")
    assert "negative checks not counted" in claim.reason and claim.verdict != "reproduced"


def test_fig4_8_not_reproduced_when_end_to_end_learns_as_well(tmp_path):
    prof, rl, rnd = _records(tmp_path, {"true_pose": 20, "srl_fusion": 60, "end_to_end": 30})
    claim = ch04.claim_fig4_8(rl, rnd, prof, "x")
    assert claim.verdict == "partial" and "end-to-end final success" in claim.reason


def test_a_random_policy_that_succeeds_raises_the_bar(tmp_path):
    prof, rl, rnd = _records(tmp_path, {"true_pose": 300, "srl_fusion": 300, "end_to_end": None},
                             random_success=0.9)
    assert ch04.claim_fig4_8(rl, rnd, prof, "x").verdict == "inconclusive"


def test_setup_checks_hold_and_notice_a_missed_update(tmp_path):
    prof, rl, _ = _records(tmp_path, {"srl_fusion": 60})
    checks = ch04.setup_checks(rl, prof)
    assert all(checks.values()), [k for k, v in checks.items() if not v]
    rl.add(UnitKey("srl_fusion", 1), {"srl_updates": [{"episode": prof.srl_update_episodes[0]}]},
           {"episode_outcome": _outcomes(60)})
    assert not all(ch04.setup_checks(rl, prof).values())


def test_heading_error_is_the_absolute_bearing_difference():
    states = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, np.pi / 2], [0.0, 0.0, -3.0]])
    target = np.array([1.0, 0.0])
    np.testing.assert_allclose(ch04.heading_error(states, target), [0.0, np.pi / 2, 3.0])


def test_what_eq_4_6_pays_for_each_ending():
    inc = ch04.reward_incentives(ch04.PROFILES["default"])
    d0 = inc["start distance (m)"]
    assert d0 == pytest.approx(2.6, abs=0.01)               # (0.7, 0.7) to (3.3, 0.7)
    assert inc["stay until the 400-step limit"] == pytest.approx(400 * (1 - np.exp(0.18 * d0)), abs=0.1)
    assert inc["crash at once"] == -50.0
    # 45° of turning at 1.82 rad/s x 0.1 s (5 steps), then 2.3 m at 2.6 cm per step (89 steps)
    assert inc["steps to reach"] == 94
    assert inc["reach along the straight line"] > 0 > inc["crash at once"] > inc["stay until the 400-step limit"]
    # with γ = 1 the discounted returns are the undiscounted ones
    flat = ch04.reward_incentives(ch04.PROFILES["default"], gamma=1.0)
    assert flat["reach, discounted (γ 1.0)"] == pytest.approx(inc["reach along the straight line"], abs=0.1)
    assert flat["stay, discounted (γ 1.0)"] == pytest.approx(inc["stay until the 400-step limit"], abs=0.1)
    # discounting: a constant shaping c for 400 steps pays c (1 − γ^400) / (1 − γ)
    c = 1 - np.exp(0.18 * d0)
    assert inc["stay, discounted (γ 0.99)"] == pytest.approx(c * (1 - 0.99 ** 400) / 0.01, abs=0.1)


def test_env4s_constants_make_crashing_at_once_beat_even_the_straight_line_reach():
    inc = ch04.reward_incentives(ch04.PROFILES["default"], "ch4_env4")
    assert inc["start distance (m)"] == pytest.approx(4.6, abs=0.01)  # (0.7, 0.7) to (5.3, 0.7), facing it
    assert inc["steps to reach"] == 166                                 # 4.3 m at 2.6 cm per step, no turn
    assert inc["stay, discounted (γ 0.99)"] < inc["reach, discounted (γ 0.99)"] < inc["crash at once"]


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
    assert est["core_hours"] == pytest.approx(want)
    assert est["mean_episode_steps"] == {"srl": 200, "pose": 100, "end_to_end": 150}
