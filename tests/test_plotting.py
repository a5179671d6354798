import matplotlib.pyplot as plt
import numpy as np
import pytest

from priorlib.plotting import mean_band, savefig, smooth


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
    assert np.all(lo < mean) and np.all(hi > mean)
    np.testing.assert_allclose(smooth(np.array([1.0, 3.0, 5.0, 7.0]), 2), [1.0, 2.0, 4.0, 6.0])
