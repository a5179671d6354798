"""Where a result came from: git commit, package versions, interpreter and machine."""

from __future__ import annotations

import platform
import subprocess
import sys
from datetime import datetime, timezone
from importlib import metadata

from priorlib.paths import REPO_ROOT

#: Packages whose versions every result records.
TRACKED_PACKAGES = (
    "priorlib", "numpy", "scipy", "torch", "gymnasium", "stable-baselines3", "pybullet", "scikit-learn",
    "matplotlib", "papermill",
)


def git_commit() -> dict[str, object]:
    """The repository's HEAD commit and whether code differed from it (changes under data/ and figures/,
    the outputs of runs, do not count)."""
    def git(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=REPO_ROOT, capture_output=True, text=True, timeout=10).stdout.strip()

    try:
        commit = git("rev-parse", "HEAD") or "unknown"
        dirty = bool(git("status", "--porcelain", "--untracked-files=no", "--", ".", ":!data", ":!figures"))
    except (OSError, subprocess.SubprocessError):
        commit, dirty = "unknown", False
    return {"commit": commit, "dirty": dirty}


def package_versions(names: tuple[str, ...] = TRACKED_PACKAGES) -> dict[str, str]:
    """Installed versions of ``names`` ("not installed" where absent)."""
    out = {}
    for name in names:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def provenance() -> dict[str, object]:
    """A provenance record for a result written now."""
    return {
        "git": git_commit(),
        "packages": package_versions(),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "written_at": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }
