"""Chapter 4's reward-shaped priors (Eqs 4.1–4.5): Δr per transition, pairs by reward, the losses on
hand-computed batches, the Eq. 4.5 preset, and the State-Net's pass-through input of Fig. 4.10."""

import numpy as np
import pytest
import torch as th
from gymnasium import spaces

from priorlib.srl import losses as L
from priorlib.srl.data import Transitions
from priorlib.srl.encoders import make_encoder
from priorlib.srl.trainer import SRLConfig, prior_pairs, train_srl

S = th.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0]])
S2 = th.tensor([[0.0, 1.0], [1.0, 2.0], [0.0, 2.0]])      # changes: (0, 1), (0, 2), (0, 0)


def test_reward_change_is_the_next_reward_minus_this_one_within_an_episode():
    rewards = np.array([1.0, 3.0, 2.0, 5.0, 4.0])
    dones = np.array([False, False, True, False, False])    # episode 1: t = 0..2, episode 2: t = 3..4
    dr = L.reward_change(rewards, dones)
    np.testing.assert_array_equal(dr[[0, 1, 3]], [2.0, -1.0, -1.0])
    assert np.isnan(dr[2]) and np.isnan(dr[4])              # an episode's last transition, the data's last one
    with pytest.raises(ValueError, match="differ in length"):
        L.reward_change(rewards, dones[:3])


def test_similar_pairs_obey_the_threshold_and_skip_nan(rng):
    v = rng.normal(0, 0.1, 400)
    v[::7] = np.nan
    pairs = L.threshold_pairs(v, 300, rng, 0.05, similar=True)
    assert len(pairs) == 300
    i, j = pairs.T
    assert (i != j).all() and np.isfinite(v[i]).all() and np.isfinite(v[j]).all()
    assert (np.abs(v[i] - v[j]) < 0.05).all()


def test_different_pairs_obey_the_threshold(rng):
    v = rng.uniform(-1, 1, 400)
    pairs = L.threshold_pairs(v, 300, rng, 0.5, similar=False)
    assert len(pairs) == 300
    assert (np.abs(v[pairs[:, 0]] - v[pairs[:, 1]]) > 0.5).all()
    # the partner is drawn from both sides of the anchor
    assert (v[pairs[:, 1]] > v[pairs[:, 0]]).any() and (v[pairs[:, 1]] < v[pairs[:, 0]]).any()


def test_threshold_pairs_without_partners_give_none(rng):
    assert len(L.threshold_pairs(np.array([0.0, 1.0, 2.0]), 10, rng, 0.5, similar=True)) == 0
    assert len(L.threshold_pairs(np.zeros(10), 10, rng, 0.5, similar=False)) == 0
    assert len(L.threshold_pairs(np.array([np.nan, 1.0]), 10, rng, 0.5)) == 0
    with pytest.raises(ValueError, match="threshold"):
        L.threshold_pairs(np.zeros(3), 1, rng, -1.0)


def _cfg(**kw):
    return SRLConfig(method="reward_priors", pairs_per_batch=64, **kw)


def test_reward_pairs_ignore_actions_and_the_losses_match_hand_computed_values(rng):
    # three transitions with three different actions: action pairing finds nothing, reward pairing does
    groups = np.array([0, 1, 2])
    rewards = np.array([0.0, 0.1, 1.0])
    dr = np.array([0.0, 0.01, 1.0])                          # only transitions 0 and 1 change their reward alike
    pairs = prior_pairs(_cfg(), groups, rewards, dr, rng)
    assert {tuple(p) for p in pairs["similar"].tolist()} == {(0, 1), (1, 0)}
    caus = {tuple(p) for p in pairs["causality"].tolist()}
    assert caus and caus <= {(0, 2), (2, 0), (1, 2), (2, 1)}  # |r0 - r1| = 0.1 is not a difference at ε_r = 0.5
    # Eq. 4.2: (|Δs0| − |Δs1|)² = (1 − 2)² = 1 ; Eq. 4.4: exp(−‖s0 − s1‖²) ‖Δs0 − Δs1‖² = e^−1 · 1
    assert float(L.proportionality(S, S2, pairs["similar"])) == pytest.approx(1.0)
    assert float(L.repeatability(S, S2, pairs["similar"])) == pytest.approx(np.exp(-1))
    # Eq. 4.3: exp(−‖s_i − s_j‖²) with ‖s0 − s2‖² = 4, ‖s1 − s2‖² = 1 + 4 = 5
    expected = {(0, 2): np.exp(-4), (2, 0): np.exp(-4), (1, 2): np.exp(-5), (2, 1): np.exp(-5)}
    want = np.mean([expected[tuple(p)] for p in pairs["causality"].tolist()])
    assert float(L.causality(S, pairs["causality"])) == pytest.approx(want)
    action = prior_pairs(SRLConfig(method="priors"), groups, rewards, None, rng)
    assert len(action["similar"]) == 0 and len(action["causality"]) == 0


def test_the_chapter_4_preset_weights_and_thresholds():
    cfg = SRLConfig(method="reward_priors")
    assert cfg.loss_weights == {"temporal": 3.0, "proportionality": 15.0, "causality": 15.0, "repeatability": 15.0}
    assert cfg.pairs_by == "reward" and cfg.causality_threshold == 0.5 and cfg.reward_change_tolerance == 0.05
    plain = SRLConfig(method="priors")
    assert plain.pairs_by == "action" and plain.causality_threshold == 0.0
    assert SRLConfig(method="priors", pairing="reward", reward_difference=0.2).causality_threshold == 0.2
    with pytest.raises(ValueError, match="pairing"):
        SRLConfig(pairing="colour")
    with pytest.raises(ValueError, match="reward_change_tolerance"):
        SRLConfig(reward_change_tolerance=0.0)
    with pytest.raises(ValueError, match="reward_difference"):
        SRLConfig(reward_difference=-1.0)


SPACE = spaces.Dict({"lidar": spaces.Box(0.0, 3.5, (16,), np.float32),
                     "target": spaces.Box(-5.0, 5.0, (2,), np.float32)})


def _data(n: int, seed: int = 0) -> Transitions:
    rng = np.random.default_rng(seed)
    lid = rng.uniform(0, 3.5, (n + 1, 16)).astype(np.float32)
    tgt = np.repeat(rng.uniform(-5, 5, (1, 2)), n + 1, axis=0).astype(np.float32)
    rewards = np.cumsum(rng.normal(0, 0.02, n))
    dones = np.zeros(n, bool)
    dones[49::50] = True
    states = np.zeros((n, 4))
    return Transitions({"lidar": lid[:-1], "target": tgt[:-1]}, {"lidar": lid[1:], "target": tgt[1:]},
                       rng.integers(0, 3, n), rewards, dones, states, states)


def test_reward_priors_train_and_start_from_a_given_encoder():
    data = _data(600)
    cfg = SRLConfig(method="reward_priors", obs_keys=("lidar",), passthrough_keys=("target",), epochs=2,
                    batch_size=128, state_dim=3)
    model, history = train_srl(data, SPACE, spaces.Discrete(3), cfg)
    assert set(history) == {"temporal", "proportionality", "causality", "repeatability", "total"}
    assert all(np.isfinite(v).all() for v in history.values())
    assert history["proportionality"][0] > 0                # reward pairs were found and used
    frozen = SRLConfig(method="reward_priors", obs_keys=("lidar",), passthrough_keys=("target",), epochs=1,
                       batch_size=128, state_dim=3, learning_rate=1e-12)
    again, _ = train_srl(data, SPACE, spaces.Discrete(3), frozen, init=model.encoder)
    for a, b in zip(model.encoder.parameters(), again.encoder.parameters()):
        assert th.allclose(a, b, atol=1e-8)


def test_passthrough_entries_enter_only_the_last_layer():
    enc = make_encoder(SPACE, ("lidar",), 4, passthrough=("target",))
    assert enc.keys == ("lidar", "target") and enc.mix.in_features == 4 + 2
    obs = {"lidar": th.rand(5, 16) * 3.5, "target": th.zeros(5, 2)}
    moved = dict(obs, target=th.ones(5, 2))
    with th.no_grad():
        assert not th.allclose(enc(obs), enc(moved))        # the target changes the state ...
        assert th.allclose(enc.branches["lidar"](obs["lidar"]), enc.branches["lidar"](moved["lidar"]))
    with pytest.raises(ValueError, match="both a branch and a pass-through"):
        make_encoder(SPACE, ("lidar", "target"), 4, passthrough=("target",))
    with pytest.raises(ValueError, match="unknown observation key"):
        make_encoder(SPACE, ("lidar",), 4, passthrough=("goal",))
