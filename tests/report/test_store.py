import json

import numpy as np
import pytest

from priorlib.report import Claim, ResultStore, build_report, verdict_from_checks, write_claims


def test_units_are_written_at_once_and_skipped_on_rerun(tmp_path):
    store = ResultStore("chX", "smoke", root=tmp_path)
    rec = store.experiment("exp", {"a": 1}, seeds=[0, 1])
    calls = []

    def fn(seed):
        calls.append(seed)
        if seed == 1 and len(calls) == 2:
            raise KeyboardInterrupt  # interrupted after unit 0 finished
        return {"value": seed * 2.5, "arr": np.arange(3)}, {"curve": np.full(4, seed)}

    with pytest.raises(KeyboardInterrupt):
        store.run_units(rec, {"s0": 0, "s1": 1}, fn)
    saved = json.loads((tmp_path / "chX/smoke/exp.json").read_text())
    assert list(saved["units"]) == ["s0"] and saved["units"]["s0"]["arr"] == [0, 1, 2]
    assert saved["provenance"]["parameters"] == {"a": 1} and saved["provenance"]["seeds"] == [0, 1]
    # a rerun keeps s0 and runs only s1
    rec2 = store.experiment("exp", {"a": 1}, seeds=[0, 1])
    store.run_units(rec2, {"s0": 0, "s1": 1}, fn)
    assert calls == [0, 1, 1]
    assert set(json.loads((tmp_path / "chX/smoke/exp.json").read_text())["provenance"]["unit_commit"]) == {"s0", "s1"}
    np.testing.assert_array_equal(rec2.curve("s0", "curve"), np.zeros(4))
    assert set(rec2.units) == {"s0", "s1"}
    assert not list((tmp_path / "chX/smoke").glob("*.tmp"))


def test_changed_parameters_discard_old_units_and_redo_reruns(tmp_path):
    store = ResultStore("chX", "smoke", root=tmp_path)
    store.run_units(store.experiment("exp", {"a": 1}, [0]), {"s0": 0}, lambda s: ({"v": 1}, None))
    rec = store.experiment("exp", {"a": 2}, [0])
    assert rec.discarded_stale and not rec.done("s0")
    redo = ResultStore("chX", "smoke", root=tmp_path, redo=True).experiment("exp", {"a": 2}, [0])
    assert not redo.done("s0")


def test_results_outside_provenance_are_reproducible(tmp_path):
    def run(root):
        store = ResultStore("chX", "smoke", root=root)
        rec = store.experiment("exp", {"a": 1}, [3])
        store.run_units(rec, {"s3": 3}, lambda s: ({"x": np.random.default_rng(s).normal()}, None))
        rec.finish({"n": 1})
        doc = json.loads((root / "chX/smoke/exp.json").read_text())
        doc.pop("provenance")
        return doc
    assert run(tmp_path / "a") == run(tmp_path / "b")


def test_unknown_profile_and_missing_unit(tmp_path):
    with pytest.raises(ValueError, match="unknown profile 'fast'; allowed: smoke, default, full"):
        ResultStore("chX", "fast", root=tmp_path)
    rec = ResultStore("chX", "smoke", root=tmp_path).experiment("exp", {}, [])
    with pytest.raises(KeyError, match="unit 'nope' has not run"):
        rec.metrics("nope")


def test_claims_and_report(tmp_path):
    assert verdict_from_checks({"a": True, "b": True}) == "reproduced"
    assert verdict_from_checks({"a": True, "b": False}) == "partial"
    assert verdict_from_checks({"a": False}) == "not_reproduced"
    assert verdict_from_checks({}) == "not_run"
    with pytest.raises(ValueError, match="unknown verdict 'great'"):
        Claim("x.1", "s", 1, 2, "great", "e", "default")
    c = Claim("x.1", "statement", "10 kB", "10.2 kB", "reproduced", "figures/chX/a.png", "default", [0])
    with pytest.raises(ValueError, match=r"duplicate claim ids: \['x.1'\]"):
        write_claims("chX", "default", [c, c], root=tmp_path / "results")
    write_claims("chX", "default", [c], root=tmp_path / "results")
    figs = tmp_path / "figures"
    (figs / "chX").mkdir(parents=True)
    (figs / "chX" / "fig1.1_thing.png").write_bytes(b"\x89PNG")
    text = build_report("default", figures_dir=figs, results_dir=tmp_path / "results").read_text()
    assert "| `x.1` | 10 kB | 10.2 kB | ✅ reproduced |" in text
    assert "![fig1.1_thing](chX/fig1.1_thing.png)" in text


def test_provenance_ignores_run_outputs_when_judging_dirty(tmp_path, monkeypatch):
    import importlib
    import subprocess

    prov = importlib.import_module("priorlib.report.provenance")  # the module, not the re-exported function
    repo = tmp_path / "repo"
    (repo / "data").mkdir(parents=True)
    (repo / "code.py").write_text("x = 1\n")
    (repo / "data" / "r.json").write_text("{}\n")
    for cmd in (["init", "-q"], ["add", "-A"], ["-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "c"]):
        subprocess.run(["git", *cmd], cwd=repo, check=True)
    monkeypatch.setattr(prov, "REPO_ROOT", repo)
    (repo / "data" / "r.json").write_text('{"new": 1}\n')
    assert prov.git_commit()["dirty"] is False
    (repo / "code.py").write_text("x = 2\n")
    assert prov.git_commit()["dirty"] is True
