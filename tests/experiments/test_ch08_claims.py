"""Chapter 8's claim rules on stand-in records: each judge gives the verdict its rule text promises, a precondition
not established gives inconclusive, a condition not run gives not_run; the chapter's deviations are declared once;
the notebook's reading quotes only numbers of the published claims.json."""

from __future__ import annotations

import inspect
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from priorlib.agents.outcomes import OUTCOME_CODES
from priorlib.experiments import ch08, ch08_claims
from priorlib.experiments.contract import ClaimInputs
from priorlib.paths import REPO_ROOT, RESULTS_DIR
from stored_records import StoredRecord

PROF = replace(ch08.PROFILES["default"], seeds=(0, 1, 2))
SPREAD = (-0.01, 0.0, 0.01)          # per-seed offsets: tight enough for 3 seeds to separate the thesis's gaps
CRASH, REACH = OUTCOME_CODES["crashed"], OUTCOME_CODES["reached"]


def _block(success, crash, steps, n=100):
    return {"reached_ratio": success, "crashed_ratio": crash, "timeout_ratio": round(1 - success - crash, 6),
            "episodes": n, "successes": int(round(success * n)), "steps_success_mean": steps,
            "steps_success_std": 10.0, "steps_all_mean": steps + 20, "steps_all_std": 30.0,
            "path_success_mean": steps / 10}


def records(prof=PROF, success=None, crash=None, steps=None, spread=SPREAD, outcomes=None, seq=None):
    """success / crash / steps: agent -> value in every room (each seed offset by ``spread``); outcomes: agent ->
    training outcome codes; seq: (learned all reached, learned length, learned |Δω|, move_base length, |Δω|)."""
    success = success or {"td": 0.5, "oa_td": 0.7, "entropy": 0.9}
    crash = crash or {"td": 0.4, "oa_td": 0.1, "entropy": 0.05}
    steps = steps or {"td": 110.0, "oa_td": 85.0, "entropy": 60.0}
    seq = seq or (True, 14.0, 0.1, 16.0, 0.3)
    m, c = {}, {}
    for a in prof.rewards:
        for i, s in enumerate(prof.seeds):
            d = spread[i % len(spread)]
            out = outcomes[a] if outcomes else np.full(600, REACH)
            # a crash share d above the mean, a timeout share 2 d below it: both vary over seeds
            m[(a, s)] = {"episodes": len(out), "test": {r: _block(success[a] + d, crash[a] + d, steps[a] * (1 + d))
                                                        for r in prof.test_maps}}
            c[(a, s)] = {"episode_outcome": out}
    legs = [{"outcome": "reached"}] * 5
    m[("entropy", prof.seeds[0])]["sequence"] = {
        "n_reached": 5 if seq[0] else 2, "n_targets": 5, "all_reached": seq[0], "total_length": seq[1],
        "total_steps": 150, "mean_abs_dw": seq[2], "total_turn": 6.0, "legs": legs}
    base = {(f"random/{r}", s): {"test": _block(0.02, 0.95, 30.0)} for r in prof.test_maps for s in prof.seeds}
    base[(f"move_base/{ch08.TASK}", 0)] = {"sequence": {
        "n_reached": 5, "n_targets": 5, "all_reached": True, "total_length": seq[3], "total_steps": 200,
        "mean_abs_dw": seq[4], "total_turn": 9.0, "legs": legs}}
    return StoredRecord(m, c), StoredRecord(base)


def judge(cid, rl, base, prof=PROF):
    ev = {k: "x" for k in ("fig8.6", "fig8.7", "fig8.8", "table8.3")}
    return ch08_claims.JUDGES[cid](ClaimInputs(prof, {"rl": rl, "base": base}, ev))


def outcomes_of(*blocks):
    """Training outcome codes from (count, code) blocks."""
    return np.concatenate([np.full(n, code) for n, code in blocks])


def checks(claim, role=None):
    return {c["key"]: c["outcome"] for c in claim.checks if role is None or c["role"] == role}


# ---- the module layout ---------------------------------------------------------------------------------------
def test_the_claims_live_in_their_own_module():
    assert not hasattr(ch08, "CLAIM_RULES") and not hasattr(ch08, "evaluate_claims")
    src = inspect.getsource(ch08)
    assert "import ch08_claims" not in src and "experiments.ch08_claims" not in src
    assert len(inspect.getsource(ch08).splitlines()) < 700
    assert ch08_claims.RULES_VERSION == 2 and set(ch08_claims.JUDGES) == set(ch08_claims.CLAIM_RULES)
    for rule in ch08_claims.CLAIM_RULES.values():
        assert rule.thesis_lines and "thesis l. " in rule.rule and str(rule.thesis_lines[0]) in rule.rule, rule.id


def test_the_deviations_are_declared_once_and_rendered_everywhere():
    devs = ch08.deviations(PROF)
    assert set(ch08.DEVIATIONS) <= set(devs) and any("Table 8.1's DDPG" in d for d in devs)
    text = ch08.settings_text(PROF)
    assert all(d in text for d in devs)
    assert all(d in ch08.__doc__ for d in ch08.DEVIATIONS)
    setup = ch08_claims.JUDGES["8.setup"](ClaimInputs(PROF, {}, {}))
    assert setup.kind == "setup" and setup.verdict == "partial" and all(d in setup.reason for d in devs)
    assert "no RBPF-in-the-loop" not in " ".join(ch08.deviations(ch08.PROFILES["smoke"]))


# ---- Table 8.3 -----------------------------------------------------------------------------------------------
def test_table_8_3_reproduces_on_the_thesis_ordering_with_separated_seeds():
    c = judge("8.table8.3", *records())
    assert c.verdict == "reproduced", c.reason
    assert len(checks(c, "check")) == 12 and set(checks(c, "precondition")) == {"learned.td", "learned.oa_td",
                                                                                   "learned.entropy"}


def test_table_8_3_is_partial_or_not_reproduced_when_the_order_breaks():
    c = judge("8.table8.3", *records(success={"td": 0.7, "oa_td": 0.5, "entropy": 0.9},
                                     steps={"td": 60.0, "oa_td": 85.0, "entropy": 110.0}))
    assert c.verdict == "partial"                      # only entropy > oa_td in success holds, in every room
    assert checks(c)["ch8_env2.success.entropy_gt_oa_td"] == "holds"
    assert checks(c)["ch8_env2.success.oa_td_gt_td"] == "fails"
    c = judge("8.table8.3", *records(success={"td": 0.9, "oa_td": 0.7, "entropy": 0.5},
                                     steps={"td": 60.0, "oa_td": 85.0, "entropy": 110.0}))
    assert c.verdict == "not_reproduced"


def test_overlapping_seeds_leave_the_orderings_undetermined_with_the_seeds_they_need():
    c = judge("8.table8.3", *records(success={"td": 0.55, "oa_td": 0.6, "entropy": 0.65}, spread=(-0.2, 0.0, 0.2)))
    assert c.verdict == "inconclusive" and "undetermined" in c.reason and "seeds per condition" in c.reason


def test_a_learner_at_the_random_policys_level_makes_the_orderings_inconclusive():
    rl, base = records(success={"td": 0.1, "oa_td": 0.6, "entropy": 0.9})      # TD: random 0.02 + 0.2 not beaten
    for cid in ("8.table8.3", "8.fig8.7"):
        c = judge(cid, rl, base)
        assert c.verdict == "inconclusive" and "precondition not established: learned.td" in c.reason
    assert checks(judge("8.table8.3", rl, base), "precondition")["learned.td"] == "fails"


def test_table_8_3_drops_seeds_without_a_success_from_the_steps():
    rl, base = records()
    for s in PROF.seeds:
        rl._m[("td", s)]["test"]["ch8_env3"]["steps_success_mean"] = None
    c = judge("8.table8.3", rl, base)
    assert "Env-3: steps oa_td vs td" in c.reason and c.verdict == "partial"
    assert "ch8_env3.steps.oa_td_lt_td" not in checks(c)


# ---- Fig. 8.7 ------------------------------------------------------------------------------------------------
def test_fig_8_7_reproduces_on_the_thesis_pattern():
    # timeouts: td 0.1, oa_td 0.2, entropy 0.05 — OA+TD crashes less and times out more than TD; entropy least
    c = judge("8.fig8.7", *records())
    assert c.verdict == "reproduced", c.reason
    assert "ch8_env2.timeout.entropy_lt_td" not in checks(c)         # the thesis has them equal in Env-2
    assert checks(c)["ch8_env1.timeout.oa_td_gt_td"] == "holds"


def test_fig_8_7_fails_where_oa_td_crashes_more_than_td():
    c = judge("8.fig8.7", *records(crash={"td": 0.05, "oa_td": 0.2, "entropy": 0.01}))
    assert checks(c)["ch8_env1.crashed.oa_td_lt_td"] == "fails" and c.verdict == "partial"


# ---- Fig. 8.6 ------------------------------------------------------------------------------------------------
GOOD = outcomes_of((200, CRASH), (400, REACH))           # crashes early, none late
BAD = np.tile([CRASH, REACH], 300)                       # half its episodes crash to the end


def _records_per_seed(td, oa_td, entropy):
    rl, base = records()
    for a, outs in (("td", td), ("oa_td", oa_td), ("entropy", entropy)):
        for s, o in zip(PROF.seeds, outs):
            rl._c[(a, s)]["episode_outcome"] = o
            rl._m[(a, s)]["episodes"] = len(o)
    return rl, base


def _late(crashes_late: int, n: int = 600, late: int = 200) -> np.ndarray:
    """``n`` episodes, crash-free but for ``crashes_late`` crashes spread over the last ``late``."""
    o = np.full(n, REACH)
    o[np.linspace(n - late, n - 1, crashes_late).astype(int)] = CRASH
    return o


def test_fig_8_6_is_partial_below_3000_episodes_and_reproduced_beyond():
    entropy = (_late(10), _late(12), _late(14))                    # ~0.05–0.07 per 100 episodes late
    struggling = (_late(90), _late(100), _late(110))                # ~0.45–0.55
    c = judge("8.fig8.6", *_records_per_seed(struggling, struggling, entropy))
    assert checks(c, "check") == {"fig8_6.entropy_below_bar": "holds"}
    assert checks(c, "negative") == {"fig8_6.td_struggles": "holds", "fig8_6.oa_td_struggles": "holds"}
    assert c.verdict == "partial" and "episode 3000" in c.reason   # 600 episodes: the thesis's horizon untested
    long = lambda k: _late(k, n=3200, late=200)                    # noqa: E731
    c = judge("8.fig8.6", *_records_per_seed((long(90), long(100), long(110)), (long(90), long(100), long(110)),
                                             (long(10), long(12), long(14))))
    assert c.verdict == "reproduced", c.reason


def test_fig_8_6_fails_the_struggle_when_oa_td_gets_below_the_bar_too():
    entropy = (_late(10), _late(12), _late(14))
    c = judge("8.fig8.6", *_records_per_seed((_late(90), _late(100), _late(110)), entropy, entropy))
    assert checks(c, "negative")["fig8_6.oa_td_struggles"] == "fails" and c.verdict == "partial"


def test_fig_8_6_does_not_count_the_struggle_without_its_positive_control():
    bad = (_late(90), _late(100), _late(110))
    c = judge("8.fig8.6", *_records_per_seed(bad, bad, bad))
    assert checks(c, "check") == {"fig8_6.entropy_below_bar": "fails"}
    assert c.verdict == "not_reproduced" and "negative checks not counted" in c.reason


def test_fig_8_6_is_inconclusive_when_the_entropy_agent_did_not_learn():
    rl, base = records(success={"td": 0.5, "oa_td": 0.7, "entropy": 0.1}, outcomes={"td": BAD, "oa_td": BAD,
                                                                                    "entropy": GOOD})
    c = judge("8.fig8.6", rl, base)
    assert c.verdict == "inconclusive" and "learned.entropy" in c.reason


# ---- Fig. 8.8 ------------------------------------------------------------------------------------------------
def test_fig_8_8_needs_a_policy_that_can_chain_five_targets():
    rl, base = records(success={"td": 0.5, "oa_td": 0.7, "entropy": 0.98})
    c = judge("8.fig8.8", rl, base)
    assert c.verdict == "reproduced", c.reason
    assert checks(c, "precondition") == {"fig8_8.policy_chains": "holds"}
    rl, base = records(success={"td": 0.5, "oa_td": 0.7, "entropy": 0.98}, seq=(True, 17.0, 0.1, 16.0, 0.3))
    assert judge("8.fig8.8", rl, base).verdict == "partial"        # longer, but smoother
    rl, base = records(success={"td": 0.5, "oa_td": 0.7, "entropy": 0.98}, seq=(False, 17.0, 1.6, 16.0, 0.3))
    c = judge("8.fig8.8", rl, base)
    assert c.verdict == "partial" and "compared only when both reach every target" in c.reason
    rl, base = records(success={"td": 0.5, "oa_td": 0.7, "entropy": 0.46})  # 0.46⁵ ≈ 0.02: five in a row unlikely
    c = judge("8.fig8.8", rl, base)
    assert c.verdict == "inconclusive" and "fig8_8.policy_chains: fails" in c.reason


def test_fig_8_8_is_not_run_where_the_profile_skips_the_sequence():
    prof = replace(PROF, sequence=False)
    c = judge("8.fig8.8", *records(prof), prof=prof)
    assert c.verdict == "not_run" and "not run" in c.reason


# ---- the published claims and the notebook's reading -----------------------------------------------------------
PUBLISHED = RESULTS_DIR / "ch08" / "default" / "claims.json"
NOTEBOOK = REPO_ROOT / "notebooks" / "ch08_slam_shaped_navigation.ipynb"


@pytest.mark.skipif(not PUBLISHED.exists(), reason="no published ch08 claims")
def test_the_published_claims_are_graded_and_the_reading_quotes_only_their_numbers():
    from priorlib.report.claims import UNGRADED
    from priorlib.report.reading import reading_cells, unmatched_numbers

    doc = json.loads(Path(PUBLISHED).read_text())
    rows = {c["id"]: c for c in doc["claims"]}
    assert set(rows) == set(ch08_claims.CLAIM_RULES)
    for c in rows.values():
        assert c["rules_version"] == ch08_claims.RULES_VERSION and c["thesis_lines"]
        assert not [k for k in c["checks"] if k["method"] == UNGRADED], c["id"]
        if c["verdict"] == "reproduced":
            assert all(k["outcome"] == "holds" for k in c["checks"] if k["role"] != "control"), c["id"]
    cells = reading_cells(NOTEBOOK)
    assert cells and unmatched_numbers("\n".join(cells), doc) == []
