"""Multi-seed aggregates, A-vs-B comparisons and learning-curve bands (rliable, Agarwal et al. 2021)."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import KW_ONLY, asdict, dataclass
from typing import Any

import numpy as np
from scipy import stats as sps

#: Aggregate statistics accepted by :func:`aggregate` and :func:`compare`.
STATISTICS = ("iqm", "mean", "median")
#: Band methods accepted by :func:`curve_band` and :func:`band_label`.
BAND_METHODS = ("t", "bootstrap")
_NO_INTERVAL = "single run: no interval"


@dataclass(frozen=True)
class Interval:
    """A point estimate with its confidence interval, sample size and how it was made."""

    point: float
    low: float
    high: float
    n: int
    statistic: str
    _: KW_ONLY
    level: float = 0.95
    method: str

    def excludes(self, value: float) -> bool:
        """True when ``value`` lies outside [low, high]."""
        return bool(value < self.low or value > self.high)

    def overlaps(self, other: Interval) -> bool:
        """True when this interval and ``other`` share at least one point."""
        return bool(self.low <= other.high and other.low <= self.high)

    def as_dict(self) -> dict[str, Any]:
        """The fields as plain JSON-friendly Python values."""
        d = asdict(self)
        for k in ("point", "low", "high", "level"):
            d[k] = float(d[k])
        d["n"] = int(d["n"])
        return d

    def __str__(self) -> str:
        d = _decimals(self.point, self.low, self.high)
        return f"{self.point:.{d}f} [{self.low:.{d}f}, {self.high:.{d}f}]"


def _decimals(*values: float) -> int:
    """Decimals that show about three significant digits of the largest finite value."""
    finite = [abs(v) for v in values if math.isfinite(v) and v != 0.0]
    if not finite:
        return 1
    return int(min(6, max(0, 2 - math.floor(math.log10(max(finite))))))


# ----------------------------------------------------------------------------- validation
def _check_level(level: float) -> float:
    if not (isinstance(level, (int, float)) and 0.0 < float(level) < 1.0):
        raise ValueError(f"level must be a float in (0, 1), got {level!r}")
    return float(level)


#: Bootstrap resamples of every interval unless a call names its own (tests of the rules' logic may lower it; the
#: published results never do).
BOOTSTRAP_REPS = 2000


def _check_reps(reps: int | None) -> int:
    if reps is None:
        return BOOTSTRAP_REPS
    if isinstance(reps, bool) or not isinstance(reps, (int, np.integer)) or reps < 1:
        raise ValueError(f"reps must be a positive int, got {reps!r}")
    return int(reps)


def _check_seed(seed: int) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**32:
        raise ValueError(f"seed must be an int in [0, 2**32), got {seed!r}")
    return int(seed)


def _check_choice(name: str, value: str, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {allowed}, got {value!r}")
    return value


def _as_scores(name: str, scores: Any) -> np.ndarray:
    """``scores`` as a finite float array of shape (runs, tasks); 1-D input is one task."""
    arr = np.asarray(scores, dtype=float)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2:
        raise ValueError(f"{name} must be 1-D (runs,) or 2-D (runs, tasks), got shape {np.shape(scores)}")
    if arr.size == 0:
        raise ValueError(f"{name} must hold at least one run and one task, got shape {np.shape(scores)}")
    _check_finite(name, arr)
    return arr


def _check_finite(name: str, arr: np.ndarray) -> None:
    bad = ~np.isfinite(arr)
    if bad.any():
        kind = "NaN" if np.isnan(arr).any() else "inf"
        where = [tuple(int(i) for i in ix) for ix in np.argwhere(bad)[:5]]
        raise ValueError(f"{name} contains {kind} (non-finite values at indices {where}"
                         f"{', …' if bad.sum() > 5 else ''}); drop or fill failed runs first")


# ----------------------------------------------------------------------------- rliable plumbing
@contextmanager
def _seeded_global_rng(seed: int) -> Iterator[None]:
    """Seed numpy's global RNG for the block and restore the caller's state afterwards."""
    # rliable 1.2.0 draws its resampling indices with np.random.choice (the global RNG) even when a
    # random_state is given, so determinism needs the global state; we put it back untouched.
    saved = np.random.get_state()
    np.random.seed(seed)
    try:
        yield
    finally:
        np.random.set_state(saved)


def _statistic_fn(statistic: str, one_task: bool) -> Callable[[np.ndarray], float]:
    from rliable import metrics

    if statistic == "iqm":
        return metrics.aggregate_iqm
    if statistic == "mean":
        return metrics.aggregate_mean
    if one_task:
        # rliable's median is the median of per-task means: with one task that is the mean of runs.
        return lambda s: np.median(s)
    return metrics.aggregate_median


def _bootstrap(scores: np.ndarray | list[np.ndarray], func: Callable[..., float], level: float,
               reps: int, seed: int) -> tuple[float, float, float]:
    """Point estimate and percentile stratified-bootstrap interval from rliable."""
    from rliable import library

    with _seeded_global_rng(seed):
        points, intervals = library.get_interval_estimates(
            {"x": scores}, lambda *a: np.array([func(*a)]), method="percentile", reps=reps,
            confidence_interval_size=level)
    return float(points["x"][0]), float(intervals["x"][0, 0]), float(intervals["x"][1, 0])


# ----------------------------------------------------------------------------- public API
def expanded_level(level: float, n: int) -> float:
    """The percentile level that makes a bootstrap interval of ``n`` runs cover about ``level`` (Hesterberg's
    expanded percentile interval: z at the new level = sqrt(n / (n - 1)) · t_{n-1} at the nominal one). A plain
    percentile bootstrap covers far less than nominal with few runs (about 74 % for a "95 %" interval at n = 3)."""
    if n < 2:
        raise ValueError(f"n must be >= 2, got {n}")
    z = math.sqrt(n / (n - 1)) * sps.t.ppf(0.5 + level / 2, n - 1)
    return float(min(1.0 - 1e-9, 2 * sps.norm.cdf(z) - 1))


def aggregate(scores: Any, statistic: str = "iqm", level: float = 0.95, reps: int | None = None,
              seed: int = 0) -> Interval:
    """Aggregate of scores over runs (1-D) or (runs, tasks) with a CI that covers ``level`` with few runs too.

    One task: the mean, and the IQM of fewer than 4 runs (which trims nothing and is the mean), get the Student-t
    interval of the mean (no bootstrap covers 95 % with 3 runs: its interval lies inside the data's range).
    Otherwise rliable's stratified bootstrap at the expanded level of :func:`expanded_level`.
    """
    _check_choice("statistic", statistic, STATISTICS)
    level, reps, seed = _check_level(level), _check_reps(reps), _check_seed(seed)
    arr = _as_scores("scores", scores)
    func = _statistic_fn(statistic, one_task=arr.shape[1] == 1)
    n = arr.shape[0]
    if n == 1:
        p = float(func(arr))
        return Interval(p, p, p, 1, statistic, level=level, method=_NO_INTERVAL)
    if arr.shape[1] == 1 and (statistic == "mean" or (statistic == "iqm" and n < 4)):
        x = arr[:, 0]
        half = float(sps.t.ppf(0.5 + level / 2, n - 1) * x.std(ddof=1) / math.sqrt(n))
        p = float(func(arr))
        return Interval(p, p - half, p + half, n, statistic, level=level,
                        method=f"Student-t interval of the mean, {n} runs" +
                               (" (the IQM of fewer than 4 runs is their mean)" if statistic == "iqm" else ""))
    wide = expanded_level(level, n)
    point, low, high = _bootstrap(arr, func, wide, reps, seed)
    return Interval(point, low, high, n, statistic, level=level,
                    method=f"stratified bootstrap, {reps} reps, expanded percentile ({wide:.4f} for {level:g})")


def probability_of_improvement(x: Any, y: Any, level: float = 0.95, reps: int | None = None,
                               seed: int = 0) -> Interval:
    """P(X > Y) (ties count ½, averaged over tasks) of runs ``x`` over runs ``y``, with a bootstrap CI."""
    from rliable import metrics

    level, reps, seed = _check_level(level), _check_reps(reps), _check_seed(seed)
    ax, ay = _as_scores("x", x), _as_scores("y", y)
    if ax.shape[1] != ay.shape[1]:
        raise ValueError(f"x and y must have the same number of tasks, got x {ax.shape} and y {ay.shape}")
    n = min(ax.shape[0], ay.shape[0])
    runs = f"runs: x={ax.shape[0]}, y={ay.shape[0]}"
    stat = "probability of improvement"
    if n == 1:
        p = float(metrics.probability_of_improvement(ax, ay))
        return Interval(p, p, p, n, stat, level=level, method=f"{_NO_INTERVAL} ({runs})")
    point, low, high = _bootstrap([ax, ay], metrics.probability_of_improvement, level, reps, seed)
    return Interval(point, low, high, n, stat, level=level,
                    method=f"stratified independent bootstrap, {reps} reps ({runs})")


def compare(x: Any, y: Any, statistic: str = "iqm", higher_is_better: bool = True, level: float = 0.95,
            reps: int | None = None, seed: int = 0) -> dict[str, Any]:
    """Method x against method y: both intervals, difference, ordering, separation and P(x better)."""
    if not isinstance(higher_is_better, (bool, np.bool_)):
        raise ValueError(f"higher_is_better must be a bool, got {higher_is_better!r}")
    ix = aggregate(x, statistic, level, reps, seed)
    iy = aggregate(y, statistic, level, reps, seed)
    sign = 1.0 if higher_is_better else -1.0
    poi = probability_of_improvement(sign * np.asarray(x, dtype=float), sign * np.asarray(y, dtype=float),
                                     level, reps, seed)
    diff = ix.point - iy.point
    return {
        "statistic": statistic,
        "higher_is_better": bool(higher_is_better),
        "level": float(level),
        "x": ix.as_dict(),
        "y": iy.as_dict(),
        "difference": float(diff),
        "ordered": bool(sign * diff > 0),
        "separated": ix.n > 1 and iy.n > 1 and not ix.overlaps(iy),
        "probability_of_improvement": poi.as_dict(),
    }


def curve_band(curves: Any, method: str = "t", level: float = 0.95, reps: int | None = None,
               seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over seeds (axis 0) of (seeds, points) curves with a per-point CI of the mean."""
    _check_choice("method", method, BAND_METHODS)
    level, reps, seed = _check_level(level), _check_reps(reps), _check_seed(seed)
    arr = np.asarray(curves, dtype=float)
    if arr.ndim != 2 or arr.shape[0] == 0:
        raise ValueError(f"curves must be 2-D (seeds, points) with at least one seed, got shape {arr.shape}")
    _check_finite("curves", arr)
    n = arr.shape[0]
    mean = arr.mean(axis=0)
    if n == 1:
        return mean, mean.copy(), mean.copy()
    if method == "t":
        half = sps.t.ppf(0.5 + level / 2, n - 1) * arr.std(axis=0, ddof=1) / math.sqrt(n)
        return mean, mean - half, mean + half
    rng = np.random.default_rng(seed)
    weights = rng.multinomial(n, np.full(n, 1.0 / n), size=reps) / n  # (reps, seeds): resampled seed counts
    boot = weights @ arr  # (reps, points): the mean of each resample of whole curves
    low, high = np.quantile(boot, [0.5 - level / 2, 0.5 + level / 2], axis=0)
    return mean, low, high


def band_label(n: int, method: str = "t", level: float = 0.95) -> str:
    """What a curve band shows, for legends and titles: e.g. 'mean ± 95 % Student-t CI, 3 seeds'."""
    _check_choice("method", method, BAND_METHODS)
    level = _check_level(level)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n must be a positive int (number of seeds), got {n!r}")
    if n == 1:
        return "mean, 1 seed (no band)"
    kind = {"t": "Student-t", "bootstrap": "bootstrap"}[method]
    return f"mean ± {level * 100:g} % {kind} CI, {int(n)} seeds"
