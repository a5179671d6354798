import json

import numpy as np
import pytest
from scipy import stats as sps

from priorlib import stats
from priorlib.stats import Interval, aggregate, band_label, compare, curve_band, probability_of_improvement

SKEWED = np.array([0.0, 1.0, 2.0, 3.0, 10.0, 20.0, 30.0, 100.0])  # IQM keeps 2, 3, 10, 20


def test_aggregate_mean_interval_covers_truth_at_nominal_rate():
    rng = np.random.default_rng(2024)
    truth, trials = 5.0, 400
    hits = sum(not aggregate(rng.normal(truth, 2.0, size=10), "mean", reps=500, seed=t).excludes(truth)
               for t in range(trials))
    assert 0.90 <= hits / trials <= 0.99, hits / trials


def test_curve_band_t_covers_truth_at_nominal_rate():
    rng = np.random.default_rng(7)
    truth, trials = -1.0, 400
    hits = 0
    for _ in range(trials):
        _, lo, hi = curve_band(rng.normal(truth, 3.0, size=(10, 1)), method="t")
        hits += bool(lo[0] <= truth <= hi[0])
    assert 0.90 <= hits / trials <= 0.99, hits / trials


def test_t_band_with_three_seeds_is_wider_than_normal_band_by_t_quantile():
    curves = np.array([[0.0, 1.0, 5.0], [1.0, 3.0, 5.5], [3.0, 2.0, 9.0]])
    mean, lo, hi = curve_band(curves, method="t")
    sem = curves.std(axis=0, ddof=1) / np.sqrt(3)
    np.testing.assert_allclose(mean, curves.mean(axis=0))
    np.testing.assert_allclose((hi - lo) / (2 * 1.96 * sem), sps.t.ppf(0.975, 2) / 1.96)
    assert np.all((hi - mean) / (1.96 * sem) > 2.19)
    np.testing.assert_allclose(hi - mean, mean - lo)


def test_curve_band_bootstrap_is_deterministic_and_brackets_the_mean():
    rng = np.random.default_rng(3)
    curves = rng.normal(size=(8, 50))
    a, b = curve_band(curves, "bootstrap", seed=1), curve_band(curves, "bootstrap", seed=1)
    for u, v in zip(a, b):
        np.testing.assert_array_equal(u, v)
    mean, lo, hi = a
    assert np.all(lo <= mean) and np.all(mean <= hi) and np.all(hi > lo)
    # a percentile bootstrap of the mean is narrower than the Student-t band at n = 8 (no t inflation)
    _, tlo, thi = curve_band(curves, "t")
    assert np.median((hi - lo) / (thi - tlo)) < 1.0


def test_curve_band_single_seed_has_no_width():
    mean, lo, hi = curve_band(np.array([[1.0, 2.0, 3.0]]), "t")
    np.testing.assert_array_equal(lo, mean)
    np.testing.assert_array_equal(hi, mean)
    mean, lo, hi = curve_band(np.array([[1.0, 2.0, 3.0]]), "bootstrap")
    np.testing.assert_array_equal(lo, hi)


def test_iqm_mean_median_hand_values():
    iqm = aggregate(SKEWED, "iqm", reps=200)
    assert iqm.point == pytest.approx(8.75)
    assert aggregate(SKEWED, "mean", reps=200).point == pytest.approx(20.75)
    assert aggregate(SKEWED, "median", reps=200).point == pytest.approx(6.5)  # 1-D: median over runs
    assert iqm.low <= iqm.point <= iqm.high and iqm.high > iqm.low
    # 2-D (runs, tasks): IQM over all runs x tasks; mean / median of the per-task means
    two = np.array([[0.0, 10.0, 1.0], [2.0, 30.0, 1.0], [4.0, 20.0, 100.0], [6.0, 40.0, 2.0]])
    assert aggregate(two, "iqm", reps=200).point == pytest.approx(sps.trim_mean(two, 0.25, axis=None))
    assert aggregate(two, "mean", reps=200).point == pytest.approx((3.0 + 25.0 + 26.0) / 3)
    assert aggregate(two, "median", reps=200).point == pytest.approx(25.0)


def test_single_run_gives_point_without_interval():
    iv = aggregate([4.2], "iqm")
    assert (iv.point, iv.low, iv.high, iv.n) == (4.2, 4.2, 4.2, 1)
    assert iv.method == "single run: no interval"


def test_same_seed_same_interval_and_global_rng_untouched():
    x = np.random.default_rng(0).normal(size=12)
    assert aggregate(x, seed=5, reps=300) == aggregate(x, seed=5, reps=300)
    assert aggregate(x, seed=5, reps=300) != aggregate(x, seed=6, reps=300)
    np.random.seed(123)
    expected = np.random.rand()
    np.random.seed(123)
    aggregate(x, reps=50)
    probability_of_improvement(x, x + 1, reps=50)
    assert np.random.rand() == expected


def test_probability_of_improvement_separated_and_identical():
    rng = np.random.default_rng(1)
    x, y = rng.normal(10.0, 1.0, 10), rng.normal(0.0, 1.0, 10)
    poi = probability_of_improvement(x, y, reps=500)
    assert (poi.point, poi.low, poi.high) == (1.0, 1.0, 1.0)
    assert poi.statistic == "probability of improvement"
    assert probability_of_improvement(y, x, reps=500).point == 0.0
    same = probability_of_improvement(x, x.copy(), reps=500)
    assert same.point == 0.5
    assert same.low < 0.5 < same.high


def test_nan_raises_naming_nan():
    with pytest.raises(ValueError, match="scores contains NaN"):
        aggregate([1.0, np.nan, 2.0])
    with pytest.raises(ValueError, match="y contains NaN"):
        probability_of_improvement([1.0, 2.0], [np.nan, 1.0])
    with pytest.raises(ValueError, match="curves contains NaN"):
        curve_band(np.array([[1.0, np.nan], [1.0, 2.0]]))


def test_bad_arguments_name_themselves():
    with pytest.raises(ValueError, match="statistic must be one of"):
        aggregate([1.0, 2.0], "max")
    with pytest.raises(ValueError, match="level"):
        aggregate([1.0, 2.0], level=95)
    with pytest.raises(ValueError, match="method must be one of"):
        curve_band(np.ones((2, 2)), method="sem")
    with pytest.raises(ValueError, match="scores must be 1-D"):
        aggregate(np.ones((2, 2, 2)))
    with pytest.raises(ValueError, match="curves must be 2-D"):
        curve_band(np.ones(3))


def test_compare_separated_and_overlapping():
    rng = np.random.default_rng(11)
    good, bad = rng.normal(10.0, 1.0, 10), rng.normal(0.0, 1.0, 10)
    res = compare(good, bad, "iqm", reps=500)
    assert res["separated"] is True and res["ordered"] is True
    assert res["difference"] == pytest.approx(res["x"]["point"] - res["y"]["point"])
    assert res["probability_of_improvement"]["point"] == 1.0
    json.dumps(res)  # plain JSON types only
    assert all(type(res[k]) is bool for k in ("separated", "ordered", "higher_is_better"))
    a = rng.normal(0.0, 1.0, 10)
    res = compare(a, a[::-1] + 0.1, "mean", reps=500)  # same spread, shifted by a tenth of it
    assert res["separated"] is False and res["ordered"] is False
    assert res["difference"] == pytest.approx(-0.1)
    # lower is better: the higher-scoring method is now the worse one
    res = compare(good, bad, "mean", higher_is_better=False, reps=500)
    assert res["ordered"] is False and res["separated"] is True
    assert res["probability_of_improvement"]["point"] == 0.0


def test_interval_methods_and_str():
    a = Interval(12.3, 10.1, 14.0, 5, "iqm", method="stratified bootstrap, 2000 reps")
    b = Interval(14.5, 14.1, 15.0, 5, "iqm", method="stratified bootstrap, 2000 reps")
    assert str(a) == "12.3 [10.1, 14.0]"
    assert a.excludes(14.1) and not a.excludes(14.0) and a.excludes(10.0)
    assert not a.overlaps(b) and not b.overlaps(a)
    assert a.overlaps(Interval(14.0, 14.0, 14.0, 1, "iqm", method="x"))
    d = a.as_dict()
    assert d == {"point": 12.3, "low": 10.1, "high": 14.0, "n": 5, "statistic": "iqm", "level": 0.95,
                 "method": "stratified bootstrap, 2000 reps"}
    iv = aggregate(np.arange(10.0), "mean", reps=100)
    assert all(type(iv.as_dict()[k]) is float for k in ("point", "low", "high", "level"))


def test_band_label():
    assert band_label(3) == "mean ± 95 % Student-t CI, 3 seeds"
    assert band_label(10, "bootstrap", 0.9) == "mean ± 90 % bootstrap CI, 10 seeds"
    assert band_label(1) == "mean, 1 seed (no band)"
    with pytest.raises(ValueError, match="method must be one of"):
        band_label(3, "sem")


@pytest.mark.parametrize("statistic, n, trials", [("iqm", 3, 400), ("mean", 5, 400), ("iqm", 5, 100)])
def test_intervals_cover_95_percent_with_few_runs_too(statistic, n, trials):
    # a plain percentile bootstrap covers ~74 % at n = 3 and ~85 % at n = 5; ours must stay near nominal
    rng = np.random.default_rng(n)
    hits = 0
    for k in range(trials):
        iv = stats.aggregate(rng.normal(1.0, 2.0, n), statistic, reps=1000, seed=k)
        hits += iv.low <= 1.0 <= iv.high      # the IQM of a normal distribution is its mean
    assert 0.88 <= hits / trials <= 0.995


def test_three_runs_get_the_student_t_interval_and_single_runs_never_separate():
    iv = stats.aggregate([1.0, 2.0, 4.0], "iqm")
    half = sps.t.ppf(0.975, 2) * np.std([1.0, 2.0, 4.0], ddof=1) / np.sqrt(3)
    assert iv.point == pytest.approx(7 / 3) and iv.high - iv.point == pytest.approx(half)
    assert "Student-t" in iv.method
    assert stats.compare([1.0], [0.9])["separated"] is False
    assert stats.expanded_level(0.95, 5) > 0.99 and stats.expanded_level(0.95, 1000) == pytest.approx(0.95, abs=1e-3)
