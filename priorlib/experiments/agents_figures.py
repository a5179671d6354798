"""Figures of the agents notebook: learning curves on the fixed test pairs, and final test outcomes."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from priorlib.agents.nav_presets import PRESETS
from priorlib.experiments.agents import units_by_preset
from priorlib.plotting import savefig, use_house_style

TASK_TITLES = {"ch4_env1": "ch4 Env-1: TurtleBot3, 3 discrete commands", "ch5_env1": "ch5 Env-1: TurtleBot3, (v, ω)",
               "ch8_env1": "ch8 Env-1: Husarion, (v, ω), LiDAR 3 m", "small_room": "small room (tests), (v, ω)",
               "small_room_discrete": "small room (tests), 3 commands"}


def curves_figure(path: Path, rec: Any, units: list[Any], learns_at: float) -> plt.Figure:
    """One panel per task: greedy success on the fixed pairs against env steps, each preset's mean over seeds
    (markers at the test checkpoints) and each seed as a thin line."""
    use_house_style()
    by = units_by_preset(units)
    tasks = list(dict.fromkeys(PRESETS[n].task for n in by))
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.6 * len(tasks), 3.6), squeeze=False)
    for ax, task in zip(axes[0], tasks):
        for i, (name, us) in enumerate((n, us) for n, us in by.items() if PRESETS[n].task == task):
            colour = f"C{i}"
            steps = np.asarray(rec.metrics(us[0].key)["checkpoint_env_steps"]) / 1e3
            succ = np.array([rec.metrics(u.key)["success"] for u in us]) * 100
            for row in succ if len(us) > 1 else ():
                ax.plot(steps, row, color=colour, lw=0.7, alpha=0.4)
            style = "--" if PRESETS[name].thesis else "-"
            label = f"{PRESETS[name].variant} ({len(us)} seed{'s' if len(us) > 1 else ''})"
            ax.plot(steps, succ.mean(axis=0), style, color=colour, marker="o", ms=4, label=label)
        ax.axhline(learns_at * 100, color="0.5", lw=0.8, ls=":", label=f"{learns_at:.0%} bar")
        ax.set(title=TASK_TITLES.get(task, task), xlabel="env steps (thousands)", ylabel="success on test pairs (%)",
               ylim=(-3, 103))
        ax.legend(fontsize=7, loc="upper left")
    fig.suptitle(f"Greedy policy on the task's {units[0].test_pairs} fixed (start, target) pairs; thick: mean over seeds, thin: each "
                 "seed; dashed: thesis settings", fontsize=9)
    fig.tight_layout()
    savefig(fig, path)
    return fig


def outcomes_figure(path: Path, rec: Any, units: list[Any]) -> plt.Figure:
    """Stacked bars: share of the fixed test pairs reached, crashed, timed out at the end of each preset's budget
    (mean over seeds)."""
    use_house_style()
    by = units_by_preset(units)
    names = list(by)
    fig, ax = plt.subplots(figsize=(max(5.0, 0.9 * len(names) + 2), 3.6))
    bottom = np.zeros(len(names))
    for outcome, colour in (("final_success", "#3a8a3a"), ("final_crashed", "#c0392b"), ("final_timeout", "#999999")):
        share = np.array([np.mean([rec.metrics(u.key)[outcome] for u in by[n]]) for n in names]) * 100
        ax.bar(range(len(names)), share, bottom=bottom, color=colour, label=outcome.split("_")[1].replace(
            "success", "reached"))
        bottom += share
    ax.set_xticks(range(len(names)), [n.replace("/", "\n") for n in names], fontsize=7)
    ax.set(ylabel="share of test pairs (%)", ylim=(0, 100), title="Test pairs at the end of the budget\n"
           "(greedy policy, mean over seeds)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    savefig(fig, path)
    return fig
