"""Grid structure (T, ρ, spread), action structure (silhouettes, Procrustes), decoder partition and PC ranges on
cases with known answers."""

import numpy as np
import pytest

from priorlib.homomorphism.metrics import (ActionStructure, GridStructure, action_structure, cell_means,
                                           decoder_partition, grid_structure, pc_ranges, recovers_grid)

GRID = np.array([(x, y) for x in range(14) for y in range(14)], dtype=float)          # G14's 196 cells
MOVES = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])                   # (dx, dy) per action


def _orthonormal(rng: np.random.Generator, rows: int, cols: int) -> np.ndarray:
    q, _ = np.linalg.qr(rng.normal(size=(rows, rows)))
    return q[:, :cols].T                                       # (cols, rows) with orthonormal rows


def _rotation(angle: float) -> np.ndarray:
    return np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])


def _grid_observations(rng: np.random.Generator, repeats: int = 3) -> np.ndarray:
    cells = np.repeat(GRID, repeats, axis=0)
    return cells[rng.permutation(len(cells))]


# --------------------------------------------------------------------------------------------------- cell means

def test_cell_means_averages_repeated_observations_and_sorts_cells():
    cells = np.array([[2, 1], [0, 3], [2, 1], [0, 0], [0, 3], [0, 3]])
    latents = np.array([[1.0, 2.0], [0.0, 0.0], [3.0, 4.0], [5.0, 5.0], [3.0, 3.0], [6.0, 6.0]])
    xy, mean = cell_means(latents, cells)
    np.testing.assert_array_equal(xy, [[0, 0], [0, 3], [2, 1]])
    np.testing.assert_allclose(mean, [[5.0, 5.0], [3.0, 3.0], [2.0, 3.0]])


def test_cell_means_is_independent_of_the_observation_order(rng):
    cells = _grid_observations(rng)
    latents = rng.normal(size=(len(cells), 4))
    perm = rng.permutation(len(cells))
    xy1, m1 = cell_means(latents, cells)
    xy2, m2 = cell_means(latents[perm], cells[perm])
    np.testing.assert_array_equal(xy1, GRID)
    np.testing.assert_array_equal(xy1, xy2)
    np.testing.assert_allclose(m1, m2)


# ------------------------------------------------------------------------------------------------ grid structure

def test_a_rotated_scaled_translated_embedded_grid_recovers(rng):
    cells = _grid_observations(rng)
    plane = cells @ _rotation(0.7).T * 0.37 + np.array([3.0, -1.5])
    latents = plane @ _orthonormal(rng, 10, 2) + 0.2          # embedded in 10-D, shifted
    s = grid_structure(latents, cells)
    assert isinstance(s, GridStructure) and s.n_cells == 196
    assert s.trustworthiness > 0.99
    assert s.rank_correlation > 0.99
    assert s.spread > 0
    assert recovers_grid(s)


def test_zero_padded_grid_scores_one_up_to_tie_breaking(rng):
    cells = _grid_observations(rng, repeats=1)
    latents = np.hstack([2.5 * cells, np.zeros((len(cells), 8))])
    s = grid_structure(latents, cells)
    assert s.trustworthiness > 0.999     # not exactly 1: grid distances tie, and the two rankings break ties apart
    assert s.rank_correlation == pytest.approx(1.0)


def test_noise_latents_do_not_recover(rng):
    cells = _grid_observations(rng)
    s = grid_structure(rng.normal(size=(len(cells), 10)), cells)
    assert s.trustworthiness < 0.6                             # measured ≈ 0.48–0.50 over five seeds
    assert abs(s.rank_correlation) < 0.2                       # measured |ρ| < 0.02
    assert not recovers_grid(s)


def test_collapsed_latents_give_zero_spread_and_zero_rank_correlation_without_nan(rng):
    cells = _grid_observations(rng)
    with np.errstate(all="raise"):
        s = grid_structure(np.zeros((len(cells), 10)), cells)
    assert s.spread == 0.0
    assert s.rank_correlation == 0.0
    assert np.isfinite(s.trustworthiness)
    assert not recovers_grid(s)


def test_recovers_grid_thresholds_are_inclusive():
    assert recovers_grid(GridStructure(0.90, 0.80, 1.0, 196))
    assert not recovers_grid(GridStructure(0.8999, 0.95, 1.0, 196))
    assert not recovers_grid(GridStructure(0.95, 0.7999, 1.0, 196))
    assert recovers_grid(GridStructure(0.85, 0.7, 1.0, 196), t_min=0.85, rho_min=0.7)


def test_spread_is_computed_on_the_raw_latents_not_the_cell_means(rng):
    cells = _grid_observations(rng)
    latents = np.hstack([cells, rng.normal(size=(len(cells), 1))])
    expected = latents.std(axis=0).mean()
    assert grid_structure(latents, cells).spread == pytest.approx(expected)


@pytest.mark.parametrize("latents, cells, name", [
    (np.zeros((10, 3)), np.zeros((9, 2)), "differ in length"),
    (np.zeros(10), np.zeros((10, 2)), "latents"),
    (np.zeros((10, 3)), np.zeros((10, 3)), "cells"),
    (np.full((10, 3), np.nan), np.zeros((10, 2)), "latents contains NaN"),
    (np.zeros((10, 3)), np.full((10, 2), np.nan), "cells contains NaN"),
])
def test_grid_structure_rejects_bad_inputs(latents, cells, name):
    with pytest.raises(ValueError, match=name):
        grid_structure(latents, cells)


def test_grid_structure_needs_more_cells_than_twice_n_neighbors():
    cells = GRID[:8]
    with pytest.raises(ValueError, match="n_neighbors"):
        grid_structure(cells.copy(), cells, n_neighbors=4)
    with pytest.raises(ValueError, match="n_neighbors"):
        grid_structure(GRID.copy(), GRID, n_neighbors=0)


# ---------------------------------------------------------------------------------------------- action structure

def _pairs(rng: np.random.Generator, n_states: int = 50):
    """ψe: 4 tight clusters in 5-D; ΔT̄: a rotated, scaled, shifted copy of the true move, embedded in 10-D."""
    actions = np.tile(np.arange(4), n_states)
    centres = rng.uniform(-1, 1, size=(4, 5))
    psi = centres[actions] + 0.01 * rng.normal(size=(len(actions), 5))
    moves = MOVES[actions] @ _rotation(1.1).T * 0.2
    dt = moves @ _orthonormal(rng, 10, 2) + 0.05 + 1e-3 * rng.normal(size=(len(actions), 10))
    return psi, dt, actions


def test_action_structure_of_clean_latent_actions(rng):
    psi, dt, actions = _pairs(rng)
    s = action_structure(psi, dt, actions, MOVES, decoded=actions.copy())
    assert isinstance(s, ActionStructure) and (s.n_pairs, s.n_actions) == (200, 4)
    assert s.decoder_accuracy == 1.0
    assert s.silhouette_actions > 0.9
    assert s.silhouette_transitions > 0.9
    assert s.procrustes_disparity < 0.01


def test_action_structure_with_shuffled_labels_scores_badly(rng):
    psi, dt, actions = _pairs(rng)
    clean = action_structure(psi, dt, actions, MOVES)
    shuffled = rng.permutation(actions)
    s = action_structure(psi, dt, shuffled, MOVES, decoded=actions)
    assert clean.decoder_accuracy is None
    assert s.decoder_accuracy < 0.5
    assert s.silhouette_actions < 0.1
    assert s.silhouette_transitions < 0.1
    assert s.procrustes_disparity > 10 * max(clean.procrustes_disparity, 1e-3)


def test_decoder_accuracy_counts_the_share_of_correct_pairs(rng):
    psi, dt, actions = _pairs(rng)
    decoded = actions.copy()
    decoded[:20] = (decoded[:20] + 1) % 4
    assert action_structure(psi, dt, actions, MOVES, decoded=decoded).decoder_accuracy == pytest.approx(0.9)


def test_procrustes_ignores_a_reflection_of_the_moves(rng):
    psi, dt, actions = _pairs(rng)
    s = action_structure(psi, dt, actions, MOVES * np.array([-1.0, 1.0]))
    assert s.procrustes_disparity < 0.01


def test_constant_latent_actions_and_transitions_score_zero_silhouette_and_worst_disparity(rng):
    actions = np.tile(np.arange(4), 10)
    with np.errstate(all="raise"):
        s = action_structure(np.ones((40, 5)), np.zeros((40, 10)), actions, MOVES)
    assert s.silhouette_actions == 0.0
    assert s.silhouette_transitions == 0.0
    assert s.procrustes_disparity == 1.0


@pytest.mark.parametrize("change, name", [
    (lambda p, d, a, m: (p[:-1], d, a, m), "differ in length"),
    (lambda p, d, a, m: (p[:, 0], d, a, m), "latent_actions"),
    (lambda p, d, a, m: (p, d[:, :1], a, m), "transitions"),
    (lambda p, d, a, m: (p, np.where(np.arange(len(d))[:, None] == 3, np.nan, d), a, m), "transitions contains NaN"),
    (lambda p, d, a, m: (p, d, a[:-1], m), "actions"),
    (lambda p, d, a, m: (p, d, a + 0.5, m), "actions"),
    (lambda p, d, a, m: (p, d, a, m[:3]), r"actions must lie in \[0, 3\)"),
    (lambda p, d, a, m: (p, d, np.where(a == 2, 1, a), m), r"label\(s\) \[2\]"),
    (lambda p, d, a, m: (p, d, a, m[:, :1]), "true_moves"),
])
def test_action_structure_rejects_bad_inputs(rng, change, name):
    args = change(*_pairs(rng, n_states=5), MOVES)
    with pytest.raises(ValueError, match=name):
        action_structure(*args)


def test_action_structure_rejects_bad_decoded_and_too_few_pairs(rng):
    psi, dt, actions = _pairs(rng, n_states=5)
    with pytest.raises(ValueError, match="decoded"):
        action_structure(psi, dt, actions, MOVES, decoded=actions[:-1])
    with pytest.raises(ValueError, match="fewer action labels"):
        action_structure(psi[:4], dt[:4], actions[:4], MOVES)


# --------------------------------------------------------------------------------------------- decoder partition

def test_decoder_partition_of_a_half_space_split():
    share = decoder_partition(lambda x: (x[:, 0] > 0).astype(int), n_actions=2)
    assert share.shape == (2,)
    assert share.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(share, [0.5, 0.5], atol=0.01)


def test_decoder_partition_of_an_argmax_decoder_is_a_third_each_and_leaves_unused_actions_at_zero():
    share = decoder_partition(lambda x: np.argmax(x[:, :3], 1), n_actions=4)
    np.testing.assert_allclose(share[:3], 1 / 3, atol=0.01)
    assert share[3] == 0.0
    assert share.sum() == pytest.approx(1.0)


def test_decoder_partition_samples_the_cube_reproducibly():
    seen = {}

    def decode(x):
        seen["x"] = x
        return np.zeros(len(x), dtype=int)

    a = decoder_partition(decode, n_actions=1, dim=3, n=1000, seed=7)
    x = seen["x"]
    assert x.shape == (1000, 3) and x.min() >= -1 and x.max() <= 1
    np.testing.assert_array_equal(a, [1.0])
    decoder_partition(decode, n_actions=1, dim=3, n=1000, seed=7)
    np.testing.assert_array_equal(seen["x"], x)


@pytest.mark.parametrize("decode, name", [
    (lambda x: np.zeros(len(x) - 1, dtype=int), "decode"),
    (lambda x: np.full(len(x), 5), "outside"),
    (lambda x: x[:, 0], "integer"),
])
def test_decoder_partition_rejects_bad_decoders(decode, name):
    with pytest.raises(ValueError, match=name):
        decoder_partition(decode, n_actions=4, n=100)


def test_decoder_partition_rejects_bad_arguments():
    with pytest.raises(ValueError, match="n_actions"):
        decoder_partition(lambda x: np.zeros(len(x), int), n_actions=0)
    with pytest.raises(ValueError, match="dim"):
        decoder_partition(lambda x: np.zeros(len(x), int), n_actions=1, dim=0)


# ------------------------------------------------------------------------------------------------------ PC ranges

def test_pc_ranges_of_a_known_cloud(rng):
    z = np.zeros((4, 3))
    z[:, 0] = [-3.0, -1.0, 1.0, 3.0]                           # PC1 along x, centred
    z[:, 1] = [0.5, -0.5, -0.5, 0.5]                           # PC2 along y
    r = pc_ranges(z, k=2)
    assert r.shape == (2, 2)
    np.testing.assert_allclose(np.sort(np.abs(r[0])), [3.0, 3.0])
    np.testing.assert_allclose(np.sort(np.abs(r[1])), [0.5, 0.5])
    assert np.all(r[:, 0] <= r[:, 1])


def test_pc_ranges_rejects_bad_inputs(rng):
    with pytest.raises(ValueError, match="k must be"):
        pc_ranges(rng.normal(size=(10, 2)), k=3)
    with pytest.raises(ValueError, match="latents"):
        pc_ranges(np.array([[0.0, np.nan], [1.0, 1.0], [2.0, 2.0]]))
