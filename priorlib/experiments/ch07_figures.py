"""Chapter 7 figures: the PIRATE model in a bend (Fig. 7.2), the evaluation network (Fig. 7.9b), learning curves
of the observation sets (Fig. 7.8) and of HRL vs single PPO (Fig. 7.9), and Table 7.4 as bars."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
from matplotlib.ticker import FuncFormatter
import numpy as np

from priorlib.plotting import PALETTE, savefig, use_house_style
from priorlib.stats import aggregate, band_label, curve_band
from priorlib.report.store import UnitKey, condition

LABELS = {"kinematic": "kinematic", "visual": "visual", "visual_lstm": "visual + LSTM", "srl_visual": "SRL VISUAL",
          "hrl_simul": "HRL SIMUL", "hrl_visual": "HRL VISUAL", "expert": "scripted expert"}
COLORS = {k: PALETTE[i % len(PALETTE)] for i, k in enumerate(LABELS)}
COLORS.update({"hrl_visual": "tab:red", "hrl_simul": "tab:blue", "srl_visual": "tab:green"})


def fig7_2_model(path: Path) -> plt.Figure:
    """A cut-away render of the robot clamped in a 2 D bend, driven there by the scripted expert."""
    from priorlib.envs.pirate.env import PirateEnv
    from priorlib.envs.pirate.expert import ScriptedExpert
    from priorlib.envs.pirate.pipes import PipeNetwork, bend, straight
    from priorlib.envs.pirate.render import robot_view
    use_house_style()
    env = PirateEnv()
    env.reset(seed=0, options={"network": PipeNetwork([straight(0.5), bend("down", 2.0), straight(0.8)])})
    expert = ScriptedExpert(env)
    for _ in range(55):
        expert.step()
    img = robot_view(env.world)
    env.close()
    fig, ax = plt.subplots(figsize=(6.4, 4.3))
    ax.imshow(img)
    ax.axis("off")
    ax.set_title("PIRATE model (ours) clamped in a 2 D bend: front V (w1-w3), J3, rear V (w4-w6); "
                 "camera (blue) on J6", fontsize=8)
    savefig(fig, path)
    return fig


def fig7_9b_network(path: Path) -> plt.Figure:
    """The evaluation network's centre line in 3-D, bends marked with their direction and smoothness."""
    from priorlib.envs.pirate.pipes import evaluation_network
    use_house_style()
    net = evaluation_network()
    fig = plt.figure(figsize=(6.0, 4.8))
    ax = fig.add_subplot(projection="3d")
    c = net.centre
    ax.plot(c[:, 0], c[:, 1], c[:, 2], color="0.3", lw=3)
    for k, s0, s1 in net.bends():
        i = (net.arc >= s0) & (net.arc <= s1)
        ax.plot(c[i, 0], c[i, 1], c[i, 2], color="tab:red", lw=4)
        m = c[i][len(c[i]) // 2]
        sec = net.sections[k]
        ax.text(m[0], m[1], m[2] + 0.1, f"{sec.direction} {sec.radius_d:g}D", fontsize=7)
    ax.scatter(*c[0], color="tab:green", s=30, label="start")
    ax.scatter(*c[-1], color="k", marker="x", s=30, label="end")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.legend(fontsize=7)
    ax.set_title(f"Evaluation network (reconstruction of Fig. 7.9b): 5 bends, {net.length:.2f} m", fontsize=9)
    savefig(fig, path)
    return fig


def _binned(rec, keys: list[str], grid: np.ndarray) -> np.ndarray:
    """Per key, the mean distance of the training episodes that ended in each step bin (NaN where none)."""
    out = np.full((len(keys), len(grid) - 1), np.nan)
    for r, key in enumerate(keys):
        ends, dist = rec.curve(key, "episode_end_step"), rec.curve(key, "episode_distance")
        for b in range(len(grid) - 1):
            sel = (ends > grid[b]) & (ends <= grid[b + 1])
            if sel.any():
                out[r, b] = dist[sel].mean()
    return out


def _plot_curves(ax, rec, groups: dict[str, list[str]], total: int, bins: int = 12) -> None:
    grid = np.linspace(0, total, bins + 1)
    x = 0.5 * (grid[1:] + grid[:-1])
    for name, keys in groups.items():
        y = _binned(rec, keys, grid)
        mean, lo, hi = np.full(len(x), np.nan), np.full(len(x), np.nan), np.full(len(x), np.nan)
        for b in range(len(x)):                      # bins without a finished episode on some seed use the others
            v = y[:, b][np.isfinite(y[:, b])]
            if len(v):
                mean[b], lo[b], hi[b] = (float(a[0]) for a in curve_band(v[:, None]))
        ax.plot(x, mean, "o-", ms=3, color=COLORS[name], label=LABELS[name])   # markers: bins with episodes
        if len(keys) >= 3:
            ax.fill_between(x, lo, hi, color=COLORS[name], alpha=0.2)
        else:       # a 95 % interval from 2 seeds spans ±12.7 standard errors: show the seeds instead
            for row in y:
                ax.plot(x, row, "-", lw=0.7, alpha=0.5, color=COLORS[name])
    ax.set_xlabel("training steps (20 Hz)")
    ax.set_ylabel("distance per episode (m) = return of Eq. 7.1")


def _band_text(n: int) -> str:
    return band_label(n) if n >= 3 else f"mean (thick) and each of the {n} seeds (thin)"


def fig7_8(rec, seeds, total: int, path: Path) -> plt.Figure:
    """Fig. 7.8: training curves of the profile's observation sets, one panel per network it ran (static (a),
    randomised (b))."""
    use_house_style()
    run = [tuple(r) for r in rec.parameters["runs"]]
    titles = {"static3": "(a) static 3-junction network", "random3": "(b) randomised 3-junction networks"}
    nets = [n for n in titles if any(r[1] == n for r in run)]
    fig, axes = plt.subplots(1, len(nets), figsize=(5 * len(nets) + 0.4, 3.8), sharey=True, squeeze=False)
    for ax, net in zip(axes[0], nets):
        obs = [o for o in ("kinematic", "visual", "visual_lstm") if (o, net) in run]
        _plot_curves(ax, rec, {o: [UnitKey(condition(o, net), s) for s in seeds] for o in obs}, total)
        ax.set_title(f"{titles[net]}\n{_band_text(len(seeds))}", fontsize=9)
        ax.legend(fontsize=8)
    for ax in axes[0][1:]:
        ax.set_ylabel("")                         # the panels share the y axis
    savefig(fig, path)
    return fig


def fig7_9(rec, seeds, total: int, path: Path) -> plt.Figure:
    """Fig. 7.9a: training curves in randomised 5-junction networks (steps in the full network)."""
    use_house_style()
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    agents = [a for a in ("srl_visual", "hrl_simul", "hrl_visual") if a in rec.parameters["agents"]]
    _plot_curves(ax, rec, {a: [UnitKey(a, s) for s in seeds] for a in agents}, total)
    ax.set_xlabel("control steps in the full network (20 Hz)")
    ax.set_title(f"{' vs '.join(LABELS[a] for a in agents[::-1])} (randomised 5-junction networks)\n"
                 f"{_band_text(len(seeds))}", fontsize=9)
    ax.legend(fontsize=8)
    savefig(fig, path)
    return fig


def table7_4_bars(rec, seeds, expert_distance: float, thesis: dict[str, float], path: Path) -> plt.Figure:
    """Table 7.4 as bars: distance travelled in the evaluation network, ours (per seed) beside the thesis."""
    use_house_style()
    agents = [a for a in ("srl_visual", "hrl_simul", "hrl_visual") if a in rec.parameters["agents"]]
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    x = np.arange(len(agents) + 1)
    ours = [rec.per_seed(a, "eval_distance", seeds) for a in agents] + [[expert_distance]]
    ax.bar(x - 0.2, [thesis[a] for a in agents] + [thesis["human"]], 0.4, color="0.75", label="thesis")
    ax.bar(x + 0.2, [aggregate(np.asarray(o, dtype=float)).point for o in ours], 0.4,
           color=[COLORS[a] for a in agents] + [COLORS["expert"]], label="ours (IQM over seeds; dots: each seed)")
    for i, o in enumerate(ours):
        ax.scatter(np.full(len(o), x[i] + 0.2), o, color="k", s=10, zorder=3)
    ax.set_xticks(x, [LABELS[a] for a in agents] + ["HUMAN (thesis) /\nscripted expert (ours)"], fontsize=8)
    ax.set_ylabel("distance travelled (m)")
    ax.legend(fontsize=8)
    ax.set_title("Table 7.4: distance in the evaluation network", fontsize=9)
    savefig(fig, path)
    return fig


def skill_curves(rec, seeds, steps: int, path: Path) -> plt.Figure:
    """HRL VISUAL's skills (Fig. 7.4's Clamp Drive, Enter Turn, Exit Turn), each trained in its own env (Section
    7.4.2): distance per episode against training steps, one panel per skill."""
    from priorlib.experiments.ch07 import SKILL_TASKS, SKILLS
    use_house_style()
    fig, axes = plt.subplots(1, len(SKILLS), figsize=(12, 3.6), squeeze=False)
    if "hrl_visual" not in rec.parameters["agents"]:
        for ax in axes[0]:
            ax.axis("off")
        axes[0][1].text(0.5, 0.5, "HRL VISUAL was not run at this profile", ha="center", va="center")
        savefig(fig, path)
        return fig
    grid = np.linspace(0, steps, 11)
    x = 0.5 * (grid[1:] + grid[:-1])
    for ax, sk, c in zip(axes[0], SKILLS, ("tab:purple", "tab:orange", "tab:cyan")):
        rows = []
        for s in seeds:
            key = UnitKey("hrl_visual", s)
            ends, dist = rec.curve(key, f"{sk}_episode_end_step"), rec.curve(key, f"{sk}_episode_distance")
            rows.append([dist[(ends > a) & (ends <= b)].mean() if ((ends > a) & (ends <= b)).any() else np.nan
                         for a, b in zip(grid[:-1], grid[1:])])
        y = np.asarray(rows)
        seen = np.isfinite(y)
        mean = np.where(seen.any(axis=0), np.nansum(y, axis=0) / np.maximum(seen.sum(axis=0), 1), np.nan)
        ax.plot(x, mean, "o-", ms=3, color=c, label=f"mean of {len(seeds)} seeds")
        for r in y:
            ax.plot(x, r, "-", lw=0.7, alpha=0.5, color=c)
        task = SKILL_TASKS[sk]
        ax.set_title(f"{sk} in '{task['network']}' ({task['max_steps']}-step episodes)", fontsize=9)
        ax.set_xlabel("training steps (20 Hz)")
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v / 1000:g}k"))
        ax.legend(fontsize=8)
    axes[0][0].set_ylabel("distance per episode (m)")
    fig.suptitle("HRL VISUAL's skill pre-training: mean (thick) and each seed (thin), episodes binned by the step "
                 "they ended", fontsize=9)
    savefig(fig, path)
    return fig
