"""The actor's pre-tanh penalty (``AgentConfig.actor_pre_tanh_penalty``): its gradient is the penalty's, its forward
pass and the target actor are unchanged, and bad values name themselves."""

import gymnasium as gym
import numpy as np
import pytest
import torch as th

from priorlib.agents.config import AgentConfig
from priorlib.agents.deep import PreTanhPenalty, make_agent


def _env():
    return gym.make("Pendulum-v1")


def _cfg(weight):
    return AgentConfig("td3", net_arch=(16, 16), learning_rate=1e-3, batch_size=8, learning_starts=10,
                       critic_action_layer=1, actor_pre_tanh_penalty=weight)


def _grads(actor, obs):
    actor.zero_grad()
    loss = actor(obs).sum()
    loss.backward()
    return [p.grad.clone() for p in actor.parameters()]


def test_the_penalty_adds_its_gradient_and_nothing_else():
    obs = th.randn(32, 3)
    plain, penalised = make_agent(_cfg(0.0), _env(), seed=0), make_agent(_cfg(2.0), _env(), seed=0)
    assert any(isinstance(m, PreTanhPenalty) for m in penalised.actor.mu)
    assert not any(isinstance(m, PreTanhPenalty) for m in plain.actor.mu)
    for a, b in zip(plain.actor.parameters(), penalised.actor.parameters()):
        assert th.equal(a, b)                                   # the same weights: the penalty holds none
    with th.no_grad():
        assert th.equal(plain.actor(obs), penalised.actor(obs))
        assert th.equal(plain.actor_target(obs), penalised.actor_target(obs))
    got = _grads(penalised.actor, obs)
    # by hand: the gradient of Σ tanh(x) + 2 / 2 · mean_batch Σ x², x the pre-tanh activation
    plain.actor.zero_grad()
    x = plain.actor.mu[:-1](plain.actor.extract_features(obs, plain.actor.features_extractor))
    (th.tanh(x).sum() + (x ** 2).sum() / x.shape[0]).backward()
    want = [p.grad.clone() for p in plain.actor.parameters()]
    assert all(th.allclose(g, w, atol=1e-6) for g, w in zip(got, want))
    assert not all(th.allclose(g, w) for g, w in zip(got, _grads(plain.actor, obs)))


def test_the_penalty_pulls_a_saturated_actor_back():
    """With nothing else to follow, the penalised actor's pre-tanh activation shrinks under Adam."""
    model = make_agent(_cfg(1.0), _env(), seed=0)
    last = model.actor.mu[-3]
    with th.no_grad():
        last.bias.fill_(-20.0)                                   # saturated: tanh'(−20) ≈ 0
    obs = th.randn(64, 3)
    opt = th.optim.Adam(model.actor.parameters(), lr=0.05)
    for _ in range(200):
        opt.zero_grad()
        (0.0 * model.actor(obs).sum()).backward()                # no critic signal: only the penalty's gradient
        opt.step()
    with th.no_grad():
        pre = model.actor.mu[:-1](obs)
    assert float(pre.abs().mean()) < 5.0


def test_sb3_s_training_loop_runs_the_penalty_in_the_actor_update_only():
    """In TD3's updates the hook is registered on the actor's forward with gradients (its loss) and never on the
    target actor's (the critic's targets) or in acting (SB3 predicts without gradients)."""
    model = make_agent(_cfg(1.0), _env(), seed=0)
    counts = {"actor": 0, "target": 0}
    for name, actor in (("actor", model.actor), ("target", model.actor_target)):
        pen = actor.mu[-2]
        assert isinstance(pen, PreTanhPenalty)

        def counting(x, pen=pen, name=name):
            counts[name] += int(x.requires_grad and th.is_grad_enabled())
            return PreTanhPenalty.forward(pen, x)

        pen.forward = counting
    model.learn(60)                                   # 50 gradient steps after 10 learning starts, policy delay 2
    assert counts == {"actor": 25, "target": 0}
    assert np.isfinite(model.actor(th.randn(4, 3)).detach().numpy()).all()


def test_bad_values_name_themselves():
    for bad in (-1.0, float("inf")):
        with pytest.raises(ValueError, match="actor_pre_tanh_penalty must be >= 0"):
            _cfg(bad)
    model = make_agent(_cfg(1.0), _env(), seed=0)
    from priorlib.agents.deep import penalise_pre_tanh
    with pytest.raises(ValueError, match="already carries a pre-tanh penalty"):
        penalise_pre_tanh(model, 1.0)
    with pytest.raises(ValueError, match="actor_pre_tanh_penalty apply to DDPG and TD3 only"):
        AgentConfig("dqn", actor_pre_tanh_penalty=1.0)
    assert _cfg(0.0).record() == AgentConfig("td3", net_arch=(16, 16), learning_rate=1e-3, batch_size=8,
                                             learning_starts=10, critic_action_layer=1).record()
