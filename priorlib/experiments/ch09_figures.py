"""Figures of chapter 9: map completeness and actions over training per reward and start mode (Fig. 9.4), every test
run's trajectory per planner in the unseen apartments (Figs 9.5 / 9.6), and Table 9.2's completeness beside the
thesis's."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from priorlib.experiments import ch09
from priorlib.plotting import plot_distinct, savefig, smooth, use_house_style
from priorlib.report.store import UnitKey

SHORT = {"sparse": "Sparse", "oracle": "Oracle", "infogain": "Info-gain", "curiosity": "Curiosity",
         "frontier": "Frontier"}


def fig9_4(path: Path, rl: Any, base: Any, prof: Any) -> plt.Figure:
    """Fig. 9.4: per start mode (rows), each reward's final map completeness ζ and actions per training episode
    (columns), a trailing mean over 10 episodes, mean over seeds (thin: each seed when there are several); the random
    policy's mean ζ dashed."""
    use_house_style()
    starts = list(prof.starts)
    fig, axes = plt.subplots(len(starts), 2, figsize=(11.0, 3.6 * len(starts)), layout="constrained", squeeze=False)
    n_seeds = len(prof.seeds)
    for row, s in zip(axes, starts):
        for ax, key, ylabel in ((row[0], "completeness", "final map completeness ζ of the episode"),
                                (row[1], "length", "actions in the episode")):
            drawn: list[tuple[str, np.ndarray]] = []
            for r in prof.rewards:
                ys = [ch09.training_curve(rl, r, s, seed, key) for seed in prof.seeds]
                n = min(len(y) for y in ys)
                if n == 0:
                    continue
                arr = np.array([smooth(y[:n], ch09.WINDOW) for y in ys])
                x = np.arange(1, n + 1)
                plot_distinct(ax, drawn, x, arr.mean(axis=0), ch09.LABELS[r], ch09.LABELS[r], ch09.COLOURS[r])
                for one in arr if n_seeds > 1 else []:
                    ax.plot(x, one, color=ch09.COLOURS[r], lw=0.5, alpha=0.4)
            if key == "completeness":
                rnd = float(np.mean(ch09.random_completeness(base, prof, s)))
                ax.axhline(rnd, color=ch09.COLOURS["random"], ls="--", lw=1,
                           label=f"{ch09.LABELS['random']} (mean {rnd:.2f})")
                ax.axhline(ch09.COMPLETE_AT, color="black", ls=":", lw=1, label=f"complete (ζ = {ch09.COMPLETE_AT})")
                ax.set_ylim(0, 1.02)
            else:
                ax.set_ylim(0, prof.max_steps * 1.05)
            ax.set(xlabel="training episode (all robots, in the order they ended)", ylabel=ylabel,
                   title=f"{s} start: {'map completeness' if key == 'completeness' else 'actions'}")
        row[1].legend(*row[0].get_legend_handles_labels(), fontsize=7, loc="center left", bbox_to_anchor=(1.02, 0.5),
                      framealpha=0.9)
    what = f"{ch09.WINDOW}-episode trailing mean, {n_seeds} seed{'s' if n_seeds > 1 else ''}" + \
        (" (thin: each seed)" if n_seeds > 1 else "")
    fig.suptitle(f"Fig. 9.4: training in Env-1, {what} (the thesis: 400 episodes per agent)")
    savefig(fig, path)
    return fig


def fig_trajectories(path: Path, rl: Any, base: Any, prof: Any, map_name: str, number: str,
                     start: str = "random") -> plt.Figure:
    """Figs 9.5 / 9.6: every test run's true path in ``map_name`` per planner (the ``start``-start agents of the first
    seed, and the frontier explorer), each run's end marked, ζ mean in the title."""
    from priorlib.envs.maps import load_map
    from priorlib.envs.render import draw_map

    use_house_style()
    planners = list(prof.rewards) + ["frontier"]
    fig, axes = plt.subplots(1, len(planners), figsize=(3.3 * len(planners), 3.3), layout="constrained",
                             squeeze=False)
    spec = load_map(map_name)
    one = replace(prof, seeds=prof.seeds[:1])          # the plotted seed's runs (the title's numbers too)
    nums = ch09.table_numbers(rl, base, one, start)[map_name]
    for ax, a in zip(axes[0], planners):
        draw_map(ax, spec, starts=True, targets=False, wall_width=1.5)
        if a == "frontier":
            paths = base.curve(UnitKey(f"frontier/{map_name}", 0), "paths")
        else:
            paths = rl.curve(UnitKey(f"{a}/{start}", prof.seeds[0]), f"test_{map_name}_paths")
        for p in paths:
            p = p[~np.isnan(p[:, 0])]
            ax.plot(p[:, 0], p[:, 1], color=ch09.COLOURS[a], lw=0.7, alpha=0.7)
            ax.plot(*p[-1], "x", color="black", ms=4)
        n = nums[a]
        ax.set_title(f"{SHORT[a]}: ζ {100 * n['completeness_mean']:.0f} %, {n['path_mean']:.1f} m\n"
                     f"({n['runs']} runs, {n['crashed']} crashed)", fontsize=8)
        ax.tick_params(labelsize=7)
    fig.suptitle(f"Fig. {number}: test runs in {ch09.MAP_LABELS[map_name]} ({start}-start agents, seed "
                 f"{prof.seeds[0]}, {prof.test_starts} of the green-boxed starts; ×: where each run ended)", fontsize=9)
    savefig(fig, path)
    return fig


def fig_table9_2(path: Path, rl: Any, base: Any, prof: Any, start: str = "random") -> plt.Figure:
    """Table 9.2 as bars: per apartment each planner's mean final ζ over its runs (error bar: the IQM's 95 % CI,
    dots: the runs), the thesis's mean as a diamond."""
    use_house_style()
    maps = list(prof.test_maps)
    planners = list(prof.rewards) + ["frontier"]
    fig, axes = plt.subplots(1, len(maps), figsize=(5.2 * len(maps), 3.8), layout="constrained", squeeze=False)
    nums = ch09.table_numbers(rl, base, prof, start)
    for ax, m in zip(axes[0], maps):
        for i, a in enumerate(planners):
            n = nums[m][a]
            iqm = n["completeness_iqm"]
            ax.bar(i, 100 * n["completeness_mean"], color=ch09.COLOURS[a], alpha=0.75,
                   label="ours: mean over runs" if i == 0 else None)
            ax.errorbar(i, 100 * iqm["point"], yerr=[[100 * (iqm["point"] - iqm["low"])],
                                                      [100 * (iqm["high"] - iqm["point"])]],
                        fmt="none", ecolor="black", capsize=3, label="ours: IQM 95 % CI" if i == 0 else None)
            recs = (ch09.frontier_records(base, m) if a == "frontier" else ch09.test_records(rl, a, start, prof, m))
            z = [100 * r["completeness"] for r in recs]
            ax.plot(np.full(len(z), i) + np.linspace(-0.2, 0.2, len(z)), z, ".", color="black", ms=3,
                    label="ours: each run" if i == 0 else None)
            ax.plot(i, ch09.THESIS_TABLE_9_2[m][a][0][0], "D", color="white", mec="black", ms=7,
                    label="thesis: mean of 12 runs" if i == 0 else None)
        ax.set_xticks(range(len(planners)), [SHORT[a] for a in planners], fontsize=8)
        ax.set(ylabel="final map completeness ζ (%)", ylim=(0, 105),
               title=f"{ch09.MAP_LABELS[m]} ({nums[m]['curiosity']['runs']} runs per learned agent, "
                     f"{nums[m]['frontier']['runs']} frontier runs)")
    axes[0][0].legend(fontsize=7, loc="lower left")
    fig.suptitle(f"Table 9.2: map completeness in the unseen apartments with the RBPF ({start}-start agents after "
                 f"{prof.test_steps} steps; the frontier explorer where it stopped, ≤ {prof.frontier_steps} steps)",
                 fontsize=10)
    savefig(fig, path)
    return fig
