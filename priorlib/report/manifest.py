"""``figures/manifest.json``: which results files and commit every published figure was drawn from.

A chapter declares, for each of its figures, the experiments (results files of its store) or repository
files it is drawn from (``FIGURE_SOURCES``); after drawing, :func:`record_figures` writes one entry per
figure: the results files with the commits their units were computed at, the commit the figure was drawn
at, and the PNG's SHA-256 (so an entry can be matched to the file beside it). Each figures root has its own
manifest: ``figures/manifest.json`` for the published figures, ``figures/<profile>/manifest.json`` and a run
folder's ``figures/manifest.json`` for the others.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from priorlib.paths import FIGURES_DIR, REPO_ROOT, repo_path
from priorlib.report.provenance import git_commit
from priorlib.report.files import folder_lock, read_json, write_json
from priorlib.report.store import ResultStore

def manifest_path(figures_root: Path = FIGURES_DIR) -> Path:
    """The manifest of the figures under ``figures_root`` (``figures/``, ``figures/<profile>/`` or a run folder's
    ``figures/``; see :class:`priorlib.runs.RunPlace`)."""
    return Path(figures_root) / "manifest.json"


#: Entry fields that say when a figure was drawn rather than what it shows: a redraw that changes nothing else
#: keeps the old entry (and the file stays byte-identical).
VOLATILE = ("drawn_at_commit", "code_dirty")


def _same(old: Mapping[str, Any] | None, new: Mapping[str, Any]) -> bool:
    if old is None or (old.get("code_dirty") and not new.get("code_dirty")):   # a clean redraw clears "dirty"
        return False
    return {k: v for k, v in old.items() if k not in VOLATILE} == {k: v for k, v in new.items() if k not in VOLATILE}


def _source(store: ResultStore, name: str) -> dict[str, Any]:
    """One source: an experiment of ``store`` (a plain name: its results file and unit commits) or a repository
    file (a path with a ``/``, such as ``data/maps/ch4_env1.json`` or ``priorlib/envs/pirate/robot.py``)."""
    if "/" in name:
        path = REPO_ROOT / name
        if not path.exists():
            raise FileNotFoundError(f"figure source {name!r} is neither an experiment of {store.dir} nor a file")
        return {"file": name}
    path = store.path(name)
    if not path.exists():
        raise FileNotFoundError(f"figure source {name!r}: no results file at {path}")
    prov = read_json(path).get("provenance", {})
    commits = sorted(set(prov.get("unit_commit", {}).values()))
    return {"results": repo_path(path), "unit_commits": commits}


def record_figures(store: ResultStore, figures: Mapping[str, Path], sources: Mapping[str, Sequence[str]],
                   figures_root: Path = FIGURES_DIR) -> Path:
    """Add (or replace) the manifest entries of ``figures`` (key → PNG path), each from its ``sources``, in the
    manifest of ``figures_root``. An entry whose figure, sources and PNG are unchanged is kept as it was."""
    missing = sorted(set(figures) - set(sources))
    if missing:
        raise KeyError(f"figures without declared sources: {missing}")
    commit = git_commit()
    entries = {}
    for key, png in figures.items():
        png = Path(png)
        if not png.exists():
            raise FileNotFoundError(f"figure {key!r} was not drawn: no file at {png}")
        entries[repo_path(png)] = {"chapter": store.chapter, "profile": store.profile, "figure": key,
                              "sources": [_source(store, s) for s in sources[key]],
                              "drawn_at_commit": commit["commit"], "code_dirty": commit["dirty"],
                              "sha256": hashlib.sha256(png.read_bytes()).hexdigest()}
    path = manifest_path(figures_root)
    with folder_lock(path.parent):        # read, update, replace: chapters running at once keep each other's entries
        doc = read_json(path) if path.exists() else {"figures": {}}
        changed = {k: v for k, v in entries.items() if not _same(doc["figures"].get(k), v)}
        if changed or not path.exists():
            doc["figures"].update(changed)
            doc["figures"] = dict(sorted(doc["figures"].items()))
            write_json(path, doc)
    return path


def load_manifest(figures_root: Path = FIGURES_DIR) -> dict[str, Any]:
    """The figures of the manifest under ``figures_root`` (empty if there is none yet)."""
    path = manifest_path(figures_root)
    return read_json(path)["figures"] if path.exists() else {}
