"""Chapter 2 figures: Fig. 2.3 (optimal values and policy), learning curves, Q errors, prediction errors."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from priorlib.mdp import GridWorld
from priorlib.mdp.gridworld import MOVES
from priorlib.plotting import PALETTE, plot_band, savefig, smooth, use_house_style
from priorlib.stats import band_label

LABELS = {"mc_control": "MC control", "sarsa": "SARSA", "q_learning": "Q-learning", "reinforce": "REINFORCE",
          "actor_critic": "actor-critic", "mc_prediction": "MC prediction", "td0": "TD(0)"}
#: One colour per method, the same in every chapter-2 figure.
COLORS = {m: PALETTE[i] for i, m in enumerate(LABELS)}


def fig2_3_optimal_value_policy(grid: GridWorld, V: np.ndarray, optimal_actions: np.ndarray, path: Path) -> plt.Figure:
    """Fig. 2.3: V* as a heat-map (left) and the optimal actions as arrows (right; ties show every arrow)."""
    use_house_style()
    values = grid.as_grid(V)
    fig, axes = plt.subplots(1, 2, figsize=(8.4, 3.8))
    for ax, title in zip(axes, ("Optimal value function V*", "Optimal policy π*")):
        ax.set_title(title)
        ax.set_xticks(range(grid.width))
        ax.set_yticks(range(grid.height))
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.grid(False)
    im = axes[0].imshow(np.ma.masked_invalid(values), cmap="viridis")
    fig.colorbar(im, ax=axes[0], fraction=0.046)
    for y in range(grid.height):
        for x in range(grid.width):
            if (x, y) in grid.obstacles:
                for ax in axes:
                    ax.add_patch(plt.Rectangle((x - 0.5, y - 0.5), 1, 1, color="0.25"))
                continue
            axes[0].text(x, y, f"{values[y, x]:.2f}", ha="center", va="center",
                         color="white" if values[y, x] < np.nanmax(values) * 0.6 else "black")
            if (x, y) == grid.target:
                axes[1].text(x, y, "target\n+10", ha="center", va="center", color="tab:red")
                continue
            s = grid.state_of((x, y))
            for a in np.flatnonzero(optimal_actions[s]):
                dx, dy = MOVES[a] * 0.32
                axes[1].annotate("", xy=(x + dx, y + dy), xytext=(x, y),
                                 arrowprops={"arrowstyle": "->", "lw": 2, "color": "tab:blue"})
    axes[1].set_xlim(-0.5, grid.width - 0.5)
    axes[1].set_ylim(grid.height - 0.5, -0.5)
    axes[1].set_aspect("equal")
    for k in range(grid.width + 1):
        axes[1].axvline(k - 0.5, color="0.7", lw=0.8)
    for k in range(grid.height + 1):
        axes[1].axhline(k - 0.5, color="0.7", lw=0.8)
    fig.suptitle("Grid-world of Example 2.1 (layout reconstructed; y counted from the top)", fontsize=9)
    savefig(fig, path)
    return fig


def learning_curves(curves: dict[str, np.ndarray], ylabel: str, title: str, path: Path, window: int = 1,
                    reference: float | None = None, reference_label: str = "", logy: bool = False,
                    logx: bool = False, ylim: tuple[float, float] | None = None) -> plt.Figure:
    """Mean and 95 % Student-t band over seeds of per-episode curves, one line per method (trailing ``window``
    average); the title says what the band is."""
    use_house_style()
    fig, ax = plt.subplots()
    for method, c in curves.items():
        y = smooth(c, window) if window > 1 else c
        plot_band(ax, np.arange(1, y.shape[1] + 1), y, f"{LABELS.get(method, method)} ({c.shape[0]} seeds)",
                  color=COLORS.get(method))
    if reference is not None:
        ax.axhline(reference, color="0.3", ls="--", lw=1, label=reference_label)
    if logy:
        ax.set_yscale("log")
    if logx:
        ax.set_xscale("log")
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.set_xlabel("episode")
    ax.set_ylabel(ylabel)
    seeds = {c.shape[0] for c in curves.values()}
    ax.set_title(f"{title}\n{band_label(seeds.pop()) if len(seeds) == 1 else 'mean ± 95 % Student-t CI over seeds'}",
                 fontsize=10)
    ax.legend(fontsize=8)
    savefig(fig, path)
    return fig
