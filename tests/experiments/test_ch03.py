"""Chapter 3 experiments: Example 3.1, the reward-shaping grid, convergence bookkeeping, the claims."""

import numpy as np
import pytest

from priorlib.experiments import ch03, ch03_claims
from priorlib.experiments.contract import evaluate
from priorlib.report import ResultStore


def test_example_3_1_counts_625_states():
    assert ch03.discretisation(25)["states"] == 625
    assert ch03.discretisation(10)["states"] == 100


def test_reward_shaping_grid():
    assert ch03.shortest_path_length() == 18
    sparse, dense = ch03.optimal_path_rewards("sparse"), ch03.optimal_path_rewards("dense")
    assert sparse[-1] == dense[-1] == 10.0 and (sparse[:-1] == 0).all()
    assert (dense[:-1] < 0).all() and dense[-2] == pytest.approx(-0.1)   # one move from the target
    with pytest.raises(ValueError, match="unknown reward kind"):
        ch03.reward_mdp("shaped")


def test_blocked_moves_are_penalised_in_both_rewards():
    for kind in ("sparse", "dense"):
        mdp = ch03.reward_mdp(kind)
        P = mdp.dense_P()
        R = np.asarray(mdp.transition_reward).reshape(P.shape)
        s = ch03.GRID.state_of(ch03.GRID_START)           # bottom-left corner: 'left' is blocked
        stay = [a for a in range(4) if P[a, s, s] == 1.0]
        assert stay and all(R[a, s, s] <= -1.0 for a in stay)


def test_episodes_to_convergence():
    assert ch03.episodes_to_convergence(np.array([np.inf, 20, 18, 18, 18]), 18) == 3
    assert ch03.episodes_to_convergence(np.array([18, 20, 18]), 18) == 3
    assert ch03.episodes_to_convergence(np.array([18, 18]), 18) == 1
    assert ch03.episodes_to_convergence(np.array([18, np.inf]), 18) is None


def test_dense_q_learning_converges_faster_on_one_seed():
    sparse = ch03.grid_run(ch03.GridUnit("q_learning", "sparse", 0, 300))[0]["episodes_to_convergence"]
    dense = ch03.grid_run(ch03.GridUnit("q_learning", "dense", 0, 300))[0]["episodes_to_convergence"]
    assert dense is not None and (sparse is None or dense < sparse)


def test_smoke_chapter_writes_claims(tmp_path):
    prof = ch03.make_profile("smoke")
    store = ResultStore("ch03", "smoke", root=tmp_path)
    shaping = ch03.run_reward_shaping(store, prof)
    control = ch03.run_control(store, prof)
    srl = ch03.run_srl(store, prof)
    claims = evaluate(ch03_claims, store, prof, {"shaping": "x.png", "srl": "y.png", "control": "z.png"},
                      ex31=ch03.discretisation(25), shaping=shaping, control=control, srl=srl)
    ids = {c.id: c for c in claims}
    assert set(ids) == {"3.ex3.1", "3.ex3.3", "3.priors", "3.sb3_vs_zoo"}
    assert ids["3.ex3.1"].verdict == "reproduced" and ids["3.priors"].verdict == "reproduced"
    assert ids["3.ex3.1"].kind == ids["3.priors"].kind == "setup"
    # smoke budgets teach nothing: both learning claims say they could not be tested, and why
    for cid in ("3.ex3.3", "3.sb3_vs_zoo"):
        assert ids[cid].verdict == "inconclusive" and ids[cid].reason.startswith("precondition not established")
    assert all(c["outcome"] != "undetermined" or c["seeds_needed"] is not None or c["n"] in ([1], [1, 1])
               for c in ids["3.sb3_vs_zoo"].checks)
    assert (tmp_path / "ch03" / "smoke" / "claims.json").exists()
    assert set(srl.summary) == set(ch03.SRL_METHODS)
    assert "priors" in ch03.srl_table(srl) and "q_learning" in ch03.shaping_table(shaping)
    m = control.metrics("dqn/seed0")
    assert m["eval_episodes"] == prof.eval_episodes and m["eval_random_mean_return"] > 0
    assert "500.0 ± 0.0" in ch03.control_table(control)


class FakeControl:
    def __init__(self, evals):
        self.evals, self.seeds = evals, [0, 1, 2]

    def per_seed(self, algo, metric):
        return self.evals[algo] if metric == "eval_mean_return" else [20.0 if algo in ("dqn", "ppo") else -1200.0] * 3

    def metrics(self, key):
        return {"steps": 50_000}


def test_zoo_rule_is_graded_and_shows_collapsed_seeds():
    default = ch03.PROFILES["default"]
    good = FakeControl({"dqn": [500.0] * 3, "ppo": [500.0] * 3, "ddpg": [-150.0, -160.0, -140.0],
                        "td3": [-149.0, -155.0, -151.0]})
    claim = ch03_claims.claim_sb3_vs_zoo(good, default, "e")
    assert claim.verdict == "reproduced", claim.reason
    # a collapsed seed is shown, and the wide interval it opens leaves the check undetermined, with the seeds needed
    collapsed = FakeControl({**good.evals, "dqn": [500.0, 15.7, 500.0]})
    claim = ch03_claims.claim_sb3_vs_zoo(collapsed, default, "e")
    assert claim.ours["dqn"]["per seed (collapsed seeds shown)"] == [500.0, 15.7, 500.0]
    dqn = {c["key"]: c for c in claim.checks}["reaches_zoo.dqn"]
    assert dqn["outcome"] == "undetermined" and dqn["seeds_needed"] > 3
    assert claim.verdict == "inconclusive" and "seeds" in claim.reason
    bad = FakeControl({"dqn": [200.0, 210.0, 190.0], "ppo": [500.0] * 3, "ddpg": [-400.0, -420.0, -380.0],
                       "td3": [-149.0, -155.0, -151.0]})
    assert ch03_claims.claim_sb3_vs_zoo(bad, default, "e").verdict == "partial"
    assert ch03_claims.zoo_bar(ch03.ZOO_PUBLISHED["dqn"]) == 495.0      # 1 % below a published spread of 0


def test_zoo_rule_needs_every_learner_above_the_random_policy():
    weak = FakeControl({"dqn": [19.0, 21.0, 20.5], "ppo": [500.0] * 3, "ddpg": [-150.0, -160.0, -140.0],
                        "td3": [-149.0, -155.0, -151.0]})
    claim = ch03_claims.claim_sb3_vs_zoo(weak, ch03.PROFILES["default"], "e")
    assert claim.verdict == "inconclusive" and "learned.dqn" in claim.reason


class FakeShaping:
    def __init__(self, conv):
        self.conv = conv

    def per_seed(self, cond, metric):
        learner, kind = cond.split("/")
        return self.conv[learner][kind] if metric == "episodes_to_convergence" else [300] * 3


def test_shaping_rule_grades_each_learner_and_needs_convergence():
    clear = {"q_learning": {"dense": [27, 27, 28], "sparse": [150, 160, 155]},
             "dqn": {"dense": [35, 40, 44], "sparse": [155, 151, 151]}}
    claim = ch03_claims.claim_ex3_3(FakeShaping(clear), ch03.PROFILES["default"], "e")
    assert claim.verdict == "reproduced", claim.reason
    wide = {**clear, "q_learning": {"dense": [27, 27, 28], "sparse": [161, 95, None]}}   # a seed never converged
    claim = ch03_claims.claim_ex3_3(FakeShaping(wide), ch03.PROFILES["default"], "e")
    assert claim.ours["q_learning"]["per seed"]["sparse"][2] == 301.0
    never = {**clear, "dqn": {"dense": [None] * 3, "sparse": [None] * 3}}
    claim = ch03_claims.claim_ex3_3(FakeShaping(never), ch03.PROFILES["default"], "e")
    assert claim.verdict == "inconclusive" and "converged.dqn" in claim.reason
    slower = {**clear, "dqn": {"dense": [155, 151, 151], "sparse": [35, 40, 44]}}
    assert ch03_claims.claim_ex3_3(FakeShaping(slower), ch03.PROFILES["default"], "e").verdict == "partial"


def test_prior_losses_match_their_hand_values():
    checks = ch03_claims.prior_checks()
    assert len(checks) == 8 and all(c.outcome == "holds" for c in checks)


def test_profiles_validate():
    with pytest.raises(ValueError, match="srl_steps"):
        ch03.make_profile("smoke", srl_steps=0)
    with pytest.raises(ValueError, match="unknown profile"):
        ch03.make_profile("tiny")
