"""``python -m priorlib run|list|report``: execute chapter notebooks with papermill, list them, build the report."""

from __future__ import annotations

import argparse
import ast
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from priorlib.experiments import CHAPTERS, ChapterSpec, chapter
from priorlib.paths import EXECUTED_DIR, PUBLISHED_PROFILE, REPO_ROOT
from priorlib.profiles import PROFILE_NAMES


class UsageError(Exception):
    """A bad command line: unknown chapter, profile or parameter."""


def notebook_parameters(spec: ChapterSpec) -> dict[str, dict[str, Any]]:
    """The ``-p`` parameters of a chapter notebook's ``parameters`` cell (name → papermill's description).

    ``profile`` is declared there too but is set with ``--profile``.
    """
    import papermill

    path = spec.notebook_path
    if not path.exists():
        raise UsageError(f"notebook of {spec.key} is missing: {path}")
    declared = dict(papermill.inspect_notebook(str(path)))
    declared.pop("profile", None)  # set with --profile
    return declared


def parse_value(text: str) -> Any:
    """A ``-p`` value as a Python literal (number, bool, list, None), else the plain string."""
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def resolve_chapters(names: list[str]) -> list[ChapterSpec]:
    """ChapterSpecs for the names given ('all' = every chapter)."""
    if not names:
        raise UsageError(f"name at least one chapter; available: {', '.join(CHAPTERS)} (or 'all')")
    keys = list(CHAPTERS) if "all" in names else names
    try:
        return [chapter(k) for k in dict.fromkeys(keys)]
    except ValueError as e:
        raise UsageError(str(e)) from None


def check_parameters(specs: list[ChapterSpec], params: dict[str, Any]) -> None:
    """Every -p name must be a parameter of every chapter run; UsageError names the unknown ones."""
    for spec in specs:
        declared = notebook_parameters(spec)
        unknown = sorted(set(params) - set(declared))
        if unknown:
            raise UsageError(f"unknown parameter(s) {', '.join(unknown)} for {spec.key}; "
                             f"allowed: {', '.join(sorted(declared))}")


def run_notebook(spec: ChapterSpec, profile: str, params: dict[str, Any], timeout_s: int | None) -> Path:
    """Execute one chapter notebook with papermill in a child process; kill it past the timeout."""
    out = EXECUTED_DIR / profile / spec.notebook_path.name
    out.parent.mkdir(parents=True, exist_ok=True)
    timeout = timeout_s or spec.timeout_s[profile]
    cmd = [sys.executable, "-m", "papermill", str(spec.notebook_path), str(out), "-k", "python3",
           "--cwd", str(spec.notebook_path.parent), "--progress-bar", "-y", json.dumps({"profile": profile, **params})]
    env = dict(os.environ, PRIORLIB_PROFILE=profile)
    try:
        proc = subprocess.run(cmd, env=env, timeout=timeout, cwd=REPO_ROOT)
    except subprocess.TimeoutExpired:
        raise RuntimeError(f"{spec.key} ran past its {timeout} s timeout (profile {profile}); "
                           f"finished units are kept in data/results/{spec.key}/{profile}/") from None
    if proc.returncode != 0:
        raise RuntimeError(f"{spec.key} failed (exit {proc.returncode}); see the executed copy {out}")
    return out


def cmd_run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    specs = resolve_chapters(args.chapters)
    params = {name: parse_value(value) for name, value in (args.param or [])}
    if "profile" in params:
        raise UsageError("set the profile with --profile, not -p profile")
    check_parameters(specs, params)
    times = {}
    for spec in tqdm(specs, desc=f"chapters ({args.profile})", unit="notebook"):
        t0 = time.perf_counter()
        out = run_notebook(spec, args.profile, params, args.timeout)
        times[spec.key] = round(time.perf_counter() - t0, 1)
        print(f"{spec.key}: executed in {times[spec.key]} s -> {out.relative_to(REPO_ROOT)}", flush=True)
    print(json.dumps({"profile": args.profile, "wall_time_s": times}))
    return 0


def cmd_list(args: argparse.Namespace) -> int:
    for spec in CHAPTERS.values():
        print(f"{spec.key}  {spec.title}\n    notebook: {spec.notebook}\n    --profile {{{','.join(PROFILE_NAMES)}}}")
        for name, p in notebook_parameters(spec).items():
            print(f"    -p {name:<22} default {p['default']:<12} {p.get('help', '')}".rstrip())
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from priorlib.report import build_report

    out = build_report(profile=args.profile)
    print(f"wrote {out.relative_to(REPO_ROOT)}")
    return 0


def cmd_strip(args: argparse.Namespace) -> int:
    from priorlib.notebooks import adopt_checked_outputs

    for spec in resolve_chapters(args.chapters or ["all"]):
        executed = EXECUTED_DIR / args.profile / spec.notebook_path.name
        if not executed.exists():
            raise UsageError(f"no executed copy {executed}; run `python -m priorlib run {spec.key} "
                             f"--profile {args.profile}` first")
        n = adopt_checked_outputs(spec.notebook_path, executed)
        print(f"{spec.notebook}: outputs cleared, {n} checked cell(s) kept from {executed.relative_to(REPO_ROOT)}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m priorlib", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="execute chapter notebooks with papermill")
    run.add_argument("chapters", nargs="*", help=f"chapters ({', '.join(CHAPTERS)}) or 'all'")
    run.add_argument("--profile", default=PUBLISHED_PROFILE, choices=PROFILE_NAMES)
    run.add_argument("-p", "--param", nargs=2, action="append", metavar=("NAME", "VALUE"),
                     help="set a notebook parameter (repeatable)")
    run.add_argument("--timeout", type=int, default=None, help="per-notebook timeout in seconds")
    run.set_defaults(func=cmd_run)
    ls = sub.add_parser("list", help="chapters and their parameters")
    ls.set_defaults(func=cmd_list)
    rep = sub.add_parser("report", help="build figures/README.md from the claims files")
    rep.add_argument("--profile", default=PUBLISHED_PROFILE, choices=PROFILE_NAMES)
    rep.set_defaults(func=cmd_report)
    strip = sub.add_parser("strip", help="clear notebook outputs, keeping the nbval-checked cells' outputs "
                                         "from an executed copy")
    strip.add_argument("chapters", nargs="*", help="chapters (default: all)")
    strip.add_argument("--profile", default="smoke", choices=PROFILE_NAMES)
    strip.set_defaults(func=cmd_strip)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; usage errors exit 2 with a message naming the bad input."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except UsageError as e:
        parser.exit(2, f"error: {e}\n")
    except RuntimeError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
