"""Chapter 5's claim rules (rules version 3) on stand-in records: each judge gives the verdict its rule text
promises, a precondition not established gives inconclusive, a condition not run gives not_run, and every check is
graded."""

import json
import re
from dataclasses import replace

import numpy as np
import pytest

from priorlib.experiments import ch05, ch05_claims
from priorlib.experiments.ch05_profile import deviations, deviations_for
from priorlib.experiments.contract import ClaimInputs
from priorlib.report.checks import compare_check
from priorlib.report.claims import UNGRADED
from priorlib.report.store import UnitKey, condition
from tests.experiments.stored_records import StoredRecord

#: the default profile on the seeds the stand-in records use
DEFAULT = replace(ch05.PROFILES["default"], seeds=(0, 1, 2), rl_seeds=(0, 1))
FULL = ch05.PROFILES["full"]
EVIDENCE = {k: k for k in ("table5.1", "fig5.6", "fig5.7", "transfer")}
NOISE = (-0.01, 0.0, 0.01)


def _inputs(prof, **records):
    return ClaimInputs(prof, records, EVIDENCE)


def _graded(claim):
    """Every check of a judged claim carries an outcome and a method, none is an ungraded legacy check."""
    assert claim.checks or claim.verdict == "not_run"
    for c in claim.checks:
        assert c["outcome"] in ("holds", "fails", "undetermined") and not c["method"].startswith(UNGRADED)
    return claim


# ---- 5.table5.1 --------------------------------------------------------------------------------------------
def _table(values, variance=1.0, seeds=(0, 1, 2)):
    return StoredRecord({(m, s): {"gtc_xy": g + NOISE[i], "knn_mse_xy": k, "lre_xy": lr + NOISE[i], "gtc_pose": g,
                                  "total_variance": variance}
                         for m, (g, k, lr) in values.items() for i, s in enumerate(seeds)})


BEST = {"ours": (0.8, 0.30, 0.10), "priors63": (0.6, 0.20, 0.20), "priors12": (0.7, 0.40, 0.15),
        "ae": (0.5, 0.25, 0.30)}


def _table_claim(values, **kw):
    return _graded(ch05_claims.judge_table5_1(_inputs(DEFAULT, table=_table(values, **kw))))


def test_table_5_1_both_parts_hold_but_83_is_untested():
    c = _table_claim(BEST)
    assert c.verdict == "partial" and "[83]" in c.reason and "failed" not in c.reason
    assert c.ours["KNN order (best first)"] == ["priors63", "ae", "ours", "priors12"]
    assert {k["key"] for k in c.checks if k["role"] == "check"} == {"gtc.ours_highest", "lre.ours_lowest"}
    assert c.thesis_lines == [6931, 6933] and "thesis l. 6931" in c.rule


def test_table_5_1_one_baseline_above_ours_fails_that_part():
    c = _table_claim(dict(BEST, priors12=(0.7, 0.40, 0.05)))        # [12]'s LRE below ours: (b) fails, (a) holds
    assert c.verdict == "partial" and "failed: lre.ours_lowest" in c.reason
    c = _table_claim(dict(BEST, ae=(0.9, 0.25, 0.01)))              # the AE best on both: nothing holds
    assert c.verdict == "not_reproduced"
    assert c.ours["comparisons"]["gtc.ours_gt_priors63"]["outcome"] == "holds"     # every comparison is kept


def test_table_5_1_an_unseparated_difference_is_undetermined_with_the_seeds_it_needs():
    c = _table_claim(dict(BEST, priors12=(0.795, 0.40, 0.15)))      # GTC 0.8 vs 0.795, spread 0.01
    assert c.verdict == "inconclusive" and "undetermined: gtc.ours_highest" in c.reason and "seeds" in c.reason


def test_table_5_1_a_collapsed_representation_leaves_it_inconclusive():
    c = _table_claim(BEST, variance=0.0)
    assert c.verdict == "inconclusive" and "varies." in c.reason


def test_every_baseline_fails_on_one_failure_and_holds_only_when_all_hold():
    hi, lo, mid = [0.8, 0.81, 0.82], [0.5, 0.51, 0.52], [0.79, 0.8, 0.83]
    held = compare_check("a_gt_x", "x", hi, lo)
    failed = compare_check("a_gt_y", "y", lo, hi)
    open_ = compare_check("a_gt_z", "z", hi, mid)
    assert ch05_claims.every_baseline("k", "w", [held, held]).outcome == "holds"
    assert ch05_claims.every_baseline("k", "w", [held, open_, failed]).outcome == "fails"
    one = ch05_claims.every_baseline("k", "w", [held, open_])
    assert one.outcome == "undetermined" and one.key == "k" and one.seeds_needed == open_.seeds_needed


# ---- 5.fig5.6 ----------------------------------------------------------------------------------------------
def _rl(final, test, random_success=0.0, maps=("ch4_env1",), seeds=(0, 1)):
    whole = {"completed": [True] * 5, "targets": 5, "reached": [5] * 5, "outcomes": []}     # Env-1's sequence
    rl = StoredRecord({(condition(a, m), s): {"final_success_ratio": final[a] + 0.02 * i,
                                               "test_success": test[a] + 0.02 * i, "sequence": whole}
                       for a in final for m in maps for i, s in enumerate(seeds)})
    rnd = StoredRecord({(m, s): {"test_success": random_success} for m in maps for s in seeds})
    return rl, rnd


# rules version 3 judges the greedy test; the final training success (exploration noise included) is reported only
TEST = {"ours": 0.8, "priors63": 0.5, "priors12": 0.6, "ae": 0.4, "true_pose": 0.82}
FINAL = {"ours": 0.7, "priors63": 0.9, "priors12": 0.9, "ae": 0.9, "true_pose": 0.8}


def _fig56(final, test, **kw):
    rl, rnd = _rl(final, test, **kw)
    return _graded(ch05_claims.judge_fig5_6(_inputs(replace(DEFAULT, rl_seeds=(0, 1)), rl=rl, rnd=rnd)))


def test_fig_5_6_ours_above_every_baseline_and_near_the_pose_is_partial_with_env_2_3_untested():
    c = _fig56(FINAL, TEST)
    assert c.verdict == "partial" and "Env-2, Env-3 not run" in c.reason and "failed" not in c.reason
    pre = [k for k in c.checks if k["role"] == "precondition"]
    assert {k["key"] for k in pre} == {f"learned.{a}.ch4_env1" for a in ch05.RL_AGENTS}    # every compared agent
    assert all(k["outcome"] == "holds" for k in pre)


def test_fig_5_6_one_baseline_above_ours_fails_the_map():
    c = _fig56(FINAL, dict(TEST, priors12=0.9))
    assert c.verdict == "partial" and "failed: ch4_env1.ours_above_baselines" in c.reason   # the pose part holds
    c = _fig56(FINAL, dict(TEST, priors12=0.9, true_pose=0.95))
    assert c.verdict == "not_reproduced"
    assert "greedy test success ours 0.81" in c.checks[-1]["text"]


def test_fig_5_6_is_inconclusive_unless_every_compared_agent_learned():
    c = _fig56(FINAL, TEST, random_success=0.5)                      # 0.6 does not beat 0.5 + 0.2
    assert c.verdict == "inconclusive" and "precondition not established: learned." in c.reason
    c = _fig56(FINAL, dict(TEST, priors63=0.1))                      # one baseline learned nothing
    assert c.verdict == "inconclusive" and "learned.priors63.ch4_env1" in c.reason


# ---- 5.fig5.7 ----------------------------------------------------------------------------------------------
def _seq(completed, test_success=0.7, maps=ch05.SEQUENCE_MAPS, seeds=(0,)):
    """``completed``: map -> whole sequences of 5 attempts (per seed: a list), 5 where not given."""
    def done(m, i):
        c = completed.get(m, 5)
        return c[i] if isinstance(c, list) else c
    rl = StoredRecord({(condition("ours", m), s): {
        "test_success": test_success,
        "sequence": {"completed": [True] * done(m, i) + [False] * (5 - done(m, i)), "targets": 5,
                     "reached": [5] * done(m, i) + [1] * (5 - done(m, i)), "outcomes": []}}
        for m in maps for i, s in enumerate(seeds)})
    rnd = StoredRecord({(m, s): {"test_success": 0.0} for m in maps for s in seeds})
    return rl, rnd


SEQ_PROF = replace(DEFAULT, rl_seeds=(0,), sequence_maps=ch05.THESIS_SEQUENCE_MAPS)


def _fig57(completed, prof=SEQ_PROF, **kw):
    rl, rnd = _seq(completed, seeds=prof.rl_seeds, **kw)
    return _graded(ch05_claims.judge_fig5_7(_inputs(prof, rl=rl, rnd=rnd)))


def test_fig_5_7_reads_not_run_where_no_sequence_map_was_trained():
    c = _fig57({}, prof=replace(DEFAULT, rl_seeds=(0,), rl_agents=("true_pose",)))    # ours trains nowhere
    assert c.verdict == "not_run" and "Fig. 5.7 is not run" in c.reason and c.checks == []


def test_fig_5_7_at_default_is_judged_in_env_1_and_at_best_partial():
    prof = replace(DEFAULT, rl_seeds=(0, 1, 2))
    c = _fig57({"ch4_env1": 5}, prof=prof, maps=("ch4_env1",))      # 15 of 15 attempts over three seeds
    assert c.verdict == "partial" and "not the thesis's Env-2 and Env-3" in c.reason
    main = [k for k in c.checks if k["role"] == "check"]
    assert [k["key"] for k in main] == ["ch4_env1.sequence_completed"] and main[0]["outcome"] == "holds"
    assert "15 of 15" in main[0]["text"]
    c = _fig57({"ch4_env1": [2, 0, 0]}, prof=prof, maps=("ch4_env1",))   # pooled: 2 of 15 fails against 0.5
    main = [k for k in c.checks if k["role"] == "check"]
    assert main[0]["outcome"] == "fails" and "2/5, 0/5, 0/5" in main[0]["text"]


def test_fig_5_7_graded_on_the_share_of_whole_sequences():
    assert _fig57({"ch4_env2": 5, "ch4_env3": 5}).verdict == "reproduced"
    c = _fig57({"ch4_env2": 5, "ch4_env3": 4})                       # 4 of 5: Wilson [0.38, 0.96] straddles 0.5
    assert c.verdict == "inconclusive" and "undetermined: ch4_env3.sequence_completed" in c.reason
    assert "attempts" in c.reason
    assert _fig57({"ch4_env2": 5, "ch4_env3": 0}).verdict == "partial"
    assert _fig57({"ch4_env1": 0, "ch4_env2": 0, "ch4_env3": 0}).verdict == "not_reproduced"


def test_fig_5_7_is_inconclusive_when_the_sequence_policy_did_not_learn_its_map():
    c = _fig57({"ch4_env2": 5, "ch4_env3": 5}, test_success=0.1)    # 5 of 50 test pairs vs random 0 + 0.2
    assert c.verdict == "inconclusive" and "learned.ours.ch4_env2" in c.reason


def test_fig_5_7_with_one_thesis_map_run_is_at_best_partial():
    prof = replace(SEQ_PROF, sequence_maps=("ch4_env2",))
    c = _fig57({"ch4_env2": 5}, prof=prof, maps=("ch4_env1", "ch4_env2"))
    assert c.verdict == "partial" and "Env-3: not run" in c.reason


# ---- 5.transfer --------------------------------------------------------------------------------------------
def _transfer(counts, map_name=ch05.TRANSFER_MAP, test_success=0.8):
    """``counts``: mode -> (reached, crashed) of 20 episodes; the rest time out."""
    tr = {k: {"runs": 20, "reached": r, "crashed": c, "timeout": 20 - r - c} for k, (r, c) in counts.items()}
    rl = StoredRecord({(condition("ours", map_name), 0): {"transfer": tr, "test_success": test_success}})
    return rl, StoredRecord({(map_name, 0): {"test_success": 0.1}})


ROBUST = {"2d/nominal": (18, 0), "2d/lights": (18, 0), "pybullet/nominal": (18, 0), "pybullet/lights": (18, 0),
          "pybullet/obstacle": (18, 0)}
ENV4 = replace(DEFAULT, rl_seeds=(0,), transfer_map=ch05.TRANSFER_MAP)


def _transfer_claim(counts, prof=ENV4, **kw):
    rl, rnd = _transfer(counts, map_name=prof.transfer_map, **kw)
    return _graded(ch05_claims.judge_transfer(_inputs(prof, rl=rl, rnd=rnd)))


def test_transfer_robust_to_both_disturbances_is_reproduced():
    c = _transfer_claim(ROBUST)
    assert c.verdict == "reproduced", c.reason
    assert {k["key"] for k in c.checks if k["role"] == "check"} == {
        "transfer.nominal", "transfer.lights.success", "transfer.lights.crashes", "transfer.obstacle.success",
        "transfer.obstacle.crashes"}


def test_transfer_crashes_under_the_obstacle_fail_even_when_successes_pass():
    # the published default's numbers: 1 crash nominal, 9 of 20 with the box, successes within 70 % of nominal
    c = _transfer_claim(dict(ROBUST, **{"pybullet/nominal": (13, 1), "pybullet/obstacle": (10, 9)}))
    assert c.verdict == "partial" and "failed: transfer.obstacle.crashes" in c.reason


def test_transfer_preconditions_and_not_run():
    assert _transfer_claim(ROBUST, test_success=0.2).verdict == "inconclusive"     # 10 of 50 vs 0.1 + 0.2
    c = _transfer_claim(ROBUST, prof=replace(ENV4, transfer=False))
    assert c.verdict == "not_run" and "not run" in c.reason
    env1 = replace(ENV4, transfer_map="ch4_env1")                    # the default's room: at best partial
    c = _transfer_claim(ROBUST, prof=env1)
    assert c.verdict == "partial" and "Env-4" in c.reason


# ---- 5.setup and the deviations ------------------------------------------------------------------------------
def test_setup_checks_hold_and_are_point_checks_of_deterministic_computations():
    checks = ch05_claims.setup_checks(DEFAULT)
    assert all(c.holds for c in checks), [c.key for c in checks if not c.holds]
    assert all(c.method.startswith("point: a deterministic computation") for c in checks)
    assert _graded(ch05_claims.judge_setup(_inputs(FULL))).verdict == "reproduced"
    c = ch05_claims.judge_setup(_inputs(DEFAULT))
    assert c.verdict == "partial" and "128-128" in c.reason and "Table 8.1" in c.reason and "AE 100" in c.reason


def test_the_deviations_are_stated_once_and_name_the_claims_they_leave_untested():
    full = deviations(FULL)
    assert not [d for d in full if "5.setup" in d.claims] and any("[83]" in d.text for d in full)
    assert deviations_for(DEFAULT, "5.fig5.7") and deviations_for(DEFAULT, "5.transfer")
    assert not deviations_for(FULL, "5.fig5.7") and not deviations_for(FULL, "5.transfer")
    rules = set(ch05_claims.CLAIM_RULES)
    assert all(set(d.claims) <= rules for p in ch05.PROFILES.values() for d in deviations(p))
    assert "8.1" in ch05.deviations_text(DEFAULT)


def test_every_rule_quotes_its_thesis_lines_and_every_result_rule_a_precondition():
    from priorlib.paths import REPO_ROOT

    thesis = REPO_ROOT.parent / "shared" / "thesis" / "thesis.txt"       # beside the checkout, where it is
    for rule in ch05_claims.CLAIM_RULES.values():
        assert rule.thesis_lines and f"thesis l. {rule.thesis_lines[0]}" in rule.rule
        assert rule.kind == "setup" or rule.precondition
    if thesis.exists():
        lines = thesis.read_text().splitlines()
        assert "highest mean GTC" in lines[6931 - 1] and "without collision" in lines[7002 - 1]


def test_the_notebook_reading_quotes_only_numbers_of_the_published_claims():
    from priorlib.paths import REPO_ROOT
    from priorlib.report.reading import reading_cells, unmatched_numbers

    doc = json.loads((REPO_ROOT / "data/results/ch05/default/claims.json").read_text())
    text = "\n".join(reading_cells(REPO_ROOT / "notebooks/ch05_continuous_priors.ipynb"))
    assert "Reading the results" in text
    assert unmatched_numbers(text, doc) == []
    assert {c["id"] for c in doc["claims"]} == set(ch05_claims.CLAIM_RULES)
    assert not [k for c in doc["claims"] for k in c["checks"] if k["method"].startswith(UNGRADED)]


def test_evaluate_writes_every_claim_through_the_store(tmp_path):
    from priorlib.experiments.contract import evaluate
    from priorlib.report import ResultStore

    store = ResultStore("ch05", "smoke", root=tmp_path)
    rl, rnd = _rl(FINAL, TEST)
    prof = replace(DEFAULT, rl_seeds=(0, 1), transfer=False)
    claims = evaluate(ch05_claims, store, prof, EVIDENCE, table=_table(BEST), rl=rl, rnd=rnd)
    assert [c.id for c in claims] == list(ch05_claims.CLAIM_RULES)
    assert {c.id: c.verdict for c in claims}["5.fig5.7"] == "partial"        # Env-1's sequence; Env-2 / 3 untested
    doc = json.loads((tmp_path / "ch05" / "smoke" / "claims.json").read_text())
    assert all(c["rules_version"] == ch05_claims.RULES_VERSION == 3 for c in doc["claims"])


@pytest.mark.parametrize("key", ["5.table5.1", "5.fig5.6", "5.transfer"])
def test_check_keys_hold_no_measured_numbers(key):
    judged = {"5.table5.1": lambda: _table_claim(BEST), "5.fig5.6": lambda: _fig56(FINAL, TEST),
              "5.transfer": lambda: _transfer_claim(ROBUST)}[key]()
    for c in judged.checks:                          # map and method names only: no number measured by the run
        assert not re.search(r"\d", re.sub(r"ch4_env\d|priors(63|12)", "", c["key"])), c["key"]
