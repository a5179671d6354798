"""Where a run writes: the published results, a profile's scratch folders, or a run folder of its own.

Only an unmodified ``default`` run writes the published results (``data/results/<chapter>/default/``), the
published figures (``figures/<chapter>/``), ``figures/manifest.json`` and ``figures/README.md``. An unmodified
``smoke`` or ``full`` run writes ``data/results/<chapter>/<profile>/`` and ``figures/<profile>/``. A run whose
profile differs from the named one (``-p`` overrides, or changed values in the notebook's parameters cell) writes
everything — results, figures, manifest, report — under a run folder named from its overrides,
``data/runs/<chapter>/<profile>+<name>=<value>…/``. ``PRIORLIB_RUN_DIR`` (set by ``make reproduce``) sends a
run's results and figures to a folder of the caller's choosing, beside the published ones.

This module loads nothing heavy: the command line uses it before any notebook starts.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from priorlib.paths import DATA_DIR, FIGURES_DIR, PUBLISHED_PROFILE, RESULTS_DIR, repo_path

RUNS_DIR = DATA_DIR / "runs"
#: Environment variable naming a folder that takes a run's results and figures (``make reproduce`` sets it).
RUN_DIR_ENV = "PRIORLIB_RUN_DIR"
#: Environment variable by which the command line hands the kernel the place it computed (and the profile it
#: validated), so the notebook neither places the run again nor rebuilds its profile differently.
PLACE_ENV = "PRIORLIB_RUN_PLACE"
#: Longest run-folder name spelled out from its overrides; longer ones are shortened with a hash.
MAX_NAME = 80


@dataclass(frozen=True)
class RunPlace:
    """Where one chapter run writes. ``results_root`` holds ``<chapter>/<profile>/`` results folders;
    ``figures_root`` holds ``<chapter>/`` figure folders, ``manifest.json`` and the report ``README.md``."""

    chapter: str
    profile: str
    results_root: Path
    figures_root: Path
    name: str | None = None            # the run folder's name (None: the profile's own folders)
    overrides: tuple[tuple[str, Any], ...] = ()

    @property
    def published(self) -> bool:
        """True for the companion's published results (an unmodified default run, no run folder)."""
        return self.profile == PUBLISHED_PROFILE and self.results_root == RESULTS_DIR \
            and self.figures_root == FIGURES_DIR

    @property
    def results_dir(self) -> Path:
        return self.results_root / self.chapter / self.profile

    @property
    def figures_dir(self) -> Path:
        return self.figures_root / self.chapter

    @property
    def manifest(self) -> Path:
        return self.figures_root / "manifest.json"

    @property
    def report(self) -> Path:
        return self.figures_root / "README.md"

    def figure_files(self, names: dict[str, str]) -> dict[str, Path]:
        """Each named figure file (key → file name) in :attr:`figures_dir`."""
        return {k: self.figures_dir / v for k, v in names.items()}

    def describe(self) -> str:
        """One line saying where this run writes."""
        if self.published:
            return f"{self.chapter}: published results -> {repo_path(self.results_dir)}, figures -> " \
                   f"{repo_path(self.figures_dir)}"
        if self.name is None:
            return f"{self.chapter}: {self.profile} results -> {repo_path(self.results_dir)}, figures -> " \
                   f"{repo_path(self.figures_dir)}"
        what = ", ".join(f"{k}={_text(v)}" for k, v in self.overrides) or "no overrides"
        return (f"{self.chapter}: run folder {repo_path(self.results_root.parent)} ({self.profile} with {what}); "
                f"the published results are not touched")


def profile_figures_root(profile: str) -> Path:
    """The figures root of an unmodified profile: ``figures/`` for default, ``figures/<profile>/`` otherwise."""
    return FIGURES_DIR if profile == PUBLISHED_PROFILE else FIGURES_DIR / profile


def profile_overrides(prof: Any, base: Any) -> dict[str, Any]:
    """The fields of profile ``prof`` whose values differ from ``base`` (the named profile), in field order."""
    if type(prof) is not type(base):
        raise TypeError(f"profile {prof!r} is not a {type(base).__name__}")
    return {f.name: getattr(prof, f.name) for f in dataclasses.fields(prof)
            if getattr(prof, f.name) != getattr(base, f.name)}


def _text(value: Any) -> str:
    if isinstance(value, (list, tuple)):
        return "-".join(_text(v) for v in value)
    if dataclasses.is_dataclass(value):
        return "cfg" + hashlib.sha1(repr(value).encode()).hexdigest()[:8]
    return str(value)


def run_name(profile: str, overrides: dict[str, Any]) -> str:
    """A run folder's name from its profile and overrides, e.g. ``default+control_episodes=5000+seeds=0-1-2``
    (names sorted; a name longer than :data:`MAX_NAME` ends in a hash of the overrides instead)."""
    parts = [f"{k}={_text(v)}" for k, v in sorted(overrides.items())]
    name = "+".join([profile, *parts])
    name = re.sub(r"[^A-Za-z0-9._=+-]", "_", name)
    if len(name) > MAX_NAME:
        digest = hashlib.sha1(json.dumps(sorted(overrides.items()), default=repr).encode()).hexdigest()[:12]
        name = f"{profile}+{'+'.join(sorted(overrides))}"[:MAX_NAME - 14] + f"+{digest}"
    return name


def place_for(chapter: str, prof: Any, base: Any, run_dir: str | Path | None = None) -> RunPlace:
    """Where a run of ``chapter`` with profile ``prof`` (derived from the named profile ``base``) writes.

    ``run_dir`` (default: ``$PRIORLIB_RUN_DIR``) puts results under ``<run_dir>/results`` and figures under
    ``<run_dir>/figures``. Otherwise a profile with overrides gets ``data/runs/<chapter>/<run name>/``, and an
    unmodified one its profile's folders.
    """
    overrides = profile_overrides(prof, base)
    name = run_name(prof.name, overrides) if overrides else None
    run_dir = run_dir if run_dir is not None else os.environ.get(RUN_DIR_ENV) or None
    items = tuple(overrides.items())
    if run_dir is not None:
        root = Path(run_dir).resolve()
        if overrides:
            root = root / name
        for published in (RESULTS_DIR, FIGURES_DIR):
            for mine in (root / "results", root / "figures"):
                if mine == published or mine.is_relative_to(published) or published.is_relative_to(mine):
                    raise ValueError(f"run folder {root} would write into the published {repo_path(published)}/; "
                                     f"choose a folder outside data/results/ and figures/")
        return RunPlace(chapter, prof.name, root / "results", root / "figures", name or root.name, items)
    if overrides:
        root = RUNS_DIR / chapter / name
        return RunPlace(chapter, prof.name, root / "results", root / "figures", name, items)
    return RunPlace(chapter, prof.name, RESULTS_DIR, profile_figures_root(prof.name))


def _profile_record(prof: Any) -> dict[str, Any]:
    """A profile's fields as JSON gives them back (tuples as lists), for comparing two processes' profiles."""
    return json.loads(json.dumps(dataclasses.asdict(prof), default=repr))


def place_to_env(place: RunPlace, prof: Any) -> str:
    """The value of :data:`PLACE_ENV` for a run at ``place`` with the validated profile ``prof``."""
    return json.dumps({"chapter": place.chapter, "profile": place.profile, "results_root": str(place.results_root),
                       "figures_root": str(place.figures_root), "name": place.name,
                       "overrides": [[k, _text(v)] for k, v in place.overrides],
                       "profile_fields": _profile_record(prof)})


def place_from_env(chapter: str, prof: Any) -> RunPlace | None:
    """The place the command line computed for this run (None when the notebook was not started by it, or for
    another chapter). ValueError names every field in which the notebook's profile differs from the one the
    command line validated."""
    text = os.environ.get(PLACE_ENV)
    if not text:
        return None
    doc = json.loads(text)
    if doc["chapter"] != chapter:
        return None
    mine = _profile_record(prof)
    diff = [f"{k}: {doc['profile_fields'].get(k)!r} on the command line, {v!r} in the notebook"
            for k, v in mine.items() if doc["profile_fields"].get(k) != v]
    if diff:
        raise ValueError(f"{chapter}: the notebook's profile differs from the one the command line validated ("
                         + "; ".join(diff) + ")")
    return RunPlace(chapter, doc["profile"], Path(doc["results_root"]), Path(doc["figures_root"]), doc["name"],
                    tuple((k, v) for k, v in doc["overrides"]))
