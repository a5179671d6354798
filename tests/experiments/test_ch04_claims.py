"""Chapter 4's claim rules (priorlib.experiments.ch04_claims) on hand-made records: each judge gives the verdict its
rule text promises, a precondition not established gives inconclusive, a condition not run gives not_run."""

from dataclasses import replace

import numpy as np
import pytest

from priorlib.agents.outcomes import OUTCOME_CODES
from priorlib.experiments import ch04, ch04_claims
from priorlib.experiments.contract import ClaimInputs
from priorlib.report import ResultStore
from priorlib.report.store import UnitKey, condition

SMOKE = ch04.PROFILES["smoke"]
CONDS = ("srl_fusion", "srl_camera", "srl_lidar", "srl_original", "true_pose", "end_to_end")


def _prof(conditions=CONDS, **kw):
    return replace(SMOKE, seeds=(0, 1, 2), conditions=conditions, episodes=400, short_conditions=(), single_seed=(),
                   two_seeds=(), **kw)


def _outcomes(first_success: int | None, n: int = 400) -> np.ndarray:
    """Crashes until ``first_success``, successes after (a learner that learns at that episode; None: never)."""
    o = np.full(n, OUTCOME_CODES["crashed"], dtype=np.int64)
    if first_success is not None:
        o[first_success:] = OUTCOME_CODES["reached"]
    return o


def _inputs(tmp_path, learn_at: dict[str, int | None], random_success: float = 0.0, prof=None, **evidence):
    prof = prof or _prof(conditions=tuple(c for c in CONDS if c in learn_at) or ("srl_fusion",))
    store = ResultStore("ch04", "smoke", root=tmp_path)
    rl = store.experiment("rl", {}, seeds=list(prof.seeds))
    for cond, at in learn_at.items():
        for s in prof.seeds:
            rl.add(UnitKey(cond, s), {"srl_updates": [{"episode": e} for e in prof.srl_update_episodes]},
                   {"episode_outcome": _outcomes(None if at is None else at + 10 * s)})
    rnd = store.experiment("random_policy", {}, seeds=list(prof.seeds))
    for s in prof.seeds:
        rnd.add(UnitKey("ch4_env1", s), {"success_ratio": random_success})
    ev = {k: "x" for k in ch04.FIGURE_NAMES} | {"table4.1": "x", "table4.2": "x"} | evidence
    return ClaimInputs(prof, {"rl": rl, "rnd": rnd}, ev)


def _judge(cid, inp):
    return ch04_claims.JUDGES[cid](inp)


# ---- Fig. 4.8 -----------------------------------------------------------------------------------------
def test_fig4_8_reproduced_when_pose_is_fastest_srl_close_and_end_to_end_never_converges(tmp_path):
    claim = _judge("4.fig4.8", _inputs(tmp_path, {"true_pose": 20, "srl_fusion": 60, "end_to_end": None}))
    assert claim.verdict == "reproduced", claim.reason
    roles = {(c["key"], c["role"]) for c in claim.checks}
    assert {("negative.end_to_end_not_converged", "negative"), ("learned.true_pose", "precondition"),
            ("learned.true_pose", "control")} <= roles


def test_fig4_8_inconclusive_when_the_true_pose_does_not_beat_random(tmp_path):
    claim = _judge("4.fig4.8", _inputs(tmp_path, {"true_pose": None, "srl_fusion": 60, "end_to_end": None}))
    assert claim.verdict == "inconclusive" and "learned.true_pose" in claim.reason


def test_fig4_8_an_end_to_end_learner_that_converges_fails_the_negative_part(tmp_path):
    claim = _judge("4.fig4.8", _inputs(tmp_path, {"true_pose": 20, "srl_fusion": 60, "end_to_end": 30}))
    assert claim.verdict == "partial" and "negative.end_to_end_not_converged" in claim.reason


def test_fig4_8_end_to_end_on_one_seed_is_graded_on_its_last_episodes(tmp_path):
    prof = replace(_prof(conditions=("srl_fusion", "true_pose", "end_to_end")), single_seed=("end_to_end",))
    inp = _inputs(tmp_path, {"true_pose": 20, "srl_fusion": 60, "end_to_end": 30}, prof=prof)
    neg = [c for c in _judge("4.fig4.8", inp).checks if c["role"] == "negative"][0]
    assert neg["outcome"] == "fails" and neg["method"].startswith("Wilson") and neg["n"] == [ch04.LAST]


def test_a_random_policy_that_succeeds_raises_the_bar(tmp_path):
    inp = _inputs(tmp_path, {"true_pose": 300, "srl_fusion": 300, "end_to_end": None}, random_success=0.9)
    assert _judge("4.fig4.8", inp).verdict == "inconclusive"


def test_fig4_8_not_run_without_the_true_pose(tmp_path):
    claim = _judge("4.fig4.8", _inputs(tmp_path, {"srl_fusion": 60}))
    assert claim.verdict == "not_run" and "true pose" in claim.reason


# ---- Figs 4.5 / 4.6 / 4.7: orderings need every compared learner to beat random -----------------------------
def test_fig4_5_reproduced_when_fusion_crashes_less_and_learns_first(tmp_path):
    claim = _judge("4.fig4.5", _inputs(tmp_path, {"srl_fusion": 20, "srl_camera": 150, "srl_lidar": 150}))
    assert claim.verdict == "reproduced", claim.reason
    assert {c["key"] for c in claim.checks if c["role"] == "precondition"} == \
        {"learned.srl_fusion", "learned.srl_camera", "learned.srl_lidar"}


def test_fig4_5_inconclusive_when_a_single_sensor_learner_does_not_learn(tmp_path):
    claim = _judge("4.fig4.5", _inputs(tmp_path, {"srl_fusion": 20, "srl_camera": 150, "srl_lidar": None}))
    assert claim.verdict == "inconclusive" and "learned.srl_lidar" in claim.reason


def test_fig4_5_with_one_sensor_missing_is_partial_and_with_both_missing_not_run(tmp_path):
    claim = _judge("4.fig4.5", _inputs(tmp_path / "a", {"srl_fusion": 20, "srl_camera": 150}))
    assert claim.verdict == "partial" and "srl_lidar not run" in claim.reason
    assert _judge("4.fig4.5", _inputs(tmp_path / "b", {"srl_fusion": 20})).verdict == "not_run"


def test_fig4_5_overlapping_seeds_leave_the_ordering_undetermined(tmp_path):
    inp = _inputs(tmp_path, {"srl_fusion": 100, "srl_camera": 100, "srl_lidar": 100})
    claim = _judge("4.fig4.5", inp)
    assert claim.verdict == "not_reproduced" or claim.verdict == "inconclusive"
    crash = [c for c in claim.checks if c["key"] == "crash.fusion_lt_camera"][0]
    assert crash["outcome"] in ("undetermined", "fails") and claim.verdict != "reproduced"


def test_fig4_6_not_run_without_the_original_priors_and_judged_with_them(tmp_path):
    claim = _judge("4.fig4.6", _inputs(tmp_path / "a", {"srl_fusion": 20}))
    assert claim.verdict == "not_run" and "srl_original" in claim.reason
    claim = _judge("4.fig4.6", _inputs(tmp_path / "b", {"srl_fusion": 20, "srl_original": 200}))
    keys = {c["key"]: c["outcome"] for c in claim.checks}
    assert keys["crash.new_lt_original"] == "holds" and "variance.new_lt_original" in keys


def test_crash_spread_is_zero_for_identical_seeds(tmp_path):
    inp = _inputs(tmp_path, {"srl_fusion": 20})
    inp.rl.add(UnitKey("srl_fusion", 1), {}, {"episode_outcome": _outcomes(20)})
    inp.rl.add(UnitKey("srl_fusion", 2), {}, {"episode_outcome": _outcomes(20)})
    np.testing.assert_allclose(ch04_claims.crash_spread(inp.rl, "srl_fusion", (0, 1, 2), 400), 0.0, atol=1e-12)


def test_fig4_7_judges_n100_on_both_crash_ratio_and_speed(tmp_path):
    conds = ("srl_fusion", "srl_dim2", "srl_dim3", "srl_dim100")
    prof = _prof(conditions=conds)
    store = ResultStore("ch04", "smoke", root=tmp_path)
    rl = store.experiment("rl", {}, seeds=list(prof.seeds))
    at = {"srl_fusion": 100, "srl_dim2": 250, "srl_dim3": 250, "srl_dim100": 10}   # n = 100 learns first
    for c, a in at.items():
        for s in prof.seeds:
            o = _outcomes(a + 10 * s)
            if c == "srl_dim100":
                o[200:] = OUTCOME_CODES["crashed"]   # ... and then crashes: a higher crash ratio, not slower
            rl.add(UnitKey(c, s), {}, {"episode_outcome": o})
    rnd = store.experiment("random_policy", {}, seeds=list(prof.seeds))
    for s in prof.seeds:
        rnd.add(UnitKey("ch4_env1", s), {"success_ratio": 0.0})
    claim = _judge("4.fig4.7", ClaimInputs(prof, {"rl": rl, "rnd": rnd}, {"fig4.7": "x"}))
    out = {c["key"]: c["outcome"] for c in claim.checks}
    assert out["crash.dim100_gt_best"] == "holds" and out["speed.dim100_gt_best"] == "fails"
    assert claim.verdict == "partial"           # no OR: "slowed down" is judged on both


# ---- the representation claims ---------------------------------------------------------------------------
def _rep(tmp_path, counts: dict[str, list[int]], variance: float = 1.0):
    prof = _prof()
    store = ResultStore("ch04", "smoke", root=tmp_path)
    rep = store.experiment("representation", {}, seeds=list(prof.seeds))
    for m, per in counts.items():
        for s, k in zip(prof.seeds, per):
            rep.add(UnitKey(condition("pca", m), s), {"uncorrelated_components": k, "total_variance": variance})
    return ClaimInputs(prof, {"rep": rep}, {"table4.1": "x"})


def test_table4_1_reproduced_when_env3_has_one_more_and_the_others_agree(tmp_path):
    counts = {m: [4, 4, 4] for m in ch04.ANALYSIS_MAPS} | {"ch4_env3": [5, 5, 5]}
    assert _judge("4.table4.1", _rep(tmp_path, counts)).verdict == "reproduced"


def test_table4_1_a_map_two_apart_is_not_consistent(tmp_path):
    counts = {m: [4, 4, 4] for m in ch04.ANALYSIS_MAPS} | {"ch4_env3": [5, 5, 5], "ch4_env2": [6, 6, 6]}
    claim = _judge("4.table4.1", _rep(tmp_path, counts))
    out = {c["key"]: c["outcome"] for c in claim.checks}
    assert out["count.consistent.env2"] == "fails" and claim.verdict == "partial"


def test_table4_1_a_collapsed_state_net_is_inconclusive(tmp_path):
    counts = {m: [4, 4, 4] for m in ch04.ANALYSIS_MAPS} | {"ch4_env3": [5, 5, 5]}
    claim = _judge("4.table4.1", _rep(tmp_path, counts, variance=0.0))
    assert claim.verdict == "inconclusive" and "varies.pca/ch4_env1" in claim.reason


def test_within_check_grades_both_bars():
    w = ch04_claims.within_check
    assert w("k", "t", [4, 4, 4], 4, 0.5).outcome == "holds"
    assert w("k", "t", [6, 6, 6], 4, 0.5).outcome == "fails"
    assert w("k", "t", [3, 5, 4], 4, 0.5).outcome == "undetermined"


def test_table4_2_strengths_read_the_thesis_table_as_its_pattern():
    st = ch04_claims.pattern_strengths(ch04.THESIS_TABLE_4_2)
    assert (st["x_pc"], st["distance_pc"]) == ("PC1", "PC2")
    assert st["x"] == pytest.approx(0.86) and st["distance"] == pytest.approx(0.8) and st["pose"] == pytest.approx(0.7)
    assert ch04_claims.pattern_holds(ch04.THESIS_TABLE_4_2)
    same_pc = {"PC1": {"x": 0.9, "y": 0.1, "orientation": 0.1, "distance": 0.8},
               "PC2": {"x": 0.1, "y": 0.6, "orientation": 0.2, "distance": 0.1}}
    assert not ch04_claims.pattern_holds(same_pc) and ch04_claims.pattern_strengths(same_pc)["distance"] == 0.1


# ---- rows that do not depend on a run, and rows that did not run ------------------------------------------
def test_fig4_10_is_a_construction_row_and_every_rule_quotes_its_thesis_lines():
    rules = ch04_claims.CLAIM_RULES
    assert rules["4.fig4.10"].kind == "setup" and "by construction" in rules["4.fig4.10"].rule
    for rule in rules.values():
        assert rule.thesis_lines and f"thesis l. {rule.thesis_lines[0]}" in rule.rule, rule.id
    assert set(ch04_claims.JUDGES) == set(rules) and ch04_claims.RULES_VERSION >= 2
    assert not hasattr(ch04, "CLAIM_RULES") and not hasattr(ch04, "evaluate_claims")


def test_transfer_not_run_without_the_env4_policy(tmp_path):
    claim = _judge("4.transfer", _inputs(tmp_path, {"srl_fusion": 20}))
    assert claim.verdict == "not_run" and "transfer_env4" in claim.reason


def test_transfer_inconclusive_when_the_policy_fails_where_it_trained(tmp_path):
    prof = replace(_prof(conditions=("srl_fusion", "transfer_env4")), single_seed=("transfer_env4",))
    inp = _inputs(tmp_path, {"srl_fusion": 20}, prof=prof)
    runs = lambda reached, dark: {"runs": 10, "reached": reached, "crashed": dark, "crashed_in_dark": dark,  # noqa: E731
                                  "timeout": 10 - reached - dark, "steps": [400] * 10}
    flat = {"lights_on": runs(0, 0), "lights_off_on": runs(0, 0)}
    twin = {"lights_on": runs(10, 0), "lights_off_on": runs(10, 0)}
    inp.rl.add(UnitKey("transfer_env4", 0), {"transfer_2d": flat, "transfer_pybullet": twin, "final_success_ratio": 0})
    claim = _judge("4.transfer", inp)
    assert claim.verdict == "inconclusive" and "transfer.flat_lights_on_reach" in claim.reason
    inp.rl.add(UnitKey("transfer_env4", 0), {"transfer_2d": twin, "transfer_pybullet": twin, "final_success_ratio": 1})
    assert _judge("4.transfer", inp).verdict == "reproduced"    # 10 of 10: the Wilson interval clears a half
    nine = {"lights_on": runs(9, 0), "lights_off_on": runs(8, 2)}
    inp.rl.add(UnitKey("transfer_env4", 0), {"transfer_2d": twin, "transfer_pybullet": nine, "final_success_ratio": 1})
    out = {c["key"]: c["outcome"] for c in _judge("4.transfer", inp).checks}
    assert out["transfer.twin_lights_on_reach"] == "holds" and out["transfer.twin_dark_no_crash"] == "undetermined"


def _transfer_runs(reached, dark=0, n=10):
    return {"runs": n, "reached": reached, "crashed": dark, "crashed_in_dark": dark, "timeout": n - reached - dark,
            "steps": [400] * n}


def test_transfer_from_fusion_pools_the_seeds_that_reach_in_the_2d_world_and_is_at_best_partial(tmp_path):
    prof = _prof(conditions=("srl_fusion",), transfer_from="srl_fusion")
    inp = _inputs(tmp_path, {"srl_fusion": 20}, prof=prof)
    both = lambda k: {"lights_on": _transfer_runs(k), "lights_off_on": _transfer_runs(k)}      # noqa: E731
    for seed, flat, twin in ((0, 10, 9), (1, 0, 0), (2, 10, 10)):        # seed 1's policy does not reach at all
        inp.rl.add(UnitKey("srl_fusion", seed), {"transfer_2d": both(flat), "transfer_pybullet": both(twin),
                                                 "final_success_ratio": 0.9}, {"episode_outcome": _outcomes(20)})
    claim = _judge("4.transfer", inp)
    checks = {c["key"]: c for c in claim.checks}
    assert checks["transfer.flat_lights_on_reach"]["outcome"] == "holds"
    assert "seed 1 fails" in checks["transfer.flat_lights_on_reach"]["text"]
    assert "19 of 20 runs reach" in checks["transfer.twin_lights_on_reach"]["text"]      # seeds 0 and 2 pooled
    assert claim.ours["seeds judged"] == [0, 2] and claim.ours["map"] == "ch4_env1"
    assert claim.verdict == "partial" and "not the Env-4 policy" in claim.reason          # a stated departure
    for seed in (0, 2):                                                   # no seed reaches: nothing to transfer
        inp.rl.add(UnitKey("srl_fusion", seed), {"transfer_2d": both(0), "transfer_pybullet": both(10),
                                                 "final_success_ratio": 0.9}, {"episode_outcome": _outcomes(20)})
    claim = _judge("4.transfer", inp)
    assert claim.verdict == "inconclusive" and [c["role"] for c in claim.checks] == ["precondition"]


def test_setup_checks_hold_and_notice_a_missed_update(tmp_path):
    inp = _inputs(tmp_path, {"srl_fusion": 60})
    checks = ch04_claims.setup_checks(inp.rl, inp.prof)
    assert all(c.holds and c.method.startswith("point: ") for c in checks), [c.key for c in checks if not c.holds]
    inp.rl.add(UnitKey("srl_fusion", 1), {"srl_updates": [{"episode": inp.prof.srl_update_episodes[0]}]},
               {"episode_outcome": _outcomes(60)})
    failed = [c.key for c in ch04_claims.setup_checks(inp.rl, inp.prof) if not c.holds]
    assert failed == ["srl.update_episodes"]
    claim = _judge("4.setup", inp)
    assert claim.kind == "setup" and claim.verdict == "partial" and claim.ours["deviations"]
