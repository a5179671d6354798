import numpy as np
import pytest

from priorlib.experiments import ch02


def test_table_2_1_arithmetic():
    rows = {r["tiers"]: r for r in ch02.table_2_1()}
    assert rows[2]["entries"] == 2**10 * 10 == 10_240
    assert rows[5]["float32_bytes"] == 4 * 5**10 * 10
    assert rows[100]["entries"] == 10**21


def test_table_2_1_claim_names_each_reading():
    claim = ch02.claim_table_2_1(ch02.table_2_1(), ch02.PROFILES["smoke"])
    assert claim.verdict == "partial"
    assert "matches entries" in claim.ours["2 tiers"] and "matches neither" in claim.ours["10 tiers"]


def _summaries(optimal=1.0, q_err=0.1, v_err=0.1):
    control = {"summary": {m: {"optimal_fraction": optimal} for m in ch02.CONTROL_METHODS}}
    for m in ("sarsa", "q_learning"):
        control["summary"][m].update(median_final_max_abs_q_error=q_err,
                                     median_final_max_abs_q_error_optimal_actions=q_err)
    prediction = {"summary": {m: {"median_final_max_abs_v_error": v_err} for m in ch02.PREDICTION_METHODS}}
    return control, prediction


@pytest.mark.parametrize("kwargs, verdict", [
    ({}, "reproduced"),
    ({"q_err": ch02.Q_TOL * 2}, "partial"),
    ({"optimal": 0.5, "q_err": 9.0, "v_err": 9.0}, "not_reproduced"),
])
def test_algos_rule(kwargs, verdict):
    control, prediction = _summaries(**kwargs)
    claim = ch02.claim_algos(control, prediction, ch02.PROFILES["smoke"], "evidence")
    assert claim.verdict == verdict


def test_profiles_and_overrides():
    prof = ch02.make_profile("default", seeds=[3, 4], control_episodes=10)
    assert prof.seeds == (3, 4) and prof.control_episodes == 10 and prof.prediction_episodes == 3000
    with pytest.raises(ValueError, match="unknown profile 'huge'; allowed: smoke, default, full"):
        ch02.make_profile("huge")
    with pytest.raises(ValueError, match="control_episodes must be >= 1"):
        ch02.make_profile("smoke", control_episodes=0)
    with pytest.raises(ValueError, match="seeds must be a list of integers"):
        ch02.make_profile("smoke", seeds="banana")
    with pytest.raises(ValueError, match="seeds must be a non-empty list of integers"):
        ch02.make_profile("smoke", seeds=[0, "x"])
    with pytest.raises(ValueError, match="control_episodes must be an integer, got 'abc'"):
        ch02.make_profile("smoke", control_episodes="abc")
    with pytest.raises(ValueError, match="gamma must lie in"):
        ch02.make_profile("smoke", gamma=1.0)


def test_dp_claim_on_the_solved_grid(tmp_path):
    from priorlib.report import ResultStore
    prof = ch02.PROFILES["smoke"]
    dp = ch02.run_dp(ResultStore("ch02", "smoke", root=tmp_path), prof)
    claim = ch02.claim_fig2_3(ch02.grid_for(prof), dp["thesis_grid"], prof, "fig")
    assert claim.verdict == "reproduced"
    assert np.isclose(ch02.optimal_expected_return(prof), 8.4603, atol=1e-3)
