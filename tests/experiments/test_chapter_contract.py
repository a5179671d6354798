"""Every chapter keeps the chapter contract of priorlib.experiments.contract (one template, not copies)."""

import ast
import json
import importlib
import inspect
import types

import pytest

from priorlib.experiments import CHAPTERS
from priorlib.experiments.contract import check_chapter, claims_module
from priorlib.report.thesis_claims import thesis_rows


@pytest.mark.parametrize("key", list(CHAPTERS))
def test_chapter_keeps_the_contract(key):
    module = importlib.import_module(CHAPTERS[key].module)
    assert module.CHAPTER == key
    assert check_chapter(module) == []


def _sources(key):
    module = importlib.import_module(CHAPTERS[key].module)
    out = [inspect.getsource(module)]
    try:
        out.append(inspect.getsource(claims_module(module)))
    except ImportError:
        pass
    return out


@pytest.mark.parametrize("key", list(CHAPTERS))
def test_chapter_leaves_claims_to_the_contract_and_keys_units_by_type(key):
    for node in (n for src in _sources(key) for n in ast.walk(ast.parse(src))):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
            if name == "write_claims":
                pytest.fail(f"{key}: writes claims itself at line {node.lineno}; contract.evaluate writes them, "
                            "stamped with the rules' provenance")
            if name == "split" and node.args and isinstance(node.args[0], ast.Constant) and node.args[0].value == "/":
                pytest.fail(f"{key}: unit keys parsed back with split('/') at line {node.lineno}")
        if isinstance(node, ast.JoinedStr):
            # a key reads "<condition>/seed<n>" or "seed<n>"; "seed <n>, ..." (a space) is display text
            text = "".join(v.value for v in node.values if isinstance(v, ast.Constant))
            assert "/seed" not in text and not (text.startswith("seed") and not text.startswith("seed ")), \
                f"{key}: a unit key built as a string at line {node.lineno}; use UnitKey"
        if isinstance(node, ast.keyword) and node.arg == "workers":
            pytest.fail(f"{key}: workers fixed at line {node.lineno}; the store's default_workers() decides")


def test_every_claim_of_the_thesis_belongs_to_one_chapter_and_is_stated_once():
    ids = {}
    for spec in CHAPTERS.values():
        try:
            rules = claims_module(spec.module).CLAIM_RULES
        except ImportError:
            rules = importlib.import_module(spec.module).CLAIM_RULES
        for cid in rules:
            assert cid not in ids, f"{cid} is stated by {ids.get(cid)} and {spec.key}"
            ids[cid] = spec.key
    known = {r.id: r.chapter for r in thesis_rows()}
    assert len(known) == 40
    assert all(known[c] == ch for c, ch in ids.items() if c in known)


def test_the_contract_check_names_what_a_module_lacks():
    fake = types.ModuleType("priorlib.experiments.ch99")
    assert check_chapter(fake) == ["missing: CHAPTER, PROFILES, make_profile, FIGURE_NAMES, FIGURE_SOURCES"]
    ch02 = importlib.import_module("priorlib.experiments.ch02")
    for name in ("CHAPTER", "PROFILES", "make_profile", "FIGURE_SOURCES"):
        setattr(fake, name, getattr(ch02, name))
    fake.CHAPTER, fake.FIGURE_NAMES = "ch02", dict(ch02.FIGURE_NAMES, extra="extra.svg")
    problems = check_chapter(fake)
    assert any("FIGURE_SOURCES keys" in p for p in problems) and any("not a PNG" in p for p in problems)
    assert "no claims module priorlib.experiments.ch99_claims (CLAIM_RULES, RULES_VERSION, JUDGES)" in problems
    assert "no profile module priorlib.experiments.ch99_profile (PROFILES and make_profile, loadable without torch)" \
        in problems


def test_the_contract_check_reads_the_claims_module(monkeypatch):
    import sys

    from priorlib.report.claims import ClaimRule

    chapter = types.ModuleType("priorlib.experiments.ch98")
    ch02 = importlib.import_module("priorlib.experiments.ch02")
    for name in ("PROFILES", "make_profile", "FIGURE_NAMES", "FIGURE_SOURCES"):
        setattr(chapter, name, getattr(ch02, name))
    chapter.CHAPTER = "ch98"
    claims = types.ModuleType("priorlib.experiments.ch98_claims")
    claims.CLAIM_RULES = {"98.a": ClaimRule("98.a", "result", "s", 1, "r"),
                          "98.b": ClaimRule("98.b", "setup", "s", 1, "r", thesis_lines=(10,))}
    claims.JUDGES, claims.RULES_VERSION = {"98.a": print}, 0
    monkeypatch.setitem(sys.modules, "priorlib.experiments.ch98_claims", claims)
    problems = check_chapter(chapter)
    assert "RULES_VERSION must be a positive int, got 0" in problems
    assert "rules without a judge ['98.b'], judges without a rule []" in problems
    assert "result claim '98.a' states no precondition" in problems
    assert "claim '98.a' quotes no thesis line (thesis_lines)" in problems
    assert not any("'98.b'" in p and "thesis line" in p for p in problems)


def test_evaluate_judges_every_rule_in_order_and_writes_claims(tmp_path):
    import sys

    from priorlib.experiments.contract import ClaimInputs, evaluate
    from priorlib.report.checks import point_check
    from priorlib.report.claims import ClaimRule
    from priorlib.report.store import ResultStore

    rules = {"98.a": ClaimRule("98.a", "setup", "s", 1, "r", thesis_lines=(1,)),
             "98.b": ClaimRule("98.b", "setup", "s", 2, "r", thesis_lines=(2,))}
    mod = types.ModuleType("priorlib.experiments.ch97_claims")
    mod.CLAIM_RULES, mod.RULES_VERSION = rules, 2
    mod.JUDGES = {cid: (lambda inp, cid=cid: rules[cid].judge(inp.rl, [point_check("k", "", inp.rl > 0, "t")],
                                                                inp.evidence[cid], inp.prof)) for cid in rules}
    sys.modules[mod.__name__] = mod
    try:
        store = ResultStore("ch97", "smoke", root=tmp_path)
        claims = evaluate(mod, store, "smoke", {"98.a": "e1", "98.b": "e2"}, rl=1)
        assert [c.id for c in claims] == ["98.a", "98.b"] and {c.rules_version for c in claims} == {2}
        doc = json.loads((tmp_path / "ch97" / "smoke" / "claims.json").read_text())
        assert [c["evidence"] for c in doc["claims"]] == ["e1", "e2"]
        mod.JUDGES = {"98.a": mod.JUDGES["98.a"]}
        with pytest.raises(ValueError, match=r"rules without a judge \['98.b'\]"):
            evaluate(mod, store, "smoke", {}, rl=1)
        with pytest.raises(AttributeError, match="no record 'rnd'"):
            ClaimInputs("smoke", {"rl": 1}, {}).rnd
    finally:
        del sys.modules[mod.__name__]


def test_profile_modules_load_without_torch_or_the_simulators():
    """The command line checks -p values against the profiles before any notebook starts: in well under a second,
    so the profile modules must not load torch, gymnasium, pybullet or Stable-Baselines3."""
    import subprocess
    import sys

    from priorlib.experiments import CHAPTERS

    mods = "; ".join(f"import {spec.module}_profile" for spec in CHAPTERS.values())
    heavy = ("torch", "gymnasium", "pybullet", "stable_baselines3", "scipy", "matplotlib")
    code = f"import sys; {mods}; print(sorted(m for m in {heavy!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_readme_and_first_cells_state_each_chapters_cost():
    """The README's cost table and each notebook's first cell say what `list` says (one source: CHAPTERS)."""
    import json as _json

    from priorlib.experiments import CHAPTERS, cost_line, cost_table
    from priorlib.paths import REPO_ROOT

    assert cost_table() in (REPO_ROOT / "README.md").read_text()
    for spec in CHAPTERS.values():
        first = "".join(_json.loads(spec.notebook_path.read_text())["cells"][0]["source"])
        assert cost_line(spec) in first, spec.key
