"""Graded checks: the one vocabulary every chapter's claim rules use.

A check compares what we measured with what a claim says and returns one of three outcomes:

* ``holds`` — the claim's direction is separated at 95 %: the interval of the effect lies wholly on the claim's
  side of zero (of the bar, for a threshold check);
* ``fails`` — separated against the claim: the interval lies wholly on the other side;
* ``undetermined`` — the interval contains zero (the bar). Such a check carries its effect size, the spread and
  the seeds (runs) that 80 % power at α = 0.05 would need (Welch's t, as in Colas, Sigaud & Oudeyer 2018,
  *How Many Random Seeds?*), so a reader knows how far the run is from deciding it.

The statistic, everywhere (:data:`STATISTIC`): the IQM over seeds, and for two conditions the difference of their
IQMs. Its 95 % interval is the Welch-t interval of the difference of means when either side has fewer than 4 runs
(the IQM of fewer than 4 runs trims nothing: it is the mean, and no bootstrap covers 95 % with 3 runs), otherwise
rliable's stratified bootstrap of the IQM difference at the expanded percentile level of
:func:`priorlib.stats.expanded_level`. A threshold check grades the IQM's own interval
(:func:`priorlib.stats.aggregate`) against the bar; a count check (k of n trials of one policy) grades the Wilson
interval of the share. A bare :func:`point_check` is allowed only where the claim is one number of a deterministic
computation, and it says so in its ``method``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

OUTCOMES = ("holds", "fails", "undetermined")


def _sps():
    """scipy.stats, loaded on first use (the command line imports this module and must start in well under 1 s)."""
    from scipy import stats

    return stats

#: The confidence level of every interval, and the power and level the seed estimates aim at.
LEVEL, POWER, ALPHA = 0.95, 0.8, 0.05
#: The most seeds a power estimate reports (beyond: "more than" this).
MAX_SEEDS = 10_000
STATISTIC = ("IQM over seeds; two conditions: the difference of IQMs, its 95 % interval Welch-t (either side < 4 "
             "runs, where the IQM is the mean) or rliable's stratified bootstrap at the expanded percentile level")
_KEY_CHARS = set("abcdefghijklmnopqrstuvwxyz0123456789_.-/:")


def _check_key(key: str) -> str:
    if not isinstance(key, str) or not key or set(key) - _KEY_CHARS:
        raise ValueError(f"check key must be a non-empty lower-case identifier (a-z, 0-9, _ . - / :), got {key!r}; "
                         "put numbers in the text, not in the key")
    return key


@dataclass(frozen=True)
class Check:
    """One graded comparison: its stable ``key``, a sentence with the numbers (``text``), the outcome and what
    decided it (the effect on the claim's side of zero, its interval, the runs on each side, the standardised
    effect size, the spread and the seeds 80 % power would need)."""

    key: str
    text: str
    outcome: str
    method: str
    estimate: float | None = None
    low: float | None = None
    high: float | None = None
    n: tuple[int, ...] = ()
    effect_size: float | None = None
    spread: float | None = None
    seeds_needed: int | None = None
    unit: str = "seeds"

    def __post_init__(self) -> None:
        _check_key(self.key)
        if self.outcome not in OUTCOMES:
            raise ValueError(f"unknown check outcome {self.outcome!r} for {self.key}; allowed: {', '.join(OUTCOMES)}")
        if not self.method:
            raise ValueError(f"check {self.key} states no method")

    @property
    def holds(self) -> bool:
        return self.outcome == "holds"

    @property
    def graded(self) -> bool:
        """False for a bare point comparison (a deterministic computation)."""
        return not self.method.startswith("point")

    def needs(self) -> str:
        """How many seeds (runs) would decide an undetermined check, in words."""
        if self.outcome != "undetermined":
            return ""
        if self.seeds_needed is None:
            return "no effect to detect" if self.estimate == 0 else "too few runs to estimate the spread"
        if self.seeds_needed > MAX_SEEDS:
            return f"more than {MAX_SEEDS} {self.unit} per condition"
        return f"~{self.seeds_needed} {self.unit} per condition for 80 % power"

    def summary(self) -> str:
        """The check in one line: text, outcome and — when undetermined — the seeds that would decide it."""
        tail = f" ({self.needs()})" if self.outcome == "undetermined" else ""
        return f"{self.key}: {self.outcome}{tail}"

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["n"] = list(self.n)
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Check:
        return cls(**{**d, "n": tuple(d.get("n", ()))})


def _r(x: float | None, digits: int = 6) -> float | None:
    return None if x is None or not math.isfinite(x) else round(float(x), digits)


def _outcome(low: float, high: float) -> str:
    """``holds`` when the interval of the effect (claim side positive) lies above 0, ``fails`` below, else
    undetermined."""
    if low > 0:
        return "holds"
    if high < 0:
        return "fails"
    return "undetermined"


# ----------------------------------------------------------------------------- power (Colas et al. 2018)
def welch_seeds_needed(effect_size: float, power: float = POWER, alpha: float = ALPHA) -> int | None:
    """Seeds per condition for a two-sided Welch t-test at ``alpha`` to reach ``power`` against a standardised
    difference ``effect_size`` (|Δ| / the pooled sd), equal runs per side. None when the effect is 0 or undefined."""
    if effect_size is None or not math.isfinite(effect_size) or effect_size <= 0:
        return None
    for n in range(2, MAX_SEEDS + 2):
        df = 2 * n - 2
        t = _sps().t.ppf(1 - alpha / 2, df)
        nc = effect_size * math.sqrt(n / 2)
        if _sps().nct.sf(t, df, nc) + _sps().nct.cdf(-t, df, nc) >= power:
            return n
    return MAX_SEEDS + 1


def one_sample_seeds_needed(effect_size: float, power: float = POWER, alpha: float = ALPHA) -> int | None:
    """Seeds for a two-sided one-sample t-test at ``alpha`` to reach ``power`` against ``effect_size``
    (|mean − bar| / sd). None when the effect is 0 or undefined."""
    if effect_size is None or not math.isfinite(effect_size) or effect_size <= 0:
        return None
    for n in range(2, MAX_SEEDS + 2):
        t = _sps().t.ppf(1 - alpha / 2, n - 1)
        nc = effect_size * math.sqrt(n)
        if _sps().nct.sf(t, n - 1, nc) + _sps().nct.cdf(-t, n - 1, nc) >= power:
            return n
    return MAX_SEEDS + 1


def binomial_trials_needed(share: float, bar: float, power: float = POWER, alpha: float = ALPHA) -> int | None:
    """Trials for a two-sided test of a share against ``bar`` at ``alpha`` to reach ``power`` when the true share
    is ``share`` (normal approximation). None when the share equals the bar."""
    if share == bar:
        return None
    za, zb = _sps().norm.ppf(1 - alpha / 2), _sps().norm.ppf(power)
    n = ((za * math.sqrt(bar * (1 - bar)) + zb * math.sqrt(share * (1 - share))) / (share - bar)) ** 2
    return int(min(MAX_SEEDS + 1, max(2, math.ceil(n))))


# ----------------------------------------------------------------------------- the checks
def _values(name: str, x: Any) -> np.ndarray:
    arr = np.asarray(x, dtype=float).ravel()
    if arr.size == 0:
        raise ValueError(f"{name} holds no runs")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} holds non-finite values: {arr.tolist()}")
    return arr


def _direction(better: str) -> float:
    if better not in ("higher", "lower"):
        raise ValueError(f"better must be 'higher' or 'lower', got {better!r}")
    return 1.0 if better == "higher" else -1.0


def _iqm(a: np.ndarray) -> float:
    """The IQM of runs (their mean below 4 runs, where the IQM trims nothing)."""
    from rliable import metrics

    return float(a.mean()) if len(a) < 4 else float(metrics.aggregate_iqm(a[:, None]))


def difference_interval(x: Any, y: Any, level: float = LEVEL, reps: int | None = None, seed: int = 0
                        ) -> tuple[float, float, float, str]:
    """IQM(x) − IQM(y) with its interval (see the module docstring) and the method's name; ``reps`` bootstrap
    resamples (:data:`priorlib.stats.BOOTSTRAP_REPS` unless given)."""
    from priorlib import stats

    reps = stats._check_reps(reps)
    from priorlib.stats import expanded_level
    from rliable import library, metrics

    ax, ay = _values("x", x), _values("y", y)
    nx, ny = len(ax), len(ay)
    if min(nx, ny) < 2:
        return _iqm(ax) - _iqm(ay), -math.inf, math.inf, "a single run on one side: no interval"
    if min(nx, ny) < 4:
        vx, vy = ax.var(ddof=1) / nx, ay.var(ddof=1) / ny
        d = float(ax.mean() - ay.mean())
        se = math.sqrt(vx + vy)
        if se == 0:
            return d, d, d, f"Welch-t interval of the mean difference ({nx} vs {ny} runs, no spread on either side)"
        df = (vx + vy) ** 2 / ((vx ** 2 / (nx - 1) if nx > 1 else 0) + (vy ** 2 / (ny - 1) if ny > 1 else 0))
        half = float(_sps().t.ppf(0.5 + level / 2, df) * se)
        return d, d - half, d + half, f"Welch-t interval of the mean difference ({nx} vs {ny} runs)"
    from priorlib.stats import _seeded_global_rng

    wide = expanded_level(level, min(nx, ny))
    func = lambda a, b: np.array([metrics.aggregate_iqm(a) - metrics.aggregate_iqm(b)])  # noqa: E731
    with _seeded_global_rng(seed):
        points, intervals = library.get_interval_estimates({"d": [ax[:, None], ay[:, None]]}, func,
                                                           method="percentile", reps=reps,
                                                           confidence_interval_size=wide)
    return (float(points["d"][0]), float(intervals["d"][0, 0]), float(intervals["d"][1, 0]),
            f"stratified bootstrap of the IQM difference, {reps} reps, expanded percentile ({wide:.4f})")


def compare_check(key: str, text: str, x: Any, y: Any, better: str = "higher", margin: float = 0.0) -> Check:
    """The claim "x is ``better`` than y" (by more than ``margin``), graded on the interval of IQM(x) − IQM(y)."""
    sign = _direction(better)
    ax, ay = _values(f"{key}: x", x), _values(f"{key}: y", y)
    d, low, high, method = difference_interval(ax, ay)
    eff, lo, hi = (sign * d - margin, sign * low - margin, sign * high - margin) if sign > 0 else \
        (sign * d - margin, sign * high - margin, sign * low - margin)
    spread = math.sqrt((ax.var(ddof=1) if len(ax) > 1 else 0.0) / 2 + (ay.var(ddof=1) if len(ay) > 1 else 0.0) / 2) \
        if len(ax) > 1 and len(ay) > 1 else None
    outcome = _outcome(lo, hi) if math.isfinite(lo) and math.isfinite(hi) else "undetermined"
    size = (abs(eff) / spread if spread else (math.inf if eff != 0 else 0.0)) if spread is not None else None
    need = welch_seeds_needed(size) if outcome == "undetermined" and size is not None else None
    return Check(key, text, outcome, method + (f"; margin {margin:g}" if margin else ""), _r(eff), _r(lo), _r(hi),
                 (len(ax), len(ay)), _r(size, 4), _r(spread), need)


def threshold_check(key: str, text: str, values: Any, bar: float, direction: str = "above") -> Check:
    """The claim "the IQM over runs lies ``direction`` (above / below) ``bar``", graded on the IQM's interval."""
    from priorlib.stats import aggregate

    if direction not in ("above", "below"):
        raise ValueError(f"direction must be 'above' or 'below', got {direction!r}")
    arr = _values(key, values)
    iv = aggregate(arr)
    sign = 1.0 if direction == "above" else -1.0
    eff = sign * (iv.point - bar)
    lo, hi = sorted((sign * (iv.low - bar), sign * (iv.high - bar)))
    if len(arr) == 1:
        return Check(key, text, "undetermined", f"IQM vs bar {bar:g}: a single run, no interval", _r(eff), None, None,
                     (1,), None, None, None)
    sd = float(arr.std(ddof=1))
    outcome = _outcome(lo, hi)
    size = abs(eff) / sd if sd else (math.inf if eff else 0.0)
    need = one_sample_seeds_needed(size) if outcome == "undetermined" else None
    return Check(key, text, outcome, f"IQM {direction} {bar:g}: {iv.method}", _r(eff), _r(lo), _r(hi), (len(arr),),
                 _r(size, 4), _r(sd), need)


def wilson_interval(k: int, n: int, level: float = LEVEL) -> tuple[float, float]:
    """The Wilson score interval of a share of ``k`` successes in ``n`` trials."""
    if n < 1 or not 0 <= k <= n:
        raise ValueError(f"need 0 <= k <= n and n >= 1, got k={k}, n={n}")
    z = _sps().norm.ppf(0.5 + level / 2)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    low = 0.0 if k == 0 else max(0.0, centre - half)          # exact at the ends: rounding must not lift 0 of n
    high = 1.0 if k == n else min(1.0, centre + half)
    return low, high


def count_check(key: str, text: str, k: int, n: int, bar: float, direction: str = "above",
                unit: str = "runs") -> Check:
    """The claim "the share k / n lies ``direction`` ``bar``" over n trials of one policy, graded on the Wilson
    interval; an undetermined check says how many ``unit`` would decide it."""
    if direction not in ("above", "below"):
        raise ValueError(f"direction must be 'above' or 'below', got {direction!r}")
    low, high = wilson_interval(int(k), int(n))
    sign = 1.0 if direction == "above" else -1.0
    eff = sign * (k / n - bar)
    lo, hi = sorted((sign * (low - bar), sign * (high - bar)))
    outcome = _outcome(lo, hi)
    need = binomial_trials_needed(k / n, bar) if outcome == "undetermined" else None
    return Check(key, text, outcome, f"Wilson 95 % interval of {k} of {n} {unit} vs {bar:g}", _r(eff), _r(lo),
                 _r(hi), (int(n),), None, None, need, unit=unit)


def point_check(key: str, text: str, ok: bool, why: str) -> Check:
    """A bare point comparison, allowed only where the claim is one number of a deterministic computation:
    ``why`` says which (it lands in the check's method)."""
    if not why:
        raise ValueError(f"point check {key} must say why a point comparison is enough (a deterministic computation)")
    return Check(key, text, "holds" if bool(ok) else "fails", f"point: {why}")


def beats_baseline(key: str, learner: Any, baseline: Any, margin: float, label: str = "",
                   better: str = "higher") -> Check:
    """The "learned" precondition as one declared rule: the learner's per-seed score beats the baseline's (a
    policy that learns nothing, in the same run) by more than ``margin``, graded like every comparison."""
    x, y = _values(f"{key}: learner", learner), _values(f"{key}: baseline", baseline)
    what = label or key
    # the statistic the interval is on (difference_interval): means when either side has fewer than 4 runs
    stat, f = ("mean", np.mean) if min(len(x), len(y)) < 4 else ("IQM", _iqm)
    text = (f"{what}: {stat} {f(x):.3g} vs baseline {stat} {f(y):.3g} {'+' if better == 'higher' else '−'} "
            f"{margin:g} (over {len(x)} and {len(y)} runs)")
    return compare_check(key, text, x, y, better=better, margin=margin)


# ----------------------------------------------------------------------------- combined checks
def _combined(key: str, text: str, parts: list[Check], word: str, outcome: str, pick: Any) -> Check:
    """A check made of ``parts`` with ``outcome``; undetermined, it needs the seeds ``pick`` (max or min) chooses among
    the undetermined parts'."""
    need = [p.seeds_needed for p in parts if p.outcome == "undetermined" and p.seeds_needed is not None]
    return Check(key, text, outcome, f"{word}: " + "; ".join(f"{p.key} {p.outcome}" for p in parts),
                 n=parts[0].n, seeds_needed=pick(need) if outcome == "undetermined" and need else None)


def all_of(key: str, text: str, parts: list[Check]) -> Check:
    """Every part holds: holds when all hold, fails when one fails, else undetermined (the seeds the slowest
    undetermined part needs)."""
    outs = [p.outcome for p in parts]
    outcome = "fails" if "fails" in outs else "holds" if set(outs) == {"holds"} else "undetermined"
    return _combined(key, text, parts, "all of", outcome, max)


def any_of(key: str, text: str, parts: list[Check]) -> Check:
    """Some part holds: holds when one holds, fails when all fail, else undetermined (the seeds the quickest
    undetermined part needs)."""
    outs = [p.outcome for p in parts]
    outcome = "holds" if "holds" in outs else "fails" if set(outs) == {"fails"} else "undetermined"
    return _combined(key, text, parts, "any of", outcome, min)


@dataclass(frozen=True)
class LearnedRule:
    """A chapter's "learned" precondition, declared once: a learner's per-seed ``metric`` beats a policy that learns
    nothing (measured in the same run) by more than ``margin``, over ``seeds`` (which seeds count), graded as a
    comparison (:func:`beats_baseline`)."""

    margin: float
    metric: str
    seeds: str = "every seed the learner ran"
    baseline: str = "the random policy in the same task"
    better: str = "higher"

    def __post_init__(self) -> None:
        if not (isinstance(self.margin, (int, float)) and math.isfinite(self.margin) and self.margin >= 0):
            raise ValueError(f"margin must be a finite number >= 0, got {self.margin!r}")
        _direction(self.better)

    @property
    def text(self) -> str:
        """The precondition in words, for a rule's ``precondition`` field."""
        word = "above" if self.better == "higher" else "below"
        return (f"the learner's {self.metric} lies {word} {self.baseline}'s by more than {self.margin:g}, the 95 % "
                f"interval of the difference separated ({self.seeds})")

    def check(self, key: str, learner: Any, baseline: Any, label: str = "") -> Check:
        """The graded precondition for one learner (per-seed values) against the baseline's (per-seed or
        per-episode values)."""
        return beats_baseline(key, learner, baseline, self.margin, label=label, better=self.better)

    def check_share(self, key: str, learner: Any, k: int, n: int, label: str = "") -> Check:
        """The graded precondition against a baseline measured as a share, ``k`` of ``n`` episodes of one policy
        (an IQM of 0/1 outcomes would trim them to 0 or 1): the learner's IQM over seeds lies beyond the end of
        the share's Wilson 95 % interval on the claim's side, moved by the margin (a threshold check)."""
        low, high = wilson_interval(int(k), int(n))
        higher = _direction(self.better) > 0
        bar = high + self.margin if higher else low - self.margin
        x = _values(f"{key}: learner", learner)
        text = (f"{label or key}: IQM {_iqm(x):.3g} over {len(x)} seeds vs baseline {k} of {n} "
                f"({k / n:.3g}, Wilson 95 % {'top' if higher else 'bottom'} {high if higher else low:.3g}) "
                f"{'+' if higher else '−'} {self.margin:g}")
        return threshold_check(key, text, x, bar, "above" if higher else "below")
