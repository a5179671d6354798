"""Where runs write: published folders only for an unmodified default profile."""

import pytest

from priorlib.experiments.ch02_profile import PROFILES, make_profile
from priorlib.paths import FIGURES_DIR, RESULTS_DIR
from priorlib.runs import MAX_NAME, RUNS_DIR, place_for, profile_overrides, run_name


def test_unmodified_default_is_the_only_published_place(monkeypatch):
    monkeypatch.delenv("PRIORLIB_RUN_DIR", raising=False)
    place = place_for("ch02", make_profile("default"), PROFILES["default"])
    assert place.published and place.results_dir == RESULTS_DIR / "ch02" / "default"
    assert place.figures_dir == FIGURES_DIR / "ch02" and place.report == FIGURES_DIR / "README.md"
    # the same values given explicitly are no override
    same = make_profile("default", gamma=0.9, control_episodes=PROFILES["default"].control_episodes)
    assert place_for("ch02", same, PROFILES["default"]).published
    smoke = place_for("ch02", make_profile("smoke"), PROFILES["smoke"])
    assert not smoke.published and smoke.name is None
    assert smoke.results_dir == RESULTS_DIR / "ch02" / "smoke" and smoke.figures_root == FIGURES_DIR / "smoke"


def test_overrides_get_a_run_folder_named_after_them(monkeypatch):
    monkeypatch.delenv("PRIORLIB_RUN_DIR", raising=False)
    prof = make_profile("default", seeds=[0, 1, 2], control_episodes=5000)
    assert profile_overrides(prof, PROFILES["default"]) == {"seeds": (0, 1, 2), "control_episodes": 5000}
    place = place_for("ch02", prof, PROFILES["default"])
    assert not place.published and place.name == "default+control_episodes=5000+seeds=0-1-2"
    root = RUNS_DIR / "ch02" / place.name
    assert place.results_dir == root / "results" / "ch02" / "default"
    assert place.figures_dir == root / "figures" / "ch02" and place.report == root / "figures" / "README.md"
    assert "published results are not touched" in place.describe() and "control_episodes=5000" in place.describe()


def test_long_names_are_hashed_and_distinct():
    a = run_name("full", {"seeds": tuple(range(40))})
    b = run_name("full", {"seeds": tuple(range(41))})
    assert len(a) <= MAX_NAME and len(b) <= MAX_NAME and a != b and a.startswith("full+seeds+")


def test_run_dir_takes_results_and_figures(tmp_path, monkeypatch):
    monkeypatch.setenv("PRIORLIB_RUN_DIR", str(tmp_path / "verify"))
    place = place_for("ch02", make_profile("default"), PROFILES["default"])
    assert not place.published
    assert place.results_dir == tmp_path / "verify" / "results" / "ch02" / "default"
    assert place.figures_dir == tmp_path / "verify" / "figures" / "ch02"


def test_profile_types_and_ranges_are_checked():
    with pytest.raises(ValueError, match="gamma must be a number, got 'abc'"):
        make_profile("default", gamma="abc")
    with pytest.raises(ValueError, match="control_episodes must be an integer, got 2.5"):
        make_profile("default", control_episodes=2.5)
    with pytest.raises(ValueError, match=r"seeds must be distinct, got \[1, 1\]"):
        make_profile("default", seeds=[1, 1])
    with pytest.raises(ValueError, match="seeds must be integers >= 0"):
        make_profile("default", seeds=[-1])
    assert make_profile("default", gamma=0).gamma == 0.0       # an int is a fine float


def test_a_run_folder_may_not_overlap_the_published_folders():
    from priorlib.paths import DATA_DIR, REPO_ROOT
    for bad in (REPO_ROOT, DATA_DIR, RESULTS_DIR, FIGURES_DIR / "x"):
        with pytest.raises(ValueError, match="would write into the published"):
            place_for("ch02", make_profile("default"), PROFILES["default"], run_dir=bad)


def test_the_kernel_writes_where_the_command_line_placed_it(monkeypatch, tmp_path):
    """The command line hands the kernel its place and the profile it validated: the notebook does not place the
    run again, and a profile rebuilt differently is refused, naming the field."""
    from priorlib.experiments import ch02
    from priorlib.experiments.contract import open_run
    from priorlib.runs import PLACE_ENV, RunPlace, place_from_env, place_to_env

    monkeypatch.delenv(PLACE_ENV, raising=False)
    prof = make_profile("default", seeds=[0, 1], control_episodes=40)
    assert place_from_env("ch02", prof) is None                       # not started by the command line
    cli_place = RunPlace("ch02", "default", tmp_path / "results", tmp_path / "figures", "a-run", (("seeds", (0, 1)),))
    monkeypatch.setenv(PLACE_ENV, place_to_env(cli_place, prof))
    got = place_from_env("ch02", prof)
    assert (got.results_dir, got.figures_dir, got.name) == (cli_place.results_dir, cli_place.figures_dir, "a-run")
    assert got.describe() == cli_place.describe()
    assert place_from_env("ch03", prof) is None                       # another chapter's place is not this one's
    run = open_run(ch02, prof)
    assert run.store.dir == tmp_path / "results" / "ch02" / "default" and run.place == got
    with pytest.raises(ValueError, match=r"control_episodes: 40 on the command line, 41 in the notebook"):
        open_run(ch02, make_profile("default", seeds=[0, 1], control_episodes=41))
