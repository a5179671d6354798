"""A notebook's prose may quote only numbers its chapter's claims.json holds."""

from priorlib.report.reading import json_numbers, prose_numbers, unmatched_numbers

DOC = {"claims": [{"ours": {"crash": [0.3612, 0.39], "note": "success 0.53 on seed 0"}, "n": 3}]}


def test_numbers_come_from_values_and_from_strings():
    assert sorted(json_numbers(DOC)) == [0.0, 0.3612, 0.39, 0.53, 3.0]


def test_prose_numbers_are_decimals_and_percentages_not_figure_numbers_or_code():
    found = [raw for raw, *_ in prose_numbers("Fig. 4.5 shows 0.36 and 39 %; `eta=0.18`, Eq. 4.6, 95 % CI, 600 eps")]
    assert found == ["0.36", "39 %"]


def test_a_typed_number_without_a_counterpart_is_reported():
    assert unmatched_numbers("crash 0.36 against 0.39, 39 % and 0.53", DOC) == []
    assert unmatched_numbers("crash 0.37 against 0.39 and 12.5 %", DOC) == ["0.37", "12.5 %"]
