"""Chapter 2 claim rules: ``2.grid``, ``2.fig2.3``, ``2.table2.1`` and ``2.algos``, each against the thesis lines it
judges, decided by graded checks (:mod:`priorlib.report.checks`).

Three rows are ``setup`` rows: the grid as built (2.grid), the optimal policy of our reconstructed layout (2.fig2.3:
the layout was chosen so that the text's optimal policy holds, so the row checks our dynamic programming, not a
finding) and the arithmetic of Table 2.1. Their checks are point checks of deterministic computations. ``2.algos``
is the chapter's one learning row: every check is graded over seeds, and its precondition asks each learner of the
claim to beat the uniform random policy.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from priorlib.experiments.ch02 import (
    CONTROL_METHODS,
    DEVIATIONS,
    PREDICTION_METHODS,
    Q_TOL,
    V_TOL,
    Ch02Profile,
    grid_for,
    human_bytes,
    random_policy_return,
)
from priorlib.experiments.contract import ClaimInputs, ClaimRule, ExperimentRecord
from priorlib.mdp import ACTIONS, GridWorld
from priorlib.report import Claim
from priorlib.report.checks import Check, LearnedRule, count_check, point_check, threshold_check
from priorlib.stats import aggregate

RULES_VERSION = 2

#: 2.table2.1: a printed value "matches" a reading when it is within this factor of it (the table's "≈" rounds
#: to one or two significant figures, so 1.5 separates the two readings, which differ by 4x).
TABLE_MATCH_FACTOR = 1.5
#: 2.algos: a method "learns π*" when more of its runs than not end with a greedy policy that is optimal: the Wilson
#: 95 % interval of the share of seeds lies above this (the thesis states convergence in the limit; a run of a fixed
#: budget is judged on whether most of its seeds got there).
OPTIMAL_SHARE = 0.5
#: 2.algos precondition: a control method learned when its final return beats the random policy's by one step's
#: reward (every move costs 1), so it reaches the target at least one move sooner on average.
LEARNED = LearnedRule(1.0, "mean final return (last 10 % of episodes, behaviour policy)", seeds="every seed",
                      baseline="the uniform random policy (its exact expected return over the same truncated "
                               "episodes, by finite-horizon policy evaluation)")
#: The control methods the 2.algos claim names ("REINFORCE and actor-critic learn the optimal policy"; SARSA and
#: Q-learning converge to Q*). MC control is run and reported, but the claim says nothing of it.
CLAIMED_CONTROL = ("sarsa", "q_learning", "reinforce", "actor_critic")
#: Why a bare point comparison is enough for the setup rows.
DETERMINISTIC = "a deterministic computation on the built model (no sampling, no seeds)"

CLAIM_RULES = {r.id: r for r in (
    ClaimRule("2.grid", "setup", "3x3 grid, one obstacle, 8 free cells, 4 actions, success w.p. 0.9; reward +10 on "
              "reaching the terminal target, -1 per step otherwise (Example 2.1, Eq. 2.2)",
              "3x3, 1 obstacle, 8 states, 4 actions, p=0.9, +10 / -1",
              "thesis l. 1235-1251 (3 x 3, eight free cells, one obstacle, four moves, success w.p. 0.9) and l. 1282-1289 "
              "(+10 on reaching the terminal target, -1 for each action): every structural check on the built MDP's "
              "arrays holds (point checks of a deterministic construction); our departures are listed beside it",
              thesis_lines=(1235, 1237, 1243, 1251, 1282, 1289)),
    ClaimRule("2.fig2.3", "setup", "optimal value function and greedy policy: in (0,2) and (0,1) the best action is "
              "move-up, in (0,0) move-right", "(0,2): up, (0,1): up, (0,0): right",
              "thesis l. 1617 and 1692: the optimal action set is exactly {up}, {up}, {right} in the three cells, and "
              "value iteration and policy iteration agree (|V_VI - V_PI| < 1e-8). A setup row: Figs 2.2/2.3 are not in "
              "our text and the layout is our reconstruction, chosen so that this policy holds "
              "(priorlib.mdp.thesis_gridworld), so the row follows from the construction and checks our dynamic "
              "programming on it, not the thesis's figure",
              precondition="value iteration converged (Bellman residual <= 1e-10) and policy iteration stopped with a "
                           "stable policy (residual <= 1e-8); nothing is learned from samples here",
              thesis_lines=(1617, 1692)),
    ClaimRule("2.table2.1", "setup", "Q-table size for a 10-D state, 10 actions, x tiers per dimension (Table 2.1, "
              "'with float32')", {2: "≈ 10 kB", 5: "≈ 97 MB", 10: "≈ 10 GB", 100: "≈ 10^10 TB"},
              "thesis l. 3110-3125: the column is the memory required when the Q-table stores float32 numbers of 4 "
              f"bytes each; a printed value matches when within a factor {TABLE_MATCH_FACTOR} of x^10 x 10 x 4 bytes "
              "(point checks: arithmetic); reproduced if every row matches. Which reading each printed value matches "
              "(entries counted as bytes, float32 bytes, neither) is reported beside it",
              thesis_lines=(3110, 3112, 3119, 3121, 3123, 3125)),
    ClaimRule("2.algos", "result", "SARSA and Q-learning (epsilon-greedy) converge to the optimal action values; MC "
              "and TD(0) estimate V; REINFORCE and actor-critic learn the optimal policy", "all converge",
              f"thesis l. 2298 (SARSA) and l. 2354 (Q-learning): the IQM over seeds of the final max|Q-Q*| lies below "
              f"{Q_TOL}; l. 2170 and 2200 (MC, TD(0) estimate V of the uniform random policy): the IQM over seeds of "
              f"the final max|V-V^pi| lies below {V_TOL}; l. 2768 and 2938 (REINFORCE, actor-critic learn the "
              f"policy): the share of seeds whose greedy policy is pi* lies above {OPTIMAL_SHARE} (Wilson 95 % "
              "interval). The IQM checks are graded on the IQM's 95 % interval (threshold checks). The thesis states "
              "convergence in the limit and that a finite number of steps suffices in practice (l. 2306): the "
              "profile's budget is that finite number. MC control is run and reported, not judged (the claim does "
              "not name it)",
              precondition=LEARNED.text + " — for each control method the claim names (SARSA, Q-learning, "
                                          "REINFORCE, actor-critic), graded on the IQM's 95 % interval against the "
                                          "exact baseline plus the margin",
              thesis_lines=(2170, 2200, 2298, 2306, 2354, 2768, 2938)),
)}


# --------------------------------------------------------------------------- 2.grid
def grid_checks(grid: GridWorld) -> list[Check]:
    """The thesis's structure, checked on the MDP's built arrays (2.grid)."""
    mdp = grid.to_mdp(sparse=False)
    P = mdp.dense_P()
    r_dense = mdp.transition_reward.reshape(P.shape)  # per-transition r(s, a, s'), dense for a dense MDP
    t = grid.state_of(grid.target)
    s00 = grid.state_of((0, 0))  # move-right from (0, 0) reaches the target
    right = ACTIONS.index("right")
    facts = (
        ("grid.shape", f"{grid.width} x {grid.height} grid, {len(grid.obstacles)} obstacle(s)",
         (grid.width, grid.height, len(grid.obstacles)) == (3, 3, 1)),
        ("grid.states", f"{mdp.n_states} states (free cells)", mdp.n_states == 8),
        ("grid.actions", f"{mdp.n_actions} actions", mdp.n_actions == 4),
        ("grid.success_prob", f"a move succeeds w.p. {P[right, s00, t]:.3g}", bool(np.isclose(P[right, s00, t], 0.9))),
        ("grid.target_reward", f"reward {r_dense[right, s00, t]:g} on reaching the target",
         bool(np.isclose(r_dense[right, s00, t], 10.0))),
        ("grid.step_reward", f"reward {r_dense[right, s00, s00]:g} for any other move",
         bool(np.isclose(r_dense[right, s00, s00], -1.0))),
        ("grid.terminal", f"{int(mdp.terminal.sum())} terminal state(s), the target among them",
         bool(mdp.terminal[t] and mdp.terminal.sum() == 1)),
    )
    return [point_check(k, text, ok, DETERMINISTIC) for k, text, ok in facts]


def claim_grid(grid: GridWorld, prof: Ch02Profile) -> Claim:
    """2.grid: the MDP we built has the thesis's structure (checked on the built arrays)."""
    checks = grid_checks(grid)
    ours = {c.key: c.text for c in checks} | {"failed move": f"robot stays ({grid.failure})", "gamma": grid.gamma,
                                              "deviations": list(DEVIATIONS)}
    return CLAIM_RULES["2.grid"].judge(ours, checks, "priorlib/mdp/gridworld.py", prof.name)


# --------------------------------------------------------------------------- 2.fig2.3
def claim_fig2_3(grid: GridWorld, dp: dict[str, Any], prof: Ch02Profile, evidence: str) -> Claim:
    """2.fig2.3: the optimal action is move-up in (0,2) and (0,1), move-right in (0,0); VI and PI agree."""
    mask = np.asarray(dp["optimal_actions"], dtype=bool)
    expected = {(0, 2): "up", (0, 1): "up", (0, 0): "right"}
    found = {c: [ACTIONS[a] for a in np.flatnonzero(mask[grid.state_of(c)])] for c in expected}
    checks = [point_check(f"best_action.x{c[0]}_y{c[1]}", f"optimal actions in {c}: {'/'.join(found[c])} "
                          f"(thesis: {a})", found[c] == [a], DETERMINISTIC) for c, a in expected.items()]
    gap = float(dp["max_abs_V_vi_minus_pi"])
    checks.append(point_check("vi_equals_pi", f"VI and PI agree: policies {dp['policies_agree']}, "
                              f"max|V_VI - V_PI| = {gap:.1e}", bool(dp["policies_agree"]) and gap < 1e-8,
                              DETERMINISTIC))
    pre = [point_check("dp.vi_converged", f"value iteration's Bellman residual {dp['vi_residual']:.1e} <= 1e-10",
                       dp["vi_residual"] <= 1e-10, DETERMINISTIC),
           point_check("dp.pi_stopped", f"policy iteration's residual {dp['pi_residual']:.1e} <= 1e-8",
                       dp["pi_residual"] <= 1e-8, DETERMINISTIC)]
    ours = {str(c): "/".join(v) for c, v in found.items()} | {
        "layout": "reconstruction: obstacle (1,1), target (1,0)", "max|V_VI - V_PI|": gap}
    return CLAIM_RULES["2.fig2.3"].judge(ours, checks, evidence, prof.name, preconditions=pre)


# --------------------------------------------------------------------------- 2.table2.1
def claim_table_2_1(rows: list[dict[str, Any]], prof: Ch02Profile) -> Claim:
    """2.table2.1: whether each printed value is the float32 memory the column states, and which reading (entries
    counted as bytes, or float32 bytes) it matches."""
    def close(a: float, b: float) -> bool:
        return max(a, b) / min(a, b) <= TABLE_MATCH_FACTOR

    checks, ours = [], {}
    for r in rows:
        as_entries, as_f32 = close(r["thesis_bytes"], r["entries"]), close(r["thesis_bytes"], r["float32_bytes"])
        reading = "entries" if as_entries else "float32 bytes" if as_f32 else "neither"
        checks.append(point_check(f"float32.tiers_{r['tiers']}", f"{r['tiers']} tiers: thesis {r['thesis']} vs "
                                  f"{human_bytes(r['float32_bytes'])} as float32", as_f32,
                                  "arithmetic: x^10 x 10 entries x 4 bytes"))
        ours[f"{r['tiers']} tiers"] = (f"{r['entries']:.3g} entries, {human_bytes(r['float32_bytes'])} as float32; "
                                       f"thesis {r['thesis']} matches {reading}")
    return CLAIM_RULES["2.table2.1"].judge(ours, checks, f"data/results/ch02/{prof.name}/table2_1.json", prof.name)


# --------------------------------------------------------------------------- 2.algos
def _iqm(values: list[float]) -> str:
    return str(aggregate(np.asarray(values, dtype=float)))


def learned_check(method: str, returns: list[float], baseline: float) -> Check:
    """The 2.algos precondition for one control method: the IQM of its per-seed final returns lies above the random
    policy's exact expected return plus :data:`LEARNED`'s margin (an exact baseline: a threshold check)."""
    bar = baseline + LEARNED.margin
    return threshold_check(f"learned.{method}", f"{method}: final return {np.mean(returns):.2f} (mean over "
                           f"{len(returns)} seeds) vs random policy {baseline:.2f} + {LEARNED.margin:g}",
                           returns, bar, "above")


def claim_algos(control: ExperimentRecord, prediction: ExperimentRecord, prof: Ch02Profile, evidence: str) -> Claim:
    """2.algos: SARSA/Q-learning converge to Q*; MC/TD(0) estimate V^π; REINFORCE/actor-critic learn π*."""
    baseline = random_policy_return(prof)
    pre = [learned_check(m, control.per_seed(m, "final_return_mean"), baseline) for m in CLAIMED_CONTROL]
    checks, ours = [], {"random policy's expected return": round(baseline, 4)}
    for m in ("sarsa", "q_learning"):
        err = control.per_seed(m, "final_max_abs_q_error")
        iqm = ours[f"{m}: max|Q-Q*|, IQM [95% CI]"] = _iqm(err)
        checks.append(threshold_check(f"q_star.{m}", f"{m}: final max|Q-Q*| IQM {iqm} over {len(err)} seeds vs "
                                      f"{Q_TOL}", err, Q_TOL, "below"))
        ours[f"{m}: on optimal actions, max over seeds"] = round(
            max(control.per_seed(m, "final_max_abs_q_error_optimal_actions")), 4)
    for m in PREDICTION_METHODS:
        err = prediction.per_seed(m, "final_max_abs_v_error")
        iqm = ours[f"{m}: max|V-V^pi|, IQM [95% CI]"] = _iqm(err)
        checks.append(threshold_check(f"v_pi.{m}", f"{m}: final max|V-V^pi| IQM {iqm} over {len(err)} seeds vs "
                                      f"{V_TOL}", err, V_TOL, "below"))
    for m in ("reinforce", "actor_critic"):
        opt = [bool(x) for x in control.per_seed(m, "greedy_is_optimal")]
        checks.append(count_check(f"pi_star.{m}", f"{m}: greedy policy = pi* on {sum(opt)} of {len(opt)} seeds",
                                  sum(opt), len(opt), OPTIMAL_SHARE, "above", unit="seeds"))
    for m in CONTROL_METHODS:
        opt = control.per_seed(m, "greedy_is_optimal")
        ours[f"{m}: greedy = pi*"] = f"{sum(bool(x) for x in opt)} of {len(opt)} seeds"
    ours["mc_control (run, not judged): max|Q-Q*|, median over seeds"] = round(
        float(np.median(control.per_seed("mc_control", "final_max_abs_q_error"))), 4)
    return CLAIM_RULES["2.algos"].judge(ours, checks, evidence, prof.name, prof.seeds, preconditions=pre)


# --------------------------------------------------------------------------- the judges
def _algos(inp: ClaimInputs) -> Claim:
    ev = inp.evidence
    return claim_algos(inp.control, inp.prediction, inp.prof,
                       "; ".join([ev["control"], ev["q_error"], ev["prediction"]]))


JUDGES = {
    "2.grid": lambda inp: claim_grid(grid_for(inp.prof), inp.prof),
    "2.fig2.3": lambda inp: claim_fig2_3(grid_for(inp.prof), inp.dp.metrics("thesis_grid"), inp.prof,
                                         inp.evidence["fig2.3"]),
    "2.table2.1": lambda inp: claim_table_2_1(inp.table.metrics("table")["rows"], inp.prof),
    "2.algos": _algos,
}
