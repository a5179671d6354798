"""Hierarchical RL with options over SB3 policies: a master env whose actions are skills, and a skill env
that trains one skill inside the full task while the master and the other skills act (simultaneous training).

Each option runs ``option_steps`` low-level steps (30 in the thesis) or until the episode ends. The
master sees the reward of an option discounted within it, Σ_i γ^i r_i (semi-MDP); SB3's PPO discounts
every master step by one fixed factor, so the master is trained with γ_master = γ^option_steps, exact
for options that run to their end and an approximation for ones cut short by the episode's end.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

SkillPolicy = Callable[[Any], np.ndarray]   # observation -> action in the skill's own action space


def policy_fn(model: Any, deterministic: bool = False) -> SkillPolicy:
    """A skill policy from an SB3 model (its ``predict``)."""
    return lambda obs: model.predict(obs, deterministic=deterministic)[0]


class OptionsEnv(gym.Env):
    """The master's view of a task env: Discrete(len(skills)) actions, each running one skill policy.

    ``task`` is a :class:`~priorlib.envs.pirate.task.PirateTask` (``command``, ``advance``, ``observe``,
    ``finished``, ``truncated``, ``outcome``; PirateEnv is one); the master observes what the skills observe.
    """

    metadata = {"render_modes": []}

    def __init__(self, task: gym.Env, skills: Sequence[str], policies: Sequence[SkillPolicy],
                 option_steps: int = 30, gamma: float = 0.99, reward_fn: Callable[[Any, float], float] | None = None):
        if len(skills) != len(policies) or not skills:
            raise ValueError(f"need one policy per skill, got {len(skills)} skills and {len(policies)} policies")
        if option_steps < 1:
            raise ValueError(f"option_steps must be >= 1, got {option_steps}")
        self.task, self.skills, self.policies = task, tuple(skills), list(policies)
        self.option_steps, self.gamma = int(option_steps), float(gamma)
        self.observation_space = task.observation_space
        self.action_space = gym.spaces.Discrete(len(skills))
        self.low_steps = 0
        self.chosen: list[int] = []

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self._obs, info = self.task.reset(seed=seed, options=options)
        self.chosen = []
        return self._obs, info

    def step(self, action):
        k = int(action)
        if not 0 <= k < len(self.skills):
            raise ValueError(f"option {action!r} out of range: must be in [0, {len(self.skills)})")
        self.chosen.append(k)
        total, disc = 0.0, 1.0
        terminated = truncated = False
        info: dict[str, Any] = {}
        for _ in range(self.option_steps):
            a = self.policies[k](self._obs)
            self.task.command(self.skills[k], a)
            progress, info = self.task.advance()
            self._obs = self.task.observe()
            self.low_steps += 1
            total += disc * progress
            disc *= self.gamma
            terminated, truncated = self.task.finished(), self.task.truncated()
            if terminated or truncated:
                break
        info = dict(info, option=self.skills[k])
        if terminated or truncated:
            info["outcome"] = self.task.outcome()
        return self._obs, float(total), bool(terminated), bool(truncated), info


class SkillInTaskEnv(gym.Env):
    """One skill learns inside the full task: the master picks options every ``option_steps`` steps; when it
    picks another skill, that skill's (frozen) policy acts unseen; the learner sees only its own steps.

    A learner's budget counts its own steps only, so training every skill this way simulates more steps in
    all than the learners see (the unseen steps of the other skills)."""

    metadata = {"render_modes": []}

    def __init__(self, task: gym.Env, skills: Sequence[str], policies: Sequence[SkillPolicy | None], learner: int,
                 master: Callable[[Any], int], option_steps: int = 30, skill_action_spaces: Sequence[gym.Space] = ()):
        self.task, self.skills, self.policies = task, tuple(skills), list(policies)
        self.learner, self.master, self.option_steps = int(learner), master, int(option_steps)
        self.observation_space = task.observation_space
        self.action_space = skill_action_spaces[learner]
        self._left = 0
        self._current = -1

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None, max_tries: int = 20):
        super().reset(seed=seed)
        for _ in range(max_tries):   # an episode may pass without the master choosing the learner: try another
            self._obs, info = self.task.reset(seed=seed, options=options)
            seed = None
            self._left = 0
            if not self._until_learner():
                return self._obs, info
        raise RuntimeError(f"the master did not choose skill {self.skills[self.learner]!r} in {max_tries} episodes")

    def _ended(self) -> tuple[bool, bool]:
        return self.task.finished(), self.task.truncated()

    def _until_learner(self) -> bool:
        """Let the master and the other skills act until the learner's option is running; True if the episode ended."""
        while True:
            if self._left == 0:
                self._current = int(self.master(self._obs))
                self._left = self.option_steps
            if self._current == self.learner:
                return False
            a = self.policies[self._current](self._obs)
            self.task.command(self.skills[self._current], a)
            self.task.advance()
            self._obs = self.task.observe()
            self._left -= 1
            if any(self._ended()):
                return True

    def step(self, action):
        self.task.command(self.skills[self.learner], action)
        progress, info = self.task.advance()
        self._obs = self.task.observe()
        self._left -= 1
        term, trunc = self._ended()
        if not (term or trunc) and self._left == 0:
            if self._until_learner():
                term, trunc = self._ended()
        if term or trunc:
            info = dict(info, outcome=self.task.outcome())
        return self._obs, float(progress), bool(term), bool(trunc), info


class TaskStepBudget(BaseCallback):
    """Ends an SB3 ``learn`` once ``task`` (a PirateTask with ``total_steps``) has simulated ``steps`` more control
    steps, whoever acted in them: the learner, the master's other (frozen) skills, or the options of a master.

    This is how hierarchical agents get the same budget as a flat one: every simulated step counts, the ones a
    learner never sees included. ``learn(total_timesteps)`` counts only the learner's own steps (or, for a master,
    its options)."""

    def __init__(self, task: Any, steps: int):
        super().__init__()
        if steps < 1:
            raise ValueError(f"a task-step budget must be >= 1, got {steps}")
        self.task, self.steps = task, int(steps)
        self.start = int(task.total_steps)

    def _on_step(self) -> bool:
        return int(self.task.total_steps) - self.start < self.steps


def learn_for_task_steps(model: Any, task: Any, steps: int, first: bool = True) -> int:
    """``model.learn`` until ``task`` has simulated ``steps`` more control steps (:class:`TaskStepBudget`); the steps
    it simulated (a step of the learner ends it, so the steps other skills ran unseen after the learner's last one
    come on top). ``first`` (SB3's ``reset_num_timesteps``, default True) also resets the env: a fresh episode, as
    needed when other models moved the robot since this one last acted. SB3 sees a budget of 10^12 steps, so a
    schedule that decays over ``total_timesteps`` (``schedule="linear"``) does not decay here."""
    budget = TaskStepBudget(task, steps)
    model.learn(total_timesteps=10 ** 12, callback=budget, reset_num_timesteps=first)
    return int(task.total_steps) - budget.start
