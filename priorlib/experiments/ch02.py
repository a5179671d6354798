"""Chapter 2 experiments: the grid-world of Examples 2.1/2.2, dynamic programming, tabular RL, Table 2.1.

Run functions (each writes to the results store, unit by unit), the tolerances the claims and figures share and
the chapter's departures from the thesis (:data:`DEVIATIONS`). The profiles live in
:mod:`priorlib.experiments.ch02_profile`, the claim rules of ``2.grid``, ``2.fig2.3``, ``2.table2.1`` and
``2.algos`` in :mod:`priorlib.experiments.ch02_claims`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from priorlib.agents.tabular import (
    LinearDecay,
    StepSize,
    TabularResult,
    actor_critic,
    mc_control,
    mc_prediction,
    q_learning,
    reinforce,
    sarsa,
    td0_prediction,
)
from priorlib.mdp import (
    FiniteMDP,
    GridWorld,
    finite_horizon_evaluation,
    GridWorldEnv,
    optimal_action_mask,
    policy_evaluation,
    policy_is_optimal,
    policy_iteration,
    thesis_gridworld,
    value_iteration,
)
from priorlib.experiments.contract import ExperimentRecord, Unit, UnitKey, text_table
from priorlib.report import ResultStore
from priorlib.stats import aggregate
from priorlib.experiments.ch02_profile import Ch02Profile, PROFILES, make_profile  # noqa: F401  (profiles live there)

CHAPTER = "ch02"


# --------------------------------------------------------------------------- methods and their settings
#: Control methods and their hyper-parameters (chosen once, before the claim was evaluated).
CONTROL_METHODS: dict[str, tuple[Callable[..., TabularResult], dict[str, Any]]] = {
    "mc_control": (mc_control, {"alpha": StepSize(1.0, 1.0), "epsilon": LinearDecay(0.5, 0.0, 1.0)}),
    "sarsa": (sarsa, {"alpha": StepSize(1.0, 0.6), "epsilon": LinearDecay(0.5, 0.0, 1.0)}),
    "q_learning": (q_learning, {"alpha": StepSize(1.0, 0.8), "epsilon": 0.5}),
    "reinforce": (reinforce, {"alpha": 0.05}),
    "actor_critic": (actor_critic, {"alpha_actor": 0.2, "alpha_critic": 0.2}),
}
#: Methods whose table estimates Q, for which max|Q − Q*| is tracked.
Q_METHODS = ("mc_control", "sarsa", "q_learning")
PREDICTION_METHODS: dict[str, tuple[Callable[..., TabularResult], dict[str, Any]]] = {
    "mc_prediction": (mc_prediction, {"alpha": StepSize(1.0, 1.0)}),
    "td0": (td0_prediction, {"alpha": StepSize(0.5, 0.7)}),
}


def _describe(settings: dict[str, Any]) -> dict[str, Any]:
    return {k: (asdict(v) | {"kind": type(v).__name__}) if hasattr(v, "__dataclass_fields__") else v
            for k, v in settings.items()}


def grid_for(prof: Ch02Profile) -> GridWorld:
    """The thesis grid-world (our reconstruction) with the profile's success probability and γ."""
    return thesis_gridworld(success_prob=prof.success_prob, gamma=prof.gamma)


# --------------------------------------------------------------------------- dynamic programming
def solve_dp(mdp: FiniteMDP) -> dict[str, Any]:
    """Value iteration and policy iteration on ``mdp``, with their agreement and residuals."""
    vi = value_iteration(mdp, tol=1e-12)
    pi = policy_iteration(mdp)
    return {
        "V": vi.V, "Q": vi.Q, "optimal_actions": optimal_action_mask(vi.Q),
        "vi_sweeps": vi.iterations, "vi_residual": vi.residual,
        "pi_iterations": pi.iterations, "pi_residual": pi.residual,
        "max_abs_V_vi_minus_pi": float(np.max(np.abs(vi.V - pi.V))),
        "policies_agree": policy_is_optimal(pi.policy, vi.Q) and policy_is_optimal(vi.policy, pi.Q),
    }


def run_dp(store: ResultStore, prof: Ch02Profile) -> ExperimentRecord:
    """Solve the thesis grid (stochastic, unit ``thesis_grid``) and its deterministic variant."""
    grids = {"thesis_grid": grid_for(prof), "deterministic_grid": thesis_gridworld(1.0, prof.gamma)}
    rec = store.experiment("dp", {"success_prob": prof.success_prob, "gamma": prof.gamma}, seeds=[])

    def unit(grid: GridWorld) -> tuple[dict[str, Any], None]:
        sol = solve_dp(grid.to_mdp())
        sol["V_grid"] = grid.as_grid(sol["V"])
        sol["policy_text"] = grid.policy_text(sol["optimal_actions"])
        sol["cells"] = grid.cells
        return sol, None

    store.run_units(rec, {UnitKey(k): g for k, g in grids.items()}, unit)
    rec.finish({k: {"vi_sweeps": rec.metrics(k)["vi_sweeps"], "pi_iterations": rec.metrics(k)["pi_iterations"]}
                for k in grids})
    return rec


def value_table(grid: GridWorld, V: np.ndarray) -> str:
    """V* as a text grid with 3 decimals (■ obstacle) — deterministic, checked by nbval."""
    rows = []
    for y, row in enumerate(grid.as_grid(V)):
        rows.append(" ".join("   ■   " if (x, y) in grid.obstacles else f"{v:7.3f}" for x, v in enumerate(row)))
    return "\n".join(rows)


# --------------------------------------------------------------------------- learning from experience
def _q_error(Q_star: np.ndarray, nonterminal: np.ndarray) -> Callable[[np.ndarray], float]:
    return lambda Q: float(np.max(np.abs(Q - Q_star)[nonterminal]))


def _v_error(V_true: np.ndarray, nonterminal: np.ndarray) -> Callable[[np.ndarray], float]:
    return lambda V: float(np.sqrt(np.mean((V - V_true)[nonterminal] ** 2)))


@dataclass(frozen=True)
class MethodUnit(Unit):
    """One learning run: a tabular method and a seed."""

    condition_fields = ("method",)

    method: str
    seed: int


def _method_experiment(store: ResultStore, name: str, methods: dict[str, Any], prof: Ch02Profile, episodes: int,
                       **extra: Any) -> tuple[ExperimentRecord, list[MethodUnit]]:
    """Open an experiment over (method, seed) units; its parameters hold the budget, grid and method settings."""
    params = {"profile_budget": {"episodes": episodes, "max_steps": prof.max_steps},
              "grid": {"success_prob": prof.success_prob, "gamma": prof.gamma}, **extra,
              "methods": {m: _describe(kw) for m, (_, kw) in methods.items()}}
    rec = store.experiment(name, params, seeds=list(prof.seeds))
    return rec, [MethodUnit(m, s) for m in methods for s in prof.seeds]


def run_control(store: ResultStore, prof: Ch02Profile, progress: bool = True) -> ExperimentRecord:
    """Train every control method for every seed; store curves and whether the greedy policy is optimal."""
    grid = grid_for(prof)
    mdp = grid.to_mdp()
    sol = solve_dp(mdp)
    nonterminal = ~mdp.terminal
    states = np.flatnonzero(nonterminal)
    rec, units = _method_experiment(store, "control", CONTROL_METHODS, prof, prof.control_episodes)

    def unit(spec: MethodUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        method, seed = spec.method, spec.seed
        fn, kw = CONTROL_METHODS[method]
        env = GridWorldEnv(grid, max_steps=prof.max_steps)
        track = _q_error(sol["Q"], nonterminal) if method in Q_METHODS else None
        res = fn(env, episodes=prof.control_episodes, gamma=prof.gamma, seed=seed, track=track, **kw)
        greedy = res.greedy_policy()
        metrics = {"greedy_is_optimal": policy_is_optimal(greedy, sol["Q"], states),
                   "greedy_policy": greedy,
                   "final_return_mean": float(res.returns[-max(1, len(res.returns) // 10):].mean())}
        curves = {"returns": res.returns, "lengths": res.lengths}
        if res.tracked is not None:
            metrics["final_max_abs_q_error"] = float(res.tracked[-1])
            greedy_err = np.abs(res.table[states, sol["Q"][states].argmax(axis=1)] - sol["V"][states])
            metrics["final_max_abs_q_error_optimal_actions"] = float(greedy_err.max())
            curves["max_abs_q_error"] = res.tracked
        return metrics, curves

    store.run_units(rec, units, unit, progress=progress)
    summary = {}
    for m in CONTROL_METHODS:
        summary[m] = {"optimal_fraction": rec.mean_over_seeds(m, "greedy_is_optimal"),
                      "final_return_mean": rec.mean_over_seeds(m, "final_return_mean")}
        if m in Q_METHODS:
            summary[m]["median_final_max_abs_q_error"] = float(np.median(rec.per_seed(m, "final_max_abs_q_error")))
            summary[m]["median_final_max_abs_q_error_optimal_actions"] = float(
                np.median(rec.per_seed(m, "final_max_abs_q_error_optimal_actions")))
    rec.finish(summary)
    return rec


def optimal_expected_return(prof: Ch02Profile) -> float:
    """Expected undiscounted episode return of π* from the uniform start distribution (DP; a curve reference)."""
    grid = grid_for(prof)
    mdp = grid.to_mdp()
    pi_star = value_iteration(mdp).policy
    episodic = FiniteMDP(mdp.dense_P(), mdp.reward, 1.0, terminal=mdp.terminal)  # expected R gives the same mean
    return float(policy_evaluation(episodic, pi_star)[~mdp.terminal].mean())


def uniform_policy(mdp: FiniteMDP) -> np.ndarray:
    """The uniformly random policy, the one whose V^π MC and TD(0) estimate."""
    return np.full((mdp.n_states, mdp.n_actions), 1.0 / mdp.n_actions)


def random_policy_return(prof: Ch02Profile) -> float:
    """Expected undiscounted return of the uniform random policy over an episode truncated at ``max_steps``, from
    the uniform start distribution (exact, by finite-horizon policy evaluation): the learners' baseline."""
    mdp = grid_for(prof).to_mdp()
    episodic = FiniteMDP(mdp.dense_P(), mdp.reward, 1.0, terminal=mdp.terminal)   # undiscounted, as the returns
    V = finite_horizon_evaluation(episodic, uniform_policy(mdp), prof.max_steps)
    return float(V[~mdp.terminal].mean())


def run_prediction(store: ResultStore, prof: Ch02Profile, progress: bool = True) -> ExperimentRecord:
    """Estimate V^π of the uniform random policy with MC and TD(0) for every seed; errors vs DP's V^π."""
    grid = grid_for(prof)
    mdp = grid.to_mdp()
    pi = uniform_policy(mdp)
    V_true = policy_evaluation(mdp, pi)
    nonterminal = ~mdp.terminal
    rec, units = _method_experiment(store, "prediction", PREDICTION_METHODS, prof, prof.prediction_episodes,
                                    policy="uniform random")

    def unit(spec: MethodUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        method, seed = spec.method, spec.seed
        fn, kw = PREDICTION_METHODS[method]
        env = GridWorldEnv(grid, max_steps=prof.max_steps)
        res = fn(env, pi, episodes=prof.prediction_episodes, gamma=prof.gamma, seed=seed,
                 track=_v_error(V_true, nonterminal), **kw)
        err = np.abs(res.table - V_true)[nonterminal]
        return ({"V": res.table, "final_max_abs_v_error": float(err.max()), "final_rms_v_error": float(res.tracked[-1])},
                {"rms_v_error": res.tracked})

    store.run_units(rec, units, unit, progress=progress)
    summary = {"V_true": V_true}
    for m in PREDICTION_METHODS:
        summary[m] = {"median_final_max_abs_v_error": float(np.median(rec.per_seed(m, "final_max_abs_v_error"))),
                      "median_final_rms_v_error": float(np.median(rec.per_seed(m, "final_rms_v_error")))}
    rec.finish(summary)
    return rec


def curves(record: ExperimentRecord, methods: list[str], name: str) -> dict[str, np.ndarray]:
    """A (seeds, episodes) array of one stored curve per method."""
    return {m: np.stack(record.curves(m, name)) for m in methods}


# --------------------------------------------------------------------------- Table 2.1
#: Table 2.1 as printed: tiers → the thesis's "memory required" text and its value in bytes (decimal units).
TABLE_2_1_THESIS = {2: ("≈ 10 kB", 10e3), 5: ("≈ 97 MB", 97e6), 10: ("≈ 10 GB", 10e9), 100: ("≈ 10^10 TB", 1e22)}


def table_2_1(dims: int = 10, actions: int = 10) -> list[dict[str, Any]]:
    """Q-table size for a ``dims``-D state with x tiers per dimension and ``actions`` actions: entries and float32 bytes."""
    rows = []
    for tiers, (text, thesis_bytes) in TABLE_2_1_THESIS.items():
        entries = tiers**dims * actions
        rows.append({"tiers": tiers, "states": tiers**dims, "actions": actions, "entries": entries,
                     "float32_bytes": 4 * entries, "thesis": text, "thesis_bytes": thesis_bytes})
    return rows


def human_bytes(n: float) -> str:
    """Decimal-unit size string: B, kB, MB, GB or TB."""
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n:.0f} B"


# --------------------------------------------------------------------------- tolerances and departures
#: SARSA / Q-learning "converge to the optimal action values" when the final max_{s,a} |Q − Q*| lies below this
#: (5 % of the +10 target reward); the claim rule (:mod:`priorlib.experiments.ch02_claims`) and Fig. q_error use it.
Q_TOL = 0.5
#: MC / TD(0) "estimate V" when the final max_s |V − V^π| lies below this (the same 5 % of the target reward).
V_TOL = 0.5

#: Where this chapter departs from the thesis, declared once: the notebook's settings text and the 2.grid row
#: render from it.
DEVIATIONS = (
    "grid layout: Figs 2.2/2.3 are not in our copy of the text, so the layout is our reconstruction (obstacle in the "
    "centre cell (1, 1), target in the top-middle cell (1, 0), (x, y) with y counted from the top), chosen to agree "
    "with the text's optimal policy and the reward labels of Fig. 2.2 that survive in the extracted text",
    "failed move: with probability 1 - success_prob the robot stays where it is (the thesis does not say where a "
    "failed move goes)",
    "discount: the thesis gives no gamma; the profile's gamma (0.9 by default) is our choice",
    "learners: step sizes, exploration schedules and budgets of the tabular methods are our choices (the thesis gives "
    "none); every episode starts in a uniformly drawn non-target cell and is truncated at max_steps",
)


def deviations_text() -> str:
    """The chapter's departures from the thesis as a bulleted list (the notebook prints it)."""
    return "\n".join(f"- {d}" for d in DEVIATIONS)


def run_table_2_1(store: ResultStore, prof: Ch02Profile) -> ExperimentRecord:
    """Recompute Table 2.1 and store it (unit ``table``)."""
    rows = table_2_1()
    rec = store.experiment("table2_1", {"dims": 10, "actions": 10}, seeds=[])
    store.run_units(rec, {UnitKey("table"): None}, lambda _: ({"rows": rows}, None))
    rec.finish({"rows": len(rows)})
    return rec


# --------------------------------------------------------------------------- notebook helpers
FIGURE_NAMES = {"fig2.3": "fig2.3_optimal_value_policy.png", "control": "tabular_control_returns.png",
                "q_error": "q_error_sarsa_qlearning.png", "prediction": "prediction_v_error.png"}
FIGURE_SOURCES = {"fig2.3": ("dp",), "control": ("control",), "q_error": ("control",), "prediction": ("prediction",)}



def _median(values: list[float]) -> str:
    return str(aggregate(np.asarray(values, dtype=float), "median"))


def control_table(control: ExperimentRecord) -> str:
    """Per method: seeds whose greedy policy is π*, final return (mean [95 % CI] over seeds), median Q error."""
    rows = []
    for m in CONTROL_METHODS:
        optimal = control.per_seed(m, "greedy_is_optimal")
        q = _median(control.per_seed(m, "final_max_abs_q_error")) if m in Q_METHODS else None
        rows.append((m, f"{sum(optimal)}/{len(optimal)}",
                     str(aggregate(np.asarray(control.per_seed(m, "final_return_mean")), "mean")), q))
    return text_table(("method", "greedy = pi* (seeds)", "final return, mean [95% CI]", "max|Q-Q*|, median [95% CI]"),
                      rows, align="<>>>")


def table_2_1_text(table: ExperimentRecord) -> str:
    """Table 2.1 as text: entries, float32 bytes, and the thesis's printed value."""
    rows = [(r["tiers"], r["states"], r["entries"], human_bytes(r["entries"]), human_bytes(r["float32_bytes"]),
             r["thesis"]) for r in table.metrics("table")["rows"]]
    return text_table(("tiers", "states", "entries", "entries as bytes", "float32 bytes", "thesis"), rows,
                      ("", ".3g", ".3g", "", "", ""), align=">>>>>>")
