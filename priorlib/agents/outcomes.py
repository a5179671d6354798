"""Episode outcomes as shares: the one place every chapter computes "how often did X happen" from a training log.

Outcomes are the integer codes of :data:`OUTCOME_CODES`, always asked for by name
(``"reached"``, ``"crashed"``, …), never by number. Three windowings, each named for what it holds:

* :func:`sliding_share` — entry i is the share over episodes i … i + window − 1 (full windows only);
* :func:`trailing_share` — entry i is the share over the ``window`` episodes ending at i (the first window − 1
  entries average the episodes so far): one value per episode, for curves drawn against episodes;
* :func:`block_share` — consecutive, non-overlapping windows (entry j: episodes j·window … (j + 1)·window − 1).

:func:`final_share` is the share over the last episodes; :func:`first_reaching` the episode at which a windowed
share first reaches a bar.
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: Every episode outcome and its integer code (the codes stored in the results' outcome curves).
OUTCOME_CODES = {"reached": 0, "crashed": 1, "timeout": 2, "terminated": 3, "truncated": 4, "map_completed": 5,
                 "completed": 6, "fell": 7, "left_pipe": 8, "unstable": 9,
                 "ejected": 10, "interrupted": 11}


def outcome_mask(outcomes: Any, name: str | tuple[str, ...]) -> np.ndarray:
    """A bool per episode: its outcome is ``name`` (or one of several names)."""
    names = (name,) if isinstance(name, str) else tuple(name)
    unknown = [n for n in names if n not in OUTCOME_CODES]
    if unknown or not names:
        raise ValueError(f"unknown outcome {unknown or names!r}; allowed: {', '.join(OUTCOME_CODES)}")
    return np.isin(np.asarray(outcomes), [OUTCOME_CODES[n] for n in names])


def _window(window: int) -> int:
    if isinstance(window, bool) or not isinstance(window, (int, np.integer)) or window < 1:
        raise ValueError(f"window must be a positive int, got {window!r}")
    return int(window)


def share(outcomes: Any, name: str | tuple[str, ...]) -> float:
    """The share of all episodes with outcome ``name`` (NaN for no episode)."""
    m = outcome_mask(outcomes, name)
    return float(m.mean()) if m.size else float("nan")


def final_share(outcomes: Any, name: str | tuple[str, ...], last: int) -> float:
    """The share of outcome ``name`` over the last ``last`` episodes (all of them when fewer)."""
    return share(np.asarray(outcomes)[-_window(last):], name)


def sliding_share(outcomes: Any, name: str | tuple[str, ...], window: int) -> np.ndarray:
    """Entry i: the share of ``name`` over episodes i … i + window − 1 (empty when fewer episodes than window);
    counted exactly, then divided."""
    w = _window(window)
    m = outcome_mask(outcomes, name).astype(np.int64)
    if len(m) < w:
        return np.zeros(0)
    return np.convolve(m, np.ones(w, np.int64), mode="valid") / w


def trailing_share(outcomes: Any, name: str | tuple[str, ...], window: int) -> np.ndarray:
    """Entry i: the share of ``name`` over the ``window`` episodes ending at episode i (the first window − 1
    entries: the episodes so far)."""
    w = _window(window)
    m = outcome_mask(outcomes, name).astype(np.int64)
    c = np.concatenate([[0], np.cumsum(m)])
    i = np.arange(1, len(m) + 1)
    lo = np.maximum(0, i - w)
    return (c[i] - c[lo]) / (i - lo)


def block_share(outcomes: Any, name: str | tuple[str, ...], window: int) -> np.ndarray:
    """Entry j: the share of ``name`` over the j-th block of ``window`` consecutive episodes (a partial last block
    is dropped)."""
    w = _window(window)
    m = outcome_mask(outcomes, name)
    n = len(m) // w
    return m[:n * w].reshape(n, w).mean(axis=1) if n else np.zeros(0)


def first_reaching(outcomes: Any, name: str | tuple[str, ...], bar: float, window: int) -> int | None:
    """The episode (1-based, a full window's last) at which the trailing share of ``name`` first reaches ``bar``;
    None if it never does."""
    w = _window(window)
    tr = trailing_share(outcomes, name, w)
    idx = np.flatnonzero((tr >= bar) & (np.arange(len(tr)) >= w - 1))
    return int(idx[0] + 1) if len(idx) else None
