import numpy as np
import pytest

from priorlib.experiments.contract import default_workers, evidence_path, beats_baseline, text_table
from priorlib.paths import REPO_ROOT


def test_text_table_aligns_formats_and_checks_its_shape():
    text = text_table(("method", "return"), [("dqn", 1.23456), ("ppo", None)], ("", ".2f"))
    assert text.splitlines() == ["method  return", "dqn       1.23", "ppo          –"]
    with pytest.raises(ValueError, match="has 1 cells, the header 2"):
        text_table(("a", "b"), [(1,)])


def test_beats_baseline_needs_a_gain_beyond_the_margin_and_the_noise():
    rng = np.random.default_rng(0)
    baseline = rng.normal(0.0, 0.3, 10)
    learner = np.r_[rng.normal(0.0, 0.3, 40), rng.normal(1.0, 0.3, 20)]      # the last fifth: 12 episodes near 1 m
    assert beats_baseline(learner, baseline, margin=0.4)
    assert not beats_baseline(learner, baseline, margin=1.5)                   # a gain below the margin
    assert not beats_baseline(rng.normal(0.0, 0.3, 100), baseline, margin=0.0)  # noise only
    assert not beats_baseline(np.full(40, 0.01), np.zeros(10), margin=0.4)     # a tiny gain with no noise
    assert not beats_baseline([0.0, 5.0, 9.0], baseline, margin=0.0)           # too few episodes
    with pytest.raises(ValueError, match="fraction"):
        beats_baseline(np.arange(10.0), baseline, margin=0.0, fraction=0.0)


def test_workers_follow_the_environment(monkeypatch):
    monkeypatch.setenv("PRIORLIB_WORKERS", "3")
    assert default_workers() == 3
    monkeypatch.setenv("PRIORLIB_WORKERS", "zero")
    with pytest.raises(ValueError, match="PRIORLIB_WORKERS"):
        default_workers()
    monkeypatch.delenv("PRIORLIB_WORKERS")
    assert default_workers() >= 1


def test_evidence_paths_are_repo_relative_inside_the_repo(tmp_path):
    assert evidence_path(REPO_ROOT / "figures" / "x.png") == "figures/x.png"
    assert evidence_path(tmp_path / "x.json") == (tmp_path / "x.json").as_posix()
