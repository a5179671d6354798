"""Every chapter keeps the chapter contract of priorlib.experiments.contract (one template, not copies)."""

import ast
import importlib
import inspect
import types

import pytest

from priorlib.experiments import CHAPTERS
from priorlib.experiments.contract import check_chapter
from priorlib.report.thesis_claims import thesis_rows


@pytest.mark.parametrize("key", list(CHAPTERS))
def test_chapter_keeps_the_contract(key):
    module = importlib.import_module(CHAPTERS[key].module)
    assert module.CHAPTER == key
    assert check_chapter(module) == []


@pytest.mark.parametrize("key", list(CHAPTERS))
def test_chapter_writes_claims_through_its_store_and_keys_units_by_type(key):
    module = importlib.import_module(CHAPTERS[key].module)
    tree = ast.parse(inspect.getsource(module))
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
            if name == "write_claims":
                assert isinstance(f, ast.Attribute) and getattr(f.value, "id", "") == "store", \
                    f"{key}: claims must be written by store.write_claims (line {node.lineno})"
            if name == "split" and node.args and isinstance(node.args[0], ast.Constant) and node.args[0].value == "/":
                pytest.fail(f"{key}: unit keys parsed back with split('/') at line {node.lineno}")
        if isinstance(node, ast.JoinedStr):
            text = "".join(v.value for v in node.values if isinstance(v, ast.Constant))
            assert "/seed" not in text and not text.startswith("seed"), \
                f"{key}: a unit key built as a string at line {node.lineno}; use UnitKey"
        if isinstance(node, ast.keyword) and node.arg == "workers":
            pytest.fail(f"{key}: workers fixed at line {node.lineno}; the store's default_workers() decides")


def test_every_claim_of_the_thesis_belongs_to_one_chapter_and_is_stated_once():
    ids = {}
    for spec in CHAPTERS.values():
        for cid in importlib.import_module(spec.module).CLAIM_RULES:
            assert cid not in ids, f"{cid} is stated by {ids.get(cid)} and {spec.key}"
            ids[cid] = spec.key
    known = {r.id: r.chapter for r in thesis_rows()}
    assert len(known) == 40
    assert all(known[c] == ch for c, ch in ids.items() if c in known)


def test_the_contract_check_names_what_a_module_lacks():
    fake = types.ModuleType("priorlib.experiments.ch99")
    assert check_chapter(fake) == ["missing: CHAPTER, PROFILES, make_profile, FIGURE_NAMES, figure_paths, "
                                   "FIGURE_SOURCES, CLAIM_RULES"]
    ch02 = importlib.import_module("priorlib.experiments.ch02")
    for name in ("CHAPTER", "PROFILES", "make_profile", "figure_paths", "FIGURE_SOURCES", "CLAIM_RULES"):
        setattr(fake, name, getattr(ch02, name))
    fake.CHAPTER, fake.FIGURE_NAMES = "ch02", dict(ch02.FIGURE_NAMES, extra="extra.svg")
    problems = check_chapter(fake)
    assert any("FIGURE_SOURCES keys" in p for p in problems) and any("not a PNG" in p for p in problems)
    assert any("CLAIM_RULES without an evaluate_claims" in p for p in problems)
