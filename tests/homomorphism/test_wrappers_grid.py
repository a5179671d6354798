"""TD3's latent-action env, the cached frozen encoder, and ours on a 3 × 3 pixel grid end to end."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium.utils.env_checker import check_env

from priorlib.homomorphism import (CachedEncoderObs, HomConfig, LatentActionEnv, action_structure, grid_structure,
                                   latent_actions, make_model, train_homomorphism)
from priorlib.homomorphism.models import ActionDecoder
from priorlib.mdp.pixel_grid import GRID_STATE_NAMES, PIXEL_GRID_ID, MOVES8, PixelGridEnv, grid_true_state
from priorlib.srl.data import collect_random
from priorlib.srl.wrapper import FrozenEncoderObs


@pytest.mark.filterwarnings("ignore:.*(unwrapped|infinity).*:UserWarning")    # check_env on a wrapper, Box(±inf)
def test_latent_action_env_decodes_by_argmax_and_passes_check_env():
    dec = ActionDecoder(5, 4)
    env = LatentActionEnv(PixelGridEnv(size=4, actions=4), dec)
    assert env.action_space.shape == (5,) and env.action_space.low.min() == -1.0
    check_env(env, skip_render_check=True)
    env.reset(seed=0)
    a = np.array([0.3, -0.2, 0.9, 0.0, -1.0], np.float32)
    _, _, _, _, info = env.step(a)
    with th.no_grad():
        assert info["discrete_action"] == int(dec.decode(th.as_tensor(a[None]))[0])
    with pytest.raises(ValueError, match="decoder has 8 actions"):
        LatentActionEnv(PixelGridEnv(size=4, actions=4), ActionDecoder(5, 8))


@pytest.mark.filterwarnings("ignore:.*(unwrapped|infinity).*:UserWarning")
def test_cached_encoder_gives_the_frozen_encoders_states_once_per_image():
    space = PixelGridEnv(size=4).observation_space
    enc = make_model(HomConfig(channels=(4, 8)), space, 4).encoder
    cached, plain = CachedEncoderObs(PixelGridEnv(size=4), enc), FrozenEncoderObs(PixelGridEnv(size=4), enc)
    check_env(cached, skip_render_check=True)
    o1, _ = cached.reset(seed=3)
    o2, _ = plain.reset(seed=3)
    np.testing.assert_allclose(o1, o2, rtol=1e-6)
    for a in (0, 1, 0, 1, 2, 3, 2, 3):
        o1, *_ = cached.step(a)
        o2, *_ = plain.step(a)
        np.testing.assert_allclose(o1, o2, rtol=1e-6)
    assert len(cached.cache) <= 16                                    # at most one entry per cell of the 4 × 4 grid


def test_ours_on_a_3x3_pixel_grid_decodes_every_action_and_lays_out_the_grid():
    env = gym.make(PIXEL_GRID_ID, size=3, actions=4, max_steps=20)
    data = collect_random(env, 600, seed=0, true_state=grid_true_state)
    data.state_names = GRID_STATE_NAMES
    cfg = HomConfig(method="ours", channels=(8, 16), batch_size=64, epochs=40, seed=0)
    model, hist = train_homomorphism(data, env.observation_space, 4, cfg)
    # the hinge first spreads a near-collapsed start (L_T rises from ~0.07), then L_T falls from its peak
    assert hist["total"][-1] < 0.25 * hist["total"][0] and hist["action"][-1] < 0.1
    assert hist["transition"][-1] < 0.5 * max(hist["transition"])
    cells, images = env.unwrapped.cell_images()
    with th.no_grad():
        s = model.encoder({"image": th.as_tensor(images)}).numpy()
    out = latent_actions(model, s)
    st = action_structure(out["latent_action"], out["delta"], out["action"], MOVES8[:4], decoded=out["decoded"])
    assert st.decoder_accuracy == 1.0
    g = grid_structure(s, cells, n_neighbors=2)
    assert g.spread > 0.05                                           # no collapse
