"""Thesis claims set beside our numbers, with verdicts decided by rules written in code before any result.

A chapter states each of its rows of ``claims.md`` once, as a :class:`ClaimRule` (id, kind, statement,
the thesis's value, the rule and — for rows that depend on learning — the precondition under which the
run can test the claim). After the run, :meth:`ClaimRule.judge` turns the checks into a :class:`Claim`:

* ``inconclusive`` when a precondition fails (nothing learned, budget too small): the run could not test
  the claim, and ``reason`` says why;
* checks of a negative claim ("X does not solve Y") count only when every positive control of the same
  run holds; otherwise they are left out, and ``reason`` says so;
* then ``reproduced`` (every counted check holds), ``partial`` (some), ``not_reproduced`` (none).

Rows of kind ``setup`` check construction or arithmetic; ``result`` rows depend on a run.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from priorlib.paths import RESULTS_DIR
from priorlib.report.provenance import provenance
from priorlib.report.store import read_json, write_json

VERDICTS = ("reproduced", "partial", "not_reproduced", "inconclusive", "not_run")
KINDS = ("setup", "result")


@dataclass(frozen=True)
class Claim:
    """One row of ``claims.md`` evaluated: the thesis's value, ours, a verdict and why."""

    id: str
    statement: str
    thesis: Any
    ours: Any
    verdict: str
    evidence: str
    profile: str
    seeds: list[int] = field(default_factory=list)
    rule: str = ""
    kind: str = "result"
    precondition: str = ""
    reason: str = ""

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"unknown verdict {self.verdict!r} for claim {self.id}; allowed: {', '.join(VERDICTS)}")
        if self.kind not in KINDS:
            raise ValueError(f"unknown kind {self.kind!r} for claim {self.id}; allowed: {', '.join(KINDS)}")
        if self.verdict == "inconclusive" and not self.reason:
            raise ValueError(f"claim {self.id} is inconclusive without a reason")


def verdict_from_checks(checks: dict[str, bool]) -> str:
    """reproduced if every check holds, partial if some do, not_reproduced if none, not_run if there are none."""
    if not checks:
        return "not_run"
    n = sum(bool(v) for v in checks.values())
    return "reproduced" if n == len(checks) else "partial" if n else "not_reproduced"


def judge(checks: dict[str, bool], preconditions: dict[str, bool] | None = None,
          negative: dict[str, bool] | None = None, controls: dict[str, bool] | None = None,
          untested: list[str] | None = None) -> tuple[str, str]:
    """A verdict and its reason from a claim's checks.

    ``preconditions``: any False makes the claim ``inconclusive``. ``negative``: checks of negative statements,
    counted only when every one of ``controls`` (positive controls of the same run) holds. ``untested``: parts of
    the claim this run did not test (their conditions were not run at this profile); with any, the verdict is at
    best ``partial``.
    """
    failed_pre = [k for k, v in (preconditions or {}).items() if not v]
    if failed_pre:
        return "inconclusive", "precondition failed: " + "; ".join(failed_pre)
    counted, notes = dict(checks), []
    dropped = False
    if negative:
        failed_ctl = [k for k, v in (controls or {}).items() if not v]
        if controls and not failed_ctl:
            counted.update(negative)
        else:
            dropped = True
            why = "; ".join(failed_ctl) if failed_ctl else "no positive control"
            notes.append(f"negative checks not counted ({', '.join(negative)}): positive control failed: {why}")
    if untested:
        notes.append("not tested at this profile: " + "; ".join(untested))
    if not counted:
        return "inconclusive", "; ".join(notes) or "no check could be made"
    failed = [k for k, v in counted.items() if not v]
    if failed:
        notes.insert(0, "failed: " + "; ".join(failed))
    verdict = verdict_from_checks(counted)
    if (dropped or untested) and verdict == "reproduced":      # part of the claim was never tested
        verdict = "partial"
    return verdict, "; ".join(notes)


@dataclass(frozen=True)
class ClaimRule:
    """A claim as the chapter states it before running: its rule, and the precondition for testing it."""

    id: str
    kind: str
    statement: str
    thesis: Any
    rule: str
    precondition: str = ""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"unknown kind {self.kind!r} for claim rule {self.id}; allowed: {', '.join(KINDS)}")
        if not self.rule:
            raise ValueError(f"claim rule {self.id} states no rule")

    def judge(self, ours: Any, checks: dict[str, bool], evidence: str, profile: str, seeds: Any = (),
              preconditions: dict[str, bool] | None = None, negative: dict[str, bool] | None = None,
              controls: dict[str, bool] | None = None, untested: list[str] | None = None) -> Claim:
        """The evaluated claim (see :func:`judge`); ``ours`` is what we measured. A result row must be judged with
        its precondition(s): ValueError otherwise."""
        if self.kind == "result" and not preconditions:
            raise ValueError(f"result claim {self.id} judged without its precondition ({self.precondition!r})")
        verdict, reason = judge(checks, preconditions, negative, controls, untested)
        return Claim(self.id, self.statement, self.thesis, ours, verdict, evidence, profile, [int(s) for s in seeds],
                     rule=self.rule, kind=self.kind, precondition=self.precondition, reason=reason)


def write_claims(chapter: str, profile: str, claims: list[Claim], path: Path) -> Path:
    """Write a chapter's ``claims.json`` at ``path`` (left as it is when only its provenance would change);
    duplicate ids raise ValueError."""
    ids = [c.id for c in claims]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ValueError(f"duplicate claim ids: {dup}")
    write_json(path, {"chapter": chapter, "profile": profile, "claims": [asdict(c) for c in claims],
                      "provenance": provenance()}, volatile=("provenance",))
    return path


def load_claims(profile: str, root: Path | None = None) -> dict[str, dict[str, Any]]:
    """Every chapter's claims file at ``profile``, keyed by chapter."""
    root = Path(root) if root else RESULTS_DIR
    return {p.parent.parent.name: read_json(p) for p in sorted(root.glob(f"*/{profile}/claims.json"))}


def claims_text(claims: list[Claim]) -> str:
    """The claims as text: id, kind, verdict and the reason (failed checks, failed precondition)."""
    width = max((len(c.id) for c in claims), default=0)
    lines = []
    for c in claims:
        lines.append(f"{c.id:<{width}}  {c.kind:<6}  {c.verdict:<14}  {c.reason}".rstrip())
    return "\n".join(lines)
