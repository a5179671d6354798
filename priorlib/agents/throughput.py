"""Where an off-policy training step's time goes, and how close SB3's update comes to its roofline.

:func:`time_split` runs ``model.learn`` with timers around the env (``step_wait`` of the VecEnv) and around
``model.train`` (the gradient steps), so the rest is SB3's collection: policy forward for acting, noise,
buffer writes, callbacks.

:func:`roofline` times the update two ways in the same process: SB3's own ``model.train`` on the filled
buffer, and a plain torch forward/backward of MLPs of the same shapes on one fixed batch (no sampling, no
optimiser, no target update: only the arithmetic the update cannot avoid). Both are turned into GFLOP/s
with the same flop count (:func:`update_flops`: 2 flops per multiply-add of every linear layer, a backward
pass twice a forward one), so the ratio is the share of the roofline SB3 reaches.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.vec_env import VecEnvWrapper
from torch import nn


class _TimedVecEnv(VecEnvWrapper):
    def __init__(self, venv):
        super().__init__(venv)
        self.seconds = 0.0

    def reset(self):
        return self.venv.reset()

    def step_wait(self):
        t0 = time.perf_counter()
        out = self.venv.step_wait()
        self.seconds += time.perf_counter() - t0
        return out


def _linears(module: nn.Module) -> list[nn.Linear]:
    return [m for m in module.modules() if isinstance(m, nn.Linear)]


def _macs(module: nn.Module) -> int:
    """Multiply-adds of one sample's forward pass through every linear layer of ``module``."""
    return sum(m.in_features * m.out_features for m in _linears(module))


def _algo(model: Any) -> str:
    name = type(model).__mro__
    for cls in name:
        if cls.__name__ in ("DQN", "DDPG", "TD3"):
            return cls.__name__.lower()
    raise ValueError(f"roofline supports SB3 DQN, DDPG and TD3, got {type(model).__name__}")


def update_flops(model: Any) -> float:
    """Floating-point operations of one gradient step of ``model`` at its batch size (linear layers only).

    DQN: target Q forward + Q forward and backward. TD3 / DDPG: target actor and target critics forward,
    critics forward and backward, and every ``policy_delay`` steps the actor forward and backward through
    the first critic."""
    b = model.batch_size
    algo = _algo(model)
    if algo == "dqn":
        q = _macs(model.q_net)
        return 2.0 * b * (q + 3 * q)
    critic = _macs(model.critic)                     # every critic head
    q1 = critic / max(1, model.critic.n_critics)
    actor = _macs(model.actor)
    delay = getattr(model, "policy_delay", 1)
    per_step = actor + critic + 3 * critic + 3 * (actor + q1) / delay
    return 2.0 * b * per_step


def _mlp_like(module: nn.Module) -> list[nn.Sequential]:
    """Plain ReLU MLPs with the shapes of the linear layers of each Q head / actor in ``module``."""
    heads = getattr(module, "q_networks", None) or [module]
    out = []
    for head in heads:
        layers: list[nn.Module] = []
        for lin in _linears(head):
            layers += [nn.Linear(lin.in_features, lin.out_features), nn.ReLU()]
        out.append(nn.Sequential(*layers[:-1]))
    return out


def _plain_step_time(model: Any, steps: int) -> float:
    """Seconds per gradient step of a plain torch forward/backward with the update's shapes."""
    b = model.batch_size
    algo = _algo(model)
    g = th.Generator().manual_seed(0)
    if algo == "dqn":
        (q,), (qt,) = _mlp_like(model.q_net), _mlp_like(model.q_net_target)
        x = th.randn(b, q[0].in_features, generator=g)

        def step(_k: int) -> None:
            with th.no_grad():
                y = qt(x).max(dim=1).values
            loss = ((q(x)[:, 0] - y) ** 2).mean()
            for p in q.parameters():
                p.grad = None
            loss.backward()
    else:
        heads, targets = _mlp_like(model.critic), _mlp_like(model.critic_target)
        (actor,), (actor_t,) = _mlp_like(model.actor), _mlp_like(model.actor_target)
        obs = th.randn(b, actor[0].in_features, generator=g)
        act_dim = actor[-1].out_features
        q_in = heads[0][0].in_features
        x = th.randn(b, q_in, generator=g)
        delay = getattr(model, "policy_delay", 1)
        params = [p for h in heads for p in h.parameters()]

        def step(k: int) -> None:
            with th.no_grad():
                a2 = th.tanh(actor_t(obs))
                x2 = th.cat([x[:, :q_in - act_dim], a2], dim=1)
                y = th.min(th.cat([t(x2) for t in targets], dim=1), dim=1, keepdim=True).values
            loss = sum(((h(x) - y) ** 2).mean() for h in heads)
            for p in params:
                p.grad = None
            loss.backward()
            if k % delay == 0:
                a = th.tanh(actor(obs))
                actor_loss = -heads[0](th.cat([x[:, :q_in - act_dim], a], dim=1)).mean()
                for p in actor.parameters():
                    p.grad = None
                actor_loss.backward()
    for k in range(min(20, steps)):
        step(k)
    t0 = time.perf_counter()
    for k in range(steps):
        step(k)
    return (time.perf_counter() - t0) / steps


def roofline(model: Any, steps: int = 200) -> dict[str, float]:
    """SB3's update against the plain torch forward/backward of the same shapes, both timed here.

    ``model`` must have learnt past ``learning_starts`` (its buffer can fill a batch). Returns seconds per
    gradient step, GFLOP/s of both, and ``ratio`` = plain seconds / SB3 seconds (1 = at the roofline)."""
    if model.replay_buffer is None or model.replay_buffer.size() < model.batch_size:
        raise ValueError("roofline needs a model whose replay buffer holds at least one batch; train it first")
    if steps < 1:
        raise ValueError(f"steps must be >= 1, got {steps}")
    th.set_num_threads(1)
    flops = update_flops(model)
    model.train(gradient_steps=min(20, steps), batch_size=model.batch_size)        # warm up
    t0 = time.perf_counter()
    model.train(gradient_steps=steps, batch_size=model.batch_size)
    sb3 = (time.perf_counter() - t0) / steps
    plain = _plain_step_time(model, steps)
    return {"flops_per_step": flops, "sb3_step_s": sb3, "plain_step_s": plain,
            "sb3_gflops": flops / sb3 / 1e9, "plain_gflops": flops / plain / 1e9, "ratio": plain / sb3}


def time_split(model: Any, steps: int) -> dict[str, float]:
    """Train ``model`` ``steps`` more env steps with timers; env steps / s, gradient steps / s, and the share
    of the wall time spent in the env, in gradient steps, and elsewhere (SB3's collection and buffer)."""
    if steps < 1:
        raise ValueError(f"steps must be >= 1, got {steps}")
    timed = _TimedVecEnv(model.get_env())
    model.set_env(timed, force_reset=False)
    train = model.train
    spent = {"update": 0.0}

    def timed_train(*args: Any, **kwargs: Any) -> None:
        t0 = time.perf_counter()
        train(*args, **kwargs)
        spent["update"] += time.perf_counter() - t0

    model.train = timed_train
    updates0 = model._n_updates
    try:
        t0 = time.perf_counter()
        model.learn(steps, reset_num_timesteps=False)
        wall = time.perf_counter() - t0
    finally:
        del model.train
        model.set_env(timed.venv, force_reset=False)
    grads = model._n_updates - updates0
    return {"env_steps_per_s": steps / wall, "grad_steps_per_s": grads / wall, "wall_s": wall,
            "env_share": timed.seconds / wall, "update_share": spent["update"] / wall,
            "other_share": max(0.0, 1 - (timed.seconds + spent["update"]) / wall)}
