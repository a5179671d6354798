"""Verification of recomputed results against published ones."""

import json
import shutil

import numpy as np

from priorlib.report import ResultStore
from priorlib.report.claims import Claim, write_claims
from priorlib.report.verify import split_key, verify_chapter, verify_run_dir, write_verification


def _publish(root, values, verdict="reproduced", curve_shift=0.0):
    store = ResultStore("chX", "default", root=root)
    rec = store.experiment("exp", {"a": 1}, seeds=list(range(len(values))))
    from priorlib.report import UnitKey
    units = {UnitKey("m", s): v for s, v in enumerate(values)}
    store.run_units(rec, units, lambda v: ({"ret": v, "curve": [v, v + 1]}, {"c": np.arange(3) + curve_shift}),
                    progress=False)
    rec.finish({"mean": float(np.mean(values))})
    write_claims(store.chapter, store.profile, [Claim("x.1", "s", 1, float(np.mean(values)), verdict, "e", "default", [0])],
                 store.path("claims"))
    return store


def test_split_key_inverts_unit_keys():
    assert split_key("dqn/dense/seed3") == ("dqn/dense", 3)
    assert split_key("seed0") == ("", 0) and split_key("eval5") == ("eval5", None)


def test_identical_within_ci_and_mismatch(tmp_path):
    pub, rec = tmp_path / "pub", tmp_path / "run" / "results"
    _publish(pub, [1.0, 2.0, 3.0])
    shutil.copytree(pub, rec)
    rows = verify_chapter("chX", pub, rec)
    assert rows and all(r.match == "identical" for r in rows)
    # another draw of the same experiment: the mean 2.1 lies inside the published seeds' 95 % CI
    shutil.rmtree(rec)
    _publish(rec, [1.1, 2.1, 3.1], curve_shift=0.5)
    by = {(r.experiment, r.condition, r.metric): r for r in verify_chapter("chX", pub, rec)}
    assert by[("exp", "m", "ret")].match == "within_ci" and "max |Δ| over seeds 0.1" in by[("exp", "m", "ret")].detail
    assert by[("exp", "m", "curve")].match == "within_ci"        # a list per seed, compared by its mean
    assert by[("exp", "curves", "exp.npz")].match == "derived_differs"
    assert by[("exp", "summary", "mean")].match == "derived_differs"   # an aggregate of the units judged above
    assert by[("claims", "x.1", "verdict")].match == "same_verdict"
    # far outside the interval, and a changed verdict
    shutil.rmtree(rec)
    _publish(rec, [10.0, 11.0, 12.0], verdict="partial")
    by = {(r.experiment, r.condition, r.metric): r for r in verify_chapter("chX", pub, rec)}
    assert by[("exp", "m", "ret")].match == "mismatch" and "published 95 % CI" in by[("exp", "m", "ret")].detail
    assert by[("claims", "x.1", "verdict")].match == "mismatch"


def test_missing_units_and_report(tmp_path):
    pub, run = tmp_path / "pub", tmp_path / "run"
    _publish(pub, [1.0, 2.0, 3.0])
    _publish(run / "results", [1.0, 2.0])
    result = verify_run_dir(run, ["chX", "chY"], published_root=pub)
    assert not result.all_matched
    rows = result.chapters["chX"]
    assert any(r.match == "missing" and r.metric == "ret" for r in rows)
    assert result.chapters["chY"][0].match == "missing"
    out = write_verification(result, out_dir=tmp_path / "verify", wall_time_s=12.0, times={"chX": 12.0})
    text = out.read_text()
    assert "## chX" in text and "**missing**" in text and "Wall time of the recomputation: 12 s" in text
    doc = json.loads((tmp_path / "verify" / "verification.json").read_text())
    assert doc["all_matched"] is False and doc["counts"]["missing"] >= 2
    before = out.read_bytes(), (tmp_path / "verify" / "verification.json").read_bytes()
    write_verification(result, out_dir=tmp_path / "verify", wall_time_s=12.0, times={"chX": 12.0})
    assert (out.read_bytes(), (tmp_path / "verify" / "verification.json").read_bytes()) == before


def test_last_bit_differences_are_rounding_not_a_mismatch(tmp_path):
    pub, rec = tmp_path / "pub", tmp_path / "rec"
    _publish(pub, [1.0, 2.0, 3.0])
    _publish(rec, [1.0 + 2e-16, 2.0, 3.0 - 4e-16], curve_shift=1e-15)
    by = {(r.experiment, r.condition, r.metric): r for r in verify_chapter("chX", pub, rec)}
    assert by[("exp", "m", "ret")].match == "rounding"
    assert by[("exp", "curves", "exp.npz")].match == "rounding"
    assert by[("exp", "m", "ret")].match != "identical"
