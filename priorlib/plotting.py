"""The house plotting style, and figure saving without timestamp metadata."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

import matplotlib.pyplot as plt
import numpy as np

from priorlib.stats import curve_band

#: One colour per method name, so a method looks the same in every chapter.
PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf")

STYLE = {
    "figure.dpi": 100,
    "savefig.dpi": 120,
    "figure.figsize": (6.4, 4.0),
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.prop_cycle": matplotlib.cycler(color=PALETTE),
    "font.size": 10,
    "legend.frameon": False,
    "svg.hashsalt": "priorlib",
}


def use_house_style() -> None:
    """Apply the house matplotlib style globally."""
    plt.rcParams.update(STYLE)


def savefig(fig: plt.Figure, path: str | Path) -> Path:
    """Save ``fig`` as PNG at ``path`` (folders created) with no timestamp or software metadata."""
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ValueError(f"figure path {str(path)!r} must end in .png")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png", metadata={"Software": None}, bbox_inches="tight")
    return path


def mean_band(curves: np.ndarray, method: str = "t", level: float = 0.95) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over axis 0 (seeds) with a per-point confidence band of the mean (see ``stats.curve_band``)."""
    return curve_band(curves, method=method, level=level)


def smooth(y: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average along the last axis (window ≥ 1; the first points average what exists)."""
    if window < 1:
        raise ValueError(f"window must be >= 1, got {window}")
    y = np.asarray(y, dtype=float)
    c = np.cumsum(y, axis=-1)
    out = np.empty_like(c)
    out[..., :window] = c[..., :window] / np.arange(1, min(window, y.shape[-1]) + 1)
    out[..., window:] = (c[..., window:] - c[..., :-window]) / window
    return out


def plot_band(ax: plt.Axes, x: np.ndarray, curves: np.ndarray, label: str, color: str | None = None,
              method: str = "t") -> None:
    """Plot the mean over seeds with its 95 % confidence band of the mean (Student-t by default)."""
    mean, lo, hi = mean_band(curves, method=method)
    (line,) = ax.plot(x, mean, label=label, color=color, lw=1.5)
    ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.2, lw=0)


def identical_to(drawn: list[tuple[str, np.ndarray]], y: np.ndarray) -> str | None:
    """The label of an already drawn curve equal to ``y`` (agents that have not started learning draw the same
    curve, and the last one drawn hides the others): such a curve is drawn dashed and labelled "identical to …"."""
    y = np.asarray(y)
    return next((label for label, d in drawn if d.shape == y.shape and np.array_equal(d, y, equal_nan=True)), None)


def display_window(window: int, shortest: int) -> int:
    """The sliding window a learning curve is drawn with: ``window`` (the thesis's), or — where a run has fewer
    episodes than that (a smoke run) — a third of the shortest run's episodes, so that the curve shows what the run
    has instead of nothing."""
    return window if shortest >= window else max(1, shortest // 3)


def not_run_figure(fig: plt.Figure, axes: Any, path: str | Path, why: str) -> plt.Figure:
    """A figure whose experiment the profile skips: blank panels, the first titled with ``why``; saved."""
    for ax in np.atleast_1d(axes):
        ax.set_axis_off()
    np.atleast_1d(axes)[0].set_title(why)
    savefig(fig, path)
    return fig


def plot_distinct(ax: plt.Axes, drawn: list[tuple[str, np.ndarray]], x: np.ndarray, y: np.ndarray, name: str,
                  label: str, color: str, lw: float = 1.5) -> None:
    """Plot the curve ``y`` named ``name`` (legend ``label``) and add it to ``drawn``; a curve equal to one already
    drawn there (:func:`identical_to`) is dashed and its label says ", identical to …"."""
    same = identical_to(drawn, y)
    ax.plot(x, y, color=color, lw=lw, ls="--" if same else "-", label=label + (f", identical to {same}" if same else ""))
    drawn.append((name, np.asarray(y)))
