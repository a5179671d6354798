"""Fixtures of the chapter tests."""

import pytest


@pytest.fixture(autouse=True)
def fewer_bootstrap_resamples(request, monkeypatch):
    """The claim-rule tests (test_chNN_claims.py, and test_ch02.py's) check the rules' logic on stand-in records whose effects are far
    from their bars: 200 bootstrap resamples decide them as 2000 do, in a tenth of the time. The published claims
    are always judged with :data:`priorlib.stats.BOOTSTRAP_REPS` = 2000."""
    if request.module.__name__.endswith(("_claims", "test_ch02")):
        from priorlib import stats

        monkeypatch.setattr(stats, "BOOTSTRAP_REPS", 200)
