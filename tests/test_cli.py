import json
import subprocess
import sys
import time

import pytest

from priorlib.cli import main, parse_value
from priorlib.paths import REPO_ROOT


def test_unknown_parameter_is_named(capsys):
    with pytest.raises(SystemExit) as e:
        main(["run", "ch02", "-p", "no_such_param", "1"])
    assert e.value.code != 0
    err = capsys.readouterr().err
    assert "no_such_param" in err and "allowed:" in err and "control_episodes" in err


def test_unknown_chapter_and_profile(capsys):
    with pytest.raises(SystemExit) as e:
        main(["run", "ch99"])
    err = capsys.readouterr().err
    assert e.value.code != 0 and "unknown chapter 'ch99'; available: worlds, agents, ch02" in err
    with pytest.raises(SystemExit) as e:
        main(["run", "ch02", "--profile", "fast"])
    assert e.value.code != 0 and "invalid choice: 'fast'" in capsys.readouterr().err


def test_parse_value():
    assert parse_value("3") == 3 and parse_value("[0, 1]") == [0, 1] and parse_value("True") is True
    assert parse_value("hello") == "hello"


def test_list_shows_parameters(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "ch02" in out and "-p seeds" in out


@pytest.mark.parametrize("args, named", [
    (["-p", "seeds", "notalist"], "-p seeds 'notalist' (ch02): seeds must be a list of integers"),
    (["-p", "gamma", "abc"], "-p gamma 'abc' (ch02): gamma must be a number"),
    (["-p", "control_episodes", "-5"], "-p control_episodes '-5' (ch02): control_episodes must be >= 1"),
    (["-p", "seeds", "[0, 0]"], "seeds must be distinct"),
    (["-p", "redo", "maybe"], "-p redo 'maybe': must be true or false"),
    (["-p", "seeds", "[0]", "-p", "seeds", "[1]"], "-p seeds given more than once"),
])
def test_bad_values_exit_2_within_a_second_naming_the_parameter(args, named):
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "priorlib", "run", "ch02", *args], cwd=REPO_ROOT,
                          capture_output=True, text=True, timeout=60)
    elapsed = time.perf_counter() - t0
    assert proc.returncode == 2 and named in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert elapsed < 1.0, f"took {elapsed:.2f} s"


def test_values_are_parsed_against_the_profile():
    from priorlib.cli import plan_runs, resolve_chapters

    (plan,) = plan_runs(resolve_chapters(["ch02"]), "default", [("redo", "no"), ("seeds", "[3, 4]"), ("gamma", "0")])
    assert plan.params == {"redo": False, "seeds": [3, 4], "gamma": 0}
    assert plan.prof.seeds == (3, 4) and plan.prof.gamma == 0.0 and not plan.place.published
    (plan,) = plan_runs(resolve_chapters(["ch02"]), "default", [("redo", "TRUE")])
    assert plan.params == {"redo": True} and plan.place.published     # redo alone is no override


def test_every_notebook_parameter_is_a_profile_keyword_or_a_flag():
    import inspect

    from priorlib.cli import FLAGS, notebook_parameters, profile_module
    from priorlib.experiments import CHAPTERS

    for spec in CHAPTERS.values():
        kwargs = set(inspect.signature(profile_module(spec).make_profile).parameters) - {"profile"}
        assert set(notebook_parameters(spec)) == kwargs | set(FLAGS), spec.key


def test_interrupt_says_what_is_kept_and_how_to_resume(monkeypatch, capsys):
    import priorlib.cli as cli

    def interrupted(*args, **kwargs):
        raise cli.Interrupted

    monkeypatch.setattr(cli, "run_notebook", interrupted)
    monkeypatch.setattr(cli, "finished_units", lambda d: 7)
    assert main(["run", "ch02", "--profile", "smoke"]) == 130
    captured = capsys.readouterr()
    assert "resuming: 7 finished unit(s)" in captured.out
    assert "interrupted: 7 finished unit(s) kept in data/results/ch02/smoke/; rerun the same command to resume" \
        in captured.err


def _tracked_bytes(*globs):
    return {p: p.read_bytes() for g in globs for p in sorted(REPO_ROOT.glob(g)) if p.is_file()}


def _ch02_smoke():
    """Chapter 2's smoke results, figures and manifest entries (other chapters' notebooks may write the rest of
    figures/smoke/ meanwhile, in the other test worker)."""
    from priorlib.report.manifest import load_manifest

    entries = {k: v for k, v in load_manifest(REPO_ROOT / "figures/smoke").items() if v["chapter"] == "ch02"}
    return _tracked_bytes("data/results/ch02/smoke/*", "figures/smoke/ch02/*"), entries


def test_override_run_goes_to_its_own_folder_and_touches_no_published_file():
    """The real command path: papermill executes the notebook; an override run writes only its run folder."""
    published = _tracked_bytes("data/results/ch02/default/*", "figures/ch02/*", "figures/manifest.json",
                               "figures/README.md")
    smoke_before = _ch02_smoke()
    proc = subprocess.run([sys.executable, "-m", "priorlib", "run", "ch02", "-p", "redo", "yes", "-p", "seeds", "[0, 1]",
                           "-p", "control_episodes", "40", "-p", "prediction_episodes", "40"],
                          cwd=REPO_ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    run = REPO_ROOT / "data/runs/ch02/default+control_episodes=40+prediction_episodes=40+seeds=0-1"
    assert f"run folder {run.relative_to(REPO_ROOT)}" in proc.stdout
    assert (run / "executed/ch02_mdp_tabular.ipynb").exists() and (run / "figures/README.md").exists()
    assert (run / "figures/ch02/fig2.3_optimal_value_policy.png").exists() and (run / "figures/manifest.json").exists()
    control = json.loads((run / "results/ch02/default/control.json").read_text())
    assert control["provenance"]["parameters"]["profile_budget"]["episodes"] == 40
    claims = json.loads((run / "results/ch02/default/claims.json").read_text())
    assert [c["id"] for c in claims["claims"]] == ["2.grid", "2.fig2.3", "2.table2.1", "2.algos"]
    assert oct((run / "results/ch02/default/control.json").stat().st_mode & 0o777) == oct(0o644)
    assert _tracked_bytes("data/results/ch02/default/*", "figures/ch02/*", "figures/manifest.json",
                          "figures/README.md") == published
    assert _ch02_smoke() == smoke_before


def test_floats_reach_the_notebook_as_numbers_and_relative_folders_are_resolved(tmp_path, monkeypatch):
    import yaml

    from priorlib.cli import _yaml, plan_runs, resolve_chapters

    (plan,) = plan_runs(resolve_chapters(["ch02"]), "default", [("gamma", "0.00001")])
    assert yaml.safe_load(_yaml({"profile": "default", **plan.params}))["gamma"] == 1e-05
    with pytest.raises(SystemExit) as e:        # a reproduce folder inside the published ones is refused
        main(["reproduce", "ch02", "--into", "."])
    assert e.value.code == 2


def test_reproduce_skips_chapters_without_published_results(capsys, monkeypatch, tmp_path):
    import priorlib.paths
    from priorlib.cli import UsageError, published_chapters, resolve_chapters

    real = priorlib.paths.results_dir          # ch05 as if registered before its first default run
    monkeypatch.setattr(priorlib.paths, "results_dir",
                        lambda key, profile: tmp_path / key if key == "ch05" else real(key, profile))
    specs = resolve_chapters(["ch02", "ch05"])
    assert [s.key for s in published_chapters(specs)] == ["ch02"]
    assert "skipping ch05" in capsys.readouterr().out
    with pytest.raises(UsageError, match="nothing to reproduce"):
        published_chapters(resolve_chapters(["ch05"]))
