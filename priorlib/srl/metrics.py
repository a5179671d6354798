"""How good is a learned state? GTC, KNN-MSE, LRE, PCA summaries, correlation tables and t-SNE embeddings.

* **GTC** (ground-truth correlation, S-RL Toolbox): for each true-state dimension, the largest absolute
  Pearson correlation with any learned dimension, averaged over true dimensions. Only the cross block
  of the correlation matrix is used — the S-RL Toolbox's implementation also scans the ground-truth /
  ground-truth block, which lets a true dimension "correlate" with itself; we do not.
* **KNN-MSE**: neighbours are found in the learned space (k nearest, the sample itself excluded) and
  the squared error ‖s_i − s_j‖² between their *true* states is averaged.
* **LRE** (linear reconstruction error): the thesis reports it but never defines it; here it is the mean
  squared error, on a held-out split, of an ordinary least-squares regression from the learned state to
  the true state (scikit-learn), averaged over true dimensions.
* **Uncorrelated components** (Table 4.1): principal components are uncorrelated by construction, so we
  count how many are needed to explain ``variance`` (95 %) of the learned state's variance.
"""

from __future__ import annotations

import numpy as np


def _check(learned: np.ndarray, true: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray | None]:
    s = np.asarray(learned, dtype=float)
    if s.ndim != 2 or len(s) < 3:
        raise ValueError(f"learned states must be an (N >= 3, d) array, got shape {s.shape}")
    if not np.all(np.isfinite(s)):
        raise ValueError("learned states contain NaN or inf")
    if true is None:
        return s, None
    t = np.asarray(true, dtype=float)
    if t.ndim == 1:
        t = t[:, None]
    if len(t) != len(s):
        raise ValueError(f"learned ({len(s)}) and true ({len(t)}) states differ in number")
    return s, t


def gtc(learned: np.ndarray, true: np.ndarray) -> float:
    """Mean over true dimensions of the largest |correlation| with a learned dimension (constant dims count 0)."""
    s, t = _check(learned, true)
    sz = (s - s.mean(0)) / np.where(s.std(0) > 0, s.std(0), np.inf)
    tz = (t - t.mean(0)) / np.where(t.std(0) > 0, t.std(0), np.inf)
    cross = tz.T @ sz / len(s)             # (true dims, learned dims)
    return float(np.abs(cross).max(axis=1).mean())


def knn_mse(learned: np.ndarray, true: np.ndarray, k: int = 5) -> float:
    """Mean squared true-state distance to the k nearest neighbours in learned space."""
    from sklearn.neighbors import NearestNeighbors

    s, t = _check(learned, true)
    if not 1 <= k < len(s):
        raise ValueError(f"k must be in [1, {len(s) - 1}], got {k}")
    _, idx = NearestNeighbors(n_neighbors=k + 1).fit(s).kneighbors(s)
    nbrs = idx[:, 1:]                       # drop the sample itself
    return float(np.mean(np.sum((t[:, None, :] - t[nbrs]) ** 2, axis=2)))


def lre(learned: np.ndarray, true: np.ndarray, test_fraction: float = 0.3, seed: int = 0) -> float:
    """Held-out MSE of a linear regression from learned to true state (our definition, see module docs)."""
    from sklearn.linear_model import LinearRegression
    from sklearn.model_selection import train_test_split

    s, t = _check(learned, true)
    if not 0 < test_fraction < 1:
        raise ValueError(f"test_fraction must be in (0, 1), got {test_fraction}")
    s_tr, s_te, t_tr, t_te = train_test_split(s, t, test_size=test_fraction, random_state=seed)
    pred = LinearRegression().fit(s_tr, t_tr).predict(s_te)
    return float(np.mean((pred - t_te) ** 2))


def pca_summary(learned: np.ndarray, variance: float = 0.95) -> dict[str, object]:
    """Explained variance ratios and the number of components needed for ``variance`` of it."""
    from sklearn.decomposition import PCA

    s, _ = _check(learned)
    if not 0 < variance <= 1:
        raise ValueError(f"variance must be in (0, 1], got {variance}")
    ratio = PCA().fit(s).explained_variance_ratio_
    n = int(np.searchsorted(np.cumsum(ratio), variance - 1e-12) + 1)
    return {"explained_variance_ratio": ratio.tolist(), "uncorrelated_components": min(n, len(ratio))}


def principal_components(learned: np.ndarray, n: int = 2) -> np.ndarray:
    """The first n principal-component scores of the learned states."""
    from sklearn.decomposition import PCA

    s, _ = _check(learned)
    return PCA(n_components=min(n, s.shape[1])).fit_transform(s)


def correlation_table(components: np.ndarray, properties: dict[str, np.ndarray]) -> dict[str, list[float]]:
    """Pearson correlation of each component (columns) with each named true property (Table 4.2's layout)."""
    c, _ = _check(components)
    out = {}
    for name, values in properties.items():
        v = np.asarray(values, dtype=float)
        if v.shape != (len(c),):
            raise ValueError(f"property {name!r} has shape {v.shape}, expected ({len(c)},)")
        out[name] = [float(np.corrcoef(c[:, j], v)[0, 1]) if c[:, j].std() > 0 and v.std() > 0 else 0.0
                     for j in range(c.shape[1])]
    return out


def tsne_embedding(learned: np.ndarray, seed: int = 0, perplexity: float = 30.0) -> np.ndarray:
    """A 2-D t-SNE embedding of the learned states (scikit-learn)."""
    from sklearn.manifold import TSNE

    s, _ = _check(learned)
    return TSNE(n_components=2, random_state=seed, perplexity=min(perplexity, (len(s) - 1) / 3),
                init="pca").fit_transform(s)
