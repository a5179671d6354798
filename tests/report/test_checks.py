"""Graded checks: holds / fails only when the 95 % interval separates, the seeds an undetermined check needs."""

import math

import numpy as np
import pytest
from scipy import stats as sps

from priorlib.report.checks import (Check, LearnedRule, beats_baseline, binomial_trials_needed, compare_check,
                                    count_check, difference_interval, one_sample_seeds_needed, point_check,
                                    threshold_check, welch_seeds_needed, wilson_interval)


def test_a_separated_ordering_holds_and_the_reverse_fails():
    low, high = [0.1, 0.12, 0.11], [0.5, 0.52, 0.49]
    assert compare_check("crash.a_lt_b", "", low, high, better="lower").outcome == "holds"
    assert compare_check("crash.a_lt_b", "", high, low, better="lower").outcome == "fails"
    assert compare_check("success.a_gt_b", "", high, low, better="higher").outcome == "holds"


def test_overlapping_point_ordering_is_undetermined_with_the_seeds_it_needs():
    """The issue's 4.fig4.5 case: fusion's point is lower, but 3 seeds cannot separate it."""
    c = compare_check("crash.fusion_lt_lidar", "", [0.36, 0.2, 0.52], [0.39, -0.06, 0.85], better="lower")
    assert c.outcome == "undetermined"
    assert c.low < 0 < c.high and c.estimate > 0          # the point agrees with the claim, the interval does not
    assert c.seeds_needed > 3 and "seeds per condition" in c.needs()


def test_below_four_runs_the_interval_is_welchs():
    x, y = np.array([1.0, 2.0, 4.0]), np.array([0.0, 0.5, 0.4])
    d, low, high, method = difference_interval(x, y)
    r = sps.ttest_ind(x, y, equal_var=False)
    ci = r.confidence_interval(0.95)
    assert "Welch" in method and d == pytest.approx(x.mean() - y.mean())
    assert (low, high) == pytest.approx((ci.low, ci.high))


def test_from_four_runs_the_interval_is_the_bootstrap_of_the_iqm_difference_and_deterministic():
    rng = np.random.default_rng(0)
    x, y = rng.normal(1, 0.2, 10), rng.normal(0, 0.2, 10)
    a, b = difference_interval(x, y), difference_interval(x, y)
    assert a == b and "bootstrap" in a[3]
    assert a[1] < a[0] < a[2]
    assert compare_check("k", "", x, y).outcome == "holds"


def test_margin_moves_the_bar():
    x, y = [0.5, 0.52, 0.51], [0.1, 0.11, 0.12]
    assert compare_check("k", "", x, y, margin=0.2).outcome == "holds"
    assert compare_check("k", "", x, y, margin=0.6).outcome == "fails"


def test_a_single_run_is_never_decided():
    c = compare_check("k", "", [1.0], [0.0, 0.1, 0.2])
    assert c.outcome == "undetermined" and c.seeds_needed is None
    assert "too few runs" in c.needs()


def test_no_spread_and_no_difference_is_undetermined_with_nothing_to_detect():
    c = compare_check("k", "", [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    assert c.outcome == "undetermined" and c.needs() == "no effect to detect"
    assert compare_check("k", "", [1.0, 1.0], [0.0, 0.0]).outcome == "holds"


def test_welch_power_matches_the_textbook_values():
    """Colas et al. (2018) and Cohen's tables: d = 0.5 needs 64 per group, d = 0.8 needs 26, d = 1 needs 17
    (two-sided α = 0.05, power 0.8); the t-test needs one more than the normal approximation."""
    assert welch_seeds_needed(0.5) == 64
    assert welch_seeds_needed(0.8) == 26
    assert welch_seeds_needed(1.0) == 17
    assert welch_seeds_needed(0.0) is None and welch_seeds_needed(math.inf) is None
    assert one_sample_seeds_needed(0.5) == 34
    assert welch_seeds_needed(1e-3) > 10_000


def test_threshold_check_grades_the_iqm_interval_against_the_bar():
    assert threshold_check("k", "", [0.5, 0.6, 0.55], 0.3).outcome == "holds"
    assert threshold_check("k", "", [0.5, 0.6, 0.55], 0.3, direction="below").outcome == "fails"
    c = threshold_check("k", "", [0.1, 0.6, 0.35], 0.3)
    assert c.outcome == "undetermined" and c.seeds_needed > 3
    assert threshold_check("k", "", [0.5], 0.3).outcome == "undetermined"


def test_count_check_uses_the_wilson_interval():
    low, high = wilson_interval(7, 10)
    assert (low, high) == pytest.approx((0.3968, 0.8922), abs=1e-4)
    assert count_check("k", "", 10, 10, 0.5).outcome == "holds"
    assert count_check("k", "", 0, 10, 0.5).outcome == "fails"
    c = count_check("k", "", 7, 10, 0.5)
    assert c.outcome == "undetermined" and c.unit == "runs" and c.seeds_needed == binomial_trials_needed(0.7, 0.5)
    with pytest.raises(ValueError, match="k <= n"):
        count_check("k", "", 11, 10, 0.5)
    # "at least one of n": none of 12 does not establish a share above 0 (the interval's end is exactly 0)
    assert wilson_interval(0, 12)[0] == 0.0 and wilson_interval(12, 12)[1] == 1.0
    assert count_check("k", "", 0, 12, 0.0).outcome == "undetermined"
    assert count_check("k", "", 1, 12, 0.0).outcome == "holds"


def test_point_check_must_say_why_it_needs_no_interval():
    assert point_check("k", "", True, "a deterministic computation").method.startswith("point")
    assert not point_check("k", "", True, "deterministic").graded
    with pytest.raises(ValueError, match="point comparison"):
        point_check("k", "", True, "")


@pytest.mark.parametrize("bad", ["", "Crash ratio 0.3 < 0.4", "a b", None])
def test_check_keys_are_stable_identifiers(bad):
    with pytest.raises(ValueError, match="check key"):
        compare_check(bad, "", [1, 2], [0, 1])


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="better"):
        compare_check("k", "", [1, 2], [0, 1], better="more")
    with pytest.raises(ValueError, match="non-finite"):
        compare_check("k", "", [1, np.nan], [0, 1])
    with pytest.raises(ValueError, match="no runs"):
        threshold_check("k", "", [], 0.0)
    with pytest.raises(ValueError, match="outcome"):
        Check("k", "", "maybe", "m")


def test_learned_rule_is_a_graded_comparison_with_its_margin():
    rule = LearnedRule(0.2, "final success ratio")
    assert "0.2" in rule.text and "separated" in rule.text
    assert rule.check("learned.a", [0.6, 0.62, 0.58], [0.02, 0.03, 0.01]).outcome == "holds"
    assert rule.check("learned.a", [0.53, 0.0, 0.3], [0.02, 0.02, 0.03]).outcome == "undetermined"
    assert rule.check("learned.a", [0.1, 0.1, 0.12], [0.02, 0.03, 0.01]).outcome == "fails"
    assert beats_baseline("k", [0.6, 0.62], [0.0, 0.01], 0.2, "a").text.startswith("a:")
    with pytest.raises(ValueError, match="margin"):
        LearnedRule(-1, "x")


def test_check_round_trips_through_its_dict():
    c = compare_check("k", "t", [1, 2, 3], [0, 1, 1])
    assert Check.from_dict(c.as_dict()) == c


def test_learned_rule_against_a_share_uses_the_top_of_its_wilson_interval():
    rule = LearnedRule(0.2, "success")
    # 8 of 50 random starts: an IQM of its 0/1 outcomes would be 0; the bar is the Wilson top (~0.29) + 0.2
    top = wilson_interval(8, 50)[1]
    c = rule.check_share("learned.a", [0.9, 0.95, 1.0, 0.92, 0.97], 8, 50)
    assert c.outcome == "holds" and c.estimate == pytest.approx((0.92 + 0.95 + 0.97) / 3 - top - 0.2, abs=1e-4)
    assert rule.check_share("learned.a", [0.3, 0.32, 0.35, 0.31, 0.33], 8, 50).outcome == "fails"
    assert rule.check_share("learned.a", [0.2, 0.9, 0.3, 0.8, 0.6], 8, 50).outcome == "undetermined"
