"""Verdicts from graded checks: reproduced only when every counted check holds, not_run apart from inconclusive."""

import pytest

from priorlib.report.checks import compare_check, point_check
from priorlib.report.claims import ClaimRule, judge

HOLDS = point_check("a", "", True, "test")
HOLDS2 = point_check("b", "", True, "test")
FAILS = point_check("c", "", False, "test")
OPEN = compare_check("d", "", [0.1, 0.5, 0.3], [0.2, 0.4, 0.35])


def test_every_check_holding_is_reproduced():
    assert judge([HOLDS, HOLDS2])[0] == "reproduced"


def test_an_undetermined_check_keeps_a_row_from_reproduced_and_names_the_seeds():
    verdict, reason = judge([HOLDS, OPEN])
    assert verdict == "inconclusive"
    assert "undetermined: d" in reason and "seeds per condition" in reason


def test_fails_without_holds_is_not_reproduced_and_with_holds_partial():
    assert judge([FAILS, OPEN])[0] == "not_reproduced"
    assert judge([HOLDS, FAILS])[0] == "partial"
    assert judge([HOLDS, FAILS, OPEN])[0] == "partial"


def test_a_precondition_not_established_is_inconclusive_even_when_undetermined():
    verdict, reason = judge([HOLDS], preconditions=[OPEN])
    assert verdict == "inconclusive" and reason.startswith("precondition not established: d")
    assert judge([HOLDS], preconditions=[FAILS])[0] == "inconclusive"
    assert judge([HOLDS], preconditions=[HOLDS2])[0] == "reproduced"


def test_conditions_not_run_are_not_run_never_inconclusive():
    assert judge([HOLDS], not_run="Env-2 did not run at this profile") == \
        ("not_run", "Env-2 did not run at this profile")
    verdict, reason = judge([], untested=["n=100 not run"])
    assert verdict == "not_run" and "n=100" in reason
    verdict, reason = judge([HOLDS], untested=["n=100 not run"])
    assert verdict == "partial" and "not tested at this profile" in reason


def test_negative_checks_count_only_with_a_positive_control():
    assert judge([HOLDS], negative=[FAILS], controls=[HOLDS2])[0] == "partial"
    verdict, reason = judge([HOLDS], negative=[FAILS], controls=[OPEN])
    assert verdict == "partial" and "negative checks not counted" in reason
    assert judge([], negative=[HOLDS], controls=[FAILS])[0] == "inconclusive"


def test_legacy_booleans_become_ungraded_point_checks():
    from priorlib.report.claims import UNGRADED

    rule = ClaimRule("x.1", "setup", "s", 1, "r")
    claim = rule.judge("ours", {"a sentence with 0.3 < 0.4": True}, "e", "smoke")
    assert claim.verdict == "reproduced" and claim.checks[0]["method"] == UNGRADED
    assert claim.checks[0]["key"] == "a_sentence_with_0_3_0_4"


def test_a_rule_records_every_check_with_its_role_and_the_thesis_lines():
    rule = ClaimRule("x.1", "result", "s", 1, "r", precondition="p", thesis_lines=(5480,))
    claim = rule.judge("ours", [OPEN], "e", "smoke", [0, 1], preconditions=[HOLDS])
    assert [c["role"] for c in claim.checks] == ["precondition", "check"]
    assert claim.thesis_lines == [5480] and claim.verdict == "inconclusive"
    with pytest.raises(ValueError, match="without its precondition"):
        rule.judge("ours", [HOLDS], "e", "smoke")
    assert rule.judge("-", [], "e", "smoke", not_run="nothing ran").verdict == "not_run"


def test_non_checks_are_refused_by_name():
    with pytest.raises(TypeError, match="Check objects"):
        judge([True])
