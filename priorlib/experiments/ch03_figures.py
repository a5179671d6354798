"""Figures of chapter 3: Fig. 3.13 (dense vs sparse rewards), SB3 learning curves, PCA of learned states."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from priorlib.experiments import ch03
from priorlib.experiments.contract import UnitKey, condition
from priorlib.plotting import PALETTE, plot_band, savefig, smooth, use_house_style
from priorlib.stats import band_label


def _padded(curves: list[np.ndarray]) -> np.ndarray:
    """Curves of unequal length as one array, each padded with its last value."""
    n = max(len(c) for c in curves)
    return np.array([np.concatenate([c, np.full(n - len(c), c[-1] if len(c) else np.nan)]) for c in curves])


def shaping_figure(path: Path, rec: Any, seeds: tuple[int, ...]) -> plt.Figure:
    """Fig. 3.13: reward along the optimal path for both rewards; and greedy path length against episodes."""
    use_house_style()
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6), layout="constrained")
    ax = axes[0]
    for kind, colour in (("sparse", PALETTE[0]), ("dense", PALETTE[1])):
        r = ch03.optimal_path_rewards(kind)
        ax.plot(np.arange(1, len(r) + 1), r, "o-", color=colour, ms=3, label=kind)
    ax.set_xlabel("step along the optimal path")
    ax.set_ylabel("reward")
    ax.set_title("Fig. 3.13: reward following the optimal policy", fontsize=9)
    ax.legend()
    optimal = ch03.shortest_path_length()
    for ax, learner in zip(axes[1:], ("q_learning", "dqn")):
        for kind, colour in (("sparse", PALETTE[0]), ("dense", PALETTE[1])):
            curves = rec.curves(condition(learner, kind), "path_length", seeds)
            arr = np.minimum(_padded(curves), 100.0)          # a policy that never arrives plots at the cap
            plot_band(ax, np.arange(1, arr.shape[1] + 1), arr, f"{kind} (median conv. "
                      f"{rec.summary[condition(learner, kind)]:.0f} ep.)", colour)
        ax.axhline(optimal, color="black", lw=0.8, ls="--", label=f"shortest path ({optimal})")
        ax.set_ylim(0, 105)
        ax.set_xlabel("episode")
        ax.set_ylabel("greedy path length (moves, 100 = never arrives)")
        ax.set_title(f"{'tabular Q-learning' if learner == 'q_learning' else 'DQN'}: {band_label(len(seeds))}",
                     fontsize=9)
        ax.legend(fontsize=7)
    savefig(fig, path)
    return fig


def control_figure(path: Path, rec: Any, seeds: tuple[int, ...]) -> plt.Figure:
    """Episode return against timesteps for DQN and PPO on CartPole-v1 and DDPG and TD3 on Pendulum-v1."""
    use_house_style()
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6), layout="constrained")
    for ax, algos, env in ((axes[0], ("dqn", "ppo"), "CartPole-v1"), (axes[1], ("ddpg", "td3"), "Pendulum-v1")):
        for k, algo in enumerate(algos):
            steps = max(rec.per_seed(algo, "steps", seeds))
            grid = np.linspace(0, steps, 60)
            curves = []
            for s in seeds:
                r, t = rec.curve(UnitKey(algo, s), "returns"), rec.curve(UnitKey(algo, s), "end_steps")
                if len(r) == 0:
                    continue
                curves.append(np.interp(grid, t, smooth(r, 5)))
            if curves:
                plot_band(ax, grid, np.array(curves), algo.upper(), PALETTE[k])
        zoo = ch03.ZOO_PUBLISHED[algos[0]]["mean"]
        ax.axhline(zoo, color="0.3", ls="--", lw=1, label=f"RL-Zoo published, deterministic eval ({zoo:g})")
        ax.set_xlabel("timesteps")
        ax.set_ylabel("episode return (trailing 5-episode mean)")
        ax.set_title(f"SB3 on {env}: {band_label(len(seeds))}", fontsize=9)
        ax.legend()
    savefig(fig, path)
    return fig


def srl_figure(path: Path, rec: Any, seed: int) -> plt.Figure:
    """First two principal components of each learned state, coloured by the true x and by the true y."""
    use_house_style()
    fig, axes = plt.subplots(2, len(ch03.SRL_METHODS), figsize=(5 * len(ch03.SRL_METHODS), 7.5), layout="constrained")
    for j, method in enumerate(ch03.SRL_METHODS):
        key = UnitKey(method, seed)
        pc, true = rec.curve(key, "pc"), rec.curve(key, "true_states")
        m = rec.metrics(key)
        for i, (dim, name) in enumerate(((0, "x"), (1, "y"))):
            ax = axes[i, j]
            sc = ax.scatter(pc[:, 0], pc[:, 1], c=true[:, dim], s=4, cmap="viridis")
            ax.set_title(f"{method} (seed {seed}): GTC(x, y) {m['gtc_xy']:.2f}, KNN-MSE {m['knn_mse_xy']:.3f}",
                         fontsize=8)
            ax.set_xlabel("PC 1")
            ax.set_ylabel("PC 2")
            fig.colorbar(sc, ax=ax, label=f"true {name} (m)")
    fig.suptitle("Learned states on held-out random-policy data in Env-1 (LiDAR + camera)", fontsize=9)
    savefig(fig, path)
    return fig
