"""Chapter 6's trainer: unique-image batching is exact, training lowers the losses, results are seeded."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from gymnasium import spaces

from priorlib.homomorphism.trainer import HomConfig, encode_ids, image_ids, latent_actions, make_model, \
    train_homomorphism
from priorlib.srl.data import Transitions

SPACE = spaces.Dict({"image": spaces.Box(0, 255, (12, 12, 3), np.uint8)})


def _data(n: int = 300, distinct: int = 9, seed: int = 0) -> Transitions:
    """Random transitions over ``distinct`` fixed images (a toy ring: action 1 moves forward, 0 back)."""
    rng = np.random.default_rng(seed)
    pics = rng.integers(0, 256, (distinct, 12, 12, 3), dtype=np.uint8)
    cell = rng.integers(0, distinct, n)
    a = rng.integers(0, 2, n)
    nxt = (cell + np.where(a == 1, 1, -1)) % distinct
    r = -np.abs(nxt - 0).astype(float) / distinct
    z = np.zeros((n, 1))
    return Transitions({"image": pics[cell]}, {"image": pics[nxt]}, a, r, np.zeros(n, bool), z, z, ("x",))


def test_image_ids_index_the_distinct_images():
    d = _data()
    images, (i_obs, i_next) = image_ids(d.obs["image"], d.next_obs["image"])
    assert len(images) == 9
    np.testing.assert_array_equal(images[i_obs], d.obs["image"])
    np.testing.assert_array_equal(images[i_next], d.next_obs["image"])


def test_unique_image_batching_gives_the_same_states_and_gradients():
    d = _data()
    images, (i_obs, _) = image_ids(d.obs["image"], d.next_obs["image"])
    ids = th.as_tensor(i_obs[:64])
    grads = []
    for unique in (True, False):
        model = make_model(HomConfig(channels=(4, 8), seed=3), SPACE, 2)
        z = encode_ids(model.encoder, th.as_tensor(images), ids, unique)
        (z ** 2).sum().backward()
        grads.append([p.grad.clone() for p in model.encoder.parameters()])
        if unique:
            z_unique = z.detach()
    np.testing.assert_allclose(z_unique.numpy(), z.detach().numpy(), rtol=1e-5, atol=1e-6)
    for g1, g2 in zip(*grads):
        np.testing.assert_allclose(g1.numpy(), g2.numpy(), rtol=1e-4, atol=1e-5)


@pytest.mark.parametrize("method", ["ours", "mdp_h"])
def test_training_lowers_the_loss_and_is_seeded(method):
    d = _data()
    cfg = HomConfig(method=method, channels=(4, 8), batch_size=64, epochs=6, seed=1)
    model, hist = train_homomorphism(d, SPACE, 2, cfg)
    assert set(hist) == set(cfg.terms) | {"total"} and len(hist["total"]) == 6
    assert hist["total"][-1] < hist["total"][0]
    _, again = train_homomorphism(d, SPACE, 2, cfg)
    assert again == hist                                         # same seed, same numbers
    with th.no_grad():
        s = model.encoder({"image": th.as_tensor(d.obs["image"][:5])}).numpy()
    out = latent_actions(model, s)
    assert out["delta"].shape == (10, 10) and list(out["action"]) == [0, 1] * 5
    assert ("latent_action" in out) == (method == "ours")


def test_bad_data_are_named():
    d = _data()
    with pytest.raises(ValueError, match="'camera'"):
        train_homomorphism(d, SPACE, 2, HomConfig(obs_key="camera", epochs=1))
    with pytest.raises(ValueError, match="actions must lie in 0..0"):
        train_homomorphism(d, SPACE, 1, HomConfig(epochs=1))
