"""Chapter 6's losses against hand values, its networks' shapes and bounds, and the method table."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from gymnasium import spaces

from priorlib.homomorphism import losses as L
from priorlib.homomorphism.models import ActionDecoder, ActionEncoder, HomomorphismModel, LatentTransition, \
    state_encoder
from priorlib.homomorphism.trainer import METHOD_LOSSES, HomConfig, batch_losses, make_model

SPACE = spaces.Dict({"image": spaces.Box(0, 255, (50, 50, 3), np.uint8)})


def test_transition_and_reward_losses_on_a_two_sample_batch():
    s_next = th.tensor([[1.0, 2.0], [0.0, 0.0]])
    s_pred = th.tensor([[0.0, 0.0], [3.0, 4.0]])
    assert float(L.transition_loss(s_next, s_pred)) == pytest.approx((1 + 4 + 9 + 16) / 2)   # (5 + 25) / 2
    assert float(L.reward_loss(th.tensor([1.0, -1.0]), th.tensor([0.5, 1.0]))) == pytest.approx((0.25 + 4) / 2)


def test_hinge_is_zero_for_far_negatives_and_eps_on_a_collapsed_embedding():
    pred = th.tensor([[0.0, 0.0], [1.0, 1.0]])
    far = th.tensor([[3.0, 0.0], [1.0, -2.0]])                   # squared distances 9 and 9 > ε
    assert float(L.hinge_loss(far, pred, eps=1.0)) == 0.0
    assert float(L.hinge_loss(th.zeros(2, 2), th.zeros(2, 2), eps=1.0)) == pytest.approx(1.0)
    near = th.tensor([[0.5, 0.0], [1.0, 1.0]])                   # squared distances 0.25 and 0 → (0.75 + 2) / 2
    assert float(L.hinge_loss(near, pred, eps=2.0)) == pytest.approx((1.75 + 2.0) / 2)
    # a masked negative (its image equals the positive's) does not count; none valid → 0
    assert float(L.hinge_loss(near, pred, eps=2.0, mask=th.tensor([True, False]))) == pytest.approx(1.75)
    assert float(L.hinge_loss(near, pred, eps=2.0, mask=th.tensor([False, False]))) == 0.0
    with pytest.raises(ValueError, match="ε"):
        L.hinge_loss(near, pred, eps=0.0)


def test_action_loss_is_the_cross_entropy_and_total_weights_terms():
    logits = th.tensor([[2.0, 0.0], [0.0, 0.0]])
    a = th.tensor([0, 1])
    want = (-np.log(np.exp(2) / (np.exp(2) + 1)) - np.log(0.5)) / 2
    assert float(L.action_loss(a, logits)) == pytest.approx(want)
    parts = {"transition": th.tensor(2.0), "hinge": th.tensor(3.0)}
    assert float(L.total_loss(parts, {"transition": 1.0, "hinge": 0.5})) == pytest.approx(3.5)
    with pytest.raises(ValueError, match="hinge"):
        L.total_loss(parts, {"transition": 1.0})


def test_the_networks_shapes_bounds_and_the_residual_transition():
    enc = state_encoder(SPACE, "image", 10)
    x = th.randint(0, 256, (3, 50, 50, 3), dtype=th.uint8)
    s = enc({"image": x})
    assert s.shape == (3, 10) and enc.keys == ("image",) and enc.state_dim == 10
    conv = [m for m in enc.conv if isinstance(m, th.nn.Conv2d)]
    assert [(c.out_channels, c.kernel_size, c.stride) for c in conv] == [(32, (3, 3), (2, 2)), (64, (5, 5), (2, 2))]
    psi = ActionEncoder(10, 8, 5)
    a_bar = psi(th.randn(64, 10) * 100, th.randint(0, 8, (64,)))
    assert a_bar.shape == (64, 5) and float(a_bar.detach().abs().max()) <= 1.0         # tanh: Ā ⊂ [−1, 1]^5
    dec = ActionDecoder(5, 8)
    assert dec(a_bar).shape == (64, 8) and dec.decode(a_bar).shape == (64,)
    np.testing.assert_allclose(dec.probabilities(a_bar).sum(1).detach().numpy(), 1.0, rtol=1e-6)
    t = LatentTransition(10, 5)
    for p in t.net[-1].parameters():                                         # ΔT̄ = 0 → T̄(s̄, ā) = s̄
        th.nn.init.zeros_(p)
    s0 = th.randn(4, 10)
    assert th.equal(t(s0, th.zeros(4, 5)), s0)
    with pytest.raises(ValueError, match="'camera'"):
        state_encoder(SPACE, "camera")


@pytest.mark.parametrize("method", list(METHOD_LOSSES))
def test_the_method_table_routes_losses_and_action_inputs(method):
    cfg = HomConfig(method=method, epochs=1, channels=(4, 4))
    model = make_model(cfg, SPACE, 4)
    latent = method in ("ours", "jsae", "jsae_c")
    assert model.latent_actions == latent and (model.action_decoder is not None) == latent
    s = th.randn(6, 10)
    a = th.tensor([0, 1, 2, 3, 0, 1])
    a_in = model.action_input(s, a)
    assert a_in.shape == ((6, 5) if latent else (6, 4))
    if not latent:
        assert th.equal(a_in, th.nn.functional.one_hot(a, 4).float())
    parts = batch_losses(model, cfg, s, s + 1, a, th.zeros(6), th.arange(6).flip(0), th.ones(6, dtype=th.bool))
    assert tuple(parts) == METHOD_LOSSES[method]
    assert ("reward" in parts) == (method in ("ours", "mdp_h", "d_mdp"))
    assert ("hinge" in parts) == (method in ("ours", "mdp_h", "jsae_c"))
    assert ("action" in parts) == latent


def test_config_checks_name_the_bad_value():
    with pytest.raises(ValueError, match="unknown method 'vae'"):
        HomConfig(method="vae")
    with pytest.raises(ValueError, match="unknown loss term"):
        HomConfig(weights={"recon": 1.0})
    with pytest.raises(ValueError, match="epochs"):
        HomConfig(epochs=0)
    with pytest.raises(ValueError, match="unknown"):
        HomConfig.from_kwargs(methd="ours")
    cfg = HomConfig.from_kwargs(method="mdp_h", channels=[16, 32], weights={"hinge": 2.0})
    assert cfg.channels == (16, 32) and cfg.loss_weights() == {"transition": 1.0, "reward": 1.0, "hinge": 2.0}
    assert HomomorphismModel  # exported name used by the experiments
