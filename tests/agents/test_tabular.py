import numpy as np
import pytest

from priorlib.agents.tabular import LinearDecay, StepSize, epsilon_greedy, mc_prediction, q_learning, td0_prediction
from priorlib.experiments.ch02 import CONTROL_METHODS, PREDICTION_METHODS, PROFILES, V_TOL
from priorlib.mdp import GridWorldEnv, policy_evaluation, policy_is_optimal, thesis_gridworld, value_iteration

DEFAULT = PROFILES["default"]


def _solve(success_prob):
    g = thesis_gridworld(success_prob=success_prob, gamma=DEFAULT.gamma)
    mdp = g.to_mdp()
    return g, mdp, value_iteration(mdp)


@pytest.mark.parametrize("method", ["q_learning", "sarsa"])
def test_td_control_finds_pi_star_on_deterministic_grid(method):
    g, mdp, vi = _solve(1.0)
    fn, kw = CONTROL_METHODS[method]
    states = np.flatnonzero(~mdp.terminal)
    found = 0
    for seed in range(10):
        res = fn(GridWorldEnv(g, max_steps=DEFAULT.max_steps), episodes=DEFAULT.control_episodes,
                 gamma=DEFAULT.gamma, seed=seed, **kw)
        found += policy_is_optimal(res.greedy_policy(), vi.Q, states)
    assert found >= 9


def test_q_learning_converges_to_q_star_on_deterministic_grid():
    g, mdp, vi = _solve(1.0)
    fn, kw = CONTROL_METHODS["q_learning"]
    res = fn(GridWorldEnv(g), episodes=DEFAULT.control_episodes, gamma=DEFAULT.gamma, seed=0, **kw)
    assert np.abs(res.table - vi.Q)[~mdp.terminal].max() < 0.05


@pytest.mark.parametrize("method", ["reinforce", "actor_critic", "mc_control"])
def test_policy_methods_find_pi_star_on_thesis_grid(method):
    g, mdp, vi = _solve(0.9)
    fn, kw = CONTROL_METHODS[method]
    states = np.flatnonzero(~mdp.terminal)
    found = sum(policy_is_optimal(fn(GridWorldEnv(g), episodes=1500, gamma=DEFAULT.gamma, seed=s, **kw)
                                  .greedy_policy(), vi.Q, states) for s in range(5))
    assert found >= 4


@pytest.mark.parametrize("method", list(PREDICTION_METHODS))
def test_prediction_estimates_v_pi_within_tolerance(method):
    """MC and TD(0) estimate V^π of the random policy within V_TOL (max over states) of DP's, median of 5 seeds."""
    g, mdp, _ = _solve(0.9)
    pi = np.full((mdp.n_states, mdp.n_actions), 0.25)
    V_true = policy_evaluation(mdp, pi)
    fn, kw = PREDICTION_METHODS[method]
    errs = [np.abs(fn(GridWorldEnv(g), pi, episodes=DEFAULT.prediction_episodes, gamma=DEFAULT.gamma, seed=s, **kw)
                   .table - V_true)[~mdp.terminal].max() for s in range(5)]
    assert np.median(errs) <= V_TOL


def test_one_q_learning_update_by_hand():
    # one episode from (0, 0): epsilon=0 ties break at random, so force the first action via a 1-step horizon
    g = thesis_gridworld(success_prob=1.0)
    env = GridWorldEnv(g, max_steps=1, start=(0, 0))
    res = q_learning(env, episodes=1, gamma=0.9, alpha=0.5, epsilon=0.0, seed=0)
    s = g.state_of((0, 0))
    a = int(np.flatnonzero(res.table[s])[0])
    expected = 0.5 * (10.0 if a == 3 else -1.0)  # Q ← 0 + α (r + γ·0 − 0)
    assert res.table[s, a] == pytest.approx(expected)
    assert np.count_nonzero(res.table) == 1


def test_td0_and_mc_are_deterministic_per_seed():
    g = thesis_gridworld()
    pi = np.full((8, 4), 0.25)
    for fn in (mc_prediction, td0_prediction):
        a = fn(GridWorldEnv(g), pi, episodes=50, gamma=0.9, seed=4)
        b = fn(GridWorldEnv(g), pi, episodes=50, gamma=0.9, seed=4)
        np.testing.assert_array_equal(a.table, b.table)
        np.testing.assert_array_equal(a.returns, b.returns)


def test_schedules():
    d = LinearDecay(1.0, 0.1, 0.5)
    assert d.value(0, 100) == 1.0 and d.value(25, 100) == pytest.approx(0.55) and d.value(90, 100) == pytest.approx(0.1)
    assert StepSize(1.0, 1.0)(4) == pytest.approx(0.25)
    with pytest.raises(ValueError, match="LinearDecay.end must lie in"):
        LinearDecay(1.0, 2.0)
    with pytest.raises(ValueError, match="StepSize.alpha must lie in"):
        StepSize(0.0)
    rng = np.random.default_rng(0)
    picks = {epsilon_greedy(np.array([1.0, 1.0, 0.0]), 0.0, rng) for _ in range(50)}
    assert picks == {0, 1}  # ties between the best actions are broken at random, never the worse action


def test_tabular_agents_reject_continuous_spaces():
    import gymnasium as gym
    with pytest.raises(TypeError, match="Discrete observation and action spaces"):
        q_learning(gym.make("Pendulum-v1"), episodes=1, gamma=0.9)
