"""Whether a chapter's claim rules were committed before the run they judge.

A chapter's rules live in one file (``priorlib/experiments/chNN_claims.py``; ``chNN.py`` where a chapter has no
claims module yet, which is stricter: any change to its run code counts as a rule change). The rules' commit is
the last commit that changed that file (``uncommitted`` when the file differs from HEAD). The rules were fixed
before a run when that commit is an ancestor of (or is) the code commit of every unit the claims are judged on: the
file the run was judged by is then the file that existed when it ran. Otherwise — a rule written or changed after
its run, results whose commit git does not know, no git at all — the rows are ``post_hoc`` until a run on fresh
seeds confirms them.
"""

from __future__ import annotations

import subprocess
from collections.abc import Iterable
from functools import lru_cache
from pathlib import Path

from priorlib.paths import REPO_ROOT
from priorlib.report.files import read_json

UNCOMMITTED = "uncommitted"


def rules_file(chapter: str) -> Path:
    """The file that holds ``chapter``'s claim rules."""
    base = REPO_ROOT / "priorlib" / "experiments"
    own = base / f"{chapter}_claims.py"
    return own if own.exists() else base / f"{chapter}.py"


def _git(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["git", *args], cwd=REPO_ROOT, capture_output=True, text=True, timeout=20)


@lru_cache(maxsize=64)
def rules_commit(path: Path) -> str:
    """The last commit that changed ``path``; ``uncommitted`` when the file differs from HEAD or git knows none."""
    try:
        rel = Path(path).resolve().relative_to(REPO_ROOT.resolve()).as_posix()
        if _git("status", "--porcelain", "--", rel).stdout.strip():
            return UNCOMMITTED
        out = _git("log", "-1", "--format=%H", "--", rel).stdout.strip()
    except (OSError, subprocess.SubprocessError, ValueError):
        return UNCOMMITTED
    return out or UNCOMMITTED


@lru_cache(maxsize=4096)
def _is_ancestor(a: str, b: str) -> bool:
    try:
        return _git("merge-base", "--is-ancestor", a, b).returncode == 0
    except (OSError, subprocess.SubprocessError):
        return False


def fixed_before(commit: str, run_commits: Iterable[str]) -> bool:
    """True when the rules' ``commit`` is an ancestor of (or is) every commit in ``run_commits`` (none: False)."""
    runs = sorted({str(c) for c in run_commits if c})
    if commit == UNCOMMITTED or not runs or "unknown" in runs:
        return False
    return all(_is_ancestor(commit, r) for r in runs)


def run_commits(results_dir: Path) -> set[str]:
    """The code commits of every finished unit in a chapter's results folder (one profile)."""
    out: set[str] = set()
    for p in sorted(Path(results_dir).glob("*.json")):
        if p.name == "claims.json":
            continue
        doc = read_json(p)
        prov = doc.get("provenance", {})
        units = prov.get("unit_commit") or {}
        out |= {str(c) for c in units.values()}
        missing = set(doc.get("units", {})) - set(units)
        if missing:
            out.add(str(prov.get("git", {}).get("commit", "unknown")))
    return out
