"""GTC, KNN-MSE, LRE and the PCA summary on cases with known answers."""

import numpy as np
import pytest

from priorlib.srl import correlation_table, gtc, knn_mse, lre, pca_summary, tsne_embedding


def test_gtc_is_one_for_a_permuted_scaled_copy_and_near_zero_for_noise(rng):
    true = rng.normal(size=(2000, 3))
    learned = np.column_stack([-2.0 * true[:, 2], 5.0 * true[:, 0] + 1.0, 0.3 * true[:, 1], rng.normal(size=2000)])
    assert gtc(learned, true) == pytest.approx(1.0)
    assert gtc(rng.normal(size=(2000, 4)), true) < 0.1


def test_gtc_does_not_count_true_true_correlations(rng):
    t = rng.normal(size=(1000, 1))
    true = np.column_stack([t, t])                 # two perfectly correlated true dimensions
    assert gtc(rng.normal(size=(1000, 2)), true) < 0.15


def test_lre_is_zero_for_a_linear_map_and_large_for_noise(rng):
    true = rng.normal(size=(1000, 2))
    learned = true @ np.array([[2.0, -1.0, 0.5], [0.3, 4.0, 1.0]]) + 3.0
    assert lre(learned, true) == pytest.approx(0.0, abs=1e-12)
    assert lre(rng.normal(size=(1000, 3)), true) > 0.8


def test_knn_mse_on_a_hand_computed_toy_case():
    learned = np.array([[0.0], [1.0], [10.0], [11.0]])
    true = np.array([[0.0], [2.0], [5.0], [8.0]])
    # nearest neighbours in learned space: 0<->1, 2<->3; squared true distances 4, 4, 9, 9
    assert knn_mse(learned, true, k=1) == pytest.approx((4 + 4 + 9 + 9) / 4)


def test_pca_counts_components_for_95_percent(rng):
    z = rng.normal(size=(3000, 2))
    learned = np.column_stack([z, z @ [1.0, 1.0], 1e-3 * rng.normal(size=3000)])   # rank ~2
    out = pca_summary(learned)
    assert out["uncorrelated_components"] == 2
    assert sum(out["explained_variance_ratio"]) == pytest.approx(1.0)


def test_correlation_table_and_tsne(rng):
    pcs = rng.normal(size=(300, 2))
    table = correlation_table(pcs, {"x": 2 * pcs[:, 0], "y": -pcs[:, 1]})
    assert table["x"][0] == pytest.approx(1.0) and table["y"][1] == pytest.approx(-1.0)
    emb = tsne_embedding(pcs[:60], seed=0)
    assert emb.shape == (60, 2)


def test_bad_input_is_refused(rng):
    with pytest.raises(ValueError, match="differ in number"):
        gtc(rng.normal(size=(10, 2)), rng.normal(size=(9, 2)))
    with pytest.raises(ValueError, match="NaN"):
        lre(np.full((10, 2), np.nan), rng.normal(size=(10, 2)))
    with pytest.raises(ValueError, match="k must be"):
        knn_mse(rng.normal(size=(5, 2)), rng.normal(size=(5, 2)), k=5)
