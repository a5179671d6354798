import hashlib
import json

import pytest

from priorlib.report import ResultStore
from priorlib.report.manifest import load_manifest, record_figures


def test_figures_are_recorded_with_their_results_and_commits(tmp_path):
    store = ResultStore("chX", "default", root=tmp_path / "results")
    rec = store.experiment("exp", {"a": 1}, seeds=[0])
    store.run_units(rec, {"s0": 0}, lambda s: ({"v": 1}, None))
    figs = tmp_path / "figures"
    png = figs / "chX" / "fig1.1_thing.png"
    png.parent.mkdir(parents=True)
    png.write_bytes(b"\x89PNG fake")
    path = record_figures(store, {"fig1.1": png}, {"fig1.1": ("exp", "data/maps/square.json")}, figures_dir=figs)
    assert path == figs / "manifest.json"
    (entry,) = load_manifest("default", figs).values()
    assert entry["figure"] == "fig1.1" and entry["profile"] == "default"
    assert entry["sha256"] == hashlib.sha256(b"\x89PNG fake").hexdigest()
    assert entry["sources"][0]["unit_commits"] == [rec.unit_commit["s0"]]
    assert entry["sources"][1] == {"file": "data/maps/square.json"}
    # a second chapter's figures join the same manifest
    other = ResultStore("chY", "default", root=tmp_path / "results")
    record_figures(other, {}, {}, figures_dir=figs)
    assert len(json.loads(path.read_text())["figures"]) == 1


def test_missing_sources_and_undrawn_figures_are_named(tmp_path):
    store = ResultStore("chX", "smoke", root=tmp_path / "results")
    figs = tmp_path / "figures"
    with pytest.raises(KeyError, match="without declared sources"):
        record_figures(store, {"a": figs / "a.png"}, {}, figures_dir=figs)
    with pytest.raises(FileNotFoundError, match="was not drawn"):
        record_figures(store, {"a": figs / "a.png"}, {"a": ()}, figures_dir=figs)
    (figs / "smoke").mkdir(parents=True)
    (figs / "smoke" / "a.png").write_bytes(b"x")
    with pytest.raises(FileNotFoundError, match="no results file"):
        record_figures(store, {"a": figs / "smoke" / "a.png"}, {"a": ("nope",)}, figures_dir=figs)
    record_figures(store, {"a": figs / "smoke" / "a.png"}, {"a": ()}, figures_dir=figs)
    assert (figs / "smoke" / "manifest.json").exists() and not (figs / "manifest.json").exists()
