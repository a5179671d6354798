"""Every chapter's units carry only the profile fields their runs read (``Unit.reads``), and ``reads`` is exactly
what the run reads: the profile fields read, as ``prof.<field>``, in the run function and in every function of the
chapter module it calls (the profile's own methods and properties included, through what they read)."""

from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import pickle
import textwrap
from pathlib import Path

import pytest

from priorlib.profiles import PROFILE_NAMES, RunSettings
from priorlib.report.store import Unit

CHAPTERS = ("ch04", "ch05", "ch06", "ch07", "ch08", "ch09")
PROFILE_VARIABLES = {"prof", "p"}        # the names the chapter modules give a profile (or a unit's settings)


def settings_units(chapter: str) -> list[type]:
    mod = importlib.import_module(f"priorlib.experiments.{chapter}")
    return [c for c in vars(mod).values() if isinstance(c, type) and issubclass(c, Unit) and c.__module__ == mod.__name__
            and "settings" in {f.name for f in dataclasses.fields(c)}]


def run_function(chapter: str, unit: type) -> str:
    """The module function whose first parameter is annotated with the unit class and which returns (metrics, curves)
    (``def rl_run(spec: RLUnit) -> tuple[dict, ...]``)."""
    mod = importlib.import_module(f"priorlib.experiments.{chapter}")
    tree = ast.parse(Path(mod.__file__).read_text())
    runs = [f.name for f in tree.body if isinstance(f, ast.FunctionDef) and f.args.args
            and isinstance(f.args.args[0].annotation, ast.Name) and f.args.args[0].annotation.id == unit.__name__
            and ast.unparse(f.returns).startswith("tuple[dict")]
    assert len(runs) == 1, f"{chapter}.{unit.__name__}: expected one run function, found {runs}"
    return runs[0]


def _profile_reads(node: ast.AST) -> set[str]:
    """Attribute names read on a profile variable (``prof.x``, ``p.x``) or on a unit's settings (``spec.settings.x``)."""
    out = set()
    for n in ast.walk(node):
        if isinstance(n, ast.Attribute):
            v = n.value
            if isinstance(v, ast.Name) and v.id in PROFILE_VARIABLES:
                out.add(n.attr)
            elif isinstance(v, ast.Attribute) and v.attr == "settings":
                out.add(n.attr)
    return out


def _called_names(node: ast.AST) -> set[str]:
    return {n.func.id for n in ast.walk(node) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}


def static_reads(chapter: str, run: str, profile_type: type) -> set[str]:
    """The profile fields ``run`` reads, through the chapter module's functions it calls and the profile's members."""
    mod = importlib.import_module(f"priorlib.experiments.{chapter}")
    funcs = {f.name: f for f in ast.parse(Path(mod.__file__).read_text()).body if isinstance(f, ast.FunctionDef)}
    fields = {f.name for f in dataclasses.fields(profile_type)}
    members = {}
    for name, member in vars(profile_type).items():
        fn = member.fget if isinstance(member, property) else member
        if inspect.isfunction(fn) and not name.startswith("__"):
            body = ast.parse(textwrap.dedent(inspect.getsource(fn)))
            members[name] = {n.attr for n in ast.walk(body) if isinstance(n, ast.Attribute)
                             and isinstance(n.value, ast.Name) and n.value.id == "self"}
    seen, todo, reads = set(), [run], set()
    while todo:
        name = todo.pop()
        if name in seen or name not in funcs:
            continue
        seen.add(name)
        reads |= _profile_reads(funcs[name])
        todo += sorted(_called_names(funcs[name]))
    expanded = set()
    while reads - expanded:
        name = (reads - expanded).pop()
        expanded.add(name)
        reads |= members.get(name, set())
    return reads & fields


CASES = [(ch, u) for ch in CHAPTERS for u in settings_units(ch)]


def test_every_chapter_from_four_has_units_with_settings():
    assert {ch for ch, _ in CASES} == set(CHAPTERS)
    assert len(CASES) == 15


@pytest.mark.parametrize("chapter,unit", CASES, ids=[f"{c}.{u.__name__}" for c, u in CASES])
def test_a_units_reads_are_exactly_what_its_run_reads(chapter, unit):
    mod = importlib.import_module(f"priorlib.experiments.{chapter}")
    profile_type = type(mod.PROFILES["smoke"])
    found = static_reads(chapter, run_function(chapter, unit), profile_type)
    assert set(unit.reads) == found, (f"{chapter}.{unit.__name__}.reads: missing {sorted(found - set(unit.reads))}, "
                                      f"never read {sorted(set(unit.reads) - found)}")
    assert len(unit.reads) == len(set(unit.reads))


@pytest.mark.parametrize("chapter", CHAPTERS)
def test_units_built_from_each_profile_carry_only_their_reads(chapter):
    mod = importlib.import_module(f"priorlib.experiments.{chapter}")
    for name in PROFILE_NAMES:
        prof = mod.PROFILES[name]
        for unit in settings_units(chapter):
            settings = RunSettings(prof, unit.reads)
            assert settings.fields == tuple(sorted(unit.reads))
            for f in unit.reads:
                assert getattr(settings, f) == getattr(prof, f)
            assert pickle.loads(pickle.dumps(settings)) == settings
