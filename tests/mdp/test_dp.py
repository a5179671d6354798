import numpy as np
import pytest

from priorlib.mdp import (
    FiniteMDP,
    bellman_residual,
    policy_evaluation,
    policy_is_optimal,
    policy_iteration,
    random_mdp,
    value_iteration,
)


@pytest.mark.parametrize("seed", range(8))
def test_vi_and_pi_agree_on_random_mdps(seed):
    rng = np.random.default_rng(seed)
    mdp = random_mdp(int(rng.integers(3, 30)), int(rng.integers(2, 6)), float(rng.uniform(0.5, 0.97)), rng,
                     branching=None if seed % 2 else 3)
    vi = value_iteration(mdp, tol=1e-11)
    pi = policy_iteration(mdp)
    assert bellman_residual(mdp, vi.V) < 1e-8
    assert bellman_residual(mdp, pi.V) < 1e-8
    np.testing.assert_allclose(vi.V, pi.V, atol=1e-8)
    assert policy_is_optimal(vi.policy, pi.Q) and policy_is_optimal(pi.policy, vi.Q)


def test_exact_and_iterative_evaluation_agree(rng):
    mdp = random_mdp(10, 3, 0.8, rng)
    pi = rng.dirichlet(np.ones(3), size=10)
    np.testing.assert_allclose(policy_evaluation(mdp, pi), policy_evaluation(mdp, pi, method="iterative"), atol=1e-9)


def test_known_value_of_a_two_state_chain():
    # state 0 pays 1 and stays with p=0.5, else moves to absorbing terminal 1: V(0) = 1 / (1 - 0.5 γ)
    P = np.array([[[0.5, 0.5], [0.0, 1.0]]])
    R = np.array([[1.0], [0.0]])
    mdp = FiniteMDP(P, R, 0.9, terminal=np.array([False, True]))
    vi = value_iteration(mdp)
    assert vi.V[0] == pytest.approx(1 / (1 - 0.45), abs=1e-9)
    assert vi.V[1] == 0.0


def test_unknown_evaluation_method():
    mdp = random_mdp(3, 2, 0.9, np.random.default_rng(0))
    with pytest.raises(ValueError, match="unknown method 'magic'"):
        policy_evaluation(mdp, np.zeros(3, dtype=int), method="magic")


def test_bad_policy_is_named():
    mdp = random_mdp(3, 2, 0.9, np.random.default_rng(0))
    with pytest.raises(ValueError, match="integer actions in \\[0, 2\\)"):
        policy_evaluation(mdp, np.array([0, 1, 5]))


def test_sparse_policy_evaluation_matches_dense():
    from priorlib.mdp import GridWorld
    g = GridWorld(5, 4, target=(4, 3), obstacles=frozenset({(2, 1)}), failure="slip")
    pi = np.full((g.n_states, 4), 0.25)
    dense, sparse = g.to_mdp(sparse=False), g.to_mdp(sparse=True)
    np.testing.assert_allclose(policy_evaluation(sparse, pi), policy_evaluation(dense, pi), atol=1e-10)
    np.testing.assert_allclose(policy_iteration(sparse).V, value_iteration(dense, tol=1e-12).V, atol=1e-8)
