"""Chapter 6's claims: the rows ``6.*`` of ``claims.md`` (and ``6.fig6.13``, a row of our own), each judged by
graded checks (:mod:`priorlib.report.checks`) on per-seed values.

Rules version 2 (issue 31) replaced the point comparisons of means over seeds of version 1 with graded checks, the
"at least one agent learned" preconditions with a declared :data:`LEARNED` rule for each compared agent, the
``inconclusive`` of conditions that did not run with ``not_run``, and dropped 6.fig6.12's G5D steps bar (the thesis
states none). It was written after the published default run had been seen: its rows read post hoc until a run on
fresh seeds confirms them.

Each rule quotes the line of ``thesis.txt`` it judges (``thesis_lines``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from priorlib.experiments.ch06 import (METHODS, NAV_REWARD, PROFILES, RHO_MIN, RL_ALGOS, T_MIN, THESIS_PC_RANGES,
                                       Ch06Profile, _e1_key, agent_config, auc, auc_summary, best_k, data_env,
                                       is_grid, make_env, seed_curves, srl_config)
from priorlib.experiments.ch06_profile import GRID_ENVS, deviations
from priorlib.report.checks import (Check, LearnedRule, all_of, any_of, compare_check, point_check,
                                    threshold_check)
from priorlib.report.claims import Claim, ClaimRule
from priorlib.report.store import UnitKey, condition

RULES_VERSION = 3

#: The learned precondition of every ordering of agents: each compared agent beats the random policy.
LEARNED = LearnedRule(margin=0.2, metric="greedy success from the test starts (per seed)", seeds="every RL seed",
                      baseline="the uniform random policy on the same starts (the top of the Wilson 95 % interval "
                               "of its share of starts reached)")
#: The least share of a grid's cells the held-out observations must score for the grid metrics to mean anything.
MIN_CELL_SHARE = 0.5
ACTION_BARS = {"decoder_accuracy": ("above", 0.99), "silhouette_actions": ("above", 0.5),
               "silhouette_transitions": ("above", 0.5), "procrustes_disparity": ("below", 0.10)}
CONTRASTIVE, NON_CONTRASTIVE = ("ours", "mdp_h", "jsae_c"), ("d_mdp", "jsae")
NEAR_COLLAPSE = 0.1      # JSAE's spread below this share of ours' (Fig. 6.13d)
ROBUST_SUCCESS = 0.95    # "robust to distractors": greedy success with G5D's three distractors
G5_OPTIMAL_STEPS = 4.17  # mean shortest path from a uniform start in the 5 × 5 grid (reported, not judged)
DETERMINISTIC = "a deterministic construction check (no run, no seed)"
COUNTED = "a count of the stored units (deterministic)"


def _per_seed(rec: Any, method: str, env_name: str, key: str, seeds: Any) -> np.ndarray:
    return np.array([float(rec.metrics(_e1_key(method, env_name, s))[key]) for s in seeds])


def _ran(rec: Any, methods: Any, env_name: str, seeds: Any) -> list[str]:
    """The (method, seed) units of ``env_name`` missing from ``rec``."""
    return [str(_e1_key(m, env_name, s)) for m in methods for s in seeds if not rec.done(_e1_key(m, env_name, s))]


def _not_run(env_name: str, prof: Ch06Profile, what: str = "representations") -> str:
    return f"{env_name}'s {what} are not trained at the {prof.name} profile"


# ----------------------------------------------------------------------------- 6.setup
SETUP_LINES = (7946, 7964, 7970, 7976, 7980, 7990, 7994, 8000, 8075, 8077, 8079, 8080, 8082, 8120, 8128, 8131)


def setup_checks(prof: Ch06Profile) -> list[Check]:
    """The 6.setup row: the grids, Eq. 6.13 at hand-picked cells, the arena, Eq. 6.14 on hand-made cases, Tables 6.1
    and 6.2 — each a deterministic construction check."""
    from priorlib.rewards.navigation import RewardInputs, make_reward

    grids = {e: make_env(e) for e in GRID_ENVS}
    shapes = all(g.observation_space["image"].shape == (50, 50, 3) and g.observation_space["image"].dtype == np.uint8
                 for g in grids.values())
    g6 = grids["g6"]
    g6.reset(options={"cell": (0, 5)})
    _, r_move, *_ = g6.step(3)                                         # right to (1, 5): −(4 + 5) / 10
    g6.reset(options={"cell": (4, 0)})
    _, r_goal, term, _, info = g6.step(3)                              # right onto the target (5, 0)
    arenas = {e: make_env(e) for e in ("arena3", "arena8")}
    f, t = np.array([False]), np.array([True])
    rew = make_reward(NAV_REWARD)

    def r(**kw: Any) -> float:
        base = dict(d=np.array([2.0]), d_prev=np.array([2.1]), heading=np.zeros(1), min_range=np.array([np.inf]),
                    reached=f, crashed=f, timeout=f)
        return float(rew(RewardInputs(**{**base, **kw}))[0])

    cfg = srl_config(PROFILES["full"], "ours", "g14", 0)
    td3, dqn = agent_config("td3_latent"), agent_config("dqn_mdph")
    rows = [
        ("grids.images", "grids: 50 × 50 × 3 uint8 images", shapes),
        ("grids.actions", "actions: 4 (6 × 6), 8 (14 × 14), 4 (5 × 5) (thesis l. 7964–7980)",
         [grids[e].action_space.n for e in GRID_ENVS] == [4, 8, 4]),
        ("grids.distractors", "5 × 5: 3 moving distractors in RL, none in the representation data (thesis l. 7980)",
         grids["g5d"].cfg.distractors == 3 and data_env(prof, "g5d").cfg.distractors == 0),
        ("reward.eq6_13", "Eq. 6.13: −0.9 for (0, 5) → (1, 5) in 6 × 6; +1 and the end on the target",
         bool(np.isclose(r_move, -0.9)) and r_goal == 1.0 and term and info.get("outcome") == "reached"),
        ("arena.camera_actions", "arena: 48 × 48 × 3 camera, 3 and 8 actions (thesis l. 7990–7994)",
         all(a.observation_space["camera"].shape == (48, 48, 3) for a in arenas.values())
         and [arenas[e].action_space.n for e in ("arena3", "arena8")] == [3, 8]),
        ("reward.eq6_14", "Eq. 6.14: +1 reached, −10 crashed, −0.05 · d otherwise",
         (r(reached=t), r(crashed=t), r()) == (1.0, -10.0, -0.1)),
        ("table6_1", "Table 6.1: latent state 10, latent action 5; Adam 5e-4, batch 256, 100 epochs in full",
         (cfg.state_dim, cfg.action_dim, cfg.learning_rate, cfg.batch_size, cfg.epochs) == (10, 5, 5e-4, 256, 100)),
        ("table6_2.td3", "Table 6.2, TD3: 2 × 256, lr 5e-4 / 5e-4, batch 64, σ 0.35",
         (td3.net_arch, td3.learning_rate, td3.critic_learning_rate, td3.batch_size, td3.noise_sigma) ==
         ((256, 256), 5e-4, 5e-4, 64, 0.35)),
        ("table6_2.dqn", "Table 6.2, DQN: lr 5e-4, batch 64, ε 0.25 throughout",
         (dqn.learning_rate, dqn.batch_size, dqn.exploration_final_eps, dqn.extra.get("exploration_initial_eps")) ==
         (5e-4, 64, 0.25, 0.25)),
    ]
    for env in (*grids.values(), *arenas.values()):
        env.close()
    return [point_check(k, text, ok, DETERMINISTIC) for k, text, ok in rows]


# ----------------------------------------------------------------------------- the rules
CLAIM_RULES = {r.id: r for r in (
    ClaimRule("6.setup", "setup", "RGB 50x50 observations; mazes 6x6/4 actions, 14x14/8 actions, 5x5/4 actions with "
              "up to 3 moving distractors; reward 6.13 (bonus at goal, -eta * normalised Manhattan distance); latent "
              "state 10, latent action 5; lr 5e-4, batch 256, 100 epochs, Adam; robot nav: camera 48x48, 3 and 8 "
              "discrete actions, reward 6.14", "setup",
              "thesis l. 7946–8134 (§6.5, Eqs 6.13 and 6.14, Tables 6.1 and 6.2): every construction check holds (each "
              "a deterministic check of the code, no run); the profile's departures from the thesis "
              "(ch06_profile.deviations: fewer epochs, fewer environments, a narrower encoder or fewer agent seeds) "
              "are stated as untested parts (partial); reproduced only at a profile without departures",
              thesis_lines=SETUP_LINES),
    ClaimRule("6.fig6.10", "result", "PCA of latent states (14x14): ours and MDP-H recover the grid; DeepMDP "
              "partially; JSAE fails, also with the contrastive loss (Fig. 6.10)",
              "ours and MDP-H recover the grid; D-MDP partially; JSAE and JSAE-C do not",
              f"thesis l. 8154–8158 (\"Only our approach and [87] can retrieve the underlying grid structure ... the "
              f"Deep MDP can still retrieve a partial structure, while the JSAE struggles even with the addition of "
              f"the contrastive loss\"). G14, held-out observations, per seed: trustworthiness T (cell means, 4 "
              f"neighbours) and Spearman ρ of pairwise distances; 'recovers' = T above {T_MIN} and ρ above "
              f"{RHO_MIN}, each a threshold check on the seeds' IQM interval. Checks: (1) ours recovers (T, ρ), (2) "
              f"MDP-H recovers (T, ρ), (3) D-MDP's T below ours' and below MDP-H's (IQM-difference intervals), (4) "
              f"D-MDP's ρ above 0 (some structure: a random embedding's ρ is 0); negative, counted only when ours or "
              f"MDP-H recovers (positive control): (5) JSAE and (6) JSAE-C do not recover (T below {T_MIN} or ρ below "
              f"{RHO_MIN}). Reproduced when all hold",
              precondition=f"all five methods ran on G14 on every seed and each unit's held-out observations score "
                           f"at least {MIN_CELL_SHARE:.0%} of the grid's 196 cells (the metrics need the grid covered)",
              thesis_lines=(8154, 8156, 8158)),
    ClaimRule("6.fig6.11", "result", "learned latent actions and latent transitions resemble the true grid moves "
              "(Fig. 6.11)", "latent actions and transitions resemble the true moves",
              "thesis l. 8162–8166 (\"The latent transitions resemble the true transitions of the agent in the "
              "grid-world\"). G14, ours, over every cell × action, per seed, threshold checks on the seeds' IQM "
              "interval: (1) decoder accuracy above 0.99, (2) silhouette of ψe(s̄, a) by action above 0.5, (3) "
              "silhouette of ΔT̄ by action above 0.5, (4) Procrustes disparity of the per-action mean ΔT̄ (own 2-PC "
              "projection) against the true (dx, dy) below 0.10. Reproduced when all hold",
              precondition="ours ran on G14 on every seed (its every cell × action is scored by construction)",
              thesis_lines=(8162, 8164, 8166)),
    ClaimRule("6.fig6.12", "result", "steps to goal over training: latent TD3 policy converges faster than DQN once "
              "the maze and action set grow (14x14, 8 actions); robust to distractors (Fig. 6.12)",
              "TD3 faster than DQN on 14 × 14; robust to distractors",
              "thesis l. 8172–8180 (\"As soon as the state and action space grows, e.g. maze 14x14 with eight "
              "actions, the latent policy outperforms the DQN policy in terms of convergence speed\") and l. "
              "8592–8594 (\"more robust against noise, disturbances, and untrained features (see Figure 6.12c)\"). "
              "Training-episode length in 50 env-step bins by end step (a bin where no episode ended takes the value "
              "of the episode spanning it), each seed scored by its mean (AUC, lower is better). Checks: (1) G14: "
              "TD3's AUC below DQN's over the best 3 seeds of each (the thesis's view), (2) G14: the same over every "
              "seed (IQM-difference intervals), (3) G5D: TD3's best 3 seeds (by G5D AUC) reach the target greedily, "
              f"with the three distractors, from above {ROBUST_SUCCESS:.0%} of the test starts (threshold on the "
              "seeds' interval; no steps bar: the thesis states none). G6 is reported, not judged (the thesis "
              "claims nothing there). Reproduced when all hold",
              precondition="G14's ordering needs both agents to learn G14: " + LEARNED.text,
              thesis_lines=(8172, 8178, 8180, 8592, 8594)),
    ClaimRule("6.fig6.13", "result", "robot navigation (3 actions), first 3 PCs of the learned states: ours is smooth "
              "and follows the reward; the contrastive-loss methods (ours, MDP-H, JSAE-C) learn better "
              "representations, JSAE nearly collapses (Fig. 6.13; no row of claims.md)",
              "contrastive methods better; JSAE near-collapsed (PC ranges ±0.06 against ours' ±30)",
              "thesis l. 8197–8214 (\"our approach can learn a valid state representation resembling the "
              "underlying state space ... the methods employing a contrastive loss tend to improve the quality of the "
              "learned representation\"). Arena, 3 actions, held-out observations, per seed: (1) ours' KNN-MSE of "
              "(x, y) (k = 20) below its chance level (two random held-out positions, 2 Σ var), (2) the contrastive "
              "methods' mean KNN-MSE (ours, MDP-H, JSAE-C) below D-MDP's and JSAE's, (3) spread(JSAE) below "
              f"{NEAR_COLLAPSE} × spread(ours), (4) GTC of (x, y, θ) of ours above D-MDP's; each graded on the "
              "seeds' interval. Reproduced when all hold; the first three PCs' ranges are reported beside the "
              "thesis's",
              precondition="all five methods ran on the 3-action arena on every seed",
              thesis_lines=(8197, 8199, 8201, 8205, 8207, 8209, 8214)),
    ClaimRule("6.fig6.14", "result", "robot navigation (3 and 8 actions): latent policy above DQN in success ratio "
              "(Fig. 6.14)", "latent TD3 above DQN with 3 and 8 actions",
              "thesis l. 8222–8224 (\"In both cases, the latent policy outperforms the DQN policy in terms of the "
              "average success ratio over training\"). Share of training episodes reaching the target in 50 "
              "env-step bins (filled as Fig. 6.12's), each seed scored by its mean (AUC, higher is better): with 3 "
              "and with 8 actions, (1) TD3's AUC above DQN's over the best 3 seeds of each, (2) the same over every "
              "seed (IQM-difference intervals). Reproduced when all four hold; not run where the arena agents are "
              "not trained",
              precondition="in each arena both agents learn: " + LEARNED.text,
              thesis_lines=(8222, 8224)),
)}


# ----------------------------------------------------------------------------- the judges
def judge_setup(inp: Any) -> Claim:
    prof = inp.prof
    checks = setup_checks(prof)
    dev = list(deviations(prof))
    return CLAIM_RULES["6.setup"].judge({"checks": {c.key: c.holds for c in checks}, "deviations": dev}, checks,
                                        "priorlib/experiments/ch06_claims.py (setup_checks)", prof.name, prof.seeds,
                                        untested=dev)


def _recovers(rec: Any, m: str, seeds: Any) -> tuple[Check, Check]:
    t, rho = (_per_seed(rec, m, "g14", k, seeds) for k in ("trustworthiness", "rank_correlation"))
    return (threshold_check(f"{m}.trustworthiness", f"{m}: T {t.mean():.3f} above {T_MIN} (mean of {len(t)} seeds)",
                            t, T_MIN, "above"),
            threshold_check(f"{m}.rank_correlation", f"{m}: ρ {rho.mean():.3f} above {RHO_MIN} (mean of {len(rho)} "
                            "seeds)", rho, RHO_MIN, "above"))


def _not_recovered(rec: Any, m: str, seeds: Any) -> Check:
    t, rho = (_per_seed(rec, m, "g14", k, seeds) for k in ("trustworthiness", "rank_correlation"))
    parts = [threshold_check(f"{m}.t_below", f"{m}: T {t.mean():.3f} below {T_MIN}", t, T_MIN, "below"),
             threshold_check(f"{m}.rho_below", f"{m}: ρ {rho.mean():.3f} below {RHO_MIN}", rho, RHO_MIN, "below")]
    return any_of(f"{m}.not_recovered", f"{m} does not recover the grid: T {t.mean():.3f} below {T_MIN} or ρ "
                  f"{rho.mean():.3f} below {RHO_MIN}", parts)


def judge_fig6_10(inp: Any) -> Claim:
    rule, prof, ev = CLAIM_RULES["6.fig6.10"], inp.prof, inp.evidence["fig6.10"]
    if "g14" not in prof.envs:
        return rule.judge("not run", [], ev, prof.name, prof.seeds, not_run=_not_run("G14", prof))
    rec, seeds = inp.srl, prof.seeds
    missing = _ran(rec, METHODS, "g14", seeds)
    cells = [] if missing else [int(rec.metrics(_e1_key(m, "g14", s)).get("cells_scored", 0)) for m in METHODS
                                for s in seeds]
    pre = [point_check("g14.ran_and_covered", f"G14: {len(METHODS) * len(seeds) - len(missing)} of "
                       f"{len(METHODS) * len(seeds)} units ran" + (f", scoring {min(cells)}–{max(cells)} of 196 cells"
                                                                   if cells else f" (missing {', '.join(missing)})"),
                       not missing and min(cells) >= MIN_CELL_SHARE * 196, COUNTED)]
    if missing:
        return rule.judge({"missing units": missing}, [], ev, prof.name, seeds, preconditions=pre)
    per = {m: {k: _per_seed(rec, m, "g14", k, seeds).tolist() for k in ("trustworthiness", "rank_correlation",
                                                                          "spread")} for m in METHODS}
    score = {m: {k: float(np.mean(v)) for k, v in d.items()} for m, d in per.items()}
    ours, mdph = _recovers(rec, "ours", seeds), _recovers(rec, "mdp_h", seeds)
    t = {m: np.asarray(per[m]["trustworthiness"]) for m in METHODS}
    rho_d = np.asarray(per["d_mdp"]["rank_correlation"])
    checks = [*ours, *mdph,
              compare_check("d_mdp.t_below_ours", f"T: D-MDP {t['d_mdp'].mean():.3f} below ours "
                            f"{t['ours'].mean():.3f}", t["d_mdp"], t["ours"], better="lower"),
              compare_check("d_mdp.t_below_mdp_h", f"T: D-MDP {t['d_mdp'].mean():.3f} below MDP-H "
                            f"{t['mdp_h'].mean():.3f}", t["d_mdp"], t["mdp_h"], better="lower"),
              threshold_check("d_mdp.some_structure", f"D-MDP keeps some structure: ρ {rho_d.mean():.3f} above 0",
                              rho_d, 0.0, "above")]
    negative = [_not_recovered(rec, "jsae", seeds), _not_recovered(rec, "jsae_c", seeds)]
    controls = [any_of("control.ours_or_mdp_h_recovers", "ours or MDP-H recovers the grid (T and ρ above the bars)",
                       [all_of("ours.recovers", "ours: T and ρ above the bars", list(ours)),
                        all_of("mdp_h.recovers", "MDP-H: T and ρ above the bars", list(mdph))])]
    return rule.judge({"per seed": per, "mean over seeds": score}, checks, ev, prof.name, seeds,
                      preconditions=pre, negative=negative, controls=controls)


def judge_fig6_11(inp: Any) -> Claim:
    rule, prof, ev = CLAIM_RULES["6.fig6.11"], inp.prof, inp.evidence["fig6.11"]
    if "g14" not in prof.envs:
        return rule.judge("not run", [], ev, prof.name, prof.seeds, not_run=_not_run("G14", prof))
    rec, seeds = inp.srl, prof.seeds
    missing = _ran(rec, ("ours",), "g14", seeds)
    pre = [point_check("g14.ours_ran", f"ours on G14: {len(seeds) - len(missing)} of {len(seeds)} seeds ran",
                       not missing, COUNTED)]
    if missing:
        return rule.judge({"missing units": missing}, [], ev, prof.name, seeds, preconditions=pre)
    per = {k: _per_seed(rec, "ours", "g14", k, seeds) for k in ACTION_BARS}
    checks = [threshold_check(k, f"{k} {per[k].mean():.3f} {way} {bar} (mean of {len(seeds)} seeds)", per[k], bar,
                              way) for k, (way, bar) in ACTION_BARS.items()]
    return rule.judge({"per seed": {k: v.tolist() for k, v in per.items()},
                       "mean over seeds": {k: float(v.mean()) for k, v in per.items()}}, checks, ev, prof.name, seeds,
                      preconditions=pre)


def knn_chance(xy: np.ndarray) -> float:
    """KNN-MSE's chance level: the mean squared distance between two random held-out positions, 2 Σ var."""
    return float(2 * np.asarray(xy, float).var(axis=0).sum())


def judge_fig6_13(inp: Any) -> Claim:
    rule, prof, ev = CLAIM_RULES["6.fig6.13"], inp.prof, inp.evidence["fig6.13"]
    if "arena3" not in prof.envs:
        return rule.judge("not run", [], ev, prof.name, prof.seeds, not_run=_not_run("the 3-action arena", prof))
    rec, seeds = inp.srl, prof.seeds
    missing = _ran(rec, METHODS, "arena3", seeds)
    pre = [point_check("arena3.ran", f"arena3: {len(METHODS) * len(seeds) - len(missing)} of "
                       f"{len(METHODS) * len(seeds)} units ran", not missing, COUNTED)]
    if missing:
        return rule.judge({"missing units": missing}, [], ev, prof.name, seeds, preconditions=pre)
    per = {m: {k: np.array([float(rec.metrics(_e1_key(m, "arena3", s))[k]) for s in seeds])
               for k in ("knn_mse_xy", "gtc_pose", "spread")} for m in METHODS}
    chance = np.array([knn_chance(rec.curve(_e1_key("ours", "arena3", s), "true_states")[:, :2]) for s in seeds])
    knn_c = np.mean([per[m]["knn_mse_xy"] for m in CONTRASTIVE], axis=0)        # per seed, over the methods
    knn_n = np.mean([per[m]["knn_mse_xy"] for m in NON_CONTRASTIVE], axis=0)
    ratio = per["jsae"]["spread"] / per["ours"]["spread"]
    go, gd = per["ours"]["gtc_pose"], per["d_mdp"]["gtc_pose"]
    checks = [compare_check("ours.knn_below_chance", f"KNN-MSE(x, y): ours {per['ours']['knn_mse_xy'].mean():.2f} "
                            f"below chance {chance.mean():.2f} m²", per["ours"]["knn_mse_xy"], chance, better="lower"),
              compare_check("contrastive.knn_below_others", f"KNN-MSE(x, y): contrastive {knn_c.mean():.2f} below "
                            f"the others {knn_n.mean():.2f} m²", knn_c, knn_n, better="lower"),
              threshold_check("jsae.near_collapse", f"JSAE's spread {per['jsae']['spread'].mean():.3g} is "
                              f"{ratio.mean():.3f} × ours' {per['ours']['spread'].mean():.3g}, below {NEAR_COLLAPSE}",
                              ratio, NEAR_COLLAPSE, "below"),
              compare_check("ours.gtc_above_d_mdp", f"GTC(pose): ours {go.mean():.3f} above D-MDP {gd.mean():.3f}",
                            go, gd, better="higher")]
    ranges = {m: np.mean([rec.metrics(_e1_key(m, "arena3", s))["pc_ranges"] for s in seeds], axis=0).tolist()
              for m in METHODS}
    ours = {"per seed": {m: {k: v.tolist() for k, v in d.items()} for m, d in per.items()},
            "mean over seeds": {m: {k: float(v.mean()) for k, v in d.items()} for m, d in per.items()},
            "knn_mse_chance_m2": float(chance.mean()), "pc_ranges": ranges,
            "thesis_pc_ranges": {m: [list(r) for r in v] for m, v in THESIS_PC_RANGES.items()}}
    return rule.judge(ours, checks, ev, prof.name, seeds, preconditions=pre)


# ---- E2 ---------------------------------------------------------------------------------------------------------
def random_outcomes(rnd: Any, env_name: str, prof: Ch06Profile) -> np.ndarray:
    """The random policy's greedy test as per-start outcomes (1 reached, 0 not), from its stored share."""
    n = prof.eval_starts
    k = int(round(float(rnd.metrics(UnitKey(env_name, 0))["test_success"]) * n))
    return np.r_[np.ones(k), np.zeros(n - k)]


def _success(rl: Any, algo: str, env_name: str, seeds: Any) -> np.ndarray:
    return np.array([float(rl.metrics(UnitKey(condition(algo, env_name), s))["test_success"]) for s in seeds])


def learned_checks(rl: Any, rnd: Any, prof: Ch06Profile, envs: Any) -> list[Check]:
    """:data:`LEARNED` for each agent in each of ``envs``."""
    checks = []
    for e in envs:
        out = random_outcomes(rnd, e, prof)
        checks += [LEARNED.check_share(f"learned.{a}.{e}", _success(rl, a, e, prof.rl_seeds), int(out.sum()), len(out),
                                       label=f"{e}, {a} greedy success") for a in RL_ALGOS]
    return checks


def auc_checks(rl: Any, prof: Ch06Profile, env_name: str) -> list[Check]:
    """TD3 better than DQN in ``env_name``'s AUC: over each agent's best k seeds and over every seed."""
    lower = is_grid(env_name)
    a = {algo: auc(seed_curves(rl, algo, env_name, prof)) for algo in ("td3_latent", "dqn_mdph")}
    best = {algo: v[best_k(v, prof.best_k, lower)] for algo, v in a.items()}
    better, unit, word = ("lower", " steps", "below") if lower else ("higher", "", "above")
    return [compare_check(f"{env_name}.auc_best{prof.best_k}", f"{env_name}, best {prof.best_k} seeds: TD3's AUC "
                          f"{best['td3_latent'].mean():.3g}{unit} {word} DQN's {best['dqn_mdph'].mean():.3g}",
                          best["td3_latent"], best["dqn_mdph"], better=better),
            compare_check(f"{env_name}.auc_all", f"{env_name}, all {len(prof.rl_seeds)} seeds: TD3's AUC "
                          f"{a['td3_latent'].mean():.3g}{unit} {word} DQN's {a['dqn_mdph'].mean():.3g} (means)",
                          a["td3_latent"], a["dqn_mdph"], better=better)]


def _e2_ours(rl: Any, rnd: Any, prof: Ch06Profile, envs: Any) -> dict[str, Any]:
    return {"auc": {e: auc_summary(rl, e, prof) for e in envs},
            "greedy_success": {e: {a: _success(rl, a, e, prof.rl_seeds).tolist() for a in RL_ALGOS} for e in envs},
            "random_success": {e: float(rnd.metrics(UnitKey(e, 0))["test_success"]) for e in envs}}


def judge_fig6_12(inp: Any) -> Claim:
    rule, prof, ev = CLAIM_RULES["6.fig6.12"], inp.prof, inp.evidence["fig6.12"]
    missing = [e for e in ("g14", "g5d") if e not in prof.rl_envs]
    if missing:
        return rule.judge("not run", [], ev, prof.name, prof.rl_seeds,
                          not_run=f"the agents are not trained in {', '.join(missing)} at the {prof.name} profile")
    rl, rnd = inp.rl, inp.rnd
    pre = learned_checks(rl, rnd, prof, ("g14",))
    a5 = auc(seed_curves(rl, "td3_latent", "g5d", prof))
    best5 = [prof.rl_seeds[i] for i in best_k(a5, prof.best_k, True)]
    ok5 = _success(rl, "td3_latent", "g5d", best5)
    steps5 = [float(rl.metrics(UnitKey(condition("td3_latent", "g5d"), s))["test_mean_steps"]) for s in best5]
    checks = [*auc_checks(rl, prof, "g14"),
              threshold_check("g5d.td3_robust", f"G5D with three distractors: TD3's best {len(best5)} seeds reach the "
                              f"target from {ok5.mean():.0%} of the starts (mean), above {ROBUST_SUCCESS:.0%}",
                              ok5, ROBUST_SUCCESS, "above")]
    ours = _e2_ours(rl, rnd, prof, [e for e in GRID_ENVS if e in prof.rl_envs])
    ours["g5d_td3_best"] = {"seeds": best5, "success": ok5.tolist(), "mean_steps": steps5,
                            "optimal_mean_steps": G5_OPTIMAL_STEPS}
    return rule.judge(ours, checks, ev, prof.name, prof.rl_seeds, preconditions=pre)


def judge_fig6_14(inp: Any) -> Claim:
    rule, prof, ev = CLAIM_RULES["6.fig6.14"], inp.prof, inp.evidence["fig6.14"]
    envs = ("arena3", "arena8")
    missing = [e for e in envs if e not in prof.rl_envs]
    if missing:
        return rule.judge("not run", [], ev, prof.name, prof.rl_seeds,
                          not_run=f"the agents are not trained in {', '.join(missing)} at the {prof.name} profile")
    rl, rnd = inp.rl, inp.rnd
    checks = [c for e in envs for c in auc_checks(rl, prof, e)]
    return rule.judge(_e2_ours(rl, rnd, prof, envs), checks, ev, prof.name, prof.rl_seeds,
                      preconditions=learned_checks(rl, rnd, prof, envs))


JUDGES = {"6.setup": judge_setup, "6.fig6.10": judge_fig6_10, "6.fig6.11": judge_fig6_11,
          "6.fig6.12": judge_fig6_12, "6.fig6.13": judge_fig6_13, "6.fig6.14": judge_fig6_14}
