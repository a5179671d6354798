"""Where an off-policy training step's time goes, and how close SB3's update comes to its roofline.

:func:`time_split` runs ``model.learn`` with timers around the env (``step_wait`` of the VecEnv) and around
``model.train`` (the gradient steps), so the rest is SB3's collection: policy forward for acting, noise,
buffer writes, callbacks.

:func:`roofline` times the update two ways in the same process: SB3's own ``model.train`` on the filled
buffer, and a plain torch forward/backward through copies of the same networks on one fixed batch (no sampling,
no feature extractor, no optimiser, no target update: only the arithmetic the update cannot avoid). Both are turned into GFLOP/s
with the same flop count (:func:`update_flops`: 2 flops per multiply-add of every linear layer, a backward
pass twice a forward one), so the ratio is the share of the roofline SB3 reaches.
"""

from __future__ import annotations

import copy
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
    for cls in type(model).__mro__:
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


def _q(head: nn.Module, obs: th.Tensor, act: th.Tensor) -> th.Tensor:
    """One critic head on (obs, action): SB3's heads take them concatenated, a late-action head both apart."""
    from priorlib.agents.deep import LateActionQ

    return head(obs, act) if isinstance(head, LateActionQ) else head(th.cat([obs, act], dim=1))


def _plain_step_time(model: Any, steps: int) -> float:
    """Seconds per gradient step of a plain torch forward/backward through copies of the update's own networks
    (the Q / actor MLPs without SB3's feature extractors, buffer, optimiser or target update) on one fixed batch."""
    b = model.batch_size
    algo = _algo(model)
    g = th.Generator().manual_seed(0)
    obs = th.randn(b, int(np.prod(model.observation_space.shape)), generator=g)
    if algo == "dqn":
        q, qt = copy.deepcopy(model.q_net.q_net), copy.deepcopy(model.q_net_target.q_net)

        def step(_k: int) -> None:
            with th.no_grad():
                y = qt(obs).max(dim=1).values
            loss = ((q(obs)[:, 0] - y) ** 2).mean()
            for p in q.parameters():
                p.grad = None
            loss.backward()
    else:
        heads = [copy.deepcopy(h) for h in model.critic.q_networks]
        targets = [copy.deepcopy(h) for h in model.critic_target.q_networks]
        actor, actor_t = copy.deepcopy(model.actor.mu), copy.deepcopy(model.actor_target.mu)
        act = th.rand(b, int(np.prod(model.action_space.shape)), generator=g) * 2 - 1
        delay = getattr(model, "policy_delay", 1)
        params = [p for h in heads for p in h.parameters()]

        def step(k: int) -> None:
            with th.no_grad():
                a2 = actor_t(obs)
                y = th.min(th.cat([_q(t, obs, a2) for t in targets], dim=1), dim=1, keepdim=True).values
            loss = sum(((_q(h, obs, act) - y) ** 2).mean() for h in heads)
            for p in params:
                p.grad = None
            loss.backward()
            if k % delay == 0:
                actor_loss = -_q(heads[0], obs, actor(obs)).mean()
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
