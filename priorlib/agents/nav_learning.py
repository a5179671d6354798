"""Train a navigation preset on its batched task and test it on the task's fixed pairs along the way.

:func:`build` makes the batched env and the SB3 model of a :class:`~priorlib.agents.nav_presets.NavPreset`;
:func:`learning_curve` trains it to its budget and, after each checkpoint fraction of the budget, runs the
greedy policy once from every fixed (start, target) pair of the task. The curve records, per checkpoint,
env steps and gradient steps done, wall seconds, and the success / crash / timeout shares.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any

from priorlib.agents.config import AgentConfig
from priorlib.agents.nav_presets import NavPreset
from priorlib.agents.nav_tasks import fixed_pairs, make_train_env, success_on_pairs, timeout_is_terminal
from priorlib.agents.training import EpisodeLogger

CHECKPOINTS = (0.25, 0.5, 1.0)


def agent_config(preset: NavPreset) -> AgentConfig:
    """The preset's agent, with the replay buffer told whether timeouts end episodes (Eq. 5.6 pays them)."""
    cfg = preset.agent
    if timeout_is_terminal(preset.task):
        extra = dict(cfg.extra)
        extra["replay_buffer_kwargs"] = {**extra.get("replay_buffer_kwargs", {}), "handle_timeout_termination": False}
        cfg = replace(cfg, extra=extra)
    return cfg


def build(preset: NavPreset, seed: int) -> Any:
    """The SB3 model of ``preset`` on ``preset.n_envs`` batched robots of its task, seeded with ``seed``."""
    from priorlib.agents.deep import make_agent   # torch loads only when an agent is built

    env = make_train_env(preset.task, preset.n_envs, seed=seed)
    return make_agent(agent_config(preset), env, seed=seed)


def learning_curve(preset: NavPreset, seed: int, env_steps: int | None = None,
                   checkpoints: tuple[float, ...] = CHECKPOINTS, pairs: list[dict[str, Any]] | None = None,
                   progress: bool = False) -> tuple[Any, dict[str, Any]]:
    """Train ``preset`` for ``env_steps`` (default: its budget) and test it after each checkpoint fraction.

    Returns the model and ``{"checkpoints": [...], "episodes": EpisodeLogger arrays}``; each checkpoint holds
    ``fraction``, ``env_steps``, ``grad_steps``, ``wall_s`` (training only, tests excluded), ``success``,
    ``crashed``, ``timeout`` on the fixed pairs (the task's 50 by default) and each pair's ``outcomes``."""
    budget = preset.env_steps if env_steps is None else env_steps
    if budget < preset.n_envs:
        raise ValueError(f"env_steps must be >= n_envs ({preset.n_envs}), got {budget}")
    fr = tuple(checkpoints)
    if not fr or any(not 0 < f <= 1 for f in fr) or list(fr) != sorted(set(fr)):
        raise ValueError(f"checkpoints must be increasing fractions in (0, 1], got {checkpoints}")
    pairs = fixed_pairs(preset.task) if pairs is None else pairs
    model = build(preset, seed)
    log = EpisodeLogger()
    points, done, wall = [], 0, 0.0
    for f in fr:
        target = max(preset.n_envs, int(round(f * budget)))
        if target > done:
            callbacks: list[Any] = [log]
            if progress:
                from priorlib.agents.training import TqdmProgress
                callbacks.append(TqdmProgress(target - done, desc=f"{preset.name} seed {seed} to {f:.0%}"))
            t0 = time.perf_counter()
            model.learn(target - done, reset_num_timesteps=done == 0, callback=callbacks)
            wall += time.perf_counter() - t0
            done = model.num_timesteps
        test = success_on_pairs(model, preset.task, pairs)
        points.append({"fraction": f, "env_steps": int(model.num_timesteps), "grad_steps": int(model._n_updates),
                       "wall_s": wall, "success": test["success"], "crashed": test["crashed_ratio"],
                       "timeout": test["timeout_ratio"], "outcomes": test["outcomes"]})
    return model, {"checkpoints": points, "episodes": log.arrays()}
