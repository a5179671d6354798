"""Rules' provenance: a claim row is post hoc unless its rules were committed before every unit it judges."""

import json
import subprocess

from priorlib.report import rules
from priorlib.report.checks import point_check
from priorlib.report.claims import Claim, stamp_rules


def _head():
    return subprocess.run(["git", "rev-parse", "HEAD"], cwd=rules.REPO_ROOT, capture_output=True,
                          text=True).stdout.strip()


def test_rules_committed_before_the_run_are_not_post_hoc():
    head = _head()
    first = subprocess.run(["git", "rev-list", "--max-parents=0", "HEAD"], cwd=rules.REPO_ROOT,
                           capture_output=True, text=True).stdout.split()[0]
    assert rules.fixed_before(first, [head])           # the root commit is an ancestor of HEAD
    assert not rules.fixed_before(head, [first])       # HEAD came after the root
    assert not rules.fixed_before(head, [])            # no run: nothing was fixed before it
    assert not rules.fixed_before(rules.UNCOMMITTED, [head])
    assert not rules.fixed_before(head, [head, "unknown"])


def test_run_commits_reads_every_units_commit(tmp_path):
    doc = {"units": {"a/seed0": {}, "a/seed1": {}}, "provenance": {"unit_commit": {"a/seed0": "c1"},
                                                                  "git": {"commit": "c2"}}}
    (tmp_path / "rl.json").write_text(json.dumps(doc))
    (tmp_path / "claims.json").write_text(json.dumps({"provenance": {"unit_commit": {"x": "c9"}}}))
    assert rules.run_commits(tmp_path) == {"c1", "c2"}        # seed1 has no unit commit: the record's commit


def test_stamp_marks_result_rows_post_hoc_and_leaves_setup_rows_unmarked(tmp_path):
    doc = {"units": {"a/seed0": {}}, "provenance": {"unit_commit": {"a/seed0": "0" * 40}}}
    (tmp_path / "rl.json").write_text(json.dumps(doc))
    rows = [Claim("x.1", "s", 1, 1, "reproduced", "e", "smoke", kind="result"),
            Claim("x.2", "s", 1, 1, "reproduced", "e", "smoke", kind="setup",
                  checks=[point_check("k", "", True, "t").as_dict()])]
    out = stamp_rules(rows, "ch04", tmp_path, rules_version=3)
    assert out[0].post_hoc is True and out[1].post_hoc is None     # a commit git does not know: post hoc
    assert {c.rules_version for c in out} == {3} and out[0].rules_commit
    assert rules.rules_file("ch04").name in ("ch04_claims.py", "ch04.py")
