"""Thesis claims set beside our numbers, with verdicts decided by graded checks.

A chapter states each of its rows of ``claims.md`` once, as a :class:`ClaimRule` (id, kind, statement, the
thesis's value and the line of the thesis it judges, the rule and — for rows that depend on learning — the
precondition under which the run can test the claim). After the run, :meth:`ClaimRule.judge` turns the graded
checks of :mod:`priorlib.report.checks` into a :class:`Claim` (:func:`judge`):

* ``not_run`` — the claim's conditions did not run at this profile (never ``inconclusive``);
* ``inconclusive`` — a precondition is not established (it fails, or its interval does not separate), or checks
  are undetermined and none fails: ``reason`` names which, with the seeds that would decide them;
* checks of a negative claim ("X does not solve Y") count only when every positive control of the same run holds;
* ``reproduced`` — every counted check holds (``partial`` instead when part of the claim was not run);
* ``partial`` — some counted checks hold and some fail; ``not_reproduced`` — a check fails and none holds.

Rows of kind ``setup`` check construction, arithmetic, or follow from the method's construction; ``result`` rows
depend on a run. Each row records the version and commit of its rules and whether they were committed before the
run that judged it (``post_hoc``: :mod:`priorlib.report.rules`).
"""

from __future__ import annotations

import re
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from priorlib.paths import RESULTS_DIR
from priorlib.report.checks import Check, point_check
from priorlib.report.provenance import provenance
from priorlib.report.files import read_json, write_json

VERDICTS = ("reproduced", "partial", "not_reproduced", "inconclusive", "not_run")
KINDS = ("setup", "result")
#: The roles a check plays in a claim.
ROLES = ("check", "negative", "control", "precondition")
#: The method of a check converted from a rule that predates graded checks (a bare boolean).
UNGRADED = "point: ungraded (this rule predates graded checks)"


@dataclass(frozen=True)
class Claim:
    """One row of ``claims.md`` evaluated: the thesis's value, ours, a verdict, why, and every graded check."""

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
    checks: list[dict[str, Any]] = field(default_factory=list)
    thesis_lines: list[int] = field(default_factory=list)
    rules_version: int = 1
    rules_commit: str = ""
    post_hoc: bool | None = None

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"unknown verdict {self.verdict!r} for claim {self.id}; allowed: {', '.join(VERDICTS)}")
        if self.kind not in KINDS:
            raise ValueError(f"unknown kind {self.kind!r} for claim {self.id}; allowed: {', '.join(KINDS)}")
        if self.verdict in ("inconclusive", "not_run") and not self.reason:
            raise ValueError(f"claim {self.id} is {self.verdict} without a reason")


def _as_checks(checks: Any, role: str) -> list[Check]:
    """Checks as a list of :class:`Check`; a legacy ``{sentence: bool}`` dict becomes ungraded point checks."""
    if checks is None:
        return []
    if isinstance(checks, dict):
        out = []
        for i, (text, ok) in enumerate(checks.items()):
            if isinstance(ok, Check):
                out.append(ok)
                continue
            key = re.sub(r"[^a-z0-9]+", "_", str(text).lower()).strip("_")[:60] or f"{role}_{i}"
            out.append(point_check(key, str(text), bool(ok), UNGRADED.removeprefix("point: ")))
        return out
    out = list(checks)
    bad = [c for c in out if not isinstance(c, Check)]
    if bad:
        raise TypeError(f"{role} checks must be priorlib.report.checks.Check objects, got {bad[:3]!r}")
    return out


def _names(checks: list[Check]) -> str:
    return "; ".join(c.summary() for c in checks)


def judge(checks: Any, preconditions: Any = None, negative: Any = None, controls: Any = None,
          untested: list[str] | None = None, not_run: str | None = None) -> tuple[str, str]:
    """A verdict and its reason from a claim's graded checks (see the module docstring).

    ``untested``: parts of the claim whose conditions did not run at this profile; when every part is untested
    (no counted check) the verdict is ``not_run``. ``not_run``: the reason the claim's conditions did not run at
    all (the verdict is then ``not_run``, whatever else is given).
    """
    if not_run:
        return "not_run", not_run
    pre = _as_checks(preconditions, "precondition")
    unmet = [c for c in pre if not c.holds]
    if unmet:
        return "inconclusive", "precondition not established: " + _names(unmet) + \
            "".join(f" — {c.text}" for c in unmet[:1])
    counted, notes, dropped = _as_checks(checks, "check"), [], False
    neg, ctl = _as_checks(negative, "negative"), _as_checks(controls, "control")
    if neg:
        failed_ctl = [c for c in ctl if not c.holds]
        if ctl and not failed_ctl:
            counted += neg
        else:
            dropped = True
            why = _names(failed_ctl) if failed_ctl else "no positive control"
            notes.append(f"negative checks not counted ({', '.join(c.key for c in neg)}): positive control not "
                         f"established: {why}")
    if untested:
        notes.append("not tested at this profile: " + "; ".join(untested))
    if not counted:
        if untested and not dropped:
            return "not_run", "; ".join(notes)
        return "inconclusive", "; ".join(notes) or "no check could be made"
    held = [c for c in counted if c.outcome == "holds"]
    failed = [c for c in counted if c.outcome == "fails"]
    open_ = [c for c in counted if c.outcome == "undetermined"]
    if open_:
        notes.insert(0, "undetermined: " + _names(open_))
    if failed:
        notes.insert(0, "failed: " + "; ".join(c.key for c in failed))
    if failed:
        verdict = "partial" if held else "not_reproduced"
    elif open_:
        verdict = "inconclusive"
    else:
        verdict = "partial" if (dropped or untested) else "reproduced"
    return verdict, "; ".join(notes)


def verdict_from_checks(checks: dict[str, bool]) -> str:
    """The verdict of plain point checks (see :func:`judge`); ``not_run`` when there are none."""
    if not checks:
        return "not_run"
    return judge(checks)[0]


@dataclass(frozen=True)
class ClaimRule:
    """A claim as the chapter states it: its rule, the precondition for testing it, and the thesis lines it
    judges (``thesis_lines``: line numbers of ``thesis.txt``)."""

    id: str
    kind: str
    statement: str
    thesis: Any
    rule: str
    precondition: str = ""
    thesis_lines: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"unknown kind {self.kind!r} for claim rule {self.id}; allowed: {', '.join(KINDS)}")
        if not self.rule:
            raise ValueError(f"claim rule {self.id} states no rule")

    def judge(self, ours: Any, checks: Any, evidence: str, profile: str, seeds: Any = (),
              preconditions: Any = None, negative: Any = None, controls: Any = None,
              untested: list[str] | None = None, not_run: str | None = None) -> Claim:
        """The evaluated claim (see :func:`judge`); ``ours`` is what we measured. A result row must be judged with
        its precondition(s) unless its conditions did not run (``not_run``): ValueError otherwise."""
        if self.kind == "result" and not preconditions and not not_run:
            raise ValueError(f"result claim {self.id} judged without its precondition ({self.precondition!r})")
        verdict, reason = judge(checks, preconditions, negative, controls, untested, not_run)
        graded = [dict(c.as_dict(), role=role) for role, group in (
            ("precondition", preconditions), ("check", checks), ("negative", negative), ("control", controls))
            for c in _as_checks(group, role)]
        return Claim(self.id, self.statement, self.thesis, ours, verdict, evidence, profile, [int(s) for s in seeds],
                     rule=self.rule, kind=self.kind, precondition=self.precondition, reason=reason, checks=graded,
                     thesis_lines=list(self.thesis_lines))


def stamp_rules(claims: list[Claim], chapter: str, results_dir: Path, rules_version: int = 1) -> list[Claim]:
    """Each claim with its rules' version and commit and, for result rows, whether those rules were committed
    before every unit in ``results_dir`` ran (``post_hoc`` False) or not (True): :mod:`priorlib.report.rules`."""
    from dataclasses import replace

    from priorlib.report.rules import fixed_before, rules_commit, rules_file, run_commits

    commit = rules_commit(rules_file(chapter))
    runs = run_commits(results_dir)
    before = fixed_before(commit, runs)
    return [replace(c, rules_version=int(rules_version), rules_commit=commit,
                    post_hoc=None if c.kind == "setup" else not before) for c in claims]


def write_claims(chapter: str, profile: str, claims: list[Claim], path: Path, rules_version: int = 1) -> Path:
    """Write a chapter's ``claims.json`` at ``path`` (left as it is when only its provenance would change), each
    row stamped with its rules' provenance (:func:`stamp_rules`); duplicate ids raise ValueError."""
    ids = [c.id for c in claims]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ValueError(f"duplicate claim ids: {dup}")
    claims = stamp_rules(claims, chapter, Path(path).parent, rules_version)
    write_json(path, {"chapter": chapter, "profile": profile, "claims": [asdict(c) for c in claims],
                      "provenance": provenance()}, volatile=("provenance",))
    return path


def load_claims(profile: str, root: Path | None = None) -> dict[str, dict[str, Any]]:
    """Every chapter's claims file at ``profile``, keyed by chapter."""
    root = Path(root) if root else RESULTS_DIR
    return {p.parent.parent.name: read_json(p) for p in sorted(root.glob(f"*/{profile}/claims.json"))}


def _check_line(c: dict[str, Any]) -> str:
    est = c.get("estimate")
    iv = f" {est:.3g} [{c['low']:.3g}, {c['high']:.3g}]" if est is not None and c.get("low") is not None else \
        (f" {est:.3g}" if est is not None else "")
    tail = ""
    if c["outcome"] == "undetermined":
        tail = f" — {Check.from_dict({k: v for k, v in c.items() if k != 'role'}).needs()}"
    role = "" if c.get("role", "check") == "check" else f"{c['role']}: "
    # what was measured (the rule's sentence with its numbers), then whether it held
    return f"    {role}{c['key']} · {c['text']} → {c['outcome']}{iv}{tail}"


def claims_text(claims: list[Claim], checks: bool = True) -> str:
    """The claims as text: id, kind, verdict, whether the rule was fixed after its run (post hoc) and the reason;
    with ``checks``, each graded check below its claim (outcome, effect [95 % interval], the seeds that would
    decide it, the sentence with its numbers). Rich text: in JupyterLab a table, a long reason and the checks as
    lists."""
    from priorlib.report.text import RichText, html_table, split_top_level

    width = max((len(c.id) for c in claims), default=0)
    lines, rows = [], []
    for c in claims:
        mark = "  (rule post hoc)" if c.post_hoc else ""
        lines.append(f"{c.id:<{width}}  {c.kind:<6}  {c.verdict:<14}{mark}  {c.reason}".rstrip())
        check_lines = [_check_line(k) for k in c.checks] if checks else []
        lines += check_lines
        reason: str | list[str] = c.reason
        if len(c.reason) > 160 and len(split_top_level(c.reason)) > 1:
            reason = split_top_level(c.reason)
        rows.append([c.id, c.kind, c.verdict + (" (rule post hoc)" if c.post_hoc else ""), reason]
                    + ([[k.strip() for k in check_lines] or "–"] if checks else []))
    header = ["claim", "kind", "verdict", "reason"] + (["graded checks"] if checks else [])
    return RichText([("\n".join(lines), html_table(header, rows, "<" * len(header)))])
