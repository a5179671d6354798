"""Thesis claims set beside our numbers, with verdicts decided by rules written in code."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from priorlib.paths import RESULTS_DIR
from priorlib.report.provenance import provenance
from priorlib.report.store import read_json, write_json

VERDICTS = ("reproduced", "partial", "not_reproduced", "not_run")


@dataclass(frozen=True)
class Claim:
    """One row of ``../shared/thesis/claims.md`` evaluated: the thesis's value, ours and a verdict."""

    id: str
    statement: str
    thesis: Any
    ours: Any
    verdict: str
    evidence: str
    profile: str
    seeds: list[int] = field(default_factory=list)
    rule: str = ""

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"unknown verdict {self.verdict!r} for claim {self.id}; allowed: {', '.join(VERDICTS)}")


def verdict_from_checks(checks: dict[str, bool]) -> str:
    """reproduced if every check holds, partial if some do, not_reproduced if none, not_run if there are none."""
    if not checks:
        return "not_run"
    n = sum(bool(v) for v in checks.values())
    return "reproduced" if n == len(checks) else "partial" if n else "not_reproduced"


def write_claims(chapter: str, profile: str, claims: list[Claim], root: Path | None = None) -> Path:
    """Write ``claims.json`` for a chapter and profile; duplicate ids raise ValueError."""
    ids = [c.id for c in claims]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ValueError(f"duplicate claim ids: {dup}")
    path = (Path(root) if root else RESULTS_DIR) / chapter / profile / "claims.json"
    write_json(path, {"chapter": chapter, "profile": profile, "claims": [asdict(c) for c in claims],
                      "provenance": provenance()})
    return path


def load_claims(profile: str, root: Path | None = None) -> dict[str, dict[str, Any]]:
    """Every chapter's claims file at ``profile``, keyed by chapter."""
    root = Path(root) if root else RESULTS_DIR
    return {p.parent.parent.name: read_json(p) for p in sorted(root.glob(f"*/{profile}/claims.json"))}
