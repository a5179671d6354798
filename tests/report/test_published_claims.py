"""The published verdicts say no more than their evidence: every result row graded, `reproduced` only when every
counted check holds, `inconclusive` only for a run that could not test its claim, rules' provenance on every row."""

import json

import pytest

from priorlib.paths import RESULTS_DIR
from priorlib.report.claims import UNGRADED

DOCS = sorted(RESULTS_DIR.glob("*/default/claims.json"))
ROWS = [(p.parent.parent.name, c) for p in DOCS for c in json.loads(p.read_text())["claims"]]
RESULT_ROWS = [(ch, c) for ch, c in ROWS if c["kind"] == "result"]


def _ids(rows):
    return [c["id"] for _, c in rows]


def test_there_are_published_claims():
    assert len(ROWS) >= 40


@pytest.mark.parametrize("chapter,claim", RESULT_ROWS, ids=_ids(RESULT_ROWS))
def test_every_result_row_is_graded(chapter, claim):
    assert claim["verdict"] == "not_run" or claim["checks"], f"{claim['id']} carries no checks"
    ungraded = [c["key"] for c in claim["checks"] if c["method"] == UNGRADED]
    assert not ungraded, f"{claim['id']}: ungraded checks {ungraded}"


@pytest.mark.parametrize("chapter,claim", ROWS, ids=_ids(ROWS))
def test_a_reproduced_row_has_no_open_or_failed_check(chapter, claim):
    if claim["verdict"] != "reproduced":
        return
    bad = [(c["key"], c["outcome"]) for c in claim["checks"] if c["outcome"] != "holds"
           and c["role"] in ("check", "negative", "precondition")]
    assert not bad, f"{claim['id']} reads reproduced with {bad}"


@pytest.mark.parametrize("chapter,claim", RESULT_ROWS, ids=_ids(RESULT_ROWS))
def test_an_inconclusive_row_names_what_kept_the_run_from_testing_it(chapter, claim):
    if claim["verdict"] != "inconclusive":
        return
    pre = [c for c in claim["checks"] if c["role"] == "precondition" and c["outcome"] != "holds"]
    open_ = [c for c in claim["checks"] if c["role"] in ("check", "negative") and c["outcome"] == "undetermined"]
    dropped = "negative checks not counted" in claim["reason"]
    assert pre or open_ or dropped, f"{claim['id']} is inconclusive without a failed precondition or an " \
                                    f"undetermined check: {claim['reason']}"


@pytest.mark.parametrize("row", ["4.fig4.10", "9.cost"])
def test_rows_that_follow_from_construction_are_setup_rows(row):
    kinds = {c["id"]: c["kind"] for _, c in ROWS}
    assert kinds[row] == "setup"


@pytest.mark.parametrize("chapter,claim", ROWS, ids=_ids(ROWS))
def test_every_row_names_its_rules(chapter, claim):
    assert claim["rules_commit"], claim["id"]
    assert claim["rules_version"] >= 1 and claim["thesis_lines"], claim["id"]
    assert (claim["post_hoc"] is None) == (claim["kind"] == "setup"), claim["id"]
