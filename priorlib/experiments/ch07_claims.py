"""Chapter 7's claims (its rows of ``claims.md``): the rules, stated before the checks, and their judges.

Every check is graded (:mod:`priorlib.report.checks`). Each result claim is split into what a run can test at its
budget and the parts it cannot:

* **orderings of distance** — the IQM over seeds of one agent's per-seed distance against another's, graded on the
  interval of the difference (Welch-t below 4 seeds);
* **completion** ("solves", "completes") — the share of seeds whose deterministic evaluation completes the
  network, graded on its Wilson interval against one half. A completion part is tested only when the run is able
  to show completion at all: some learner of the claim completed the network in at least one episode (training or
  evaluation) on at least one seed. Otherwise it is listed as untested *at this budget*, with the budget a straight
  line through the training curves would need to reach the network's length (``budget_estimates``).

The precondition of an ordering is that the learners it orders learned (:data:`LEARNED`: their final training
distance beats the stronger of a no-op and a random policy in the same network by one robot length, graded per
seed); Fig. 7.8's asks it of VISUAL only, since KINEMATIC failing to learn is part of what the thesis claims.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from priorlib.agents.outcomes import outcome_mask
from priorlib.experiments.ch07 import AGENTS, SKILLS, _iqm, baseline_distances
from priorlib.experiments.ch07_profile import Ch07Profile, deviations
from priorlib.experiments.contract import ClaimInputs, ClaimRule, UnitKey, condition
from priorlib.report import Claim
from priorlib.report.checks import Check, LearnedRule, compare_check, count_check, point_check

RULES_VERSION = 2

#: About one robot length (V bars 4 x 0.09 m + middle module 0.08 m = 0.44 m, rounded down): a distance that
#: twitching in place does not cover.
MIN_GAIN_M = 0.4
#: The "learned" precondition of every chapter-7 ordering, graded per seed.
LEARNED = LearnedRule(MIN_GAIN_M, "final training distance (mean of the last fifth of its training episodes, m)",
                      seeds="every seed the learner ran",
                      baseline="the stronger (further-travelling) of a no-op and a uniform random policy in the same "
                               "network (its episodes)")
#: "Solves" / "completes": the deterministic evaluation completes the network on more than half the seeds (the
#: Wilson 95 % interval of the share above 0.5; with 4 seeds only 4 of 4 holds).
SOLVED_SHARE = 0.5
NAMES = {"srl_visual": "SRL VISUAL", "hrl_simul": "HRL SIMUL", "hrl_visual": "HRL VISUAL"}

CLAIM_RULES = {r.id: r for r in (
    ClaimRule("7.setup", "setup", "6 joints + 6 wheels, R^12 action (Table 7.1), PPO, master over 3 skills of 30 steps, "
              "auxiliary rewards 7.2 and 7.3, kinematic vs visual state sets, §7.5.4 hyperparameters",
              "J1-6, w1-6; lr 1e-5, clip 0.2, lambda 0.99, entropy 0.005, batch 1000 / 300",
              "every listed field of the profile's configuration equals the thesis's (thesis l. 8982-8990: R^12 "
              "action, velocity / position control modes; l. 9107: 30-step options; l. 9296: the §7.5.4 "
              "hyperparameters): deterministic comparisons of the code's constants; the profile's departures from "
              "the thesis are listed from the chapter's deviations",
              thesis_lines=(8982, 8986, 9107, 9296)),
    ClaimRule("7.fig7.8", "result", "visual state set solves the static 3-junction pipe; kinematic alone does not; "
              "neither solves the randomised pipe with a single PPO; LSTM gives no gain",
              "visual solves static; kinematic fails; both fail dynamic; LSTM no gain",
              "thesis l. 9383-9385 (the depth-image agent outperforms the kinematic one): VISUAL's final training "
              "distance on the static network above KINEMATIC's (IQM over seeds, interval of the difference). "
              "Thesis l. 9377-9379 (visual solves the static pipe): VISUAL's evaluation completes the static network "
              "on more than half the seeds (Wilson 95 %). Negative checks, counted only when that positive control "
              "holds: KINEMATIC does not solve it (l. 9387-9389: completes on fewer than half the seeds, Wilson "
              "95 %); no single PPO solves a randomised network (l. 9410-9413: fewer than half of its evaluation "
              "runs complete); VISUAL + LSTM gains no more than 0.4 m (one robot length) of final training distance "
              "over VISUAL in each network it ran (l. 9414-9416). The completion parts are tested only when some "
              "Fig. 7.8 learner completed the network in an episode; otherwise they are untested at this budget, "
              "with the budget estimate. Parts whose runs the profile leaves out are untested (at best partial)",
              precondition="VISUAL learned on the static network: " + LEARNED.text + " (KINEMATIC's learning is a "
                           "finding of the claim, not a precondition)",
              thesis_lines=(9377, 9385, 9389, 9410, 9416)),
    ClaimRule("7.fig7.9", "result", "in a dynamic 5-junction network both HRL agents beat single PPO; HRL with "
              "pre-trained sub-policies consistently solves it, simultaneous training struggles",
              "HRL VISUAL solves; HRL SIMUL struggles; both > PPO",
              "thesis l. 9442-9444 (both HRL agents outperform PPO): HRL VISUAL's and HRL SIMUL's final training "
              "distance in the randomised 5-junction networks above single PPO's; l. 9444-9446 (HRL SIMUL struggles "
              "to achieve the same performance): HRL VISUAL's above HRL SIMUL's (IQM over seeds, interval of the "
              "difference); l. 9444 (HRL VISUAL consistently solves the task): its evaluation completes the "
              "evaluation network on more than half the seeds (Wilson 95 %), tested only when some Fig. 7.9 agent "
              "completed a network in an episode (otherwise untested at this budget, with the budget estimate). An "
              "ordering with an agent the profile leaves out is untested (at best partial)",
              precondition="each Fig. 7.9 agent the run compares learned in the randomised 5-junction networks: "
                           + LEARNED.text,
              thesis_lines=(9442, 9444, 9446)),
    ClaimRule("7.table7.4", "result", "distance travelled in the evaluation pipe: SRL VISUAL 2.02 m, HRL SIMUL 4.83 m, "
              "HRL VISUAL 6.60 m (completes), HUMAN 4.88 m",
              {"SRL VISUAL": 2.02, "HRL SIMUL": 4.83, "HRL VISUAL": 6.60, "HUMAN": 4.88},
              "thesis l. 9533-9536 and l. 9469-9473: the ordering of the evaluation distance SRL VISUAL < HRL SIMUL "
              "< HRL VISUAL, each neighbouring pair of the agents the profile runs one graded comparison (IQM over "
              "seeds of one deterministic evaluation episode each, interval of the difference; with HRL SIMUL left "
              "out, SRL VISUAL < HRL VISUAL); l. 9541-9542 (only HRL VISUAL completes the task): HRL VISUAL completes "
              "the evaluation network on more than half the seeds (Wilson 95 %), tested only when some Fig. 7.9 agent "
              "completed a network in an episode (otherwise untested at this budget, with the budget estimate). A "
              "pair with an agent left out is untested (at best partial). The human's 4.88 m has no counterpart "
              "(our scripted expert is privileged)",
              precondition="the scripted expert completes the evaluation network (it is passable in our simulator) and "
                           "each compared agent learned in training, as for 7.fig7.9 (an evaluation is one "
                           "deterministic episode per seed: on its own it cannot show learning)",
              thesis_lines=(9469, 9471, 9534, 9535, 9536, 9541)),
)}


# ---- helpers -----------------------------------------------------------------------------------------
def steps_to_learn(end_step: np.ndarray, distance: np.ndarray, target: float) -> float | None:
    """Training steps at which a straight line fitted to one training curve (episode distance against the step
    at which the episode ended) reaches ``target`` m: the budget the run would have needed at its measured rate of
    improvement (a rough guide, not a prediction: learning curves bend). The run's own length when its last fifth
    of episodes already averages ``target``; None without an upward trend, when the line reaches the target inside
    the run although its last fifth does not (a curve that rose and fell back), or with under 5 episodes."""
    if len(distance) < 5:
        return None
    tail = distance[-max(1, len(distance) // 5):]
    if float(np.mean(tail)) >= target:
        return float(end_step[-1])
    slope, icpt = np.polyfit(end_step, distance, 1)
    if not slope > 0:
        return None
    at = float((target - icpt) / slope)
    return at if at > end_step[-1] else None        # the line passes the target inside a run that did not: no trend


def budget_estimates(rec: Any, conds: list[str], targets: dict[str, float], what: str,
                     before: dict[str, int] | None = None) -> dict[str, Any]:
    """Per condition, the median over seeds of :func:`steps_to_learn` for ``targets[cond]`` m (simulated steps, 2
    significant figures), or why there is none. ``before``: steps a condition simulated before its curve starts
    (HRL VISUAL's skill pre-training), added so that every estimate counts all simulated steps."""
    out: dict[str, Any] = {}
    for c in conds:
        target = float(targets[c])
        est = [steps_to_learn(rec.curve(UnitKey(c, s), "episode_end_step"), rec.curve(UnitKey(c, s), "episode_distance"),
                              target) for s in rec.seeds]
        ok = [e + (before or {}).get(c, 0) for e in est if e is not None]
        key = f"budget to {what} ({target:.2f} m), {c} (simulated steps, linear extrapolation, median over seeds)"
        out[key] = float(f"{np.median(ok):.2g}") if len(ok) > len(est) / 2 else \
            f"not estimable: no upward trend on {len(est) - len(ok)} of {len(est)} seeds"
    return out


def _budget_words(budget: dict[str, Any]) -> str:
    """:func:`budget_estimates` in one clause: per condition its estimate (steps) or why there is none."""
    parts = []
    for k, v in budget.items():
        cond = k.split(", ")[1].split(" (")[0]
        parts.append(f"{cond} ~{v:.2g} steps" if isinstance(v, float) else f"{cond} {v}")
    target = budget and next(iter(budget)).split(" (")[1].split(")")[0]
    return f"budget estimates to travel {target} (a straight line through the training curves): " + "; ".join(parts)


def completion_distance(network: str) -> float:
    """The distance a run travels to complete ``network`` at most: its centre-line length less the finish margin
    (for a randomised network, the mean over its three fixed evaluation draws)."""
    from priorlib.envs.pirate.env import make_network
    from priorlib.envs.pirate.task import FINISH_MARGIN

    draws = [0] if network in ("static3", "eval5") else [100, 101, 102]
    return float(np.mean([make_network(network, np.random.default_rng(k)).length for k in draws])) - FINISH_MARGIN


def learned_check(rec: Any, cond: str, baseline: np.ndarray, label: str) -> Check:
    """:data:`LEARNED` for one learner: its per-seed final training distance against the baseline's episodes."""
    return LEARNED.check(f"learned.{cond}", np.asarray(rec.per_seed(cond, "final_mean_distance"), dtype=float),
                         baseline, label=f"{label} final training distance (m)")


def _completed_seeds(rec: Any, cond: str) -> int:
    """Seeds on which ``cond``'s deterministic evaluation completed (at least one of its evaluation runs)."""
    return sum(int(x) > 0 for x in rec.per_seed(cond, "eval_completed"))


def completed_an_episode(rec: Any, conds: list[str]) -> list[str]:
    """The conditions that completed the network in at least one episode — a training episode ("completed" in its
    log) or an evaluation — on at least one seed."""
    out = []
    for c in conds:
        train = any(bool(outcome_mask(rec.curve(UnitKey(c, s), "episode_outcome"), "completed").any())
                    for s in rec.seeds)
        if train or _completed_seeds(rec, c) > 0:
            out.append(c)
    return out


def solves_check(key: str, rec: Any, cond: str, label: str, direction: str = "above") -> Check:
    """Whether ``cond``'s evaluation completes on more (``above``) or fewer (``below``) than half the seeds."""
    k, n = _completed_seeds(rec, cond), len(rec.seeds)
    word = "more" if direction == "above" else "fewer"
    return count_check(key, f"{label} completes its evaluation on {k} of {n} seeds ({word} than half claimed)", k, n,
                       SOLVED_SHARE, direction, unit="seeds")


def _ordering(key: str, rec: Any, metric: str, hi: str, lo: str, what: str) -> Check:
    x, y = (np.asarray(rec.per_seed(c, metric), dtype=float) for c in (hi, lo))
    return compare_check(key, f"{what}: {NAMES.get(hi, hi)} {_iqm(rec, hi, metric)} above {NAMES.get(lo, lo)} "
                              f"{_iqm(rec, lo, metric)} (IQM [95% CI] over seeds, m)", x, y)


# ---- judges ------------------------------------------------------------------------------------------
def claim_setup(inp: ClaimInputs) -> Claim:
    """7.setup: our configuration against the thesis's, field by field (deterministic comparisons of the code)."""
    from priorlib.envs.pirate.env import CONTROL_MODES, active_actuators
    prof: Ch07Profile = inp.prof
    modes, ppo = CONTROL_MODES["full"], prof.ppo
    why = "a constant of the code or profile, compared with the thesis's value (a deterministic comparison)"
    fields = {
        "action": ("12-D action", len(active_actuators("full")) == 12),
        "control_modes": ("velocity J1,2,4,5 + wheels, position J3, J6",
                          all(modes[j] == "velocity" for j in ("J1", "J2", "J4", "J5"))
                          and modes["J3"] == modes["J6"] == "position"),
        "options": ("3 skills, 30 steps each", len(SKILLS) == 3 and prof.option_steps == 30),
        "ppo.clip_lambda_entropy": ("PPO clip 0.2, lambda 0.99, entropy 0.005",
                                    (ppo.clip_range, ppo.gae_lambda, ppo.ent_coef) == (0.2, 0.99, 0.005)),
        "ppo.lr_batch": ("lr 1e-5, batch 1000, minibatch 300",
                         (ppo.learning_rate, ppo.n_steps, ppo.batch_size) == (1e-5, 1000, 300)),
    }
    checks = [point_check(f"setup.{k}", text, ok, why) for k, (text, ok) in fields.items()]
    ours: dict[str, Any] = {text: bool(ok) for text, ok in fields.values()}
    ours["deviations from the thesis at this profile"] = list(deviations(prof)) or "none"
    return CLAIM_RULES["7.setup"].judge(ours, checks, "priorlib/envs/pirate/env.py", prof.name, prof.seeds)


def claim_fig78(inp: ClaimInputs) -> Claim:
    """7.fig7.8: VISUAL above KINEMATIC and solving the static pipe; the negatives against that positive control."""
    rec, baselines, prof = inp.fig78, inp.baselines, inp.prof
    conds = {condition(o, n): n for o, n in prof.fig78_runs}
    vis, kin = "visual/static3", "kinematic/static3"
    base = {c: baseline_distances(baselines, n) for c, n in conds.items()}
    untested: list[str] = []
    if vis not in conds:
        return CLAIM_RULES["7.fig7.8"].judge({"runs": list(conds)}, [], inp.evidence["fig7.8"], prof.name, prof.seeds,
                                             not_run="VISUAL on the static network did not run at this profile")
    pre = [learned_check(rec, vis, base[vis], "VISUAL on static3")]
    checks: list[Check] = []
    negative: list[Check] = []
    controls: list[Check] = []
    if kin in conds:
        checks.append(_ordering("order.visual_gt_kinematic", rec, "final_mean_distance", vis, kin,
                                "final training distance on static3"))
    else:
        untested.append("VISUAL above KINEMATIC (KINEMATIC on static3 not run)")
    completing = completed_an_episode(rec, list(conds))
    targets = {c: completion_distance(n) for c, n in conds.items()}
    budget = budget_estimates(rec, list(conds), targets, "complete the network")
    if completing:
        solves = solves_check("solves.visual_static3", rec, vis, "VISUAL on static3")
        checks.append(solves)
        controls.append(solves)
        if kin in conds:
            negative.append(solves_check("not_solved.kinematic_static3", rec, kin, "KINEMATIC on static3", "below"))
    else:
        untested.append("the completion parts (VISUAL solves static3, KINEMATIC does not): no Fig. 7.8 learner "
                        "completed the network in any episode on any seed at this budget; " + _budget_words(budget))
    random3 = [c for c, n in conds.items() if n == "random3"]
    for c in random3:
        k, n = sum(int(x) for x in rec.per_seed(c, "eval_completed")), sum(int(x) for x in rec.per_seed(c, "eval_runs"))
        negative.append(count_check(f"not_solved.{c}", f"{c} completes {k} of {n} evaluation runs in fixed random "
                                                       "networks (fewer than half claimed)", k, n, SOLVED_SHARE,
                                    "below", unit="evaluation runs"))
    if not random3:
        untested.append("no single PPO solves the randomised network (random3 not run)")
    lstm_nets = [n for n in ("static3", "random3") if {f"visual_lstm/{n}", f"visual/{n}"} <= set(conds)]
    for n in lstm_nets:
        lstm, v = f"visual_lstm/{n}", f"visual/{n}"
        x = np.asarray(rec.per_seed(v, "final_mean_distance"), dtype=float) + MIN_GAIN_M
        y = np.asarray(rec.per_seed(lstm, "final_mean_distance"), dtype=float)
        negative.append(compare_check(f"lstm.no_gain.{n}", f"VISUAL + LSTM's final training distance on {n} "
                                      f"{_iqm(rec, lstm, 'final_mean_distance')} below VISUAL's "
                                      f"{_iqm(rec, v, 'final_mean_distance')} + {MIN_GAIN_M} m (IQM [95% CI], m)", x, y))
    if not lstm_nets:
        untested.append("LSTM gives no gain (VISUAL + LSTM not run)")
    ours: dict[str, Any] = {f"final training distance {c} (m), IQM [95% CI]": str(_iqm(rec, c, "final_mean_distance"))
                            for c in conds}
    ours.update({f"baseline distance {n} (m), stronger of no-op and random": round(float(np.mean(base[c])), 3)
                 for c, n in conds.items()})
    ours.update({f"completed evaluation {c} (seeds)": _completed_seeds(rec, c) for c in conds})
    ours["completed a network in an episode (training or evaluation)"] = completing or "none"
    ours.update(budget)
    return CLAIM_RULES["7.fig7.8"].judge(ours, checks, inp.evidence["fig7.8"], prof.name, prof.seeds,
                                         preconditions=pre, negative=negative, controls=controls,
                                         untested=untested)


def _fig79_parts(inp: ClaimInputs) -> tuple[list[str], list[Check], list[str], dict[str, Any], dict[str, Any]]:
    """What 7.fig7.9 and 7.table7.4 share: the agents run (the thesis's order), the learned preconditions, the
    agents that completed a network in an episode, and the completion budget estimates."""
    rec, baselines, prof = inp.fig79, inp.baselines, inp.prof
    agents = [a for a in AGENTS if a in prof.fig79_agents]
    base = baseline_distances(baselines, "random5")
    pre = [learned_check(rec, a, base, NAMES[a]) for a in agents]
    completing = completed_an_episode(rec, agents)
    target = completion_distance("eval5")
    budget = budget_estimates(rec, agents, {a: target for a in agents}, "complete the evaluation network",
                              {"hrl_visual": 3 * prof.skill_steps})
    ours: dict[str, Any] = {"baseline distance random5 (m), stronger of no-op and random": round(float(np.mean(base)), 3),
                            "completed a network in an episode (training or evaluation)": completing or "none"}
    return agents, pre, completing, budget, ours


def _completion_part(rec: Any, agents: list[str], completing: list[str], budget: dict[str, Any], key: str,
                     checks: list[Check], untested: list[str]) -> None:
    if "hrl_visual" not in agents:
        untested.append("HRL VISUAL completes the evaluation network (HRL VISUAL not run)")
    elif completing:
        checks.append(solves_check(key, rec, "hrl_visual", "HRL VISUAL in the evaluation network"))
    else:
        untested.append("HRL VISUAL completes the evaluation network: no Fig. 7.9 agent completed a network in any "
                        "episode on any seed at this budget; " + _budget_words(budget))


def claim_fig79(inp: ClaimInputs) -> Claim:
    """7.fig7.9: both HRL agents above single PPO, HRL VISUAL above HRL SIMUL, HRL VISUAL solves the network."""
    rec, prof = inp.fig79, inp.prof
    agents, pre, completing, budget, ours = _fig79_parts(inp)
    pairs = {"order.hrl_visual_gt_srl": ("hrl_visual", "srl_visual"), "order.hrl_simul_gt_srl": ("hrl_simul", "srl_visual"),
             "order.hrl_visual_gt_hrl_simul": ("hrl_visual", "hrl_simul")}
    checks, untested = [], []
    for key, (a, b) in pairs.items():
        if a in agents and b in agents:
            checks.append(_ordering(key, rec, "final_mean_distance", a, b, "final training distance in random5"))
        else:
            untested.append(f"{NAMES[a]} above {NAMES[b]} ({', '.join(NAMES[x] for x in (a, b) if x not in agents)} "
                            "not run)")
    _completion_part(rec, agents, completing, budget, "solves.hrl_visual", checks, untested)
    ours.update({f"final training distance {a} (m), IQM [95% CI]": str(_iqm(rec, a, "final_mean_distance"))
                 for a in agents})
    ours.update({f"completed evaluation {a} (seeds)": _completed_seeds(rec, a) for a in agents})
    if "hrl_visual" in agents:
        ours["HRL VISUAL's skills in their own envs, distance first -> last fifth of pre-training (m), per seed"] = {
            sk: [f"{_fifth(rec, s, sk, 0):.2f} -> {_fifth(rec, s, sk, -1):.2f}" for s in rec.seeds] for sk in SKILLS}
    ours.update(budget)
    return CLAIM_RULES["7.fig7.9"].judge(ours, checks, inp.evidence["fig7.9"], prof.name, prof.seeds,
                                         preconditions=pre, untested=untested)


def _fifth(rec: Any, seed: int, skill: str, which: int) -> float:
    d = np.asarray(rec.curve(UnitKey("hrl_visual", seed), f"{skill}_episode_distance"), dtype=float)
    k = max(1, len(d) // 5)
    return float(np.mean(d[:k] if which == 0 else d[-k:])) if len(d) else float("nan")


def claim_table74(inp: ClaimInputs) -> Claim:
    """7.table7.4: the evaluation distances ordered SRL VISUAL < HRL SIMUL < HRL VISUAL, HRL VISUAL completes."""
    rec, prof, expert = inp.fig79, inp.prof, inp.expert.metrics("eval5")
    agents, pre, completing, budget, ours = _fig79_parts(inp)
    pre = [point_check("expert.completes", f"the scripted expert travels {expert['distance']:.2f} m and completes "
                                           f"the evaluation network: {bool(expert['completed'])}",
                       bool(expert["completed"]), "one episode of a deterministic script in a fixed network")] + pre
    checks = [_ordering(f"order.eval.{b}_gt_{a}", rec, "eval_distance", b, a, "evaluation distance")
              for a, b in zip(agents, agents[1:])]
    untested = [f"{NAMES[a]} below {NAMES[b]} (not run)" for a, b in zip(AGENTS, AGENTS[1:])
                if a not in agents or b not in agents]
    _completion_part(rec, agents, completing, budget, "completes.hrl_visual", checks, untested)
    ours = {f"{a} evaluation distance (m), IQM [95% CI]": str(_iqm(rec, a, "eval_distance")) for a in agents} | ours
    ours["scripted expert, privileged (m)"] = round(float(expert["distance"]), 2)
    ours["stronger baseline in the evaluation network (no-op or random) (m)"] = \
        round(float(np.mean(baseline_distances(inp.baselines, "eval5"))), 3)
    ours.update(budget)
    return CLAIM_RULES["7.table7.4"].judge(ours, checks, inp.evidence["table7.4"], prof.name,
                                           prof.seeds, preconditions=pre, untested=untested)


JUDGES = {"7.setup": claim_setup, "7.fig7.8": claim_fig78, "7.fig7.9": claim_fig79, "7.table7.4": claim_table74}
