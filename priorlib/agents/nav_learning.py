"""Train a navigation preset on its batched task and test it on the task's fixed pairs along the way.

:func:`build` makes the batched env and the SB3 model of a :class:`~priorlib.agents.nav_presets.NavPreset`;
:func:`learning_curve` trains it to its budget and, after each checkpoint fraction of the budget, runs the
greedy policy once from every fixed (start, target) pair of the task. The curve records, per checkpoint,
env steps and gradient steps done, wall seconds, and the success / crash / timeout shares.
"""

from __future__ import annotations

import time
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

from priorlib.agents.nav_presets import NavPreset
from priorlib.agents.pair_tests import success_on_pairs
from priorlib.envs.tasks import fixed_pairs, make_train_env

CHECKPOINTS = (0.25, 0.5, 1.0)


class CheckpointTests(BaseCallback):
    """Inside one ``model.learn``: each time the env-step count reaches the next checkpoint, run the greedy policy
    on the fixed pairs and record the result. One ``learn`` call keeps SB3's schedules (DQN's ε, a linear learning
    rate) over the whole budget and the exploration noise running; the tests use an env of their own and leave
    every global random generator alone, so they do not change the training."""

    def __init__(self, task: str, pairs: list[dict[str, Any]], targets: list[tuple[float, int]]):
        super().__init__()
        self.task, self.pairs, self.targets = task, pairs, list(targets)
        self.points: list[dict[str, Any]] = []
        self._t0 = 0.0
        self._tests_s = 0.0

    def _on_training_start(self) -> None:
        self._t0 = time.perf_counter()

    def _on_step(self) -> bool:
        while self.targets and self.num_timesteps >= self.targets[0][1]:
            fraction, _ = self.targets.pop(0)
            t0 = time.perf_counter()
            test = success_on_pairs(self.model, self.task, self.pairs)
            self.points.append({"fraction": fraction, "env_steps": int(self.num_timesteps),
                                "grad_steps": int(self.model._n_updates),
                                "wall_s": t0 - self._t0 - self._tests_s, "success": test["success"],
                                "crashed": test["crashed_ratio"], "timeout": test["timeout_ratio"],
                                "outcomes": test["outcomes"]})
            self._tests_s += time.perf_counter() - t0
        return True


def build(preset: NavPreset, seed: int) -> Any:
    """The SB3 model of ``preset`` on ``preset.n_envs`` batched robots of its task, seeded with ``seed``."""
    from priorlib.agents.deep import make_agent   # torch loads only when an agent is built

    env = make_train_env(preset.task, preset.n_envs, seed=seed)
    return make_agent(preset.agent, env, seed=seed)


def learning_curve(preset: NavPreset, seed: int, env_steps: int | None = None,
                   checkpoints: tuple[float, ...] = CHECKPOINTS, pairs: list[dict[str, Any]] | None = None,
                   progress: bool = False) -> tuple[Any, dict[str, Any]]:
    """Train ``preset`` for ``env_steps`` (default: its budget) and test it after each checkpoint fraction.

    Training is one ``model.learn`` call (:class:`CheckpointTests` tests inside it), so the checkpoints do not
    change what is learnt. Returns the model and ``{"checkpoints": [...], "episodes": EpisodeLogger arrays}``;
    each checkpoint holds
    ``fraction``, ``env_steps``, ``grad_steps``, ``wall_s`` (training only, tests excluded), ``success``,
    ``crashed``, ``timeout`` on the fixed pairs (the task's 50 by default) and each pair's ``outcomes``.

    Subnormal floats are flushed to zero while it trains (:func:`~priorlib.agents.deep.flushed_denormals`)."""
    budget = preset.env_steps if env_steps is None else env_steps
    if budget < preset.n_envs:
        raise ValueError(f"env_steps must be >= n_envs ({preset.n_envs}), got {budget}")
    fr = tuple(checkpoints)
    if not fr or any(not 0 < f <= 1 for f in fr) or list(fr) != sorted(set(fr)):
        raise ValueError(f"checkpoints must be increasing fractions in (0, 1], got {checkpoints}")
    from priorlib.agents.training import train_logged, whole_vector_steps

    pairs = fixed_pairs(preset.task) if pairs is None else pairs
    n = preset.n_envs
    budget = whole_vector_steps(budget, n)
    targets = [(f, max(n, int(round(f * budget / n)) * n)) for f in fr]
    tests = CheckpointTests(preset.task, pairs, targets)
    model, log = train_logged(preset.agent, make_train_env(preset.task, n, seed=seed), budget, seed, [tests],
                              progress=f"{preset.name} seed {seed}" if progress else None)
    return model, {"checkpoints": tests.points, "episodes": log.arrays()}
