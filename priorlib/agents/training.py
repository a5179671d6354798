"""Training and evaluating SB3 agents: per-episode logging, schedules, learning curves and fixed evaluation sets.

:class:`EpisodeLogger` records every finished training episode — return, length and outcome (the
navigation world's ``info["outcome"]``: reached / crashed / timeout; otherwise terminated /
truncated). :class:`EveryKEpisodes` calls a function every K episodes (chapter 4 updates its
State-Net this way). :func:`window_curves` turns the log into per-window means and outcome ratios.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, CallbackList

from priorlib.agents.outcomes import OUTCOME_CODES, block_share


def episode_outcome(info: dict[str, Any], truncated: bool) -> str:
    """The navigation world's outcome when the env reports one, else 'truncated' or 'terminated'."""
    return info.get("outcome") or ("truncated" if truncated else "terminated")


class EpisodeLogger(BaseCallback):
    """Returns, lengths, outcomes and the timestep at which each training episode ended (all sub-envs)."""

    def __init__(self):
        super().__init__()
        self.returns: list[float] = []
        self.lengths: list[int] = []
        self.outcomes: list[str] = []
        self.end_steps: list[int] = []
        self._ret: np.ndarray | None = None
        self._len: np.ndarray | None = None

    def _on_training_start(self) -> None:
        n = self.training_env.num_envs
        self._ret, self._len = np.zeros(n), np.zeros(n, dtype=np.int64)

    def _on_step(self) -> bool:
        rewards, dones, infos = self.locals["rewards"], self.locals["dones"], self.locals["infos"]
        self._ret += rewards
        self._len += 1
        for i in np.flatnonzero(dones):
            info = infos[i]
            outcome = episode_outcome(info, bool(info.get("TimeLimit.truncated")))
            self.returns.append(float(self._ret[i]))
            self.lengths.append(int(self._len[i]))
            self.outcomes.append(outcome)
            self.end_steps.append(int(self.num_timesteps))
            self._ret[i], self._len[i] = 0.0, 0
        return True

    @property
    def episodes(self) -> int:
        return len(self.returns)

    def arrays(self) -> dict[str, np.ndarray]:
        """The log as arrays (outcomes as the integer codes of :data:`OUTCOME_CODES`)."""
        return {"returns": np.asarray(self.returns, dtype=np.float64), "lengths": np.asarray(self.lengths),
                "outcomes": np.asarray([OUTCOME_CODES[o] for o in self.outcomes], dtype=np.int64),
                "end_steps": np.asarray(self.end_steps)}


class EpisodeMapLogger(BaseCallback):
    """The map completeness ζ (``info["slam"]["completeness"]``, a SLAM env's) at the end of every training episode,
    in the order the episodes end (as :class:`EpisodeLogger` lists them)."""

    def __init__(self):
        super().__init__()
        self.completeness: list[float] = []

    def _on_step(self) -> bool:
        for i in np.flatnonzero(self.locals["dones"]):
            self.completeness.append(float(self.locals["infos"][i]["slam"]["completeness"]))
        return True


class SlamStatMean(BaseCallback):
    """The mean of one SLAM statistic (``info["slam"][stat]``, e.g. chapter 8's map term ``entropy_8_13_interior``)
    over every robot's training steps that did not end an episode; NaN before any."""

    def __init__(self, stat: str):
        super().__init__()
        self.stat, self.total, self.count = stat, 0.0, 0

    def _on_step(self) -> bool:
        for info, done in zip(self.locals["infos"], self.locals["dones"]):
            if not done and "slam" in info:
                self.total += float(info["slam"][self.stat])
                self.count += 1
        return True

    @property
    def mean(self) -> float:
        return self.total / self.count if self.count else float("nan")


class StopAfterEpisodes(BaseCallback):
    """Stop training once ``episodes`` training episodes (over all sub-envs) have finished: a budget in episodes,
    as the thesis counts it, for ``model.learn(<a step cap>, callback=...)``."""

    def __init__(self, episodes: int):
        super().__init__()
        if episodes < 1:
            raise ValueError(f"episodes must be >= 1, got {episodes}")
        self.episodes, self.finished = int(episodes), 0

    def _on_step(self) -> bool:
        self.finished += int(np.sum(self.locals["dones"]))
        return self.finished < self.episodes


class TqdmProgress(BaseCallback):
    """A tqdm progress bar over training timesteps (SB3's own bar needs rich, which we do not install)."""

    def __init__(self, total: int, desc: str = "training"):
        super().__init__()
        self.total, self.desc = total, desc
        self.bar = None

    def _on_training_start(self) -> None:
        from priorlib.progress import progress_bar

        self.bar = progress_bar(total=self.total, desc=self.desc, unit="step", leave=False)

    def _on_step(self) -> bool:
        self.bar.update(self.training_env.num_envs)
        return True

    def _on_training_end(self) -> None:
        self.bar.close()


class EveryKEpisodes(BaseCallback):
    """Call ``fn(model, episode)`` each time another ``k`` training episodes have finished."""

    def __init__(self, logger: EpisodeLogger, k: int, fn: Callable[[Any, int], None]):
        super().__init__()
        if k < 1:
            raise ValueError(f"k must be >= 1, got {k}")
        self.episode_log, self.k, self.fn = logger, k, fn
        self._next = k
        self.calls: list[int] = []

    def _on_step(self) -> bool:
        while self.episode_log.episodes >= self._next:
            self.fn(self.model, self._next)
            self.calls.append(self._next)
            self._next += self.k
        return True


def train(model: Any, timesteps: int, callbacks: list[BaseCallback] | None = None, progress_bar: bool = False
          ) -> EpisodeLogger:
    """Train ``model`` for ``timesteps``; returns the :class:`EpisodeLogger` among ``callbacks`` (one is added first
    if none is given — pass your own when an :class:`EveryKEpisodes` needs it)."""
    if timesteps < 1:
        raise ValueError(f"timesteps must be >= 1, got {timesteps}")
    log = next((c for c in callbacks or [] if isinstance(c, EpisodeLogger)), None)
    cbs = list(callbacks or [])
    if log is None:
        log = EpisodeLogger()
        cbs.insert(0, log)
    if progress_bar:
        cbs.append(TqdmProgress(timesteps, desc=type(model).__name__))
    model.learn(total_timesteps=timesteps, callback=CallbackList(cbs))
    return log


def window_curves(log: dict[str, np.ndarray], window: int) -> dict[str, np.ndarray]:
    """Per consecutive window of ``window`` episodes: mean return and the share of each outcome."""
    if window < 1:
        raise ValueError(f"window must be >= 1, got {window}")
    n = len(log["returns"]) // window
    out = {"episode": (np.arange(n) + 1) * window,
           "return": log["returns"][:n * window].reshape(n, window).mean(axis=1) if n else np.zeros(0)}
    for name, code in OUTCOME_CODES.items():
        if np.any(log["outcomes"] == code):
            out[f"{name}_ratio"] = block_share(log["outcomes"], name, window)
    return out


class RandomPolicy:
    """The uniform random policy with SB3's ``predict`` signature (a baseline that learns nothing); with ``n``, one
    action per robot of an ``n``-robot VecEnv."""

    def __init__(self, space: Any, seed: int, n: int | None = None):
        self.space, self.n = space, n
        self.space.seed(seed)

    def predict(self, obs: Any, deterministic: bool = True, **_: Any) -> tuple[Any, None]:
        if self.n is None:
            return self.space.sample(), None
        return np.stack([self.space.sample() for _ in range(self.n)]), None


class NoopPolicy:
    """The policy that always sends the zero command, with SB3's ``predict`` signature (a baseline)."""

    def __init__(self, space: Any):
        self.zero = np.zeros(space.shape, dtype=space.dtype)

    def predict(self, obs: Any, deterministic: bool = True, **_: Any) -> tuple[Any, None]:
        return self.zero.copy(), None


def evaluate(model: Any, env: Any, episodes: list[dict[str, Any] | None] | int, seed: int = 0,
             deterministic: bool = True, info_keys: tuple[str, ...] = ()) -> dict[str, Any]:
    """Run the policy (greedy by default) on fixed episodes (reset options, e.g. ``{"start": ..., "target": ...}``)
    or on ``episodes`` seeded resets (episode k resets with ``seed + k``); returns mean return, lengths, the
    outcome of each episode and the share of each outcome, and the last ``info`` value of each of ``info_keys``
    per episode. Recurrent policies (sb3-contrib's RecurrentPPO) carry their LSTM state through an episode."""
    plan = [None] * episodes if isinstance(episodes, int) else list(episodes)
    if not plan:
        raise ValueError("evaluate needs at least one episode")
    recurrent = getattr(getattr(model, "policy", None), "lstm_actor", None) is not None
    returns, lengths, outcomes = [], [], []
    extras: dict[str, list[Any]] = {k: [] for k in info_keys}
    for k, options in enumerate(plan):
        obs, _ = env.reset(seed=seed + k, options=options)
        ret, n, done, info, state, start = 0.0, 0, False, {}, None, True
        while not done:
            if recurrent:
                action, state = model.predict(obs, state=state, episode_start=np.array([start]),
                                              deterministic=deterministic)
            else:
                action, _ = model.predict(obs, deterministic=deterministic)
            start = False
            obs, r, term, trunc, info = env.step(action)
            ret, n, done = ret + float(r), n + 1, term or trunc
        returns.append(ret)
        lengths.append(n)
        outcomes.append(episode_outcome(info, trunc and not term))
        for key in info_keys:
            if key not in info:
                raise KeyError(f"the env's info has no {key!r} at the end of an episode; it has {sorted(info)}")
            extras[key].append(info[key])
    res: dict[str, Any] = {"episodes": len(plan), "mean_return": float(np.mean(returns)),
                           "mean_length": float(np.mean(lengths)), "returns": returns, "lengths": lengths,
                           "outcomes": outcomes, **extras}
    for name in OUTCOME_CODES:
        if name in outcomes:
            res[f"{name}_ratio"] = outcomes.count(name) / len(plan)
    return res


def follow_targets(model: Any, env: Any, start: Any, targets: list[Any], deterministic: bool = True) -> dict[str, Any]:
    """Drive a trained policy through a sequence of targets without resetting the robot (Fig. 5.7): the first
    episode starts at ``start``; each time a target is reached the env is reset with the robot's current pose as the
    start and the next target (a reset also zeroes the previous-action entry of the observation). Stops at the first
    target not reached (crash or step limit).

    Returns the outcome and steps per target tried, how many were reached in a row, whether all were, and the path:
    (T + 1, 3) poses with the index at which each target was reached."""
    if len(targets) == 0:
        raise ValueError("follow_targets needs at least one target")
    base = env.unwrapped
    obs, _ = env.reset(options={"start": start, "target": targets[0]})
    path, outcomes, steps, reached_at = [base.pose.copy()], [], [], []
    for k, target in enumerate(targets):
        if k > 0:
            obs, _ = env.reset(options={"start": base.pose.copy(), "target": target})
        n, done, info, trunc, term = 0, False, {}, False, False
        while not done:
            action, _ = model.predict(obs, deterministic=deterministic)
            obs, _, term, trunc, info = env.step(action)
            path.append(base.pose.copy())
            n, done = n + 1, term or trunc
        outcomes.append(episode_outcome(info, trunc and not term))
        steps.append(n)
        if outcomes[-1] != "reached":
            break
        reached_at.append(len(path) - 1)
    n_reached = len(reached_at)
    return {"targets": [list(map(float, t)) for t in targets], "outcomes": outcomes, "steps": steps,
            "reached": n_reached, "completed": n_reached == len(targets), "path": np.asarray(path),
            "reached_at": reached_at}


def padded_paths(runs: list[dict[str, Any]]) -> np.ndarray:
    """(runs, longest, width) stack of the runs' ``path`` arrays, NaN after each run's end."""
    first = np.asarray(runs[0]["path"])
    out = np.full((len(runs), max(len(r["path"]) for r in runs), first.shape[1]), np.nan)
    for i, r in enumerate(runs):
        out[i, :len(r["path"])] = r["path"]
    return out
