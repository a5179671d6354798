"""Chapter 6's claim rules (priorlib.experiments.ch06_claims) on small stand-in records: each judge gives the verdict
its rule text promises, a precondition that fails gives inconclusive, a condition not run gives not_run."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from priorlib.experiments import ch06
from priorlib.experiments import ch06_claims as cl
from priorlib.experiments.contract import ClaimInputs, check_chapter
from priorlib.report import ResultStore
from priorlib.report.checks import Check
from priorlib.report.store import UnitKey, condition

EV = {k: "f" for k in ch06.FIGURE_NAMES}
PROF = replace(ch06.PROFILES["default"], seeds=(0, 1, 2))
ACTION_OK = {"decoder_accuracy": 1.0, "silhouette_actions": 0.8, "silhouette_transitions": 0.6,
             "procrustes_disparity": 0.05}
THESIS_LIKE = {"ours": (0.97, 0.9), "mdp_h": (0.95, 0.85), "d_mdp": (0.85, 0.6), "jsae": (0.6, 0.2),
               "jsae_c": (0.7, 0.4)}


def judge(cid: str, prof, **records):
    return cl.JUDGES[cid](ClaimInputs(prof, records, EV))


def keys(claim, outcome: str) -> set[str]:
    return {c["key"] for c in claim.checks if c["outcome"] == outcome}


def _e1_record(tmp_path, scores, action=None, spread=0.5, jitter=0.0, cells=160, seeds=(0, 1, 2)):
    """G14 units of every method: seed s scores T and ρ of ``scores`` + jitter × (s − 1)."""
    rec = ResultStore("ch06", "smoke", root=tmp_path).experiment("representations", {}, seeds=list(seeds))
    for m, (t, rho) in scores.items():
        for s in seeds:
            d = jitter * (s - 1)
            met = {"trustworthiness": t + d, "rank_correlation": rho + d, "spread": spread, "cells_scored": cells}
            if m == "ours":
                met |= {k: v + d for k, v in (action or ACTION_OK).items()}
            rec.add(UnitKey(condition(m, "g14"), s), met)
    return rec


def test_the_chapter_module_keeps_no_rules_and_the_claims_module_keeps_the_contract():
    assert not hasattr(ch06, "CLAIM_RULES") and not hasattr(ch06, "evaluate_claims")
    assert check_chapter(ch06) == []
    assert cl.RULES_VERSION >= 2 and set(cl.JUDGES) == set(cl.CLAIM_RULES)
    for rule in cl.CLAIM_RULES.values():
        assert rule.thesis_lines and f"thesis l. {rule.thesis_lines[0]}" in rule.rule, rule.id


def test_combined_checks():
    h, f, u = (Check(k, k, k, "test", seeds_needed=n) for k, n in (("holds", None), ("fails", None),
                                                                   ("undetermined", 7)))
    assert cl.all_of("a", "a", [h, h]).outcome == "holds" and cl.all_of("a", "a", [h, f, u]).outcome == "fails"
    assert cl.all_of("a", "a", [h, u]).outcome == "undetermined" and cl.all_of("a", "a", [h, u]).seeds_needed == 7
    assert cl.any_of("a", "a", [f, h]).outcome == "holds" and cl.any_of("a", "a", [f, f]).outcome == "fails"
    assert cl.any_of("a", "a", [f, u]).outcome == "undetermined"


def test_fig_6_10_rule(tmp_path):
    c = judge("6.fig6.10", PROF, srl=_e1_record(tmp_path / "a", THESIS_LIKE))
    assert c.verdict == "reproduced", c.reason
    c = judge("6.fig6.10", PROF, srl=_e1_record(tmp_path / "b", dict(THESIS_LIKE, jsae=(0.95, 0.9))))
    assert c.verdict == "partial" and "jsae.not_recovered" in c.reason
    nobody = dict({m: (0.6, 0.3) for m in THESIS_LIKE}, d_mdp=(0.7, -0.1))   # no positive control: negatives dropped
    c = judge("6.fig6.10", PROF, srl=_e1_record(tmp_path / "c", nobody))
    assert c.verdict == "not_reproduced" and "negative checks not counted" in c.reason
    c = judge("6.fig6.10", PROF, srl=_e1_record(tmp_path / "d", THESIS_LIKE, cells=40))   # the grid barely covered
    assert c.verdict == "inconclusive" and "g14.ran_and_covered" in c.reason
    near = dict(THESIS_LIKE, ours=(0.97, 0.82))                  # ρ 0.82 ± 0.05 over 3 seeds: not separated from 0.8
    c = judge("6.fig6.10", PROF, srl=_e1_record(tmp_path / "e", near, jitter=0.05))
    assert c.verdict == "inconclusive" and "ours.rank_correlation" in c.reason and "seeds" in c.reason
    c = judge("6.fig6.10", replace(PROF, envs=("g6",), rl_envs=("g6",)), srl=None)
    assert c.verdict == "not_run" and "G14" in c.reason


def test_fig_6_11_rule(tmp_path):
    c = judge("6.fig6.11", PROF, srl=_e1_record(tmp_path / "a", THESIS_LIKE))
    assert c.verdict == "reproduced", c.reason
    weak = dict(ACTION_OK, silhouette_transitions=0.3, procrustes_disparity=0.4)
    c = judge("6.fig6.11", PROF, srl=_e1_record(tmp_path / "b", THESIS_LIKE, weak))
    assert c.verdict == "partial" and keys(c, "fails") == {"silhouette_transitions", "procrustes_disparity"}
    assert judge("6.fig6.11", replace(PROF, envs=("g6",), rl_envs=("g6",)), srl=None).verdict == "not_run"
    c = judge("6.fig6.11", PROF, srl=_e1_record(tmp_path / "c", THESIS_LIKE, seeds=(0, 1)))    # seed 2 missing
    assert c.verdict == "inconclusive" and "g14.ours_ran" in c.reason


def _arena_record(tmp_path, knn, spread, gtc):
    rec = ResultStore("ch06", "smoke", root=tmp_path).experiment("representations", {}, seeds=[0, 1, 2])
    xy = np.random.default_rng(0).uniform(0, 5, size=(200, 3))
    for m in ch06.METHODS:
        for s in (0, 1, 2):
            met = {"knn_mse_xy": knn[m], "spread": spread.get(m, 1.0), "gtc_pose": gtc.get(m, 0.5),
                   "pc_ranges": [[-1.0, 1.0]] * 3}
            rec.add(UnitKey(condition(m, "arena3"), s), met, {"true_states": xy})
    return rec


def test_fig_6_13_rule(tmp_path):
    knn = {"ours": 1.0, "mdp_h": 1.5, "jsae_c": 2.0, "d_mdp": 3.0, "jsae": 4.0}
    c = judge("6.fig6.13", PROF, srl=_arena_record(tmp_path / "a", knn, {"jsae": 0.01}, {"ours": 0.8, "d_mdp": 0.4}))
    assert c.verdict == "reproduced", c.reason
    assert c.ours["thesis_pc_ranges"]["jsae"][0] == [-0.06, 0.08]
    assert 2 * 2 * 25 / 12 * 0.8 < c.ours["knn_mse_chance_m2"] < 2 * 2 * 25 / 12 * 1.2   # 2 Σ var of U(0, 5)²
    c = judge("6.fig6.13", PROF, srl=_arena_record(tmp_path / "b", knn, {"jsae": 0.5}, {"ours": 0.8, "d_mdp": 0.4}))
    assert c.verdict == "partial" and keys(c, "fails") == {"jsae.near_collapse"}
    swapped = dict(knn, ours=9.0, mdp_h=9.0, jsae_c=9.0)
    c = judge("6.fig6.13", PROF, srl=_arena_record(tmp_path / "c", swapped, {"jsae": 0.5}, {"ours": 0.3, "d_mdp": 0.4}))
    assert c.verdict == "not_reproduced"
    assert judge("6.fig6.13", replace(PROF, envs=("g6",), rl_envs=("g6",)), srl=None).verdict == "not_run"


def _rl_records(tmp_path, auc_by, success=None, steps: float = 4.5):
    """E2 stand-ins over 4 seeds: seed s's training episodes all of length (grids) / reach share (arena) value + s;
    greedy success 1.0 unless ``success`` gives (env, algo) → value."""
    store = ResultStore("ch06", "smoke", root=tmp_path)
    rl = store.experiment("policies", {}, seeds=[0, 1, 2, 3])
    rnd = store.experiment("random_policy", {}, seeds=[0])
    for env_name, per_algo in auc_by.items():
        rnd.add(UnitKey(env_name, 0), {"test_success": 0.1})
        for algo, value in per_algo.items():
            for s in range(4):
                v = value + s
                end = np.arange(1, 51) * 200
                if ch06.is_grid(env_name):
                    curves = {"episode_length": np.full(50, v), "episode_outcome": np.zeros(50, int),
                              "episode_end_step": end}
                else:
                    share = min(1.0, v / 10)
                    outcome = (np.arange(50) >= share * 50).astype(int)   # the first share * 50 episodes reach
                    curves = {"episode_length": np.full(50, 20.0), "episode_outcome": outcome, "episode_end_step": end}
                met = {"test_success": (success or {}).get((env_name, algo), 1.0), "test_mean_steps": steps}
                rl.add(UnitKey(condition(algo, env_name), s), met, curves)
    return {"rl": rl, "rnd": rnd}


E2_PROF = replace(ch06.PROFILES["default"], envs=ch06.ENVS, rl_envs=ch06.ENVS, rl_seeds=(0, 1, 2, 3),
                  rl_steps=tuple((e, 10_000) for e in ch06.ENVS))
GRIDS = {"g6": {"td3_latent": 10, "dqn_mdph": 8}, "g14": {"td3_latent": 12, "dqn_mdph": 20},
         "g5d": {"td3_latent": 6, "dqn_mdph": 7}}


def test_fig_6_12_rule(tmp_path):
    c = judge("6.fig6.12", E2_PROF, **_rl_records(tmp_path / "a", GRIDS))
    assert c.verdict == "reproduced", c.reason
    assert c.ours["auc"]["g14"]["td3_latent"]["best_seeds"] == [0, 1, 2]   # the lowest AUCs (shortest episodes)
    c = judge("6.fig6.12", E2_PROF, **_rl_records(tmp_path / "b", dict(GRIDS, g14={"td3_latent": 25, "dqn_mdph": 20})))
    assert c.verdict == "partial" and keys(c, "fails") == {"g14.auc_best3", "g14.auc_all"}
    # robust is success with the distractors: many steps do not fail it (the thesis states no steps bar) ...
    assert judge("6.fig6.12", E2_PROF, **_rl_records(tmp_path / "c", GRIDS, steps=9.0)).verdict == "reproduced"
    # ... but failing to reach the target does
    c = judge("6.fig6.12", E2_PROF, **_rl_records(tmp_path / "d", GRIDS, success={("g5d", "td3_latent"): 0.5}))
    assert c.verdict == "partial" and keys(c, "fails") == {"g5d.td3_robust"}
    # an agent that did not learn G14 (greedy success 0.2 against the random policy's 0.1 + 0.2): inconclusive
    c = judge("6.fig6.12", E2_PROF, **_rl_records(tmp_path / "e", GRIDS, success={("g14", "dqn_mdph"): 0.2}))
    assert c.verdict == "inconclusive" and "learned.dqn_mdph.g14" in c.reason
    c = judge("6.fig6.12", replace(E2_PROF, rl_envs=("g6",)), rl=None, rnd=None)
    assert c.verdict == "not_run" and "g14, g5d" in c.reason


def test_fig_6_14_rule(tmp_path):
    arenas = {"arena3": {"td3_latent": 6, "dqn_mdph": 2}, "arena8": {"td3_latent": 5, "dqn_mdph": 1}}
    c = judge("6.fig6.14", E2_PROF, **_rl_records(tmp_path / "a", arenas))
    assert c.verdict == "reproduced", c.reason
    assert c.ours["auc"]["arena3"]["td3_latent"]["best_seeds"] == [3, 2, 1]   # the highest reach shares
    worse = dict(arenas, arena8={"td3_latent": 1, "dqn_mdph": 5})
    c = judge("6.fig6.14", E2_PROF, **_rl_records(tmp_path / "b", worse))
    assert c.verdict == "partial" and keys(c, "fails") == {"arena8.auc_best3", "arena8.auc_all"}
    c = judge("6.fig6.14", replace(E2_PROF, rl_envs=("g6",)), rl=None, rnd=None)
    assert c.verdict == "not_run" and "arena3, arena8" in c.reason


def test_random_outcomes_restore_the_per_start_outcomes(tmp_path):
    rnd = _rl_records(tmp_path, {"g14": {"td3_latent": 1}})["rnd"]
    out = cl.random_outcomes(rnd, "g14", E2_PROF)
    assert len(out) == E2_PROF.eval_starts and out.sum() == 5


def test_setup_checks_hold_and_the_deviations_are_the_profiles():
    checks = cl.setup_checks(ch06.PROFILES["default"])
    assert all(c.holds and not c.graded for c in checks), [c.key for c in checks if not c.holds]
    full = judge("6.setup", ch06.PROFILES["full"])
    assert full.verdict == "reproduced" and ch06.deviations(ch06.PROFILES["full"]) == ()
    c = judge("6.setup", ch06.PROFILES["default"])
    assert c.verdict == "partial" and "representation epochs g6 25, g14 50" in c.reason
    assert "agents in g6, g14, g5d only" in c.reason and "5 agent seeds instead of 10" in c.reason
    assert all(d in ch06.settings_text(ch06.PROFILES["default"]) for d in ch06.deviations(ch06.PROFILES["default"]))


def test_the_reading_quotes_only_numbers_of_the_published_claims():
    from priorlib.paths import REPO_ROOT
    from priorlib.report.reading import reading_cells, unmatched_numbers

    doc = json.loads((REPO_ROOT / "data/results/ch06/default/claims.json").read_text())
    cells = reading_cells(REPO_ROOT / "notebooks/ch06_homomorphism.ipynb")
    assert cells and unmatched_numbers("\n".join(cells), doc) == []


@pytest.mark.parametrize("cid", ["6.fig6.10", "6.fig6.11", "6.fig6.12", "6.fig6.13"])
def test_published_rows_are_graded(cid):
    from priorlib.paths import REPO_ROOT
    from priorlib.report.claims import UNGRADED

    rows = {r["id"]: r for r in json.loads((REPO_ROOT / "data/results/ch06/default/claims.json").read_text())["claims"]}
    row = rows[cid]
    assert row["checks"] and all(c["method"] != UNGRADED for c in row["checks"])
    if row["verdict"] == "reproduced":
        assert all(c["outcome"] == "holds" for c in row["checks"])
