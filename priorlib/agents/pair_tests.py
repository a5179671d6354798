"""A policy tested greedily on a task's fixed (start, target) pairs, every pair's robot stepped together.

The tasks, their fixed test sets and the env builders are :mod:`priorlib.envs.tasks`'.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from priorlib.envs.tasks import make_train_env


def success_on_pairs(model: Any, task: str, pairs: list[dict[str, Any]], deterministic: bool = True,
                     **overrides: Any) -> dict[str, Any]:
    """Run ``model`` (SB3 ``predict``) once from every pair, all pairs stepped together; returns the outcome
    of each episode, its length in steps, and the share of each outcome ('success' = reached)."""
    if not pairs:
        raise ValueError("success_on_pairs needs at least one pair")
    env = make_train_env(task, len(pairs), seed=0, **overrides)
    try:
        return greedy_on_pairs(model, env, pairs, deterministic)
    finally:
        env.close()


def greedy_on_pairs(model: Any, env: Any, pairs: list[dict[str, Any]], deterministic: bool = True) -> dict[str, Any]:
    """:func:`success_on_pairs` on a VecEnv the caller built (one robot per pair, any observation wrapper on a
    :class:`~priorlib.envs.vec.BatchedNavVecEnv`, e.g. a learned state); the caller closes it. Besides outcomes and
    steps it returns each episode's true path length in metres (``path_lengths``)."""
    if env.num_envs != len(pairs):
        raise ValueError(f"the env steps {env.num_envs} robots for {len(pairs)} pairs; it needs one per pair")
    base = env
    while not hasattr(base, "task") and hasattr(base, "venv"):
        base = base.venv
    env.set_options([dict(p) for p in pairs])
    obs = env.reset()
    n = len(pairs)
    outcome: list[str | None] = [None] * n
    length = np.zeros(n, dtype=np.int64)
    travelled = np.zeros(n)
    steps = 0
    while any(o is None for o in outcome):
        before = base.task.world.pose[:, :2].copy()
        action, _ = model.predict(obs, deterministic=deterministic)
        obs, _, done, infos = env.step(action)
        after = base.task.world.pose[:, :2].copy()
        for i in np.flatnonzero(done):
            after[i] = infos[i]["terminal_pose"][:2]
        open_ = np.array([o is None for o in outcome])
        travelled[open_] += np.hypot(*(after - before)[open_].T)
        steps += 1
        for i in np.flatnonzero(done):
            if outcome[i] is None:
                outcome[i] = infos[i]["outcome"]
                length[i] = steps
    res: dict[str, Any] = {"episodes": n, "outcomes": outcome, "lengths": length.tolist(),
                           "path_lengths": travelled.tolist()}
    for name in ("reached", "crashed", "timeout"):
        res[f"{name}_ratio"] = outcome.count(name) / n
    res["success"] = res["reached_ratio"]
    return res
