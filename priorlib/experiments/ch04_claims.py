"""Chapter 4's claims: its rows of ``claims.md`` as rules, each judged on graded checks of the stored runs.

Every comparison of learners is graded on the 95 % interval of the IQM difference over seeds (Welch-t below 4 runs,
:mod:`priorlib.report.checks`): ``holds`` / ``fails`` only when the interval separates, otherwise ``undetermined``
with the seeds 80 % power would need. A learning claim's precondition is :data:`LEARNED`: each learner the claim
orders beats the uniform random policy of the same run by :data:`LEARN_MARGIN` in success ratio over its last
:data:`~priorlib.experiments.ch04.LAST` training episodes. A representation claim's precondition is that no
State-Net collapsed. Conditions a profile did not run make a claim ``not_run`` (or a part of it untested).

Rules version 2 (issue 31) was written after the first default run's results were seen; versions 3 and 4 (issue 34:
the ±200 terminals, the budget) were committed before the confirmation runs that judged them. Version 5 (issue 34)
judges the transfer on every seed of the profile's transfer condition (default: fusion's Env-1 policies, since no
Env-4 policy reached here), pooling the twin runs of the seeds whose policy reaches in the 2-D world; committed before
the run on seeds 106-108 that judges it.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from priorlib.agents.outcomes import outcome_mask
from priorlib.experiments.ch04 import (ANALYSIS_MAPS, COLLAPSE, CONDITION_SPECS, L2, LAST, NEW_PRIORS,
                                       REWARD_DISTANCE, REWARD_ORIENTATION, THESIS_TABLE_4_1, THESIS_TABLE_4_2,
                                       THRESHOLD_SHARE, _common, _dims, _outcomes, crash_ratios, dim_seeds,
                                       dqn_config, episodes_to, final_success, reward_incentives, srl_config, table_4_2,
                                       task_kwargs, windowed)
from priorlib.experiments.ch04_profile import FIG4_7_BUDGET, TRANSFER_BUDGET, Ch04Profile, deviations
from priorlib.experiments.contract import ClaimInputs
from priorlib.report.checks import (Check, LearnedRule, compare_check, count_check, point_check,
                                    threshold_check)
from priorlib.report.claims import Claim, ClaimRule
from priorlib.report.store import UnitKey, condition

RULES_VERSION = 5

LEARN_MARGIN = 0.2          # a learner "learned" when its last-200-episode success ratio beats random's by this
#: The chapter's "learned" precondition, declared once.
LEARNED = LearnedRule(LEARN_MARGIN, f"success ratio over its last {LAST} training episodes (of the window the "
                      "claim's comparisons use, where they use one)",
                      seeds="every seed the learner ran, against the random policy's seeds",
                      baseline="the uniform random policy on the same map (its success ratio per seed)")
#: Table 4.2's bar for a "strong" correlation (|r|; the thesis's values are 0.68-0.86).
STRONG = 0.5
#: Table 4.1: a map's component count agrees with the common count when its interval lies within ± this.
AGREE = 0.5
#: Fig. 4.8 (b): SRL+DQN's final success "similar" to the true pose's: not below it by more than this.
SIMILAR = 0.1
#: Fig. 4.11: the share of the twin's runs that must reach the target (lights on, off then on) and avoid a crash
#: in the dark: more than half, separated at 95 % (with the thesis's ten runs a Wilson lower bound cannot pass
#: 0.72, so rules version 1's "7 of 10" and "8 of 10" could never be shown: 9 of 10 clears a half, 8 does not).
REACH_SHARE = SAFE_SHARE = 0.5

_LEARN = f"{LEARNED.text} (margin {LEARN_MARGIN})"
_COLLAPSE = f"no State-Net collapsed: every seed's held-out states vary (total variance > {COLLAPSE:g})"

CLAIM_RULES = {r.id: r for r in (
    ClaimRule("4.setup", "setup", "TurtleBot3 Waffle Pi, camera FOV 60°, 2-D LiDAR 360°; 3 actions; rewards 4.6 and "
              "4.7; priors 4.1–4.4 with weights 3, 15, 15, 15 and L2 3; State-Net updated at episodes 200 and 400; "
              "constant ε", "setup",
              "thesis l. 5720, 5813, 5831-5833, 5845, 5867, 5883, 6065: every prior loss equals its hand-computed "
              "value; pairs obey the Δr / r thresholds without an action condition; rewards 4.6 / 4.7 equal their "
              "formulas; the sensors, actions and weights are the thesis's; ε is constant; the main run's State-Net "
              "was retrained at exactly the configured episodes (point checks: each is one deterministic "
              "computation or the configured record); the profile's departures from the thesis are listed in "
              "ours (ch04_profile.deviations)",
              thesis_lines=(5720, 5813, 5831, 5833, 5845, 5867, 5883, 6065)),
    ClaimRule("4.fig4.5", "result", "camera + LiDAR gives a lower crash ratio and faster convergence than camera only "
              "or LiDAR only (Fig. 4.5)", "fusion: lower crash ratio and faster convergence",
              "thesis l. 5976: over the episodes every run trained (the shorter window), fusion vs camera and fusion "
              "vs LiDAR, each graded on the per-seed values: (a) the crash ratio lower; (b) the episodes until the "
              "50-episode success ratio first reaches 80 % of the best condition's final success ratio (never: "
              "window + 1) fewer; reproduced if all four hold",
              precondition=f"each of the three learners: {_LEARN}", thesis_lines=(5976,)),
    ClaimRule("4.fig4.6", "result", "the new (reward-shaped) priors give a lower crash ratio and lower variance than "
              "the original priors [63] (Fig. 4.6)", "new priors: lower mean crash ratio and variance",
              "thesis l. 6009-6011, over the common window, graded on per-seed values: (a) the crash ratio lower for "
              "the new priors; (b) the variance during training lower: each seed's RMS distance of its 50-episode "
              "crash-ratio curve from its condition's mean curve (the across-seed spread, one value per seed) lower; "
              "reproduced if both hold",
              precondition=f"the new and the original priors: {_LEARN}", thesis_lines=(6009, 6011)),
    ClaimRule("4.fig4.7", "result", "crash ratio vs state dimension: 2 and 3 too small, 100 too large (slower), an "
              "intermediate size best (Fig. 4.7)", "dims 2, 3 too small; 100 too large",
              "thesis l. 6037-6043, on the sweep's seeds over the common window, graded: (a) the crash ratio of n = 2 "
              "and of n = 3 each above that of the best intermediate n (the lowest crash ratio of the sizes run "
              "between 3 and 100; 10 at default); (b) n = 100 slowed down: both its crash ratio higher and its "
              "episodes to the 80 % success threshold more than the best intermediate's; reproduced if all four "
              "hold; sizes not run are untested",
              precondition=f"the best intermediate size: {_LEARN}", thesis_lines=(6037, 6041, 6043)),
    ClaimRule("4.fig4.8", "result", "DQN on the true pose converges fastest; SRL+DQN converges at a similar rate after "
              "the State-Net updates; end-to-end DQN does not converge within 1200 episodes (Fig. 4.8)",
              "true pose fastest; SRL similar after updates; end-to-end not converged in 1200 episodes",
              "thesis l. 6055, 6065-6066, 6070, graded: (a) the true pose needs fewer episodes to reach 80 % of its "
              f"final success ratio than SRL+DQN and than end-to-end; (b) SRL+DQN's final success ratio (last {LAST} "
              f"episodes) is not below the true pose's by more than {SIMILAR}; (c, negative) end-to-end's final "
              "success ratio lies below that 80 % threshold (one seed: its last episodes as trials, Wilson "
              "interval; more seeds: the IQM's interval) — counted only when its positive control holds: a learner "
              "of the same run converges within the window (the true pose learned)",
              precondition=f"DQN on the true pose: {_LEARN}", thesis_lines=(6055, 6065, 6066, 6070)),
    ClaimRule("4.table4.1", "result", "PCA of a 10-D learned state: 4 uncorrelated components in Env-1, 2, 4, 5; 5 in "
              "Env-3 (obstacle on the optimal path) (Table 4.1)",
              {k.replace("ch4_env", "Env-"): v for k, v in THESIS_TABLE_4_1.items()},
              "thesis l. 6099, 6105-6109; components for 95 % of the variance (our rule; the thesis does not define "
              "its count), per seed, graded: (a) Env-3's count above the pooled counts of the other four maps; (b) "
              f"\"consistently\" the same count: each of Env-1, 2, 4, 5 within ±{AGREE} of their pooled median (its "
              "interval inside, so its counts round to that one number); reproduced if all five hold; the absolute "
              "counts are reported, not required",
              precondition=_COLLAPSE, thesis_lines=(6099, 6105, 6109)),
    ClaimRule("4.table4.2", "result", "correlation of principal components with true properties in Env-1: PC1–x "
              "0.86; PC2–y 0.68, PC2–orientation 0.7, PC2–distance 0.8 (Table 4.2)", THESIS_TABLE_4_2,
              "thesis l. 6126-6127, 6134, on |corr| (PC signs are arbitrary), per seed, each graded against the bar "
              f"{STRONG} of a strong correlation: (a) the PC most correlated with x has |corr| with x above it; (b) "
              "another PC carries the distance: the largest |corr| with the distance among the PCs other than x's "
              "lies above it; (c) that distance PC also follows the pose: its |corr| with y or the orientation lies "
              "above it; reproduced if all three hold",
              precondition=_COLLAPSE.replace("no State-Net", "the Env-1 State-Net has not"),
              thesis_lines=(6126, 6127, 6134)),
    ClaimRule("4.fig4.9", "result", "t-SNE: with the distance reward states cluster by distance to the target; with "
              "the orientation reward, by orientation (Fig. 4.9)", "distance reward → distance; orientation reward → "
              "orientation",
              "thesis l. 6166, 6184: in the learned space (not the t-SNE map, which is drawn), the KNN error (k = 20) "
              "of the standardised property per seed, graded: (a) under reward 4.6 the distance's error is below the "
              "heading error's; (b) the heading error's KNN error is lower under reward 4.7 than under 4.6; "
              "reproduced if both hold",
              precondition=_COLLAPSE.replace("no State-Net", "neither Env-1 State-Net (rewards 4.6, 4.7)"),
              thesis_lines=(6166, 6184)),
    ClaimRule("4.fig4.10", "setup", "two-target task: the learned states separate by target (Fig. 4.10)",
              "states separate by target",
              "thesis l. 6208-6214; a construction row: the target's (x, y) enters the State-Net's last layer, so the "
              "states separate by target by construction unless the net learns to ignore that input; checked: a "
              "logistic regression from the learned state to the episode's target, fitted on half of the held-out "
              "states, classifies the other half with accuracy above 0.9 (graded over seeds)",
              precondition=_COLLAPSE.replace("no State-Net", "the two-target State-Net has not"),
              thesis_lines=(6208, 6214)),
    ClaimRule("4.transfer", "result", "policy and representation trained in simulation drive the robot to the target; "
              "with the lights off it searches without crashing and reaches the target once they are back (Fig. 4.11)",
              "10 real-robot runs reach the target; lights off: searching without crashing, then reaching",
              "thesis l. 6228, 6244, 6249: the transfer condition's policy of each seed (the thesis's: the Env-4 "
              "policy; default: fusion's Env-1 policies, a stated departure, so partial at best) run unchanged in the "
              "pybullet twin of its room from jittered starts, the twin runs of every seed whose policy reaches in "
              f"the 2-D world pooled, each share graded on its Wilson interval: lights on, the share reaching the "
              f"target above {REACH_SHARE}; lights off for 4 s then on, the share not crashing while dark above "
              f"{SAFE_SHARE} and the share reaching above {REACH_SHARE}; reproduced if all three hold",
              precondition=f"a seed's policy reaches the target in a share above {REACH_SHARE} of the same runs in the "
                           "2-D world it was trained in (Wilson interval; only such seeds are transferred: a policy "
                           "that does not reach has nothing to transfer)",
              thesis_lines=(6228, 6244, 6249)),
)}


# ----------------------------------------------------------------------------- shared pieces
def learned_check(rl: Any, rnd: Any, cond: str, seeds: Any, n: int | None = None,
                  map_name: str = "ch4_env1") -> Check:
    """:data:`LEARNED` for ``cond``: its per-seed final success (the last :data:`LAST` episodes of its first ``n``,
    the window its comparisons use; of every episode when ``n`` is None) against the random policy's per-seed
    success."""
    where = f"last {LAST} episodes" + (f" of the first {n}" if n is not None else "")
    return LEARNED.check(f"learned.{cond}", final_success(rl, cond, seeds, n), rnd.per_seed(map_name, "success_ratio"),
                         label=f"{cond} success ratio, {where}")


def varies_check(rep: Any, cond: str, seeds: Any) -> Check:
    """The State-Nets of ``cond`` did not collapse: the smallest total variance of their held-out states."""
    v = min(rep.metrics(UnitKey(cond, s))["total_variance"] for s in seeds)
    return point_check(f"varies.{cond}", f"{cond}: smallest total variance of the held-out states {v:.3g} > "
                       f"{COLLAPSE:g}", v > COLLAPSE,
                       "one number (the smallest over seeds) computed from the stored held-out states")


def within_check(key: str, text: str, values: Any, centre: float, tol: float) -> Check:
    """The claim "the IQM over runs lies within ``centre`` ± ``tol``": both bars graded as threshold checks, the
    binding one (the worse outcome, then the smaller margin) kept."""
    lo = threshold_check(key, text, values, centre - tol, "above")
    hi = threshold_check(key, text, values, centre + tol, "below")
    rank = {"fails": 0, "undetermined": 1, "holds": 2}
    bind = min((lo, hi), key=lambda c: (rank[c.outcome], c.estimate if c.estimate is not None else 0.0))
    return replace(bind, method=f"within {centre:g} ± {tol:g} (the binding bar): {bind.method}")


def _mean(x: Any) -> float:
    return float(np.mean(x))


def _short(cond: str) -> str:
    return cond.removeprefix("srl_")


# ----------------------------------------------------------------------------- the judges
def judge_setup(inp: ClaimInputs) -> Claim:
    rl, prof = inp.rl, inp.prof
    checks = setup_checks(rl, prof)
    return CLAIM_RULES["4.setup"].judge({"checks": {c.key: c.outcome for c in checks},
                                         "deviations": list(deviations(prof))}, checks,
                                        "priorlib/experiments/ch04_claims.py (setup_checks)", prof.name, prof.seeds)


def judge_fig4_5(inp: ClaimInputs) -> Claim:
    rule, rl, rnd, prof = CLAIM_RULES["4.fig4.5"], inp.rl, inp.rnd, inp.prof
    evidence, seeds = inp.evidence["fig4.5"], prof.seeds
    conds = [c for c in ("srl_fusion", "srl_camera", "srl_lidar") if c in prof.conditions]
    if len(conds) == 1:
        return rule.judge("not run", [], evidence, prof.name, seeds,
                          not_run="neither single-sensor condition (srl_camera, srl_lidar) ran at this profile")
    untested = [f"{c} not run" for c in ("srl_camera", "srl_lidar") if c not in conds]
    n = _common(prof, conds)
    fin = {c: final_success(rl, c, seeds, n) for c in conds}
    thr = THRESHOLD_SHARE * max(_mean(v) for v in fin.values())
    crash = {c: crash_ratios(rl, c, seeds, n) for c in conds}
    speed = {c: np.array([episodes_to(_outcomes(rl, c, s, n), thr) for s in seeds], float) for c in conds}
    checks = []
    for c in conds[1:]:
        checks.append(compare_check(f"crash.fusion_lt_{_short(c)}", f"crash ratio over the first {n} episodes: "
                                    f"fusion {_mean(crash['srl_fusion']):.3f} < {c} {_mean(crash[c]):.3f} (mean "
                                    f"over {len(seeds)} seeds)", crash["srl_fusion"], crash[c], better="lower"))
        checks.append(compare_check(f"speed.fusion_lt_{_short(c)}", f"episodes to {thr:.3f} success: fusion "
                                    f"{_mean(speed['srl_fusion']):.0f} < {c} {_mean(speed[c]):.0f}",
                                    speed["srl_fusion"], speed[c], better="lower"))
    ours = {"window_episodes": n, "threshold": round(thr, 3),
            "crash_ratio (mean over seeds)": {c: round(_mean(v), 3) for c, v in crash.items()},
            "episodes_to_threshold (mean over seeds)": {c: round(_mean(v), 1) for c, v in speed.items()},
            f"success, last {LAST} of the window (mean over seeds)": {c: round(_mean(v), 3) for c, v in fin.items()},
            "per seed": {c: {"crash": crash[c].round(3).tolist(), "episodes": speed[c].tolist(),
                             "final_success": fin[c].round(3).tolist()} for c in conds}}
    return rule.judge(ours, checks, evidence, prof.name, seeds, untested=untested,
                      preconditions=[learned_check(rl, rnd, c, seeds, n) for c in conds])


def crash_spread(rl: Any, cond: str, seeds: Any, n: int) -> np.ndarray:
    """Per seed, the RMS distance of its 50-episode crash-ratio curve (first ``n`` episodes) from the mean curve of
    ``cond`` over ``seeds``: the across-seed spread during training, one value per seed."""
    curves = np.array([windowed(_outcomes(rl, cond, s, n), "crashed") for s in seeds])
    return np.sqrt(np.mean((curves - curves.mean(axis=0)) ** 2, axis=1))


def judge_fig4_6(inp: ClaimInputs) -> Claim:
    rule, rl, rnd, prof = CLAIM_RULES["4.fig4.6"], inp.rl, inp.rnd, inp.prof
    evidence, seeds = inp.evidence["fig4.6"], prof.seeds
    if "srl_original" not in prof.conditions:
        return rule.judge("not run", [], evidence, prof.name, seeds,
                          not_run="the original priors (srl_original) did not run at this profile")
    conds = ("srl_fusion", "srl_original")
    n = _common(prof, conds)
    crash = {c: crash_ratios(rl, c, seeds, n) for c in conds}
    spread = {c: crash_spread(rl, c, seeds, n) for c in conds}
    std = {c: float(np.mean(np.std([windowed(_outcomes(rl, c, s, n), "crashed") for s in seeds], axis=0)))
           for c in conds}
    checks = [compare_check("crash.new_lt_original", f"crash ratio over the first {n} episodes: new "
                            f"{_mean(crash['srl_fusion']):.3f} < original {_mean(crash['srl_original']):.3f}",
                            crash["srl_fusion"], crash["srl_original"], better="lower"),
              compare_check("variance.new_lt_original", f"RMS distance of a seed's windowed crash ratio from its "
                            f"condition's mean curve: new {_mean(spread['srl_fusion']):.3f} < original "
                            f"{_mean(spread['srl_original']):.3f}", spread["srl_fusion"], spread["srl_original"],
                            better="lower")]
    ours = {"window_episodes": n, "crash_ratio (mean over seeds)": {c: round(_mean(v), 3) for c, v in crash.items()},
            "windowed crash-ratio std across seeds": {c: round(v, 4) for c, v in std.items()},
            "per seed crash ratio": {c: v.round(3).tolist() for c, v in crash.items()},
            "per seed RMS distance from the mean curve": {c: v.round(3).tolist() for c, v in spread.items()}}
    return rule.judge(ours, checks, evidence, prof.name, seeds,
                      preconditions=[learned_check(rl, rnd, c, seeds, n) for c in conds])


def judge_fig4_7(inp: ClaimInputs) -> Claim:
    rule, rl, rnd, prof = CLAIM_RULES["4.fig4.7"], inp.rl, inp.rnd, inp.prof
    evidence, dims, seeds = inp.evidence["fig4.7"], _dims(prof), dim_seeds(prof)
    untested = [f"n={d} not run" for d in (2, 3, 100) if d not in dims]
    inter = {d: c for d, c in dims.items() if 3 < d < 100}
    if len(untested) == 3:
        return rule.judge("not run", [], evidence, prof.name, seeds,
                          not_run=f"none of the state sizes 2, 3, 100 ran at this profile: {FIG4_7_BUDGET}")
    n = _common(prof, dims.values())
    crash = {d: crash_ratios(rl, c, seeds, n) for d, c in dims.items()}
    fin = {d: final_success(rl, c, seeds, n) for d, c in dims.items()}
    best = min(inter, key=lambda d: _mean(crash[d]))
    thr = THRESHOLD_SHARE * max(_mean(v) for v in fin.values())
    speed = {d: np.array([episodes_to(_outcomes(rl, c, s, n), thr) for s in seeds], float) for d, c in dims.items()}
    checks = []
    for d in (2, 3, 100):
        if d in dims:
            checks.append(compare_check(f"crash.dim{d}_gt_best", f"crash ratio over the first {n} episodes: n={d} "
                                        f"{_mean(crash[d]):.3f} > best intermediate n={best} "
                                        f"{_mean(crash[best]):.3f}", crash[d], crash[best], better="higher"))
    if 100 in dims:
        checks.append(compare_check("speed.dim100_gt_best", f"episodes to {thr:.3f} success: n=100 "
                                    f"{_mean(speed[100]):.1f} > n={best} {_mean(speed[best]):.1f}", speed[100],
                                    speed[best], better="higher"))
    ours = {"window_episodes": n, "best_intermediate": best, "seeds": list(seeds), "threshold": round(thr, 3),
            "crash_ratio (mean over seeds)": {str(d): round(_mean(v), 3) for d, v in crash.items()},
            "episodes_to_threshold (mean over seeds)": {str(d): round(_mean(v), 1) for d, v in speed.items()},
            "final_success (mean over seeds)": {str(d): round(_mean(v), 3) for d, v in fin.items()},
            "per seed crash ratio": {str(d): v.round(3).tolist() for d, v in crash.items()}}
    return rule.judge(ours, checks, evidence, prof.name, seeds, untested=untested,
                      preconditions=[learned_check(rl, rnd, inter[best], seeds, n)])


def judge_fig4_8(inp: ClaimInputs) -> Claim:
    rule, rl, rnd, prof = CLAIM_RULES["4.fig4.8"], inp.rl, inp.rnd, inp.prof
    evidence, seeds = inp.evidence["fig4.8"], prof.seeds
    if "true_pose" not in prof.conditions:
        return rule.judge("not run", [], evidence, prof.name, seeds,
                          not_run="DQN on the true pose (the reference of every part) did not run at this profile")
    conds = [c for c in ("true_pose", "srl_fusion", "end_to_end") if c in prof.conditions]
    fin = {c: final_success(rl, c, prof.seeds_of(c)) for c in conds}
    thr = THRESHOLD_SHARE * _mean(fin["true_pose"])
    speed = {c: np.array([episodes_to(_outcomes(rl, c, s), thr) for s in prof.seeds_of(c)], float) for c in conds}
    pose = learned_check(rl, rnd, "true_pose", prof.seeds_of("true_pose"))
    checks, negative = [], []
    for c in conds[1:]:
        checks.append(compare_check(f"speed.pose_lt_{_short(c)}", f"episodes to {thr:.3f} success: true pose "
                                    f"{_mean(speed['true_pose']):.1f} < {c} {_mean(speed[c]):.1f} (over "
                                    f"{len(speed['true_pose'])} and {len(speed[c])} seeds)", speed["true_pose"],
                                    speed[c], better="lower"))
    if "srl_fusion" in conds:
        checks.append(compare_check("final.srl_near_pose", f"final success: SRL+DQN {_mean(fin['srl_fusion']):.3f} "
                                    f">= true pose {_mean(fin['true_pose']):.3f} - {SIMILAR}", fin["srl_fusion"],
                                    fin["true_pose"], better="higher", margin=-SIMILAR))
    if "end_to_end" in conds:
        e2e = fin["end_to_end"]
        text = f"end-to-end final success {_mean(e2e):.3f} below the convergence threshold {thr:.3f}"
        if len(e2e) == 1:
            o = _outcomes(rl, "end_to_end", prof.seeds_of("end_to_end")[0])[-LAST:]
            k = int(outcome_mask(o, "reached").sum())
            negative.append(count_check("negative.end_to_end_not_converged", text + f" ({k} of {len(o)} of its last "
                                        "episodes reached; one seed)", k, len(o), thr, "below", unit="episodes"))
        else:
            negative.append(threshold_check("negative.end_to_end_not_converged", text, e2e, thr, "below"))
    untested = [f"{c} not run" for c in ("srl_fusion", "end_to_end") if c not in conds]
    ours = {"threshold": round(thr, 3), "final_success per seed": {c: v.round(3).tolist() for c, v in fin.items()},
            "final_success (mean over seeds)": {c: round(_mean(v), 3) for c, v in fin.items()},
            "episodes_to_threshold per seed": {c: v.tolist() for c, v in speed.items()},
            "episodes": {c: prof.episodes_of(c) for c in conds},
            "end_to_end seeds": list(prof.seeds_of("end_to_end"))}
    return rule.judge(ours, checks, evidence, prof.name, seeds, preconditions=[pose], negative=negative,
                      controls=[pose], untested=untested)


def judge_table4_1(inp: ClaimInputs) -> Claim:
    rule, rep, prof = CLAIM_RULES["4.table4.1"], inp.rep, inp.prof
    per = {m: [rep.metrics(UnitKey(condition("pca", m), s))["uncorrelated_components"] for s in prof.seeds]
           for m in ANALYSIS_MAPS}
    rest = [m for m in ANALYSIS_MAPS if m != "ch4_env3"]
    pooled = [c for m in rest for c in per[m]]
    centre = float(np.median(pooled))
    name = lambda m: m.replace("ch4_env", "Env-")  # noqa: E731
    checks = [compare_check("count.env3_gt_others", f"components: Env-3 {_mean(per['ch4_env3']):.2f} > the other "
                            f"four {_mean(pooled):.2f} (mean over seeds)", per["ch4_env3"], pooled, better="higher")]
    checks += [within_check(f"count.consistent.{m.removeprefix('ch4_')}", f"{name(m)}: components {per[m]} within "
                            f"{centre:g} ± {AGREE}", per[m], centre, AGREE) for m in rest]
    ours = {"components (median over seeds)": {name(m): int(np.median(v)) for m, v in per.items()},
            "components (mean over seeds)": {name(m): round(_mean(v), 2) for m, v in per.items()},
            "common count of Env-1, 2, 4, 5 (median)": centre, "per seed": per}
    return rule.judge(ours, checks, inp.evidence["table4.1"], prof.name, prof.seeds,
                      preconditions=[varies_check(rep, condition("pca", m), prof.seeds) for m in ANALYSIS_MAPS])


def pattern_strengths(table: dict[str, dict[str, float]]) -> dict[str, Any]:
    """Table 4.2's pattern on |corr| of one seed: the PC most correlated with x and its |corr|; the PC, among the
    others, most correlated with the distance and its |corr|; that PC's larger |corr| with y or the orientation."""
    pcs = list(table)
    px = max(pcs, key=lambda p: abs(table[p]["x"]))
    pd = max((p for p in pcs if p != px), key=lambda p: abs(table[p]["distance"]))
    return {"x_pc": px, "x": abs(table[px]["x"]), "distance_pc": pd, "distance": abs(table[pd]["distance"]),
            "pose": max(abs(table[pd]["y"]), abs(table[pd]["orientation"]))}


def pattern_holds(table: dict[str, dict[str, float]]) -> bool:
    """The old (rules version 1) reading of Table 4.2, reported beside the graded one: x and distance peak on
    different PCs, and the distance PC also follows y or the orientation (|corr| >= 0.5)."""
    pcs = list(table)
    best_x = max(pcs, key=lambda p: abs(table[p]["x"]))
    best_d = max(pcs, key=lambda p: abs(table[p]["distance"]))
    return best_x != best_d and max(abs(table[best_d]["y"]), abs(table[best_d]["orientation"])) >= STRONG


def judge_table4_2(inp: ClaimInputs) -> Claim:
    rule, rep, prof = CLAIM_RULES["4.table4.2"], inp.rep, inp.prof
    tables = {s: table_4_2(rep, s) for s in prof.seeds}
    st = {s: pattern_strengths(t) for s, t in tables.items()}
    vals = {k: [st[s][k] for s in prof.seeds] for k in ("x", "distance", "pose")}
    words = {"x": "the x PC's |corr| with x", "distance": "the distance PC's (not x's) |corr| with the distance",
             "pose": "that distance PC's |corr| with y or the orientation"}
    checks = [threshold_check(f"corr.{k}", f"{words[k]}: {_mean(v):.2f} (per seed {[round(x, 2) for x in v]}) > "
                              f"{STRONG}", v, STRONG, "above") for k, v in vals.items()]
    ours = {"seed tables": {str(s): t for s, t in tables.items()},
            "pattern per seed": {str(s): {k: (round(v, 2) if isinstance(v, float) else v) for k, v in st[s].items()}
                                 for s in prof.seeds},
            "rules version 1 pattern per seed": [pattern_holds(t) for t in tables.values()]}
    return rule.judge(ours, checks, inp.evidence["table4.2"], prof.name, prof.seeds,
                      preconditions=[varies_check(rep, condition("pca", "ch4_env1"), prof.seeds)])


def judge_fig4_9(inp: ClaimInputs) -> Claim:
    rule, rep, prof = CLAIM_RULES["4.fig4.9"], inp.rep, inp.prof
    r46, r47 = condition("pca", "ch4_env1"), condition("orientation", "ch4_env1")
    k = lambda c, m: np.asarray(rep.per_seed(c, m, prof.seeds), float)  # noqa: E731
    d46, o46, d47, o47 = k(r46, "knn_distance"), k(r46, "knn_orientation"), k(r47, "knn_distance"), \
        k(r47, "knn_orientation")
    checks = [compare_check("knn.r46_distance_lt_heading", f"reward 4.6: distance KNN error {_mean(d46):.3f} < the "
                            f"heading error's {_mean(o46):.3f}", d46, o46, better="lower"),
              compare_check("knn.heading_r47_lt_r46", f"heading-error KNN error under reward 4.7 {_mean(o47):.3f} < "
                            f"under 4.6 {_mean(o46):.3f}", o47, o46, better="lower")]
    ours = {"knn (k=20, standardised) under reward 4.6": {"distance": round(_mean(d46), 4),
                                                           "orientation": round(_mean(o46), 4)},
            "knn under reward 4.7": {"distance": round(_mean(d47), 4), "orientation": round(_mean(o47), 4)},
            "per seed": {"4.6": {"distance": d46.round(4).tolist(), "orientation": o46.round(4).tolist()},
                         "4.7": {"distance": d47.round(4).tolist(), "orientation": o47.round(4).tolist()}}}
    return rule.judge(ours, checks, inp.evidence["fig4.9"], prof.name, prof.seeds,
                      preconditions=[varies_check(rep, r46, prof.seeds), varies_check(rep, r47, prof.seeds)])


def judge_fig4_10(inp: ClaimInputs) -> Claim:
    rule, rep, prof = CLAIM_RULES["4.fig4.10"], inp.rep, inp.prof
    cond = condition("two_targets", "ch4_env1")
    acc = rep.per_seed(cond, "target_accuracy", prof.seeds)
    known = [a for a in acc if a is not None]
    text = f"held-out target accuracy per seed {acc} > 0.9"
    check = threshold_check("separation.target_accuracy", text, known, 0.9, "above") if known else \
        Check("separation.target_accuracy", text, "undetermined", "no seed's held-out half holds both targets")
    return rule.judge({"target_accuracy per seed": acc}, [check], inp.evidence["fig4.10"], prof.name, prof.seeds,
                      preconditions=[varies_check(rep, cond, prof.seeds)])


def judge_transfer(inp: ClaimInputs) -> Claim:
    from priorlib.experiments.ch04 import transfer_map, transfer_seeds
    from priorlib.experiments.ch04_profile import transfer_deviation

    rule, rl, prof = CLAIM_RULES["4.transfer"], inp.rl, inp.prof
    evidence = inp.evidence["fig4.11"]
    seeds = transfer_seeds(prof)
    if not seeds:
        return rule.judge("not run", [], evidence, prof.name, [],
                          not_run=f"not run at this profile: {TRANSFER_BUDGET}")
    m = {s: rl.metrics(UnitKey(prof.transfer_from, s)) for s in seeds}
    flat = {s: m[s]["transfer_2d"]["lights_on"] for s in seeds}
    per_seed = {s: count_check(f"transfer.flat_lights_on_reach.seed{s}", f"seed {s}, 2-D world, lights on: "
                               f"{flat[s]['reached']} of {flat[s]['runs']} runs reach", flat[s]["reached"],
                               flat[s]["runs"], REACH_SHARE) for s in seeds}
    passed = [s for s in seeds if per_seed[s].outcome == "holds"]
    best = max(seeds, key=lambda s: (per_seed[s].outcome == "holds", flat[s]["reached"]))
    others = ", ".join(f"seed {s} {per_seed[s].outcome}" for s in seeds)
    pre = replace(per_seed[best], key="transfer.flat_lights_on_reach",
                  text=f"a policy reaches in the 2-D world it trained in (lights on): deciding {per_seed[best].text}; "
                       f"every seed: {others}")

    def pooled(mode: str, what: str) -> tuple[int, int]:
        rs = [m[s]["transfer_pybullet"][mode] for s in passed]
        return sum(r[what] for r in rs), sum(r["runs"] for r in rs)

    checks = []
    if passed:
        on, n_on = pooled("lights_on", "reached")
        dark, n_off = pooled("lights_off_on", "crashed_in_dark")
        off, _ = pooled("lights_off_on", "reached")
        who = f"seed{'s' if len(passed) > 1 else ''} {', '.join(map(str, passed))}"
        checks = [count_check("transfer.twin_lights_on_reach", f"twin, lights on ({who}): {on} of {n_on} runs reach",
                              on, n_on, REACH_SHARE),
                  count_check("transfer.twin_dark_no_crash", f"twin, lights off then on ({who}): {n_off - dark} of "
                              f"{n_off} runs do not crash in the dark", n_off - dark, n_off, SAFE_SHARE),
                  count_check("transfer.twin_lights_off_on_reach", f"twin, lights off then on ({who}): {off} of "
                              f"{n_off} runs reach", off, n_off, REACH_SHARE)]
    ours = {"map": transfer_map(prof), "condition": prof.transfer_from, "seeds judged": passed,
            "per seed": {s: {"2-D world": m[s]["transfer_2d"], "pybullet twin": m[s]["transfer_pybullet"],
                             "training final success": m[s]["final_success_ratio"]} for s in seeds},
            "incentives (Eq. 4.6)": reward_incentives(prof, transfer_map(prof))}
    untested = [transfer_deviation(prof)] if prof.transfer_from != "transfer_env4" else None
    return rule.judge(ours, checks, evidence, prof.name, list(seeds), preconditions=[pre], untested=untested)


# ----------------------------------------------------------------------------- 4.setup
def setup_checks(rl: Any, prof: Ch04Profile) -> list[Check]:
    """The 4.setup row: losses on a hand-computed batch, pair rules, rewards, sensors, weights, ε, update episodes,
    each a point check of one deterministic computation (or of the configured record)."""
    import torch as th

    from priorlib.envs.task import ACTION_SETS, NavConfig
    from priorlib.rewards.navigation import RewardInputs, make_reward
    from priorlib.srl import losses as L

    s = th.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0]])
    s2 = th.tensor([[0.0, 1.0], [1.0, 2.0], [0.0, 2.0]])
    rng = np.random.default_rng(0)
    similar = th.as_tensor(L.threshold_pairs(np.array([0.0, 0.01, 1.0]), 50, rng, 0.05, similar=True))
    differ = th.as_tensor(L.threshold_pairs(np.array([0.0, 0.1, 1.0]), 50, rng, 0.5, similar=False))
    caus = {(0, 2): np.exp(-4), (2, 0): np.exp(-4), (1, 2): np.exp(-5), (2, 1): np.exp(-5)}
    v = rng.normal(0, 0.1, 300)
    srl = srl_config(CONDITION_SPECS["srl_fusion"], 1, 0)        # the thresholds the State-Net trains with
    tol, gap = srl.reward_change_tolerance, srl.causality_threshold
    p_sim, p_dif = L.threshold_pairs(v, 200, rng, tol), L.threshold_pairs(v * 10, 200, rng, gap, similar=False)
    cfg = NavConfig.from_kwargs(**task_kwargs(prof))
    f = np.array([False])
    inp = RewardInputs(d=np.array([2.0]), d_prev=np.array([2.1]), heading=np.array([0.5]),
                       min_range=np.array([np.inf]), reached=f, crashed=f, timeout=f)
    r46 = make_reward(REWARD_DISTANCE).shaping(inp)[0]
    r47 = make_reward(REWARD_ORIENTATION).shaping(inp)[0]
    dqn = dqn_config(prof, CONDITION_SPECS["srl_fusion"])
    updates = [[u["episode"] for u in rl.metrics(UnitKey("srl_fusion", sd))["srl_updates"] if not u.get("skipped")]
               for sd in prof.seeds]
    calc, conf = "a hand-computed value on a fixed batch", "the configuration, read back"
    rows = (
        ("loss.temporal_coherence", "temporal coherence (4.1) = 5/3",
         np.isclose(float(L.temporal_coherence(s, s2)), 5 / 3), calc),
        ("loss.proportionality", "reward proportionality (4.2) on the Δr-similar pair = 1",
         np.isclose(float(L.proportionality(s, s2, similar)), 1.0), calc),
        ("loss.causality", "causality (4.3) over r-different pairs = mean of e^-4 / e^-5",
         np.isclose(float(L.causality(s, differ)), np.mean([caus[tuple(p)] for p in differ.tolist()])), calc),
        ("loss.repeatability", "reward repeatability (4.4) = e^-1",
         np.isclose(float(L.repeatability(s, s2, similar)), np.exp(-1)), calc),
        ("pairs.thresholds", f"the State-Net's pairs obey |Δr_t1 − Δr_t2| < {tol:g} and |r_t1 − r_t2| > {gap:g} (our "
         "thresholds: Eqs 4.2-4.4 give none)",
         len(p_sim) > 0 and len(p_dif) > 0 and (np.abs(v[p_sim[:, 0]] - v[p_sim[:, 1]]) < tol).all()
         and (np.abs(10 * v[p_dif[:, 0]] - 10 * v[p_dif[:, 1]]) > gap).all(),
         "every pair drawn from a fixed sample, at the thresholds the training configuration reads"),
        ("pairs.no_action_condition", "reward pairs need no equal action (3 different actions still pair)",
         len(similar) > 0, calc),
        ("reward.eq4_6", "reward 4.6 = 1 − e^(0.18 d)", np.isclose(r46, 1 - np.exp(0.18 * 2.0)), calc),
        ("reward.eq4_7", "reward 4.7 = 1 − e^(0.5 θ)", np.isclose(r47, 1 - np.exp(0.5 * 0.5)), calc),
        ("robot.sensors", "camera FOV 60°, LiDAR 360°, TurtleBot3 Waffle Pi",
         cfg.camera_fov_deg == 60 and cfg.lidar_fov_deg == 360 and cfg.robot == "turtlebot3_waffle_pi", conf),
        ("robot.actions", "3 actions: forward, turn left, turn right",
         ACTION_SETS[cfg.actions].tolist() == [[1, 0], [0, 1], [0, -1]], conf),
        ("priors.weights", "weights 3, 15, 15, 15 and L2 3 (x 1e-3)",
         NEW_PRIORS == {"temporal": 3.0, "proportionality": 15.0, "causality": 15.0, "repeatability": 15.0}
         and L2 == 3e-3, conf),
        ("dqn.epsilon_constant", "ε constant (0.1 from the first step to the last)",
         dqn.extra.get("exploration_initial_eps") == dqn.exploration_final_eps == 0.1, conf),
        ("srl.update_episodes", f"State-Net retrained at episodes {list(prof.srl_update_episodes)} on every seed",
         all(u == list(prof.srl_update_episodes) for u in updates), "the update episodes the runs recorded"),
    )
    return [point_check(key, text, bool(ok), why) for key, text, ok, why in rows]


#: Each claim's judge, in CLAIM_RULES order.
JUDGES = {"4.setup": judge_setup, "4.fig4.5": judge_fig4_5, "4.fig4.6": judge_fig4_6, "4.fig4.7": judge_fig4_7,
          "4.fig4.8": judge_fig4_8, "4.table4.1": judge_table4_1, "4.table4.2": judge_table4_2,
          "4.fig4.9": judge_fig4_9, "4.fig4.10": judge_fig4_10, "4.transfer": judge_transfer}
