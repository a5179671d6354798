"""Build ``figures/README.md``: a verdict summary over every row of the thesis's results list, one table of
result rows and one of setup rows (the rows not run yet included), and the figure gallery with each figure's
sources from ``figures/manifest.json``."""

from __future__ import annotations

import os
from collections import Counter
from pathlib import Path
from collections.abc import Sequence
from typing import Any

from priorlib.paths import PUBLISHED_PROFILE, REPO_ROOT, RESULTS_DIR, repo_path
from priorlib.report.claims import VERDICTS, load_claims
from priorlib.report.manifest import load_manifest
from priorlib.report.files import folder_lock, write_if_changed
from priorlib.report.thesis_claims import CLAIMS_FILE, thesis_rows

VERDICT_MARK = {"reproduced": "✅ reproduced", "partial": "🟡 partial", "not_reproduced": "❌ not reproduced",
                "inconclusive": "❔ inconclusive", "not_run": "⚪ not run"}
#: Longest "ours" cell before it is cut (the whole value is in the chapter's claims.json).
OURS_MAX = 500


def _compact(x: Any) -> str:
    if isinstance(x, dict):
        return "; ".join(f"{k}: {_compact(v)}" for k, v in x.items())
    if isinstance(x, list):
        return ", ".join(_compact(v) for v in x)
    if isinstance(x, float):
        return f"{x:.4g}"
    return str(x)


def _cell(x: Any, limit: int | None = None) -> str:
    text = x if isinstance(x, str) else _compact(x)
    text = str(text).replace("|", "\\|").replace("\n", " ")
    if limit is not None and len(text) > limit:
        text = text[:limit].rstrip() + " …"
    return text


def _link(path: str, figures_dir: Path) -> str:
    """A repository path as a markdown link relative to the report's folder."""
    rel = Path(os.path.relpath((REPO_ROOT / path).resolve(), figures_dir.resolve())).as_posix()
    return f"[{Path(path).name}]({rel})"


def _evidence(evidence: str, figures_dir: Path) -> str:
    parts = [p.strip() for p in str(evidence).split(";") if p.strip()]
    return ", ".join(_link(p, figures_dir) if (REPO_ROOT / p).exists() else f"`{p}`" for p in parts)


def _rows(profile: str, results_dir: Path) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Every row of claims.md with its evaluated claim (or None), and the chapters' rows of their own."""
    docs = load_claims(profile, results_dir)
    evaluated: dict[str, tuple[str, dict[str, Any], str]] = {}
    for chapter, doc in docs.items():
        commit = doc.get("provenance", {}).get("git", {}).get("commit", "unknown")[:10]
        for c in doc["claims"]:
            if "kind" not in c:
                raise ValueError(f"claims of {chapter} ({profile}) predate claim kinds: rerun the chapter "
                                 f"(python -m priorlib run {chapter} --profile {profile})")
            if c["id"] in evaluated:
                raise ValueError(f"claim {c['id']} is evaluated by both {evaluated[c['id']][0]} and {chapter}")
            evaluated[c["id"]] = (chapter, c, commit)
    thesis = thesis_rows()
    known = {r.id for r in thesis}
    rows = []
    for r in thesis:
        chapter, c, commit = evaluated.get(r.id, (r.chapter, None, ""))
        kind = c["kind"] if c else ("setup" if r.kind == "setup" else "result")
        rows.append({"id": r.id, "chapter": chapter, "kind": kind, "text": r.text, "claim": c, "commit": commit})
    own = [{"id": cid, "chapter": ch, "kind": c["kind"], "text": c["statement"], "claim": c, "commit": commit}
           for cid, (ch, c, commit) in evaluated.items() if cid not in known]
    return rows, own


def _table(rows: list[dict[str, Any]], figures_dir: Path, profile: str, results_dir: Path) -> list[str]:
    out = ["| id | thesis | ours | verdict | why | evidence | profile · judged at |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        c = r["claim"]
        if c is None:
            out.append(f"| `{r['id']}` | {_cell(r['text'], OURS_MAX)} | – | {VERDICT_MARK['not_run']} | "
                       f"{r['chapter']} will run it | – | – |")
            continue
        src = repo_path(results_dir / r["chapter"] / profile / "claims.json")
        ours = _cell(c["ours"], OURS_MAX) + f" ({_link(src, figures_dir)})"
        why = _cell(c.get("reason", "")) or "–"
        verdict = VERDICT_MARK[c["verdict"]] + (" · post hoc" if c.get("post_hoc") else "")
        out.append(f"| `{r['id']}` | {_cell(c['thesis'])} | {ours} | {verdict} | {why} | "
                   f"{_evidence(c['evidence'], figures_dir)} | `{c['profile']}` · `{r['commit']}` |")
    return out


def summary_counts(rows: list[dict[str, Any]]) -> dict[str, Counter]:
    """Verdict counts of ``rows`` by kind ('result', 'setup') and over all."""
    counts = {"result": Counter(), "setup": Counter(), "all": Counter()}
    for r in rows:
        v = r["claim"]["verdict"] if r["claim"] else "not_run"
        counts[r["kind"]][v] += 1
        counts["all"][v] += 1
    return counts


def build_report(profile: str = PUBLISHED_PROFILE, figures_dir: Path | None = None,
                 results_dir: Path = RESULTS_DIR, *, chapters: Sequence[str]) -> Path:
    """Write the report of ``profile`` from its claims files (under ``results_dir``), figures and manifest (under
    ``figures_dir``) to ``figures_dir/README.md``. ``figures_dir`` None: the profile's own figures root,
    ``figures/`` for the published profile and ``figures/<profile>/`` for the others (never the published one).
    ``chapters``: the names of the figure folders the gallery shows (the caller's chapter registry; folders
    ``ch*`` are shown too), in name order."""
    from priorlib.runs import profile_figures_root

    figures_dir = profile_figures_root(profile) if figures_dir is None else Path(figures_dir)
    with folder_lock(figures_dir):     # chapters finishing at once: the last writer reads every claims file written
        return _write_report(profile, figures_dir, results_dir, tuple(chapters))


def _write_report(profile: str, figures_dir: Path, results_dir: Path, chapters: tuple[str, ...]) -> Path:
    manifest = load_manifest(figures_dir)
    rows, own = _rows(profile, results_dir)
    counts = summary_counts(rows)
    lines = ["# priorlib — figures and claims", "",
             f"Generated by `python -m priorlib report` from the `{profile}` profile's results. Each row is decided "
             "by graded checks (`priorlib/report/checks.py`): a check holds or fails only when its 95 % interval "
             "separates, otherwise it is undetermined and the `why` column gives the seeds that 80 % power would "
             "need. `reproduced` needs every counted check to hold; `inconclusive` means the run could not test the "
             "claim (a precondition not established, or checks undetermined); `not_run` that its conditions did not "
             "run at this profile. A row marked *post hoc* was judged by rules committed after its run: it stands "
             "unconfirmed until a run on fresh seeds, with the rules fixed first, judges it again.", "",
             f"## Summary: the {len(rows)} rows of the thesis's results list", "",
             f"From {_link(CLAIMS_FILE.relative_to(REPO_ROOT).as_posix(), figures_dir)}. "
             "Setup rows check construction or arithmetic; only result rows depend on a run.", "",
             "| verdict | result rows | setup rows | all |", "|---|---:|---:|---:|"]
    for v in VERDICTS:
        lines.append(f"| {VERDICT_MARK[v]} | {counts['result'][v]} | {counts['setup'][v]} | {counts['all'][v]} |")
    lines.append(f"| **total** | {sum(counts['result'].values())} | {sum(counts['setup'].values())} | "
                 f"{sum(counts['all'].values())} |")
    post = [r for r in rows if r["claim"] and r["claim"].get("post_hoc")]
    post_own = [r for r in own if r["claim"] and r["claim"].get("post_hoc")]
    lines += ["", f"{len(post)} of the {sum(counts['result'].values())} result rows are judged *post hoc* (rules "
              "committed after the run they judge): " + (", ".join(f"`{r['id']}`" for r in post) or "none") + "." +
              (f" Of our own rows, {len(post_own)}: " + ", ".join(f"`{r['id']}`" for r in post_own) + "."
               if post_own else "")]
    if own:
        lines += ["", "Rows of our own (checks against a peer, not in the thesis): " +
                  ", ".join(f"`{r['id']}` {VERDICT_MARK[r['claim']['verdict']]}" for r in own) + "."]
    lines += ["", "## Result rows: thesis vs ours", ""]
    lines += _table([r for r in rows if r["kind"] == "result"] + [r for r in own if r["kind"] == "result"],
                    figures_dir, profile, results_dir)
    lines += ["", "## Setup rows: construction and arithmetic", ""]
    lines += _table([r for r in rows if r["kind"] == "setup"] + [r for r in own if r["kind"] == "setup"],
                    figures_dir, profile, results_dir)
    lines += ["", "## Gallery", "", "Each figure with the results files it was drawn from (`figures/manifest.json`) "
              "and the commit it was drawn at.", ""]
    folders = sorted((p for p in figures_dir.iterdir() if p.is_dir() and (p.name in chapters or p.name.startswith("ch"))),
                     key=lambda p: p.name) if figures_dir.exists() else []
    for chdir in folders:
        pngs = sorted(chdir.glob("*.png"))
        if not pngs:
            continue
        lines += [f"### {chdir.name}", ""]
        for png in pngs:
            rel = png.relative_to(figures_dir).as_posix()
            entry = manifest.get(repo_path(png))
            lines.append(f"**{png.stem}**")
            if entry:
                srcs = [_link(s["results"], figures_dir) if "results" in s else _link(s["file"], figures_dir)
                        for s in entry["sources"]]
                lines.append(f"— drawn at `{entry['drawn_at_commit'][:10]}` from {', '.join(srcs)}")
            lines += ["", f"![{png.stem}]({rel})", ""]
    out = figures_dir / "README.md"
    write_if_changed(out, ("\n".join(lines).rstrip() + "\n").encode())
    return out
