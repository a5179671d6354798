"""Figures of chapter 8: the collision ratio over training (Fig. 8.6), the test outcomes per room (Fig. 8.7), the
learned planner against move_base on a target sequence (Fig. 8.8), the 2-D world against the pybullet twin (Fig.
8.9's role) and the replay check of the map reward from the true pose against the RBPF."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from priorlib.agents.outcomes import sliding_share
from priorlib.experiments import ch08
from priorlib.plotting import PALETTE, display_window, not_run_figure, plot_distinct, savefig, use_house_style
from priorlib.report.store import UnitKey
from priorlib.stats import band_label, curve_band

COLOURS = {"td": PALETTE[1], "oa_td": PALETTE[4], "entropy": PALETTE[0], "random": "grey"}
MIN_BAND_SEEDS = 3
SHORT = {"td": "TD", "oa_td": "OA+TD", "entropy": "Entropy\n+OA+TD", "random": "random"}


def fig8_6(path: Path, rl: Any, prof: Any) -> plt.Figure:
    """Fig. 8.6: each agent's collision ratio over a sliding window of 100 training episodes against episodes, mean
    over seeds with a 95 % band (each seed thin below 3 seeds); the 0.2 bar of the claim."""
    use_house_style()
    fig, ax = plt.subplots(figsize=(7.0, 4.0), layout="constrained")
    n_seeds = len(prof.seeds)
    curves = {a: [rl.curve(UnitKey(a, s), "episode_outcome") for s in prof.seeds] for a in prof.rewards}
    window = display_window(ch08.WINDOW, min(len(o) for outs in curves.values() for o in outs))
    drawn: list[tuple[str, np.ndarray]] = []
    for a, outs in curves.items():
        n = min(len(o) for o in outs)
        if n < 1:
            continue
        arr = np.array([sliding_share(o[:n], "crashed", window) for o in outs])
        x = np.arange(window, n + 1)
        label = f"{ch08.LABELS[a]} ({n_seeds} seed{'s' if n_seeds > 1 else ''})"
        if n_seeds >= MIN_BAND_SEEDS:
            mean, lo, hi = curve_band(arr)
            ax.plot(x, mean, color=COLOURS[a], lw=1.5, label=label)
            ax.fill_between(x, np.clip(lo, 0, 1), np.clip(hi, 0, 1), color=COLOURS[a], alpha=0.18, lw=0)
        else:
            plot_distinct(ax, drawn, x, arr.mean(axis=0), ch08.LABELS[a], label, COLOURS[a])
            for row in arr if n_seeds > 1 else []:
                ax.plot(x, row, color=COLOURS[a], lw=0.6, alpha=0.45)
    ax.axhline(ch08.COLLISION_BAR, color="black", ls=":", lw=1, label=f"claim's bar ({ch08.COLLISION_BAR})")
    what = band_label(n_seeds) + ", clipped to [0, 1]" if n_seeds >= MIN_BAND_SEEDS else "mean (thin: each seed)"
    ax.set(xlabel="training episode (all robots; each curve ends at its agent's fewest episodes over the seeds)",
           ylabel=f"collision ratio ({window}-episode window)", ylim=(-0.02, 1.02),
           title="Fig. 8.6: collision ratio over training in Env-1")
    ax.legend(fontsize=8, loc="best", title=what, title_fontsize=8)      # where it hides no curve
    savefig(fig, path)
    return fig


def fig8_7(path: Path, rl: Any, base: Any, prof: Any) -> plt.Figure:
    """Fig. 8.7: per room, each agent's share of test episodes reached / crashed / timed out (stacked, mean over
    seeds; the error bar is the 95 % CI of the success share over seeds), and the random policy's."""
    from priorlib.stats import aggregate

    use_house_style()
    maps = list(prof.test_maps)
    fig, axes = plt.subplots(1, len(maps), figsize=(4.2 * len(maps), 3.9), layout="constrained", squeeze=False)
    agents = list(prof.rewards) + ["random"]
    shades = {"reached": "#2ca02c", "crashed": "#d62728", "timeout": "#bbbbbb"}
    for ax, m in zip(axes[0], maps):
        for i, a in enumerate(agents):
            if a == "random":
                vals = [base.metrics(UnitKey(f"random/{m}", s))["test"] for s in prof.seeds]
            else:
                vals = [rl.metrics(UnitKey(a, s))["test"][m] for s in prof.seeds]
            bottom = 0.0
            for o in ch08.OUTCOMES:
                share = float(np.mean([v[f"{o}_ratio"] for v in vals]))
                ax.bar(i, share, bottom=bottom, color=shades[o], edgecolor="black", lw=0.5,
                       label=o if (i == 0 and m == maps[0]) else None)
                if share >= 0.06:
                    ax.text(i - 0.2, bottom + share / 2, f"{share:.2f}", ha="center", va="center", fontsize=7)
                bottom += share
            if len(vals) > 1:
                ci = aggregate([v["reached_ratio"] for v in vals], "mean")
                ax.errorbar(i, ci.point, yerr=[[ci.point - ci.low], [ci.high - ci.point]], color="black", capsize=3,
                            lw=1, label="95 % CI of the success share" if (i == 0 and m == maps[0]) else None)
        ax.set_xticks(range(len(agents)), [SHORT[a] for a in agents], fontsize=8)
        ax.set(ylim=(0, 1.0), ylabel="share of test episodes",
               title=f"{ch08.MAP_LABELS[m]}: {prof.test_pairs} fixed pairs × {len(prof.seeds)} seeds")
    fig.legend(loc="outside lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle("Fig. 8.7: greedy test outcomes per room (trained in Env-1 only)", fontsize=10)
    savefig(fig, path)
    return fig


def fig8_8(path: Path, rl: Any, base: Any, prof: Any) -> plt.Figure:
    """Fig. 8.8: the first seed's entropy policy and move_base (A* + DWA on the known map) through the numbered
    target sequence in Env-1."""
    from priorlib.envs.maps import load_map
    from priorlib.envs.render import draw_map

    use_house_style()
    fig, ax = plt.subplots(figsize=(6.4, 5.2), layout="constrained")
    draw_map(ax, load_map(ch08.TASK), starts=False, targets=False)
    if not prof.sequence:
        ax.set_title(f"Fig. 8.8 is not run at the {prof.name} profile")
        savefig(fig, path)
        return fig
    seed = prof.seeds[0]
    runs = (("learned", rl, UnitKey("entropy", seed), PALETTE[0], "-"),
            ("move_base", base, UnitKey(f"move_base/{ch08.TASK}", 0), PALETTE[1], "--"))
    for name, rec, key, colour, ls in runs:
        seq = rec.metrics(key)["sequence"]
        traj = rec.curve(key, "sequence_trajectory")
        label = (f"{'learned (Entropy+OA+TD, seed ' + str(seed) + ')' if name == 'learned' else ch08.LABELS[name]}: "
                 f"{seq['n_reached']}/{seq['n_targets']} reached, {seq['total_length']:.1f} m, "
                 f"mean |Δω| {seq['mean_abs_dw']:.2f} rad/s")
        ax.plot(traj[:, 0], traj[:, 1], ls, color=colour, lw=1.4, label=label)
    for j, t in enumerate(ch08.SEQUENCE):
        ax.plot(*t, "o", color="black", ms=10, mfc="none")
        ax.annotate(str(j + 1), t, xytext=(7, 5), textcoords="offset points", fontsize=9)
    ax.plot(*ch08.SEQUENCE_START[:2], "s", color="black", ms=6, label="start")
    ax.set(xlabel="x (m)", ylabel="y (m)", aspect="equal",
           title=f"Fig. 8.8: Env-1, targets in order 1–{len(ch08.SEQUENCE)} (thesis: learned 14.7 m, move_base "
                 f"16.3 m)")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12))
    savefig(fig, path)
    return fig


def fig8_9(path: Path, rl: Any, prof: Any) -> plt.Figure:
    """Fig. 8.9's role: the first seed's entropy policy on fixed Env-1 pairs in the 2-D world (dashed) and,
    unchanged, in the pybullet twin (solid)."""
    from priorlib.envs.maps import load_map
    from priorlib.envs.render import draw_map

    use_house_style()
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.6), layout="constrained")
    seed = prof.seeds[0]
    key = UnitKey("entropy", seed)
    if not prof.transfer_episodes:
        return not_run_figure(fig, axes, path, f"the transfer is not run at the {prof.name} profile")
    tr = rl.metrics(key)["transfer"]
    pairs = ch08.test_pairs(prof, ch08.TASK, n=prof.transfer_episodes)
    for ax, backend in zip(axes, ("2d", "pybullet")):
        draw_map(ax, load_map(ch08.TASK), starts=False, targets=False)
        outs = tr[backend]["outcomes"]
        for i, p in enumerate(rl.curve(key, f"transfer_{backend}_paths")):
            p = p[~np.isnan(p[:, 0])]
            ax.plot(p[:, 0], p[:, 1], "--" if backend == "2d" else "-", color=PALETTE[i % len(PALETTE)], lw=1)
            ax.plot(*pairs[i]["target"], "x", color=PALETTE[i % len(PALETTE)], ms=7)
            ax.plot(*pairs[i]["start"][:2], "s", color=PALETTE[i % len(PALETTE)], ms=4)
        counts = ", ".join(f"{o} {outs.count(o)}" for o in ch08.OUTCOMES)
        name = "2-D world (training simulator)" if backend == "2d" else "pybullet twin (the 'real robot')"
        ax.set(xlabel="x (m)", ylabel="y (m)", aspect="equal", title=f"{name}\n{len(outs)} pairs: {counts}")
    fig.suptitle(f"Transfer: Entropy+OA+TD (seed {seed}) trained in the 2-D Env-1, run unchanged in its pybullet twin\n"
                 f"square: start, x: target, one colour per pair; mean 2-D–twin path gap "
                 f"{np.mean(tr['gap_mean_m']):.2f} m", fontsize=9)
    savefig(fig, path)
    return fig


def fig_replay(path: Path, rl: Any, prof: Any) -> plt.Figure:
    """E8.5: the map term along the first seed's entropy-policy drives, from the true pose at the RBPF cadence and from
    the RBPF: r3_int per step (left), and one mode against the other for r3_int and for its per-step change Δr3."""
    use_house_style()
    fig, axes = plt.subplots(1, 3, figsize=(13.5, 3.9), layout="constrained", width_ratios=(2, 1, 1))
    key = UnitKey("entropy", prof.seeds[0])
    if not prof.replay_episodes:
        return not_run_figure(fig, axes, path, f"the replay check is not run at the {prof.name} profile")
    rep = rl.metrics(key)["replay"]
    quantities = rep.get("quantities", {"r3_int": rep})
    names = rl.curve_names(key)
    a, b = rl.curve(key, "replay_known_pose"), rl.curve(key, "replay_rbpf")
    axes[0].plot(a, color=PALETTE[0], lw=1, label="true pose at the RBPF cadence (default's training)")
    axes[0].plot(b, color=PALETTE[1], lw=1, ls="--", label="RBPF, 30 particles (the thesis's gmapping)")
    axes[0].set(xlabel=f"step (the {rep['episodes']} replayed episodes one after another)",
                ylabel="r3_int (nats per interior cell)", title="map term along the same drives")
    axes[0].legend(fontsize=8, loc="lower right")
    panels = [("r3_int", a, b, "r3_int")]
    if "replay_delta_r3_known_pose" in names:
        panels.append(("delta_r3", rl.curve(key, "replay_delta_r3_known_pose"), rl.curve(key, "replay_delta_r3_rbpf"),
                       "Δr3 per step"))
    for ax, (q, x, y, label) in zip(axes[1:], panels):
        ax.scatter(x, y, s=4, color=PALETTE[3], label="one step")
        lo, hi = float(min(x.min(), y.min())), float(max(x.max(), y.max()))
        ax.plot([lo, hi], [lo, hi], color="black", lw=0.8, ls=":", label="equal")
        ps = quantities[q]["per_step"]
        ax.set(xlabel=f"{label}, true pose", ylabel=f"{label}, RBPF",
               title=f"{label}: r = {ch08.fmt(ps['correlation'])}, mean |Δ| {ch08.fmt(ps['mean_abs_diff'], '.4f')}")
        ax.legend(fontsize=8, loc="upper left")
    for ax in axes[len(panels) + 1:]:
        ax.set_axis_off()
        ax.text(0.5, 0.5, "Δr3 not stored by this run", ha="center", va="center", transform=ax.transAxes)
    fig.suptitle(f"E8.5: the entropy reward from the true pose vs the RBPF on {rep['steps']} replayed steps "
                 f"(entropy agent, seed {prof.seeds[0]})", fontsize=10)
    savefig(fig, path)
    return fig


#: The drawing function of each figure (file names: ``ch08.FIGURE_NAMES``).
FIGURES = {"fig8.6": fig8_6, "fig8.7": fig8_7, "fig8.8": fig8_8, "fig8.9": fig8_9, "replay": fig_replay}
