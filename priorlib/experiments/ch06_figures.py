"""Figures of chapter 6: the observations (Fig. 6.8), the learned latent states of the grids (Figs 6.10, B.2) and of
the arena (Fig. 6.13), ours' latent actions and transitions (Figs 6.11, B.1), and the E2 learning curves (Figs 6.12,
6.14), each shown as the thesis's best 3 seeds and over every seed."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from priorlib.experiments import ch06
from priorlib.plotting import PALETTE, plot_band, savefig, use_house_style
from priorlib.report.store import UnitKey, condition
from priorlib.stats import band_label

LABELS = {"ours": "ours", "mdp_h": "MDP-H [87]", "d_mdp": "D-MDP [102]", "jsae": "JSAE", "jsae_c": "JSAE-C"}
ALGO_LABELS = {"td3_latent": "latent TD3 (ours)", "dqn_mdph": "DQN on MDP-H"}
SHORT = {"g6": "6 × 6", "g14": "14 × 14", "g5d": "5 × 5 + distractors"}
ENV_LABELS = {"g6": "6 × 6, 4 actions", "g14": "14 × 14, 8 actions", "g5d": "5 × 5, 4 actions, 3 distractors",
              "arena3": "arena, 3 actions", "arena8": "arena, 8 actions"}
MOVE_NAMES = {(0, -1): "up", (0, 1): "down", (-1, 0): "left", (1, 0): "right", (-1, -1): "up-left",
              (1, -1): "up-right", (-1, 1): "down-left", (1, 1): "down-right"}


def fig6_8(path: Path, prof: Any) -> plt.Figure:
    """Fig. 6.8 (and the arena's onboard image of Fig. 6.9): one observation of each environment as the agents see
    it."""
    use_house_style()
    envs = [e for e in ch06.ENVS if e != "arena8"]
    fig, axes = plt.subplots(1, len(envs), figsize=(3.0 * len(envs), 3.3), layout="constrained")
    for ax, e in zip(axes, envs):
        env = ch06.make_env(e)
        obs, _ = env.reset(seed=3)
        img = obs[ch06.obs_key(e)]
        env.close()
        ax.imshow(img, interpolation="nearest")
        ax.set(title=f"{ENV_LABELS[e]}\n{img.shape[1]} × {img.shape[0]} px RGB", xticks=[], yticks=[])
        ax.grid(False)
    fig.suptitle("Fig. 6.8: what the encoder sees (grids: agent, fixed target top right, G5D's moving distractors; "
                 "arena: the robot's camera)", fontsize=10)
    savefig(fig, path)
    return fig


def _latent_panel(ax: Any, pc: np.ndarray, reward: np.ndarray, title: str, vmin: float, vmax: float) -> Any:
    """PC1 against PC2 coloured by Eq. 6.13's distance term; the transitions onto the target (+1) drawn as stars so
    that they do not stretch the colour scale."""
    goal = np.asarray(reward) >= 1.0
    sc = ax.scatter(pc[~goal, 0], pc[~goal, 1], c=reward[~goal], s=6, cmap="viridis", vmin=vmin, vmax=vmax)
    ax.scatter(pc[goal, 0], pc[goal, 1], marker="*", s=60, color="red", label="transition onto the target (+1)")
    ax.ticklabel_format(style="sci", scilimits=(-2, 3))
    ax.set(xlabel="PC1 (a.u.)", ylabel="PC2 (a.u.)", title=title)
    return sc


def latent_states(path: Path, rec: Any, prof: Any, env_name: str, fig_name: str, seed: int | None = None) -> plt.Figure:
    """The first two principal components of every method's held-out latent states in one grid, coloured by the
    Eq. 6.13 reward of the transition, each panel titled with its grid scores (Fig. 6.10: 14 × 14; Fig. B.2: 6 × 6)."""
    use_house_style()
    seed = prof.seeds[0] if seed is None else seed
    methods = ch06.ENV_METHODS[env_name]
    fig, axes = plt.subplots(1, len(methods), figsize=(3.2 * len(methods), 3.6), layout="constrained")
    sc = None
    rewards = np.concatenate([rec.curve(UnitKey(condition(m, env_name), seed), "reward") for m in methods])
    shaping = rewards[rewards < 1.0]
    lo, hi = (float(shaping.min()), float(shaping.max())) if len(shaping) else (-1.0, 0.0)
    for k, (ax, m) in enumerate(zip(np.atleast_1d(axes), methods)):
        key = UnitKey(condition(m, env_name), seed)
        met = rec.metrics(key)
        sc = _latent_panel(ax, rec.curve(key, "pc"), rec.curve(key, "reward"),
                           f"({chr(97 + k)}) {LABELS[m]}\nT {met['trustworthiness']:.2f}, "
                           f"ρ {met['rank_correlation']:.2f}", lo, hi)
    fig.colorbar(sc, ax=axes, label="reward of the transition (Eq. 6.13: −η · distance)", shrink=0.8)
    if (rewards >= 1.0).any():
        handles, labels = np.atleast_1d(axes)[0].get_legend_handles_labels()
        fig.legend(handles[:1], labels[:1], loc="outside lower center", fontsize=8, frameon=False)
    fig.suptitle(f"{fig_name}: {ENV_LABELS[env_name]}, first two PCs of the held-out latent states, seed {seed} "
                 f"(T: trustworthiness, ρ: distance rank correlation; 'recovers' = T ≥ {ch06.T_MIN}, ρ ≥ "
                 f"{ch06.RHO_MIN})", fontsize=9)
    savefig(fig, path)
    return fig


def fig6_10(path: Path, rec: Any, prof: Any) -> plt.Figure:
    """Fig. 6.10: the five methods' latent states of the 14 × 14 grid."""
    return latent_states(path, rec, prof, "g14", "Fig. 6.10")


def figB_2(path: Path, rec: Any, prof: Any) -> plt.Figure:
    """Fig. B.2: the five methods' latent states of the 6 × 6 grid."""
    return latent_states(path, rec, prof, "g6", "Fig. B.2")


def _pca2(x: np.ndarray) -> np.ndarray:
    from sklearn.decomposition import PCA

    return PCA(n_components=2).fit_transform(np.asarray(x, float))


def _action_row(axes: Any, rec: Any, env_name: str, seed: int, colour_by_decoded: bool = False) -> None:
    """Ours' latent actions ψe(s̄, a) and latent transitions ΔT̄ over every cell × action, first two PCs, coloured by
    the discrete action (or, for the latent actions, by the action δd decodes)."""
    key = UnitKey(condition("ours", env_name), seed)
    met = rec.metrics(key)
    env = ch06.make_env(env_name, distractors=0)
    moves = [tuple(int(v) for v in m) for m in env.moves]
    env.close()
    act = np.asarray(rec.curve(key, "pair_action")).astype(int)
    for ax, name, what in ((axes[0], "latent_action", "latent actions ψe(s̄, a)"),
                           (axes[1], "delta", "latent transitions ΔT̄")):
        pc = _pca2(rec.curve(key, name))
        lab = np.asarray(rec.curve(key, "decoded")).astype(int) if colour_by_decoded and name == "latent_action" \
            else act
        for a, mv in enumerate(moves):
            sel = lab == a
            ax.scatter(pc[sel, 0], pc[sel, 1], s=5, color=PALETTE[a % len(PALETTE)], label=f"{a}: {MOVE_NAMES[mv]}")
        sil = met["silhouette_actions" if name == "latent_action" else "silhouette_transitions"]
        ax.ticklabel_format(style="sci", scilimits=(-2, 3))
        ax.set(xlabel="PC1 (a.u.)", ylabel="PC2 (a.u.)",
               title=f"{SHORT[env_name]}: {what}\nsilhouette {sil:.2f}" +
                     (f", decoder accuracy {met['decoder_accuracy']:.2f}" if name == "latent_action" else
                      f", Procrustes disparity {met['procrustes_disparity']:.3f}"))
    axes[1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                   title="action (both panels)" if not colour_by_decoded else "left: decoded action\nright: action")


def fig6_11(path: Path, rec: Any, prof: Any, seed: int | None = None) -> plt.Figure:
    """Fig. 6.11: ours' latent actions and latent transitions in each grid the profile ran (rows), coloured by the
    discrete action; each cell × action pair once."""
    use_house_style()
    seed = prof.seeds[0] if seed is None else seed
    grids = [e for e in ch06.GRID_ENVS if e in prof.envs]
    fig, axes = plt.subplots(len(grids), 2, figsize=(9.5, 3.6 * len(grids)), layout="constrained", squeeze=False)
    for row, e in zip(axes, grids):
        _action_row(row, rec, e, seed)
    fig.suptitle(f"Fig. 6.11: ours, first two PCs over every cell × action, seed {seed}", fontsize=10)
    savefig(fig, path)
    return fig


def figB_1(path: Path, rec: Any, prof: Any, seed: int | None = None) -> plt.Figure:
    """Fig. B.1: ours on the 6 × 6 grid, latent actions coloured by the action δd decodes, latent transitions by the
    true action."""
    use_house_style()
    seed = prof.seeds[0] if seed is None else seed
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 3.8), layout="constrained")
    _action_row(axes, rec, "g6", seed, colour_by_decoded=True)
    fig.suptitle(f"Fig. B.1: ours, 6 × 6 grid, every cell × action, seed {seed}", fontsize=10)
    savefig(fig, path)
    return fig


def fig6_13(path: Path, rec: Any, prof: Any, seed: int | None = None) -> plt.Figure:
    """Fig. 6.13: the first three principal components of the five methods' held-out latent states in the 3-action
    arena, coloured by the robot's distance to the target (Eq. 6.14's reward is −0.05 × it away from the target and
    walls); the thesis's PC ranges beside ours in each title."""
    use_house_style()
    seed = prof.seeds[0] if seed is None else seed
    methods = ch06.ENV_METHODS["arena3"]
    fig = plt.figure(figsize=(13.5, 9.0))
    sc, axes = None, []
    for k, m in enumerate(methods):
        ax = fig.add_subplot(2, 3, k + 1, projection="3d")
        axes.append(ax)
        key = UnitKey(condition(m, "arena3"), seed)
        pc, dist = rec.curve(key, "pc"), rec.curve(key, "true_states")[:, 3]
        sc = ax.scatter(pc[:, 0], pc[:, 1], pc[:, 2], c=dist, s=4, cmap="viridis_r")
        ours, thesis = rec.metrics(key)["pc_ranges"], ch06.THESIS_PC_RANGES[m]
        ax.set_xlabel("PC1", labelpad=2)
        ax.set_ylabel("PC2", labelpad=2)
        ax.set_zlabel("PC3", labelpad=2)
        ranges = "\n".join(f"PC{i + 1}: {lo:.2g} … {hi:.2g} (thesis {t[0]:g} … {t[1]:g})"
                            for i, ((lo, hi), t) in enumerate(zip(ours, thesis)))
        ax.set_title(f"({chr(97 + k)}) {LABELS[m]}\n{ranges}", fontsize=8)
        ax.tick_params(labelsize=6)
    cax = fig.add_axes((0.72, 0.12, 0.015, 0.3))
    fig.colorbar(sc, cax=cax, label="distance to the target (m)")
    fig.text(0.70, 0.46, "Eq. 6.14's reward away from the\ntarget and the walls: −0.05 × distance", fontsize=8)
    fig.suptitle(f"Fig. 6.13: arena, 3 actions, first three PCs of the held-out latent states, seed {seed}\n(each PC's "
                 "range, ours beside the thesis's axis range, a.u.)", fontsize=10)
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.04, top=0.85, wspace=0.15, hspace=0.3)
    savefig(fig, path)
    return fig


def _curve_panel(ax: Any, rl: Any, env_name: str, prof: Any, best: bool) -> str:
    """One E2 panel: each agent's curve in ``env_name`` over env steps; ``best``: the thesis's view (mean ± std of the
    best-k seeds by AUC), else the mean over every seed with its 95 % interval. Returns what the band shows."""
    lower = ch06.is_grid(env_name)
    x = (np.arange(ch06.CURVE_BINS) + 0.5) * prof.steps_for(env_name) / ch06.CURVE_BINS / 1000
    for k, algo in enumerate(ch06.RL_ALGOS):
        curves = ch06.seed_curves(rl, algo, env_name, prof)
        a = ch06.auc(curves)
        if best:
            curves = curves[ch06.best_k(a, prof.best_k, lower)]
        keep = ~np.isnan(curves).any(axis=0)
        label = f"{ALGO_LABELS[algo]} (AUC {np.mean(ch06.auc(curves)):.3g})"
        if best or len(curves) < 2:
            m, sd = curves[:, keep].mean(axis=0), curves[:, keep].std(axis=0)
            ax.plot(x[keep], m, color=PALETTE[k], lw=1.5, label=label)
            ax.fill_between(x[keep], m - sd, m + sd, color=PALETTE[k], alpha=0.2, lw=0)
        else:
            plot_band(ax, x[keep], curves[:, keep], label, PALETTE[k])
    n = len(prof.rl_seeds)
    return f"best {prof.best_k} of {n} seeds by AUC, mean ± std" if best else band_label(n)


def learning_curves(path: Path, rl: Any, prof: Any, envs: list[str], fig_name: str) -> plt.Figure:
    """Fig. 6.12 / 6.14: E2's curves per environment (columns), the thesis's best-k view (top) and every seed
    (bottom)."""
    use_house_style()
    if not envs:
        fig, ax = plt.subplots(figsize=(6.4, 2.4), layout="constrained")
        ax.text(0.5, 0.5, f"{fig_name} is not run at the {prof.name} profile:\nno agent is trained in its "
                "environments (see the notebook)", ha="center", va="center", fontsize=11)
        ax.set_axis_off()
        savefig(fig, path)
        return fig
    fig, axes = plt.subplots(2, len(envs), figsize=(4.8 * len(envs), 7.0), layout="constrained", squeeze=False)
    for col, e in enumerate(envs):
        for row, best in enumerate((True, False)):
            ax = axes[row, col]
            what = _curve_panel(ax, rl, e, prof, best)
            grid = ch06.is_grid(e)
            ax.set(xlabel="env steps (thousands)",
                   ylabel="training-episode length (steps)" if grid else "share of episodes reaching the target",
                   title=f"{ENV_LABELS[e]}, {prof.steps_for(e) // ch06.CURVE_BINS}-step bins\n{what}")
            if grid:
                ax.set_ylim(bottom=0)              # an episode takes at least one step (the t band may reach below)
            else:
                ax.set_ylim(-0.02, 1.02)
            ax.legend(fontsize=7, loc="best")
    fig.suptitle(f"{fig_name}: {ch06.CURVE_BINS} bins of training by episode end (AUC: the curve's mean; "
                 f"{'lower' if ch06.is_grid(envs[0]) else 'higher'} is better)", fontsize=10)
    savefig(fig, path)
    return fig


def fig6_12(path: Path, rl: Any, prof: Any) -> plt.Figure:
    """Fig. 6.12: mean training-episode length over training in the three grids."""
    return learning_curves(path, rl, prof, [e for e in ch06.GRID_ENVS if e in prof.rl_envs], "Fig. 6.12")


def fig6_14(path: Path, rl: Any, prof: Any) -> plt.Figure:
    """Fig. 6.14: share of training episodes reaching the target in the 3- and 8-action arena."""
    return learning_curves(path, rl, prof, [e for e in ("arena3", "arena8") if e in prof.rl_envs], "Fig. 6.14")


#: The drawing function of each figure (file names: ``ch06.FIGURE_NAMES``).
FIGURES = {"fig6.8": fig6_8, "fig6.10": fig6_10, "fig6.11": fig6_11, "fig6.12": fig6_12, "fig6.13": fig6_13,
           "fig6.14": fig6_14, "figB.1": figB_1, "figB.2": figB_2}
