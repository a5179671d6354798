"""Tables and notes: plain text for logs and tests, HTML tables in JupyterLab, never a printed nan."""

from __future__ import annotations

import pickle

from priorlib.report.claims import Claim, claims_text
from priorlib.report.text import MISSING, RichText, join, no_nan, text_table


def test_a_table_is_its_text_and_renders_as_an_html_table():
    t = text_table(("agent", "success"), [("td", 0.5), ("entropy", "0.75 [0.5, 1.0]")], ("", ""))
    assert isinstance(t, str) and t.splitlines() == ["agent            success", "td                   0.5",
                                                      "entropy  0.75 [0.5, 1.0]"]
    h = t._repr_html_()
    assert h.count("<tr>") == 3 and "<th style=\"text-align: left\">agent</th>" in h
    assert "<td style=\"text-align: right\">0.75 [0.5, 1.0]</td>" in h


def test_missing_numbers_never_show_as_nan():
    assert no_nan("nan ± nan") == MISSING and no_nan("nan [nan, nan]") == MISSING
    assert no_nan("0.50 / nan") == f"0.50 / {MISSING}" and no_nan("finance 2.0") == "finance 2.0"
    t = text_table(("a", "steps", "path"), [("x", float("nan"), "nan ± nan"), ("y", 3.0, "1.20 ± 0.10")],
                   ("", ".1f", ""))
    assert "nan" not in t and "nan" not in t._repr_html_()
    assert t.splitlines()[1].split() == ["x", MISSING, MISSING]


def test_rich_and_plain_text_add_up_keeping_both_forms():
    t = text_table(("a",), [("<b>",)])
    s = "Table X\n" + t + "\nnote: a & b"
    assert isinstance(s, RichText) and str(s) == "Table X\n" + str(t) + "\nnote: a & b"
    h = s._repr_html_()
    assert h.index("Table X") < h.index("<table") < h.index("note: a &amp; b") and "&lt;b&gt;" in h
    j = join("\n\n", [t, "plain", t])
    assert str(j) == "\n\n".join([t, "plain", t]) and j._repr_html_().count("<table") == 2
    assert pickle.loads(pickle.dumps(s)) == s and pickle.loads(pickle.dumps(s))._repr_html_() == h


def test_in_ipython_the_text_form_is_the_text_not_its_repr():
    from IPython.core.formatters import PlainTextFormatter

    t = text_table(("a", "b"), [("x", 1)])
    assert PlainTextFormatter()(t) == str(t)


def _claim(cid: str, reason: str, checks: list) -> Claim:
    return Claim(id=cid, kind="setup", statement="s", thesis="t", ours={}, verdict="partial", evidence="", profile="smoke",
                 reason=reason, checks=checks)


def test_the_claims_list_renders_long_reasons_and_checks_as_lists():
    check = {"key": "a.b", "outcome": "holds", "text": "x 0.5 vs y 0.2", "estimate": 0.3, "low": 0.1, "high": 0.5,
             "role": "check"}
    long = "; ".join(f"part {i} of the setup, said at length" for i in range(8))
    text = claims_text([_claim("8.setup", long, [check]), _claim("8.x", "short", [])])
    assert text.splitlines()[0].startswith("8.setup") and "a.b · x 0.5 vs y 0.2 → holds 0.3 [0.1, 0.5]" in text
    h = text._repr_html_()
    assert h.count("<tr>") == 3 and h.count("<li>part ") == 8 and "<li>a.b · x 0.5 vs y 0.2 → holds" in h
    assert "<td style=\"text-align: left\">short</td>" in h


def test_a_long_reason_splits_only_outside_parentheses():
    from priorlib.report.text import split_top_level

    assert split_top_level("a; b (w = 1; without it x); c [p; q]; d") == ["a", "b (w = 1; without it x)", "c [p; q]", "d"]


def test_word_columns_are_left_aligned_in_html():
    import re

    t = text_table(("room", "agent", "success"), [("Env-1", "TD (Eq. 8.11)", "0.00"), ("Env-1", "random", "–")])
    assert re.findall(r"<td style=\"text-align: (\w+)\"", t._repr_html_())[:3] == ["left", "left", "right"]
