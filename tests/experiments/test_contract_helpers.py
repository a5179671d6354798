import pytest

from priorlib.experiments.contract import default_workers, evidence_path, text_table
from priorlib.paths import REPO_ROOT


def test_text_table_aligns_formats_and_checks_its_shape():
    text = text_table(("method", "return"), [("dqn", 1.23456), ("ppo", None)], ("", ".2f"))
    assert text.splitlines() == ["method  return", "dqn       1.23", "ppo          –"]
    with pytest.raises(ValueError, match="has 1 cells, the header 2"):
        text_table(("a", "b"), [(1,)])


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


def test_results_shown_at_smoke_say_first_that_they_are_not_results(tmp_path, capsys):
    from priorlib.experiments.contract import SMOKE_NOTICE, Run
    from priorlib.report.store import ResultStore

    table = text_table(("a",), [("x",)])
    for profile, noticed in (("smoke", True), ("default", False)):
        run = Run(ResultStore("ch02", profile, root=tmp_path), {}, None)
        run.show(table, "a note")
        out = capsys.readouterr().out
        assert (out.splitlines()[0] == SMOKE_NOTICE) is noticed
        assert out.endswith("a\nx\na note\n") and (SMOKE_NOTICE in out) is noticed
