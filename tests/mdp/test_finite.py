import numpy as np
import pytest
import scipy.sparse as sp

from priorlib.mdp import FiniteMDP, random_mdp


def _two_state(P=None, R=None, gamma=0.9, terminal=None):
    P = np.array([[[0.5, 0.5], [0.0, 1.0]]]) if P is None else P
    R = np.zeros((2, 1)) if R is None else R
    return FiniteMDP(P, R, gamma, terminal=terminal)


def test_rows_must_sum_to_one():
    with pytest.raises(ValueError, match=r"rows must sum to 1.*P\[0, 0, :\]"):
        _two_state(P=np.array([[[0.5, 0.4], [0.0, 1.0]]]))


def test_negative_probability_is_named():
    with pytest.raises(ValueError, match="negative probabilities, first at action 0, state 0"):
        _two_state(P=np.array([[[1.5, -0.5], [0.0, 1.0]]]))


@pytest.mark.parametrize("gamma", [-0.1, 1.5, float("nan")])
def test_gamma_out_of_range(gamma):
    with pytest.raises(ValueError, match="gamma must lie in"):
        _two_state(gamma=gamma)


def test_gamma_one_needs_terminal_states():
    with pytest.raises(ValueError, match="gamma = 1 needs terminal states"):
        _two_state(gamma=1.0)
    _two_state(gamma=1.0, terminal=np.array([False, True]))  # episodic: allowed


def test_bad_shapes_are_named():
    with pytest.raises(ValueError, match=r"P must have shape \(A, S, S\)"):
        FiniteMDP(np.ones((2, 3)), np.zeros((3, 2)), 0.9)
    with pytest.raises(ValueError, match=r"R must have shape \(S, A\) = \(2, 1\)"):
        _two_state(R=np.zeros((1, 2)))


def test_terminal_must_be_absorbing_with_zero_reward():
    with pytest.raises(ValueError, match="terminal state 0 is not absorbing"):
        _two_state(terminal=np.array([True, False]))
    with pytest.raises(ValueError, match="terminal state 1 must have zero reward"):
        _two_state(R=np.array([[0.0], [1.0]]), terminal=np.array([False, True]))


def test_per_transition_reward_gives_expected_reward():
    P = np.array([[[0.25, 0.75], [0.0, 1.0]]])
    r = np.array([[[4.0, 8.0], [0.0, 0.0]]])
    mdp = FiniteMDP(P, r, 0.9, terminal=np.array([False, True]))
    assert mdp.reward[0, 0] == pytest.approx(0.25 * 4 + 0.75 * 8)


def test_sparse_and_dense_agree(rng):
    dense = random_mdp(6, 3, 0.9, rng, branching=2)
    P = [sp.csr_matrix(dense.dense_P()[a]) for a in range(3)]
    sparse = FiniteMDP(P, dense.reward, 0.9)
    V = rng.normal(size=6)
    np.testing.assert_allclose(sparse.backup(V), dense.backup(V), atol=1e-12)
    assert sparse.sparse and not dense.sparse
