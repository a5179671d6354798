"""``python -m priorlib run|figures|book|reproduce|verify|list|report|strip``: run chapter notebooks with papermill,
redraw the published figures, recompute and verify the published results, list the chapters, build the report.

Every ``-p`` value is parsed and checked against the chapter's profile (``priorlib.experiments.chNN_profile``,
which loads without torch) before any notebook starts; a bad one exits 2 with one line naming it.
"""

from __future__ import annotations

import argparse
import ast
import importlib
import inspect
import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from priorlib.experiments import CHAPTERS, ChapterSpec, chapter
from priorlib.paths import EXECUTED_DIR, PUBLISHED_PROFILE, REPO_ROOT, repo_path
from priorlib.profiles import PROFILE_NAMES
from priorlib.report.executors import BACKENDS
from priorlib.runs import PLACE_ENV, RunPlace, place_for, place_to_env

#: Notebook parameters that are switches of the run, not fields of the profile.
FLAGS = ("redo",)
TRUE, FALSE = ("true", "yes", "1", "on"), ("false", "no", "0", "off")


class UsageError(Exception):
    """A bad command line: unknown chapter, profile or parameter, or a value its profile does not allow."""


class Interrupted(Exception):
    """The user pressed Ctrl-C while a notebook ran."""


# --------------------------------------------------------------------------- parameters
def notebook_parameters(spec: ChapterSpec) -> dict[str, dict[str, Any]]:
    """The ``-p`` parameters of a chapter notebook's ``parameters`` cell: name → {"default": source text,
    "help": the line's comment}. Read from the notebook's JSON (no kernel, no papermill). ``profile`` is declared
    there too but is set with ``--profile``."""
    path = spec.notebook_path
    if not path.exists():
        raise UsageError(f"notebook of {spec.key} is missing: {path}")
    cells = [c for c in json.loads(path.read_text())["cells"]
             if c["cell_type"] == "code" and "parameters" in c.get("metadata", {}).get("tags", [])]
    if len(cells) != 1:
        raise UsageError(f"{spec.notebook} has {len(cells)} cells tagged 'parameters', not one")
    source = "".join(cells[0]["source"])
    lines = source.splitlines()
    out: dict[str, dict[str, Any]] = {}
    for node in ast.parse(source).body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            line = lines[node.lineno - 1]
            comment = line.split("#", 1)[1].strip() if "#" in line else ""
            out[node.targets[0].id] = {"default": ast.get_source_segment(source, node.value), "help": comment}
    out.pop("profile", None)
    return out


def parse_value(text: str) -> Any:
    """A ``-p`` value as a Python literal (number, bool, list, None), else the plain string."""
    try:
        return ast.literal_eval(text)
    except Exception:  # noqa: BLE001 - ValueError, SyntaxError, TypeError ({[1]: 2}), RecursionError…: a plain string
        return text


def parse_flag(name: str, text: str) -> bool:
    """A switch such as ``redo``: true/yes/1/on or false/no/0/off (any case)."""
    low = str(text).strip().lower()
    if low in TRUE:
        return True
    if low in FALSE:
        return False
    raise UsageError(f"-p {name} {text!r}: must be true or false (also yes/no, 1/0)")


def profile_module(spec: ChapterSpec) -> Any:
    """The chapter's light profile module (``PROFILES``, ``make_profile``)."""
    return importlib.import_module(f"{spec.module}_profile")


def resolve_chapters(names: list[str]) -> list[ChapterSpec]:
    """ChapterSpecs for the names given ('all' = every chapter)."""
    if not names:
        raise UsageError(f"name at least one chapter; available: {', '.join(CHAPTERS)} (or 'all')")
    keys = list(CHAPTERS) if "all" in names else names
    try:
        return [chapter(k) for k in dict.fromkeys(keys)]
    except ValueError as e:
        raise UsageError(str(e)) from None


def published_chapters(specs: list[ChapterSpec]) -> list[ChapterSpec]:
    """The chapters among ``specs`` that have published results to reproduce; the others are named and skipped (a
    chapter registered before its first default run has nothing to compare). UsageError when none is left."""
    from priorlib.paths import results_dir

    keep = [s for s in specs if any(results_dir(s.key, PUBLISHED_PROFILE).glob("*.json"))]
    skipped = [s.key for s in specs if s not in keep]
    if skipped:
        print(f"reproduce: skipping {', '.join(skipped)}: no published {PUBLISHED_PROFILE} results yet")
    if not keep:
        raise UsageError(f"no published {PUBLISHED_PROFILE} results for {', '.join(skipped)}: nothing to reproduce")
    return keep


@dataclass(frozen=True)
class PlannedRun:
    """One chapter run, checked before it starts: its profile, where it writes, the papermill parameters."""

    spec: ChapterSpec
    prof: Any
    place: RunPlace
    params: dict[str, Any]


def _papermill_value(v: Any) -> Any:
    return [_papermill_value(x) for x in v] if isinstance(v, (list, tuple)) else v


def plan_runs(specs: list[ChapterSpec], profile: str, raw: list[tuple[str, str]],
              run_dir: Path | None = None) -> list[PlannedRun]:
    """Parse and check every ``-p NAME VALUE`` for every chapter; UsageError names the first bad one."""
    names = [n for n, _ in raw]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise UsageError(f"-p {dup[0]} given more than once")
    if "profile" in names:
        raise UsageError("set the profile with --profile, not -p profile")
    plans = []
    for spec in specs:
        declared = notebook_parameters(spec)
        unknown = sorted(set(names) - set(declared))
        if unknown:
            raise UsageError(f"unknown parameter(s) {', '.join(unknown)} for {spec.key}; "
                             f"allowed: {', '.join(sorted(declared))}")
        light = profile_module(spec)
        kwargs = set(inspect.signature(light.make_profile).parameters) - {"profile"}
        # the notebook's own defaults apply where no -p is given (so the CLI knows where the notebook writes)
        values: dict[str, Any] = {}
        for name, p in declared.items():
            if name in kwargs and name not in names:
                try:
                    values[name] = ast.literal_eval(p["default"])
                except Exception:  # noqa: BLE001 - not a literal: the notebook computes it, leave it out
                    continue
        for name, text in raw:
            if name in FLAGS:
                values[name] = parse_flag(name, text)
                continue
            if name not in kwargs:
                raise UsageError(f"-p {name}: a parameter of {spec.notebook} that its profile does not take "
                                 f"(profile parameters: {', '.join(sorted(kwargs))})")
            values[name] = parse_value(text)
            try:
                light.make_profile(profile, **{name: values[name]})
            except (ValueError, TypeError) as e:
                raise UsageError(f"-p {name} {text!r} ({spec.key}): {e}") from None
        profile_kw = {k: v for k, v in values.items() if k not in FLAGS}
        given = {k: v for k, v in values.items() if k in names}
        try:
            prof = light.make_profile(profile, **profile_kw)
        except (ValueError, TypeError) as e:
            raise UsageError(f"-p values for {spec.key}: {e}") from None
        try:
            place = place_for(spec.key, prof, light.PROFILES[profile], run_dir)
        except ValueError as e:
            raise UsageError(str(e)) from None
        plans.append(PlannedRun(spec, prof, place, {k: _papermill_value(v) for k, v in given.items()}))
    return plans


# --------------------------------------------------------------------------- running
def executed_path(plan: PlannedRun) -> Path:
    """Where the executed copy of the notebook goes: ``data/executed/<profile>/`` for a profile's own folders,
    the run folder's ``executed/`` otherwise."""
    if plan.place.name is None:
        return EXECUTED_DIR / plan.place.profile / plan.spec.notebook_path.name
    return plan.place.results_root.parent / "executed" / plan.spec.notebook_path.name


def finished_units(results_dir: Path) -> int:
    """How many units the results files in ``results_dir`` hold."""
    n = 0
    for path in sorted(results_dir.glob("*.json")):
        if path.name == "claims.json":
            continue
        try:
            n += len(json.loads(path.read_text()).get("units", {}))
        except (OSError, ValueError):
            continue
    return n


def _yaml(params: dict[str, Any]) -> str:
    """Parameters as papermill's ``-y`` reads them (YAML: ``1e-05`` written as JSON would come back a string)."""
    import yaml

    return yaml.safe_dump(params, default_flow_style=True).strip()


def run_notebook(plan: PlannedRun, timeout_s: int | None, env_extra: dict[str, str]) -> Path:
    """Execute one chapter notebook with papermill in a child process; kill it past the timeout.
    Ctrl-C stops the child and raises :class:`Interrupted`."""
    spec, profile = plan.spec, plan.place.profile
    out = executed_path(plan)
    out.parent.mkdir(parents=True, exist_ok=True)
    timeout = timeout_s or spec.timeout_s[profile]
    cmd = [sys.executable, "-m", "papermill", str(spec.notebook_path), str(out), "-k", "python3",
           "--cwd", str(spec.notebook_path.parent), "--progress-bar", "-y",
           _yaml({"profile": profile, **plan.params})]
    env = dict(os.environ, PRIORLIB_PROFILE=profile, PRIORLIB_PROGRESS="text", **env_extra)
    env[PLACE_ENV] = place_to_env(plan.place, plan.prof)     # the kernel writes here, with this profile
    # papermill runs in a session of its own, so a terminal's Ctrl-C reaches only this process, which stops the
    # child itself and keeps the child's traceback of the interruption off the terminal
    proc = subprocess.Popen(cmd, env=env, cwd=REPO_ROOT, stderr=subprocess.PIPE, start_new_session=True)
    relay = _Relay(proc.stderr)
    try:
        rc = proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        _stop(proc)
        raise RuntimeError(f"{spec.key} ran past its {timeout} s timeout (profile {profile}); "
                           f"finished units are kept in {repo_path(plan.place.results_dir)}/") from None
    except KeyboardInterrupt:
        relay.quiet = True
        _stop(proc)
        raise Interrupted from None
    finally:
        relay.join()
    if rc != 0:
        raise RuntimeError(f"{spec.key} failed (exit {rc}); see the executed copy {repo_path(out)}")
    return out


class _Relay:
    """Copies a child's stderr to ours as it comes (papermill's progress bar), until told to be quiet."""

    def __init__(self, stream: Any):
        import threading

        self.stream, self.quiet = stream, False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        out = sys.stderr.buffer if hasattr(sys.stderr, "buffer") else None
        for chunk in iter(lambda: self.stream.read1(4096), b""):     # read to the end, whatever happens to us
            if self.quiet:
                continue
            try:
                if out is not None:
                    out.write(chunk)
                    out.flush()
                else:
                    sys.stderr.write(chunk.decode(errors="replace"))
            except (OSError, ValueError):      # our stderr is gone (a closed pipe): keep draining the child's
                self.quiet = True

    def join(self) -> None:
        self.thread.join(timeout=10)


def _stop(proc: subprocess.Popen) -> None:
    """Interrupt the papermill child, then terminate and kill it if it does not end (a second Ctrl-C meanwhile
    is ignored: the child must not be left running on its own)."""
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        for sig, wait in ((signal.SIGINT, 10), (signal.SIGTERM, 5), (signal.SIGKILL, 5)):
            if proc.poll() is not None:
                return
            proc.send_signal(sig)
            try:
                proc.wait(timeout=wait)
            except subprocess.TimeoutExpired:
                continue
    finally:
        signal.signal(signal.SIGINT, previous)


def _backend_env(args: argparse.Namespace) -> dict[str, str]:
    env = {}
    if args.backend:
        env["PRIORLIB_BACKEND"] = args.backend
    if args.address:
        if args.backend != "ray":
            raise UsageError("--address is for --backend ray")
        env["PRIORLIB_RAY_ADDRESS"] = args.address
    return env


def execute(plans: list[PlannedRun], args: argparse.Namespace, run_dir: Path | None = None,
            figures_only: bool = False) -> dict[str, float]:
    """Run the planned notebooks one after another, then rebuild the report of every place they wrote to."""
    from tqdm import tqdm

    env_extra = _backend_env(args)
    if run_dir is not None:
        env_extra["PRIORLIB_RUN_DIR"] = str(run_dir)
    if figures_only:
        env_extra["PRIORLIB_FIGURES_ONLY"] = "1"
    times: dict[str, float] = {}
    failures: dict[str, str] = {}
    for plan in plans:
        print(plan.place.describe(), flush=True)
        done = finished_units(plan.place.results_dir)
        if done and plan.params.get("redo"):
            print(f"{plan.spec.key}: -p redo true: the {done} finished unit(s) in {repo_path(plan.place.results_dir)}/ "
                  f"are computed again", flush=True)
        elif done and not figures_only:
            print(f"{plan.spec.key}: resuming: {done} finished unit(s) in {repo_path(plan.place.results_dir)}/ are "
                  f"skipped where their parameters match (-p redo true reruns them)", flush=True)
    for plan in tqdm(plans, desc=f"chapters ({args.profile})", unit="notebook", disable=len(plans) < 2):
        t0 = time.perf_counter()
        try:
            out = run_notebook(plan, args.timeout, env_extra)
        except RuntimeError as e:          # a failed chapter: say so, keep its finished units, go on with the next
            failures[plan.spec.key] = str(e)
            print(f"error: {e}", file=sys.stderr, flush=True)
            continue
        except Interrupted:
            kept = finished_units(plan.place.results_dir)
            how = "rerun the same command without -p redo to resume" if plan.params.get("redo") else \
                "rerun the same command to resume"
            print(f"\ninterrupted: {kept} finished unit(s) kept in {repo_path(plan.place.results_dir)}/; {how}",
                  file=sys.stderr, flush=True)
            raise
        times[plan.spec.key] = round(time.perf_counter() - t0, 1)
        print(f"{plan.spec.key}: executed in {times[plan.spec.key]} s -> {repo_path(out)}", flush=True)
    from priorlib.report import build_report

    for place in {(p.place.profile, p.place.figures_root, p.place.results_root): p.place for p in plans}.values():
        report = build_report(place.profile, figures_dir=place.figures_root, results_dir=place.results_root,
                              chapters=tuple(CHAPTERS))
        print(f"report: {repo_path(report)}", flush=True)
    if failures:
        print(f"failed: {', '.join(failures)} (the others ran; each failure's finished units are kept)",
              file=sys.stderr, flush=True)
    return times, failures


def cmd_run(args: argparse.Namespace) -> int:
    plans = plan_runs(resolve_chapters(args.chapters), args.profile, args.param or [])
    times, failures = execute(plans, args)
    for plan in plans:
        if not plan.place.published and plan.place.name is not None:
            print(f"{plan.spec.key}: results, figures and report in {repo_path(plan.place.results_root.parent)}/")
    print(json.dumps({"profile": args.profile, "wall_time_s": times, "failed": sorted(failures)}))
    return 1 if failures else 0


def execute_figures_only(plans: list[PlannedRun], args: argparse.Namespace) -> tuple[dict[str, float], dict[str, str]]:
    """:func:`execute` in the figures-only mode, locally (nothing is computed, so no backend is asked for)."""
    return execute(plans, argparse.Namespace(**{**vars(args), "backend": None, "address": None}), figures_only=True)


def cmd_figures(args: argparse.Namespace) -> int:
    """Redraw the published figures and the report from the published results; computes nothing."""
    plans = plan_runs(resolve_chapters(args.chapters or ["all"]), PUBLISHED_PROFILE, [])
    times, failures = execute_figures_only(plans, argparse.Namespace(**{**vars(args), "profile": PUBLISHED_PROFILE}))
    print(json.dumps({"profile": PUBLISHED_PROFILE, "figures_only": True, "wall_time_s": times,
                      "failed": sorted(failures)}))
    return 1 if failures else 0


def cmd_book(args: argparse.Namespace) -> int:
    """Execute the chapters at a profile in the figures-only mode (nothing recomputed; a missing unit is an error) and
    build the static site from the executed notebooks and the claims report."""
    from priorlib.report.book import build_book

    plans = plan_runs(resolve_chapters(args.chapters or ["all"]), args.profile, [])
    os.environ.pop("MPLBACKEND", None)     # the kernels' own inline backend: a figure must land in its cell's output
    times, failures = execute_figures_only(plans, args)
    if failures:
        print(f"book: not built; {', '.join(sorted(failures))} failed", file=sys.stderr)
        return 1
    index = build_book({p.spec.key: (p.spec.title, executed_path(p)) for p in plans},
                       plans[0].place.figures_root / "README.md", Path(args.out).resolve())
    print(json.dumps({"profile": args.profile, "book": repo_path(index), "wall_time_s": times}))
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    """Recompute every unit of the published results into a fresh folder beside them, then verify."""
    from priorlib.report.verify import VERIFY_DIR, verify_run_dir, write_verification

    run_dir = Path(args.into).resolve() if args.into else VERIFY_DIR / _commit_label()
    specs = published_chapters(resolve_chapters(args.chapters or ["all"]))
    plans = plan_runs(specs, PUBLISHED_PROFILE, [], run_dir=run_dir)
    t0 = time.perf_counter()
    times, failures = execute(plans, argparse.Namespace(**{**vars(args), "profile": PUBLISHED_PROFILE}),
                              run_dir=run_dir)
    result = verify_run_dir(run_dir, [p.spec.key for p in plans])
    result.failed = failures
    out = write_verification(result, wall_time_s=round(time.perf_counter() - t0, 1), times=times)
    print(f"verification: {repo_path(out)} — {result.summary_line()}")
    return 0 if result.all_matched else 1


def cmd_verify(args: argparse.Namespace) -> int:
    """Compare a recomputed folder (from ``reproduce``) with the published results, without running anything."""
    from priorlib.report.verify import VERIFY_DIR, verify_run_dir, write_verification

    run_dir = Path(args.into).resolve() if args.into else VERIFY_DIR / _commit_label()
    if not run_dir.exists():
        raise UsageError(f"no recomputed results at {run_dir}; run `python -m priorlib reproduce` first")
    result = verify_run_dir(run_dir, [s.key for s in resolve_chapters(args.chapters or ["all"])])
    out = write_verification(result)
    print(f"verification: {repo_path(out)} — {result.summary_line()}")
    return 0 if result.all_matched else 1


def _commit_label() -> str:
    from priorlib.report.provenance import git_commit

    git = git_commit()
    # a dirty tree gets a folder of its own: its units must not resume a clean commit's (or vice versa)
    return f"recomputed-{str(git['commit'])[:12]}" + ("-dirty" if git["dirty"] else "")


def cmd_list(args: argparse.Namespace) -> int:
    for spec in CHAPTERS.values():
        cost = "; ".join(f"{p} {spec.cost[p].text()}" for p in PROFILE_NAMES if p in spec.cost)
        print(f"{spec.key}  {spec.title}\n    notebook: {spec.notebook}\n    --profile {{{','.join(PROFILE_NAMES)}}}"
              f"   (on 2 cores: {cost})")
        for name, p in notebook_parameters(spec).items():
            print(f"    -p {name:<22} default {p['default']:<12} {p.get('help', '')}".rstrip())
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from priorlib.report import build_report

    out = build_report(profile=args.profile, chapters=tuple(CHAPTERS))
    print(f"wrote {repo_path(out)}")
    return 0


def cmd_strip(args: argparse.Namespace) -> int:
    from priorlib.notebooks import adopt_checked_outputs

    for spec in resolve_chapters(args.chapters or ["all"]):
        executed = EXECUTED_DIR / args.profile / spec.notebook_path.name
        if not executed.exists():
            raise UsageError(f"no executed copy {executed}; run `python -m priorlib run {spec.key} "
                             f"--profile {args.profile}` first")
        n = adopt_checked_outputs(spec.notebook_path, executed)
        print(f"{spec.notebook}: outputs cleared, {n} checked cell(s) kept from {repo_path(executed)}")
    return 0


def _backend_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--backend", choices=BACKENDS, default=None,
                   help="where units run: local processes (default) or Ray Core tasks on a cluster")
    p.add_argument("--address", default=None, help="Ray cluster address for --backend ray: 'auto' or "
                                                   "ray://host:10001 (default: a local Ray instance)")
    p.add_argument("--timeout", type=int, default=None, help="per-notebook timeout in seconds")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m priorlib", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="execute chapter notebooks with papermill")
    run.add_argument("chapters", nargs="*", help=f"chapters ({', '.join(CHAPTERS)}) or 'all'")
    run.add_argument("--profile", default=PUBLISHED_PROFILE, choices=PROFILE_NAMES)
    run.add_argument("-p", "--param", nargs=2, action="append", metavar=("NAME", "VALUE"),
                     help="set a notebook parameter (repeatable); any override sends the run to a run folder "
                          "of its own under data/runs/")
    _backend_args(run)
    run.set_defaults(func=cmd_run)
    rep = sub.add_parser("reproduce", help="recompute every published unit into data/verify/<commit>/ and verify")
    rep.add_argument("chapters", nargs="*", help="chapters (default: all)")
    rep.add_argument("--into", default=None, help="folder for the recomputed results (default: "
                                                  "data/verify/recomputed-<commit>)")
    _backend_args(rep)
    rep.set_defaults(func=cmd_reproduce)
    fig = sub.add_parser("figures", help="redraw the published figures and report from the published results "
                                         "(computes nothing; a missing unit is an error)")
    fig.add_argument("chapters", nargs="*", help="chapters (default: all)")
    fig.add_argument("--timeout", type=int, default=None, help="per-notebook timeout in seconds")
    fig.set_defaults(func=cmd_figures)
    book = sub.add_parser("book", help="the static site book/ (front page: the claims report; a page per chapter) "
                                       "from the notebooks executed in the figures-only mode")
    book.add_argument("chapters", nargs="*", help="chapters (default: all)")
    book.add_argument("--profile", default=PUBLISHED_PROFILE, choices=PROFILE_NAMES)
    book.add_argument("--out", default=str(REPO_ROOT / "book"), help="the site's folder (default: book/)")
    book.add_argument("--timeout", type=int, default=None, help="per-notebook timeout in seconds")
    book.set_defaults(func=cmd_book)
    ver = sub.add_parser("verify", help="compare recomputed results with the published ones (no run)")
    ver.add_argument("chapters", nargs="*", help="chapters (default: all)")
    ver.add_argument("--into", default=None, help="the folder reproduce wrote")
    ver.set_defaults(func=cmd_verify)
    ls = sub.add_parser("list", help="chapters, their parameters and what each profile costs")
    ls.set_defaults(func=cmd_list)
    rp = sub.add_parser("report", help="build figures/README.md (or figures/<profile>/README.md) from the claims")
    rp.add_argument("--profile", default=PUBLISHED_PROFILE, choices=PROFILE_NAMES)
    rp.set_defaults(func=cmd_report)
    strip = sub.add_parser("strip", help="clear notebook outputs, keeping the nbval-checked cells' outputs "
                                         "from an executed copy")
    strip.add_argument("chapters", nargs="*", help="chapters (default: all)")
    strip.add_argument("--profile", default="smoke", choices=PROFILE_NAMES)
    strip.set_defaults(func=cmd_strip)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; usage errors exit 2 with a message naming the bad input, Ctrl-C exits 130."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if os.environ.get("PRIORLIB_RUN_DIR"):     # the notebooks run in notebooks/: give them an absolute folder
        os.environ["PRIORLIB_RUN_DIR"] = str(Path(os.environ["PRIORLIB_RUN_DIR"]).resolve())
    try:
        return args.func(args)
    except UsageError as e:
        parser.exit(2, f"error: {e}\n")
    except Interrupted:
        return 130
    except KeyboardInterrupt:
        print("\ninterrupted outside a notebook (finished notebooks' results are kept)", file=sys.stderr)
        return 130
    except RuntimeError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
