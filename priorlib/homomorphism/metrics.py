"""Is a learned state laid out like the grid, and do learned actions act like the true moves? (chapter 6)

* **Grid structure** (``6.fig6.10``): many observations of one grid cell are the same image, so structure is
  scored on the *mean latent of each cell*. **T** is scikit-learn's trustworthiness of the cell means against the
  cell coordinates (``n_neighbors=4``), **ρ** the Spearman correlation between pairwise latent distances and
  pairwise Euclidean cell distances, and **spread** the mean per-dimension standard deviation of the raw latents
  (a collapse indicator). "Recovers the grid" means T ≥ 0.90 and ρ ≥ 0.80 (spec §7, fixed before any results).
* **Action structure** (``6.fig6.11``): for every (state, action) pair the latent action ψe(s̄, a) and the latent
  transition ΔT̄(s̄, ψe(s̄, a)) are scored by silhouettes labelled by the action, the decoder by its accuracy,
  and the geometry of the transitions by the Procrustes disparity between the per-action mean transition (in the
  transitions' own 2-PC projection) and the true move vectors.
* **Decoder partition**: the share of the latent-action cube [−1, 1]^d decoded to each action — TD3's uniform
  warm-up samples this cube, so an action with a small region is rarely tried.

Degenerate inputs give defined numbers, never NaN: identical latents (collapse) score ρ = 0.0 and silhouette 0.0,
and per-action mean transitions that all coincide score the worst Procrustes disparity, 1.0. (T of collapsed
latents is finite but meaningless — every neighbour ties — so read it together with spread.) On a grid even an
exact copy scores T and ρ a hair under 1 (≈ 0.9998 on 14 × 14), because grid distances tie.

Callers pass numpy arrays; nothing here needs torch.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["ActionStructure", "GridStructure", "action_structure", "cell_means", "decoder_partition",
           "grid_structure", "pc_ranges", "recovers_grid"]


def _rows(x: object, name: str, min_rows: int = 1, cols: int | None = None) -> np.ndarray:
    """``x`` as a finite float (N, d) array, or a ValueError naming ``name``."""
    a = np.asarray(x, dtype=float)
    if a.ndim != 2:
        raise ValueError(f"{name} must be a 2-D (N, d) array, got shape {a.shape}")
    if cols is not None and a.shape[1] != cols:
        raise ValueError(f"{name} must have {cols} columns, got shape {a.shape}")
    if a.shape[1] < 1 or len(a) < min_rows:
        raise ValueError(f"{name} needs at least {min_rows} rows and 1 column, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains NaN or inf")
    return a


def _labels(x: object, name: str, n: int) -> np.ndarray:
    """``x`` as an integer (n,) label array, or a ValueError naming ``name``."""
    a = np.asarray(x)
    if a.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {a.shape}")
    if a.dtype.kind not in "biu":
        f = a.astype(float)
        if not np.all(np.isfinite(f)) or np.any(f != np.round(f)):
            raise ValueError(f"{name} must hold integer labels (no NaN, no fractions)")
    return a.astype(np.int64)


def _spearman(x: np.ndarray, y: np.ndarray) -> float:
    """Spearman's ρ, or 0.0 where it is undefined (either side constant)."""
    from scipy.stats import spearmanr

    if np.ptp(x) == 0 or np.ptp(y) == 0:
        return 0.0
    return float(spearmanr(x, y).statistic)


def _silhouette(x: np.ndarray, labels: np.ndarray) -> float:
    """Silhouette of ``x`` labelled by ``labels``, or 0.0 if every point of ``x`` is the same."""
    from sklearn.metrics import silhouette_score

    if np.all(np.ptp(x, axis=0) == 0):
        return 0.0
    return float(silhouette_score(x, labels))


# ----------------------------------------------------------------------------------------------- grid structure

def cell_means(latents: np.ndarray, cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct cells (M, 2), sorted lexicographically, and the mean latent of each (M, d)."""
    z = _rows(latents, "latents")
    c = _rows(cells, "cells", cols=2)
    if len(c) != len(z):
        raise ValueError(f"latents ({len(z)} rows) and cells ({len(c)} rows) differ in length")
    unique, inverse = np.unique(c, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    sums = np.zeros((len(unique), z.shape[1]))
    np.add.at(sums, inverse, z)
    return unique, sums / np.bincount(inverse, minlength=len(unique))[:, None]


@dataclass(frozen=True)
class GridStructure:
    """T, ρ and spread of one latent space over a grid (``6.fig6.10``)."""

    trustworthiness: float   # sklearn trustworthiness(cell_xy, cell_mean_latent, n_neighbors)
    rank_correlation: float  # Spearman ρ of pairwise latent vs cell distances; 0.0 when the latents are constant
    spread: float            # mean per-dimension std of the raw latents (collapse indicator)
    n_cells: int             # distinct cells scored


def grid_structure(latents: np.ndarray, cells: np.ndarray, n_neighbors: int = 4) -> GridStructure:
    """Trustworthiness and rank correlation of the per-cell mean latents against the cells, and the latent spread."""
    from scipy.spatial.distance import pdist
    from sklearn.manifold import trustworthiness

    xy, mean = cell_means(latents, cells)
    if not isinstance(n_neighbors, (int, np.integer)) or n_neighbors < 1:
        raise ValueError(f"n_neighbors must be a positive integer, got {n_neighbors!r}")
    if len(xy) <= 2 * n_neighbors:
        raise ValueError(f"cells has {len(xy)} distinct cells; n_neighbors={n_neighbors} needs more than "
                         f"{2 * n_neighbors}")
    t = float(trustworthiness(xy, mean, n_neighbors=int(n_neighbors)))
    rho = _spearman(pdist(mean), pdist(xy))
    spread = float(np.asarray(latents, dtype=float).std(axis=0).mean())
    return GridStructure(trustworthiness=t, rank_correlation=rho, spread=spread, n_cells=len(xy))


def recovers_grid(structure: GridStructure, t_min: float = 0.90, rho_min: float = 0.80) -> bool:
    """Whether a latent space "recovers the grid": T ≥ t_min and ρ ≥ rho_min (spec §7)."""
    return bool(structure.trustworthiness >= t_min and structure.rank_correlation >= rho_min)


# --------------------------------------------------------------------------------------------- action structure

@dataclass(frozen=True)
class ActionStructure:
    """Decoder accuracy, silhouettes and Procrustes disparity of the latent actions (``6.fig6.11``)."""

    decoder_accuracy: float | None  # share of pairs with decoded == action; None when no decoded actions given
    silhouette_actions: float       # silhouette of ψe(s̄, a) labelled by a; 0.0 when all ψe coincide
    silhouette_transitions: float   # silhouette of ΔT̄ labelled by a; 0.0 when all ΔT̄ coincide
    procrustes_disparity: float     # vs the true moves, ΔT̄ means in 2-PC projection; 1.0 if they coincide
    n_pairs: int
    n_actions: int


def action_structure(latent_actions: np.ndarray, transitions: np.ndarray, actions: np.ndarray,
                     true_moves: np.ndarray, decoded: np.ndarray | None = None) -> ActionStructure:
    """Silhouettes of latent actions and transitions by action, decoder accuracy, and Procrustes to the true moves."""
    from scipy.spatial import procrustes
    from sklearn.decomposition import PCA

    psi = _rows(latent_actions, "latent_actions", min_rows=3)
    dt = _rows(transitions, "transitions", min_rows=3)
    if len(dt) != len(psi):
        raise ValueError(f"latent_actions ({len(psi)} rows) and transitions ({len(dt)} rows) differ in length")
    if dt.shape[1] < 2:
        raise ValueError(f"transitions needs at least 2 columns for its 2-PC projection, got shape {dt.shape}")
    moves = _rows(true_moves, "true_moves", min_rows=2, cols=2)
    if np.all(np.ptp(moves, axis=0) == 0):
        raise ValueError("true_moves are all the same vector")
    a = _labels(actions, "actions", len(psi))
    k = len(moves)
    if a.min() < 0 or a.max() >= k:
        raise ValueError(f"actions must lie in [0, {k}) (one row of true_moves per action), "
                         f"got [{a.min()}, {a.max()}]")
    counts = np.bincount(a, minlength=k)
    if np.any(counts == 0):
        raise ValueError(f"actions never contains label(s) {np.flatnonzero(counts == 0).tolist()}")
    if not k < len(a):
        raise ValueError(f"silhouettes need fewer action labels ({k}) than pairs ({len(a)})")

    accuracy = None
    if decoded is not None:
        accuracy = float(np.mean(_labels(decoded, "decoded", len(a)) == a))

    disparity = 1.0            # the worst, kept when the transitions do not separate the actions at all
    if np.any(np.ptp(dt, axis=0) > 0):
        proj = PCA(n_components=2).fit_transform(dt)
        means = np.zeros((k, 2))
        np.add.at(means, a, proj)
        means /= counts[:, None]
        if not np.allclose(means, means[0], rtol=0.0, atol=1e-12 * float(np.abs(dt).max())):
            disparity = float(procrustes(moves, means)[2])
    return ActionStructure(decoder_accuracy=accuracy, silhouette_actions=_silhouette(psi, a),
                           silhouette_transitions=_silhouette(dt, a), procrustes_disparity=disparity,
                           n_pairs=len(a), n_actions=k)


def decoder_partition(decode: Callable[[np.ndarray], np.ndarray], n_actions: int, dim: int = 5,
                      n: int = 100_000, seed: int = 0) -> np.ndarray:
    """Share of n uniform samples of [−1, 1]^dim that ``decode`` maps to each of n_actions actions (sums to 1)."""
    if not isinstance(n_actions, (int, np.integer)) or n_actions < 1:
        raise ValueError(f"n_actions must be a positive integer, got {n_actions!r}")
    if not isinstance(dim, (int, np.integer)) or dim < 1:
        raise ValueError(f"dim must be a positive integer, got {dim!r}")
    if not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    x = np.random.default_rng(seed).uniform(-1.0, 1.0, size=(int(n), int(dim))).astype(np.float32)
    a = _labels(decode(x), "decode(x)", int(n))
    if a.min() < 0 or a.max() >= n_actions:
        raise ValueError(f"decode(x) returned actions in [{a.min()}, {a.max()}], outside [0, {n_actions})")
    return np.bincount(a, minlength=int(n_actions)) / float(n)


# ------------------------------------------------------------------------------------------------- PC ranges

def pc_ranges(latents: np.ndarray, k: int = 3) -> np.ndarray:
    """The (min, max) of each of the first k principal-component scores of the latents, as a (k, 2) array."""
    z = _rows(latents, "latents", min_rows=3)
    if not isinstance(k, (int, np.integer)) or not 1 <= k <= min(z.shape):
        raise ValueError(f"k must be an integer in [1, {min(z.shape)}] for latents of shape {z.shape}, got {k!r}")
    from priorlib.srl.metrics import principal_components

    pcs = principal_components(z, n=int(k))
    return np.column_stack([pcs.min(axis=0), pcs.max(axis=0)])
