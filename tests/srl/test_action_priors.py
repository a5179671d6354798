"""Chapter 5's priors for continuous actions (Eqs 5.1–5.5): the action kernels, each loss on a hand-computed batch,
random pairs, the pairwise action similarity of the [63] adaptation, and the trainer's presets and refusals."""

import numpy as np
import pytest
import torch as th
from gymnasium import spaces

from priorlib.srl import losses as L
from priorlib.srl.data import Transitions
from priorlib.srl.trainer import SRLConfig, SRLModel, prior_pairs, train_srl

S = th.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0]])
S2 = th.tensor([[0.0, 1.0], [1.0, 2.0], [0.0, 2.0]])      # changes: (0, 1), (0, 2), (0, 0)
A = th.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 0.5]])      # ‖a‖ = 0, 1, 0.5
PAIRS = th.tensor([[0, 1], [1, 2]])                      # ‖a0 − a1‖² = 1, ‖a1 − a2‖² = 1.25


def test_eq_5_1_weights_each_state_change_by_its_action_magnitude_inside_the_square():
    # (‖Δs‖ e^{−α‖a‖})² = ‖Δs‖² e^{−2α‖a‖}: 1·1, 4·e^{−4}, 0 at α = 2
    want = (1.0 + 4.0 * np.exp(-4.0) + 0.0) / 3
    assert float(L.kernel_temporal_coherence(S, S2, A, alpha=2.0)) == pytest.approx(want)
    # α = 0 is the plain temporal coherence of [63]
    assert float(L.kernel_temporal_coherence(S, S2, A, alpha=0.0)) == pytest.approx(float(L.temporal_coherence(S, S2)))


def test_eqs_5_2_to_5_4_on_hand_computed_pairs():
    beta = 1.0
    k = np.array([np.exp(-1.0), np.exp(-1.25)])
    np.testing.assert_allclose(L.action_kernel(A, PAIRS, beta).numpy(), k, rtol=1e-6)
    # Eq. 5.2: (‖Δs_j‖ − ‖Δs_i‖)²: (2 − 1)² = 1, (0 − 2)² = 4
    assert float(L.kernel_proportionality(S, S2, A, PAIRS, beta)) == pytest.approx((1 * k[0] + 4 * k[1]) / 2)
    # Eq. 5.3: ‖Δs_j − Δs_i‖² e^{−‖s_j − s_i‖²}: 1·e^{−1}, 4·e^{−5}
    want = (1 * np.exp(-1) * k[0] + 4 * np.exp(-5) * k[1]) / 2
    assert float(L.kernel_repeatability(S, S2, A, PAIRS, beta)) == pytest.approx(want, rel=1e-6)
    # Eq. 5.4: e^{−‖s_j − s_i‖²}: e^{−1}, e^{−5}
    want = (np.exp(-1) * k[0] + np.exp(-5) * k[1]) / 2
    assert float(L.kernel_causality(S, A, PAIRS, beta)) == pytest.approx(want, rel=1e-6)
    # β = 0: every pair counts fully; no pairs: zero
    assert float(L.kernel_causality(S, A, PAIRS, 0.0)) == pytest.approx((np.exp(-1) + np.exp(-5)) / 2, rel=1e-6)
    none = th.zeros((0, 2), dtype=th.long)
    for loss in (L.kernel_proportionality(S, S2, A, none, beta), L.kernel_repeatability(S, S2, A, none, beta),
                 L.kernel_causality(S, A, none, beta)):
        assert float(loss) == 0.0


def test_random_pairs_are_distinct_and_cover_every_partner(rng):
    p = L.random_pairs(5, 4000, rng)
    assert p.shape == (4000, 2) and (p[:, 0] != p[:, 1]).all()
    counts = np.zeros((5, 5))
    np.add.at(counts, (p[:, 0], p[:, 1]), 1)
    off = counts[~np.eye(5, dtype=bool)]
    assert off.min() > 0.5 * off.mean()                  # all 20 ordered pairs, about equally often
    assert len(L.random_pairs(1, 10, rng)) == 0


def test_similar_action_pairs_compare_every_pair_so_a_bin_edge_splits_nothing(rng):
    a = np.array([[0.049, 0.0], [0.051, 0.0], [0.5, 0.5], [0.9, -0.9]])
    # binned at 0.1 the first two actions fall in different bins, so the old rule never pairs them
    assert L.action_groups(a, 0.1)[0] != L.action_groups(a, 0.1)[1]
    pairs = L.similar_action_pairs(a, 10, rng, tolerance=0.05)
    assert {tuple(p) for p in pairs.tolist()} == {(0, 1), (1, 0)}
    # against brute force on random actions
    b = rng.uniform(-1, 1, (120, 2))
    pairs = L.similar_action_pairs(b, 10**6, rng, tolerance=0.1)
    brute = {(i, j) for i in range(120) for j in range(120) if i != j and np.linalg.norm(b[i] - b[j]) < 0.1}
    assert {tuple(p) for p in pairs.tolist()} == brute and brute
    few = L.similar_action_pairs(b, 5, rng, tolerance=0.1)
    assert len(few) == 5 and {tuple(p) for p in few.tolist()} <= brute
    with pytest.raises(ValueError, match="tolerance"):
        L.similar_action_pairs(b, 5, rng, tolerance=0.0)


def test_similar_action_causality_pairs_also_need_different_rewards(rng):
    a = np.zeros((4, 2))
    r = np.array([0.0, 0.1, 1.0, 1.0])
    pairs = {tuple(p) for p in L.similar_action_pairs(a, 100, rng, 0.05, r, reward_difference=0.5).tolist()}
    assert pairs == {(0, 2), (0, 3), (1, 2), (1, 3), (2, 0), (3, 0), (2, 1), (3, 1)}
    any_diff = {tuple(p) for p in L.similar_action_pairs(a, 100, rng, 0.05, r).tolist()}
    assert (0, 1) in any_diff and (2, 3) not in any_diff


def test_the_chapter_5_preset_and_its_refusals():
    cfg = SRLConfig(method="action_priors")
    assert cfg.loss_weights == {"temporal": 1.0, "proportionality": 1.0, "repeatability": 1.0, "causality": 2.0}
    assert cfg.pairs_by == "kernel" and (cfg.alpha, cfg.beta) == (2.0, 10.0)
    assert SRLConfig(method="priors", pairing="action_distance").action_similarity == 0.05
    for bad, match in (({"alpha": -1.0}, "alpha and beta"), ({"beta": -0.1}, "alpha and beta"),
                       ({"action_similarity": 0.0}, "action_similarity")):
        with pytest.raises(ValueError, match=match):
            SRLConfig(method="action_priors", **bad)
    with pytest.raises(ValueError, match="needs the batch's actions"):
        prior_pairs(cfg, np.zeros(3, int), np.zeros(3), None, np.random.default_rng(0))


SPACE = spaces.Dict({"lidar": spaces.Box(0.0, 3.5, (16,), np.float32)})
BOX = spaces.Box(np.array([0.0, -1.0], np.float32), np.array([1.0, 1.0], np.float32))


def _data(n: int, seed: int = 0) -> Transitions:
    rng = np.random.default_rng(seed)
    lid = rng.uniform(0, 3.5, (n + 1, 16)).astype(np.float32)
    acts = np.column_stack([rng.uniform(0, 1, n), rng.uniform(-1, 1, n)]).astype(np.float32)
    states = np.zeros((n, 4))
    return Transitions({"lidar": lid[:-1]}, {"lidar": lid[1:]}, acts, rng.normal(0, 1, n), np.zeros(n, bool),
                       states, states)


def test_the_model_uses_the_kernel_losses_with_kernel_pairing():
    cfg = SRLConfig(method="action_priors", state_dim=2, alpha=1.0, beta=3.0)
    model = SRLModel(SPACE, BOX, cfg)
    data = _data(8)
    o = {"lidar": th.as_tensor(data.obs["lidar"])}
    o2 = {"lidar": th.as_tensor(data.next_obs["lidar"])}
    a = th.as_tensor(data.actions)
    pairs = prior_pairs(cfg, np.zeros(8, int), data.rewards, None, np.random.default_rng(0), actions=data.actions)
    got = model.losses(o, o2, a, th.as_tensor(data.rewards, dtype=th.float32), pairs)
    with th.no_grad():
        s, s2 = model.encoder(o), model.encoder(o2)
        p = pairs["similar"]
        want = {"temporal": L.kernel_temporal_coherence(s, s2, a, 1.0),
                "proportionality": L.kernel_proportionality(s, s2, a, p, 3.0),
                "repeatability": L.kernel_repeatability(s, s2, a, p, 3.0),
                "causality": L.kernel_causality(s, a, pairs["causality"], 3.0)}
    assert set(got) == set(want)
    for k in want:
        assert float(got[k].detach()) == pytest.approx(float(want[k]), rel=1e-5)


def test_the_kernels_read_the_actions_at_the_configured_scale():
    # scale c: e^{−α c‖a‖} and e^{−β c²‖Δa‖²}, i.e. the same losses as on the actions c · a (the public code's units)
    data = _data(8)
    o = {"lidar": th.as_tensor(data.obs["lidar"])}
    o2 = {"lidar": th.as_tensor(data.next_obs["lidar"])}
    a, r = th.as_tensor(data.actions), th.as_tensor(data.rewards, dtype=th.float32)
    scaled = SRLConfig(method="action_priors", state_dim=2, alpha=2.0, beta=10.0, kernel_action_scale=0.5)
    model = SRLModel(SPACE, BOX, scaled)
    pairs = prior_pairs(scaled, np.zeros(8, int), data.rewards, None, np.random.default_rng(0), actions=data.actions)
    got = model.losses(o, o2, a, r, pairs)
    model.cfg = SRLConfig(method="action_priors", state_dim=2, alpha=2.0, beta=10.0)
    same = model.losses(o, o2, a * 0.5, r, pairs)
    unscaled = model.losses(o, o2, a, r, pairs)
    for k in ("temporal", "proportionality", "repeatability", "causality"):
        assert float(got[k].detach()) == pytest.approx(float(same[k].detach()), rel=1e-6)
    assert float(got["causality"].detach()) > float(unscaled["causality"].detach())    # larger weights at 0.5
    with pytest.raises(ValueError, match="kernel_action_scale must be > 0"):
        SRLConfig(method="action_priors", kernel_action_scale=0.0)


def test_action_priors_train_and_refuse_discrete_actions():
    cfg = SRLConfig(method="action_priors", state_dim=2, epochs=3, batch_size=32, pairs_per_batch=32, seed=1)
    model, hist = train_srl(_data(256), SPACE, BOX, cfg)
    assert len(hist["total"]) == 3 and all(np.isfinite(hist["total"]))
    assert hist["total"][-1] < hist["total"][0]
    with pytest.raises(ValueError, match="continuous"):
        train_srl(_data(64), SPACE, spaces.Discrete(3), SRLConfig(method="action_priors", batch_size=32))
    dist = SRLConfig(method="priors", pairing="action_distance", state_dim=2, epochs=1, batch_size=32,
                     action_similarity=0.2)
    _, hist = train_srl(_data(128), SPACE, BOX, dist)
    assert np.isfinite(hist["total"]).all()


def test_ou_actions_stay_in_the_box_drift_slowly_and_repeat_with_the_seed():
    from priorlib.srl.data import OUActions

    pol = OUActions(BOX, theta=0.15, sigma=0.3, seed=3)
    a = np.array([pol() for _ in range(5000)])
    assert a.dtype == np.float32 and (a >= BOX.low).all() and (a <= BOX.high).all()
    # lag-1 autocorrelation of the drift: about 1 − θ (clipping at the box edges lowers it a little)
    for d in range(2):
        x = a[:, d] - a[:, d].mean()
        assert 0.75 < float(np.dot(x[1:], x[:-1]) / np.dot(x, x)) < 0.9
    assert abs(a[:, 0].mean() - 0.5) < 0.1 and abs(a[:, 1].mean()) < 0.2       # centred on the box's middle
    again = OUActions(BOX, theta=0.15, sigma=0.3, seed=3)
    np.testing.assert_array_equal(a[:10], [again() for _ in range(10)])
    with pytest.raises(ValueError, match="bounded Box"):
        OUActions(spaces.Discrete(3))
    with pytest.raises(ValueError, match="theta"):
        OUActions(BOX, theta=0.0)
