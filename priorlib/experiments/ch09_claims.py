"""Chapter 9's claims: its rows of ``claims.md`` as rules, each judged on graded checks (:mod:`priorlib.report.checks`)
of the chapter run's records (``rl``: the trained agents and their test runs; ``base``: the random policy's training
episodes and the frontier explorer's test runs).

Units of replication: a training claim (9.fig9.4) is judged over training seeds (one value per seed and agent: its
last 50 training episodes), so one seed leaves every ordering undetermined; Table 9.2 is judged over test runs (each
start × run × training seed one value, as the thesis's "twelve different runs for each planner", thesis l. 11523–11525).

The rules of version 1 were written before the first default run; version 2 (this file) was rewritten after the
published default results were seen (issue 31): its rows are post hoc until a run on fresh seeds confirms them.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from priorlib.agents.outcomes import final_share, first_reaching
from priorlib.experiments.ch09 import (COMPLETE_AT, FINAL, MAP_LABELS, THESIS_TABLE_9_2, WINDOW,
                                       agent_config, decision_times, deviations, final_per_seed, frontier_records,
                                       interior_cells,
                                       map_reward, random_completeness, slam_config, table_numbers, task_kwargs,
                                       test_env, test_values, training_curve)
from priorlib.experiments.ch09_profile import REWARDS, STARTS, TEST_MAPS, Ch09Profile
from priorlib.experiments.contract import ClaimInputs
from priorlib.report.checks import (Check, LearnedRule, compare_check, count_check, point_check, threshold_check)
from priorlib.report.claims import Claim, ClaimRule

RULES_VERSION = 2

LEARN_MARGIN = 0.1      # ζ: a learner's last fifth of training must beat the random policy's episodes by this
COMPLETION_BAR = 0.8    # Fig. 9.4: the windowed completion rate that counts as converged
ACTIVE_BAR = 0.5        # Fig. 9.4: agents completing at least this share of their final episodes compare actions
CONVERGED_BY = 200      # Fig. 9.4: "converging after ~150 episodes", judged as the completion bar by episode 200
COMPARABLE = 0.05       # Fig. 9.4: "comparable, if not slightly superior": at most this much ζ below curiosity
SPARSE_BAR = 0.2        # Fig. 9.4: sparse "does not converge": completes fewer than this share of its episodes
SPARSE_WITHIN = 400     # Fig. 9.4: "in the time span of 400 episodes"
FRONTIER_GAP = 0.07     # Table 9.2: curiosity "comparable" to the frontier explorer: at most 7 points of ζ below it
DECISIONS = 100         # 9.cost: fewest timed decisions of each planner for a comparison

#: The learning precondition of Fig. 9.4, declared once: per start mode, the best learner's per-seed ζ over its last
#: fifth of training episodes lies above the random policy's training episodes from the same start by LEARN_MARGIN.
LEARNED = LearnedRule(LEARN_MARGIN, "mean final map completeness ζ over the last fifth of its training episodes",
                      seeds="every training seed", baseline="the random policy's Env-1 episodes from the same start")

_ENV = {"ch9_env2": "env2", "ch9_env3": "env3"}

CLAIM_RULES = {r.id: r for r in (
    ClaimRule("9.setup", "setup", "DDPG (3×512 actor and critic, the action into the critic's second layer); state "
              "[80 LiDAR, pose estimate, previous action, map left, steps left]; rewards 9.4, 9.5, 9.6, 9.2/9.3 (k = "
              "1.8 m, positions near walls not novel); complete at 93 %; 500 steps; LiDAR 0.2–10 m; 5 cm cells, "
              "threshold 0.60; train in Env-1 (65 m²), test in Env-2 (68.5 m²), Env-3 (75 m²), 4 starts × 3 runs",
              "as listed (§9.4, Table 9.1)",
              "config equality, each a deterministic point check: observation 87-D (80 beams over 360° at 0.2–10 m, "
              "the pose estimate, the previous action, map left, steps left; thesis l. 10980); 500 steps; C = 0.93 "
              "(thesis l. 11161); k = 1.8 m and the near-wall rule on hand-made positions (Table 9.1, thesis l. "
              "11448); each dense term's sign on a hand-made map change; SLAM 5 cm / 0.60 (Table 9.1); the "
              "apartments' areas (thesis l. 11403); 4 starts per test apartment (thesis l. 11463); 3 hidden layers "
              "with the action into the critic's second layer (thesis l. 11275, 11289). The profile's departures "
              "from the thesis (ch09.deviations) are the row's untested parts",
              thesis_lines=(10980, 11161, 11275, 11289, 11403, 11448, 11455, 11463)),
    ClaimRule("9.fig9.4", "result", "fixed start: curiosity converges in ~150 episodes and beats the others in "
              "completeness and actions; random start: oracle and information gain comparable; sparse does not "
              "converge in 400 episodes (Fig. 9.4)", "curiosity best from the fixed start; oracle / info-gain "
              "comparable from random starts; sparse never converges",
              f"over training seeds, each seed's last {FINAL} training episodes one value. Fixed start (thesis l. "
              f"11479–11485): (a) curiosity's mean ζ above each other reward's (3 comparisons); (b) among agents "
              f"completing ≥ {ACTIVE_BAR:.0%} of their final episodes, curiosity's mean actions below each other's "
              f"(curiosity itself below that share: a threshold check of its completion share, which then decides "
              f"(b); untested if no agent completes that often); (c) '~150 episodes': curiosity's {WINDOW}-episode "
              f"completion rate reaches {COMPLETION_BAR} by episode {CONVERGED_BY} on most seeds (a count over "
              f"seeds against 0.5; untested where a run trains fewer than {CONVERGED_BY} episodes). Random start "
              f"(thesis l. 11491–11511): (d) oracle's and info-gain's ζ not below curiosity's by more than "
              f"{COMPARABLE} (2 non-inferiority comparisons); (e) curiosity's actions fall faster (the slope of a "
              f"line fitted to actions over episodes, per seed) than each other agent's among those completing ≥ "
              f"{ACTIVE_BAR:.0%} (gated as (b)); (f, negative) sparse completes < {SPARSE_BAR:.0%} of episodes "
              f"{SPARSE_WITHIN - FINAL + 1}–{SPARSE_WITHIN}, counted only if another random-start agent completes ≥ "
              f"{ACTIVE_BAR:.0%} of its final episodes (positive control); untested where sparse trains fewer than "
              f"{SPARSE_WITHIN} episodes. Every comparison graded on the 95 % interval of the IQM difference over "
              "seeds. A start mode whose precondition is not established leaves its checks untested",
              precondition=f"in each start mode judged, the best learner (any reward) learned: {LEARNED.text}",
              thesis_lines=(11479, 11481, 11483, 11485, 11491, 11497, 11499, 11505, 11507, 11511)),
    ClaimRule("9.table9.2", "result", "map completeness % / trajectory length m in Env-2 and Env-3 (Table 9.2)",
              {m: {a: v[0][0] for a, v in d.items()} for m, d in THESIS_TABLE_9_2.items()},
              "per test apartment (Env-2, Env-3), the random-start agents' final ζ, each test run one value (the "
              "thesis's twelve runs per planner, thesis l. 11523–11525): Table 9.2's ordering Sparse < Oracle < Info-gain < Curiosity (3 comparisons; curiosity 'achieves the "
              "highest map-completeness in both environments', thesis l. 11531–11533) and curiosity 'comparable to "
              "the frontier' (thesis l. 11570): its ζ not below the frontier explorer's by more than "
              f"{FRONTIER_GAP:.2f} (1 non-inferiority comparison); each graded on the 95 % interval of the IQM "
              "difference over runs. Path lengths reported, not judged (the thesis's text and its table disagree on "
              "them, l. 11533 against Table 9.2's Env-3; our frontier paths are explore_lite's). How well each agent "
              "learned is what the ordering measures, so it is no precondition",
              precondition=f"the test harness can show a complete map: in each apartment the frontier explorer "
                           f"reaches ζ ≥ {COMPLETE_AT} in at least one run (the Wilson 95 % interval of its share of "
                           "runs above 0)",
              thesis_lines=(11523, 11525, 11531, 11533, 11551, 11568, 11570, 11572)),
    ClaimRule("9.cost", "setup", "the curiosity planner needs less computation per step than frontier-based "
              "exploration", "curiosity actor < frontier planner per decision",
              "a setup row: the outcome follows from the planners' construction (one forward pass of a 3-layer MLP "
              "against frontier detection, A* when it replans and DWA every step; thesis l. 11578–11584, 11607). "
              "Measured all the same: the median wall time of the curiosity actor's decision (its test runs, in "
              "rl.json; SLAM excluded) below the frontier explorer's (FrontierExplorer.act over its test runs, in "
              "baselines.json; SLAM excluded), both timed in the same chapter run, as a point comparison of the two "
              f"medians; judged once both planners made at least {DECISIONS} timed decisions",
              thesis_lines=(11578, 11580, 11582, 11607)),
)}


# ---- graded checks that tolerate a missing condition -----------------------------------------------------------
def _finite(x: Any) -> np.ndarray:
    a = np.asarray(x, dtype=float).ravel()
    return a[np.isfinite(a)]


def _compare(key: str, text: str, x: Any, y: Any, untested: list[str], unit: str = "seeds", **kw: Any
             ) -> list[Check]:
    """A compare check (its power estimate counted in ``unit``), or (no finite value on a side) an untested note."""
    ax, ay = _finite(x), _finite(y)
    if not ax.size or not ay.size:
        untested.append(f"{key}: no value on one side")
        return []
    return [replace(compare_check(key, text, ax, ay, **kw), unit=unit)]


def _threshold(key: str, text: str, x: Any, bar: float, direction: str, untested: list[str]) -> list[Check]:
    ax = _finite(x)
    if not ax.size:
        untested.append(f"{key}: no value")
        return []
    return [threshold_check(key, text, ax, bar, direction)]


def _m(x: Any) -> float:
    a = _finite(x)
    return float(a.mean()) if a.size else float("nan")


def _n(prof: Ch09Profile) -> str:
    return f"{len(prof.seeds)} seed{'s' if len(prof.seeds) != 1 else ''}"


# ---- 9.fig9.4 ----------------------------------------------------------------------------------------------------
def learned_check(rl: Any, base: Any, prof: Ch09Profile, reward: str, start: str) -> Check:
    """:data:`LEARNED` for one reward's agent from ``start``: its per-seed last-fifth ζ against the random policy's
    training episodes from the same start."""
    per = final_per_seed(rl, prof, reward, start)["last_fifth"]
    return LEARNED.check(f"learned.{start}.{reward}", _finite(per), random_completeness(base, prof, start),
                         label=f"{reward} ({start} start) last-fifth ζ")


def best_learned(rl: Any, base: Any, prof: Ch09Profile, start: str) -> Check:
    """The learning precondition of a start mode: the learner with the highest mean last-fifth ζ, checked by
    :data:`LEARNED` (keyed ``learned.<start>.best``; the reward named in the text)."""
    best = max(prof.rewards, key=lambda r: np.nan_to_num(_m(final_per_seed(rl, prof, r, start)["last_fifth"]),
                                                         nan=-np.inf))
    c = learned_check(rl, base, prof, best, start)
    return Check(**{**c.as_dict(), "key": f"learned.{start}.best", "text": f"best learner: {c.text}",
                    "n": tuple(c.n)})


def action_slopes(rl: Any, prof: Ch09Profile, reward: str, start: str) -> np.ndarray:
    """Per seed: actions per episode against the episode index, the slope of a least-squares line (NaN for fewer
    than 2 episodes)."""
    out = []
    for s in prof.seeds:
        y = training_curve(rl, reward, start, s, "length")
        out.append(float(np.polyfit(np.arange(len(y)), y, 1)[0]) if len(y) > 1 else float("nan"))
    return np.asarray(out)


def first_completion(rl: Any, prof: Ch09Profile, reward: str, start: str) -> list[int | None]:
    """Per seed: the episode at which the :data:`~priorlib.experiments.ch09.WINDOW`-episode completion rate first
    reaches :data:`COMPLETION_BAR` (None if it never does)."""
    return [first_reaching(training_curve(rl, reward, start, s, "outcome"), "map_completed", COMPLETION_BAR, WINDOW)
            for s in prof.seeds]


def _actions(rl: Any, prof: Ch09Profile, per: dict[str, dict[str, np.ndarray]], start: str, what: str,
             untested: list[str]) -> list[Check]:
    """(b) / (e): curiosity's actions (``what``: mean final actions or the slope over training) against each agent
    completing ≥ :data:`ACTIVE_BAR` of its final episodes; curiosity below that share: its completion threshold."""
    active = [r for r in prof.rewards if _m(per[r]["completed"]) >= ACTIVE_BAR]
    if not active:
        untested.append(f"{start} start: no agent completes ≥ {ACTIVE_BAR:.0%} of its final episodes (actions not "
                        "comparable)")
        return []
    if "curiosity" not in active:
        c = per["curiosity"]["completed"]
        return _threshold(f"{start}.completes.curiosity", f"{start} start: curiosity completes {_m(c):.2f} of its "
                          f"final {FINAL} episodes ≥ {ACTIVE_BAR} (mean over {_n(prof)}), as the agents whose "
                          f"actions it must beat do", c, ACTIVE_BAR, "above", untested)
    if what == "slope":
        vals = {r: action_slopes(rl, prof, r, start) for r in active}
        label, key = "actions fall faster (slope per episode)", "action_slope"
    else:
        vals = {r: per[r]["actions"] for r in active}
        label, key = f"fewer actions over the final {FINAL} episodes", "actions"
    out: list[Check] = []
    for r in active:
        if r != "curiosity":
            out += _compare(f"{start}.{key}.curiosity_lt_{r}", f"{start} start: curiosity {label}: "
                            f"{_m(vals['curiosity']):.3g} < {r}'s {_m(vals[r]):.3g} (mean over {_n(prof)})",
                            vals["curiosity"], vals[r], untested, better="lower")
    return out


def _fixed_checks(rl: Any, prof: Ch09Profile, per: dict[str, dict[str, np.ndarray]],
                  untested: list[str]) -> list[Check]:
    checks: list[Check] = []
    cz = per["curiosity"]["completeness"]
    for r in prof.rewards:
        if r != "curiosity":
            checks += _compare(f"fixed.zeta.curiosity_gt_{r}", f"fixed start: curiosity's final-{FINAL} ζ "
                               f"{_m(cz):.3f} > {r}'s {_m(per[r]['completeness']):.3f} (mean over {_n(prof)})",
                               cz, per[r]["completeness"], untested)
    checks += _actions(rl, prof, per, "fixed", "actions", untested)
    episodes = per["curiosity"]["episodes"]
    if episodes.min() < CONVERGED_BY:
        untested.append(f"'~150 episodes': the fixed-start curiosity runs train {episodes.min():.0f} episodes, fewer "
                        f"than {CONVERGED_BY}")
    else:
        first = first_completion(rl, prof, "curiosity", "fixed")
        k = sum(f is not None and f <= CONVERGED_BY for f in first)
        checks.append(count_check("fixed.converges.curiosity", f"fixed start: curiosity's {WINDOW}-episode completion "
                                  f"rate reaches {COMPLETION_BAR} by episode {CONVERGED_BY} on {k} of {len(first)} "
                                  f"seed(s) (first episodes: {first}), a majority asked", k, len(first), 0.5,
                                  "above", unit="seeds"))
    return checks


def _random_checks(rl: Any, prof: Ch09Profile, per: dict[str, dict[str, np.ndarray]], untested: list[str]
                   ) -> tuple[list[Check], list[Check], list[Check]]:
    checks: list[Check] = []
    negative: list[Check] = []
    controls: list[Check] = []
    cz = per["curiosity"]["completeness"]
    for r in ("oracle", "infogain"):
        if r not in prof.rewards:
            untested.append(f"random: {r} not run")
            continue
        checks += _compare(f"random.zeta.{r}_comparable", f"random start: {r}'s final-{FINAL} ζ "
                           f"{_m(per[r]['completeness']):.3f} ≥ curiosity's {_m(cz):.3f} − {COMPARABLE} (mean over "
                           f"{_n(prof)})", per[r]["completeness"], cz, untested, margin=-COMPARABLE)
    checks += _actions(rl, prof, per, "random", "slope", untested)
    if "sparse" not in prof.rewards:
        untested.append("random: sparse not run")
    elif per["sparse"]["episodes"].min() < SPARSE_WITHIN:
        untested.append(f"'sparse does not converge in {SPARSE_WITHIN} episodes': the random-start sparse runs train "
                        f"{per['sparse']['episodes'].min():.0f} episodes")
    else:
        share = np.array([final_share(training_curve(rl, "sparse", "random", s, "outcome")[:SPARSE_WITHIN],
                                      "map_completed", FINAL) for s in prof.seeds])
        negative += _threshold("random.sparse_not_converged", f"random start: sparse completes {_m(share):.2f} of "
                               f"episodes {SPARSE_WITHIN - FINAL + 1}–{SPARSE_WITHIN} < {SPARSE_BAR} (mean over "
                               f"{_n(prof)})", share, SPARSE_BAR, "below", untested)
        others = [r for r in prof.rewards if r != "sparse"]
        best = max(others, key=lambda r: np.nan_to_num(_m(per[r]["completed"]), nan=-np.inf))
        controls += _threshold("random.control_completes", f"random start: {best} (the agent completing most) "
                               f"completes {_m(per[best]['completed']):.2f} of its final {FINAL} episodes ≥ "
                               f"{ACTIVE_BAR} (mean over {_n(prof)})", per[best]["completed"], ACTIVE_BAR, "above",
                               untested)
    return checks, negative, controls


def judge_fig9_4(inp: ClaimInputs) -> Claim:
    rl, base, prof = inp.rl, inp.base, inp.prof
    rule = CLAIM_RULES["9.fig9.4"]
    per = {s: {r: final_per_seed(rl, prof, r, s) for r in prof.rewards} for s in prof.starts}
    pre = {s: best_learned(rl, base, prof, s) for s in prof.starts}
    ok = [s for s in prof.starts if pre[s].holds]
    checks: list[Check] = []
    negative: list[Check] = []
    controls: list[Check] = []
    untested = [f"{s}-start checks: the {s}-start agents were not run" for s in STARTS if s not in prof.starts]
    for s in prof.starts:
        if ok and s not in ok:
            untested.append(f"{s}-start checks: the precondition is not established ({pre[s].summary()})")
            continue
        if s == "fixed":
            checks += _fixed_checks(rl, prof, per[s], untested)
        else:
            c, n, k = _random_checks(rl, prof, per[s], untested)
            checks, negative, controls = checks + c, negative + n, controls + k
    ours = {"final": {s: {r: {k: round(_m(x[k]), 3) for k in ("completeness", "completed", "actions")}
                          for r, x in d.items()} for s, d in per.items()},
            "last_fifth": {s: {r: round(_m(x["last_fifth"]), 3) for r, x in d.items()} for s, d in per.items()},
            "episodes": {f"{r}/{s}": _m(per[s][r]["episodes"]) for s in prof.starts for r in prof.rewards},
            "first_completion_window": {s: {r: first_completion(rl, prof, r, s) for r in prof.rewards}
                                        for s in prof.starts},
            "random_policy_completeness": {s: round(float(np.mean(random_completeness(base, prof, s))), 3)
                                           for s in prof.starts}}
    return rule.judge(ours, checks, inp.evidence["fig9.4"], prof.name, prof.seeds,
                      preconditions=[pre[s] for s in (ok or prof.starts)], negative=negative or None,
                      controls=controls, untested=untested)


# ---- 9.table9.2 --------------------------------------------------------------------------------------------------
def judge_table9_2(inp: ClaimInputs) -> Claim:
    rl, base, prof = inp.rl, inp.base, inp.prof
    rule = CLAIM_RULES["9.table9.2"]
    if "random" not in prof.starts:
        return rule.judge({}, [], inp.evidence["table9.2"], prof.name, prof.seeds,
                          not_run="the random-start agents, which Table 9.2 tests, were not trained at this profile")
    nums = table_numbers(rl, base, prof)
    checks: list[Check] = []
    pre: list[Check] = []
    untested: list[str] = []
    order = [r for r in REWARDS if r in prof.rewards]
    for m in prof.test_maps:
        env, label = _ENV[m], MAP_LABELS[m]
        f = nums[m]["frontier"]
        pre.append(count_check(f"{env}.frontier_completes", f"{label}: the frontier explorer reaches ζ ≥ "
                               f"{COMPLETE_AT} in {f['reached_c']} of {f['runs']} runs", f["reached_c"], f["runs"],
                               0.0, "above", unit="runs"))
        z = {r: test_values(rl, r, "random", prof, m, "completeness") for r in prof.rewards}
        z["frontier"] = np.array([r["completeness"] for r in frontier_records(base, m)])
        for lo, hi in zip(order, order[1:]):
            checks += _compare(f"{env}.{lo}_lt_{hi}", f"{label}: {lo}'s ζ {_m(z[lo]):.3f} < {hi}'s {_m(z[hi]):.3f} "
                               f"(mean over {len(z[lo])} and {len(z[hi])} runs)", z[hi], z[lo], untested,
                               unit="test runs")
        checks += _compare(f"{env}.curiosity_near_frontier", f"{label}: curiosity's ζ {_m(z['curiosity']):.3f} ≥ "
                           f"the frontier's {_m(z['frontier']):.3f} − {FRONTIER_GAP} (mean over "
                           f"{len(z['curiosity'])} and {len(z['frontier'])} runs)", z["curiosity"], z["frontier"],
                           untested, unit="test runs", margin=-FRONTIER_GAP)
    missing = [r for r in REWARDS if r not in prof.rewards]
    if missing:
        untested.append(f"rewards not run: {', '.join(missing)}")
    ours = {m: {a: {"completeness %": round(100 * v["completeness_mean"], 2),
                    "± std": round(100 * v["completeness_std"], 2), "path m": round(v["path_mean"], 2),
                    "± path std": round(v["path_std"], 2), "runs": v["runs"], "crashed": v["crashed"],
                    "reached 93 %": v["reached_c"],
                    "completeness IQM [95 % CI]": {k: round(100 * v["completeness_iqm"][k], 2)
                                                   for k in ("point", "low", "high")}}
                for a, v in d.items()} for m, d in nums.items()}
    return rule.judge(ours, checks, inp.evidence["table9.2"], prof.name, prof.seeds, preconditions=pre,
                      untested=untested)


# ---- 9.cost (a setup row) ----------------------------------------------------------------------------------------
def judge_cost(inp: ClaimInputs) -> Claim:
    rl, base, prof = inp.rl, inp.base, inp.prof
    rule = CLAIM_RULES["9.cost"]
    t = decision_times(rl, base, prof)
    ours = {k: {kk: round(vv, 4) if isinstance(vv, float) else vv for kk, vv in v.items()} for k, v in t.items()}
    if not t["curiosity"]["calls"]:
        return rule.judge(ours, [], inp.evidence["cost"], prof.name, prof.seeds,
                          not_run="no curiosity agent was tested at this profile: its decisions were not timed")
    c, f = t["curiosity"]["median_ms"], t["frontier"]["median_ms"]
    ours["frontier_over_actor_median"] = round(f / c, 1) if c > 0 else None
    enough = min(t["curiosity"]["calls"], t["frontier"]["calls"]) >= DECISIONS
    pre = [point_check("cost.decisions", f"both planners made ≥ {DECISIONS} timed decisions (curiosity "
                       f"{t['curiosity']['calls']}, frontier {t['frontier']['calls']})", enough,
                       "a count of the timed calls in the run")]
    checks = [point_check("cost.curiosity_lt_frontier", f"median decision: curiosity actor {c:.3f} ms < frontier "
                          f"{f:.3f} ms", c < f, "a setup row whose outcome follows from the planners' construction; "
                          "the medians of every timed decision, as measured")]
    return rule.judge(ours, checks, inp.evidence["cost"], prof.name, prof.seeds, preconditions=pre)


# ---- 9.setup -----------------------------------------------------------------------------------------------------
def setup_checks(prof: Ch09Profile) -> list[Check]:
    """The 9.setup row: the observation, the episode, the rewards on hand-made cases, SLAM, the maps, the networks;
    each a deterministic configuration check."""
    from types import SimpleNamespace

    from priorlib.envs.maps import load_map
    from priorlib.envs.task import NavConfig
    from priorlib.rewards.curiosity import CuriosityConfig, CuriosityReward
    from priorlib.slam.mapper import SlamConfig
    from priorlib.slam.wrapper import SlamWrapper

    env = test_env("ch9_env2", 5)
    obs_dim = int(np.prod(env.observation_space.shape))
    env.close()
    cfg = NavConfig.from_kwargs(**task_kwargs())
    cc = CuriosityConfig()
    cur = CuriosityReward(cc, 0)
    cur.start(np.array([0.0, 0.0]))
    near = cur.step(np.array([1.0, 0.0]), 2.0)[0]          # within k of the start: not novel
    wall = cur.step(np.array([3.0, 0.0]), 0.3)[0]          # novel but near a wall: nothing, not stored
    far = cur.step(np.array([3.0, 0.0]), 2.0)[0]           # novel: α × the mean distance to the start, 3 m

    def paid(reward: str) -> float:                        # the entropy falls 10 → 8 nats, ζ rises 0.30 → 0.32
        name, weight = map_reward(reward)
        return weight * SlamWrapper._map_term(SimpleNamespace(map_reward=name, _prev=(10.0, 0.30), mapper=None),
                                              8.0, 0.32)

    slam = SlamConfig.from_kwargs(**slam_config("rbpf"))
    areas = {m: load_map(m).meta.get("area_m2") for m in ("ch9_env1", "ch9_env2", "ch9_env3")}
    a = agent_config(prof)
    why = "a deterministic configuration check"
    return [
        point_check("observation", "observation 87-D: 80 beams over 360° at 0.2–10 m, the pose estimate, the previous "
                    "action, map left, steps left", obs_dim == 87 and (cfg.lidar_beams, cfg.lidar_fov_deg,
                                                                      cfg.lidar_min_range, cfg.lidar_max_range)
                    == (80, 360.0, 0.2, 10.0), why),
        point_check("episode", "500 steps per episode; the map complete at ζ ≥ 0.93",
                    cfg.max_steps == 500 and COMPLETE_AT == 0.93, why),
        point_check("curiosity_rule", "curiosity: k = 1.8 m; within k pays 0; near a wall (< 0.5 m) pays 0 and is not "
                    "stored; a novel position pays α × its mean distance (3 m here)",
                    (cc.k, cc.wall_distance) == (1.8, 0.5) and near == 0.0 and wall == 0.0
                    and bool(np.isclose(far, cc.alpha * 3.0)), why),
        point_check("map_terms", "on a hand-made map change (entropy 10 → 8 nats, ζ 0.30 → 0.32) oracle pays +100 Δζ "
                    "= +2 and information gain a positive 100 ΔH / (ln 2 N_interior) (Eq. 9.6's intended sign); "
                    "sparse and curiosity pay no map term",
                    bool(np.isclose(paid("oracle"), 2.0)) and paid("infogain") > 0
                    and bool(np.isclose(paid("infogain"), 200.0 / (np.log(2) * interior_cells())))
                    and paid("sparse") == 0.0 and paid("curiosity") == 0.0, why),
        point_check("slam", "SLAM: RBPF 5 cm cells, occupancy threshold 0.60",
                    (slam.mode, slam.resolution, slam.occupancy_threshold) == ("rbpf", 0.05, 0.6), why),
        point_check("apartments", "apartments 65 / 68.5 / 75 m²",
                    areas == {"ch9_env1": 65.0, "ch9_env2": 68.5, "ch9_env3": 75.0}, why),
        point_check("test_starts", "4 starts per test apartment",
                    all(len(load_map(m).starts) == 4 for m in TEST_MAPS), why),
        point_check("networks", "actor and critic 3 hidden layers, the action into the critic's second layer",
                    len(a.net_arch) == 3 and a.critic_action_layer == 1, why),
    ]


def judge_setup(inp: ClaimInputs) -> Claim:
    prof = inp.prof
    checks = setup_checks(prof)
    return CLAIM_RULES["9.setup"].judge({"checks": {c.key: c.outcome for c in checks}},
                                        checks, "priorlib/experiments/ch09_claims.py (setup_checks)", prof.name,
                                        prof.seeds, untested=list(deviations(prof)))


JUDGES = {"9.setup": judge_setup, "9.fig9.4": judge_fig9_4, "9.table9.2": judge_table9_2, "9.cost": judge_cost}
