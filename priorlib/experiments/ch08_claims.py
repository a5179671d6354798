"""Chapter 8's claims: its five rows of ``claims.md`` as rules, each judged by graded checks on per-seed values.

Every ordering of the agents (Table 8.3, Fig. 8.7) and every collision-ratio bar (Fig. 8.6) is graded on its 95 %
interval over seeds (:mod:`priorlib.report.checks`): with 3 seeds most stay ``undetermined`` and say how many seeds
would decide them. The preconditions say what the run needs to be able to show each claim:

* an ordering of the learners, or a collision ratio of one (a policy that does not move never crashes), needs the
  learner(s) to have learned the room they trained in: :data:`LEARNED`, greedy test success in Env-1 above the
  random policy's on the same pairs by :data:`LEARN_MARGIN`, graded over seeds;
* a 5-target sequence (Fig. 8.8) needs a policy that reaches single targets often enough to chain five:
  its Env-1 test success above :data:`CHAIN_BAR` (``CHAIN_LEVEL ** (1 / 5)``: five legs in a row with probability
  at least :data:`CHAIN_LEVEL`), graded on the Wilson interval of its 100 test pairs.

The rules were rewritten (``RULES_VERSION`` 2) after the published default run was seen: the rows are marked post
hoc until a run on fresh seeds confirms them.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from priorlib.agents.outcomes import final_share, sliding_share
from priorlib.experiments import ch08
from priorlib.experiments.ch08 import (COLLISION_BAR, LABELS, MAP_LABELS, OUTCOMES, TASK, TEST_MAPS, WINDOW,
                                       Ch08Profile, per_seed, table_numbers)
from priorlib.experiments.contract import ClaimInputs
from priorlib.report.checks import Check, LearnedRule, compare_check, count_check, point_check, threshold_check
from priorlib.report.claims import Claim, ClaimRule
from priorlib.report.store import UnitKey

RULES_VERSION = 2

LEARN_MARGIN = 0.2      # an agent learned Env-1 when its greedy test success beats the random policy's by this
LEARNED = LearnedRule(LEARN_MARGIN, "greedy test success in Env-1 (100 fixed pairs)", seeds="every seed of the profile",
                      baseline="the random policy on the same pairs (per seed)")
LAST_FRACTION = 0.2     # Fig. 8.6: the windows that end in the last fifth of training
HORIZON = 3000          # Fig. 8.6: the thesis's "within 3000 episodes"
N_LEGS = len(ch08.SEQUENCE)
CHAIN_LEVEL = 0.5       # Fig. 8.8: the chance of reaching all five targets in a row that the run needs
CHAIN_BAR = CHAIN_LEVEL ** (1 / N_LEGS)
#: Why a point comparison is enough for Fig. 8.8 (a deterministic computation, one trial as in the thesis).
ONE_DRIVE = ("one greedy drive of the fixed sequence with seeded noise: a deterministic computation of the trained "
             "policy (or of A* + DWA), one trial as in the thesis's Fig. 8.8; no interval exists")
CONFIG = "configuration equality or a reward term on a hand-made case: a deterministic computation"

_pct = f"{LAST_FRACTION:.0%}"

CLAIM_RULES = {r.id: r for r in (
    ClaimRule("8.setup", "setup", "skid-steer robot, 10 Hz velocity control, LiDAR 360° 100 beams (3 m); state [100 "
              "LiDAR, previous action, target]; DDPG (Table 8.1); RBPF 5 cm, 0.65; rewards 8.11–8.14; train in Env-1 "
              "(4.5 m × 4 m), test on 100 targets in Env-1, 2, 3", "as listed (§8.4, Tables 8.1–8.2)",
              "config equality (thesis l. 10252, 10337, 10345, 10355, 10386, 10390, 10405, 10433, 10437): observation "
              "104-D (100 beams over 360° at 3 m, previous action, target); 10 Hz; the Fig. 8.2 convolutions give 88 "
              "+ 4 features; SLAM 5 cm / 0.65; each reward term on a hand-made case (Eq. 8.11, 8.12's 0.6 m gate, "
              "r3_int's sign and normalisation); Env-1 4.5 × 4 m; 100 test pairs per room; Table 8.1's DDPG. Each a "
              "point check of a deterministic computation; the chapter's deviations (ch08.deviations) are the "
              "row's untested parts",
              thesis_lines=(10252, 10337, 10345, 10355, 10386, 10390, 10405, 10433, 10437)),
    ClaimRule("8.fig8.6", "result", "collision ratio over training: Entropy+OA+TD falls below 0.2 within 3000 "
              "episodes; TD and TD+OA struggle", "< 0.2 within 3000 episodes; TD and TD+OA struggle (Fig. 8.6)",
              f"thesis l. 10540 ('a collision ratio constantly smaller than 0.2 in only 3000 training episodes'): "
              f"(a) per seed, the entropy agent's {WINDOW}-episode collision ratio at its highest over the windows "
              f"that end after episode min({HORIZON}, the run's last {_pct}) lies below {COLLISION_BAR} (threshold "
              f"check over seeds). Thesis l. 10522 and 10532 ('TD ... struggles to reduce the number of collisions', "
              f"'TD and OA ... also struggles'): (b) TD's and (c) OA+TD's same per-seed highest window lies above "
              f"{COLLISION_BAR} — negative checks, counted only when (a), their positive control, holds. Where a run "
              f"trains fewer than {HORIZON} episodes, the curves from its end to episode {HORIZON} are untested",
              precondition=f"the entropy agent learned Env-1 (a policy that does not move never crashes): "
                           f"{LEARNED.text}; every run trains at least {WINDOW} episodes",
              thesis_lines=(10522, 10532, 10540)),
    ClaimRule("8.table8.3", "result", "success and steps per room: Entropy+OA+TD > OA+TD > TD in success, fewer "
              "steps", "Table 8.3 (Env-1 96 / 76 / 64 %, Env-2 89 / 68 / 58 %, Env-3 84 / 62 / 51 %)",
              "thesis l. 10630–10644 (Table 8.3), l. 10590 and 10611–10613 (success), l. 10653 and 10661 (OA+TD "
              "shorter than TD, Entropy shorter than both): per room (Env-1, 2, 3), success Entropy > OA+TD and "
              "OA+TD > TD, steps over successful episodes Entropy < OA+TD and OA+TD < TD (12 comparisons of the "
              "per-seed values; steps over the seeds with a success in that room); a steps comparison is untested "
              "when an agent has no success in the room",
              precondition=f"each of the three agents learned the room it trained in: {LEARNED.text}",
              thesis_lines=(10590, 10611, 10613, 10630, 10644, 10653, 10661)),
    ClaimRule("8.fig8.7", "result", "crashes / timeouts: in Env-1 OA+TD crashes less and times out more than TD; in "
              "the unseen rooms the entropy agent crashes least and times out less than OA+TD (and than TD in Env-3)",
              "Env-1 TD crash 32 % timeout 4 %, OA+TD 3 % / 21 %; Env-2 crashes 3 % vs 6 % and 33 %, timeouts 8 % vs "
              "26 % and 8 %; Env-3 crashes 7 % vs 13 % and 36 %, timeouts 9 % vs 25 % and 13 % (Fig. 8.7)",
              "thesis l. 10576–10578 and 10586: Env-1 crash(OA+TD) < crash(TD), timeout(OA+TD) > timeout(TD); "
              "l. 10613–10617: Env-2 and Env-3 crash(Entropy) < crash(OA+TD) and < crash(TD), timeout(Entropy) < "
              "timeout(OA+TD), and in Env-3 (9 % vs 13 %) timeout(Entropy) < timeout(TD) (in Env-2 the thesis has "
              "them equal, 8 %: not judged). Each a comparison of the per-seed test shares",
              precondition=f"each of the three agents learned the room it trained in: {LEARNED.text}",
              thesis_lines=(10576, 10578, 10586, 10613, 10615, 10617)),
    ClaimRule("8.fig8.8", "result", "sequence of targets in Env-1: the learned planner 14.7 m vs move_base 16.3 m, "
              "the learned path smoother", "both reach every target; 14.7 m vs 16.3 m; move_base less smooth",
              f"thesis l. 10674 ('Both planners can successfully reach all targets'), l. 10678 (14.7 m vs 16.3 m), "
              f"l. 10680–10682 (move_base less smooth): the first seed's entropy policy and move_base (A* + DWA on "
              f"the known map) drive the same {N_LEGS} targets with the same arrival tolerance: (a) each reaches "
              f"every target; when both do, (b) length(learned) <= length(move_base) and (c) mean |Δω|(learned) < "
              f"mean |Δω|(move_base). Point checks: {ONE_DRIVE}",
              precondition=f"that policy reaches single targets often enough to chain {N_LEGS}: its Env-1 greedy "
                           f"test success (100 fixed pairs) lies above {CHAIN_BAR:.3f} = {CHAIN_LEVEL}^(1/{N_LEGS}) "
                           f"(all {N_LEGS} legs in a row with probability >= {CHAIN_LEVEL}), Wilson 95 % interval",
              thesis_lines=(10674, 10678, 10680, 10682)),
)}


# ---- the preconditions ---------------------------------------------------------------------------------------
def random_per_seed(base: Any, prof: Ch08Profile, map_name: str) -> np.ndarray:
    return np.array([base.metrics(UnitKey(f"random/{map_name}", s))["test"]["reached_ratio"] for s in prof.seeds],
                    dtype=float)


def learned_check(rl: Any, base: Any, prof: Ch08Profile, agent: str, map_name: str = TASK) -> Check:
    """:data:`LEARNED` for ``agent`` in ``map_name``: its per-seed greedy success against the random policy's."""
    return LEARNED.check(f"learned.{agent}", per_seed(rl, agent, prof, map_name, "reached_ratio"),
                         random_per_seed(base, prof, map_name), label=f"{agent} in {MAP_LABELS[map_name]}")


def all_learned(rl: Any, base: Any, prof: Ch08Profile) -> list[Check]:
    return [learned_check(rl, base, prof, a) for a in prof.rewards]


# ---- Fig. 8.6 ------------------------------------------------------------------------------------------------
def first_below(curve: np.ndarray, bar: float, window: int = WINDOW) -> int | None:
    """The episode (1-based, the window's last) from which the windowed curve stays below ``bar``; None if never."""
    above = np.flatnonzero(np.asarray(curve) >= bar)
    start = 0 if not len(above) else above[-1] + 1
    return None if start >= len(curve) else int(start + window)


def tail_peak(outcomes: np.ndarray, window: int = WINDOW, horizon: int = HORIZON,
              fraction: float = LAST_FRACTION) -> float:
    """The highest ``window``-episode collision ratio over the windows that end at or after episode
    min(``horizon``, the start of the run's last ``fraction``) (NaN when the run is shorter than a window)."""
    w = sliding_share(outcomes, "crashed", window)
    if not len(w):
        return float("nan")
    n = len(outcomes)
    start = min(horizon, int(np.ceil((1 - fraction) * n)))
    ends = np.arange(window, n + 1)
    return float(w[ends >= max(start, window)].max())


def collision_numbers(rl: Any, prof: Ch08Profile) -> dict[str, Any]:
    """Per agent: each seed's tail peak, the crash share over the last fifth (mean over seeds), the episode from which
    the mean-over-seeds window stays below the bar, and the training episodes."""
    out: dict[str, Any] = {"tail peak per seed": {}, "collision ratio, last fifth (mean over seeds)": {},
                           "first episode staying below 0.2 (mean curve)": {}, "training episodes per seed": {}}
    for a in prof.rewards:
        outs = [np.asarray(rl.curve(UnitKey(a, s), "episode_outcome")) for s in prof.seeds]
        n = min(len(o) for o in outs)
        out["tail peak per seed"][a] = [tail_peak(o) for o in outs]
        out["collision ratio, last fifth (mean over seeds)"][a] = float(np.mean(
            [final_share(o, "crashed", max(1, int(LAST_FRACTION * len(o)))) for o in outs]))
        out["first episode staying below 0.2 (mean curve)"][a] = first_below(
            np.mean([sliding_share(o[:n], "crashed", WINDOW) for o in outs], axis=0), COLLISION_BAR) \
            if n >= WINDOW else None
        out["training episodes per seed"][a] = [int(len(o)) for o in outs]
    return out


def judge_fig8_6(inp: ClaimInputs) -> Claim:
    rule, rl, base, prof = CLAIM_RULES["8.fig8.6"], inp.rl, inp.base, inp.prof
    nums = collision_numbers(rl, prof)
    fewest = min(min(v) for v in nums["training episodes per seed"].values())
    pre = [learned_check(rl, base, prof, "entropy"),
           point_check("trained.window", f"the fewest training episodes of a run: {fewest} (>= {WINDOW})",
                       fewest >= WINDOW, "a count of the run's episodes")]
    if fewest < WINDOW:
        return rule.judge(nums, [], inp.evidence["fig8.6"], prof.name, prof.seeds, preconditions=pre)
    peaks = nums["tail peak per seed"]

    def peak(key: str, agent: str, direction: str, what: str) -> Check:
        v = peaks[agent]
        return threshold_check(key, f"{LABELS[agent]}: highest {WINDOW}-episode collision ratio late in training "
                                    f"{what} {COLLISION_BAR} (per seed {', '.join(f'{x:.2f}' for x in v)})",
                               v, COLLISION_BAR, direction)

    a = peak("fig8_6.entropy_below_bar", "entropy", "below", "below")
    negative = [peak(f"fig8_6.{g}_struggles", g, "above", "above") for g in ("td", "oa_td") if g in prof.rewards]
    untested = [f"the curves from the end of each run to episode {HORIZON} (this profile trains {fewest}–"
                f"{max(max(v) for v in nums['training episodes per seed'].values())} episodes per run)"] \
        if fewest < HORIZON else []
    return rule.judge(nums, [a], inp.evidence["fig8.6"], prof.name, prof.seeds, preconditions=pre,
                      negative=negative, controls=[a], untested=untested)


# ---- Table 8.3 -----------------------------------------------------------------------------------------------
ORDER = (("entropy", "oa_td"), ("oa_td", "td"))


def _pairs(prof: Ch08Profile) -> list[tuple[str, str]]:
    return [(a, b) for a, b in ORDER if a in prof.rewards and b in prof.rewards]


def _compare(key: str, what: str, x: np.ndarray, y: np.ndarray, a: str, b: str, better: str, fmt: str) -> Check:
    sign = ">" if better == "higher" else "<"
    text = f"{what}: {a} {np.mean(x):{fmt}} vs {b} {np.mean(y):{fmt}} (claim: {a} {sign} {b}; mean over {len(x)} and " \
        f"{len(y)} seeds)"
    return compare_check(key, text, x, y, better=better)


def judge_table8_3(inp: ClaimInputs) -> Claim:
    rule, rl, base, prof = CLAIM_RULES["8.table8.3"], inp.rl, inp.base, inp.prof
    checks, untested = [], []
    for m in prof.test_maps:
        room = MAP_LABELS[m]
        for a, b in _pairs(prof):
            checks.append(_compare(f"{m}.success.{a}_gt_{b}", f"{room}, success", per_seed(rl, a, prof, m,
                                   "reached_ratio"), per_seed(rl, b, prof, m, "reached_ratio"), a, b, "higher", ".2f"))
            sa, sb = (per_seed(rl, g, prof, m, "steps_success_mean") for g in (a, b))
            sa, sb = sa[~np.isnan(sa)], sb[~np.isnan(sb)]
            if not len(sa) or not len(sb):
                untested.append(f"{room}: steps {a} vs {b} (an agent without a success in the room)")
                continue
            checks.append(_compare(f"{m}.steps.{a}_lt_{b}", f"{room}, steps (successes)", sa, sb, a, b, "lower",
                                   ".1f"))
    untested += [f"{MAP_LABELS[m]}: not run at this profile" for m in TEST_MAPS if m not in prof.test_maps]
    ours = {"table (mean over seeds)": table_numbers(rl, prof),
            "random policy success (mean over seeds)": {m: float(random_per_seed(base, prof, m).mean())
                                                        for m in prof.test_maps},
            "success per seed": {m: {a: per_seed(rl, a, prof, m, "reached_ratio").tolist() for a in prof.rewards}
                                 for m in prof.test_maps}}
    return rule.judge(ours, checks, inp.evidence["table8.3"], prof.name, prof.seeds,
                      preconditions=all_learned(rl, base, prof), untested=untested)


# ---- Fig. 8.7 ------------------------------------------------------------------------------------------------
#: (room, outcome, agent, other, better): the comparisons of thesis l. 10576–10617.
FIG8_7 = (("ch8_env1", "crashed", "oa_td", "td", "lower"), ("ch8_env1", "timeout", "oa_td", "td", "higher"),
          *((m, "crashed", "entropy", g, "lower") for m in ("ch8_env2", "ch8_env3") for g in ("oa_td", "td")),
          ("ch8_env2", "timeout", "entropy", "oa_td", "lower"), ("ch8_env3", "timeout", "entropy", "oa_td", "lower"),
          ("ch8_env3", "timeout", "entropy", "td", "lower"))


def judge_fig8_7(inp: ClaimInputs) -> Claim:
    rule, rl, base, prof = CLAIM_RULES["8.fig8.7"], inp.rl, inp.base, inp.prof
    checks, untested = [], []
    for m, o, a, b, better in FIG8_7:
        if m not in prof.test_maps or a not in prof.rewards or b not in prof.rewards:
            untested.append(f"{MAP_LABELS[m]}: {o} {a} vs {b} (not run at this profile)")
            continue
        word = "lt" if better == "lower" else "gt"
        checks.append(_compare(f"{m}.{o}.{a}_{word}_{b}", f"{MAP_LABELS[m]}, {o} share",
                               per_seed(rl, a, prof, m, f"{o}_ratio"), per_seed(rl, b, prof, m, f"{o}_ratio"), a, b,
                               better, ".2f"))
    mean = {m: {a: {k: float(per_seed(rl, a, prof, m, f"{k}_ratio").mean()) for k in OUTCOMES} for a in prof.rewards}
            for m in prof.test_maps}
    return rule.judge({"outcome shares (mean over seeds)": mean}, checks, inp.evidence["fig8.7"], prof.name,
                      prof.seeds, preconditions=all_learned(rl, base, prof), untested=untested)


# ---- Fig. 8.8 ------------------------------------------------------------------------------------------------
def judge_fig8_8(inp: ClaimInputs) -> Claim:
    rule, rl, base, prof = CLAIM_RULES["8.fig8.8"], inp.rl, inp.base, inp.prof
    if not prof.sequence:
        return rule.judge("not run", [], inp.evidence["fig8.8"], prof.name, [],
                          not_run=f"Fig. 8.8's sequence is not run at the {prof.name} profile")
    seed = prof.seeds[0]
    test = rl.metrics(UnitKey("entropy", seed))["test"][TASK]
    k, n = int(test["successes"]), int(test["episodes"])
    pre = [count_check("fig8_8.policy_chains", f"entropy seed {seed} reaches {k} of {n} Env-1 test targets: "
                       f"{k / n:.2f} (all {N_LEGS} in a row: {(k / n) ** N_LEGS:.3f}) against the {CHAIN_BAR:.3f} "
                       f"that {N_LEGS} legs at {CHAIN_LEVEL} need", k, n, CHAIN_BAR, "above", unit="test pairs")]
    runs = {"learned": rl.metrics(UnitKey("entropy", seed))["sequence"],
            "move_base": base.metrics(UnitKey(f"move_base/{TASK}", 0))["sequence"]}
    checks = [point_check(f"fig8_8.{p}_reaches_all", f"{p} reaches {s['n_reached']} of {s['n_targets']} targets",
                          bool(s["all_reached"]), ONE_DRIVE) for p, s in runs.items()]
    learned_, dwa = runs["learned"], runs["move_base"]
    untested = []
    if learned_["all_reached"] and dwa["all_reached"]:
        checks += [point_check("fig8_8.learned_shorter", f"learned {learned_['total_length']:.2f} m <= move_base "
                               f"{dwa['total_length']:.2f} m", learned_["total_length"] <= dwa["total_length"],
                               ONE_DRIVE),
                   point_check("fig8_8.learned_smoother", f"mean |Δω| learned {learned_['mean_abs_dw']:.3f} < "
                               f"move_base {dwa['mean_abs_dw']:.3f} rad/s", learned_["mean_abs_dw"] < dwa["mean_abs_dw"],
                               ONE_DRIVE)]
    else:
        untested.append("(b) path lengths and (c) smoothness: compared only when both reach every target")
    ours = {p: {key: s[key] for key in ("n_reached", "n_targets", "total_length", "total_steps", "mean_abs_dw",
                                        "total_turn")} | {"legs": [leg["outcome"] for leg in s["legs"]]}
            for p, s in runs.items()}
    ours["learned"]["test success, Env-1"] = k / n
    ours["learned"]["chance of five legs in a row"] = (k / n) ** N_LEGS
    return rule.judge(ours, checks, inp.evidence["fig8.8"], prof.name, [seed], preconditions=pre,
                      untested=untested)


# ---- 8.setup -------------------------------------------------------------------------------------------------
def setup_checks(prof: Ch08Profile) -> list[Check]:
    """The 8.setup row: the task's sensors and observation, the reward terms on hand-made cases, the networks, SLAM;
    each a point check of a deterministic computation."""
    from dataclasses import replace

    import gymnasium as gym

    from priorlib.agents.extractors import LidarConvExtractor
    from priorlib.agents.nav_presets import TABLE_8_1
    from priorlib.envs.tasks import task_kwargs
    from priorlib.envs.maps import load_map
    from priorlib.envs.robots import CONTROL_DT
    from priorlib.envs.task import NavConfig
    from priorlib.rewards.navigation import RewardInputs
    from priorlib.slam.grid import FREE, OCCUPIED, OUTSIDE, OccupancyGrid, entropy_eq_8_13_interior
    from priorlib.slam.mapper import SlamConfig

    cfg = NavConfig.from_kwargs(**task_kwargs(TASK))
    env = ch08.single_env(TASK)
    obs_dim = int(np.prod(env.observation_space.shape))
    env.close()
    ext = LidarConvExtractor(gym.spaces.Box(-1, 1, (obs_dim,), np.float32), lidar_beams=ch08.LIDAR_BEAMS)
    f = np.array([False, False])
    inp = RewardInputs(d=np.array([1.9, 1.9]), d_prev=np.array([2.0, 2.0]), heading=np.zeros(2),
                       min_range=np.array([0.5, 0.7]), reached=f, crashed=f, timeout=f)
    r_td, r_oa = ch08.reward("td").shaping(inp), ch08.reward("oa_td").shaping(inp)
    grid = OccupancyGrid((0.0, 0.0), 0.05, (1, 5))  # cells: unknown, unknown, occupied 0.9, free 0.1, outside
    grid.visits[0, 0, 2:4], grid.hits[0, 0, 2:4] = 10, (9, 1)
    truth = np.array([[FREE, FREE, OCCUPIED, FREE, OUTSIDE]], dtype=np.int8)
    h = float(entropy_eq_8_13_interior(grid, truth))
    expect = (2 * 0.5 * np.log(0.5) + 0.1 * np.log(0.1) + 0.1 * np.log(0.1)) / 4   # occupied: (1 − p) ln(1 − p)
    slam = SlamConfig.from_kwargs(**ch08.slam_config("entropy"))
    rbpf = SlamConfig.from_kwargs(**ch08.slam_config("entropy_rbpf"))
    ddpg = ch08.agent_config(replace(prof, algo="ddpg"))
    spec = load_map("ch8_env1")
    rows = (
        ("setup.observation", "observation 104-D: 100 beams over 360° at 3 m + target + previous action",
         obs_dim == 104 and (cfg.lidar_beams, cfg.lidar_fov_deg, cfg.lidar_max_range) == (100, 360.0, 3.0)),
        ("setup.control_rate", "10 Hz control", bool(np.isclose(CONTROL_DT, 0.1))),
        ("setup.convolutions", "Fig. 8.2 convolutions: 100 → 48 → 23 → 11 positions × 8 filters + 4 = 92 features",
         ext.conv_lengths == (100, 48, 23, 11) and ext.features_dim == 92),
        ("setup.reward_td", "TD (8.11) = 10 × (d_{t−1} − d_t) = 1.0", bool(np.allclose(r_td, [1.0, 1.0]))),
        ("setup.reward_oa", "OA (8.12) = −0.05 / d² only within 0.6 m",
         bool(np.allclose(r_oa, [1.0 - 0.05 / 0.25, 1.0]))),
        ("setup.reward_entropy", "r3_int (8.13, interior mean) on 2 unknown, 1 occupied (0.9), 1 free (0.1) cells, "
         "≤ 0; λ_H = +1 (penalty)", bool(np.isclose(h, expect)) and h <= 0 and ch08.map_weight("entropy") == 1.0
         and ch08.map_weight("entropy_literal") == -1.0),
        ("setup.slam", "SLAM 5 cm cells, occupancy threshold 0.65 (both mapping modes); the RBPF variant maps with "
         "the RBPF", all((c.resolution, c.occupancy_threshold) == (0.05, 0.65) for c in (slam, rbpf))
         and (slam.mode, rbpf.mode) == ("known_pose", "rbpf")),
        ("setup.env1_size", "Env-1 4.5 m × 4 m", tuple(spec.size) == (4.5, 4.0)),
        ("setup.test_pairs", f"{prof.test_pairs} fixed test pairs per room (the thesis: 100)", prof.test_pairs == 100),
        ("setup.ddpg", "algo='ddpg' trains Table 8.1's DDPG: actor 1e-3, critic 1e-4, L2 1e-2, γ 0.99, τ 1e-3, OU "
         "σ 0.2 θ 0.15, batch 64, actor / critic 256-128",
         (ddpg.algo, ddpg.learning_rate, ddpg.critic_learning_rate, ddpg.critic_l2, ddpg.gamma, ddpg.tau,
          ddpg.action_noise, ddpg.noise_sigma, ddpg.noise_theta, ddpg.batch_size, tuple(ddpg.net_arch))
         == ("ddpg", 1e-3, 1e-4, 1e-2, 0.99, 1e-3, "ou", 0.2, 0.15, 64, (256, 128)) and TABLE_8_1["noise_dt"] == 1.0),
    )
    return [point_check(key, text, bool(ok), CONFIG) for key, text, ok in rows]


def measured_beside(rl: Any, prof: Ch08Profile) -> dict[str, Any]:
    """What the run measured beside the deviations (reported, not judged): the entropy agents' map term per step,
    the E8.5 replay of the map reward (true pose vs RBPF) and the twin transfer of the showcase policy."""
    if rl is None or "entropy" not in prof.rewards:
        return {}
    out: dict[str, Any] = {"entropy map term per step (mean over seeds)": float(np.mean(
        [rl.metrics(UnitKey("entropy", s))["map_term_mean"] or 0.0 for s in prof.seeds]))}
    show = rl.metrics(UnitKey("entropy", prof.seeds[0]))
    if "replay" in show:
        r = show["replay"]
        out["E8.5 replay"] = {"episodes": r["episodes"], "steps": r["steps"], "window": r["window"],
                              **{q: {"per step": qv["per_step"], "per window": qv["per_window"]}
                                 for q, qv in r.get("quantities", {"r3_int": r}).items()}}
    if "transfer" in show:
        t = show["transfer"]
        out["transfer"] = {b: {o: t[b]["outcomes"].count(o) for o in OUTCOMES} for b in ("2d", "pybullet")} | {
            "path gap mean m": float(np.mean(t["gap_mean_m"])), "path gap max m": float(np.max(t["gap_max_m"]))}
    return out


def judge_setup(inp: ClaimInputs) -> Claim:
    prof = inp.prof
    checks = setup_checks(prof)
    ours = {"checks": {c.key: c.holds for c in checks}} | measured_beside(inp.records.get("rl"), prof)
    return CLAIM_RULES["8.setup"].judge(ours, checks, "priorlib/experiments/ch08_claims.py (setup_checks)",
                                        prof.name, prof.seeds, untested=list(ch08.deviations(prof)))


JUDGES = {"8.setup": judge_setup, "8.fig8.6": judge_fig8_6, "8.table8.3": judge_table8_3, "8.fig8.7": judge_fig8_7,
          "8.fig8.8": judge_fig8_8}
