"""Outcome shares by name, in the three windowings the chapters use."""

import numpy as np
import pytest

from priorlib.agents.outcomes import (OUTCOME_CODES, block_share, final_share, first_reaching, outcome_mask, share,
                                      sliding_share, trailing_share)

O = np.array([OUTCOME_CODES[n] for n in ("reached", "crashed", "reached", "reached", "timeout", "reached",
                                         "crashed", "reached")])


def test_shares_by_name():
    assert share(O, "reached") == 5 / 8
    assert share(O, ("crashed", "timeout")) == 3 / 8
    assert final_share(O, "reached", 4) == 0.5
    with pytest.raises(ValueError, match="unknown outcome"):
        outcome_mask(O, "won")


def test_the_three_windowings():
    assert sliding_share(O, "reached", 3).tolist() == pytest.approx([2 / 3, 2 / 3, 2 / 3, 2 / 3, 1 / 3, 2 / 3])
    assert trailing_share(O, "reached", 3)[:3].tolist() == pytest.approx([1.0, 0.5, 2 / 3])
    assert trailing_share(O, "reached", 3)[2:].tolist() == pytest.approx(sliding_share(O, "reached", 3).tolist())
    assert block_share(O, "crashed", 3).tolist() == pytest.approx([1 / 3, 0.0])
    assert len(sliding_share(O[:2], "reached", 3)) == 0


def test_first_reaching_counts_full_windows_only():
    assert first_reaching(O, "reached", 2 / 3, 3) == 3
    assert first_reaching(O, "reached", 0.9, 3) is None     # episode 1 alone is 1.0, but not a full window
    with pytest.raises(ValueError, match="window"):
        trailing_share(O, "reached", 0)
