"""Prior and MDP-model losses against hand-computed values; pair sampling obeys its rules."""

import numpy as np
import pytest
import torch as th

from priorlib.srl import losses as L

S = th.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0]])
S2 = th.tensor([[0.0, 1.0], [1.0, 2.0], [0.0, 2.0]])      # changes: (0, 1), (0, 2), (0, 0)
PAIRS = th.tensor([[0, 1], [0, 2]])


def test_temporal_coherence():
    assert float(L.temporal_coherence(S, S2)) == pytest.approx((1 + 4 + 0) / 3)


def test_causality():
    # ||s0 - s1||^2 = 1, ||s0 - s2||^2 = 4
    assert float(L.causality(S, PAIRS)) == pytest.approx((np.exp(-1) + np.exp(-4)) / 2)


def test_proportionality():
    # |Δs| = 1, 2, 0: pairs (0,1) -> (1-2)^2 = 1, (0,2) -> (1-0)^2 = 1
    assert float(L.proportionality(S, S2, PAIRS)) == pytest.approx(1.0)


def test_repeatability():
    # exp(-1) * ||(0,1)-(0,2)||^2 = exp(-1); exp(-4) * ||(0,1)-(0,0)||^2 = exp(-4)
    assert float(L.repeatability(S, S2, PAIRS)) == pytest.approx((np.exp(-1) + np.exp(-4)) / 2)


def test_model_losses():
    assert float(L.reconstruction(S, S2)) == pytest.approx((1 + 4 + 0) / 3)
    assert float(L.forward_model(S2, S)) == pytest.approx(5 / 3)
    assert float(L.reward_model(th.tensor([1.0, -1.0]), th.tensor([0.0, 0.0]))) == pytest.approx(1.0)
    assert float(L.inverse_model(th.tensor([[1.0, 0.0]]), th.tensor([[0.0, 0.0]]), discrete=False)) == pytest.approx(1.0)
    logits = th.tensor([[0.0, 0.0]])
    assert float(L.inverse_model(th.tensor([1]), logits, discrete=True)) == pytest.approx(np.log(2))


def test_empty_pairs_give_zero():
    empty = th.zeros((0, 2), dtype=th.long)
    assert float(L.causality(S, empty)) == 0.0 and float(L.proportionality(S, S2, empty)) == 0.0


def test_pairs_share_the_action_and_causality_pairs_differ_in_reward(rng):
    actions = rng.integers(0, 3, 500)
    rewards = rng.integers(0, 2, 500).astype(float)
    groups = L.action_groups(actions)
    same = L.sample_pairs(groups, rewards, 300, rng)
    caus = L.sample_pairs(groups, rewards, 300, rng, different_reward=True)
    assert len(same) == 300 and len(caus) > 100
    assert (actions[same[:, 0]] == actions[same[:, 1]]).all() and (same[:, 0] != same[:, 1]).all()
    assert (actions[caus[:, 0]] == actions[caus[:, 1]]).all()
    assert (rewards[caus[:, 0]] != rewards[caus[:, 1]]).all()


def test_continuous_actions_group_within_tolerance():
    a = np.array([[0.50, 0.10], [0.52, 0.08], [0.90, -0.5]])
    g = L.action_groups(a, action_tolerance=0.1)
    assert g[0] == g[1] != g[2]


def test_no_valid_pair_gives_none(rng):
    groups = np.arange(10)            # every action different
    assert len(L.sample_pairs(groups, np.zeros(10), 50, rng)) == 0
