"""Training and evaluating SB3 agents: per-episode logging, schedules, learning curves and fixed evaluation sets.

:class:`EpisodeLogger` records every finished training episode — return, length and outcome (the
navigation world's ``info["outcome"]``: reached / crashed / timeout; otherwise terminated /
truncated). :class:`EveryKEpisodes` calls a function every K episodes (chapter 4 updates its
State-Net this way). :func:`train_logged` is the one way an agent is trained: built from its config, one
``learn`` call, one budget rule, subnormals flushed, every episode logged. :func:`window_curves` turns the log into
per-window means and outcome ratios.
"""

from __future__ import annotations

from collections.abc import Sequence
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
        self.train_s = float("nan")          # the seconds training took (set by train_logged)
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


def whole_vector_steps(env_steps: int, n_envs: int) -> int:
    """The one budget rule: ``env_steps`` rounded down to whole steps of ``n_envs`` robots stepped together, at least
    one such step (SB3's ``learn`` alone would round up)."""
    if env_steps < 1 or n_envs < 1:
        raise ValueError(f"env_steps and n_envs must be >= 1, got {env_steps} and {n_envs}")
    return max(n_envs, env_steps // n_envs * n_envs)


def train_logged(config: Any, env: Any, env_steps: int, seed: int, callbacks: Sequence[BaseCallback] = (),
                 episodes: int | None = None, progress: str | None = None) -> tuple[Any, EpisodeLogger]:
    """Build ``config``'s agent on ``env`` (:func:`~priorlib.agents.deep.make_agent`, one ``seed`` for everything)
    and train it in one ``learn`` call (SB3's own loop: collect, then train) for ``env_steps`` env steps over all
    robots (:func:`whole_vector_steps`) — or until ``episodes`` training episodes have finished, ``env_steps`` then
    being a cap — with subnormal floats flushed (:func:`~priorlib.agents.deep.flushed_denormals`).

    Every finished training episode is logged: returns the model and the :class:`EpisodeLogger` among
    ``callbacks`` (one is added first if none is given — pass your own when an :class:`EveryKEpisodes` needs it),
    with ``train_s``, the seconds ``learn`` took. ``progress``: a progress bar over the env steps with that label."""
    import time

    from priorlib.agents.deep import flushed_denormals, make_agent

    budget = whole_vector_steps(env_steps, getattr(env, "num_envs", 1))
    cbs = list(callbacks)
    log = next((c for c in cbs if isinstance(c, EpisodeLogger)), None)
    if log is None:
        log = EpisodeLogger()
        cbs.insert(0, log)
    if episodes is not None:
        cbs.append(StopAfterEpisodes(episodes))
    with flushed_denormals():
        model = make_agent(config, env, seed=seed)
        if progress is not None:
            cbs.append(TqdmProgress(budget, desc=progress))
        t0 = time.perf_counter()
        model.learn(total_timesteps=budget, callback=CallbackList(cbs))
        log.train_s = time.perf_counter() - t0
    return model, log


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


def pad_paths(paths: Sequence[np.ndarray], columns: int | None = None, dtype: Any = np.float64) -> np.ndarray:
    """(runs, longest, width) stack of (T_i, width) paths, NaN after each run's end; ``columns``: only the first
    ones (2: the positions of (x, y, θ) poses)."""
    if not len(paths):
        raise ValueError("pad_paths needs at least one path")
    width = np.asarray(paths[0]).shape[1] if columns is None else columns
    out = np.full((len(paths), max(len(p) for p in paths), width), np.nan, dtype=dtype)
    for i, p in enumerate(paths):
        out[i, :len(p)] = np.asarray(p)[:, :width]
    return out


def padded_paths(runs: list[dict[str, Any]]) -> np.ndarray:
    """:func:`pad_paths` of the runs' ``path`` arrays."""
    return pad_paths([r["path"] for r in runs])
