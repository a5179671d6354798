"""Chapter 9's claim rules (:mod:`priorlib.experiments.ch09_claims`) on stand-in records: each judge gives the
verdict its rule text promises, a precondition not established gives ``inconclusive``, a condition not run gives
``not_run``; and the notebook's reading quotes only numbers of the published ``claims.json``."""

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from priorlib.agents.outcomes import OUTCOME_CODES
from priorlib.experiments import ch09, ch09_claims
from priorlib.experiments.contract import ClaimInputs
from priorlib.paths import REPO_ROOT
from stored_records import StoredRecord

DONE, CRASH, TIMEOUT = OUTCOME_CODES["map_completed"], OUTCOME_CODES["crashed"], OUTCOME_CODES["timeout"]
SEEDS = (0, 1, 2, 3, 4)
PROF = replace(ch09.PROFILES["default"], seeds=SEEDS)
ONE = replace(ch09.PROFILES["default"], seeds=(0,))


def _run(z, outcome="timeout", steps=500):
    return {"outcome": outcome, "steps": steps, "completeness": z, "path_length": 20 * z, "cap": 500,
            "completeness_at_cap": z, "path_length_at_cap": 20 * z,
            "steps_to_complete": 100 if z >= 0.93 else None, "path_to_complete": 5.0 if z >= 0.93 else None}


def fake_records(final_z, test_z, prof=PROF, frontier_z=0.98, n=400, completes=(), random_z=0.3, lengths=None,
                 actor_ms=0.3, frontier_ms=5.0, actor_calls=1000):
    """final_z: (reward, start) -> the ζ every training episode ends at (each seed a little apart); test_z: reward ->
    the ζ of the random-start agents' test runs (each run a little apart); completes: the (reward, start) agents
    whose every episode completes the map; lengths: (reward, start) -> actions per episode."""
    m, c = {}, {}
    rng = np.random.default_rng(0)
    for seed in prof.seeds:
        for s in prof.starts:
            for r in prof.rewards:
                z = np.full(n, final_z[(r, s)] + 0.004 * seed)
                out = np.full(n, DONE if (r, s) in completes else TIMEOUT)
                base = lengths[(r, s)] if lengths and (r, s) in lengths else np.full(n, 300.0)
                length = np.asarray(base, dtype=float) * (1 + 0.01 * seed)
                runs = prof.test_starts * prof.test_runs_of(s)
                m[(f"{r}/{s}", seed)] = {
                    "episodes": n, "decision": {"median_ms": actor_ms, "mean_ms": actor_ms,
                                                "calls": actor_calls if runs else 0},
                    "test": {mp: [_run(float(np.clip(test_z[r] + 0.01 * rng.standard_normal(), 0, 1)))
                                  for _ in range(runs)] for mp in prof.test_maps} if runs else {}}
                c[(f"{r}/{s}", seed)] = {"episode_completeness": z, "episode_outcome": out, "episode_length": length}
    base_m, base_c = {}, {}
    for mp in prof.test_maps:
        base_m[(f"frontier/{mp}", 0)] = {
            "test": [_run(float(np.clip(frontier_z + 0.003 * rng.standard_normal(), 0, 1)), "complete", 1500)
                     for _ in range(12)],
            "decision": {"median_ms": frontier_ms, "mean_ms": frontier_ms, "calls": 3000}}
    for s in prof.starts:
        for seed in prof.seeds:
            base_c[(f"random/{s}", seed)] = {"episode_completeness": random_z + 0.01 * rng.standard_normal(40)}
    return StoredRecord(m, c), StoredRecord(base_m, base_c)


def judge(cid, rl, base, prof=PROF):
    inp = ClaimInputs(prof, {"rl": rl, "base": base}, {"fig9.4": "f", "table9.2": "t", "cost": "c"})
    return ch09_claims.JUDGES[cid](inp)


def outcomes(claim):
    return {c["key"]: c["outcome"] for c in claim.checks}


def _z(fixed, random):
    return {**{(r, "fixed"): v for r, v in fixed.items()}, **{(r, "random"): v for r, v in random.items()}}


THESIS_Z = _z({"sparse": 0.4, "oracle": 0.6, "infogain": 0.7, "curiosity": 0.95},
              {"sparse": 0.4, "oracle": 0.9, "infogain": 0.92, "curiosity": 0.93})
THESIS_TEST = {"sparse": 0.5, "oracle": 0.65, "infogain": 0.9, "curiosity": 0.97}
COMPLETES = {(r, s) for r in ("oracle", "infogain", "curiosity") for s in ("fixed", "random")}
# actions: curiosity the fewest from the fixed start, falling fastest from random starts
LENGTHS = {**{(r, "fixed"): np.full(400, v) for r, v in (("sparse", 450), ("oracle", 300), ("infogain", 280),
                                                          ("curiosity", 150))},
           **{(r, "random"): np.linspace(450, 450 - d, 400) for r, d in (("sparse", 0), ("oracle", 100),
                                                                         ("infogain", 150), ("curiosity", 300))}}


def test_the_claims_module_keeps_the_contract_and_the_chapter_module_holds_no_rule():
    assert not hasattr(ch09, "CLAIM_RULES") and not hasattr(ch09, "evaluate_claims")
    assert ch09_claims.RULES_VERSION == 2 and set(ch09_claims.JUDGES) == set(ch09_claims.CLAIM_RULES)
    assert ch09_claims.CLAIM_RULES["9.cost"].kind == "setup"
    for rule in ch09_claims.CLAIM_RULES.values():
        assert rule.thesis_lines and all(f"l. {n}" in rule.rule or f"{n}" in rule.rule for n in rule.thesis_lines[:1])
    assert len(Path(ch09.__file__).read_text().splitlines()) < 700


# ---- 9.fig9.4 ---------------------------------------------------------------------------------------------------
def test_fig_9_4_reproduces_on_the_thesis_curves_over_five_seeds():
    rl, base = fake_records(THESIS_Z, THESIS_TEST, completes=COMPLETES, lengths=LENGTHS)
    claim = judge("9.fig9.4", rl, base)
    got = outcomes(claim)
    assert claim.verdict == "reproduced", (claim.reason, got)
    for key in ("fixed.zeta.curiosity_gt_sparse", "fixed.actions.curiosity_lt_oracle", "fixed.converges.curiosity",
                "random.zeta.oracle_comparable", "random.action_slope.curiosity_lt_infogain",
                "random.sparse_not_converged", "random.control_completes", "learned.fixed.best"):
        assert got[key] == "holds", key


def test_fig_9_4_fails_where_curiosity_maps_least_from_the_fixed_start():
    low = {**THESIS_Z, ("curiosity", "fixed"): 0.5}
    rl, base = fake_records(low, THESIS_TEST, completes=COMPLETES, lengths=LENGTHS)
    claim = judge("9.fig9.4", rl, base)
    got = outcomes(claim)
    assert got["fixed.zeta.curiosity_gt_oracle"] == "fails" and got["fixed.zeta.curiosity_gt_infogain"] == "fails"
    assert claim.verdict == "partial" and "fixed.zeta.curiosity_gt_infogain" in claim.reason


def test_fig_9_4_is_inconclusive_when_no_agent_maps_more_than_the_random_policy():
    flat = {k: 0.32 for k in THESIS_Z}
    rl, base = fake_records(flat, THESIS_TEST)
    claim = judge("9.fig9.4", rl, base)
    assert claim.verdict == "inconclusive" and "precondition not established" in claim.reason
    assert "learned.fixed.best" in claim.reason


def test_fig_9_4_on_one_seed_leaves_every_ordering_undetermined():
    rl, base = fake_records(THESIS_Z, THESIS_TEST, prof=ONE, completes=COMPLETES, lengths=LENGTHS)
    claim = judge("9.fig9.4", rl, base, prof=ONE)
    assert claim.verdict == "inconclusive"
    assert outcomes(claim)["fixed.zeta.curiosity_gt_sparse"] == "undetermined"


def test_a_start_mode_that_taught_nothing_leaves_its_checks_untested():
    z = {**THESIS_Z, **{(r, "fixed"): 0.31 for r in ch09.REWARDS}}
    rl, base = fake_records(z, THESIS_TEST, completes={k for k in COMPLETES if k[1] == "random"}, lengths=LENGTHS)
    claim = judge("9.fig9.4", rl, base)
    assert "fixed-start checks: the precondition is not established" in claim.reason
    assert not any(k.startswith("fixed.") for k in outcomes(claim))
    assert claim.verdict == "partial"                      # the random-start checks hold, the fixed-start untested


def test_curiosity_that_does_not_complete_fails_the_actions_check_instead_of_leaving_it_untested():
    rl, base = fake_records(THESIS_Z, THESIS_TEST, completes=COMPLETES - {("curiosity", "fixed")}, lengths=LENGTHS)
    got = outcomes(judge("9.fig9.4", rl, base))
    assert got["fixed.completes.curiosity"] == "fails" and "fixed.actions.curiosity_lt_oracle" not in got


def test_the_sparse_negative_needs_400_episodes_and_a_positive_control():
    rl, base = fake_records(THESIS_Z, THESIS_TEST, n=250, completes=COMPLETES, lengths={
        k: v[:250] for k, v in LENGTHS.items()})
    claim = judge("9.fig9.4", rl, base)
    assert "sparse does not converge in 400 episodes" in claim.reason and claim.verdict == "partial"
    rl, base = fake_records(THESIS_Z, THESIS_TEST, lengths=LENGTHS)        # nobody completes: no control
    claim = judge("9.fig9.4", rl, base)
    assert "random.sparse_not_converged" not in {c["key"] for c in claim.checks if c["role"] == "check"}


def test_the_first_completion_and_the_action_slopes_per_seed():
    rl, _ = fake_records(THESIS_Z, THESIS_TEST, prof=ONE)
    rl._c[("curiosity/fixed", 0)]["episode_outcome"] = np.array([TIMEOUT] * 30 + [DONE] * 20)
    rl._c[("curiosity/fixed", 0)]["episode_length"] = np.arange(50, 0, -1, dtype=float)
    # windows of 10: the rate first reaches 0.8 in the window ending at episode 38 (8 of episodes 29-38 done)
    assert ch09_claims.first_completion(rl, ONE, "curiosity", "fixed") == [38]
    assert ch09_claims.first_completion(rl, ONE, "sparse", "fixed") == [None]
    assert ch09_claims.action_slopes(rl, ONE, "curiosity", "fixed") == pytest.approx([-1.0])


# ---- 9.table9.2 -------------------------------------------------------------------------------------------------
def test_table_9_2_reproduces_on_the_thesis_ordering_and_breaks_without_it():
    rl, base = fake_records(THESIS_Z, THESIS_TEST)
    claim = judge("9.table9.2", rl, base)
    assert claim.verdict == "reproduced", claim.reason
    rl, base = fake_records(THESIS_Z, {"sparse": 0.5, "oracle": 0.95, "infogain": 0.9, "curiosity": 0.7})
    claim = judge("9.table9.2", rl, base)
    got = outcomes(claim)
    assert got["env2.curiosity_near_frontier"] == "fails" and got["env2.sparse_lt_oracle"] == "holds"
    assert claim.verdict == "partial"


def test_table_9_2_judges_a_curiosity_agent_that_learned_nothing_instead_of_calling_it_inconclusive():
    flat = {k: 0.32 for k in THESIS_Z}
    rl, base = fake_records(flat, {"sparse": 0.8, "oracle": 0.55, "infogain": 0.7, "curiosity": 0.35})
    claim = judge("9.table9.2", rl, base)
    assert claim.verdict in ("partial", "not_reproduced") and outcomes(claim)["env3.curiosity_near_frontier"] == "fails"


def test_table_9_2_is_inconclusive_when_the_frontier_never_completes_and_not_run_without_random_starts():
    rl, base = fake_records(THESIS_Z, THESIS_TEST, frontier_z=0.6)
    claim = judge("9.table9.2", rl, base)
    assert claim.verdict == "inconclusive" and "env2.frontier_completes" in claim.reason
    fixed_only = replace(PROF, starts=("fixed",), fixed_test_runs=1)
    rl, base = fake_records(THESIS_Z, THESIS_TEST, prof=fixed_only)
    assert judge("9.table9.2", rl, base, prof=fixed_only).verdict == "not_run"


def test_table_9_2_counts_its_power_in_test_runs():
    rl, base = fake_records(THESIS_Z, {"sparse": 0.5, "oracle": 0.5, "infogain": 0.9, "curiosity": 0.97})
    undecided = [c for c in judge("9.table9.2", rl, base).checks if c["outcome"] == "undetermined"]
    assert undecided and all(c["unit"] == "test runs" for c in undecided)


# ---- 9.cost and 9.setup -----------------------------------------------------------------------------------------
def test_the_cost_row_is_a_setup_row_comparing_median_decisions():
    rl, base = fake_records(THESIS_Z, THESIS_TEST, prof=ONE)
    claim = judge("9.cost", rl, base, prof=ONE)
    assert claim.kind == "setup" and claim.verdict == "reproduced"
    rl, base = fake_records(THESIS_Z, THESIS_TEST, prof=ONE, actor_ms=8.0)
    assert judge("9.cost", rl, base, prof=ONE).verdict == "not_reproduced"
    rl, base = fake_records(THESIS_Z, THESIS_TEST, prof=ONE, actor_calls=50)
    assert judge("9.cost", rl, base, prof=ONE).verdict == "inconclusive"
    fixed_only = replace(ONE, starts=("fixed",))                      # fixed-start agents are not tested at default
    rl, base = fake_records(THESIS_Z, THESIS_TEST, prof=fixed_only)
    assert judge("9.cost", rl, base, prof=fixed_only).verdict == "not_run"


def test_every_setup_check_holds_at_default_and_the_deviations_are_its_untested_parts():
    prof = ch09.PROFILES["default"]
    checks = ch09_claims.setup_checks(prof)
    assert all(c.holds for c in checks), [c.key for c in checks if not c.holds]
    claim = judge("9.setup", None, None, prof=prof)
    assert claim.verdict == "partial" and all(d in claim.reason for d in ch09.deviations(prof))


# ---- the notebook's reading against the published claims --------------------------------------------------------
def test_the_notebook_s_reading_quotes_only_numbers_of_the_published_claims():
    from priorlib.report.reading import reading_cells, unmatched_numbers

    doc = json.loads((REPO_ROOT / "data/results/ch09/default/claims.json").read_text())
    cells = reading_cells(REPO_ROOT / "notebooks/ch09_curiosity_exploration.ipynb")
    assert cells
    assert unmatched_numbers("\n".join(cells), doc) == []
