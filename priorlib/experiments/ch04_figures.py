"""Figures of chapter 4: training curves (Figs 4.5–4.8), the learned state's PCA and t-SNE maps (Figs 4.9, 4.10)
and the twin's trajectories with the lights on and off (Fig. 4.11)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from priorlib.experiments import ch04
from priorlib.plotting import PALETTE, not_run_figure, plot_band, savefig, smooth, use_house_style
from priorlib.report.store import UnitKey, condition
from priorlib.stats import band_label

LABELS = {"srl_fusion": "SRL+DQN, camera + LiDAR", "srl_camera": "SRL+DQN, camera only",
          "srl_lidar": "SRL+DQN, LiDAR only", "srl_original": "SRL+DQN, original priors [63]",
          "true_pose": "DQN on the true pose", "end_to_end": "end-to-end DQN (raw camera + LiDAR)"}


def _curves(rl: Any, cond: str, prof: Any, outcome: str | None, n: int | None = None) -> np.ndarray:
    """Per seed, the 50-episode windowed share of ``outcome`` (a name: "reached", "crashed") or the return (None),
    first ``n`` episodes."""
    out = []
    for s in prof.seeds_of(cond):
        key = UnitKey(cond, s)
        if outcome is None:
            out.append(smooth(rl.curve(key, "episode_return")[:n], ch04.WINDOW))
        else:
            out.append(ch04.windowed(rl.curve(key, "episode_outcome")[:n], outcome))
    m = min(len(c) for c in out)
    return np.array([c[:m] for c in out])


def _band(ax: Any, rl: Any, cond: str, prof: Any, outcome: str | None, colour: str, n: int | None = None,
          label: str | None = None) -> None:
    arr = _curves(rl, cond, prof, outcome, n)
    x = np.arange(1, arr.shape[1] + 1)
    if len(arr) > 1:
        plot_band(ax, x, arr, f"{label or LABELS.get(cond, cond)} ({len(arr)} seeds)", colour)
    else:
        ax.plot(x, arr[0], color=colour, lw=1.5, label=f"{label or LABELS.get(cond, cond)} (1 seed, no band)")


def _updates(ax: Any, prof: Any) -> None:
    for k, e in enumerate(prof.srl_update_episodes):
        ax.axvline(e, color="grey", lw=0.8, ls=":", label="State-Net update" if k == 0 else None)


def _two_panels(path: Path, rl: Any, prof: Any, conds: list[str], number: str, panels: tuple, n: int | None,
                colours: dict[str, str]) -> plt.Figure:
    """Fig. ``number``'s two panels, each a windowed outcome share (a name) or the return (None) per condition."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), layout="constrained")
    for ax, (outcome, ylab, title) in zip(axes, panels):
        for c in conds:
            _band(ax, rl, c, prof, outcome, colours[c], n)
        _updates(ax, prof)
        ax.set_xlabel("training episode")
        ax.set_ylabel(ylab)
        ax.set_title(f"Fig. {number}{title}: bands {band_label(len(prof.seeds))}", fontsize=9)
    axes[0].set_ylim(-0.02, 1.02)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=8, frameon=False)
    savefig(fig, path)
    return fig


RETURN_PANEL = (None, "episode return (50-episode mean)", "(b) return")


def fig4_5(path: Path, rl: Any, prof: Any) -> plt.Figure:
    """Fig. 4.5: crash ratio (a) and return (b) during training for both sensors, camera only, LiDAR only."""
    use_house_style()
    conds = [c for c in ("srl_fusion", "srl_camera", "srl_lidar") if c in prof.conditions]
    return _two_panels(path, rl, prof, conds, "4.5", (("crashed", "crash ratio (50-episode window)", "(a) crash ratio"),
                                                      RETURN_PANEL), ch04._common(prof, conds),
                       {c: PALETTE[k] for k, c in enumerate(conds)})


def fig4_6(path: Path, rl: Any, prof: Any) -> plt.Figure:
    """Fig. 4.6: crash ratio during training, new vs original priors (a), and each seed's curve (b)."""
    use_house_style()
    conds = [c for c in ("srl_fusion", "srl_original") if c in prof.conditions]
    n = ch04._common(prof, conds)
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), layout="constrained")
    labels = {"srl_fusion": "new reward-shaped priors (Eqs 4.1–4.5)", "srl_original": "original priors [63]"}
    for k, c in enumerate(conds):
        _band(axes[0], rl, c, prof, "crashed", PALETTE[k], n, labels[c])
        for j, curve in enumerate(_curves(rl, c, prof, "crashed", n)):
            axes[1].plot(np.arange(1, len(curve) + 1), curve, color=PALETTE[k], lw=0.9, alpha=0.8,
                         label=f"{labels[c]}, one line per seed" if j == 0 else None)
    for ax, t in ((axes[0], f"mean, band {band_label(len(prof.seeds))}"), (axes[1], "each seed (the spread is Fig. 4.6's variance)")):
        _updates(ax, prof)
        ax.set_xlabel("training episode")
        ax.set_ylabel("crash ratio (50-episode window)")
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(f"Fig. 4.6: {t}", fontsize=9)
    for ax in axes:
        handles, labels = ax.get_legend_handles_labels()
        ax.legend(handles, labels, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, frameon=False)
    savefig(fig, path)
    return fig


def fig4_7(path: Path, rl: Any, prof: Any) -> plt.Figure:
    """Fig. 4.7: crash ratio over training against the state dimension (each seed a dot, the IQM a bar)."""
    use_house_style()
    dims = ch04._dims(prof)
    fig, ax = plt.subplots(figsize=(6, 3.6), layout="constrained")
    if set(dims) <= {10}:
        return not_run_figure(fig, ax, path, f"Fig. 4.7 (state sizes 2, 3, 100) is not run at the {prof.name} "
                                             "profile:\nthe sweep runs in full only (see the 4.fig4.7 row)")
    n = ch04._common(prof, dims.values())
    seeds = ch04.dim_seeds(prof)
    for k, (d, c) in enumerate(dims.items()):
        cr = ch04.crash_ratios(rl, c, seeds, n)
        iqm = ch04._iqm(cr)
        if len(seeds) >= 3:
            ax.bar(k, iqm.point, color=PALETTE[0], alpha=0.5, label="IQM over seeds, 95 % CI" if k == 0 else None)
            ax.errorbar(k, iqm.point, yerr=[[iqm.point - iqm.low], [iqm.high - iqm.point]], color="black", capsize=3)
        else:                     # two seeds give no useful interval: the bar is their mean, the dots each seed
            ax.bar(k, float(np.mean(cr)), color=PALETTE[0], alpha=0.5,
                   label=f"mean of {len(seeds)} seeds (too few for an interval)" if k == 0 else None)
        ax.plot(np.full(len(cr), k), cr, "o", color=PALETTE[1], ms=4, label="one seed" if k == 0 else None)
    ax.set_xticks(range(len(dims)), [str(d) for d in dims])
    ax.set_xlabel("state dimension n")
    ax.set_ylabel(f"crash ratio over the first {n} episodes")
    ax.set_ylim(0, 1.05)
    ax.set_title(f"Fig. 4.7: crash ratio vs state size ({len(ch04.dim_seeds(prof))} seeds)", fontsize=9)
    ax.legend(fontsize=7)
    savefig(fig, path)
    return fig


def fig4_8(path: Path, rl: Any, prof: Any) -> plt.Figure:
    """Fig. 4.8: success ratio (a) and return (b) over training: true pose, SRL+DQN, end to end."""
    use_house_style()
    conds = [c for c in ("true_pose", "srl_fusion", "end_to_end") if c in prof.conditions]
    colours = {"true_pose": PALETTE[0], "srl_fusion": PALETTE[1], "end_to_end": PALETTE[2]}
    return _two_panels(path, rl, prof, conds, "4.8", (("reached", "success ratio (50-episode window)", "(a) success ratio"),
                                                      RETURN_PANEL), None, colours)


def fig4_9(path: Path, rep: Any, seed: int) -> plt.Figure:
    """Fig. 4.9: t-SNE of the learned states under reward 4.6 (a, b) and 4.7 (c, d), coloured by distance to the
    target and by heading error."""
    use_house_style()
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.6), layout="constrained")
    for j, (case, reward) in enumerate((("pca", "reward 4.6 (distance)"), ("orientation", "reward 4.7 (orientation)"))):
        key = UnitKey(condition(case, "ch4_env1"), seed)
        emb = rep.curve(key, "tsne")
        n = len(emb)
        for i, (prop, unit) in enumerate((("distance", "distance to target (m)"),
                                          ("heading_error", "heading error to target (rad)"))):
            ax = axes[2 * j + i]
            sc = ax.scatter(emb[:, 0], emb[:, 1], c=rep.curve(key, prop)[:n], s=3, cmap="viridis")
            fig.colorbar(sc, ax=ax, label=unit)
            ax.set_title(f"({'abcd'[2 * j + i]}) {reward}", fontsize=9)
            ax.set_xlabel("t-SNE 1")
            ax.set_ylabel("t-SNE 2")
    savefig(fig, path)
    return fig


def fig4_10(path: Path, rep: Any, seed: int) -> plt.Figure:
    """Fig. 4.10: PCA (a) and t-SNE (b) of the two-target State-Net, coloured by reward 4.6, marked by target."""
    use_house_style()
    key = UnitKey(condition("two_targets", "ch4_env1"), seed)
    pc, emb, label, reward = (rep.curve(key, k) for k in ("pc", "tsne", "target_label", "reward"))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), layout="constrained")
    for ax, pts, t, xl in ((axes[0], pc, "(a) PCA", "PC"), (axes[1], emb, "(b) t-SNE", "t-SNE ")):
        n = len(pts)
        for k, marker in enumerate(("o", "^")):
            m = label[:n] == k
            sc = ax.scatter(pts[m, 0], pts[m, 1], c=np.clip(reward[:n][m], -1.5, 0.0), s=5, marker=marker,
                            cmap="viridis", vmin=-1.5, vmax=0.0, label=f"episodes to map target {ch04.TWO_TARGETS[k]}")
        fig.colorbar(sc, ax=ax, label="reward 4.6 (shaping; terminal ±50 clipped)")
        ax.set_xlabel(f"{xl}1")
        ax.set_ylabel(f"{xl}2")
        ax.set_title(f"Fig. 4.10{t}: two targets (marker), reward (colour)", fontsize=9)
        ax.legend(fontsize=7)
    savefig(fig, path)
    return fig


MODE_LABELS = {"lights_on": "lights on", "lights_off_on": "lights off (2-6 s), then on"}


def fig4_11(path: Path, rl: Any, prof: Any) -> plt.Figure:
    """Fig. 4.11: the transfer policy's trajectories in the 2-D world and the pybullet twin, lights on (left) and
    lights off then on (right; the dark part of each path in purple): the seed whose policy reaches most often in the
    2-D world, the titles counting every seed's twin runs."""
    from priorlib.envs.maps import load_map
    from priorlib.envs.render import draw_map

    use_house_style()
    seeds = ch04.transfer_seeds(prof)
    if not seeds:
        fig, ax = plt.subplots(figsize=(6, 3.6), layout="constrained")
        return not_run_figure(fig, ax, path, f"Fig. 4.11 (the Env-4 policy in the twin) is not run at the {prof.name} "
                                             "profile:\nit runs in full only (see the 4.transfer row)")
    ms = {s: rl.metrics(UnitKey(prof.transfer_from, s)) for s in seeds}
    seed = max(seeds, key=lambda s: ms[s]["transfer_2d"]["lights_on"]["reached"])
    key = UnitKey(prof.transfer_from, seed)
    room = ch04.transfer_map(prof)
    spec = load_map(room)
    t0, t1 = ch04.LIGHTS_OFF[0][:2]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), layout="constrained")
    for ax, mode in zip(axes, ch04.TRANSFER_MODES):
        draw_map(ax, spec, starts=True, targets=False)
        target = spec.targets[ch04.TARGET_ID]
        ax.plot(*target, "*", color="red", ms=12, label="target")
        for backend, colour, ls in (("2d", "grey", "--"), ("pybullet", PALETTE[0], "-")):
            paths = rl.curve(key, f"path_{backend}_{mode}")
            for i, p in enumerate(paths):
                p = p[~np.isnan(p[:, 0])]
                name = "2-D world" if backend == "2d" else "pybullet twin"
                ax.plot(p[:, 0], p[:, 1], ls, color=colour, lw=1, alpha=0.8, label=name if i == 0 else None)
                if mode == "lights_off_on" and backend == "pybullet":
                    dark = p[t0:t1 + 1]
                    ax.plot(dark[:, 0], dark[:, 1], "-", color="purple", lw=2.2,
                            label="lights off (twin)" if i == 0 else None)
        s = ms[seed]["transfer_pybullet"][mode]
        every = "; ".join(f"{k}: {ms[k]['transfer_pybullet'][mode]['reached']}/{ms[k]['transfer_pybullet'][mode]['runs']}"
                          for k in seeds)
        ax.set_title(f"{MODE_LABELS[mode]}, seed {seed} drawn: twin reached {s['reached']}/{s['runs']}, crashed "
                     f"{s['crashed']} (in the dark {s['crashed_in_dark']})\ntwin reached, every seed: {every}",
                     fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_aspect("equal")
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.suptitle(f"Fig. 4.11: {prof.transfer_from} policies trained in {room.replace('ch4_env', 'Env-')} of the 2-D "
                 "world, run unchanged in the same room", fontsize=10)
    savefig(fig, path)
    return fig


#: The drawing function of each figure (file names: ``ch04.FIGURE_NAMES``).
FIGURES = {"fig4.5": fig4_5, "fig4.6": fig4_6, "fig4.7": fig4_7, "fig4.8": fig4_8, "fig4.9": fig4_9,
           "fig4.10": fig4_10, "fig4.11": fig4_11}
