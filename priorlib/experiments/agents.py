"""The navigation learners every later chapter builds on: which agent presets learn the chapter tasks inside a
default budget, measured as learning curves on fixed test sets.

Profiles, the run function (results store, unit by unit) and text helpers for ``notebooks/00_agents.ipynb``.
The presets and tasks themselves live in :mod:`priorlib.agents.nav_presets` and
:mod:`priorlib.envs.tasks`; how fast the update runs against its roofline is measured by
``benchmarks/learning.py`` (timings are machine-dependent and stay out of the results store).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from priorlib.agents.nav_learning import learning_curve
from priorlib.agents.nav_presets import PRESETS, NavPreset, preset
from priorlib.envs.tasks import TASKS, TEST_SEED, fixed_pairs, straight_line_clear
from priorlib.experiments.contract import ExperimentRecord, Unit, UnitKey, text_table
from priorlib.report import ResultStore
from priorlib.report.executors import run_units_parallel
from priorlib.experiments.agents_profile import PROFILES, AgentsProfile, make_profile  # noqa: F401  (profiles live there)

CHAPTER = "agents"
FIGURE_NAMES = {"curves": "agents_learning_curves.png", "outcomes": "agents_test_outcomes.png"}
FIGURE_SOURCES = {"curves": ("learning",), "outcomes": ("learning",)}
#: This notebook reproduces no thesis claim: it shows which learners the chapters' claims can rest on.
CLAIM_RULES: dict[str, Any] = {}
#: The success share on the fixed test set that makes a preset "learns" (the issue's bar).
LEARNS_AT = 0.8


def scaled(p: NavPreset, scale: float) -> int:
    """``p``'s env-step budget times ``scale``, a whole number of vector steps of its ``n_envs`` robots."""
    return max(1, int(round(p.env_steps * scale / p.n_envs))) * p.n_envs


@dataclass(frozen=True)
class LearnUnit(Unit):
    """One preset (task + variant) trained for one seed to ``env_steps``, tested after each checkpoint."""

    condition_fields = ("group", "variant")

    group: str
    variant: str
    seed: int
    env_steps: int
    checkpoints: tuple[float, ...]
    test_pairs: int

    @property
    def preset(self) -> NavPreset:
        return preset(f"{self.group}/{self.variant}")


def learn_units(prof: AgentsProfile) -> list[LearnUnit]:
    """Every learning preset for every seed, then every thesis preset for the first ``thesis_seeds`` seeds."""
    units = []
    for names, seeds, scale in ((prof.presets, prof.seeds, prof.budget_scale),
                                (prof.thesis_presets, prof.seeds[:prof.thesis_seeds], prof.thesis_scale)):
        for name in names:
            p = PRESETS[name]
            for s in seeds:
                units.append(LearnUnit(p.group, p.variant, s, scaled(p, scale), prof.checkpoints, prof.test_pairs))
    return units


def units_by_preset(units: list[LearnUnit]) -> dict[str, list[LearnUnit]]:
    """The units of each preset (in the order given), by preset name."""
    out: dict[str, list[LearnUnit]] = {}
    for u in units:
        out.setdefault(u.preset.name, []).append(u)
    return out


def learn_run(spec: LearnUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Train the unit's preset and test its greedy policy on the task's fixed pairs after each checkpoint."""
    p = spec.preset
    pairs = fixed_pairs(p.task, n=spec.test_pairs)
    clear = np.asarray(straight_line_clear(p.task, pairs))
    _, curve = learning_curve(p, spec.seed, env_steps=spec.env_steps, checkpoints=spec.checkpoints, pairs=pairs)
    pts, eps = curve["checkpoints"], curve["episodes"]
    reached = np.asarray([[o == "reached" for o in c["outcomes"]] for c in pts])
    metrics = {"preset": p.name, "task": p.task, "algo": p.agent.algo, "thesis": p.thesis, "seed": spec.seed,
               "n_envs": p.n_envs, "replay_ratio": p.agent.replay_ratio, "env_steps": spec.env_steps,
               "episodes": int(len(eps["returns"])),
               "checkpoint_fraction": [c["fraction"] for c in pts],
               "checkpoint_env_steps": [c["env_steps"] for c in pts],
               "checkpoint_grad_steps": [c["grad_steps"] for c in pts],
               "success": [c["success"] for c in pts], "crashed": [c["crashed"] for c in pts],
               "timeout": [c["timeout"] for c in pts],
               "straight_pairs": int(clear.sum()),
               "success_straight": [float(r[clear].mean()) if clear.any() else None for r in reached],
               "success_detour": [float(r[~clear].mean()) if (~clear).any() else None for r in reached],
               "final_outcomes": pts[-1]["outcomes"], "final_success": pts[-1]["success"],
               "final_crashed": pts[-1]["crashed"], "final_timeout": pts[-1]["timeout"]}
    return metrics, {"episode_return": eps["returns"], "episode_outcome": eps["outcomes"],
                     "episode_end_step": eps["end_steps"]}


def run_learning(store: ResultStore, prof: AgentsProfile) -> ExperimentRecord:
    """Learning curves of every preset of the profile on its task's fixed test pairs."""
    names = prof.presets + prof.thesis_presets
    rec = store.experiment("learning", {
        "presets": {n: {"task": PRESETS[n].task, "task_config": TASKS[PRESETS[n].task], "n_envs": PRESETS[n].n_envs,
                        "agent": PRESETS[n].agent.record(), "thesis": PRESETS[n].thesis,
                        "deviations": list(PRESETS[n].deviations)} for n in names},
        "budget_scale": prof.budget_scale, "thesis_scale": prof.thesis_scale, "thesis_seeds": prof.thesis_seeds,
        "checkpoints": list(prof.checkpoints), "test_pairs": prof.test_pairs, "test_seed": TEST_SEED},
        seeds=list(prof.seeds))
    units = learn_units(prof)
    run_units_parallel(store, rec, units, learn_run)
    summary = {}
    for name, us in units_by_preset(units).items():
        finals = [rec.metrics(u.key)["final_success"] for u in us]
        summary[name] = {"seeds": len(finals), "final_success_mean": float(np.mean(finals)),
                         "final_success_min": float(np.min(finals)), "final_success_max": float(np.max(finals)),
                         "learns": bool(min(finals) >= LEARNS_AT)}
    rec.finish(summary)
    return rec


def seconds(rec: ExperimentRecord, key: UnitKey) -> float | None:
    """Wall seconds of a unit on the machine that ran it (provenance, not a result)."""
    return rec.unit_wall_s.get(str(key))


def learning_table(rec: ExperimentRecord, prof: AgentsProfile) -> str:
    """Per preset: budget, seeds, success at each checkpoint (mean over seeds), final min–max, wall time."""
    rows = []
    for name, us in units_by_preset(learn_units(prof)).items():
        keys = [u.key for u in us]
        succ = np.mean([rec.metrics(k)["success"] for k in keys], axis=0)
        walls = [seconds(rec, k) for k in keys]
        s = rec.summary[name]
        m0 = rec.metrics(keys[0])
        split = [np.mean([rec.metrics(k)[f"success_{w}"][-1] for k in keys]) if m0[f"success_{w}"][-1] is not None
                 else None for w in ("straight", "detour")]
        rows.append((name, "thesis" if us[0].preset.thesis else "ours", f"{us[0].env_steps:,}", len(keys),
                     " ".join(f"{v:.2f}" for v in succ), f"{s['final_success_min']:.2f}-{s['final_success_max']:.2f}",
                     " / ".join("-" if v is None else f"{v:.2f}" for v in split) + f" ({m0['straight_pairs']})",
                     "yes" if s["learns"] else "no",
                     f"{np.mean([w for w in walls if w is not None]):.0f}" if any(w is not None for w in walls) else "-"))
    cp = " ".join(f"{c:g}" for c in prof.checkpoints)
    return "Greedy success on the fixed test pairs\n" + text_table(
        ("preset", "settings", "env steps", "seeds", f"success at {cp} of budget", "final min-max",
         "final straight / detour (# straight)", f">= {LEARNS_AT:.0%}", "wall s/seed"), rows)


def deviations_text(names: tuple[str, ...]) -> str:
    """Each preset's stated deviations from the thesis, one line each."""
    lines = []
    for n in names:
        p = PRESETS[n]
        lines.append(f"{n}: " + ("the thesis's settings" if p.thesis else "; ".join(p.deviations)))
    return "\n".join(lines)
