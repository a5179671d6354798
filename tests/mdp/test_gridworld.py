import numpy as np
import pytest

from priorlib.mdp import ACTIONS, GridWorld, optimal_action_mask, thesis_gridworld, value_iteration


def test_thesis_grid_structure():
    g = thesis_gridworld()
    mdp = g.to_mdp()
    assert (mdp.n_states, mdp.n_actions) == (8, 4)
    s, t = g.state_of((0, 0)), g.state_of(g.target)
    P = mdp.dense_P()
    right = ACTIONS.index("right")
    assert P[right, s, t] == pytest.approx(0.9)
    assert P[right, s, s] == pytest.approx(0.1)  # a failed move stays
    assert mdp.reward[s, right] == pytest.approx(0.9 * 10 + 0.1 * -1)
    assert mdp.terminal[t] and mdp.terminal.sum() == 1


def test_optimal_policy_matches_the_text():
    g = thesis_gridworld()
    mask = optimal_action_mask(value_iteration(g.to_mdp()).Q)
    for cell, action in {(0, 2): "up", (0, 1): "up", (0, 0): "right"}.items():
        assert [ACTIONS[a] for a in np.flatnonzero(mask[g.state_of(cell)])] == [action]


def test_deterministic_values_are_geometric():
    # deterministic moves, γ = 0.9: one step from the target is worth 10, two steps −1 + 0.9·10 = 8
    g = thesis_gridworld(success_prob=1.0)
    V = value_iteration(g.to_mdp()).V
    assert V[g.state_of((0, 0))] == pytest.approx(10.0)
    assert V[g.state_of((0, 1))] == pytest.approx(8.0)
    assert V[g.state_of((1, 2))] == pytest.approx(-1 + 0.9 * (-1 + 0.9 * (-1 + 0.9 * 10)))


def test_slip_failure_spreads_to_other_directions():
    g = GridWorld(3, 3, target=(2, 2), success_prob=0.7, failure="slip")
    P = g.to_mdp().dense_P()
    c = g.state_of((1, 1))
    up = ACTIONS.index("up")
    assert P[up, c, g.state_of((1, 0))] == pytest.approx(0.7)
    for cell in [(1, 2), (0, 1), (2, 1)]:
        assert P[up, c, g.state_of(cell)] == pytest.approx(0.1)


def test_sparse_grid_matches_dense():
    g = GridWorld(6, 5, target=(5, 4), obstacles=frozenset({(2, 2), (3, 1)}))
    np.testing.assert_allclose(g.to_mdp(sparse=True).dense_P(), g.to_mdp(sparse=False).dense_P())
    np.testing.assert_allclose(value_iteration(g.to_mdp(sparse=True)).V, value_iteration(g.to_mdp(sparse=False)).V)


@pytest.mark.parametrize("kwargs, message", [
    ({"target": (1, 1), "obstacles": frozenset({(1, 1)})}, r"target \(1, 1\) lies inside an obstacle"),
    ({"target": (5, 0)}, r"target \(5, 0\) lies outside the 3x3 grid"),
    ({"target": (0, 0), "obstacles": frozenset({(3, 3)})}, r"obstacle \(3, 3\) lies outside"),
    ({"target": (0, 0), "success_prob": 1.2}, "success_prob must lie in"),
    ({"target": (0, 0), "failure": "teleport"}, "unknown failure mode 'teleport'; allowed: stay, slip"),
])
def test_invalid_grids_are_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        GridWorld(3, 3, **kwargs)


def test_zero_size_grid():
    with pytest.raises(ValueError, match="grid size must be positive"):
        GridWorld(0, 3, target=(0, 0))
