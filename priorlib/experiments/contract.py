"""The chapter contract: the names every chapter module exposes, and the pieces every chapter shares.

A chapter module ``priorlib.experiments.chNN`` exposes

* ``CHAPTER`` (its key) and ``PROFILES`` — a frozen dataclass per profile, ``smoke`` / ``default`` / ``full``,
  each with ``name`` and ``seeds``; ``make_profile(profile, **overrides)`` applies a notebook's overrides. Both
  live in ``priorlib.experiments.chNN_profile``, which loads without torch or the simulators, so the command line
  checks ``-p`` values before any notebook starts; every notebook parameter but ``redo`` is a keyword of
  ``make_profile``;
* ``run_<experiment>(store, profile) -> ExperimentRecord`` for each experiment, over units whose specs are
  small frozen dataclasses carrying their :class:`~priorlib.report.store.UnitKey`;
* ``FIGURE_NAMES`` (key → PNG file name, after the thesis's figure numbers) and ``FIGURE_SOURCES`` (key → the experiments or repository files the figure is drawn from);
* its claims in a module of their own, ``priorlib.experiments.chNN_claims``: ``CLAIM_RULES`` (its rows of
  ``claims.md`` as :class:`~priorlib.report.claims.ClaimRule`, each with the thesis lines it judges),
  ``RULES_VERSION`` (an int, raised whenever a rule changes) and ``JUDGES`` (claim id → a function of
  :class:`ClaimInputs` that returns the judged :class:`~priorlib.report.claims.Claim`). :func:`evaluate` runs them
  all and writes ``claims.json`` through :func:`~priorlib.report.claims.write_claims`.

:func:`check_chapter` checks a module against this contract (the contract test runs it on every chapter).
A notebook opens its run with :func:`open_run`, which decides where results and figures go
(:mod:`priorlib.runs`: the published folders only for an unmodified default run).
"""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Mapping
from pathlib import Path
from types import ModuleType
from typing import Any


from priorlib.paths import repo_path, repo_relative
from priorlib.profiles import PROFILE_NAMES
from priorlib.report.claims import Claim, ClaimRule, claims_text, stamp_rules, write_claims
from priorlib.report.executors import default_workers
from priorlib.report.manifest import record_figures
from priorlib.report.store import ExperimentRecord, ResultStore, Unit, UnitKey, condition
from priorlib.report.text import text_table
from priorlib.report.thesis_claims import thesis_rows
from priorlib.runs import RunPlace, place_for, place_from_env

__all__ = ["Claim", "ClaimInputs", "ClaimRule", "ExperimentRecord", "claims_module", "evaluate", "ResultStore", "Unit", "UnitKey", "check_chapter", "claims_text",
           "condition", "default_workers", "evidence_path", "open_run", "publish_figures", "relative",
           "Run", "text_table"]

#: Names every chapter module defines.
REQUIRED = ("CHAPTER", "PROFILES", "make_profile", "FIGURE_NAMES", "FIGURE_SOURCES")
#: Names every chapter's claims module defines.
CLAIMS_REQUIRED = ("CLAIM_RULES", "RULES_VERSION", "JUDGES")

relative = repo_relative
evidence_path = repo_path


@dataclasses.dataclass(frozen=True)
class ClaimInputs:
    """What a chapter's judges read: the profile, the run's experiment records by name, and each claim's evidence
    (figure or results path) by key. ``inputs.rl`` is ``inputs.records["rl"]``."""

    prof: Any
    records: Mapping[str, Any]
    evidence: Mapping[str, str]

    def __getattr__(self, name: str) -> Any:
        records = self.__dict__.get("records", {})
        if name in records:
            return records[name]
        raise AttributeError(f"no record {name!r} among the claim inputs ({', '.join(sorted(records)) or 'none'})")


def claims_module(module: ModuleType | str) -> ModuleType:
    """The claims module of a chapter (``priorlib.experiments.chNN_claims``) from the chapter module or its key."""
    import importlib

    name = module if isinstance(module, str) else module.__name__
    if not name.startswith("priorlib."):
        name = f"priorlib.experiments.{name}"
    return importlib.import_module(name if name.endswith("_claims") else f"{name}_claims")


def evaluate(module: ModuleType, store: ResultStore, prof: Any, evidence: Mapping[str, str],
             **records: Any) -> list[Claim]:
    """Judge every claim of a chapter (its claims module, or the chapter module) on ``records`` and write
    ``claims.json`` through :func:`~priorlib.report.claims.write_claims`; the claims in ``CLAIM_RULES`` order."""
    mod = claims_module(module)
    rules, judges = mod.CLAIM_RULES, mod.JUDGES
    if set(rules) != set(judges):
        raise ValueError(f"{mod.__name__}: rules without a judge {sorted(set(rules) - set(judges))}, judges without "
                         f"a rule {sorted(set(judges) - set(rules))}")
    inputs = ClaimInputs(prof, dict(records), dict(evidence))
    claims = []
    for cid in rules:
        claim = judges[cid](inputs)
        if not isinstance(claim, Claim) or claim.id != cid:
            raise ValueError(f"{mod.__name__}: the judge of {cid} returned {getattr(claim, 'id', claim)!r}, not its Claim")
        claims.append(claim)
    claims = stamp_rules(claims, store.chapter, store.dir, mod.RULES_VERSION)
    write_claims(store.chapter, store.profile, claims, store.path("claims"), mod.RULES_VERSION)
    return claims


@dataclasses.dataclass(frozen=True)
class Run:
    """One chapter run as a notebook holds it: its results store, its figure files and where both live."""

    store: ResultStore
    figures: dict[str, Path]
    place: RunPlace

    def show(self, *texts: str) -> None:
        """Display results text (tables render as tables in JupyterLab, plain text in logs); at the smoke profile a
        first line says that the numbers check the pipeline and are not results."""
        from IPython.display import display

        from priorlib.report.text import RichText

        if self.store.profile == "smoke":
            display(RichText([(SMOKE_NOTICE, f'<p style="color: #a33; margin: 0.3em 0"><b>{SMOKE_NOTICE}</b></p>')]))
        for text in texts:
            display(RichText.of(text))


#: the line above every results table of a smoke run
SMOKE_NOTICE = "smoke profile: a seconds-long check that the pipeline runs; these numbers are not results"


def open_run(module: ModuleType, prof: Any, redo: bool = False, run_dir: str | Path | None = None) -> Run:
    """Open a run of chapter ``module`` at profile ``prof`` (from its ``make_profile``).

    An unmodified default profile writes the published results and figures; a profile with overrides writes a
    run folder of its own (:func:`priorlib.runs.place_for`), announced in one printed line. Started by the command
    line, the run writes where the command line placed it (:func:`priorlib.runs.place_from_env`), and a profile
    rebuilt differently from the one it validated is refused.
    """
    if not isinstance(redo, bool):
        raise ValueError(f"redo must be True or False, got {redo!r}")
    place = (place_from_env(module.CHAPTER, prof) if run_dir is None else None) or \
        place_for(module.CHAPTER, prof, module.PROFILES[prof.name], run_dir)
    if not place.published:
        print(place.describe())
    store = ResultStore(module.CHAPTER, prof.name, root=place.results_root, redo=redo)
    return Run(store, place.figure_files(module.FIGURE_NAMES), place)


def publish_figures(module: ModuleType, run: Run) -> Path:
    """Record the run's drawn figures in its figures manifest, each with its declared sources."""
    return record_figures(run.store, run.figures, module.FIGURE_SOURCES, run.place.figures_root)


def _profile_problems(module: ModuleType) -> list[str]:
    problems = []
    profiles = module.PROFILES
    if tuple(profiles) != PROFILE_NAMES:
        problems.append(f"PROFILES keys are {tuple(profiles)}, not {PROFILE_NAMES}")
    for name, prof in profiles.items():
        if not dataclasses.is_dataclass(prof) or not type(prof).__dataclass_params__.frozen:
            problems.append(f"profile {name!r} is not a frozen dataclass")
            continue
        if getattr(prof, "name", None) != name:
            problems.append(f"profile {name!r} has name {getattr(prof, 'name', None)!r}")
        if not getattr(prof, "seeds", None):
            problems.append(f"profile {name!r} has no seeds")
        if "workers" in {f.name for f in dataclasses.fields(prof)}:
            problems.append(f"profile {name!r} fixes workers (a machine setting: use default_workers())")
    try:
        made = module.make_profile("smoke")
        if made != profiles["smoke"]:
            problems.append("make_profile('smoke') differs from PROFILES['smoke']")
    except Exception as e:  # noqa: BLE001 - reported as a contract problem
        problems.append(f"make_profile('smoke') raised {e!r}")
    return problems


def _profile_module_problems(module: ModuleType) -> list[str]:
    """The profiles must come from the light ``<chapter>_profile`` module beside the chapter module."""
    import importlib

    name = f"{module.__name__}_profile"
    try:
        light = importlib.import_module(name)
    except ImportError:
        return [f"no profile module {name} (PROFILES and make_profile, loadable without torch)"]
    return [f"{attr} is not the one of {name}" for attr in ("PROFILES", "make_profile")
            if getattr(module, attr) is not getattr(light, attr, None)]


def _chapter_modules(module: ModuleType) -> list[ModuleType]:
    """The chapter module and its helper modules beside it (``<chapter>_*.py``, e.g. ``worlds_slam``)."""
    import importlib
    import pkgutil

    out = [module]
    package = module.__name__.rpartition(".")[0]
    if package and hasattr(module, "__file__") and module.__file__:
        for info in pkgutil.iter_modules([str(Path(module.__file__).parent)]):
            if info.name.startswith(f"{module.CHAPTER}_"):
                out.append(importlib.import_module(f"{package}.{info.name}"))
    return out


def _claims_problems(module: ModuleType) -> list[str]:
    """The chapter's claims module: its rules, their judges, their version and the thesis lines they judge."""
    known = {r.id: r for r in thesis_rows()}
    mine = {cid for cid, r in known.items() if r.chapter == module.CHAPTER}
    try:
        mod = claims_module(module)
    except ImportError:
        if not mine and getattr(module, "CLAIM_RULES", None) == {}:
            return []                     # a chapter of the companion's own (worlds, agents): no thesis rows
        return [f"no claims module {module.__name__}_claims (CLAIM_RULES, RULES_VERSION, JUDGES)"]
    missing = [n for n in CLAIMS_REQUIRED if not hasattr(mod, n)]
    if missing:
        return [f"{mod.__name__} lacks {', '.join(missing)}"]
    problems = []
    if hasattr(module, "CLAIM_RULES") or hasattr(module, "evaluate_claims"):
        problems.append(f"{module.__name__} still defines CLAIM_RULES / evaluate_claims: they live in {mod.__name__}")
    if isinstance(mod.RULES_VERSION, bool) or not isinstance(mod.RULES_VERSION, int) or mod.RULES_VERSION < 1:
        problems.append(f"RULES_VERSION must be a positive int, got {mod.RULES_VERSION!r}")
    if set(mod.CLAIM_RULES) != set(mod.JUDGES):
        problems.append(f"rules without a judge {sorted(set(mod.CLAIM_RULES) - set(mod.JUDGES))}, judges without a "
                        f"rule {sorted(set(mod.JUDGES) - set(mod.CLAIM_RULES))}")
    if mine - set(mod.CLAIM_RULES):
        problems.append(f"rows of claims.md without a rule: {sorted(mine - set(mod.CLAIM_RULES))}")
    for cid, rule in mod.CLAIM_RULES.items():
        if not isinstance(rule, ClaimRule) or rule.id != cid:
            problems.append(f"CLAIM_RULES[{cid!r}] is not a ClaimRule with that id")
            continue
        chapter = known[cid].chapter if cid in known else None
        if chapter is None and not cid.startswith(f"{module.CHAPTER[2:].lstrip('0')}."):
            problems.append(f"claim {cid!r} is neither a row of claims.md nor an id of this chapter")
        if chapter is not None and chapter != module.CHAPTER:
            problems.append(f"claim {cid!r} belongs to {chapter}, not {module.CHAPTER}")
        if rule.kind == "result" and not rule.precondition:
            problems.append(f"result claim {cid!r} states no precondition")
        if not rule.thesis_lines:
            problems.append(f"claim {cid!r} quotes no thesis line (thesis_lines)")
    return problems


def check_chapter(module: ModuleType) -> list[str]:
    """Every way ``module`` breaks the chapter contract (empty when it keeps it)."""
    missing = [n for n in REQUIRED if not hasattr(module, n)]
    if missing:
        return [f"missing: {', '.join(missing)}"]
    problems = _profile_problems(module)
    names, sources = module.FIGURE_NAMES, module.FIGURE_SOURCES
    if set(names) != set(sources):
        problems.append(f"FIGURE_SOURCES keys {sorted(sources)} differ from FIGURE_NAMES keys {sorted(names)}")
    for key, file in names.items():
        if not file.endswith(".png"):
            problems.append(f"figure {key!r} is not a PNG: {file}")
    problems += _profile_module_problems(module)
    problems += _claims_problems(module)
    runs = [(n, f) for m in _chapter_modules(module) for n, f in inspect.getmembers(m, inspect.isfunction)
            if n.startswith("run_") and f.__module__ == m.__name__]
    for n, f in runs:
        sig = inspect.signature(f)
        params = list(sig.parameters)
        if params[:2] != ["store", "prof"]:
            problems.append(f"{n} takes {params}, not (store, prof, ...)")
        if sig.return_annotation not in ("ExperimentRecord", ExperimentRecord):
            problems.append(f"{n} returns {sig.return_annotation!r}, not an ExperimentRecord")
    return problems
