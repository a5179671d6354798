import hashlib
import json

import pytest

from priorlib.report import ResultStore
from priorlib.report.manifest import load_manifest, record_figures


def _one_unit_and_a_png(tmp_path, name, data):
    """A default store with one finished unit of experiment 'exp', and a drawn PNG under tmp_path/figures/chX."""
    store = ResultStore("chX", "default", root=tmp_path / "results")
    rec = store.experiment("exp", {"a": 1}, seeds=[0])
    store.run_units(rec, {"s0": 0}, lambda s: ({"v": 1}, None), progress=False)
    png = tmp_path / "figures" / "chX" / name
    png.parent.mkdir(parents=True)
    png.write_bytes(data)
    return store, rec, tmp_path / "figures", png


def test_figures_are_recorded_with_their_results_and_commits(tmp_path):
    store, rec, figs, png = _one_unit_and_a_png(tmp_path, "fig1.1_thing.png", b"\x89PNG fake")
    path = record_figures(store, {"fig1.1": png}, {"fig1.1": ("exp", "data/maps/square.json")}, figures_root=figs)
    assert path == figs / "manifest.json"
    (entry,) = load_manifest(figs).values()
    assert entry["figure"] == "fig1.1" and entry["profile"] == "default"
    assert entry["sha256"] == hashlib.sha256(b"\x89PNG fake").hexdigest()
    assert entry["sources"][0]["unit_commits"] == [rec.unit_commit["s0"]]
    assert entry["sources"][1] == {"file": "data/maps/square.json"}
    # a second chapter's figures join the same manifest
    other = ResultStore("chY", "default", root=tmp_path / "results")
    record_figures(other, {}, {}, figures_root=figs)
    assert len(json.loads(path.read_text())["figures"]) == 1


def test_missing_sources_and_undrawn_figures_are_named(tmp_path):
    store = ResultStore("chX", "smoke", root=tmp_path / "results")
    figs = tmp_path / "figures"
    smoke = figs / "smoke"
    with pytest.raises(KeyError, match="without declared sources"):
        record_figures(store, {"a": smoke / "a.png"}, {}, figures_root=smoke)
    with pytest.raises(FileNotFoundError, match="was not drawn"):
        record_figures(store, {"a": smoke / "a.png"}, {"a": ()}, figures_root=smoke)
    smoke.mkdir(parents=True)
    (smoke / "a.png").write_bytes(b"x")
    with pytest.raises(FileNotFoundError, match="no results file"):
        record_figures(store, {"a": smoke / "a.png"}, {"a": ("nope",)}, figures_root=smoke)
    record_figures(store, {"a": smoke / "a.png"}, {"a": ()}, figures_root=smoke)
    assert (smoke / "manifest.json").exists() and not (figs / "manifest.json").exists()


def test_a_redraw_that_changes_nothing_leaves_the_manifest_byte_identical(tmp_path, monkeypatch):
    import priorlib.report.manifest as manifest

    store, _, figs, png = _one_unit_and_a_png(tmp_path, "a.png", b"one")
    monkeypatch.setattr(manifest, "git_commit", lambda: {"commit": "first", "dirty": False})
    path = record_figures(store, {"a": png}, {"a": ("exp",)}, figures_root=figs)
    before = path.read_bytes()
    monkeypatch.setattr(manifest, "git_commit", lambda: {"commit": "another", "dirty": False})
    record_figures(store, {"a": png}, {"a": ("exp",)}, figures_root=figs)     # only the drawing commit differs
    assert path.read_bytes() == before
    png.write_bytes(b"two")                                                     # the figure changed: a new entry
    record_figures(store, {"a": png}, {"a": ("exp",)}, figures_root=figs)
    (entry,) = load_manifest(figs).values()
    assert entry["drawn_at_commit"] == "another" and entry["sha256"] == hashlib.sha256(b"two").hexdigest()


def _record_many(root, chapter, n):
    store = ResultStore(chapter, "smoke", root=root / "results")
    rec = store.experiment("exp", {"a": 1}, seeds=[0])
    store.run_units(rec, {"s0": 0}, lambda s: ({"v": 1}, None), progress=False)
    for i in range(n):
        png = root / "figures" / chapter / f"fig{i}.png"
        png.parent.mkdir(parents=True, exist_ok=True)
        png.write_bytes(f"{chapter} {i}".encode())
        record_figures(store, {f"fig{i}": png}, {f"fig{i}": ("exp",)}, figures_root=root / "figures")


def test_chapters_recording_at_once_keep_each_others_entries(tmp_path):
    import multiprocessing as mp

    ctx = mp.get_context("fork")
    procs = [ctx.Process(target=_record_many, args=(tmp_path, ch, 12)) for ch in ("chA", "chB", "chC")]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
    assert [p.exitcode for p in procs] == [0, 0, 0]
    assert len(load_manifest(tmp_path / "figures")) == 36


def _try_lock(folder, queue):
    import fcntl
    import os

    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        queue.put("acquired")
    except BlockingIOError:
        queue.put("blocked")
    finally:
        os.close(fd)


def test_the_folder_lock_excludes_another_process_until_released(tmp_path):
    import multiprocessing as mp

    from priorlib.report.files import folder_lock

    ctx = mp.get_context("fork")
    q = ctx.Queue()
    with folder_lock(tmp_path / "figs"):
        p = ctx.Process(target=_try_lock, args=(tmp_path / "figs", q))
        p.start()
        p.join(30)
        assert q.get(timeout=5) == "blocked"
    p = ctx.Process(target=_try_lock, args=(tmp_path / "figs", q))
    p.start()
    p.join(30)
    assert q.get(timeout=5) == "acquired"
    assert [f.name for f in (tmp_path / "figs").iterdir()] == []      # no lock file is left behind
