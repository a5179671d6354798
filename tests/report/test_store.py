import json

import numpy as np
import pytest

from priorlib.report import Claim, ResultStore, build_report, verdict_from_checks, write_claims
from priorlib.report.store import UnitKey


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
    with pytest.raises(ValueError, match="unknown kind 'vibe'"):
        Claim("x.1", "s", 1, 2, "reproduced", "e", "default", kind="vibe")
    with pytest.raises(ValueError, match="inconclusive without a reason"):
        Claim("x.1", "s", 1, 2, "inconclusive", "e", "default")
    results = tmp_path / "results"
    c = Claim("2.fig2.3", "statement", "10 kB", "10.2 kB", "reproduced", "figures/chX/a.png", "default", [0])
    with pytest.raises(ValueError, match=r"duplicate claim ids: \['2.fig2.3'\]"):
        write_claims("ch02", "default", [c, c], results / "ch02" / "default" / "claims.json")
    own = Claim("2.own", "our own check", "x", "y", "partial", "e", "default", kind="result", reason="failed: b")
    write_claims("ch02", "default", [c, own], results / "ch02" / "default" / "claims.json")
    figs = tmp_path / "figures"
    (figs / "chX").mkdir(parents=True)
    (figs / "chX" / "fig1.1_thing.png").write_bytes(b"\x89PNG")
    text = build_report("default", figures_dir=figs, results_dir=results, chapters=("ch02",)).read_text()
    assert "| `2.fig2.3` | 10 kB | 10.2 kB" in text and "✅ reproduced" in text
    assert "![fig1.1_thing](chX/fig1.1_thing.png)" in text
    # every row of the thesis's list is there: 40, of which one is ours-reproduced and 39 not run yet
    assert "| ⚪ not run | " in text and text.count("will run it") == 39
    assert "| **total** | " in text and "| 40 |" in text
    assert "`2.own` 🟡 partial" in text                  # a row of our own is listed apart from the 40
    # a non-default profile's report goes to its own folder, never over the published one
    write_claims("ch02", "smoke", [c], results / "ch02" / "smoke" / "claims.json")
    out = build_report("smoke", figures_dir=figs / "smoke", results_dir=results, chapters=("ch02",))
    assert out == figs / "smoke" / "README.md" and (figs / "README.md").read_text() == text
    from priorlib.paths import FIGURES_DIR
    from priorlib.runs import profile_figures_root
    assert profile_figures_root("smoke") == FIGURES_DIR / "smoke" and profile_figures_root("default") == FIGURES_DIR


def test_unit_keys_and_per_seed_accessors(tmp_path):
    from priorlib.report import UnitKey
    from priorlib.report.store import condition
    assert str(UnitKey("dqn", 0)) == "dqn/seed0" and str(UnitKey("", 3)) == "seed3" and str(UnitKey("eval5")) == "eval5"
    assert condition("q_learning", "dense") == "q_learning/dense"
    with pytest.raises(ValueError, match="without '/'"):
        condition("a/b")
    with pytest.raises(ValueError, match="a condition, a seed or both"):
        UnitKey()
    store = ResultStore("chX", "smoke", root=tmp_path)
    rec = store.experiment("exp", {}, seeds=[0, 1])
    store.run_units(rec, [_Spec("a", 0), _Spec("a", 1)], lambda u: ({"v": u.seed * 2.0}, {"c": np.arange(u.seed + 1)}))
    assert rec.per_seed("a", "v") == [0.0, 2.0] and rec.mean_over_seeds("a", "v") == 1.0
    assert [len(c) for c in rec.curves("a", "c")] == [1, 2]
    with pytest.raises(ValueError, match="duplicate unit keys"):
        store.run_units(rec, [_Spec("a", 0), _Spec("a", 0)], lambda u: ({}, None))
    write_claims(store.chapter, store.profile, [Claim("x.1", "s", 1, 1, "reproduced", "e", "smoke")], store.path("claims"))
    assert (tmp_path / "chX" / "smoke" / "claims.json").exists()


class _Spec:
    def __init__(self, cond, seed):
        self.cond, self.seed = cond, seed

    @property
    def key(self):
        from priorlib.report import UnitKey
        return UnitKey(self.cond, self.seed)


def test_a_rerun_that_changes_nothing_leaves_the_files_byte_identical(tmp_path, monkeypatch):
    import priorlib.report.store as store_mod

    monkeypatch.setattr(store_mod, "provenance", lambda: {"git": {"commit": "first", "dirty": False}})
    store = ResultStore("chX", "default", root=tmp_path)
    rec = store.experiment("exp", {"a": 1}, seeds=[0, 1])
    store.run_units(rec, {"seed0": 0, "seed1": 1}, lambda s: ({"v": s}, {"c": np.arange(3)}), progress=False)
    rec.finish({"mean": 0.5})
    json_path, npz_path = store.path("exp"), store.path("exp").with_suffix(".npz")
    before = json_path.read_bytes(), npz_path.read_bytes()
    assert oct(json_path.stat().st_mode & 0o777) == oct(0o644) and oct(npz_path.stat().st_mode & 0o777) == oct(0o644)
    # later, at another commit: every unit is skipped and the summary is the same
    monkeypatch.setattr(store_mod, "provenance", lambda: {"git": {"commit": "later", "dirty": False}})
    again = store.experiment("exp", {"a": 1}, seeds=[0, 1])
    store.run_units(again, {"seed0": 0, "seed1": 1}, lambda s: pytest.fail("a finished unit ran again"))
    again.finish({"mean": 0.5})
    assert (json_path.read_bytes(), npz_path.read_bytes()) == before
    again.finish({"mean": 0.75})                                   # a changed summary is written
    assert json.loads(json_path.read_text())["summary"] == {"mean": 0.75}


def test_figures_only_mode_never_computes(tmp_path, monkeypatch):
    store = ResultStore("chX", "default", root=tmp_path)
    rec = store.experiment("exp", {"a": 1}, seeds=[0])
    store.run_units(rec, {"seed0": 0}, lambda s: ({"v": s}, None), progress=False)
    monkeypatch.setenv("PRIORLIB_FIGURES_ONLY", "1")
    store.run_units(rec, {"seed0": 0}, lambda s: pytest.fail("ran"), progress=False)      # all there: fine
    with pytest.raises(RuntimeError, match=r"figures only: 1 unit\(s\) of chX/exp are not in .*first: seed1"):
        store.run_units(rec, {"seed0": 0, "seed1": 1}, lambda s: ({"v": s}, None), progress=False)
    assert not rec.done("seed1")


def test_units_are_written_in_the_order_given_whatever_order_they_finished(tmp_path):
    store = ResultStore("chX", "default", root=tmp_path)
    rec = store.experiment("exp", {}, seeds=[0, 1, 2])
    for key in ("seed2", "seed0", "seed1"):                       # as a pool or a cluster might return them
        rec.add(key, {"v": 1})
    rec.reorder(["seed0", "seed1", "seed2"])
    assert list(json.loads(store.path("exp").read_text())["units"]) == ["seed0", "seed1", "seed2"]


def test_a_clean_rerun_replaces_a_dirty_trees_provenance(tmp_path):
    from priorlib.report.files import write_json
    path = tmp_path / "x.json"
    write_json(path, {"v": 1, "provenance": {"git": {"commit": "a", "dirty": True}}}, volatile=("provenance",))
    assert not write_json(path, {"v": 1, "provenance": {"git": {"commit": "b", "dirty": True}}}, volatile=("provenance",))
    assert write_json(path, {"v": 1, "provenance": {"git": {"commit": "c", "dirty": False}}}, volatile=("provenance",))
    assert json.loads(path.read_text())["provenance"]["git"] == {"commit": "c", "dirty": False}


def test_untested_parts_cap_a_verdict_at_partial_and_are_named():
    from priorlib.report.claims import judge
    assert judge({"a": True}) == ("reproduced", "")
    verdict, reason = judge({"a": True}, {"learned": True}, untested=["LSTM gives no gain"])
    assert verdict == "partial" and "not tested at this profile: LSTM gives no gain" in reason
    assert judge({"a": False}, untested=["b"])[0] == "not_reproduced"          # a failed check stays a failure
    assert judge({}, untested=["b"]) == ("not_run", "not tested at this profile: b")      # nothing ran: not run
    assert judge({"a": True}, {"learned": False}, untested=["b"])[0] == "inconclusive"


def test_curve_names_lists_one_units_curves(tmp_path):
    rec = ResultStore("ch02", "smoke", root=tmp_path).experiment("exp", {}, seeds=[0, 1])
    rec.add("a/seed0", {"m": 1}, {"x": np.zeros(3), "param.w": np.ones(2)})
    rec.add("a/seed1", {"m": 2}, {"y": np.zeros(1)})
    assert sorted(rec.curve_names("a/seed0")) == ["param.w", "x"] and rec.curve_names("a/seed1") == ["y"]
    with pytest.raises(KeyError, match="has not run"):
        rec.curve_names("b/seed0")


def test_unpublished_curves_live_in_their_own_file_and_attach_adds_to_a_finished_unit(tmp_path):
    store = ResultStore("chX", "smoke", root=tmp_path)
    rec = store.experiment("e", {"a": 1}, seeds=[0], unpublished=("param.",))
    rec.add(UnitKey("m", 0), {"v": 1}, {"pc": np.arange(3), "param.w": np.ones((2, 2))})
    rec.add(UnitKey("m", 1), {"v": 2}, {"pc": np.arange(4)})
    assert rec.unpublished_path.name == "e.unpublished.npz" and rec.unpublished_path.exists()
    with np.load(rec.npz_path) as z:
        assert all("param." not in k for k in z.files)           # the published curves hold no parameters
    again = store.experiment("e", {"a": 1}, seeds=[0], unpublished=("param.",))
    np.testing.assert_array_equal(again.curve(UnitKey("m", 0), "param.w"), np.ones((2, 2)))
    assert sorted(again.curve_names(UnitKey("m", 0))) == ["param.w", "pc"]
    rec.unpublished_path.unlink()                                # a fresh checkout: the published files only
    bare = store.experiment("e", {"a": 1}, seeds=[0], unpublished=("param.",))
    with pytest.raises(KeyError, match="e.unpublished.npz"):
        bare.curve(UnitKey("m", 0), "param.w")
    bare.attach(UnitKey("m", 0), {"param.w": np.zeros((2, 2))})           # computed again: metrics untouched
    assert bare.metrics(UnitKey("m", 0)) == {"v": 1} and bare.unpublished_path.exists()
    reread = store.experiment("e", {"a": 1}, seeds=[0], unpublished=("param.",))
    np.testing.assert_array_equal(reread.curve(UnitKey("m", 0), "param.w"), np.zeros((2, 2)))
    np.testing.assert_array_equal(reread.curve(UnitKey("m", 0), "pc"), np.arange(3))
    with pytest.raises(KeyError, match="has not run"):
        bare.attach(UnitKey("m", 7), {"param.w": np.zeros(1)})
