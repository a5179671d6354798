import dataclasses

import numpy as np
import pytest

from priorlib.experiments import ch02, ch02_claims


def test_table_2_1_arithmetic():
    rows = {r["tiers"]: r for r in ch02.table_2_1()}
    assert rows[2]["entries"] == 2**10 * 10 == 10_240
    assert rows[5]["float32_bytes"] == 4 * 5**10 * 10
    assert rows[100]["entries"] == 10**21


def test_table_2_1_claim_judges_the_float32_column_and_names_each_reading():
    claim = ch02_claims.claim_table_2_1(ch02.table_2_1(), ch02.PROFILES["smoke"])
    # thesis l. 3110-3112: the column is float32 memory; no printed value is x^10 * 10 * 4 bytes
    assert claim.verdict == "not_reproduced" and claim.kind == "setup"
    assert {c["key"] for c in claim.checks} == {f"float32.tiers_{t}" for t in (2, 5, 10, 100)}
    assert all(c["method"].startswith("point: arithmetic") for c in claim.checks)
    assert "matches entries" in claim.ours["2 tiers"] and "matches neither" in claim.ours["10 tiers"]


class FakeRecord:
    """Just what the claim rules read from an ExperimentRecord: per-seed metrics by method."""

    def __init__(self, per_seed):
        self._per_seed = per_seed

    def per_seed(self, condition, metric):
        return self._per_seed[condition][metric]


def _records(optimal=10, q_err=0.1, v_err=0.1, final_return=8.0, seeds=10):
    rng = np.random.default_rng(0)
    jitter = lambda x: list(x + 0.01 * rng.standard_normal(seeds))  # noqa: E731 - a spread for the intervals
    control = {m: {"greedy_is_optimal": [True] * optimal + [False] * (seeds - optimal),
                   "final_return_mean": jitter(final_return), "final_max_abs_q_error": jitter(q_err),
                   "final_max_abs_q_error_optimal_actions": jitter(q_err)} for m in ch02.CONTROL_METHODS}
    prediction = {m: {"final_max_abs_v_error": jitter(v_err)} for m in ch02.PREDICTION_METHODS}
    return FakeRecord(control), FakeRecord(prediction)


@pytest.mark.parametrize("kwargs, verdict", [
    ({}, "reproduced"),
    ({"q_err": ch02.Q_TOL * 2}, "partial"),                       # SARSA and Q-learning fail, the rest hold
    ({"optimal": 0, "q_err": 9.0, "v_err": 9.0}, "not_reproduced"),
    ({"optimal": 7}, "inconclusive"),                              # 7 of 10 seeds: Wilson interval spans 0.5
    ({"final_return": -14.5}, "inconclusive"),     # learners no better than the random policy + 1: nothing to judge
])
def test_algos_rule(kwargs, verdict):
    control, prediction = _records(**kwargs)
    claim = ch02_claims.claim_algos(control, prediction, ch02.PROFILES["smoke"], "evidence")
    assert claim.verdict == verdict and claim.kind == "result", claim.reason
    assert all(c["method"] and not c["method"].startswith("point") for c in claim.checks)   # every check graded
    assert {c["key"] for c in claim.checks if c["role"] == "precondition"} == \
        {f"learned.{m}" for m in ch02_claims.CLAIMED_CONTROL}
    if kwargs.get("final_return"):
        assert claim.reason.startswith("precondition not established") and "random policy" in claim.reason
    if kwargs.get("optimal") == 7:
        assert "pi_star.reinforce: undetermined" in claim.reason and "seeds per condition" in claim.reason


def test_algos_rule_leaves_mc_control_out_of_the_claim():
    control, prediction = _records()
    control._per_seed["mc_control"]["greedy_is_optimal"] = [False] * 10       # the claim does not name MC control
    claim = ch02_claims.claim_algos(control, prediction, ch02.PROFILES["smoke"], "evidence")
    assert claim.verdict == "reproduced" and not any("mc_control" in c["key"] for c in claim.checks)
    assert claim.ours["mc_control: greedy = pi*"] == "0 of 10 seeds"


def test_grid_row_renders_the_declared_deviations():
    prof = ch02.PROFILES["smoke"]
    claim = ch02_claims.claim_grid(ch02.grid_for(prof), prof)
    assert claim.verdict == "reproduced" and claim.ours["deviations"] == list(ch02.DEVIATIONS)
    assert all(line[2:] in ch02.DEVIATIONS for line in ch02.deviations_text().splitlines())
    wrong = ch02_claims.claim_grid(ch02.thesis_gridworld(success_prob=0.8), prof)
    assert wrong.verdict == "partial" and "grid.success_prob" in wrong.reason


def test_every_rule_quotes_the_thesis_lines_it_judges():
    for rule in ch02_claims.CLAIM_RULES.values():
        assert rule.thesis_lines and f"l. {rule.thesis_lines[0]}" in rule.rule, rule.id
    assert not hasattr(ch02, "CLAIM_RULES") and not hasattr(ch02, "evaluate_claims")
    assert ch02_claims.CLAIM_RULES["2.fig2.3"].kind == "setup"     # the layout was built so that its policy holds


def test_random_policy_return_is_the_truncated_expected_return():
    prof = ch02.PROFILES["smoke"]
    # a long horizon reaches the untruncated value; one step gives the one-step expected reward
    long = ch02.random_policy_return(dataclasses.replace(prof, max_steps=5000))
    mdp = ch02.grid_for(prof).to_mdp()
    episodic = ch02.FiniteMDP(mdp.dense_P(), mdp.reward, 1.0, terminal=mdp.terminal)
    exact = ch02.policy_evaluation(episodic, ch02.uniform_policy(mdp))[~mdp.terminal].mean()
    assert np.isclose(long, exact, atol=1e-6)
    assert ch02.random_policy_return(dataclasses.replace(prof, max_steps=1)) > long
    assert long < ch02.optimal_expected_return(prof)


def test_profiles_and_overrides():
    prof = ch02.make_profile("default", seeds=[3, 4], control_episodes=10)
    assert prof.seeds == (3, 4) and prof.control_episodes == 10 and prof.prediction_episodes == 3000
    with pytest.raises(ValueError, match="unknown profile 'huge'; allowed: smoke, default, full"):
        ch02.make_profile("huge")
    with pytest.raises(ValueError, match="control_episodes must be >= 1"):
        ch02.make_profile("smoke", control_episodes=0)
    with pytest.raises(ValueError, match="seeds must be a list of integers"):
        ch02.make_profile("smoke", seeds="banana")
    with pytest.raises(ValueError, match=r"seeds must be a list of integers, got \(0, .x.\)"):
        ch02.make_profile("smoke", seeds=[0, "x"])
    with pytest.raises(ValueError, match="control_episodes must be an integer, got 'abc'"):
        ch02.make_profile("smoke", control_episodes="abc")
    with pytest.raises(ValueError, match="gamma must lie in"):
        ch02.make_profile("smoke", gamma=1.0)


def test_dp_claim_on_the_solved_grid(tmp_path):
    from priorlib.report import ResultStore
    prof = ch02.PROFILES["smoke"]
    dp = ch02.run_dp(ResultStore("ch02", "smoke", root=tmp_path), prof)
    claim = ch02_claims.claim_fig2_3(ch02.grid_for(prof), dp.metrics("thesis_grid"), prof, "fig")
    assert claim.verdict == "reproduced" and claim.kind == "setup"
    assert [c["key"] for c in claim.checks if c["role"] == "precondition"] == ["dp.vi_converged", "dp.pi_stopped"]
    assert np.isclose(ch02.optimal_expected_return(prof), 8.4603, atol=1e-3)
