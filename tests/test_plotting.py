import matplotlib.pyplot as plt
import numpy as np
import pytest
from scipy import stats as sps

from priorlib.plotting import mean_band, plot_band, savefig, smooth
from priorlib.stats import curve_band


def test_png_has_no_timestamp_or_software_metadata(tmp_path):
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    a, b = savefig(fig, tmp_path / "a.png"), savefig(fig, tmp_path / "b.png")
    data = a.read_bytes()
    assert b"tIME" not in data and b"Software" not in data
    assert data == b.read_bytes()
    with pytest.raises(ValueError, match="must end in .png"):
        savefig(fig, tmp_path / "a.jpg")


def test_mean_band_and_smooth():
    mean, lo, hi = mean_band(np.array([[0.0, 2.0], [2.0, 4.0]]))
    np.testing.assert_allclose(mean, [1.0, 3.0])
    # two seeds: half width t_{0.975,1} * sem = 12.706 * 1
    np.testing.assert_allclose(hi - mean, sps.t.ppf(0.975, 1) * 1.0)
    np.testing.assert_allclose(mean - lo, sps.t.ppf(0.975, 1) * 1.0)
    np.testing.assert_allclose(smooth(np.array([1.0, 3.0, 5.0, 7.0]), 2), [1.0, 2.0, 4.0, 6.0])


def test_mean_band_is_student_t_not_normal():
    curves = np.array([[0.0, 1.0], [1.0, 3.0], [3.0, 2.0]])
    mean, lo, hi = mean_band(curves)
    sem = curves.std(axis=0, ddof=1) / np.sqrt(3)
    np.testing.assert_allclose(hi - mean, sps.t.ppf(0.975, 2) * sem)  # ≈ 2.2 × the old 1.96·sem
    for u, v in zip(mean_band(curves, method="bootstrap"), curve_band(curves, method="bootstrap")):
        np.testing.assert_array_equal(u, v)


def test_plot_band_draws_the_t_band():
    curves = np.array([[0.0, 1.0, 2.0], [1.0, 3.0, 2.5], [3.0, 2.0, 4.0]])
    x = np.arange(3)
    fig, ax = plt.subplots()
    plot_band(ax, x, curves, "m", color="#1f77b4")
    _, lo, hi = curve_band(curves, "t")
    ys = ax.collections[0].get_paths()[0].vertices[:, 1]
    assert ys.min() == pytest.approx(lo.min()) and ys.max() == pytest.approx(hi.max())
    np.testing.assert_allclose(ax.lines[0].get_ydata(), curves.mean(axis=0))
    plt.close(fig)


def test_a_short_run_draws_its_curve_with_a_smaller_window():
    from priorlib.plotting import display_window

    assert display_window(100, 500) == 100 and display_window(100, 100) == 100    # the thesis's window where it fits
    assert display_window(100, 31) == 10 and display_window(50, 2) == 1


def test_identical_curves_are_found_by_value():
    import numpy as np

    from priorlib.plotting import identical_to

    drawn = [("sparse", np.array([0.1, 0.2, np.nan])), ("oracle", np.array([0.3, 0.4, 0.5]))]
    assert identical_to(drawn, np.array([0.1, 0.2, np.nan])) == "sparse"
    assert identical_to(drawn, np.array([0.3, 0.4, 0.6])) is None and identical_to(drawn, np.array([0.3])) is None
