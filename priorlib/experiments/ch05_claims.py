"""Chapter 5's claims: its rows of ``claims.md`` as rules, each judged on graded checks of the run's records.

Rules version 2 (issue 31) was written after the published default run's results were seen: every result row is
marked post hoc until a run on fresh seeds confirms it. What changed against version 1: every ordering is a graded
comparison of per-seed values (:func:`priorlib.report.checks.compare_check`) instead of a comparison of means; the
"learned" precondition is one declared rule (:data:`LEARNED`) over every compared learner; Fig. 5.7 reads ``not_run``
where its maps did not run; the transfer also judges the crashes under each disturbance; the untested parts come from
the chapter's declared departures (:func:`priorlib.experiments.ch05_profile.deviations`).

Rules version 3 (issue 34) was committed before the confirmation run on fresh seeds (Table 5.1: 100-104; Fig. 5.6:
100-102), so none of its rows is post hoc. What changed against version 2: Fig. 5.6 is judged on the greedy test
over the map's fixed (start, target) pairs, per seed (version 2: the final training success, which counts
exploration noise); Fig. 5.7 pools the attempts of every RL seed's policy in a map and is judged in every map that has
a sequence (Env-1 at default, a stated departure: the thesis's Env-2 and Env-3 are then untested parts); the
setup row checks the kernels' action scale (the public code's, :data:`priorlib.experiments.ch05.KERNEL_ACTION_SCALE`).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import torch as th

from priorlib.experiments.ch05 import (EXTRAS, KERNEL_ACTION_SCALE, PROFILES, REWARD, SEQUENCE_ATTEMPTS,
                                       STATE_DIM, TABLE_METRICS, THESIS_SEQUENCE_MAPS,
                                       TASK, THESIS_TABLE_5_1, Ch05Profile, ddpg_config, per_seed,
                                       seeds_on, sequence_maps, srl_config)
from priorlib.experiments.ch05_profile import deviations_for
from priorlib.experiments.contract import ClaimInputs
from priorlib.report.checks import Check, LearnedRule, compare_check, count_check, point_check
from priorlib.report.claims import Claim, ClaimRule
from priorlib.report.store import UnitKey, condition

RULES_VERSION = 3
COLLAPSE = 1e-8         # a representation "collapsed" when its held-out states vary less than this (total variance)
LEARN_MARGIN = 0.2      # an agent "learned" when its greedy test success beats the random policy's by this
CLOSE_TO_POSE = 0.1     # "close to the true pose": ours' final success at most this below the true-pose agent's
TRANSFER_RATIO = 0.7    # a disturbance keeps at least this share of the nominal success (and the twin of the 2-D's)
CRASH_TOLERANCE = 0.2   # a disturbance adds at most this share of crashed episodes to the nominal's: the smallest
#                         round bar a crash-free run of 20 episodes clears (the Wilson upper bound of 0 of 20 is 0.16)
SEQUENCE_BAR = 0.5      # Fig. 5.7: the whole sequence completed in more than half the attempts

#: The "learned" precondition of every learning claim of the chapter, declared once.
LEARNED = LearnedRule(LEARN_MARGIN, "greedy test success on the map's fixed (start, target) pairs",
                      seeds="every seed of the compared policy; one seed: the Wilson interval of its test pairs "
                            "against the random policy's share + the margin",
                      baseline="the random policy on the same pairs (its episodes pooled over seeds)")
_DETERMINISTIC = "a deterministic computation: the loss on a hand-computed batch"
_CONFIG = "a deterministic computation: a configuration value of the chapter's code"

CLAIM_RULES = {r.id: r for r in (
    ClaimRule("5.setup", "setup", "camera 32x24x3, LiDAR 40 points / 360°; reward 5.6; priors 5.1–5.4 with weights 1, "
              "1, 1, 2 and L2 1; state dimension 5; SRL 20 epochs on random trajectories (AE: 20-D, 200 epochs); RL "
              "state [learned state, target (x, y), previous action]; actor / critic 3 × 512", "setup",
              "thesis l. 6739 (weights 1, 1, 1, 2, 1), l. 6766 (state dimension five), l. 6774 (three hidden layers of "
              "512), l. 6794 (32 × 24 × 3 camera, 40-point LiDAR), l. 6820 (reward 5.6), l. 6874–6878 (20 epochs; AE "
              "20-D, 200 epochs), l. 6886–6888 (the RL state): every prior loss equals its hand-computed value and "
              "every setting is the thesis's (point checks: deterministic computations); the profile's departures "
              "(ch05_profile.deviations: networks, epochs, DDPG settings) are untested parts: partial",
              thesis_lines=(6739, 6766, 6774, 6794, 6820, 6874, 6876, 6878, 6886, 6888)),
    ClaimRule("5.table5.1", "result", "Env-1: ours has the highest mean GTC and the lowest mean LRE, and the third "
              "best KNN (Table 5.1)", {m: dict(zip(("GTC", "KNN", "LRE"), v)) for m, v in THESIS_TABLE_5_1.items()},
              "thesis l. 6931–6933 ('our approach achieves the highest mean GTC and LRE compared to other methods', "
              "LRE an error, so the lowest): on the held-out states against the true (x, y), per seed, two graded "
              "checks, (a) ours' GTC above every baseline run's ([63] adapted, [12], AE) and (b) ours' LRE below "
              "every baseline's, each failing when one baseline is separated against ours and holding when every "
              "baseline is separated (interval of the IQM difference); reproduced if both hold, partial if one holds "
              "and one fails; the third-best KNN is reported, not judged; [83] not run (untested)",
              precondition="every representation varies on the held-out data on every seed (smallest total variance "
                           f"> {COLLAPSE:g}; a collapsed state scores nothing)",
              thesis_lines=(6931, 6933)),
    ClaimRule("5.fig5.6", "result", "success ratio over training in Env-1..3: ours above all baselines, close to (or "
              "above) the true-pose agent (Fig. 5.6)", "ours above every baseline; about the true pose",
              "thesis l. 6986–6992 ('the agent trained with the proposed method ... outperforms the other baselines') "
              "and footnote l. 7020–7023 (learned states 'may achieve performance slightly superior to the ground "
              "truth'): per map run, on each seed's greedy test success over the map's fixed (start, target) pairs "
              "(the policy without exploration noise), two graded checks, (a) ours above every learned-state baseline ([63] adapted, [12], AE; failing when one "
              "is separated above ours, holding when every one is separated below) and (b) ours not more than "
              f"{CLOSE_TO_POSE} below the true-pose agent; reproduced if all hold, partial if some hold and some fail; "
              "maps and agents not run are untested parts",
              precondition="every compared agent (each learned state and the true pose) learned each map: " + LEARNED.text,
              thesis_lines=(6986, 6988, 6990, 6992, 7020, 7021, 7022, 7023)),
    ClaimRule("5.fig5.7", "result", "the trained agent reaches a labelled sequence of targets in Env-2 and Env-3 "
              "without collisions (Fig. 5.7)", "every target of the sequence reached, no collision",
              "thesis l. 6996–7002 ('the agent can successfully reach a sequence of different targets without "
              "collision'): ours' policy of every RL seed trained in a map follows that map's fixed sequence from "
              f"{SEQUENCE_ATTEMPTS} seeded starts each (no reset of the robot between targets; a crash ends the "
              f"attempt); per map a count check on the attempts pooled over seeds, the share that reach every target "
              f"above {SEQUENCE_BAR} (Wilson interval); reproduced if it holds in Env-2 and Env-3; a map of ours "
              "(Env-1 at default) is judged the same, the thesis's maps not run being untested parts (partial at "
              "best); not_run where no sequence map was trained",
              precondition="the map's sequence policies learned the map: " + LEARNED.text,
              thesis_lines=(6996, 6998, 7000, 7002)),
    ClaimRule("5.transfer", "result", "transfer to the 'real' robot works with lighting changes and a suddenly "
              "appearing moving obstacle", "robust transfer (video only)",
              "thesis l. 7006–7018 and 7034–7036 (trained in simulation, transferred 'without further retraining', "
              "robust 'against visual and depth distractors, such as lighting changes and a suddenly appearing moving "
              "object on the robot's path'): ours' transfer policy in the pybullet twin, fixed pairs per mode "
              "(nominal; lights dimmed to 0.3 mid-episode and back; a box appearing across the path), count checks "
              "on the Wilson interval: (a) the twin's nominal success above "
              f"{TRANSFER_RATIO} × the 2-D world's; per disturbance (b) its success above {TRANSFER_RATIO} × the "
              f"twin's nominal and (c) its crash share below the nominal's + {CRASH_TOLERANCE} (the bars taken as "
              "exact); reproduced if all hold, partial if some hold and some fail (and at best partial when the "
              "profile's policy trains in another room than Env-4)",
              precondition="the transferred policy learned its room (2-D world): " + LEARNED.text,
              thesis_lines=(7006, 7008, 7010, 7012, 7018, 7034, 7036)),
)}


# ---- a claim about every baseline at once ------------------------------------------------------------------
def every_baseline(key: str, what: str, checks: list[Check]) -> Check:
    """One check of "ours beats every baseline" from its per-baseline comparisons: ``fails`` if one fails, ``holds``
    if all hold, else ``undetermined``; the deciding comparison's numbers (a failed one; else the undetermined one
    that needs the most seeds; else the closest held one), its text after ``what``."""
    failed = [c for c in checks if c.outcome == "fails"]
    open_ = [c for c in checks if c.outcome == "undetermined"]
    if failed:
        c = min(failed, key=lambda c: c.high if c.high is not None else 0.0)
    elif open_:
        c = max(open_, key=lambda c: c.seeds_needed if c.seeds_needed is not None else float("inf"))
    else:
        c = min(checks, key=lambda c: c.low if c.low is not None else 0.0)
    others = ", ".join(f"{k.key.rsplit('_', 1)[-1]} {k.outcome}" for k in checks)
    return replace(c, key=key, text=f"{what}: deciding {c.text}; every baseline: {others}",
                   method=f"every baseline (the deciding comparison's interval): {c.method}")


def comparisons(checks: list[Check]) -> dict[str, Any]:
    """Each per-baseline comparison as a row of ``ours``: outcome, effect and interval."""
    return {c.key: {"outcome": c.outcome, "effect": c.estimate, "interval": [c.low, c.high], "text": c.text}
            for c in checks}


# ---- the "learned" precondition -----------------------------------------------------------------------------
def random_episodes(rnd: Any, map_name: str, seeds: Any, pairs: int) -> np.ndarray:
    """The random policy's test episodes on ``map_name`` (1 reached, 0 not), pooled over ``seeds``: each seed's
    success share over its ``pairs`` fixed pairs, as episodes."""
    out = []
    for s in seeds:
        k = int(round(rnd.metrics(UnitKey(map_name, s))["test_success"] * pairs))
        out += [1.0] * k + [0.0] * (pairs - k)
    return np.array(out)


def learned_check(rl: Any, rnd: Any, prof: Ch05Profile, agent: str, map_name: str, seeds: Any) -> Check:
    """:data:`LEARNED` for ``agent`` on ``map_name`` over ``seeds``: a comparison of its per-seed greedy test success
    with the random policy's episodes; one seed: the Wilson interval of its test pairs against the random policy's
    share + the margin."""
    seeds = tuple(seeds)
    ours = np.array([rl.metrics(UnitKey(condition(agent, map_name), s))["test_success"] for s in seeds], float)
    base = random_episodes(rnd, map_name, seeds_on(prof, map_name), prof.eval_pairs)
    key, label = f"learned.{agent}.{map_name}", f"{agent} in {map_name}: greedy test success"
    if len(seeds) > 1:
        return LEARNED.check(key, ours, base, label=label)
    k, bar = int(round(ours[0] * prof.eval_pairs)), float(base.mean()) + LEARN_MARGIN
    return count_check(key, f"{label} {k} of {prof.eval_pairs} (seed {seeds[0]}) vs random {base.mean():.3g} + "
                       f"{LEARN_MARGIN:g}", k, prof.eval_pairs, bar, "above", unit="test pairs")


# ---- 5.setup ------------------------------------------------------------------------------------------------
def setup_checks(prof: Ch05Profile) -> list[Check]:
    """The 5.setup row: Eqs 5.1–5.4 on a hand-computed batch, the weights, the RL state, the sensors, the networks."""
    from priorlib.envs.task import NavConfig
    from priorlib.rewards.navigation import RewardInputs, make_reward
    from priorlib.srl import losses as L

    s = th.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0]])
    s2 = th.tensor([[0.0, 1.0], [1.0, 2.0], [0.0, 2.0]])
    a = th.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 0.5]])
    pairs = th.tensor([[0, 1], [1, 2]])
    k = np.exp(-np.array([1.0, 1.25]))                     # β = 1
    cfg = NavConfig.from_kwargs(**TASK)
    f = np.array([False])
    inp = RewardInputs(d=np.array([2.0]), d_prev=np.array([2.1]), heading=np.array([0.5]),
                       min_range=np.array([np.inf]), reached=f, crashed=f, timeout=f)
    ours = srl_config("ours", prof, 0)
    ddpg = ddpg_config(prof)
    full = ddpg_config(PROFILES["full"])
    loss = [
        ("loss.temporal_coherence", "temporal coherence (5.1) = (1 + 4 e^-4) / 3 at α = 2", np.isclose(
            float(L.kernel_temporal_coherence(s, s2, a, 2.0)), (1 + 4 * np.exp(-4)) / 3)),
        ("loss.proportionality", "proportionality (5.2) = (e^-1 + 4 e^-1.25) / 2 at β = 1", np.isclose(
            float(L.kernel_proportionality(s, s2, a, pairs, 1.0)), (k[0] + 4 * k[1]) / 2)),
        ("loss.repeatability", "repeatability (5.3) = (e^-1 e^-1 + 4 e^-5 e^-1.25) / 2", np.isclose(
            float(L.kernel_repeatability(s, s2, a, pairs, 1.0)), (np.exp(-1) * k[0] + 4 * np.exp(-5) * k[1]) / 2)),
        ("loss.causality", "causality (5.4) = (e^-1 e^-1 + e^-5 e^-1.25) / 2", np.isclose(
            float(L.kernel_causality(s, a, pairs, 1.0)), (np.exp(-1) * k[0] + np.exp(-5) * k[1]) / 2)),
    ]
    config = [
        ("weights", "weights 1, 1, 1, 2 and L2 1 (x 1e-3)", ours.loss_weights == {
            "temporal": 1.0, "proportionality": 1.0, "repeatability": 1.0, "causality": 2.0} and ours.l2 == 1e-3),
        ("reward", "reward 5.6 = −ζ (d_t − d_t−1), ζ = 10", np.isclose(make_reward(REWARD).shaping(inp)[0], 1.0)),
        ("sensors", "camera 32 × 24 × 3, LiDAR 40 beams over 360°", (cfg.camera_width, cfg.camera_height,
                                                                    cfg.lidar_beams, cfg.lidar_fov_deg)
         == (32, 24, 40, 360.0)),
        ("state_dims", "state dimension 5 (AE 20); SRL 20 epochs (AE 200) in full", ours.state_dim == 5 and (
            PROFILES["full"].srl_epochs, PROFILES["full"].ae_dim, PROFILES["full"].ae_epochs) == (20, 20, 200)),
        ("rl_state", "RL state = [learned state, target (x, y), previous action] (9-D)", STATE_DIM + 2 + 2 == 9
         and EXTRAS == ("target", "prev_action")),
        ("kernel_scale", f"the kernels read the actions at the public code's scale ({KERNEL_ACTION_SCALE:g} × our "
         "fractions of the limits: m/s and rad/s)", ours.kernel_action_scale == KERNEL_ACTION_SCALE == 0.5),
        ("networks", "actor / critic 3 × 512 in full, the action at the critic's second layer",
         full.net_arch == (512, 512, 512) and full.critic_action_layer == ddpg.critic_action_layer == 1),
    ]
    return [point_check(key, text, bool(ok), _DETERMINISTIC) for key, text, ok in loss] + \
        [point_check(key, text, bool(ok), _CONFIG) for key, text, ok in config]


def judge_setup(inp: ClaimInputs) -> Claim:
    prof = inp.prof
    checks = setup_checks(prof)
    return CLAIM_RULES["5.setup"].judge({"checks": {c.key: c.outcome for c in checks},
                                         "networks": list(prof.net_arch)}, checks,
                                        "priorlib/experiments/ch05_claims.py (setup_checks)", prof.name, prof.seeds,
                                        untested=deviations_for(prof, "5.setup"))


# ---- 5.table5.1 ---------------------------------------------------------------------------------------------
def judge_table5_1(inp: ClaimInputs) -> Claim:
    rec, prof, rule = inp.table, inp.prof, CLAIM_RULES["5.table5.1"]
    seeds = prof.seeds
    base = [m for m in prof.methods if m != "ours"]
    val = {m: {k: per_seed(rec, m, k, seeds) for k in TABLE_METRICS + ("total_variance",)} for m in prof.methods}
    pre = [point_check(f"varies.{m}", f"{m}: smallest total variance of the held-out states over seeds "
                       f"{val[m]['total_variance'].min():.3g} > {COLLAPSE:g}",
                       val[m]["total_variance"].min() > COLLAPSE,
                       "a deterministic computation: the smallest of each seed's variance of its own held-out states")
           for m in prof.methods]
    gtc = [compare_check(f"gtc.ours_gt_{m}", f"GTC ours {val['ours']['gtc_xy'].mean():.3f} vs {m} "
                         f"{val[m]['gtc_xy'].mean():.3f}", val["ours"]["gtc_xy"], val[m]["gtc_xy"], better="higher")
           for m in base]
    lre = [compare_check(f"lre.ours_lt_{m}", f"LRE ours {val['ours']['lre_xy'].mean():.3f} m² vs {m} "
                         f"{val[m]['lre_xy'].mean():.3f} m²", val["ours"]["lre_xy"], val[m]["lre_xy"], better="lower")
           for m in base]
    n = f"(per seed, {len(seeds)} seeds)"
    checks = [every_baseline("gtc.ours_highest", f"ours' GTC above every baseline's {n}", gtc),
              every_baseline("lre.ours_lowest", f"ours' LRE below every baseline's {n}", lre)] if base else []
    mean = {m: {k: float(val[m][k].mean()) for k in TABLE_METRICS} for m in prof.methods}
    ours = {"mean over seeds": mean, "KNN order (best first)": sorted(prof.methods, key=lambda m: mean[m]["knn_mse_xy"]),
            "per seed": {m: {k: val[m][k].tolist() for k in TABLE_METRICS} for m in prof.methods},
            "comparisons": comparisons(gtc + lre)}
    return rule.judge(ours, checks, inp.evidence["table5.1"], prof.name, seeds, preconditions=pre,
                      untested=deviations_for(prof, "5.table5.1"))


# ---- 5.fig5.6 -----------------------------------------------------------------------------------------------
def judge_fig5_6(inp: ClaimInputs) -> Claim:
    rl, rnd, prof, rule = inp.rl, inp.rnd, inp.prof, CLAIM_RULES["5.fig5.6"]
    seeds = prof.rl_seeds

    def values(a: str, m: str, k: str) -> np.ndarray:
        return np.array([rl.metrics(UnitKey(condition(a, m), s))[k] for s in seeds], float)

    pre = [learned_check(rl, rnd, prof, a, m, seeds) for m in prof.rl_maps for a in prof.rl_agents]
    checks, each = [], []
    base = [a for a in prof.rl_agents if a not in ("ours", "true_pose")]
    metric = "test_success"
    for m in prof.rl_maps:
        if "ours" not in prof.rl_agents:
            continue
        o = values("ours", m, metric)
        per = [compare_check(f"{m}.ours_gt_{b}", f"greedy test success ours {o.mean():.2f} vs {b} "
                             f"{values(b, m, metric).mean():.2f}", o, values(b, m, metric), better="higher")
               for b in base]
        each += per
        if per:
            checks.append(every_baseline(f"{m}.ours_above_baselines", f"{m}: ours above every learned-state baseline "
                                         f"(per seed, {len(seeds)} seeds)", per))
        if "true_pose" in prof.rl_agents:
            y = values("true_pose", m, metric)
            checks.append(compare_check(f"{m}.ours_near_true_pose", f"{m}: greedy test success ours {o.mean():.2f} vs the "
                                        f"true pose {y.mean():.2f} − {CLOSE_TO_POSE} (mean over {len(seeds)} seeds)",
                                        o, y, better="higher", margin=-CLOSE_TO_POSE))
    ours = {key: {a: {m: values(a, m, metric).tolist() for m in prof.rl_maps} for a in prof.rl_agents}
            for key, metric in (("final success ratio per seed", "final_success_ratio"),
                                ("greedy test success per seed", "test_success"))}
    ours["greedy test success (mean over seeds)"] = {a: {m: float(values(a, m, metric).mean())
                                                         for m in prof.rl_maps} for a in prof.rl_agents}
    ours["comparisons"] = comparisons(each)
    ours["random policy test success (mean over seeds)"] = {
        m: float(random_episodes(rnd, m, seeds_on(prof, m), prof.eval_pairs).mean()) for m in prof.rl_maps}
    return rule.judge(ours, checks, inp.evidence["fig5.6"], prof.name, seeds, preconditions=pre,
                      untested=deviations_for(prof, "5.fig5.6"))


# ---- 5.fig5.7 -----------------------------------------------------------------------------------------------
def judge_fig5_7(inp: ClaimInputs) -> Claim:
    rl, rnd, prof, rule = inp.rl, inp.rnd, inp.prof, CLAIM_RULES["5.fig5.7"]
    maps = sequence_maps(prof)
    untested = deviations_for(prof, "5.fig5.7")
    if not maps:
        return rule.judge({}, [], inp.evidence["fig5.7"], prof.name, [], not_run="; ".join(untested))
    pre = [learned_check(rl, rnd, prof, "ours", m, seeds_on(prof, m)) for m in maps]
    checks, ours = [], {}
    for m in maps:
        seeds = seeds_on(prof, m)
        seqs = [rl.metrics(UnitKey(condition("ours", m), s))["sequence"] for s in seeds]
        done = [bool(c) for q in seqs for c in q["completed"]]
        whole, n = int(sum(done)), len(done)
        per = ", ".join(f"{int(sum(q['completed']))}/{len(q['completed'])}" for q in seqs)
        checks.append(count_check(f"{m}.sequence_completed", f"{m}: {whole} of {n} attempts reach all "
                                  f"{seqs[0]['targets']} targets without a collision (seeds {', '.join(map(str, seeds))}: "
                                  f"{per})", whole, n, SEQUENCE_BAR, "above", unit="attempts"))
        ours[m] = {"per seed": {s: q for s, q in zip(seeds, seqs)}, "completed": whole, "attempts": n,
                   "thesis map": m in THESIS_SEQUENCE_MAPS}
    seeds = sorted({s for m in maps for s in seeds_on(prof, m)})
    return rule.judge(ours, checks, inp.evidence["fig5.7"], prof.name, seeds, preconditions=pre, untested=untested)


# ---- 5.transfer ---------------------------------------------------------------------------------------------
def judge_transfer(inp: ClaimInputs) -> Claim:
    rl, rnd, prof, rule = inp.rl, inp.rnd, inp.prof, CLAIM_RULES["5.transfer"]
    if not prof.transfer:
        return rule.judge("not run", [], inp.evidence["transfer"], prof.name, [],
                          not_run="; ".join(deviations_for(prof, "5.transfer")))
    seed = prof.rl_seeds[0]
    tr = rl.metrics(UnitKey(condition("ours", prof.transfer_map), seed))["transfer"]
    share = {k: v["reached"] / v["runs"] for k, v in tr.items()}
    crash = {k: v["crashed"] / v["runs"] for k, v in tr.items()}
    pre = [learned_check(rl, rnd, prof, "ours", prof.transfer_map, (seed,))]
    nom = tr["pybullet/nominal"]
    bar = TRANSFER_RATIO * share["2d/nominal"]
    checks = [count_check("transfer.nominal", f"twin nominal: {nom['reached']} of {nom['runs']} reached vs "
                          f"{TRANSFER_RATIO} × the 2-D world's {share['2d/nominal']:.2f} ({bar:.3f})",
                          nom["reached"], nom["runs"], bar, "above", unit="episodes")]
    for mode in ("lights", "obstacle"):
        c = tr[f"pybullet/{mode}"]
        bar = TRANSFER_RATIO * share["pybullet/nominal"]
        checks.append(count_check(f"transfer.{mode}.success", f"twin, {mode}: {c['reached']} of {c['runs']} reached "
                                  f"vs {TRANSFER_RATIO} × nominal {share['pybullet/nominal']:.2f} ({bar:.3f})",
                                  c["reached"], c["runs"], bar, "above", unit="episodes"))
        bar = crash["pybullet/nominal"] + CRASH_TOLERANCE
        checks.append(count_check(f"transfer.{mode}.crashes", f"twin, {mode}: {c['crashed']} of {c['runs']} crashed "
                                  f"vs nominal {crash['pybullet/nominal']:.2f} + {CRASH_TOLERANCE} ({bar:.2f})",
                                  c["crashed"], c["runs"], bar, "below", unit="episodes"))
    untested = deviations_for(prof, "5.transfer")
    return rule.judge({"success share": share, "crash share": crash, "counts": tr, "seed": seed,
                       "map": prof.transfer_map}, checks, inp.evidence["transfer"], prof.name, [seed],
                      preconditions=pre, untested=untested)


JUDGES = {"5.setup": judge_setup, "5.table5.1": judge_table5_1, "5.fig5.6": judge_fig5_6, "5.fig5.7": judge_fig5_7,
          "5.transfer": judge_transfer}
