"""Figures of chapter 5: the true pose and the first two principal components of each learned state (Fig. 5.5),
the success ratio over DDPG training on each state and on the true pose (Fig. 5.6)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from priorlib.agents.outcomes import sliding_share
from priorlib.experiments import ch05
from priorlib.plotting import PALETTE, display_window, plot_band, plot_distinct, savefig, use_house_style
from priorlib.report.store import UnitKey, condition
from priorlib.stats import band_label

WINDOW = 50          # episodes per window of the success ratio
MIN_BAND_SEEDS = 3   # below this a 95 % interval of the mean is wider than the axis: each seed is drawn instead


def fig5_5(path: Path, rec: Any, prof: Any, seed: int | None = None) -> plt.Figure:
    """Fig. 5.5: (a) the held-out true (x, y), (b–) PC1 against PC2 of each method's learned state, every point coloured
    by its distance to the bottom-left target; crash transitions marked."""
    use_house_style()
    seed = prof.seeds[0] if seed is None else seed
    methods = list(prof.methods)
    fig, axes = plt.subplots(1, len(methods) + 1, figsize=(3.1 * (len(methods) + 1), 3.4), layout="constrained")
    states = rec.curve(UnitKey(methods[0], seed), "true_states")
    dist = states[:, 3]
    sc = axes[0].scatter(states[:, 0], states[:, 1], c=dist, s=4, cmap="viridis")
    axes[0].set(xlabel="x (m)", ylabel="y (m)", title="(a) true position", aspect="equal")
    for k, (ax, m) in enumerate(zip(axes[1:], methods)):
        key = UnitKey(m, seed)
        pc, crashed = rec.curve(key, "pc"), rec.curve(key, "crashed").astype(bool)
        ax.scatter(pc[:, 0], pc[:, 1], c=rec.curve(key, "true_states")[:, 3], s=4, cmap="viridis")
        ax.scatter(pc[crashed, 0], pc[crashed, 1], marker="x", s=18, color="red", lw=0.8,
                   label="crash transition" if k == 0 else None)
        ax.set(xlabel="PC1 (a.u.)", ylabel="PC2 (a.u.)", title=f"({chr(98 + k)}) {ch05.LABELS[m]}")
    fig.colorbar(sc, ax=axes, label="distance to the target (m)", shrink=0.8)
    if any(rec.curve(UnitKey(m, seed), "crashed").any() for m in methods):
        fig.legend(loc="outside lower center", fontsize=8, frameon=False)
    fig.suptitle(f"Fig. 5.5: Env-1, target bottom-left, held-out transitions of seed {seed}", fontsize=10)
    savefig(fig, path)
    return fig


def success_on_grid(outcomes: np.ndarray, end_steps: np.ndarray, grid: np.ndarray, window: int = WINDOW
                    ) -> np.ndarray:
    """The ``window``-episode windowed success ratio (outcome "reached") at each env step of ``grid`` (NaN before the
    first window is full)."""
    win = sliding_share(outcomes, "reached", window)                   # window ending at episode window-1+i
    if len(win) == 0:
        return np.full(len(grid), np.nan)
    at = np.asarray(end_steps)[window - 1:]
    out = np.interp(grid, at, win)
    out[grid < at[0]] = np.nan
    return out


def fig5_6(path: Path, rl: Any, prof: Any) -> plt.Figure:
    """Fig. 5.6: success ratio over training (50-episode window) of DDPG on each learned state and on the true pose,
    one panel per map; a 95 % band over seeds from :data:`MIN_BAND_SEEDS` seeds, else the mean and each seed thin."""
    use_house_style()
    maps = list(prof.rl_maps)
    fig, axes = plt.subplots(1, len(maps), figsize=(5.5 * len(maps), 3.8), layout="constrained", squeeze=False)
    grid = np.linspace(0, prof.rl_steps, 101)[1:]
    keys = [UnitKey(condition(a, m), s) for m in maps for a in prof.rl_agents for s in prof.rl_seeds]
    window = display_window(WINDOW, min(len(rl.curve(k, "episode_outcome")) for k in keys))
    for ax, m in zip(axes[0], maps):
        drawn: list[tuple[str, np.ndarray]] = []
        for k, a in enumerate(prof.rl_agents):
            rows = []
            for s in prof.rl_seeds:
                key = UnitKey(condition(a, m), s)
                rows.append(success_on_grid(rl.curve(key, "episode_outcome"), rl.curve(key, "episode_end_step"), grid,
                                            window))
            arr = np.array(rows)
            label = "true pose" if a == "true_pose" else ch05.LABELS[a]
            colour = "black" if a == "true_pose" else PALETTE[k]
            keep = ~np.isnan(arr).any(axis=0)
            if len(arr) >= MIN_BAND_SEEDS:
                plot_band(ax, grid[keep] / 1000, arr[:, keep], f"{label} ({len(arr)} seeds)", colour)
            else:
                plot_distinct(ax, drawn, grid[keep] / 1000, arr[:, keep].mean(axis=0), label,
                              f"{label} ({len(arr)} seed{'s' if len(arr) > 1 else ''})", colour, lw=1.6)
                if len(arr) > 1:
                    for row in arr:
                        ok = ~np.isnan(row)
                        ax.plot(grid[ok] / 1000, row[ok], color=colour, lw=0.6, alpha=0.45)
            test = [rl.metrics(UnitKey(condition(a, m), s))["test_success"] for s in prof.rl_seeds]
            x = prof.rl_steps / 1000 * (1.04 + 0.025 * k)             # right of the curves, one column per agent
            ax.plot([x] * len(test), test, "D", color=colour, ms=4, mec="white", mew=0.5)
        ax.axvline(prof.rl_steps / 1000 * 1.02, color="lightgrey", lw=0.8)
        ax.plot([], [], "D", color="grey", ms=4, label="greedy test on the fixed pairs after training, each seed "
                "(the agent's colour; what 5.fig5.6 judges)")
        n = len(prof.rl_seeds)
        what = band_label(n) if n >= MIN_BAND_SEEDS else \
            f"thick: mean of {n} seeds, thin: each seed" if n > 1 else "1 seed, no band"
        ax.set(xlabel="env steps (thousands)", ylabel=f"success ratio ({window}-episode window)", ylim=(-0.02, 1.02),
               title=f"Fig. 5.6, {m.replace('ch4_env', 'Env-')}: {what}")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    ncol = min(5 if max(map(len, labels), default=0) <= 32 else 2, len(labels))   # long labels: fewer columns
    fig.legend(handles, labels, loc="outside lower center", ncol=max(ncol, 1), fontsize=8, frameon=False)
    savefig(fig, path)
    return fig


def fig5_7(path: Path, rl: Any, prof: Any) -> plt.Figure:
    """Fig. 5.7: ours' trajectories through each trained map's labelled target sequence (Env-2 and Env-3 in full,
    Env-1 at default; every attempt of the first RL seed, the title counting every seed's; the targets numbered in
    order)."""
    from priorlib.envs.maps import load_map
    from priorlib.envs.render import draw_map

    use_house_style()
    maps = ch05.sequence_maps(prof)
    fig, axes = plt.subplots(1, max(1, len(maps)), figsize=(5.2 * max(1, len(maps)), 4.6), layout="constrained",
                             squeeze=False)
    seed = prof.rl_seeds[0]
    if not maps:
        axes[0, 0].text(0.5, 0.5, f"Fig. 5.7 is not run at the {prof.name} profile:\nours trains in no map with "
                        "a target sequence", ha="center", va="center", fontsize=11)
        axes[0, 0].set_axis_off()
    for ax, m in zip(axes[0], maps):
        key = UnitKey(condition("ours", m), seed)
        draw_map(ax, load_map(m), starts=False, targets=False)
        start, targets = ch05.SEQUENCES[m]
        seq = rl.metrics(key)["sequence"]
        for i, p in enumerate(rl.curve(key, "sequence_paths")):
            p = p[~np.isnan(p[:, 0])]
            ax.plot(p[:, 0], p[:, 1], color=PALETTE[i % len(PALETTE)], lw=1,
                    label=f"attempt {i + 1}: {seq['reached'][i]}/{seq['targets']} reached")
        for j, t in enumerate(targets):
            ax.plot(*t, "o", color="red", ms=9, mfc="none")
            ax.annotate(str(j + 1), t, xytext=(6, 6), textcoords="offset points", color="red", fontsize=9)
        ax.plot(*start[:2], "s", color="black", ms=6, label="start")
        seeds = ch05.seeds_on(prof, m)
        done = [c for s in seeds for c in rl.metrics(UnitKey(condition("ours", m), s))["sequence"]["completed"]]
        ax.set(xlabel="x (m)", ylabel="y (m)", aspect="equal",
               title=f"Fig. 5.7, {m.replace('ch4_env', 'Env-')}: targets in order 1–{len(targets)}, seed {seed} drawn\n"
                     f"whole sequence in {sum(map(bool, done))} of {len(done)} attempts ({len(seeds)} "
                     f"seed{'s' if len(seeds) > 1 else ''})")
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    savefig(fig, path)
    return fig


MODE_LABELS = {"nominal": "nominal", "lights": "lights dimmed to 0.3 (3–8 s)",
               "obstacle": "box across the path at 3 s (twin only)"}


def fig_transfer(path: Path, rl: Any, prof: Any) -> plt.Figure:
    """The transfer: the transfer policy's runs in the 2-D world (dashed) and the pybullet twin (solid) per mode."""
    from priorlib.envs.maps import load_map
    from priorlib.envs.render import draw_map

    use_house_style()
    key = UnitKey(condition("ours", prof.transfer_map), prof.rl_seeds[0])
    spec = load_map(prof.transfer_map)
    counts = rl.metrics(key)["transfer"]
    modes = list(ch05.TRANSFER_MODES)
    pairs = ch05.eval_pairs(prof, prof.transfer_map, n=prof.transfer_episodes)
    fig, axes = plt.subplots(1, len(modes), figsize=(5.0 * len(modes), 4.4), layout="constrained")
    for ax, mode in zip(axes, modes):
        draw_map(ax, spec, starts=False, targets=False)
        for i, p in enumerate(pairs):
            ax.plot(*p["start"][:2], "s", color="black", ms=4, label="starts" if i == 0 else None)
            ax.plot(*p["target"], "x", color="red", ms=6, label="targets" if i == 0 else None)
        for backend, colour, ls in (("2d", "grey", "--"), ("pybullet", PALETTE[0], "-")):
            name = f"path_{backend}_{mode}"
            if f"{backend}/{mode}" not in counts:
                continue
            for i, p in enumerate(rl.curve(key, name)):
                p = p[~np.isnan(p[:, 0])]
                ax.plot(p[:, 0], p[:, 1], ls, color=colour, lw=0.8, alpha=0.7,
                        label=("2-D world" if backend == "2d" else "pybullet twin") if i == 0 else None)
        c = counts[f"pybullet/{mode}"]
        ax.set(xlabel="x (m)", ylabel="y (m)", aspect="equal",
               title=f"{MODE_LABELS[mode]}\ntwin reached {c['reached']}/{c['runs']}, crashed {c['crashed']}")
    handles = {h.get_label(): h for ax in axes for h in ax.get_legend_handles_labels()[0]}
    fig.legend(list(handles.values()), list(handles), loc="outside lower center", ncol=len(handles), fontsize=8,
               frameon=False)
    fig.suptitle(f"Transfer: ours trained in {prof.transfer_map.replace('ch4_env', 'Env-')} of the 2-D world "
                 f"(seed {prof.rl_seeds[0]}), run unchanged in the same room (fixed start–target pairs)", fontsize=10)
    savefig(fig, path)
    return fig


#: The drawing function of each figure (file names: ``ch05.FIGURE_NAMES``).
FIGURES = {"fig5.5": fig5_5, "fig5.6": fig5_6, "fig5.7": fig5_7, "transfer": fig_transfer}
