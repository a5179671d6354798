"""Chapter 3 claim rules: ``3.ex3.1``, ``3.ex3.3``, ``3.priors`` and ``3.sb3_vs_zoo``, each against the thesis lines
it judges (or, for the peer check, against RL-Zoo's published table), decided by graded checks
(:mod:`priorlib.report.checks`).

``3.ex3.1`` (a count on a built grid) and ``3.priors`` (each loss against its value computed by hand) are setup
rows: point checks of deterministic computations. ``3.ex3.3`` and ``3.sb3_vs_zoo`` are result rows graded over
seeds.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th

from priorlib.experiments.ch03 import (DEVIATIONS, GRID_LEARNERS, GRID_REWARDS, ZOO_PUBLISHED, Ch03Profile,
                                       convergence_episodes, deviations, zoo_rows)
from priorlib.experiments.contract import ClaimRule, ExperimentRecord, condition
from priorlib.report import Claim
from priorlib.report.checks import Check, LearnedRule, compare_check, point_check, threshold_check
from priorlib.srl import losses as L
from priorlib.stats import aggregate

RULES_VERSION = 2

#: Why a bare point comparison is enough for the setup rows.
DETERMINISTIC = "a deterministic computation (no sampling, no seeds)"
#: 3.ex3.3 precondition: the run can show which reward converges sooner only if the learner converged at all.
OBSERVED = "an observed fact of the run's seeds (a learner converged on some seed or did not)"
#: 3.sb3_vs_zoo: "reaches RL-Zoo's score" = our IQM lies above RL-Zoo's published mean less its published standard
#: deviation over evaluation episodes (a run that scores within one episode-spread of RL-Zoo's); where RL-Zoo
#: publishes a spread of 0 (CartPole at its cap of 500), 1 % of the mean.
ZOO_FLOOR_SHARE = 0.01
#: 3.sb3_vs_zoo precondition: each algorithm's deterministic evaluation beats a uniform random policy on the same
#: evaluation episodes.
LEARNED = LearnedRule(0.0, "deterministic evaluation return (mean over the evaluation episodes of each seed)",
                      seeds="every seed", baseline="the uniform random policy on the same evaluation episodes")


def zoo_bar(z: dict[str, Any]) -> float:
    """The score our IQM must lie above to "reach" RL-Zoo's published one."""
    return float(z["mean"] - max(z["std"], ZOO_FLOOR_SHARE * abs(z["mean"])))


CLAIM_RULES = {r.id: r for r in (
    ClaimRule("3.ex3.1", "setup", "a 2-D navigation task discretised into 25 tiers per dimension has 625 states", 625,
              "thesis l. 5114-5115 (twenty-five tiers per dimension generate 25^2 = 625 states): the 25 x 25 "
              "grid-world we build has exactly 625 states (a point check of a construction)",
              thesis_lines=(5114, 5115)),
    ClaimRule("3.ex3.3", "result", "on a grid-world, a dense reward (negative Manhattan distance to the target) learns "
              "faster than a sparse reward (Fig. 3.13)", "dense learns faster (qualitative)",
              "thesis l. 5281-5286 (with the distance to the target in the reward the agent learns the optimal policy "
              "faster than with a sparse reward): for tabular Q-learning and for DQN, the IQM over seeds of "
              "episodes-to-convergence (greedy path a shortest path from then on; never = episodes + 1) is lower "
              "with the dense reward, graded on the 95 % interval of the difference of IQMs; reproduced if it holds "
              "for both learners",
              precondition="each learner converged (with either reward) on at least one seed: otherwise the budget "
                           "cannot show which reward converges sooner",
              thesis_lines=(5281, 5282, 5283, 5284, 5285, 5286, 5292, 5294)),
    ClaimRule("3.priors", "setup", "robotics priors of Jonschkowski & Brock: temporal coherence (3.25), causality "
              "(3.26), proportionality (3.27), combined (3.28); AE (3.20); forward/inverse/reward model losses "
              "(3.21-3.24)", "setup",
              "thesis l. 4806-5050 (Eqs. 3.20-3.28): every loss equals its hand-computed value on a two-sample batch "
              "and pairs obey the rules (point checks of deterministic computations); the SRL metrics table is "
              "reported beside it, not judged (the thesis gives no numbers here)",
              thesis_lines=(4806, 4895, 4932, 4983, 5024, 5040, 5050)),
    ClaimRule("3.sb3_vs_zoo", "result", "our SB3 glue with RL-Zoo's hyperparameters reaches RL-Zoo's published "
              "scores (deterministic policy; DQN and PPO on CartPole-v1, DDPG and TD3 on Pendulum-v1; a peer check, "
              "not a thesis row)",
              {a: f"{z['mean']} ± {z['std']} ({z['env']}, {z['n_timesteps'] // 1000}k steps, RL-Zoo benchmark.md)"
               for a, z in ZOO_PUBLISHED.items()},
              "per algorithm, the IQM over seeds of the deterministic evaluation return lies above RL-Zoo's published "
              f"mean less its published standard deviation over episodes ({ZOO_FLOOR_SHARE:.0%} of the mean where that "
              "is 0), graded on the IQM's 95 % interval (threshold checks); reproduced if all four hold. Not a thesis "
              "row: RL-Zoo's benchmark.md is the reference; the thesis lines are those that introduce the four "
              "algorithms (l. 3804 DQN, l. 4072 DDPG, l. 4164 TD3, l. 4434 PPO), whose implementations it checks",
              precondition=LEARNED.text + ", for every algorithm",
              thesis_lines=(3804, 4072, 4164, 4434)),
)}


# --------------------------------------------------------------------------- 3.ex3.1
def claim_ex3_1(ex31: dict[str, Any], prof: Ch03Profile) -> Claim:
    """3.ex3.1: the discretised area's state count."""
    checks = [point_check("states", f"{ex31['tiers']} x {ex31['tiers']} tiers -> {ex31['states']} states",
                          ex31["states"] == 625, DETERMINISTIC)]
    return CLAIM_RULES["3.ex3.1"].judge(ex31["states"], checks, "priorlib/experiments/ch03.py (discretisation)",
                                        prof.name)


# --------------------------------------------------------------------------- 3.ex3.3
def shaping_checks(shaping: ExperimentRecord) -> tuple[list[Check], list[Check], dict[str, Any]]:
    """3.ex3.3: per learner, dense converges sooner than sparse (checks); the learner converged at all
    (preconditions); what we measured."""
    checks, pre, ours = [], [], {}
    for lr in GRID_LEARNERS:
        conv = {k: np.asarray(convergence_episodes(shaping, lr, k)) for k in GRID_REWARDS}
        converged = {k: sum(c is not None for c in shaping.per_seed(condition(lr, k), "episodes_to_convergence"))
                     for k in GRID_REWARDS}
        n = len(conv["dense"])
        pre.append(point_check(f"converged.{lr}", f"{lr} converged on {converged['dense']} (dense) and "
                               f"{converged['sparse']} (sparse) of {n} seeds", max(converged.values()) >= 1,
                               OBSERVED))
        d, s = aggregate(conv["dense"]), aggregate(conv["sparse"])
        checks.append(compare_check(f"dense_sooner.{lr}", f"{lr}: episodes to convergence, dense {d} vs sparse {s} "
                                    f"(IQM [95% CI] over {n} seeds)", conv["dense"], conv["sparse"], better="lower"))
        ours[lr] = {"episodes to convergence, IQM [95% CI]": {k: str(aggregate(conv[k])) for k in GRID_REWARDS},
                    "per seed": {k: conv[k].tolist() for k in GRID_REWARDS},
                    "seeds converged": converged}
    return checks, pre, ours


def claim_ex3_3(shaping: ExperimentRecord, prof: Ch03Profile, evidence: str) -> Claim:
    """3.ex3.3: dense converges in fewer episodes than sparse, for Q-learning and for DQN."""
    checks, pre, ours = shaping_checks(shaping)
    ours["deviations"] = deviations("3.ex3.3")
    return CLAIM_RULES["3.ex3.3"].judge(ours, checks, evidence, prof.name, prof.seeds, preconditions=pre)


# --------------------------------------------------------------------------- 3.priors
def prior_checks() -> list[Check]:
    """Each prior and MDP loss against a value computed by hand on a two-sample batch (the 3.priors setup row)."""
    s = th.tensor([[0.0, 0.0], [1.0, 0.0]])
    s2 = th.tensor([[0.0, 1.0], [1.0, 2.0]])
    pairs = th.tensor([[0, 1]])
    facts = (
        ("temporal_coherence", "temporal coherence (3.25) = (1 + 4) / 2",
         np.isclose(float(L.temporal_coherence(s, s2)), (1.0 + 4.0) / 2)),
        ("causality", "causality (3.26) = exp(-1)", np.isclose(float(L.causality(s, pairs)), np.exp(-1.0))),
        ("proportionality", "proportionality (3.27) = (1 - 2)^2",
         np.isclose(float(L.proportionality(s, s2, pairs)), (1.0 - 2.0) ** 2)),
        ("repeatability", "repeatability = exp(-1) x 1", np.isclose(float(L.repeatability(s, s2, pairs)),
                                                                     np.exp(-1.0))),
        ("auto_encoder", "auto-encoder reconstruction (3.20) = 2.5", np.isclose(float(L.reconstruction(s, s2)), 2.5)),
        ("forward_model", "forward model (3.21) = 2.5", np.isclose(float(L.forward_model(s2, s)), 2.5)),
        ("reward_model", "reward model (3.23) = 0.5",
         np.isclose(float(L.reward_model(th.tensor([1.0, 0.0]), th.tensor([0.0, 0.0]))), 0.5)),
        ("pair_rules", "pairs share their action; causality pairs differ in reward", _pair_rules_hold()),
    )
    return [point_check(f"loss.{k}", text, bool(ok), DETERMINISTIC) for k, text, ok in facts]


def _pair_rules_hold() -> bool:
    rng = np.random.default_rng(0)
    groups = np.array([0, 0, 1, 1, 0, 2])
    rewards = np.array([1.0, 1.0, 0.0, 2.0, 3.0, 5.0])
    p = L.sample_pairs(groups, rewards, 200, rng)
    c = L.sample_pairs(groups, rewards, 200, rng, different_reward=True)
    return bool(len(p) and len(c) and (groups[p[:, 0]] == groups[p[:, 1]]).all() and (p[:, 0] != p[:, 1]).all()
                and (rewards[c[:, 0]] != rewards[c[:, 1]]).all() and (groups[c[:, 0]] == groups[c[:, 1]]).all())


def claim_priors(srl: ExperimentRecord, prof: Ch03Profile, evidence: str) -> Claim:
    """3.priors: every loss against its hand value; the SRL metrics beside it."""
    checks = prior_checks()
    ours = {"losses": {c.key: c.outcome for c in checks}, "srl_metrics": srl.summary,
            "deviations": deviations("3.priors")}
    return CLAIM_RULES["3.priors"].judge(ours, checks, evidence, prof.name, prof.seeds)


# --------------------------------------------------------------------------- 3.sb3_vs_zoo
def claim_sb3_vs_zoo(control: ExperimentRecord, prof: Ch03Profile, evidence: str) -> Claim:
    """3.sb3_vs_zoo: our trained agents' deterministic evaluation against RL-Zoo's published numbers."""
    rows = zoo_rows(control)
    pre = [LEARNED.check(f"learned.{a}", r["ours_per_seed"], r["random_per_seed"], label=f"{a} evaluation return")
           for a, r in rows.items()]
    checks = [threshold_check(f"reaches_zoo.{a}", f"{a}: IQM {r['ours_iqm']} over {len(r['ours_per_seed'])} seeds vs "
                              f"RL-Zoo {r['zoo_mean']:g} ± {r['zoo_std']:g} (bar {zoo_bar(ZOO_PUBLISHED[a]):.1f})",
                              r["ours_per_seed"], zoo_bar(ZOO_PUBLISHED[a]), "above")
              for a, r in rows.items()]
    ours = {a: {"IQM [95% CI]": str(r["ours_iqm"]), "per seed (collapsed seeds shown)": [round(x, 1) for x in
                                                                                          r["ours_per_seed"]],
                "steps": r["our_steps"], "random policy": round(r["random"], 1)} for a, r in rows.items()}
    ours["deviations"] = deviations("3.sb3_vs_zoo")
    return CLAIM_RULES["3.sb3_vs_zoo"].judge(ours, checks, evidence, prof.name, prof.seeds, preconditions=pre)


# --------------------------------------------------------------------------- the judges
JUDGES = {
    "3.ex3.1": lambda inp: claim_ex3_1(inp.ex31, inp.prof),
    "3.ex3.3": lambda inp: claim_ex3_3(inp.shaping, inp.prof, inp.evidence["shaping"]),
    "3.priors": lambda inp: claim_priors(inp.srl, inp.prof, inp.evidence["srl"]),
    "3.sb3_vs_zoo": lambda inp: claim_sb3_vs_zoo(inp.control, inp.prof, inp.evidence["control"]),
}

__all__ = ["CLAIM_RULES", "DEVIATIONS", "JUDGES", "RULES_VERSION", "claim_ex3_1", "claim_ex3_3", "claim_priors",
           "claim_sb3_vs_zoo", "prior_checks", "zoo_bar"]
